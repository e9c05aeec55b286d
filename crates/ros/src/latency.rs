//! The latency probe: plays the robot and the human to a running planner node (mode 2) and
//! times each human pose until the goal that answers it arrives, over real DDS.
//!
//! The planner stamps each mode-2 goal with the stamp of the human pose it answers, so a goal
//! is matched to its pose exactly, and both times are read on this machine's wall clock: the
//! figure includes serialisation, RTPS over UDP (loopback on one host), the planner's wake-up,
//! belief update and coordinator step, and the way back.

use std::collections::BTreeSet;
use std::time::{Duration, Instant, SystemTime};

use coplan_core::scene::Point;
use serde::Serialize;

use crate::config::{RosConfig, TopicKey};
use crate::msg::{PoseStamped, Time};
use crate::transport::Ros;
use crate::RosError;

/// What the probe measured, milliseconds.
#[derive(Debug, Clone, Serialize)]
pub struct LatencyReport {
    /// Poses sent while measuring.
    pub sent: usize,
    /// Poses answered by a goal.
    pub answered: usize,
    /// Median.
    pub p50_ms: f64,
    /// 90th percentile.
    pub p90_ms: f64,
    /// 99th percentile.
    pub p99_ms: f64,
    /// Largest.
    pub max_ms: f64,
    /// Mean.
    pub mean_ms: f64,
    /// Pose rate, Hz.
    pub rate_hz: f64,
}

/// Settings of the probe.
#[derive(Debug, Clone)]
pub struct ProbeOptions {
    /// Poses to time.
    pub samples: usize,
    /// Pose rate, Hz.
    pub rate_hz: f64,
    /// Longest wait for the planner to answer the first pose (discovery), seconds.
    pub discovery_timeout: f64,
    /// Where the robot is.
    pub robot: Point,
    /// The human walks back and forth between these.
    pub walk: (Point, Point),
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    // Nearest rank: the smallest value with at least q of the samples at or below it.
    let rank = ((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    sorted[rank - 1]
}

/// Runs the probe against a planner on `config`'s domain.
pub fn probe(config: &RosConfig, o: &ProbeOptions) -> Result<LatencyReport, RosError> {
    if o.samples == 0 || !(o.rate_hz.is_finite() && o.rate_hz > 0.0) {
        return Err(RosError::Config {
            field: "probe".into(),
            reason: "samples must be at least 1 and the rate positive".into(),
        });
    }
    let mut ros = Ros::new(config, "latency_probe")?;
    let human_pub = ros.publisher::<PoseStamped>(TopicKey::HumanPose)?;
    let robot_pub = ros.publisher::<PoseStamped>(TopicKey::RobotPose)?;
    let goals = ros.subscription::<PoseStamped>(TopicKey::Goal)?;
    let goal_name = config.topic(TopicKey::Goal).name.clone();
    let frame = config.frame.clone();
    let period = Duration::from_secs_f64(1.0 / o.rate_hz);
    let pose_at = |k: usize| -> Point {
        // A walk of 200 poses each way, so the belief and the coordinator see real motion.
        let s = (k % 400) as f64 / 200.0;
        let s = if s > 1.0 { 2.0 - s } else { s };
        let (a, b) = o.walk;
        [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])]
    };
    let send = |k: usize| -> Time {
        let now = Time::now();
        let _ = robot_pub.publish(PoseStamped::at(o.robot, 1.0, 0.0, &frame, now));
        let _ = human_pub.publish(PoseStamped::at(pose_at(k), 0.0, 0.0, &frame, now));
        now
    };
    // Discovery: send until a goal comes back.
    let start = Instant::now();
    let mut k = 0usize;
    loop {
        send(k);
        k += 1;
        std::thread::sleep(period);
        if !goals.drain().is_empty() {
            break;
        }
        if start.elapsed().as_secs_f64() > o.discovery_timeout {
            return Err(RosError::Timeout {
                what: format!("a goal on {goal_name} from a planner running with --layout"),
                seconds: o.discovery_timeout,
            });
        }
    }
    // Warm up for half a second, then measure.
    let warm = (o.rate_hz / 2.0).ceil() as usize;
    let mut pending: BTreeSet<Time> = BTreeSet::new();
    let mut latencies = Vec::with_capacity(o.samples);
    let mut sent = 0usize;
    let mut next = Instant::now();
    let total = warm + o.samples;
    let mut i = 0usize;
    let receive = |pending: &mut BTreeSet<Time>, latencies: &mut Vec<f64>| {
        for g in goals.drain() {
            let now = Time::from_system(SystemTime::now());
            if pending.remove(&g.header.stamp) {
                latencies.push((now.seconds() - g.header.stamp.seconds()) * 1e3);
            }
        }
    };
    while i < total {
        let stamp = send(k);
        k += 1;
        if i >= warm {
            pending.insert(stamp);
            sent += 1;
        }
        i += 1;
        next += period;
        // Busy-poll the goal subscription until the next pose is due, so a goal is timed
        // when it arrives rather than when a sleep ends.
        while Instant::now() < next {
            receive(&mut pending, &mut latencies);
            std::thread::sleep(Duration::from_micros(50));
        }
    }
    let deadline = Instant::now() + Duration::from_millis(500);
    while !pending.is_empty() && Instant::now() < deadline {
        receive(&mut pending, &mut latencies);
        std::thread::sleep(Duration::from_micros(50));
    }
    latencies.sort_by(f64::total_cmp);
    let mean = latencies.iter().sum::<f64>() / latencies.len().max(1) as f64;
    Ok(LatencyReport {
        sent,
        answered: latencies.len(),
        p50_ms: quantile(&latencies, 0.5),
        p90_ms: quantile(&latencies, 0.9),
        p99_ms: quantile(&latencies, 0.99),
        max_ms: latencies.last().copied().unwrap_or(f64::NAN),
        mean_ms: mean,
        rate_hz: o.rate_hz,
    })
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::quantile;

    #[test]
    fn nearest_rank_quantiles() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(quantile(&v, 0.5), 50.0);
        assert_eq!(quantile(&v, 0.99), 99.0);
        assert_eq!(quantile(&v, 1.0), 100.0);
        assert_eq!(quantile(&[3.0], 0.99), 3.0);
        assert!(quantile(&[], 0.5).is_nan());
    }
}
