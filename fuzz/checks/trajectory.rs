//! The human-trajectory file (`trajectory::parse`) over the shipped triangle layout: parsed
//! samples written back (`to_csv`) parse to the same samples. Shared by the fuzz target
//! `trajectory` and sim's stable replay.

use coplan_sim::layout::Layout;
use coplan_sim::trajectory;

const LAYOUT: &str = include_str!("../../examples/layouts/triangle.json");

/// Runs one input; panics only on a broken invariant.
pub fn run(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let layout = Layout::from_json(LAYOUT).expect("the shipped layout parses");
    if let Ok(samples) = trajectory::parse(text, &layout) {
        let csv = trajectory::to_csv(&samples, &layout);
        let again = trajectory::parse(&csv, &layout).expect("written samples re-parse");
        assert_eq!(again, samples, "the samples changed through to_csv");
    }
}
