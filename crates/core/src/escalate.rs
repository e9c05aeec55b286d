//! Beyond the paper: when the implicit cues stay ambiguous, ask one question (mode 2 → explicit
//! dialogue). The paper keeps its modes apart — mode 1 asks, mode 2 never does — and names the
//! link as future work. This is the rule that decides when a question pays.
//!
//! At each control step, [`Escalation::step`] asks only when all of these hold:
//! - no question is open, and the last one was at least `cooldown` seconds ago;
//! - the robot is not committed (within r_commit of its target: it would not switch anyway);
//! - the belief's largest probability has stayed below τ_intent for `min_dwell` seconds;
//! - the expected time saved by knowing the human's target exceeds the price of a question.
//!
//! The saving is the expected value of perfect information under the look-ahead model's
//! completion times M(a, g) (the makespan if the robot heads for task a and the human for g,
//! [`crate::lookahead::Model::makespan`]): over the plausible targets G (belief ≥ `plausible`,
//! at most three, renormalised), V_guess = min_a Σ_g p_g M(a, g) is what the robot can do
//! without knowing, V_know = Σ_g p_g min_a M(a, g) what it could do knowing, and the saving
//! V_guess − V_know is zero exactly when one robot action is best for every plausible target
//! (then a question cannot change what the robot does). The price is the operator's
//! distraction (`question_cost`, default 2 s) plus the time the answer takes to come
//! (`response_delay`, default 1.5 s), in the same seconds as the makespans.
//!
//! The answer is an observation, not an override ([`crate::intent::IntentBelief::observe`]): a
//! likelihood ratio `answer_weight` (default 20) for the task named (its inverse for a "no"),
//! kept in the evidence for a while and decaying, so a human who changes their mind is still
//! followed by the motion cues. "I don't know" and no answer within `answer_timeout` change
//! nothing and cost nothing further (the cool-down still applies).
//!
//! Under the posterior over the human's behaviour ([`crate::knowledge`], issue 38) the same
//! rule runs on the joint distribution over (behaviour h, target g), w(h, g) = P(h)·q_h(g)
//! ([`Escalation::step_joint`]): the ambiguity is the open-task marginal's top, Σ_h w(h, g),
//! so a human whose motion fits "hesitating" better than "heading for X" is ambiguous even
//! while the paper's belief points at X; the makespans are each behaviour's own, M_h(a, g);
//! V_guess = min_a Σ_{h,g} w(h, g)·M_h(a, g) and V_know = Σ_g w(g)·min_a Σ_h w(h | g)·M_h(a, g)
//! (a question tells the target, not the behaviour). With one hypothesis this is the rule
//! above, exactly. The price, the cool-down and the single open question are unchanged.
//!
//! Everything is allocation-free per step: the plausible targets are at most three.

use crate::intent::{Coordinator, IntentBelief};
use crate::knowledge::{KnowledgePosterior, HYPOTHESES, MODELS};
use crate::scene::Point;

/// Bit i set for each of the first 64 tasks not yet `completed` (the rule's and the look-ahead
/// model's task sets).
pub fn remaining(completed: &[bool]) -> u64 {
    completed
        .iter()
        .take(64)
        .enumerate()
        .filter(|(_, &c)| !c)
        .fold(0, |m, (i, _)| m | (1 << i))
}

/// The rule's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EscalationParams {
    /// τ_intent: below this top probability the belief counts as ambiguous (the coordinator's
    /// confidence threshold, default 0.5).
    pub tau: f64,
    /// How long the belief must stay ambiguous before a question, seconds (default 1.0).
    pub min_dwell: f64,
    /// The operator's distraction by a question, seconds (default 2.0).
    pub question_cost: f64,
    /// The expected time until the answer, seconds (default 1.5).
    pub response_delay: f64,
    /// The shortest time between two questions, seconds (default 10).
    pub cooldown: f64,
    /// How long a question stays open without an answer, seconds (default 6).
    pub answer_timeout: f64,
    /// The likelihood ratio of an answer for the task it names (default 20).
    pub answer_weight: f64,
    /// The time constant over which an answer's weight fades from the evidence, seconds
    /// (default 10).
    pub answer_hold: f64,
    /// A target is plausible with at least this probability (default 0.15).
    pub plausible: f64,
}

impl Default for EscalationParams {
    fn default() -> Self {
        EscalationParams {
            tau: 0.5,
            min_dwell: 1.0,
            question_cost: 2.0,
            response_delay: 1.5,
            cooldown: 10.0,
            answer_timeout: 6.0,
            answer_weight: 20.0,
            answer_hold: 10.0,
            plausible: 0.15,
        }
    }
}

impl EscalationParams {
    /// Checks the domains; returns the name of the first parameter out of range.
    pub fn validate(&self) -> Result<(), &'static str> {
        let nonneg = |v: f64| v.is_finite() && v >= 0.0;
        if !(self.tau.is_finite() && self.tau > 0.0 && self.tau <= 1.0) {
            return Err("tau");
        }
        for (v, name) in [
            (self.min_dwell, "min_dwell"),
            (self.question_cost, "question_cost"),
            (self.response_delay, "response_delay"),
            (self.cooldown, "cooldown"),
        ] {
            if !nonneg(v) {
                return Err(name);
            }
        }
        if !(self.answer_timeout.is_finite() && self.answer_timeout > 0.0) {
            return Err("answer_timeout");
        }
        if !(self.answer_weight.is_finite() && self.answer_weight > 1.0) {
            return Err("answer_weight");
        }
        if !(self.answer_hold.is_finite() && self.answer_hold > 0.0) {
            return Err("answer_hold");
        }
        if !(self.plausible.is_finite() && self.plausible > 0.0 && self.plausible < 1.0) {
            return Err("plausible");
        }
        Ok(())
    }
}

/// The question to ask, by task index.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ask {
    /// "Are you taking the blue box?": one target dominates the plausible ones.
    Confirm(usize),
    /// "Which one are you taking: the blue box or the black box?"
    Choose(usize, usize),
}

impl Ask {
    /// The tasks the question names.
    pub fn tasks(self) -> [Option<usize>; 2] {
        match self {
            Ask::Confirm(a) => [Some(a), None],
            Ask::Choose(a, b) => [Some(a), Some(b)],
        }
    }
}

/// What the operator said, as the answer reader understood it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reply {
    /// "Yes, that one" / "the blue box": the human is taking this task.
    Taking(usize),
    /// "No, not that one" (to a confirmation).
    NotTaking(usize),
    /// "I don't know (yet)", or an answer that names no task of the question.
    DontKnow,
}

/// Why the rule did or did not ask at a step (for traces and tests).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Verdict {
    /// A question is open.
    Open,
    /// Within the cool-down after the last question.
    Cooldown,
    /// The robot is committed to its target.
    Committed,
    /// The belief is confident, or has not been ambiguous for long enough.
    Confident,
    /// Fewer than two plausible targets.
    OneTarget,
    /// Knowing the target would save `saving` seconds, not more than the price.
    NotWorth {
        /// Expected seconds saved.
        saving: f64,
    },
    /// Ask: it saves `saving` seconds, more than the price.
    Ask {
        /// The question.
        ask: Ask,
        /// Expected seconds saved.
        saving: f64,
    },
}

/// The rule's state over an episode.
#[derive(Debug, Clone)]
pub struct Escalation {
    params: EscalationParams,
    ambiguous_since: Option<f64>,
    open_since: Option<f64>,
    last_asked: Option<f64>,
    asked: usize,
}

impl Escalation {
    /// A rule with `params`, nothing asked yet.
    pub fn new(params: EscalationParams) -> Escalation {
        Escalation {
            params,
            ambiguous_since: None,
            open_since: None,
            last_asked: None,
            asked: 0,
        }
    }

    /// The parameters.
    pub fn params(&self) -> EscalationParams {
        self.params
    }

    /// Questions asked so far.
    pub fn asked(&self) -> usize {
        self.asked
    }

    /// Whether a question is open at `t` (asked, not answered, not timed out).
    pub fn is_open(&self, t: f64) -> bool {
        self.open_since
            .is_some_and(|s| t - s < self.params.answer_timeout)
    }

    /// One control step at time `t`: `belief` over all tasks (0 for completed ones),
    /// `committed` whether the robot is within r_commit of its target, and `makespan(a, g)` the
    /// model's completion time if the robot heads for task a and the human for g (called only
    /// when every other condition holds). `remaining` has bit i set for each uncompleted task
    /// (at most 64 tasks). On [`Verdict::Ask`] the question counts as open from `t`.
    pub fn step(
        &mut self,
        t: f64,
        belief: &[f64],
        remaining: u64,
        committed: bool,
        mut makespan: impl FnMut(usize, usize) -> f64,
    ) -> Verdict {
        let n = belief.len();
        self.step_joint(t, belief, n, remaining, committed, |_, a, g| makespan(a, g))
    }

    /// [`Escalation::step`] over behaviours as well as targets: `joint[h * n + g]` is
    /// w(h, g) = P(h)·q_h(g) (summing to 1 over every h and g, ghost targets included), and
    /// `makespan(h, a, g)` the completion time under behaviour h if the robot heads for a and
    /// the human for g. With one hypothesis (`joint` of length n) it is [`Escalation::step`].
    pub fn step_joint(
        &mut self,
        t: f64,
        joint: &[f64],
        n: usize,
        remaining: u64,
        committed: bool,
        mut makespan: impl FnMut(usize, usize, usize) -> f64,
    ) -> Verdict {
        let p = self.params;
        let hyps = joint.len().checked_div(n).unwrap_or(0);
        let n = n.min(64);
        let marginal = |i: usize| (0..hyps).map(|h| joint[h * n + i]).sum::<f64>();
        let top = (0..n)
            .filter(|&i| remaining & (1 << i) != 0)
            .map(marginal)
            .fold(0.0, f64::max);
        if top < p.tau {
            self.ambiguous_since.get_or_insert(t);
        } else {
            self.ambiguous_since = None;
        }
        if self.is_open(t) {
            return Verdict::Open;
        }
        self.open_since = None;
        if self.last_asked.is_some_and(|a| t - a < p.cooldown) {
            return Verdict::Cooldown;
        }
        if committed {
            return Verdict::Committed;
        }
        match self.ambiguous_since {
            Some(s) if t - s >= p.min_dwell - 1e-9 => {}
            _ => return Verdict::Confident,
        }
        // The plausible targets: the top three at or above `plausible`, renormalised.
        let mut g = [(usize::MAX, 0.0f64); 3];
        for i in 0..n {
            let q = marginal(i);
            if remaining & (1 << i) == 0 || q < p.plausible {
                continue;
            }
            if q > g[2].1 {
                g[2] = (i, q);
                g.sort_by(|x, y| y.1.total_cmp(&x.1).then(x.0.cmp(&y.0)));
            }
        }
        let k = g.iter().filter(|x| x.0 != usize::MAX).count();
        if k < 2 {
            return Verdict::OneTarget;
        }
        let z: f64 = g[..k].iter().map(|x| x.1).sum();
        // M_h(a, g) for every remaining a, behaviour h and plausible g, folded into both
        // values at once.
        let mut best_known = [f64::INFINITY; 3];
        let mut guess = f64::INFINITY;
        for a in (0..n).filter(|&a| remaining & (1 << a) != 0) {
            let mut expected = 0.0;
            for (j, &(gi, q)) in g[..k].iter().enumerate() {
                let mut given = 0.0;
                for h in 0..hyps {
                    let w = joint[h * n + gi];
                    if w > 0.0 {
                        given += w / q * makespan(h, a, gi);
                    }
                }
                expected += q / z * given;
                best_known[j] = best_known[j].min(given);
            }
            guess = guess.min(expected);
        }
        let know: f64 = g[..k]
            .iter()
            .zip(best_known)
            .map(|(&(_, q), m)| q / z * m)
            .sum();
        let saving = (guess - know).max(0.0);
        if saving <= p.question_cost + p.response_delay {
            return Verdict::NotWorth { saving };
        }
        // One target twice as likely as the next: confirm it; else offer the two likeliest.
        let ask = if g[0].1 >= 2.0 * g[1].1 {
            Ask::Confirm(g[0].0)
        } else {
            Ask::Choose(g[0].0, g[1].0)
        };
        self.open_since = Some(t);
        self.last_asked = Some(t);
        self.asked += 1;
        Verdict::Ask { ask, saving }
    }

    /// [`Escalation::step`] for a robot driven by `coord`, at `robot` with the human at `human`:
    /// the makespans are the coordinator's own look-ahead model ([`Coordinator::model`]), and
    /// the robot is committed within r_commit of the coordinator's uncompleted target.
    pub fn step_with(
        &mut self,
        t: f64,
        robot: Point,
        human: Point,
        belief: &IntentBelief,
        coord: &Coordinator,
        completed: &[bool],
    ) -> Verdict {
        let rem = remaining(completed);
        let model = coord.model();
        let committed = coord.target().is_some_and(|g| {
            !completed.get(g).copied().unwrap_or(true)
                && crate::scene::distance(robot, model.tasks[g].pos) <= coord.params().r_commit
        });
        let n = completed.len();
        let mut joint = [0.0; HYPOTHESES * 64];
        if n <= 64 && coord.joint_targets(belief.probabilities(), completed, &mut joint) {
            let models = MODELS.map(|k| coord.model_for(k));
            return self.step_joint(t, &joint[..HYPOTHESES * n], n, rem, committed, |h, a, g| {
                models[h].makespan(robot, human, rem, a, g)
            });
        }
        self.step(t, belief.probabilities(), rem, committed, |a, g| {
            model.makespan(robot, human, rem, a, g)
        })
    }

    /// The answer enters the behaviour posterior too: a human who names the task it is taking
    /// has decided (the *undecided* hypothesis loses the answer's likelihood ratio), and each
    /// hypothesis's target filter weighs the task named as the belief does.
    pub fn answer_knowledge(&self, reply: Reply, knowledge: &mut KnowledgePosterior) {
        let w = self.params.answer_weight.ln();
        match reply {
            Reply::Taking(i) => {
                knowledge.observe_decided(self.params.answer_weight);
                knowledge.observe_target(i, w);
            }
            Reply::NotTaking(i) => knowledge.observe_target(i, -w),
            Reply::DontKnow => {}
        }
    }

    /// The answer to the open question arrived: closes it and enters it into `belief`.
    pub fn answer(&mut self, reply: Reply, belief: &mut IntentBelief) {
        self.open_since = None;
        let w = self.params.answer_weight.ln();
        match reply {
            Reply::Taking(i) => belief.observe(i, w, self.params.answer_hold),
            Reply::NotTaking(i) => belief.observe(i, -w, self.params.answer_hold),
            Reply::DontKnow => {}
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    /// Two targets: heading for 0 is best if the human takes 1 and vice versa, each wrong guess
    /// costing `penalty` seconds.
    fn split(penalty: f64) -> impl FnMut(usize, usize) -> f64 {
        move |a, g| if a == g { 10.0 + penalty } else { 10.0 }
    }

    fn ambiguous() -> Vec<f64> {
        vec![0.45, 0.40, 0.15]
    }

    fn run(e: &mut Escalation, b: &[f64], until: f64, committed: bool, penalty: f64) -> Verdict {
        let mut v = Verdict::Confident;
        let mut t = 0.0;
        while t <= until + 1e-9 {
            v = e.step(t, b, 0b111, committed, split(penalty));
            if matches!(v, Verdict::Ask { .. }) {
                return v;
            }
            t += 0.01;
        }
        v
    }

    #[test]
    fn asks_when_ambiguous_long_enough_and_it_pays() {
        let mut e = Escalation::new(EscalationParams::default());
        let v = run(&mut e, &ambiguous(), 2.0, false, 40.0);
        let Verdict::Ask { ask, saving } = v else {
            panic!("{v:?}");
        };
        assert_eq!(ask, Ask::Choose(0, 1));
        assert!((saving - 6.0).abs() < 1e-9, "{saving}");
        assert_eq!(e.asked(), 1);
        // Not before the dwell: a fresh rule at t < 1 s says Confident.
        let mut e = Escalation::new(EscalationParams::default());
        assert_eq!(
            e.step(0.5, &ambiguous(), 0b111, false, split(40.0)),
            Verdict::Confident
        );
    }

    #[test]
    fn never_when_committed_confident_same_action_or_cheap() {
        let p = EscalationParams::default();
        assert_eq!(
            run(&mut Escalation::new(p), &ambiguous(), 3.0, true, 40.0),
            Verdict::Committed
        );
        assert_eq!(
            run(&mut Escalation::new(p), &[0.8, 0.1, 0.1], 3.0, false, 40.0),
            Verdict::Confident
        );
        // Every target has the same best robot action: nothing to gain.
        let mut e = Escalation::new(p);
        let mut t = 0.0;
        let mut v = Verdict::Confident;
        while t < 3.0 {
            v = e.step(t, &ambiguous(), 0b111, false, |a, _| 10.0 + a as f64);
            t += 0.01;
        }
        assert_eq!(v, Verdict::NotWorth { saving: 0.0 });
        // A saving below the price (2 + 1.5 s) is not worth a question.
        let v = run(&mut Escalation::new(p), &ambiguous(), 3.0, false, 4.0);
        assert!(
            matches!(v, Verdict::NotWorth { saving } if saving < 3.5),
            "{v:?}"
        );
        // One plausible target only.
        assert_eq!(
            run(&mut Escalation::new(p), &[0.45, 0.1, 0.1], 3.0, false, 40.0),
            Verdict::OneTarget
        );
    }

    #[test]
    fn one_open_question_then_a_cooldown() {
        let p = EscalationParams::default();
        let mut e = Escalation::new(p);
        let b = ambiguous();
        assert!(matches!(
            run(&mut e, &b, 2.0, false, 40.0),
            Verdict::Ask { .. }
        ));
        let asked_at = 1.0;
        assert_eq!(
            e.step(asked_at + 1.0, &b, 0b111, false, split(40.0)),
            Verdict::Open
        );
        // Timed out unanswered: closed, but the cool-down holds until 10 s after asking.
        assert_eq!(
            e.step(asked_at + 7.0, &b, 0b111, false, split(40.0)),
            Verdict::Cooldown
        );
        assert!(matches!(
            e.step(asked_at + 10.5, &b, 0b111, false, split(40.0)),
            Verdict::Ask { .. }
        ));
        assert_eq!(e.asked(), 2);
    }

    #[test]
    fn a_dominant_target_is_confirmed() {
        let mut e = Escalation::new(EscalationParams::default());
        let v = run(&mut e, &[0.42, 0.2, 0.18], 2.0, false, 20.0);
        assert!(
            matches!(
                v,
                Verdict::Ask {
                    ask: Ask::Confirm(0),
                    ..
                }
            ),
            "{v:?}"
        );
    }

    #[test]
    fn the_saving_is_the_value_of_information() {
        // Against a brute-force evaluation over every robot action and target.
        let b = [0.3, 0.3, 0.25, 0.15];
        let m = |a: usize, g: usize| ((a * 7 + g * 3) % 5) as f64 + 1.0 + (a == g) as u8 as f64;
        let mut e = Escalation::new(EscalationParams {
            question_cost: 0.0,
            response_delay: 0.0,
            ..EscalationParams::default()
        });
        let mut v = Verdict::Confident;
        let mut t = 0.0;
        while t < 2.0 && !matches!(v, Verdict::Ask { .. } | Verdict::NotWorth { .. }) {
            v = e.step(t, &b, 0b1111, false, m);
            t += 0.01;
        }
        let saving = match v {
            Verdict::Ask { saving, .. } | Verdict::NotWorth { saving } => saving,
            other => panic!("{other:?}"),
        };
        let g = [0usize, 1, 2];
        let z: f64 = g.iter().map(|&i| b[i]).sum();
        let guess = (0..4)
            .map(|a| g.iter().map(|&j| b[j] / z * m(a, j)).sum::<f64>())
            .fold(f64::INFINITY, f64::min);
        let know: f64 = g
            .iter()
            .map(|&j| b[j] / z * (0..4).map(|a| m(a, j)).fold(f64::INFINITY, f64::min))
            .sum();
        assert!(
            (saving - (guess - know)).abs() < 1e-12,
            "{saving} vs {}",
            guess - know
        );
    }

    #[test]
    fn params_are_checked() {
        assert!(EscalationParams::default().validate().is_ok());
        let bad = EscalationParams {
            answer_weight: 1.0,
            ..EscalationParams::default()
        };
        assert_eq!(bad.validate(), Err("answer_weight"));
    }
}
