//! The offline backend: a deterministic, rule-based stand-in for the language model.
//!
//! It covers the imperative forms of the paper's commands and their everyday variants:
//! "get / pick up / take / grab / fetch X from Y", "deliver / bring / take / give it (them, both
//! of them) to Z", "go / fly to Z", "and then …", "(and) back to your initial position" /
//! "return to the start", "hover", "land". Grounding matches label synonyms, colours, size words
//! (big, small), distance words (nearest, farthest, "nearest the door") and map-view directions
//! (left = smaller x, right = larger x). Answers are read as yes/no, per-object lists ("the net
//! yes, the smoke no"), "neither"/"both", "only the net", an object named by id, label or colour,
//! "any will do", and "I don't know".
//!
//! What it cannot parse it says so, with what it did understand, and never guesses a plan.

use coplan_core::{Answer, Object, Scene};

use crate::backend::{Choice, Grounding, LanguageModel, Tool, Usage};
use crate::kb::KnowledgeBase;
use crate::prototype::{Prototype, Step, TargetDescription};
use crate::DialogueError;

/// Canonical labels and the words that mean them.
const SYNONYMS: &[(&str, &[&str])] = &[
    (
        "box",
        &[
            "box",
            "boxes",
            "crate",
            "crates",
            "package",
            "carton",
            "container",
            "case",
            "chest",
        ],
    ),
    (
        "person",
        &[
            "person",
            "people",
            "human",
            "man",
            "woman",
            "casualty",
            "victim",
            "patient",
            "survivor",
            "mannequin",
            "injured",
            "someone",
            "persons",
        ],
    ),
    ("net", &["net", "netting", "mesh"]),
    ("smoke", &["smoke", "fog", "haze"]),
    ("fire", &["fire", "flames", "flame", "blaze"]),
    ("door", &["door", "doorway", "exit", "entrance"]),
    ("wall", &["wall", "walls"]),
    ("rubble", &["rubble", "debris"]),
    ("table", &["table", "desk"]),
    ("shelf", &["shelf", "shelves", "rack"]),
    ("bag", &["bag", "backpack", "sack"]),
    ("curtain", &["curtain", "tarp", "sheet"]),
];

const COLOURS: &[&str] = &[
    "black", "white", "red", "green", "blue", "yellow", "orange", "purple", "pink", "brown",
    "grey", "gray", "silver", "gold",
];

/// Labels of objects an item can be kept in, for "get the medicine" with no "from".
const CONTAINERS: &[&str] = &["box", "bag", "shelf", "table"];

const STOP: &[&str] = &[
    "the", "a", "an", "some", "your", "my", "our", "this", "that", "one",
];

const PRONOUNS: &[&str] = &[
    "it",
    "them",
    "both",
    "both of them",
    "all of them",
    "everything",
    "all",
    "these",
    "those",
    "the items",
    "the things",
];

/// The canonical label of a word, if it is a known synonym.
pub fn canonical_label(word: &str) -> Option<&'static str> {
    SYNONYMS
        .iter()
        .find(|(_, words)| words.contains(&word))
        .map(|(c, _)| *c)
}

/// The canonical label of a scene object's label.
pub fn object_label(o: &Object) -> String {
    let l = o.label.to_lowercase();
    canonical_label(&l).map_or(l, str::to_string)
}

fn normalise_colour(c: &str) -> String {
    let c = c.to_lowercase();
    if c == "gray" {
        "grey".into()
    } else {
        c
    }
}

/// Lower-cases and splits into words, keeping apostrophes inside words.
pub fn words(text: &str) -> Vec<String> {
    text.to_lowercase()
        .split(|c: char| !(c.is_alphanumeric() || c == '\'' || c == '-'))
        .filter(|w| !w.is_empty())
        .map(|w| w.trim_matches('\'').to_string())
        .filter(|w| !w.is_empty())
        .collect()
}

fn strip_articles(ws: &[String]) -> Vec<String> {
    ws.iter()
        .filter(|w| !STOP.contains(&w.as_str()))
        .cloned()
        .collect()
}

fn is_pronoun(phrase: &str) -> bool {
    let p = phrase.trim();
    PRONOUNS.contains(&p) || p.is_empty()
}

/// The offline backend.
#[derive(Debug, Clone, Default)]
pub struct Offline {
    usage: Usage,
}

impl Offline {
    /// A new offline backend.
    pub fn new() -> Self {
        Offline::default()
    }
}

/// A clause split out of an instruction.
fn clauses(instruction: &str) -> Vec<String> {
    let mut text = format!(" {} ", instruction.to_lowercase());
    for p in [".", ";", "!", "?"] {
        text = text.replace(p, " , ");
    }
    for sep in [
        " and then ",
        ", then ",
        " then ",
        " after that ",
        " afterwards ",
        " and finally ",
        " finally ",
        ", and ",
        " and ",
    ] {
        text = text.replace(sep, " , ");
    }
    text.split(',')
        .map(|c| c.split_whitespace().collect::<Vec<_>>().join(" "))
        .filter(|c| !c.is_empty() && c != "please")
        .collect()
}

fn phrase_after<'a>(clause: &'a str, word: &str) -> Option<(&'a str, &'a str)> {
    let pat = format!(" {word} ");
    let padded = clause;
    let i = format!(" {padded} ").find(&pat)?;
    // Indices into the padded string map back by one.
    let before = clause.get(..i.saturating_sub(1).min(clause.len()))?;
    let after = clause.get((i + pat.len() - 1).min(clause.len())..)?;
    Some((before.trim(), after.trim()))
}

fn item_name(phrase: &str) -> String {
    strip_articles(&words(phrase)).join(" ")
}

fn description(phrase: &str) -> String {
    let p = phrase.trim();
    let ws = words(p);
    if ws.first().is_some_and(|w| STOP.contains(&w.as_str())) {
        ws.join(" ")
    } else {
        format!("the {}", ws.join(" "))
    }
}

/// Parses an instruction into a prototype, or says what it understood.
pub fn parse_instruction(instruction: &str, scene: &Scene) -> Result<Prototype, DialogueError> {
    if instruction.trim().is_empty() {
        return Err(DialogueError::EmptyInstruction);
    }
    let labels: Vec<String> = scene.objects.iter().map(object_label).collect();
    let names_map_object = |phrase: &str| {
        strip_articles(&words(phrase)).iter().any(|w| {
            canonical_label(w).is_some_and(|c| labels.iter().any(|l| l == c)) || labels.contains(w)
        })
    };
    // Where to fetch an item named without a place: the object itself when the words name a
    // kind of map object ("get the box"), else wherever the item is ("get the medicine").
    let fetch_target = |phrase: &str, item: &str| TargetDescription {
        text: if names_map_object(phrase) {
            description(phrase)
        } else {
            format!("where the {item} is")
        },
        item: Some(item.to_string()),
    };
    let mut steps: Vec<Step> = Vec::new();
    let mut carried: Vec<String> = Vec::new();
    for clause in clauses(instruction) {
        let ws: Vec<&str> = clause.split_whitespace().collect();
        let first = ws.first().copied().unwrap_or("");
        let rest_from = |n: usize| ws[n.min(ws.len())..].join(" ");
        // Returning.
        let returning = clause.contains("initial position")
            || clause.contains("starting position")
            || clause.contains("start position")
            || clause.contains("back to start")
            || clause.contains("back to the start")
            || clause.contains("return home")
            || clause.contains("go home")
            || clause.contains("come back")
            || clause.contains("fly back")
            || clause.contains("go back")
            || clause.starts_with("return")
            || clause.starts_with("back to");
        if returning {
            steps.push(Step::ReturnToStart);
            continue;
        }
        match first {
            "land" => {
                steps.push(Step::Land);
                continue;
            }
            "hover" | "wait" => {
                steps.push(Step::Hover);
                continue;
            }
            _ => {}
        }
        let (verb_len, kind) = if ws.len() >= 2 && ws[0] == "pick" && ws[1] == "up" {
            (2, "pick")
        } else {
            match first {
                "get" | "take" | "grab" | "fetch" | "collect" | "retrieve" | "pick" | "bring"
                | "carry" => (1, "pick"),
                "deliver" | "give" | "drop" | "hand" | "leave" | "put" => (1, "deliver"),
                "go" | "fly" | "move" | "navigate" | "head" | "travel" | "proceed" => (1, "go"),
                _ => (0, "unknown"),
            }
        };
        let rest = rest_from(verb_len);
        let rest = rest.strip_suffix(" up").unwrap_or(&rest).to_string();
        match kind {
            "pick" | "deliver" => {
                if let Some((obj, from)) = phrase_after(&rest, "from") {
                    let item = item_name(obj);
                    if item.is_empty() {
                        return Err(not_understood(&steps, &clause));
                    }
                    // "take the water from the box to the person": both legs in one clause.
                    let (from, to) = match phrase_after(from, "to") {
                        Some((f, t)) if !t.is_empty() => (f, Some(t)),
                        _ => (from, None),
                    };
                    steps.push(Step::Navigate {
                        target: TargetDescription {
                            text: description(from),
                            item: Some(item.clone()),
                        },
                    });
                    steps.push(Step::PickUp { item: item.clone() });
                    carried.push(item.clone());
                    if let Some(to) = to {
                        steps.push(Step::Navigate {
                            target: TargetDescription {
                                text: description(to),
                                item: None,
                            },
                        });
                        carried.retain(|c| *c != item);
                        steps.push(Step::DropOff { items: vec![item] });
                    }
                } else if let Some((obj, to)) = phrase_after(&rest, "to") {
                    let obj = obj.trim();
                    if !is_pronoun(obj) {
                        let item = item_name(obj);
                        if !carried.contains(&item) {
                            // "take the medicine to the person": fetch it first.
                            steps.push(Step::Navigate {
                                target: fetch_target(obj, &item),
                            });
                            steps.push(Step::PickUp { item: item.clone() });
                            carried.push(item);
                        }
                    }
                    if to.is_empty() {
                        return Err(not_understood(&steps, &clause));
                    }
                    steps.push(Step::Navigate {
                        target: TargetDescription {
                            text: description(to),
                            item: None,
                        },
                    });
                    let items = if is_pronoun(obj) {
                        std::mem::take(&mut carried)
                    } else {
                        let item = item_name(obj);
                        carried.retain(|c| *c != item);
                        vec![item]
                    };
                    steps.push(Step::DropOff { items });
                } else if kind == "pick" && !rest.trim().is_empty() && !is_pronoun(&rest) {
                    // "get the medicine": where it is, grounding will find out.
                    let item = item_name(&rest);
                    steps.push(Step::Navigate {
                        target: fetch_target(&rest, &item),
                    });
                    steps.push(Step::PickUp { item: item.clone() });
                    carried.push(item);
                } else {
                    return Err(not_understood(&steps, &clause));
                }
            }
            "go" => {
                let to = rest
                    .strip_prefix("to ")
                    .or_else(|| rest.strip_prefix("over to "))
                    .unwrap_or(&rest);
                if to.trim().is_empty() {
                    return Err(not_understood(&steps, &clause));
                }
                steps.push(Step::Navigate {
                    target: TargetDescription {
                        text: description(to),
                        item: None,
                    },
                });
            }
            _ => return Err(not_understood(&steps, &clause)),
        }
    }
    if steps.is_empty() {
        return Err(not_understood(&steps, instruction));
    }
    Ok(Prototype { steps })
}

fn not_understood(steps: &[Step], clause: &str) -> DialogueError {
    DialogueError::NotUnderstood {
        understood: Prototype {
            steps: steps.to_vec(),
        }
        .summary(),
        unparsed: clause.to_string(),
    }
}

/// Attributes read from a target description.
#[derive(Debug, Clone, Default, PartialEq)]
struct Attributes {
    label: Option<String>,
    colours: Vec<String>,
    tool: Option<ToolWord>,
    reference: Option<String>,
    any: bool,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum ToolWord {
    Nearest,
    Farthest,
    Largest,
    Smallest,
    Leftmost,
    Rightmost,
}

fn attributes(text: &str) -> Attributes {
    let ws = words(text);
    let mut a = Attributes::default();
    // "nearest (to) the door" / "closest to the X" / "next to the X" / "by the X": a reference.
    let refs = [
        "nearest", "closest", "next", "near", "beside", "by", "farthest", "furthest",
    ];
    let mut main_end = ws.len();
    for (i, w) in ws.iter().enumerate() {
        if refs.contains(&w.as_str()) {
            let mut j = i + 1;
            while j < ws.len() && ["to", "the", "a", "from", "of"].contains(&ws[j].as_str()) {
                j += 1;
            }
            // A reference follows only if a noun comes after and the main noun came before.
            let before_has_noun = ws[..i]
                .iter()
                .any(|x| canonical_label(x).is_some() || !STOP.contains(&x.as_str()));
            if j < ws.len() && before_has_noun && i > 0 {
                a.reference = Some(ws[j..].join(" "));
                main_end = i;
            }
            break;
        }
    }
    for w in &ws[..main_end.max(ws.len().min(main_end))] {
        let w = w.as_str();
        if COLOURS.contains(&w) {
            a.colours.push(normalise_colour(w));
        }
        if a.label.is_none() {
            a.label = canonical_label(w).map(str::to_string);
        }
        if ["any", "either", "whichever", "whatever"].contains(&w) {
            a.any = true;
        }
        let tool = match w {
            "nearest" | "closest" | "near" => Some(ToolWord::Nearest),
            "farthest" | "furthest" | "far" => Some(ToolWord::Farthest),
            "big" | "bigger" | "biggest" | "large" | "larger" | "largest" | "huge" => {
                Some(ToolWord::Largest)
            }
            "small" | "smaller" | "smallest" | "little" | "tiny" => Some(ToolWord::Smallest),
            "left" | "leftmost" => Some(ToolWord::Leftmost),
            "right" | "rightmost" => Some(ToolWord::Rightmost),
            _ => None,
        };
        if tool.is_some() && a.tool.is_none() {
            a.tool = tool;
        }
    }
    for w in &ws {
        if ["nearest", "closest", "farthest", "furthest"].contains(&w.as_str()) && a.tool.is_none()
        {
            a.tool = Some(if w == "nearest" || w == "closest" {
                ToolWord::Nearest
            } else {
                ToolWord::Farthest
            });
        }
    }
    if a.label.is_none() {
        // An unknown noun: the last non-stop, non-attribute word.
        a.label = ws[..main_end]
            .iter()
            .rev()
            .find(|w| {
                !STOP.contains(&w.as_str())
                    && !COLOURS.contains(&w.as_str())
                    && ![
                        "where", "is", "are", "nearest", "closest", "big", "small", "left",
                        "right", "any",
                    ]
                    .contains(&w.as_str())
            })
            .cloned();
    }
    a
}

/// Offline priors: a label match scores 1, a colour mismatch multiplies by 0.02 (an object of
/// unknown colour by 0.3), and knowledge-base facts override (the known object 1, others 0).
pub fn offline_priors(target: &TargetDescription, scene: &Scene, kb: &KnowledgeBase) -> Vec<f64> {
    let a = attributes(&target.text);
    let item_known = target.item.as_ref().and_then(|i| kb.item_location.get(i));
    let desc_known = kb.target.get(&target.text);
    let not_in: &[String] = target
        .item
        .as_ref()
        .and_then(|i| kb.item_not_in.get(i))
        .map_or(&[], |v| v.as_slice());
    let where_is = target.text.starts_with("where the ");
    scene
        .objects
        .iter()
        .map(|o| {
            if let Some(k) = item_known.or(desc_known) {
                return if *k == o.id { 1.0 } else { 0.0 };
            }
            if not_in.contains(&o.id) {
                return 0.0;
            }
            let label = object_label(o);
            let mut s = if where_is {
                if CONTAINERS.contains(&label.as_str()) {
                    1.0
                } else {
                    0.0
                }
            } else {
                match &a.label {
                    Some(l) if *l == label || o.id.to_lowercase() == *l => 1.0,
                    Some(_) => 0.0,
                    None => 0.6,
                }
            };
            if !a.colours.is_empty() {
                s *= match &o.color {
                    Some(c) if a.colours.contains(&normalise_colour(c)) => 1.0,
                    Some(_) => 0.02,
                    None => 0.3,
                };
            }
            s
        })
        .collect()
}

/// Finds the object a reference phrase ("the door") names: the best unique label match.
fn reference_object(phrase: &str, scene: &Scene) -> Option<usize> {
    let t = TargetDescription {
        text: phrase.to_string(),
        item: None,
    };
    let p = offline_priors(&t, scene, &KnowledgeBase::default());
    let best = p.iter().cloned().fold(0.0f64, f64::max);
    let winners: Vec<usize> = (0..p.len())
        .filter(|&i| p[i] == best && best > 0.5)
        .collect();
    (winners.len() == 1).then(|| winners[0])
}

/// Tool for a description, from its words and the knowledge base.
pub fn offline_tool(target: &TargetDescription, scene: &Scene, kb: &KnowledgeBase) -> Tool {
    let a = attributes(&target.text);
    if a.any || kb.any_will_do.contains(&target.text) {
        return Tool::Random;
    }
    let from = a
        .reference
        .as_deref()
        .and_then(|r| reference_object(r, scene));
    match a.tool {
        Some(ToolWord::Nearest) => Tool::Nearest { from },
        Some(ToolWord::Farthest) => Tool::Farthest { from },
        Some(ToolWord::Largest) => Tool::Largest,
        Some(ToolWord::Smallest) => Tool::Smallest,
        Some(ToolWord::Leftmost) => Tool::Leftmost,
        Some(ToolWord::Rightmost) => Tool::Rightmost,
        None => Tool::None,
    }
}

/// Words that name object `o`: its id (with `-` as spaces), colour and label.
fn mentions(answer_words: &[String], o: &Object) -> (bool, bool, bool) {
    let joined = format!(" {} ", answer_words.join(" "));
    let id = o.id.to_lowercase().replace(['-', '_'], " ");
    let id_hit = joined.contains(&format!(" {id} "))
        || joined.contains(&format!(" {} ", o.id.to_lowercase()));
    let colour_hit = o.color.as_ref().is_some_and(|c| {
        answer_words
            .iter()
            .any(|w| normalise_colour(w) == normalise_colour(c))
    });
    let label = object_label(o);
    let label_hit = answer_words
        .iter()
        .any(|w| canonical_label(w).is_some_and(|c| c == label) || *w == label);
    (id_hit, colour_hit, label_hit)
}

fn is_unknown(ws: &[String]) -> bool {
    let t = format!(" {} ", ws.join(" "));
    [
        " don't know ",
        " dont know ",
        " do not know ",
        " not sure ",
        " no idea ",
        " dunno ",
        " unsure ",
        " can't tell ",
        " cannot tell ",
        " unknown ",
        " ? ",
    ]
    .iter()
    .any(|p| t.contains(p))
        || ws.iter().any(|w| w == "?")
}

/// Reads a "which one" answer.
pub fn offline_choice(answer: &str, candidates: &[usize], scene: &Scene) -> Choice {
    let ws = words(answer);
    if answer.trim() == "?" || is_unknown(&ws) {
        return Choice::Unknown;
    }
    let t = format!(" {} ", ws.join(" "));
    if [
        " any ",
        " either ",
        " whichever ",
        " doesn't matter ",
        " does not matter ",
        " don't care ",
        " any of them ",
        " anything ",
    ]
    .iter()
    .any(|p| t.contains(p))
    {
        return Choice::Any;
    }
    let ordinals = [
        ("first", 0usize),
        ("1st", 0),
        ("second", 1),
        ("2nd", 1),
        ("third", 2),
        ("3rd", 2),
        ("fourth", 3),
    ];
    for (w, k) in ordinals {
        if ws.iter().any(|x| x == w) && k < candidates.len() {
            return Choice::Object(candidates[k]);
        }
    }
    if ws.iter().any(|x| x == "last") {
        if let Some(&c) = candidates.last() {
            return Choice::Object(c);
        }
    }
    // Score candidates: id 4, colour 2, label 1; a "not" right before a mention excludes it.
    let mut scores: Vec<(usize, i32)> = candidates
        .iter()
        .map(|&c| {
            let (id, colour, label) = mentions(&ws, &scene.objects[c]);
            (c, 4 * id as i32 + 2 * colour as i32 + label as i32)
        })
        .collect();
    if t.contains(" not ") {
        // "not the yellow one, the black one": drop what follows "not" up to the next comma.
        let neg: Vec<String> = answer
            .to_lowercase()
            .split(',')
            .filter(|c| c.contains("not "))
            .flat_map(words)
            .collect();
        for (c, s) in scores.iter_mut() {
            let (id, colour, _) = mentions(&neg, &scene.objects[*c]);
            if id || colour {
                *s = -1;
            }
        }
    }
    let best = scores.iter().map(|s| s.1).max().unwrap_or(0);
    let winners: Vec<usize> = scores.iter().filter(|s| s.1 == best).map(|s| s.0).collect();
    if best > 0 && winners.len() == 1 {
        Choice::Object(winners[0])
    } else {
        Choice::Unreadable
    }
}

const YES: &[&str] = &[
    "yes",
    "yeah",
    "yep",
    "yup",
    "sure",
    "ok",
    "okay",
    "fine",
    "can",
    "passable",
    "through",
    "clear",
    "safe",
    "go",
    "affirmative",
    "correct",
    "true",
    "y",
];
const NO: &[&str] = &[
    "no",
    "nope",
    "not",
    "can't",
    "cannot",
    "cant",
    "don't",
    "dont",
    "blocked",
    "impassable",
    "never",
    "avoid",
    "negative",
    "false",
    "n",
    "unsafe",
    "neither",
    "none",
    "nor",
];

fn polarity(ws: &[String]) -> Option<bool> {
    if is_unknown(ws) {
        return None;
    }
    let neg = ws.iter().any(|w| NO.contains(&w.as_str()));
    let pos = ws.iter().any(|w| YES.contains(&w.as_str()));
    if neg {
        Some(false)
    } else if pos {
        Some(true)
    } else {
        None
    }
}

/// Reads a passability answer, per asked object.
pub fn offline_passability(answer: &str, objects: &[usize], scene: &Scene) -> Vec<Option<Answer>> {
    let all_ws = words(answer);
    let mut out: Vec<Option<Answer>> = vec![None; objects.len()];
    if answer.trim() == "?" {
        return vec![Some(Answer::Unknown); objects.len()];
    }
    let t = format!(" {} ", all_ws.join(" "));
    // Whole-answer forms.
    if t.contains(" neither ") || t.contains(" none ") || t.contains(" no to all ") {
        return vec![Some(Answer::Blocked); objects.len()];
    }
    let everything = [
        " both ",
        " all of them ",
        " all ",
        " each of them ",
        " everything ",
    ]
    .iter()
    .any(|p| t.contains(p));
    if everything && polarity(&all_ws) == Some(true) && !t.contains(" only ") {
        return vec![Some(Answer::Passable); objects.len()];
    }
    // Per-clause reading: "the net yes, but not the smoke", "only the net".
    let mut text = answer.to_lowercase();
    for sep in [";", " but ", " and ", " while ", " whereas "] {
        text = text.replace(sep, ",");
    }
    let clauses: Vec<Vec<String>> = text
        .split(',')
        .map(words)
        .filter(|w| !w.is_empty())
        .collect();
    let mut unassigned_polarity: Option<Option<bool>> = None;
    for ws in &clauses {
        // The objects this clause names: the best-matching ones (an id beats a colour, a colour
        // beats a bare label), so "the grey smoke" does not also name the black smoke.
        let score = |o: usize| {
            let (id, colour, label) = mentions(ws, &scene.objects[o]);
            4 * id as u8 + 2 * colour as u8 + label as u8
        };
        let best = objects.iter().map(|&o| score(o)).max().unwrap_or(0);
        let named: Vec<usize> = if best == 0 {
            Vec::new()
        } else {
            (0..objects.len())
                .filter(|&k| score(objects[k]) == best)
                .collect()
        };
        let only = ws.iter().any(|w| w == "only");
        let pol = polarity(ws).or(only.then_some(true));
        let unknown = is_unknown(ws);
        if named.is_empty() {
            unassigned_polarity = Some(if unknown { None } else { pol });
            continue;
        }
        for k in named {
            out[k] = if unknown {
                Some(Answer::Unknown)
            } else {
                pol.map(|p| if p { Answer::Passable } else { Answer::Blocked })
            };
        }
    }
    if t.contains(" only ") {
        // "only the net": the named ones as said, the rest the opposite.
        let said: Vec<bool> = out
            .iter()
            .filter_map(|a| a.map(|a| a == Answer::Passable))
            .collect();
        if let Some(&p) = said.first() {
            for a in out.iter_mut() {
                if a.is_none() {
                    *a = Some(if p { Answer::Blocked } else { Answer::Passable });
                }
            }
        }
    }
    // A bare "yes" / "no" with nothing named applies to every object still open.
    if let Some(p) = unassigned_polarity {
        let any_named = out.iter().any(|a| a.is_some());
        if !any_named || clauses.len() > 1 {
            for a in out.iter_mut() {
                if a.is_none() {
                    *a = match p {
                        Some(true) => Some(Answer::Passable),
                        Some(false) => Some(Answer::Blocked),
                        None if is_unknown(&all_ws) => Some(Answer::Unknown),
                        None => None,
                    };
                }
            }
        }
    }
    out
}

impl LanguageModel for Offline {
    fn name(&self) -> String {
        "offline".into()
    }

    fn prototype(
        &mut self,
        instruction: &str,
        scene: &Scene,
        _kb: &KnowledgeBase,
    ) -> Result<Prototype, DialogueError> {
        self.usage.calls += 1;
        parse_instruction(instruction, scene)
    }

    fn ground(
        &mut self,
        target: &TargetDescription,
        scene: &Scene,
        kb: &KnowledgeBase,
    ) -> Result<Grounding, DialogueError> {
        self.usage.calls += 1;
        Ok(Grounding {
            priors: offline_priors(target, scene, kb),
            tool: offline_tool(target, scene, kb),
        })
    }

    fn interpret_choice(
        &mut self,
        _question: &str,
        answer: &str,
        candidates: &[usize],
        scene: &Scene,
    ) -> Result<Choice, DialogueError> {
        self.usage.calls += 1;
        Ok(offline_choice(answer, candidates, scene))
    }

    fn interpret_passability(
        &mut self,
        _question: &str,
        answer: &str,
        objects: &[usize],
        scene: &Scene,
    ) -> Result<Vec<Option<Answer>>, DialogueError> {
        self.usage.calls += 1;
        Ok(offline_passability(answer, objects, scene))
    }

    fn usage(&self) -> Usage {
        self.usage
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arena() -> Scene {
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../examples/scenes/paper-arena.json"
        ))
        .expect("example scene");
        Scene::from_json(&text).expect("valid")
    }

    fn nav(p: &Prototype) -> Vec<(String, Option<String>)> {
        p.steps
            .iter()
            .filter_map(|s| match s {
                Step::Navigate { target } => Some((target.text.clone(), target.item.clone())),
                Step::ReturnToStart => Some(("START".into(), None)),
                _ => None,
            })
            .collect()
    }

    #[test]
    fn parses_the_papers_three_commands() {
        let s = arena();
        let p = parse_instruction(
            "Get the medicine from the box and deliver it to the person.",
            &s,
        )
        .expect("parses");
        assert_eq!(
            p.summary(),
            "navigate(the box) → pick_up(medicine) → navigate(the person) → drop_off(medicine)"
        );
        let p = parse_instruction(
            "Pick up the medicine from the box, deliver it to the person and back to your initial position.",
            &s,
        )
        .expect("parses");
        assert_eq!(nav(&p).last().expect("some").0, "START");
        let p = parse_instruction(
            "Pick up medicine from the black box and then take the bandage from the blue box and deliver both of them to the person",
            &s,
        )
        .expect("parses");
        assert_eq!(
            p.summary(),
            "navigate(the black box) → pick_up(medicine) → navigate(the blue box) → pick_up(bandage) → navigate(the person) → drop_off(medicine, bandage)"
        );
    }

    #[test]
    fn everyday_variants() {
        let s = arena();
        let p = parse_instruction(
            "grab the medicine from the black box then bring it to the injured person",
            &s,
        )
        .expect("parses");
        assert_eq!(nav(&p).len(), 2);
        let p = parse_instruction("Take the water from the box to the person", &s).expect("parses");
        assert_eq!(
            p.summary(),
            "navigate(the box) → pick_up(water) → navigate(the person) → drop_off(water)"
        );
        let p = parse_instruction("Fly to the blue box and land", &s).expect("parses");
        assert_eq!(p.summary(), "navigate(the blue box) → land");
        let p = parse_instruction(
            "Take the medicine to the person, then return to the start",
            &s,
        )
        .expect("parses");
        assert_eq!(nav(&p)[0].0, "where the medicine is");
        assert_eq!(nav(&p)[2].0, "START");
    }

    #[test]
    fn refuses_what_it_cannot_parse() {
        let s = arena();
        assert!(matches!(
            parse_instruction("   ", &s),
            Err(DialogueError::EmptyInstruction)
        ));
        let e = parse_instruction("Get the medicine from the box and sing a song", &s)
            .expect_err("not understood");
        let msg = e.to_string();
        assert!(msg.contains("sing a song"), "{msg}");
        assert!(msg.contains("navigate(the box)"), "{msg}");
        assert!(msg.contains("--backend openai"), "{msg}");
    }

    #[test]
    fn grounding_priors_and_tools() {
        let s = arena();
        let kb = KnowledgeBase::default();
        let box_ = TargetDescription {
            text: "the box".into(),
            item: Some("medicine".into()),
        };
        let p = offline_priors(&box_, &s, &kb);
        let ids: Vec<&str> = (0..p.len())
            .filter(|&i| p[i] >= 0.5)
            .map(|i| s.objects[i].id.as_str())
            .collect();
        assert_eq!(ids, vec!["blue-box", "black-box", "yellow-box"]);
        let black = TargetDescription {
            text: "the black box".into(),
            item: None,
        };
        let p = offline_priors(&black, &s, &kb);
        assert_eq!((0..p.len()).filter(|&i| p[i] >= 0.5).count(), 1);
        let near = TargetDescription {
            text: "the nearest box".into(),
            item: None,
        };
        assert_eq!(offline_tool(&near, &s, &kb), Tool::Nearest { from: None });
        let near_net = TargetDescription {
            text: "the box nearest the net".into(),
            item: None,
        };
        let net = s.object_index("net");
        assert_eq!(
            offline_tool(&near_net, &s, &kb),
            Tool::Nearest { from: net }
        );
        let big = TargetDescription {
            text: "the big box".into(),
            item: None,
        };
        assert_eq!(offline_tool(&big, &s, &kb), Tool::Largest);
        let mut kb2 = KnowledgeBase::default();
        kb2.item_location
            .insert("medicine".into(), "black-box".into());
        let p = offline_priors(&box_, &s, &kb2);
        assert_eq!(p[s.object_index("black-box").expect("exists")], 1.0);
        assert_eq!(p.iter().sum::<f64>(), 1.0);
    }

    #[test]
    fn reads_choices() {
        let s = arena();
        let c: Vec<usize> = ["blue-box", "black-box", "yellow-box"]
            .iter()
            .map(|i| s.object_index(i).expect("exists"))
            .collect();
        assert_eq!(
            offline_choice("The black box.", &c, &s),
            Choice::Object(c[1])
        );
        assert_eq!(
            offline_choice("it's in the yellow one", &c, &s),
            Choice::Object(c[2])
        );
        assert_eq!(
            offline_choice("not the yellow one, the blue one", &c, &s),
            Choice::Object(c[0])
        );
        assert_eq!(offline_choice("the second", &c, &s), Choice::Object(c[1]));
        assert_eq!(offline_choice("any of them", &c, &s), Choice::Any);
        assert_eq!(offline_choice("I don't know", &c, &s), Choice::Unknown);
        assert_eq!(offline_choice("the box", &c, &s), Choice::Unreadable);
        assert_eq!(
            offline_choice("purple elephants", &c, &s),
            Choice::Unreadable
        );
    }

    #[test]
    fn reads_passability() {
        let s = arena();
        let o = vec![
            s.object_index("net").expect("net"),
            s.object_index("yellow-box").expect("yb"),
        ];
        let p = |a: &str| offline_passability(a, &o, &s);
        use Answer::*;
        assert_eq!(p("yes"), vec![Some(Passable), Some(Passable)]);
        assert_eq!(p("No."), vec![Some(Blocked), Some(Blocked)]);
        assert_eq!(p("neither"), vec![Some(Blocked), Some(Blocked)]);
        assert_eq!(p("yes, both"), vec![Some(Passable), Some(Passable)]);
        assert_eq!(
            p("the net yes, the yellow box no"),
            vec![Some(Passable), Some(Blocked)]
        );
        assert_eq!(
            p("you can fly through the net but not the box"),
            vec![Some(Passable), Some(Blocked)]
        );
        assert_eq!(p("only the net"), vec![Some(Passable), Some(Blocked)]);
        assert_eq!(p("I don't know"), vec![Some(Unknown), Some(Unknown)]);
        assert_eq!(
            p("the net is fine, not sure about the yellow box"),
            vec![Some(Passable), Some(Unknown)]
        );
        assert_eq!(p("bananas"), vec![None, None]);
    }

    #[test]
    fn look_alike_objects_are_told_apart_by_id() {
        // Pins the complex-3 failure: two grey smokes, "the grey smoke yes, the grey smoke no"
        // read both as blocked. The scripted human now names them by id, and an id beats a label.
        let mut s = arena();
        for (id, y) in [("smoke-a", 0.5), ("smoke-b", 2.0)] {
            s.objects.push(Object {
                id: id.into(),
                label: "smoke".into(),
                color: Some("grey".into()),
                min: [1.0, y],
                max: [1.5, y + 0.5],
                height: None,
                confidence: None,
                passable: 0.5,
                embedding: None,
            });
        }
        let o = vec![
            s.object_index("smoke-a").expect("a"),
            s.object_index("smoke-b").expect("b"),
        ];
        assert_eq!(
            offline_passability("smoke-a yes, smoke-b no", &o, &s),
            vec![Some(Answer::Passable), Some(Answer::Blocked)]
        );
    }
}
