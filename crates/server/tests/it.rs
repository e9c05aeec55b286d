//! The integration tests of `coplan-server`, one test binary: each file beside this one is a
//! module (`autotests = false` in Cargo.toml), so the dependency tree is linked once, not once
//! per file (docs/benchmarks.md, "The cold test build"). Run one file's tests with
//! `cargo test -p coplan-server --test it <file>::`.

mod api;
mod browser;
mod fuzz_replay;
mod security;
mod team;

/// `autotests = false` (Cargo.toml): every file beside this one must be a module here, or it would
/// silently never run.
#[test]
fn every_test_file_is_a_module_of_this_binary() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests");
    let this = std::fs::read_to_string(dir.join("it.rs")).expect("tests/it.rs");
    for entry in std::fs::read_dir(&dir).expect("tests/") {
        let path = entry.expect("a directory entry").path();
        let stem = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or_default();
        if path.extension().is_some_and(|e| e == "rs") && stem != "it" {
            assert!(
                this.contains(&format!("\nmod {stem};")),
                "tests/{stem}.rs is not a module of tests/it.rs"
            );
        }
    }
}
