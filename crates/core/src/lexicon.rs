//! The one lexicon: the words coplan knows for object kinds, colours and answers.
//!
//! Every front end reads people's words against the same lists: the dialogue's instruction and
//! answer readers, the terminal prompt, the speech recogniser's vocabulary, perception's
//! detector labels and `map query`. Keeping them in one place is what makes "debris" mean rubble
//! in the planner *and* in the map, and "gray" the same colour as "grey" everywhere.
//!
//! Labels are lower-case canonical names ("box", "person", …) with their synonyms. A detector
//! phrase of several words ("cardboard box", "fishing net", "injured person") keeps its words,
//! and its *head noun* (the last word that names a known kind) gives the kind for rules such as
//! the passable prior. Answer words are split by strength: [`AFFIRMATIVE`] words are a clear
//! yes; [`NEGATIVE`] words a clear no; [`UNKNOWN_PHRASES`] say the speaker cannot judge.

use crate::scene::{Object, Scene};

/// One kind of object: its canonical label, the words that name it, and what the planner and
/// perception assume about it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kind {
    /// The canonical label (lower case).
    pub label: &'static str,
    /// Words that name it (the label first), singular and plural.
    pub words: &'static [&'static str],
    /// Whether an item can be kept in it ("get the medicine" with no place: a container).
    pub container: bool,
    /// Perception's prior that the robot can pass through it, for a detection with this head
    /// noun (0 = certain obstacle).
    pub passable_prior: f64,
}

/// Every kind coplan knows, by canonical label.
pub const KINDS: &[Kind] = &[
    Kind {
        label: "box",
        words: &[
            "box",
            "boxes",
            "crate",
            "crates",
            "package",
            "packages",
            "carton",
            "cartons",
            "container",
            "containers",
            "case",
            "chest",
            "bin",
        ],
        container: true,
        passable_prior: 0.0,
    },
    Kind {
        label: "person",
        words: &[
            "person",
            "persons",
            "people",
            "human",
            "humans",
            "man",
            "woman",
            "casualty",
            "victim",
            "patient",
            "survivor",
            "mannequin",
            "dummy",
            "injured",
            "someone",
        ],
        container: false,
        passable_prior: 0.0,
    },
    Kind {
        label: "net",
        words: &["net", "nets", "netting", "mesh"],
        container: false,
        passable_prior: 0.5,
    },
    Kind {
        label: "smoke",
        words: &["smoke", "fog", "haze", "mist"],
        container: false,
        passable_prior: 0.7,
    },
    Kind {
        label: "fire",
        words: &["fire", "fires", "flames", "flame", "blaze"],
        container: false,
        passable_prior: 0.1,
    },
    Kind {
        label: "door",
        words: &["door", "doors", "doorway", "doorways", "exit", "entrance"],
        container: false,
        passable_prior: 0.0,
    },
    Kind {
        label: "wall",
        words: &["wall", "walls"],
        container: false,
        passable_prior: 0.0,
    },
    Kind {
        label: "rubble",
        words: &["rubble", "debris"],
        container: false,
        passable_prior: 0.0,
    },
    Kind {
        label: "table",
        words: &["table", "tables", "desk", "desks"],
        container: true,
        passable_prior: 0.0,
    },
    Kind {
        label: "shelf",
        words: &["shelf", "shelves", "rack", "racks"],
        container: true,
        passable_prior: 0.0,
    },
    Kind {
        label: "bag",
        words: &["bag", "bags", "backpack", "sack"],
        container: true,
        passable_prior: 0.0,
    },
    Kind {
        label: "curtain",
        words: &["curtain", "curtains", "tarp", "sheet"],
        container: false,
        passable_prior: 0.6,
    },
];

/// Colour names with a representative RGB (0–255), canonical spelling first: what perception
/// names a colour and what the dialogue matches a spoken colour against.
pub const COLOURS: &[(&str, [f64; 3])] = &[
    ("black", [20.0, 20.0, 20.0]),
    ("white", [240.0, 240.0, 240.0]),
    ("grey", [128.0, 128.0, 128.0]),
    ("red", [200.0, 30.0, 30.0]),
    ("green", [30.0, 160.0, 60.0]),
    ("blue", [30.0, 60.0, 200.0]),
    ("yellow", [230.0, 210.0, 40.0]),
    ("orange", [240.0, 130.0, 30.0]),
    ("brown", [120.0, 80.0, 40.0]),
    ("purple", [120.0, 50.0, 160.0]),
    ("pink", [230.0, 120.0, 170.0]),
    ("silver", [192.0, 192.0, 192.0]),
    ("gold", [212.0, 175.0, 55.0]),
];

/// Other spellings of colour names.
const COLOUR_ALIASES: &[(&str, &str)] =
    &[("gray", "grey"), ("golden", "gold"), ("violet", "purple")];

/// Words that are, alone, a clear yes.
pub const AFFIRMATIVE: &[&str] = &[
    "yes",
    "yeah",
    "yep",
    "yup",
    "yea",
    "y",
    "sure",
    "ok",
    "okay",
    "affirmative",
    "correct",
    "true",
    "absolutely",
    "definitely",
    "certainly",
    "indeed",
    "passable",
];

/// Words that are, alone, a clear no.
pub const NEGATIVE: &[&str] = &[
    "no",
    "nope",
    "nah",
    "n",
    "negative",
    "false",
    "never",
    "blocked",
    "impassable",
    "unsafe",
    "dangerous",
    "incorrect",
    "wrong",
    "no-go",
    "nogo",
];

/// Words that lean yes inside a longer answer ("you can go through"), beyond [`AFFIRMATIVE`].
pub const YES_CUES: &[&str] = &["fine", "can", "through", "clear", "safe", "go"];

/// Words that lean no inside a longer answer ("not the net"), beyond [`NEGATIVE`].
pub const NO_CUES: &[&str] = &[
    "not", "can't", "cannot", "cant", "don't", "dont", "avoid", "neither", "none", "nor",
];

/// Words that may stand around a yes in a *plain* affirmative ("yes, you can fly through it",
/// "that's fine", "yes, all of them"): an answer made only of these, a yes word and the asked
/// objects' own words is rule (a) of the answer rule; any other word makes it something to read
/// back.
pub const PLAIN_FRAME: &[&str] = &[
    "you",
    "can",
    "may",
    "fly",
    "go",
    "pass",
    "through",
    "it",
    "it's",
    "its",
    "that",
    "that's",
    "this",
    "them",
    "they",
    "they're",
    "are",
    "is",
    "both",
    "all",
    "of",
    "the",
    "to",
    "and",
    "ahead",
    "fine",
    "safe",
    "clear",
    "please",
    "sure",
    "course",
    "right",
    "alright",
    "feel",
    "free",
    "do",
    "way",
    "ok",
    "okay",
    "passable",
    "one",
    "ones",
    "those",
    "these",
    "exactly",
    "confirmed",
    "confirm",
    "correct",
    "absolutely",
    "definitely",
    "certainly",
    "indeed",
];

/// Phrases in a plain affirmative that hold a negative word but mean yes.
pub const PLAIN_YES_IDIOMS: &[&str] = &[
    "no problem",
    "not a problem",
    "no worries",
    "of course",
    "go for it",
];

/// Words that make a yes conditional ("provided you stay low", "as long as", "if you …"): the
/// answer is read back, never taken as a plain yes.
pub const CONDITIONS: &[&str] = &[
    "if",
    "unless",
    "provided",
    "providing",
    "assuming",
    "long",
    "when",
    "once",
    "until",
    "careful",
    "carefully",
    "slowly",
    "slow",
    "low",
    "high",
    "only",
    "but",
    "except",
    "keep",
    "stay",
    "watch",
    "mind",
];

/// States that make an object impassable without a "no" ("it's bolted", "there's broken glass
/// past it"): an indirect negative, read as blocked. A state word right after a negation ("no
/// flames", "nothing solid") is not one.
pub const BLOCKING_STATES: &[&str] = &[
    "locked",
    "bolted",
    "chained",
    "shut",
    "closed",
    "sealed",
    "nailed",
    "welded",
    "boarded",
    "barred",
    "padlocked",
    "jammed",
    "stuck",
    "solid",
    "cracked",
    "broken",
    "glass",
    "wall",
    "walls",
    "steel",
    "metal",
    "concrete",
    "brick",
    "bricks",
    "beams",
    "beam",
    "wires",
    "wire",
    "cables",
    "tangled",
    "tangle",
    "sharp",
    "spikes",
    "nails",
    "hot",
    "burning",
    "flames",
    "live",
    "electrified",
    "collapsed",
    "rubble",
    "debris",
    "heavy",
    "tied",
    "anchored",
    "screwed",
    "secured",
    "obstructed",
    "stacked",
    "stack",
    "barbed",
    "razor",
    "shards",
    "toxic",
    "fumes",
    "rigid",
    "reinforced",
    "fastened",
    "attached",
    "fixed",
    "mounted",
    "glued",
    "tethered",
    "taut",
    "stretched",
    "dense",
    "thick",
    "full",
    "packed",
    "machinery",
    "drop",
    "hole",
    "pit",
];

/// States that suggest an object can be passed without saying yes ("that's just a paper
/// screen", "it's hanging loose"): an indirect yes, read back.
pub const SOFT_STATES: &[&str] = &[
    "just",
    "only",
    "loose",
    "thin",
    "soft",
    "paper",
    "plastic",
    "cloth",
    "fabric",
    "open",
    "torn",
    "light",
    "hanging",
    "flimsy",
    "empty",
    "push",
    "harmless",
    "hollow",
    "nothing",
    "sheer",
    "ripped",
    "gap",
    "wide",
    "bit",
    "see-through",
    "vapour",
    "vapor",
    "mist",
    "aside",
    "parts",
    "flaps",
    "flap",
    "swings",
    "sways",
    "gives",
    "yields",
    "nobody",
    "nobody's",
    // Materials and states that give way or thin out ("it's only canvas", "the steam is
    // thinning out", "they'll part").
    "canvas",
    "cardboard",
    "foam",
    "tissue",
    "silk",
    "lightweight",
    "flexible",
    "floppy",
    "slack",
    "movable",
    "moveable",
    "unlocked",
    "ajar",
    "unlatched",
    "thinning",
    "clearing",
    "fading",
    "lifting",
    "dissipating",
    "drifting",
    "dangling",
    "draped",
    "strings",
    "ribbons",
    "streamers",
    "part",
    "give",
    "sway",
    "swing",
    "bend",
    "bends",
    "yield",
];

/// Phrases that say the speaker cannot judge.
pub const UNKNOWN_PHRASES: &[&str] = &[
    "don't know",
    "dont know",
    "do not know",
    "not sure",
    "no idea",
    "dunno",
    "unsure",
    "can't tell",
    "cannot tell",
    "can't say",
    "cannot say",
    "no clue",
    "unknown",
    "not certain",
    "uncertain",
    "beats me",
    "who knows",
];

/// Phrases that say any candidate will do.
pub const ANY_PHRASES: &[&str] = &[
    "any",
    "either",
    "whichever",
    "doesn't matter",
    "does not matter",
    "don't care",
    "dont care",
    "any of them",
    "anything",
    "any one",
    "you choose",
    "your choice",
    "up to you",
];

/// Ordinal words and the option index they name.
pub const ORDINALS: &[(&str, usize)] = &[
    ("first", 0),
    ("1st", 0),
    ("second", 1),
    ("2nd", 1),
    ("third", 2),
    ("3rd", 2),
    ("fourth", 3),
    ("4th", 3),
    ("fifth", 4),
    ("5th", 4),
];

/// Small words an answer may use, for a speech recogniser's vocabulary (with the words above
/// and the scene's).
const ANSWER_FILLERS: &[&str] = &[
    "the", "a", "an", "it", "it's", "is", "one", "neither", "both", "all", "none", "only", "of",
    "them", "i", "you", "can", "can't", "fly", "through", "pass", "and", "but", "not", "left",
    "right", "big", "small", "last", "nearest", "closest", "farthest", "around", "go", "wait",
    "think", "maybe", "problem", "clear", "safe", "box", "that", "this",
];

/// Lower-cases and splits into words, keeping apostrophes and hyphens inside words (so
/// "don't" and "black-box" stay one word); punctuation, "?" included, separates words.
pub fn words(text: &str) -> Vec<String> {
    text.to_lowercase()
        .replace(['’', '‘'], "'")
        .split(|c: char| !(c.is_alphanumeric() || c == '\'' || c == '-'))
        .map(|w| w.trim_matches('\''))
        .filter(|w| !w.is_empty())
        .map(str::to_string)
        .collect()
}

/// Words for animals: with a person, a living being the robot never lands on.
pub const ANIMALS: &[&str] = &[
    "animal", "animals", "dog", "dogs", "puppy", "cat", "cats", "kitten", "cow", "cows", "calf",
    "horse", "horses", "pony", "sheep", "lamb", "goat", "goats", "pig", "pigs", "chicken",
    "chickens", "hen", "hens", "duck", "ducks", "bird", "birds", "deer", "pet", "donkey", "pigeon",
    "pigeons", "seagull", "gull", "crow", "parrot", "owl", "rabbit", "mouse", "rat", "fox",
    "squirrel",
];

/// Words for people by their role or age, which the `person` kind does not hold (a label
/// "nurse" keeps its own default height and grounding): with [`ANIMALS`], what the robot never
/// lands on.
pub const ROLES: &[&str] = &[
    "nurse",
    "doctor",
    "medic",
    "toddler",
    "infant",
    "intern",
    "trainee",
    "agent",
    "conductor",
    "gardener",
    "botanist",
    "scientist",
    "researcher",
    "guest",
    "patron",
    "pedestrian",
    "paramedic",
    "surgeon",
    "chef",
    "cook",
    "waiter",
    "waitress",
    "guard",
    "worker",
    "workers",
    "farmer",
    "engineer",
    "foreman",
    "librarian",
    "student",
    "teacher",
    "firefighter",
    "fireman",
    "mechanic",
    "driver",
    "attendant",
    "veterinarian",
    "vet",
    "officer",
    "policeman",
    "policewoman",
    "pilot",
    "operator",
    "technician",
    "child",
    "children",
    "kid",
    "kids",
    "boy",
    "girl",
    "baby",
    "visitor",
    "staff",
    "employee",
    "cleaner",
    "janitor",
    "manager",
    "clerk",
    "cashier",
    "customer",
    "shopper",
    "passenger",
    "soldier",
    "rescuer",
    "responder",
    "volunteer",
    "builder",
    "electrician",
    "plumber",
    "painter",
    "labourer",
    "laborer",
    "inspector",
    "supervisor",
    "courier",
    "porter",
    "resident",
    "tenant",
    "owner",
    "friend",
    "colleague",
    "coworker",
    "lady",
    "gentleman",
    "guy",
    "men",
    "women",
    "crew",
    "athlete",
    "player",
    "referee",
    "coach",
];

/// Whether an object's label names a living being by its head noun (the last word: "police
/// officer", "injured person", but not "guard rail" or "pet carrier"): a person of any role
/// (the `person` kind, or a word of [`ROLES`]) or an animal ([`ANIMALS`]).
pub fn is_living(label: &str) -> bool {
    // The head noun: the last word that is not a number ("nurse 2" is a nurse).
    let ws = words(label);
    let Some(w) = ws
        .iter()
        .rev()
        .find(|w| w.chars().any(|c| c.is_alphabetic()))
    else {
        return false;
    };
    // A plural is its singular ("puppies", "nurses").
    let singular = w
        .strip_suffix("ies")
        .map(|s| format!("{s}y"))
        .or_else(|| w.strip_suffix('s').map(str::to_string));
    [Some(w.clone()), singular].iter().flatten().any(|w| {
        ANIMALS.contains(&w.as_str())
            || ROLES.contains(&w.as_str())
            || kind_of_word(w).is_some_and(|k| k.label == "person")
    })
}

/// The kind a single word names, if it is a known label or synonym (lower case).
pub fn kind_of_word(word: &str) -> Option<&'static Kind> {
    let w = word.to_lowercase();
    KINDS.iter().find(|k| k.words.contains(&w.as_str()))
}

/// The canonical label a single word names.
pub fn canonical_label(word: &str) -> Option<&'static str> {
    kind_of_word(word).map(|k| k.label)
}

/// The head noun of a label phrase: the last word that names a known kind ("cardboard box" →
/// box, "fishing net" → net, "injured person" → person), else `None`.
pub fn head_kind(phrase: &str) -> Option<&'static Kind> {
    words(phrase).iter().rev().find_map(|w| kind_of_word(w))
}

/// The canonical label of a label phrase: its head noun's kind, else the phrase itself,
/// lower-cased, with its words joined by single spaces.
pub fn canonical_phrase(phrase: &str) -> String {
    match head_kind(phrase) {
        Some(k) => k.label.to_string(),
        None => words(phrase).join(" "),
    }
}

/// The canonical label of a scene object.
pub fn object_label(o: &Object) -> String {
    canonical_phrase(&o.label)
}

/// The canonical spelling of a colour word ("gray" → "grey"), if it is one.
pub fn canonical_colour(word: &str) -> Option<&'static str> {
    let w = word.to_lowercase();
    if let Some((c, _)) = COLOURS.iter().find(|(c, _)| *c == w) {
        return Some(c);
    }
    COLOUR_ALIASES
        .iter()
        .find(|(a, _)| *a == w)
        .map(|(_, c)| *c)
}

/// Whether two colour words name the same colour.
pub fn same_colour(a: &str, b: &str) -> bool {
    match (canonical_colour(a), canonical_colour(b)) {
        (Some(x), Some(y)) => x == y,
        _ => a.eq_ignore_ascii_case(b),
    }
}

/// The nearest colour name to an RGB mean (0–255).
pub fn nearest_colour(rgb: [f64; 3]) -> &'static str {
    COLOURS
        .iter()
        .min_by(|a, b| {
            let d = |c: &[f64; 3]| (0..3).map(|i| (c[i] - rgb[i]).powi(2)).sum::<f64>();
            d(&a.1).total_cmp(&d(&b.1))
        })
        .map_or("grey", |c| c.0)
}

/// How alike two label phrases are, in [0, 1]: 1 for the same words, 1 when their head nouns
/// name the same kind (synonyms included: "box" and "crate", "cardboard box" and "box"), 0 when
/// they name different kinds, else the Jaccard index of their words ("red cup" and "cup": 0.5).
pub fn label_similarity(a: &str, b: &str) -> f64 {
    let (wa, wb) = (words(a), words(b));
    if wa.is_empty() || wb.is_empty() {
        return 0.0;
    }
    if wa == wb {
        return 1.0;
    }
    if let (Some(x), Some(y)) = (head_kind(a), head_kind(b)) {
        return if x.label == y.label { 1.0 } else { 0.0 };
    }
    let inter = wa.iter().filter(|w| wb.contains(w)).count();
    inter as f64 / (wa.len() + wb.len() - inter) as f64
}

/// Whether `phrase` (lower case, words separated by single spaces) contains `sub` as whole
/// words.
pub fn has_phrase(phrase: &str, sub: &str) -> bool {
    format!(" {phrase} ").contains(&format!(" {sub} "))
}

/// A one-word (or one-phrase) answer about one object, read strictly, as the terminal prompt
/// `[y/n/?]` reads it: `Some(Some(true))` yes, `Some(Some(false))` no, `Some(None)` "don't
/// know", `None` not understood.
pub fn strict_answer(line: &str) -> Option<Option<bool>> {
    let t = line.trim().to_lowercase();
    if t == "?" {
        return Some(None);
    }
    let ws = words(&t);
    match ws.as_slice() {
        [w] if AFFIRMATIVE.contains(&w.as_str()) => Some(Some(true)),
        [w] if NEGATIVE.contains(&w.as_str()) => Some(Some(false)),
        _ if !ws.is_empty() && UNKNOWN_PHRASES.contains(&ws.join(" ").trim_start_matches("i ")) => {
            Some(None)
        }
        _ => None,
    }
}

/// Whether the words say the speaker cannot judge.
pub fn says_unknown(ws: &[String]) -> bool {
    let t = ws.join(" ");
    UNKNOWN_PHRASES.iter().any(|p| has_phrase(&t, p))
}

/// The words a speech recogniser should expect for answers about `scene`: the answer words, and
/// every object's label words, colour and id parts; sorted, without duplicates.
/// What an answer to one question may say, in parts a recogniser's grammar can be built from:
/// the objects' colours, nouns (label words) and id words, the ordinals, yes and no words,
/// and the phrases for "don't know" and "any".
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ExpectedAnswer {
    /// Colour words of the objects asked about.
    pub colours: Vec<String>,
    /// Label words of those objects ("box", "fishing", "net").
    pub nouns: Vec<String>,
    /// Their ids as words ("black box" for "black-box").
    pub names: Vec<String>,
    /// Ordinal words ("first", …).
    pub ordinals: Vec<String>,
    /// Relative words ("left", "nearest", "big", …).
    pub relative: Vec<String>,
    /// Yes words.
    pub yes: Vec<String>,
    /// No words.
    pub no: Vec<String>,
    /// Multi-word phrases: "don't know", "any of them", ….
    pub phrases: Vec<String>,
}

/// The parts of an answer about the objects `ids` (one open question's), sorted, deduplicated.
pub fn expected_answer(scene: &Scene, ids: &[&str]) -> ExpectedAnswer {
    let mut e = ExpectedAnswer::default();
    for o in scene
        .objects
        .iter()
        .filter(|o| ids.contains(&o.id.as_str()))
    {
        e.nouns.extend(words(&o.label));
        e.names.push(
            o.id.split(['-', '_'])
                .filter(|w| !w.is_empty())
                .map(str::to_lowercase)
                .collect::<Vec<_>>()
                .join(" "),
        );
        e.colours.extend(o.color.iter().map(|c| c.to_lowercase()));
    }
    e.ordinals = ORDINALS
        .iter()
        .map(|(w, _)| w.to_string())
        .chain(["last".to_string()])
        .collect();
    e.relative = [
        "left", "right", "big", "small", "nearest", "closest", "farthest",
    ]
    .iter()
    .map(|w| w.to_string())
    .collect();
    e.yes = AFFIRMATIVE.iter().map(|w| w.to_string()).collect();
    e.no = NEGATIVE.iter().map(|w| w.to_string()).collect();
    e.phrases = UNKNOWN_PHRASES
        .iter()
        .chain(ANY_PHRASES)
        .map(|p| words(p).join(" "))
        .collect();
    for v in [
        &mut e.colours,
        &mut e.nouns,
        &mut e.names,
        &mut e.ordinals,
        &mut e.relative,
        &mut e.yes,
        &mut e.no,
        &mut e.phrases,
    ] {
        v.retain(|w| !w.is_empty() && w.chars().any(char::is_alphabetic));
        v.sort();
        v.dedup();
    }
    e
}

/// The words a speech recogniser should expect for answers about `scene`: the answer words, and
/// every object's label words, colour and id parts; sorted, without duplicates (the word loop
/// the recogniser falls back to when a question's own grammar hears nothing).
pub fn recogniser_vocabulary(scene: &Scene) -> Vec<String> {
    let mut v: Vec<String> = AFFIRMATIVE
        .iter()
        .chain(NEGATIVE)
        .chain(YES_CUES)
        .chain(NO_CUES)
        .chain(ANSWER_FILLERS)
        .map(|w| w.to_string())
        .collect();
    for p in UNKNOWN_PHRASES.iter().chain(ANY_PHRASES) {
        v.extend(words(p));
    }
    v.extend(ORDINALS.iter().map(|(w, _)| w.to_string()));
    for o in &scene.objects {
        v.extend(words(&o.label));
        v.extend(o.id.split(['-', '_']).map(str::to_lowercase));
        v.extend(o.color.iter().map(|c| c.to_lowercase()));
    }
    v.retain(|w| !w.is_empty() && w.chars().any(char::is_alphabetic));
    v.sort();
    v.dedup();
    v
}

#[cfg(test)]
mod tests {

    #[test]
    fn living_beings_by_their_head_noun() {
        for l in [
            "dog",
            "injured person",
            "police officer",
            "nurse",
            "black cat",
            "worker",
        ] {
            assert!(is_living(l), "{l}");
        }
        for l in [
            "guard rail",
            "pet carrier",
            "worker's toolbox",
            "dog kennel",
            "box",
            "crew van",
        ] {
            assert!(!is_living(l), "{l}");
        }
    }

    use super::*;

    #[test]
    fn an_expected_answer_covers_only_the_objects_asked_about() {
        let scene = Scene::from_json(
            r#"{"arena": {"min": [0, 0], "max": [10, 6]}, "resolution": 0.1,
                "robot": {"start": [0.5, 0.5], "radius": 0.25}, "safety_margin": 0.1,
                "objects": [
                  {"id": "black-box", "label": "box", "color": "black", "min": [1, 1], "max": [2, 2], "passable": 0},
                  {"id": "fishing-net", "label": "fishing net", "min": [3, 1], "max": [4, 2], "passable": 0.5},
                  {"id": "blue-box", "label": "box", "color": "blue", "min": [5, 1], "max": [6, 2], "passable": 0}]}"#,
        )
        .expect("scene");
        let e = expected_answer(&scene, &["black-box", "fishing-net"]);
        assert_eq!(e.colours, vec!["black"]);
        assert_eq!(e.nouns, vec!["box", "fishing", "net"]);
        assert_eq!(e.names, vec!["black box", "fishing net"]);
        assert!(e.yes.contains(&"yes".to_string()) && e.no.contains(&"no".to_string()));
        assert!(e.phrases.contains(&"don't know".to_string()));
        assert!(!e.colours.contains(&"blue".to_string()));
    }

    #[test]
    fn synonyms_share_a_kind() {
        assert_eq!(canonical_label("crate"), Some("box"));
        assert_eq!(canonical_label("Debris"), Some("rubble"));
        assert_eq!(label_similarity("box", "crate"), 1.0);
        assert_eq!(label_similarity("box", "net"), 0.0);
        assert_eq!(canonical_phrase("fishing net"), "net");
        assert_eq!(canonical_phrase("cardboard box"), "box");
        assert_eq!(canonical_phrase("injured person"), "person");
        assert_eq!(canonical_phrase("Traffic  Cone"), "traffic cone");
        assert_eq!(label_similarity("traffic cone", "cone"), 0.5);
    }

    #[test]
    fn colours_normalise() {
        assert_eq!(canonical_colour("gray"), Some("grey"));
        assert!(same_colour("Gray", "grey"));
        assert_eq!(canonical_colour("banana"), None);
        assert_eq!(nearest_colour([25.0, 55.0, 190.0]), "blue");
    }

    #[test]
    fn every_kind_and_colour_is_unique() {
        let mut seen = std::collections::BTreeSet::new();
        for k in KINDS {
            assert_eq!(k.words[0], k.label);
            for w in k.words {
                assert!(seen.insert(*w), "{w} names two kinds");
            }
        }
        for (c, _) in COLOURS {
            assert!(seen.insert(*c), "{c} is both a colour and a kind");
        }
        for w in AFFIRMATIVE {
            assert!(!NEGATIVE.contains(w), "{w} is both yes and no");
        }
    }

    #[test]
    fn words_keep_apostrophes_and_hyphens() {
        assert_eq!(words("Yes?"), vec!["yes"]);
        assert!(words("?").is_empty());
        assert_eq!(
            words("It’s the black-box."),
            vec!["it's", "the", "black-box"]
        );
        assert!(says_unknown(&words("I don't know")));
    }

    #[test]
    fn strict_answers() {
        assert_eq!(strict_answer(" Y "), Some(Some(true)));
        assert_eq!(strict_answer("no"), Some(Some(false)));
        assert_eq!(strict_answer("?"), Some(None));
        assert_eq!(strict_answer("I don't know"), Some(None));
        assert_eq!(strict_answer("maybe"), None);
        assert_eq!(strict_answer("yes no"), None);
    }
}
