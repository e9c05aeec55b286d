//! Discourse: what an operator says around the instruction, taken out before it is parsed.
//!
//! Fillers carry no step: greetings ("hi there", "good morning"), hesitations ("um", "uh"),
//! urgency ("right away", "as fast as you can", "it's urgent") and courtesy ("thanks", "if you
//! can"). Corrections replace what they correct: "X — no, Y", "X, scratch that, Y", "X, actually
//! Y", "X, I mean Y", "X, or rather Y". When Y opens with a verb it replaces X's whole clause
//! ("go to the van. Scratch that, go to the tower"); otherwise it replaces X's last noun phrase
//! ("fly to the red — no, the green crate"). The words of this module are never typo-corrected.

/// What an instruction becomes when its last words take it back ("…, never mind"): the
/// reader refuses it, and nothing is flown.
pub const TAKEN_BACK: &str = "§taken-back";

/// Phrases that carry no step, removed wherever they stand.
const FILLERS: &[&[&str]] = &[
    // Longer courtesy and urgency formulas first: the first phrase that matches is dropped.
    &["i", "would", "appreciate", "it", "if", "you", "could"],
    &["i", "would", "appreciate", "it", "if", "you", "would"],
    &["i", "would", "be", "grateful", "if", "you", "could"],
    &["i", "would", "be", "grateful", "if", "you", "would"],
    &["it", "would", "be", "great", "if", "you", "could"],
    &["it", "would", "be", "nice", "if", "you", "could"],
    &["could", "you", "be", "so", "kind", "as", "to"],
    &["would", "you", "be", "so", "kind", "as", "to"],
    &["would", "you", "be", "kind", "enough", "to"],
    &["be", "so", "kind", "as", "to"],
    &["be", "kind", "enough", "to"],
    &["do", "me", "a", "favour", "and"],
    &["do", "me", "a", "favor", "and"],
    &["be", "a", "dear", "and"],
    &["be", "a", "pal", "and"],
    &["please", "and", "thank", "you"],
    &["thank", "you", "very", "much"],
    &["thank", "you", "so", "much"],
    &["thank", "you", "kindly"],
    &["thanks", "very", "much"],
    &["thanks", "so", "much"],
    &["thanks", "a", "lot"],
    &["thanks", "a", "bunch"],
    &["thanks", "in", "advance"],
    &["many", "thanks"],
    &["much", "appreciated"],
    &["i", "appreciate", "it"],
    &["appreciate", "it"],
    &["that", "would", "be", "great"],
    &["that", "would", "be", "lovely"],
    &["that", "would", "be", "perfect"],
    &["that", "would", "be", "helpful"],
    &["that", "would", "help"],
    &["if", "you", "do", "not", "mind"],
    &["if", "you", "would", "not", "mind"],
    &["if", "you", "would"],
    &["if", "you", "please"],
    &["if", "that", "is", "ok"],
    &["if", "that", "is", "okay"],
    &["if", "that", "is", "alright"],
    &["if", "that", "is", "all", "right"],
    &["if", "it", "is", "not", "too", "much", "trouble"],
    &["when", "you", "get", "a", "chance"],
    &["when", "you", "get", "the", "chance"],
    &["when", "you", "have", "a", "moment"],
    &["when", "you", "have", "a", "second"],
    &["when", "you", "are", "ready"],
    &["whenever", "you", "are", "ready"],
    &["when", "you", "can"],
    &["in", "your", "own", "time"],
    &["at", "your", "convenience"],
    &["no", "need", "to", "rush"],
    &["no", "need", "to", "hurry"],
    &["there", "is", "no", "rush"],
    &["there", "is", "no", "hurry"],
    &["no", "hurry"],
    &["take", "your", "time"],
    &["we", "are", "in", "a", "hurry"],
    &["i", "am", "in", "a", "hurry"],
    &["we", "are", "in", "a", "rush"],
    &["we", "are", "short", "on", "time"],
    &["we", "do", "not", "have", "much", "time"],
    &["we", "have", "no", "time"],
    &["time", "is", "short"],
    &["time", "is", "running", "out"],
    &["every", "second", "counts"],
    &["it", "is", "important"],
    &["this", "is", "important"],
    &["top", "priority"],
    &["high", "priority"],
    &["real", "quick"],
    &["really", "quick"],
    &["real", "fast"],
    &["really", "fast"],
    &["right", "this", "minute"],
    &["right", "this", "second"],
    &["your", "next", "task", "is", "to"],
    &["your", "first", "task", "is", "to"],
    &["the", "next", "task", "is", "to"],
    &["next", "task"],
    &["new", "task"],
    &["next", "up"],
    &["here", "is", "what", "i", "need"],
    &["here", "is", "the", "plan"],
    &["first", "things", "first"],
    &["listen", "up"],
    &["go", "ahead", "and"],
    &["go", "on", "and"],
    &["come", "on"],
    &["hello", "again"],
    &["hi", "again"],
    &["hey", "again"],
    &["okay", "then"],
    &["ok", "then"],
    &["alright", "then"],
    &["all", "right", "then"],
    &["right", "then"],
    &["now", "then"],
    &["my", "friend"],
    &["buddy"],
    &["mate"],
    &["pal"],
    &["folks"],
    &["guys"],
    &["urgently"],
    &["hi", "there"],
    &["hello", "there"],
    &["hey", "there"],
    &["quick", "one"],
    &["quick", "favour"],
    &["quick", "favor"],
    &["one", "more", "thing"],
    &["next", "up"],
    &["listen", "up"],
    &["sorry", "to", "bother", "you"],
    &["sorry", "to", "trouble", "you"],
    &["sorry", "to", "interrupt"],
    &["i", "was", "wondering", "if", "you", "could"],
    &["i", "wonder", "if", "you", "could"],
    &["do", "you", "think", "you", "could"],
    &["would", "it", "be", "possible", "to"],
    &["is", "it", "possible", "to"],
    &["could", "i", "ask", "you", "to"],
    &["can", "i", "ask", "you", "to"],
    &["if", "you", "would", "be", "so", "kind"],
    &["when", "you", "have", "time"],
    &["thank", "you", "in", "advance"],
    &["as", "quick", "as", "possible"],
    &["i", "am", "in", "a", "hurry"],
    &["good", "morning"],
    &["morning"],
    &["afternoon"],
    &["evening"],
    &["good", "afternoon"],
    &["good", "evening"],
    &["hi"],
    &["hello"],
    &["hey"],
    &["greetings"],
    &["howdy"],
    &["ah"],
    &["oh"],
    &["right", "away"],
    &["right", "now"],
    &["as", "fast", "as", "you", "can"],
    &["as", "quickly", "as", "you", "can"],
    &["as", "quickly", "as", "possible"],
    &["as", "fast", "as", "possible"],
    &["as", "soon", "as", "possible"],
    &["as", "soon", "as", "you", "can"],
    &["on", "the", "double"],
    &["without", "delay"],
    &["it", "is", "urgent"],
    &["this", "is", "urgent"],
    &["it", "is", "an", "emergency"],
    &["this", "is", "an", "emergency"],
    &["hurry", "up"],
    &["hurry"],
    &["quick"],
    &["quickly"],
    &["immediately"],
    &["asap"],
    &["thank", "you"],
    &["thanks"],
    &["cheers"],
    &["if", "you", "can"],
    &["if", "you", "could"],
    &["if", "possible"],
    &["kindly"],
    &["excuse", "me"],
    &["pardon", "me"],
    &["well", ","],
    &["like", ","],
    &["look", ","],
    &["listen", ","],
    &["also", ","],
    &["yeah", ","],
    &["yes", ","],
    &["anyway"],
    &["anyways"],
    &["basically"],
    &["just"],
    &["also"],
    &["ta"],
    &["nothing", "else"],
    &["that", "is", "all"],
    &["that", "is", "it"],
    &["would", "you", "mind"],
    &["do", "you", "mind"],
    &["for", "me"],
    &["will", "you"],
    &["would", "you"],
    &["can", "you"],
    &["straight", "away"],
    &["instead"],
    &["okay", "so"],
    &["ok", "so"],
    &["alright", "so"],
    &["right", "so"],
    &["no", "rush"],
    &["at", "once"],
    &["pronto"],
    &["this", "instant"],
    &["with", "haste"],
    &["as", "quick", "as", "you", "can"],
    &["quick", "as", "you", "can"],
    &["time", "is", "critical"],
    &["no", "time", "to", "lose"],
    &["your", "task", "is", "to"],
    &["your", "job", "is", "to"],
    &["your", "mission", "is", "to"],
    &["the", "task", "is", "to"],
    &["we", "need", "you", "to"],
    &["let's"],
    &["let", "us"],
    &["listen"],
    &["hiya"],
    &["good", "day"],
    &["yo"],
];

/// Hesitations: a filler, or a self-repair when a new noun phrase follows one already begun
/// ("the smallest, er, the biggest crate").
const HESITATIONS: &[&str] = &[
    "um", "umm", "uh", "uhh", "er", "err", "erm", "ehm", "hmm", "hm", "mm", "uhm",
];

/// Verb phrases that stand for a plain verb ("make your way to" is "go to", "take a look at"
/// is "look at", "circle around X" is a hover over X, not a route around it).
const VERB_PHRASES: &[(&[&str], &[&str])] = &[
    (&["make", "your", "way"], &["go"]),
    (&["make", "a", "beeline", "for"], &["go", "to"]),
    (&["make", "a", "beeline", "to"], &["go", "to"]),
    (&["make", "a", "trip"], &["go"]),
    (&["take", "a", "look", "at"], &["look", "at"]),
    (&["take", "a", "quick", "look", "at"], &["look", "at"]),
    (&["have", "a", "look", "at"], &["look", "at"]),
    (&["have", "a", "quick", "look", "at"], &["look", "at"]),
    (&["pay", "a", "visit", "to"], &["visit"]),
    (&["get", "yourself", "over"], &["go"]),
    (&["get", "yourself"], &["go"]),
    (&["get", "over"], &["go"]),
    (&["swing", "by"], &["visit"]),
    (&["stop", "by"], &["visit"]),
    (&["drop", "by"], &["visit"]),
    (&["come", "by"], &["visit"]),
    (&["go", "and", "see"], &["visit"]),
    (&["go", "and", "check", "on"], &["check"]),
    (&["go", "and", "check"], &["check"]),
    (&["go", "and", "visit"], &["visit"]),
    // "go and have a look at X": the verb after "go and" says it.
    (&["go", "and"], &[]),
    (&["make", "for"], &["go", "to"]),
    (&["keep", "still"], &["hover"]),
    (&["stay", "still"], &["hover"]),
    (&["set", "down"], &["land"]),
    (&["i", "need", "you", "at"], &["go", "to"]),
    (&["we", "need", "you", "at"], &["go", "to"]),
    (&["your", "next", "stop", "is"], &["go", "to"]),
    (&["next", "stop", "is"], &["go", "to"]),
    (&["check", "on"], &["check"]),
    (&["stay", "put"], &["stay"]),
    (&["hang", "around"], &["hover"]),
    (&["hang", "about"], &["hover"]),
    (&["circle", "around"], &["circle", "over"]),
    (&["circle", "round"], &["circle", "over"]),
    (&["orbit", "around"], &["circle", "over"]),
    (&["fly", "circles", "around"], &["circle", "over"]),
    (&["take", "off", "and"], &[]),
    (&["keep"], &[]),
    (&["continue"], &[]),
];

/// Phrases that correct what was said before them.
const MARKERS: &[&[&str]] = &[
    &["i", "meant", "to", "say"],
    &["i", "mean", "to", "say"],
    &["what", "i", "meant", "was"],
    &["what", "i", "mean", "is"],
    &["i", "should", "have", "said"],
    &["let", "me", "correct", "that"],
    &["i", "misspoke"],
    &["ignore", "that"],
    &["disregard", "that"],
    &["forget", "it"],
    &["hold", "on"],
    &["hang", "on"],
    &["oh", "wait"],
    &["wait", "wait"],
    &["no", "no"],
    &["nope"],
    &["on", "second", "thought"],
    &["on", "second", "thoughts"],
    &["change", "of", "plan"],
    &["change", "of", "plans"],
    &["let", "me", "rephrase"],
    &["i", "take", "that", "back"],
    &["never", "mind"],
    &["nevermind"],
    &["my", "mistake"],
    &["my", "bad"],
    &["wait", "actually"],
    &["scratch", "that"],
    &["forget", "that"],
    &["cancel", "that"],
    &["strike", "that"],
    &["no", "wait"],
    &["wait", "no"],
    &["no", "sorry"],
    &["sorry", "no"],
    &["i", "mean"],
    &["i", "meant"],
    &["or", "rather"],
    &["make", "that"],
    &["actually"],
    &["correction"],
    &["oops"],
    &["sorry"],
    &["rather"],
];

/// Words that open a noun phrase.
const DETERMINERS: &[&str] = &[
    "the", "a", "an", "this", "that", "some", "any", "my", "your", "one",
];

/// Words after which a phrase is not finished (besides determiners, prepositions and verbs):
/// conjunctions, sequencing and relative words, the copula, "of".
const UNFINISHED: &[&str] = &[
    "and", "or", "but", "nor", "then", "after", "before", "of", "is", "are", "which", "who", "not",
    "between", "than", "in", "on", "with", "behind", "beside", "next", "back", "make",
];

/// Prepositions a destination follows.
const PREPOSITIONS: &[&str] = &[
    "to", "at", "from", "over", "above", "near", "towards", "toward", "into", "onto", "by",
];

/// Whether `w` is a word of this module (never corrected as a typo).
pub fn is_discourse_word(w: &str) -> bool {
    FILLERS.iter().chain(MARKERS).any(|p| p.contains(&w))
        || HESITATIONS.contains(&w)
        || VERB_PHRASES.iter().any(|(p, _)| p.contains(&w))
}

fn starts(ws: &[String], at: usize, p: &[&str]) -> bool {
    at + p.len() <= ws.len() && ws[at..at + p.len()].iter().zip(p).all(|(a, b)| a == b)
}

/// Removes the fillers and applies the corrections; `is_verb` says which words open a clause.
pub fn clean(tokens: Vec<String>, is_verb: &dyn Fn(&str) -> bool) -> Vec<String> {
    // Hesitations first: one that interrupts a fixed phrase ("make, um, your way to") must go
    // before the phrase is read.
    let tokens = not_but(verb_phrases(hesitations(tokens, is_verb), is_verb));
    let mut ws = drop_fillers(closers(tokens));
    while let Some((at, len)) = marker(&ws, is_verb) {
        ws = correct(&ws, at, len, is_verb);
    }
    tidy(ws)
}

/// "not X but Y" in one clause says Y: "go not to the van but to the tower", "the crate
/// that is not red but green". The words from "not" to "but" go.
fn not_but(ws: Vec<String>) -> Vec<String> {
    let Some(n) = ws.iter().position(|w| w == "not") else {
        return ws;
    };
    let Some(b) = ws[n..]
        .iter()
        .take_while(|w| *w != ",")
        .position(|w| w == "but")
    else {
        return ws;
    };
    let b = n + b;
    let same_kind = |w: &str| {
        DETERMINERS.contains(&w)
            || PREPOSITIONS.contains(&w)
            || coplan_core::lexicon::canonical_colour(w).is_some()
    };
    let (x, y) = (ws.get(n + 1), ws.get(b + 1));
    let parallel = b > n + 1
        && x.zip(y).is_some_and(|(x, y)| same_kind(x) && same_kind(y))
        && !matches!(y.map(String::as_str), Some("not"));
    if !parallel {
        return ws;
    }
    let mut out = ws[..n].to_vec();
    // "not the red crate but the white one": the "one" stands for the excluded phrase's head.
    out.extend(with_head(&ws[n + 1..b], &ws[b + 1..]));
    not_but(out)
}

/// Drops an evaluative closer: "that / it / this would be" + one word (and an intensifier
/// before it) that ends the instruction or its sentence ("…, that would be awesome", "… the
/// shed that would be really handy"). It judges the request, and asks for nothing; a "that
/// would be" that goes on ("the box that would be on the left") is a relative clause, kept.
fn closers(ws: Vec<String>) -> Vec<String> {
    let n = ws.len();
    let at = (0..n).find(|&i| {
        let opens = matches!(ws[i].as_str(), "that" | "it" | "this")
            && starts(&ws, i + 1, &["would", "be"]);
        if !opens {
            return false;
        }
        let mut j = i + 3;
        if ws
            .get(j)
            .is_some_and(|w| matches!(w.as_str(), "really" | "so" | "very" | "super" | "most"))
        {
            j += 1;
        }
        j < n && ws.get(j + 1).is_none_or(|w| w == ",")
    });
    let Some(i) = at else {
        return ws;
    };
    let end = (i..n).find(|&k| ws[k] == ",").unwrap_or(n);
    let mut out = ws[..i].to_vec();
    out.extend_from_slice(&ws[end..]);
    closers(out)
}

/// Drops the fillers; one between two pauses takes a pause with it, so the words around
/// it join ("go to the, uh, tower").
fn drop_fillers(tokens: Vec<String>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    while i < tokens.len() {
        match FILLERS.iter().find(|p| starts(&tokens, i, p)) {
            Some(p) => {
                i += p.len();
                join_pause(&tokens, &mut i, &mut out);
            }
            None => {
                out.push(tokens[i].clone());
                i += 1;
            }
        }
    }
    out
}

/// Rewrites verb phrases; "keep" and "continue" go only before a verb ("keep hovering").
fn verb_phrases(tokens: Vec<String>, is_verb: &dyn Fn(&str) -> bool) -> Vec<String> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < tokens.len() {
        let hit = VERB_PHRASES.iter().find(|(p, _)| {
            starts(&tokens, i, p) && (p.len() > 1 || tokens.get(i + 1).is_some_and(|n| is_verb(n)))
        });
        match hit {
            Some((p, to)) => {
                out.extend(to.iter().map(|w| w.to_string()));
                i += p.len();
            }
            None => {
                out.push(tokens[i].clone());
                i += 1;
            }
        }
    }
    out
}

/// After a dropped filler: the pause after it goes, and the one before it when the words
/// before were left open (a determiner or a preposition: "to the, uh, tower").
fn join_pause(tokens: &[String], i: &mut usize, out: &mut Vec<String>) {
    let before_pause = out.last().is_some_and(|w| w == ",");
    let after_pause = tokens.get(*i).is_some_and(|w| w == ",");
    if before_pause && after_pause {
        *i += 1;
    }
    let open = out.len() >= 2
        && before_pause
        && (DETERMINERS.contains(&out[out.len() - 2].as_str())
            || PREPOSITIONS.contains(&out[out.len() - 2].as_str()));
    if open {
        out.pop();
        while tokens.get(*i).is_some_and(|w| w == ",") {
            *i += 1;
        }
    }
}

/// A hesitation before a new noun phrase, once one is begun in the same clause, is a
/// self-repair ("the smallest, er, the biggest crate"): it becomes a correction marker;
/// any other hesitation is dropped. A speaker repairs a phrase they have said, so a hesitation
/// right after a word that leaves the phrase unfinished (a determiner, a preposition, a
/// conjunction, a relative word, a verb: "from, um, the left", "after, er, that", "make, erm,
/// your way") is only a pause inside it, and is dropped too.
fn hesitations(ws: Vec<String>, is_verb: &dyn Fn(&str) -> bool) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for (i, w) in ws.iter().enumerate() {
        if !HESITATIONS.contains(&w.as_str()) {
            out.push(w.clone());
            continue;
        }
        let mut j = i + 1;
        while ws.get(j).is_some_and(|x| x == ",") {
            j += 1;
        }
        let opens = ws.get(j).is_some_and(|n| DETERMINERS.contains(&n.as_str()));
        let said = out.len() - out.iter().rev().take_while(|x| *x == ",").count();
        let begun = out[clause_start(&out[..said])..said]
            .iter()
            .any(|x| DETERMINERS.contains(&x.as_str()));
        let unfinished = out[..said].last().is_some_and(|x| {
            let x = x.as_str();
            DETERMINERS.contains(&x)
                || PREPOSITIONS.contains(&x)
                || UNFINISHED.contains(&x)
                || is_verb(x)
        });
        if opens && begun && !unfinished {
            out.push("actually".to_string());
        } else if out.last().is_some_and(|x| x == ",") && out.len() >= 2 {
            let prev = out[out.len() - 2].as_str();
            if DETERMINERS.contains(&prev) || PREPOSITIONS.contains(&prev) {
                // "to the, uh, tower": the phrase goes on.
                out.pop();
            }
        }
    }
    out
}

/// The first correction marker: where, and how many words. A bare "no" or "wait" counts only
/// after a pause (a comma or dash) and before a pause or a new noun phrase.
fn marker(ws: &[String], is_verb: &dyn Fn(&str) -> bool) -> Option<(usize, usize)> {
    (0..ws.len()).find_map(|i| {
        let after_pause = i == 0 || ws[i - 1] == ",";
        if let Some(p) = MARKERS.iter().find(|p| starts(ws, i, p)) {
            let bare = matches!(p, [w] if *w == "sorry" || *w == "rather" || *w == "nope");
            // Markers only between two pauses ("hold on" is also a hover).
            let paused = matches!(p, ["hold" | "hang", "on"] | ["no", "no"] | ["wait", "wait"]);
            let pause_after = ws.get(i + p.len()).is_some_and(|n| n == ",");
            let ok = if paused {
                after_pause && pause_after
            } else {
                !bare || after_pause
            };
            return ok.then_some((i, p.len()));
        }
        let w = ws[i].as_str();
        let next = ws.get(i + 1).map(String::as_str);
        // "…, make it the blue person": a new noun phrase for the one said.
        if w == "make" && next == Some("it") && after_pause && i > 0 {
            let np = ws
                .get(i + 2)
                .is_some_and(|n| DETERMINERS.contains(&n.as_str()));
            return np.then_some((i, 2));
        }
        if (w == "no" || w == "wait") && after_pause && i > 0 {
            let opens = next.is_some_and(|n| {
                n == "," || n == "just" || n == "make" || DETERMINERS.contains(&n) || is_verb(n)
            });
            return opens.then_some((i, 1));
        }
        None
    })
}

/// Applies the correction at `at`: what follows replaces the clause or the noun phrase before.
fn correct(ws: &[String], at: usize, len: usize, is_verb: &dyn Fn(&str) -> bool) -> Vec<String> {
    let mut left: Vec<String> = ws[..at].to_vec();
    // "the tower, no scratch that, …", "oh no, sorry, …": what is left of the marker goes.
    while left.last().is_some_and(|w| {
        matches!(
            w.as_str(),
            "," | "or" | "and" | "but" | "no" | "wait" | "oh" | "oops" | "sorry"
        )
    }) {
        left.pop();
    }
    let mut k = at + len;
    // "no, sorry, the van", "no wait, I mean the tower": markers in a row are one.
    loop {
        if k < ws.len() && matches!(ws[k].as_str(), "," | "no" | "wait" | "just" | "oh") {
            k += 1;
        } else if let Some(p) = MARKERS.iter().find(|p| starts(ws, k, p)) {
            k += p.len();
        } else {
            break;
        }
    }
    // "X — no, not X, Y": the negated repeat of what is corrected goes with the marker.
    if ws.get(k).is_some_and(|w| w == "not") {
        if let Some(pause) = ws[k..].iter().position(|w| w == ",") {
            k += pause + 1;
        }
    }
    // "actually, make it the tower": the verb of the correction goes with it.
    if (starts(ws, k, &["make", "it"]) || starts(ws, k, &["make", "that"]))
        && ws
            .get(k + 2)
            .is_some_and(|w| matches!(w.as_str(), "the" | "a" | "an"))
    {
        k += 2;
    }
    let right = &ws[k..];
    // "fly to the crate, never mind", "…, scratch that": taken back, with nothing instead.
    let retraction: &[&[&str]] = &[
        &["never", "mind"],
        &["nevermind"],
        &["scratch", "that"],
        &["forget", "it"],
        &["forget", "that"],
        &["cancel", "that"],
        &["ignore", "that"],
        &["disregard", "that"],
        &["i", "take", "that", "back"],
    ];
    // ("…, sorry" at the end is an apology, and "…, nope" alone a no to the words before: they
    // keep what was said, as before.)
    let retracted = retraction.iter().any(|p| starts(ws, at, p))
        || (starts(ws, at, &["actually"]) && ws.get(at + 1).is_some_and(|w| w == "no"));
    if right.is_empty() && !left.is_empty() && retracted {
        return vec![TAKEN_BACK.to_string()];
    }
    // "never mind the curtain, fly to the table": the phrase waved aside goes, unread.
    if left.is_empty()
        && (starts(ws, at, &["never", "mind"]) || starts(ws, at, &["forget"]))
        && right
            .first()
            .is_some_and(|w| DETERMINERS.contains(&w.as_str()))
    {
        let pause = right.iter().position(|w| w == ",").unwrap_or(right.len());
        return right[(pause + 1).min(right.len())..].to_vec();
    }
    if let Some(out) = one_word(&left, right) {
        return out;
    }
    if left.is_empty() || right.is_empty() {
        left.extend_from_slice(right);
        return left;
    }
    let cut = if is_verb(&right[0]) {
        verb_start(&left, right, is_verb)
    } else {
        phrase_start(&left, right)
    };
    let mut out = left[..cut].to_vec();
    out.extend(with_head(&left[cut..], right));
    out
}

/// The correction's words, its "one" standing for the head noun of the phrase it replaces
/// ("the red person — no, the blue one": the blue person).
fn with_head(replaced: &[String], right: &[String]) -> Vec<String> {
    let mut out = right.to_vec();
    let n = right.iter().position(|w| w == ",").unwrap_or(right.len());
    // The head is the last word before the phrase's own post-modifier ("the pallet next to
    // the forklift": "pallet"), else its last word.
    let end = (2..replaced.len())
        .find(|&j| POST_OPENERS.contains(&replaced[j].as_str()))
        .unwrap_or(replaced.len());
    let replaced = &replaced[..end];
    let head = replaced
        .last()
        .filter(|h| replaced.len() >= 2 && !matches!(h.as_str(), "one" | "ones" | ","));
    let one = right[..n]
        .iter()
        .position(|w| w == "one")
        .filter(|&j| j > 0 && DETERMINERS.contains(&right[0].as_str()));
    if let (Some(h), Some(j)) = (head, one) {
        out[j] = h.clone();
    }
    out
}

/// "the second barrel from the left, no, the third": a determiner and one word of a kind the
/// phrase before has (an ordinal, a colour, a size) replace that word alone.
fn one_word(left: &[String], right: &[String]) -> Option<Vec<String>> {
    let n = right.iter().position(|w| w == ",").unwrap_or(right.len());
    let [det, w] = &right[..n] else {
        return None;
    };
    if !matches!(det.as_str(), "the" | "a" | "an") {
        return None;
    }
    let kind = |x: &str| -> Option<u8> {
        if ORDINAL_WORDS.contains(&x) {
            Some(0)
        } else if coplan_core::lexicon::canonical_colour(x).is_some() {
            Some(1)
        } else if SIZE_WORDS.contains(&x) {
            Some(2)
        } else {
            None
        }
    };
    let k = kind(w)?;
    let clause = clause_start(left);
    let j = left[clause..].iter().rposition(|x| kind(x) == Some(k))? + clause;
    let mut out = left.to_vec();
    out[j] = w.clone();
    out.extend_from_slice(&right[n..]);
    Some(out)
}

/// Ordinal words a one-word correction may replace.
const ORDINAL_WORDS: &[&str] = &[
    "first", "second", "third", "fourth", "fifth", "sixth", "last", "middle", "1st", "2nd", "3rd",
    "4th", "5th",
];

/// Size and distance words a one-word correction may replace.
const SIZE_WORDS: &[&str] = &[
    "big", "bigger", "biggest", "large", "larger", "largest", "small", "smaller", "smallest",
    "nearest", "closest", "farthest", "furthest", "tiny", "tiniest", "little", "huge",
];

/// What a correction opening with a verb replaces: the last clause of `left`, or only its
/// last "and VERB …" when the correction names no new place ("go to the tower and land, no,
/// hover there": the landing is corrected, not the flight).
fn verb_start(left: &[String], right: &[String], is_verb: &dyn Fn(&str) -> bool) -> usize {
    let clause = clause_start(left);
    let new_place = right
        .iter()
        .any(|w| matches!(w.as_str(), "to" | "towards" | "toward" | "the" | "a" | "an"));
    if new_place {
        return clause;
    }
    (clause + 1..left.len())
        .rev()
        .find(|&j| left[j - 1] == "and" && is_verb(&left[j]))
        .unwrap_or(clause)
}

/// Where the last clause of `left` starts (after its last comma or "then").
fn clause_start(left: &[String]) -> usize {
    left.iter()
        .rposition(|w| w == "," || w == "then")
        .map_or(0, |i| i + 1)
}

/// Where the last noun phrase of `left` starts: its determiner, else after its preposition,
/// else the clause.
fn phrase_start(left: &[String], right: &[String]) -> usize {
    let clause = clause_start(left);
    let tail = &left[clause..];
    // "from the box... no, from the shelf": a correction that opens with a preposition
    // replaces the phrase the same preposition opened last, the preposition with it.
    if let Some(p) = right.first().filter(|w| PREPOSITIONS.contains(&w.as_str())) {
        if let Some(i) = tail.iter().rposition(|w| w == p) {
            return clause + i;
        }
    }
    if let Some(d) = parallel_phrase(tail, right) {
        return clause + d;
    }
    if right
        .first()
        .is_some_and(|w| matches!(w.as_str(), "the" | "a" | "an"))
    {
        // "the ladder that isn't next to… no, the ladder that isn't left of the van": a new
        // noun phrase with a word of one begun before replaces that one, from its determiner.
        let begun = right[1..].iter().find_map(|w| {
            let j = tail.iter().position(|x| {
                x == w
                    && !DETERMINERS.contains(&x.as_str())
                    && !PREPOSITIONS.contains(&x.as_str())
                    && !matches!(
                        x.as_str(),
                        "is" | "are" | "not" | "of" | "and" | "or" | "which"
                    )
            })?;
            tail[..j]
                .iter()
                .rposition(|x| matches!(x.as_str(), "the" | "a" | "an"))
        });
        if let Some(d) = begun {
            return clause + d;
        }
    }
    if let Some(i) = tail.iter().rposition(|w| DETERMINERS.contains(&w.as_str())) {
        return clause + i;
    }
    tail.iter()
        .rposition(|w| PREPOSITIONS.contains(&w.as_str()))
        .map_or(clause, |i| clause + i + 1)
}

/// Words that open a noun phrase's post-modifier: a relation, a superlative's measure, a side,
/// a relative clause.
const POST_OPENERS: &[&str] = &[
    "next", "nearest", "closest", "farthest", "furthest", "behind", "beside", "near", "by", "left",
    "right", "between", "beyond", "past", "in", "on", "that", "which", "who", "from",
];

/// "the pallet next to the forklift, no, the one closest to the red person": a correction
/// "the one" + a post-modifier parallels a noun phrase that has a post-modifier of its own,
/// so it replaces that whole phrase (from its determiner), not the anchor inside it; `None`
/// when the correction is not of that shape or `tail` holds no such phrase.
fn parallel_phrase(tail: &[String], right: &[String]) -> Option<usize> {
    let [det, one, post, ..] = right else {
        return None;
    };
    let shaped = matches!(det.as_str(), "the" | "a" | "an")
        && matches!(one.as_str(), "one" | "ones")
        && POST_OPENERS.contains(&post.as_str());
    if !shaped {
        return None;
    }
    (0..tail.len()).find(|&d| {
        matches!(tail[d].as_str(), "the" | "a" | "an")
            && tail
                .get(d + 2..)
                .is_some_and(|r| r.iter().any(|w| POST_OPENERS.contains(&w.as_str())))
    })
}

/// Collapses repeated commas and trims them at the ends.
fn tidy(ws: Vec<String>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for w in ws {
        if w == "," && out.last().is_none_or(|l| l == ",") {
            continue;
        }
        out.push(w);
    }
    while out.last().is_some_and(|w| w == ",") {
        out.pop();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(s: &str) -> String {
        let ws: Vec<String> = s.split_whitespace().map(str::to_string).collect();
        let verbs = ["go", "fly", "head"];
        clean(ws, &|w| verbs.contains(&w)).join(" ")
    }

    #[test]
    fn corrections_replace_the_phrase_or_the_clause() {
        assert_eq!(
            run("fly to the red , no , the green crate"),
            "fly to the green crate"
        );
        assert_eq!(
            run("go to the van , scratch that , go to the tower"),
            "go to the tower"
        );
        assert_eq!(
            run("fly to the van , actually the tower"),
            "fly to the tower"
        );
        assert_eq!(
            run("fly to the van , i mean the tower , then land"),
            "fly to the tower , then land"
        );
        assert_eq!(run("go to the van and wait"), "go to the van and wait");
    }

    #[test]
    fn a_hesitation_inside_an_unfinished_phrase_is_a_pause() {
        // After a preposition, a determiner or a verb the phrase goes on.
        assert_eq!(
            run("fly to the third box from um the left"),
            "fly to the third box from the left"
        );
        assert_eq!(run("head to the uh blue van"), "head to the blue van");
        assert_eq!(run("make erm your way to the van"), "go to the van");
        // After a finished noun phrase it is still a self-repair.
        assert_eq!(
            run("fly to the tallest tower er the shortest tower"),
            "fly to the shortest tower"
        );
    }

    #[test]
    fn a_correction_opening_with_a_preposition_replaces_that_phrase() {
        assert_eq!(
            run("get the kit from the van , no , from the tower and fly home"),
            "get the kit from the tower and fly home"
        );
    }

    #[test]
    fn a_correction_by_the_one_with_a_relation_replaces_the_phrase_it_parallels() {
        // The whole target phrase, not its anchor, is corrected; "one" is its head noun.
        assert_eq!(
            run("head to the pallet next to the forklift , no , the one closest to the red person"),
            "head to the pallet closest to the red person"
        );
        // Without a post-modifier of its own the correction is the last noun phrase's, as before.
        assert_eq!(
            run("fly to the red person , no , the blue one"),
            "fly to the blue person"
        );
        assert_eq!(
            run("fly to the crate left of the van , no , the tower"),
            "fly to the crate left of the tower"
        );
    }

    #[test]
    fn not_x_but_the_y_one_takes_the_head_of_x() {
        assert_eq!(
            run("not the red crate but the white one , please"),
            "the white crate , please"
        );
        assert_eq!(run("go not to the van but to the tower"), "go to the tower");
    }

    #[test]
    fn an_evaluative_closer_goes_and_a_relative_clause_stays() {
        assert_eq!(
            run("head over to the shed that would be awesome"),
            "head over to the shed"
        );
        assert_eq!(
            run("fly to the van , that would be really handy , thanks"),
            "fly to the van"
        );
        assert_eq!(
            run("fly to the box that would be on the left"),
            "fly to the box that would be on the left"
        );
    }

    #[test]
    fn fillers_go() {
        assert_eq!(
            run("hi there , um , fly to the van right away"),
            "fly to the van"
        );
    }
}
