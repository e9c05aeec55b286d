//! Planning the legs with what is known: the scene with the knowledge base applied (known
//! passable objects free, known blocked or unknown ones obstacles), and the legs as the session
//! reports them.

use coplan_core::speed::SpeedModel;
use coplan_core::{Endpoint, Mission, ObjectKind, PlanLimits, Scene};

use crate::kb::KnowledgeBase;
use crate::session::outcome::{LegOut, PathOut};
use crate::DialogueError;

/// Plans the route with what is known and every other uncertain object blocked: each leg's path
/// (if any) assumes nothing.
pub(crate) fn plan_without_assumptions(
    scene: &Scene,
    kb: &KnowledgeBase,
    route: &[Endpoint],
    limits: PlanLimits,
) -> Result<Vec<LegOut>, DialogueError> {
    let known = scene_with_knowledge(scene, kb, true);
    let mission = Mission::plan_on(scene, &known, route, limits).map_err(DialogueError::Plan)?;
    let outcomes: Vec<Option<usize>> = mission
        .legs
        .iter()
        .map(|l| l.set.candidates.iter().position(|c| c.hyp.is_empty()))
        .collect();
    Ok(legs_out(scene, &known, &mission, route, &outcomes))
}

/// The scene with knowledge applied: known passable objects become free, known blocked or
/// unknown ones certain obstacles; with `all_blocked`, every remaining uncertain object too.
pub(crate) fn scene_with_knowledge(scene: &Scene, kb: &KnowledgeBase, all_blocked: bool) -> Scene {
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

/// The legs of `mission` along `route`, each with the candidate path `outcomes` chose. `planned`
/// is the scene the mission was planned on (knowledge applied): its objects bound the speed
/// limits, so an object answered passable does not slow the path through it.
pub(crate) fn legs_out(
    scene: &Scene,
    planned: &Scene,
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
                    speed_limits: leg.speed_limits(planned, c, SpeedModel::default()),
                }
            }),
        })
        .collect()
}
