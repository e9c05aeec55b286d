//! One DDS participant per coplan process, and typed publishers and subscriptions created from
//! the topic table in [`RosConfig`], so every node of the bridge names topics, types and QoS the
//! same way: DDS topic `rt/<name>` of type `<pkg>::msg::dds_::<Type>_`, CDR little-endian —
//! what rmw_fastrtps and rmw_cyclonedds put on the wire.
//!
//! Names and type names come from ros2-client ([`Name`], `MessageTypeName`); the endpoints are
//! made on the RustDDS participant directly rather than through a `ros2_client::Node`. The
//! reason is discovery time: RustDDS 0.11.8 delivers the endpoint announcements (SEDP) of a
//! participant that started before its peer at about one per second, in creation order, and a
//! `Node` creates fourteen endpoints of its own (parameter services, `ros_discovery_info`)
//! before ours, so a late peer waited about 13 s for the first pose. Without them, and with
//! each node creating the endpoints its peers need most first, the loop is connected in one
//! to three seconds. The cost: `ros2 node list` does not show our processes (`ros2 topic list`,
//! `echo` and `info` do, since they read DDS discovery).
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

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::rc::Rc;

use ros2_client::{Message, Name, NodeName};
use rustdds::no_key::{DataWriter, SimpleDataReader};
use rustdds::qos::QosPolicyId;
use rustdds::RTPSEntity;
use rustdds::{
    CDRDeserializerAdapter, CDRSerializerAdapter, DataReaderStatus, DataWriterStatus,
    DomainParticipant, DomainParticipantBuilder, SequenceNumber, StatusEvented, Timestamp,
    TopicKind, GUID,
};
use serde::de::DeserializeOwned;

use crate::config::{Durability, Reliability, RosConfig, TopicKey};
use crate::msg::{Gid, Log, NodeEntitiesInfo, ParticipantEntitiesInfo, RosType, Time};
use crate::RosError;

/// A DDS participant on the configured domain, holding one ROS node.
pub struct Ros {
    participant: DomainParticipant,
    publisher: rustdds::Publisher,
    subscriber: rustdds::Subscriber,
    config: RosConfig,
    /// The node's namespace and name, as the ROS graph shows them.
    node: (String, String),
    /// Its logger on `/rosout`: the full name with dots (`coplan.planner`).
    logger: String,
    /// Every reader and writer made, for the node graph.
    readers: Vec<GUID>,
    writers: Vec<GUID>,
    rosout: Option<Pub<Log>>,
    discovery: Option<Pub<ParticipantEntitiesInfo>>,
    /// Companion readers still to create (see the module notes), in subscription order.
    companions: Vec<Companion>,
}

/// Creates one companion reader and hands it to its subscription; returns its GUID.
type Companion = Box<dyn FnOnce(&rustdds::Subscriber) -> Result<GUID, RosError>>;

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
pub struct Pub<M: serde::Serialize> {
    writer: DataWriter<M, CDRSerializerAdapter<M>>,
    topic: String,
}

impl<M: serde::Serialize> Pub<M> {
    /// Publishes one message, stamped with the wall clock as its source timestamp.
    pub fn publish(&self, m: M) -> Result<(), String> {
        self.writer
            .write(m, Some(Timestamp::now()))
            .map_err(|e| e.to_string())
    }

    /// Subscribers that asked for more than this publisher offers, since the last call.
    pub fn mismatches(&self) -> Vec<QosMismatch> {
        let mut out = Vec::new();
        while let Some(st) = self.writer.try_recv_status() {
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

impl<M: serde::Serialize> QosCheck for Pub<M> {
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

type Reader<M> = SimpleDataReader<M, CDRDeserializerAdapter<M>>;

/// A typed subscription: the reader its topic's QoS asks for and, for a reliable input, a
/// companion with the other durability (see the module notes).
pub struct Sub<M: DeserializeOwned + 'static> {
    /// Shared with the pending companion's constructor, which adds it in [`Ros::join_graph`].
    readers: Rc<RefCell<Vec<Reader<M>>>>,
    /// With a companion: the newest sequence number taken from each writer, so a sample both
    /// readers received is delivered once, and a latched sample older than one already
    /// delivered is not delivered after it.
    newest: RefCell<BTreeMap<GUID, SequenceNumber>>,
    topic: String,
}

impl<M: DeserializeOwned + 'static> Sub<M> {
    /// Takes every waiting sample, logging samples that failed to decode rather than stopping
    /// the node: a malformed message from one peer must not take the planner down.
    pub fn drain(&self) -> Vec<M> {
        let mut out = Vec::new();
        let mut newest = self.newest.borrow_mut();
        let readers = self.readers.borrow();
        let merge = readers.len() > 1;
        for reader in readers.iter() {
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
                    Err(e) => eprintln!(
                        "coplan ros: dropped a sample on {} that did not decode: {e:?}",
                        self.topic
                    ),
                }
            }
        }
        out
    }

    /// Registers the readers with a poller, edge-triggered, under one token (after
    /// [`Ros::join_graph`], so the companion is among them).
    pub fn register(&self, poll: &mio::Poll, token: mio::Token) -> Result<(), RosError> {
        for r in self.readers.borrow().iter() {
            poll.register(r, token, mio::Ready::readable(), mio::PollOpt::edge())
                .map_err(|e| RosError::dds(format!("registering {}", self.topic), e))?;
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
    /// Joins the domain. `name` is the node's name (`/coplan/<name>` unless the config
    /// renames it or moves it to another namespace).
    pub fn new(config: &RosConfig, name: &str) -> Result<Ros, RosError> {
        config.validate()?;
        let (ns, name) = config.node(name);
        NodeName::new(&ns, &name).map_err(|e| RosError::Config {
            field: "node name".into(),
            reason: format!("`{name}`: {e:?}"),
        })?;
        let participant = DomainParticipantBuilder::new(config.domain)
            .build()
            .map_err(|e| RosError::dds(format!("joining domain {}", config.domain), e))?;
        let qos = rustdds::QosPolicyBuilder::new().build();
        let publisher = participant
            .create_publisher(&qos)
            .map_err(|e| RosError::dds("creating the DDS publisher", e))?;
        let subscriber = participant
            .create_subscriber(&qos)
            .map_err(|e| RosError::dds("creating the DDS subscriber", e))?;
        Ok(Ros {
            participant,
            publisher,
            subscriber,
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

    /// Joins the ROS graph: creates `/rosout` and `ros_discovery_info` and announces this node
    /// with every reader and writer made so far, so `ros2 node list` and rclpy's
    /// `get_node_names()` show it and `ros2 topic info -v` names it. Call it once the node's own
    /// endpoints exist: they are then announced to peers (SEDP) before these two.
    pub fn join_graph(&mut self) -> Result<(), RosError> {
        for make in std::mem::take(&mut self.companions) {
            let guid = make(&self.subscriber)?;
            self.readers.push(guid);
        }
        // Both reliable and transient-local, as the topic table's latched topics.
        let latched = |name: &str, depth: i32| {
            crate::config::TopicQos {
                name: name.to_string(),
                reliability: Reliability::Reliable,
                durability: Durability::TransientLocal,
                depth,
            }
            .qos()
        };
        if self.rosout.is_none() {
            // rcl's `/rosout` QoS: reliable, transient-local, depth 1000, 10 s lifespan.
            let lifespan = rustdds::QosPolicyBuilder::new()
                .lifespan(rustdds::policy::Lifespan {
                    duration: rustdds::Duration::from_secs(10),
                })
                .build();
            let qos = latched("/rosout", 1000).modify_by(&lifespan);
            self.rosout = Some(self.raw_publisher("rt/rosout", "/rosout", qos)?);
        }
        if self.discovery.is_none() {
            // rmw_dds_common's QoS: reliable, transient-local, depth 1.
            let qos = latched("ros_discovery_info", 1);
            self.discovery =
                Some(self.raw_publisher("ros_discovery_info", "ros_discovery_info", qos)?);
        }
        let gid = |g: &GUID| Gid { data: g.to_bytes() };
        let info = ParticipantEntitiesInfo {
            gid: gid(&self.participant.guid()),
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

    /// A writer outside the topic table (the ROS graph's own topics).
    fn raw_publisher<M: Message + RosType>(
        &mut self,
        dds_name: &str,
        ros_name: &str,
        qos: rustdds::QosPolicies,
    ) -> Result<Pub<M>, RosError> {
        let topic = self
            .participant
            .create_topic(
                dds_name.to_string(),
                M::type_name().dds_msg_type(),
                &qos,
                TopicKind::NoKey,
            )
            .map_err(|e| RosError::dds(format!("creating topic {ros_name}"), e))?;
        let writer = self
            .publisher
            .create_datawriter_no_key::<M, CDRSerializerAdapter<M>>(&topic, None)
            .map_err(|e| RosError::dds(format!("creating a publisher on {ros_name}"), e))?;
        self.writers.push(writer.guid());
        Ok(Pub {
            writer,
            topic: ros_name.to_string(),
        })
    }

    fn topic<M: RosType>(&self, key: TopicKey) -> Result<(rustdds::Topic, String), RosError> {
        let t = self.config.topic(key);
        let name: Name = t.ros_name()?;
        // Absolute names map to `rt/…` whatever the node is called.
        let node = NodeName::new("/", "coplan").map_err(|e| RosError::dds("naming", e))?;
        let dds_name = name.to_dds_name("rt", &node, "");
        let topic = self
            .participant
            .create_topic(
                dds_name,
                M::type_name().dds_msg_type(),
                &t.qos(),
                TopicKind::NoKey,
            )
            .map_err(|e| RosError::dds(format!("creating topic {}", t.name), e))?;
        Ok((topic, t.name.clone()))
    }

    /// A publisher on topic `key`.
    pub fn publisher<M: Message + RosType>(&mut self, key: TopicKey) -> Result<Pub<M>, RosError> {
        let (topic, name) = self.topic::<M>(key)?;
        let writer = self
            .publisher
            .create_datawriter_no_key::<M, CDRSerializerAdapter<M>>(&topic, None)
            .map_err(|e| RosError::dds(format!("creating a publisher on {name}"), e))?;
        self.writers.push(writer.guid());
        Ok(Pub {
            writer,
            topic: name,
        })
    }

    /// A subscription to topic `key`.
    pub fn subscription<M: Message + RosType + 'static>(
        &mut self,
        key: TopicKey,
    ) -> Result<Sub<M>, RosError> {
        let (topic, name) = self.topic::<M>(key)?;
        let t = self.config.topic(key).clone();
        let reader = self
            .subscriber
            .create_simple_datareader_no_key::<M, CDRDeserializerAdapter<M>>(&topic, None)
            .map_err(|e| RosError::dds(format!("subscribing to {name}"), e))?;
        self.readers.push(reader.guid());
        let readers = Rc::new(RefCell::new(vec![reader]));
        if t.reliability == Reliability::Reliable && key != TopicKey::Answer {
            let mut companion = t;
            companion.durability = match companion.durability {
                Durability::Volatile => Durability::TransientLocal,
                Durability::TransientLocal => Durability::Volatile,
            };
            let (into, name) = (Rc::clone(&readers), name.clone());
            self.companions
                .push(Box::new(move |subscriber: &rustdds::Subscriber| {
                    let r = subscriber
                        .create_simple_datareader_no_key::<M, CDRDeserializerAdapter<M>>(
                            &topic,
                            Some(companion.qos()),
                        )
                        .map_err(|e| RosError::dds(format!("subscribing to {name}"), e))?;
                    let guid = r.guid();
                    into.borrow_mut().push(r);
                    Ok(guid)
                }));
        }
        Ok(Sub {
            readers,
            newest: RefCell::new(BTreeMap::new()),
            topic: name,
        })
    }
}
