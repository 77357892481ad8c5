//! Long calls watched for Ctrl-C: `mmauv.campaign` on a thread of its own while the calling
//! thread, the GIL released, runs Python's signal handlers ([`watched`]); `mmauv.run` and
//! `Result.write` on the calling thread, GIL released, taking it back now and then to run them
//! ([`Signals`]).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;

use crate::errors;

/// How often the calling thread looks for a signal.
const POLL: Duration = Duration::from_millis(100);

/// Runs `work` on a thread of its own while this thread, the GIL released but taken back every
/// [`POLL`], runs Python's signal handlers (`check_signals`). When one raises (Ctrl-C:
/// `KeyboardInterrupt`), `stop` is set, `work` is waited for (it looks at `stop` often and
/// returns soon after, leaving nothing half-done) and the handler's exception is returned. A
/// panic in `work` is a `RuntimeError` ([`errors::guarded`]).
pub fn watched<T: Send>(py: Python<'_>, work: impl FnOnce(&AtomicBool) -> T + Send) -> PyResult<T> {
    let stop = AtomicBool::new(false);
    std::thread::scope(|scope| {
        let (tx, rx) = mpsc::channel();
        let stop = &stop;
        scope.spawn(move || {
            let _ = tx.send(errors::guarded(|| work(stop)));
        });
        let mut rx = rx;
        loop {
            let (got, back) = py.detach(move || (rx.recv_timeout(POLL), rx));
            rx = back;
            match got {
                Ok(done) => return done,
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    return Err(PyRuntimeError::new_err("mmauv's worker thread stopped"));
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {}
            }
            if let Err(e) = py.check_signals() {
                stop.store(true, Ordering::SeqCst);
                let _ = py.detach(move || rx.recv());
                return Err(e);
            }
        }
    })
}

/// Python's signal handlers, run now and then from work that runs on the calling thread with
/// the GIL released (`mmauv.run`, `Result.write`): a thread of its own, as [`watched`] uses,
/// costs more than a short run (some 80 us against 130). [`Signals::raised`] is cheap enough to
/// be called once per control sample: it looks at the clock every [`EVERY`] calls, and takes
/// the GIL to run the handlers at most once per [`POLL`].
pub struct Signals {
    calls: u32,
    next: Instant,
    caught: Option<PyErr>,
}

/// How many calls of [`Signals::raised`] between two looks at the clock.
const EVERY: u32 = 256;

impl Signals {
    /// Starts watching; the first handlers run after [`POLL`].
    pub fn new() -> Self {
        Signals {
            calls: 0,
            next: Instant::now() + POLL,
            caught: None,
        }
    }

    /// True once a signal handler raised (Ctrl-C: `KeyboardInterrupt`); the exception is kept
    /// for [`Signals::caught`].
    pub fn raised(&mut self) -> bool {
        if self.caught.is_some() {
            return true;
        }
        self.calls += 1;
        if self.calls < EVERY {
            return false;
        }
        self.calls = 0;
        let now = Instant::now();
        if now < self.next {
            return false;
        }
        self.next = now + POLL;
        self.caught = Python::attach(|py| py.check_signals().err());
        self.caught.is_some()
    }

    /// The exception a signal handler raised, if one did.
    pub fn caught(self) -> Option<PyErr> {
        self.caught
    }
}
