// The replay shared by every crate's `tests/fuzz_replay.rs` (included with `#[path]`): each
// file of `fuzz/corpus/<target>/` and `fuzz/regressions/<target>/` through the target's check,
// on stable, with every failing file named.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

/// The files of one target, corpus then regressions, sorted.
pub fn files(target: &str) -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz");
    let mut out = Vec::new();
    for sub in ["corpus", "regressions"] {
        let Ok(entries) = std::fs::read_dir(root.join(sub).join(target)) else {
            continue;
        };
        let mut f: Vec<PathBuf> = entries.filter_map(|e| e.ok()).map(|e| e.path()).collect();
        f.sort();
        out.extend(f);
    }
    out
}

/// Runs every file of `target` through `run`; fails naming each file that panicked.
pub fn replay(target: &str, run: impl Fn(&[u8])) {
    let files = files(target);
    assert!(
        !files.is_empty(),
        "no corpus for {target}: the replay would test nothing"
    );
    let failed: Vec<String> = files
        .iter()
        .filter(|f| {
            // A file libFuzzer replaced while a campaign runs is gone: nothing to replay.
            let Ok(data) = std::fs::read(f) else {
                return false;
            };
            catch_unwind(AssertUnwindSafe(|| run(&data))).is_err()
        })
        .map(|f| f.display().to_string())
        .collect();
    assert!(
        failed.is_empty(),
        "{target}: {} of {} inputs failed: {failed:?}",
        failed.len(),
        files.len()
    );
}
