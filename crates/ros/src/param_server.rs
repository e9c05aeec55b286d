//! A node's parameter services on DDS, as every ROS 2 node has them: `<node>/list_parameters`,
//! `get_parameters`, `get_parameter_types`, `describe_parameters`, `set_parameters` and
//! `set_parameters_atomically` (`rcl_interfaces/srv/…`, [`crate::service`] on either carrier),
//! and `/parameter_events` (`rcl_interfaces/msg/ParameterEvent`: every parameter when the node
//! starts, each successful set's changes after). The answers come from the node's
//! [`Params`]; a set goes through the node's `apply` ([`Params::set`]), so `ros2 param
//! list/get/set/describe/dump` work on our nodes.

use crate::config::{Durability, Reliability, TopicQos};
use crate::params::msg::{
    DescribeRequest, DescribeResponse, GetRequest, GetResponse, ListRequest, ListResponse,
    ParameterEvent, SetAtomicallyRequest, SetAtomicallyResponse, SetParametersResult, SetRequest,
    SetResponse, TypesRequest, TypesResponse,
};
use crate::params::{Changes, Params, Value};
use crate::service::Service;
use crate::transport::{Pub, Ros};
use crate::RosError;

/// The node's setter: checks and takes a set's changes, or says why not.
pub type Apply<'a> = dyn FnMut(&Changes) -> Result<(), String> + 'a;

/// The six services and the event publisher of one node.
pub struct ParamServer {
    params: Params,
    list: Service<ListRequest, ListResponse>,
    get: Service<GetRequest, GetResponse>,
    types: Service<TypesRequest, TypesResponse>,
    describe: Service<DescribeRequest, DescribeResponse>,
    set: Service<SetRequest, SetResponse>,
    atomic: Service<SetAtomicallyRequest, SetAtomicallyResponse>,
    events: Pub<ParameterEvent>,
    /// The participant that holds the services on RustDDS ([`Ros::side_participant`]); kept
    /// for as long as they are served.
    side: Option<Ros>,
}

impl ParamServer {
    /// Serves `params` on `ros`'s node (call it after [`Ros::join_graph_unannounced`]: the
    /// node's own endpoints are then announced first), announces the node in the graph and
    /// publishes the declaration of every parameter on `/parameter_events`.
    pub fn open(ros: &mut Ros, mut params: Params) -> Result<ParamServer, RosError> {
        let node = ros.full_name();
        params.set_node(&node);
        let mut side = ros.side_participant()?;
        let host: &mut Ros = match side.as_mut() {
            Some(s) => s,
            None => &mut *ros,
        };
        let at = |s: &str| format!("{node}/{s}");
        // rcl's parameter-event QoS: reliable, volatile, depth 1000.
        let events = host.graph_publisher(
            "rt/parameter_events",
            &TopicQos {
                name: "/parameter_events".into(),
                reliability: Reliability::Reliable,
                durability: Durability::Volatile,
                depth: 1000,
            },
        )?;
        let mut server = ParamServer {
            get: host.service(&at("get_parameters"))?,
            list: host.service(&at("list_parameters"))?,
            set: host.service(&at("set_parameters"))?,
            describe: host.service(&at("describe_parameters"))?,
            types: host.service(&at("get_parameter_types"))?,
            atomic: host.service(&at("set_parameters_atomically"))?,
            params,
            events,
            side: None,
        };
        if let Some(s) = side {
            ros.adopt_endpoints(&s);
            server.side = Some(s);
        }
        ros.announce()?;
        server.publish(server.params.declared());
        Ok(server)
    }

    /// The parameters as they stand.
    pub fn params(&self) -> &Params {
        &self.params
    }

    fn publish(&self, e: ParameterEvent) {
        if let Err(e) = self.events.publish(e) {
            eprintln!("coplan ros: /parameter_events: {e}");
        }
    }

    /// Answers every waiting request; a set goes through `apply`. Returns the changes of the
    /// sets that succeeded (already on `/parameter_events`), for the node's status topic.
    pub fn serve(&mut self, apply: &mut Apply) -> Vec<(String, Value)> {
        let p = &self.params;
        self.list.serve(&mut |q| ListResponse {
            result: p.list(&q.prefixes, q.depth),
        });
        self.get.serve(&mut |q| GetResponse {
            values: p.get(&q.0.names),
        });
        self.types.serve(&mut |q| TypesResponse {
            types: p.types(&q.0.names),
        });
        self.describe.serve(&mut |q| DescribeResponse {
            descriptors: p.describe(&q.0.names),
        });
        let mut changed = Vec::new();
        let mut events = Vec::new();
        let params = &mut self.params;
        let mut set_all = |parameters: &[crate::params::msg::Parameter]| {
            let changes: Result<Vec<(String, Value)>, String> = parameters
                .iter()
                .map(|p| {
                    Value::from_msg(&p.value)
                        .map(|v| (p.name.clone(), v))
                        .map_err(|e| format!("parameter `{}`: {e}", p.name))
                })
                .collect();
            let outcome = changes.and_then(|c| params.set(&c, apply).map(|e| (c, e)));
            match outcome {
                Ok((c, e)) => {
                    changed.extend(c);
                    events.push(e);
                    SetParametersResult {
                        successful: true,
                        reason: String::new(),
                    }
                }
                Err(reason) => SetParametersResult {
                    successful: false,
                    reason,
                },
            }
        };
        // `set_parameters` sets each on its own, `set_parameters_atomically` all or none.
        self.set.serve(&mut |q| SetResponse {
            results: q
                .parameters
                .iter()
                .map(|p| set_all(std::slice::from_ref(p)))
                .collect(),
        });
        self.atomic.serve(&mut |q| SetAtomicallyResponse {
            result: set_all(&q.0.parameters),
        });
        for e in events {
            self.publish(e);
        }
        changed
    }
}
