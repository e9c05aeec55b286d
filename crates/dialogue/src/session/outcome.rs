//! What a session produces and reports: the transcript, the targets, the legs, the counters,
//! and the short plan summary the server and the ROS node publish. These are the dialogue's
//! wire types: every front end prints them as they are.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::backend::Usage;
use crate::kb::KnowledgeBase;
use crate::prototype::Prototype;
use crate::session::config::Strategy;

/// Who spoke.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Speaker {
    /// The robot.
    Robot,
    /// The operator.
    Human,
}

/// What a question and its answer are about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum About {
    /// Which object a target description means.
    Target,
    /// Whether the robot can pass through objects.
    Obstacle,
}

/// One line of the transcript.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Turn {
    /// Who spoke.
    pub speaker: Speaker,
    /// The words.
    pub text: String,
    /// What a question or answer is about (absent for the instruction).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub about: Option<About>,
}

/// How a target was settled.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResolvedTarget {
    /// Index of the navigate step in the prototype.
    pub step: usize,
    /// The description.
    pub description: String,
    /// The item, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub item: Option<String>,
    /// The object chosen.
    pub object: String,
    /// `unique`, `knowledge`, `tool:<name>`, `question`, `random`, `most probable`.
    pub how: String,
    /// The candidates with their priors, before the choice.
    pub candidates: Vec<(String, f64)>,
}

/// A planned path.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PathOut {
    /// Smoothed waypoints, metres.
    pub waypoints: Vec<[f64; 2]>,
    /// Their length, metres.
    pub length: f64,
    /// Grid path cost, metres.
    pub cost: f64,
    /// Uncertain objects the path passes through (answered passable).
    pub hypothesis: Vec<String>,
    /// The speed limit at each waypoint, m/s (`coplan_core::speed`; 0 at both ends).
    #[serde(default)]
    pub speed_limits: Vec<f64>,
}

/// One leg of the plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LegOut {
    /// Where it starts (object id or "start").
    pub from: String,
    /// Where it ends.
    pub to: String,
    /// The path, or `None` when there is no safe path.
    pub path: Option<PathOut>,
}

/// Counters of a session.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Metrics {
    /// Questions about targets (including re-phrasings).
    pub target_queries: usize,
    /// Questions about traversability (including re-phrasings).
    pub traversability_queries: usize,
    /// Objects verified: one per target question, plus the objects of each traversability
    /// question.
    pub objects_verified: usize,
    /// Σ λ1 + |U|·λ2 over every target and traversability question asked.
    pub interaction_cost: f64,
    /// Read-backs: the robot saying what it understood (an instruction's plan, a target, an
    /// answer that was not a plain typed yes) and asking whether that is right. A question of
    /// its own kind, counted here and not in the queries or the interaction cost above, so the
    /// paper's metrics stay the paper's.
    #[serde(default)]
    pub read_backs: usize,
    /// The query policy's expected cost for the obstacles (proposed only).
    pub expected_obstacle_cost: Option<f64>,
    /// A sound lower bound on the optimal expected obstacle-query cost (equal to it when the
    /// policy is exact), when the proposed policy ran and one is known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacle_cost_lower_bound: Option<f64>,
    /// Whether the obstacle policy was exact.
    pub exact: bool,
    /// Language-model usage.
    pub usage: Usage,
    /// Wall time spent planning, excluding time waiting for the human, milliseconds.
    pub planning_time_ms: f64,
}

impl Metrics {
    /// Total questions of the paper's two kinds (read-backs are counted apart).
    pub fn queries(&self) -> usize {
        self.target_queries + self.traversability_queries
    }
}

/// Everything a session produced.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// The instruction.
    pub instruction: String,
    /// The strategy.
    pub strategy: Strategy,
    /// The backend's name.
    pub backend: String,
    /// The plan prototype.
    pub prototype: Prototype,
    /// The targets, in step order.
    pub targets: Vec<ResolvedTarget>,
    /// The legs, in order.
    pub legs: Vec<LegOut>,
    /// The dialogue.
    pub transcript: Vec<Turn>,
    /// The knowledge base at the end.
    pub kb: KnowledgeBase,
    /// What the instruction said about the route (object id → passable), for this mission.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub route: BTreeMap<String, bool>,
    /// Counters.
    pub metrics: Metrics,
    /// A note on the obstacle policy (the greedy fallback's reason).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

impl Outcome {
    /// Whether every leg has a path.
    pub fn complete(&self) -> bool {
        self.legs.iter().all(|l| l.path.is_some())
    }

    /// The short summary a front end publishes when the plan is ready.
    pub fn summary(&self) -> PlanSummary {
        PlanSummary {
            instruction: self.instruction.clone(),
            targets: self
                .targets
                .iter()
                .map(|t| TargetSummary {
                    description: t.description.clone(),
                    object: t.object.clone(),
                    how: t.how.clone(),
                })
                .collect(),
            legs: self
                .legs
                .iter()
                .map(|l| LegSummary {
                    from: l.from.clone(),
                    to: l.to.clone(),
                    length: l.path.as_ref().map(|p| p.length),
                    hypothesis: l.path.as_ref().map(|p| p.hypothesis.clone()),
                })
                .collect(),
            questions: self.metrics.queries(),
            interaction_cost: self.metrics.interaction_cost,
            exact: self.metrics.exact,
            note: self.note.clone(),
        }
    }
}

/// A target in a [`PlanSummary`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TargetSummary {
    /// The description.
    pub description: String,
    /// The object chosen.
    pub object: String,
    /// How it was chosen.
    pub how: String,
}

/// A leg in a [`PlanSummary`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LegSummary {
    /// Where it starts.
    pub from: String,
    /// Where it ends.
    pub to: String,
    /// Path length, metres; `None` when the leg has no safe path.
    pub length: Option<f64>,
    /// The objects the path passes through.
    pub hypothesis: Option<Vec<String>>,
}

/// A finished plan in a few fields (the ROS `status` topic's `plan` event).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanSummary {
    /// The instruction.
    pub instruction: String,
    /// The targets.
    pub targets: Vec<TargetSummary>,
    /// The legs.
    pub legs: Vec<LegSummary>,
    /// Questions asked.
    pub questions: usize,
    /// Σ λ1 + |U|·λ2.
    pub interaction_cost: f64,
    /// Whether the obstacle policy was exact.
    pub exact: bool,
    /// A note on the obstacle policy.
    pub note: Option<String>,
}
