//! The optimistic baseline: targets as proposed; obstacles assumed passable until asked, one at
//! a time, about the first uncertain object on the cheapest route, then planned again.

use coplan_core::random::SplitMix64;
use coplan_core::scene::Point;
use coplan_core::{Endpoint, Mission, Scene};

use super::decide::Decide;
use crate::backend::Grounding;
use crate::session::context::Ctx;
use crate::session::legs::{legs_out, scene_with_knowledge};
use crate::session::outcome::LegOut;
use crate::session::passability::{ask_passability, learn};
use crate::session::tools::apply_tool;
use crate::DialogueError;

/// Targets as proposed; obstacles assumed passable until asked, one at a time.
pub(super) struct Optimistic;

impl Decide for Optimistic {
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
        cx.metrics.exact = true;
        loop {
            let known = scene_with_knowledge(scene, &cx.knowledge(), false);
            let mission = Mission::plan_on(scene, &known, route, cx.config.limits)
                .map_err(DialogueError::Plan)?;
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
                    return Ok(legs_out(scene, &known, &mission, route, &outcomes));
                }
            }
        }
    }
}
