//! The ROS 2 messages the bridge speaks, laid out field for field like their `.msg` definitions
//! so that serde's field order gives the same CDR bytes as rclcpp/rclpy on Fast DDS or Cyclone
//! DDS: `std_msgs/String`, `builtin_interfaces/Time`, `std_msgs/Header`, `geometry_msgs/Point`,
//! `Quaternion`, `Pose`, `PoseStamped` and `nav_msgs/Path`.
//!
//! The DDS type names follow the ROS 2 convention (`geometry_msgs::msg::dds_::PoseStamped_`);
//! ros2-client derives them from the package and type given to [`MessageTypeName`].

use std::time::{SystemTime, UNIX_EPOCH};

use coplan_core::scene::Point as MapPoint;
use ros2_client::{Message, MessageTypeName};
use serde::{Deserialize, Serialize};

/// `std_msgs/String`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct StringMsg {
    /// The text.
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

impl Message for StringMsg {}
impl Message for PoseStamped {}
impl Message for Path {}

/// The ROS 2 type of each message.
pub trait RosType {
    /// Package and type, e.g. `geometry_msgs`, `PoseStamped`.
    fn type_name() -> MessageTypeName;
    /// The ROS 2 name, e.g. `geometry_msgs/msg/PoseStamped` (recordings' schema names).
    fn ros2_name() -> &'static str;
}

impl RosType for StringMsg {
    fn type_name() -> MessageTypeName {
        MessageTypeName::new("std_msgs", "String")
    }
    fn ros2_name() -> &'static str {
        "std_msgs/msg/String"
    }
}

impl RosType for PoseStamped {
    fn type_name() -> MessageTypeName {
        MessageTypeName::new("geometry_msgs", "PoseStamped")
    }
    fn ros2_name() -> &'static str {
        "geometry_msgs/msg/PoseStamped"
    }
}

impl RosType for Path {
    fn type_name() -> MessageTypeName {
        MessageTypeName::new("nav_msgs", "Path")
    }
    fn ros2_name() -> &'static str {
        "nav_msgs/msg/Path"
    }
}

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
    fn type_names_are_the_ros_ones() {
        assert_eq!(
            PoseStamped::type_name().dds_msg_type(),
            "geometry_msgs::msg::dds_::PoseStamped_"
        );
        assert_eq!(
            Path::type_name().dds_msg_type(),
            "nav_msgs::msg::dds_::Path_"
        );
        assert_eq!(
            StringMsg::type_name().dds_msg_type(),
            "std_msgs::msg::dds_::String_"
        );
    }
}
