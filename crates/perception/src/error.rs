//! The perception pipeline's one error type: a file that is malformed, or that cannot be read or
//! written, each naming the file.

use std::path::{Path, PathBuf};

use thiserror::Error;

/// Errors of the perception pipeline; each names the file at fault.
#[derive(Debug, Error)]
pub enum PerceptionError {
    /// A file is malformed (bad input).
    #[error("{}: {reason}", path.display())]
    File {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A file or folder could not be read or written (missing, no permission, disk full).
    #[error("{}: {what}: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What was being done ("cannot open").
        what: &'static str,
        /// The error (in the message, not a source: a chain would print it twice).
        error: std::io::Error,
    },
}

impl PerceptionError {
    pub(crate) fn file(path: &Path, reason: impl Into<String>) -> Self {
        PerceptionError::File {
            path: path.to_path_buf(),
            reason: reason.into(),
        }
    }

    pub(crate) fn io(path: &Path, what: &'static str, error: std::io::Error) -> Self {
        PerceptionError::Io {
            path: path.to_path_buf(),
            what,
            error,
        }
    }
}
