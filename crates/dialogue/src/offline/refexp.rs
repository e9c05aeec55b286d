//! Referring expressions: the typed structure a target description is parsed into, and its
//! parser (a hand-written recursive descent over the description's words).
//!
//! The grammar (docs/dialogue.md, "The compositional reader"):
//!
//! ```text
//! refexp   := det? pre* head? post*
//! pre      := ordinal | superlative | size | colour | label-word | "other" | "non-"COLOUR
//! head     := a scene label or id, a lexicon kind word (singular or plural), "one", "ones"
//! post     := "from the" (left | right)                      -- the side an ordinal counts from
//!           | relation anchor | "between" anchor "and" anchor
//!           | ("nearest" | "closest" | "farthest" | …) ("to" | "from")? anchor
//!           | ("that" | "which") "is"? body                   -- a relative clause
//!           | ("not" | "but not" | "except" | "other than" | …) body   -- an exclusion
//!           | "neither" body "nor" body
//! body     := "not" body | colour | relation anchor | refexp
//! anchor   := det? pre* head colour-post? side?               -- no other post: no attachment guess
//! relation := "left of" | "to the left of" | "right of" | "behind" | "in front of" | "near"
//!           | "next to" | "beside" | "by" | "close to"
//! ```
//!
//! Every word must be placed: a description with a word the grammar cannot place does not
//! parse ([`parse`] returns `None`), and the reader leaves it to the older word-by-word
//! grounding, whose coverage check then reads the plan back.

use coplan_core::lexicon::{canonical_colour, canonical_label, words, ORDINALS};
use coplan_core::Scene;

/// A relation between a candidate and an anchor object.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Relation {
    /// Left of the anchor, seen from the robot.
    Left,
    /// Right of the anchor, seen from the robot.
    Right,
    /// Past the anchor, seen from the robot.
    Behind,
    /// Between the robot and the anchor.
    Front,
    /// Clearly nearest the anchor.
    Near,
    /// North of the anchor, on the map's axes (y up), mostly so.
    North,
    /// South of the anchor, on the map's axes.
    South,
    /// East of the anchor, on the map's axes (x up).
    East,
    /// West of the anchor, on the map's axes.
    West,
    /// On the anchor: standing on it or over it ("the worker on the stairs").
    On,
}

/// A superlative by a measure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Measure {
    /// Smallest distance (from the anchor, or from the robot).
    Nearest,
    /// Largest distance.
    Farthest,
    /// Largest footprint.
    Largest,
    /// Smallest footprint.
    Smallest,
}

/// Which side an ordinal counts from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// From the left, as seen from the robot.
    Left,
    /// From the right.
    Right,
}

/// An ordinal: the k-th (0-based) or the last.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ordinal {
    /// The k-th, counted from 0.
    Nth(usize),
    /// The last one.
    Last,
    /// The middle one (of an odd number).
    Middle,
}

/// A referring expression: a head noun with attributes, relations, an ordinal, a superlative
/// and exclusions. An exclusion is itself a referring expression, evaluated among the same
/// candidates ("not the big one", "not the one right of the van", "that isn't red").
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RefExp {
    /// Words naming the kind or label ("ladder"); empty for "the one".
    pub head: Vec<String>,
    /// An object id said as such.
    pub id: Option<String>,
    /// Colours the object must have.
    pub colours: Vec<String>,
    /// Label words (not the head) the object's label must contain ("plastic").
    pub label_words: Vec<String>,
    /// A superlative, measured from an anchor (`None`: the robot).
    pub superlative: Option<(Measure, Option<Box<RefExp>>)>,
    /// An ordinal, with the side it counts from (`None`: by distance from the robot).
    pub ordinal: Option<(Ordinal, Option<Side>)>,
    /// Relations to anchors, every one must hold.
    pub relations: Vec<(Relation, RefExp)>,
    /// "between Y and Z".
    pub between: Option<Box<(RefExp, RefExp)>>,
    /// What is excluded.
    pub exclusions: Vec<RefExp>,
    /// "the other …": not an object already named.
    pub other: bool,
    /// "a", "an", "any": any one will do.
    pub indefinite: bool,
    /// The anchor is the robot itself ("you").
    pub robot: bool,
    /// The anchor is the operator ("me"), whom the robot cannot place.
    pub operator: bool,
    /// The anchor is the target named before ("left of it", "behind that one").
    pub previous: bool,
    /// "one" or "ones" stood for the head ("the one behind the van").
    pub one: bool,
}

impl RefExp {
    /// Whether the expression picks out one object by a measure ("the nearest", "the second
    /// from the left", "the one next to the van", "the one between …"): when several tie, it
    /// names none of them for sure.
    pub fn singular(&self) -> bool {
        self.superlative.is_some()
            || self.ordinal.is_some()
            || self.between.is_some()
            || self.relations.iter().any(|(r, _)| *r == Relation::Near)
    }

    /// Whether the expression needs the reader's evaluation: a relation, an ordinal, an
    /// exclusion, "the other", or a superlative measured from an object ("the box farthest
    /// from the net"). A head with colours and at most a superlative measured from the robot
    /// ("the nearest box", "the biggest crate") is left to grounding and its tools, so each
    /// strategy settles it as the paper's baselines do (the `bench mode1` tables stay the same).
    pub fn is_compositional(&self) -> bool {
        // A superlative whose reference is said in words, the robot's own ("the box nearest to
        // you") included, is the reader's; a bare one ("the nearest box") is the tools'.
        let anchored = matches!(&self.superlative, Some((_, Some(_))));
        anchored
            || !self.relations.is_empty()
            || self.between.is_some()
            || self.ordinal.is_some()
            || !self.exclusions.is_empty()
            || self.other
    }
}

/// The relation phrases, longest first.
const RELATIONS: &[(&[&str], Relation)] = &[
    (&["to", "the", "north", "of"], Relation::North),
    (&["to", "the", "south", "of"], Relation::South),
    (&["to", "the", "east", "of"], Relation::East),
    (&["to", "the", "west", "of"], Relation::West),
    (&["on", "the", "north", "side", "of"], Relation::North),
    (&["on", "the", "south", "side", "of"], Relation::South),
    (&["on", "the", "east", "side", "of"], Relation::East),
    (&["on", "the", "west", "side", "of"], Relation::West),
    (&["north", "of"], Relation::North),
    (&["south", "of"], Relation::South),
    (&["east", "of"], Relation::East),
    (&["west", "of"], Relation::West),
    (&["to", "the", "left", "of"], Relation::Left),
    (&["on", "the", "left", "of"], Relation::Left),
    (&["to", "the", "right", "of"], Relation::Right),
    (&["on", "the", "right", "of"], Relation::Right),
    (&["in", "front", "of"], Relation::Front),
    (&["ahead", "of"], Relation::Front),
    (&["at", "the", "rear", "of"], Relation::Behind),
    (&["at", "the", "left", "of"], Relation::Left),
    (&["at", "the", "right", "of"], Relation::Right),
    (&["before"], Relation::Front),
    (&["to", "the", "rear", "of"], Relation::Behind),
    (&["left", "of"], Relation::Left),
    (&["right", "of"], Relation::Right),
    (&["to", "the", "left", "side", "of"], Relation::Left),
    (&["on", "the", "left", "side", "of"], Relation::Left),
    (&["to", "the", "right", "side", "of"], Relation::Right),
    (&["on", "the", "right", "side", "of"], Relation::Right),
    (&["on", "the", "left-hand", "side", "of"], Relation::Left),
    (&["on", "the", "right-hand", "side", "of"], Relation::Right),
    (&["on", "the", "far", "side", "of"], Relation::Behind),
    (&["on", "the", "other", "side", "of"], Relation::Behind),
    (&["at", "the", "back", "of"], Relation::Behind),
    (&["in", "back", "of"], Relation::Behind),
    (&["on", "the", "near", "side", "of"], Relation::Front),
    (&["on", "this", "side", "of"], Relation::Front),
    (&["adjacent", "to"], Relation::Near),
    (&["near", "to"], Relation::Near),
    (&["close", "by"], Relation::Near),
    (&["alongside"], Relation::Near),
    (&["next", "to"], Relation::Near),
    (&["close", "to"], Relation::Near),
    (&["right", "next", "to"], Relation::Near),
    (&["behind"], Relation::Behind),
    (&["beyond"], Relation::Behind),
    (&["past"], Relation::Behind),
    (&["beside"], Relation::Near),
    (&["near"], Relation::Near),
    (&["by"], Relation::Near),
    // Last: "on the left", "on the far side of" are read before it.
    (&["on", "top", "of"], Relation::On),
    (&["on"], Relation::On),
    (&["upon"], Relation::On),
    (&["atop"], Relation::On),
];

/// Superlative phrases that take an anchor after them ("closest to the van").
const SUPERLATIVE_PHRASES: &[(&[&str], Measure)] = &[
    (&["most", "distant", "from"], Measure::Farthest),
    (&["least", "distant", "from"], Measure::Nearest),
    (&["farthest", "away", "from"], Measure::Farthest),
    (&["furthest", "away", "from"], Measure::Farthest),
    (&["nearest", "to"], Measure::Nearest),
    (&["closest", "to"], Measure::Nearest),
    (&["farthest", "from"], Measure::Farthest),
    (&["furthest", "from"], Measure::Farthest),
    (&["nearest"], Measure::Nearest),
    (&["closest"], Measure::Nearest),
];

/// Superlative and size adjectives before the head.
fn measure_word(w: &str) -> Option<Measure> {
    Some(match w {
        "nearest" | "closest" => Measure::Nearest,
        "farthest" | "furthest" => Measure::Farthest,
        "biggest" | "largest" | "big" | "large" | "bigger" | "larger" | "huge" => Measure::Largest,
        "smallest" | "small" | "smaller" | "little" | "tiny" | "tiniest" | "littlest" => {
            Measure::Smallest
        }
        _ => return None,
    })
}

/// Words that open an exclusion.
const EXCLUDERS: &[&[&str]] = &[
    &["but", "not"],
    &["anything", "but"],
    &["but"],
    &["and", "not"],
    &["other", "than"],
    &["apart", "from"],
    &["except", "for"],
    &["except"],
    &["excluding"],
    &["besides"],
    &["not"],
    &["isn't"],
];

/// Determiners.
const DETERMINERS: &[&str] = &["the", "this", "that", "whichever"];

/// Garments a colour after the noun may name ("the man in the red jacket").
pub const GARMENTS: &[&str] = &[
    "jacket", "vest", "shirt", "coat", "top", "helmet", "hat", "jumper", "sweater", "hoodie",
    "uniform", "overalls", "clothes", "hi-vis", "gear",
];
const INDEFINITES: &[&str] = &["a", "an", "any", "some"];

/// The parser's state: the words and a position.
struct Parser<'a> {
    ws: &'a [String],
    at: usize,
    scene: &'a Scene,
    /// The head noun of the expression being read, for an anchor "one" ("the crate beside
    /// the green one": the green crate).
    head: Vec<String>,
}

impl Parser<'_> {
    fn peek(&self) -> Option<&str> {
        self.ws.get(self.at).map(String::as_str)
    }

    /// Consumes `p` if the words continue with it.
    fn eat(&mut self, p: &[&str]) -> bool {
        let end = self.at + p.len();
        let ok = end <= self.ws.len() && self.ws[self.at..end].iter().zip(p).all(|(a, b)| a == b);
        if ok {
            self.at = end;
        }
        ok
    }

    fn eat_any<T: Copy>(&mut self, table: &[(&[&str], T)]) -> Option<T> {
        table.iter().find(|(p, _)| self.eat(p)).map(|(_, t)| *t)
    }

    /// `det? pre* head?`: the noun phrase's core.
    fn core(&mut self, e: &mut RefExp) -> bool {
        let start = self.at;
        if self.peek().is_some_and(|w| INDEFINITES.contains(&w)) {
            e.indefinite = true;
            self.at += 1;
        }
        while self.peek().is_some_and(|w| DETERMINERS.contains(&w)) {
            self.at += 1;
        }
        while let Some(w) = self.peek().map(str::to_string) {
            if !self.pre(&w, e) {
                break;
            }
            self.at += 1;
        }
        self.head(e);
        self.at > start
    }

    /// One pre-modifier; `false` when `w` is not one.
    fn pre(&self, w: &str, e: &mut RefExp) -> bool {
        if let Some(k) = ORDINALS.iter().find(|(o, _)| *o == w).map(|&(_, k)| k) {
            e.ordinal = Some((Ordinal::Nth(k), None));
        } else if w == "last" {
            e.ordinal = Some((Ordinal::Last, None));
        } else if w == "middle" || w == "centre" || w == "center" {
            e.ordinal = Some((Ordinal::Middle, Some(Side::Left)));
        } else if let Some(side) = self.side_word(w) {
            // "the leftmost crate", "the far-right one": the first counted from that side.
            let k = e.ordinal.map_or(Ordinal::Nth(0), |(k, _)| k);
            e.ordinal = Some((k, Some(side)));
        } else if let Some(m) = measure_word(w) {
            e.superlative = Some((m, None));
        } else if let Some(c) = canonical_colour(w) {
            e.colours.push(c.to_string());
        } else if let Some(c) = w.strip_prefix("non-").and_then(canonical_colour) {
            e.exclusions.push(RefExp {
                colours: vec![c.to_string()],
                ..RefExp::default()
            });
        } else if w == "other" {
            e.other = true;
        } else if self.is_label_word(w) && !self.is_head(w) {
            e.label_words.push(w.to_string());
        } else {
            return false;
        }
        true
    }

    /// A word before the head that says a side ("leftmost", "right-hand", "far-left"; "left"
    /// and "right" alone unless a relation follows: "left of the van" is a relation).
    fn side_word(&self, w: &str) -> Option<Side> {
        let next = self.ws.get(self.at + 1).map(String::as_str);
        let relation_follows = matches!(next, Some("of" | "side" | "hand" | "end"));
        match w {
            "leftmost" | "left-most" | "left-hand" | "far-left" => Some(Side::Left),
            "rightmost" | "right-most" | "right-hand" | "far-right" => Some(Side::Right),
            "left" if !relation_follows && next.is_some() => Some(Side::Left),
            "right" if !relation_follows && next.is_some() => Some(Side::Right),
            // "the far left crate", "the farthest right one": the side the next word says.
            "far" | "farthest" | "furthest" | "extreme" | "very" => match next {
                Some("left") => Some(Side::Left),
                Some("right") => Some(Side::Right),
                _ => None,
            },
            _ => None,
        }
    }

    /// The anchor of a distance superlative said without "to" or "from" in a clause ("that is
    /// nearest the pallet"): a noun phrase of another kind than the expression's head; `None`,
    /// consuming nothing, otherwise.
    fn bare_anchor(&mut self, m: Measure) -> Option<Box<RefExp>> {
        if !matches!(m, Measure::Nearest | Measure::Farthest) {
            return None;
        }
        let from = self.at;
        match self.anchor() {
            Some(a) if !a.robot && !a.operator && (a.head != self.head || a.id.is_some()) => {
                Some(Box::new(a))
            }
            _ => {
                self.at = from;
                None
            }
        }
    }

    /// A head noun, an id, or "one"/"ones".
    fn head(&mut self, e: &mut RefExp) {
        while let Some(w) = self.peek() {
            if w == "one" || w == "ones" {
                self.at += 1;
                e.one = true;
                return;
            }
            if let Some(o) = self
                .scene
                .objects
                .iter()
                .find(|o| o.id.eq_ignore_ascii_case(w))
            {
                e.id = Some(o.id.clone());
                self.at += 1;
                return;
            }
            if !self.is_head(w) {
                return;
            }
            e.head.push(singular(w, self.scene));
            self.at += 1;
        }
    }

    /// Whether `w` names a kind: the lexicon's or a scene label's head word (or a plural).
    fn is_head(&self, w: &str) -> bool {
        let s = singular(w, self.scene);
        canonical_label(&s).is_some()
            || self
                .scene
                .objects
                .iter()
                .any(|o| words(&o.label).last().is_some_and(|l| *l == s))
    }

    /// Whether `w` is a word of some object's label.
    fn is_label_word(&self, w: &str) -> bool {
        self.scene
            .objects
            .iter()
            .any(|o| words(&o.label).iter().any(|l| l == w))
    }

    /// An anchor: `det? pre* head`, or the robot ("you") or the operator ("me").
    fn anchor(&mut self) -> Option<RefExp> {
        let mut e = RefExp::default();
        match self.peek() {
            Some("you" | "yourself" | "robot" | "drone") => {
                self.at += 1;
                e.robot = true;
                return Some(e);
            }
            Some("me" | "us") => {
                self.at += 1;
                e.operator = true;
                return Some(e);
            }
            Some("it" | "him" | "her" | "them" | "there") => {
                self.at += 1;
                e.previous = true;
                return Some(e);
            }
            _ => {}
        }
        self.core(&mut e);
        self.anchor_posts(&mut e);
        if e.one && e.head.is_empty() && !self.head.is_empty() && !e.colours.is_empty() {
            // "beside the green one": one of the kind the expression names.
            e.head = self.head.clone();
            e.one = false;
        }
        (!e.head.is_empty() || e.id.is_some()).then_some(e)
    }

    /// The two post-modifiers an anchor takes, which attach to it and nothing else: a colour
    /// said after its noun ("closest to the person in blue": a colour phrase attaches to the
    /// nearest noun, and the expression's own noun stands before the relation), and the side
    /// of its own ordinal ("behind the second tree from the right": the side completes the
    /// ordinal it follows). A relation after an anchor stays the expression's (no attachment
    /// guess).
    fn anchor_posts(&mut self, e: &mut RefExp) {
        if e.head.is_empty() && e.id.is_none() {
            return;
        }
        if let Some(c) = self.colour_phrase() {
            e.colours.push(c);
        }
        if e.ordinal.is_some() {
            if self.eat(&["from", "the", "left"]) || self.eat(&["from", "left"]) {
                self.side(e, Side::Left);
            } else if self.eat(&["from", "the", "right"]) || self.eat(&["from", "right"]) {
                self.side(e, Side::Right);
            }
        }
    }

    /// Post-modifiers until none applies.
    fn posts(&mut self, e: &mut RefExp) -> bool {
        loop {
            if self.at >= self.ws.len() {
                return true;
            }
            let before = self.at;
            if !self.post(e) {
                self.at = before;
                return false;
            }
            if self.at == before {
                return false;
            }
        }
    }

    /// One post-modifier.
    fn post(&mut self, e: &mut RefExp) -> bool {
        if let Some(w) = self.peek().map(str::to_string) {
            // "the crate second from the left": an ordinal after the head.
            if ORDINALS.iter().any(|(o, _)| *o == w) || w == "last" || w == "middle" {
                self.at += 1;
                return self.pre(&w, e);
            }
        }
        if self.eat(&["the", "one"]) || self.eat(&["the", "ones"]) {
            // An appositive: "the barrel, the one that isn't blue".
            return true;
        }
        if self.eat(&["the", "other", "one"]) {
            e.other = true;
            return true;
        }
        if e.head.is_empty() && e.id.is_none() && self.eat(&["of"]) {
            // "the second of the crates": the head after "of".
            let mut part = RefExp::default();
            let from = self.at;
            self.core(&mut part);
            let named = !part.head.is_empty() || !part.colours.is_empty() || part.id.is_some();
            e.head = part.head;
            e.id = e.id.take().or(part.id);
            e.colours.extend(part.colours);
            e.label_words.extend(part.label_words);
            if part.superlative.is_some() {
                e.superlative = part.superlative;
            }
            return named && self.at > from;
        }
        if let Some(ok) = self.side_post(e) {
            return ok;
        }
        if let Some(m) = self.eat_any(SUPERLATIVE_PHRASES) {
            let Some(a) = self.anchor() else { return false };
            e.superlative = Some((m, Some(Box::new(a))));
            return true;
        }
        if let Some((m @ (Measure::Nearest | Measure::Farthest), None)) = e.superlative {
            // "the nearest crate to the van", "the farthest barrel from the tower".
            if self.eat(&["to"]) || self.eat(&["from"]) {
                let Some(a) = self.anchor() else { return false };
                e.superlative = Some((m, Some(Box::new(a))));
                return true;
            }
        }
        if let Some(ok) = self.between(e) {
            return ok;
        }
        if let Some(r) = self.eat_any(RELATIONS) {
            let Some(a) = self.anchor() else { return false };
            e.relations.push((r, a));
            return true;
        }
        if let Some(ok) = self.relative(e) {
            return ok;
        }
        if self.eat(&["neither"]) {
            return self.body(e, true) && self.eat(&["nor"]) && self.body(e, true);
        }
        if EXCLUDERS.iter().any(|p| self.eat(p)) {
            return self.body(e, true) && self.more_excluded(e);
        }
        false
    }

    /// "between Y and Z", "between the two vans"; `None`, consuming nothing, when no
    /// "between" starts here. A relative clause says it as a post-modifier does ("the crate
    /// that is between the van and the door" is "the crate between the van and the door").
    fn between(&mut self, e: &mut RefExp) -> Option<bool> {
        if !(self.eat(&["between"])
            || self.eat(&["in", "between"])
            || self.eat(&["halfway", "between"])
            || self.eat(&["midway", "between"]))
        {
            return None;
        }
        let from = self.at;
        let _ = self.eat(&["the"]);
        if !(self.eat(&["two"]) || self.eat(&["both"])) {
            self.at = from;
        }
        let Some(a) = self.anchor() else {
            return Some(false);
        };
        if !self.eat(&["and"]) {
            // "between the two vans", "between the vans": the two objects the anchor
            // names (the evaluation wants exactly two).
            e.between = Some(Box::new((a.clone(), a)));
            return Some(true);
        }
        let Some(b) = self.anchor() else {
            return Some(false);
        };
        e.between = Some(Box::new((a, b)));
        Some(true)
    }

    /// A colour after the noun ("the person in red", "the man wearing a blue jacket") or a
    /// relative clause ("that is …", "who isn't …"); `None` when neither starts here.
    fn relative(&mut self, e: &mut RefExp) -> Option<bool> {
        if let Some(c) = self.colour_phrase() {
            e.colours.push(c);
            return Some(true);
        }
        let relative = [
            &["that", "is"][..],
            &["which", "is"],
            &["who", "is"],
            &["that", "are"],
            &["which", "are"],
            &["who", "are"],
            &["that"],
            &["which"],
            &["who"],
            &["is"],
            &["are"],
        ];
        relative
            .iter()
            .any(|p| self.eat(p))
            .then(|| self.body(e, false))
    }

    /// A colour said after the noun: "in red", "wearing blue", "dressed in a red jacket",
    /// "with the yellow vest" (the garment adds nothing the map knows).
    fn colour_phrase(&mut self) -> Option<String> {
        let from = self.at;
        let lead = [&["dressed", "in"][..], &["wearing"], &["in"], &["with"]];
        if !lead.iter().any(|p| self.eat(p)) {
            return None;
        }
        let _ = self.eat(&["a"]) || self.eat(&["an"]) || self.eat(&["the"]);
        let Some(c) = self.peek().and_then(canonical_colour) else {
            self.at = from;
            return None;
        };
        self.at += 1;
        if self.peek().is_some_and(|w| GARMENTS.contains(&w)) {
            self.at += 1;
        } else if self.peek().is_some_and(|w| self.is_head(w)) {
            // "in the blue crate" names another object: a place, not a colour.
            self.at = from;
            return None;
        }
        Some(c.to_string())
    }

    /// "not blue or small", "not blue nor the big one": each alternative after a negation is
    /// excluded too.
    fn more_excluded(&mut self, e: &mut RefExp) -> bool {
        // "other than the red and blue ones", "except the red or the green one"; "and not"
        // opens an exclusion of its own.
        while self.eat(&["or"])
            || self.eat(&["nor"])
            || (self.ws.get(self.at + 1).is_some_and(|w| w != "not") && self.eat(&["and"]))
        {
            if !self.body(e, true) {
                return false;
            }
        }
        true
    }

    /// A side or a middle after the head: "in the middle", "on the left" (with an ordinal),
    /// "from the right"; `None` when the words go on otherwise.
    fn side_post(&mut self, e: &mut RefExp) -> Option<bool> {
        if self.eat(&["in", "the", "middle"])
            || self.eat(&["in", "the", "centre"])
            || self.eat(&["in", "the", "center"])
        {
            e.ordinal = Some((Ordinal::Middle, Some(Side::Left)));
            return Some(true);
        }
        if e.ordinal.is_some()
            && (self.eat(&["on", "the", "left"]) || self.eat(&["on", "your", "left"]))
        {
            return Some(self.side(e, Side::Left));
        }
        if e.ordinal.is_some()
            && (self.eat(&["on", "the", "right"]) || self.eat(&["on", "your", "right"]))
        {
            return Some(self.side(e, Side::Right));
        }
        if let Some(side) = self.side_phrase() {
            // "on the far left", "furthest to the right", "on the left" (no relation follows).
            return Some(self.side(e, side));
        }
        if self.eat(&["from", "the", "left"]) || self.eat(&["from", "left"]) {
            return Some(self.side(e, Side::Left));
        }
        if self.eat(&["from", "the", "right"]) || self.eat(&["from", "right"]) {
            return Some(self.side(e, Side::Right));
        }
        None
    }

    /// A phrase after the head that puts the object at one end of a side ("on the far left",
    /// "at the extreme right", "furthest to the left", "on the left-hand side", "on the
    /// left"); `None`, consuming nothing, when a relation's "of" follows ("on the left of the
    /// van" is a relation) or no such phrase starts here.
    fn side_phrase(&mut self) -> Option<Side> {
        let from = self.at;
        let lead: &[&[&str]] = &[
            &["on", "the", "far"],
            &["at", "the", "far"],
            &["to", "the", "far"],
            &["on", "the", "extreme"],
            &["at", "the", "extreme"],
            &["on", "the", "very"],
            &["at", "the", "very"],
            &["furthest", "to", "the"],
            &["farthest", "to", "the"],
            &["most", "to", "the"],
            &["furthest"],
            &["farthest"],
            &["far"],
            &["on", "the"],
            &["at", "the"],
            &["to", "the"],
        ];
        for l in lead {
            self.at = from;
            if !self.eat(l) {
                continue;
            }
            let side = match self.peek() {
                Some("left" | "left-hand" | "leftmost") => Side::Left,
                Some("right" | "right-hand" | "rightmost") => Side::Right,
                _ => continue,
            };
            self.at += 1;
            let _ = self.eat(&["side"]) || self.eat(&["hand", "side"]) || self.eat(&["end"]);
            if matches!(self.peek(), Some("of")) {
                // A relation: "to the left of the van", "on the far side of …".
                continue;
            }
            return Some(side);
        }
        self.at = from;
        None
    }

    fn side(&mut self, e: &mut RefExp, side: Side) -> bool {
        let k = e.ordinal.map_or(Ordinal::Nth(0), |(k, _)| k);
        e.ordinal = Some((k, Some(side)));
        true
    }

    /// What a relative clause or an exclusion says: a colour, a relation, "not …", a
    /// "neither … nor …", or a referring expression ("the big one").
    fn body(&mut self, e: &mut RefExp, negated: bool) -> bool {
        if self.eat(&["not"]) || self.eat(&["isn't"]) {
            return self.body(e, !negated) && (negated || self.more_excluded(e));
        }
        if let Some(c) = self.colour_phrase() {
            // "who is not wearing red", "not the one in blue".
            let mut part = RefExp::default();
            part.colours.push(c);
            if negated {
                e.exclusions.push(part);
            } else {
                merge(e, part);
            }
            return true;
        }
        if self.eat(&["neither"]) {
            return self.body(e, !negated) && self.eat(&["nor"]) && self.body(e, !negated);
        }
        let mut part = RefExp::default();
        if let Some(side) = self.side_phrase() {
            // "that is not on the far left", "which is on the right".
            part.ordinal = Some((Ordinal::Nth(0), Some(side)));
        } else if let Some(c) = self.peek().and_then(canonical_colour) {
            // "not red", "other than the red and blue ones".
            part.colours.push(c.to_string());
            self.at += 1;
            let _ = self.eat(&["one"]) || self.eat(&["ones"]);
        } else if let Some(m) = self.peek().and_then(measure_word) {
            // "that is farthest away", "which is closest to the van", "that is not nearest
            // the pallet" (an anchor of another kind than the expression's head).
            self.at += 1;
            let _ = self.eat(&["away"]);
            let anchor = if self.eat(&["to"]) || self.eat(&["from"]) {
                match self.anchor() {
                    Some(a) => Some(Box::new(a)),
                    None => return false,
                }
            } else {
                self.bare_anchor(m)
            };
            part.superlative = Some((m, anchor));
        } else if let Some(m) = self.eat_any(SUPERLATIVE_PHRASES) {
            let Some(a) = self.anchor() else { return false };
            part.superlative = Some((m, Some(Box::new(a))));
        } else if let Some(ok) = self.between(&mut part) {
            if !ok {
                return false;
            }
        } else if let Some(r) = self.eat_any(RELATIONS) {
            let Some(a) = self.anchor() else { return false };
            part.relations.push((r, a));
        } else if !self.core(&mut part) {
            return false;
        } else {
            self.some_posts(&mut part);
        }
        if negated {
            e.exclusions.push(part);
        } else {
            merge(e, part);
        }
        true
    }

    /// The post-modifiers a clause's or an exclusion's expression carries, as far as they go
    /// ("the one right of the van", "second from the right").
    fn some_posts(&mut self, e: &mut RefExp) {
        loop {
            let before = self.at;
            // "not the red ones and not the blue one": the conjunction joins the exclusions
            // of the expression above, not this one's.
            if matches!(self.peek(), Some("and" | "but" | "or" | "nor")) {
                return;
            }
            if self.at >= self.ws.len() || !self.post(e) || self.at == before {
                self.at = before;
                return;
            }
        }
    }
}

/// "the second from the right, not the first": an excluded ordinal with nothing else, said
/// beside the expression's own ordinal, contrasts with it in the same count (the same row, from
/// the same side); it names what the ordinal already leaves out, so it excludes nothing more.
/// (Evaluated as an exclusion it would remove one object first and shift the count.) One that
/// says the same ordinal as the expression ("the second, not the second") is kept: nothing fits.
fn drop_contrasting_ordinals(e: &mut RefExp) {
    let Some((own, Some(_))) = e.ordinal else {
        return;
    };
    e.exclusions.retain(|x| {
        let only_ordinal = x.relations.is_empty()
            && x.colours.is_empty()
            && x.label_words.is_empty()
            && x.superlative.is_none()
            && x.between.is_none()
            && x.exclusions.is_empty()
            && x.id.is_none()
            && (x.head.is_empty() || x.head == e.head);
        !matches!(x.ordinal, Some((k, _)) if only_ordinal && k != own)
    });
}

/// Adds what a relative clause said to the expression it modifies.
fn merge(e: &mut RefExp, part: RefExp) {
    e.colours.extend(part.colours);
    e.relations.extend(part.relations);
    e.exclusions.extend(part.exclusions);
    e.label_words.extend(part.label_words);
    if part.superlative.is_some() {
        e.superlative = part.superlative;
    }
    if part.ordinal.is_some() {
        e.ordinal = part.ordinal;
    }
    if part.between.is_some() {
        e.between = part.between;
    }
}

/// The singular of a plural label word the scene or the lexicon knows ("ladders" → "ladder").
fn singular(w: &str, scene: &Scene) -> String {
    let known = |s: &str| {
        canonical_label(s).is_some()
            || scene
                .objects
                .iter()
                .any(|o| words(&o.label).iter().any(|l| l == s))
    };
    if known(w) {
        return w.to_string();
    }
    for suffix in ["es", "s"] {
        if let Some(s) = w.strip_suffix(suffix) {
            if known(s) {
                return s.to_string();
            }
        }
    }
    w.to_string()
}

/// Drops words that only stress or place ("located", "directly", "just", "right behind"), and
/// turns a possessive side into a relation ("on the van's right" → "right of the van").
fn normalise(ws: &[String]) -> Vec<String> {
    let ws = &without_viewpoint(ws);
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    while i < ws.len() {
        // "a little behind", "a bit to the left of", "slightly behind": a degree of the
        // relation that follows, which the frame does not measure.
        let degree = match (ws[i].as_str(), ws.get(i + 1).map(String::as_str)) {
            ("a", Some("little" | "bit")) => 2,
            ("slightly" | "somewhat", _) => 1,
            // "over behind the van", "back behind it", "out by the truck".
            ("over" | "back" | "out" | "round" | "up", Some(n)) if RELATION_HEADS.contains(&n) => 1,
            _ => 0,
        };
        if degree > 0
            && ws
                .get(i + degree)
                .is_some_and(|n| RELATION_HEADS.contains(&n.as_str()))
        {
            i += degree;
            continue;
        }
        let w = ws[i].as_str();
        let next = ws.get(i + 1).map(String::as_str);
        // "round the back of the van", "at the rear of it": the back of Y is the place behind
        // Y, whichever preposition leads to it.
        if matches!(w, "round" | "around" | "at" | "to")
            && next == Some("the")
            && ws
                .get(i + 2)
                .is_some_and(|x| matches!(x.as_str(), "back" | "rear"))
            && ws.get(i + 3).is_some_and(|x| x == "of")
        {
            out.push("behind".to_string());
            i += 4;
            continue;
        }
        let stress = matches!(
            w,
            "located"
                | "standing"
                | "sitting"
                | "parked"
                | "directly"
                | "just"
                | "immediately"
                | "exactly"
                | "away"
                | "counting"
                | "counted"
                | "starting"
                | "positioned"
                | "situated"
                | "placed"
                | "lying"
                | "coloured"
                | "colored"
                | "painted"
                | "stands"
                | "stand"
                | "sits"
                | "sit"
                | "lies"
                | "lie"
                | "waiting"
                | "again"
        ) || (w == "right"
            && matches!(
                next,
                Some("behind" | "in" | "next" | "by" | "beside" | "near" | "past")
            ));
        if stress {
            i += 1;
            continue;
        }
        if matches!(w, "left" | "right") && next == Some("hand") {
            // "on the left hand side of": one word.
            out.push(format!("{w}-hand"));
            i += 2;
            continue;
        }
        if let Some(used) = possessive(ws, i, &mut out) {
            i += used;
            continue;
        }
        if w == "your" && matches!(next, Some("left" | "right")) {
            // "from your left": the robot's view is the frame.
            out.push("the".to_string());
            i += 1;
            continue;
        }
        out.push(ws[i].clone());
        i += 1;
    }
    out
}

/// A possessive side at `ws[i]` turned into a relation ("on the van's far side" → "on the far
/// side of the van", "(on | to) (the) van's right (side)" → "right of the van"), pushed onto
/// `out`; the number of words it took, or `None`.
fn possessive(ws: &[String], i: usize, out: &mut Vec<String>) -> Option<usize> {
    let owner = ws[i].strip_suffix("'s")?;
    let next = ws.get(i + 1).map(String::as_str);
    if let Some(side @ ("far" | "near" | "other")) = next {
        if ws.get(i + 2).is_none_or(|x| x != "side") {
            return None;
        }
        if out.last().is_some_and(|x| x == "the") {
            out.pop();
        }
        if out.last().is_some_and(|x| x == "on") {
            out.pop();
        }
        out.extend(["on", "the", side, "side", "of", "the", owner].map(str::to_string));
        return Some(3);
    }
    let side @ ("left" | "right") = next?.trim_end_matches("-hand") else {
        return None;
    };
    if out.last().is_some_and(|x| x == "the") {
        out.pop();
    }
    while out
        .last()
        .is_some_and(|x| matches!(x.as_str(), "on" | "to" | "at"))
    {
        out.pop();
    }
    out.extend([side, "of", "the", owner].map(str::to_string));
    let tail = ws.get(i + 2).is_some_and(|x| x == "side" || x == "hand");
    Some(2 + usize::from(tail))
}

/// Words a relation phrase opens with ("behind", "to the left of", "next to"), for the degree
/// words before them.
const RELATION_HEADS: &[&str] = &[
    "behind",
    "beyond",
    "past",
    "in",
    "to",
    "left",
    "right",
    "next",
    "near",
    "by",
    "beside",
    "close",
    "closer",
    "nearer",
    "further",
    "farther",
    "on",
    "at",
    "ahead",
    "alongside",
];

/// The description without a tail that only says whose view the frame is ("as seen from here",
/// "from where you are", "from your point of view"): the robot's view is the frame anyway.
fn without_viewpoint(ws: &[String]) -> Vec<String> {
    const TAILS: &[&[&str]] = &[
        &["from", "your", "point", "of", "view"],
        &["from", "your", "perspective"],
        &["from", "your", "view"],
        &["from", "where", "you", "are"],
        &["from", "where", "you", "stand"],
        &["as", "seen", "from", "here"],
        &["as", "seen", "from", "you"],
        &["as", "you", "see", "it"],
        &["as", "you", "look", "at", "it"],
        &["seen", "from", "here"],
        &["from", "here"],
        &["from", "you"],
    ];
    for t in TAILS {
        // "farthest from you", "furthest away from here": the superlative's reference, not
        // a viewpoint.
        let measured = ws.len() > t.len()
            && matches!(
                ws[ws.len() - t.len() - 1].as_str(),
                "farthest" | "furthest" | "nearest" | "closest" | "away" | "distant"
            );
        if ws.len() > t.len()
            && !measured
            && ws[ws.len() - t.len()..]
                .iter()
                .zip(t.iter())
                .all(|(a, b)| a == b)
        {
            return ws[..ws.len() - t.len()].to_vec();
        }
    }
    ws.to_vec()
}

/// Parses a description's words into a referring expression; `None` when a word cannot be
/// placed (the whole description must parse) or nothing names a kind, an id or "one".
pub fn parse(ws: &[String], scene: &Scene) -> Option<RefExp> {
    let ws = normalise(ws);
    let mut p = Parser {
        ws: &ws,
        at: 0,
        scene,
        head: Vec::new(),
    };
    let mut e = RefExp::default();
    p.core(&mut e);
    p.head = e.head.clone();
    if !p.posts(&mut e) || p.at != ws.len() {
        return None;
    }
    drop_contrasting_ordinals(&mut e);
    // "the behind the truck" names a place, not an object: a kind, an id or "one" is needed.
    let named = !e.head.is_empty() || e.id.is_some() || e.one || !e.colours.is_empty();
    named.then_some(e)
}

/// Whether `text` holds a relation or a superlative's anchor phrase ("next to", "behind",
/// "closest to"), whether or not it parses.
pub fn has_relation(text: &str) -> bool {
    let ws = words(text);
    let at = |p: &[&str]| {
        ws.windows(p.len())
            .any(|w| w.iter().zip(p).all(|(a, b)| a == b))
    };
    RELATIONS.iter().any(|(p, _)| at(p)) || SUPERLATIVE_PHRASES.iter().any(|(p, _)| at(p))
}

/// Parses a description's text ([`parse`] on its words).
pub fn parse_text(text: &str, scene: &Scene) -> Option<RefExp> {
    parse(&words(text), scene)
}
