//! The two families of candidate sets the query policy is measured on, fixed seeds included, for
//! the oracle tests, the `policy` benchmark and the `dpstats` example (each includes this file
//! with `#[path]`). `coplan_core::random::random_problem` is one family (n candidates of 1–3
//! objects); [`long_hypotheses`] is the other, written apart from it with its own generator
//! (ChaCha8): 14 candidates of 6–12 objects each, every object in at least one, and on average
//! each object in at least 4 candidates, so hypotheses are long and overlap heavily.
#![allow(dead_code)]

use coplan_core::policy::Problem;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The seeds of `random_problem` measured in docs/benchmarks.md (fixed before measuring).
pub const RANDOM_SEEDS: [u64; 8] = [100, 101, 102, 103, 104, 105, 106, 107];

/// The seeds of [`long_hypotheses`] measured in docs/benchmarks.md (fixed before measuring).
pub const LONG_SEEDS: [u64; 8] = [300, 301, 302, 303, 304, 305, 306, 307];

/// Draws of a candidate that contains an earlier one before [`long_hypotheses`] makes it smaller.
const SUPERSET_TRIES: usize = 10_000;

/// Candidates in a [`long_hypotheses`] set.
pub const LONG_CANDIDATES: usize = 14;

/// A set of [`LONG_CANDIDATES`] candidates over `n` objects (12 ≤ n ≤ 63), cheapest first, each
/// resting on 6–12 objects (at most n), with object memberships summing to at least 4n where the
/// sizes allow it (sizes drawn uniformly, then raised one at a time at random until they do),
/// every object in some candidate, no candidate's objects a superset of an earlier one's (so
/// all n objects are relevant), priors uniform in [0.05, 0.95], no certain route.
pub fn long_hypotheses(seed: u64, n: usize) -> Problem {
    long_hypotheses_legs(seed, n, 1)
}

/// The candidates of [`long_hypotheses`] for the same seed and `n`, dealt round `legs` legs
/// (candidate c to leg c mod `legs`, cost order kept within each leg): the same objects and
/// priors, but several legs to settle at once, so that no truncation keeping every open leg's
/// cheapest candidate need fit a small exact limit. `legs = 1` is [`long_hypotheses`] itself.
pub fn long_hypotheses_legs(seed: u64, n: usize, legs: usize) -> Problem {
    assert!(legs >= 1, "at least one leg");
    assert!(
        (12..=63).contains(&n),
        "long hypotheses need 12 to 63 objects"
    );
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let cap = n.min(12);
    let mut sizes: Vec<usize> = (0..LONG_CANDIDATES)
        .map(|_| rng.gen_range(6..=cap))
        .collect();
    while sizes.iter().sum::<usize>() < 4 * n && sizes.iter().any(|&s| s < cap) {
        let i = rng.gen_range(0..LONG_CANDIDATES);
        if sizes[i] < cap {
            sizes[i] += 1;
        }
    }
    // Every object in some candidate: a random order dealt round the candidates first.
    let mut order: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        order.swap(i, rng.gen_range(0..=i));
    }
    let mut leg: Vec<u64> = vec![0; LONG_CANDIDATES];
    for (k, &o) in order.iter().enumerate() {
        leg[k % LONG_CANDIDATES] |= 1 << o;
    }
    for c in 0..LONG_CANDIDATES {
        let seeded = leg[c];
        let mut tries = 0;
        loop {
            // Near n = 12 a candidate of nearly every object may contain an earlier one
            // whatever is drawn: after many tries it is made one object smaller. (Where the
            // draws succeed within the tries, as on every set of 16 objects or more, the set is
            // the one drawn before this guard.)
            tries += 1;
            if tries > SUPERSET_TRIES && sizes[c] > seeded.count_ones() as usize {
                sizes[c] -= 1;
                tries = 0;
            }
            let mut h = seeded;
            while (h.count_ones() as usize) < sizes[c].max(seeded.count_ones() as usize) {
                h |= 1 << rng.gen_range(0..n);
            }
            // No earlier candidate's set inside this one (it could never be chosen).
            if leg[..c].iter().all(|&e| e & !h != 0) {
                leg[c] = h;
                break;
            }
        }
    }
    let priors: Vec<f64> = (0..n).map(|_| rng.gen_range(0.05..0.95)).collect();
    let names = (0..n).map(|i| format!("o{i}")).collect();
    let mut dealt: Vec<Vec<Vec<usize>>> = vec![Vec::new(); legs];
    for (c, &h) in leg.iter().enumerate() {
        dealt[c % legs].push((0..n).filter(|&o| h >> o & 1 == 1).collect());
    }
    Problem::new(names, priors, dealt).expect("generated priors are probabilities")
}
