//! The grounding tools that tell a target's candidates apart without a question: nearest or
//! farthest (from the robot or a reference object), largest, smallest, leftmost and rightmost
//! as seen from the robot (the frame convention of docs/dialogue.md), westernmost … on the
//! map's axes, or a random choice when any will do.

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
    // The robot-view lateral coordinate (the frame convention): cross(d0, X − p), d0 from the
    // robot towards the candidates' centroid; larger is further to the robot's left.
    let n = cands.len().max(1) as f64;
    let centroid = cands.iter().fold([0.0, 0.0], |s, &c| {
        [s[0] + centre(c)[0] / n, s[1] + centre(c)[1] / n]
    });
    let d0 = [centroid[0] - robot[0], centroid[1] - robot[1]];
    let lateral = |i: usize| {
        let x = [centre(i)[0] - robot[0], centre(i)[1] - robot[1]];
        d0[0] * x[1] - d0[1] * x[0]
    };
    Some(match tool {
        Tool::None => return None,
        Tool::Nearest { from } => {
            let r = reference(from);
            // Never the candidate the robot stands at (the target of the step before) while
            // another is left: "then the nearest worker" means another one.
            let here = |i: usize| from.is_none() && cands.len() > 1 && dist(centre(i), r) < 1e-9;
            let d = |i: usize| {
                if here(i) {
                    f64::INFINITY
                } else {
                    dist(centre(i), r)
                }
            };
            (key(&d), "tool:nearest".into())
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
        Tool::Leftmost => (key(&|i| -lateral(i)), "tool:leftmost".into()),
        Tool::Rightmost => (key(&|i| lateral(i)), "tool:rightmost".into()),
        Tool::Westmost => (key(&|i| centre(i)[0]), "tool:westmost".into()),
        Tool::Eastmost => (key(&|i| -centre(i)[0]), "tool:eastmost".into()),
        Tool::Topmost => (key(&|i| -centre(i)[1]), "tool:topmost".into()),
        Tool::Bottommost => (key(&|i| centre(i)[1]), "tool:bottommost".into()),
        Tool::Random => (cands[rng.below(cands.len())], "random".into()),
    })
}
