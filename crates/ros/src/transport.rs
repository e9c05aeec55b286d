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

use ros2_client::{Message, Name, NodeName};
use rustdds::no_key::{DataWriter, SimpleDataReader};
use rustdds::{
    CDRDeserializerAdapter, CDRSerializerAdapter, DomainParticipant, DomainParticipantBuilder,
    TopicKind,
};
use serde::de::DeserializeOwned;

use crate::config::{RosConfig, TopicKey};
use crate::msg::RosType;
use crate::RosError;

/// A DDS participant on the configured domain.
pub struct Ros {
    participant: DomainParticipant,
    publisher: rustdds::Publisher,
    subscriber: rustdds::Subscriber,
    config: RosConfig,
}

/// A typed publisher.
pub struct Pub<M: serde::Serialize> {
    writer: DataWriter<M, CDRSerializerAdapter<M>>,
}

impl<M: serde::Serialize> Pub<M> {
    /// Publishes one message.
    pub fn publish(&self, m: M) -> Result<(), String> {
        self.writer.write(m, None).map_err(|e| e.to_string())
    }
}

/// A typed subscription.
pub struct Sub<M: DeserializeOwned + 'static> {
    reader: SimpleDataReader<M, CDRDeserializerAdapter<M>>,
    topic: String,
}

impl<M: DeserializeOwned + 'static> Sub<M> {
    /// Takes every waiting sample, logging samples that failed to decode rather than stopping
    /// the node: a malformed message from one peer must not take the planner down.
    pub fn drain(&self) -> Vec<M> {
        self.reader.drain_read_notifications();
        let mut out = Vec::new();
        // Bounded, so a peer flooding us cannot starve the rest of the loop.
        for _ in 0..10_000 {
            match self.reader.try_take_one() {
                Ok(Some(s)) => out.push(s.into_value()),
                Ok(None) => break,
                Err(e) => eprintln!(
                    "coplan ros: dropped a sample on {} that did not decode: {e:?}",
                    self.topic
                ),
            }
        }
        out
    }

    /// The reader, to register with a poller.
    pub fn evented(&self) -> &dyn mio::Evented {
        &self.reader
    }
}

impl Ros {
    /// Joins the domain. `name` is the node's name in messages (`/coplan/<name>`).
    pub fn new(config: &RosConfig, name: &str) -> Result<Ros, RosError> {
        config.validate()?;
        NodeName::new("/coplan", name).map_err(|e| RosError::Config {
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
        Ok(Pub { writer })
    }

    /// A subscription to topic `key`.
    pub fn subscription<M: Message + RosType + 'static>(
        &mut self,
        key: TopicKey,
    ) -> Result<Sub<M>, RosError> {
        let (topic, name) = self.topic::<M>(key)?;
        let reader = self
            .subscriber
            .create_simple_datareader_no_key::<M, CDRDeserializerAdapter<M>>(&topic, None)
            .map_err(|e| RosError::dds(format!("subscribing to {name}"), e))?;
        Ok(Sub {
            reader,
            topic: name,
        })
    }
}
