//! Team episodes in the web console (issue 38, beyond the paper): a `coplan_sim::TeamWorld`
//! (several humans, one intent belief each, several robots under the team coordinator) stepped
//! at real speed like a one-human episode, its frames streamed at 25 Hz.
//!
//! A team frame is the one-human frame, filled with human 0 and robot 0, plus `team`: every
//! human's position, goal and belief, every robot's position, task and reason, and who finished
//! each task. So a reader that knows one human and one robot reads a team's first pair, and the
//! page draws every agent from `team`. The humans follow their behaviour models: driving one
//! from the page and the robot's questions are one-human features, refused by `sims`.

use std::sync::Arc;
use std::time::Duration;

use coplan_core::wire::{completed_ids, IntentReport};
use coplan_sim::{TeamEpisode, TeamWorld};

use crate::live::Sim;
use crate::state::{SimFrame, SimMetrics, TeamDone, TeamFrame, TeamHuman, TeamRobot};

/// The frame of `w` now: human 0 and robot 0 in the one-human fields, every agent in `team`.
pub(crate) fn frame(w: &TeamWorld<'_>, ids: &[String]) -> SimFrame {
    let name = |i: Option<usize>| i.map(|i| ids[i].clone());
    let goals = w.human_goals();
    let humans: Vec<TeamHuman> = w
        .h_agents
        .iter()
        .enumerate()
        .map(|(k, a)| {
            let r = IntentReport::new(ids, w.belief(k));
            TeamHuman {
                id: format!("human{k}"),
                pos: a.pos,
                goal: name(goals[k]),
                belief: r.belief,
                human_intent: r.human_intent,
                confidence: r.confidence,
            }
        })
        .collect();
    let robots: Vec<TeamRobot> = w
        .r_agents
        .iter()
        .zip(w.robot_targets())
        .enumerate()
        .map(|(k, (a, &(task, reason)))| TeamRobot {
            id: format!("robot{k}"),
            pos: a.pos,
            task: name(task),
            reason,
        })
        .collect();
    let done_by = w
        .completions()
        .iter()
        .map(|c| TeamDone {
            task: ids[c.task].clone(),
            t: c.time,
            by: c.by.iter().map(|a| a.name()).collect(),
        })
        .collect();
    let (task, reason) = w.robot_targets()[0];
    SimFrame {
        t: w.time(),
        robot: robots[0].pos,
        human: humans[0].pos,
        intent: IntentReport::new(ids, w.belief(0)).with_robot(ids, task, reason),
        human_goal: name(goals[0]),
        completed: completed_ids(ids, w.completed()),
        question: None,
        questions: 0,
        team: Some(TeamFrame {
            humans,
            robots,
            done_by,
        }),
    }
}

/// The final metrics of a team episode: distances summed over agents and listed per agent, the
/// intent metrics averaged over the humans.
pub(crate) fn metrics(w: &TeamWorld<'_>) -> SimMetrics {
    let r = w.result();
    let intent = r.mean_intent();
    SimMetrics {
        completion_time: r.completion_time,
        timed_out: r.timed_out,
        total_distance: r.total_distance,
        human_distance: r.human_distances.iter().sum(),
        avg_true_prob: intent.avg_true_prob,
        top1: intent.top1,
        questions: 0,
        robot_distances: Some(r.robot_distances),
        human_distances: Some(r.human_distances),
    }
}

/// Steps the team world every 10 ms and publishes a frame every 40 ms, until the episode ends.
/// It takes no commands: a team episode's humans are simulated.
pub(crate) async fn run(ep: TeamEpisode, sim: Arc<Sim>, ids: Vec<String>) {
    let mut w = TeamWorld::new(&ep);
    let mut tick = tokio::time::interval(Duration::from_millis(10));
    let mut k = 0u64;
    loop {
        tick.tick().await;
        w.step();
        k += 1;
        let done = w.finished();
        if k % 4 == 0 || done {
            sim.publish_frame(frame(&w, &ids), done);
        }
        if done {
            sim.finish(metrics(&w));
            return;
        }
    }
}
