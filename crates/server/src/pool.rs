//! The bounded worker pool that runs mode-1 sessions: a few threads, each a single-threaded
//! async executor. A session is CPU work (grounding, search, the query policy) between waits for
//! answers; while it waits it is a parked future, so hundreds of waiting missions cost no
//! threads, and planning never runs on the threads that serve the API.

use std::future::Future;
use std::pin::Pin;
use std::sync::atomic::{AtomicUsize, Ordering};

/// A job: builds its future on the worker thread (so the future need not be `Send`).
pub type Job = Box<dyn FnOnce() -> Pin<Box<dyn Future<Output = ()>>> + Send>;

/// A fixed set of worker threads that run session futures.
pub struct SessionPool {
    workers: Vec<tokio::sync::mpsc::UnboundedSender<Job>>,
    next: AtomicUsize,
}

impl SessionPool {
    /// A pool of `threads` workers (at least one).
    pub fn new(threads: usize) -> SessionPool {
        let workers = (0..threads.max(1))
            .map(|k| {
                let (tx, mut rx) = tokio::sync::mpsc::unbounded_channel::<Job>();
                std::thread::Builder::new()
                    .name(format!("coplan-session-{k}"))
                    .spawn(move || {
                        let rt = tokio::runtime::Builder::new_current_thread()
                            .enable_time()
                            .build()
                            .expect("a session worker's runtime starts");
                        let local = tokio::task::LocalSet::new();
                        local.block_on(&rt, async move {
                            while let Some(job) = rx.recv().await {
                                tokio::task::spawn_local(job());
                            }
                        });
                    })
                    .expect("a session worker starts");
                tx
            })
            .collect();
        SessionPool {
            workers,
            next: AtomicUsize::new(0),
        }
    }

    /// Runs `job` on the next worker (round robin).
    pub fn spawn(&self, job: Job) {
        let k = self.next.fetch_add(1, Ordering::Relaxed) % self.workers.len();
        // A worker only stops with the process.
        let _ = self.workers[k].send(job);
    }
}
