//! Single-edit misspellings that a reader can undo in exactly one way.
//!
//! A typo keeps the first letter and applies one substitution, deletion, insertion or
//! transposition (by neighbouring keys for substitutions). It is kept only when it is no word of
//! the generator's vocabulary and every vocabulary word other than the intended one is at least
//! three edits away, so the intended word is the only sensible correction.

use std::collections::BTreeSet;

use super::rng::Rng;

/// Optimal-string-alignment distance (a transposition counts as one edit).
pub fn distance(a: &str, b: &str) -> usize {
    let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
    let (n, m) = (a.len(), b.len());
    let mut d = vec![vec![0usize; m + 1]; n + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i;
    }
    for (j, cell) in d[0].iter_mut().enumerate() {
        *cell = j;
    }
    for i in 1..=n {
        for j in 1..=m {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut v = (d[i - 1][j] + 1)
                .min(d[i][j - 1] + 1)
                .min(d[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                v = v.min(d[i - 2][j - 2] + 1);
            }
            d[i][j] = v;
        }
    }
    d[n][m]
}

const ROWS: &[&str] = &["qwertyuiop", "asdfghjkl", "zxcvbnm"];

/// A key next to `c` on a QWERTY keyboard.
fn neighbour(rng: &mut Rng, c: char) -> char {
    for (r, row) in ROWS.iter().enumerate() {
        if let Some(i) = row.find(c) {
            let mut near: Vec<char> = Vec::new();
            let bytes: Vec<char> = row.chars().collect();
            if i > 0 {
                near.push(bytes[i - 1]);
            }
            if i + 1 < bytes.len() {
                near.push(bytes[i + 1]);
            }
            for other in [r.wrapping_sub(1), r + 1] {
                if let Some(o) = ROWS.get(other) {
                    if let Some(ch) = o.chars().nth(i) {
                        near.push(ch);
                    }
                }
            }
            return *rng.pick(&near);
        }
    }
    'e'
}

/// One random edit of `w` (at least 4 letters), first letter kept.
fn edit(rng: &mut Rng, w: &str) -> String {
    let mut c: Vec<char> = w.chars().collect();
    let i = 1 + rng.below(c.len() - 1);
    match rng.below(4) {
        0 => c[i] = neighbour(rng, c[i]),
        1 => {
            c.remove(i);
        }
        2 => {
            let k = neighbour(rng, c[i]);
            c.insert(i, k);
        }
        _ => {
            if i + 1 < c.len() {
                c.swap(i, i + 1);
            } else {
                c.swap(i - 1, i);
            }
        }
    }
    c.into_iter().collect()
}

/// A misspelling of `w` that only `w` explains, or `None` after a few tries.
pub fn misspell(rng: &mut Rng, w: &str, vocab: &BTreeSet<String>) -> Option<String> {
    if w.chars().count() < 4 || !w.chars().all(|c| c.is_ascii_lowercase()) {
        return None;
    }
    for _ in 0..12 {
        let t = edit(rng, w);
        if t == w || vocab.contains(&t) || distance(&t, w) != 1 {
            continue;
        }
        if vocab.iter().all(|v| v == w || distance(&t, v) >= 3) {
            return Some(t);
        }
    }
    None
}
