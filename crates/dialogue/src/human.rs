//! Who answers the robot's questions in words: the seam for a terminal, a web page, a simulated
//! human or a ROS topic; a scripted human that answers from a truth file; and the channel-backed
//! human every networked front end uses.
//!
//! [`Human::ask`] returns a future, so a session waiting for an answer is a parked future rather
//! than a blocked thread: the web server keeps hundreds of waiting missions on a small worker
//! pool. Humans that answer at once (terminal, script, replay) implement [`ImmediateHuman`]
//! instead and get [`Human`] for free.

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};
use std::task::{Poll, Waker};
use std::time::Duration;

use coplan_core::Scene;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::wait::{BoxFuture, Deadline};
use crate::{DialogueError, HumanError};

/// What a question is about, for sources that answer from structure (the scripted human) or
/// render it (a web page can highlight the objects).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Topic {
    /// Which of these objects does a description mean?
    Target {
        /// The description in words.
        description: String,
        /// The item to pick up there, if any.
        item: Option<String>,
        /// Candidate object ids.
        candidates: Vec<String>,
    },
    /// Can the robot pass through these objects?
    Passability {
        /// Object ids.
        objects: Vec<String>,
    },
    /// A read-back: the robot says what it understood and asks whether that is right. Only a
    /// plain yes confirms it.
    ReadBack {
        /// What the robot understood.
        claim: Claim,
    },
}

/// What a read-back asks the operator to confirm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "claim", rename_all = "snake_case")]
pub enum Claim {
    /// The robot can pass through these objects.
    Passable {
        /// Object ids.
        objects: Vec<String>,
    },
    /// This object is what the description means.
    Target {
        /// The description in words.
        description: String,
        /// The item to pick up there, if any.
        item: Option<String>,
        /// The object understood.
        object: String,
    },
    /// The robot's reading of an uncertain instruction: it will fly to these objects (ids, in
    /// order; "start" for a return), as the read-back's sentence says.
    Plan {
        /// The stops, in order.
        stops: Vec<String>,
    },
    /// The robot may choose among these candidates itself (after "I don't know").
    MayChoose {
        /// The description in words.
        description: String,
        /// The item, if any.
        item: Option<String>,
        /// Candidate object ids.
        candidates: Vec<String>,
    },
}

/// An answer: its words, and whether they came from speech recognition (a spoken reading is
/// read back before the robot relies on a passable).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Reply {
    /// The words.
    pub text: String,
    /// Whether a speech recogniser heard them.
    #[serde(default)]
    pub spoken: bool,
}

impl Reply {
    /// A typed answer.
    pub fn typed(text: impl Into<String>) -> Reply {
        Reply {
            text: text.into(),
            spoken: false,
        }
    }

    /// A spoken answer, as the recogniser heard it.
    pub fn spoken(text: impl Into<String>) -> Reply {
        Reply {
            text: text.into(),
            spoken: true,
        }
    }
}

impl From<String> for Reply {
    fn from(text: String) -> Reply {
        Reply::typed(text)
    }
}

impl From<&str> for Reply {
    fn from(text: &str) -> Reply {
        Reply::typed(text)
    }
}

/// A question in words, with its topic.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Question {
    /// Its number in the session, from 1: an answer names the question it answers, so an answer
    /// meant for one question can never be taken for the next.
    pub id: u64,
    /// The words the robot says.
    pub text: String,
    /// What it is about.
    pub topic: Topic,
    /// 0 the first time, 1 and 2 for re-phrasings after an unreadable answer.
    pub attempt: u8,
}

/// Someone who answers in words.
pub trait Human {
    /// Asks `q`; the future resolves to the answer.
    fn ask<'a>(&'a mut self, q: &'a Question) -> BoxFuture<'a, Result<Reply, HumanError>>;
}

/// Someone who answers at once, in typed words, without waiting for anything else to happen
/// (a terminal, a script, a recording). Every such human is a [`Human`].
pub trait ImmediateHuman {
    /// Asks `q`, returns the answer text.
    fn answer(&mut self, q: &Question) -> Result<String, HumanError>;
}

impl<T: ImmediateHuman> Human for T {
    fn ask<'a>(&'a mut self, q: &'a Question) -> BoxFuture<'a, Result<Reply, HumanError>> {
        let r = self.answer(q).map(Reply::typed);
        Box::pin(std::future::ready(r))
    }
}

/// The channel-backed human: questions go out through a callback, answers come in through an
/// [`Answerer`] (a web request, a ROS topic), bound to the question they answer.
pub struct ChannelHuman {
    shared: Arc<Mutex<Shared>>,
    timeout: Option<Duration>,
    on_ask: Option<OnAsk>,
}

/// What a [`ChannelHuman`] calls with each question it opens.
type OnAsk = Box<dyn FnMut(&Question) + Send>;

/// The answering end of a [`ChannelHuman`]; clone it freely. When every clone is gone, a
/// waiting question fails with [`HumanError::Closed`].
pub struct Answerer {
    shared: Arc<Mutex<Shared>>,
}

#[derive(Default)]
struct Shared {
    /// The question waiting for its answer.
    open: Option<Question>,
    /// The answer given to it, not yet taken by the session.
    answer: Option<Reply>,
    waker: Option<Waker>,
    /// Why nobody can answer any more.
    closed: Option<String>,
    answerers: usize,
}

impl Shared {
    fn wake(&mut self) {
        if let Some(w) = self.waker.take() {
            w.wake();
        }
    }
}

/// Why an answer was not taken.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum AnswerRejected {
    /// No question is open.
    #[error("the robot is not asking anything now")]
    NotAsking,
    /// The answer names a question that is not the open one.
    #[error("question {given} is not the open question (question {open} is)")]
    Stale {
        /// The open question's id.
        open: u64,
        /// The id the answer named.
        given: u64,
    },
    /// The open question already has its answer.
    #[error("question {id} has already been answered")]
    AlreadyAnswered {
        /// The question's id.
        id: u64,
    },
    /// The session has ended.
    #[error("the session has ended")]
    Closed,
}

/// A channel-backed human and its answering end. A question waits at most `timeout` (forever
/// with `None`), then fails with [`HumanError::Timeout`].
pub fn channel(timeout: Option<Duration>) -> (ChannelHuman, Answerer) {
    let shared = Arc::new(Mutex::new(Shared {
        answerers: 1,
        ..Shared::default()
    }));
    (
        ChannelHuman {
            shared: shared.clone(),
            timeout,
            on_ask: None,
        },
        Answerer { shared },
    )
}

impl ChannelHuman {
    /// Calls `f` with every question once it is open for answers (to publish it).
    pub fn on_ask(mut self, f: impl FnMut(&Question) + Send + 'static) -> Self {
        self.on_ask = Some(Box::new(f));
        self
    }
}

impl Human for ChannelHuman {
    fn ask<'a>(&'a mut self, q: &'a Question) -> BoxFuture<'a, Result<Reply, HumanError>> {
        {
            let mut s = self.shared.lock().expect("channel lock");
            s.open = Some(q.clone());
            s.answer = None;
        }
        // Published only once open, so an answer to it can never arrive too early.
        if let Some(f) = self.on_ask.as_mut() {
            f(q);
        }
        let deadline = self.timeout.map(Deadline::after);
        let timeout = self.timeout;
        let shared = self.shared.clone();
        Box::pin(std::future::poll_fn(move |cx| {
            let mut s = shared.lock().expect("channel lock");
            if let Some(a) = s.answer.take() {
                s.open = None;
                return Poll::Ready(Ok(a));
            }
            if let Some(why) = &s.closed {
                let why = why.clone();
                s.open = None;
                return Poll::Ready(Err(HumanError::Closed(why)));
            }
            if deadline.is_some_and(|d| d.poll_passed(cx)) {
                s.open = None;
                return Poll::Ready(Err(HumanError::Timeout {
                    seconds: timeout.map_or(0.0, |t| t.as_secs_f64()),
                }));
            }
            s.waker = Some(cx.waker().clone());
            Poll::Pending
        }))
    }
}

impl Drop for ChannelHuman {
    fn drop(&mut self) {
        let mut s = self.shared.lock().expect("channel lock");
        s.open = None;
        s.closed
            .get_or_insert_with(|| "the session has ended".into());
    }
}

impl Answerer {
    /// The open question, if the robot is asking.
    pub fn question(&self) -> Option<Question> {
        let s = self.shared.lock().expect("channel lock");
        s.open.clone().filter(|_| s.answer.is_none())
    }

    /// Answers question `question_id` with `text`. Exactly one answer is taken per question:
    /// a second copy, an answer to an earlier or later question, or one after the session
    /// ended is rejected and changes nothing.
    pub fn answer(&self, question_id: u64, reply: impl Into<Reply>) -> Result<(), AnswerRejected> {
        let mut s = self.shared.lock().expect("channel lock");
        if s.closed.is_some() {
            return Err(AnswerRejected::Closed);
        }
        let open = match &s.open {
            None => return Err(AnswerRejected::NotAsking),
            Some(q) => q.id,
        };
        if open != question_id {
            return Err(AnswerRejected::Stale {
                open,
                given: question_id,
            });
        }
        if s.answer.is_some() {
            return Err(AnswerRejected::AlreadyAnswered { id: open });
        }
        s.answer = Some(reply.into());
        s.wake();
        Ok(())
    }

    /// Ends the session's wait: the open question (and any later one) fails with `why`.
    pub fn close(&self, why: impl Into<String>) {
        let mut s = self.shared.lock().expect("channel lock");
        s.closed.get_or_insert_with(|| why.into());
        s.wake();
    }
}

impl Clone for Answerer {
    fn clone(&self) -> Self {
        self.shared.lock().expect("channel lock").answerers += 1;
        Answerer {
            shared: self.shared.clone(),
        }
    }
}

impl Drop for Answerer {
    fn drop(&mut self) {
        let mut s = self.shared.lock().expect("channel lock");
        s.answerers -= 1;
        if s.answerers == 0 {
            s.closed
                .get_or_insert_with(|| "nobody can answer any more".into());
            s.wake();
        }
    }
}

/// The truth a scripted human knows (`--answers FILE`, documented in `docs/dialogue.md`).
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Truth {
    /// Item → the object it is in.
    #[serde(default)]
    pub items: BTreeMap<String, String>,
    /// Target description (as the instruction words it) → the object meant.
    #[serde(default)]
    pub targets: BTreeMap<String, String>,
    /// Object → whether the robot can pass through it.
    #[serde(default)]
    pub passable: BTreeMap<String, bool>,
}

impl Truth {
    /// Checks every id names a scene object.
    pub fn validate(&self, scene: &Scene) -> Result<(), DialogueError> {
        let ids = self
            .items
            .values()
            .chain(self.targets.values())
            .chain(self.passable.keys());
        for id in ids {
            scene.object(id).map_err(DialogueError::Scene)?;
        }
        Ok(())
    }

    /// The object a target question is really about, if the truth says.
    pub fn target_of(&self, description: &str, item: Option<&str>) -> Option<&str> {
        item.and_then(|i| self.items.get(i))
            .or_else(|| self.targets.get(description))
            .map(String::as_str)
    }
}

/// A simulated human answering from a [`Truth`] in words, so the interpreter is exercised: "the
/// black box", "the net no, the yellow box yes", "no, neither", "I don't know".
pub struct ScriptedHuman<'s> {
    truth: Truth,
    scene: &'s Scene,
}

impl<'s> ScriptedHuman<'s> {
    /// A scripted human over `scene`.
    pub fn new(truth: Truth, scene: &'s Scene) -> Self {
        ScriptedHuman { truth, scene }
    }

    fn name(&self, id: &str) -> String {
        self.scene
            .object(id)
            .map(|o| format!("the {}", o.describe()))
            .unwrap_or_else(|_| id.to_string())
    }
}

impl ImmediateHuman for ScriptedHuman<'_> {
    fn answer(&mut self, q: &Question) -> Result<String, HumanError> {
        Ok(match &q.topic {
            Topic::Target {
                description,
                item,
                candidates,
            } => match self.truth.target_of(description, item.as_deref()) {
                Some(id) if candidates.iter().any(|c| c == id) => {
                    // Name it by colour and label when that is unique among the candidates,
                    // else by id.
                    let o = self
                        .scene
                        .object(id)
                        .map_err(|e| HumanError::Script(e.to_string()))?;
                    let same = candidates
                        .iter()
                        .filter_map(|c| self.scene.object(c).ok())
                        .filter(|c| c.describe() == o.describe())
                        .count();
                    if same == 1 {
                        format!("It's {}.", self.name(id))
                    } else {
                        format!("It's {id}.")
                    }
                }
                Some(_) => "None of those.".into(),
                None => "I don't know.".into(),
            },
            // A read-back is confirmed when the truth agrees with it; a robot that may choose
            // for a human who does not know is let choose.
            Topic::ReadBack { claim } => match claim {
                Claim::Passable { objects } => {
                    if objects
                        .iter()
                        .all(|o| self.truth.passable.get(o) == Some(&true))
                    {
                        "Yes, that's right.".into()
                    } else {
                        "No.".into()
                    }
                }
                Claim::Target {
                    description,
                    item,
                    object,
                } => match self.truth.target_of(description, item.as_deref()) {
                    Some(id) if id == object => "Yes, that's right.".into(),
                    Some(_) => "No.".into(),
                    None => "I'm not sure.".into(),
                },
                Claim::MayChoose { .. } => "Yes, go ahead.".into(),
                // The script gave the instruction and judges the plan by the targets: yes.
                Claim::Plan { .. } => "Yes, that's right.".into(),
            },
            Topic::Passability { objects } => {
                let says: Vec<Option<bool>> = objects
                    .iter()
                    .map(|o| self.truth.passable.get(o).copied())
                    .collect();
                if says.iter().all(|s| s.is_none()) {
                    "I don't know.".into()
                } else if says.iter().all(|s| *s == Some(true)) {
                    if objects.len() == 1 {
                        "Yes, you can.".into()
                    } else {
                        "Yes, all of them.".into()
                    }
                } else if says.iter().all(|s| *s == Some(false)) {
                    if objects.len() == 1 {
                        "No, you can't.".into()
                    } else if objects.len() == 2 {
                        "No, neither.".into()
                    } else {
                        "No, none of them.".into()
                    }
                } else {
                    // Objects that look alike are named by id, as the robot named them.
                    let look = |o: &str| self.scene.object(o).map(|x| x.describe()).ok();
                    let parts: Vec<String> = objects
                        .iter()
                        .zip(&says)
                        .map(|(o, s)| {
                            let w = match s {
                                Some(true) => "yes",
                                Some(false) => "no",
                                None => "I don't know",
                            };
                            let alike = objects.iter().filter(|x| look(x) == look(o)).count();
                            if alike > 1 {
                                format!("{o} {w}")
                            } else {
                                format!("{} {w}", self.name(o))
                            }
                        })
                        .collect();
                    parts.join(", ")
                }
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wait::block_on;

    fn q(id: u64) -> Question {
        Question {
            id,
            text: format!("question {id}?"),
            topic: Topic::Passability {
                objects: vec!["net".into()],
            },
            attempt: 0,
        }
    }

    #[test]
    fn answers_are_bound_to_their_question() {
        let (mut h, a) = channel(None);
        assert_eq!(a.answer(1, "yes"), Err(AnswerRejected::NotAsking));
        let a2 = a.clone();
        let t = std::thread::spawn(move || {
            while a2.question().is_none() {
                std::thread::yield_now();
            }
            assert_eq!(
                a2.answer(2, "no"),
                Err(AnswerRejected::Stale { open: 1, given: 2 })
            );
            assert_eq!(a2.answer(1, "yes"), Ok(()));
            // A second copy is refused: already answered, or (once the session took the
            // answer) no longer asking.
            assert!(matches!(
                a2.answer(1, "yes again"),
                Err(AnswerRejected::AlreadyAnswered { id: 1 } | AnswerRejected::NotAsking)
            ));
        });
        let question = q(1);
        assert_eq!(block_on(h.ask(&question)).expect("answered").text, "yes");
        t.join().expect("answerer");
        assert_eq!(a.question(), None);
    }

    #[test]
    fn a_question_times_out_and_a_closed_channel_fails() {
        let (mut h, a) = channel(Some(Duration::from_millis(20)));
        let question = q(1);
        assert!(matches!(
            block_on(h.ask(&question)),
            Err(HumanError::Timeout { .. })
        ));
        drop(a);
        assert!(matches!(block_on(h.ask(&q(2))), Err(HumanError::Closed(_))));
    }
}
