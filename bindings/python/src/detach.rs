//! The GIL funnel: every core call that can take more than microseconds
//! runs here, with the GIL released, and its error converted once.

use crate::errors::CoreError;
use pyo3::prelude::*;

/// Runs `f` without the GIL and converts its error.
pub fn run<T, F>(py: Python<'_>, f: F) -> PyResult<T>
where
    T: Send,
    F: Send + FnOnce() -> Result<T, pointillist::Error>,
{
    py.detach(f).map_err(|e| PyErr::from(CoreError(e)))
}

/// Runs `f` on a worker thread without the GIL, checking for Ctrl-C every
/// 100 ms; on a signal the core is asked to stop (its [`Cancel`] is set),
/// the worker is joined and the signal's exception is raised.
///
/// [`Cancel`]: pointillist::cancel::Cancel
pub fn run_cancellable<T, F>(py: Python<'_>, f: F) -> PyResult<T>
where
    T: Send,
    F: Send + FnOnce(pointillist::cancel::Cancel<'_>) -> Result<T, pointillist::Error>,
{
    run_polling(py, f, || Ok(()))
}

/// [`run_cancellable`] that also calls `on_poll` (with the GIL) every 100 ms,
/// e.g. to update a progress bar from a counter the worker advances.
pub fn run_polling<T, F>(
    py: Python<'_>,
    f: F,
    mut on_poll: impl FnMut() -> PyResult<()>,
) -> PyResult<T>
where
    T: Send,
    F: Send + FnOnce(pointillist::cancel::Cancel<'_>) -> Result<T, pointillist::Error>,
{
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::mpsc::{channel, RecvTimeoutError};
    use std::time::Duration;
    let flag = AtomicBool::new(false);
    std::thread::scope(|s| {
        let (tx, rx) = channel();
        let flag_ref = &flag;
        s.spawn(move || {
            // On a worker of rayon's pool, so that the job's parallel loops
            // fork there instead of injecting work and sleeping on a latch
            // once per loop (per iteration in the iterative samplers).
            let r = rayon::scope(|_| f(pointillist::cancel::Cancel::new(flag_ref)));
            let _ = tx.send(r);
        });
        let mut rx = rx;
        loop {
            let (got, back) = py.detach(move || (rx.recv_timeout(Duration::from_millis(100)), rx));
            rx = back;
            match got {
                Ok(r) => return r.map_err(|e| PyErr::from(CoreError(e))),
                Err(RecvTimeoutError::Timeout) => {
                    if let Err(e) = py.check_signals().and_then(|_| on_poll()) {
                        flag.store(true, Ordering::Relaxed);
                        let _ = py.detach(move || rx.recv());
                        return Err(e);
                    }
                }
                Err(RecvTimeoutError::Disconnected) => {
                    return Err(pyo3::exceptions::PyRuntimeError::new_err(
                        "internal error: the worker stopped without a result",
                    ))
                }
            }
        }
    })
}
