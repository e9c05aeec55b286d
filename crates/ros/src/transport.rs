//! One DDS participant per coplan process, and typed publishers and subscriptions created from
//! the topic table in [`RosConfig`], so every node of the bridge names topics, types and QoS the
//! same way: DDS topic `rt/<name>` of type `<pkg>::msg::dds_::<Type>_`, CDR little-endian —
//! what rmw_fastrtps and rmw_cyclonedds put on the wire.
//!
//! Names and type names come from ros2-client ([`Name`], `MessageTypeName`); the endpoints are
//! made on the RustDDS participant directly rather than through a `ros2_client::Node`. The
//! reason was discovery time: RustDDS 0.11.8 delivered the endpoint announcements (SEDP) of a
//! participant that started before its peer at about one per second, in creation order, and a
//! `Node` creates fourteen endpoints of its own (parameter services, `ros_discovery_info`)
//! before ours, so a late peer waited about 13 s for the first pose. Without them, and with
//! each node creating the endpoints its peers need most first, the loop is connected in one
//! to three seconds. The node joins the ROS graph itself ([`Ros::join_graph`]), so `ros2 node
//! list` shows it. The node's own parameter services ([`crate::param_server`]) are made last,
//! after the graph topics: a `ros2 param` client can wait for them, the control loop cannot.
//! On RustDDS 0.11.8 the parameter services are on a participant of their own: 0.11.8 can hang
//! for good in `create_datawriter` once a participant has more than 10 writers waiting for its
//! event loop while a peer appears (docs/ros2.md, "Which RustDDS, and why").
//!
//! QoS a ROS user expects: a DDS reader matches only writers whose durability is at least the
//! one it asks for, so a transient-local reader refuses rclpy's default (volatile) publishers,
//! and a volatile one never receives what a transient-local publisher latched before it joined.
//! A reliable input therefore gets a *companion* reader with the other durability, and the
//! samples of the two are merged, each writer's samples once and in order (by sequence number).
//! The exception is `answer`: a latched answer was said to an earlier question, and must never be
//! read as the answer to the next one. Companions are created last, in [`Ros::join_graph`], so
//! they do not delay the announcement of the endpoints the loop needs first. Incompatible-QoS reports of either side are kept for the
//! node's status topic, except the companion pair's expected durability mismatch.
//! Every sample carries its source timestamp (the wall clock at publication).
//!
//! Two carriers move the bytes ([`Carrier`]): RustDDS, and Cyclone DDS's C library
//! ([`crate::cyclone`]) where RustDDS cannot connect — `ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`
//! or `OFF`, `ROS_LOCALHOST_ONLY=1`, or a host whose only interface is `lo` (RustDDS drops
//! loopback by design). Topic names, type names, QoS, the CDR layouts, the companion readers
//! and the node graph are the same on both.

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::rc::Rc;

use coplan_record::cdr;
use ros2_client::{Name, NodeName};
use rustdds::no_key::{DataWriter, SimpleDataReader};
use rustdds::qos::QosPolicyId;
use rustdds::RTPSEntity;
use rustdds::{
    CDRDeserializerAdapter, DataReaderStatus, DataWriterStatus, DomainParticipant,
    DomainParticipantBuilder, RepresentationIdentifier, SequenceNumber, StatusEvented, Timestamp,
    TopicKind, GUID,
};
use serde::de::DeserializeOwned;

use crate::config::{Durability, Reliability, RosConfig, TopicKey, TopicQos};
use crate::cyclone;
use crate::msg::{Gid, Log, NodeEntitiesInfo, ParticipantEntitiesInfo, RosType, Time};
use crate::RosError;

/// A DDS participant on the configured domain, holding one ROS node.
pub struct Ros {
    carrier: Dds,
    config: RosConfig,
    /// The node's namespace and name, as the ROS graph shows them.
    node: (String, String),
    /// Its logger on `/rosout`: the full name with dots (`coplan.planner`).
    logger: String,
    /// Every reader and writer made, for the node graph.
    readers: Vec<[u8; 16]>,
    writers: Vec<[u8; 16]>,
    rosout: Option<Pub<Log>>,
    discovery: Option<Pub<ParticipantEntitiesInfo>>,
    /// Companion readers still to create (see the module notes), in subscription order.
    companions: Vec<Companion>,
}

impl Drop for Ros {
    fn drop(&mut self) {
        self.leave();
    }
}

/// How long [`Ros::leave`] waits for the peers to acknowledge that the node is gone.
pub const LEAVE_WAIT: std::time::Duration = std::time::Duration::from_millis(300);

/// Creates one companion reader and hands it to its subscription; returns its GUID.
type Companion = Box<dyn FnOnce(&Dds) -> Result<[u8; 16], RosError>>;

/// Which DDS implementation carries the bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Carrier {
    /// RustDDS (pure Rust; needs a non-loopback interface).
    RustDds,
    /// Cyclone DDS's C library, loaded at run time, on `lo` only; `peers`: localhost is a
    /// discovery peer (`false`: discovery off, as ROS's `OFF`).
    CycloneLocalhost {
        /// Whether localhost participants are discovered.
        peers: bool,
    },
    /// Cyclone DDS with its own configuration: its defaults (multicast on the default
    /// interface) or the file `CYCLONEDDS_URI` names.
    Cyclone,
}

impl Carrier {
    /// The carrier ROS's environment asks for: `COPLAN_DDS` (`rustdds`, `cyclone`) first, then
    /// `ROS_AUTOMATIC_DISCOVERY_RANGE` (`LOCALHOST`, `OFF`; `SUBNET` and `SYSTEM_DEFAULT` are
    /// the default) and the older `ROS_LOCALHOST_ONLY=1`; by default RustDDS, unless the host
    /// has no interface but `lo` up (then Cyclone on `lo`, the only thing that can connect).
    pub fn from_env(var: impl Fn(&str) -> Option<String>) -> Result<Carrier, RosError> {
        let range = var("ROS_AUTOMATIC_DISCOVERY_RANGE").map(|v| v.trim().to_uppercase());
        let localhost = match range.as_deref() {
            Some("LOCALHOST") => Some(true),
            Some("OFF") => Some(false),
            Some("SUBNET") | Some("SYSTEM_DEFAULT") | Some("") | None => {
                (var("ROS_LOCALHOST_ONLY").as_deref() == Some("1")).then_some(true)
            }
            Some(other) => {
                return Err(RosError::Config {
                    field: "ROS_AUTOMATIC_DISCOVERY_RANGE".into(),
                    reason: format!("`{other}`: expected SUBNET, LOCALHOST, OFF or SYSTEM_DEFAULT"),
                })
            }
        };
        match var("COPLAN_DDS").as_deref().map(str::trim) {
            Some("cyclone") => Ok(match localhost {
                Some(peers) => Carrier::CycloneLocalhost { peers },
                None => Carrier::Cyclone,
            }),
            Some("rustdds") => match localhost {
                Some(_) => Err(RosError::Config {
                    field: "COPLAN_DDS".into(),
                    reason: "rustdds cannot use loopback (ROS_AUTOMATIC_DISCOVERY_RANGE / \
                             ROS_LOCALHOST_ONLY ask for it): use cyclone"
                        .into(),
                }),
                None => Ok(Carrier::RustDds),
            },
            Some("") | None => Ok(match localhost {
                Some(peers) => Carrier::CycloneLocalhost { peers },
                None if cyclone::only_loopback_up() => Carrier::CycloneLocalhost { peers: true },
                None => Carrier::RustDds,
            }),
            Some(other) => Err(RosError::Config {
                field: "COPLAN_DDS".into(),
                reason: format!("`{other}`: expected rustdds or cyclone"),
            }),
        }
    }

    /// Its name in status events and errors.
    pub fn name(self) -> &'static str {
        match self {
            Carrier::RustDds => "rustdds",
            Carrier::CycloneLocalhost { .. } | Carrier::Cyclone => "cyclone",
        }
    }
}

/// The participant of one carrier, with what it needs to make endpoints.
pub(crate) enum Dds {
    RustDds {
        participant: DomainParticipant,
        publisher: rustdds::Publisher,
        subscriber: rustdds::Subscriber,
        /// Each topic is created once; its readers and writers share it.
        topics: RefCell<BTreeMap<String, rustdds::Topic>>,
    },
    Cyclone(cyclone::Participant),
}

impl Dds {
    /// The RustDDS topic `dds_name` of `M`, created on first use with `qos`.
    pub(crate) fn rustdds_topic<M: RosType>(
        participant: &DomainParticipant,
        topics: &RefCell<BTreeMap<String, rustdds::Topic>>,
        dds_name: &str,
        ros_name: &str,
        qos: &rustdds::QosPolicies,
    ) -> Result<rustdds::Topic, RosError> {
        if let Some(t) = topics.borrow().get(dds_name) {
            return Ok(t.clone());
        }
        let t = participant
            .create_topic(
                dds_name.to_string(),
                M::dds_type_name(),
                qos,
                TopicKind::NoKey,
            )
            .map_err(|e| RosError::dds(format!("creating topic {ros_name}"), e))?;
        topics.borrow_mut().insert(dds_name.to_string(), t.clone());
        Ok(t)
    }
}

/// A topic's QoS for Cyclone.
pub(crate) fn cyclone_qos(t: &TopicQos, lifespan_ns: Option<i64>) -> cyclone::Qos {
    cyclone::Qos {
        reliable: t.reliability == Reliability::Reliable,
        transient_local: t.durability == Durability::TransientLocal,
        depth: t.depth,
        lifespan_ns,
    }
}

/// A topic's QoS as a status event describes it.
fn describe(t: &TopicQos) -> String {
    format!(
        "reliability {:?}, durability {:?}",
        t.reliability, t.durability
    )
}

/// RustDDS's writers encode with the one encoder, [`cdr::body`]: RustDDS writes the
/// encapsulation header itself and pads the DATA submessage to 4 bytes, so both carriers send
/// the same message bytes (Cyclone's take [`cdr::encode`], padding included).
pub(crate) struct CdrAdapter<M>(std::marker::PhantomData<M>);

impl<M: RosType> rustdds::no_key::SerializerAdapter<M> for CdrAdapter<M> {
    type Error = coplan_record::RecordError;

    fn output_encoding() -> RepresentationIdentifier {
        RepresentationIdentifier::CDR_LE
    }

    fn to_bytes(value: &M) -> Result<bytes::Bytes, Self::Error> {
        cdr::body(value).map(bytes::Bytes::from)
    }
}

/// A RustDDS participant on `config`'s domain, with its publisher and subscriber.
fn rustdds_participant(config: &RosConfig, joining: &str) -> Result<Dds, RosError> {
    let participant = DomainParticipantBuilder::new(config.domain)
        .build()
        .map_err(|e| RosError::dds(joining.to_string(), e))?;
    let qos = rustdds::QosPolicyBuilder::new().build();
    let publisher = participant
        .create_publisher(&qos)
        .map_err(|e| RosError::dds("creating the DDS publisher", e))?;
    let subscriber = participant
        .create_subscriber(&qos)
        .map_err(|e| RosError::dds("creating the DDS subscriber", e))?;
    Ok(Dds::RustDds {
        participant,
        publisher,
        subscriber,
        topics: RefCell::new(BTreeMap::new()),
    })
}

pub(crate) fn now_ns() -> i64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| i64::try_from(d.as_nanos()).unwrap_or(i64::MAX))
}

/// A publisher or subscription whose QoS a peer's does not match: which topic, which policy,
/// and the two sides' settings, for the node's status topic (event `qos_incompatible`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct QosMismatch {
    /// The ROS topic name.
    pub topic: String,
    /// `"requested"` (our reader asks for more than a publisher offers) or `"offered"` (a
    /// subscriber asks for more than our writer offers).
    pub side: &'static str,
    /// The policy that failed, e.g. `Durability`, `Reliability`.
    pub policy: String,
    /// Our QoS, in DDS terms.
    pub ours: String,
    /// The peer's QoS.
    pub theirs: String,
}

/// A typed publisher.
pub struct Pub<M: RosType> {
    writer: Writer<M>,
    topic: String,
    /// Our QoS, as status events describe it.
    ours: String,
}

enum Writer<M: RosType> {
    RustDds(Box<DataWriter<M, CdrAdapter<M>>>),
    Cyclone(cyclone::Writer),
}

impl<M: RosType> Pub<M> {
    /// Publishes one message, stamped with the wall clock as its source timestamp.
    pub fn publish(&self, m: M) -> Result<(), String> {
        match &self.writer {
            Writer::RustDds(w) => w
                .write(m, Some(Timestamp::now()))
                .map_err(|e| e.to_string()),
            Writer::Cyclone(w) => {
                let b = cdr::encode(&m).map_err(|e| e.to_string())?;
                w.write(&b, now_ns()).map_err(|e| e.to_string())
            }
        }
    }

    /// Waits up to `timeout` until every matched reliable subscriber has acknowledged what was
    /// published: whether they all did.
    pub fn wait_for_acks(&self, timeout: std::time::Duration) -> bool {
        match &self.writer {
            Writer::RustDds(w) => w.wait_for_acknowledgments(timeout).unwrap_or(false),
            Writer::Cyclone(w) => {
                w.wait_for_acks(i64::try_from(timeout.as_nanos()).unwrap_or(i64::MAX))
            }
        }
    }

    /// Subscribers that asked for more than this publisher offers, since the last call.
    pub fn mismatches(&self) -> Vec<QosMismatch> {
        let mut out = Vec::new();
        let writer = match &self.writer {
            Writer::RustDds(w) => w,
            Writer::Cyclone(w) => {
                out.extend(w.incompatible().map(|policy| {
                    QosMismatch::reported(&self.topic, "offered", policy, &self.ours)
                }));
                return out;
            }
        };
        while let Some(st) = writer.try_recv_status() {
            if let DataWriterStatus::OfferedIncompatibleQos {
                last_policy_id,
                requested_qos,
                offered_qos,
                ..
            } = st
            {
                out.push(QosMismatch::new(
                    &self.topic,
                    "offered",
                    last_policy_id,
                    &offered_qos,
                    &requested_qos,
                ));
            }
        }
        out
    }
}

/// Our publishers and subscriptions, whose QoS a peer may fail to match: the node checks them
/// all the same way (`endpoints.iter().flat_map(|e| e.mismatches())`).
pub trait QosCheck {
    /// The mismatches found since the last call.
    fn mismatches(&self) -> Vec<QosMismatch>;
}

impl<M: RosType> QosCheck for Pub<M> {
    fn mismatches(&self) -> Vec<QosMismatch> {
        Pub::mismatches(self)
    }
}

impl<M: DeserializeOwned + 'static> QosCheck for Sub<M> {
    fn mismatches(&self) -> Vec<QosMismatch> {
        Sub::mismatches(self)
    }
}

impl QosMismatch {
    /// A mismatch as Cyclone reports it: the policy, not the peer's QoS.
    fn reported(topic: &str, side: &'static str, policy: String, ours: &str) -> QosMismatch {
        QosMismatch {
            topic: topic.to_string(),
            side,
            policy,
            ours: ours.to_string(),
            theirs: "not reported by Cyclone DDS".into(),
        }
    }

    /// A mismatch on `topic` of `policy`, between our QoS and the peer's, each described by the
    /// two policies a ROS user chooses (reliability and durability).
    fn new(
        topic: &str,
        side: &'static str,
        policy: QosPolicyId,
        ours: &rustdds::QosPolicies,
        theirs: &rustdds::QosPolicies,
    ) -> QosMismatch {
        let describe = |q: &rustdds::QosPolicies| {
            format!(
                "reliability {:?}, durability {:?}",
                q.reliability(),
                q.durability()
            )
        };
        QosMismatch {
            topic: topic.to_string(),
            side,
            policy: format!("{policy:?}"),
            ours: describe(ours),
            theirs: describe(theirs),
        }
    }
}

/// One reader of a subscription, on either carrier.
enum Reader<M: DeserializeOwned + 'static> {
    RustDds(Box<SimpleDataReader<M, CDRDeserializerAdapter<M>>>),
    /// With the registration its data-available callback wakes.
    Cyclone(cyclone::Reader, mio::Registration),
}

/// A typed subscription: the reader its topic's QoS asks for and, for a reliable input, a
/// companion with the other durability (see the module notes).
pub struct Sub<M: DeserializeOwned + 'static> {
    /// Shared with the pending companion's constructor, which adds it in [`Ros::join_graph`].
    readers: Rc<RefCell<Vec<Reader<M>>>>,
    /// With a companion: the newest sequence number taken from each writer, so a sample both
    /// readers received is delivered once, and a latched sample older than one already
    /// delivered is not delivered after it.
    newest: RefCell<BTreeMap<GUID, SequenceNumber>>,
    /// The same on Cyclone, which numbers neither: the newest source timestamp per writer.
    newest_stamp: RefCell<BTreeMap<u64, i64>>,
    /// Samples that did not decode since [`Sub::take_dropped`], and the last one's reason.
    dropped: RefCell<(u64, String)>,
    topic: String,
    /// Our QoS, as status events describe it.
    ours: String,
}

impl<M: DeserializeOwned + 'static> Sub<M> {
    /// Counts a sample that did not decode.
    fn drop_sample(&self, why: String) {
        let mut d = self.dropped.borrow_mut();
        d.0 += 1;
        d.1 = why;
    }

    /// The number of samples dropped undecoded since the last call, with the last reason, if
    /// any were: for the node to report at its rate limit (a flood of malformed samples must
    /// not flood its stderr or status topic).
    pub fn take_dropped(&self) -> Option<(u64, String)> {
        let (n, why) = std::mem::take(&mut *self.dropped.borrow_mut());
        (n > 0).then_some((n, why))
    }

    /// The ROS topic name.
    pub fn topic(&self) -> &str {
        &self.topic
    }

    /// Takes every waiting sample, counting samples that failed to decode
    /// ([`Sub::take_dropped`]) rather than stopping the node: a malformed message from one
    /// peer must not take the planner down.
    pub fn drain(&self) -> Vec<M> {
        let mut out = Vec::new();
        let mut newest = self.newest.borrow_mut();
        let readers = self.readers.borrow();
        let merge = readers.len() > 1;
        for reader in readers.iter() {
            let reader = match reader {
                Reader::RustDds(r) => r,
                Reader::Cyclone(r, _) => {
                    let mut stamps = self.newest_stamp.borrow_mut();
                    for s in r.take(10_000) {
                        if merge {
                            let last = stamps.entry(s.writer).or_insert(i64::MIN);
                            if s.stamp_ns <= *last {
                                continue;
                            }
                            *last = s.stamp_ns;
                        }
                        if s.len > cdr::MAX_SAMPLE {
                            self.drop_sample(format!(
                                "{} bytes: more than the {} a sample may have \
                                 (coplan_record::cdr::MAX_SAMPLE)",
                                s.len,
                                cdr::MAX_SAMPLE
                            ));
                            continue;
                        }
                        match cdr::decode::<M>(&s.cdr) {
                            Ok(m) => out.push(m),
                            Err(e) => self.drop_sample(e.to_string()),
                        }
                    }
                    continue;
                }
            };
            reader.drain_read_notifications();
            // Bounded, so a peer flooding us cannot starve the rest of the loop.
            for _ in 0..10_000 {
                match reader.try_take_one() {
                    Ok(Some(s)) => {
                        if merge {
                            let last = newest
                                .entry(s.writer_guid)
                                .or_insert(SequenceNumber::zero());
                            if s.sequence_number <= *last {
                                continue;
                            }
                            *last = s.sequence_number;
                        }
                        out.push(s.into_value());
                    }
                    Ok(None) => break,
                    Err(e) => self.drop_sample(format!("{e:?}")),
                }
            }
        }
        out
    }

    /// Registers the readers with a poller, edge-triggered, under one token (after
    /// [`Ros::join_graph`], so the companion is among them).
    pub fn register(&self, poll: &mio::Poll, token: mio::Token) -> Result<(), RosError> {
        for r in self.readers.borrow().iter() {
            let done = match r {
                Reader::RustDds(r) => {
                    poll.register(&**r, token, mio::Ready::readable(), mio::PollOpt::edge())
                }
                Reader::Cyclone(_, reg) => {
                    poll.register(reg, token, mio::Ready::readable(), mio::PollOpt::edge())
                }
            };
            done.map_err(|e| RosError::dds(format!("registering {}", self.topic), e))?;
        }
        Ok(())
    }

    /// Publishers whose QoS this subscription cannot match, since the last call. The companion
    /// pair's own durability mismatch is not one: the other reader takes that publisher.
    pub fn mismatches(&self) -> Vec<QosMismatch> {
        let mut out = Vec::new();
        let readers = self.readers.borrow();
        let pair = readers.len() > 1;
        for reader in readers.iter() {
            let reader = match reader {
                Reader::RustDds(r) => r,
                Reader::Cyclone(r, _) => {
                    if let Some(policy) = r.incompatible() {
                        if !(pair && policy == "Durability") {
                            out.push(QosMismatch::reported(
                                &self.topic,
                                "requested",
                                policy,
                                &self.ours,
                            ));
                        }
                    }
                    continue;
                }
            };
            while let Some(st) = reader.try_recv_status() {
                if let DataReaderStatus::RequestedIncompatibleQos {
                    last_policy_id,
                    requested_qos,
                    offered_qos,
                    ..
                } = st
                {
                    if pair && last_policy_id == QosPolicyId::Durability {
                        continue;
                    }
                    out.push(QosMismatch::new(
                        &self.topic,
                        "requested",
                        last_policy_id,
                        &requested_qos,
                        &offered_qos,
                    ));
                }
            }
        }
        out
    }
}

impl Ros {
    /// Joins the domain on the carrier ROS's environment asks for ([`Carrier::from_env`]).
    /// `name` is the node's name (`/coplan/<name>` unless the config renames it or moves it to
    /// another namespace).
    pub fn new(config: &RosConfig, name: &str) -> Result<Ros, RosError> {
        let carrier = Carrier::from_env(|k| std::env::var(k).ok())?;
        Ros::with_carrier(config, name, carrier)
    }

    /// Joins the domain on `carrier`.
    pub fn with_carrier(config: &RosConfig, name: &str, carrier: Carrier) -> Result<Ros, RosError> {
        config.validate()?;
        let (ns, name) = config.node(name);
        NodeName::new(&ns, &name).map_err(|e| RosError::Config {
            field: "node name".into(),
            reason: format!("`{name}`: {e:?}"),
        })?;
        let joining = format!("joining domain {} on {}", config.domain, carrier.name());
        let dds = match carrier {
            Carrier::RustDds => rustdds_participant(config, &joining)?,
            Carrier::CycloneLocalhost { peers } => Dds::Cyclone(
                cyclone::Participant::new(
                    u32::from(config.domain),
                    Some(&cyclone::localhost_config(peers)),
                )
                .map_err(|e| RosError::dds(joining.clone(), e))?,
            ),
            Carrier::Cyclone => Dds::Cyclone(
                cyclone::Participant::new(u32::from(config.domain), None)
                    .map_err(|e| RosError::dds(joining.clone(), e))?,
            ),
        };
        Ok(Ros {
            carrier: dds,
            config: config.clone(),
            logger: format!("{}.{name}", ns.trim_matches('/'))
                .trim_start_matches('.')
                .replace('/', "."),
            node: (ns, name),
            readers: Vec::new(),
            writers: Vec::new(),
            rosout: None,
            discovery: None,
            companions: Vec::new(),
        })
    }

    /// On RustDDS, a second participant for more endpoints of this node, with the node's names
    /// but outside the graph (it announces nothing; the node lists its endpoints, see
    /// [`Ros::adopt_endpoints`]). RustDDS 0.11.8 can hang for good in `create_datawriter` when
    /// more than 10 writers of one participant wait for its event loop while a peer appears, and
    /// a node with its parameter services has 16: the services go here. None on Cyclone.
    pub(crate) fn side_participant(&self) -> Result<Option<Ros>, RosError> {
        if !matches!(self.carrier, Dds::RustDds { .. }) {
            return Ok(None);
        }
        let joining = format!(
            "joining domain {} on rustdds (services)",
            self.config.domain
        );
        Ok(Some(Ros {
            carrier: rustdds_participant(&self.config, &joining)?,
            config: self.config.clone(),
            node: self.node.clone(),
            logger: self.logger.clone(),
            readers: Vec::new(),
            writers: Vec::new(),
            rosout: None,
            discovery: None,
            companions: Vec::new(),
        }))
    }

    /// Lists `side`'s readers and writers as this node's, for its graph announcement: ROS's
    /// graph finds a node's endpoints by their GUIDs, whichever participant holds them.
    pub(crate) fn adopt_endpoints(&mut self, side: &Ros) {
        self.readers.extend_from_slice(&side.readers);
        self.writers.extend_from_slice(&side.writers);
    }

    /// Which carrier this node is on.
    pub fn carrier_name(&self) -> &'static str {
        match self.carrier {
            Dds::RustDds { .. } => "rustdds",
            Dds::Cyclone(_) => "cyclone",
        }
    }

    /// Joins the ROS graph: creates `/rosout` and `ros_discovery_info` and announces this node
    /// with every reader and writer made so far, so `ros2 node list` and rclpy's
    /// `get_node_names()` show it and `ros2 topic info -v` names it. Call it once the node's own
    /// endpoints exist: they are then announced to peers (SEDP) before these two.
    pub fn join_graph(&mut self) -> Result<(), RosError> {
        self.join_graph_unannounced()?;
        self.announce()
    }

    /// [`Ros::join_graph`] but for the announcement, which the caller makes once the node's
    /// last endpoints exist ([`Ros::announce`]; the nodes' parameter services come after the
    /// graph topics). So `ros_discovery_info`, transient-local with depth 1, carries one sample
    /// from the start rather than one that the next replaces within milliseconds, while a peer
    /// may be asking for it.
    pub fn join_graph_unannounced(&mut self) -> Result<(), RosError> {
        for make in std::mem::take(&mut self.companions) {
            let guid = make(&self.carrier)?;
            self.readers.push(guid);
        }
        // Both reliable and transient-local, as the topic table's latched topics.
        let latched = |name: &str, depth: i32| TopicQos {
            name: name.to_string(),
            reliability: Reliability::Reliable,
            durability: Durability::TransientLocal,
            depth,
        };
        if self.rosout.is_none() {
            // rcl's `/rosout` QoS: reliable, transient-local, depth 1000, 10 s lifespan.
            self.rosout =
                Some(self.writer("rt/rosout", &latched("/rosout", 1000), Some(10_000_000_000))?);
        }
        if self.discovery.is_none() {
            // rmw_dds_common's QoS: reliable, transient-local, depth 1.
            self.discovery = Some(self.writer(
                "ros_discovery_info",
                &latched("ros_discovery_info", 1),
                None,
            )?);
        }
        Ok(())
    }

    /// Announces this node on `ros_discovery_info` with every reader and writer made so far.
    pub fn announce(&self) -> Result<(), RosError> {
        let gid = |g: &[u8; 16]| Gid { data: *g };
        let participant = self.participant_guid();
        let info = ParticipantEntitiesInfo {
            gid: gid(&participant),
            node_entities_info_seq: vec![NodeEntitiesInfo {
                node_namespace: self.node.0.clone(),
                node_name: self.node.1.clone(),
                reader_gid_seq: self.readers.iter().map(gid).collect(),
                writer_gid_seq: self.writers.iter().map(gid).collect(),
            }],
        };
        if let Some(d) = &self.discovery {
            d.publish(info)
                .map_err(|e| RosError::dds("announcing the node on ros_discovery_info", e))?;
        }
        Ok(())
    }

    /// Leaves the ROS graph as rmw does when a node is destroyed: announces on
    /// `ros_discovery_info` that this participant holds no node any more, and waits (up to
    /// [`LEAVE_WAIT`]) until the peers have it, so their node lists drop this node at once
    /// rather than when the participant's lease runs out. Then the participant is deleted with
    /// its endpoints (when `Ros` is dropped, which calls this).
    pub fn leave(&mut self) {
        let Some(d) = self.discovery.take() else {
            return;
        };
        let info = ParticipantEntitiesInfo {
            gid: Gid {
                data: self.participant_guid(),
            },
            node_entities_info_seq: Vec::new(),
        };
        if d.publish(info).is_ok() {
            d.wait_for_acks(LEAVE_WAIT);
        }
    }

    /// The carrier's participant, for the endpoints other modules make ([`crate::service`]).
    pub(crate) fn dds(&self) -> &Dds {
        &self.carrier
    }

    /// Counts a reader and a writer made outside this module in the node graph.
    pub(crate) fn add_endpoints(&mut self, reader: [u8; 16], writer: [u8; 16]) {
        self.readers.push(reader);
        self.writers.push(writer);
    }

    /// The node's full name (`/coplan/planner`).
    pub fn full_name(&self) -> String {
        format!("{}/{}", self.node.0.trim_end_matches('/'), self.node.1)
    }

    /// A publisher on DDS topic `dds_name` outside the topic table (a ROS graph topic such as
    /// `/parameter_events`), with `t`'s QoS.
    pub fn graph_publisher<M: RosType>(
        &mut self,
        dds_name: &str,
        t: &TopicQos,
    ) -> Result<Pub<M>, RosError> {
        self.writer(dds_name, t, None)
    }

    /// The participant's GUID.
    fn participant_guid(&self) -> [u8; 16] {
        match &self.carrier {
            Dds::RustDds { participant, .. } => participant.guid().to_bytes(),
            Dds::Cyclone(p) => p.guid(),
        }
    }

    /// Says `msg` on `/rosout` at `level` ([`Log::INFO`] …), once [`Ros::join_graph`] ran.
    pub fn log(&self, level: u8, msg: &str) {
        if let Some(r) = &self.rosout {
            let m = Log {
                stamp: Time::now(),
                level,
                name: self.logger.clone(),
                msg: msg.to_string(),
                ..Log::default()
            };
            if let Err(e) = r.publish(m) {
                eprintln!("coplan ros: /rosout: {e}");
            }
        }
    }

    /// A writer on DDS topic `dds_name` with `t`'s QoS (and a lifespan): the topic table's, or
    /// one outside it (the ROS graph's own topics).
    fn writer<M: RosType>(
        &mut self,
        dds_name: &str,
        t: &TopicQos,
        lifespan_ns: Option<i64>,
    ) -> Result<Pub<M>, RosError> {
        let ros_name = t.name.clone();
        let writer = match &self.carrier {
            Dds::RustDds {
                participant,
                publisher,
                topics,
                ..
            } => {
                let mut qos = t.qos();
                if let Some(ns) = lifespan_ns {
                    let lifespan = rustdds::QosPolicyBuilder::new()
                        .lifespan(rustdds::policy::Lifespan {
                            duration: rustdds::Duration::from_nanos(ns),
                        })
                        .build();
                    qos = qos.modify_by(&lifespan);
                }
                let topic =
                    Dds::rustdds_topic::<M>(participant, topics, dds_name, &ros_name, &qos)?;
                let w = publisher
                    .create_datawriter_no_key::<M, CdrAdapter<M>>(&topic, Some(qos))
                    .map_err(|e| RosError::dds(format!("creating a publisher on {ros_name}"), e))?;
                self.writers.push(w.guid().to_bytes());
                Writer::RustDds(Box::new(w))
            }
            Dds::Cyclone(p) => {
                let w = p
                    .writer(dds_name, &M::dds_type_name(), cyclone_qos(t, lifespan_ns))
                    .map_err(|e| RosError::dds(format!("creating a publisher on {ros_name}"), e))?;
                self.writers.push(w.guid());
                Writer::Cyclone(w)
            }
        };
        Ok(Pub {
            writer,
            topic: ros_name,
            ours: describe(t),
        })
    }

    /// The DDS name of topic `key`.
    fn dds_name(&self, key: TopicKey) -> Result<String, RosError> {
        Self::dds_name_of(self.config.topic(key))
    }

    /// The DDS name of topic `t`.
    fn dds_name_of(t: &TopicQos) -> Result<String, RosError> {
        let name: Name = t.ros_name()?;
        // Absolute names map to `rt/…` whatever the node is called.
        let node = NodeName::new("/", "coplan").map_err(|e| RosError::dds("naming", e))?;
        Ok(name.to_dds_name("rt", &node, ""))
    }

    /// A publisher on topic `key`.
    pub fn publisher<M: RosType>(&mut self, key: TopicKey) -> Result<Pub<M>, RosError> {
        let dds_name = self.dds_name(key)?;
        let t = self.config.topic(key).clone();
        self.writer(&dds_name, &t, None)
    }

    /// A publisher on topic `t`, outside the table (a team agent's: `RosConfig::agent_topic`).
    pub fn publisher_on<M: RosType>(&mut self, t: &TopicQos) -> Result<Pub<M>, RosError> {
        let dds_name = Self::dds_name_of(t)?;
        self.writer(&dds_name, t, None)
    }

    /// A subscription to topic `key`.
    pub fn subscription<M: RosType + 'static>(
        &mut self,
        key: TopicKey,
    ) -> Result<Sub<M>, RosError> {
        self.subscription_keeping::<M>(key, 1)
    }

    /// A subscription to topic `key` whose readers keep at least `depth` samples (a reader's
    /// history is its own: a deeper one matches the same writers), so samples a busy host
    /// delivers in a burst between two takes are not overwritten.
    pub fn subscription_keeping<M: RosType + 'static>(
        &mut self,
        key: TopicKey,
        depth: i32,
    ) -> Result<Sub<M>, RosError> {
        let t = self.config.topic(key).clone();
        self.subscription_on(key, t, depth)
    }

    /// A subscription to topic `t`, read as topic `key`'s are (its kind: a stream, or reliable
    /// with a companion reader), keeping at least `depth` samples: a team agent's topic
    /// (`RosConfig::agent_topic`), or `key`'s own.
    pub fn subscription_on<M: RosType + 'static>(
        &mut self,
        key: TopicKey,
        mut t: TopicQos,
        depth: i32,
    ) -> Result<Sub<M>, RosError> {
        let dds_name = Self::dds_name_of(&t)?;
        t.depth = t.depth.max(depth);
        if key.is_stream() {
            // Publishers of either reliability match a best-effort reader (REP 2003).
            t.reliability = Reliability::BestEffort;
        }
        let name = t.name.clone();
        let (reader, guid) = make_reader::<M>(&self.carrier, &dds_name, &t)?;
        self.readers.push(guid);
        let readers = Rc::new(RefCell::new(vec![reader]));
        if t.reliability == Reliability::Reliable && key != TopicKey::Answer {
            let mut companion = t.clone();
            companion.durability = match companion.durability {
                Durability::Volatile => Durability::TransientLocal,
                Durability::TransientLocal => Durability::Volatile,
            };
            let into = Rc::clone(&readers);
            self.companions.push(Box::new(move |dds: &Dds| {
                let (r, guid) = make_reader::<M>(dds, &dds_name, &companion)?;
                into.borrow_mut().push(r);
                Ok(guid)
            }));
        }
        Ok(Sub {
            readers,
            newest: RefCell::new(BTreeMap::new()),
            newest_stamp: RefCell::new(BTreeMap::new()),
            dropped: RefCell::new((0, String::new())),
            topic: name,
            ours: describe(&t),
        })
    }
}

/// A reader on DDS topic `dds_name` with `t`'s QoS, and its GUID.
fn make_reader<M: RosType + 'static>(
    dds: &Dds,
    dds_name: &str,
    t: &TopicQos,
) -> Result<(Reader<M>, [u8; 16]), RosError> {
    let subscribing = || format!("subscribing to {}", t.name);
    match dds {
        Dds::RustDds {
            participant,
            subscriber,
            topics,
            ..
        } => {
            let topic = Dds::rustdds_topic::<M>(participant, topics, dds_name, &t.name, &t.qos())?;
            let r = subscriber
                .create_simple_datareader_no_key::<M, CDRDeserializerAdapter<M>>(
                    &topic,
                    Some(t.qos()),
                )
                .map_err(|e| RosError::dds(subscribing(), e))?;
            let guid = r.guid().to_bytes();
            Ok((Reader::RustDds(Box::new(r)), guid))
        }
        Dds::Cyclone(p) => {
            let (registration, set) = mio::Registration::new2();
            let r = p
                .reader(dds_name, &M::dds_type_name(), cyclone_qos(t, None), set)
                .map_err(|e| RosError::dds(subscribing(), e))?;
            let guid = r.guid();
            Ok((Reader::Cyclone(r, registration), guid))
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn env<'a>(vars: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |k| {
            vars.iter()
                .find(|(n, _)| *n == k)
                .map(|(_, v)| v.to_string())
        }
    }

    #[test]
    fn the_carrier_follows_ros_discovery_settings() {
        let pick = |vars: &[(&str, &str)]| Carrier::from_env(env(vars));
        let lo = Carrier::CycloneLocalhost { peers: true };
        assert_eq!(
            pick(&[("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")]).unwrap(),
            lo
        );
        assert_eq!(
            pick(&[("ROS_AUTOMATIC_DISCOVERY_RANGE", "localhost")]).unwrap(),
            lo
        );
        assert_eq!(
            pick(&[("ROS_AUTOMATIC_DISCOVERY_RANGE", "OFF")]).unwrap(),
            Carrier::CycloneLocalhost { peers: false }
        );
        assert_eq!(pick(&[("ROS_LOCALHOST_ONLY", "1")]).unwrap(), lo);
        // The newer variable wins over the older one.
        assert_eq!(
            pick(&[
                ("ROS_AUTOMATIC_DISCOVERY_RANGE", "OFF"),
                ("ROS_LOCALHOST_ONLY", "1")
            ])
            .unwrap(),
            Carrier::CycloneLocalhost { peers: false }
        );
        assert_eq!(
            pick(&[
                ("ROS_AUTOMATIC_DISCOVERY_RANGE", "SUBNET"),
                ("COPLAN_DDS", "rustdds")
            ])
            .unwrap(),
            Carrier::RustDds
        );
        assert_eq!(
            pick(&[("COPLAN_DDS", "cyclone")]).unwrap(),
            Carrier::Cyclone
        );
        // Bad values name the variable.
        let e = pick(&[("ROS_AUTOMATIC_DISCOVERY_RANGE", "EVERYWHERE")]).unwrap_err();
        assert!(
            e.to_string().contains("ROS_AUTOMATIC_DISCOVERY_RANGE"),
            "{e}"
        );
        let e = pick(&[("COPLAN_DDS", "fastdds")]).unwrap_err();
        assert!(e.to_string().contains("COPLAN_DDS"), "{e}");
        // RustDDS cannot do loopback: asking for both is an error, not a silent failure.
        let e = pick(&[("COPLAN_DDS", "rustdds"), ("ROS_LOCALHOST_ONLY", "1")]).unwrap_err();
        assert!(e.to_string().contains("loopback"), "{e}");
    }

    #[test]
    fn the_loopback_configuration_is_lo_without_multicast() {
        let c = cyclone::localhost_config(true);
        assert!(c.contains("<NetworkInterface name=\"lo\"/>"));
        assert!(c.contains("<AllowMulticast>false</AllowMulticast>"));
        assert!(c.contains("<Peer address=\"localhost\"/>"));
        assert!(!cyclone::localhost_config(false).contains("<Peer"));
    }
}
