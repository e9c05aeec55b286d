//! The generator's semantics: what a referring expression denotes in a scene, per the frame
//! convention the lead fixed for issue 30 (`/work/wt/DIALOGUE-CONTRACT.md`).
//!
//! Relations are evaluated on object centres (metres, x east, y north) as seen from the robot's
//! position `p` at that step, looking at the anchor `Y`: with `d = unit(Y − p)` and `r = X − Y`,
//! "left of" is `cross(d, r) > 0` and mostly to the side (`|cross| ≥ |dot|`), "behind" is
//! `dot > 0` and mostly along `d`, and so on. Superlatives compare centre distances or footprint
//! areas; ordinals count same-kind candidates by their lateral coordinate `cross(d0, X − p)`,
//! `d0` pointing from `p` at the candidates' centroid (leftmost = largest). Every evaluation says
//! `One` (a definite referent), `Tie` (several fit equally: the robot must ask) or `Skip` (too
//! close to call either way: the generator emits no case). The margins that separate the three
//! are the constants below; the generator is stricter than the contract so that no expectation
//! hangs on a borderline.

use coplan_core::{Rect, Scene};

/// A position in the map frame, metres.
pub type P = [f64; 2];

/// "Clearly nearer": the best value is at most this fraction of the second (the contract's 0.75).
pub const CLEAR: f64 = 0.75;
/// "Equally": the best is at least this fraction of the second; between the two: no case.
pub const TIE: f64 = 0.92;
/// A directional relation holds only when one axis dominates by this factor (else no case).
pub const SECTOR: f64 = 1.5;
/// Neighbours in an ordinal count must be at least this far apart laterally, metres.
pub const LATERAL_GAP: f64 = 0.6;
/// The anchor of a directional relation must be at least this far from the robot, metres.
pub const MIN_VIEW: f64 = 1.0;
/// "On Y": the centre lies inside Y's footprint grown by this, metres.
pub const ON_MARGIN: f64 = 0.3;

/// A scene object as the semantics sees it.
#[derive(Debug, Clone)]
pub struct Obj {
    /// The object's id.
    pub id: String,
    /// Its label (the head noun that names it).
    pub label: String,
    /// Its colour, if any.
    pub colour: Option<String>,
    /// Footprint.
    pub rect: Rect,
    /// Footprint centre.
    pub c: P,
    /// Footprint area.
    pub area: f64,
    /// Prior of being passable.
    pub passable: f64,
}

/// A head noun with an optional colour: "the crate", "the red crate".
#[derive(Debug, Clone, PartialEq)]
pub struct Head {
    /// The label.
    pub noun: String,
    /// The colour adjective, if any.
    pub colour: Option<String>,
}

/// A directional relation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dir {
    /// left of
    Left,
    /// right of
    Right,
    /// behind
    Behind,
    /// in front of
    Front,
}

/// A relation to an anchor (anchors are plain heads; an ambiguous anchor gives a tie).
#[derive(Debug, Clone, PartialEq)]
pub enum Rel {
    /// left of / right of / behind / in front of Y
    Dir(Dir, Head),
    /// near / next to Y
    Near(Head),
    /// on Y
    On(Head),
    /// between Y and Z
    Between(Head, Head),
    /// nearest to Y
    NearestTo(Head),
    /// farthest from Y
    FarthestFrom(Head),
}

/// Counted from which side.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// from the left
    Left,
    /// from the right
    Right,
}

/// A superlative.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sup {
    /// nearest to the robot
    Nearest,
    /// farthest from the robot
    Farthest,
    /// largest footprint
    Biggest,
    /// smallest footprint
    Smallest,
}

/// A referring expression.
#[derive(Debug, Clone, PartialEq)]
pub enum Desc {
    /// "the red crate"
    Plain(Head),
    /// "the crate left of the van"
    Related(Head, Rel),
    /// "the nearest crate", "the biggest crate"
    Super(Head, Sup),
    /// "the second crate from the right"
    Ordinal(Head, usize, Side),
    /// "the first crate" (nearest the robot)
    First(Head),
    /// "the middle crate"
    Middle(Head),
    /// "the crate that isn't red", "the crate that is neither red nor blue"
    NotColour(Head, Vec<String>),
    /// "the worker, not the one on the stairs"
    NotRel(Head, Rel),
    /// "the other crate" (of two, the one not visited just before: the object index)
    Other(Head, usize),
}

/// What an expression denotes.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// Exactly this object.
    One(usize),
    /// These fit equally: ask (sorted indices, at least two).
    Tie(Vec<usize>),
    /// Too close to call, or nothing fits: emit no case.
    Skip,
}

/// The scene as the semantics sees it.
#[derive(Debug, Clone)]
pub struct World {
    /// Every object, in scene order.
    pub objs: Vec<Obj>,
    /// The robot's start.
    pub start: P,
}

fn sub(a: P, b: P) -> P {
    [a[0] - b[0], a[1] - b[1]]
}
fn norm(a: P) -> f64 {
    a[0].hypot(a[1])
}
/// Euclidean distance.
pub fn dist(a: P, b: P) -> f64 {
    norm(sub(a, b))
}
fn cross(a: P, b: P) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}
fn dot(a: P, b: P) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}
fn unit(a: P) -> Option<P> {
    let n = norm(a);
    (n > 1e-9).then(|| [a[0] / n, a[1] / n])
}

/// The labels a referring expression never uses (walls are structure, not referents).
pub fn referable(label: &str) -> bool {
    label != "wall"
}

impl World {
    /// The semantics' view of a scene.
    pub fn new(scene: &Scene) -> World {
        let objs = scene
            .objects
            .iter()
            .map(|o| Obj {
                id: o.id.clone(),
                label: o.label.clone(),
                colour: o.color.clone(),
                rect: o.rect(),
                c: o.rect().centre(),
                area: o.rect().area(),
                passable: o.passable,
            })
            .collect();
        World {
            objs,
            start: scene.robot.start,
        }
    }

    /// The objects a head names (label and colour match).
    pub fn matches(&self, h: &Head) -> Vec<usize> {
        (0..self.objs.len())
            .filter(|&i| {
                let o = &self.objs[i];
                o.label == h.noun && (h.colour.is_none() || o.colour == h.colour)
            })
            .collect()
    }

    /// The objects with this label.
    pub fn of_label(&self, label: &str) -> Vec<usize> {
        self.matches(&Head {
            noun: label.into(),
            colour: None,
        })
    }

    /// What `d` denotes with the robot at `p`.
    pub fn eval(&self, d: &Desc, p: P) -> Outcome {
        match d {
            Desc::Plain(h) => plain(self.matches(h)),
            Desc::Related(h, rel) => self.relation(&self.matches(h), rel, p),
            Desc::Super(h, s) => self.superlative(&self.matches(h), *s, p),
            Desc::Ordinal(h, n, side) => self.ordinal(&self.matches(h), *n, *side, p),
            Desc::First(h) => self.superlative(&self.matches(h), Sup::Nearest, p),
            Desc::Middle(h) => self.middle(&self.matches(h), p),
            Desc::NotColour(h, cs) => self.not_colour(&self.matches(h), cs),
            Desc::NotRel(h, rel) => self.not_rel(&self.matches(h), rel, p),
            Desc::Other(h, prev) => {
                let m = self.matches(h);
                match (m.len(), m.iter().position(|x| x == prev)) {
                    (2, Some(k)) => Outcome::One(m[1 - k]),
                    _ => Outcome::Skip,
                }
            }
        }
    }

    /// A relation among candidates `cands`; an ambiguous anchor gives a tie of the readings.
    pub fn relation(&self, cands: &[usize], rel: &Rel, p: P) -> Outcome {
        if let Rel::Between(a, b) = rel {
            return match (self.matches(a).as_slice(), self.matches(b).as_slice()) {
                ([y], [z]) if y != z => self.between(cands, *y, *z),
                _ => Outcome::Skip,
            };
        }
        let anchor = match rel {
            Rel::Dir(_, h)
            | Rel::Near(h)
            | Rel::On(h)
            | Rel::NearestTo(h)
            | Rel::FarthestFrom(h) => h,
            Rel::Between(..) => unreachable!("handled above"),
        };
        let ys = self.matches(anchor);
        let outs: Vec<Outcome> = ys
            .iter()
            .map(|&y| {
                let c: Vec<usize> = cands.iter().copied().filter(|&x| x != y).collect();
                self.relation_to(&c, rel, y, p)
            })
            .collect();
        match outs.as_slice() {
            [] => Outcome::Skip,
            [one] => one.clone(),
            many => {
                let mut got: Vec<usize> = Vec::new();
                for o in many {
                    match o {
                        Outcome::One(i) if !got.contains(i) => got.push(*i),
                        _ => return Outcome::Skip,
                    }
                }
                got.sort_unstable();
                Outcome::Tie(got)
            }
        }
    }

    fn relation_to(&self, cands: &[usize], rel: &Rel, y: usize, p: P) -> Outcome {
        let cy = self.objs[y].c;
        match rel {
            Rel::Dir(dir, _) => self.direction(cands, *dir, cy, p),
            Rel::Near(_) | Rel::NearestTo(_) => {
                let v: Vec<f64> = cands.iter().map(|&x| dist(self.objs[x].c, cy)).collect();
                extreme(cands, &v, true)
            }
            Rel::FarthestFrom(_) => {
                let v: Vec<f64> = cands.iter().map(|&x| dist(self.objs[x].c, cy)).collect();
                extreme(cands, &v, false)
            }
            Rel::On(_) => {
                let g = self.objs[y].rect.inflate(ON_MARGIN);
                let on: Vec<usize> = cands
                    .iter()
                    .copied()
                    .filter(|&x| g.contains(self.objs[x].c))
                    .collect();
                match on.as_slice() {
                    [one] => Outcome::One(*one),
                    _ => Outcome::Skip,
                }
            }
            Rel::Between(..) => Outcome::Skip,
        }
    }

    /// The one candidate in the relation's sector; none borderline, exactly one inside.
    fn direction(&self, cands: &[usize], dir: Dir, cy: P, p: P) -> Outcome {
        if dist(cy, p) < MIN_VIEW {
            return Outcome::Skip;
        }
        let Some(d) = unit(sub(cy, p)) else {
            return Outcome::Skip;
        };
        let mut inside = Vec::new();
        for &x in cands {
            let r = sub(self.objs[x].c, cy);
            if norm(r) < 0.5 {
                return Outcome::Skip;
            }
            let (dt, cr) = (dot(d, r), cross(d, r));
            let (a, b) = (dt.abs(), cr.abs());
            if a.max(b) < SECTOR * a.min(b) {
                return Outcome::Skip;
            }
            let sector = if b >= a {
                if cr > 0.0 {
                    Dir::Left
                } else {
                    Dir::Right
                }
            } else if dt > 0.0 {
                Dir::Behind
            } else {
                Dir::Front
            };
            if sector == dir {
                inside.push(x);
            }
        }
        match inside.as_slice() {
            [one] => Outcome::One(*one),
            _ => Outcome::Skip,
        }
    }

    /// The candidate closest to segment YZ whose projection falls inside it, clearly so.
    fn between(&self, cands: &[usize], y: usize, z: usize) -> Outcome {
        let (a, b) = (self.objs[y].c, self.objs[z].c);
        let ab = sub(b, a);
        let len = norm(ab);
        if len < 1.5 {
            return Outcome::Skip;
        }
        let mut inside: Vec<(f64, usize)> = Vec::new();
        for &x in cands.iter().filter(|&&x| x != y && x != z) {
            let ax = sub(self.objs[x].c, a);
            let t = dot(ax, ab) / (len * len);
            let off = cross(ab, ax).abs() / len;
            if t > 0.0 && t < 1.0 {
                inside.push((off, x));
            } else if t > -0.1 && t < 1.1 {
                return Outcome::Skip;
            }
        }
        inside.sort_by(|p, q| p.0.total_cmp(&q.0));
        match inside.as_slice() {
            [(d, x)] if *d <= 0.35 * len => Outcome::One(*x),
            [(d, x), (e, _), ..] if *d <= 0.35 * len && *d <= CLEAR * e => Outcome::One(*x),
            _ => Outcome::Skip,
        }
    }

    /// A superlative among candidates, from the robot at `p` or by area.
    pub fn superlative(&self, cands: &[usize], s: Sup, p: P) -> Outcome {
        let v: Vec<f64> = cands
            .iter()
            .map(|&x| match s {
                Sup::Nearest | Sup::Farthest => dist(self.objs[x].c, p),
                Sup::Biggest | Sup::Smallest => self.objs[x].area,
            })
            .collect();
        extreme(cands, &v, matches!(s, Sup::Nearest | Sup::Smallest))
    }

    /// Candidates sorted leftmost first as seen from `p`, or `None` when two are too close
    /// laterally to count.
    pub fn lateral_order(&self, cands: &[usize], p: P) -> Option<Vec<usize>> {
        if cands.len() < 2 {
            return None;
        }
        let n = cands.len() as f64;
        let centroid = cands.iter().fold([0.0, 0.0], |s, &x| {
            [s[0] + self.objs[x].c[0] / n, s[1] + self.objs[x].c[1] / n]
        });
        if dist(centroid, p) < MIN_VIEW {
            return None;
        }
        let d0 = unit(sub(centroid, p))?;
        let mut lat: Vec<(f64, usize)> = cands
            .iter()
            .map(|&x| (cross(d0, sub(self.objs[x].c, p)), x))
            .collect();
        lat.sort_by(|a, b| b.0.total_cmp(&a.0));
        lat.windows(2)
            .all(|w| w[0].0 - w[1].0 >= LATERAL_GAP)
            .then(|| lat.into_iter().map(|(_, x)| x).collect())
    }

    /// The n-th (1-based) candidate from a side.
    pub fn ordinal(&self, cands: &[usize], n: usize, side: Side, p: P) -> Outcome {
        match self.lateral_order(cands, p) {
            Some(o) if n >= 1 && n <= o.len() => Outcome::One(match side {
                Side::Left => o[n - 1],
                Side::Right => o[o.len() - n],
            }),
            _ => Outcome::Skip,
        }
    }

    fn middle(&self, cands: &[usize], p: P) -> Outcome {
        match self.lateral_order(cands, p) {
            Some(o) if o.len() % 2 == 1 && o.len() >= 3 => Outcome::One(o[o.len() / 2]),
            _ => Outcome::Skip,
        }
    }

    /// Candidates minus the excluded colours (each excluded colour must be present).
    pub fn not_colour(&self, cands: &[usize], cs: &[String]) -> Outcome {
        let has = |x: usize, c: &String| self.objs[x].colour.as_ref() == Some(c);
        if cs.is_empty() || !cs.iter().all(|c| cands.iter().any(|&x| has(x, c))) {
            return Outcome::Skip;
        }
        plain(
            cands
                .iter()
                .copied()
                .filter(|&x| !cs.iter().any(|c| has(x, c)))
                .collect(),
        )
    }

    /// Candidates minus the one the relation picks (which must be definite).
    pub fn not_rel(&self, cands: &[usize], rel: &Rel, p: P) -> Outcome {
        match self.relation(cands, rel, p) {
            Outcome::One(e) => plain(cands.iter().copied().filter(|&x| x != e).collect()),
            _ => Outcome::Skip,
        }
    }
}

/// One object, a tie of several, or nothing.
fn plain(m: Vec<usize>) -> Outcome {
    match m.len() {
        0 => Outcome::Skip,
        1 => Outcome::One(m[0]),
        _ => Outcome::Tie(m),
    }
}

/// The candidate with the smallest (or largest) value, when it is clearly so; a tie when the
/// best few are within `TIE`; otherwise no case. Needs at least two candidates.
fn extreme(cands: &[usize], v: &[f64], smallest: bool) -> Outcome {
    if cands.len() < 2 {
        return Outcome::Skip;
    }
    let mut ix: Vec<usize> = (0..cands.len()).collect();
    ix.sort_by(|&a, &b| {
        if smallest {
            v[a].total_cmp(&v[b])
        } else {
            v[b].total_cmp(&v[a])
        }
    });
    let (best, second) = (v[ix[0]], v[ix[1]]);
    let (lo, hi) = if smallest {
        (best, second)
    } else {
        (second, best)
    };
    if lo <= CLEAR * hi {
        return Outcome::One(cands[ix[0]]);
    }
    if lo < TIE * hi {
        return Outcome::Skip;
    }
    let mut tied: Vec<usize> = ix
        .iter()
        .filter(|&&k| {
            if smallest {
                v[k] * TIE <= best
            } else {
                v[k] >= TIE * best
            }
        })
        .map(|&k| cands[k])
        .collect();
    // A third candidate between the tie and the clear margin would make the tie set arguable.
    let arguable = ix.iter().any(|&k| {
        let (a, b) = if smallest { (best, v[k]) } else { (v[k], best) };
        a > CLEAR * b && a < TIE * b
    });
    if arguable {
        return Outcome::Skip;
    }
    tied.sort_unstable();
    Outcome::Tie(tied)
}
