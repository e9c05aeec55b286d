//! One DDS participant and ROS 2 node per coplan process, and typed publishers and
//! subscriptions created from the topic table in [`RosConfig`], so every node of the bridge
//! names topics and QoS the same way.
//!
//! The node's spinner runs on its own thread: it publishes `ros_discovery_info`, which is how
//! `ros2 node list` and `ros2 topic info` on a stock ROS 2 machine see our node and its
//! endpoints. Data flows without it; it only feeds the ROS graph tools.

use ros2_client::{Context, Message, Node, NodeName, NodeOptions, Publisher, Subscription};
use rustdds::DomainParticipantBuilder;
use serde::de::DeserializeOwned;

use crate::config::{RosConfig, TopicKey};
use crate::msg::RosType;
use crate::RosError;

/// A ROS 2 node on the configured domain.
pub struct Ros {
    node: Node,
    _context: Context,
    config: RosConfig,
}

impl Ros {
    /// Joins the domain as node `/coplan/<name>`.
    pub fn new(config: &RosConfig, name: &str) -> Result<Ros, RosError> {
        config.validate()?;
        let participant = DomainParticipantBuilder::new(config.domain)
            .build()
            .map_err(|e| RosError::dds(format!("joining domain {}", config.domain), e))?;
        let context = Context::from_domain_participant(participant)
            .map_err(|e| RosError::dds("creating the ROS context", e))?;
        let node_name = NodeName::new("/coplan", name).map_err(|e| RosError::Config {
            field: "node name".into(),
            reason: format!("`{name}`: {e:?}"),
        })?;
        let mut node = context
            .new_node(node_name, NodeOptions::new().enable_rosout(false))
            .map_err(|e| RosError::dds("creating the node", e))?;
        let spinner = node
            .spinner()
            .map_err(|e| RosError::dds("creating the spinner", e))?;
        std::thread::Builder::new()
            .name("ros-spinner".into())
            .spawn(move || {
                if let Err(e) = futures::executor::block_on(spinner.spin()) {
                    eprintln!("coplan ros: spinner stopped: {e:?}");
                }
            })
            .map_err(|e| RosError::dds("starting the spinner thread", e))?;
        Ok(Ros {
            node,
            _context: context,
            config: config.clone(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &RosConfig {
        &self.config
    }

    /// A publisher on topic `key`.
    pub fn publisher<M: Message + RosType>(&mut self, key: TopicKey) -> Result<Publisher<M>, RosError> {
        let t = self.config.topic(key).clone();
        let topic = self
            .node
            .create_topic(&t.ros_name()?, M::type_name(), &t.qos())
            .map_err(|e| RosError::dds(format!("creating topic {}", t.name), e))?;
        self.node
            .create_publisher(&topic, None)
            .map_err(|e| RosError::dds(format!("creating a publisher on {}", t.name), e))
    }

    /// A subscription to topic `key`.
    pub fn subscription<M: Message + RosType + DeserializeOwned + 'static>(
        &mut self,
        key: TopicKey,
    ) -> Result<Subscription<M>, RosError> {
        let t = self.config.topic(key).clone();
        let topic = self
            .node
            .create_topic(&t.ros_name()?, M::type_name(), &t.qos())
            .map_err(|e| RosError::dds(format!("creating topic {}", t.name), e))?;
        self.node
            .create_subscription(&topic, None)
            .map_err(|e| RosError::dds(format!("subscribing to {}", t.name), e))
    }

    /// The ROS node (for counting matched endpoints).
    pub fn node(&self) -> &Node {
        &self.node
    }
}

/// Takes every waiting sample of a subscription, logging (once per call) samples that failed to
/// decode rather than stopping the node: a malformed message from one peer must not take the
/// planner down.
pub fn drain<M: DeserializeOwned + 'static>(sub: &Subscription<M>, topic: &str) -> Vec<M> {
    let mut out = Vec::new();
    loop {
        match sub.take() {
            Ok(Some((m, _))) => out.push(m),
            Ok(None) => break,
            Err(e) => {
                eprintln!("coplan ros: dropped a sample on {topic} that did not decode: {e:?}");
            }
        }
    }
    out
}
