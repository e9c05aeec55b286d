//! The planner's parameters as flags, declared once: [`CostArgs`] (λ1, λ2, μ and the exact
//! limit, mode 1) and [`IntentArgs`] (α, β, γ, ε, the evidence mode and τ_intent, mode 2), each
//! flattened into every command that takes them.
//!
//! Defaults come from the core's `Default` and the checks from the core's `validate`, so a
//! changed default or domain reaches every front end at once: `plan`, `policy`, `navigate`,
//! `serve`, `ros planner` and `bench mode1` take [`CostArgs`]; `intent`, `sim`, `serve`, `ros
//! planner` and `bench mode2` take [`IntentArgs`]. The web server's JSON and the ROS node's
//! parameters use the same names (the flags in snake case); a test below holds them together.

use anyhow::Result;
use clap::Args;
use coplan_core::approach::{StandOff, STAND_OFF_REACH};
use coplan_core::intent::{Evidence, IntentParams};
use coplan_core::policy::DEFAULT_EXACT_LIMIT;
use coplan_core::{Costs, PlanLimits};

use crate::exit::BadInput;

/// Where a tall object's legs end, as a flag (`plan`, `ros planner`, `navigate`, `candidates`,
/// `bench mode1`).
#[derive(Args, Debug, Clone)]
pub struct StandOffArgs {
    /// Which stand-off point a leg to a tall object (a standing person, a shelf) ends at:
    /// nearest (the free point beside it nearest the start, reachable were every uncertain
    /// object passable; a "no" on the way can then leave no path) or assured (the nearest one
    /// reachable whatever the answers, where there is one). docs/scene-format.md.
    #[arg(long, default_value = "nearest", value_parser = names::<StandOff>(StandOff::NAMES))]
    pub stand_off: StandOff,
    /// How much farther out than radius + safety margin a stand-off point may lie, metres,
    /// when every point of the first ring is inside another object (a worker on stairs taller
    /// than the flight height: the leg ends at the stairs' foot). 0: no stand-off point then
    /// (exit 2). docs/scene-format.md.
    #[arg(long, value_name = "METRES", default_value_t = STAND_OFF_REACH, allow_negative_numbers = true)]
    pub stand_off_reach: f64,
}

impl StandOffArgs {
    /// `limits` with this rule and reach, the reach checked by the core (the error names it).
    pub fn apply(&self, limits: PlanLimits) -> Result<PlanLimits> {
        coplan_core::approach::validate_reach(self.stand_off_reach).map_err(BadInput::wrap)?;
        Ok(PlanLimits {
            stand_off: self.stand_off,
            stand_off_reach: self.stand_off_reach,
            ..limits
        })
    }
}

/// The mode-1 cost parameters as flags.
#[derive(Args, Debug, Clone)]
pub struct CostArgs {
    /// λ1: the cost of one question (one batch of objects).
    #[arg(long, default_value_t = Costs::default().query, allow_negative_numbers = true)]
    pub query_cost: f64,
    /// λ2: the cost of verifying one object within a question.
    #[arg(long, default_value_t = Costs::default().verify, allow_negative_numbers = true)]
    pub verify_cost: f64,
    /// μ: price flying, per metre of the chosen candidate's path cost, in the units of λ1 and
    /// λ2 (value of information): the robot stops asking and flies the cheapest candidate
    /// already known to be safe once a question is not worth its cost, and "expected_cost" is
    /// then questions + μ × path. Without the flag: the paper's policy (ask until the outcome
    /// is certain). Note that 0 is not the paper's policy: flying is then free, so the robot
    /// never asks once a known-safe candidate exists.
    #[arg(long, value_name = "MU", allow_negative_numbers = true)]
    pub distance_cost: Option<f64>,
    /// Largest number of relevant objects the exact dynamic program takes on; above it the
    /// bounded policy is used (exact on each leg's cheapest candidates, as many as fit this
    /// limit) and the output says so ("exact": false, "fallback") and certifies it
    /// ("lower_bound": a sound bound on the optimum, "gap_percent"). 0: the greedy policy.
    #[arg(long, default_value_t = DEFAULT_EXACT_LIMIT)]
    pub exact_limit: usize,
}

impl CostArgs {
    /// λ1, λ2 and μ, checked by the core (the error names the parameter).
    pub fn costs(&self) -> Result<Costs> {
        let costs = Costs {
            query: self.query_cost,
            verify: self.verify_cost,
            distance: self.distance_cost,
        };
        costs.validate().map_err(BadInput::wrap)?;
        Ok(costs)
    }
}

/// The mode-2 parameters as flags.
#[derive(Args, Debug, Clone)]
pub struct IntentArgs {
    /// α: distance sensitivity of the evidence exp(−α·d + β·c), 1/m.
    #[arg(long, default_value_t = IntentParams::default().alpha, allow_negative_numbers = true)]
    pub alpha: f64,
    /// β: weight of the heading-alignment cue.
    #[arg(long, default_value_t = IntentParams::default().beta, allow_negative_numbers = true)]
    pub beta: f64,
    /// γ: smoothing rate per update, in (0, 1] (0.02 at 100 Hz is a 0.5 s time constant).
    #[arg(long, default_value_t = IntentParams::default().gamma, allow_negative_numbers = true)]
    pub gamma: f64,
    /// ε: speed (m/s) below which the heading cue is neutral.
    #[arg(long, default_value_t = IntentParams::default().epsilon, allow_negative_numbers = true)]
    pub epsilon: f64,
    /// How the evidence enters the belief: raw (the paper's p_t ∝ (1−γ)p_{t−1} + γ·exp(−αd+βc),
    /// mixed then normalised) or normalised (the evidence normalised over the remaining tasks
    /// before mixing). See docs/intent.md.
    #[arg(long, default_value = IntentParams::default().evidence.name(), value_parser = names::<Evidence>(Evidence::NAMES))]
    pub evidence: Evidence,
    /// τ_intent: the belief's top probability the robot needs to switch its target to the
    /// human's likely one, in [0, 1] (the coordinator's rule; `coplan intent` prints the belief
    /// only, so there it changes nothing).
    #[arg(long, default_value_t = IntentParams::default().tau_intent, allow_negative_numbers = true)]
    pub tau_intent: f64,
}

impl IntentArgs {
    /// The parameters, checked by the core (the error names the flag and the parameter).
    pub fn params(&self) -> Result<IntentParams> {
        let p = IntentParams {
            alpha: self.alpha,
            beta: self.beta,
            gamma: self.gamma,
            epsilon: self.epsilon,
            evidence: self.evidence,
            tau_intent: self.tau_intent,
        };
        // The flag first, as the command line spells it; the core's error names the field.
        p.validate().map_err(|e| {
            let flag = format!("--{}", e.name.replace('_', "-"));
            BadInput::wrap(e).context(flag)
        })?;
        Ok(p)
    }
}

/// A clap value parser for a list of names, each read by the type's `FromStr` (so the library
/// owns the names and `--help` lists them).
pub(crate) fn names<T>(
    names: &'static [&'static str],
) -> impl clap::builder::TypedValueParser<Value = T>
where
    T: std::str::FromStr + Clone + Send + Sync + 'static,
    T::Err: std::fmt::Debug,
{
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(names)
        .map(|s| s.parse::<T>().expect("every listed name parses"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    /// Every command that takes a parameter group, as its path of subcommand names.
    const COST_COMMANDS: &[&[&str]] = &[
        &["plan"],
        &["policy"],
        &["navigate"],
        &["serve"],
        &["ros", "planner"],
        &["bench", "mode1"],
    ];
    const INTENT_COMMANDS: &[&[&str]] = &[
        &["intent"],
        &["sim"],
        &["serve"],
        &["ros", "planner"],
        &["bench", "mode2"],
    ];

    fn core_cost_defaults() -> BTreeMap<&'static str, Option<String>> {
        let c = Costs::default();
        let values = [
            Some(c.query.to_string()),
            Some(c.verify.to_string()),
            c.distance.map(|d| d.to_string()),
            Some(DEFAULT_EXACT_LIMIT.to_string()),
        ];
        Costs::NAMES.into_iter().zip(values).collect()
    }

    fn core_intent_defaults() -> BTreeMap<&'static str, Option<String>> {
        let p = IntentParams::default();
        let values = [
            p.alpha.to_string(),
            p.beta.to_string(),
            p.gamma.to_string(),
            p.epsilon.to_string(),
            p.evidence.name().to_string(),
            p.tau_intent.to_string(),
        ];
        IntentParams::NAMES
            .into_iter()
            .zip(values.into_iter().map(Some))
            .collect()
    }

    /// The flags of the command at `path` among `names`, with their defaults.
    fn flags(path: &[&str], names: &[&'static str]) -> BTreeMap<&'static str, Option<String>> {
        let mut cmd = crate::cli::command();
        for name in path {
            cmd = cmd
                .find_subcommand(name)
                .unwrap_or_else(|| panic!("no subcommand {name}"))
                .clone();
        }
        let mut out = BTreeMap::new();
        for &name in names {
            let arg = cmd.get_arguments().find(|a| a.get_id() == name);
            let arg = arg.unwrap_or_else(|| panic!("`{}` has no --{name}", path.join(" ")));
            assert_eq!(
                arg.get_long(),
                Some(name.replace('_', "-").as_str()),
                "the flag of `{name}` is its name in kebab case"
            );
            let default = arg.get_default_values().first();
            out.insert(name, default.map(|d| d.to_string_lossy().into_owned()));
        }
        out
    }

    #[test]
    fn every_command_takes_the_cost_parameters_with_the_core_defaults() {
        for path in COST_COMMANDS {
            assert_eq!(flags(path, &Costs::NAMES), core_cost_defaults(), "{path:?}");
        }
    }

    #[test]
    fn every_command_takes_the_intent_parameters_with_the_core_defaults() {
        for path in INTENT_COMMANDS {
            assert_eq!(
                flags(path, &IntentParams::NAMES),
                core_intent_defaults(),
                "{path:?}"
            );
        }
    }

    /// The server's defaults (which `coplan serve` replaces by its flags); that it takes every
    /// name is `server/tests/it/api.rs`'s `missions_and_episodes_take_every_parameter_by_its_core_name`.
    #[test]
    fn the_server_defaults_are_the_core_defaults() {
        let c = coplan_server::ServerConfig::new(coplan_server::default_scene(), "t");
        assert_eq!(c.costs, Costs::default());
        assert_eq!(c.exact_limit, DEFAULT_EXACT_LIMIT);
        assert_eq!(c.intent, IntentParams::default());
    }

    #[test]
    fn the_ros_planner_takes_every_parameter_by_its_name() {
        for (name, value) in
            Costs::NAMES
                .iter()
                .map(|n| (*n, "2"))
                .chain(IntentParams::NAMES.iter().map(|n| {
                    let v = if *n == "evidence" {
                        "normalised"
                    } else {
                        "0.5"
                    };
                    (*n, v)
                }))
        {
            let argv = format!("coplan ros planner --scene s.json --ros-args -p {name}:={value}");
            let args = crate::rosargs::expand(argv.split(' ').map(String::from).collect())
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            let flag = format!("--{}", name.replace('_', "-"));
            let at = args.iter().position(|a| *a == flag);
            assert!(at.is_some(), "{name} becomes {flag}: {args:?}");
            crate::cli::command()
                .try_get_matches_from(&args)
                .unwrap_or_else(|e| panic!("{name}: {e}"));
        }
    }
}
