//! The offline backend: a deterministic, rule-based stand-in for the language model.
//!
//! It covers the imperative forms of the paper's commands and their everyday variants:
//! "get / pick up / take / grab / fetch X from Y", "deliver / bring / take / give it (them, both
//! of them) to Z", "go / fly to Z", "and then …", "(and) back to your initial position" /
//! "return to the start", "hover", "land". Grounding matches label synonyms, colours, size words
//! (big, small), distance words (nearest, farthest, "nearest the door") and directions: left
//! and right as seen from the robot (the frame convention), compass words on the map's axes.
//! Answers are read as yes/no, per-object lists ("the net yes, the smoke no"),
//! "neither"/"both", "only the net", an object named by id, label or colour, "any will do", and
//! "I don't know".
//!
//! What it cannot parse it says so, with what it did understand, and never guesses a plan.
//!
//! One file per stage: `instruction` (instruction → prototype: words, clauses, steps),
//! `discourse` (fillers and corrections), `typo` (corrections against the scene's and the
//! lexicon's words), `duration` (hover durations), `refexp` (referring expressions: the typed
//! structure and its recursive-descent parser), `denote` (their evaluation on the geometry, with
//! the contract's robot-view frame and the "close" thresholds), `locate` (the pass over a
//! prototype's steps that resolves its targets), `grounding` (description → priors and tool),
//! `answers` (answer text → choice or passability). Words come from the one lexicon,
//! [`coplan_core::lexicon`].

mod answers;
mod choice;
mod denote;
mod discourse;
mod duration;
mod frame;
mod grounding;
mod instruction;
mod locate;
mod names;
pub mod phrases;
pub mod plain;
pub mod refexp;
mod typo;

use coplan_core::Scene;

pub use answers::offline_passability;
pub use choice::offline_choice;
pub use coplan_core::lexicon::{canonical_label, object_label, words};
pub use denote::{
    denote, Context as DenoteContext, Denotation, CLEAR_NEAR, CLOSE_METRES, CLOSE_RATIO,
};
// The target answers' own close-call margins (`offline/choice` on `offline/frame`), beside the
// instructions' (`denote`); both are documented in docs/dialogue.md.
pub use frame::{
    CLOSE_METRES as CHOICE_CLOSE_METRES, CLOSE_RATIO as CHOICE_CLOSE_RATIO, NEAR_RATIO,
};
pub use grounding::{offline_priors, offline_tool};
pub use instruction::parse_instruction;
pub use locate::relocate;
pub use phrases::{correction, hedged, last_correction};
pub use plain::{confirmation, cues, plain_affirmative, Cues};

use crate::backend::{ChoiceReading, Grounding, LanguageModel, Reading, Usage};
use crate::kb::KnowledgeBase;
use crate::prototype::{Prototype, TargetDescription};
use crate::DialogueError;

/// The offline backend.
#[derive(Debug, Clone, Default)]
pub struct Offline {
    usage: Usage,
}

impl Offline {
    /// A new offline backend.
    pub fn new() -> Self {
        Offline::default()
    }
}

impl LanguageModel for Offline {
    fn name(&self) -> String {
        "offline".into()
    }

    fn prototype(
        &mut self,
        instruction: &str,
        scene: &Scene,
        _kb: &KnowledgeBase,
    ) -> Result<Prototype, DialogueError> {
        self.usage.calls += 1;
        parse_instruction(instruction, scene)
    }

    fn ground(
        &mut self,
        target: &TargetDescription,
        scene: &Scene,
        kb: &KnowledgeBase,
    ) -> Result<Grounding, DialogueError> {
        self.usage.calls += 1;
        Ok(Grounding {
            priors: offline_priors(target, scene, kb),
            tool: offline_tool(target, scene, kb),
        })
    }

    fn interpret_choice(
        &mut self,
        _question: &str,
        answer: &str,
        candidates: &[usize],
        scene: &Scene,
        robot: [f64; 2],
    ) -> Result<ChoiceReading, DialogueError> {
        self.usage.calls += 1;
        Ok(offline_choice(answer, candidates, scene, robot))
    }

    fn interpret_passability(
        &mut self,
        _question: &str,
        answer: &str,
        objects: &[usize],
        scene: &Scene,
    ) -> Result<Vec<Reading>, DialogueError> {
        self.usage.calls += 1;
        Ok(offline_passability(answer, objects, scene))
    }

    fn usage(&self) -> Usage {
        self.usage
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::backend::{Choice, Tool};
    use coplan_core::Answer;

    fn choose(answer: &str, c: &[usize], s: &Scene) -> Choice {
        offline_choice(answer, c, s, s.robot.start).choice
    }
    use crate::prototype::Step;
    use coplan_core::Object;

    fn arena() -> Scene {
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../examples/scenes/paper-arena.json"
        ))
        .expect("example scene");
        Scene::from_json(&text).expect("valid")
    }

    fn nav(p: &Prototype) -> Vec<(String, Option<String>)> {
        p.steps
            .iter()
            .filter_map(|s| match s {
                Step::Navigate { target } => Some((target.text.clone(), target.item.clone())),
                Step::ReturnToStart => Some(("START".into(), None)),
                _ => None,
            })
            .collect()
    }

    #[test]
    fn parses_the_papers_three_commands() {
        let s = arena();
        let p = parse_instruction(
            "Get the medicine from the box and deliver it to the person.",
            &s,
        )
        .expect("parses");
        assert_eq!(
            p.summary(),
            "navigate(the box) → pick_up(medicine) → navigate(the person) → drop_off(medicine)"
        );
        let p = parse_instruction(
            "Pick up the medicine from the box, deliver it to the person and back to your initial position.",
            &s,
        )
        .expect("parses");
        assert_eq!(nav(&p).last().expect("some").0, "START");
        let p = parse_instruction(
            "Pick up medicine from the black box and then take the bandage from the blue box and deliver both of them to the person",
            &s,
        )
        .expect("parses");
        assert_eq!(
            p.summary(),
            "navigate(the black box) → pick_up(medicine) → navigate(the blue box) → pick_up(bandage) → navigate(the person) → drop_off(medicine, bandage)"
        );
    }

    #[test]
    fn everyday_variants() {
        let s = arena();
        let p = parse_instruction(
            "grab the medicine from the black box then bring it to the injured person",
            &s,
        )
        .expect("parses");
        assert_eq!(nav(&p).len(), 2);
        let p = parse_instruction("Take the water from the box to the person", &s).expect("parses");
        assert_eq!(
            p.summary(),
            "navigate(the box) → pick_up(water) → navigate(the person) → drop_off(water)"
        );
        let p = parse_instruction("Fly to the blue box and land", &s).expect("parses");
        assert_eq!(p.summary(), "navigate(the blue box) → land");
        let p = parse_instruction(
            "Take the medicine to the person, then return to the start",
            &s,
        )
        .expect("parses");
        assert_eq!(nav(&p)[0].0, "where the medicine is");
        assert_eq!(nav(&p)[2].0, "START");
    }

    #[test]
    fn refuses_what_it_cannot_parse() {
        let s = arena();
        assert!(matches!(
            parse_instruction("   ", &s),
            Err(DialogueError::EmptyInstruction)
        ));
        let e = parse_instruction("Get the medicine from the box and sing a song", &s)
            .expect_err("not understood");
        let msg = e.to_string();
        assert!(msg.contains("sing a song"), "{msg}");
        assert!(msg.contains("navigate(the box)"), "{msg}");
        assert!(msg.contains("--backend openai"), "{msg}");
    }

    #[test]
    fn grounding_priors_and_tools() {
        let s = arena();
        let kb = KnowledgeBase::default();
        let box_ = TargetDescription {
            text: "the box".into(),
            item: Some("medicine".into()),
            ..Default::default()
        };
        let p = offline_priors(&box_, &s, &kb);
        let ids: Vec<&str> = (0..p.len())
            .filter(|&i| p[i] >= 0.5)
            .map(|i| s.objects[i].id.as_str())
            .collect();
        assert_eq!(ids, vec!["blue-box", "black-box", "yellow-box"]);
        let black = TargetDescription {
            text: "the black box".into(),
            item: None,
            ..Default::default()
        };
        let p = offline_priors(&black, &s, &kb);
        assert_eq!((0..p.len()).filter(|&i| p[i] >= 0.5).count(), 1);
        let near = TargetDescription {
            text: "the nearest box".into(),
            item: None,
            ..Default::default()
        };
        assert_eq!(offline_tool(&near, &s, &kb), Tool::Nearest { from: None });
        let near_net = TargetDescription {
            text: "the box nearest the net".into(),
            item: None,
            ..Default::default()
        };
        let net = s.object_index("net");
        assert_eq!(
            offline_tool(&near_net, &s, &kb),
            Tool::Nearest { from: net }
        );
        let big = TargetDescription {
            text: "the big box".into(),
            item: None,
            ..Default::default()
        };
        assert_eq!(offline_tool(&big, &s, &kb), Tool::Largest);
        let mut kb2 = KnowledgeBase::default();
        kb2.item_location
            .insert("medicine".into(), "black-box".into());
        let p = offline_priors(&box_, &s, &kb2);
        assert_eq!(p[s.object_index("black-box").expect("exists")], 1.0);
        assert_eq!(p.iter().sum::<f64>(), 1.0);
    }

    #[test]
    fn reads_choices() {
        let s = arena();
        let c: Vec<usize> = ["blue-box", "black-box", "yellow-box"]
            .iter()
            .map(|i| s.object_index(i).expect("exists"))
            .collect();
        assert_eq!(choose("The black box.", &c, &s), Choice::Object(c[1]));
        assert_eq!(
            choose("it's in the yellow one", &c, &s),
            Choice::Object(c[2])
        );
        assert_eq!(
            choose("not the yellow one, the blue one", &c, &s),
            Choice::Object(c[0])
        );
        assert_eq!(choose("the second", &c, &s), Choice::Object(c[1]));
        // A negation scopes over the alternatives "or" joins: both are excluded.
        assert_eq!(
            choose("not the blue one or the black one", &c, &s),
            Choice::Object(c[2])
        );
        assert!(!offline_choice("not the blue one or the black one", &c, &s, s.robot.start).hedged);
        assert_eq!(choose("any of them", &c, &s), Choice::Any);
        assert_eq!(choose("I don't know", &c, &s), Choice::Unknown);
        assert_eq!(choose("the box", &c, &s), Choice::Unreadable);
        assert_eq!(choose("purple elephants", &c, &s), Choice::Unreadable);
    }

    /// "round the back of Y", "at the rear of Y": the place behind Y, in a target answer too.
    #[test]
    fn the_back_of_an_anchor_is_behind_it() {
        let o = |id: &str, label: &str, min: [f64; 2], max: [f64; 2]| serde_json::json!({"id": id, "label": label, "min": min, "max": max, "passable": 0.0});
        let scene = serde_json::json!({
            "arena": {"min": [0.0, 0.0], "max": [10.0, 10.0]},
            "resolution": 0.1,
            "robot": {"start": [5.0, 0.5], "radius": 0.25},
            "safety_margin": 0.15,
            "objects": [
                o("van", "van", [4.5, 4.5], [5.5, 5.5]),
                o("box-1", "box", [4.8, 6.6], [5.2, 7.0]),
                o("box-2", "box", [8.5, 6.0], [8.9, 6.4]),
            ]
        });
        let s = Scene::from_json(&scene.to_string()).expect("scene");
        let c = vec![1, 2];
        for said in [
            "the one round the back of the van",
            "the one at the rear of the van",
        ] {
            let r = offline_choice(said, &c, &s, s.robot.start);
            assert_eq!(r.choice, Choice::Object(1), "{said}");
            assert!(!r.hedged, "{said}");
        }
    }

    #[test]
    fn reads_passability() {
        let s = arena();
        let o = vec![
            s.object_index("net").expect("net"),
            s.object_index("yellow-box").expect("yb"),
        ];
        let p = |a: &str| -> Vec<Option<Answer>> {
            offline_passability(a, &o, &s)
                .into_iter()
                .map(|r| r.answer)
                .collect()
        };
        use Answer::*;
        assert_eq!(p("yes"), vec![Some(Passable), Some(Passable)]);
        assert_eq!(p("No."), vec![Some(Blocked), Some(Blocked)]);
        assert_eq!(p("neither"), vec![Some(Blocked), Some(Blocked)]);
        assert_eq!(p("yes, both"), vec![Some(Passable), Some(Passable)]);
        // An exclusion after a yes is a no about what it names; the rest is an inference.
        for a in [
            "yes except the net",
            "all but the net",
            "fine, apart from the net",
        ] {
            assert_eq!(p(a), vec![Some(Blocked), Some(Passable)], "{a}");
            assert!(offline_passability(a, &o, &s)[1].hedged, "{a}");
        }
        assert_eq!(
            p("the net yes, the yellow box no"),
            vec![Some(Passable), Some(Blocked)]
        );
        assert_eq!(
            p("you can fly through the net but not the box"),
            vec![Some(Passable), Some(Blocked)]
        );
        assert_eq!(p("only the net"), vec![Some(Passable), Some(Blocked)]);
        assert_eq!(p("I don't know"), vec![Some(Unknown), Some(Unknown)]);
        assert_eq!(
            p("the net is fine, not sure about the yellow box"),
            vec![Some(Passable), Some(Unknown)]
        );
        assert_eq!(p("bananas"), vec![None, None]);
    }

    #[test]
    fn look_alike_objects_are_told_apart_by_id() {
        // Pins the complex-3 failure: two grey smokes, "the grey smoke yes, the grey smoke no"
        // read both as blocked. The scripted human now names them by id, and an id beats a label.
        let mut s = arena();
        for (id, y) in [("smoke-a", 0.5), ("smoke-b", 2.0)] {
            s.objects.push(Object {
                id: id.into(),
                label: "smoke".into(),
                color: Some("grey".into()),
                min: [1.0, y],
                max: [1.5, y + 0.5],
                height: None,
                confidence: None,
                passable: 0.5,
                embedding: None,
            });
        }
        let o = vec![
            s.object_index("smoke-a").expect("a"),
            s.object_index("smoke-b").expect("b"),
        ];
        assert_eq!(
            offline_passability("smoke-a yes, smoke-b no", &o, &s)
                .iter()
                .map(|r| r.answer)
                .collect::<Vec<_>>(),
            vec![Some(Answer::Passable), Some(Answer::Blocked)]
        );
    }
}
