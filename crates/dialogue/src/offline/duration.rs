//! Durations in an instruction ("for ten seconds", "for 2 minutes", "for half a minute",
//! "30 s"): a number (digits or words up to ninety-nine, "a", "a couple of") and a unit
//! (seconds, minutes, hours), optionally after "for". Used by the hover step.

/// Number words.
const UNITS: &[(&str, u32)] = &[
    ("a", 1),
    ("an", 1),
    ("one", 1),
    ("two", 2),
    ("three", 3),
    ("four", 4),
    ("five", 5),
    ("six", 6),
    ("seven", 7),
    ("eight", 8),
    ("nine", 9),
    ("ten", 10),
    ("eleven", 11),
    ("twelve", 12),
    ("thirteen", 13),
    ("fourteen", 14),
    ("fifteen", 15),
    ("sixteen", 16),
    ("seventeen", 17),
    ("eighteen", 18),
    ("nineteen", 19),
];
const TENS: &[(&str, u32)] = &[
    ("twenty", 20),
    ("thirty", 30),
    ("forty", 40),
    ("fifty", 50),
    ("sixty", 60),
    ("seventy", 70),
    ("eighty", 80),
    ("ninety", 90),
];

/// Seconds per unit word.
fn unit(w: &str) -> Option<u32> {
    Some(match w {
        "s" | "sec" | "secs" | "second" | "seconds" => 1,
        "min" | "mins" | "minute" | "minutes" => 60,
        "h" | "hr" | "hrs" | "hour" | "hours" => 3600,
        _ => return None,
    })
}

/// Whether `w` is a word this module reads (never corrected as a typo).
pub fn is_duration_word(w: &str) -> bool {
    unit(w).is_some()
        || UNITS.iter().chain(TENS).any(|(n, _)| *n == w)
        || matches!(w, "half" | "couple" | "for" | "quarter")
        || decimal(w).is_some()
        || w.split_once('-')
            .is_some_and(|(t, _)| TENS.iter().any(|(n, _)| *n == t))
}

/// A number at `at`: its value and how many words it took.
fn number(ws: &[String], at: usize) -> Option<(f64, usize)> {
    let (n, used) = whole_number(ws, at)
        .map(|(n, k)| (f64::from(n), k))
        .or_else(|| {
            let w = ws.get(at)?;
            decimal(w).map(|x| (x, 1))
        })?;
    // "a full minute", "ten more seconds": the word before the unit goes with the number.
    let extra = usize::from(
        ws.get(at + used)
            .is_some_and(|w| BEFORE_UNIT.contains(&w.as_str())),
    );
    Some((n, used + extra))
}

/// A whole number at `at`: its value and how many words it took.
fn whole_number(ws: &[String], at: usize) -> Option<(u32, usize)> {
    let w = ws.get(at)?.as_str();
    if let Some((t, u)) = w.split_once('-') {
        // "twenty-five".
        let tens = TENS.iter().find(|(n, _)| *n == t).map(|&(_, v)| v)?;
        let units = UNITS
            .iter()
            .find(|(n, v)| *n == u && *v < 10)
            .map(|&(_, v)| v)?;
        return Some((tens + units, 1));
    }
    if let Ok(n) = w.parse::<u32>() {
        return Some((n, 1));
    }
    if w == "a" && ws.get(at + 1).is_some_and(|x| x == "couple") {
        let of = usize::from(ws.get(at + 2).is_some_and(|x| x == "of"));
        return Some((2, 2 + of));
    }
    if let Some(&(_, t)) = TENS.iter().find(|(n, _)| *n == w) {
        let next = ws.get(at + 1).map(String::as_str).unwrap_or("");
        let next = next.trim_start_matches('-');
        return match UNITS.iter().find(|(n, u)| *n == next && *u < 10 && *u > 0) {
            Some(&(_, u)) if next != "a" && next != "an" => Some((t + u, 2)),
            _ => Some((t, 1)),
        };
    }
    UNITS.iter().find(|(n, _)| *n == w).map(|&(_, u)| (u, 1))
}

/// Words between "for" and the number that do not change it ("for about ten seconds").
const APPROX: &[&str] = &[
    "about",
    "around",
    "roughly",
    "approximately",
    "some",
    "like",
    "just",
    "another",
    "exactly",
    "precisely",
    "only",
    "at",
    "least",
    "most",
];

/// Words between the number and its unit that do not change it ("a full minute", "ten more
/// seconds").
const BEFORE_UNIT: &[&str] = &[
    "full",
    "whole",
    "entire",
    "more",
    "extra",
    "additional",
    "further",
    "solid",
    "good",
];

/// A decimal number the tokens kept whole ("1.5" arrives as "1point5", [`DECIMAL_POINT`]).
fn decimal(w: &str) -> Option<f64> {
    let (int, frac) = w.split_once(DECIMAL_POINT)?;
    let digits = |x: &str| !x.is_empty() && x.chars().all(|c| c.is_ascii_digit());
    (digits(int) && digits(frac))
        .then(|| format!("{int}.{frac}").parse().ok())
        .flatten()
}

/// How the instruction's tokens spell a decimal point between digits ("1.5" → "1point5"), so
/// that a full stop between digits is not read as the end of a sentence.
pub const DECIMAL_POINT: &str = "point";

/// A duration somewhere in `ws`: the span of its words (with "for") and its length in seconds.
/// A half after the number or the unit ("one and a half minutes", "a minute and a half") and
/// a smaller amount after "and" ("a minute and ten seconds") add to it.
pub fn find(ws: &[String]) -> Option<(usize, usize, u32)> {
    (0..ws.len()).find_map(|i| {
        let mut from = i + usize::from(ws[i] == "for");
        // "hover about 30 seconds": an approximation opens a duration without "for" too.
        let approx = matches!(
            ws[i].as_str(),
            "about" | "around" | "roughly" | "approximately"
        );
        if from > i || approx {
            while ws.get(from).is_some_and(|w| APPROX.contains(&w.as_str())) {
                from += 1;
            }
        }
        if let Some((end, secs)) = part_of(ws, from) {
            return Some((i, end, secs));
        }
        if let Some((n, used)) = number(ws, from) {
            let at = from + used;
            // "one and a half minutes": the half before the unit.
            let half_first = and_a_half(ws, at);
            let at = if half_first { at + 3 } else { at };
            let u = unit(ws.get(at)?)?;
            let secs = n * f64::from(u) + if half_first { f64::from(u / 2) } else { 0.0 };
            let (end, more) = if half_first {
                (at + 1, 0)
            } else {
                tail(ws, at + 1, u)
            };
            return Some((i, end + approx_tail(ws, end), secs.round() as u32 + more));
        }
        // "10s", "5sec": digits and a unit in one word.
        let w = ws.get(from)?;
        let digits: String = w.chars().take_while(char::is_ascii_digit).collect();
        let u = unit(&w[digits.len()..])?;
        Some((i, from + 1, digits.parse::<u32>().ok()? * u))
    })
}

/// "ten seconds or so", "a minute or thereabouts": how many words after a duration only say
/// it is approximate.
fn approx_tail(ws: &[String], at: usize) -> usize {
    let tails: [&[&str]; 4] = [
        &["or", "so"],
        &["or", "thereabouts"],
        &["give", "or", "take"],
        &["more", "or", "less"],
    ];
    tails
        .iter()
        .find(|t| {
            ws.len() >= at + t.len()
                && ws[at..at + t.len()]
                    .iter()
                    .zip(t.iter())
                    .all(|(a, b)| a == b)
        })
        .map_or(0, |t| t.len())
}

/// What follows a number and its unit `u` at `at`: "and a half", or ("and") a smaller amount
/// ("a minute and ten seconds", "1 min 30 s").
fn tail(ws: &[String], at: usize, u: u32) -> (usize, u32) {
    if and_a_half(ws, at) {
        return (at + 3, u / 2);
    }
    let from = at + usize::from(ws.get(at).is_some_and(|w| w == "and"));
    if let Some((m, used)) = whole_number(ws, from) {
        if let Some(u2) = ws.get(from + used).and_then(|w| unit(w)) {
            if u2 < u {
                return (from + used + 1, m * u2);
            }
        }
    }
    (at, 0)
}

/// "and a half" at `at`.
fn and_a_half(ws: &[String], at: usize) -> bool {
    ws.get(at).is_some_and(|w| w == "and")
        && ws.get(at + 1).is_some_and(|w| w == "a")
        && ws.get(at + 2).is_some_and(|w| w == "half")
}

/// "half a minute", "half an hour", "a quarter of an hour": the end and the seconds.
fn part_of(ws: &[String], at: usize) -> Option<(usize, u32)> {
    let (part, skip) = match ws.get(at).map(String::as_str) {
        Some("half") => (2, 1),
        Some("a") if ws.get(at + 1).is_some_and(|w| w == "quarter") => (4, 2),
        _ => return None,
    };
    let mut k = at + skip;
    if ws.get(k).is_some_and(|w| w == "of") {
        k += 1;
    }
    if !ws.get(k).is_some_and(|w| w == "a" || w == "an") {
        return None;
    }
    let u = unit(ws.get(k + 1)?)?;
    (u >= 60).then_some((k + 2, u / part))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn secs(s: &str) -> Option<u32> {
        let ws: Vec<String> = s.split_whitespace().map(str::to_string).collect();
        find(&ws).map(|(_, _, t)| t)
    }

    #[test]
    fn reads_durations() {
        assert_eq!(secs("there for ten seconds"), Some(10));
        assert_eq!(secs("for 2 minutes"), Some(120));
        assert_eq!(secs("for half a minute"), Some(30));
        assert_eq!(secs("for twenty five seconds"), Some(25));
        assert_eq!(secs("30s"), Some(30));
        assert_eq!(secs("for a minute"), Some(60));
        assert_eq!(secs("above the crate"), None);
        assert_eq!(secs("for a minute and a half"), Some(90));
        assert_eq!(secs("for one and a half minutes"), Some(90));
        assert_eq!(secs("for about 20 seconds"), Some(20));
        assert_eq!(secs("for a minute and ten seconds"), Some(70));
        assert_eq!(secs("for half an hour"), Some(1800));
        assert_eq!(secs("a quarter of a minute"), Some(15));
        assert_eq!(secs("for 1point5 minutes"), Some(90));
        assert_eq!(secs("for 2point5 seconds"), Some(3));
        assert_eq!(secs("for a full minute"), Some(60));
        assert_eq!(secs("for ten more seconds"), Some(10));
        assert_eq!(secs("for 1 min 30 s"), Some(90));
        let ws: Vec<String> = "for 15 seconds or so"
            .split(' ')
            .map(str::to_string)
            .collect();
        assert_eq!(find(&ws), Some((0, 5, 15)));
    }
}
