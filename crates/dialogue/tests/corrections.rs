//! "A no, or a correction, is read again" (issue 30, 2): a refused read-back of a plan takes the
//! operator's correction and reads that back; a refused read-back of an answer reads the
//! correction as the next answer; a plain no to a plan ends the session with nothing flown.

use coplan_core::Scene;
use coplan_dialogue::session::{run_session, Config, NoRecord};
use coplan_dialogue::{
    Claim, DialogueError, HumanError, ImmediateHuman, KnowledgeBase, Offline, Question, Topic,
};

fn warehouse() -> Scene {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/scenes/warehouse.json"
    );
    Scene::from_json(&std::fs::read_to_string(path).expect("the warehouse scene"))
        .expect("a valid scene")
}

/// Answers plan read-backs from a queue, passability questions and their read-backs as told.
struct Operator {
    plans: Vec<&'static str>,
    passability: &'static str,
    passable_read_back: &'static str,
    asked: Vec<String>,
}

impl ImmediateHuman for Operator {
    fn answer(&mut self, q: &Question) -> Result<String, HumanError> {
        self.asked.push(q.text.clone());
        Ok(match &q.topic {
            Topic::ReadBack {
                claim: Claim::Plan { .. },
            } => {
                if self.plans.is_empty() {
                    return Err(HumanError::Script("no more plan replies".into()));
                }
                self.plans.remove(0)
            }
            Topic::ReadBack {
                claim: Claim::Passable { .. },
            } => self.passable_read_back,
            Topic::Passability { .. } => self.passability,
            _ => "any",
        }
        .to_string())
    }
}

fn spoken() -> Config {
    Config {
        spoken_instruction: true,
        ..Config::default()
    }
}

#[test]
fn a_corrected_plan_is_read_back_and_flown_as_corrected() {
    let scene = warehouse();
    let mut op = Operator {
        plans: vec!["no, the green crate", "yes"],
        passability: "no",
        passable_read_back: "no",
        asked: Vec::new(),
    };
    let out = run_session(
        &scene,
        "go to the red crate",
        &mut Offline::new(),
        &mut op,
        &mut NoRecord,
        spoken(),
        KnowledgeBase::default(),
    )
    .expect("the corrected plan is confirmed");
    assert_eq!(out.targets.len(), 1);
    assert_eq!(out.targets[0].object, "green-crate");
    let plans: Vec<&String> = op
        .asked
        .iter()
        .filter(|t| t.starts_with("I'll fly"))
        .collect();
    assert_eq!(plans.len(), 2, "{:?}", op.asked);
    assert!(plans[1].contains("green crate"), "{plans:?}");
}

#[test]
fn a_plain_no_to_the_plan_flies_nothing() {
    let scene = warehouse();
    let mut op = Operator {
        plans: vec!["no"],
        passability: "no",
        passable_read_back: "no",
        asked: Vec::new(),
    };
    let err = run_session(
        &scene,
        "go to the red crate",
        &mut Offline::new(),
        &mut op,
        &mut NoRecord,
        spoken(),
        KnowledgeBase::default(),
    )
    .expect_err("nothing is flown");
    assert!(
        matches!(err, DialogueError::PlanNotConfirmed { .. }),
        "{err}"
    );
}

#[test]
fn a_correction_to_an_answer_read_back_is_read_as_the_next_answer() {
    let scene = warehouse();
    let mut op = Operator {
        plans: vec!["yes"],
        passability: "probably",
        passable_read_back: "no, it's bolted",
        asked: Vec::new(),
    };
    let out = run_session(
        &scene,
        "go to the blue crate",
        &mut Offline::new(),
        &mut op,
        &mut NoRecord,
        Config::default(),
        KnowledgeBase::default(),
    )
    .expect("a plan");
    assert!(!out.kb.passable.is_empty(), "{:?}", op.asked);
    assert!(
        out.kb.passable.values().all(|p| !p),
        "a corrected 'it's bolted' blocks: {:?}",
        out.kb.passable
    );
    // The correction was read, not followed by the same question again.
    let read_backs = op
        .asked
        .iter()
        .filter(|t| t.starts_with("I understood"))
        .count();
    let questions = op
        .asked
        .iter()
        .filter(|t| t.contains("fly through"))
        .count();
    assert!(read_backs >= 1 && questions >= read_backs, "{:?}", op.asked);
    for p in out.legs.iter().flat_map(|l| l.path.iter()) {
        assert!(p.hypothesis.is_empty(), "no path assumes a bolted object");
    }
}
