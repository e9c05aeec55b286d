//! Evaluating a referring expression ([`super::refexp::RefExp`]) on the scene's geometry, with
//! the contract's frame (docs/dialogue.md, "Frame convention"): left, right, behind and in front
//! as seen from the robot's position at that step, looking at the anchor; ordinals counted by
//! the robot-view lateral coordinate; superlatives by centre distance or footprint area.
//!
//! The result says how sure the reading is. One object fits, clearly: [`Denotation::One`]
//! with `close: false`, and the robot may fly without a read-back. One object fits, but the
//! runner-up is close (a ratio of at least [`CLOSE_RATIO`] between the two scores, a lateral
//! gap under [`CLOSE_METRES`], a relation within a few degrees of the diagonal, a "near" that
//! is not clearly nearer than [`CLEAR_NEAR`]): `close: true`, and the plan is read back.
//! Several fit equally (a tie, an ambiguous anchor): [`Denotation::Several`], and the robot
//! asks which.

use coplan_core::lexicon::{canonical_colour, canonical_label, object_label, words};
use coplan_core::scene::{distance, Point};
use coplan_core::{Object, Scene};

use super::refexp::{Measure, Ordinal, RefExp, Relation, Side};

/// Two scores whose ratio (smaller / larger) is at least this are close: a superlative, a
/// "near" or a relation's side is then not settled by the geometry alone.
pub const CLOSE_RATIO: f64 = 0.9;

/// A superlative alone ("the nearest box", with no relation, ordinal or exclusion) is left to
/// grounding's tools, as the paper's strategies apply them; only a tie this tight (ratio at
/// least 0.995) asks. A looser tie would change the paper's `bench mode1` tables, whose
/// scenarios hold a "nearest box" 0.993 as far as the second.
pub const TIE_RATIO: f64 = 0.995;

/// Two candidates whose robot-view lateral coordinates differ by less than this (metres) are
/// close for an ordinal counted from a side.
pub const CLOSE_METRES: f64 = 0.3;

/// Two candidates whose robot-view lateral coordinates differ by less than this (metres) stand
/// one behind the other as seen from the robot: for an ordinal counted from a side they tie,
/// and the robot asks which.
pub const TIE_METRES: f64 = 0.1;

/// "Near Y" is clear when the nearest candidate is at most this times as far from Y as the
/// second (the contract's rule); between this and [`CLOSE_RATIO`] the nearest is read back,
/// above it the robot asks.
pub const CLEAR_NEAR: f64 = 0.75;

/// How far outside an anchor's footprint (metres) a centre may lie and still be "on" it, as a
/// close call: about two cells of the usual 0.1 m map grid, the error of a mapped edge.
pub const ON_MARGIN: f64 = 0.2;

/// What an expression denotes.
#[derive(Debug, Clone, PartialEq)]
pub enum Denotation {
    /// One object (scene index); `close` when a runner-up came close.
    One {
        /// The object.
        object: usize,
        /// Whether the reading was close.
        close: bool,
    },
    /// Several objects fit equally well: ask which.
    Several(Vec<usize>),
    /// No object fits.
    Nothing,
    /// The expression cannot be evaluated here (the robot's position is unknown, or it is
    /// measured from the operator).
    Unplaceable,
}

/// Where the robot is and what was named before, for one evaluation.
#[derive(Debug, Clone, Copy)]
pub struct Context<'a> {
    /// The robot's position at this step, if known.
    pub robot: Option<Point>,
    /// Objects named before (for "the other").
    pub named: &'a [usize],
    /// The ratio at which two superlative or between scores tie ([`CLOSE_RATIO`] or
    /// `TIE_RATIO`).
    pub tie: f64,
    /// The target of the step before, if the reader placed it ("left of it").
    pub previous: Option<usize>,
    /// Where the robot was before it reached its position at this step: a side measured from
    /// an anchor the robot stands at is seen from there (a close call, read back).
    pub before: Option<Point>,
}

fn centre(scene: &Scene, i: usize) -> Point {
    scene.objects[i].rect().centre()
}

fn sub(a: Point, b: Point) -> Point {
    [a[0] - b[0], a[1] - b[1]]
}

fn cross(a: Point, b: Point) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

fn dot(a: Point, b: Point) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// Whether `o` has the kind, label words, colours and id the expression names.
fn matches(e: &RefExp, o: &Object) -> bool {
    let label = object_label(o);
    let label_words = words(&o.label);
    let head_ok = e.head.iter().all(|h| {
        canonical_label(h).is_some_and(|k| k == label) || label_words.iter().any(|l| l == h)
    });
    let colour = o.color.as_deref().and_then(canonical_colour);
    let colours_ok = e.colours.iter().all(|c| colour == Some(c.as_str()));
    let words_ok = e.label_words.iter().all(|w| label_words.contains(w));
    let id_ok = e.id.as_ref().is_none_or(|id| *id == o.id);
    head_ok && colours_ok && words_ok && id_ok
}

/// The objects the expression's head, colours and id admit, among `pool`.
fn admitted(e: &RefExp, scene: &Scene, pool: &[usize]) -> Vec<usize> {
    pool.iter()
        .copied()
        .filter(|&i| matches(e, &scene.objects[i]))
        .collect()
}

/// Evaluates `e` among every object of the scene.
pub fn denote(e: &RefExp, scene: &Scene, cx: Context<'_>) -> Denotation {
    let all: Vec<usize> = (0..scene.objects.len()).collect();
    let (set, close) = match select(e, scene, cx, &all) {
        Ok(x) => x,
        Err(d) => return d,
    };
    match set[..] {
        [] => Denotation::Nothing,
        [one] => Denotation::One { object: one, close },
        _ => Denotation::Several(set),
    }
}

/// The objects of `pool` that `e` selects, and whether a close call was made; `Err` for a
/// denotation decided on the way (an ambiguous anchor, an unplaceable measure).
fn select(
    e: &RefExp,
    scene: &Scene,
    cx: Context<'_>,
    pool: &[usize],
) -> Result<(Vec<usize>, bool), Denotation> {
    if e.operator {
        return Err(Denotation::Unplaceable);
    }
    if e.previous {
        let i = cx.previous.ok_or(Denotation::Unplaceable)?;
        return Ok((vec![i], false));
    }
    let mut set = admitted(e, scene, pool);
    // A head word that admits objects of several labels ("crate" for a crate and a box): what
    // a count or a measure over them is counted among is not settled.
    let mut close = (e.ordinal.is_some() || e.superlative.is_some())
        && !e.head.is_empty()
        && set.iter().any(|&i| {
            !scene.objects[i]
                .label
                .eq_ignore_ascii_case(&scene.objects[set[0]].label)
        });
    if e.other {
        let rest: Vec<usize> = set
            .iter()
            .copied()
            .filter(|i| !cx.named.contains(i))
            .collect();
        if rest.len() < set.len() {
            set = rest;
        }
    }
    // Every exclusion is measured among the same candidates ("neither red nor small": not
    // red, and not the smallest of them), and what any of them names goes.
    let among = set.clone();
    for x in &e.exclusions {
        let (gone, c) = select(x, scene, cx, &among)?;
        // "not the one nearest the van" where two tie: which one goes is not settled.
        close |= c || (x.singular() && gone.len() > 1);
        set.retain(|i| !gone.contains(i));
    }
    for (rel, anchor) in &e.relations {
        let (kept, c) = each_anchor(anchor, scene, cx, &mut |a| {
            related(*rel, &set, scene, cx, a)
        })?;
        set = kept;
        close |= c;
    }
    if let Some(pair) = &e.between {
        let (ya, yb, ends) = between_ends(pair, scene, cx)?;
        let (kept, c) = between(&set, scene, ya, yb, &ends, cx.tie);
        set = kept;
        close |= c;
    }
    if let Some((m, from)) = &e.superlative {
        let (kept, c) = match from {
            Some(a) if !a.robot => each_anchor(a, scene, cx, &mut |o| {
                superlative(*m, &set, scene, Some(centre(scene, o)), cx.tie)
            })?,
            _ => superlative(
                *m,
                &away_from_here(&set, *m, scene, cx),
                scene,
                cx.robot,
                cx.tie,
            )?,
        };
        set = kept;
        close |= c;
    }
    if let Some((k, side)) = e.ordinal {
        let (kept, c) = ordinal(k, side, &set, scene, viewpoint(&set, side, scene, cx))?;
        set = kept;
        close |= c;
    }
    Ok((set, close))
}

/// Measures `f` from the object an anchor names. An anchor that fits several objects ("left of
/// the van" with two vans) is measured from each of them: what any of them picks is a
/// candidate, never the anchor itself, and the reading is a close call (read back, or asked
/// among the candidates when several remain).
fn each_anchor(
    anchor: &RefExp,
    scene: &Scene,
    cx: Context<'_>,
    f: &mut dyn FnMut(usize) -> Result<(Vec<usize>, bool), Denotation>,
) -> Result<(Vec<usize>, bool), Denotation> {
    let anchors = match denote(anchor, scene, cx) {
        Denotation::One { object, close } => return f(object).map(|(v, c)| (v, c || close)),
        Denotation::Several(v) => v,
        other => return Err(other),
    };
    let mut union: Vec<usize> = Vec::new();
    for a in anchors {
        let (kept, _) = f(a)?;
        union.extend(kept);
    }
    union.sort_unstable();
    union.dedup();
    Ok((union, true))
}

/// The two ends of a "between" and the objects that are ends: two anchors, one plural that
/// names exactly two ("between the two vans"), or the robot and an anchor ("between you and the
/// van").
fn between_ends(
    pair: &(RefExp, RefExp),
    scene: &Scene,
    cx: Context<'_>,
) -> Result<(Point, Point, Vec<usize>), Denotation> {
    if pair.0 == pair.1 {
        return match denote(&pair.0, scene, cx) {
            Denotation::Several(v) if v.len() == 2 => {
                Ok((centre(scene, v[0]), centre(scene, v[1]), v))
            }
            Denotation::Several(v) => Err(Denotation::Several(v)),
            _ => Err(Denotation::Nothing),
        };
    }
    let end = |a: &RefExp| -> Result<(Point, Option<usize>), Denotation> {
        if a.robot {
            return Ok((cx.robot.ok_or(Denotation::Unplaceable)?, None));
        }
        let o = unique(a, scene, cx)?;
        Ok((centre(scene, o), Some(o)))
    };
    let ((ya, a), (yb, b)) = (end(&pair.0)?, end(&pair.1)?);
    Ok((ya, yb, a.into_iter().chain(b).collect()))
}

/// The one object an anchor names; an ambiguous or missing anchor cannot be measured from.
fn unique(anchor: &RefExp, scene: &Scene, cx: Context<'_>) -> Result<usize, Denotation> {
    match denote(anchor, scene, cx) {
        Denotation::One { object, .. } => Ok(object),
        Denotation::Several(v) => Err(Denotation::Several(v)),
        other => Err(other),
    }
}

/// The candidates standing in `rel` to the anchor `a`, seen from the robot.
fn related(
    rel: Relation,
    set: &[usize],
    scene: &Scene,
    cx: Context<'_>,
    a: usize,
) -> Result<(Vec<usize>, bool), Denotation> {
    let open: Vec<usize> = set.iter().copied().filter(|&i| i != a).collect();
    let y = centre(scene, a);
    if rel == Relation::Near {
        return Ok(near(&open, scene, y));
    }
    if rel == Relation::On {
        return Ok(on(&open, scene, a));
    }
    if let Some(d) = compass(rel) {
        // The map's axes: "north of Y" is past Y looking north.
        return Ok(sides(Relation::Behind, &open, scene, y, d));
    }
    let mut p = cx.robot.ok_or(Denotation::Unplaceable)?;
    let mut close = false;
    if dot(sub(y, p), sub(y, p)) < 1e-6 {
        // The robot is at the anchor ("take it from the van to the barrel behind the van"): no
        // side is defined from there, so it is seen from where the robot came from, and read
        // back.
        p = cx.before.ok_or(Denotation::Unplaceable)?;
        close = true;
    }
    let d = sub(y, p);
    if dot(d, d) < 1e-6 {
        return Err(Denotation::Unplaceable);
    }
    let (kept, c) = sides(rel, &open, scene, y, d);
    Ok((kept, close || c))
}

/// The direction a compass relation looks in, on the map's axes.
fn compass(rel: Relation) -> Option<Point> {
    match rel {
        Relation::North => Some([0.0, 1.0]),
        Relation::South => Some([0.0, -1.0]),
        Relation::East => Some([1.0, 0.0]),
        Relation::West => Some([-1.0, 0.0]),
        _ => None,
    }
}

/// The candidates of `open` standing in the side relation `rel` to the anchor at `y`, looking
/// along `d`, and whether any of them lies near the relation's boundary (a close call).
fn sides(rel: Relation, open: &[usize], scene: &Scene, y: Point, d: Point) -> (Vec<usize>, bool) {
    let mut close = false;
    let kept = open
        .iter()
        .copied()
        .filter(|&i| {
            let r = sub(centre(scene, i), y);
            let (c, t) = (cross(d, r), dot(d, r));
            // The relation's own axis and the other one: "left" is along +cross.
            let (along, across) = match rel {
                Relation::Left => (c, t),
                Relation::Right => (-c, t),
                Relation::Behind => (t, c),
                Relation::Front => (-t, c),
                _ => (0.0, 0.0),
            };
            let ok = along > 0.0 && along >= across.abs();
            // Within a few degrees of the diagonal, on the relation's side of it or just
            // outside: whether this candidate stands in the relation is not settled, whether
            // it was kept or not.
            let (lo, hi) = (along.abs().min(across.abs()), along.abs().max(across.abs()));
            if along > 0.0 && hi > 0.0 && lo / hi >= CLOSE_RATIO {
                close = true;
            }
            ok
        })
        .collect();
    (kept, close)
}

/// "Near Y": the nearest candidate when clearly nearest; read back when only somewhat nearer;
/// the close ones when it is a near tie.
fn near(open: &[usize], scene: &Scene, y: Point) -> (Vec<usize>, bool) {
    let mut by: Vec<(f64, usize)> = open
        .iter()
        .map(|&i| (distance(centre(scene, i), y), i))
        .collect();
    by.sort_by(|a, b| a.0.total_cmp(&b.0));
    match by.as_slice() {
        [] => (Vec::new(), false),
        [(_, only)] => (vec![*only], false),
        [(d1, first), (d2, _), ..] => {
            let r = if *d2 > 0.0 { d1 / d2 } else { 1.0 };
            if r <= CLEAR_NEAR {
                (vec![*first], false)
            } else if r < CLOSE_RATIO {
                (vec![*first], true)
            } else {
                let tied = by
                    .iter()
                    .filter(|(d, _)| *d * CLOSE_RATIO <= *d1)
                    .map(|x| x.1);
                (tied.collect(), false)
            }
        }
    }
}

/// "X on Y": X stands on Y or over it, so X's centre lies over Y's footprint. A centre just
/// outside it (within [`ON_MARGIN`]) still counts, as a mapped footprint's edge is only as good
/// as the map, but that reading is a close call (read back). No view is involved.
fn on(open: &[usize], scene: &Scene, a: usize) -> (Vec<usize>, bool) {
    let r = scene.objects[a].rect();
    let mut close = false;
    let kept = open
        .iter()
        .copied()
        .filter(|&i| {
            let c = centre(scene, i);
            if r.contains(c) {
                return true;
            }
            let edge = r.inflate(ON_MARGIN).contains(c);
            close |= edge;
            edge
        })
        .collect();
    (kept, close)
}

/// "Between Y and Z": the candidate closest to the segment whose projection falls inside it.
fn between(
    set: &[usize],
    scene: &Scene,
    ya: Point,
    yb: Point,
    ends: &[usize],
    tie: f64,
) -> (Vec<usize>, bool) {
    let seg = sub(yb, ya);
    let len2 = dot(seg, seg).max(1e-12);
    let mut by: Vec<(f64, usize)> = set
        .iter()
        .copied()
        .filter(|i| !ends.contains(i))
        .filter_map(|i| {
            let r = sub(centre(scene, i), ya);
            let t = dot(r, seg) / len2;
            (t > 0.0 && t < 1.0).then(|| (cross(seg, r).abs() / len2.sqrt(), i))
        })
        .collect();
    by.sort_by(|x, y| x.0.total_cmp(&y.0));
    best_of(&by, tie)
}

/// The best of candidates sorted by a score (smaller is better): ties (ratio at least `tie`)
/// are all kept (the robot asks).
fn best_of(by: &[(f64, usize)], tie: f64) -> (Vec<usize>, bool) {
    match by {
        [] => (Vec::new(), false),
        [(_, only)] => (vec![*only], false),
        [(s1, first), (s2, _), ..] => {
            let r = if *s2 > 0.0 { s1 / s2 } else { 1.0 };
            if r < tie {
                (vec![*first], false)
            } else {
                let tied = by.iter().filter(|(s, _)| *s * tie <= *s1).map(|x| x.1);
                (tied.collect(), false)
            }
        }
    }
}

/// The object the robot stands at: the target of the step before, when the robot is still at
/// its centre (not after a return, say).
fn standing_at(scene: &Scene, cx: Context<'_>) -> Option<usize> {
    let (p, robot) = (cx.previous?, cx.robot?);
    (distance(centre(scene, p), robot) < 1e-9).then_some(p)
}

/// The candidates of "the nearest X" measured from the robot: never the X the robot stands at
/// while another X is left, since "go to the worker on the scaffold, then the nearest worker"
/// means another one.
fn away_from_here(set: &[usize], m: Measure, scene: &Scene, cx: Context<'_>) -> Vec<usize> {
    match standing_at(scene, cx) {
        Some(p) if m == Measure::Nearest && set.len() > 1 && set.contains(&p) => {
            set.iter().copied().filter(|&i| i != p).collect()
        }
        _ => set.to_vec(),
    }
}

/// Where a count from a side is seen from: the robot's position, unless the robot stands at
/// one of the candidates. From inside the row no side is defined, so the row is seen from
/// where the robot came from, as the operator saw it: "the leftmost bookshelf, then the
/// rightmost one" counts both from the same place. With no such place known, from the robot.
fn viewpoint(set: &[usize], side: Option<Side>, scene: &Scene, cx: Context<'_>) -> Option<Point> {
    match (standing_at(scene, cx), side) {
        (Some(p), Some(_)) if set.contains(&p) => cx.before.or(cx.robot),
        _ => cx.robot,
    }
}

/// A superlative by distance from `origin` or by footprint area.
fn superlative(
    m: Measure,
    set: &[usize],
    scene: &Scene,
    origin: Option<Point>,
    tie: f64,
) -> Result<(Vec<usize>, bool), Denotation> {
    let area = |i: usize| scene.objects[i].rect().area().max(1e-12);
    let mut by: Vec<(f64, usize)> = match m {
        Measure::Largest => set.iter().map(|&i| (1.0 / area(i), i)).collect(),
        Measure::Smallest => set.iter().map(|&i| (area(i), i)).collect(),
        Measure::Nearest | Measure::Farthest => {
            let o = origin.ok_or(Denotation::Unplaceable)?;
            set.iter()
                .map(|&i| {
                    let d = distance(centre(scene, i), o).max(1e-9);
                    (if m == Measure::Nearest { d } else { 1.0 / d }, i)
                })
                .collect()
        }
    };
    by.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(best_of(&by, tie))
}

/// The k-th candidate counted from a side (robot-view lateral coordinate towards the
/// candidates' centroid), or by distance from the robot when no side is said.
fn ordinal(
    k: Ordinal,
    side: Option<Side>,
    set: &[usize],
    scene: &Scene,
    robot: Option<Point>,
) -> Result<(Vec<usize>, bool), Denotation> {
    let p = robot.ok_or(Denotation::Unplaceable)?;
    if set.is_empty() {
        return Ok((Vec::new(), false));
    }
    let n = set.len() as f64;
    let sum = set.iter().fold([0.0, 0.0], |s, &i| {
        let c = centre(scene, i);
        [s[0] + c[0], s[1] + c[1]]
    });
    let d0 = sub([sum[0] / n, sum[1] / n], p);
    let norm = dot(d0, d0).sqrt().max(1e-9);
    let mut by: Vec<(f64, usize)> = set
        .iter()
        .map(|&i| {
            let x = sub(centre(scene, i), p);
            let key = match side {
                Some(Side::Left) => -cross(d0, x) / norm,
                Some(Side::Right) => cross(d0, x) / norm,
                None => distance(centre(scene, i), p),
            };
            (key, i)
        })
        .collect();
    by.sort_by(|a, b| a.0.total_cmp(&b.0));
    let at = match k {
        Ordinal::Nth(j) => j,
        Ordinal::Last => by.len() - 1,
        // The middle of an even number is a tie: ask.
        Ordinal::Middle if by.len() % 2 == 0 => return Err(Denotation::Several(set.to_vec())),
        Ordinal::Middle => by.len() / 2,
    };
    let Some(&(key, chosen)) = by.get(at) else {
        return Ok((Vec::new(), false));
    };
    {
        // Counted from a side: one behind the other as seen from the robot ties. Counted with
        // no side ("the first door"), the order is the robot's distance, which the operator
        // did not state: a runner-up within `CLOSE_RATIO` leaves "first" undefined, and the
        // robot asks rather than reads its own order back.
        let tied: Vec<usize> = by
            .iter()
            .filter(|(other, _)| match side {
                Some(_) => (other - key).abs() < TIE_METRES,
                None => other.min(key) / other.max(key).max(1e-9) >= CLOSE_RATIO,
            })
            .map(|x| x.1)
            .collect();
        if tied.len() > 1 {
            // One behind the other as seen from the robot: which is "first" is not said.
            return Err(Denotation::Several(tied));
        }
    }
    let close = by.iter().enumerate().any(|(j, (other, _))| {
        j != at
            && match side {
                Some(_) => (other - key).abs() < CLOSE_METRES,
                None => other.min(key) / other.max(key).max(1e-9) >= CLOSE_RATIO,
            }
    });
    // With no side, "the first" is the nearest, the one reached first; "the second" or "the
    // third" counted by distance is the robot's own order, which the operator may not share
    // (left to right, by the numbers on them): read back.
    let unsaid_order = side.is_none() && at > 0;
    Ok((vec![chosen], close || unsaid_order))
}
