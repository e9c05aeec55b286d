//! Waiting without a thread per waiter: a minimal `block_on` for synchronous callers, and one
//! shared timer thread that wakes futures at their deadlines.
//!
//! A dialogue session is an `async` function so that a front end with many sessions waiting
//! for answers (the web server) parks them as futures rather than as OS threads. Synchronous
//! front ends (the terminal, the benchmark, the ROS node's worker) drive one session to the end
//! with [`block_on`]. Answer time-outs need a clock that can wake a parked future; [`Deadline`]
//! registers with a single timer thread shared by the whole process, so a thousand waiting
//! sessions cost one thread, not a thousand.

use std::collections::BinaryHeap;
use std::future::Future;
use std::pin::{pin, Pin};
use std::sync::{Arc, Condvar, Mutex, OnceLock};
use std::task::{Context, Poll, Wake, Waker};
use std::thread::Thread;
use std::time::{Duration, Instant};

struct ThreadWaker(Thread);

impl Wake for ThreadWaker {
    fn wake(self: Arc<Self>) {
        self.0.unpark();
    }

    fn wake_by_ref(self: &Arc<Self>) {
        self.0.unpark();
    }
}

/// Runs a future to completion on the calling thread, parking it while the future waits.
pub fn block_on<F: Future>(fut: F) -> F::Output {
    let mut fut = pin!(fut);
    let waker = Waker::from(Arc::new(ThreadWaker(std::thread::current())));
    let mut cx = Context::from_waker(&waker);
    loop {
        if let Poll::Ready(v) = fut.as_mut().poll(&mut cx) {
            return v;
        }
        std::thread::park();
    }
}

/// A wake-up request: at `at`, wake `waker`.
struct Entry {
    at: Instant,
    waker: Waker,
}

impl PartialEq for Entry {
    fn eq(&self, other: &Self) -> bool {
        self.at == other.at
    }
}
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Entry {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        // A min-heap on time.
        other.at.cmp(&self.at)
    }
}

struct Timer {
    queue: Mutex<BinaryHeap<Entry>>,
    changed: Condvar,
}

fn timer() -> &'static Timer {
    static TIMER: OnceLock<&'static Timer> = OnceLock::new();
    TIMER.get_or_init(|| {
        let t: &'static Timer = Box::leak(Box::new(Timer {
            queue: Mutex::new(BinaryHeap::new()),
            changed: Condvar::new(),
        }));
        std::thread::Builder::new()
            .name("coplan-timer".into())
            .spawn(move || run_timer(t))
            .expect("the timer thread starts");
        t
    })
}

fn run_timer(t: &'static Timer) {
    let mut q = t.queue.lock().expect("timer lock");
    loop {
        let now = Instant::now();
        while q.peek().is_some_and(|e| e.at <= now) {
            let e = q.pop().expect("peeked");
            e.waker.wake();
        }
        q = match q.peek().map(|e| e.at) {
            Some(at) => {
                t.changed
                    .wait_timeout(q, at.saturating_duration_since(now))
                    .expect("timer lock")
                    .0
            }
            None => t.changed.wait(q).expect("timer lock"),
        };
    }
}

/// Asks the shared timer thread to wake `waker` at `at`. Waking a future early is harmless: it
/// polls, sees its deadline has not passed, and asks again.
pub fn wake_at(at: Instant, waker: Waker) {
    let t = timer();
    t.queue
        .lock()
        .expect("timer lock")
        .push(Entry { at, waker });
    t.changed.notify_one();
}

/// A point in time a future can wait for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Deadline(pub Instant);

impl Deadline {
    /// `after` from now.
    pub fn after(after: Duration) -> Deadline {
        Deadline(Instant::now() + after)
    }

    /// Whether it has passed; if not, arranges for `cx`'s waker to be woken when it does.
    pub fn poll_passed(&self, cx: &mut Context<'_>) -> bool {
        if Instant::now() >= self.0 {
            return true;
        }
        wake_at(self.0, cx.waker().clone());
        false
    }
}

/// Sleeps until `d` (for tests and simulated humans with a response delay).
pub fn sleep_until(d: Deadline) -> impl Future<Output = ()> {
    std::future::poll_fn(move |cx| {
        if d.poll_passed(cx) {
            Poll::Ready(())
        } else {
            Poll::Pending
        }
    })
}

/// A boxed future borrowing for `'a` (what object-safe async seams return).
pub type BoxFuture<'a, T> = Pin<Box<dyn Future<Output = T> + 'a>>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_on_runs_ready_and_timed_futures() {
        assert_eq!(block_on(async { 1 + 1 }), 2);
        let t0 = Instant::now();
        block_on(sleep_until(Deadline::after(Duration::from_millis(30))));
        assert!(t0.elapsed() >= Duration::from_millis(30));
    }

    #[test]
    fn many_sleepers_share_one_timer() {
        let handles: Vec<_> = (0..20)
            .map(|k| {
                std::thread::spawn(move || {
                    block_on(sleep_until(Deadline::after(Duration::from_millis(5 * k))));
                })
            })
            .collect();
        for h in handles {
            h.join().expect("sleeper");
        }
    }
}
