//! The ROS 2 messages the bridge speaks, laid out field for field like their `.msg` definitions
//! so that serde's field order gives the same CDR bytes as rclcpp/rclpy on Fast DDS or Cyclone
//! DDS: `std_msgs/String`, `builtin_interfaces/Time`, `std_msgs/Header`, `geometry_msgs/Point`,
//! `Quaternion`, `Pose`, `PoseStamped` and `nav_msgs/Path`.
//!
//! The DDS type names follow the ROS 2 convention (`geometry_msgs::msg::dds_::PoseStamped_`);
//! [`RosType`] derives them from the package and type.
//!
//! Strings are decoded strictly: a CDR string is a length that counts a NUL terminator, and a
//! string whose last byte is not NUL (or that holds a NUL inside) is refused, not shortened by a
//! byte as the CDR library would (it drops the last byte whatever it is). Also here: the node
//! graph's `rmw_dds_common/ParticipantEntitiesInfo` and `/rosout`'s `rcl_interfaces/Log`.

use std::time::{SystemTime, UNIX_EPOCH};

use coplan_core::scene::Point as MapPoint;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

/// Strict decoding of a CDR string field (`#[serde(deserialize_with = "strict_string")]`): the
/// length, then that many bytes of which the last, and only the last, is NUL, in UTF-8.
fn strict_string<'de, D: serde::Deserializer<'de>>(d: D) -> Result<String, D::Error> {
    struct V;
    impl<'de> serde::de::Visitor<'de> for V {
        type Value = String;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a CDR string: a length, then the bytes and their NUL terminator")
        }
        fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<String, A::Error> {
            use serde::de::Error;
            let len: u32 = seq
                .next_element()?
                .ok_or_else(|| A::Error::custom("a CDR string without its length"))?;
            if len == 0 {
                return Err(A::Error::custom(
                    "a CDR string of length 0 (it must hold at least its NUL terminator)",
                ));
            }
            // Capacity bounded by what can arrive; a lying length fails at the end of the buffer.
            let mut bytes = Vec::with_capacity((len as usize).min(1 << 16));
            for _ in 0..len {
                let b: u8 = seq
                    .next_element()?
                    .ok_or_else(|| A::Error::custom("a CDR string cut short"))?;
                bytes.push(b);
            }
            match bytes.pop() {
                Some(0) => {}
                Some(b) => {
                    return Err(A::Error::custom(format!(
                        "a CDR string of length {len} whose last byte is {b:#04x}, not its NUL terminator"
                    )))
                }
                None => unreachable!("len > 0"),
            }
            if let Some(i) = bytes.iter().position(|&b| b == 0) {
                return Err(A::Error::custom(format!(
                    "a CDR string with a NUL inside, at byte {i} of {len}"
                )));
            }
            String::from_utf8(bytes)
                .map_err(|e| A::Error::custom(format!("a CDR string that is not UTF-8: {e}")))
        }
    }
    // The CDR deserializer reads a tuple element by element, with no count of its own: the
    // length and the bytes come exactly as they are on the wire.
    d.deserialize_tuple(usize::MAX, V)
}

/// `std_msgs/String`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct StringMsg {
    /// The text.
    #[serde(deserialize_with = "strict_string")]
    pub data: String,
}

/// `builtin_interfaces/Time`: seconds and nanoseconds since the Unix epoch (wall clock; the
/// bridge does not use `/clock`).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Serialize, Deserialize,
)]
pub struct Time {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds, 0..1e9.
    pub nanosec: u32,
}

impl Time {
    /// The wall clock now.
    pub fn now() -> Time {
        Time::from_system(SystemTime::now())
    }

    /// A system time as a ROS time (saturating before 1970 and after 2038).
    pub fn from_system(t: SystemTime) -> Time {
        let d = t.duration_since(UNIX_EPOCH).unwrap_or_default();
        Time {
            sec: i32::try_from(d.as_secs()).unwrap_or(i32::MAX),
            nanosec: d.subsec_nanos(),
        }
    }

    /// Seconds since the epoch as a float.
    pub fn seconds(self) -> f64 {
        f64::from(self.sec) + f64::from(self.nanosec) * 1e-9
    }

    /// This time `seconds` later (≥ 0; saturating at the end of the range).
    pub fn plus(self, seconds: f64) -> Time {
        let add = (seconds.max(0.0) * 1e9).round();
        let total = i128::from(self.sec) * 1_000_000_000 + i128::from(self.nanosec) + add as i128;
        Time {
            sec: i32::try_from(total.div_euclid(1_000_000_000)).unwrap_or(i32::MAX),
            nanosec: total.rem_euclid(1_000_000_000) as u32,
        }
    }
}

/// `std_msgs/Header`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Header {
    /// When the data was true.
    pub stamp: Time,
    /// The frame the data is expressed in.
    #[serde(deserialize_with = "strict_string")]
    pub frame_id: String,
}

/// `geometry_msgs/Point`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Point {
    /// Metres.
    pub x: f64,
    /// Metres.
    pub y: f64,
    /// Metres.
    pub z: f64,
}

/// `geometry_msgs/Quaternion`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

impl Default for Quaternion {
    fn default() -> Self {
        Quaternion::yaw(0.0)
    }
}

impl Quaternion {
    /// A rotation by `yaw` radians about z.
    pub fn yaw(yaw: f64) -> Quaternion {
        let (s, c) = (yaw / 2.0).sin_cos();
        Quaternion {
            x: 0.0,
            y: 0.0,
            z: s,
            w: c,
        }
    }
}

/// `geometry_msgs/Pose`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose {
    /// Position, metres.
    pub position: Point,
    /// Orientation.
    pub orientation: Quaternion,
}

/// `geometry_msgs/PoseStamped`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct PoseStamped {
    /// Stamp and frame.
    pub header: Header,
    /// The pose.
    pub pose: Pose,
}

impl PoseStamped {
    /// A pose at a map point (z = `z`, heading `yaw`).
    pub fn at(p: MapPoint, z: f64, yaw: f64, frame: &str, stamp: Time) -> PoseStamped {
        PoseStamped {
            header: Header {
                stamp,
                frame_id: frame.to_string(),
            },
            pose: Pose {
                position: Point {
                    x: p[0],
                    y: p[1],
                    z,
                },
                orientation: Quaternion::yaw(yaw),
            },
        }
    }

    /// The planar position.
    pub fn xy(&self) -> MapPoint {
        [self.pose.position.x, self.pose.position.y]
    }

    /// Whether the position is finite (NaN or infinite poses are dropped with a warning).
    pub fn finite(&self) -> bool {
        let p = self.pose.position;
        p.x.is_finite() && p.y.is_finite() && p.z.is_finite()
    }
}

/// `nav_msgs/Path`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Path {
    /// Stamp and frame.
    pub header: Header,
    /// The waypoints in order.
    pub poses: Vec<PoseStamped>,
}

impl Path {
    /// A path through map points at height `z`, each pose facing the next waypoint.
    pub fn through(points: &[MapPoint], z: f64, frame: &str, stamp: Time) -> Path {
        let poses = points
            .iter()
            .enumerate()
            .map(|(i, &p)| {
                let yaw = match (points.get(i + 1), i.checked_sub(1).map(|j| points[j])) {
                    (Some(n), _) => (n[1] - p[1]).atan2(n[0] - p[0]),
                    (None, Some(prev)) => (p[1] - prev[1]).atan2(p[0] - prev[0]),
                    (None, None) => 0.0,
                };
                PoseStamped::at(p, z, yaw, frame, stamp)
            })
            .collect();
        Path {
            header: Header {
                stamp,
                frame_id: frame.to_string(),
            },
            poses,
        }
    }

    /// The planar waypoints.
    pub fn points(&self) -> Vec<MapPoint> {
        self.poses.iter().map(PoseStamped::xy).collect()
    }
}

/// `geometry_msgs/Vector3`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Vector3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

/// `geometry_msgs/Transform`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Transform {
    /// Translation, metres.
    pub translation: Vector3,
    /// Rotation.
    pub rotation: Quaternion,
}

/// `geometry_msgs/TransformStamped`: `child_frame_id` in `header.frame_id`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TransformStamped {
    /// Stamp and parent frame.
    pub header: Header,
    /// The child frame.
    #[serde(deserialize_with = "strict_string")]
    pub child_frame_id: String,
    /// The child's pose in the parent frame.
    pub transform: Transform,
}

impl TransformStamped {
    /// The transform `parent` → `child` of a pose.
    pub fn of(pose: &PoseStamped, child: &str) -> TransformStamped {
        let p = pose.pose.position;
        TransformStamped {
            header: pose.header.clone(),
            child_frame_id: child.to_string(),
            transform: Transform {
                translation: Vector3 {
                    x: p.x,
                    y: p.y,
                    z: p.z,
                },
                rotation: pose.pose.orientation,
            },
        }
    }
}

/// `tf2_msgs/TFMessage` on `/tf`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TfMessage {
    /// The transforms.
    pub transforms: Vec<TransformStamped>,
}

/// A 6×6 covariance, row-major (`float64[36]`: a fixed array, no length on the wire).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Covariance(pub [f64; 36]);

impl Default for Covariance {
    fn default() -> Self {
        Covariance([0.0; 36])
    }
}

impl Serialize for Covariance {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeTuple;
        let mut t = s.serialize_tuple(36)?;
        for v in &self.0 {
            t.serialize_element(v)?;
        }
        t.end()
    }
}

impl<'de> Deserialize<'de> for Covariance {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = Covariance;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("36 numbers")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<Covariance, A::Error> {
                let mut c = [0.0; 36];
                for (i, v) in c.iter_mut().enumerate() {
                    *v = seq
                        .next_element()?
                        .ok_or_else(|| serde::de::Error::invalid_length(i, &self))?;
                }
                Ok(Covariance(c))
            }
        }
        d.deserialize_tuple(36, V)
    }
}

/// `geometry_msgs/PoseWithCovariance`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PoseWithCovariance {
    /// The pose.
    pub pose: Pose,
    /// Its covariance.
    pub covariance: Covariance,
}

/// `geometry_msgs/Twist`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Twist {
    /// Linear velocity, m/s.
    pub linear: Vector3,
    /// Angular velocity, rad/s.
    pub angular: Vector3,
}

/// `geometry_msgs/TwistWithCovariance`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct TwistWithCovariance {
    /// The twist.
    pub twist: Twist,
    /// Its covariance.
    pub covariance: Covariance,
}

/// `nav_msgs/Odometry`: the pose in `header.frame_id`, the twist in `child_frame_id`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Odometry {
    /// Stamp and the pose's frame.
    pub header: Header,
    /// The body frame (the twist's).
    #[serde(deserialize_with = "strict_string")]
    pub child_frame_id: String,
    /// The pose.
    pub pose: PoseWithCovariance,
    /// The velocity.
    pub twist: TwistWithCovariance,
}

/// `rosgraph_msgs/Clock` on `/clock`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Clock {
    /// The simulated time.
    pub clock: Time,
}

/// `std_msgs/MultiArrayDimension`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct MultiArrayDimension {
    /// The dimension's label.
    #[serde(deserialize_with = "strict_string")]
    pub label: String,
    /// Its size.
    pub size: u32,
    /// Its stride.
    pub stride: u32,
}

/// `std_msgs/MultiArrayLayout`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct MultiArrayLayout {
    /// The dimensions.
    pub dim: Vec<MultiArrayDimension>,
    /// Padding before the data.
    pub data_offset: u32,
}

/// `std_msgs/Float64MultiArray`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Float64MultiArray {
    /// The layout.
    pub layout: MultiArrayLayout,
    /// The values.
    pub data: Vec<f64>,
}

/// `rmw_dds_common/Gid`: a DDS entity's GUID (12-byte prefix, 4-byte entity id).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Default, Serialize, Deserialize)]
pub struct Gid {
    /// The GUID's bytes.
    pub data: [u8; 16],
}

/// `rmw_dds_common/NodeEntitiesInfo`: one ROS node and the readers and writers it owns.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct NodeEntitiesInfo {
    /// The node's namespace, e.g. `/coplan`.
    #[serde(deserialize_with = "strict_string")]
    pub node_namespace: String,
    /// The node's name, e.g. `planner`.
    #[serde(deserialize_with = "strict_string")]
    pub node_name: String,
    /// Its readers.
    pub reader_gid_seq: Vec<Gid>,
    /// Its writers.
    pub writer_gid_seq: Vec<Gid>,
}

/// `rmw_dds_common/ParticipantEntitiesInfo` on `ros_discovery_info`: how ROS 2 tools learn
/// which nodes a DDS participant holds (`ros2 node list`, rclpy's `get_node_names()`).
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct ParticipantEntitiesInfo {
    /// The participant's GUID.
    pub gid: Gid,
    /// Its nodes.
    pub node_entities_info_seq: Vec<NodeEntitiesInfo>,
}

/// `diagnostic_msgs/KeyValue`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct KeyValue {
    /// The key.
    #[serde(deserialize_with = "strict_string")]
    pub key: String,
    /// The value.
    #[serde(deserialize_with = "strict_string")]
    pub value: String,
}

/// `diagnostic_msgs/DiagnosticStatus`: the typed task status (key-value pairs `ros2 topic echo`
/// shows one per line).
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct DiagnosticStatus {
    /// `OK` (0), `WARN` (1), `ERROR` (2) or `STALE` (3).
    pub level: u8,
    /// What the status is about.
    #[serde(deserialize_with = "strict_string")]
    pub name: String,
    /// A summary.
    #[serde(deserialize_with = "strict_string")]
    pub message: String,
    /// Who reports it.
    #[serde(deserialize_with = "strict_string")]
    pub hardware_id: String,
    /// The values.
    pub values: Vec<KeyValue>,
}

/// `rcl_interfaces/Log` on `/rosout`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Log {
    /// When it was said.
    pub stamp: Time,
    /// [`Log::INFO`], [`Log::WARN`] or [`Log::ERROR`] here.
    pub level: u8,
    /// The logger, the node's name with dots (`coplan.planner`).
    #[serde(deserialize_with = "strict_string")]
    pub name: String,
    /// The message.
    #[serde(deserialize_with = "strict_string")]
    pub msg: String,
    /// Source file (empty: these are events, not code locations).
    #[serde(deserialize_with = "strict_string")]
    pub file: String,
    /// Function (empty).
    #[serde(deserialize_with = "strict_string")]
    pub function: String,
    /// Line (0).
    pub line: u32,
}

impl Log {
    /// `rcl_interfaces/Log.INFO`.
    pub const INFO: u8 = 20;
    /// `rcl_interfaces/Log.WARN`.
    pub const WARN: u8 = 30;
    /// `rcl_interfaces/Log.ERROR`.
    pub const ERROR: u8 = 40;
}

/// The ROS 2 type of each message: its package and name, from which its ROS 2 name
/// (`geometry_msgs/msg/PoseStamped`, recordings' schema names) and its DDS type name
/// (`geometry_msgs::msg::dds_::PoseStamped_`) follow.
pub trait RosType: Serialize + DeserializeOwned {
    /// The package, e.g. `geometry_msgs`.
    const PACKAGE: &'static str;
    /// The type, e.g. `PoseStamped`.
    const NAME: &'static str;
    /// The ROS 2 name, e.g. `geometry_msgs/msg/PoseStamped`.
    const ROS2_NAME: &'static str;

    /// The ROS 2 name, e.g. `geometry_msgs/msg/PoseStamped`.
    fn ros2_name() -> &'static str {
        Self::ROS2_NAME
    }

    /// The DDS type name, e.g. `geometry_msgs::msg::dds_::PoseStamped_`.
    fn dds_type_name() -> String {
        format!("{}::msg::dds_::{}_", Self::PACKAGE, Self::NAME)
    }
}

macro_rules! ros_type {
    ($t:ty, $pkg:literal, $name:literal) => {
        impl RosType for $t {
            const PACKAGE: &'static str = $pkg;
            const NAME: &'static str = $name;
            const ROS2_NAME: &'static str = concat!($pkg, "/msg/", $name);
        }
    };
}

ros_type!(StringMsg, "std_msgs", "String");
ros_type!(PoseStamped, "geometry_msgs", "PoseStamped");
ros_type!(
    ParticipantEntitiesInfo,
    "rmw_dds_common",
    "ParticipantEntitiesInfo"
);
ros_type!(TfMessage, "tf2_msgs", "TFMessage");
ros_type!(Odometry, "nav_msgs", "Odometry");
ros_type!(Float64MultiArray, "std_msgs", "Float64MultiArray");
ros_type!(DiagnosticStatus, "diagnostic_msgs", "DiagnosticStatus");
ros_type!(Clock, "rosgraph_msgs", "Clock");
ros_type!(Log, "rcl_interfaces", "Log");
ros_type!(Path, "nav_msgs", "Path");

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn yaw_quaternion_is_unit_and_points_the_right_way() {
        let q = Quaternion::yaw(std::f64::consts::FRAC_PI_2);
        assert!((q.z * q.z + q.w * q.w - 1.0).abs() < 1e-12);
        // 2·atan2(z, w) recovers the yaw.
        assert!((2.0 * q.z.atan2(q.w) - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }

    #[test]
    fn path_poses_face_the_next_waypoint() {
        let p = Path::through(
            &[[0.0, 0.0], [0.0, 2.0], [1.0, 2.0]],
            1.0,
            "map",
            Time::default(),
        );
        assert_eq!(p.points(), vec![[0.0, 0.0], [0.0, 2.0], [1.0, 2.0]]);
        let yaw = |i: usize| {
            2.0 * p.poses[i]
                .pose
                .orientation
                .z
                .atan2(p.poses[i].pose.orientation.w)
        };
        assert!((yaw(0) - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!(yaw(1).abs() < 1e-12);
        assert!(yaw(2).abs() < 1e-12, "the last pose keeps the last heading");
        assert_eq!(p.header.frame_id, "map");
    }

    fn cdr(v: &impl Serialize) -> Vec<u8> {
        cdr_encoding::to_vec::<_, byteorder::LittleEndian>(v).unwrap()
    }

    #[test]
    fn pose_stamped_has_the_ros_cdr_layout_byte_for_byte() {
        // Written out from the .msg definitions and the CDR rules (little endian, each
        // primitive aligned to its size, strings as u32 length with the NUL, then bytes).
        let p = PoseStamped::at([1.5, -2.0], 0.25, 0.0, "map", Time { sec: 1, nanosec: 2 });
        let mut want = vec![1, 0, 0, 0, 2, 0, 0, 0, 4, 0, 0, 0, b'm', b'a', b'p', 0];
        for f in [1.5f64, -2.0, 0.25, 0.0, 0.0, 0.0, 1.0] {
            want.extend_from_slice(&f.to_le_bytes());
        }
        assert_eq!(cdr(&p), want);
        // A 4-character frame: 5 string bytes, then padding to the next multiple of 8.
        let p = PoseStamped::at([1.5, -2.0], 0.25, 0.0, "odom", Time { sec: 1, nanosec: 2 });
        let b = cdr(&p);
        assert_eq!(&b[8..17], &[5, 0, 0, 0, b'o', b'd', b'o', b'm', 0]);
        assert_eq!(&b[17..24], &[0; 7]);
        assert_eq!(&b[24..32], &1.5f64.to_le_bytes());
        assert_eq!(b.len(), 24 + 7 * 8);
    }

    #[test]
    fn path_is_a_header_then_a_counted_sequence_and_round_trips() {
        let path = Path::through(
            &[[0.0, 0.0], [1.0, 0.0]],
            1.0,
            "map",
            Time { sec: 3, nanosec: 0 },
        );
        let b = cdr(&path);
        // Header (4 + 4 + 4 + 4 bytes), then the sequence length.
        assert_eq!(&b[16..20], &[2, 0, 0, 0]);
        let (back, _): (Path, usize) =
            cdr_encoding::from_bytes::<Path, byteorder::LittleEndian>(&b).unwrap();
        assert_eq!(back, path);
        let s = cdr(&StringMsg { data: "hi".into() });
        assert_eq!(s, vec![3, 0, 0, 0, b'h', b'i', 0]);
    }

    #[test]
    fn strings_without_their_nul_terminator_are_refused_not_shortened() {
        let de = |b: &[u8]| cdr_encoding::from_bytes::<StringMsg, byteorder::LittleEndian>(b);
        assert_eq!(de(&[3, 0, 0, 0, b'h', b'i', 0]).unwrap().0.data, "hi");
        assert_eq!(de(&[1, 0, 0, 0, 0]).unwrap().0.data, "");
        let err = |b: &[u8]| de(b).unwrap_err().to_string();
        // "hi" with a length of 2 and no NUL: the CDR library alone would return "h".
        assert!(
            err(&[2, 0, 0, 0, b'h', b'i']).contains("0x69"),
            "{}",
            err(&[2, 0, 0, 0, b'h', b'i'])
        );
        assert!(err(&[0, 0, 0, 0]).contains("length 0"));
        assert!(err(&[4, 0, 0, 0, b'h', 0, b'i', 0]).contains("NUL inside"));
        assert!(err(&[3, 0, 0, 0, 0xff, 0xfe, 0]).contains("UTF-8"));
        assert!(
            de(&[9, 0, 0, 0, b'h', b'i', 0]).is_err(),
            "a length past the buffer"
        );
        // The frame of a pose is a string too.
        let mut p = cdr(&PoseStamped::at(
            [1.0, 2.0],
            0.0,
            0.0,
            "map",
            Time::default(),
        ));
        p[15] = b'x';
        assert!(cdr_encoding::from_bytes::<PoseStamped, byteorder::LittleEndian>(&p).is_err());
    }

    #[test]
    fn diagnostic_status_has_the_ros_layout() {
        let d = DiagnosticStatus {
            level: 0,
            name: "ab".into(),
            message: String::new(),
            hardware_id: "h".into(),
            values: vec![KeyValue {
                key: "k".into(),
                value: "done".into(),
            }],
        };
        let b = cdr(&d);
        // byte level, padding to 4, then each string as length (with NUL), bytes, NUL.
        let mut want = vec![0u8, 0, 0, 0, 3, 0, 0, 0, b'a', b'b', 0, 0];
        want.extend([1, 0, 0, 0, 0, 0, 0, 0]);
        want.extend([2, 0, 0, 0, b'h', 0, 0, 0]);
        want.extend([1, 0, 0, 0]);
        want.extend([
            2, 0, 0, 0, b'k', 0, 0, 0, 5, 0, 0, 0, b'd', b'o', b'n', b'e', 0,
        ]);
        assert_eq!(b, want);
        let (back, _) =
            cdr_encoding::from_bytes::<DiagnosticStatus, byteorder::LittleEndian>(&b).unwrap();
        assert_eq!(back, d);
    }

    #[test]
    fn discovery_info_and_log_have_the_ros_layout() {
        let info = ParticipantEntitiesInfo {
            gid: Gid { data: [7; 16] },
            node_entities_info_seq: vec![NodeEntitiesInfo {
                node_namespace: "/coplan".into(),
                node_name: "planner".into(),
                reader_gid_seq: vec![Gid { data: [1; 16] }],
                writer_gid_seq: vec![],
            }],
        };
        let b = cdr(&info);
        // 16 gid bytes (no length: a fixed array), then the node count.
        assert_eq!(&b[..16], &[7; 16]);
        assert_eq!(&b[16..20], &[1, 0, 0, 0]);
        assert_eq!(&b[20..32], b"\x08\0\0\0/coplan\0");
        let (back, _) =
            cdr_encoding::from_bytes::<ParticipantEntitiesInfo, byteorder::LittleEndian>(&b)
                .unwrap();
        assert_eq!(back, info);
        assert_eq!(
            ParticipantEntitiesInfo::dds_type_name(),
            "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_"
        );
        let log = Log {
            stamp: Time { sec: 1, nanosec: 2 },
            level: Log::WARN,
            name: "coplan.planner".into(),
            msg: "hold".into(),
            ..Log::default()
        };
        let b = cdr(&log);
        assert_eq!(&b[8..9], &[30]);
        // The level is one byte; the name's length is aligned to 4.
        assert_eq!(&b[12..16], &[15, 0, 0, 0]);
        let (back, _) = cdr_encoding::from_bytes::<Log, byteorder::LittleEndian>(&b).unwrap();
        assert_eq!(back, log);
    }

    #[test]
    fn odometry_and_tf_have_the_ros_layout() {
        let pose = PoseStamped::at([1.0, 2.0], 0.5, 0.0, "map", Time { sec: 1, nanosec: 0 });
        let odom = Odometry {
            header: pose.header.clone(),
            child_frame_id: "base_link".into(),
            pose: PoseWithCovariance {
                pose: pose.pose,
                covariance: Covariance([0.25; 36]),
            },
            twist: TwistWithCovariance::default(),
        };
        let b = cdr(&odom);
        // Header 16 bytes, child frame 4 + 10 = 14 (to 30), padded to 32; then 7 + 36 doubles
        // of the pose, 6 + 36 of the twist, with no sequence lengths.
        assert_eq!(&b[16..30], b"\x0a\0\0\0base_link\0");
        assert_eq!(b.len(), 32 + 8 * (7 + 36 + 6 + 36));
        assert_eq!(&b[32..40], &1.0f64.to_le_bytes());
        assert_eq!(&b[32 + 56..32 + 64], &0.25f64.to_le_bytes());
        let (back, _) = cdr_encoding::from_bytes::<Odometry, byteorder::LittleEndian>(&b).unwrap();
        assert_eq!(back, odom);
        let tf = TfMessage {
            transforms: vec![TransformStamped::of(&pose, "base_link")],
        };
        let b = cdr(&tf);
        assert_eq!(&b[..4], &[1, 0, 0, 0]);
        let (back, _) = cdr_encoding::from_bytes::<TfMessage, byteorder::LittleEndian>(&b).unwrap();
        assert_eq!(back, tf);
        assert_eq!(back.transforms[0].transform.translation.y, 2.0);
        assert_eq!(
            cdr(&Clock {
                clock: Time { sec: 3, nanosec: 4 }
            }),
            vec![3, 0, 0, 0, 4, 0, 0, 0]
        );
    }

    #[test]
    fn type_names_are_the_ros_ones() {
        assert_eq!(
            PoseStamped::dds_type_name(),
            "geometry_msgs::msg::dds_::PoseStamped_"
        );
        assert_eq!(Path::dds_type_name(), "nav_msgs::msg::dds_::Path_");
        assert_eq!(StringMsg::dds_type_name(), "std_msgs::msg::dds_::String_");
    }
}
