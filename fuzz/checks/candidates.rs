//! The candidate-set file of `coplan policy` (`CandidateInput::parse` and `problem` in
//! `crates/cli/src/json.rs`, included here as the binary has no library): an accepted input
//! gives a problem whose candidate order is a permutation of the input sorted by cost. Shared
//! by the `candidates` fuzz target and the CLI's stable replay.

#[path = "../../crates/cli/src/json.rs"]
#[allow(dead_code)]
mod json;

/// Runs one input; panics only on a broken invariant.
pub fn run(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(input) = json::CandidateInput::parse(text) else {
        return;
    };
    let Ok((_, order)) = input.problem() else {
        return;
    };
    let mut seen = order.clone();
    seen.sort_unstable();
    assert!(
        seen.iter().copied().eq(0..input.candidates.len()),
        "not a permutation"
    );
    let costs: Vec<f64> = order.iter().map(|&i| input.candidates[i].cost).collect();
    assert!(costs.windows(2).all(|w| w[0] <= w[1]), "not sorted by cost");
}
