//! The `rcl_interfaces` messages and services of ROS 2's parameters, laid out for CDR as
//! rosidl generates them (field order is the wire order): `ParameterValue`, `Parameter`,
//! `ParameterDescriptor`, `ParameterEvent` on `/parameter_events`, and the request and response
//! of `list_parameters`, `get_parameters`, `get_parameter_types`, `set_parameters`,
//! `set_parameters_atomically` and `describe_parameters`. A service's DDS types are
//! `rcl_interfaces::srv::dds_::<Service>_Request_` and `…_Response_`.

use serde::{Deserialize, Serialize};

use crate::msg::{RosType, Time};

/// `rcl_interfaces/msg/ParameterType`'s constants.
#[derive(Debug, Clone, Copy)]
pub struct Kind;

impl Kind {
    /// No value.
    pub const NOT_SET: u8 = 0;
    /// `bool`.
    pub const BOOL: u8 = 1;
    /// `int64`.
    pub const INTEGER: u8 = 2;
    /// `float64`.
    pub const DOUBLE: u8 = 3;
    /// `string`.
    pub const STRING: u8 = 4;
}

/// `rcl_interfaces/msg/ParameterValue`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ParameterValue {
    /// One of [`Kind`]'s.
    pub r#type: u8,
    /// The value of a `bool`.
    pub bool_value: bool,
    /// The value of an `int64`.
    pub integer_value: i64,
    /// The value of a `float64`.
    pub double_value: f64,
    /// The value of a `string`.
    pub string_value: String,
    /// Arrays (none of our parameters is one).
    pub byte_array_value: Vec<u8>,
    /// Arrays.
    pub bool_array_value: Vec<bool>,
    /// Arrays.
    pub integer_array_value: Vec<i64>,
    /// Arrays.
    pub double_array_value: Vec<f64>,
    /// Arrays.
    pub string_array_value: Vec<String>,
}

/// `rcl_interfaces/msg/Parameter`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Parameter {
    /// Its name.
    pub name: String,
    /// Its value.
    pub value: ParameterValue,
}

/// `rcl_interfaces/msg/FloatingPointRange`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct FloatingPointRange {
    /// Lowest.
    pub from_value: f64,
    /// Highest.
    pub to_value: f64,
    /// 0: any value between.
    pub step: f64,
}

/// `rcl_interfaces/msg/IntegerRange`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct IntegerRange {
    /// Lowest.
    pub from_value: i64,
    /// Highest.
    pub to_value: i64,
    /// 0: any value between.
    pub step: u64,
}

/// `rcl_interfaces/msg/ParameterDescriptor`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ParameterDescriptor {
    /// Its name.
    pub name: String,
    /// One of [`Kind`]'s.
    pub r#type: u8,
    /// What it is.
    pub description: String,
    /// Constraints in words.
    pub additional_constraints: String,
    /// Whether it can only be set at start.
    pub read_only: bool,
    /// Whether its type may change.
    pub dynamic_typing: bool,
    /// At most one range.
    pub floating_point_range: Vec<FloatingPointRange>,
    /// At most one range.
    pub integer_range: Vec<IntegerRange>,
}

/// `rcl_interfaces/msg/SetParametersResult`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SetParametersResult {
    /// Whether the set took effect.
    pub successful: bool,
    /// Why not.
    pub reason: String,
}

/// `rcl_interfaces/msg/ListParametersResult`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ListParametersResult {
    /// The names found.
    pub names: Vec<String>,
    /// Their prefixes (the parts before a `.`).
    pub prefixes: Vec<String>,
}

/// `rcl_interfaces/msg/ParameterEvent` on `/parameter_events`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ParameterEvent {
    /// When.
    pub stamp: Time,
    /// The node's full name (`/coplan/planner`).
    pub node: String,
    /// Declared.
    pub new_parameters: Vec<Parameter>,
    /// Changed.
    pub changed_parameters: Vec<Parameter>,
    /// Removed.
    pub deleted_parameters: Vec<Parameter>,
}

/// `ListParameters` request.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ListRequest {
    /// Names starting with one of these (all when empty).
    pub prefixes: Vec<String>,
    /// How many `.`-separated levels below a prefix (0: any).
    pub depth: u64,
}

/// `ListParameters` response.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ListResponse {
    /// The names.
    pub result: ListParametersResult,
}

/// The request of `GetParameters`, `GetParameterTypes` and `DescribeParameters`: names.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct NamesRequest {
    /// The parameters asked about.
    pub names: Vec<String>,
}

/// `GetParameters` response.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct GetResponse {
    /// One per name, `NOT_SET` for an unknown one.
    pub values: Vec<ParameterValue>,
}

/// `GetParameterTypes` response.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TypesResponse {
    /// One per name.
    pub types: Vec<u8>,
}

/// `DescribeParameters` response.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct DescribeResponse {
    /// One per name.
    pub descriptors: Vec<ParameterDescriptor>,
}

/// The request of `SetParameters` and `SetParametersAtomically`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SetRequest {
    /// The new values.
    pub parameters: Vec<Parameter>,
}

/// `SetParameters` response.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SetResponse {
    /// One per parameter.
    pub results: Vec<SetParametersResult>,
}

/// `SetParametersAtomically` response.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SetAtomicallyResponse {
    /// All or none.
    pub result: SetParametersResult,
}

impl RosType for ParameterEvent {
    const PACKAGE: &'static str = "rcl_interfaces";
    const NAME: &'static str = "ParameterEvent";
    const ROS2_NAME: &'static str = "rcl_interfaces/msg/ParameterEvent";
}

/// One service's request or response type: `rcl_interfaces/srv/<service>_<Request|Response>`.
macro_rules! srv_type {
    ($t:ty, $name:literal) => {
        impl RosType for $t {
            const PACKAGE: &'static str = "rcl_interfaces";
            const NAME: &'static str = $name;
            const ROS2_NAME: &'static str = concat!("rcl_interfaces/srv/", $name);
            fn dds_type_name() -> String {
                concat!("rcl_interfaces::srv::dds_::", $name, "_").to_string()
            }
        }
    };
}

/// The request type of each service is named by the service: the same Rust type serves three.
/// These wrappers give it the DDS type name the peer's type expects.
macro_rules! names_request {
    ($t:ident, $name:literal) => {
        #[doc = concat!("`", $name, "` (a [`NamesRequest`] on the wire).")]
        #[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
        #[serde(transparent)]
        pub struct $t(pub NamesRequest);
        srv_type!($t, $name);
    };
}

names_request!(GetRequest, "GetParameters_Request");
names_request!(TypesRequest, "GetParameterTypes_Request");
names_request!(DescribeRequest, "DescribeParameters_Request");

/// `SetParametersAtomically` request (a [`SetRequest`] on the wire).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(transparent)]
pub struct SetAtomicallyRequest(pub SetRequest);

srv_type!(ListRequest, "ListParameters_Request");
srv_type!(ListResponse, "ListParameters_Response");
srv_type!(GetResponse, "GetParameters_Response");
srv_type!(TypesResponse, "GetParameterTypes_Response");
srv_type!(DescribeResponse, "DescribeParameters_Response");
srv_type!(SetRequest, "SetParameters_Request");
srv_type!(SetResponse, "SetParameters_Response");
srv_type!(SetAtomicallyRequest, "SetParametersAtomically_Request");
srv_type!(SetAtomicallyResponse, "SetParametersAtomically_Response");
