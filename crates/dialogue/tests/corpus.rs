//! The regression corpus: every instruction in `corpus/instructions.json` and every answer in
//! `corpus/answers.json`, read by the offline backend, must come out as the file says. A failure
//! lists every case that went wrong, not only the first. Add a case whenever a bug is found.

use std::collections::BTreeMap;

use coplan_core::{Answer, Scene};
use coplan_dialogue::offline::{confirmation, offline_choice, offline_passability};
use coplan_dialogue::{
    run_session, Choice, Config, DialogueError, Human, HumanError, ImmediateHuman, KnowledgeBase,
    NoRecord, Offline, Question, ScriptedHuman, Topic, Truth,
};
use serde::Deserialize;

fn scene(name: &str) -> Scene {
    let text = std::fs::read_to_string(format!(
        "{}/../../examples/scenes/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    ))
    .expect("example scene");
    Scene::from_json(&text).expect("valid")
}

fn corpus(name: &str) -> String {
    std::fs::read_to_string(format!(
        "{}/tests/corpus/{name}",
        env!("CARGO_MANIFEST_DIR")
    ))
    .expect("corpus file")
}

#[derive(Deserialize)]
struct Instructions {
    truths: BTreeMap<String, Truth>,
    cases: Vec<InstructionCase>,
}

#[derive(Deserialize)]
struct InstructionCase {
    class: String,
    scene: String,
    instruction: String,
    #[serde(default)]
    truth: Option<Truth>,
    #[serde(default)]
    targets: Option<Vec<String>>,
    #[serde(default)]
    one_of: Option<Vec<String>>,
    #[serde(default)]
    target_questions: Option<usize>,
    #[serde(default)]
    route: Option<BTreeMap<String, bool>>,
    #[serde(default)]
    steps: Option<String>,
    #[serde(default)]
    refuse: Option<String>,
    #[serde(default)]
    asks: Option<String>,
}

/// The scripted human, recording the questions it was asked.
struct Recording<'s> {
    inner: ScriptedHuman<'s>,
    questions: Vec<Question>,
}

impl ImmediateHuman for Recording<'_> {
    fn answer(&mut self, q: &Question) -> Result<String, HumanError> {
        self.questions.push(q.clone());
        self.inner.answer(q)
    }
}

/// Merges a case's truth over the scene's: the case's entries win.
fn merged(base: &Truth, case: &Option<Truth>) -> Truth {
    let mut t = base.clone();
    if let Some(c) = case {
        t.items.extend(c.items.clone());
        t.targets.extend(c.targets.clone());
        t.passable.extend(c.passable.clone());
    }
    t
}

fn check_instruction(case: &InstructionCase, truths: &BTreeMap<String, Truth>) -> Vec<String> {
    let s = scene(&case.scene);
    let truth = merged(&truths[&case.scene], &case.truth);
    let mut human = Recording {
        inner: ScriptedHuman::new(truth, &s),
        questions: Vec::new(),
    };
    let r = run_session(
        &s,
        &case.instruction,
        &mut Offline::new(),
        &mut human as &mut dyn Human,
        &mut NoRecord,
        Config::default(),
        KnowledgeBase::default(),
    );
    let mut errs = Vec::new();
    let target_questions = human
        .questions
        .iter()
        .filter(|q| matches!(q.topic, Topic::Target { .. }))
        .count();
    match (&case.refuse, r) {
        (Some(want), Err(e)) => {
            let msg = e.to_string();
            if !msg.contains(want.as_str()) {
                errs.push(format!("refused, but the message lacks {want:?}: {msg}"));
            }
            if !human.questions.is_empty() {
                errs.push(format!(
                    "asked {} question(s) before refusing",
                    human.questions.len()
                ));
            }
        }
        (Some(want), Ok(o)) => errs.push(format!(
            "expected a refusal with {want:?}, got the plan {}",
            o.prototype.summary()
        )),
        (None, Err(e)) => errs.push(format!("failed: {e}")),
        (None, Ok(o)) => {
            let got: Vec<&str> = o.targets.iter().map(|t| t.object.as_str()).collect();
            if let Some(want) = &case.targets {
                let ok = want.len() == got.len()
                    && want.iter().zip(&got).all(|(w, g)| {
                        if w == "*" {
                            case.one_of
                                .as_ref()
                                .is_none_or(|set| set.iter().any(|x| x == g))
                        } else {
                            w == g
                        }
                    });
                if !ok {
                    errs.push(format!(
                        "targets {got:?}, expected {want:?} (plan {})",
                        o.prototype.summary()
                    ));
                }
            }
            if let Some(n) = case.target_questions {
                if target_questions != n {
                    errs.push(format!(
                        "{target_questions} target question(s), expected {n}: {:?}",
                        human
                            .questions
                            .iter()
                            .map(|q| q.text.as_str())
                            .collect::<Vec<_>>()
                    ));
                }
            }
            if let Some(want) = &case.route {
                if &o.route != want {
                    errs.push(format!("route {:?}, expected {want:?}", o.route));
                }
            }
            if let Some(want) = &case.steps {
                let got: Vec<&str> = o.prototype.steps.iter().map(|s| s.action()).collect();
                if got.join(" ") != *want {
                    errs.push(format!("steps {:?}, expected {want:?}", got.join(" ")));
                }
            }
            if let Some(want) = &case.asks {
                let first = human
                    .questions
                    .iter()
                    .find(|q| matches!(q.topic, Topic::Target { .. }));
                if !first.is_some_and(|q| q.text.contains(want.as_str())) {
                    errs.push(format!(
                        "the first target question should contain {want:?}: {:?}",
                        first.map(|q| &q.text)
                    ));
                }
            }
        }
    }
    errs
}

#[test]
fn every_instruction_of_the_corpus() {
    let c: Instructions = serde_json::from_str(&corpus("instructions.json")).expect("corpus");
    assert!(
        c.cases.len() >= 100,
        "the corpus keeps at least 100 instructions"
    );
    let mut failures = Vec::new();
    for case in &c.cases {
        for e in check_instruction(case, &c.truths) {
            failures.push(format!(
                "[{}] {} ({}): {e}",
                case.class, case.instruction, case.scene
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} instructions went wrong:\n{}",
        failures.len(),
        c.cases.len(),
        failures.join("\n")
    );
}

#[derive(Deserialize)]
struct Answers {
    cases: Vec<AnswerCase>,
}

#[derive(Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
enum AnswerCase {
    Passability {
        class: String,
        scene: String,
        objects: Vec<String>,
        answer: String,
        expect: Vec<String>,
    },
    Choice {
        class: String,
        scene: String,
        candidates: Vec<String>,
        answer: String,
        expect: String,
        hedged: bool,
    },
    Confirm {
        class: String,
        answer: String,
        expect: Option<bool>,
    },
}

fn check_answer(case: &AnswerCase) -> Option<String> {
    match case {
        AnswerCase::Passability {
            scene: name,
            objects,
            answer,
            expect,
            class,
        } => {
            let s = scene(name);
            let idx: Vec<usize> = objects
                .iter()
                .map(|o| s.object_index(o).expect("corpus objects exist"))
                .collect();
            let got: Vec<String> = offline_passability(answer, &idx, &s)
                .iter()
                .map(|r| {
                    match (r.answer, r.hedged) {
                        (Some(Answer::Passable), false) => "passable",
                        (Some(Answer::Passable), true) => "passable?",
                        (Some(Answer::Blocked), _) => "blocked",
                        (Some(Answer::Unknown), _) => "unknown",
                        (None, _) => "unreadable",
                    }
                    .to_string()
                })
                .collect();
            (got != *expect).then(|| {
                format!("[{class}] {answer:?} about {objects:?}: read {got:?}, expected {expect:?}")
            })
        }
        AnswerCase::Choice {
            scene: name,
            candidates,
            answer,
            expect,
            hedged,
            class,
        } => {
            let s = scene(name);
            let idx: Vec<usize> = candidates
                .iter()
                .map(|o| s.object_index(o).expect("corpus objects exist"))
                .collect();
            let r = offline_choice(answer, &idx, &s, s.robot.start);
            let got = match r.choice {
                Choice::Object(o) => s.objects[o].id.clone(),
                Choice::Any => "any".into(),
                Choice::Unknown => "unknown".into(),
                Choice::NoneOfThem => "none".into(),
                Choice::Unreadable => "unreadable".into(),
            };
            (got != *expect || r.hedged != *hedged).then(|| {
                format!(
                    "[{class}] {answer:?} among {candidates:?}: read {got} (hedged {}), expected {expect} (hedged {hedged})",
                    r.hedged
                )
            })
        }
        AnswerCase::Confirm {
            answer,
            expect,
            class,
        } => {
            let got = confirmation(answer);
            (got != *expect).then(|| {
                format!("[{class}] read-back reply {answer:?}: read {got:?}, expected {expect:?}")
            })
        }
    }
}

#[test]
fn every_answer_of_the_corpus() {
    let c: Answers = serde_json::from_str(&corpus("answers.json")).expect("corpus");
    assert!(
        c.cases.len() >= 100,
        "the corpus keeps at least 100 answers"
    );
    let failures: Vec<String> = c.cases.iter().filter_map(check_answer).collect();
    assert!(
        failures.is_empty(),
        "{} of {} answers went wrong:\n{}",
        failures.len(),
        c.cases.len(),
        failures.join("\n")
    );
}

/// The corpus's refusals are errors of the right kind (exit 2 for bad input in the CLI).
#[test]
fn refusals_are_bad_input_errors() {
    let s = scene("paper-arena");
    let e = run_session(
        &s,
        "hover",
        &mut Offline::new(),
        &mut ScriptedHuman::new(Truth::default(), &s),
        &mut NoRecord,
        Config::default(),
        KnowledgeBase::default(),
    )
    .expect_err("refused");
    assert!(matches!(e, DialogueError::BadPlan { .. }), "{e}");
}
