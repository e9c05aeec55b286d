//! The strategies of the paper's evaluation, one file each, behind the one [`Decide`] trait
//! (`decide`): `proposed` (the paper's method), `passive`, `exhaustive`, and the `optimistic`
//! baseline. This module only dispatches a [`Strategy`] to its implementation.

mod decide;
mod exhaustive;
mod optimistic;
mod passive;
mod proposed;

use coplan_core::random::SplitMix64;
use coplan_core::scene::Point;
use coplan_core::{Endpoint, Scene};

use crate::backend::Grounding;
use crate::session::config::Strategy;
use crate::session::context::Ctx;
use crate::session::outcome::LegOut;
use crate::DialogueError;
use decide::Decide;
use exhaustive::Exhaustive;
use optimistic::Optimistic;
use passive::Passive;
use proposed::Proposed;

/// [`Decide::settle`] of `strategy`.
pub(crate) fn settle(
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
pub(crate) async fn obstacles(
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
