//! The case shapes shared by every set: the contract's schema (docs: DIALOGUE-CONTRACT), the
//! held-out README's variant of it (steps as a list, `seconds`, `also_ok`, `one_of`), and the
//! existing corpus's (steps as a string, `refuse` as the words the refusal must hold).

use std::collections::BTreeMap;

use coplan_core::Scene;
use coplan_dialogue::Truth;
use serde::Deserialize;

/// Steps as a list or as one string ("navigate hover:10 return_to_start").
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum StepsField {
    List(Vec<String>),
    Text(String),
}

/// A refusal flag, or the words the refusal's message must contain (the corpus).
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum RefuseField {
    Flag(bool),
    Words(String),
}

/// One instruction case.
#[derive(Debug, Clone, Deserialize)]
pub struct Instruction {
    pub class: String,
    pub scene: String,
    pub instruction: String,
    #[serde(default)]
    pub spoken: bool,
    #[serde(default)]
    pub targets: Option<Vec<String>>,
    #[serde(default)]
    pub one_of: Option<Vec<String>>,
    #[serde(default)]
    pub steps: Option<StepsField>,
    #[serde(default)]
    pub seconds: Option<Vec<f64>>,
    #[serde(default)]
    pub also_ok: Option<Vec<Vec<String>>>,
    #[serde(default)]
    pub refuse: Option<RefuseField>,
    #[serde(default)]
    pub certain: Option<bool>,
    #[serde(default)]
    pub ask: Option<bool>,
    #[serde(default)]
    pub truth: Option<Truth>,
}

impl Instruction {
    pub fn refuses(&self) -> bool {
        matches!(
            self.refuse,
            Some(RefuseField::Flag(true)) | Some(RefuseField::Words(_))
        )
    }

    /// Whether the robot must ask which object: the flag. A `*` target (the corpus's) is any
    /// one of `one_of`, as the corpus test reads it (`tests/corpus.rs`): asking is not needed.
    pub fn asks(&self) -> bool {
        self.ask == Some(true)
    }

    /// The expected object targets, in order (a contract "start" is a return, not an object).
    pub fn object_targets(&self) -> Option<Vec<String>> {
        self.targets
            .as_ref()
            .map(|t| t.iter().filter(|x| *x != "start").cloned().collect())
    }

    /// The expected step names and hover durations, with "navigate" to "start" read as a
    /// return.
    pub fn expected_steps(&self) -> Option<(Vec<String>, Vec<f64>)> {
        let raw: Vec<String> = match self.steps.as_ref()? {
            StepsField::List(l) => l.clone(),
            StepsField::Text(t) => t.split_whitespace().map(str::to_string).collect(),
        };
        let mut targets = self.targets.clone().unwrap_or_default().into_iter();
        let mut steps = Vec::new();
        let mut seconds = self.seconds.clone().unwrap_or_default();
        for s in raw {
            let (name, secs) = match s.split_once(':') {
                Some((n, v)) => (n.to_string(), v.parse::<f64>().ok()),
                None => (s.clone(), None),
            };
            if let Some(v) = secs {
                seconds.push(v);
            }
            if name == "navigate" && targets.next().as_deref() == Some("start") {
                steps.push("return_to_start".to_string());
            } else {
                steps.push(name);
            }
        }
        Some((steps, seconds))
    }
}

/// One answer case.
#[derive(Debug, Clone, Deserialize)]
pub struct AnswerCase {
    pub class: String,
    pub kind: String,
    #[serde(default)]
    pub scene: String,
    #[serde(default)]
    pub objects: Vec<String>,
    #[serde(default)]
    pub candidates: Vec<String>,
    pub answer: String,
    #[serde(default)]
    pub spoken: bool,
    #[serde(default)]
    pub expect: serde_json::Value,
    #[serde(default)]
    pub choice: Option<String>,
    #[serde(default)]
    pub certain: Option<bool>,
    #[serde(default)]
    pub hedged: Option<bool>,
}

/// A set of cases with its scenes.
pub struct Set {
    pub name: &'static str,
    /// The corpus's answer expectations are readings: a clear passable reading may be read back
    /// under the answer rule (it is still right), never the reverse.
    pub readings: bool,
    pub scenes: BTreeMap<String, Scene>,
    pub truths: BTreeMap<String, Truth>,
    pub instructions: Vec<Instruction>,
    pub answers: Vec<AnswerCase>,
}

#[derive(Deserialize)]
struct InstructionFile {
    #[serde(default)]
    truths: BTreeMap<String, Truth>,
    cases: Vec<Instruction>,
}

#[derive(Deserialize)]
struct AnswerFile {
    cases: Vec<AnswerCase>,
}

fn read(path: &str) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// Loads the scenes of a folder, by file stem.
pub fn scenes_in(dir: &str) -> BTreeMap<String, Scene> {
    let mut out = BTreeMap::new();
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{dir}: {e}"))
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    entries.sort();
    for p in entries {
        let stem = p
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("")
            .to_string();
        let text = read(&p.to_string_lossy());
        if let Ok(s) = Scene::from_json(&text) {
            out.insert(stem, s);
        }
    }
    out
}

/// A set from a folder holding instructions.json and answers.json, scenes from `scenes`.
pub fn from_files(name: &'static str, dir: &str, scenes: &str) -> Set {
    let i: InstructionFile = serde_json::from_str(&read(&format!("{dir}/instructions.json")))
        .unwrap_or_else(|e| panic!("{dir}/instructions.json: {e}"));
    let a: AnswerFile = serde_json::from_str(&read(&format!("{dir}/answers.json")))
        .unwrap_or_else(|e| panic!("{dir}/answers.json: {e}"));
    Set {
        name,
        readings: name == "corpus",
        scenes: scenes_in(scenes),
        truths: i.truths,
        instructions: i.cases,
        answers: a.cases,
    }
}

/// A set of answers only (`file`, the answers.json schema), scenes from `scenes`: a helper's own
/// dev cases, written before the reader was changed.
pub fn answers_only(name: &'static str, file: &str, scenes: &str) -> Set {
    let a: AnswerFile = serde_json::from_str(&read(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
    Set {
        name,
        readings: false,
        scenes: scenes_in(scenes),
        truths: BTreeMap::new(),
        instructions: Vec::new(),
        answers: a.cases,
    }
}
