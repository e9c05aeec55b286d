//! The frame convention of relations (docs/dialogue.md, "Frame convention"), and the target
//! answers that use it: an ordinal counted from a side ("the second from the right"), a relation
//! to an anchor object ("the one next to the green crate", "the one behind the roller door",
//! "the one between the van and the shelf"), a superlative measured from an anchor ("the one
//! farthest away from the tarp", "whichever is closest to the pallet"), and the side of a
//! candidate among the others ("the one on the left"). Left, right, behind and in front are as
//! seen from the robot's position `p` looking at the anchor; the side of an ordinal or of "the
//! one on the left" is the lateral coordinate seen from `p` towards the candidates' centroid.
//! Whatever ties, or nearly ties, is not chosen: the robot asks again.

use coplan_core::lexicon::{canonical_colour, ORDINALS};
use coplan_core::scene::{distance, Point};
use coplan_core::Scene;

use super::names::mention_score;
use crate::backend::Choice;

/// Two positions (metres) closer than this are a close call between two candidates.
pub const CLOSE_METRES: f64 = 0.3;
/// Two sizes or distances within this fraction of the larger are a close call.
pub const CLOSE_RATIO: f64 = 0.1;
/// "Near Y" holds for the candidate nearest Y only when it is at most this fraction of the
/// second nearest's distance (the frame convention).
pub const NEAR_RATIO: f64 = 0.75;

/// A relation to an anchor object.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Relation {
    Left,
    Right,
    Behind,
    Front,
    /// Near / next to: the nearest, clearly ([`NEAR_RATIO`]).
    Near,
    /// The superlative "nearest to / closest to".
    Nearest,
    /// The superlative "farthest from".
    Farthest,
    /// Between the anchor and a second anchor.
    Between,
    /// On the anchor: its centre over the anchor's footprint ("the one on the stairs").
    On,
}

/// Relation phrases, longest first.
const PHRASES: &[(&[&str], Relation)] = &[
    (&["farthest", "away", "from"], Relation::Farthest),
    (&["furthest", "away", "from"], Relation::Farthest),
    (&["farther", "away", "from"], Relation::Farthest),
    (&["further", "away", "from"], Relation::Farthest),
    (&["most", "distant", "from"], Relation::Farthest),
    (&["on", "the", "far", "side", "of"], Relation::Behind),
    (&["on", "the", "other", "side", "of"], Relation::Behind),
    (&["on", "this", "side", "of"], Relation::Front),
    (&["on", "the", "near", "side", "of"], Relation::Front),
    // "round the back of the truck", "at the rear of it": the back of Y is the place behind Y,
    // whichever preposition leads to it ("round", "around", "at": structure words).
    (&["the", "back", "of"], Relation::Behind),
    (&["the", "rear", "of"], Relation::Behind),
    (&["the", "far", "side", "of"], Relation::Behind),
    (&["the", "other", "side", "of"], Relation::Behind),
    (&["the", "near", "side", "of"], Relation::Front),
    (&["this", "side", "of"], Relation::Front),
    (&["to", "the", "left", "of"], Relation::Left),
    (&["to", "the", "right", "of"], Relation::Right),
    (&["on", "the", "left", "of"], Relation::Left),
    (&["on", "the", "right", "of"], Relation::Right),
    (&["in", "front", "of"], Relation::Front),
    (&["farthest", "from"], Relation::Farthest),
    (&["furthest", "from"], Relation::Farthest),
    (&["farther", "from"], Relation::Farthest),
    (&["further", "from"], Relation::Farthest),
    (&["left", "of"], Relation::Left),
    (&["right", "of"], Relation::Right),
    (&["closest", "to"], Relation::Nearest),
    (&["nearest", "to"], Relation::Nearest),
    (&["closer", "to"], Relation::Nearest),
    (&["nearer", "to"], Relation::Nearest),
    (&["next", "to"], Relation::Near),
    (&["close", "to"], Relation::Near),
    (&["between"], Relation::Between),
    (&["behind"], Relation::Behind),
    (&["beyond"], Relation::Behind),
    (&["past"], Relation::Behind),
    (&["beside"], Relation::Near),
    (&["alongside"], Relation::Near),
    (&["near"], Relation::Near),
    (&["by"], Relation::Near),
    // Last, and only before an object ("on the left" is a side, not this).
    (&["on", "top", "of"], Relation::On),
    (&["on"], Relation::On),
];

/// Superlatives that may take their anchor with no preposition ("the one nearest the door", "the
/// nearest one to the pallet"): a relation only when the words after them name one object that
/// is not a candidate ("the nearest red barrel" names a candidate: no anchor).
const BARE: &[(&[&str], Relation)] = &[
    (&["nearest"], Relation::Nearest),
    (&["closest"], Relation::Nearest),
    (&["nearer"], Relation::Nearest),
    (&["closer"], Relation::Nearest),
    (&["farthest"], Relation::Farthest),
    (&["furthest"], Relation::Farthest),
];

/// Words the frame's phrases are made of: an answer's word among these is explained by the
/// geometry that read it.
pub const STRUCTURE: &[&str] = &[
    "left",
    "right",
    "of",
    "to",
    "the",
    "in",
    "front",
    "behind",
    "beyond",
    "past",
    "next",
    "close",
    "closer",
    "closest",
    "near",
    "nearer",
    "nearest",
    "beside",
    "alongside",
    "by",
    "between",
    "and",
    "from",
    "away",
    "farthest",
    "furthest",
    "farther",
    "further",
    "most",
    "distant",
    "on",
    "back",
    "rear",
    "round",
    "around",
    "side",
    "counting",
    "count",
    "leftmost",
    "rightmost",
    "middle",
    "centre",
    "center",
    "central",
    "last",
    "hand",
    "left-hand",
    "right-hand",
    "you",
    "yourself",
    "here",
    "drone",
    "robot",
    "where",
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

/// Whether `x` stands in the directional `rel` to `anchor`, seen from `p`.
fn holds(rel: Relation, p: Point, anchor: Point, x: Point) -> bool {
    let d = sub(anchor, p);
    let r = sub(x, anchor);
    let (c, t) = (cross(d, r), dot(d, r));
    match rel {
        Relation::Left => c > 0.0 && c.abs() >= t.abs(),
        Relation::Right => c < 0.0 && c.abs() >= t.abs(),
        Relation::Behind => t > 0.0 && t >= c.abs(),
        Relation::Front => t < 0.0 && t.abs() >= c.abs(),
        _ => false,
    }
}

/// The candidate with the least `key`, or none when the runner-up is a close call by `close`.
pub(super) fn least(
    pool: &[usize],
    key: &dyn Fn(usize) -> f64,
    close: &dyn Fn(f64, f64) -> bool,
) -> Option<usize> {
    let mut order = pool.to_vec();
    order.sort_by(|&a, &b| key(a).total_cmp(&key(b)));
    match order.as_slice() {
        [best, second, ..] if close(key(*best), key(*second)) => None,
        [best, ..] => Some(*best),
        [] => None,
    }
}

/// Whether two distances or sizes are a close call ([`CLOSE_RATIO`]).
pub(super) fn close_ratio(a: f64, b: f64) -> bool {
    (a - b).abs() <= CLOSE_RATIO * a.abs().max(b.abs())
}

/// Whether two positions are a close call ([`CLOSE_METRES`]).
pub(super) fn close_metres(a: f64, b: f64) -> bool {
    (a - b).abs() < CLOSE_METRES
}

/// The candidates that stand in `rel` to `anchors` (one, or two for `Between`), seen from `p`:
/// for the superlatives and `Near`, the one that clearly does, or none.
fn satisfying(
    rel: Relation,
    cands: &[usize],
    scene: &Scene,
    p: Point,
    anchors: &[Point],
) -> Vec<usize> {
    let centre = |i: usize| scene.objects[i].rect().centre();
    let a = anchors[0];
    let one = |o: Option<usize>| o.into_iter().collect::<Vec<_>>();
    match rel {
        Relation::Near => {
            let mut by: Vec<(f64, usize)> =
                cands.iter().map(|&c| (distance(centre(c), a), c)).collect();
            by.sort_by(|x, y| x.0.total_cmp(&y.0));
            match by.as_slice() {
                [(_, only)] => vec![*only],
                [(d1, first), (d2, _), ..] if *d1 <= NEAR_RATIO * *d2 => vec![*first],
                _ => Vec::new(),
            }
        }
        Relation::Nearest => one(least(cands, &|c| distance(centre(c), a), &close_ratio)),
        Relation::Farthest => one(least(cands, &|c| -distance(centre(c), a), &close_ratio)),
        Relation::Between => {
            let Some(&b) = anchors.get(1) else {
                return Vec::new();
            };
            let inside: Vec<usize> = cands
                .iter()
                .copied()
                .filter(|&c| segment(a, b, centre(c)).is_some())
                .collect();
            one(least(
                &inside,
                &|c| segment(a, b, centre(c)).unwrap_or(f64::INFINITY),
                &close_metres,
            ))
        }
        _ => cands
            .iter()
            .copied()
            .filter(|&c| holds(rel, p, a, centre(c)))
            .collect(),
    }
}

/// The distance from `x` to the segment `a`–`b` when its projection falls inside it.
fn segment(a: Point, b: Point, x: Point) -> Option<f64> {
    let ab = sub(b, a);
    let len2 = dot(ab, ab);
    if len2 <= 0.0 {
        return None;
    }
    let t = dot(sub(x, a), ab) / len2;
    (0.0..=1.0)
        .contains(&t)
        .then(|| distance(x, [a[0] + t * ab[0], a[1] + t * ab[1]]))
}

/// A relation phrase of `phrases` in `ws`: where it starts, its length and the relation.
fn find_in(ws: &[String], phrases: &[(&[&str], Relation)]) -> Option<(usize, usize, Relation)> {
    (0..ws.len()).find_map(|i| {
        phrases.iter().find_map(|(p, rel)| {
            (i + p.len() <= ws.len()
                && ws[i..i + p.len()].iter().zip(p.iter()).all(|(a, b)| a == b))
            .then_some((i, p.len(), *rel))
        })
    })
}

/// "on the van's left" → "left of the van": a possessive side read as the relation phrase.
fn possessive_side(ws: &[String]) -> Vec<String> {
    let Some(i) = (0..ws.len().saturating_sub(1))
        .find(|&i| ws[i].ends_with("'s") && matches!(ws[i + 1].as_str(), "left" | "right"))
    else {
        return ws.to_vec();
    };
    let mut start = i;
    if start > 0 && ws[start - 1] == "the" {
        start -= 1;
    }
    if start > 0 && matches!(ws[start - 1].as_str(), "on" | "to" | "at") {
        start -= 1;
    }
    let stem = ws[i].trim_end_matches("'s").to_string();
    let mut out = ws[..start].to_vec();
    out.extend([ws[i + 1].clone(), "of".into(), "the".into(), stem]);
    out.extend(ws[i + 2..].iter().cloned());
    out
}

/// The one scene object `ws` names best, if exactly one does.
fn anchor_of(ws: &[String], scene: &Scene) -> Option<usize> {
    let scores: Vec<u8> = scene.objects.iter().map(|o| mention_score(ws, o)).collect();
    let best = *scores.iter().max()?;
    let mut hits = (0..scores.len()).filter(|&i| best > 0 && scores[i] == best);
    match (hits.next(), hits.next()) {
        (Some(a), None) => Some(a),
        _ => None,
    }
}

/// Whether the words after a superlative name the robot itself ("you", "here", "the drone").
fn means_the_robot(ws: &[String]) -> bool {
    let rest: Vec<&str> = ws
        .iter()
        .map(String::as_str)
        .filter(|w| !matches!(*w, "the" | "now" | "right"))
        .collect();
    matches!(
        rest.as_slice(),
        ["you"] | ["yourself"] | ["here"] | ["drone"] | ["robot"] | ["where", "you", "are"]
    )
}

/// What a relation phrase in the words picked out.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Related {
    /// The candidates that stand in the relation (one, for a superlative that is not a tie).
    pub fit: Vec<usize>,
    /// The anchor objects the relation is measured from.
    pub anchors: Vec<usize>,
    /// Where the relation phrase starts in the words.
    pub at: usize,
    /// A candidate lies within a few degrees of a side relation's diagonal (kept or not): the
    /// reading is a close call, read back.
    pub close: bool,
}

/// The candidates `ws` relates to an anchor ("behind the forklift", "between the van and the
/// shelf", "farthest from the tarp"), seen from `robot`; `None` when the words hold no relation
/// phrase, `Some(Err(()))` when the anchor is not one object of the scene.
pub(super) fn related(
    ws: &[String],
    cands: &[usize],
    scene: &Scene,
    robot: Point,
) -> Option<Result<Related, ()>> {
    let ws = &possessive_side(ws);
    let (at, len, rel) = match find_in(ws, PHRASES) {
        Some(found) => found,
        None => {
            let (at, len, rel) = find_in(ws, BARE)?;
            // A bare superlative is a relation only with an anchor that is no candidate.
            let anchor = anchor_of(&ws[at + len..], scene)?;
            if cands.contains(&anchor) {
                return None;
            }
            (at, len, rel)
        }
    };
    let rest = &ws[at + len..];
    if rel == Relation::On && anchor_of(rest, scene).is_none() {
        // "the one on the left": a side, read elsewhere.
        return None;
    }
    let parts: Vec<&[String]> = if rel == Relation::Between {
        match rest.iter().position(|w| w == "and") {
            Some(k) => vec![&rest[..k], &rest[k + 1..]],
            None => return Some(Err(())),
        }
    } else {
        vec![rest]
    };
    // "the one closest to you", "the one farthest from here": measured from the robot.
    if matches!(rel, Relation::Nearest | Relation::Farthest) && means_the_robot(rest) {
        let fit = satisfying(rel, cands, scene, robot, &[robot]);
        return Some(Ok(Related {
            fit,
            anchors: Vec::new(),
            at,
            close: false,
        }));
    }
    let mut anchors = Vec::new();
    for p in parts {
        match anchor_of(p, scene) {
            Some(a) if !anchors.contains(&a) => anchors.push(a),
            _ => return Some(Err(())),
        }
    }
    let open: Vec<usize> = cands
        .iter()
        .copied()
        .filter(|c| !anchors.contains(c))
        .collect();
    let points: Vec<Point> = anchors
        .iter()
        .map(|&a| scene.objects[a].rect().centre())
        .collect();
    if rel == Relation::On {
        // A centre over the anchor's footprint, or just off its edge (within `CLOSE_METRES`,
        // a close call read back).
        let r = scene.objects[anchors[0]].rect();
        let over = |i: usize| r.contains(scene.objects[i].rect().centre());
        let near = |i: usize| {
            r.inflate(CLOSE_METRES)
                .contains(scene.objects[i].rect().centre())
        };
        let fit: Vec<usize> = open.iter().copied().filter(|&i| near(i)).collect();
        let close = fit.iter().any(|&i| !over(i));
        return Some(Ok(Related {
            fit,
            anchors,
            at,
            close,
        }));
    }
    let fit = satisfying(rel, &open, scene, robot, &points);
    let close = points.len() == 1 && near_diagonal(rel, &open, scene, robot, points[0]);
    Some(Ok(Related {
        fit,
        anchors,
        at,
        close,
    }))
}

/// Whether a candidate lies within a few degrees of the diagonal of the side relation `rel`
/// (on its side of it or just outside), seen from `p`: whether it stands in the relation is
/// not settled by the geometry.
fn near_diagonal(rel: Relation, cands: &[usize], scene: &Scene, p: Point, anchor: Point) -> bool {
    let d = sub(anchor, p);
    cands.iter().any(|&i| {
        let r = sub(scene.objects[i].rect().centre(), anchor);
        let (c, t) = (cross(d, r), dot(d, r));
        let (along, across) = match rel {
            Relation::Left => (c, t),
            Relation::Right => (-c, t),
            Relation::Behind => (t, c),
            Relation::Front => (-t, c),
            _ => return false,
        };
        let (lo, hi) = (along.abs().min(across.abs()), along.abs().max(across.abs()));
        along > 0.0 && hi > 0.0 && lo / hi >= 1.0 - CLOSE_RATIO
    })
}

/// The pool in order from the robot's left to its right (seen from `robot` towards the pool's
/// centroid), each with its lateral coordinate in metres.
pub(super) fn left_to_right(pool: &[usize], scene: &Scene, robot: Point) -> Vec<(f64, usize)> {
    let centre = |i: usize| scene.objects[i].rect().centre();
    let n = pool.len().max(1) as f64;
    let centroid = pool.iter().fold([0.0, 0.0], |s, &c| {
        [s[0] + centre(c)[0] / n, s[1] + centre(c)[1] / n]
    });
    let d0 = sub(centroid, robot);
    let norm = dot(d0, d0).sqrt().max(1e-9);
    let mut by: Vec<(f64, usize)> = pool
        .iter()
        .map(|&c| (cross(d0, sub(centre(c), robot)) / norm, c))
        .collect();
    by.sort_by(|a, b| b.0.total_cmp(&a.0));
    by
}

/// A target answer counting from a side ("the second from the right", "the third blue one from
/// the left", "the last one from the left"), among the candidates of the colour it names, if it
/// names one; a close call with a neighbour asks again.
pub(super) fn ordinal_from_side(
    ws: &[String],
    cands: &[usize],
    scene: &Scene,
    robot: Point,
) -> Option<Choice> {
    let side = ws
        .windows(2)
        .find_map(|w| match (w[0].as_str(), w[1].as_str()) {
            ("from" | "the", "left") => Some(true),
            ("from" | "the", "right") => Some(false),
            _ => None,
        })?;
    let from = ws.iter().position(|w| w == "from")?;
    let ordinal = ORDINALS
        .iter()
        .find(|(w, _)| ws[..from].iter().any(|x| x == w))
        .map(|&(_, k)| k);
    let last = ws[..from].iter().any(|w| w == "last");
    if ordinal.is_none() && !last {
        return None;
    }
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
    let mut by = left_to_right(&pool, scene, robot);
    if !side {
        by.reverse();
    }
    let k = if last {
        by.len().checked_sub(1)?
    } else {
        ordinal.unwrap_or(0)
    };
    let Some(&(lat, c)) = by.get(k) else {
        return Some(Choice::Unreadable);
    };
    let tie = [k.checked_sub(1), Some(k + 1)]
        .into_iter()
        .flatten()
        .filter_map(|j| by.get(j))
        .any(|&(l, _)| close_metres(l, lat));
    Some(if tie {
        Choice::Unreadable
    } else {
        Choice::Object(c)
    })
}

/// "The middle one", "the one in the centre": the middle of an odd number of candidates in the
/// robot's view (left to right); an even number, or a neighbour close beside it, asks again.
pub(super) fn middle(
    ws: &[String],
    cands: &[usize],
    scene: &Scene,
    robot: Point,
) -> Option<Choice> {
    if !ws
        .iter()
        .any(|w| matches!(w.as_str(), "middle" | "centre" | "center" | "central"))
    {
        return None;
    }
    let by = left_to_right(cands, scene, robot);
    if by.len() % 2 == 0 {
        return Some(Choice::Unreadable);
    }
    let k = by.len() / 2;
    let (lat, c) = by[k];
    let tie = [k.checked_sub(1), Some(k + 1)]
        .into_iter()
        .flatten()
        .filter_map(|j| by.get(j))
        .any(|&(l, _)| close_metres(l, lat));
    Some(if tie {
        Choice::Unreadable
    } else {
        Choice::Object(c)
    })
}
