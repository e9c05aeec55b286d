//! The paper's method: targets by the tool the words call for, then questions; obstacles by the
//! core's exact joint query policy, one batch at a time (each batch a question in words).

use coplan_core::random::SplitMix64;
use coplan_core::scene::Point;
use coplan_core::{Endpoint, Method, Mission, Run, Scene, Solver};

use super::decide::Decide;
use crate::backend::Grounding;
use crate::session::context::Ctx;
use crate::session::legs::{legs_out, scene_with_knowledge};
use crate::session::outcome::LegOut;
use crate::session::passability::{ask_passability, learn};
use crate::session::tools::apply_tool;
use crate::DialogueError;

/// The paper's method: tools first, then questions; the exact joint query policy.
pub(super) struct Proposed;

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
        let mission = Mission::plan_on(scene, &known, route, cx.config.limits)
            .map_err(DialogueError::Plan)?;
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
        Ok(legs_out(scene, &known, &mission, route, &outcomes))
    }
}
