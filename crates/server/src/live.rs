//! What the server keeps of a live mission or episode: [`MissionRun`] (a mode-1 mission on the
//! session pool: its state, its stream, the channel its answers come on) and [`Sim`] (a mode-2
//! episode: its state, its stream, the commands it takes). The handlers that drive them are in
//! `missions` and `sims`; the shared state holds them by these types, so neither handler
//! module is imported by the state.

use std::sync::Mutex;
use std::time::Instant;

use coplan_dialogue::Answerer;
use tokio::sync::broadcast;

use crate::state::{
    MissionState, SimFrame, SimMetrics, SimReading, SimState, SimStatus, StreamEvent,
};

/// One mission run by the server: its state, its stream and the channel its answers come on.
pub struct MissionRun {
    pub(crate) state: Mutex<MissionState>,
    pub(crate) events: broadcast::Sender<String>,
    pub(crate) answers: Answerer,
    /// When it finished (for the retention sweep).
    pub(crate) ended: Mutex<Option<Instant>>,
}

/// One episode.
pub struct Sim {
    /// The layout it runs on.
    pub(crate) layout: coplan_sim::Layout,
    pub(crate) state: Mutex<SimState>,
    pub(crate) events: broadcast::Sender<String>,
    pub(crate) commands: tokio::sync::mpsc::Sender<HumanCommand>,
    pub(crate) ended: Mutex<Option<Instant>>,
}

/// A command for the running episode.
#[derive(Debug)]
pub(crate) enum HumanCommand {
    /// Head for this task (or stop).
    Goal(Option<usize>),
    /// Head for this point.
    Point([f64; 2]),
    /// The operator's answer to question `number`; the reading (or why it was refused) goes
    /// back on `done`.
    Answer {
        number: usize,
        said: Said,
        done: tokio::sync::oneshot::Sender<Result<SimReading, String>>,
    },
}

/// What the operator answered.
#[derive(Debug)]
pub(crate) enum Said {
    /// Words, read by the dialogue layer.
    Text(String),
    /// A task, by index (an answer button).
    Task(usize),
}

impl Sim {
    /// Makes `frame` the episode's state (its status done if `done`) and streams it: one
    /// episode's frames, the single-agent and the team episodes alike.
    pub(crate) fn publish_frame(&self, frame: SimFrame, done: bool) {
        let text = StreamEvent::State(frame.clone()).text();
        {
            let mut st = self.state.lock().expect("sim lock");
            st.state = Some(frame);
            if done {
                st.status = SimStatus::Done;
            }
        }
        let _ = self.events.send(text);
    }

    /// Records the ended episode's `metrics` and when it ended, and streams them.
    pub(crate) fn finish(&self, metrics: SimMetrics) {
        self.state.lock().expect("sim lock").metrics = Some(metrics.clone());
        *self.ended.lock().expect("sim lock") = Some(Instant::now());
        let _ = self.events.send(StreamEvent::Done(metrics).text());
    }
}
