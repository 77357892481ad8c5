//! Long calls (`mmauv.run`, `mmauv.campaign`) watched for Ctrl-C: the work on a thread of its
//! own, the GIL released, while the calling thread runs Python's signal handlers.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use mmauv::sim::{Outcome, Recorder, Simulation};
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

/// [`Simulation::run`] that gives up when `stop` is set, looked at once per control sample:
/// `None` then. Otherwise the same loop, so the same records bit for bit.
pub fn run_until<R: Recorder + ?Sized>(
    mut sim: Simulation,
    recorder: &mut R,
    stop: &AtomicBool,
) -> Option<Outcome> {
    sim.start(recorder);
    loop {
        if stop.load(Ordering::Relaxed) {
            return None;
        }
        let command = sim.command();
        sim.record(&command, true, recorder);
        if sim.finished() || sim.advance(&command).is_err() {
            break;
        }
    }
    Some(sim.outcome())
}
