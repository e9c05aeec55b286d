//! The exhaustive baseline: a question for every ambiguous target and for every uncertain
//! object of the map, one question each, then the plan.

use coplan_core::random::SplitMix64;
use coplan_core::scene::Point;
use coplan_core::{Endpoint, ObjectKind, Scene};

use super::decide::Decide;
use crate::backend::{Grounding, Tool};
use crate::session::context::Ctx;
use crate::session::legs::plan_without_assumptions;
use crate::session::outcome::LegOut;
use crate::session::passability::{ask_passability, learn};
use crate::session::tools::apply_tool;
use crate::DialogueError;

/// A question for every ambiguity and every uncertain object.
pub(super) struct Exhaustive;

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
