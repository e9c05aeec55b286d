//! The planner's live parameters: what it can change while it runs, by the names of every
//! other front end ([`Costs::NAMES`], [`IntentParams::NAMES`], `tau`): λ1 `query_cost`, λ2
//! `verify_cost` and μ `distance_cost` (the next dialogue's costs), the grounding threshold
//! `tau` (the next dialogue's), and the mode-2 belief's `alpha`, `beta`, `gamma`, `epsilon`,
//! `evidence` and the coordinator's `tau_intent` (the next human pose's). A new set is checked
//! by the core's own validation ([`Costs::validate`], [`IntentParams::validate`]), as the flags
//! and the server's JSON are, so a refusal names the parameter and its value.

use coplan_core::intent::{Evidence, IntentParams};
use coplan_core::Costs;

use super::{Changes, Params, Value};
use crate::params::msg::Kind;

/// The planner's live settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Live {
    /// λ1, λ2, μ.
    pub costs: Costs,
    /// The grounding threshold τ, in [0, 1].
    pub tau: f64,
    /// The mode-2 belief's parameters and τ_intent.
    pub intent: IntentParams,
}

/// Each live parameter's description, by name.
const DESCRIPTIONS: [(&str, &str); 10] = [
    (
        "query_cost",
        "λ1: the cost of one question (one batch of objects)",
    ),
    (
        "verify_cost",
        "λ2: the cost of verifying one object within a question",
    ),
    (
        "distance_cost",
        "μ: price of flying per metre (not set: the paper's policy, ask until certain)",
    ),
    (
        "tau",
        "grounding threshold τ: objects with a prior at least this are candidates",
    ),
    (
        "alpha",
        "α: distance sensitivity of the evidence exp(−α·d + β·c), 1/m",
    ),
    ("beta", "β: weight of the heading-alignment cue"),
    ("gamma", "γ: smoothing rate per update, in (0, 1]"),
    (
        "epsilon",
        "ε: speed (m/s) below which the heading cue is neutral",
    ),
    (
        "evidence",
        "how the evidence enters the belief: raw or normalised",
    ),
    (
        "tau_intent",
        "τ_intent: belief needed to switch to the human's likely task, in [0, 1]",
    ),
];

impl Live {
    /// Declares every live parameter in `p` with its current value.
    pub fn declare(&self, p: &mut Params) {
        let describe = |name: &str| {
            DESCRIPTIONS
                .iter()
                .find(|(n, _)| *n == name)
                .map_or("", |(_, d)| d)
        };
        let i = &self.intent;
        let values = [
            ("query_cost", Value::Double(self.costs.query)),
            ("verify_cost", Value::Double(self.costs.verify)),
            (
                "distance_cost",
                self.costs.distance.map_or(Value::NotSet, Value::Double),
            ),
            ("tau", Value::Double(self.tau)),
            ("alpha", Value::Double(i.alpha)),
            ("beta", Value::Double(i.beta)),
            ("gamma", Value::Double(i.gamma)),
            ("epsilon", Value::Double(i.epsilon)),
            ("evidence", Value::String(i.evidence.name().to_string())),
            ("tau_intent", Value::Double(i.tau_intent)),
        ];
        for (name, v) in values {
            p.declare(name, v, Kind::DOUBLE, true, describe(name));
        }
    }

    /// These settings with `changes`, checked as at start: the error names the parameter and
    /// the value refused.
    pub fn with(&self, changes: &Changes) -> Result<Live, String> {
        let mut next = *self;
        for (name, v) in changes {
            let double = || {
                v.as_f64()
                    .ok_or_else(|| format!("parameter `{name}` needs a number, got {v:?}"))
            };
            match name.as_str() {
                "query_cost" => next.costs.query = double()?,
                "verify_cost" => next.costs.verify = double()?,
                "distance_cost" => {
                    next.costs.distance = match v {
                        Value::NotSet => None,
                        _ => Some(double()?),
                    }
                }
                "tau" => next.tau = double()?,
                "alpha" => next.intent.alpha = double()?,
                "beta" => next.intent.beta = double()?,
                "gamma" => next.intent.gamma = double()?,
                "epsilon" => next.intent.epsilon = double()?,
                "tau_intent" => next.intent.tau_intent = double()?,
                "evidence" => {
                    let Value::String(s) = v else {
                        return Err(format!("parameter `evidence` needs a name, got {v:?}"));
                    };
                    next.intent.evidence = s.parse::<Evidence>().map_err(|e| e.to_string())?;
                }
                other => return Err(format!("parameter `{other}` is not live")),
            }
        }
        next.costs.validate().map_err(|e| e.to_string())?;
        next.intent.validate().map_err(|e| e.to_string())?;
        coplan_dialogue::session::check_tau(next.tau).map_err(|e| e.to_string())?;
        Ok(next)
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn live() -> Live {
        Live {
            costs: Costs::default(),
            tau: 0.5,
            intent: IntentParams::default(),
        }
    }

    #[test]
    fn live_sets_are_checked_by_the_core_and_name_the_value() {
        let l = live();
        let set = |n: &str, v: Value| l.with(&[(n.to_string(), v)]);
        assert_eq!(
            set("query_cost", Value::Double(3.0)).unwrap().costs.query,
            3.0
        );
        assert_eq!(
            set("distance_cost", Value::Double(2.0))
                .unwrap()
                .costs
                .distance,
            Some(2.0)
        );
        assert_eq!(
            set("evidence", Value::String("normalised".into()))
                .unwrap()
                .intent
                .evidence,
            Evidence::Normalised
        );
        for (n, v) in [
            ("query_cost", -1.0),
            ("verify_cost", f64::NAN),
            ("gamma", 0.0),
            ("tau_intent", 1.5),
            ("alpha", 0.0),
            ("tau", 2.0),
        ] {
            let e = set(n, Value::Double(v)).unwrap_err();
            assert!(e.contains(n), "{n}: {e}");
        }
        let e = set("evidence", Value::String("loud".into())).unwrap_err();
        assert!(e.contains("loud"), "{e}");
        let e = set("tau", Value::NotSet).unwrap_err();
        assert!(e.contains("tau"), "{e}");
        let mut p = Params::new("/coplan/planner");
        l.declare(&mut p);
        assert_eq!(p.list(&[], 0).names.len(), 10);
        assert_eq!(p.types(&["distance_cost".into()]), vec![Kind::DOUBLE]);
    }
}
