//! Mode 1 of the planner node: the dialogue session (it runs on its own thread, since a session
//! blocks while it waits for an answer; its questions and its outcome come back over a channel),
//! the plan as one path per leg, and leg-following: the next leg goes out when the robot's pose
//! reaches the current leg's end.

use std::sync::mpsc::{self, Receiver};
use std::sync::Arc;
use std::time::{Duration, Instant};

use coplan_core::scene::{distance, Point};
use coplan_core::Scene;
use coplan_dialogue::{
    channel, run_session, Answerer, DialogueError, KnowledgeBase, NoRecord, Outcome,
};

use super::{status, Output, PlannerCore};
use crate::config::TopicKey;
use crate::events::{PlanFrom, PlannerEvent};
use crate::msg::{Path, PoseStamped, Time};

enum SessionEvent {
    Question(String),
    Done(Box<Result<Outcome, DialogueError>>),
}

pub(super) struct Session {
    events: Receiver<SessionEvent>,
    answers: Answerer,
}

pub(super) struct Mission {
    legs: Vec<Vec<Point>>,
    current: usize,
}

impl PlannerCore {
    pub(super) fn instruction(&mut self, text: String) -> Vec<Output> {
        if self.session.is_some() {
            return vec![status(PlannerEvent::Busy {
                instruction: text,
                message: "a dialogue is running; answer its question first".into(),
            })];
        }
        let Some(scene) = &self.scene else {
            return vec![status(PlannerEvent::Error {
                message: format!(
                    "no scene yet: start the planner with --scene or publish the scene JSON on {}",
                    self.config.topic(TopicKey::Scene).name
                ),
                instruction: Some(text),
                suppressed: None,
            })];
        };
        let mut scene = scene.clone();
        if let Some(p) = self.robot {
            // Plan from where the robot is, not from where the map file says it started.
            scene.robot.start = p;
        }
        let (ev_tx, ev_rx) = mpsc::channel();
        let (human, answers) = channel(Some(self.answer_timeout));
        let questions = ev_tx.clone();
        let mut human = human.on_ask(move |q| {
            let _ = questions.send(SessionEvent::Question(q.text.clone()));
        });
        let model = Arc::clone(&self.model);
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
        self.mission = None;
        vec![status(PlannerEvent::Session {
            from: plan_from(&self.robot, &self.scene),
        })]
    }

    pub(super) fn answer(&mut self, text: String) -> Vec<Output> {
        // The topic carries no question id: an answer answers the question open now.
        let taken = self.session.as_ref().and_then(|s| {
            let q = s.answers.question()?;
            s.answers.answer(q.id, text.clone()).ok()
        });
        if taken.is_none() {
            if let Some(out) = self.mode2_answer(&text) {
                return out;
            }
        }
        match taken {
            Some(()) => Vec::new(),
            None => vec![status(PlannerEvent::Ignored {
                answer: text,
                message: "no question is waiting for an answer".into(),
            })],
        }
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
            Err(e) => vec![status(PlannerEvent::error(format!(
                "scene update rejected, the previous map stays: {e}"
            )))],
        }
    }

    /// Leg-following at a robot pose `xy`: the next leg when the robot reaches this one's end.
    pub(super) fn follow_leg(&mut self, xy: Point) -> Vec<Output> {
        let mut out = Vec::new();
        if let Some(m) = &mut self.mission {
            let end = *m.legs[m.current].last().expect("legs have points");
            if distance(xy, end) <= self.arrive_radius {
                out.push(status(PlannerEvent::LegReached {
                    leg: m.current,
                    at: xy,
                }));
                m.current += 1;
                if m.current == m.legs.len() {
                    out.push(status(PlannerEvent::MissionComplete { legs: m.legs.len() }));
                    self.mission = None;
                } else {
                    let leg = m.legs[m.current].clone();
                    out.extend(self.leg_outputs(&leg, self.stamp_now()));
                }
            }
        }
        out
    }

    /// Drains the dialogue thread: questions to publish, and the outcome when it ends.
    pub fn poll_session(&mut self) -> Vec<Output> {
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
            out.extend(self.finish(r));
        }
        out
    }

    /// Waits (up to `timeout`) until the dialogue thread has something, for tests.
    pub fn wait_session(&mut self, timeout: Duration) -> Vec<Output> {
        let deadline = Instant::now() + timeout;
        loop {
            let out = self.poll_session();
            if !out.is_empty() || self.session.is_none() || Instant::now() >= deadline {
                return out;
            }
            std::thread::sleep(Duration::from_millis(2));
        }
    }

    fn finish(&mut self, r: Result<Outcome, DialogueError>) -> Vec<Output> {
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
        let stamp = self.stamp_now();
        let mut out: Vec<Output> = legs
            .iter()
            .map(|l| {
                Output::PlanLeg(Path::through(
                    l,
                    self.config.height,
                    &self.config.frame,
                    stamp,
                ))
            })
            .collect();
        out.push(status(PlannerEvent::Plan {
            summary: o.summary(),
        }));
        if legs.is_empty() {
            return out;
        }
        out.extend(self.leg_outputs(&legs[0], stamp));
        self.mission = Some(Mission { legs, current: 0 });
        out
    }

    fn leg_outputs(&self, leg: &[Point], stamp: Time) -> Vec<Output> {
        let end = *leg.last().expect("legs have points");
        let yaw = match leg {
            [.., a, b] => (b[1] - a[1]).atan2(b[0] - a[0]),
            _ => 0.0,
        };
        vec![
            Output::Path(Path::through(
                leg,
                self.config.height,
                &self.config.frame,
                stamp,
            )),
            Output::Goal(PoseStamped::at(
                end,
                self.config.height,
                yaw,
                &self.config.frame,
                stamp,
            )),
        ]
    }
}

fn plan_from(robot: &Option<Point>, scene: &Option<Scene>) -> Option<PlanFrom> {
    match (robot, scene) {
        (Some(p), _) => Some(PlanFrom::RobotPose(*p)),
        (None, Some(s)) => Some(PlanFrom::SceneStart(s.robot.start)),
        _ => None,
    }
}
