//! Progress of long commands: a bar on a terminal, a plain line every few seconds elsewhere
//! (CI logs, `2> log`), nothing with `--quiet`.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};

/// How often a line is printed when standard error is not a terminal.
const EVERY: Duration = Duration::from_secs(5);

/// A progress reporter over `total` units of work.
pub enum Progress {
    /// A bar (standard error is a terminal).
    Bar(ProgressBar),
    /// Lines on standard error.
    Lines {
        /// What is counted ("runs").
        what: &'static str,
        /// The command's name, for the line.
        name: &'static str,
        total: usize,
        done: AtomicUsize,
        started: Instant,
        last: Mutex<Instant>,
    },
    /// Nothing.
    Quiet,
}

impl Progress {
    /// A reporter for `total` `what`s of command `name`.
    pub fn new(name: &'static str, what: &'static str, total: usize, quiet: bool) -> Progress {
        if quiet {
            return Progress::Quiet;
        }
        if std::io::stderr().is_terminal() {
            let pb = ProgressBar::new(total as u64);
            pb.set_style(
                ProgressStyle::with_template(&format!(
                    "{{bar:40}} {{pos}}/{{len}} {what}, {{elapsed}} elapsed, eta {{eta}}"
                ))
                .expect("a valid template"),
            );
            return Progress::Bar(pb);
        }
        let now = Instant::now();
        Progress::Lines {
            what,
            name,
            total,
            done: AtomicUsize::new(0),
            started: now,
            last: Mutex::new(now),
        }
    }

    /// One unit done.
    pub fn inc(&self) {
        match self {
            Progress::Bar(pb) => pb.inc(1),
            Progress::Lines {
                what,
                name,
                total,
                done,
                started,
                last,
            } => {
                let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                let mut last = last.lock().expect("progress lock");
                if last.elapsed() >= EVERY {
                    *last = Instant::now();
                    let t = started.elapsed().as_secs_f64();
                    eprintln!(
                        "coplan {name}: {n}/{total} {what}, {t:.0} s, {:.1} {what}/s",
                        n as f64 / t.max(1e-9)
                    );
                }
            }
            Progress::Quiet => {}
        }
    }

    /// The work is over.
    pub fn finish(&self) {
        match self {
            Progress::Bar(pb) => pb.finish_and_clear(),
            Progress::Lines {
                what,
                name,
                total,
                started,
                ..
            } => eprintln!(
                "coplan {name}: {total} {what} in {:.1} s",
                started.elapsed().as_secs_f64()
            ),
            Progress::Quiet => {}
        }
    }
}
