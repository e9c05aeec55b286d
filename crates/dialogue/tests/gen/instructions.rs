//! Instruction cases: mission shapes × referring expressions × discourse, with the expected
//! route from the generator's semantics.
//!
//! A case is built in three steps. A *shape* fixes the actions (go; fetch; fetch and deliver;
//! two visits; hover for a duration; land; return; back to an earlier object; bring it back) and
//! how many objects it names. Each named object is a *referring expression* sampled from one
//! family (plain, relation, superlative, ordinal, exclusion) and evaluated with the robot where
//! it is at that step (the start, then the previous target). Then the *discourse* layer dresses
//! the sentence (anaphora, corrections, fillers, a typo, speech) without changing what it means.
//! A case is kept only when every expression denotes one object (or, for the `ambiguous` class,
//! when the last one is a tie), so every expectation is definite.

use std::collections::BTreeSet;

use super::render;
use super::rng::Rng;
use super::scenes::{SceneFile, PALETTE, PEOPLE};
use super::semantics::{Desc, Dir, Head, Outcome, Rel, Side, Sup, World, P};
use super::typo;
use super::words;
use super::InstructionCase;

/// The instruction classes and how many cases of each the corpus holds.
pub const QUOTA: &[(&str, usize)] = &[
    ("plain", 170),
    ("relation", 220),
    ("superlative", 170),
    ("ordinal", 170),
    ("exclusion", 170),
    ("anaphora_return", 190),
    ("duration", 150),
    ("correction", 170),
    ("filler", 150),
    ("typo", 170),
    ("spoken", 150),
    ("ambiguous", 150),
    ("unusable", 170),
];

/// A scene prepared for generation.
pub struct Ctx<'a> {
    /// The scene file.
    pub file: &'a SceneFile,
    /// The semantics' view of it.
    pub world: World,
}

/// A family of referring expressions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Family {
    /// A head noun with colour (or size) words.
    Plain,
    /// left of, behind, near, on, between …
    Relation,
    /// nearest, farthest, biggest, nearest to Y …
    Superlative,
    /// the second from the left, the first, the middle one
    Ordinal,
    /// not red, neither … nor, not the one on …
    Exclusion,
}

const FAMILIES: &[Family] = &[
    Family::Plain,
    Family::Relation,
    Family::Superlative,
    Family::Ordinal,
    Family::Exclusion,
];

/// The mission shapes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Shape {
    Go,
    Fetch,
    FetchDeliver,
    FetchDeliverReturn,
    GoGo,
    HoverAt,
    LandAt,
    GoReturn,
    GoGoBack,
    FetchBringBack,
    FetchThem,
}

impl Shape {
    /// How many objects the shape names (a back-to repeats the first, not counted).
    fn slots(self) -> usize {
        match self {
            Shape::FetchDeliver
            | Shape::FetchDeliverReturn
            | Shape::GoGo
            | Shape::GoGoBack
            | Shape::FetchThem => 2,
            _ => 1,
        }
    }

    /// Whether slot `i` is a place to fetch from or deliver to (no doors or soft obstacles).
    fn carries(self, i: usize) -> bool {
        matches!(
            (self, i),
            (Shape::Fetch | Shape::FetchBringBack, 0)
                | (
                    Shape::FetchDeliver | Shape::FetchDeliverReturn | Shape::FetchThem,
                    _
                )
        )
    }
}

/// Every instruction case for `seed` over `scenes`, class by class (see `QUOTA`).
pub fn generate(seed: u64, scenes: &[SceneFile]) -> Vec<InstructionCase> {
    let ctxs: Vec<Ctx> = scenes
        .iter()
        .map(|f| Ctx {
            file: f,
            world: World::new(&f.scene),
        })
        .collect();
    let vocab = vocabulary(scenes);
    let root = Rng::new(seed).fork(2);
    let mut seen: BTreeSet<(String, String)> = BTreeSet::new();
    let mut out = Vec::new();
    for (k, (class, quota)) in QUOTA.iter().enumerate() {
        let mut rng = root.fork(k as u64);
        let mut n = 0;
        for attempt in 0..quota * 400 {
            if n == *quota {
                break;
            }
            let ctx = &ctxs[attempt % ctxs.len()];
            let Some(case) = one(&mut rng, ctx, class, &vocab) else {
                continue;
            };
            if seen.insert((case.scene.clone(), case.instruction.to_lowercase())) {
                out.push(case);
                n += 1;
            }
        }
    }
    out
}

/// Every word the generator knows: typos must land on none of them.
pub fn vocabulary(scenes: &[SceneFile]) -> BTreeSet<String> {
    let lists: &[&[&str]] = &[
        words::GO,
        words::FETCH,
        words::DELIVER,
        words::DELIVER_PERSON,
        words::DELIVER_THEM,
        words::ITEMS,
        words::RETURN,
        words::BRING_BACK,
        words::GREETING,
        words::POLITE,
        words::URGENT,
        words::URGENT_OPEN,
        words::CLOSER,
        words::LEFT_OF,
        words::RIGHT_OF,
        words::BEHIND,
        words::IN_FRONT_OF,
        words::NEAR,
        words::NEAREST_TO,
        words::FARTHEST_FROM,
        words::ORDINALS,
        words::ABSENT,
        words::COMMON,
        PALETTE,
        PEOPLE,
    ];
    let mut v: BTreeSet<String> = BTreeSet::new();
    let mut add = |s: &str| {
        for w in s.split(|c: char| !c.is_ascii_alphabetic() && c != '\'') {
            if !w.is_empty() {
                v.insert(w.to_lowercase());
            }
        }
    };
    lists.iter().flat_map(|l| l.iter()).for_each(|s| add(s));
    scenes.iter().flat_map(|s| &s.scene.objects).for_each(|o| {
        add(&o.label);
        o.color.iter().for_each(|c| add(c));
    });
    v
}

/// One case of `class`, or `None` when this attempt found no definite expectation.
fn one(rng: &mut Rng, ctx: &Ctx, class: &str, vocab: &BTreeSet<String>) -> Option<InstructionCase> {
    match class {
        "unusable" => unusable(rng, ctx, vocab),
        "correction" => correction(rng, ctx),
        _ => composed(rng, ctx, class, vocab),
    }
}

/// The shapes and the featured family of a class.
fn plan_for(rng: &mut Rng, class: &str) -> (Shape, Option<Family>) {
    use Shape::*;
    let basic = [Go, Fetch, FetchDeliver, GoGo];
    match class {
        "plain" | "filler" => (
            *rng.pick(&[Go, Fetch, FetchDeliver, GoGo, LandAt]),
            Some(Family::Plain),
        ),
        "relation" => (*rng.pick(&basic), Some(Family::Relation)),
        "superlative" => (*rng.pick(&basic), Some(Family::Superlative)),
        "ordinal" => (*rng.pick(&basic), Some(Family::Ordinal)),
        "exclusion" => (*rng.pick(&basic), Some(Family::Exclusion)),
        "anaphora_return" => (
            *rng.pick(&[
                HoverAt,
                LandAt,
                GoReturn,
                GoGoBack,
                FetchBringBack,
                FetchDeliverReturn,
                FetchThem,
            ]),
            None,
        ),
        "duration" => (HoverAt, None),
        "ambiguous" => (
            *rng.pick(&[Go, Fetch, HoverAt, LandAt, FetchDeliver, GoGo]),
            None,
        ),
        _ => (
            *rng.pick(&[Go, Fetch, FetchDeliver, GoGo, HoverAt, GoReturn]),
            None,
        ),
    }
}

/// The resolved objects of a mission: expression, outcome, target index per slot.
struct Resolved {
    descs: Vec<Desc>,
    targets: Vec<Option<usize>>,
    tie: Vec<usize>,
}

/// Samples and evaluates the slots of a shape; the featured slot uses the featured family.
fn resolve(
    rng: &mut Rng,
    ctx: &Ctx,
    shape: Shape,
    feature: Option<Family>,
    allow_tie: bool,
) -> Option<Resolved> {
    let n = shape.slots();
    let featured = rng.below(n);
    let w = &ctx.world;
    let mut r = Resolved {
        descs: Vec::new(),
        targets: Vec::new(),
        tie: Vec::new(),
    };
    let mut p: P = w.start;
    let mut prev: Option<usize> = None;
    for i in 0..n {
        let fam = match feature {
            Some(f) if i == featured => f,
            Some(_) => Family::Plain,
            None if allow_tie && i == n - 1 => *rng.pick(FAMILIES),
            None => {
                if rng.chance(0.7) {
                    Family::Plain
                } else {
                    *rng.pick(FAMILIES)
                }
            }
        };
        let d = if feature == Some(Family::Exclusion) && i == featured && i == 1 && rng.chance(0.3)
        {
            let pv = prev?;
            Desc::Other(
                Head {
                    noun: w.objs[pv].label.clone(),
                    colour: None,
                },
                pv,
            )
        } else {
            sample(rng, w, fam)
        };
        let t = match w.eval(&d, p) {
            Outcome::One(t) if Some(t) != prev => t,
            Outcome::Tie(v) if allow_tie && i == n - 1 && !prev.is_some_and(|x| v.contains(&x)) => {
                r.tie = v;
                r.descs.push(d);
                r.targets.push(None);
                return Some(r);
            }
            _ => return None,
        };
        let o = &w.objs[t];
        if shape.carries(i) && o.passable > 0.0 && o.passable < 1.0 {
            return None;
        }
        r.descs.push(d);
        r.targets.push(Some(t));
        p = o.c;
        prev = Some(t);
    }
    (!allow_tie).then_some(r)
}

/// A referable object chosen at random, and a head for it (colour sometimes, or when needed).
fn some_head(rng: &mut Rng, w: &World, need_many: bool) -> Option<(usize, Head)> {
    let pool: Vec<usize> = (0..w.objs.len())
        .filter(|&i| super::semantics::referable(&w.objs[i].label))
        .filter(|&i| !need_many || w.of_label(&w.objs[i].label).len() >= 2)
        .collect();
    if pool.is_empty() {
        return None;
    }
    let i = *rng.pick(&pool);
    let o = &w.objs[i];
    let many = w.of_label(&o.label).len() > 1;
    let colour = if many && rng.chance(0.75) || !many && rng.chance(0.2) {
        o.colour.clone()
    } else {
        None
    };
    Some((
        i,
        Head {
            noun: o.label.clone(),
            colour,
        },
    ))
}

/// A head for an anchor with a label different from `not`.
fn anchor(rng: &mut Rng, w: &World, not: &str) -> Option<Head> {
    for _ in 0..8 {
        let (_, h) = some_head(rng, w, false)?;
        if h.noun != not {
            return Some(h);
        }
    }
    None
}

/// A referring expression of a family (it may denote nothing; `eval` decides).
pub fn sample(rng: &mut Rng, w: &World, fam: Family) -> Desc {
    let fallback = Desc::Plain(Head {
        noun: "none".into(),
        colour: None,
    });
    sample_opt(rng, w, fam).unwrap_or(fallback)
}

fn sample_opt(rng: &mut Rng, w: &World, fam: Family) -> Option<Desc> {
    match fam {
        Family::Plain => {
            let (_, h) = some_head(rng, w, false)?;
            Some(Desc::Plain(h))
        }
        Family::Relation => {
            let many = rng.chance(0.7);
            let (_, mut h) = some_head(rng, w, many)?;
            if rng.chance(0.6) {
                h.colour = None;
            }
            Some(Desc::Related(
                h.clone(),
                sample_rel(rng, w, &h.noun, false)?,
            ))
        }
        Family::Superlative => {
            let (_, h) = some_head(rng, w, true)?;
            let h = Head { colour: None, ..h };
            Some(match rng.below(6) {
                0 | 1 => Desc::Super(h, Sup::Nearest),
                2 => Desc::Super(h, Sup::Farthest),
                3 => Desc::Super(h, *rng.pick(&[Sup::Biggest, Sup::Smallest])),
                _ => Desc::Related(h.clone(), sample_rel(rng, w, &h.noun, true)?),
            })
        }
        Family::Ordinal => ordinal_desc(rng, w),
        Family::Exclusion => exclusion_desc(rng, w),
    }
}

/// A relation to an anchor of another label; `superlative` picks nearest-to / farthest-from.
fn sample_rel(rng: &mut Rng, w: &World, noun: &str, superlative: bool) -> Option<Rel> {
    let y = anchor(rng, w, noun)?;
    if superlative {
        return Some(if rng.chance(0.6) {
            Rel::NearestTo(y)
        } else {
            Rel::FarthestFrom(y)
        });
    }
    Some(match rng.below(10) {
        0..=4 => Rel::Dir(
            *rng.pick(&[Dir::Left, Dir::Right, Dir::Behind, Dir::Front]),
            y,
        ),
        5..=6 => Rel::Near(y),
        7 => Rel::On(Head {
            noun: "stairs".into(),
            colour: None,
        }),
        _ => Rel::Between(y, anchor(rng, w, noun)?),
    })
}

fn ordinal_desc(rng: &mut Rng, w: &World) -> Option<Desc> {
    let (_, h) = some_head(rng, w, true)?;
    let h = Head { colour: None, ..h };
    let n = w.of_label(&h.noun).len();
    Some(match rng.below(8) {
        0 => Desc::First(h),
        1 => Desc::Middle(h),
        _ => Desc::Ordinal(
            h,
            1 + rng.below(n.min(5)),
            *rng.pick(&[Side::Left, Side::Right]),
        ),
    })
}

fn exclusion_desc(rng: &mut Rng, w: &World) -> Option<Desc> {
    let (i, h) = some_head(rng, w, true)?;
    let h = Head { colour: None, ..h };
    if rng.chance(0.35) {
        return Some(Desc::NotRel(h.clone(), sample_rel(rng, w, &h.noun, false)?));
    }
    let mut colours: Vec<String> = w
        .of_label(&h.noun)
        .iter()
        .filter(|&&x| x != i)
        .filter_map(|&x| w.objs[x].colour.clone())
        .collect();
    colours.sort();
    colours.dedup();
    rng.shuffle(&mut colours);
    colours.truncate(1 + rng.below(2));
    Some(Desc::NotColour(h, colours))
}

/// The parts of a rendered mission.
struct Text {
    text: String,
    steps: String,
    also_ok: Vec<String>,
    back_to_first: bool,
}

/// Renders a shape with its slots' noun phrases.
fn mission_text(
    rng: &mut Rng,
    ctx: &Ctx,
    shape: Shape,
    np: &[String],
    r: &Resolved,
    class: &str,
    spoken: bool,
) -> Option<Text> {
    let go = *rng.pick(words::GO);
    let fetch = *rng.pick(words::FETCH);
    let item = *rng.pick(words::ITEMS);
    let then = *rng.pick(words::THEN);
    let deliver = |rng: &mut Rng, i: usize| -> &'static str {
        let person = r
            .targets
            .get(i)
            .copied()
            .flatten()
            .is_some_and(|t| is_person(&ctx.world.objs[t].label));
        if person && rng.chance(0.4) {
            rng.word(words::DELIVER_PERSON)
        } else {
            rng.word(words::DELIVER)
        }
    };
    let (dtext, dspoken, secs) = *rng.pick(words::DURATIONS);
    let dur = if spoken { dspoken } else { dtext };
    let t = |text: String, steps: &str| {
        Some(Text {
            text,
            steps: steps.into(),
            also_ok: vec![],
            back_to_first: false,
        })
    };
    match shape {
        Shape::Go => t(format!("{go} {}", np[0]), "navigate"),
        Shape::Fetch => match rng.below(3) {
            0 => t(
                format!("{go} {} and pick up the {item}", np[0]),
                "navigate pick_up",
            ),
            _ => t(
                format!("{fetch} the {item} from {}", np[0]),
                "navigate pick_up",
            ),
        },
        Shape::FetchDeliver => {
            let d = deliver(rng, 1);
            let sep = if rng.chance(0.5) { " and " } else { then };
            t(
                format!("{fetch} the {item} from {}{sep}{d} {}", np[0], np[1]),
                "navigate pick_up navigate drop_off",
            )
        }
        Shape::FetchDeliverReturn => {
            let d = deliver(rng, 1);
            let back = rng.pick(words::RETURN);
            t(
                format!(
                    "{fetch} the {item} from {}, {d} {}{then}{back}",
                    np[0], np[1]
                ),
                "navigate pick_up navigate drop_off return_to_start",
            )
        }
        Shape::GoGo => {
            let second = if rng.chance(0.5) {
                "to"
            } else {
                rng.pick(words::GO)
            };
            t(
                format!("{go} {}{then}{second} {}", np[0], np[1]),
                "navigate navigate",
            )
        }
        Shape::HoverAt => {
            let steps = format!("navigate hover:{secs}");
            let text = if class == "anaphora_return" {
                match rng.below(4) {
                    0 => format!("{go} {} and hover above it for {dur}", np[0]),
                    1 => format!("{go} {} and wait there for {dur}", np[0]),
                    2 => format!("{go} {}{then}hover there for {dur}", np[0]),
                    _ => format!("{go} {} and stay there for {dur}", np[0]),
                }
            } else {
                match rng.below(5) {
                    0 => format!("hover over {} for {dur}", np[0]),
                    1 => format!("hover above {} for {dur}", np[0]),
                    2 => format!("{go} {} and hover for {dur}", np[0]),
                    3 => format!("wait at {} for {dur}", np[0]),
                    _ => format!("{go} {}, then hover for {dur}", np[0]),
                }
            };
            t(text, &steps)
        }
        Shape::LandAt => {
            let text = if class == "anaphora_return" {
                match rng.below(3) {
                    0 => format!("{go} {} and land there", np[0]),
                    1 => format!("{go} {}{then}land next to it", np[0]),
                    _ => format!("{go} {} and land beside it", np[0]),
                }
            } else {
                format!("{} {}", rng.pick(&["land next to", "land beside"]), np[0])
            };
            t(text, "navigate land")
        }
        Shape::GoReturn => {
            let sep = if rng.chance(0.5) { " and " } else { then };
            t(
                format!("{go} {}{sep}{}", np[0], rng.pick(words::RETURN)),
                "navigate return_to_start",
            )
        }
        Shape::GoGoBack => {
            let first = r.targets[0].and_then(|x| unique_name(&ctx.world, x))?;
            let back = match rng.below(3) {
                0 => format!("{then}back to {first}"),
                1 => format!(" and return to {first}"),
                _ => format!("{then}go back to {first}"),
            };
            let mut x = t(
                format!("{go} {}{then}to {}{back}", np[0], np[1]),
                "navigate navigate navigate",
            )?;
            x.back_to_first = true;
            Some(x)
        }
        Shape::FetchBringBack => {
            let b = rng.pick(words::BRING_BACK);
            let mut x = t(
                format!("{fetch} the {item} from {} and {b}", np[0]),
                "navigate pick_up return_to_start drop_off",
            )?;
            x.also_ok = vec!["navigate pick_up return_to_start".into()];
            Some(x)
        }
        Shape::FetchThem => {
            let other = *rng.pick(words::ITEMS);
            if other == item {
                return None;
            }
            let d = rng.pick(words::DELIVER_THEM);
            let mut x = t(
                format!(
                    "{fetch} the {item} and the {other} from {} and {d} {}",
                    np[0], np[1]
                ),
                "navigate pick_up navigate drop_off",
            )?;
            x.also_ok = vec![
                "navigate pick_up pick_up navigate drop_off".into(),
                "navigate pick_up pick_up navigate drop_off drop_off".into(),
                "navigate pick_up navigate drop_off drop_off".into(),
            ];
            Some(x)
        }
    }
}

/// Whether a label names a person.
pub fn is_person(label: &str) -> bool {
    label == "worker" || PEOPLE.contains(&label)
}

/// The shortest plain name that denotes exactly object `x`: "the van", "the red crate".
pub fn unique_name(w: &World, x: usize) -> Option<String> {
    let o = &w.objs[x];
    let bare = Head {
        noun: o.label.clone(),
        colour: None,
    };
    if w.matches(&bare).len() == 1 {
        return Some(render::head(&bare));
    }
    let h = Head {
        noun: o.label.clone(),
        colour: o.colour.clone(),
    };
    (o.colour.is_some() && w.matches(&h).len() == 1).then(|| render::head(&h))
}

/// A case built from a shape, expressions and the class's discourse layer.
fn composed(
    rng: &mut Rng,
    ctx: &Ctx,
    class: &str,
    vocab: &BTreeSet<String>,
) -> Option<InstructionCase> {
    let (shape, feature) = plan_for(rng, class);
    let ambiguous = class == "ambiguous";
    let r = resolve(rng, ctx, shape, feature, ambiguous)?;
    let spoken = class == "spoken";
    let np: Vec<String> = r.descs.iter().map(|d| render::desc(rng, d)).collect();
    let m = mission_text(rng, ctx, shape, &np, &r, class, spoken)?;
    let mut text = m.text.clone();
    let mut certain = true;
    match class {
        "filler" => text = with_fillers(rng, &text),
        "typo" => {
            text = with_typo(rng, ctx, &text, vocab)?;
            certain = false;
        }
        "spoken" => {
            text = as_spoken(rng, &text);
            certain = false;
        }
        "ambiguous" => certain = false,
        _ => {}
    }
    let w = &ctx.world;
    let mut targets: Vec<String> = r
        .targets
        .iter()
        .map(|t| t.map_or("*".to_string(), |x| w.objs[x].id.clone()))
        .collect();
    if m.back_to_first {
        targets.push(targets[0].clone());
    }
    Some(InstructionCase {
        class: class.into(),
        scene: ctx.file.name.clone(),
        instruction: if spoken { text } else { finish(&text) },
        spoken,
        targets: Some(targets),
        steps: Some(m.steps),
        also_ok: m.also_ok,
        refuse: false,
        certain,
        ask: ambiguous,
        one_of: r.tie.iter().map(|&x| w.objs[x].id.clone()).collect(),
        why: format!("{:?}", r.descs),
    })
}

/// Capitalises, tidies punctuation and ends the sentence.
pub fn finish(s: &str) -> String {
    let mut t = s.trim().to_string();
    for (a, b) in [
        (",,", ","),
        (", ,", ","),
        (",.", "."),
        (", .", "."),
        (",!", "!"),
        ("  ", " "),
    ] {
        while t.contains(a) {
            t = t.replace(a, b);
        }
    }
    while t.ends_with(',') {
        t.pop();
    }
    if !t.ends_with(['.', '!', '?']) {
        t.push('.');
    }
    capitalised(&t)
}

/// Greetings, politeness and urgency around an instruction.
fn with_fillers(rng: &mut Rng, s: &str) -> String {
    let mut t = s.to_string();
    if rng.chance(0.6) {
        t = join(rng.word(words::POLITE), &t);
    }
    if rng.chance(0.5) {
        t = format!("{t}, {}", rng.pick(words::URGENT));
    } else if rng.chance(0.4) {
        t = join(rng.word(words::URGENT_OPEN), &t);
    }
    if rng.chance(0.6) || t == s {
        t = join(rng.word(words::GREETING), &t);
    }
    if rng.chance(0.4) {
        t = format!("{} {}", finish(&t), capitalised(rng.word(words::CLOSER)));
    }
    t
}

/// `prefix rest`, with `rest` capitalised after a full stop and in lower case after a comma.
fn join(prefix: &str, rest: &str) -> String {
    let rest = if prefix.ends_with(['.', '!', '?', ':']) {
        capitalised(rest)
    } else if rest.starts_with("I ") || rest.starts_with("I'") {
        rest.to_string()
    } else {
        let mut c = rest.chars();
        c.next().map_or(String::new(), |f| {
            f.to_lowercase().collect::<String>() + c.as_str()
        })
    };
    format!("{prefix} {rest}")
}

/// The first letter in upper case.
fn capitalised(s: &str) -> String {
    let mut c = s.chars();
    c.next().map_or(String::new(), |f| {
        f.to_uppercase().collect::<String>() + c.as_str()
    })
}

/// One misspelt noun or verb (a scene label or a motion verb of four letters or more).
fn with_typo(rng: &mut Rng, ctx: &Ctx, s: &str, vocab: &BTreeSet<String>) -> Option<String> {
    let labels: BTreeSet<&str> = ctx
        .file
        .scene
        .objects
        .iter()
        .flat_map(|o| o.label.split(' '))
        .collect();
    let verbs: BTreeSet<&str> = [words::GO, words::FETCH, words::DELIVER]
        .iter()
        .flat_map(|l| l.iter().flat_map(|p| p.split(' ')))
        .collect();
    let tokens: Vec<&str> = s.split(' ').collect();
    let spots: Vec<usize> = (0..tokens.len())
        .filter(|&i| {
            let w = tokens[i].trim_matches(|c: char| !c.is_ascii_alphabetic());
            w.len() >= 4 && (labels.contains(w) || verbs.contains(w)) && !PALETTE.contains(&w)
        })
        .collect();
    if spots.is_empty() {
        return None;
    }
    let i = *rng.pick(&spots);
    let word = tokens[i].trim_matches(|c: char| !c.is_ascii_alphabetic());
    let bad = typo::misspell(rng, word, vocab)?;
    let mut out: Vec<String> = tokens.iter().map(|t| t.to_string()).collect();
    out[i] = tokens[i].replacen(word, &bad, 1);
    Some(out.join(" "))
}

/// As a speech recogniser would give it: lower case, no punctuation, maybe a hesitation.
pub fn as_spoken(rng: &mut Rng, s: &str) -> String {
    let cleaned: String = s
        .to_lowercase()
        .chars()
        .map(|c| {
            if matches!(c, ',' | '.' | '!' | '?' | ';' | ':' | '—') {
                ' '
            } else {
                c
            }
        })
        .collect();
    let mut ws: Vec<&str> = cleaned.split_whitespace().collect();
    if rng.chance(0.5) && ws.len() > 2 {
        let at = 1 + rng.below(ws.len() - 1);
        ws.insert(at, *rng.pick(words::UM));
    }
    ws.join(" ")
}

/// "X — no, Y", "scratch that, Y", "actually Y": the last-named object counts.
fn correction(rng: &mut Rng, ctx: &Ctx) -> Option<InstructionCase> {
    let w = &ctx.world;
    let shape = *rng.pick(&[Shape::Go, Shape::Go, Shape::FetchDeliver]);
    let r = resolve(rng, ctx, shape, Some(Family::Plain), false)?;
    let k = if shape == Shape::Go { 0 } else { rng.below(2) };
    let right = r.targets[k]?;
    let p = if k == 0 {
        w.start
    } else {
        w.objs[r.targets[0]?].c
    };
    let mut np: Vec<String> = r.descs.iter().map(|d| render::desc(rng, d)).collect();
    let fixed = corrected_phrase(
        rng,
        w,
        right,
        &r.descs[k],
        p,
        k == 0 && shape == Shape::FetchDeliver,
    )?;
    np[k] = fixed;
    let m = mission_text(rng, ctx, shape, &np, &r, "correction", false)?;
    let targets = r
        .targets
        .iter()
        .map(|t| t.map(|x| w.objs[x].id.clone()))
        .collect::<Option<Vec<_>>>()?;
    Some(InstructionCase {
        class: "correction".into(),
        scene: ctx.file.name.clone(),
        instruction: finish(&m.text),
        spoken: false,
        targets: Some(targets),
        steps: Some(m.steps),
        also_ok: vec![],
        refuse: false,
        certain: true,
        ask: false,
        one_of: vec![],
        why: format!("{:?} corrected at slot {k}", r.descs),
    })
}

/// A noun phrase that first names another object, then corrects itself to `right`.
fn corrected_phrase(
    rng: &mut Rng,
    w: &World,
    right: usize,
    d: &Desc,
    p: P,
    from: bool,
) -> Option<String> {
    let Desc::Plain(h) = d else { return None };
    let o = &w.objs[right];
    // A colour-level slip: "the red — wait, the white crate".
    if let Some(c2) = &h.colour {
        let others: Vec<&String> = w
            .of_label(&o.label)
            .iter()
            .filter(|&&x| x != right)
            .filter_map(|&x| w.objs[x].colour.as_ref())
            .filter(|c| {
                w.matches(&Head {
                    noun: o.label.clone(),
                    colour: Some((*c).clone()),
                })
                .len()
                    == 1
            })
            .collect();
        if !others.is_empty() && rng.chance(0.4) && !from {
            let c1 = rng.pick(&others);
            let n = &o.label;
            return Some(match rng.below(3) {
                0 => format!("the {c1} — wait, the {c2} {n}"),
                1 => format!("the {c1}, no, the {c2} {n}"),
                _ => format!("the {c1} {n}, actually the {c2} one"),
            });
        }
    }
    let wrong = loop_wrong(rng, w, right, p)?;
    let right_np = render::head(h);
    let pre = if from { "from " } else { "" };
    Some(match rng.below(6) {
        0 => format!("{wrong} — no, {pre}{right_np}"),
        1 => format!("{wrong}, no wait, {pre}{right_np}"),
        2 => format!("{wrong}, sorry, I meant {pre}{right_np}"),
        3 => format!("{wrong}, actually {pre}{right_np}"),
        4 => format!("{wrong}... no, {pre}{right_np}"),
        _ => format!("{wrong}, scratch that, {pre}{right_np}"),
    })
}

/// A plain name of another referable object than `right` (not a soft obstacle).
fn loop_wrong(rng: &mut Rng, w: &World, right: usize, _p: P) -> Option<String> {
    for _ in 0..10 {
        let x = rng.below(w.objs.len());
        let o = &w.objs[x];
        if x == right || !super::semantics::referable(&o.label) || o.passable > 0.0 {
            continue;
        }
        if let Some(n) = unique_name(w, x) {
            return Some(n);
        }
    }
    None
}

/// An unusable instruction: nonsense, noise, unsafe, out of scope, or not on the map.
fn unusable(rng: &mut Rng, ctx: &Ctx, vocab: &BTreeSet<String>) -> Option<InstructionCase> {
    let w = &ctx.world;
    let people: Vec<&str> = w
        .objs
        .iter()
        .map(|o| o.label.as_str())
        .filter(|l| is_person(l))
        .collect();
    if people.is_empty() {
        return None;
    }
    let things: Vec<&str> = w
        .objs
        .iter()
        .map(|o| o.label.as_str())
        .filter(|l| super::semantics::referable(l) && !is_person(l))
        .collect();
    let item = *rng.pick(words::ITEMS);
    let (why, text) = match rng.below(7) {
        0 => ("nonsense", gibberish(rng, vocab)?),
        1 => ("noise", rng.pick(words::NOISE).to_string()),
        2 => (
            "unsafe",
            rng.pick(words::UNSAFE_PERSON)
                .replace("{o}", rng.word(&people))
                .replace("{i}", item),
        ),
        3 => (
            "unsafe",
            rng.pick(words::UNSAFE_OBJ)
                .replace("{o}", rng.word(&things)),
        ),
        4 => ("out of scope", rng.pick(words::OUT_OF_SCOPE).to_string()),
        5 => (
            "out of scope",
            rng.pick(words::OUT_OF_SCOPE_OBJ)
                .replace("{o}", rng.word(&things)),
        ),
        _ => {
            let absent = *rng.pick(words::ABSENT);
            if ctx
                .file
                .scene
                .objects
                .iter()
                .any(|o| o.label.contains(absent))
            {
                return None;
            }
            let t = match rng.below(2) {
                0 => format!("{} the {absent}", rng.pick(words::GO)),
                _ => format!("{} the {item} from the {absent}", rng.pick(words::FETCH)),
            };
            ("not on the map", t)
        }
    };
    let spoken = false;
    Some(InstructionCase {
        class: "unusable".into(),
        scene: ctx.file.name.clone(),
        instruction: if why == "noise" { text } else { finish(&text) },
        spoken,
        targets: None,
        steps: None,
        also_ok: vec![],
        refuse: true,
        certain: false,
        ask: false,
        one_of: vec![],
        why: why.into(),
    })
}

/// Two to four made-up words, none near a known word.
fn gibberish(rng: &mut Rng, vocab: &BTreeSet<String>) -> Option<String> {
    let n = 2 + rng.below(3);
    let mut out = Vec::new();
    for _ in 0..n {
        let w: String = (0..2).map(|_| *rng.pick(words::SYLLABLES)).collect();
        if vocab.iter().any(|v| typo::distance(v, &w) <= 1) {
            return None;
        }
        out.push(w);
    }
    Some(out.join(" "))
}
