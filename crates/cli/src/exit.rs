//! Error classes of the binary and their exit codes.
//!
//! Errors are handled once, here: the library's typed error (or an I/O error) is wrapped with
//! context where it happens and classified into an exit code when `main` reports it.
//! 0 success, 1 internal or I/O failure (a missing or unreadable file included), 2 bad input,
//! 3 no safe path (a target enclosed by certain obstacles included), 4 the operator's answers could not be understood (the robot gave up asking).

use std::fmt;
use std::process::ExitCode;

/// Input the user gave that cannot be used (file missing, malformed, invalid value). It keeps
/// the typed error it came from ([`BadInput::error`]; a plain message is a [`Message`]) and
/// prints as that error does, with the same chain of causes.
#[derive(Debug)]
pub struct BadInput(Box<dyn std::error::Error + Send + Sync + 'static>);

/// A bad-input message that no library error stands behind (a flag combination, a count).
#[derive(Debug)]
pub struct Message(pub String);

impl fmt::Display for Message {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Message {}

impl BadInput {
    /// Wraps a library error as bad input.
    pub fn wrap<E: std::error::Error + Send + Sync + 'static>(e: E) -> anyhow::Error {
        anyhow::Error::new(BadInput(Box::new(e)))
    }

    /// Re-classifies an error chain as bad input, keeping the chain.
    pub fn wrap_anyhow(e: anyhow::Error) -> anyhow::Error {
        anyhow::Error::new(BadInput(e.into()))
    }

    /// Bad input with a message.
    pub fn msg(m: String) -> anyhow::Error {
        anyhow::Error::new(BadInput(Box::new(Message(m))))
    }

    /// The error this bad input came from, for `downcast_ref` to its type.
    #[allow(dead_code)] // read by the tests; kept for callers that branch on the cause
    pub fn error(&self) -> &(dyn std::error::Error + Send + Sync + 'static) {
        self.0.as_ref()
    }
}

impl fmt::Display for BadInput {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(&self.0, f)
    }
}

impl std::error::Error for BadInput {
    // The wrapped error prints as this one, so the chain goes on with its causes.
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.0.source()
    }
}

/// No path exists (at all, or under the answers given).
#[derive(Debug)]
pub struct NoSafePath(pub String);

impl fmt::Display for NoSafePath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for NoSafePath {}

/// A planning error's class: a target none of whose stand-off points the robot can reach
/// (certain obstacles enclose it) is "no safe path" (3), naming the target and the obstacles;
/// every other planning error is bad input (2), naming the object or value.
pub fn plan_error(e: coplan_core::PlanError) -> anyhow::Error {
    match e {
        coplan_core::PlanError::StandOffUnreachable { .. } => {
            NoSafePath(format!("no safe path: {e}")).into()
        }
        e => BadInput::wrap(e),
    }
}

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_input_keeps_its_typed_source_and_prints_as_it() {
        let e = BadInput::wrap(coplan_core::PolicyError::BadCostParameter {
            name: "query_cost",
            value: -1.0,
        });
        let b = e.downcast_ref::<BadInput>().expect("bad input");
        let source = b.error().downcast_ref::<coplan_core::PolicyError>();
        assert!(matches!(
            source,
            Some(coplan_core::PolicyError::BadCostParameter {
                name: "query_cost",
                ..
            })
        ));
        assert_eq!(
            format!("{e:#}"),
            "`query_cost` must be a finite non-negative number, got -1"
        );
        let chained = BadInput::wrap_anyhow(anyhow::anyhow!("inner").context("outer"));
        assert_eq!(format!("{chained:#}"), "outer: inner");
        let code = report(&BadInput::msg("m".into()));
        assert_eq!(format!("{code:?}"), format!("{:?}", ExitCode::from(2)));
    }
}
