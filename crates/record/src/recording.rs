//! Recording what a node sends and receives, by the file's extension: `.jsonl` (one JSON object
//! per message: time, topic, ROS type and the message) or `.mcap` (MCAP with ROS 2 message
//! schemas in `ros2msg` and CDR payloads, the layout `ros2 bag` and Foxglove read).
//!
//! Messages are CDR-encoded as on the wire (little endian, behind the 4-byte encapsulation
//! header), so a recording replays into any ROS 2 tool. Each topic becomes one channel with the
//! schema of its type; schemas are the `.msg` definitions with their dependencies, separated as
//! `ros2 bag` writes them.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path as FsPath, PathBuf};
use std::time::{Duration, Instant};

use serde::Serialize;

use crate::msg::RosType;
use crate::RecordError;

/// The separator `ros2 bag` puts between a schema's message definitions.
const SEPARATOR: &str =
    "================================================================================\n";

/// `builtin_interfaces/Time` and `std_msgs/Header`, which every stamped message includes.
const HEADER_DEPS: &str = "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n";
const TIME_DEP: &str = "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n";
const POSE_DEPS: &str = "MSG: geometry_msgs/Pose\nPoint position\nQuaternion orientation\n";
const POINT_DEP: &str = "MSG: geometry_msgs/Point\nfloat64 x\nfloat64 y\nfloat64 z\n";
const QUATERNION_DEP: &str =
    "MSG: geometry_msgs/Quaternion\nfloat64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n";

/// A message type's `ros2msg` schema: its definition, then each dependency after a separator.
pub fn schema(ros_name: &str) -> Option<String> {
    let join = |main: &str, deps: &[&str]| {
        let mut s = main.to_string();
        for d in deps {
            s.push_str(SEPARATOR);
            s.push_str(d);
        }
        s
    };
    let pose_stamped = "std_msgs/Header header\ngeometry_msgs/Pose pose\n";
    let pose_deps = [HEADER_DEPS, TIME_DEP, POSE_DEPS, POINT_DEP, QUATERNION_DEP];
    Some(match ros_name {
        "std_msgs/msg/String" => "string data\n".to_string(),
        "diagnostic_msgs/msg/DiagnosticStatus" => join(
            "byte OK=0\nbyte WARN=1\nbyte ERROR=2\nbyte STALE=3\nbyte level\nstring name\n\
             string message\nstring hardware_id\nKeyValue[] values\n",
            &["MSG: diagnostic_msgs/KeyValue\nstring key\nstring value\n"],
        ),
        "geometry_msgs/msg/PoseStamped" => join(pose_stamped, &pose_deps),
        "nav_msgs/msg/Path" => {
            let mut deps = vec![
                "MSG: geometry_msgs/PoseStamped\nstd_msgs/Header header\ngeometry_msgs/Pose pose\n",
            ];
            deps.extend(pose_deps);
            join(
                "std_msgs/Header header\ngeometry_msgs/PoseStamped[] poses\n",
                &deps,
            )
        }
        _ => return None,
    })
}

/// How often a recording closes its chunk and flushes the file (see the module docs).
pub const FLUSH_INTERVAL: Duration = Duration::from_secs(1);

enum Sink {
    Jsonl(BufWriter<File>),
    Mcap(Box<mcap::Writer<BufWriter<File>>>),
}

/// A recording being written (see the module docs).
pub struct Recording {
    sink: Sink,
    path: PathBuf,
    /// MCAP channel ids by topic.
    channels: BTreeMap<String, u16>,
    /// Messages written, by topic.
    counts: BTreeMap<String, u64>,
    /// How often the file is made readable up to its last message.
    flush_every: Duration,
    /// When it last was.
    flushed: Instant,
}

/// The JSON lines form of one message.
#[derive(Serialize)]
struct Line<'a, M: Serialize> {
    /// Log time, seconds.
    t: f64,
    topic: &'a str,
    #[serde(rename = "type")]
    ros_type: &'a str,
    message: &'a M,
}

impl Recording {
    /// Creates `path` (replacing a file there), in the format its extension names.
    pub fn create(path: &FsPath) -> Result<Recording, RecordError> {
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        let bad = |reason: String| RecordError::Create {
            path: path.display().to_string(),
            reason,
        };
        if ext != "jsonl" && ext != "mcap" {
            return Err(bad(format!(
                "unknown format `.{ext}`: the file must end in .jsonl (JSON lines) or .mcap (MCAP)"
            )));
        }
        let file = File::create(path).map_err(|e| bad(format!("cannot create it: {e}")))?;
        let w = BufWriter::new(file);
        let sink = if ext == "jsonl" {
            Sink::Jsonl(w)
        } else {
            let opts = mcap::WriteOptions::new()
                .compression(None)
                .profile("ros2")
                .library(concat!("coplan ", env!("CARGO_PKG_VERSION")));
            let m = opts
                .create(w)
                .map_err(|e| bad(format!("cannot start the MCAP file: {e}")))?;
            Sink::Mcap(Box::new(m))
        };
        Ok(Recording {
            sink,
            path: path.to_path_buf(),
            channels: BTreeMap::new(),
            counts: BTreeMap::new(),
            flush_every: FLUSH_INTERVAL,
            flushed: Instant::now(),
        })
    }

    /// The same recording, made readable every `every` instead of every [`FLUSH_INTERVAL`]
    /// (`Duration::ZERO`: after every message).
    pub fn flush_every(mut self, every: Duration) -> Recording {
        self.flush_every = every;
        self
    }

    /// Closes the MCAP chunk being written (its length is then on disk) or empties the JSON
    /// lines buffer, and flushes the file, when the interval has passed.
    fn flush_if_due(&mut self) -> Result<(), RecordError> {
        if self.flushed.elapsed() < self.flush_every {
            return Ok(());
        }
        self.flushed = Instant::now();
        let done = match &mut self.sink {
            Sink::Jsonl(w) => w.flush().map_err(|e| e.to_string()),
            Sink::Mcap(m) => m.flush().map_err(|e| e.to_string()),
        };
        done.map_err(|message| RecordError::Write {
            path: self.path.display().to_string(),
            message,
        })
    }

    /// Writes `msg`, sent or received on `topic` at `t_ns` (nanoseconds since the epoch of the
    /// node's clock).
    pub fn write<M: RosType>(
        &mut self,
        topic: &str,
        t_ns: u64,
        msg: &M,
    ) -> Result<(), RecordError> {
        let ros_name = M::ros2_name();
        let path = &self.path;
        let failed = |what: &dyn std::fmt::Display| RecordError::Write {
            path: path.display().to_string(),
            message: what.to_string(),
        };
        let seq = self.counts.get(topic).copied().unwrap_or(0);
        match &mut self.sink {
            Sink::Jsonl(w) => {
                let line = Line {
                    t: t_ns as f64 * 1e-9,
                    topic,
                    ros_type: ros_name,
                    message: msg,
                };
                let text = serde_json::to_string(&line).map_err(|e| failed(&e))?;
                writeln!(w, "{text}").map_err(|e| failed(&e))?;
            }
            Sink::Mcap(m) => {
                let id = match self.channels.get(topic) {
                    Some(&id) => id,
                    None => {
                        // The channel of `topic`, added with its schema on first use.
                        let text = schema(ros_name)
                            .ok_or_else(|| failed(&format!("no schema for {ros_name}")))?;
                        let id = m
                            .add_schema(ros_name, "ros2msg", text.as_bytes())
                            .and_then(|sid| m.add_channel(sid, topic, "cdr", &BTreeMap::new()))
                            .map_err(|e| failed(&e))?;
                        self.channels.insert(topic.to_string(), id);
                        id
                    }
                };
                // The sample exactly as a carrier sends it.
                let data = crate::cdr::encode(msg)?;
                let header = mcap::records::MessageHeader {
                    channel_id: id,
                    sequence: seq as u32,
                    log_time: t_ns,
                    publish_time: t_ns,
                };
                m.write_to_known_channel(&header, &data)
                    .map_err(|e| failed(&e))?;
            }
        }
        *self.counts.entry(topic.to_string()).or_default() += 1;
        self.flush_if_due()
    }

    /// Messages written so far, by topic.
    pub fn counts(&self) -> &BTreeMap<String, u64> {
        &self.counts
    }

    /// Finishes the file (MCAP's summary and footer) and flushes it.
    pub fn finish(self) -> Result<(), RecordError> {
        let path = self.path.clone();
        let fail = |message: String| RecordError::Write {
            path: path.display().to_string(),
            message,
        };
        match self.sink {
            Sink::Jsonl(mut w) => w.flush().map_err(|e| fail(e.to_string())),
            Sink::Mcap(mut m) => {
                m.finish().map_err(|e| fail(e.to_string()))?;
                Ok(())
            }
        }
    }
}

/// Nanoseconds since the Unix epoch, now.
pub fn now_ns() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as u64)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::msg::{Path, PoseStamped, StringMsg, Time};

    fn sample(dir: &FsPath, name: &str) -> PathBuf {
        let p = dir.join(name);
        let mut r = Recording::create(&p).unwrap();
        let stamp = Time { sec: 5, nanosec: 7 };
        for k in 0..3u64 {
            let pose = PoseStamped::at([k as f64, 2.0], 1.0, 0.0, "map", stamp);
            r.write("/coplan/robot_pose", 1_000 + k, &pose).unwrap();
        }
        let path = Path::through(&[[0.0, 0.0], [1.0, 1.0]], 1.0, "map", stamp);
        r.write("/coplan/path", 2_000, &path).unwrap();
        r.write(
            "/coplan/status",
            3_000,
            &StringMsg {
                data: "{\"event\":\"x\"}".into(),
            },
        )
        .unwrap();
        assert_eq!(r.counts()["/coplan/robot_pose"], 3);
        r.finish().unwrap();
        p
    }

    #[test]
    fn mcap_recordings_read_back_with_channels_schemas_and_cdr_messages() {
        let dir = std::env::temp_dir().join(format!("coplan-record-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = sample(&dir, "r.mcap");
        let bytes = std::fs::read(&p).unwrap();
        let mut by_topic: BTreeMap<String, Vec<mcap::Message>> = BTreeMap::new();
        for m in mcap::MessageStream::new(&bytes).unwrap() {
            let m = m.unwrap();
            by_topic.entry(m.channel.topic.clone()).or_default().push(m);
        }
        assert_eq!(
            by_topic.keys().collect::<Vec<_>>(),
            ["/coplan/path", "/coplan/robot_pose", "/coplan/status"]
        );
        let poses = &by_topic["/coplan/robot_pose"];
        assert_eq!(poses.len(), 3);
        let ch = &poses[0].channel;
        assert_eq!(ch.message_encoding, "cdr");
        let schema = ch.schema.as_ref().unwrap();
        assert_eq!(schema.name, "geometry_msgs/msg/PoseStamped");
        assert_eq!(schema.encoding, "ros2msg");
        let text = String::from_utf8(schema.data.to_vec()).unwrap();
        assert!(text.starts_with("std_msgs/Header header\ngeometry_msgs/Pose pose\n"));
        assert!(text.contains("MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"));
        assert_eq!(poses[1].log_time, 1_001);
        // The payload is the message in CDR behind the little-endian encapsulation header.
        assert_eq!(&poses[1].data[..4], &[0, 1, 0, 0]);
        let (back, _): (PoseStamped, usize) =
            cdr_encoding::from_bytes::<PoseStamped, byteorder::LittleEndian>(&poses[1].data[4..])
                .unwrap();
        assert_eq!(back.xy(), [1.0, 2.0]);
        assert_eq!(back.header.stamp, Time { sec: 5, nanosec: 7 });
        let path_schema = by_topic["/coplan/path"][0].channel.schema.as_ref().unwrap();
        assert_eq!(path_schema.name, "nav_msgs/msg/Path");
        // The summary counts what was written, per channel.
        let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
        let stats = summary.stats.unwrap();
        assert_eq!(stats.message_count, 5);
        assert_eq!(stats.channel_count, 3);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn jsonl_recordings_hold_one_message_a_line_and_bad_extensions_are_named() {
        let dir = std::env::temp_dir().join(format!("coplan-record-j-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = sample(&dir, "r.jsonl");
        let text = std::fs::read_to_string(&p).unwrap();
        let lines: Vec<serde_json::Value> = text
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        assert_eq!(lines.len(), 5);
        assert_eq!(lines[0]["topic"], "/coplan/robot_pose");
        assert_eq!(lines[0]["type"], "geometry_msgs/msg/PoseStamped");
        assert_eq!(lines[4]["message"]["data"], "{\"event\":\"x\"}");
        let e = Recording::create(&dir.join("r.bag"))
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains(".bag") && e.contains(".mcap"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }

    /// A recorder that never finishes (killed): every message written before its last flush
    /// decodes with a linear reader; only the summary and footer are missing.
    #[test]
    fn an_unfinished_mcap_recording_decodes_up_to_its_last_flush() {
        let dir = std::env::temp_dir().join(format!("coplan-record-k-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("killed.mcap");
        let mut r = Recording::create(&p).unwrap().flush_every(Duration::ZERO);
        let stamp = Time { sec: 1, nanosec: 0 };
        for k in 0..20u64 {
            let pose = PoseStamped::at([k as f64, 0.0], 1.0, 0.0, "map", stamp);
            r.write("/coplan/robot_pose", 1_000 + k, &pose).unwrap();
        }
        // Neither `finish` nor the buffer's drop runs, as under SIGKILL.
        std::mem::forget(r);
        let bytes = std::fs::read(&p).unwrap();
        assert!(
            mcap::Summary::read(&bytes).is_err() || mcap::Summary::read(&bytes).unwrap().is_none()
        );
        let decoded: Vec<u64> = mcap::MessageStream::new(&bytes)
            .unwrap()
            .map_while(Result::ok)
            .map(|m| m.log_time)
            .collect();
        assert_eq!(decoded, (1_000..1_020).collect::<Vec<u64>>());
        std::fs::remove_dir_all(&dir).ok();
    }
}
