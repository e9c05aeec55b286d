//! The obstacle phase of each strategy: how the route's uncertain objects are settled before the
//! legs are planned. The proposed strategy runs the core's exact joint query policy one batch
//! at a time (each batch a question in words); the baselines ask about everything, about
//! nothing, or about the first uncertain object on an optimistic route.

use coplan_core::random::SplitMix64;
use coplan_core::scene::{distance, Point};
use coplan_core::speed::SpeedModel;
use coplan_core::{Answer, Endpoint, Method, Mission, ObjectKind, PlanLimits, Run, Scene, Solver};

use crate::backend::{Grounding, Tool};
use crate::human::{Claim, Topic};
use crate::kb::KnowledgeBase;
use crate::session::safety::{self, Decision};
use crate::session::targets::apply_tool;
use crate::session::{About, Ctx, LegOut, PathOut, Speaker, Strategy, MAX_REPHRASE};
use crate::DialogueError;

/// What the strategies of the paper's evaluation decide differently: how a target with several
/// candidates is settled, and how the obstacles are.
pub(super) trait Decide {
    /// Settles a target with several candidates without asking, if this strategy does; the
    /// chosen candidate and how.
    fn settle(
        &self,
        g: &Grounding,
        cands: &[usize],
        scene: &Scene,
        robot: Point,
        rng: &mut SplitMix64,
    ) -> Option<(usize, String)>;

    /// Plans the route's legs, asking about obstacles as this strategy asks.
    async fn obstacles(
        &self,
        cx: &mut Ctx<'_>,
        route: &[Endpoint],
    ) -> Result<Vec<LegOut>, DialogueError>;
}

/// The paper's method: tools first, then questions; the exact joint query policy.
struct Proposed;
/// No questions: the most probable target, uncertain objects blocked.
struct Passive;
/// A question for every ambiguity and every uncertain object.
struct Exhaustive;
/// Targets as proposed; obstacles assumed passable until asked, one at a time.
struct Optimistic;

/// [`Decide::settle`] of `strategy`.
pub(super) fn settle(
    strategy: Strategy,
    g: &Grounding,
    cands: &[usize],
    scene: &Scene,
    robot: Point,
    rng: &mut SplitMix64,
) -> Option<(usize, String)> {
    match strategy {
        Strategy::Proposed => Proposed.settle(g, cands, scene, robot, rng),
        Strategy::Passive => Passive.settle(g, cands, scene, robot, rng),
        Strategy::Exhaustive => Exhaustive.settle(g, cands, scene, robot, rng),
        Strategy::Optimistic => Optimistic.settle(g, cands, scene, robot, rng),
    }
}

/// [`Decide::obstacles`] of `strategy`.
pub(super) async fn obstacles(
    strategy: Strategy,
    cx: &mut Ctx<'_>,
    route: &[Endpoint],
) -> Result<Vec<LegOut>, DialogueError> {
    match strategy {
        Strategy::Proposed => Proposed.obstacles(cx, route).await,
        Strategy::Passive => Passive.obstacles(cx, route).await,
        Strategy::Exhaustive => Exhaustive.obstacles(cx, route).await,
        Strategy::Optimistic => Optimistic.obstacles(cx, route).await,
    }
}

impl Decide for Proposed {
    fn settle(
        &self,
        g: &Grounding,
        cands: &[usize],
        scene: &Scene,
        robot: Point,
        rng: &mut SplitMix64,
    ) -> Option<(usize, String)> {
        apply_tool(g.tool, cands, scene, robot, rng)
    }

    async fn obstacles(
        &self,
        cx: &mut Ctx<'_>,
        route: &[Endpoint],
    ) -> Result<Vec<LegOut>, DialogueError> {
        let scene = cx.scene;
        let known = scene_with_knowledge(scene, &cx.knowledge(), false);
        let mission =
            Mission::plan(&known, route, cx.config.limits).map_err(DialogueError::Plan)?;
        let mut solver = Solver::new(&mission.problem, cx.config.costs)
            .map_err(DialogueError::Policy)?
            .exact_limit(cx.config.exact_limit);
        let expected = solver.solve(mission.problem.initial_belief());
        cx.metrics.expected_obstacle_cost = Some(expected);
        cx.metrics.obstacle_cost_lower_bound = solver.lower_bound(mission.problem.initial_belief());
        cx.metrics.exact = matches!(solver.method(), Method::Exact);
        match solver.method() {
            Method::Exact => {}
            Method::Bounded(why) => {
                cx.note = Some(format!(
                    "bounded query policy (exact on the cheapest candidates): {why}"
                ))
            }
            Method::Greedy(why) => cx.note = Some(format!("greedy query policy: {why}")),
        }
        let mut run = Run::new(&mut solver);
        while let Some(batch) = run.next_batch() {
            let objects: Vec<usize> = run
                .names(&batch)
                .iter()
                .map(|id| {
                    scene
                        .object_index(id)
                        .expect("policy objects are scene objects")
                })
                .collect();
            let answers = ask_passability(cx, &objects).await?;
            learn(cx, &objects, &answers);
            cx.record_kb()?;
            run.answer(batch, answers)
                .expect("one answer per object asked");
        }
        let outcomes = run
            .finish()
            .expect("the run ends when every leg is settled")
            .outcomes;
        Ok(legs_out(scene, &mission, route, &outcomes))
    }
}

impl Decide for Passive {
    fn settle(
        &self,
        g: &Grounding,
        cands: &[usize],
        scene: &Scene,
        robot: Point,
        _rng: &mut SplitMix64,
    ) -> Option<(usize, String)> {
        // The most probable, ties broken by distance from the robot.
        let mut best = cands[0];
        for &c in &cands[1..] {
            let (pb, pc) = (g.priors[best], g.priors[c]);
            let closer = distance(scene.objects[c].rect().centre(), robot)
                < distance(scene.objects[best].rect().centre(), robot);
            if pc > pb || (pc == pb && closer) {
                best = c;
            }
        }
        Some((best, "most probable".into()))
    }

    async fn obstacles(
        &self,
        cx: &mut Ctx<'_>,
        route: &[Endpoint],
    ) -> Result<Vec<LegOut>, DialogueError> {
        cx.metrics.exact = true;
        plan_without_assumptions(cx.scene, &cx.knowledge(), route, cx.config.limits)
    }
}

impl Decide for Exhaustive {
    fn settle(
        &self,
        g: &Grounding,
        cands: &[usize],
        scene: &Scene,
        robot: Point,
        rng: &mut SplitMix64,
    ) -> Option<(usize, String)> {
        // Only "any will do" spares a question.
        if g.tool == Tool::Random {
            apply_tool(g.tool, cands, scene, robot, rng)
        } else {
            None
        }
    }

    async fn obstacles(
        &self,
        cx: &mut Ctx<'_>,
        route: &[Endpoint],
    ) -> Result<Vec<LegOut>, DialogueError> {
        let scene = cx.scene;
        let uncertain: Vec<usize> = (0..scene.objects.len())
            .filter(|&i| scene.objects[i].kind() == ObjectKind::Uncertain)
            .filter(|&i| {
                let id = &scene.objects[i].id;
                let kb = cx.knowledge();
                !kb.passable.contains_key(id) && !kb.unknown.contains(id)
            })
            .collect();
        for o in uncertain {
            let answers = ask_passability(cx, &[o]).await?;
            learn(cx, &[o], &answers);
        }
        cx.record_kb()?;
        cx.metrics.exact = true;
        plan_without_assumptions(scene, &cx.knowledge(), route, cx.config.limits)
    }
}

impl Decide for Optimistic {
    fn settle(
        &self,
        g: &Grounding,
        cands: &[usize],
        scene: &Scene,
        robot: Point,
        rng: &mut SplitMix64,
    ) -> Option<(usize, String)> {
        Proposed.settle(g, cands, scene, robot, rng)
    }

    async fn obstacles(
        &self,
        cx: &mut Ctx<'_>,
        route: &[Endpoint],
    ) -> Result<Vec<LegOut>, DialogueError> {
        let scene = cx.scene;
        cx.metrics.exact = true;
        loop {
            let known = scene_with_knowledge(scene, &cx.knowledge(), false);
            let mission =
                Mission::plan(&known, route, cx.config.limits).map_err(DialogueError::Plan)?;
            // The first leg whose cheapest route still assumes something: ask about the first
            // uncertain object along it.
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
                    let answers = ask_passability(cx, &[o]).await?;
                    learn(cx, &[o], &answers);
                    cx.record_kb()?;
                }
                None => {
                    let outcomes: Vec<Option<usize>> = mission
                        .legs
                        .iter()
                        .map(|l| (!l.set.candidates.is_empty()).then_some(0))
                        .collect();
                    return Ok(legs_out(scene, &mission, route, &outcomes));
                }
            }
        }
    }
}

/// Applies the instruction's route phrases for this mission: "avoid X" blocks every object the
/// description matches; "through X" marks X passable when the description names exactly one
/// object (read back first when the instruction was spoken), and is ignored, with a word from
/// the robot, when it names several. The robot says what it will do.
pub(super) async fn route_facts(
    cx: &mut Ctx<'_>,
    prototype: &crate::prototype::Prototype,
) -> Result<(), DialogueError> {
    let scene = cx.scene;
    for c in &prototype.route {
        let target = crate::prototype::TargetDescription {
            text: c.description.clone(),
            item: None,
        };
        let (_, cands) = super::targets::candidates(cx, &target)?;
        let ids: Vec<String> = cands.iter().map(|&i| scene.objects[i].id.clone()).collect();
        if !c.passable {
            for id in &ids {
                cx.route.insert(id.clone(), false);
            }
            let text = format!("I will avoid {}.", cx.list(&cands, "and"));
            cx.say(Speaker::Robot, &text, Some(About::Obstacle))?;
            continue;
        }
        let [only] = cands[..] else {
            let text = format!(
                "You said I can fly through {}, but that could be {}: I will not assume any of them is passable.",
                c.description,
                cx.list(&cands, "or")
            );
            cx.say(Speaker::Robot, &text, Some(About::Obstacle))?;
            continue;
        };
        let vouched = if cx.config.spoken_instruction {
            let q = cx.question(
                format!(
                    "I understood that I can fly through {}. Is that right?",
                    cx.list(&[only], "and")
                ),
                Topic::ReadBack {
                    claim: Claim::Passable {
                        objects: vec![ids[0].clone()],
                    },
                },
                0,
            );
            let reply = cx.ask(&q, 1).await?;
            safety::confirms(&reply)
        } else {
            true
        };
        if vouched {
            cx.route.insert(ids[0].clone(), true);
            let text = format!(
                "As you said, I will treat {} as passable.",
                cx.list(&[only], "and")
            );
            cx.say(Speaker::Robot, &text, Some(About::Obstacle))?;
        }
    }
    Ok(())
}

/// Asks about `objects` until each is settled, through the safety rule ([`safety::decide`]):
/// unreadable ones are asked again in other words (at most [`MAX_REPHRASE`] times), hedged or
/// spoken passables are read back, and whatever stays unsettled, or the operator cannot judge,
/// is treated as blocked, which the robot says.
pub(super) async fn ask_passability(
    cx: &mut Ctx<'_>,
    objects: &[usize],
) -> Result<Vec<Answer>, DialogueError> {
    let scene = cx.scene;
    let mut settled: Vec<Option<Answer>> = vec![None; objects.len()];
    let mut attempt: u8 = 0;
    while attempt <= MAX_REPHRASE {
        let open: Vec<usize> = (0..objects.len())
            .filter(|&k| settled[k].is_none())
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
        let ids: Vec<String> = objs.iter().map(|&i| scene.objects[i].id.clone()).collect();
        let q = cx.question(
            text.clone(),
            Topic::Passability {
                objects: ids.clone(),
            },
            attempt,
        );
        let reply = cx.ask(&q, objs.len()).await?;
        let read = cx
            .model
            .interpret_passability(&text, &reply.text, &objs, scene)?;
        if read.len() != objs.len() {
            return Err(DialogueError::Backend(format!(
                "the answer interpreter returned {} readings for {} objects",
                read.len(),
                objs.len()
            )));
        }
        let mut read_back = Vec::new();
        for (&k, r) in open.iter().zip(read) {
            match safety::decide(r, reply.spoken) {
                Decision::Passable => settled[k] = Some(Answer::Passable),
                Decision::Blocked => settled[k] = Some(Answer::Blocked),
                Decision::Unknown => settled[k] = Some(Answer::Unknown),
                Decision::ReadBack => read_back.push(k),
                Decision::AskAgain => {}
            }
        }
        if !read_back.is_empty() {
            let objs: Vec<usize> = read_back.iter().map(|&k| objects[k]).collect();
            let q = cx.question(
                format!(
                    "I understood that I can fly through {}. Is that right?",
                    cx.list(&objs, "and")
                ),
                Topic::ReadBack {
                    claim: Claim::Passable {
                        objects: objs.iter().map(|&i| scene.objects[i].id.clone()).collect(),
                    },
                },
                attempt,
            );
            let reply = cx.ask(&q, objs.len()).await?;
            if safety::confirms(&reply) {
                for k in read_back {
                    settled[k] = Some(Answer::Passable);
                }
            }
            // Not confirmed: still open, asked again.
        }
        attempt += 1;
    }
    let answers: Vec<Answer> = settled
        .into_iter()
        .map(|a| a.unwrap_or(Answer::Unknown))
        .collect();
    let unknown: Vec<usize> = objects
        .iter()
        .zip(&answers)
        .filter(|(_, a)| **a == Answer::Unknown)
        .map(|(&o, _)| o)
        .collect();
    if !unknown.is_empty() {
        let text = format!("I'll treat {} as blocked.", cx.list(&unknown, "and"));
        cx.say(Speaker::Robot, &text, Some(About::Obstacle))?;
    }
    Ok(answers)
}

pub(super) fn learn(cx: &mut Ctx<'_>, objects: &[usize], answers: &[Answer]) {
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
        // "Avoid the smoke" blocks even an object the map thinks free.
        if o.kind() == ObjectKind::Free && kb.passable.get(&o.id) == Some(&false) {
            o.passable = 0.0;
        }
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
                    speed_limits: leg.speed_limits(scene, c, SpeedModel::default()),
                }
            }),
        })
        .collect()
}
