//! One mode-1 session: instruction → plan prototype → target grounding (tools or questions) →
//! joint obstacle queries → waypoint plan. The three strategies of the paper's evaluation
//! (proposed, passive, exhaustive) share everything but their decisions.

use std::time::{Duration, Instant};

use coplan_core::random::SplitMix64;
use coplan_core::{
    execute, Answer, AnswerSource, Costs, Endpoint, ExecError, Method, Mission, ObjectKind,
    PlanLimits, Scene, Solver,
};
use serde::{Deserialize, Serialize};
use serde_json::json;

use crate::backend::{Choice, LanguageModel, Tool, Usage};
use crate::human::{Human, Question, Topic, Truth};
use crate::kb::KnowledgeBase;
use crate::prototype::{Prototype, Step, TargetDescription};
use crate::DialogueError;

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
    /// Parses a strategy name.
    pub fn parse(s: &str) -> Option<Strategy> {
        match s {
            "proposed" => Some(Strategy::Proposed),
            "passive" => Some(Strategy::Passive),
            "exhaustive" => Some(Strategy::Exhaustive),
            "optimistic" => Some(Strategy::Optimistic),
            _ => None,
        }
    }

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
        }
    }
}

/// Receives every event of a session as it happens (the `--record` file).
pub trait Recorder {
    /// Records one event; implementations flush before returning.
    fn record(&mut self, event: &serde_json::Value) -> Result<(), DialogueError>;
}

/// A recorder that drops everything.
pub struct NoRecord;

impl Recorder for NoRecord {
    fn record(&mut self, _event: &serde_json::Value) -> Result<(), DialogueError> {
        Ok(())
    }
}

/// One line of the transcript.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Turn {
    /// `robot` or `human`.
    pub speaker: String,
    /// The words.
    pub text: String,
    /// `target` or `obstacle` for questions and answers.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub about: Option<String>,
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
    /// Σ λ1 + |U|·λ2 over every question asked.
    pub interaction_cost: f64,
    /// The query policy's expected cost for the obstacles (proposed only).
    pub expected_obstacle_cost: Option<f64>,
    /// Whether the obstacle policy was exact.
    pub exact: bool,
    /// Language-model usage.
    pub usage: Usage,
    /// Wall time spent planning, excluding time waiting for the human, milliseconds.
    pub planning_time_ms: f64,
}

impl Metrics {
    /// Total questions.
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
}

/// How a plan fares against the truth.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Every target the truth knows was chosen right.
    pub targets_correct: bool,
    /// Every path passes only through objects that are truly passable.
    pub safe: bool,
    /// Every leg has a path.
    pub complete: bool,
    /// Every leg of the chosen route has a safe path under the truth (an oracle that knows every
    /// object). When it does not, the right outcome for that leg is "no safe path".
    pub feasible: bool,
    /// The right targets, and per leg a safe path where one exists and none where none does.
    pub success: bool,
}

/// Scores an outcome against the truth (objects the truth does not mention count as blocked).
pub fn evaluate(scene: &Scene, outcome: &Outcome, truth: &Truth) -> Evaluation {
    let targets_correct = outcome.targets.iter().all(|t| {
        truth
            .target_of(&t.description, t.item.as_deref())
            .is_none_or(|o| o == t.object)
    });
    let leg_safe = |l: &LegOut| {
        l.path.as_ref().is_none_or(|p| {
            p.hypothesis
                .iter()
                .all(|o| truth.passable.get(o).copied().unwrap_or(false))
        })
    };
    let safe = outcome.legs.iter().all(leg_safe);
    let complete = outcome.complete();
    // The oracle: the chosen route on the scene with every uncertain object set to its truth.
    let mut oracle = scene.clone();
    for o in oracle.objects.iter_mut() {
        if o.kind() == ObjectKind::Uncertain {
            o.passable = if truth.passable.get(&o.id).copied().unwrap_or(false) {
                1.0
            } else {
                0.0
            };
        }
    }
    let endpoint = |name: &str| match oracle.object_index(name) {
        Some(i) if name != "start" => Endpoint::Object(i),
        _ => Endpoint::Point(scene.robot.start),
    };
    let feasible_legs: Vec<bool> = outcome
        .legs
        .iter()
        .map(|l| {
            coplan_core::plan_leg(
                &oracle,
                endpoint(&l.from),
                endpoint(&l.to),
                PlanLimits::default(),
            )
            .map(|leg| !leg.set.candidates.is_empty())
            .unwrap_or(false)
        })
        .collect();
    let feasible = feasible_legs.iter().all(|&f| f);
    let legs_right = outcome.legs.iter().zip(&feasible_legs).all(|(l, &f)| {
        if f {
            l.path.is_some() && leg_safe(l)
        } else {
            l.path.is_none()
        }
    });
    Evaluation {
        targets_correct,
        safe,
        complete,
        feasible,
        success: targets_correct && legs_right,
    }
}

/// FNV-1a 64-bit digest of the scene's canonical JSON, for records.
pub fn scene_digest(scene: &Scene) -> String {
    format!("fnv1a64:{:016x}", fnv1a64(&scene.to_json()))
}

/// The FNV-1a 64-bit hash of a text (for digests and fingerprints, not security).
pub fn fnv1a64(text: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// Shared state of a running session.
struct Ctx<'a> {
    scene: &'a Scene,
    model: &'a mut dyn LanguageModel,
    human: &'a mut dyn Human,
    recorder: &'a mut dyn Recorder,
    config: Config,
    kb: KnowledgeBase,
    transcript: Vec<Turn>,
    metrics: Metrics,
    waiting: Duration,
}

impl Ctx<'_> {
    fn say(&mut self, speaker: &str, text: &str, about: Option<&str>) -> Result<(), DialogueError> {
        self.transcript.push(Turn {
            speaker: speaker.into(),
            text: text.into(),
            about: about.map(str::to_string),
        });
        self.recorder.record(&json!({
            "event": "turn", "speaker": speaker, "text": text, "about": about
        }))
    }

    fn record_kb(&mut self) -> Result<(), DialogueError> {
        let kb = serde_json::to_value(&self.kb).expect("the knowledge base serialises");
        self.recorder.record(&json!({"event": "kb", "kb": kb}))
    }

    /// Asks a question, counting its cost, and returns the answer.
    fn ask(&mut self, q: &Question, verified: usize) -> Result<String, DialogueError> {
        let about = match q.topic {
            Topic::Target { .. } => "target",
            Topic::Passability { .. } => "obstacle",
        };
        self.say("robot", &q.text, Some(about))?;
        self.recorder
            .record(&json!({"event": "question", "question": q}))?;
        match q.topic {
            Topic::Target { .. } => self.metrics.target_queries += 1,
            Topic::Passability { .. } => self.metrics.traversability_queries += 1,
        }
        self.metrics.objects_verified += verified;
        self.metrics.interaction_cost += self.config.costs.batch(verified);
        let started = Instant::now();
        let answer = self.human.ask(q)?;
        self.waiting += started.elapsed();
        self.say("human", &answer, Some(about))?;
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

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

fn apply_tool(
    tool: Tool,
    cands: &[usize],
    scene: &Scene,
    robot: [f64; 2],
    rng: &mut SplitMix64,
) -> Option<(usize, String)> {
    let centre = |i: usize| scene.objects[i].rect().centre();
    let key = |f: &dyn Fn(usize) -> f64| -> usize {
        // Minimum of f, ties to the earlier candidate.
        let mut best = cands[0];
        for &c in &cands[1..] {
            if f(c) < f(best) {
                best = c;
            }
        }
        best
    };
    let reference = |from: Option<usize>| from.map_or(robot, centre);
    Some(match tool {
        Tool::None => return None,
        Tool::Nearest { from } => {
            let r = reference(from);
            (key(&|i| dist(centre(i), r)), "tool:nearest".into())
        }
        Tool::Farthest { from } => {
            let r = reference(from);
            (key(&|i| -dist(centre(i), r)), "tool:farthest".into())
        }
        Tool::Largest => (
            key(&|i| -scene.objects[i].rect().area()),
            "tool:largest".into(),
        ),
        Tool::Smallest => (
            key(&|i| scene.objects[i].rect().area()),
            "tool:smallest".into(),
        ),
        Tool::Leftmost => (key(&|i| centre(i)[0]), "tool:leftmost".into()),
        Tool::Rightmost => (key(&|i| -centre(i)[0]), "tool:rightmost".into()),
        Tool::Random => (cands[rng.below(cands.len())], "random".into()),
    })
}

/// Runs one session.
pub fn run_session(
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
    };
    cx.recorder.record(&json!({
        "event": "session",
        "scene_digest": scene_digest(scene),
        "instruction": instruction,
        "strategy": config.strategy.name(),
        "backend": cx.model.name(),
        "tau": config.tau,
        "query_cost": config.costs.query,
        "verify_cost": config.costs.verify,
        "seed": config.seed,
    }))?;
    cx.say("human", instruction, None)?;
    let prototype = cx.model.prototype(instruction, scene, &cx.kb)?;
    cx.recorder
        .record(&json!({"event": "prototype", "prototype": prototype}))?;

    // Targets.
    let mut rng = SplitMix64::new(config.seed);
    let mut targets = Vec::new();
    let mut route = vec![Endpoint::Point(scene.robot.start)];
    let mut here = scene.robot.start;
    for (k, step) in prototype.steps.iter().enumerate() {
        match step {
            Step::Navigate { target } => {
                let t = resolve_target(&mut cx, k, target, here, &mut rng)?;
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

    // Obstacles.
    let mut note = None;
    let legs = match config.strategy {
        Strategy::Proposed => {
            let known = scene_with_knowledge(scene, &cx.kb, false);
            let mission =
                Mission::plan(&known, &route, config.limits).map_err(DialogueError::Plan)?;
            let mut solver = Solver::new(&mission.problem, config.costs)
                .map_err(DialogueError::Policy)?
                .exact_limit(config.exact_limit);
            let expected = solver.solve(mission.problem.initial_belief());
            cx.metrics.expected_obstacle_cost = Some(expected);
            cx.metrics.exact = matches!(solver.method(), Method::Exact);
            if let Method::Greedy(why) = solver.method() {
                note = Some(format!("greedy query policy: {why}"));
            }
            let run = {
                let mut source = Source {
                    cx: &mut cx,
                    failure: None,
                };
                let r = execute(&mut solver, &mut source);
                if let Some(e) = source.failure.take() {
                    return Err(e);
                }
                r.map_err(|e| DialogueError::Human(e.to_string()))?
            };
            legs_out(scene, &mission, &route, &run.outcomes)
        }
        Strategy::Passive => {
            cx.metrics.exact = true;
            plan_without_assumptions(scene, &cx.kb, &route, config.limits)?
        }
        Strategy::Optimistic => {
            cx.metrics.exact = true;
            loop {
                let known = scene_with_knowledge(scene, &cx.kb, false);
                let mission =
                    Mission::plan(&known, &route, config.limits).map_err(DialogueError::Plan)?;
                // The first leg whose cheapest route still assumes something: ask about the
                // first uncertain object along it.
                let next = mission.legs.iter().find_map(|leg| {
                    let c = leg.set.candidates.first()?;
                    if c.hyp.is_empty() {
                        return None;
                    }
                    let bit = c.cells[1..]
                        .iter()
                        .find_map(|&cell| {
                            let h = leg.grid.unc(cell).0 & c.hyp.0;
                            (h != 0).then(|| h.trailing_zeros() as usize)
                        })
                        .unwrap_or(c.hyp.0.trailing_zeros() as usize);
                    Some(leg.grid.uncertain_objects()[bit])
                });
                match next {
                    Some(o) => {
                        let answers = ask_passability(&mut cx, &[o])?;
                        learn(&mut cx, &[o], &answers);
                        cx.record_kb()?;
                    }
                    None => {
                        let outcomes: Vec<Option<usize>> = mission
                            .legs
                            .iter()
                            .map(|l| (!l.set.candidates.is_empty()).then_some(0))
                            .collect();
                        break legs_out(scene, &mission, &route, &outcomes);
                    }
                }
            }
        }
        Strategy::Exhaustive => {
            let uncertain: Vec<usize> = (0..scene.objects.len())
                .filter(|&i| scene.objects[i].kind() == ObjectKind::Uncertain)
                .filter(|&i| {
                    let id = &scene.objects[i].id;
                    !cx.kb.passable.contains_key(id) && !cx.kb.unknown.contains(id)
                })
                .collect();
            for o in uncertain {
                let answers = ask_passability(&mut cx, &[o])?;
                learn(&mut cx, &[o], &answers);
            }
            cx.record_kb()?;
            cx.metrics.exact = true;
            plan_without_assumptions(scene, &cx.kb, &route, config.limits)?
        }
    };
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
        metrics: cx.metrics,
        note,
    };
    cx.recorder.record(&json!({
        "event": "plan",
        "legs": outcome.legs,
        "targets": outcome.targets,
        "metrics": outcome.metrics,
    }))?;
    Ok(outcome)
}

/// Plans the route with what is known and every other uncertain object blocked: each leg's path
/// (if any) assumes nothing.
fn plan_without_assumptions(
    scene: &Scene,
    kb: &KnowledgeBase,
    route: &[Endpoint],
    limits: PlanLimits,
) -> Result<Vec<LegOut>, DialogueError> {
    let known = scene_with_knowledge(scene, kb, true);
    let mission = Mission::plan(&known, route, limits).map_err(DialogueError::Plan)?;
    let outcomes: Vec<Option<usize>> = mission
        .legs
        .iter()
        .map(|l| l.set.candidates.iter().position(|c| c.hyp.is_empty()))
        .collect();
    Ok(legs_out(scene, &mission, route, &outcomes))
}

/// The scene with knowledge applied: known passable objects become free, known blocked or
/// unknown ones certain obstacles; with `all_blocked`, every remaining uncertain object too.
fn scene_with_knowledge(scene: &Scene, kb: &KnowledgeBase, all_blocked: bool) -> Scene {
    let mut s = scene.clone();
    for o in s.objects.iter_mut() {
        if o.kind() != ObjectKind::Uncertain {
            continue;
        }
        if let Some(&p) = kb.passable.get(&o.id) {
            o.passable = if p { 1.0 } else { 0.0 };
        } else if kb.unknown.contains(&o.id) || all_blocked {
            o.passable = 0.0;
        }
    }
    s
}

fn legs_out(
    scene: &Scene,
    mission: &Mission,
    route: &[Endpoint],
    outcomes: &[Option<usize>],
) -> Vec<LegOut> {
    let label = |e: &Endpoint| match e {
        Endpoint::Object(i) => scene.objects[*i].id.clone(),
        Endpoint::Point(_) => "start".into(),
    };
    mission
        .legs
        .iter()
        .zip(outcomes)
        .zip(route.windows(2))
        .map(|((leg, o), w)| LegOut {
            from: label(&w[0]),
            to: label(&w[1]),
            path: o.map(|c| {
                let c = &leg.set.candidates[c];
                PathOut {
                    waypoints: c.waypoints.clone(),
                    length: c.length,
                    cost: c.cost,
                    hypothesis: leg
                        .hyp_objects(c.hyp)
                        .into_iter()
                        .map(|i| scene.objects[i].id.clone())
                        .collect(),
                }
            }),
        })
        .collect()
}

fn resolve_target(
    cx: &mut Ctx<'_>,
    step: usize,
    target: &TargetDescription,
    robot: [f64; 2],
    rng: &mut SplitMix64,
) -> Result<ResolvedTarget, DialogueError> {
    let scene = cx.scene;
    let mut asked_with_answer = false;
    let mut attempt: u8 = 0;
    loop {
        let g = cx.model.ground(target, scene, &cx.kb)?;
        if g.priors.len() != scene.objects.len()
            || g.priors
                .iter()
                .any(|p| !p.is_finite() || *p < 0.0 || *p > 1.0)
        {
            return Err(DialogueError::Backend(format!(
                "grounding of \"{}\" returned {} priors for {} objects (or a value outside [0, 1])",
                target.text,
                g.priors.len(),
                scene.objects.len()
            )));
        }
        let cands: Vec<usize> = (0..scene.objects.len())
            .filter(|&i| g.priors[i] >= cx.config.tau)
            .collect();
        let listed: Vec<(String, f64)> = cands
            .iter()
            .map(|&i| (scene.objects[i].id.clone(), g.priors[i]))
            .collect();
        let done = |object: usize, how: &str| ResolvedTarget {
            step,
            description: target.text.clone(),
            item: target.item.clone(),
            object: scene.objects[object].id.clone(),
            how: how.into(),
            candidates: listed.clone(),
        };
        match cands.len() {
            0 => {
                let mut labels: Vec<String> = scene.objects.iter().map(|o| o.describe()).collect();
                labels.sort();
                labels.dedup();
                return Err(DialogueError::NoMatch {
                    description: target.text.clone(),
                    known: labels,
                });
            }
            1 => {
                let how = if asked_with_answer {
                    "question"
                } else if g.priors[cands[0]] >= 1.0
                    && (target
                        .item
                        .as_ref()
                        .is_some_and(|i| cx.kb.item_location.contains_key(i))
                        || cx.kb.target.contains_key(&target.text))
                {
                    "knowledge"
                } else {
                    "unique"
                };
                return Ok(done(cands[0], how));
            }
            _ => {}
        }
        match cx.config.strategy {
            Strategy::Passive => {
                // The most probable, ties broken by distance from the robot.
                let mut best = cands[0];
                for &c in &cands[1..] {
                    let (pb, pc) = (g.priors[best], g.priors[c]);
                    let closer = dist(scene.objects[c].rect().centre(), robot)
                        < dist(scene.objects[best].rect().centre(), robot);
                    if pc > pb || (pc == pb && closer) {
                        best = c;
                    }
                }
                return Ok(done(best, "most probable"));
            }
            Strategy::Proposed | Strategy::Optimistic => {
                if let Some((o, how)) = apply_tool(g.tool, &cands, scene, robot, rng) {
                    return Ok(done(o, &how));
                }
            }
            Strategy::Exhaustive => {
                if g.tool == Tool::Random {
                    if let Some((o, how)) = apply_tool(g.tool, &cands, scene, robot, rng) {
                        return Ok(done(o, &how));
                    }
                }
            }
        }
        if attempt > MAX_REPHRASE {
            return Err(DialogueError::TargetUnresolved {
                description: target.text.clone(),
            });
        }
        let options = cx.list(&cands, "or");
        let text = match (attempt, &target.item) {
            (0, Some(item)) => format!("Which one has the {item}: {options}?"),
            (0, None) => format!("Which one do you mean by \"{}\": {options}?", target.text),
            (1, _) => {
                format!("Sorry, I did not catch that. Please name one: {options} (or say \"any\").")
            }
            _ => format!("Just say which one: {options}."),
        };
        let q = Question {
            text: text.clone(),
            topic: Topic::Target {
                description: target.text.clone(),
                item: target.item.clone(),
                candidates: cands.iter().map(|&i| scene.objects[i].id.clone()).collect(),
            },
            attempt,
        };
        let answer = cx.ask(&q, 1)?;
        match cx.model.interpret_choice(&text, &answer, &cands, scene)? {
            Choice::Object(o) if cands.contains(&o) => {
                let id = scene.objects[o].id.clone();
                match &target.item {
                    Some(item) => {
                        cx.kb.item_location.insert(item.clone(), id);
                    }
                    None => {
                        cx.kb.target.insert(target.text.clone(), id);
                    }
                }
                asked_with_answer = true;
                cx.record_kb()?;
            }
            Choice::Any => {
                if !cx.kb.any_will_do.contains(&target.text) {
                    cx.kb.any_will_do.push(target.text.clone());
                }
                cx.record_kb()?;
                if let Some((o, how)) = apply_tool(Tool::Random, &cands, scene, robot, rng) {
                    let id = scene.objects[o].id.clone();
                    cx.kb.target.insert(target.text.clone(), id);
                    return Ok(done(o, &how));
                }
            }
            _ => attempt += 1,
        }
    }
}

fn ask_passability(cx: &mut Ctx<'_>, objects: &[usize]) -> Result<Vec<Answer>, DialogueError> {
    let scene = cx.scene;
    let mut answers: Vec<Option<Answer>> = vec![None; objects.len()];
    let mut attempt: u8 = 0;
    while attempt <= MAX_REPHRASE {
        let open: Vec<usize> = (0..objects.len())
            .filter(|&k| answers[k].is_none())
            .collect();
        if open.is_empty() {
            break;
        }
        let objs: Vec<usize> = open.iter().map(|&k| objects[k]).collect();
        let list = cx.list(&objs, "and");
        let text = match attempt {
            0 => format!("Can I fly through {list}?"),
            1 => format!(
                "Sorry, I did not understand. Is it safe to fly through {list}? Please answer yes or no{}.",
                if objs.len() > 1 { " for each" } else { "" }
            ),
            _ => format!(
                "Just yes or no{}: can I pass through {list}?",
                if objs.len() > 1 { ", one per object" } else { "" }
            ),
        };
        let q = Question {
            text: text.clone(),
            topic: Topic::Passability {
                objects: objs.iter().map(|&i| scene.objects[i].id.clone()).collect(),
            },
            attempt,
        };
        let answer = cx.ask(&q, objs.len())?;
        let read = cx
            .model
            .interpret_passability(&text, &answer, &objs, scene)?;
        if read.len() != objs.len() {
            return Err(DialogueError::Backend(format!(
                "the answer interpreter returned {} readings for {} objects",
                read.len(),
                objs.len()
            )));
        }
        for (k, r) in open.iter().zip(read) {
            answers[*k] = r;
        }
        attempt += 1;
    }
    Ok(answers
        .into_iter()
        .map(|a| a.unwrap_or(Answer::Unknown))
        .collect())
}

fn learn(cx: &mut Ctx<'_>, objects: &[usize], answers: &[Answer]) {
    for (&o, a) in objects.iter().zip(answers) {
        let id = cx.scene.objects[o].id.clone();
        match a {
            Answer::Passable => {
                cx.kb.passable.insert(id, true);
            }
            Answer::Blocked => {
                cx.kb.passable.insert(id, false);
            }
            Answer::Unknown => {
                if !cx.kb.unknown.contains(&id) {
                    cx.kb.unknown.push(id);
                }
            }
        }
    }
}

/// The query policy's answer source: batches become questions in words.
struct Source<'c, 'a> {
    cx: &'c mut Ctx<'a>,
    failure: Option<DialogueError>,
}

impl AnswerSource for Source<'_, '_> {
    fn ask(&mut self, objects: &[&str]) -> Result<Vec<Answer>, ExecError> {
        let idx: Vec<usize> = objects
            .iter()
            .map(|id| {
                self.cx
                    .scene
                    .object_index(id)
                    .expect("policy objects are scene objects")
            })
            .collect();
        match ask_passability(self.cx, &idx) {
            Ok(a) => {
                learn(self.cx, &idx, &a);
                if let Err(e) = self.cx.record_kb() {
                    self.failure = Some(e);
                    return Err(ExecError::Source("recording failed".into()));
                }
                Ok(a)
            }
            Err(e) => {
                let msg = e.to_string();
                self.failure = Some(e);
                Err(ExecError::Source(msg))
            }
        }
    }
}
