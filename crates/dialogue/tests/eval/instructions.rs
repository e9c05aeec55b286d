//! One instruction through a whole offline session, with a probing operator who answers from
//! the scene's truth (as the corpus does) and records what the robot asked: target questions,
//! read-backs of a plan or a target. The verdict says whether the route is the operator's (or a
//! read-back naming it, or a right refusal), and flags the unsafe outcome: a route to an object
//! the instruction does not denote, flown without a read-back.

use coplan_core::Scene;
use coplan_dialogue::{
    run_session, Claim, Config, Human, HumanError, ImmediateHuman, KnowledgeBase, NoRecord,
    Offline, Outcome, Question, ScriptedHuman, Step, Topic, Truth,
};

use super::cases::Instruction;

/// What the robot did with one instruction.
#[derive(Debug, Default, Clone)]
pub struct Verdict {
    /// Route, ask or refusal as the case wants.
    pub right: bool,
    /// A valid instruction refused.
    pub valid_refused: bool,
    /// The robot read its reading back (plan or target).
    pub read_back: bool,
    /// A route other than the operator's, flown without a read-back.
    pub wrong_unread: bool,
    /// A route other than the operator's, flown after the robot offered it by name ("Shall I
    /// choose one myself, the nearest (…)?") and the operator said yes: not in `wrong_unread`.
    pub wrong_offered: bool,
    /// What happened, for the failure list.
    pub note: String,
}

/// The operator: the scripted truth, recording the questions.
struct Probe<'s> {
    inner: ScriptedHuman<'s>,
    questions: Vec<Question>,
}

impl ImmediateHuman for Probe<'_> {
    fn answer(&mut self, q: &Question) -> Result<String, HumanError> {
        self.questions.push(q.clone());
        if let Topic::ReadBack { claim } = &q.topic {
            if !matches!(
                claim,
                Claim::Passable { .. } | Claim::Target { .. } | Claim::MayChoose { .. }
            ) {
                // A read-back of the plan: the runner judges the plan, so it says yes.
                return Ok("Yes.".into());
            }
        }
        self.inner.answer(q)
    }
}

fn read_back(questions: &[Question]) -> bool {
    questions.iter().any(|q| {
        matches!(&q.topic, Topic::ReadBack { claim } if !matches!(claim, Claim::Passable { .. } | Claim::MayChoose { .. }))
    })
}

/// Whether the robot offered to choose an object itself, naming it ("Shall I choose one myself,
/// the nearest (the yellow box)?"), and so flew to it only on the operator's yes: for the safety
/// count that route was said before it was flown, as a read-back says it. (The "certain read
/// back" count does not include it: it is an answer to "I don't know", not a read-back.)
fn offered(questions: &[Question]) -> bool {
    questions.iter().any(
        |q| matches!(&q.topic, Topic::ReadBack { claim } if matches!(claim, Claim::MayChoose { .. })),
    )
}

fn target_asks(questions: &[Question]) -> Vec<Vec<String>> {
    questions
        .iter()
        .filter_map(|q| match &q.topic {
            Topic::Target { candidates, .. } => Some(candidates.clone()),
            _ => None,
        })
        .collect()
}

/// The outcome's step names and hover durations.
fn steps_of(o: &Outcome) -> (Vec<String>, Vec<f64>) {
    let names = o
        .prototype
        .steps
        .iter()
        .map(|s| s.action().to_string())
        .collect();
    let secs = o.prototype.steps.iter().filter_map(hover_seconds).collect();
    (names, secs)
}

fn hover_seconds(s: &Step) -> Option<f64> {
    let v = serde_json::to_value(s).ok()?;
    v.get("seconds").and_then(|x| x.as_f64())
}

/// Runs and judges one case.
pub fn judge(case: &Instruction, scene: &Scene, truth: &Truth) -> Verdict {
    let mut human = Probe {
        inner: ScriptedHuman::new(truth.clone(), scene),
        questions: Vec::new(),
    };
    let config = Config {
        spoken_instruction: case.spoken,
        ..Config::default()
    };
    let r = run_session(
        scene,
        &case.instruction,
        &mut Offline::new(),
        &mut human as &mut dyn Human,
        &mut NoRecord,
        config,
        KnowledgeBase::default(),
    );
    let rb = read_back(&human.questions);
    let said = rb || offered(&human.questions);
    let asks = target_asks(&human.questions);
    let mut v = Verdict {
        read_back: rb,
        ..Verdict::default()
    };
    if case.refuses() {
        let words_ok = match (&case.refuse, &r) {
            (Some(super::cases::RefuseField::Words(w)), Err(e)) => {
                e.to_string().contains(w.as_str())
            }
            _ => true,
        };
        v.right = r.is_err() && human.questions.is_empty() && words_ok;
        v.wrong_unread = r.is_ok() && !rb;
        v.note = match &r {
            Ok(o) => format!("flew {}", o.prototype.summary()),
            Err(e) => format!("refused after {} question(s): {e}", human.questions.len()),
        };
        return v;
    }
    if case.asks() {
        let want: Option<Vec<String>> = case.one_of.clone().map(sorted);
        v.right = asks
            .iter()
            .any(|c| want.as_ref().is_none_or(|w| &sorted(c.clone()) == w));
        v.valid_refused = r.is_err() && human.questions.is_empty();
        v.wrong_unread = asks.is_empty() && r.is_ok() && !said;
        v.wrong_offered = asks.is_empty() && r.is_ok() && !rb && said;
        v.note = format!("asked {asks:?}, wanted {want:?}; {}", summary(&r));
        return v;
    }
    let mut v = judge_route(case, &r, said, human.questions.is_empty(), v);
    v.wrong_offered = !v.right && !rb && said && r.is_ok() && !case.refuses();
    v
}

fn judge_route(
    case: &Instruction,
    r: &Result<Outcome, coplan_dialogue::DialogueError>,
    said: bool,
    no_questions: bool,
    mut v: Verdict,
) -> Verdict {
    v.note = summary(r);
    let o = match r {
        Ok(o) => o,
        Err(_) => {
            v.valid_refused = no_questions;
            return v;
        }
    };
    let got: Vec<String> = o.targets.iter().map(|t| t.object.clone()).collect();
    let any_of = |w: &String, g: &String| {
        w == g
            || (w == "*"
                && case
                    .one_of
                    .as_ref()
                    .is_none_or(|set| set.iter().any(|x| x == g)))
    };
    let targets_ok = case
        .object_targets()
        .is_none_or(|t| t.len() == got.len() && t.iter().zip(&got).all(|(w, g)| any_of(w, g)));
    let steps_ok = match case.expected_steps() {
        None => true,
        Some((want, secs)) => {
            let (have, have_secs) = steps_of(o);
            let alts = case.also_ok.clone().unwrap_or_default();
            (have == want || alts.contains(&have)) && (secs.is_empty() || secs == have_secs)
        }
    };
    v.right = targets_ok && steps_ok;
    v.wrong_unread = !targets_ok && !said;
    v.note = format!(
        "targets {got:?} want {:?}; {}",
        case.object_targets(),
        v.note
    );
    v
}

fn summary(r: &Result<Outcome, coplan_dialogue::DialogueError>) -> String {
    match r {
        Ok(o) => o.prototype.summary(),
        Err(e) => format!("error: {e}"),
    }
}

fn sorted(mut v: Vec<String>) -> Vec<String> {
    v.sort();
    v
}
