//! Running an external program (espeak-ng, PocketSphinx) as the server safely: a fixed argument
//! list (nothing a client sends is ever an argument), input on standard input or in files the
//! server creates, a time limit and an output limit on the child, and its standard error kept out
//! of every reply (it goes to the server's log, shortened). The child is a future's: it is
//! killed when the future is dropped, that is when its request times out or its client goes
//! away, so no program outlives the request that started it. It costs no thread: its pipes are
//! read on the async runtime.

use std::process::Stdio;
use std::time::{Duration, Instant};

use thiserror::Error;
use tokio::io::{AsyncReadExt, AsyncWriteExt};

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

/// Reads `r` to its end, or stops after `max` bytes (`Err(())`).
async fn read_bounded(mut r: impl tokio::io::AsyncRead + Unpin, max: usize) -> Result<Vec<u8>, ()> {
    let mut buf = Vec::new();
    let mut chunk = vec![0u8; 64 * 1024];
    loop {
        match r.read(&mut chunk).await {
            Ok(0) | Err(_) => return Ok(buf),
            Ok(n) if buf.len() + n > max => return Err(()),
            Ok(n) => buf.extend_from_slice(&chunk[..n]),
        }
    }
}

/// The first line of a child's standard error (for the server's log), reading the rest away.
async fn first_line(mut r: impl tokio::io::AsyncRead + Unpin) -> String {
    let mut kept = Vec::new();
    let mut chunk = [0u8; 4096];
    while let Ok(n) = r.read(&mut chunk).await {
        if n == 0 {
            break;
        }
        if kept.len() < 4096 {
            kept.extend_from_slice(&chunk[..n.min(4096 - kept.len())]);
        }
    }
    let text = String::from_utf8_lossy(&kept);
    text.lines()
        .next()
        .unwrap_or("")
        .chars()
        .take(200)
        .collect()
}

/// What a run keeps until its child is gone (the request's speech permit): a clone goes with the
/// child, so the permit is free only once the child has been reaped, also when the request gave
/// up first. Else a dropped request's child, killed but not yet reaped, and the next request's
/// would be two children under one permit (seen in the soak test: 3 children under a cap of 2).
pub type Hold = std::sync::Arc<dyn Send + Sync>;

/// Runs `program` with the fixed `args`, writing `stdin` to its standard input; returns its
/// standard output. Dropping the future kills the child and reaps it before `hold` is let go.
pub async fn run(
    program: &'static str,
    args: &[&std::ffi::OsStr],
    stdin: &[u8],
    limits: Limits,
    hold: Hold,
) -> Result<Vec<u8>, ChildError> {
    let args: Vec<std::ffi::OsString> = args.iter().map(|a| a.to_os_string()).collect();
    let stdin = stdin.to_vec();
    // Dropping this future drops `cancel`: the task then kills and reaps the child.
    let (_cancel, cancelled) = tokio::sync::oneshot::channel::<()>();
    let task = tokio::spawn(async move {
        let r = run_until(program, &args, &stdin, limits, cancelled).await;
        drop(hold);
        r
    });
    task.await.unwrap_or(Err(ChildError::Failed { program }))
}

/// [`run`]'s child, until it ends or `cancelled` resolves (then it is killed and reaped).
async fn run_until(
    program: &'static str,
    args: &[std::ffi::OsString],
    stdin: &[u8],
    limits: Limits,
    cancelled: tokio::sync::oneshot::Receiver<()>,
) -> Result<Vec<u8>, ChildError> {
    let mut child = tokio::process::Command::new(program)
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .kill_on_drop(true)
        .spawn()
        .map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => ChildError::NotInstalled { program },
            _ => ChildError::Failed { program },
        })?;
    let outcome = tokio::select! {
        r = drive(&mut child, program, stdin, limits) => Some(r),
        _ = cancelled => None,
    };
    match outcome {
        Some(r) => r,
        None => {
            // `kill` waits for the child: it is reaped before the hold goes.
            let _ = child.kill().await;
            Err(ChildError::Failed { program })
        }
    }
}

/// Feeds and reads `child` within `limits`; its output, or why there is none.
async fn drive(
    child: &mut tokio::process::Child,
    program: &'static str,
    stdin: &[u8],
    limits: Limits,
) -> Result<Vec<u8>, ChildError> {
    let started = Instant::now();
    let mut input = child.stdin.take().expect("stdin is piped");
    let out = child.stdout.take().expect("stdout is piped");
    let err = child.stderr.take().expect("stderr is piped");
    let write = async move {
        // A child that exits early closes its input: not an error here.
        let _ = input.write_all(stdin).await;
        drop(input);
    };
    let work = async {
        let ((), out, err) = tokio::join!(write, read_bounded(out, limits.output), first_line(err));
        (out, err)
    };
    let (out, err) = match tokio::time::timeout(limits.time, work).await {
        Ok(r) => r,
        Err(_) => {
            let _ = child.kill().await;
            return Err(ChildError::TimedOut {
                program,
                seconds: limits.time.as_secs(),
            });
        }
    };
    let Ok(out) = out else {
        // Over the output limit: stopped now rather than at the time limit.
        let _ = child.kill().await;
        return Err(ChildError::TooLarge { program });
    };
    let left = limits.time.saturating_sub(started.elapsed());
    let status = match tokio::time::timeout(left, child.wait()).await {
        Ok(Ok(s)) => s,
        _ => {
            let _ = child.kill().await;
            return Err(ChildError::Failed { program });
        }
    };
    if !status.success() {
        eprintln!("coplan serve: {program} failed: {err}");
        return Err(ChildError::Failed { program });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const L: Limits = Limits {
        time: Duration::from_secs(5),
        output: 1 << 20,
    };

    fn hold() -> Hold {
        std::sync::Arc::new(())
    }

    fn block_on<F: std::future::Future>(f: F) -> F::Output {
        tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .expect("runtime")
            .block_on(f)
    }

    #[test]
    fn input_goes_through_standard_input_not_arguments() {
        let out = block_on(run("cat", &[], b"-f /etc/passwd", L, hold())).expect("cat runs");
        assert_eq!(out, b"-f /etc/passwd");
    }

    #[test]
    fn limits_stop_the_child() {
        let e = block_on(run(
            "sleep",
            &[std::ffi::OsStr::new("10")],
            b"",
            Limits {
                time: Duration::from_millis(200),
                output: 10,
            },
            hold(),
        ));
        assert_eq!(
            e,
            Err(ChildError::TimedOut {
                program: "sleep",
                seconds: 0
            })
        );
        let e = block_on(run(
            "yes",
            &[],
            b"",
            Limits {
                time: Duration::from_secs(5),
                output: 1000,
            },
            hold(),
        ));
        assert_eq!(e, Err(ChildError::TooLarge { program: "yes" }));
        assert_eq!(
            block_on(run("coplan-no-such-program", &[], b"", L, hold())),
            Err(ChildError::NotInstalled {
                program: "coplan-no-such-program"
            })
        );
    }

    #[test]
    fn a_dropped_run_kills_its_child() {
        let dir = std::env::temp_dir().join(format!("coplan-child-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let marker = dir.join("still-running");
        let script = format!("sleep 1; touch {}", marker.display());
        block_on(async {
            let args = [std::ffi::OsStr::new("-c"), std::ffi::OsStr::new(&script)];
            let run = run("sh", &args, b"", L, hold());
            // The request gives up after 100 ms.
            assert!(tokio::time::timeout(Duration::from_millis(100), run)
                .await
                .is_err());
        });
        std::thread::sleep(Duration::from_millis(1500));
        assert!(!marker.exists(), "the child outlived its future");
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// The hold is let go only once the dropped run's child is gone, reaped too (a zombie still
    /// counts as a child under the speech cap): the soak test's cap.
    #[test]
    fn a_dropped_runs_hold_outlasts_its_child() {
        // `sleep` under a name of its own, so `/proc/*/comm` finds it (zombie or not): a symlink,
        // whose name becomes the comm, not a copy (a copy still open for writing while another
        // test's thread forks makes the exec fail with ETXTBSY, and the run end at once; seen
        // once in a plain `cargo test --workspace`).
        let dir = std::env::temp_dir().join(format!("coplan-hold-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let name = format!("cph{}", std::process::id() % 1_000_000);
        let exe = dir.join(&name);
        let _ = std::fs::remove_file(&exe);
        std::os::unix::fs::symlink("/bin/sleep", &exe).expect("a link to sleep");
        let program: &'static str = Box::leak(exe.display().to_string().into_boxed_str());
        let there = |name: &str| {
            std::fs::read_dir("/proc")
                .into_iter()
                .flatten()
                .flatten()
                .any(|e| {
                    std::fs::read_to_string(e.path().join("comm")).is_ok_and(|c| c.trim() == name)
                })
        };
        let held = hold();
        let probe = std::sync::Arc::downgrade(&held);
        let rt = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .enable_all()
            .build()
            .expect("runtime");
        rt.block_on(async {
            let args = [std::ffi::OsStr::new("30")];
            let run = run(program, &args, b"", L, held);
            assert!(tokio::time::timeout(Duration::from_millis(300), run)
                .await
                .is_err());
            // Until the hold is free, the child may still be there; once it is, never.
            let t0 = Instant::now();
            while probe.strong_count() > 0 {
                assert!(
                    t0.elapsed() < Duration::from_secs(5),
                    "the hold was never let go"
                );
                tokio::time::sleep(Duration::from_millis(1)).await;
            }
            assert!(
                !there(&name),
                "the hold went while the child was still there"
            );
        });
        let _ = std::fs::remove_dir_all(&dir);
    }
}
