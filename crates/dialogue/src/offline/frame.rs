//! The frame convention of relations (docs/dialogue.md, "Frame convention"), and the target
//! answers that use it: an ordinal counted from a side ("the second from the right"), a relation
//! to an anchor object ("the one next to the green crate", "the one behind the roller door"),
//! and an exclusion by a relation ("the one that isn't by the stairs"). Left, right, behind and
//! in front are as seen from the robot's position `p` looking at the anchor; the side of an
//! ordinal is the lateral coordinate seen from `p` towards the candidates' centroid.

use coplan_core::lexicon::{canonical_colour, words, ORDINALS};
use coplan_core::scene::{distance, Point};
use coplan_core::Scene;

use super::answers::mention_score;
use crate::backend::Choice;

/// A relation to an anchor object.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Relation {
    Left,
    Right,
    Behind,
    Front,
    Near,
}

/// Relation phrases, longest first.
const PHRASES: &[(&[&str], Relation)] = &[
    (&["in", "front", "of"], Relation::Front),
    (&["to", "the", "left", "of"], Relation::Left),
    (&["to", "the", "right", "of"], Relation::Right),
    (&["left", "of"], Relation::Left),
    (&["right", "of"], Relation::Right),
    (&["closest", "to"], Relation::Near),
    (&["nearest", "to"], Relation::Near),
    (&["next", "to"], Relation::Near),
    (&["behind"], Relation::Behind),
    (&["beyond"], Relation::Behind),
    (&["beside"], Relation::Near),
    (&["near"], Relation::Near),
    (&["by"], Relation::Near),
];

fn cross(a: Point, b: Point) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

fn dot(a: Point, b: Point) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

fn sub(a: Point, b: Point) -> Point {
    [a[0] - b[0], a[1] - b[1]]
}

/// Whether `x` stands in `rel` (not `Near`) to `anchor`, seen from `p`.
fn holds(rel: Relation, p: Point, anchor: Point, x: Point) -> bool {
    let d = sub(anchor, p);
    let r = sub(x, anchor);
    let (c, t) = (cross(d, r), dot(d, r));
    match rel {
        Relation::Left => c > 0.0 && c.abs() >= t.abs(),
        Relation::Right => c < 0.0 && c.abs() >= t.abs(),
        Relation::Behind => t > 0.0 && t >= c.abs(),
        Relation::Front => t < 0.0 && t.abs() >= c.abs(),
        Relation::Near => false,
    }
}

/// The candidates that stand in `rel` to `anchor`: for `Near`, the nearest one when clearly
/// nearest (at most 0.75× the second), else none.
fn satisfying(
    rel: Relation,
    cands: &[usize],
    scene: &Scene,
    p: Point,
    anchor: Point,
) -> Vec<usize> {
    let centre = |i: usize| scene.objects[i].rect().centre();
    if rel != Relation::Near {
        return cands
            .iter()
            .copied()
            .filter(|&c| holds(rel, p, anchor, centre(c)))
            .collect();
    }
    let mut by: Vec<(f64, usize)> = cands
        .iter()
        .map(|&c| (distance(centre(c), anchor), c))
        .collect();
    by.sort_by(|a, b| a.0.total_cmp(&b.0));
    match by.as_slice() {
        [(_, only)] => vec![*only],
        [(a, first), (b, _), ..] if *a <= 0.75 * *b => vec![*first],
        _ => Vec::new(),
    }
}

/// A relation phrase in `ws`: where it starts, its length and the relation.
fn find_relation(ws: &[String]) -> Option<(usize, usize, Relation)> {
    (0..ws.len()).find_map(|i| {
        PHRASES.iter().find_map(|(p, rel)| {
            (i + p.len() <= ws.len()
                && ws[i..i + p.len()].iter().zip(p.iter()).all(|(a, b)| a == b))
            .then_some((i, p.len(), *rel))
        })
    })
}

/// A target answer resolved by a relation to an anchor ("the one next to the green crate"), or
/// an exclusion by one ("the one that isn't by the stairs"); `None` when the answer has no
/// relation phrase, `Some(Unreadable)` when the anchor or the result is not unique.
pub fn relational_choice(
    answer: &str,
    cands: &[usize],
    scene: &Scene,
    robot: Point,
) -> Option<Choice> {
    let ws = words(answer);
    let (at, len, rel) = find_relation(&ws)?;
    let anchor_words = &ws[at + len..];
    let scores: Vec<u8> = scene
        .objects
        .iter()
        .map(|o| mention_score(anchor_words, o))
        .collect();
    let best = *scores.iter().max()?;
    let anchors: Vec<usize> = (0..scores.len())
        .filter(|&i| best > 0 && scores[i] == best)
        .collect();
    let [anchor] = anchors[..] else {
        return Some(Choice::Unreadable);
    };
    let open: Vec<usize> = cands.iter().copied().filter(|&c| c != anchor).collect();
    let a = scene.objects[anchor].rect().centre();
    let fit = satisfying(rel, &open, scene, robot, a);
    let negated = ws[..at].iter().any(|w| w == "not" || w.ends_with("n't"));
    let result: Vec<usize> = if negated {
        open.iter().copied().filter(|c| !fit.contains(c)).collect()
    } else {
        fit
    };
    Some(match result[..] {
        [one] => Choice::Object(one),
        _ => Choice::Unreadable,
    })
}

/// A target answer counting from a side ("the second from the right", "the third blue one from
/// the left"), among the candidates of the colour it names, if it names one.
pub fn ordinal_from_side(
    answer: &str,
    cands: &[usize],
    scene: &Scene,
    robot: Point,
) -> Option<Choice> {
    let ws = words(answer);
    let side = ws
        .windows(3)
        .find_map(|w| match (w[0].as_str(), w[1].as_str(), w[2].as_str()) {
            ("from", "the", "left") => Some(1.0),
            ("from", "the", "right") => Some(-1.0),
            _ => None,
        })?;
    let k = ORDINALS
        .iter()
        .find(|(w, _)| ws.iter().any(|x| x == w))
        .map(|&(_, k)| k)
        .unwrap_or(0);
    let colours: Vec<&str> = ws.iter().filter_map(|w| canonical_colour(w)).collect();
    let pool: Vec<usize> = cands
        .iter()
        .copied()
        .filter(|&c| {
            colours.is_empty()
                || scene.objects[c]
                    .color
                    .as_deref()
                    .and_then(canonical_colour)
                    .is_some_and(|x| colours.contains(&x))
        })
        .collect();
    if pool.is_empty() {
        return Some(Choice::Unreadable);
    }
    let centre = |i: usize| scene.objects[i].rect().centre();
    let n = pool.len() as f64;
    let centroid = pool.iter().fold([0.0, 0.0], |s, &c| {
        [s[0] + centre(c)[0] / n, s[1] + centre(c)[1] / n]
    });
    let d0 = sub(centroid, robot);
    let mut by: Vec<(f64, usize)> = pool
        .iter()
        .map(|&c| (side * cross(d0, sub(centre(c), robot)), c))
        .collect();
    by.sort_by(|a, b| b.0.total_cmp(&a.0));
    Some(
        by.get(k)
            .map_or(Choice::Unreadable, |&(_, c)| Choice::Object(c)),
    )
}
