//! The human-trajectory file `coplan intent` replays: CSV with the header `t,x,y,completed`,
//! one row per sample, `completed` listing the finished task ids separated by `;` (may be
//! empty). The per-step trace `coplan sim --trace` writes is read too: its `human_x`,
//! `human_y` and `completed` columns are the same trajectory. Documented in
//! `docs/layout-format.md`.

use crate::layout::Layout;
use crate::SimError;

/// One sample of a trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Time, seconds (strictly increasing along the file).
    pub t: f64,
    /// The human's position, metres.
    pub pos: [f64; 2],
    /// Per layout task, whether it is completed.
    pub completed: Vec<bool>,
}

/// Why a trajectory file was refused: the line (1-based) and what is wrong.
fn at(line: usize, reason: impl Into<String>) -> SimError {
    SimError::Trajectory {
        line,
        reason: reason.into(),
    }
}

/// Parses a trajectory over `layout`'s tasks.
pub fn parse(text: &str, layout: &Layout) -> Result<Vec<Sample>, SimError> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let Some((_, header)) = lines.next() else {
        return Err(at(1, "the trajectory is empty"));
    };
    let cols: Vec<&str> = header.split(',').map(str::trim).collect();
    // Either the trajectory format, or the simulator's trace (positions of both agents).
    let col = |name: &str| cols.iter().position(|c| *c == name);
    let (xi, yi, ci, width) = match (col("t"), col("x"), col("y"), col("human_x"), col("human_y")) {
        (Some(0), Some(1), Some(2), _, _) => (1, 2, 3, None),
        (Some(0), _, _, Some(x), Some(y)) => {
            (x, y, col("completed").unwrap_or(usize::MAX), Some(cols.len()))
        }
        _ => {
            return Err(at(
                1,
                format!(
                    "the header must be `t,x,y,completed` (or the trace of `coplan sim --trace`), got `{header}`"
                ),
            ))
        }
    };
    let mut rows = Vec::new();
    let mut last_t = f64::NEG_INFINITY;
    for (i, line) in lines {
        let n = i + 1;
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        match width {
            None if f.len() < 3 || f.len() > 4 => {
                return Err(at(
                    n,
                    format!("expected 3 or 4 fields (t,x,y,completed), got {}", f.len()),
                ))
            }
            Some(w) if f.len() != w => {
                return Err(at(
                    n,
                    format!("expected {w} fields as in the header, got {}", f.len()),
                ))
            }
            _ => {}
        }
        let num = |k: usize, name: &str| -> Result<f64, SimError> {
            let v: f64 = f[k]
                .parse()
                .map_err(|_| at(n, format!("`{name}` is not a number: `{}`", f[k])))?;
            if !v.is_finite() {
                return Err(at(n, format!("`{name}` must be finite, got {v}")));
            }
            Ok(v)
        };
        let (t, x, y) = (num(0, "t")?, num(xi, "x")?, num(yi, "y")?);
        if t <= last_t {
            return Err(at(
                n,
                format!("time {t} does not increase (previous {last_t})"),
            ));
        }
        last_t = t;
        let mut completed = vec![false; layout.tasks.len()];
        if let Some(list) = f.get(ci) {
            for id in list.split(';').map(str::trim).filter(|s| !s.is_empty()) {
                let k = layout.task_index(id).ok_or_else(|| {
                    at(
                        n,
                        format!(
                            "unknown task id `{id}`; the layout has: {}",
                            layout
                                .tasks
                                .iter()
                                .map(|t| t.id.as_str())
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    )
                })?;
                completed[k] = true;
            }
        }
        rows.push(Sample {
            t,
            pos: [x, y],
            completed,
        });
    }
    Ok(rows)
}

/// The header line.
pub const HEADER: &str = "t,x,y,completed";

/// One sample as a CSV row (no newline); floats in Rust's shortest round-trip form.
pub fn row(s: &Sample, layout: &Layout) -> String {
    let done: Vec<&str> = layout
        .tasks
        .iter()
        .zip(&s.completed)
        .filter(|(_, &c)| c)
        .map(|(t, _)| t.id.as_str())
        .collect();
    format!("{},{},{},{}", s.t, s.pos[0], s.pos[1], done.join(";"))
}

/// A whole trajectory file.
pub fn to_csv(samples: &[Sample], layout: &Layout) -> String {
    let mut out = String::from(HEADER);
    out.push('\n');
    for s in samples {
        out.push_str(&row(s, layout));
        out.push('\n');
    }
    out
}
