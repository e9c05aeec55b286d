//! The one seam the strategies differ by: [`Decide`], how a target with several candidates is
//! settled without asking (if at all), and how the route's obstacles are settled.

use coplan_core::random::SplitMix64;
use coplan_core::scene::Point;
use coplan_core::{Endpoint, Scene};

use crate::backend::Grounding;
use crate::session::context::Ctx;
use crate::session::outcome::LegOut;
use crate::DialogueError;

/// What the strategies of the paper's evaluation decide differently: how a target with several
/// candidates is settled, and how the obstacles are.
pub(crate) trait Decide {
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
