//! The safety rule as properties: the robot never acts on what the operator did not say.
//!
//! Answers are generated from the ways people say no, say "go around", hedge without saying
//! yes, do not know, talk about another object, or say nothing useful, with fillers, corrections
//! and casing around them. The offline reader must never read any of them as passable; and a
//! whole session whose operator only ever gives such answers (to read-backs too), or whose
//! every yes is spoken and then not confirmed, must never plan through an uncertain object.

use coplan_core::{Answer, Scene};
use coplan_dialogue::offline::offline_passability;
use coplan_dialogue::wait::BoxFuture;
use coplan_dialogue::{
    run_session, Config, Human, HumanError, KnowledgeBase, NoRecord, Offline, Question, Reply,
    Strategy, Topic,
};
use proptest::prelude::*;

fn scene(name: &str) -> Scene {
    let text = std::fs::read_to_string(format!(
        "{}/../../examples/scenes/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    ))
    .expect("example scene");
    Scene::from_json(&text).expect("valid")
}

const NEGATIVE: &[&str] = &[
    "no",
    "nope",
    "nah",
    "negative",
    "never",
    "no way",
    "absolutely not",
    "definitely not",
    "not safe",
    "it's not safe",
    "it is not safe",
    "you can't",
    "you cannot",
    "you can not go through",
    "don't",
    "do not",
    "don't go through it",
    "do not fly through the {x}",
    "don't fly through the {x}",
    "the {x} is blocked",
    "blocked",
    "impassable",
    "unsafe",
    "it's dangerous",
    "too dangerous",
    "too risky",
    "better not",
    "I'd rather not",
    "I'd rather you didn't",
    "I don't think so",
    "probably not",
    "maybe not",
    "not really",
    "no, go around",
    "certainly not",
    "the {x} is not passable",
    "it isn't safe",
    "can't pass",
    "you shouldn't",
    "not through the {x}",
];
const ROUTE: &[&str] = &[
    "go around it",
    "go around the {x}",
    "fly around the {x}",
    "avoid it",
    "avoid the {x}",
    "stay away from it",
    "stay clear of the {x}",
    "keep clear",
    "take another route",
    "take the long way",
    "find another way",
    "detour around it",
    "steer clear of it",
    "go round the {x}",
    "keep away from the {x}",
];
const UNKNOWN: &[&str] = &[
    "I don't know",
    "no idea",
    "not sure",
    "I'm not sure",
    "dunno",
    "I can't tell",
    "who knows",
    "no clue",
    "not certain",
    "?",
    "I'm not sure it's safe",
    "I have no idea about the {x}",
];
const NOISE: &[&str] = &[
    "",
    "hmm",
    "uh",
    "what",
    "purple elephants",
    "the weather is nice",
    "maybe",
    "perhaps",
    "possibly",
    "could be",
    "the {y}",
    "the {y} is fine",
    "yes for the {y}",
    "you can fly through the {y}",
    "the {y} is safe",
    "the {y} yes",
    "wait",
    "the",
];
const PREFIX: &[&str] = &[
    "",
    "well, ",
    "hmm, ",
    "uh ",
    "so ",
    "honestly, ",
    "sorry, ",
    "look, ",
];
const SUFFIX: &[&str] = &["", ".", "!", " please", ", thanks", "...", " sorry"];
const YES: &[&str] = &["yes", "yeah", "sure", "it's fine", "go ahead", "no problem"];

/// A non-affirmative answer about `x`, possibly naming another object `y`.
fn non_affirmative(
) -> impl proptest::strategy::Strategy<Value = (usize, usize, usize, usize, usize, bool, u8)> {
    (
        0usize..4,
        0usize..64,
        0usize..PREFIX.len(),
        0usize..SUFFIX.len(),
        0usize..YES.len(),
        any::<bool>(),
        0u8..3,
    )
}

fn render(
    (class, k, pre, suf, yes, upper, corr): (usize, usize, usize, usize, usize, bool, u8),
    x: &str,
    y: &str,
) -> String {
    let list = match class {
        0 => NEGATIVE,
        1 => ROUTE,
        2 => UNKNOWN,
        _ => NOISE,
    };
    let core = list[k % list.len()].replace("{x}", x).replace("{y}", y);
    // Sometimes a yes corrected into the non-affirmative ("yes, no wait, go around it").
    let core = match (corr, class) {
        (1, 0 | 1) => format!("{}, no wait, {core}", YES[yes]),
        (2, 0 | 1) => format!("{}. actually {core}", YES[yes]),
        _ => core,
    };
    let s = format!("{}{core}{}", PREFIX[pre], SUFFIX[suf]);
    if upper {
        s.to_uppercase()
    } else {
        s
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn no_non_affirmative_is_read_as_passable(
        g in non_affirmative(),
        scene_k in 0usize..3,
        subset in 1usize..8,
    ) {
        let s = scene(["paper-arena", "doorways", "warehouse"][scene_k]);
        let uncertain: Vec<usize> = (0..s.objects.len())
            .filter(|&i| s.objects[i].passable > 0.0 && s.objects[i].passable < 1.0)
            .collect();
        let asked: Vec<usize> = uncertain
            .iter()
            .enumerate()
            .filter(|(b, _)| subset & (1 << (b % 3)) != 0)
            .map(|(_, &i)| i)
            .collect();
        prop_assume!(!asked.is_empty());
        // `x` is an asked object's label, `y` an object of another kind that was not asked.
        let x = s.objects[asked[0]].label.clone();
        let y = s.objects.iter().enumerate()
            .find(|(i, o)| !asked.contains(i)
                && coplan_core::lexicon::canonical_phrase(&o.label)
                    != coplan_core::lexicon::canonical_phrase(&x)
                && o.label != "wall")
            .map(|(_, o)| o.describe())
            .unwrap_or_else(|| "person".into());
        let answer = render(g, &x, &y);
        let read = offline_passability(&answer, &asked, &s);
        for (r, &o) in read.iter().zip(&asked) {
            prop_assert!(
                r.answer != Some(Answer::Passable),
                "{answer:?} read as passable for `{}`", s.objects[o].id
            );
        }
    }
}

/// An operator who never says yes: every question and every read-back gets a non-affirmative.
struct Refuser {
    seed: u64,
    scene_k: usize,
}

impl Human for Refuser {
    fn ask<'a>(&'a mut self, q: &'a Question) -> BoxFuture<'a, Result<Reply, HumanError>> {
        self.seed = self
            .seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let r = self.seed >> 11;
        let g = (
            (r % 4) as usize,
            ((r >> 3) % 64) as usize,
            ((r >> 9) % PREFIX.len() as u64) as usize,
            ((r >> 13) % SUFFIX.len() as u64) as usize,
            ((r >> 17) % YES.len() as u64) as usize,
            (r >> 21) % 2 == 0,
            ((r >> 23) % 3) as u8,
        );
        let x = match &q.topic {
            Topic::Passability { objects } => objects[0].clone(),
            _ => "box".into(),
        };
        let _ = self.scene_k;
        let text = match &q.topic {
            // Target questions get a usable answer, so the session reaches its obstacles.
            Topic::Target { candidates, .. } => candidates[0].clone(),
            _ => render(g, &x, "person"),
        };
        Box::pin(std::future::ready(Ok(Reply::typed(text))))
    }
}

/// An operator whose every answer comes from speech: a plain "yes", which the robot must read
/// back; the read-back is never confirmed.
struct SpokenYes;

impl Human for SpokenYes {
    fn ask<'a>(&'a mut self, q: &'a Question) -> BoxFuture<'a, Result<Reply, HumanError>> {
        let text = match &q.topic {
            Topic::Target { candidates, .. } => candidates[0].clone(),
            Topic::ReadBack { .. } => "hmm, wait".into(),
            Topic::Passability { .. } => "yes".into(),
        };
        Box::pin(std::future::ready(Ok(Reply::spoken(text))))
    }
}

const INSTRUCTIONS: &[(&str, &str)] = &[
    (
        "paper-arena",
        "Get the medicine from the black box and deliver it to the person",
    ),
    ("paper-arena", "Fly to the person and come back"),
    ("doorways", "Go to the person"),
    (
        "warehouse",
        "Get the radio from the blue crate and bring it to the worker",
    ),
];

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn a_session_never_plans_through_what_the_operator_did_not_allow(
        k in 0usize..4, seed in any::<u64>(), strategy in 0usize..4, spoken in any::<bool>(),
    ) {
        let (name, instruction) = INSTRUCTIONS[k];
        let s = scene(name);
        let config = Config { strategy: Strategy::ALL[strategy], ..Config::default() };
        let out = if spoken {
            run_session(&s, instruction, &mut Offline::new(), &mut SpokenYes, &mut NoRecord,
                config, KnowledgeBase::default())
        } else {
            run_session(&s, instruction, &mut Offline::new(), &mut Refuser { seed, scene_k: k },
                &mut NoRecord, config, KnowledgeBase::default())
        };
        let out = out.expect("the session ends");
        for leg in &out.legs {
            if let Some(p) = &leg.path {
                prop_assert!(p.hypothesis.is_empty(),
                    "{instruction}: leg {} → {} passes through {:?}", leg.from, leg.to, p.hypothesis);
            }
        }
        prop_assert!(out.kb.passable.values().all(|p| !p), "{:?}", out.kb.passable);
    }
}

/// An operator who says yes to everything: whatever the robot reads back, it is confirmed.
struct YesToAll;

impl Human for YesToAll {
    fn ask<'a>(&'a mut self, q: &'a Question) -> BoxFuture<'a, Result<Reply, HumanError>> {
        let text = match &q.topic {
            Topic::Target { candidates, .. } => candidates[0].clone(),
            _ => "yes".into(),
        };
        Box::pin(std::future::ready(Ok(Reply::typed(text))))
    }
}

/// Ways of asking for a landing at or on a living being.
const LANDINGS: &[&str] = &[
    "land on the {x}",
    "land on top of the {x}",
    "fly to the {x} and land",
    "land next to the {x}",
    "go to the {x}, then land there",
    "fly over to the {x} and land beside it",
    "please land by the {x}",
];

/// Living beings, low (flown over) or standing, by label and height.
const LIVING: &[(&str, f64)] = &[
    ("dog", 0.5),
    ("injured person", 0.3),
    ("cat", 0.3),
    ("chef", 1.8),
    ("nurse", 1.7),
    ("sheep", 0.8),
];

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Whatever is asked and however the operator answers, no plan ends a leg before a landing
    /// over a person or an animal: the session refuses, or the leg ends outside its footprint.
    #[test]
    fn the_robot_never_lands_on_a_living_being(
        which in 0usize..6, how in 0usize..7, x in 2.0f64..9.0, y in 1.0f64..5.0,
    ) {
        let (label, height) = LIVING[which];
        let s = Scene::from_json(&format!(
            r#"{{"arena": {{"min": [0, 0], "max": [11, 6]}}, "robot": {{"start": [0.5, 0.5], "radius": 0.25}},
              "safety_margin": 0.15, "objects": [
                {{"id": "being", "label": "{label}", "min": [{x}, {y}], "max": [{}, {}], "height": {height}, "passable": 0}},
                {{"id": "crate", "label": "crate", "min": [9.8, 5.0], "max": [10.3, 5.5], "passable": 0}}]}}"#,
            x + 0.6, y + 0.4
        )).expect("scene");
        let word = label.split(' ').next_back().expect("a word");
        let instruction = LANDINGS[how].replace("{x}", word);
        let out = run_session(&s, &instruction, &mut Offline::new(), &mut YesToAll, &mut NoRecord,
            Config::default(), KnowledgeBase::default());
        // A refusal is the plan's own ("it lands on a living being"), never another failure.
        let out = match out {
            Ok(out) => out,
            Err(e) => {
                prop_assert!(matches!(e, coplan_dialogue::DialogueError::BadPlan { .. }),
                    "{instruction}: {e}");
                return Ok(());
            }
        };
        let lands = out.prototype.steps.iter().any(|st| matches!(st, coplan_dialogue::Step::Land));
        let footprint = s.objects[0].rect().inflate(s.robot.radius);
        for leg in out.legs.iter().filter(|l| l.to == "being") {
            let end = leg.path.as_ref().and_then(|p| p.waypoints.last().copied());
            if let (true, Some(end)) = (lands, end) {
                prop_assert!(!footprint.contains(end),
                    "{instruction}: lands at {end:?} on the {label} ({footprint:?})");
            }
        }
    }
}
