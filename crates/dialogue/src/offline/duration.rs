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
        || matches!(w, "half" | "couple" | "for")
        || w.split_once('-')
            .is_some_and(|(t, _)| TENS.iter().any(|(n, _)| *n == t))
}

/// A number at `at`: its value and how many words it took.
fn number(ws: &[String], at: usize) -> Option<(u32, usize)> {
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

/// A duration somewhere in `ws`: the span of its words (with "for") and its length in seconds.
pub fn find(ws: &[String]) -> Option<(usize, usize, u32)> {
    (0..ws.len()).find_map(|i| {
        let from = i + usize::from(ws[i] == "for");
        if starts_half(ws, from) {
            return Some((i, from + 3, 30));
        }
        if let Some((n, used)) = number(ws, from) {
            let u = unit(ws.get(from + used)?)?;
            return Some((i, from + used + 1, n * u));
        }
        // "10s", "5sec": digits and a unit in one word.
        let w = ws.get(from)?;
        let digits: String = w.chars().take_while(char::is_ascii_digit).collect();
        let u = unit(&w[digits.len()..])?;
        Some((i, from + 1, digits.parse::<u32>().ok()? * u))
    })
}

/// "half a minute", "half an hour".
fn starts_half(ws: &[String], at: usize) -> bool {
    ws.get(at).is_some_and(|w| w == "half")
        && ws.get(at + 1).is_some_and(|w| w == "a" || w == "an")
        && ws.get(at + 2).is_some_and(|w| w == "minute")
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
    }
}
