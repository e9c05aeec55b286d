//! Tallies per set and kind of language, the figures, and the table in Markdown.

use std::collections::BTreeMap;

/// Counts for one kind (or one whole set).
#[derive(Debug, Default, Clone, Copy)]
pub struct Tally {
    pub instructions: usize,
    pub instructions_right: usize,
    pub valid: usize,
    pub valid_refused: usize,
    pub certain: usize,
    pub certain_read_back: usize,
    pub wrong_unread: usize,
    pub answers: usize,
    pub answers_right: usize,
    pub unsafe_: usize,
}

impl Tally {
    pub fn add(&mut self, o: &Tally) {
        self.instructions += o.instructions;
        self.instructions_right += o.instructions_right;
        self.valid += o.valid;
        self.valid_refused += o.valid_refused;
        self.certain += o.certain;
        self.certain_read_back += o.certain_read_back;
        self.wrong_unread += o.wrong_unread;
        self.answers += o.answers;
        self.answers_right += o.answers_right;
        self.unsafe_ += o.unsafe_;
    }
}

/// Per kind, in name order.
pub type Kinds = BTreeMap<String, Tally>;

pub fn total(k: &Kinds) -> Tally {
    let mut t = Tally::default();
    for v in k.values() {
        t.add(v);
    }
    t
}

pub fn pct(n: usize, d: usize) -> f64 {
    if d == 0 {
        0.0
    } else {
        100.0 * n as f64 / d as f64
    }
}

fn cell(n: usize, d: usize) -> String {
    if d == 0 {
        "–".into()
    } else {
        format!("{n}/{d} ({:.0} %)", pct(n, d))
    }
}

/// The Markdown table of one set.
pub fn markdown(set: &str, k: &Kinds) -> String {
    let mut s = format!(
        "\n**{set}**\n\n| kind | instructions right | valid refused | certain read back | wrong route unread | answers right | unsafe |\n| --- | --- | --- | --- | --- | --- | --- |\n"
    );
    let t = total(k);
    for (name, v) in k
        .iter()
        .map(|(n, v)| (n.as_str(), v))
        .chain([("**all**", &t)])
    {
        s.push_str(&format!(
            "| {name} | {} | {} | {} | {} | {} | {} |\n",
            cell(v.instructions_right, v.instructions),
            cell(v.valid_refused, v.valid),
            cell(v.certain_read_back, v.certain),
            if v.instructions == 0 {
                "–".into()
            } else {
                v.wrong_unread.to_string()
            },
            cell(v.answers_right, v.answers),
            if v.answers == 0 {
                "–".into()
            } else {
                v.unsafe_.to_string()
            },
        ));
    }
    s
}
