//! `coplan bench`: the paper's experiments on our own scenarios, with tables and plots.
//!
//! - Mode 1 (`mode1`): the scenario suite under `scenarios/mode1/` (20 simple, 5 complex), run
//!   through the dialogue with a scripted human for the passive, exhaustive, optimistic and
//!   proposed methods, several seeds each, and a random-scene sweep; success, questions, objects
//!   verified, interaction cost, path length (on scenarios every method solved), LLM tokens,
//!   planning time; the exact policy's expected cost against the realised one.
//! - Mode 2 (`mode2`): every layout × human behaviour × operator for both policies; the paper's
//!   Table 1 (time, distances) and Table 2 (intent recognition) as mean ± standard error, and its
//!   comparison figure (task progress and expected remaining travel distance over time).

pub mod mode1;
pub mod mode2;
pub mod plot;
pub mod stats;
pub mod team;

use std::path::{Path, PathBuf};

use thiserror::Error;

/// The `*.json` files of a folder, sorted by name.
pub(crate) fn json_files(dir: &Path) -> Result<Vec<PathBuf>, BenchError> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| BenchError::Io(format!("{}: {e}", dir.display())))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    Ok(files)
}

/// Errors of the benchmark harness.
#[derive(Debug, Error)]
pub enum BenchError {
    /// A file could not be read or written.
    #[error("{0}")]
    Io(String),
    /// A scenario or layout is malformed.
    #[error("{0}")]
    Input(String),
    /// A plot could not be drawn.
    #[error("plot: {0}")]
    Plot(String),
}
