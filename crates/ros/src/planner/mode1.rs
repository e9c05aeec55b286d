//! Mode 1 of the planner node: the dialogue session (it runs on its own thread, since a session
//! blocks while it waits for an answer; its questions and its outcome come back over a channel),
//! the plan as one path per leg, and leg-following: the next leg goes out when the robot's pose
//! reaches the current leg's end.

use std::sync::mpsc::{self, Receiver};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use coplan_core::scene::{distance, Point};
use coplan_core::Scene;
use coplan_dialogue::{
    channel, run_session, Answerer, Config, DialogueError, KnowledgeBase, NoRecord, Outcome,
};

use super::io::{status, Clock, Model, Output};
use crate::config::{RosConfig, TopicKey};
use crate::events::{PlanFrom, PlannerEvent, Refusal};
use crate::limits;
use crate::msg::{Path, PoseStamped, Time};

enum SessionEvent {
    Question(String),
    Done(Box<Result<Outcome, DialogueError>>),
}

/// The dialogue running on its thread: its questions and outcome, and where answers go.
struct Session {
    events: Receiver<SessionEvent>,
    answers: Answerer,
}

/// The mode-1 plan being flown: its legs' waypoints and the leg flown now.
struct Flight {
    legs: Vec<Vec<Point>>,
    current: usize,
}

/// Mode 1's state: the map, the dialogue's settings and what the operator said so far, the
/// dialogue running (if any) and the plan being flown (if any).
pub(super) struct Mode1 {
    scene: Option<Scene>,
    session_cfg: Config,
    kb: Arc<Mutex<KnowledgeBase>>,
    answer_timeout: Duration,
    arrive_radius: f64,
    session: Option<Session>,
    flight: Option<Flight>,
}

impl Mode1 {
    /// Mode 1 on `scene` (none until one arrives) with the session settings `session_cfg`,
    /// questions waiting `answer_timeout` and legs reached within `arrive_radius` metres.
    pub(super) fn new(
        scene: Option<Scene>,
        session_cfg: Config,
        answer_timeout: Duration,
        arrive_radius: f64,
    ) -> Mode1 {
        Mode1 {
            scene,
            session_cfg,
            kb: Arc::new(Mutex::new(KnowledgeBase::default())),
            answer_timeout,
            arrive_radius,
            session: None,
            flight: None,
        }
    }

    /// The costs and τ of the next dialogue (a running one keeps its own).
    pub(super) fn set_costs(&mut self, costs: coplan_core::Costs, tau: f64) {
        self.session_cfg.costs = costs;
        self.session_cfg.tau = tau;
    }

    /// Whether a dialogue runs.
    pub(super) fn in_session(&self) -> bool {
        self.session.is_some()
    }

    /// Whether a plan is being flown.
    pub(super) fn flying(&self) -> bool {
        self.flight.is_some()
    }

    /// An instruction: a dialogue on its own thread with `model`, planning from `robot` (else
    /// the scene's start).
    pub(super) fn instruction(
        &mut self,
        text: String,
        model: &Arc<Mutex<Option<Model>>>,
        config: &RosConfig,
        robot: Option<Point>,
    ) -> Vec<Output> {
        if self.session.is_some() {
            return vec![status(PlannerEvent::Busy {
                instruction: limits::echo(&text),
                message: "a dialogue is running; answer its question first".into(),
                suppressed: None,
            })];
        }
        let Some(scene) = &self.scene else {
            return vec![status(PlannerEvent::Error {
                kind: Some(Refusal::NoScene),
                message: format!(
                    "no scene yet: start the planner with --scene or publish the scene JSON on {}",
                    config.topic(TopicKey::Scene).name
                ),
                instruction: Some(limits::echo(&text)),
                suppressed: None,
            })];
        };
        let mut scene = scene.clone();
        if let Some(p) = robot {
            // Plan from where the robot is, not from where the map file says it started.
            scene.robot.start = p;
        }
        let (ev_tx, ev_rx) = mpsc::channel();
        let (human, answers) = channel(Some(self.answer_timeout));
        let questions = ev_tx.clone();
        let mut human = human.on_ask(move |q| {
            let _ = questions.send(SessionEvent::Question(q.text.clone()));
        });
        let model = Arc::clone(model);
        let kb = Arc::clone(&self.kb);
        let cfg = self.session_cfg;
        let spawned = std::thread::Builder::new()
            .name("dialogue".into())
            .spawn(move || {
                let mut slot = model.lock().unwrap_or_else(|e| e.into_inner());
                let result = match slot.as_mut() {
                    Some(m) => {
                        let start_kb = kb.lock().unwrap_or_else(|e| e.into_inner()).clone();
                        let r = run_session(
                            &scene,
                            &text,
                            m.as_mut(),
                            &mut human,
                            &mut NoRecord,
                            cfg,
                            start_kb,
                        );
                        if let Ok(o) = &r {
                            // Facts the operator gave stay known for the next instruction.
                            *kb.lock().unwrap_or_else(|e| e.into_inner()) = o.kb.clone();
                        }
                        r
                    }
                    None => Err(DialogueError::Backend("no language model".into())),
                };
                let _ = ev_tx.send(SessionEvent::Done(Box::new(result)));
            });
        if let Err(e) = spawned {
            return vec![status(PlannerEvent::error(format!(
                "starting the dialogue: {e}"
            )))];
        }
        self.session = Some(Session {
            events: ev_rx,
            answers,
        });
        // A new instruction replaces the mission being flown.
        self.flight = None;
        vec![status(PlannerEvent::Session {
            from: plan_from(&robot, &self.scene),
        })]
    }

    /// An answer to the dialogue's open question: whether it took it.
    pub(super) fn answer(&mut self, text: &str) -> bool {
        // The topic carries no question id: an answer answers the question open now.
        self.session
            .as_ref()
            .and_then(|s| {
                let q = s.answers.question()?;
                s.answers.answer(q.id, text.to_string()).ok()
            })
            .is_some()
    }

    pub(super) fn scene_update(&mut self, text: &str) -> Vec<Output> {
        match Scene::from_json(text) {
            Ok(s) => {
                let n = s.objects.len();
                self.scene = Some(s);
                // Facts about the old map may not hold in the new one.
                *self.kb.lock().unwrap_or_else(|e| e.into_inner()) = KnowledgeBase::default();
                vec![status(PlannerEvent::Scene {
                    objects: n,
                    applies: if self.session.is_some() {
                        "to the next instruction"
                    } else {
                        "now"
                    },
                })]
            }
            Err(e) => vec![status(PlannerEvent::refused(
                Refusal::BadScene,
                format!(
                    "scene update rejected, the previous map stays: {}",
                    limits::echo(&e.to_string())
                ),
            ))],
        }
    }

    /// Leg-following at a robot pose `xy`: the next leg when the robot reaches this one's end.
    pub(super) fn follow_leg(
        &mut self,
        xy: Point,
        config: &RosConfig,
        clock: &Clock,
    ) -> Vec<Output> {
        let mut out = Vec::new();
        if let Some(m) = &mut self.flight {
            let end = *m.legs[m.current].last().expect("legs have points");
            if distance(xy, end) <= self.arrive_radius {
                out.push(status(PlannerEvent::LegReached {
                    leg: m.current,
                    at: xy,
                }));
                m.current += 1;
                if m.current == m.legs.len() {
                    out.push(status(PlannerEvent::MissionComplete { legs: m.legs.len() }));
                    self.flight = None;
                } else {
                    out.extend(leg_outputs(&m.legs[m.current], config, clock.now()));
                }
            }
        }
        out
    }

    /// Drains the dialogue thread: questions to publish, and the outcome when it ends.
    pub(super) fn poll_session(&mut self, config: &RosConfig, clock: &Clock) -> Vec<Output> {
        let mut out = Vec::new();
        let Some(s) = &mut self.session else {
            return out;
        };
        let mut done = None;
        while let Ok(ev) = s.events.try_recv() {
            match ev {
                SessionEvent::Question(q) => out.push(Output::Question(q)),
                SessionEvent::Done(r) => done = Some(*r),
            }
        }
        if let Some(r) = done {
            self.session = None;
            out.extend(self.finish(r, config, clock));
        }
        out
    }

    /// The dialogue's outcome: the plan's legs, its summary, and the first leg to fly.
    fn finish(
        &mut self,
        r: Result<Outcome, DialogueError>,
        config: &RosConfig,
        clock: &Clock,
    ) -> Vec<Output> {
        let o = match r {
            Ok(o) => o,
            Err(e) => return vec![status(PlannerEvent::error(e.to_string()))],
        };
        if !o.complete() {
            return vec![status(PlannerEvent::NoSafePath {
                summary: o.summary(),
                message: "no leg-by-leg safe path exists under the answers given; nothing to fly"
                    .into(),
            })];
        }
        let legs: Vec<Vec<Point>> = o
            .legs
            .iter()
            .filter_map(|l| l.path.as_ref())
            .map(|p| p.waypoints.clone())
            .filter(|w| !w.is_empty())
            .collect();
        let stamp = clock.now();
        let mut out: Vec<Output> = legs
            .iter()
            .map(|l| Output::PlanLeg(Path::through(l, config.height, &config.frame, stamp)))
            .collect();
        out.push(status(PlannerEvent::Plan {
            summary: o.summary(),
        }));
        if legs.is_empty() {
            return out;
        }
        out.extend(leg_outputs(&legs[0], config, stamp));
        self.flight = Some(Flight { legs, current: 0 });
        out
    }
}

/// The path of a leg and its end as the goal, facing along its last segment.
fn leg_outputs(leg: &[Point], config: &RosConfig, stamp: Time) -> Vec<Output> {
    let end = *leg.last().expect("legs have points");
    let yaw = match leg {
        [.., a, b] => (b[1] - a[1]).atan2(b[0] - a[0]),
        _ => 0.0,
    };
    vec![
        Output::Path(Path::through(leg, config.height, &config.frame, stamp)),
        Output::Goal(PoseStamped::at(
            end,
            config.height,
            yaw,
            &config.frame,
            stamp,
        )),
    ]
}

fn plan_from(robot: &Option<Point>, scene: &Option<Scene>) -> Option<PlanFrom> {
    match (robot, scene) {
        (Some(p), _) => Some(PlanFrom::RobotPose(*p)),
        (None, Some(s)) => Some(PlanFrom::SceneStart(s.robot.start)),
        _ => None,
    }
}
