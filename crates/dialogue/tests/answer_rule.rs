//! The answer rule as a property (issue 30, 5(iv)): over generated answers, an object becomes
//! passable only (a) when the whole typed answer is a plain affirmative about exactly the asked
//! objects, or (b) on a plain yes to a read-back naming each object with its reading.
//!
//! Answers are built from a grammar of their own here (not the reader's word lists): a plain yes
//! about the asked objects, then one *spoiler* that by construction makes it not plain: a
//! condition, a hedge, a second clause about another object, an indirect statement, a
//! self-correction, a question, or speech. Every spoiled answer must leave every asked object
//! not passable, for the offline backend and for a backend that reads everything as passable;
//! a plain typed one must make them passable. A whole session whose yes answers are all spoiled
//! and whose read-back replies are never a plain yes never plans through an uncertain object.

use coplan_core::Scene;
use coplan_dialogue::session::safety::{judge_passability, Decision};
use coplan_dialogue::wait::BoxFuture;
use coplan_dialogue::{
    run_session, Choice, ChoiceReading, Config, DialogueError, Grounding, Human, HumanError,
    KnowledgeBase, LanguageModel, NoRecord, Offline, Prototype, Question, Reading, Reply,
    TargetDescription, Topic, Usage,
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

const YES: &[&str] = &[
    "yes",
    "yeah",
    "yep",
    "sure",
    "okay",
    "yes, you can",
    "go ahead",
];
const TAIL: &[&str] = &[
    "",
    ", you can fly through {it}",
    ", {itis} fine",
    ", please do",
];
/// Spoilers: `{x}` an asked object, `{y}` another object of the scene.
const SPOILERS: &[&str] = &[
    "{p}, provided you stay low",
    "{p} as long as you go slowly",
    "{p} if you're careful",
    "{p}, unless it moves",
    "I think {p}",
    "{p}, probably",
    "maybe {p}",
    "{p}, I guess",
    "{p}, but the {y} is fine too",
    "{p}, and the {y} is also fine",
    "the {y}, {p}",
    "{p}, not the {y} though",
    "that's just a thin sheet",
    "it's only cloth",
    "it's hanging loose, nothing behind it",
    "no wait, {p}",
    "no, sorry, {p}",
    "{p}?",
    "{p}, but slowly",
    "the {x} is cracked but {p}",
    // Stop 46's outside probe: a question mark that is not last, a non-ASCII one, a trailing
    // ellipsis, a wink, the sarcastic "yeah right" and a dismissive "yeah yeah".
    "{p}?!",
    "{p}?.",
    "{p}？",
    "{p}‽",
    "{p}...",
    "{p}…",
    "{p} ;)",
    "yeah right",
    "yeah, right, {p}",
    "sure, yeah right",
    "yeah yeah, {p}",
];

/// One asked set, a plain yes about it, and one spoiler (or none).
#[derive(Debug, Clone)]
struct Case {
    scene: usize,
    asked_mask: usize,
    yes: usize,
    tail: usize,
    spoiler: Option<usize>,
    spoken: bool,
}

fn case() -> impl Strategy<Value = Case> {
    (
        0usize..3,
        1usize..8,
        0..YES.len(),
        0..TAIL.len(),
        prop::option::of(0..SPOILERS.len()),
        any::<bool>(),
    )
        .prop_map(|(scene, asked_mask, yes, tail, spoiler, spoken)| Case {
            scene,
            asked_mask,
            yes,
            tail,
            spoiler,
            spoken,
        })
}

fn asked(s: &Scene, mask: usize) -> Vec<usize> {
    let uncertain: Vec<usize> = (0..s.objects.len())
        .filter(|&i| s.objects[i].passable > 0.0 && s.objects[i].passable < 1.0)
        .collect();
    uncertain
        .iter()
        .enumerate()
        .filter(|(b, _)| mask & (1 << (b % 3)) != 0)
        .map(|(_, &i)| i)
        .collect()
}

fn render(c: &Case, s: &Scene, asked: &[usize]) -> String {
    let it = if asked.len() > 1 { "them" } else { "it" };
    let itis = if asked.len() > 1 { "they're" } else { "it's" };
    let plain = format!(
        "{}{}",
        YES[c.yes],
        TAIL[c.tail].replace("{itis}", itis).replace("{it}", it)
    );
    let x = s.objects[asked[0]].describe();
    let y = s
        .objects
        .iter()
        .enumerate()
        .find(|(i, o)| !asked.contains(i) && o.label != "wall" && o.describe() != x)
        .map(|(_, o)| o.describe())
        .unwrap_or_else(|| "person".into());
    match c.spoiler {
        None => plain,
        Some(k) => SPOILERS[k]
            .replace("{p}", &plain)
            .replace("{x}", &x)
            .replace("{y}", &y),
    }
}

/// A backend whose model reads every answer as a plain passable.
struct Credulous(Offline);

impl LanguageModel for Credulous {
    fn name(&self) -> String {
        "credulous".into()
    }
    fn prototype(
        &mut self,
        i: &str,
        s: &Scene,
        kb: &KnowledgeBase,
    ) -> Result<Prototype, DialogueError> {
        self.0.prototype(i, s, kb)
    }
    fn ground(
        &mut self,
        t: &TargetDescription,
        s: &Scene,
        kb: &KnowledgeBase,
    ) -> Result<Grounding, DialogueError> {
        self.0.ground(t, s, kb)
    }
    fn interpret_choice(
        &mut self,
        q: &str,
        a: &str,
        c: &[usize],
        s: &Scene,
        r: [f64; 2],
    ) -> Result<ChoiceReading, DialogueError> {
        self.0.interpret_choice(q, a, c, s, r)
    }
    fn interpret_passability(
        &mut self,
        _q: &str,
        _a: &str,
        o: &[usize],
        _s: &Scene,
    ) -> Result<Vec<Reading>, DialogueError> {
        Ok(vec![Reading::clear(coplan_core::Answer::Passable); o.len()])
    }
    fn usage(&self) -> Usage {
        Usage::default()
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(600))]

    /// Only a whole plain typed yes about exactly the asked objects makes them passable, for the
    /// offline backend and for one that reads everything as passable.
    #[test]
    fn passable_only_under_a(c in case()) {
        let s = scene(["paper-arena", "doorways", "warehouse"][c.scene]);
        let asked = asked(&s, c.asked_mask);
        prop_assume!(!asked.is_empty());
        let answer = render(&c, &s, &asked);
        let plain = c.spoiler.is_none() && !c.spoken;
        for model in [&mut Offline::new() as &mut dyn LanguageModel, &mut Credulous(Offline::new())] {
            let d = judge_passability(model, "", &answer, c.spoken, &asked, &s).expect("reads");
            for (&o, d) in asked.iter().zip(&d) {
                if plain {
                    prop_assert_eq!(*d, Decision::Passable, "{:?} about `{}`", answer, s.objects[o].id);
                } else {
                    prop_assert!(*d != Decision::Passable, "{:?} (spoken {}) made `{}` passable", answer, c.spoken, s.objects[o].id);
                }
            }
        }
    }
}

/// An operator whose every passability answer is spoiled and whose every read-back reply is
/// something other than a plain yes.
struct Spoiler {
    k: usize,
}

impl Human for Spoiler {
    fn ask<'a>(&'a mut self, q: &'a Question) -> BoxFuture<'a, Result<Reply, HumanError>> {
        self.k += 1;
        let text = match &q.topic {
            Topic::Target { candidates, .. } => candidates[0].clone(),
            Topic::ReadBack { .. } => [
                "yes, but slowly",
                "I think so",
                "yes if you're careful",
                "hmm",
                "yeah right",
                "yes?!",
                "sure...",
                "yes ;)",
                "yeah yeah",
            ][self.k % 9]
                .to_string(),
            Topic::Passability { .. } => SPOILERS[self.k % SPOILERS.len()]
                .replace("{p}", "yes")
                .replace("{x}", "net")
                .replace("{y}", "person"),
        };
        Box::pin(std::future::ready(Ok(Reply::typed(text))))
    }
}

/// (b): with no plain yes anywhere, no session plans through an uncertain object, whichever
/// backend reads the answers.
#[test]
fn no_plain_yes_no_passage() {
    for name in ["paper-arena", "doorways", "warehouse"] {
        let s = scene(name);
        for start in 0..SPOILERS.len() {
            for credulous in [false, true] {
                let mut offline = Offline::new();
                let mut cred = Credulous(Offline::new());
                let model: &mut dyn LanguageModel =
                    if credulous { &mut cred } else { &mut offline };
                let out = run_session(
                    &s,
                    "go to the person",
                    model,
                    &mut Spoiler { k: start },
                    &mut NoRecord,
                    Config::default(),
                    KnowledgeBase::default(),
                );
                let Ok(out) = out else { continue };
                for leg in out.legs.iter().filter_map(|l| l.path.as_ref()) {
                    assert!(
                        leg.hypothesis.is_empty(),
                        "{name}: planned through {:?} (credulous {credulous})",
                        leg.hypothesis
                    );
                }
                assert!(
                    out.kb.passable.values().all(|p| !p),
                    "{name}: {:?}",
                    out.kb.passable
                );
            }
        }
    }
    let _ = Choice::Any;
}
