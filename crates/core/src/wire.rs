//! The shapes coplan's front ends print and send: one serde type per concept, so the command
//! line, the web API and the ROS topics agree field for field (documented once in
//! `docs/api.md`).
//!
//! The core computes on indices and bit sets; these types carry names, at the edge. Only the
//! shapes the core itself knows live here (candidate paths, the intent belief); the dialogue
//! crate adds its questions, events and plan summary, the server its mission state.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::intent::Reason;
use crate::mission::{Endpoint, Leg};
use crate::scene::{Point, Scene};
use crate::search::Candidate;
use crate::speed::SpeedModel;

/// Rounds to micrometres: printed coordinates stay short and compare equal across runs.
pub fn round6(x: f64) -> f64 {
    (x * 1e6).round() / 1e6
}

/// An endpoint by name: `{"object": id}`, or a point `[x, y]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum EndpointOut {
    /// An object.
    Object {
        /// Its id.
        object: String,
    },
    /// A point, metres.
    Point(Point),
}

impl EndpointOut {
    /// The named form of `e`.
    pub fn new(scene: &Scene, e: &Endpoint) -> EndpointOut {
        match e {
            Endpoint::Object(i) => EndpointOut::Object {
                object: scene.objects[*i].id.clone(),
            },
            Endpoint::Point(p) => EndpointOut::Point(*p),
        }
    }
}

/// One candidate path.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CandidateOut {
    /// Grid path cost, metres (what orders the candidates).
    pub cost: f64,
    /// Length of the smoothed waypoint path, metres.
    pub length: f64,
    /// The uncertain objects it assumes passable (ids).
    pub hypothesis: Vec<String>,
    /// Smoothed waypoints, metres.
    pub waypoints: Vec<Point>,
    /// The speed limit at each waypoint, m/s ([`crate::speed`]; 0 at both ends). Followers that
    /// ignore it fly the waypoints alone.
    #[serde(default)]
    pub speed_limits: Vec<f64>,
}

impl CandidateOut {
    /// Candidate `c` of `leg`, with names from `scene`, rounded to micrometres.
    pub fn new(scene: &Scene, leg: &Leg, c: &Candidate) -> CandidateOut {
        CandidateOut {
            cost: round6(c.cost),
            length: round6(c.length),
            hypothesis: leg
                .hyp_objects(c.hyp)
                .into_iter()
                .map(|o| scene.objects[o].id.clone())
                .collect(),
            waypoints: c
                .waypoints
                .iter()
                .map(|p| [round6(p[0]), round6(p[1])])
                .collect(),
            speed_limits: leg.speed_limits(scene, c, SpeedModel::default()),
        }
    }
}

/// The candidate paths of one leg (`coplan candidates`, `POST /api/candidates`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LegCandidates {
    /// Where the leg starts.
    pub from: EndpointOut,
    /// Where it ends.
    pub to: EndpointOut,
    /// Cost-sorted, Pareto-minimal candidates.
    pub candidates: Vec<CandidateOut>,
    /// The prior of every uncertain object some candidate assumes passable.
    pub priors: BTreeMap<String, f64>,
    /// Uncertain objects no candidate assumes: they cannot change the plan.
    pub pruned: Vec<String>,
}

impl LegCandidates {
    /// The candidates of `leg`.
    pub fn new(scene: &Scene, leg: &Leg) -> LegCandidates {
        let mut priors = BTreeMap::new();
        let mut pruned = Vec::new();
        for (bit, &o) in leg.grid.uncertain_objects().iter().enumerate() {
            let obj = &scene.objects[o];
            if leg.set.relevant.contains(bit) {
                priors.insert(obj.id.clone(), obj.passable);
            } else {
                pruned.push(obj.id.clone());
            }
        }
        pruned.sort();
        LegCandidates {
            from: EndpointOut::new(scene, &leg.from),
            to: EndpointOut::new(scene, &leg.to),
            candidates: leg
                .set
                .candidates
                .iter()
                .map(|c| CandidateOut::new(scene, leg, c))
                .collect(),
            priors,
            pruned,
        }
    }
}

/// The mode-2 intent belief by task name, with what the robot does about it
/// (`coplan intent`, the web cooperation stream, the ROS `intent` topic).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IntentReport {
    /// Per task id, the probability that the human is heading for it (0 once completed).
    pub belief: BTreeMap<String, f64>,
    /// The human's most likely target.
    pub human_intent: Option<String>,
    /// Its probability.
    pub confidence: Option<f64>,
    /// The task the robot heads for (absent where no robot is simulated).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot_task: Option<String>,
    /// Why the robot chose it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<Reason>,
}

impl IntentReport {
    /// A report over tasks named `ids` with probabilities `p` (same order).
    pub fn new(ids: &[String], p: &[f64]) -> IntentReport {
        let belief = ids.iter().cloned().zip(p.iter().copied()).collect();
        let best = p
            .iter()
            .enumerate()
            .filter(|(_, &v)| v > 0.0)
            .max_by(|a, b| a.1.total_cmp(b.1).then(b.0.cmp(&a.0)));
        IntentReport {
            belief,
            human_intent: best.map(|(i, _)| ids[i].clone()),
            confidence: best.map(|(_, &v)| v),
            robot_task: None,
            reason: None,
        }
    }

    /// With the robot's choice.
    pub fn with_robot(mut self, ids: &[String], task: Option<usize>, reason: Reason) -> Self {
        self.robot_task = task.map(|i| ids[i].clone());
        self.reason = Some(reason);
        self
    }
}

/// Task ids of the completed tasks, in layout order.
pub fn completed_ids(ids: &[String], completed: &[bool]) -> Vec<String> {
    ids.iter()
        .zip(completed)
        .filter(|(_, &c)| c)
        .map(|(id, _)| id.clone())
        .collect()
}
