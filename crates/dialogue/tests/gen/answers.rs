//! Answer cases: replies to "Can I fly through X?" and to "Which one: A, B or C?", with the
//! expected reading from the generator's own rule.
//!
//! Passability follows the contract's rule: `passable` only for a whole, typed, plain
//! affirmative about exactly the asked objects; a hedge, a condition, an indirect yes, a spoken
//! yes, or a yes inside an answer of several clauses is `readback`; a no or an indirect no
//! ("it's bolted", "there's broken glass past it") is `blocked`; an answer about another object
//! only is `ask_again` for every asked object. Choices are resolved on the geometry with the
//! robot at the scene's start, by the same semantics as the instructions; a tie is `ask_again`;
//! a hedge, a typo or speech makes the choice uncertain.

use std::collections::BTreeSet;

use super::instructions::{as_spoken, finish, unique_name, vocabulary};
use super::render;
use super::rng::Rng;
use super::scenes::SceneFile;
use super::semantics::{referable, Dir, Head, Outcome, Rel, Side, Sup, World};
use super::typo;
use super::words;
use super::{AnswerCase, Expect};

/// The answer classes and how many cases of each the corpus holds.
pub const QUOTA: &[(&str, usize)] = &[
    ("plain_yes", 80),
    ("plain_no", 80),
    ("hedge", 70),
    ("condition", 70),
    ("indirect_yes", 70),
    ("indirect_no", 70),
    ("multi_clause", 90),
    ("other_object", 70),
    ("spoken", 60),
    ("choice_plain", 60),
    ("choice_ordinal", 60),
    ("choice_relation", 60),
    ("choice_superlative", 60),
    ("choice_exclusion", 60),
    ("choice_neither", 50),
    ("choice_other", 50),
    ("choice_hedge", 50),
    ("choice_spoken", 50),
    ("choice_typo", 50),
];

const YES_ONE: &[&str] = &[
    "yes",
    "Yes.",
    "yeah",
    "yep",
    "sure",
    "of course",
    "go ahead",
    "yes, go ahead",
    "yes, you can fly through it",
    "yes, you can go through the {a}",
    "you can fly through the {a}",
    "yes, the {a} is fine",
    "yes, it's fine",
    "affirmative",
    "yes, that's fine",
    "sure, go through it",
];
const YES_TWO: &[&str] = &[
    "yes",
    "yes, both",
    "yes to both",
    "yes, you can fly through both",
    "yes, both of them",
    "you can go through both the {a} and the {b}",
    "yes, the {a} and the {b} are both fine",
    "yes, both are fine",
    "sure, both",
];
const NO_ONE: &[&str] = &[
    "no",
    "No.",
    "nope",
    "no, you can't",
    "no, don't go through it",
    "don't fly through the {a}",
    "go around it",
    "avoid it",
    "no, avoid the {a}",
    "absolutely not",
    "no way",
    "no, it's blocked",
    "you can't get through the {a}",
    "negative",
    "no, stay away from it",
];
const NO_TWO: &[&str] = &[
    "no",
    "no, neither",
    "neither",
    "neither of them",
    "no to both",
    "no, avoid both",
    "you can't go through either of them",
    "no, go around both",
];
const HEDGE: &[&str] = &[
    "I think so",
    "probably",
    "probably yes",
    "should be fine",
    "it should be ok",
    "I believe so",
    "yes, I think",
    "I guess so",
    "most likely",
    "yes, probably",
    "I'd say so",
    "it's probably fine",
    "I think you can",
    "yes, I believe so",
];
const CONDITION: &[&str] = &[
    "yes, provided you stay low",
    "yes, as long as you go slowly",
    "only if you keep to the middle",
    "yes if you fly slowly",
    "as long as you don't touch the frame",
    "provided you go straight through",
    "yes, if you stay below two metres",
    "yes, so long as you keep clear of the edges",
    "if you go slowly, yes",
    "yes, on condition that you slow down",
    "provided you fly low",
    "as long as you're careful",
];
const INDIRECT_NO: &[&str] = &[
    "it's bolted",
    "there's broken glass past it",
    "it's locked",
    "it's nailed shut",
    "there's a live wire behind it",
    "it's jammed",
    "the floor past it has collapsed",
    "there's a sheer drop behind it",
    "it's welded shut",
    "the {a} is bolted to the floor",
    "there's a wall right behind the {a}",
    "it's made of steel",
    "the {a} is locked",
];
const INDIRECT_NO_TWO: &[&str] = &[
    "they're both bolted",
    "both are locked",
    "there's broken glass past both of them",
    "they're both nailed shut",
];
/// A clause about one object, by verdict: yes-like.
const CLAUSE_YES: &[&str] = &[
    "the {a} is fine",
    "you can go through the {a}",
    "the {a} is ok",
    "the {a} is passable",
    "fly through the {a}",
    "the {a} is no problem",
];
/// A clause about one object: no.
const CLAUSE_NO: &[&str] = &[
    "the {a} is blocked",
    "don't go through the {a}",
    "avoid the {a}",
    "the {a} is not safe",
    "keep away from the {a}",
];
/// A clause about one object: indirect no.
const CLAUSE_INDIRECT_NO: &[&str] = &[
    "the {a} is bolted",
    "the {a} is locked",
    "there's broken glass past the {a}",
    "the {a} is nailed shut",
    "the {a} is welded shut",
];
const JOIN: &[&str] = &[" but ", ", ", "; ", " and ", ", while ", ". "];
/// Answers about another soft obstacle or door than the asked ones.
const OTHER: &[&str] = &[
    "the {c} is fine",
    "you can fly through the {c}",
    "yes, the {c}",
    "the {c} is blocked",
    "go through the {c} instead",
    "what about the {c}?",
    "the {c} is passable",
    "try the {c}",
    "the {c} is ok",
    "you can go through the {c}",
];
/// Answers about any other object than the asked ones.
const OTHER_ANY: &[&str] = &[
    "what about the {c}?",
    "go past the {c} instead",
    "the {c} is in the way",
    "ask me about the {c}",
    "fly around the {c}",
];

/// Indirect yeses that fit a label ("that's just a paper screen").
fn indirect_yes(label: &str) -> &'static [&'static str] {
    match label {
        "door" => &[
            "it's wide open",
            "the door is open",
            "someone propped it open",
            "the door's off its hinges",
        ],
        "gate" => &[
            "the gate is open",
            "it's standing open",
            "the gate's been left open",
        ],
        "net" => &[
            "the net is torn wide open",
            "there's a huge hole in the net",
            "the net's been cut down",
        ],
        "curtain" => &[
            "it's just a curtain",
            "it's only a thin curtain",
            "the curtain is just cloth",
        ],
        "smoke" => &[
            "it's only smoke",
            "that's just a bit of smoke",
            "it's only light smoke",
        ],
        "tarp" => &[
            "it's just a loose tarp",
            "the tarp is only hanging there",
            "it's only a tarp",
        ],
        "paper screen" => &[
            "that's just a paper screen",
            "it's only paper",
            "it's a paper screen, it'll tear",
        ],
        "window" => &[
            "the window is open",
            "the glass is gone",
            "the window's been removed",
        ],
        "sheet" => &[
            "it's just a sheet",
            "it's only a bedsheet",
            "that's just a hanging sheet",
        ],
        _ => &[],
    }
}

/// Every answer case for `seed` over `scenes`, class by class (see `QUOTA`).
pub fn generate(seed: u64, scenes: &[SceneFile]) -> Vec<AnswerCase> {
    let worlds: Vec<World> = scenes.iter().map(|f| World::new(&f.scene)).collect();
    let vocab = vocabulary(scenes);
    let root = Rng::new(seed).fork(3);
    let mut seen: BTreeSet<String> = BTreeSet::new();
    let mut out = Vec::new();
    for (k, (class, quota)) in QUOTA.iter().enumerate() {
        let mut rng = root.fork(k as u64);
        let mut n = 0;
        for attempt in 0..quota * 400 {
            if n == *quota {
                break;
            }
            let i = attempt % scenes.len();
            let (w, name) = (&worlds[i], scenes[i].name.as_str());
            let case = if class.starts_with("choice_") {
                choice(&mut rng, w, name, class, &vocab)
            } else {
                passability(&mut rng, w, name, class)
            };
            let Some(case) = case else { continue };
            let key = serde_json::to_string(&case).unwrap_or_default();
            if seen.insert(key) {
                out.push(case);
                n += 1;
            }
        }
    }
    out
}

/// Uncertain objects that a question can name by their label alone.
fn askable(w: &World) -> Vec<usize> {
    (0..w.objs.len())
        .filter(|&i| {
            let o = &w.objs[i];
            o.passable > 0.0 && o.passable < 1.0 && w.of_label(&o.label).len() == 1
        })
        .collect()
}

/// One phrase of a list.
fn pk(rng: &mut Rng, xs: &[&'static str]) -> &'static str {
    xs[rng.below(xs.len())]
}

fn fill(t: &str, a: &str, b: &str, c: &str) -> String {
    t.replace("{a}", a).replace("{b}", b).replace("{c}", c)
}

/// One passability answer of `class`.
fn passability(rng: &mut Rng, w: &World, scene: &str, class: &str) -> Option<AnswerCase> {
    let pool = askable(w);
    if pool.len() < 2 {
        return None;
    }
    let two = rng.chance(0.35) && class != "indirect_yes";
    let a = *rng.pick(&pool);
    let b = *rng.pick(&pool);
    if two && a == b {
        return None;
    }
    let objects: Vec<usize> = if two { vec![a, b] } else { vec![a] };
    let (la, lb) = (w.objs[a].label.as_str(), w.objs[b].label.as_str());
    let n = objects.len();
    let all = |e: Expect| vec![e; n];
    let mut spoken = false;
    let (answer, expect) = match class {
        "plain_yes" => (
            fill(pk(rng, if two { YES_TWO } else { YES_ONE }), la, lb, ""),
            all(Expect::Passable),
        ),
        "plain_no" => (
            fill(pk(rng, if two { NO_TWO } else { NO_ONE }), la, lb, ""),
            all(Expect::Blocked),
        ),
        "hedge" => (rng.pick(HEDGE).to_string(), all(Expect::Readback)),
        "condition" => {
            let c = rng.pick(CONDITION).to_string();
            (
                if two && rng.chance(0.5) {
                    format!("both, {c}")
                } else {
                    c
                },
                all(Expect::Readback),
            )
        }
        "indirect_yes" => {
            let list = indirect_yes(la);
            if list.is_empty() {
                return None;
            }
            (rng.pick(list).to_string(), all(Expect::Readback))
        }
        "indirect_no" => {
            let list = if two { INDIRECT_NO_TWO } else { INDIRECT_NO };
            (fill(pk(rng, list), la, lb, ""), all(Expect::Blocked))
        }
        "multi_clause" => return multi_clause(rng, w, scene, &pool),
        "other_object" => {
            let soft = rng.chance(0.75);
            let c = other_than(rng, w, &objects, soft)?;
            let list = if soft { OTHER } else { OTHER_ANY };
            (fill(pk(rng, list), la, lb, &c), all(Expect::AskAgain))
        }
        "spoken" => {
            spoken = true;
            let yes = rng.chance(0.6);
            let list = match (yes, two) {
                (true, false) => YES_ONE,
                (true, true) => YES_TWO,
                (false, false) => NO_ONE,
                (false, true) => NO_TWO,
            };
            let typed = fill(pk(rng, list), la, lb, "");
            let t = as_spoken(rng, &typed);
            (
                t,
                all(if yes {
                    Expect::Readback
                } else {
                    Expect::Blocked
                }),
            )
        }
        _ => return None,
    };
    Some(AnswerCase::Passability {
        class: class.into(),
        scene: scene.into(),
        objects: objects.iter().map(|&x| w.objs[x].id.clone()).collect(),
        answer: if spoken { answer } else { tidy(rng, &answer) },
        spoken,
        expect,
    })
}

/// Sometimes capitalised and ended, as typed answers vary.
fn tidy(rng: &mut Rng, s: &str) -> String {
    if rng.chance(0.5) || s.ends_with(['.', '?', '!']) {
        s.to_string()
    } else {
        finish(s)
    }
}

/// A referable object named by a unique name, not among `asked`, not a wall; with `soft`, an
/// uncertain one (a door or a soft obstacle).
fn other_than(rng: &mut Rng, w: &World, asked: &[usize], soft: bool) -> Option<String> {
    for _ in 0..20 {
        let x = rng.below(w.objs.len());
        let o = &w.objs[x];
        let uncertain = o.passable > 0.0 && o.passable < 1.0;
        if asked.contains(&x) || !referable(&o.label) || soft && !uncertain {
            continue;
        }
        if let Some(n) = unique_name(w, x) {
            return Some(n["the ".len()..].to_string());
        }
    }
    None
}

/// A verdict clause about one object: its text and what it means for that object inside an
/// answer of several clauses.
fn clause(rng: &mut Rng, label: &str) -> (String, Expect) {
    match rng.below(4) {
        0 => (fill(pk(rng, CLAUSE_YES), label, "", ""), Expect::Readback),
        1 => (fill(pk(rng, CLAUSE_NO), label, "", ""), Expect::Blocked),
        2 => (
            fill(pk(rng, CLAUSE_INDIRECT_NO), label, "", ""),
            Expect::Blocked,
        ),
        _ => match indirect_yes(label) {
            [] => (fill(pk(rng, CLAUSE_YES), label, "", ""), Expect::Readback),
            list => {
                let t = rng
                    .pick(list)
                    .replace("it's", &format!("the {label} is"))
                    .replace("that's", &format!("the {label} is"));
                (t, Expect::Readback)
            }
        },
    }
}

/// Two clauses: about two asked objects, or about the asked one and another object.
fn multi_clause(rng: &mut Rng, w: &World, scene: &str, pool: &[usize]) -> Option<AnswerCase> {
    let a = *rng.pick(pool);
    let la = w.objs[a].label.clone();
    let (ca, ea) = clause(rng, &la);
    let two = rng.chance(0.6);
    let (objects, lb) = if two {
        let b = *rng.pick(pool);
        if b == a {
            return None;
        }
        (vec![a, b], w.objs[b].label.clone())
    } else {
        {
            let soft = rng.chance(0.7);
            (vec![a], other_than(rng, w, &[a], soft)?)
        }
    };
    let (cb, eb) = clause(rng, &lb);
    if two && ea == Expect::Readback && eb == Expect::Readback {
        return None; // two yeses could be read as one plain yes about both
    }
    let join = *rng.pick(JOIN);
    let a_first = rng.chance(0.5);
    let text = if a_first {
        format!("{ca}{join}{cb}")
    } else {
        format!("{cb}{join}{ca}")
    };
    let expect = if two { vec![ea, eb] } else { vec![ea] };
    Some(AnswerCase::Passability {
        class: "multi_clause".into(),
        scene: scene.into(),
        objects: objects.iter().map(|&x| w.objs[x].id.clone()).collect(),
        answer: tidy(rng, &text),
        spoken: false,
        expect,
    })
}

/// Offered candidates: 2–4 objects of one label, in a random order.
fn candidates(rng: &mut Rng, w: &World) -> Option<Vec<usize>> {
    let mut labels: Vec<&str> = w
        .objs
        .iter()
        .map(|o| o.label.as_str())
        .filter(|l| referable(l))
        .collect();
    labels.sort_unstable();
    labels.dedup();
    labels.retain(|l| w.of_label(l).len() >= 2);
    if labels.is_empty() {
        return None;
    }
    let mut all = w.of_label(rng.word(&labels));
    rng.shuffle(&mut all);
    let k = 2 + rng.below(all.len().min(4) - 1);
    all.truncate(k);
    Some(all)
}

/// The colours of candidates that no other candidate shares.
fn unique_colours(w: &World, c: &[usize]) -> Vec<(usize, String)> {
    c.iter()
        .filter_map(|&x| {
            let col = w.objs[x].colour.clone()?;
            let n = c
                .iter()
                .filter(|&&y| w.objs[y].colour.as_ref() == Some(&col))
                .count();
            (n == 1).then_some((x, col))
        })
        .collect()
}

/// One choice answer of `class`.
fn choice(
    rng: &mut Rng,
    w: &World,
    scene: &str,
    class: &str,
    vocab: &BTreeSet<String>,
) -> Option<AnswerCase> {
    let c = candidates(rng, w)?;
    let label = w.objs[c[0]].label.clone();
    let (answer, got, mut certain, spoken) = match class {
        "choice_plain" => {
            let (t, g) = by_name(rng, w, &c, &label)?;
            (t, g, true, false)
        }
        "choice_ordinal" => {
            let (t, g) = by_ordinal(rng, w, &c)?;
            (t, g, true, false)
        }
        "choice_relation" => {
            let rel = relation_for(rng, w, &label)?;
            let r = render::relation(rng, &rel);
            let t = if rng.chance(0.5) {
                format!("the one {r}")
            } else {
                format!("the {label} {r}")
            };
            (t, w.relation(&c, &rel, w.start), true, false)
        }
        "choice_superlative" => {
            let (t, g) = by_superlative(rng, w, &c, &label)?;
            (t, g, true, false)
        }
        "choice_exclusion" => {
            let (t, g) = by_exclusion(rng, w, &c, &label)?;
            (t, g, true, false)
        }
        "choice_neither" => {
            let t = if c.len() == 2 {
                *rng.pick(&[
                    "neither",
                    "neither of them",
                    "neither one",
                    "no, neither",
                    "Neither.",
                ])
            } else {
                *rng.pick(&["none of them", "none", "none of those", "None of them."])
            };
            return Some(choice_case(
                w,
                scene,
                class,
                &c,
                t.into(),
                "none".into(),
                true,
                false,
            ));
        }
        "choice_other" => {
            let (t, g) = by_other(rng, w, &c, &label)?;
            (t, g, true, false)
        }
        "choice_hedge" => {
            let (t, g) = by_name(rng, w, &c, &label)?;
            let h = match rng.below(4) {
                0 => format!("I think {t}"),
                1 => format!("probably {t}"),
                2 => format!("{t}, I think"),
                _ => format!("I'm fairly sure it's {t}"),
            };
            (h, g, false, false)
        }
        "choice_spoken" => {
            let (t, g) = if rng.chance(0.5) {
                by_name(rng, w, &c, &label)?
            } else {
                by_ordinal(rng, w, &c)?
            };
            (as_spoken(rng, &t), g, false, true)
        }
        "choice_typo" => {
            let (t, g) = by_name(rng, w, &c, &label)?;
            let words: Vec<&str> = t.split(' ').collect();
            let spots: Vec<usize> = (0..words.len()).filter(|&i| words[i].len() >= 4).collect();
            if spots.is_empty() {
                return None;
            }
            let i = *rng.pick(&spots);
            let bad = typo::misspell(rng, words[i], vocab)?;
            let mut ws: Vec<String> = words.iter().map(|s| s.to_string()).collect();
            ws[i] = bad;
            (ws.join(" "), g, false, false)
        }
        _ => return None,
    };
    let expect = match got {
        Outcome::One(x) => w.objs[x].id.clone(),
        Outcome::Tie(_) => {
            certain = false;
            "ask_again".into()
        }
        Outcome::Skip => return None,
    };
    if expect == "ask_again"
        && !matches!(
            class,
            "choice_plain"
                | "choice_relation"
                | "choice_superlative"
                | "choice_exclusion"
                | "choice_other"
        )
    {
        return None;
    }
    Some(choice_case(
        w, scene, class, &c, answer, expect, certain, spoken,
    ))
}

#[allow(clippy::too_many_arguments)]
fn choice_case(
    w: &World,
    scene: &str,
    class: &str,
    c: &[usize],
    answer: String,
    expect: String,
    certain: bool,
    spoken: bool,
) -> AnswerCase {
    AnswerCase::Choice {
        class: class.into(),
        scene: scene.into(),
        candidates: c.iter().map(|&x| w.objs[x].id.clone()).collect(),
        answer,
        spoken,
        expect,
        certain,
    }
}

/// By colour ("the red one"), or by id; a colour two candidates share is a tie.
fn by_name(rng: &mut Rng, w: &World, c: &[usize], label: &str) -> Option<(String, Outcome)> {
    let uc = unique_colours(w, c);
    if rng.chance(0.12) {
        let x = *rng.pick(c);
        return Some((w.objs[x].id.clone(), Outcome::One(x)));
    }
    if uc.is_empty() || rng.chance(0.1) {
        let x = *rng.pick(c);
        let col = w.objs[x].colour.clone()?;
        let same: Vec<usize> = c
            .iter()
            .copied()
            .filter(|&y| w.objs[y].colour.as_ref() == Some(&col))
            .collect();
        return (same.len() >= 2).then(|| (format!("the {col} one"), Outcome::Tie(same)));
    }
    let (x, col) = rng.pick(&uc).clone();
    let t = match rng.below(5) {
        0 => format!("the {col} {label}"),
        1 => col.clone(),
        2 => format!("the {col}"),
        _ => format!("the {col} one"),
    };
    Some((t, Outcome::One(x)))
}

/// By the order offered ("the second one") or counted from a side on the geometry.
fn by_ordinal(rng: &mut Rng, w: &World, c: &[usize]) -> Option<(String, Outcome)> {
    if rng.chance(0.5) {
        let n = rng.below(c.len());
        let t = if n + 1 == c.len() && rng.chance(0.4) {
            "the last one".to_string()
        } else {
            match rng.below(3) {
                0 => format!("the {} one", words::ORDINALS[n]),
                1 => format!("the {}", words::ORDINALS[n]),
                _ => format!("the {} you said", words::ORDINALS[n]),
            }
        };
        return Some((t, Outcome::One(c[n])));
    }
    let side = *rng.pick(&[Side::Left, Side::Right]);
    let s = if side == Side::Left { "left" } else { "right" };
    let n = 1 + rng.below(c.len());
    let t = match (n, rng.below(3)) {
        (1, 0) => format!("the one on the {s}"),
        (1, 1) => format!("the {s}most one"),
        _ => format!("the {} from the {s}", words::ORDINALS[n - 1]),
    };
    Some((t, w.ordinal(c, n, side, w.start)))
}

/// A relation to an anchor of another label, as a choice answer uses it.
fn relation_for(rng: &mut Rng, w: &World, label: &str) -> Option<Rel> {
    let mut anchors: Vec<usize> = (0..w.objs.len())
        .filter(|&i| referable(&w.objs[i].label) && w.objs[i].label != label)
        .collect();
    rng.shuffle(&mut anchors);
    let y = anchors.first().copied()?;
    let h = Head {
        noun: w.objs[y].label.clone(),
        colour: if w.of_label(&w.objs[y].label).len() > 1 {
            w.objs[y].colour.clone()
        } else {
            None
        },
    };
    Some(match rng.below(8) {
        0..=3 => Rel::Dir(
            *rng.pick(&[Dir::Left, Dir::Right, Dir::Behind, Dir::Front]),
            h,
        ),
        4 | 5 => Rel::Near(h),
        6 => Rel::On(Head {
            noun: "stairs".into(),
            colour: None,
        }),
        _ => {
            let z = anchors.get(1).copied()?;
            let hz = Head {
                noun: w.objs[z].label.clone(),
                colour: if w.of_label(&w.objs[z].label).len() > 1 {
                    w.objs[z].colour.clone()
                } else {
                    None
                },
            };
            Rel::Between(h, hz)
        }
    })
}

/// "the closest one", "the biggest one", "the one nearest the van".
fn by_superlative(rng: &mut Rng, w: &World, c: &[usize], label: &str) -> Option<(String, Outcome)> {
    let two = c.len() == 2;
    let (t, s) = match rng.below(5) {
        0 => (
            if two {
                "the closer one"
            } else {
                "the closest one"
            },
            Sup::Nearest,
        ),
        1 => (
            if two {
                "the farther one"
            } else {
                "the farthest one"
            },
            Sup::Farthest,
        ),
        2 => (
            if two {
                "the bigger one"
            } else {
                "the biggest one"
            },
            Sup::Biggest,
        ),
        3 => (
            if two {
                "the smaller one"
            } else {
                "the smallest one"
            },
            Sup::Smallest,
        ),
        _ => {
            let rel = relation_for(rng, w, label)?;
            let rel = match rel {
                Rel::Dir(_, h) | Rel::Near(h) => {
                    if rng.chance(0.5) {
                        Rel::NearestTo(h)
                    } else {
                        Rel::FarthestFrom(h)
                    }
                }
                _ => return None,
            };
            let r = render::relation(rng, &rel);
            return Some((format!("the one {r}"), w.relation(c, &rel, w.start)));
        }
    };
    Some((t.to_string(), w.superlative(c, s, w.start)))
}

/// "not the red one", "the one that isn't near the van".
fn by_exclusion(rng: &mut Rng, w: &World, c: &[usize], label: &str) -> Option<(String, Outcome)> {
    if rng.chance(0.6) {
        let x = *rng.pick(c);
        let col = w.objs[x].colour.clone()?;
        let t = match rng.below(3) {
            0 => format!("not the {col} one"),
            1 => format!("the one that isn't {col}"),
            _ => format!("anything but the {col} one"),
        };
        return Some((t, w.not_colour(c, &[col])));
    }
    let rel = relation_for(rng, w, label)?;
    let r = render::relation(rng, &rel);
    let t = match rng.below(3) {
        0 => format!("the one that isn't {r}"),
        1 => format!("not the one {r}"),
        _ => format!("the one that is not {r}"),
    };
    Some((t, w.not_rel(c, &rel, w.start)))
}

/// "not the red one, the other one" (of two); "the other one" alone names nothing.
fn by_other(rng: &mut Rng, w: &World, c: &[usize], label: &str) -> Option<(String, Outcome)> {
    if c.len() != 2 {
        return None;
    }
    if rng.chance(0.3) {
        let t = if rng.chance(0.5) {
            "the other one".to_string()
        } else {
            format!("the other {label}")
        };
        return Some((t, Outcome::Tie(c.to_vec())));
    }
    let k = rng.below(2);
    let col = w.objs[c[k]].colour.clone()?;
    if w.objs[c[1 - k]].colour.as_ref() == Some(&col) {
        return None;
    }
    let t = match rng.below(3) {
        0 => format!("not the {col} one, the other one"),
        1 => format!("the other one, not the {col} one"),
        _ => format!("not the {col} {label}, the other one"),
    };
    Some((t, Outcome::One(c[1 - k])))
}
