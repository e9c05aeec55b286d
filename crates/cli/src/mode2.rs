//! `coplan intent` and `coplan sim`: mode 2 on the command line.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;
use coplan_core::escalate::EscalationParams;
use coplan_core::intent::{IntentBelief, Policy};
use coplan_core::wire::IntentReport;
use coplan_sim::{run_episode, Episode, HumanModel, Layout, Pattern, StepRecord};
use serde_json::json;

use crate::exit::BadInput;
use crate::files::read_input;
use crate::params::IntentArgs;

/// `coplan intent` arguments.
#[derive(Args, Debug)]
pub struct IntentCmd {
    /// The layout (JSON, see docs/layout-format.md), or - for standard input.
    #[arg(long)]
    layout: PathBuf,
    /// The human trajectory: CSV with header `t,x,y,completed` (`completed` lists finished task
    /// ids separated by `;`, may be empty), as `coplan sim --human-trajectory` writes it; the
    /// trace of `coplan sim --trace` is read too (its human columns).
    #[arg(long)]
    trajectory: PathBuf,
    #[command(flatten)]
    intent: IntentArgs,
}

/// `coplan sim` arguments.
#[derive(Args, Debug)]
pub struct SimCmd {
    /// The layout (JSON), or - for standard input.
    #[arg(long)]
    layout: PathBuf,
    /// The human's behaviour: rational-a (independent tasks first), rational-b (cooperative
    /// first) or ambiguous (a decoy, a hesitation, then a plan).
    #[arg(long, value_parser = crate::params::names::<Pattern>(Pattern::NAMES))]
    human: Pattern,
    /// The operator profile: 1 (0.8 m/s, 0.4 s reaction, low heading noise) or 2 (0.6 m/s,
    /// 0.8 s reaction, more noise).
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=2))]
    operator: u8,
    /// The robot's policy: proposed (the paper's intent-aware rules), noncoop (the nearest
    /// task, no intent model) or lookahead (the task that finishes everything soonest in
    /// expectation under the belief; beyond the paper, see docs/intent.md).
    #[arg(long, value_parser = crate::params::names::<Policy>(Policy::NAMES))]
    policy: Policy,
    /// What the simulated human knows: omniscient (every completion at once), sight (learns a
    /// task is done only within 2.5 m of it) or give-way (defers an independent task the robot
    /// heads for and is clearly closer to).
    #[arg(long, default_value = "omniscient", value_parser = crate::params::names::<HumanModel>(HumanModel::NAMES))]
    human_model: HumanModel,
    /// Seed of the human model.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Write every step (positions, targets, belief, task status) to this CSV file.
    #[arg(long)]
    trace: Option<PathBuf>,
    /// Write the human's trajectory to this CSV file in the format `coplan intent` reads
    /// (`t,x,y,completed`).
    #[arg(long)]
    human_trajectory: Option<PathBuf>,
    /// Record the episode as the ROS 2 bridge would carry it, by the file's extension: `.mcap`
    /// (MCAP with ROS 2 schemas: /coplan/robot_pose and /coplan/human_pose as
    /// geometry_msgs/PoseStamped every step, /coplan/intent and /coplan/task_status as
    /// std_msgs/String JSON; `ros2 bag` and Foxglove open it) or `.jsonl` (the same messages as
    /// JSON lines). Log times are simulated time.
    #[arg(long)]
    record: Option<PathBuf>,
    #[command(flatten)]
    intent: IntentArgs,
    #[command(flatten)]
    ask: AskArgs,
}

/// Beyond the paper: when the robot asks the human which task it is taking (docs/intent.md),
/// the same flags on `sim`, `bench mode2` and `ros planner`.
#[derive(clap::Args, Debug)]
pub struct AskRuleArgs {
    /// Let the robot ask one question when the motion cues stay ambiguous and knowing the
    /// human's target saves more time than the question costs (docs/intent.md).
    #[arg(long)]
    pub ask: bool,
    /// With --ask: the price of a question, seconds of the operator's distraction.
    #[arg(long, default_value_t = EscalationParams::default().question_cost, requires = "ask")]
    question_cost: f64,
    /// With --ask: the expected seconds until the answer comes (added to the price).
    #[arg(long, default_value_t = EscalationParams::default().response_delay, requires = "ask")]
    pub response_delay: f64,
    /// With --ask: the shortest time between two questions, seconds.
    #[arg(long, default_value_t = EscalationParams::default().cooldown, requires = "ask")]
    ask_cooldown: f64,
    /// With --ask: how long the belief must stay below τ_intent before a question, seconds.
    #[arg(long, default_value_t = EscalationParams::default().min_dwell, requires = "ask")]
    ask_min_dwell: f64,
}

impl AskRuleArgs {
    /// The rule's parameters, `None` without `--ask`; out-of-range values are bad input naming
    /// the flag.
    pub fn params(&self) -> Result<Option<EscalationParams>> {
        if !self.ask {
            return Ok(None);
        }
        let p = EscalationParams {
            question_cost: self.question_cost,
            response_delay: self.response_delay,
            cooldown: self.ask_cooldown,
            min_dwell: self.ask_min_dwell,
            ..EscalationParams::default()
        };
        p.validate().map_err(|f| {
            let flag = match f {
                "question_cost" => "--question-cost",
                "response_delay" => "--response-delay",
                "cooldown" => "--ask-cooldown",
                "min_dwell" => "--ask-min-dwell",
                other => other,
            };
            BadInput::msg(format!("{flag}: out of range (a number of seconds ≥ 0)"))
        })?;
        Ok(Some(p))
    }
}

/// `coplan sim`'s asking flags: the rule's, and how the simulated human answers.
#[derive(clap::Args, Debug)]
pub struct AskArgs {
    #[command(flatten)]
    rule: AskRuleArgs,
    /// With --ask: the probability that the simulated human names another task than the one it
    /// will do (it answers with its real next task, after the response delay, at half speed).
    #[arg(long, default_value_t = 0.0, requires = "ask")]
    ask_wrong: f64,
    /// With --ask: the simulated human says "I don't know yet" while it has not decided.
    #[arg(long, requires = "ask")]
    ask_dont_know: bool,
}

impl AskArgs {
    /// The settings, `None` without `--ask`.
    pub fn asking(&self) -> Result<Option<coplan_sim::Asking>> {
        Ok(self.rule.params()?.map(|rule| coplan_sim::Asking {
            rule,
            wrong: self.ask_wrong,
            dont_know_while_undecided: self.ask_dont_know,
            ..Default::default()
        }))
    }
}

/// One simulated step as the ROS 2 bridge's messages (see `SimCmd::record`); the task status
/// only when it changes, as the ROS simulator publishes it.
fn record_step(
    r: &mut coplan_record::Recording,
    s: &StepRecord,
    ids: &[String],
    last_completed: &mut Option<Vec<bool>>,
) -> Result<(), coplan_record::RecordError> {
    use coplan_record::msg::{PoseStamped, StringMsg, Time};
    let ns = (s.t.max(0.0) * 1e9).round() as u64;
    let stamp = Time::default().plus(s.t);
    r.write(
        "/coplan/robot_pose",
        ns,
        &PoseStamped::at(s.robot, 1.0, 0.0, "map", stamp),
    )?;
    r.write(
        "/coplan/human_pose",
        ns,
        &PoseStamped::at(s.human, 0.0, 0.0, "map", stamp),
    )?;
    let done: Vec<&str> = ids
        .iter()
        .zip(&s.completed)
        .filter(|(_, c)| **c)
        .map(|(id, _)| id.as_str())
        .collect();
    // The payload of the planner's `intent` topic: the report, with the stamp and completions.
    let report = coplan_core::wire::IntentReport::new(ids, &s.belief).with_robot(
        ids,
        s.robot_target,
        s.reason,
    );
    let mut intent = serde_json::to_value(report).unwrap_or_default();
    intent["stamp"] = json!(s.t);
    intent["completed"] = json!(done);
    r.write(
        "/coplan/intent",
        ns,
        &StringMsg {
            data: intent.to_string(),
        },
    )?;
    if last_completed.as_ref() != Some(&s.completed) {
        *last_completed = Some(s.completed.clone());
        r.write(
            "/coplan/task_status",
            ns,
            &StringMsg {
                data: json!({"t": s.t, "completed": done}).to_string(),
            },
        )?;
    }
    Ok(())
}

/// Reads a layout file.
pub fn load_layout(path: &Path) -> Result<Layout> {
    let text = read_input(path)?;
    Layout::from_json(&text)
        .map_err(BadInput::wrap)
        .with_context(|| format!("layout {}", path.display()))
}

/// Runs `coplan intent`.
pub fn intent(a: &IntentCmd) -> Result<()> {
    let params = a.intent.params()?;
    let layout = load_layout(&a.layout)?;
    let text = read_input(&a.trajectory)?;
    let rows = coplan_sim::trajectory::parse(&text, &layout)
        .map_err(BadInput::wrap)
        .with_context(|| format!("trajectory {}", a.trajectory.display()))?;
    let pos: Vec<_> = layout.tasks.iter().map(|t| t.pos).collect();
    let mut belief = IntentBelief::new(&pos, params);
    let mut out = std::io::stdout().lock();
    let mut prev_t: Option<f64> = None;
    let ids: Vec<String> = layout.tasks.iter().map(|t| t.id.clone()).collect();
    for r in &rows {
        let dt = prev_t.map_or(0.0, |p| r.t - p);
        prev_t = Some(r.t);
        belief.update(r.pos, dt, &r.completed);
        let report = IntentReport::new(&ids, belief.probabilities());
        let mut line = serde_json::to_value(&report).context("encoding the belief")?;
        line["t"] = json!(r.t);
        if let Err(e) = writeln!(out, "{line}") {
            if e.kind() == std::io::ErrorKind::BrokenPipe {
                return Ok(());
            }
            return Err(e).context("writing standard output");
        }
    }
    Ok(())
}

/// One step of the `--trace` CSV.
fn trace_row(s: &StepRecord, ids: &[&str]) -> String {
    let name = |o: Option<usize>| o.map_or("", |i| ids[i]);
    let mut line = format!(
        "{:.2},{:.4},{:.4},{:.4},{:.4},{},{},{}",
        s.t,
        s.robot[0],
        s.robot[1],
        s.human[0],
        s.human[1],
        name(s.robot_target),
        s.reason.name(),
        name(s.human_goal)
    );
    for p in &s.belief {
        line.push_str(&format!(",{p:.5}"));
    }
    let done: Vec<&str> = s
        .completed
        .iter()
        .enumerate()
        .filter(|(_, &c)| c)
        .map(|(i, _)| ids[i])
        .collect();
    line.push(',');
    line.push_str(&done.join(";"));
    line
}

/// A file `coplan sim` writes, buffered.
type Out = std::io::BufWriter<std::fs::File>;

/// The files `coplan sim` writes as the episode runs: the trace, the human's trajectory and
/// the recording, each when asked for.
struct SimWriters {
    trace: Option<Out>,
    human: Option<Out>,
    rec: Option<coplan_record::Recording>,
}

impl SimWriters {
    /// Creates the files asked for, with the CSV headers.
    fn open(a: &SimCmd, layout: &Layout) -> Result<SimWriters> {
        let create = |path: &Path, what: &str| -> Result<Out> {
            std::fs::File::create(path)
                .map(std::io::BufWriter::new)
                .with_context(|| format!("creating {what} {}", path.display()))
        };
        let mut trace = a.trace.as_deref().map(|p| create(p, "trace")).transpose()?;
        let mut human = a
            .human_trajectory
            .as_deref()
            .map(|p| create(p, "human trajectory"))
            .transpose()?;
        if let Some(w) = trace.as_mut() {
            let mut header =
                String::from("t,robot_x,robot_y,human_x,human_y,robot_target,reason,human_goal");
            for t in &layout.tasks {
                header.push_str(&format!(",p_{}", t.id));
            }
            header.push_str(",completed");
            writeln!(w, "{header}").context("writing the trace")?;
        }
        if let Some(w) = human.as_mut() {
            writeln!(w, "{}", coplan_sim::trajectory::HEADER).context("writing the trajectory")?;
        }
        let rec = a
            .record
            .as_deref()
            .map(coplan_record::Recording::create)
            .transpose()
            .map_err(BadInput::wrap)?;
        Ok(SimWriters { trace, human, rec })
    }

    /// Whether any file is written.
    fn any(&self) -> bool {
        self.trace.is_some() || self.human.is_some() || self.rec.is_some()
    }

    /// Runs the episode, writing every step to the files: the result, or the first write error.
    fn run(&mut self, ep: &Episode, layout: &Layout) -> Result<coplan_sim::EpisodeResult> {
        let ids: Vec<&str> = layout.tasks.iter().map(|t| t.id.as_str()).collect();
        let writing = self.any();
        let SimWriters { trace, human, rec } = self;
        let mut err: Option<std::io::Error> = None;
        let mut rec_err: Option<coplan_record::RecordError> = None;
        let mut last_completed: Option<Vec<bool>> = None;
        let task_ids: Vec<String> = layout.tasks.iter().map(|t| t.id.clone()).collect();
        let mut write = |s: &StepRecord| {
            if let (Some(r), None) = (rec.as_mut(), rec_err.as_ref()) {
                if let Err(e) = record_step(r, s, &task_ids, &mut last_completed) {
                    rec_err = Some(e);
                }
            }
            if err.is_some() {
                return;
            }
            if let Some(w) = trace.as_mut() {
                if let Err(e) = writeln!(w, "{}", trace_row(s, &ids)) {
                    err = Some(e);
                }
            }
            if let Some(w) = human.as_mut() {
                let sample = coplan_sim::trajectory::Sample {
                    t: s.t,
                    pos: s.human,
                    completed: s.completed.clone(),
                };
                if let Err(e) = writeln!(w, "{}", coplan_sim::trajectory::row(&sample, layout)) {
                    err = Some(e);
                }
            }
        };
        let result = if writing {
            run_episode(ep, Some(&mut write))
        } else {
            run_episode(ep, None)
        };
        let flushed = [trace.as_mut(), human.as_mut()]
            .into_iter()
            .flatten()
            .try_for_each(|w| w.flush());
        if let Some(e) = err.or(flushed.err()) {
            return Err(e).context("writing the trace or trajectory");
        }
        if let Some(e) = rec_err {
            return Err(e).context("writing the record file");
        }
        if let Some(r) = rec.take() {
            r.finish().context("finishing the record file")?;
        }
        Ok(result)
    }
}

/// The questions an episode asked, by task id, with their answers.
fn asked_json(result: &coplan_sim::EpisodeResult, layout: &Layout) -> Vec<serde_json::Value> {
    let name = |i: Option<usize>| i.map(|i| layout.tasks[i].id.clone());
    result
        .questions
        .iter()
        .map(|q| {
            let [a, b] = q.ask.tasks();
            let about: Vec<String> = [name(a), name(b)].into_iter().flatten().collect();
            let answer = match q.reply {
                Some(coplan_core::escalate::Reply::Taking(i)) => json!({ "taking": name(Some(i)) }),
                Some(coplan_core::escalate::Reply::NotTaking(i)) => json!({ "not": name(Some(i)) }),
                Some(coplan_core::escalate::Reply::DontKnow) => json!("don't know"),
                None => json!(null),
            };
            json!({"t": q.t, "about": about, "saving": q.saving, "answer": answer})
        })
        .collect()
}

/// The posterior over the human's behaviour at the end of the episode, by hypothesis name
/// (`null` when the coordinator keeps none).
fn knowledge_json(post: &[f64]) -> serde_json::Value {
    if post.is_empty() {
        return serde_json::Value::Null;
    }
    let names = coplan_core::knowledge::NAMES;
    serde_json::Value::Object(
        names
            .iter()
            .zip(post)
            .map(|(n, p)| (n.to_string(), json!(p)))
            .collect(),
    )
}

/// Runs `coplan sim`.
pub fn sim(a: &SimCmd) -> Result<()> {
    let params = a.intent.params()?;
    let layout = load_layout(&a.layout)?;
    if layout.is_team() {
        return sim_team(a, &layout, params);
    }
    let pattern = a.human;
    let asking = a.ask.asking()?;
    let ep = Episode::new(&layout, pattern, a.operator, a.policy, a.seed)
        .and_then(|e| e.with_intent(params))
        .map(|e| e.with_human_model(a.human_model))
        .and_then(|e| match asking {
            Some(k) => e.with_asking(k),
            None => Ok(e),
        })
        .map_err(BadInput::wrap)
        .with_context(|| format!("layout {}", a.layout.display()))?;
    let started = std::time::Instant::now();
    let result = SimWriters::open(a, &layout)?.run(&ep, &layout)?;
    let wall = started.elapsed().as_secs_f64();
    let tasks: Vec<_> = result
        .completions
        .iter()
        .map(|c| json!({"id": layout.tasks[c.task].id, "time": c.time, "by": c.by.name()}))
        .collect();
    let v = json!({
        "layout": layout.name,
        "human": pattern.name(),
        "operator": a.operator,
        "policy": a.policy.name(),
        "human_model": a.human_model.name(),
        "evidence": params.evidence.name(),
        "seed": a.seed,
        "completion_time": result.completion_time,
        "timed_out": result.timed_out,
        "total_distance": result.total_distance,
        "robot_distance": result.robot_distance,
        "human_distance": result.human_distance,
        "tasks": tasks,
        "intent": {
            "avg_true_prob": result.intent.avg_true_prob,
            "top1": result.intent.top1,
            "steps": result.intent.steps,
        },
        "questions": result.questions.len(),
        "asked": asked_json(&result, &layout),
        "knowledge": knowledge_json(&result.knowledge),
        "steps": result.steps,
        "realtime_factor": if wall > 0.0 { result.completion_time / wall } else { f64::INFINITY },
    });
    crate::files::print(&v)?;
    if result.timed_out {
        eprintln!(
            "coplan: the episode reached its time limit of {} s with {} of {} tasks done",
            layout.time_limit,
            result.completions.len(),
            layout.tasks.len()
        );
    }
    Ok(())
}

/// `coplan sim` on a team layout (several humans or robots, beyond the paper): the team
/// simulator's result as JSON. The per-step files and asking are one-human features.
fn sim_team(a: &SimCmd, layout: &Layout, params: coplan_core::intent::IntentParams) -> Result<()> {
    let unsupported = [
        ("--trace", a.trace.is_some()),
        ("--human-trajectory", a.human_trajectory.is_some()),
        ("--record", a.record.is_some()),
        ("--ask", a.ask.asking()?.is_some()),
    ];
    if let Some((flag, _)) = unsupported.iter().find(|(_, on)| *on) {
        return Err(BadInput::msg(format!(
            "{flag}: not available for a team layout (several humans or robots) yet"
        )));
    }
    let ep = coplan_sim::TeamEpisode::new(layout, a.human, a.operator, a.policy, a.seed)
        .and_then(|e| e.with_intent(params))
        .map(|e| e.with_human_model(a.human_model))
        .map_err(BadInput::wrap)
        .with_context(|| format!("layout {}", a.layout.display()))?;
    let started = std::time::Instant::now();
    let result = coplan_sim::run_team(&ep, None);
    let wall = started.elapsed().as_secs_f64();
    let tasks: Vec<_> = result
        .completions
        .iter()
        .map(|c| {
            let by: Vec<String> = c.by.iter().map(|x| x.name()).collect();
            json!({"id": layout.tasks[c.task].id, "time": c.time, "by": by})
        })
        .collect();
    let intent: Vec<_> = result
        .intent
        .iter()
        .map(|m| json!({"avg_true_prob": m.avg_true_prob, "top1": m.top1, "steps": m.steps}))
        .collect();
    let v = json!({
        "layout": layout.name,
        "humans": layout.human_starts().len(),
        "robots": layout.robot_starts().len(),
        "human": a.human.name(),
        "operators": ep.operator_ids,
        "policy": a.policy.name(),
        "human_model": a.human_model.name(),
        "evidence": params.evidence.name(),
        "seed": a.seed,
        "completion_time": result.completion_time,
        "timed_out": result.timed_out,
        "total_distance": result.total_distance,
        "robot_distances": result.robot_distances,
        "human_distances": result.human_distances,
        "tasks": tasks,
        "intent": intent,
        "steps": result.steps,
        "realtime_factor": if wall > 0.0 { result.completion_time / wall } else { f64::INFINITY },
    });
    crate::files::print(&v)?;
    if result.timed_out {
        eprintln!(
            "coplan: the episode reached its time limit of {} s with {} of {} tasks done",
            layout.time_limit,
            result.completions.len(),
            layout.tasks.len()
        );
    }
    Ok(())
}
