//! The mode-2 layout file (`Layout::from_json`): a parsed layout re-serialises and parses to
//! the same value. Shared by the fuzz target `layout` and sim's stable replay.

use coplan_sim::layout::Layout;

/// Runs one input; panics only on a broken invariant.
pub fn run(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(layout) = Layout::from_json(text) {
        let json = serde_json::to_string(&layout).expect("a layout serialises");
        let again = Layout::from_json(&json).expect("a parsed layout re-parses");
        assert_eq!(again, layout, "the layout changed through JSON");
    }
}
