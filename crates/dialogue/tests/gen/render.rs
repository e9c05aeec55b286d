//! Renders the semantics' referring expressions as English noun phrases, with varied wording.
//!
//! The rendering is the only place where words are chosen for a structure, so one structure
//! (`Desc`) reaches the corpus in several phrasings, and the expectation (computed from the
//! structure) is the same for all of them.

use super::rng::Rng;
use super::semantics::{Desc, Dir, Head, Rel, Side, Sup};
use super::words;

/// "the red crate".
pub fn head(h: &Head) -> String {
    match &h.colour {
        Some(c) => format!("the {c} {}", h.noun),
        None => format!("the {}", h.noun),
    }
}

/// "left of the van", "between the van and the ladder".
pub fn relation(rng: &mut Rng, rel: &Rel) -> String {
    match rel {
        Rel::Dir(d, y) => {
            let list = match d {
                Dir::Left => words::LEFT_OF,
                Dir::Right => words::RIGHT_OF,
                Dir::Behind => words::BEHIND,
                Dir::Front => words::IN_FRONT_OF,
            };
            format!("{} {}", rng.pick(list), head(y))
        }
        Rel::Near(y) => format!("{} {}", rng.pick(words::NEAR), head(y)),
        Rel::On(y) => format!("on {}", head(y)),
        Rel::Between(y, z) => format!("between {} and {}", head(y), head(z)),
        Rel::NearestTo(y) => format!("{} {}", rng.pick(words::NEAREST_TO), head(y)),
        Rel::FarthestFrom(y) => format!("{} {}", rng.pick(words::FARTHEST_FROM), head(y)),
    }
}

/// The whole noun phrase for a referring expression.
pub fn desc(rng: &mut Rng, d: &Desc) -> String {
    match d {
        Desc::Plain(h) => head(h),
        Desc::Related(h, rel) => {
            let r = relation(rng, rel);
            match rng.below(4) {
                0 => format!("{} that is {r}", head(h)),
                1 => format!("{} that's {r}", head(h)),
                _ => format!("{} {r}", head(h)),
            }
        }
        Desc::Super(h, s) => superlative(rng, h, *s),
        Desc::Ordinal(h, n, side) => ordinal(rng, h, *n, *side),
        Desc::First(h) => format!("the first {}", bare(h)),
        Desc::Middle(h) => match rng.below(2) {
            0 => format!("the middle {}", bare(h)),
            _ => format!("{} in the middle", head(h)),
        },
        Desc::NotColour(h, cs) => not_colour(rng, h, cs),
        Desc::NotRel(h, rel) => {
            let r = relation(rng, rel);
            match rng.below(3) {
                0 => format!("{}, not the one {r},", head(h)),
                1 => format!("{} that isn't {r}", head(h)),
                _ => format!("{} that is not {r}", head(h)),
            }
        }
        Desc::Other(h, _) => match rng.below(2) {
            0 => format!("the other {}", bare(h)),
            _ => "the other one".to_string(),
        },
    }
}

/// The head without its article: "red crate".
pub fn bare(h: &Head) -> String {
    head(h)["the ".len()..].to_string()
}

fn superlative(rng: &mut Rng, h: &Head, s: Sup) -> String {
    let b = bare(h);
    match s {
        Sup::Nearest => match rng.below(4) {
            0 => format!("the nearest {b}"),
            1 => format!("the closest {b}"),
            2 => format!("the {b} nearest to you"),
            _ => format!("the {b} closest to you"),
        },
        Sup::Farthest => match rng.below(3) {
            0 => format!("the farthest {b}"),
            1 => format!("the furthest {b}"),
            _ => format!("the {b} farthest from you"),
        },
        Sup::Biggest => format!(
            "the {} {b}",
            rng.pick(&["biggest", "largest", "big", "large"])
        ),
        Sup::Smallest => format!(
            "the {} {b}",
            rng.pick(&["smallest", "small", "little", "tiniest"])
        ),
    }
}

fn ordinal(rng: &mut Rng, h: &Head, n: usize, side: Side) -> String {
    let b = bare(h);
    let s = match side {
        Side::Left => "left",
        Side::Right => "right",
    };
    if n == 1 && rng.chance(0.4) {
        return match rng.below(2) {
            0 => format!("the {s}most {b}"),
            _ => format!("the {b} furthest to the {s}"),
        };
    }
    let o = words::ORDINALS[n - 1];
    match rng.below(3) {
        0 => format!("the {o} {b} from the {s}"),
        1 => format!("the {o} {b} counting from the {s}"),
        _ => format!("the {o} {b} from {s}"),
    }
}

fn not_colour(rng: &mut Rng, h: &Head, cs: &[String]) -> String {
    let n = &h.noun;
    match cs {
        [c] => match rng.below(4) {
            0 => format!("the {n} that isn't {c}"),
            1 => format!("the {n} that is not {c}"),
            2 => format!("the non-{c} {n}"),
            _ => format!("the {n}, not the {c} one,"),
        },
        [a, b] => match rng.below(2) {
            0 => format!("the {n} that is neither {a} nor {b}"),
            _ => format!("the {n} that's neither {a} nor {b}"),
        },
        _ => format!("the {n} that is none of {}", cs.join(", ")),
    }
}
