//! Shared by the integration tests: running the `coplan` binary as a user would.

use std::io::Write;
use std::process::{Command, Output, Stdio};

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
