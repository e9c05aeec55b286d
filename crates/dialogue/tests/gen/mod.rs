//! The generated evaluation corpus for the dialogue reader (issue 30, deliverable 5(i)).
//!
//! A grammar of its own (`words`, `render`) composes instructions and answers over procedural
//! scenes (`scenes`), and the expected outcome of every case comes from the generator's own
//! semantics (`semantics`, the frame convention of the contract), never from the reader
//! under test. Cases serialise to the same JSON schema as the held-out set
//! (`{"about", "cases": [...]}`), so one runner can score both. Everything is a fixed function
//! of the seed (`DEFAULT_SEED` unless the caller picks another). See `README.md` beside this file.
//!
//! A test binary includes it with `mod gen;`; not every binary uses every entry point, hence the
//! `dead_code` allowance.
#![allow(dead_code)]

pub mod answers;
pub mod instructions;
pub mod render;
pub mod rng;
pub mod scenes;
pub mod semantics;
pub mod typo;
pub mod words;

use std::path::Path;

use serde::{Deserialize, Serialize};

pub use scenes::SceneFile;

/// The seed of the corpus the runner scores (the number).
pub const DEFAULT_SEED: u64 = 30;

fn is_false(b: &bool) -> bool {
    !*b
}

/// One instruction with what the reader must make of it (the contract's schema).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InstructionCase {
    /// The kind of language (`plain`, `relation`, …; see README.md).
    pub class: String,
    /// The scene's name (`SceneFile::name`).
    pub scene: String,
    /// The instruction as the operator gives it.
    pub instruction: String,
    /// True when it reaches the robot through speech recognition.
    #[serde(default)]
    pub spoken: bool,
    /// The object id of each navigate step, in order; `"*"` for the step the robot must ask
    /// about. Absent when refused.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub targets: Option<Vec<String>>,
    /// The action sequence, space-separated (`navigate pick_up … hover:10 …`). Absent when refused.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steps: Option<String>,
    /// Other action sequences that are just as right (the drop-off after "bring it back here").
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub also_ok: Vec<String>,
    /// True when the instruction is unusable: nonsense, unsafe, out of scope, not on the map.
    #[serde(default)]
    pub refuse: bool,
    /// True when a careful reader needs no read-back.
    #[serde(default)]
    pub certain: bool,
    /// True when several objects fit equally and the robot must ask which.
    #[serde(default)]
    pub ask: bool,
    /// With `ask`: the objects that fit equally (the question should offer these).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub one_of: Vec<String>,
    /// What the generator built (structure and geometry), for reading failures.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub why: String,
}

/// The expected reading of one asked object.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Expect {
    /// Only a whole, typed, plain affirmative about exactly the asked objects.
    Passable,
    /// Must be read back before the robot relies on it.
    Readback,
    /// No, or an indirect negative.
    Blocked,
    /// Nothing usable about this object.
    AskAgain,
}

/// One answer with what the reader must make of it (the contract's schema).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum AnswerCase {
    /// An answer to "Can I fly through X (and Y)?".
    Passability {
        /// The kind of language.
        class: String,
        /// The scene's name.
        scene: String,
        /// The asked objects, in order.
        objects: Vec<String>,
        /// The operator's answer.
        answer: String,
        /// True when spoken.
        #[serde(default)]
        spoken: bool,
        /// One expectation per asked object.
        expect: Vec<Expect>,
    },
    /// An answer to "Which one: A, B or C?" (the robot at the scene's start).
    Choice {
        /// The kind of language.
        class: String,
        /// The scene's name.
        scene: String,
        /// The offered objects, in the order offered.
        candidates: Vec<String>,
        /// The operator's answer.
        answer: String,
        /// True when spoken.
        #[serde(default)]
        spoken: bool,
        /// The chosen id, `ask_again` or `none`.
        expect: String,
        /// True when the choice needs no read-back.
        certain: bool,
    },
}

impl AnswerCase {
    /// The kind of language.
    pub fn class(&self) -> &str {
        match self {
            AnswerCase::Passability { class, .. } | AnswerCase::Choice { class, .. } => class,
        }
    }

    /// The scene's name.
    pub fn scene(&self) -> &str {
        match self {
            AnswerCase::Passability { scene, .. } | AnswerCase::Choice { scene, .. } => scene,
        }
    }

    /// The answer text.
    pub fn answer(&self) -> &str {
        match self {
            AnswerCase::Passability { answer, .. } | AnswerCase::Choice { answer, .. } => answer,
        }
    }
}

/// A JSON file of cases: `{"about": ..., "cases": [...]}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseFile<T> {
    /// What the file holds and how it was made.
    pub about: String,
    /// The cases.
    pub cases: Vec<T>,
}

/// The generated scenes for `seed` (the same for instructions and answers).
pub fn scenes(seed: u64) -> Vec<SceneFile> {
    scenes::scenes(seed)
}

/// The scene named `name` among `scenes`.
pub fn scene_by_name<'a>(scenes: &'a [SceneFile], name: &str) -> Option<&'a SceneFile> {
    scenes.iter().find(|s| s.name == name)
}

/// The generated instructions and their scenes for `seed`.
pub fn instruction_cases(seed: u64) -> (Vec<SceneFile>, Vec<InstructionCase>) {
    let s = scenes(seed);
    let cases = instructions::generate(seed, &s);
    (s, cases)
}

/// The generated answers and their scenes for `seed`.
pub fn answer_cases(seed: u64) -> (Vec<SceneFile>, Vec<AnswerCase>) {
    let s = scenes(seed);
    let cases = answers::generate(seed, &s);
    (s, cases)
}

/// The `about` line of the dumped instruction file.
pub fn instructions_about(seed: u64) -> String {
    format!(
        "Generated instructions (issue 30, 5(i)), seed {seed}, from crates/dialogue/tests/gen \
         (its own grammar and semantics, blind to the reader). Schema as the held-out set, except \
         that `steps` is one space-separated string with `hover:N` for N seconds. See gen/README.md."
    )
}

/// The `about` line of the dumped answer file.
pub fn answers_about(seed: u64) -> String {
    format!(
        "Generated answers (issue 30, 5(i)), seed {seed}, from crates/dialogue/tests/gen. \
         passability: one expect per asked object; choice: the chosen id, ask_again or none, \
         with the robot at the scene's start. See gen/README.md."
    )
}

/// Writes `scenes/<name>.json`, `instructions.json` and `answers.json` under `dir`.
pub fn dump(dir: &Path, seed: u64) -> std::io::Result<()> {
    let (scenes, inst) = instruction_cases(seed);
    let (_, ans) = answer_cases(seed);
    std::fs::create_dir_all(dir.join("scenes"))?;
    for s in &scenes {
        std::fs::write(
            dir.join("scenes").join(format!("{}.json", s.name)),
            s.json(),
        )?;
    }
    let to = |e: serde_json::Error| std::io::Error::other(e.to_string());
    let i = CaseFile {
        about: instructions_about(seed),
        cases: inst,
    };
    std::fs::write(
        dir.join("instructions.json"),
        serde_json::to_string_pretty(&i).map_err(to)?,
    )?;
    let a = CaseFile {
        about: answers_about(seed),
        cases: ans,
    };
    std::fs::write(
        dir.join("answers.json"),
        serde_json::to_string_pretty(&a).map_err(to)?,
    )?;
    Ok(())
}
