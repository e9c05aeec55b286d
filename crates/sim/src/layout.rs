//! Layout files: the tasks, starts and obstacles of a mode-2 episode.
//!
//! The JSON form is documented in `docs/layout-format.md`. Only `tasks` is required; every other
//! field has a default (a 12 m × 6 m arena, starts in two corners, no obstacles, r_commit 1.5 m).
//!
//! A team (issue 38, beyond the paper's one human and one robot) lists its agents' starts in
//! `humans: [{"start": [x, y]}, …]` and `robots: […]` instead of `human_start` and
//! `robot_start` (both for one side only when they agree); a cooperative task may then say which
//! agents it needs (`needs`: `human_robot`, the default and the paper's, or `any_two`). A file
//! without these fields is read exactly as before.

use coplan_core::intent::{Task, TaskKind};
use coplan_core::scene::{Point, Rect};
pub use coplan_core::task::Needs;
use serde::{Deserialize, Serialize};

use crate::SimError;

/// Task kind as written in a layout file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum KindName {
    /// Either agent alone.
    Independent,
    /// Both agents at once.
    Cooperative,
}

/// One task of a layout.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskSpec {
    /// Unique id.
    pub id: String,
    /// `independent` or `cooperative`.
    pub kind: KindName,
    /// Location `[x, y]`, metres.
    pub pos: Point,
    /// For a cooperative task: which agents it needs (default `human_robot`); an independent
    /// task takes none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub needs: Option<Needs>,
}

/// One agent of a team layout.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AgentSpec {
    /// Where it starts, `[x, y]`, metres.
    pub start: Point,
}

/// An obstacle: an axis-aligned box both agents go around.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Optional name.
    #[serde(default)]
    pub id: Option<String>,
    /// Lower-left corner.
    pub min: Point,
    /// Upper-right corner.
    pub max: Point,
}

fn default_arena() -> Rect {
    Rect {
        min: [0.0, 0.0],
        max: [12.0, 6.0],
    }
}
fn default_robot_start() -> Point {
    [1.0, 1.0]
}
fn default_human_start() -> Point {
    [11.0, 5.0]
}
fn default_r_commit() -> f64 {
    1.5
}
fn default_completion_radius() -> f64 {
    0.5
}
fn default_dwell() -> f64 {
    0.5
}
fn default_wait() -> f64 {
    5.0
}
fn default_time_limit() -> f64 {
    120.0
}
fn default_agent_radius() -> f64 {
    0.3
}
fn default_resolution() -> f64 {
    0.1
}

/// A whole layout file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Layout {
    /// A name for reports (default: empty).
    #[serde(default)]
    pub name: String,
    /// The arena (default 12 m × 6 m from the origin).
    #[serde(default = "default_arena")]
    pub arena: Rect,
    /// The tasks.
    pub tasks: Vec<TaskSpec>,
    /// The robot's (UAV's) start (default `[1, 1]`).
    #[serde(default = "default_robot_start")]
    pub robot_start: Point,
    /// The human-driven agent's (UGV's) start (default `[11, 5]`).
    #[serde(default = "default_human_start")]
    pub human_start: Point,
    /// Obstacles (default none).
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
    /// r_commit, metres (default 1.5; the paper uses 1.0 in its denser real-world layout).
    #[serde(default = "default_r_commit")]
    pub r_commit: f64,
    /// Distance within which an agent works on a task, metres (default 0.5).
    #[serde(default = "default_completion_radius")]
    pub completion_radius: f64,
    /// Time an agent (both, for a cooperative task) must stay within the radius, s (default 0.5).
    #[serde(default = "default_dwell")]
    pub dwell: f64,
    /// How long either agent waits alone at a cooperative task, s (default 5, the paper's value).
    #[serde(default = "default_wait")]
    pub wait_timeout: f64,
    /// Episode time limit, s (default 120); reaching it is reported as `timed_out`.
    #[serde(default = "default_time_limit")]
    pub time_limit: f64,
    /// Radius by which obstacles are grown for path planning, metres (default 0.3).
    #[serde(default = "default_agent_radius")]
    pub agent_radius: f64,
    /// Grid resolution for planning around obstacles, metres (default 0.1).
    #[serde(default = "default_resolution")]
    pub resolution: f64,
    /// A team's humans (instead of `human_start`; the first one's start is also
    /// `human_start`). `None`: the one human at `human_start`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub humans: Option<Vec<AgentSpec>>,
    /// A team's robots (instead of `robot_start`; the first one's start is also
    /// `robot_start`). `None`: the one robot at `robot_start`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robots: Option<Vec<AgentSpec>>,
}

/// Most agents of either kind a team layout may list: the team coordinator's limit.
pub use coplan_core::team::MAX_AGENTS;

impl Layout {
    /// Parses and validates a layout; errors name the field.
    pub fn from_json(text: &str) -> Result<Layout, SimError> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let layout: Layout = serde_path_to_error::deserialize(de).map_err(|e| SimError::Parse {
            path: e.path().to_string(),
            message: coplan_core::error::json_message(text, e.inner().to_string()),
        })?;
        let mut layout = layout;
        layout.check_team_fields(text)?;
        layout.validate()?;
        Ok(layout)
    }

    /// A team's lists instead of the single starts: not both for one side, at least one agent
    /// each, at most [`MAX_AGENTS`]; the first start of each list becomes the single start.
    fn check_team_fields(&mut self, text: &str) -> Result<(), SimError> {
        let keys: Vec<String> = match serde_json::from_str::<serde_json::Value>(text) {
            Ok(serde_json::Value::Object(m)) => m.keys().cloned().collect(),
            _ => Vec::new(),
        };
        let given = |k: &str| keys.iter().any(|x| x == k);
        for (list, single, first, start) in [
            ("humans", "human_start", &self.humans, self.human_start),
            ("robots", "robot_start", &self.robots, self.robot_start),
        ] {
            let first = first.as_ref().and_then(|l| l.first()).map(|a| a.start);
            // Both may be given when they agree (a team layout written back out has both).
            if given(list) && given(single) && first != Some(start) {
                return Err(SimError::Invalid {
                    field: single.into(),
                    reason: format!(
                        "{start:?} is not `{list}[0].start`; give either `{single}` or `{list}`"
                    ),
                });
            }
        }
        if let Some(first) = self.humans.as_ref().and_then(|h| h.first()) {
            self.human_start = first.start;
        }
        if let Some(first) = self.robots.as_ref().and_then(|r| r.first()) {
            self.robot_start = first.start;
        }
        Ok(())
    }

    /// Every human's start, in order (one for a single-agent layout).
    pub fn human_starts(&self) -> Vec<Point> {
        match &self.humans {
            Some(h) => h.iter().map(|a| a.start).collect(),
            None => vec![self.human_start],
        }
    }

    /// Every robot's start, in order (one for a single-agent layout).
    pub fn robot_starts(&self) -> Vec<Point> {
        match &self.robots {
            Some(r) => r.iter().map(|a| a.start).collect(),
            None => vec![self.robot_start],
        }
    }

    /// Whether the layout has more than one human or more than one robot.
    pub fn is_team(&self) -> bool {
        self.human_starts().len() > 1 || self.robot_starts().len() > 1
    }

    /// What each task needs: `None` for an independent task, the stated (or default) agents
    /// for a cooperative one.
    pub fn needs(&self) -> Vec<Option<Needs>> {
        self.tasks
            .iter()
            .map(|t| match t.kind {
                KindName::Independent => None,
                KindName::Cooperative => Some(t.needs.unwrap_or_default()),
            })
            .collect()
    }

    /// Every start with the field that names it: `humans[i].start` and `robots[i].start` for a
    /// team's lists, else `human_start` and `robot_start`.
    fn named_starts(&self) -> Vec<(String, Point)> {
        let mut out = Vec::new();
        match &self.robots {
            Some(r) => out.extend(
                r.iter()
                    .enumerate()
                    .map(|(i, a)| (format!("robots[{i}].start"), a.start)),
            ),
            None => out.push(("robot_start".to_string(), self.robot_start)),
        }
        match &self.humans {
            Some(h) => out.extend(
                h.iter()
                    .enumerate()
                    .map(|(i, a)| (format!("humans[{i}].start"), a.start)),
            ),
            None => out.push(("human_start".to_string(), self.human_start)),
        }
        out
    }

    /// The team fields: list sizes, and `needs` only on cooperative tasks.
    fn validate_team(&self) -> Result<(), SimError> {
        let bad = |field: String, reason: String| Err(SimError::Invalid { field, reason });
        for (name, list) in [("humans", &self.humans), ("robots", &self.robots)] {
            if let Some(l) = list {
                if l.is_empty() || l.len() > MAX_AGENTS {
                    return bad(
                        name.into(),
                        format!("must list 1 to {MAX_AGENTS} agents, got {}", l.len()),
                    );
                }
            }
        }
        let team = self.humans.is_some() || self.robots.is_some();
        if team && self.tasks.len() > coplan_core::team::MAX_TASKS {
            return bad(
                "tasks".into(),
                format!(
                    "a team layout has at most {} tasks (the coordinator's), got {}",
                    coplan_core::team::MAX_TASKS,
                    self.tasks.len()
                ),
            );
        }
        for (i, t) in self.tasks.iter().enumerate() {
            if t.kind == KindName::Independent && t.needs.is_some() {
                return bad(
                    format!("tasks[{i}].needs"),
                    "only a cooperative task needs agents".into(),
                );
            }
        }
        Ok(())
    }

    /// Checks every field the simulator relies on.
    pub fn validate(&self) -> Result<(), SimError> {
        let bad = |field: String, reason: String| Err(SimError::Invalid { field, reason });
        let finite = |p: Point| p[0].is_finite() && p[1].is_finite();
        if !finite(self.arena.min)
            || !finite(self.arena.max)
            || self.arena.min[0] >= self.arena.max[0]
            || self.arena.min[1] >= self.arena.max[1]
        {
            return bad("arena".into(), "min must be below max, finite".into());
        }
        if self.tasks.is_empty() {
            return bad("tasks".into(), "at least one task is needed".into());
        }
        for (name, v, positive) in [
            ("r_commit", self.r_commit, false),
            ("completion_radius", self.completion_radius, true),
            ("dwell", self.dwell, false),
            ("wait_timeout", self.wait_timeout, false),
            ("time_limit", self.time_limit, true),
            ("agent_radius", self.agent_radius, false),
            ("resolution", self.resolution, true),
        ] {
            if !v.is_finite() || v < 0.0 || (positive && v == 0.0) {
                return bad(
                    name.into(),
                    format!(
                        "must be a finite {} number, got {v}",
                        if positive { "positive" } else { "non-negative" }
                    ),
                );
            }
        }
        let mut ids: Vec<&str> = Vec::new();
        for (i, t) in self.tasks.iter().enumerate() {
            if t.id.trim().is_empty() {
                return bad(format!("tasks[{i}].id"), "must not be empty".into());
            }
            if ids.contains(&t.id.as_str()) {
                return bad(
                    format!("tasks[{i}].id"),
                    format!("duplicate task id `{}`", t.id),
                );
            }
            ids.push(&t.id);
            if !finite(t.pos) || !self.arena.contains(t.pos) {
                return bad(
                    format!("tasks[{i}].pos"),
                    format!("{:?} lies outside the arena", t.pos),
                );
            }
        }
        self.validate_team()?;
        let starts = self.named_starts();
        for (name, p) in &starts {
            if !finite(*p) || !self.arena.contains(*p) {
                return bad(name.clone(), format!("{p:?} lies outside the arena"));
            }
        }
        self.validate_obstacles(&starts)
    }

    /// Obstacles well formed, and no task or start inside one (grown by `agent_radius`).
    fn validate_obstacles(&self, starts: &[(String, Point)]) -> Result<(), SimError> {
        let bad = |field: String, reason: String| Err(SimError::Invalid { field, reason });
        let finite = |p: Point| p[0].is_finite() && p[1].is_finite();
        for (i, o) in self.obstacles.iter().enumerate() {
            if !finite(o.min) || !finite(o.max) || o.min[0] > o.max[0] || o.min[1] > o.max[1] {
                return bad(
                    format!("obstacles[{i}]"),
                    format!("min {:?} must not exceed max {:?}", o.min, o.max),
                );
            }
            let grown = Rect {
                min: o.min,
                max: o.max,
            }
            .inflate(self.agent_radius);
            for (j, t) in self.tasks.iter().enumerate() {
                if grown.contains(t.pos) {
                    return bad(
                        format!("tasks[{j}].pos"),
                        format!(
                            "task `{}` lies inside obstacles[{i}] (grown by agent_radius)",
                            t.id
                        ),
                    );
                }
            }
            for (name, p) in starts {
                if grown.contains(*p) {
                    return bad(
                        name.clone(),
                        format!("{p:?} lies inside obstacles[{i}] (grown by agent_radius)"),
                    );
                }
            }
        }
        Ok(())
    }

    /// The tasks as the core sees them.
    pub fn core_tasks(&self) -> Vec<Task> {
        self.tasks
            .iter()
            .map(|t| Task {
                pos: t.pos,
                kind: match t.kind {
                    KindName::Independent => TaskKind::Independent,
                    KindName::Cooperative => TaskKind::Cooperative,
                },
            })
            .collect()
    }

    /// The index of a task id.
    pub fn task_index(&self, id: &str) -> Option<usize> {
        self.tasks.iter().position(|t| t.id == id)
    }
}

/// How the agents start in a [`random_layout`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Starts {
    /// Anywhere, more than 4 m apart.
    Apart,
    /// The human 1 m from the robot (the UAV launched next to the teleoperated UGV).
    Shared,
}

/// A random mode-2 layout, drawn from `rng` with the benchmark's fixed parameters: a 12 m × 6 m
/// arena without obstacles; three tasks uniform in [0.8, 11.2] × [0.8, 5.2] m and at least 2 m
/// apart, two independent and one cooperative with the kinds shuffled; both agents at least
/// 1.6 m from every task, starting more than 4 m apart ([`Starts::Apart`], anywhere in
/// [0.5, 11.5] × [0.5, 5.5]) or with the human 1 m from the robot in a random direction
/// ([`Starts::Shared`]); every other field at its default (r_commit 1.5 m). Rejection
/// sampling: a draw that breaks a rule is redrawn.
pub fn random_layout(
    rng: &mut coplan_core::random::SplitMix64,
    starts: Starts,
    name: String,
) -> Layout {
    let tasks = loop {
        let ps: Vec<Point> = (0..3)
            .map(|_| [rng.range(0.8, 11.2), rng.range(0.8, 5.2)])
            .collect();
        let apart =
            (0..3).all(|i| (0..i).all(|j| coplan_core::scene::distance(ps[i], ps[j]) >= 2.0));
        if apart {
            break ps;
        }
    };
    let mut kinds = [
        KindName::Independent,
        KindName::Independent,
        KindName::Cooperative,
    ];
    // Fisher–Yates.
    for i in (1..kinds.len()).rev() {
        kinds.swap(i, rng.below(i + 1));
    }
    let clear = |p: Point| {
        (0.5..=11.5).contains(&p[0])
            && (0.5..=5.5).contains(&p[1])
            && tasks
                .iter()
                .all(|&t| coplan_core::scene::distance(p, t) >= 1.6)
    };
    let (robot, human) = loop {
        let r = [rng.range(0.5, 11.5), rng.range(0.5, 5.5)];
        let h = match starts {
            Starts::Apart => [rng.range(0.5, 11.5), rng.range(0.5, 5.5)],
            Starts::Shared => {
                let a = rng.range(0.0, std::f64::consts::TAU);
                [r[0] + a.cos(), r[1] + a.sin()]
            }
        };
        let far = match starts {
            Starts::Apart => coplan_core::scene::distance(r, h) > 4.0,
            Starts::Shared => true,
        };
        if clear(r) && clear(h) && far {
            break (r, h);
        }
    };
    let round = |p: Point| {
        [
            (p[0] * 1000.0).round() / 1000.0,
            (p[1] * 1000.0).round() / 1000.0,
        ]
    };
    Layout {
        tasks: tasks
            .iter()
            .zip(kinds)
            .zip(["a", "b", "c"])
            .map(|((&pos, kind), id)| TaskSpec {
                id: id.into(),
                kind,
                pos: round(pos),
                needs: None,
            })
            .collect(),
        robot_start: round(robot),
        human_start: round(human),
        ..random_layout_base(name)
    }
}

/// The benchmark's random suites: `count` layouts from `seed`, named `{prefix}-00`, ….
pub fn random_suite(seed: u64, count: usize, starts: Starts) -> Vec<Layout> {
    let mut rng = coplan_core::random::SplitMix64::new(seed);
    let prefix = match starts {
        Starts::Apart => "random",
        Starts::Shared => "shared",
    };
    (0..count)
        .map(|k| random_layout(&mut rng, starts, format!("{prefix}-{k:02}")))
        .collect()
}

/// Tasks of a random team layout: three independent, one cooperative needing a human and a
/// robot, one needing any two agents.
pub const TEAM_TASKS: usize = 5;

/// A random team layout with `humans` humans and `robots` robots, drawn from `rng`: the
/// arena, task area and spacing of [`random_layout`] with [`TEAM_TASKS`] tasks (three
/// independent, one `human_robot` and one `any_two` cooperative task, the kinds shuffled), and
/// every agent anywhere in [0.5, 11.5] × [0.5, 5.5], at least 1.6 m from every task and 1 m
/// from every other agent. Rejection sampling, as there.
pub fn random_team_layout(
    rng: &mut coplan_core::random::SplitMix64,
    humans: usize,
    robots: usize,
    name: String,
) -> Layout {
    let ps: Vec<Point> = loop {
        let ps: Vec<Point> = (0..TEAM_TASKS)
            .map(|_| [rng.range(0.8, 11.2), rng.range(0.8, 5.2)])
            .collect();
        let apart = (0..ps.len())
            .all(|i| (0..i).all(|j| coplan_core::scene::distance(ps[i], ps[j]) >= 2.0));
        if apart {
            break ps;
        }
    };
    let mut kinds = [
        (KindName::Independent, None),
        (KindName::Independent, None),
        (KindName::Independent, None),
        (KindName::Cooperative, Some(Needs::HumanRobot)),
        (KindName::Cooperative, Some(Needs::AnyTwo)),
    ];
    for i in (1..kinds.len()).rev() {
        kinds.swap(i, rng.below(i + 1));
    }
    let mut starts: Vec<Point> = Vec::new();
    while starts.len() < humans + robots {
        let p = [rng.range(0.5, 11.5), rng.range(0.5, 5.5)];
        let clear = ps
            .iter()
            .all(|&t| coplan_core::scene::distance(p, t) >= 1.6)
            && starts
                .iter()
                .all(|&s| coplan_core::scene::distance(p, s) >= 1.0);
        if clear {
            starts.push(p);
        }
    }
    let round = |p: Point| {
        [
            (p[0] * 1000.0).round() / 1000.0,
            (p[1] * 1000.0).round() / 1000.0,
        ]
    };
    let agents = |r: &[Point]| -> Vec<AgentSpec> {
        r.iter().map(|&p| AgentSpec { start: round(p) }).collect()
    };
    let (hs, rs) = starts.split_at(humans);
    let mut layout = random_layout_base(name);
    layout.tasks = ps
        .iter()
        .zip(kinds)
        .zip(["a", "b", "c", "d", "e"])
        .map(|((&pos, (kind, needs)), id)| TaskSpec {
            id: id.into(),
            kind,
            pos: round(pos),
            needs,
        })
        .collect();
    layout.human_start = round(hs[0]);
    layout.robot_start = round(rs[0]);
    layout.humans = Some(agents(hs));
    layout.robots = Some(agents(rs));
    layout
}

/// A layout with every field at its default and no tasks.
fn random_layout_base(name: String) -> Layout {
    Layout {
        name,
        arena: default_arena(),
        tasks: Vec::new(),
        robot_start: default_robot_start(),
        human_start: default_human_start(),
        obstacles: Vec::new(),
        r_commit: default_r_commit(),
        completion_radius: default_completion_radius(),
        dwell: default_dwell(),
        wait_timeout: default_wait(),
        time_limit: default_time_limit(),
        agent_radius: default_agent_radius(),
        resolution: default_resolution(),
        humans: None,
        robots: None,
    }
}

/// A random team suite: `count` layouts with `humans` humans and `robots` robots from `seed`,
/// named `team-{humans}h{robots}r-00`, ….
pub fn random_team_suite(seed: u64, count: usize, humans: usize, robots: usize) -> Vec<Layout> {
    let mut rng = coplan_core::random::SplitMix64::new(seed);
    (0..count)
        .map(|k| {
            let name = format!("team-{humans}h{robots}r-{k:02}");
            random_team_layout(&mut rng, humans.max(1), robots.max(1), name)
        })
        .collect()
}
