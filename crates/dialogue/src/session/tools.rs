//! The grounding tools that tell a target's candidates apart without a question: nearest or
//! farthest (from the robot or a reference object), largest, smallest, leftmost …, or a random
//! choice when any will do.

use coplan_core::random::SplitMix64;
use coplan_core::scene::distance as dist;
use coplan_core::Scene;

use crate::backend::Tool;

/// The candidate `tool` picks among `cands` (ties to the earlier candidate) and how, or `None`
/// for [`Tool::None`].
pub(crate) fn apply_tool(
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
        Tool::Topmost => (key(&|i| -centre(i)[1]), "tool:topmost".into()),
        Tool::Bottommost => (key(&|i| centre(i)[1]), "tool:bottommost".into()),
        Tool::Random => (cands[rng.below(cands.len())], "random".into()),
    })
}
