//! The passive baseline: no questions; the most probable target (ties by distance from the
//! robot), every uncertain object treated as an obstacle.

use coplan_core::random::SplitMix64;
use coplan_core::scene::{distance, Point};
use coplan_core::{Endpoint, Scene};

use super::decide::Decide;
use crate::backend::Grounding;
use crate::session::context::Ctx;
use crate::session::legs::plan_without_assumptions;
use crate::session::outcome::LegOut;
use crate::DialogueError;

/// No questions: the most probable target, uncertain objects blocked.
pub(super) struct Passive;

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
