//! The shared state of one running session ([`Ctx`]): the scene, the backend, the human, the
//! recorder, the knowledge base and this mission's route facts, the transcript and the counters;
//! and the few things every stage does with it: say something, ask a question (counting its
//! cost), name objects.

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use coplan_core::Scene;

use crate::backend::LanguageModel;
use crate::human::{Human, Question, Reply, Topic};
use crate::kb::KnowledgeBase;
use crate::session::config::Config;
use crate::session::events::{Event, Recorder};
use crate::session::outcome::{About, Metrics, Speaker, Turn};
use crate::DialogueError;

/// Shared state of a running session.
pub(crate) struct Ctx<'a> {
    pub(super) scene: &'a Scene,
    pub(super) model: &'a mut dyn LanguageModel,
    pub(super) human: &'a mut dyn Human,
    pub(super) recorder: &'a mut dyn Recorder,
    pub(super) config: Config,
    pub(super) kb: KnowledgeBase,
    pub(super) transcript: Vec<Turn>,
    pub(super) metrics: Metrics,
    pub(super) waiting: Duration,
    /// The id of the last question asked (0 before the first).
    pub(super) last_question: u64,
    /// A note on the obstacle policy (the greedy fallback's reason).
    pub(super) note: Option<String>,
    /// What the instruction said about the route, for this mission only: object id →
    /// passable (through/via) or blocked (avoid/around).
    pub(super) route: BTreeMap<String, bool>,
    /// The text the current reading came from (the instruction, or the correction read in its
    /// place): what the route facts are judged by.
    pub(super) said: String,
}

impl Ctx<'_> {
    /// The knowledge the planner uses: the knowledge base with this mission's route facts on
    /// top (an "avoid the net" now outweighs an earlier "the net is passable").
    pub(super) fn knowledge(&self) -> KnowledgeBase {
        let mut kb = self.kb.clone();
        for (id, &p) in &self.route {
            kb.passable.insert(id.clone(), p);
            kb.unknown.retain(|u| u != id);
        }
        kb
    }

    pub(super) fn say(
        &mut self,
        speaker: Speaker,
        text: &str,
        about: Option<About>,
    ) -> Result<(), DialogueError> {
        let turn = Turn {
            speaker,
            text: text.into(),
            about,
        };
        self.recorder.record(&Event::Turn(turn.clone()))?;
        self.transcript.push(turn);
        Ok(())
    }

    pub(super) fn record_kb(&mut self) -> Result<(), DialogueError> {
        self.recorder.record(&Event::Kb {
            kb: self.kb.clone(),
        })
    }

    /// A new question with the next id.
    pub(super) fn question(&mut self, text: String, topic: Topic, attempt: u8) -> Question {
        self.last_question += 1;
        Question {
            id: self.last_question,
            text,
            topic,
            attempt,
        }
    }

    /// Asks a question, counting its cost, and returns the answer.
    pub(super) async fn ask(
        &mut self,
        q: &Question,
        verified: usize,
    ) -> Result<Reply, DialogueError> {
        let about = match &q.topic {
            Topic::Target { .. } => About::Target,
            Topic::Passability { .. } => About::Obstacle,
            Topic::ReadBack { claim } => match claim {
                crate::human::Claim::Passable { .. } => About::Obstacle,
                _ => About::Target,
            },
        };
        self.say(Speaker::Robot, &q.text, Some(about))?;
        self.recorder.record(&Event::Question {
            question: q.clone(),
        })?;
        if matches!(q.topic, Topic::ReadBack { .. }) {
            self.metrics.read_backs += 1;
        } else {
            match about {
                About::Target => self.metrics.target_queries += 1,
                About::Obstacle => self.metrics.traversability_queries += 1,
            }
            self.metrics.objects_verified += verified;
            self.metrics.interaction_cost += self.config.costs.batch(verified);
        }
        let started = Instant::now();
        let answer = self.human.ask(q).await?;
        self.waiting += started.elapsed();
        self.say(Speaker::Human, &answer.text, Some(about))?;
        Ok(answer)
    }

    pub(super) fn name(&self, i: usize, among: &[usize]) -> String {
        let o = &self.scene.objects[i];
        let same = among
            .iter()
            .filter(|&&j| self.scene.objects[j].describe() == o.describe())
            .count();
        if same > 1 {
            format!(
                "the {} `{}` at ({:.1}, {:.1})",
                o.describe(),
                o.id,
                o.rect().centre()[0],
                o.rect().centre()[1]
            )
        } else {
            format!("the {}", o.describe())
        }
    }

    pub(super) fn list(&self, items: &[usize], conj: &str) -> String {
        let names: Vec<String> = items.iter().map(|&i| self.name(i, items)).collect();
        match names.as_slice() {
            [] => String::new(),
            [one] => one.clone(),
            [init @ .., last] => format!("{} {conj} {last}", init.join(", ")),
        }
    }
}
