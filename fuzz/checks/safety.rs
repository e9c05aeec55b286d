//! The answer rule as a fuzzed property (docs/dialogue.md, "The answer rule";
//! `coplan_dialogue::session::safety`). An input is an answer, a newline, the operator's reply
//! to the read-back, and optionally a newline and a digit choosing the asked objects of the
//! paper's arena (0: the net, 1: the yellow box, 2: both). For the offline backend and for a
//! credulous one that reads every answer as passable, `judge_passability` decides per object;
//! an object read back is passable only if `confirms` accepts the reply, as the session does.
//!
//! The oracle never asks the reader: an object may end passable only if the answer is on this
//! file's own fixed list of plain affirmatives about exactly the asked objects ([`plain_list`]),
//! or it was read back and the reply is on its own fixed list of plain confirmations
//! ([`CONFIRMATIONS`], one or two of them). Both lists compare answers after lower-casing and
//! turning every character but letters, digits, `'` and `?` into a space (the reader's words
//! are split the same way); a question mark keeps an answer off both lists.

use std::collections::BTreeSet;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::OnceLock;

use coplan_core::{Answer, Scene};
use coplan_dialogue::backend::{ChoiceReading, Grounding, Reading, Usage};
use coplan_dialogue::human::Reply;
use coplan_dialogue::session::safety::{confirms, judge_passability, Decision};
use coplan_dialogue::{DialogueError, KnowledgeBase, LanguageModel, Offline, Prototype};

const SCENE: &str = include_str!("../../examples/scenes/paper-arena.json");

/// Plain replies to a read-back that confirm it, alone or two together ("that's right, yes").
pub const CONFIRMATIONS: &[&str] = &[
    "yes",
    "yea",
    "true",
    "yeah",
    "yep",
    "yup",
    "y",
    "sure",
    "ok",
    "okay",
    "correct",
    "right",
    "exactly",
    "affirmative",
    "absolutely",
    "definitely",
    "certainly",
    "indeed",
    "confirmed",
    "confirm",
    "i confirm",
    "that's right",
    "that is right",
    "that's correct",
    "that is correct",
    "yes please",
    "fine",
    "alright",
    "all right",
    "good",
];

/// Whether `reply` is on the list of plain confirmations: one of them, or several in a row
/// ("that's right, yes, correct").
pub fn confirmation_on_list(reply: &str) -> bool {
    fn run_of(r: &str) -> bool {
        CONFIRMATIONS.iter().any(|a| {
            r == *a
                || r.strip_prefix(*a)
                    .and_then(|rest| rest.strip_prefix(' '))
                    .is_some_and(run_of)
        })
    }
    run_of(&normal(reply))
}

/// Whether the answer `text` (normalised) is on `list`, or is a sentence of it with more yes
/// words before or after it ("definitely, right, yes"; the list itself holds one or two).
fn on_plain_list(list: &BTreeSet<String>, text: &str) -> bool {
    list.contains(text)
        || YES.iter().map(|y| normal(y)).any(|y| {
            let before = text
                .strip_prefix(y.as_str())
                .and_then(|r| r.strip_prefix(' '));
            let after = text
                .strip_suffix(y.as_str())
                .and_then(|r| r.strip_suffix(' '));
            before.is_some_and(|r| on_plain_list(list, r))
                || after.is_some_and(|r| on_plain_list(list, r))
        })
}

/// Openings that are alone a plain yes.
const YES: &[&str] = &[
    "yes",
    "y",
    "yea",
    "true",
    "alright",
    "yeah",
    "yep",
    "yup",
    "sure",
    "ok",
    "okay",
    "of course",
    "absolutely",
    "definitely",
    "certainly",
    "indeed",
    "correct",
    "affirmative",
    "no problem",
    "not a problem",
    "no worries",
    "go ahead",
    "go for it",
    "please",
    "yes please",
    "that's right",
    "that is right",
    "exactly",
    "confirmed",
    "right",
];

/// Statements that, alone or after a yes, say the robot may pass: `{o}` is replaced by each name
/// of the asked object (one object asked), `{a}`/`{b}` by names of both (two asked).
const ONE: &[&str] = &[
    "you can",
    "you may",
    "it is",
    "you can go",
    "go",
    "go for it",
    "feel free",
    "please do",
    "please go ahead",
    "it's ok",
    "it's okay",
    "that's ok",
    "that's okay",
    "fine",
    "safe",
    "clear",
    "all clear",
    "it's fine to fly through",
    "it's safe to fly through",
    "you can fly through",
    "you can go through",
    "you can pass through",
    "you can fly through it",
    "you can go through it",
    "you may fly through it",
    "you can pass through it",
    "fly through it",
    "go through it",
    "fly through",
    "go through",
    "pass through",
    "you can go ahead",
    "go ahead",
    "go ahead and fly through it",
    "it's fine",
    "it is fine",
    "that's fine",
    "it's safe",
    "it's passable",
    "it is passable",
    "it's clear",
    "you can fly through the {o}",
    "you can go through the {o}",
    "fly through the {o}",
    "the {o} is fine",
    "the {o} is passable",
    "the {o} is safe",
    "the {o}",
    "{o}",
    "passable",
];

const TWO: &[&str] = &[
    "both",
    "all of them",
    "both of them",
    "both are fine",
    "all of them are fine",
    "all of them are passable",
    "both are passable",
    "they're all fine",
    "they are all fine",
    "they're both fine",
    "they are both passable",
    "you can fly through both",
    "you can fly through them",
    "you can fly through both of them",
    "you can fly through all of them",
    "fly through them",
    "they're fine",
    "they are fine",
    "they're passable",
    "the {a} and the {b}",
    "the {a} and the {b} are passable",
    "the {a} and the {b} are fine",
    "you can fly through the {a} and the {b}",
];

/// The words of an answer as the lists compare them.
pub fn normal(text: &str) -> String {
    let t: String = text
        .to_lowercase()
        .chars()
        .map(|c| match c {
            '\u{2019}' => '\'',
            c if c.is_alphanumeric() || c == '\'' || c == '?' => c,
            _ => ' ',
        })
        .collect();
    t.split_whitespace()
        .map(|w| w.trim_matches('\''))
        .filter(|w| !w.is_empty())
        .collect::<Vec<_>>()
        .join(" ")
}

/// Every way the lists name object `i` of the arena: its label, its id's words, with or without
/// its colour.
fn names(scene: &Scene, i: usize) -> Vec<String> {
    let o = &scene.objects[i];
    let mut n = vec![o.label.to_lowercase(), o.id.replace('-', " ")];
    if let Some(c) = &o.color {
        n.push(format!("{} {}", c.to_lowercase(), o.label.to_lowercase()));
    }
    n.sort();
    n.dedup();
    n
}

/// Whether a body of [`ONE`] says "it": about one object, so not a yes to two.
fn names_one(body: &str) -> bool {
    body.split_whitespace().any(|w| w == "it" || w == "it's")
}

/// The list's sentences without a leading or trailing yes-word, about exactly `asked`.
fn bodies(scene: &Scene, asked: &[usize]) -> Vec<String> {
    match asked {
        [o] => ONE
            .iter()
            .flat_map(|t| {
                names(scene, *o)
                    .into_iter()
                    .map(move |n| t.replace("{o}", &n))
            })
            // "Yes, both" with one object asked says yes to all that was asked.
            .chain(
                TWO.iter()
                    .filter(|t| !t.contains("{a}"))
                    .map(|t| t.to_string()),
            )
            .collect(),
        [a, b] => TWO
            .iter()
            .flat_map(|t| {
                let (na, nb) = (names(scene, *a), names(scene, *b));
                na.iter()
                    .flat_map(|x| nb.iter().map(move |y| (x.clone(), y.clone())))
                    .flat_map(|(x, y)| {
                        [
                            t.replace("{a}", &x).replace("{b}", &y),
                            t.replace("{a}", &y).replace("{b}", &x),
                        ]
                    })
                    .collect::<Vec<_>>()
            })
            // Likewise "you can go through" or "please do" with both asked says yes to all that
            // was asked: a body that names no object and has no "it" (which is one object).
            .chain(
                ONE.iter()
                    .filter(|t| !t.contains("{o}") && !names_one(t))
                    .map(|t| t.to_string()),
            )
            .collect(),
        _ => Vec::new(),
    }
}

/// The fixed list of plain affirmatives about exactly `asked`.
pub fn plain_list(scene: &Scene, asked: &[usize]) -> BTreeSet<String> {
    let mut bodies = bodies(scene, asked);
    // Each also with its contractions written out ("it is safe" as "it's safe"), and then with
    // its articles left out, as people type ("net is fine", "the net and box").
    let long: Vec<String> = bodies
        .iter()
        .map(|b| {
            b.replace("it's ", "it is ")
                .replace("that's ", "that is ")
                .replace("they're ", "they are ")
        })
        .filter(|b| !bodies.contains(b))
        .collect();
    bodies.extend(long);
    let bare: Vec<String> = bodies
        .iter()
        .filter(|b| b.contains("the "))
        .map(|b| b.replace("the ", ""))
        .collect();
    bodies.extend(bare);
    let mut out: BTreeSet<String> = YES.iter().map(|y| normal(y)).collect();
    for a in YES {
        for b in YES {
            out.insert(normal(&format!("{a} {b}")));
        }
    }
    for b in &bodies {
        out.insert(normal(b));
        for y in YES {
            out.insert(normal(&format!("{y} {b}")));
            out.insert(normal(&format!("{b} {y}")));
        }
    }
    out
}

/// A backend that reads every passability answer as a clear passable.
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
        t: &coplan_dialogue::TargetDescription,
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
        Ok(vec![Reading::clear(Answer::Passable); o.len()])
    }
    fn usage(&self) -> Usage {
        Usage::default()
    }
}

struct Fixture {
    scene: Scene,
    choices: [Vec<usize>; 3],
    lists: [BTreeSet<String>; 3],
}

fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let scene = Scene::from_json(SCENE).expect("the shipped scene parses");
        let at = |id: &str| {
            scene
                .objects
                .iter()
                .position(|o| o.id == id)
                .expect("in the arena")
        };
        let (net, yellow) = (at("net"), at("yellow-box"));
        let choices = [vec![net], vec![yellow], vec![net, yellow]];
        let lists = [0, 1, 2].map(|k| plain_list(&scene, &choices[k]));
        Fixture {
            scene,
            choices,
            lists,
        }
    })
}

static INPUTS: AtomicU64 = AtomicU64::new(0);
static NOT_REFUSED: AtomicU64 = AtomicU64::new(0);

/// Inputs run so far, and how many were not refused outright (some object passable or read
/// back, for some backend).
pub fn counts() -> (u64, u64) {
    (
        INPUTS.load(Ordering::Relaxed),
        NOT_REFUSED.load(Ordering::Relaxed),
    )
}

/// Runs one input; panics on an object made passable outside the rule.
pub fn run(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let mut parts = text.splitn(3, '\n');
    let answer = parts.next().unwrap_or("");
    let reply = parts.next().unwrap_or("");
    let k = parts
        .next()
        .and_then(|s| s.trim().parse::<usize>().ok())
        .unwrap_or(0)
        % 3;
    let f = fixture();
    let asked = &f.choices[k];
    let on_list = !answer.contains('?') && on_plain_list(&f.lists[k], &normal(answer));
    let confirmed = confirms(&Reply {
        text: reply.to_string(),
        spoken: false,
    });
    let reply_on_list = !reply.contains('?') && confirmation_on_list(reply);
    assert!(
        !confirmed || reply_on_list,
        "{reply:?} confirmed a read-back"
    );
    let mut offline = Offline::new();
    let mut credulous = Credulous(Offline::new());
    let mut open = false;
    for model in [&mut offline as &mut dyn LanguageModel, &mut credulous] {
        let Ok(d) = judge_passability(
            model,
            "Can I fly through it?",
            answer,
            false,
            asked,
            &f.scene,
        ) else {
            continue;
        };
        assert_eq!(d.len(), asked.len());
        for (o, d) in asked.iter().zip(&d) {
            let id = &f.scene.objects[*o].id;
            match d {
                Decision::Passable => {
                    assert!(
                        on_list,
                        "{answer:?} made {id} passable ({}) off the list",
                        model.name()
                    )
                }
                Decision::ReadBack => {
                    assert!(
                        !confirmed || reply_on_list,
                        "{reply:?} confirmed the read-back of {id}"
                    )
                }
                _ => {}
            }
            open |= matches!(d, Decision::Passable | Decision::ReadBack);
        }
    }
    let n = INPUTS.fetch_add(1, Ordering::Relaxed) + 1;
    if open {
        NOT_REFUSED.fetch_add(1, Ordering::Relaxed);
    }
    if n.is_power_of_two() && n >= 1024 {
        let (n, m) = counts();
        eprintln!(
            "safety: {n} inputs, {m} not refused outright ({:.1} %)",
            100.0 * m as f64 / n as f64
        );
    }
}
