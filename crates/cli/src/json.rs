//! JSON shapes only the command line prints: the policy tree and the navigation result (the
//! candidate set's shape is the core's `wire::LegCandidates`, shared with the web API).
//!
//! Names live here, at the edge: the core works on indices and bit sets.

use std::collections::BTreeMap;

use anyhow::Result;
use coplan_core::{Answer, Execution, Method, Mission, PolicyError, PolicyNode, Problem, Scene};
use serde::Deserialize;
use serde_json::{json, Value};

use coplan_core::wire::CandidateOut;

fn endpoint_json(scene: &Scene, e: &coplan_core::Endpoint) -> Value {
    json!(coplan_core::wire::EndpointOut::new(scene, e))
}

/// Why a truth file (`--answers`) was refused.
#[derive(Debug)]
pub enum TruthError {
    /// Not a JSON object of booleans (serde's message, with the expected shape).
    Parse(String),
    /// An id that is not an object of the scene.
    Unknown(coplan_core::SceneError),
}

/// A truth file's text, `{"object id": true|false, …}`, every id an object of `scene`; the
/// file reader (`load_truth`) calls this.
pub fn parse_truth(scene: &Scene, text: &str) -> Result<BTreeMap<String, bool>, TruthError> {
    let truth: BTreeMap<String, bool> = serde_json::from_str(text).map_err(|e| {
        TruthError::Parse(format!("{e}: expected {{\"object id\": true|false, …}}"))
    })?;
    for id in truth.keys() {
        scene.object(id).map_err(TruthError::Unknown)?;
    }
    Ok(truth)
}

/// One candidate of `coplan policy`'s input.
#[derive(Debug, Deserialize)]
pub struct CandidateIn {
    /// Path cost (orders the candidates).
    pub cost: f64,
    /// Object ids assumed passable.
    pub hypothesis: Vec<String>,
}

/// The input of `coplan policy`: the same shape `coplan candidates` prints (other fields are
/// ignored).
#[derive(Debug, Deserialize)]
pub struct CandidateInput {
    /// The candidates.
    pub candidates: Vec<CandidateIn>,
    /// Prior probability that each object is passable.
    pub priors: BTreeMap<String, f64>,
}

impl CandidateInput {
    /// Parses, naming the offending field on error.
    pub fn parse(text: &str) -> Result<CandidateInput> {
        let de = &mut serde_json::Deserializer::from_str(text);
        serde_path_to_error::deserialize(de).map_err(|e| {
            let path = e.path().to_string();
            if path.is_empty() || path == "." || path == "?" {
                anyhow::anyhow!("{}", e.inner())
            } else {
                anyhow::anyhow!("at `{path}`: {}", e.inner())
            }
        })
    }

    /// The decision problem, with candidates sorted by cost (stable); also the input index of
    /// each sorted candidate.
    pub fn problem(&self) -> Result<(Problem, Vec<usize>), PolicyError> {
        for (index, c) in self.candidates.iter().enumerate() {
            if !c.cost.is_finite() || c.cost < 0.0 {
                return Err(PolicyError::BadCost {
                    index,
                    value: c.cost,
                });
            }
            for id in &c.hypothesis {
                if !self.priors.contains_key(id) {
                    return Err(PolicyError::MissingPrior {
                        index,
                        id: id.clone(),
                    });
                }
            }
        }
        for (id, &value) in &self.priors {
            if !value.is_finite() || !(0.0..=1.0).contains(&value) {
                return Err(PolicyError::BadPrior {
                    id: id.clone(),
                    value,
                });
            }
        }
        let mut ids: Vec<&String> = self
            .candidates
            .iter()
            .flat_map(|c| c.hypothesis.iter())
            .collect();
        ids.sort();
        ids.dedup();
        let mut order: Vec<usize> = (0..self.candidates.len()).collect();
        order.sort_by(|&a, &b| self.candidates[a].cost.total_cmp(&self.candidates[b].cost));
        let leg = order
            .iter()
            .map(|&i| {
                self.candidates[i]
                    .hypothesis
                    .iter()
                    .map(|id| ids.binary_search(&id).expect("collected above"))
                    .collect()
            })
            .collect();
        let names = ids.iter().map(|s| s.to_string()).collect();
        let priors = ids.iter().map(|id| self.priors[*id]).collect();
        let path_costs = vec![order.iter().map(|&i| self.candidates[i].cost).collect()];
        Ok((
            Problem::new(names, priors, vec![leg])?.with_path_costs(path_costs)?,
            order,
        ))
    }

    /// The leaf of the policy for input candidate `i`.
    pub fn result(&self, i: usize) -> Value {
        let c = &self.candidates[i];
        json!({"candidate": i, "cost": c.cost, "hypothesis": c.hypothesis})
    }
}

/// A policy tree as JSON; `result(leg, candidate)` renders a leaf.
pub fn policy_tree(
    problem: &Problem,
    node: &PolicyNode,
    result: &dyn Fn(usize, usize) -> Value,
) -> Value {
    let names =
        |v: &[usize]| -> Vec<String> { v.iter().map(|&o| problem.names()[o].clone()).collect() };
    // A leaf: per leg the candidate flown, or null for no safe path.
    let leaf = |outcomes: &[Option<usize>]| {
        let rs: Vec<Value> = outcomes
            .iter()
            .enumerate()
            .map(|(leg, o)| o.map_or(Value::Null, |c| result(leg, c)))
            .collect();
        if rs.len() == 1 {
            json!({"result": rs[0]})
        } else {
            json!({"results": rs})
        }
    };
    match node {
        PolicyNode::Done(outcomes) => leaf(outcomes),
        PolicyNode::Ask { batch, branches } => {
            let answers: Vec<Value> = branches
                .iter()
                .map(|b| {
                    json!({
                        "passable": names(&b.passable),
                        "blocked": names(&b.blocked),
                        "probability": (b.probability * 1e12).round() / 1e12,
                        "then": policy_tree(problem, &b.then, result),
                    })
                })
                .collect();
            json!({"ask": names(batch), "answers": answers})
        }
        PolicyNode::Stop(flown) => {
            let mut v = leaf(flown);
            v["stop"] = json!(true);
            v
        }
        PolicyNode::Truncated => json!({"truncated": true}),
    }
}

fn answer_word(a: Answer) -> &'static str {
    match a {
        Answer::Passable => "passable",
        Answer::Blocked => "blocked",
        Answer::Unknown => "unknown",
    }
}

/// The certificate of a policy's quality: `"lower_bound"` (a sound bound on the optimal
/// expected cost) and `"gap_percent"` (how far above it the policy's expected cost may be), set
/// on `out` when a bound is known.
pub fn add_bound(out: &mut Value, expected: f64, lower_bound: Option<f64>) {
    if let Some(lb) = lower_bound {
        out["lower_bound"] = json!(lb);
        let gap = if expected <= lb {
            0.0
        } else if lb > 0.0 {
            100.0 * (expected - lb) / lb
        } else {
            f64::INFINITY
        };
        // JSON has no infinity: a zero bound under a positive cost leaves the gap out.
        if gap.is_finite() {
            out["gap_percent"] = json!((gap * 1e6).round() / 1e6);
        }
    }
}

/// The output of `coplan navigate`.
pub fn navigation(
    scene: &Scene,
    mission: &Mission,
    run: &Execution,
    expected: f64,
    lower_bound: Option<f64>,
    method: &Method,
    distance_cost: Option<f64>,
) -> Value {
    let legs: Vec<Value> = mission
        .legs
        .iter()
        .zip(&run.outcomes)
        .map(|(leg, o)| {
            let mut v = json!({
                "from": endpoint_json(scene, &leg.from),
                "to": endpoint_json(scene, &leg.to),
            });
            match o {
                Some(c) => {
                    let c = CandidateOut::new(scene, leg, &leg.set.candidates[*c]);
                    v["cost"] = json!(c.cost);
                    v["length"] = json!(c.length);
                    v["hypothesis"] = json!(c.hypothesis);
                    v["waypoints"] = json!(c.waypoints);
                    v["speed_limits"] = json!(c.speed_limits);
                }
                None => v["path"] = Value::Null,
            }
            v
        })
        .collect();
    let transcript: Vec<Value> = run
        .turns
        .iter()
        .map(|t| {
            let answers: BTreeMap<String, &str> = t
                .asked
                .iter()
                .zip(&t.answers)
                .map(|(&o, &a)| (mission.problem.names()[o].clone(), answer_word(a)))
                .collect();
            let ask: Vec<&String> = t
                .asked
                .iter()
                .map(|&o| &mission.problem.names()[o])
                .collect();
            json!({"ask": ask, "answers": answers})
        })
        .collect();
    let mut out = json!({
        "legs": legs,
        "queries": run.queries,
        "objects_verified": run.verified,
        "interaction_cost": run.cost,
        "expected_cost": expected,
        "exact": matches!(method, Method::Exact),
        "transcript": transcript,
    });
    if let Some(mu) = distance_cost {
        // Value of information: the expectation and this run both count μ × the flown paths.
        out["distance_cost"] = json!(mu);
        out["flight_cost"] = json!(run.flight_cost);
        out["total_cost"] = json!(run.cost + run.flight_cost);
    }
    add_bound(&mut out, expected, lower_bound);
    if let Some(why) = method.fallback_reason() {
        out["fallback"] = json!(why);
    }
    out
}
