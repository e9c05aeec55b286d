//! `coplan plan`: mode 1 end to end on the terminal, from a truth file, or replayed.

use std::collections::VecDeque;
use std::fs::OpenOptions;
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;
use coplan_core::{PlanLimits, Scene};
use coplan_dialogue::{
    run_session, scene_digest, Config, DialogueError, Event, Human, HumanError, ImmediateHuman,
    KnowledgeBase, LanguageModel, Offline, OpenAi, OpenAiConfig, Outcome, Question, Recorder,
    ScriptedHuman, Speaker, Step, Strategy, Truth,
};
use serde_json::json;

use crate::exit::{plan_error, BadInput, NoSafePath, NotUnderstood};
use crate::files::{load_scene, read_input};
use crate::params::CostArgs;

/// `coplan plan` arguments.
#[derive(Args, Debug)]
pub struct PlanCmd {
    /// The instruction, e.g. "Get the medicine from the box and deliver it to the person".
    /// May be left out with --replay (the recorded one is used).
    instruction: Option<String>,
    /// The scene file (JSON), or - for standard input.
    #[arg(long)]
    scene: PathBuf,
    /// Answer from a scripted truth instead of the terminal: {"items": {item: object id},
    /// "targets": {description: object id}, "passable": {object id: bool}}. The scripted human
    /// answers in words, so the answer interpreter is exercised.
    #[arg(long)]
    answers: Option<PathBuf>,
    /// Print the whole session as JSON: transcript, plan, metrics (and the evaluation against
    /// --answers).
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    session: SessionArgs,
    /// Record the session to this file, by its extension: `.mcap` writes MCAP with ROS 2
    /// messages (every event on /coplan/status, questions on /coplan/question, answers on
    /// /coplan/answer, each leg's path on /coplan/plan; `ros2 bag` and Foxglove open it); any
    /// other name appends JSON lines (scene digest, instruction, every question and answer, the
    /// knowledge base, the plan), flushed after every turn, which --replay reads.
    #[arg(long)]
    record: Option<PathBuf>,
    /// Replay a recorded session: its human answers are given again, in order.
    #[arg(long, conflicts_with = "answers")]
    replay: Option<PathBuf>,
    /// Start from this knowledge base (JSON, as recorded in a session's "kb" events).
    #[arg(long)]
    kb: Option<PathBuf>,
    #[command(flatten)]
    llm: LlmArgs,
}

/// How a dialogue session decides (shared by `plan` and `ros planner`).
#[derive(Args, Debug)]
pub struct SessionArgs {
    /// proposed (ask only what changes the plan), passive (never ask), exhaustive (ask about
    /// every ambiguity and every uncertain object, one question each), or optimistic (assume
    /// uncertain objects passable, ask about the first one on the route, replan).
    #[arg(long, default_value = "proposed", value_parser = crate::params::names::<Strategy>(Strategy::NAMES))]
    pub strategy: Strategy,
    /// Grounding threshold τ: objects with a prior at least this are target candidates.
    #[arg(long, default_value_t = coplan_dialogue::session::DEFAULT_TAU)]
    pub tau: f64,
    #[command(flatten)]
    pub costs: CostArgs,
    #[command(flatten)]
    pub stand_off: crate::params::StandOffArgs,
    /// Seed of the random-choice tool ("any will do").
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

impl SessionArgs {
    /// The session settings, checked.
    pub fn config(&self) -> Result<Config> {
        coplan_dialogue::session::check_tau(self.tau)
            .map_err(|e| BadInput::msg(format!("--{e}")))?;
        Ok(Config {
            strategy: self.strategy,
            tau: self.tau,
            costs: self.costs.costs()?,
            exact_limit: self.costs.exact_limit,
            seed: self.seed,
            limits: self.stand_off.apply(PlanLimits::default())?,
            ..Config::default()
        })
    }
}

/// How to reach a language model (shared by `plan` and `ros planner`).
#[derive(Args, Debug)]
pub struct LlmArgs {
    /// Language backend: offline (rule-based, no network) or openai (any OpenAI-compatible
    /// Chat Completions endpoint).
    #[arg(long, default_value = "offline", value_parser = ["offline", "openai"])]
    pub backend: String,
    /// Base URL of the endpoint, up to /v1 [env: COPLAN_LLM_BASE_URL, else OPENAI_BASE_URL,
    /// else https://api.openai.com/v1].
    #[arg(long)]
    pub base_url: Option<String>,
    /// Model name [env: COPLAN_LLM_MODEL, else gpt-4o-mini].
    #[arg(long)]
    pub model: Option<String>,
    /// API key [env: COPLAN_LLM_API_KEY, else OPENAI_API_KEY].
    #[arg(long)]
    pub api_key: Option<String>,
    /// Time-out of one LLM request, seconds.
    #[arg(long, default_value_t = 60.0)]
    pub llm_timeout: f64,
    /// Most LLM calls per session.
    #[arg(long, default_value_t = 64)]
    pub llm_max_calls: u64,
}

struct FileRecorder {
    file: std::fs::File,
    path: PathBuf,
}

impl Recorder for FileRecorder {
    fn record(&mut self, event: &Event) -> Result<(), DialogueError> {
        let line =
            serde_json::to_string(event).map_err(|e| DialogueError::Record(e.to_string()))?;
        writeln!(self.file, "{line}")
            .and_then(|()| self.file.flush())
            .map_err(|e| DialogueError::Record(format!("{}: {e}", self.path.display())))
    }
}

/// `--record FILE.mcap`: the session as ROS 2 messages (see `RunArgs::record`).
struct McapRecorder {
    rec: Option<coplan_record::Recording>,
}

impl McapRecorder {
    fn write<M: coplan_record::msg::RosType + serde::Serialize>(
        &mut self,
        topic: &str,
        msg: &M,
    ) -> Result<(), DialogueError> {
        match self.rec.as_mut() {
            Some(r) => r
                .write(topic, coplan_record::now_ns(), msg)
                .map_err(|e| DialogueError::Record(e.to_string())),
            None => Ok(()),
        }
    }

    fn finish(&mut self) -> Result<()> {
        match self.rec.take() {
            Some(r) => r.finish().context("finishing the record file"),
            None => Ok(()),
        }
    }
}

impl Recorder for McapRecorder {
    fn record(&mut self, event: &Event) -> Result<(), DialogueError> {
        use coplan_record::msg::{Path as RosPath, StringMsg, Time};
        let text =
            serde_json::to_string(event).map_err(|e| DialogueError::Record(e.to_string()))?;
        match event {
            Event::Turn(t) => {
                let topic = match t.speaker {
                    Speaker::Robot => "/coplan/question",
                    Speaker::Human => "/coplan/answer",
                };
                self.write(
                    topic,
                    &StringMsg {
                        data: t.text.clone(),
                    },
                )?;
            }
            Event::Plan { legs, .. } => {
                for leg in legs {
                    if let Some(p) = &leg.path {
                        let path = RosPath::through(&p.waypoints, 1.0, "map", Time::now());
                        self.write("/coplan/plan", &path)?;
                    }
                }
            }
            _ => {}
        }
        self.write("/coplan/status", &StringMsg { data: text })
    }
}

/// Asks on the terminal: the question on standard error, the answer from standard input.
struct TerminalHuman;

impl ImmediateHuman for TerminalHuman {
    fn answer(&mut self, q: &Question) -> Result<String, HumanError> {
        let mut err = std::io::stderr();
        let _ = write!(err, "robot: {}\nyou: ", q.text);
        let _ = err.flush();
        let mut line = String::new();
        let n = std::io::stdin()
            .lock()
            .read_line(&mut line)
            .map_err(|source| HumanError::Io {
                what: "reading standard input".into(),
                source,
            })?;
        if n == 0 {
            return Err(HumanError::Closed(
                "standard input closed before an answer (use --answers FILE to answer from a file)"
                    .into(),
            ));
        }
        Ok(line.trim().to_string())
    }
}

/// Gives recorded answers again.
struct ReplayHuman {
    answers: VecDeque<String>,
}

impl ImmediateHuman for ReplayHuman {
    fn answer(&mut self, q: &Question) -> Result<String, HumanError> {
        self.answers.pop_front().ok_or_else(|| {
            HumanError::Script(format!(
                "the recording has no more answers, but the robot asks: {}",
                q.text
            ))
        })
    }
}

/// The language model the arguments select.
pub fn model(a: &LlmArgs) -> Result<Box<dyn LanguageModel + Send>> {
    if a.backend == "offline" {
        return Ok(Box::new(Offline::new()));
    }
    let env = |k: &str| std::env::var(k).ok().filter(|v| !v.is_empty());
    let base = a
        .base_url
        .clone()
        .or_else(|| env("COPLAN_LLM_BASE_URL"))
        .or_else(|| env("OPENAI_BASE_URL"))
        .unwrap_or_else(|| "https://api.openai.com/v1".into());
    let model = a
        .model
        .clone()
        .or_else(|| env("COPLAN_LLM_MODEL"))
        .unwrap_or_else(|| "gpt-4o-mini".into());
    let key = a
        .api_key
        .clone()
        .or_else(|| env("COPLAN_LLM_API_KEY"))
        .or_else(|| env("OPENAI_API_KEY"));
    if !a.llm_timeout.is_finite() || a.llm_timeout <= 0.0 {
        return Err(BadInput::msg(format!(
            "--llm-timeout must be a positive number of seconds, got {}",
            a.llm_timeout
        )));
    }
    let mut cfg = OpenAiConfig::new(base, model, key);
    cfg.timeout = std::time::Duration::from_secs_f64(a.llm_timeout);
    cfg.max_calls = a.llm_max_calls;
    Ok(Box::new(OpenAi::new(cfg)))
}

fn load_json<T: serde::de::DeserializeOwned>(path: &Path, what: &str) -> Result<T> {
    let text = read_input(path)?;
    serde_json::from_str(&text).map_err(|e| {
        BadInput::msg(format!(
            "{what} {}: {}",
            path.display(),
            coplan_core::error::json_message(&text, e.to_string())
        ))
    })
}

/// Reads a recording: (instruction, scene digest, human answers in order).
fn read_recording(path: &Path) -> Result<(String, String, VecDeque<String>)> {
    let text = read_input(path)?;
    let r = coplan_dialogue::session::replay::replayed(&text)
        .map_err(|e| BadInput::msg(format!("recording {}: {e}", path.display())))?;
    Ok((r.instruction, r.scene_digest, r.answers.into()))
}

/// The exit code of a dialogue failure: the operator's words the robot could not settle on
/// a target are 4, a target enclosed by certain obstacles 3, other input that cannot be planned
/// 2, everything else (I/O, a backend) 1.
fn classify(e: DialogueError) -> anyhow::Error {
    match e {
        DialogueError::Plan(p @ coplan_core::PlanError::StandOffUnreachable { .. }) => {
            plan_error(p)
        }
        DialogueError::EmptyInstruction
        | DialogueError::NotUnderstood { .. }
        | DialogueError::NoMatch { .. }
        | DialogueError::BadPlan { .. }
        | DialogueError::Plan(_)
        | DialogueError::Policy(_)
        | DialogueError::Scene(_) => BadInput::wrap(e),
        DialogueError::TargetUnresolved { .. }
        | DialogueError::OperatorUnsure { .. }
        | DialogueError::TargetRejected { .. }
        | DialogueError::PlanNotConfirmed { .. } => NotUnderstood(e.to_string()).into(),
        other => anyhow::Error::new(other),
    }
}

/// The instruction (given, or the recording's) and who answers: the recording replayed, the
/// answers file, or the terminal.
fn dialogue_human<'s>(
    a: &PlanCmd,
    scene: &'s Scene,
    truth: &Option<Truth>,
) -> Result<(String, Box<dyn Human + 's>)> {
    let chosen: (String, Box<dyn Human + 's>) = match &a.replay {
        Some(p) => {
            let (instr, digest, answers) = read_recording(p)?;
            if digest != scene_digest(scene) {
                return Err(BadInput::msg(format!(
                    "recording {} was made on another scene ({digest}, this one is {})",
                    p.display(),
                    scene_digest(scene)
                )));
            }
            (
                a.instruction.clone().unwrap_or(instr),
                Box::new(ReplayHuman { answers }),
            )
        }
        None => {
            let instr = a.instruction.clone().ok_or_else(|| {
                BadInput::msg("give the instruction, e.g. coplan plan --scene S.json \"get the medicine from the box and deliver it to the person\"".into())
            })?;
            match &truth {
                Some(t) => (instr, Box::new(ScriptedHuman::new(t.clone(), scene))),
                None => (instr, Box::new(TerminalHuman)),
            }
        }
    };
    Ok(chosen)
}

/// The `--record` file: MCAP for a `.mcap` name, else JSON lines appended to.
fn open_record(a: &PlanCmd) -> Result<(Option<McapRecorder>, Option<FileRecorder>)> {
    let mut mcap: Option<McapRecorder> = None;
    let mut lines: Option<FileRecorder> = None;
    match &a.record {
        Some(p) if p.extension().is_some_and(|e| e == "mcap") => {
            let rec = coplan_record::Recording::create(p).map_err(BadInput::wrap)?;
            mcap = Some(McapRecorder { rec: Some(rec) });
        }
        Some(p) => {
            lines = Some(FileRecorder {
                file: OpenOptions::new()
                    .create(true)
                    .append(true)
                    .open(p)
                    .with_context(|| format!("opening the record file {}", p.display()))?,
                path: p.clone(),
            })
        }
        None => {}
    }
    Ok((mcap, lines))
}

/// Runs `coplan plan`.
pub fn plan(a: &PlanCmd) -> Result<()> {
    let scene: Scene = load_scene(&a.scene)?;
    let config = a.session.config()?;
    let truth: Option<Truth> = match &a.answers {
        Some(p) => {
            let t: Truth = load_json(p, "answers file")?;
            t.validate(&scene)
                .map_err(|e| BadInput::msg(format!("answers file {}: {e}", p.display())))?;
            Some(t)
        }
        None => None,
    };
    let kb: KnowledgeBase = match &a.kb {
        Some(p) => load_json(p, "knowledge base")?,
        None => KnowledgeBase::default(),
    };
    let (instruction, mut human) = dialogue_human(a, &scene, &truth)?;
    let (mut mcap, mut lines) = open_record(a)?;
    let mut none = coplan_dialogue::NoRecord;
    let recorder: &mut dyn Recorder = match (mcap.as_mut(), lines.as_mut()) {
        (Some(m), _) => m,
        (None, Some(l)) => l,
        (None, None) => &mut none,
    };
    let mut llm = model(&a.llm)?;
    let outcome = run_session(
        &scene,
        &instruction,
        llm.as_mut(),
        human.as_mut(),
        recorder,
        config,
        kb,
    );
    // The MCAP file gets its summary and footer whatever the session's end.
    if let Some(m) = mcap.as_mut() {
        m.finish()?;
    }
    let outcome = outcome.map_err(classify)?;
    let evaluation = truth
        .as_ref()
        .map(|t| coplan_dialogue::session::evaluate_with(&scene, &outcome, t, config.limits));
    if a.json {
        let mut v = serde_json::to_value(&outcome).context("encoding the outcome")?;
        v["metrics"]["queries"] = json!(outcome.metrics.queries());
        if let Some(e) = evaluation {
            v["evaluation"] = serde_json::to_value(e).context("encoding the evaluation")?;
        }
        crate::files::print(&v)?;
    } else {
        // A scripted or replayed dialogue did not appear on the terminal: print it.
        print_text(
            &outcome,
            evaluation.as_ref(),
            a.answers.is_some() || a.replay.is_some(),
        )?;
    }
    if let Some(note) = &outcome.note {
        eprintln!("coplan: {note}");
    }
    let missing: Vec<String> = outcome
        .legs
        .iter()
        .enumerate()
        .filter(|(_, l)| l.path.is_none())
        .map(|(i, l)| format!("leg {} ({} → {})", i + 1, l.from, l.to))
        .collect();
    if !missing.is_empty() {
        return Err(NoSafePath(format!("no safe path for {}", missing.join(", "))).into());
    }
    Ok(())
}

/// How a target was settled, in plain words.
fn how_in_words(how: &str) -> String {
    match how {
        "unique" => "the only match in the map".into(),
        "knowledge" => "known from your earlier answers".into(),
        "question" => "you told me".into(),
        "random" => "chosen at random: you said any will do".into(),
        "most probable" => "the most likely match (passive: no question asked)".into(),
        other => match other.strip_prefix("tool:") {
            Some(t) => format!("the {t} one"),
            None => other.into(),
        },
    }
}

/// A plan step in plain words.
fn step_in_words(s: &Step) -> String {
    match s {
        Step::Navigate { target } => format!("fly to {}", target.text),
        Step::PickUp { item } => format!("pick up the {item}"),
        Step::DropOff { items } => format!("drop off the {}", items.join(" and the ")),
        Step::ReturnToStart => "fly back to the start".into(),
        Step::Hover { seconds: None } => "hover".into(),
        Step::Hover { seconds: Some(t) } => format!("hover for {t} s"),
        Step::Land => "land".into(),
    }
}

fn count(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

fn print_text(
    o: &Outcome,
    e: Option<&coplan_dialogue::Evaluation>,
    transcript: bool,
) -> Result<()> {
    let mut s = String::new();
    let steps: Vec<String> = o.prototype.steps.iter().map(step_in_words).collect();
    s.push_str(&format!("Plan: {}.\n", steps.join(", then ")));
    for t in &o.targets {
        s.push_str(&format!(
            "  {} is {} ({})\n",
            t.description,
            t.object,
            how_in_words(&t.how)
        ));
    }
    for (id, p) in &o.route {
        s.push_str(&format!(
            "  {id}: {} (you said so)\n",
            if *p {
                "may be flown through"
            } else {
                "avoided"
            }
        ));
    }
    for (i, l) in o.legs.iter().enumerate() {
        match &l.path {
            Some(p) => {
                let wps: Vec<String> = p
                    .waypoints
                    .iter()
                    .map(|w| format!("({:.2}, {:.2})", w[0], w[1]))
                    .collect();
                let through = if p.hypothesis.is_empty() {
                    String::new()
                } else {
                    format!(", through {}", p.hypothesis.join(", "))
                };
                s.push_str(&format!(
                    "  leg {}: {} → {}: {:.2} m{through}: {}\n",
                    i + 1,
                    l.from,
                    l.to,
                    p.length,
                    wps.join(" ")
                ));
            }
            None => s.push_str(&format!(
                "  leg {}: {} → {}: no safe path\n",
                i + 1,
                l.from,
                l.to
            )),
        }
    }
    if transcript && o.transcript.len() > 1 {
        s.push_str("Dialogue:\n");
        for t in &o.transcript[1..] {
            let who = match t.speaker {
                Speaker::Robot => "robot",
                Speaker::Human => "you",
            };
            s.push_str(&format!("  {who}: {}\n", t.text));
        }
    }
    let m = &o.metrics;
    let asked: std::collections::BTreeSet<&str> =
        o.kb.passable
            .keys()
            .chain(&o.kb.unknown)
            .map(String::as_str)
            .collect();
    s.push_str(&format!(
        "Asked {} ({} about targets, {} about obstacles{}); interaction cost {}.\n",
        count(m.queries(), "question", "questions"),
        m.target_queries,
        m.traversability_queries,
        if asked.is_empty() {
            String::new()
        } else {
            format!(": {}", asked.into_iter().collect::<Vec<_>>().join(", "))
        },
        m.interaction_cost
    ));
    if let Some(e) = e {
        s.push_str(&format!(
            "Against the answers file: targets {}, path {}: {}.\n",
            if e.targets_correct { "right" } else { "WRONG" },
            if e.safe { "safe" } else { "UNSAFE" },
            if e.success { "success" } else { "failure" }
        ));
    }
    let mut out = std::io::stdout().lock();
    match out.write_all(s.as_bytes()).and_then(|()| out.flush()) {
        Err(err) if err.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => r.context("writing standard output"),
    }
}
