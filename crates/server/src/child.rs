//! Running an external program (espeak-ng, sox, PocketSphinx) as the server safely: a fixed
//! argument list (nothing a client sends is ever an argument), input on standard input or in
//! files the server creates, a time limit and an output limit on the child, and its standard
//! error kept out of every reply (it goes to the server's log, shortened).

use std::io::{Read, Write};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use thiserror::Error;

/// Why a child process gave no usable output. The messages name the program, never its
/// arguments, paths or standard error: they are what a client sees.
#[derive(Debug, Error, PartialEq, Eq)]
pub enum ChildError {
    /// The program is not installed.
    #[error("{program} is not installed on the server")]
    NotInstalled {
        /// The program.
        program: &'static str,
    },
    /// The program ran longer than allowed and was stopped.
    #[error("{program} took longer than {seconds} s and was stopped")]
    TimedOut {
        /// The program.
        program: &'static str,
        /// The limit.
        seconds: u64,
    },
    /// The program wrote more than allowed and was stopped.
    #[error("{program} produced more output than allowed and was stopped")]
    TooLarge {
        /// The program.
        program: &'static str,
    },
    /// The program failed.
    #[error("{program} failed")]
    Failed {
        /// The program.
        program: &'static str,
    },
}

/// Limits of one run.
#[derive(Debug, Clone, Copy)]
pub struct Limits {
    /// Wall time.
    pub time: Duration,
    /// Bytes of standard output.
    pub output: usize,
}

/// Runs `program` with the fixed `args`, writing `stdin` to its standard input; returns its
/// standard output.
pub fn run(
    program: &'static str,
    args: &[&std::ffi::OsStr],
    stdin: &[u8],
    limits: Limits,
) -> Result<Vec<u8>, ChildError> {
    let mut child = Command::new(program)
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => ChildError::NotInstalled { program },
            _ => ChildError::Failed { program },
        })?;
    let mut input = child.stdin.take().expect("stdin is piped");
    let data = stdin.to_vec();
    let writer = std::thread::spawn(move || {
        // A child that exits early closes its input: not an error here.
        let _ = input.write_all(&data);
    });
    let mut out = child.stdout.take().expect("stdout is piped");
    let max = limits.output;
    let reader = std::thread::spawn(move || {
        let mut buf = Vec::new();
        let mut chunk = [0u8; 64 * 1024];
        loop {
            match out.read(&mut chunk) {
                Ok(0) | Err(_) => return (buf, false),
                Ok(n) => {
                    if buf.len() + n > max {
                        return (buf, true);
                    }
                    buf.extend_from_slice(&chunk[..n]);
                }
            }
        }
    });
    let mut err = child.stderr.take().expect("stderr is piped");
    let err_reader = std::thread::spawn(move || {
        // Kept for the server's log only, and bounded.
        let mut buf = Vec::new();
        let _ = (&mut err).take(4096).read_to_end(&mut buf);
        let mut sink = std::io::sink();
        let _ = std::io::copy(&mut err, &mut sink);
        buf
    });
    let started = Instant::now();
    let mut reader = Some(reader);
    let mut output: Option<(Vec<u8>, bool)> = None;
    let status = loop {
        if let Ok(Some(s)) = child.try_wait() {
            break Some(s);
        }
        if reader.as_ref().is_some_and(|r| r.is_finished()) {
            let r = reader.take().expect("checked").join().unwrap_or_default();
            if r.1 {
                // Over the output limit: stop it now rather than at the time limit.
                let _ = child.kill();
                let _ = child.wait();
                let _ = writer.join();
                return Err(ChildError::TooLarge { program });
            }
            output = Some(r);
        }
        if started.elapsed() > limits.time {
            break None;
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    if status.is_none() {
        let _ = child.kill();
        let _ = child.wait();
        let _ = writer.join();
        return Err(ChildError::TimedOut {
            program,
            seconds: limits.time.as_secs(),
        });
    }
    let (buf, too_large) = match (output, reader) {
        (Some(o), _) => o,
        (None, Some(r)) => r.join().unwrap_or_default(),
        (None, None) => (Vec::new(), false),
    };
    let _ = writer.join();
    let stderr = err_reader.join().unwrap_or_default();
    if too_large {
        return Err(ChildError::TooLarge { program });
    }
    if !status.is_some_and(|s| s.success()) {
        eprintln!(
            "coplan serve: {program} failed: {}",
            String::from_utf8_lossy(&stderr)
                .lines()
                .next()
                .unwrap_or("")
                .chars()
                .take(200)
                .collect::<String>()
        );
        return Err(ChildError::Failed { program });
    }
    Ok(buf)
}

#[cfg(test)]
mod tests {
    use super::*;

    const L: Limits = Limits {
        time: Duration::from_secs(5),
        output: 1 << 20,
    };

    #[test]
    fn input_goes_through_standard_input_not_arguments() {
        let out = run("cat", &[], b"-f /etc/passwd", L).expect("cat runs");
        assert_eq!(out, b"-f /etc/passwd");
    }

    #[test]
    fn limits_stop_the_child() {
        let e = run(
            "sleep",
            &[std::ffi::OsStr::new("10")],
            b"",
            Limits {
                time: Duration::from_millis(200),
                output: 10,
            },
        );
        assert_eq!(
            e,
            Err(ChildError::TimedOut {
                program: "sleep",
                seconds: 0
            })
        );
        let e = run(
            "yes",
            &[],
            b"",
            Limits {
                time: Duration::from_secs(5),
                output: 1000,
            },
        );
        assert_eq!(e, Err(ChildError::TooLarge { program: "yes" }));
        assert_eq!(
            run("coplan-no-such-program", &[], b"", L),
            Err(ChildError::NotInstalled {
                program: "coplan-no-such-program"
            })
        );
    }
}
