//! Error classes of the binary and their exit codes.
//!
//! Errors are handled once, here: the library's typed error (or an I/O error) is wrapped with
//! context where it happens and classified into an exit code when `main` reports it.
//! 0 success, 1 internal or I/O failure (a missing or unreadable file included), 2 bad input,
//! 3 no safe path, 4 the operator's answers could not be understood (the robot gave up asking).

use std::fmt;
use std::process::ExitCode;

/// Input the user gave that cannot be used (file missing, malformed, invalid value).
#[derive(Debug)]
pub struct BadInput(String);

impl BadInput {
    /// Wraps a library error as bad input.
    pub fn wrap<E: std::error::Error>(e: E) -> anyhow::Error {
        anyhow::Error::new(BadInput(e.to_string()))
    }

    /// Re-classifies an error chain as bad input, keeping its whole message.
    pub fn wrap_anyhow(e: anyhow::Error) -> anyhow::Error {
        anyhow::Error::new(BadInput(format!("{e:#}")))
    }

    /// Bad input with a message.
    pub fn msg(m: String) -> anyhow::Error {
        anyhow::Error::new(BadInput(m))
    }
}

impl fmt::Display for BadInput {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadInput {}

/// No path exists (at all, or under the answers given).
#[derive(Debug)]
pub struct NoSafePath(pub String);

impl fmt::Display for NoSafePath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for NoSafePath {}

/// The dialogue could not settle what the operator meant (the robot gave up asking).
#[derive(Debug)]
pub struct NotUnderstood(pub String);

impl fmt::Display for NotUnderstood {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for NotUnderstood {}

/// Prints the error as one line on standard error and picks the exit code.
pub fn report(e: &anyhow::Error) -> ExitCode {
    eprintln!("coplan: error: {e:#}");
    if e.chain().any(|c| c.is::<NotUnderstood>()) {
        ExitCode::from(4)
    } else if e.chain().any(|c| c.is::<NoSafePath>()) {
        ExitCode::from(3)
    } else if e.chain().any(|c| c.is::<BadInput>()) {
        ExitCode::from(2)
    } else {
        ExitCode::from(1)
    }
}
