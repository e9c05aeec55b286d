//! Shared by the integration tests: running the `coplan` binary as a user would, the example
//! files, scratch folders, and the checks every bad-input test makes.

// Each test file uses its own subset of these helpers.
#![allow(dead_code)]

use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Output, Stdio};

/// The repository's root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A path under `examples/`, as a string argument.
pub fn example(p: &str) -> String {
    root().join("examples").join(p).display().to_string()
}

/// A fresh, empty scratch folder for this test process.
pub fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("coplan-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch folder");
    d
}

/// Runs `coplan` with `args`, writing `stdin` to its standard input.
pub fn run(args: &[&str], stdin: &str) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_coplan"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("coplan starts");
    {
        let mut input = child.stdin.take().expect("stdin");
        // A command that exits before reading its input is not a test failure here.
        let _ = input.write_all(stdin.as_bytes());
    }
    child.wait_with_output().expect("coplan finishes")
}

/// Runs `coplan`, asserts it succeeded, and parses its standard output as JSON.
pub fn ok_json(args: &[&str], stdin: &str) -> serde_json::Value {
    let out = run(args, stdin);
    assert!(
        out.status.success(),
        "coplan {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is JSON")
}

/// Runs `coplan` and asserts it failed with exit `code`, naming `needle` on standard error,
/// without a panic; returns standard error.
pub fn fails(args: &[&str], stdin: &str, code: i32, needle: &str) -> String {
    let out = run(args, stdin);
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(code), "{args:?}: {err}");
    assert!(err.contains(needle), "expected {needle:?} in: {err}");
    assert!(!err.contains("panicked"), "{err}");
    err
}
