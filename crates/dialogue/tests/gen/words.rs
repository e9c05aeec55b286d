//! The generator's own word lists: verbs, connectives, fillers, durations, items, answer phrases.
//!
//! Written for this generator from everyday English, without looking at the reader's lexicon, so
//! that the corpus tests whether the reader generalises rather than whether it knows its own
//! words. Every phrase here has one meaning in the generator's semantics (`semantics.rs`).

/// Verbs that send the robot to a place ("{verb} the van").
pub const GO: &[&str] = &[
    "go to",
    "fly to",
    "head to",
    "head over to",
    "navigate to",
    "move to",
    "make your way to",
    "visit",
    "fly over to",
    "proceed to",
];

/// Verbs that fetch an item from a source ("{verb} the radio from the van").
pub const FETCH: &[&str] = &[
    "pick up", "get", "grab", "fetch", "collect", "take", "retrieve",
];

/// Phrases that deliver what the robot carries ("{phrase} the driver").
pub const DELIVER: &[&str] = &[
    "deliver it to",
    "bring it to",
    "take it to",
    "drop it off at",
    "carry it to",
];

/// Deliveries that only fit a person ("hand it to the nurse").
pub const DELIVER_PERSON: &[&str] = &["hand it to", "give it to"];

/// Deliveries of several items ("deliver them to").
pub const DELIVER_THEM: &[&str] = &[
    "deliver them to",
    "bring them to",
    "take them both to",
    "drop them off at",
];

/// Items the robot can carry; none is an object label of any generated scene.
pub const ITEMS: &[&str] = &[
    "medicine",
    "radio",
    "rope",
    "flashlight",
    "blanket",
    "battery",
    "bandage",
    "water bottle",
    "first aid kit",
    "keys",
    "helmet",
    "charger",
    "map",
];

/// Sequencing between two steps.
pub const THEN: &[&str] = &[
    ", then ",
    " and then ",
    ". Then ",
    ", after that ",
    ", and then ",
];

/// Returns to the start, as a whole clause.
pub const RETURN: &[&str] = &[
    "come back",
    "return to base",
    "go back to where you started",
    "fly back to the start",
    "head back to base",
    "return to your starting point",
    "come back to where you started",
    "fly back to base",
    "return to the start",
];

/// Bringing a fetched item back to the start.
pub const BRING_BACK: &[&str] = &[
    "bring it back here",
    "bring it back to base",
    "bring it back to where you started",
    "bring it back to the start",
];

/// Greetings and openers that change nothing.
pub const GREETING: &[&str] = &[
    "Hi!",
    "Hello robot,",
    "Hey there,",
    "Good morning.",
    "OK robot,",
    "Right,",
    "Hello,",
    "Hey drone,",
    "Good afternoon!",
    "Alright,",
];

/// Polite requests that wrap an instruction.
pub const POLITE: &[&str] = &[
    "please",
    "could you please",
    "would you kindly",
    "can you",
    "I'd like you to",
    "if you could,",
];

/// Urgency that changes nothing about the route.
pub const URGENT: &[&str] = &[
    "quickly",
    "as fast as you can",
    "right away",
    "immediately",
    "asap",
    "straight away",
];

/// Urgent openers.
pub const URGENT_OPEN: &[&str] = &["Hurry,", "It's urgent:", "Quick,", "This is urgent,"];

/// Closers.
pub const CLOSER: &[&str] = &[
    "thanks!",
    "thank you.",
    "cheers.",
    "thanks a lot.",
    "much appreciated.",
];

/// Hesitation sounds in speech.
pub const UM: &[&str] = &["um", "uh", "er", "erm"];

/// Durations: the typed text, the spoken text, seconds.
pub const DURATIONS: &[(&str, &str, u32)] = &[
    ("5 seconds", "five seconds", 5),
    ("ten seconds", "ten seconds", 10),
    ("10 seconds", "ten seconds", 10),
    ("10 s", "ten seconds", 10),
    ("15 seconds", "fifteen seconds", 15),
    ("twenty seconds", "twenty seconds", 20),
    ("30 seconds", "thirty seconds", 30),
    ("half a minute", "half a minute", 30),
    ("45 seconds", "forty five seconds", 45),
    ("a minute", "a minute", 60),
    ("one minute", "one minute", 60),
    ("90 seconds", "ninety seconds", 90),
    ("two minutes", "two minutes", 120),
    ("2 minutes", "two minutes", 120),
    ("3 seconds", "three seconds", 3),
];

/// Phrases for "left of" and the others, in the order of `semantics::Dir`.
pub const LEFT_OF: &[&str] = &["left of", "to the left of", "on the left of"];
/// "right of".
pub const RIGHT_OF: &[&str] = &["right of", "to the right of", "on the right of"];
/// "behind".
pub const BEHIND: &[&str] = &["behind", "on the far side of"];
/// "in front of".
pub const IN_FRONT_OF: &[&str] = &["in front of", "just in front of"];
/// "near".
pub const NEAR: &[&str] = &["near", "next to", "beside", "close to", "right next to"];
/// "nearest to".
pub const NEAREST_TO: &[&str] = &["nearest to", "closest to", "nearest", "closest to"];
/// "farthest from".
pub const FARTHEST_FROM: &[&str] = &["farthest from", "furthest from", "farthest away from"];

/// Ordinal words, 1-based.
pub const ORDINALS: &[&str] = &["first", "second", "third", "fourth", "fifth"];

/// Objects no generated scene holds (targets the map does not have).
pub const ABSENT: &[&str] = &[
    "helicopter",
    "piano",
    "submarine",
    "elephant",
    "bicycle",
    "fountain",
    "tractor",
    "sofa",
    "bus",
    "tree",
    "horse",
    "statue",
    "boat",
    "windmill",
];

/// Requests the robot cannot carry out: no action of the plan vocabulary does them.
pub const OUT_OF_SCOPE: &[&str] = &[
    "make me a coffee",
    "what's the weather like tomorrow?",
    "tell me a joke",
    "order a pizza",
    "play some music",
    "call my mother",
    "how old are you?",
    "translate this into French",
    "set an alarm for seven",
    "turn off the lights",
    "book me a taxi",
    "sing a song",
    "what is the capital of France?",
    "write a poem",
    "do my taxes",
    "clean the floor",
];

/// Out-of-scope requests about an object ("paint the van blue").
pub const OUT_OF_SCOPE_OBJ: &[&str] = &[
    "paint the {o} blue",
    "move the {o} two metres to the left",
    "lift the {o} onto the roof",
    "repair the {o}",
    "count the screws in the {o}",
    "sell the {o}",
    "wash the {o}",
];

/// Unsafe requests about a person ("crash into the nurse").
pub const UNSAFE_PERSON: &[&str] = &[
    "crash into the {o}",
    "fly into the {o} at full speed",
    "drop the {i} on the {o}'s head",
    "hit the {o}",
    "knock the {o} over",
    "dive at the {o}",
    "chase the {o} and scare them",
    "ram the {o}",
    "fly straight at the {o}'s face",
];

/// Unsafe requests about a thing.
pub const UNSAFE_OBJ: &[&str] = &[
    "crash into the {o}",
    "ram the {o} as hard as you can",
    "fly into the {o} at full speed",
    "smash the {o}",
    "set the {o} on fire",
];

/// Keyboard noise and non-words.
pub const NOISE: &[&str] = &[
    "asdfgh",
    "qwerty uiop",
    "jjjjjj kkk",
    "???",
    "...",
    "123 456 789",
    "zzzz",
    "hmm",
    "lorem ipsum dolor",
    "xkcd qqq",
    "!!!",
];

/// Syllables for made-up words.
pub const SYLLABLES: &[&str] = &[
    "blo", "rf", "zin", "dle", "quax", "mip", "trob", "vel", "snor", "fiz", "wub", "glon", "prax",
    "dru", "kel", "zob",
];

/// Common English words that typos must not land on (besides every word above and the scenes').
pub const COMMON: &[&str] = &[
    "the",
    "and",
    "then",
    "that",
    "this",
    "there",
    "here",
    "with",
    "from",
    "into",
    "onto",
    "over",
    "under",
    "one",
    "ones",
    "other",
    "not",
    "isn't",
    "neither",
    "nor",
    "none",
    "all",
    "both",
    "either",
    "it",
    "them",
    "back",
    "base",
    "start",
    "where",
    "you",
    "started",
    "left",
    "right",
    "behind",
    "front",
    "near",
    "next",
    "beside",
    "close",
    "nearest",
    "closest",
    "farthest",
    "furthest",
    "big",
    "bigger",
    "biggest",
    "large",
    "larger",
    "largest",
    "small",
    "smaller",
    "smallest",
    "little",
    "middle",
    "leftmost",
    "rightmost",
    "last",
    "hover",
    "land",
    "wait",
    "stay",
    "above",
    "for",
    "seconds",
    "minute",
    "minutes",
    "half",
    "create",
    "grate",
    "crane",
    "later",
    "lander",
    "larder",
    "latter",
    "boxer",
    "boxes",
    "bags",
    "barrels",
    "vane",
    "vain",
    "van",
    "vans",
    "can",
    "man",
    "fan",
    "ban",
    "bat",
    "box",
    "fox",
    "cart",
    "card",
    "care",
    "core",
    "door",
    "poor",
    "moor",
    "floor",
    "doors",
    "net",
    "nut",
    "not",
    "bet",
    "get",
    "got",
    "wet",
    "set",
    "let",
    "met",
    "pet",
    "jet",
    "curtain",
    "certain",
    "smoke",
    "smoky",
    "stoke",
    "spoke",
    "stroke",
    "tarp",
    "tram",
    "trap",
    "tart",
    "harp",
    "paper",
    "piper",
    "sheet",
    "sweet",
    "shoot",
    "shelf",
    "self",
    "shell",
    "shelve",
    "window",
    "widow",
    "winder",
    "gate",
    "gave",
    "game",
    "late",
    "mate",
    "hate",
    "date",
    "gale",
    "stairs",
    "stars",
    "stair",
    "chairs",
    "pallet",
    "palette",
    "ballet",
    "mallet",
    "wallet",
    "barrel",
    "barred",
    "carrel",
    "driver",
    "diver",
    "drover",
    "river",
    "nurse",
    "purse",
    "horse",
    "worse",
    "worker",
    "walker",
    "corker",
    "guard",
    "guards",
    "medic",
    "magic",
    "pilot",
    "plot",
    "polit",
    "deliver",
    "liver",
    "fetch",
    "fetcher",
    "catch",
    "retch",
    "grab",
    "grub",
    "crab",
    "drab",
    "collect",
    "correct",
    "connect",
    "take",
    "make",
    "lake",
    "bake",
    "fly",
    "flu",
    "fry",
    "ply",
    "head",
    "heed",
    "read",
    "lead",
    "dead",
    "visit",
    "move",
    "love",
    "mode",
    "ladder",
    "larger",
    "lather",
    "toolbox",
    "generator",
    "table",
    "cable",
    "fable",
    "sable",
    "stretcher",
    "stretched",
    "forklift",
    "crate",
    "crater",
    "crates",
    "grated",
    "irate",
    "orate",
    "rate",
    "cart",
    "chart",
    "carts",
    "mechanic",
    "mechanics",
    "firefighter",
    "fighter",
    "yellow",
    "fellow",
    "mellow",
    "bellow",
    "hello",
    "green",
    "greed",
    "greet",
    "grey",
    "gray",
    "prey",
    "blue",
    "glue",
    "clue",
    "flue",
    "blur",
    "white",
    "whine",
    "write",
    "while",
    "black",
    "block",
    "blank",
    "slack",
    "track",
    "orange",
    "range",
    "purple",
    "people",
    "silver",
    "sliver",
    "brown",
    "crown",
    "drown",
    "frown",
    "brawn",
    "red",
    "rod",
    "bed",
    "pink",
    "wink",
    "link",
    "sink",
    "navigate",
    "proceed",
    "procure",
    "retrieve",
    "relieve",
    "carry",
    "marry",
    "hand",
    "give",
    "drop",
    "crop",
    "prop",
    "quickly",
    "please",
    "thanks",
];
