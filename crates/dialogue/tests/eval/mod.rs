//! The dialogue evaluation (issue 30, 5(iii)): one scorer for the existing corpus, the held-out
//! hand-written set and the generated set, per kind of language, against the thresholds.
//!
//! `cases` reads every set's JSON into one shape; `instructions` runs an instruction through a
//! whole session with a probing operator and judges the route; `answers` judges one answer under
//! the answer rule; `table` tallies per kind and prints the table.

pub mod answers;
pub mod cases;
pub mod generated;
pub mod instructions;
pub mod table;
