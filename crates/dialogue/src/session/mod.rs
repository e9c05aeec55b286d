//! One mode-1 session: instruction → plan prototype → target grounding (tools or questions) →
//! joint obstacle queries → waypoint plan. The strategies of the paper's evaluation (proposed,
//! passive, exhaustive) and the optimistic baseline share everything but their decisions (the
//! crate-private `Decide` trait, one file per strategy under `strategy/`).
//!
//! [`session`] is `async`: it waits for answers through the [`Human`] seam without holding a
//! thread, so a server can keep many sessions waiting. [`run_session`] drives one session to the
//! end on the calling thread. Layout: this module is the driver and imports the others, none of
//! which imports it: `config` (settings), `events` (what is recorded), `context` (the running
//! state), `route_facts` (the instruction's "avoid X" / "through X"), `targets` (settling each
//! target; `tools` the grounding tools), `readback` (the plan read back when uncertain, by
//! `coverage`), `strategy/` (the obstacle phase of each strategy, asking through
//! `passability`, planning through `legs`), `safety` (the answer rule), `outcome` and
//! `evaluate` (scoring an outcome against the truth), `replay` (a recording read back).

mod config;
mod context;
mod coverage;
mod evaluate;
mod events;
mod legs;
mod outcome;
mod passability;
mod readback;
pub mod replay;
mod route_facts;
pub mod safety;
mod strategy;
mod targets;
mod tools;

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use coplan_core::random::SplitMix64;
use coplan_core::{Endpoint, Scene};

use crate::backend::LanguageModel;
use crate::human::Human;
use crate::kb::KnowledgeBase;
use crate::prototype::{Prototype, Step};
use crate::DialogueError;
use context::Ctx;
use readback::Checked;

pub use config::{check_tau, Config, Strategy, TauOutOfRange, DEFAULT_TAU, MAX_REPHRASE};
pub use evaluate::{evaluate, evaluate_with, fnv1a64, scene_digest, Evaluation};
pub use events::{Event, NoRecord, Recorder, SessionInfo};
pub use outcome::{
    About, LegOut, LegSummary, Metrics, Outcome, PathOut, PlanSummary, ResolvedTarget, Speaker,
    TargetSummary, Turn,
};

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

/// One session: the instruction read into a prototype, every target settled, the plan read back
/// when uncertain (a correction read again), the obstacles settled by the strategy, the legs
/// planned. The future waits only inside [`Human::ask`].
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
        said: instruction.to_string(),
    };
    header(&mut cx, instruction)?;
    let mut prototype = readback::read_instruction(&mut cx, instruction)?;
    let mut rng = SplitMix64::new(config.seed);
    let mut refusals: u8 = 0;
    let (targets, route) = loop {
        let learnt_before = cx.kb.clone();
        cx.route.clear();
        let (targets, route) = settle_targets(&mut cx, &mut prototype, &mut rng).await?;
        no_landing_on_the_living(cx.scene, &prototype, &targets)?;
        cx.record_kb()?;
        match readback::read_back_plan(&mut cx, &prototype, &targets, refusals).await? {
            Checked::Confirmed => break (targets, route),
            Checked::Refused { plan, reply } => {
                // What this reading learnt goes with it; the correction is read afresh.
                refusals += 1;
                cx.kb = learnt_before;
                prototype = readback::corrected(&mut cx, &prototype, plan, &reply, refusals)?;
            }
        }
    };
    let legs = strategy::obstacles(config.strategy, &mut cx, &route).await?;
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

/// Refuses a plan that would land the robot on a person or an animal, whatever the backend: a
/// landing right after a leg that ends over a living being's centre (a lying person, a dog: low
/// enough to be approached from above, `coplan_core::approach`). A landing beside a standing
/// person is beside it already.
fn no_landing_on_the_living(
    scene: &Scene,
    prototype: &Prototype,
    targets: &[ResolvedTarget],
) -> Result<(), DialogueError> {
    use coplan_core::approach::{approach, Approach};
    let mut last = None;
    let mut k = 0;
    for step in &prototype.steps {
        match step {
            Step::Navigate { .. } => {
                last = targets.get(k).and_then(|t| scene.object_index(&t.object));
                k += 1;
            }
            Step::ReturnToStart => last = None,
            Step::Land => {
                let Some(i) = last else { continue };
                let o = &scene.objects[i];
                if coplan_core::lexicon::is_living(&o.label)
                    && approach(scene, o) == Approach::Above
                {
                    return Err(DialogueError::BadPlan {
                        reason: format!(
                            "it lands on `{}` ({}), a living being; the leg to it ends over it, so say where to land instead (\"land by the door\")",
                            o.id,
                            o.describe()
                        ),
                        plan: prototype.summary(),
                    });
                }
            }
            _ => {}
        }
    }
    Ok(())
}

/// Records the session's header and the instruction.
fn header(cx: &mut Ctx<'_>, instruction: &str) -> Result<(), DialogueError> {
    let config = cx.config;
    let info = SessionInfo {
        scene_digest: scene_digest(cx.scene),
        instruction: instruction.to_string(),
        strategy: config.strategy,
        backend: cx.model.name(),
        tau: config.tau,
        query_cost: config.costs.query,
        verify_cost: config.costs.verify,
        distance_cost: config.costs.distance,
        seed: config.seed,
        stand_off: config.limits.stand_off,
        stand_off_reach: (config.limits.stand_off_reach != coplan_core::approach::STAND_OFF_REACH)
            .then_some(config.limits.stand_off_reach),
    };
    cx.recorder.record(&Event::Session(info))?;
    cx.say(Speaker::Human, instruction, None)
}

/// Settles every target of `prototype` (after checking that each names something in the map,
/// and applying its route facts); the targets and the route through them. A target the offline
/// reader could not place yet, because it is measured from one settled here (a relation after
/// a target the robot had to ask about), is read again from where the robot then is
/// ([`crate::offline::relocate`]), and the prototype keeps that reading and its guesses.
async fn settle_targets(
    cx: &mut Ctx<'_>,
    prototype: &mut Prototype,
    rng: &mut SplitMix64,
) -> Result<(Vec<ResolvedTarget>, Vec<Endpoint>), DialogueError> {
    let scene = cx.scene;
    // Every target must name something in the map before the first question is asked: an
    // operator should not answer "which box?" only to learn that "the doctor" is not there.
    let mut grounded = Vec::new();
    for step in &prototype.steps {
        if let Step::Navigate { target } = step {
            grounded.push(Some((targets::candidates(cx, target)?, cx.kb.clone())));
        }
    }
    let mut targets = Vec::new();
    let mut route = vec![Endpoint::Point(scene.robot.start)];
    let mut here = scene.robot.start;
    route_facts::route_facts(cx, prototype).await?;
    let mut pre = grounded.into_iter();
    let mut previous: Option<usize> = None;
    let mut before: Option<coplan_core::scene::Point> = None;
    let mut named: Vec<usize> = Vec::new();
    for k in 0..prototype.steps.len() {
        match &prototype.steps[k] {
            Step::Navigate { target } => {
                let mut target = target.clone();
                let mut first = pre.next().flatten();
                if target.deferred {
                    let (read, guesses) =
                        crate::offline::relocate(&target, scene, here, before, previous, &named);
                    prototype.guesses.extend(guesses);
                    prototype.steps[k] = Step::Navigate {
                        target: read.clone(),
                    };
                    target = read;
                    first = None;
                }
                let t = targets::resolve_target(cx, k, &target, here, rng, first).await?;
                let idx = scene
                    .object_index(&t.object)
                    .expect("resolved to a scene object");
                before = Some(here);
                here = scene.objects[idx].rect().centre();
                previous = Some(idx);
                named.push(idx);
                route.push(Endpoint::Object(idx));
                targets.push(t);
            }
            Step::ReturnToStart => {
                before = Some(here);
                here = scene.robot.start;
                route.push(Endpoint::Point(scene.robot.start));
            }
            _ => {}
        }
    }
    Ok((targets, route))
}
