//! One mode-1 session: instruction → plan prototype → target grounding (tools or questions) →
//! joint obstacle queries → waypoint plan. The strategies of the paper's evaluation (proposed,
//! passive, exhaustive) and the optimistic baseline share everything but their decisions
//! (the private `obstacles::Decide` trait).
//!
//! [`session`] is `async`: it waits for answers through the [`Human`] seam without holding a
//! thread, so a server can keep many sessions waiting. [`run_session`] drives one session to the
//! end on the calling thread. Layout: this module is the driver; `targets` settles targets,
//! `obstacles` holds the strategies, `evaluate` scores an outcome against the truth.

mod coverage;
mod evaluate;
mod obstacles;
mod outcome;
pub mod safety;
mod targets;

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use coplan_core::error::UnknownName;
use coplan_core::random::SplitMix64;
use coplan_core::{Costs, Endpoint, PlanLimits, Scene};
use serde::{Deserialize, Serialize};

use crate::backend::LanguageModel;
use crate::human::{Human, Question, Reply, Topic};
use crate::kb::KnowledgeBase;
use crate::prototype::{Prototype, Step};
use crate::DialogueError;

pub use evaluate::{evaluate, fnv1a64, scene_digest, Evaluation};
pub use outcome::{
    About, LegOut, LegSummary, Metrics, Outcome, PathOut, PlanSummary, ResolvedTarget, Speaker,
    TargetSummary, Turn,
};

/// Default grounding threshold τ: an object is a target candidate when its prior is at least
/// this. The offline grounder scores a label match 1 and a colour mismatch 0.02, so 0.5 keeps
/// every object of the right kind and colour and drops the rest; an LLM's priors are scores of
/// the same kind.
pub const DEFAULT_TAU: f64 = 0.5;

/// How many times an unreadable answer is followed by the question in other words.
pub const MAX_REPHRASE: u8 = 2;

/// Which strategy decides when to ask.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Strategy {
    /// The paper's method: tools first, questions only when they change the plan, the exact
    /// joint query policy for obstacles.
    Proposed,
    /// No questions: the most probable target (ties by distance from the robot), uncertain
    /// objects treated as obstacles. It may fail.
    Passive,
    /// Asks about the target whenever it is ambiguous and about every uncertain object in the
    /// map, one question each, then plans.
    Exhaustive,
    /// Targets as proposed; obstacles: plan as if every uncertain object were passable, ask
    /// about the first uncertain object on the chosen route, replan (a common robotics
    /// heuristic, the benchmark's extra baseline).
    Optimistic,
}

impl Strategy {
    /// Every strategy's name, as the command line and the APIs spell it.
    pub const NAMES: &'static [&'static str] = &["proposed", "passive", "exhaustive", "optimistic"];

    /// Every strategy, in the order of [`Strategy::NAMES`].
    pub const ALL: [Strategy; 4] = [
        Strategy::Proposed,
        Strategy::Passive,
        Strategy::Exhaustive,
        Strategy::Optimistic,
    ];

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Strategy::Proposed => "proposed",
            Strategy::Passive => "passive",
            Strategy::Exhaustive => "exhaustive",
            Strategy::Optimistic => "optimistic",
        }
    }
}

impl std::str::FromStr for Strategy {
    type Err = UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Strategy::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| UnknownName {
                what: "strategy",
                given: s.to_string(),
                expected: Strategy::NAMES,
            })
    }
}

/// Session settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Config {
    /// The strategy.
    pub strategy: Strategy,
    /// Grounding threshold τ (default [`DEFAULT_TAU`]).
    pub tau: f64,
    /// λ1 and λ2.
    pub costs: Costs,
    /// Seed of the random-choice tool.
    pub seed: u64,
    /// Grid and search limits.
    pub limits: PlanLimits,
    /// Exact-DP limit (relevant objects) before the greedy fallback.
    pub exact_limit: usize,
    /// Whether the instruction came from speech recognition: a "through X" in it is then read
    /// back before the robot relies on it, like any spoken passable.
    pub spoken_instruction: bool,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            strategy: Strategy::Proposed,
            tau: DEFAULT_TAU,
            costs: Costs::default(),
            seed: 0,
            limits: PlanLimits::default(),
            exact_limit: coplan_core::policy::DEFAULT_EXACT_LIMIT,
            spoken_instruction: false,
        }
    }
}

/// The session's header event: what was run, on which scene, with which settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SessionInfo {
    /// Digest of the scene ([`scene_digest`]).
    pub scene_digest: String,
    /// The instruction.
    pub instruction: String,
    /// The strategy.
    pub strategy: Strategy,
    /// The language backend's name.
    pub backend: String,
    /// τ.
    pub tau: f64,
    /// λ1.
    pub query_cost: f64,
    /// λ2.
    pub verify_cost: f64,
    /// μ, the price on distance, when the session has one (value of information).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub distance_cost: Option<f64>,
    /// Seed of the random-choice tool.
    pub seed: u64,
}

/// One event of a session, as recorded (`--record`: one JSON object per line, tagged by
/// `"event"`) and streamed (the web API, the ROS status topic).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum Event {
    /// The session starts.
    Session(SessionInfo),
    /// Someone spoke.
    Turn(Turn),
    /// The plan prototype.
    Prototype {
        /// The prototype.
        prototype: Prototype,
    },
    /// A question, with its topic, as it is asked.
    Question {
        /// The question.
        question: Question,
    },
    /// The knowledge base after a change.
    Kb {
        /// The knowledge base.
        kb: KnowledgeBase,
    },
    /// The final plan.
    Plan {
        /// The legs.
        legs: Vec<LegOut>,
        /// The targets.
        targets: Vec<ResolvedTarget>,
        /// The counters.
        metrics: Metrics,
    },
}

/// Receives every event of a session as it happens (the `--record` file, a web page).
pub trait Recorder {
    /// Records one event; implementations flush before returning.
    fn record(&mut self, event: &Event) -> Result<(), DialogueError>;
}

/// A recorder that drops everything.
pub struct NoRecord;

impl Recorder for NoRecord {
    fn record(&mut self, _event: &Event) -> Result<(), DialogueError> {
        Ok(())
    }
}

/// Shared state of a running session.
pub(crate) struct Ctx<'a> {
    scene: &'a Scene,
    model: &'a mut dyn LanguageModel,
    human: &'a mut dyn Human,
    recorder: &'a mut dyn Recorder,
    config: Config,
    kb: KnowledgeBase,
    transcript: Vec<Turn>,
    metrics: Metrics,
    waiting: Duration,
    /// The id of the last question asked (0 before the first).
    last_question: u64,
    /// A note on the obstacle policy (the greedy fallback's reason).
    note: Option<String>,
    /// What the instruction said about the route, for this mission only: object id →
    /// passable (through/via) or blocked (avoid/around).
    route: BTreeMap<String, bool>,
}

impl Ctx<'_> {
    /// The knowledge the planner uses: the knowledge base with this mission's route facts on
    /// top (an "avoid the net" now outweighs an earlier "the net is passable").
    fn knowledge(&self) -> KnowledgeBase {
        let mut kb = self.kb.clone();
        for (id, &p) in &self.route {
            kb.passable.insert(id.clone(), p);
            kb.unknown.retain(|u| u != id);
        }
        kb
    }

    fn say(
        &mut self,
        speaker: Speaker,
        text: &str,
        about: Option<About>,
    ) -> Result<(), DialogueError> {
        let turn = Turn {
            speaker,
            text: text.into(),
            about,
        };
        self.recorder.record(&Event::Turn(turn.clone()))?;
        self.transcript.push(turn);
        Ok(())
    }

    fn record_kb(&mut self) -> Result<(), DialogueError> {
        self.recorder.record(&Event::Kb {
            kb: self.kb.clone(),
        })
    }

    /// A new question with the next id.
    fn question(&mut self, text: String, topic: Topic, attempt: u8) -> Question {
        self.last_question += 1;
        Question {
            id: self.last_question,
            text,
            topic,
            attempt,
        }
    }

    /// Asks a question, counting its cost, and returns the answer.
    async fn ask(&mut self, q: &Question, verified: usize) -> Result<Reply, DialogueError> {
        let about = match &q.topic {
            Topic::Target { .. } => About::Target,
            Topic::Passability { .. } => About::Obstacle,
            Topic::ReadBack { claim } => match claim {
                crate::human::Claim::Passable { .. } => About::Obstacle,
                _ => About::Target,
            },
        };
        self.say(Speaker::Robot, &q.text, Some(about))?;
        self.recorder.record(&Event::Question {
            question: q.clone(),
        })?;
        if matches!(q.topic, Topic::ReadBack { .. }) {
            self.metrics.read_backs += 1;
        } else {
            match about {
                About::Target => self.metrics.target_queries += 1,
                About::Obstacle => self.metrics.traversability_queries += 1,
            }
            self.metrics.objects_verified += verified;
            self.metrics.interaction_cost += self.config.costs.batch(verified);
        }
        let started = Instant::now();
        let answer = self.human.ask(q).await?;
        self.waiting += started.elapsed();
        self.say(Speaker::Human, &answer.text, Some(about))?;
        Ok(answer)
    }

    fn name(&self, i: usize, among: &[usize]) -> String {
        let o = &self.scene.objects[i];
        let same = among
            .iter()
            .filter(|&&j| self.scene.objects[j].describe() == o.describe())
            .count();
        if same > 1 {
            format!(
                "the {} `{}` at ({:.1}, {:.1})",
                o.describe(),
                o.id,
                o.rect().centre()[0],
                o.rect().centre()[1]
            )
        } else {
            format!("the {}", o.describe())
        }
    }

    fn list(&self, items: &[usize], conj: &str) -> String {
        let names: Vec<String> = items.iter().map(|&i| self.name(i, items)).collect();
        match names.as_slice() {
            [] => String::new(),
            [one] => one.clone(),
            [init @ .., last] => format!("{} {conj} {last}", init.join(", ")),
        }
    }
}

/// Reads the plan back when the instruction's reading is not certain ([`coverage`]): spoken, a
/// word guessed, or a content word the chosen objects do not explain. One sentence names the
/// stops ("I'll fly to the yellow ladder, then back to the start. Is that right?"); only a plain
/// yes lets the robot fly, anything else ends the session with nothing flown.
async fn read_back_plan(
    cx: &mut Ctx<'_>,
    prototype: &Prototype,
    targets: &[ResolvedTarget],
) -> Result<(), DialogueError> {
    // A target the offline reader resolved on the geometry, every word placed, is explained
    // by that reading (`TargetDescription::denotes`, never taken from a model's reply).
    let read: Vec<&[String]> = prototype
        .steps
        .iter()
        .filter_map(|s| match s {
            Step::Navigate { target } => Some(target.denotes.as_slice()),
            _ => None,
        })
        .collect();
    let unexplained: Vec<String> = targets
        .iter()
        .enumerate()
        .filter(|(k, t)| !matches!(read.get(*k), Some([only]) if *only == t.object))
        .flat_map(|(_, t)| coverage::unexplained(t, cx.scene))
        .collect();
    if !cx.config.spoken_instruction && prototype.guesses.is_empty() && unexplained.is_empty() {
        return Ok(());
    }
    let mut stops = Vec::new();
    let mut names = Vec::new();
    let mut k = 0;
    for step in &prototype.steps {
        match step {
            Step::Navigate { .. } => {
                let Some(t) = targets.get(k) else { break };
                k += 1;
                let i = cx
                    .scene
                    .object_index(&t.object)
                    .expect("resolved to a scene object");
                names.push(format!("to {}", cx.name(i, &[i])));
                stops.push(t.object.clone());
            }
            Step::ReturnToStart => {
                names.push("back to the start".into());
                stops.push("start".into());
            }
            _ => {}
        }
    }
    let plan = format!("I'll fly {}", names.join(", then "));
    let q = cx.question(
        format!("{plan}. Is that right?"),
        Topic::ReadBack {
            claim: crate::human::Claim::Plan { stops },
        },
        0,
    );
    let reply = cx.ask(&q, 0).await?;
    if safety::confirms(&reply) {
        return Ok(());
    }
    Err(DialogueError::PlanNotConfirmed { plan })
}

/// Runs one session to the end on the calling thread (see [`session`]).
pub fn run_session(
    scene: &Scene,
    instruction: &str,
    model: &mut dyn LanguageModel,
    human: &mut dyn Human,
    recorder: &mut dyn Recorder,
    config: Config,
    kb: KnowledgeBase,
) -> Result<Outcome, DialogueError> {
    crate::wait::block_on(session(
        scene,
        instruction,
        model,
        human,
        recorder,
        config,
        kb,
    ))
}

/// One session: the instruction read into a prototype, every target settled, the obstacles
/// settled by the strategy, the legs planned. The future waits only inside [`Human::ask`].
pub async fn session(
    scene: &Scene,
    instruction: &str,
    model: &mut dyn LanguageModel,
    human: &mut dyn Human,
    recorder: &mut dyn Recorder,
    config: Config,
    kb: KnowledgeBase,
) -> Result<Outcome, DialogueError> {
    let started = Instant::now();
    if instruction.trim().is_empty() {
        return Err(DialogueError::EmptyInstruction);
    }
    let mut cx = Ctx {
        scene,
        model,
        human,
        recorder,
        config,
        kb,
        transcript: Vec::new(),
        metrics: Metrics::default(),
        waiting: Duration::ZERO,
        last_question: 0,
        note: None,
        route: BTreeMap::new(),
    };
    let info = SessionInfo {
        scene_digest: scene_digest(scene),
        instruction: instruction.to_string(),
        strategy: config.strategy,
        backend: cx.model.name(),
        tau: config.tau,
        query_cost: config.costs.query,
        verify_cost: config.costs.verify,
        distance_cost: config.costs.distance,
        seed: config.seed,
    };
    cx.recorder.record(&Event::Session(info))?;
    cx.say(Speaker::Human, instruction, None)?;
    let prototype = cx.model.prototype(instruction, scene, &cx.kb)?;
    cx.recorder.record(&Event::Prototype {
        prototype: prototype.clone(),
    })?;
    // Whatever the backend, a plan that cannot be carried out is refused before anything else.
    prototype
        .validate()
        .map_err(|reason| DialogueError::BadPlan {
            reason,
            plan: prototype.summary(),
        })?;
    // Every target must name something in the map before the first question is asked: an
    // operator should not answer "which box?" only to learn that "the doctor" is not there.
    let mut grounded = Vec::new();
    for step in &prototype.steps {
        if let Step::Navigate { target } = step {
            grounded.push(Some((targets::candidates(&mut cx, target)?, cx.kb.clone())));
        }
    }

    // Targets.
    let mut rng = SplitMix64::new(config.seed);
    let mut targets = Vec::new();
    let mut route = vec![Endpoint::Point(scene.robot.start)];
    let mut here = scene.robot.start;
    obstacles::route_facts(&mut cx, &prototype).await?;
    let mut pre = grounded.into_iter();
    for (k, step) in prototype.steps.iter().enumerate() {
        match step {
            Step::Navigate { target } => {
                let first = pre.next().flatten();
                let t = targets::resolve_target(&mut cx, k, target, here, &mut rng, first).await?;
                let idx = scene
                    .object_index(&t.object)
                    .expect("resolved to a scene object");
                here = scene.objects[idx].rect().centre();
                route.push(Endpoint::Object(idx));
                targets.push(t);
            }
            Step::ReturnToStart => {
                here = scene.robot.start;
                route.push(Endpoint::Point(scene.robot.start));
            }
            _ => {}
        }
    }
    cx.record_kb()?;
    read_back_plan(&mut cx, &prototype, &targets).await?;

    // Obstacles.
    let legs = obstacles::obstacles(config.strategy, &mut cx, &route).await?;
    cx.record_kb()?;
    cx.metrics.usage = cx.model.usage();
    cx.metrics.planning_time_ms =
        (started.elapsed().saturating_sub(cx.waiting)).as_secs_f64() * 1e3;
    let outcome = Outcome {
        instruction: instruction.to_string(),
        strategy: config.strategy,
        backend: cx.model.name(),
        prototype,
        targets,
        legs,
        transcript: cx.transcript,
        kb: cx.kb,
        route: cx.route,
        metrics: cx.metrics,
        note: cx.note,
    };
    cx.recorder.record(&Event::Plan {
        legs: outcome.legs.clone(),
        targets: outcome.targets.clone(),
        metrics: outcome.metrics,
    })?;
    Ok(outcome)
}
