//! The GIL released around every call's Rust work, inside the calling Python
//! thread's pool (psdm_core::pool; `psdm.threads(n)` sets it). A call that may
//! run long goes through [`detach_long`]: Ctrl-C then stops it within a step,
//! whatever the number of threads (psdm_core::cancel).

use std::sync::mpsc;
use std::time::Duration;

use psdm_core::{cancel, pool};
use pyo3::exceptions::{PyOSError, PyRuntimeError};
use pyo3::prelude::*;

use crate::errors::{Error, Result};

#[pyfunction]
pub fn max_threads() -> usize {
    pool::max_threads()
}

#[pyfunction]
pub fn set_threads(n: Option<i128>) -> Result<Option<usize>> {
    Ok(pool::set(crate::convert::natural_opt(n, "threads")?)?)
}

#[pyfunction]
pub fn get_threads() -> Option<usize> {
    pool::get()
}

#[pyfunction]
pub fn threads_in_use(py: Python<'_>) -> usize {
    detach(py, rayon::current_num_threads)
}

#[pyfunction]
pub fn request_stop() {
    cancel::request();
}

#[pyfunction]
pub fn clear_stop() {
    cancel::clear();
}

/// Runs `f` with the GIL released, inside the calling thread's pool if one is set.
pub fn detach<T: Send>(py: Python<'_>, f: impl FnOnce() -> T + Send) -> T {
    let p = pool::current();
    py.detach(|| pool::install(p, f))
}

/// Calls of fewer steps than this run as a plain [`detach`]: the helper thread of
/// [`detach_long`] costs some 60 us, twenty times a small memory's training step
/// (a `partial_fit` per pair from Python ran at 15,000 steps/s through it), and
/// such a call ends long before a Ctrl-C would be waited for.
const SHORT_CALL_STEPS: usize = 256;

/// [`detach_long`] for a call of `steps` steps (rows, pairs), [`detach`] when it is short.
pub fn detach_steps<T: Send, E: Send>(
    py: Python<'_>,
    steps: usize,
    f: impl FnOnce() -> std::result::Result<T, E> + Send,
) -> Result<T>
where
    Error: From<E>,
{
    if steps < SHORT_CALL_STEPS { Ok(detach(py, f)?) } else { detach_long(py, f) }
}

/// How often a waiting thread runs Python's signal handlers.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// [`detach`] for a call that may run long (training, trials, recordings, batched
/// recall). The work runs on a helper thread while the calling thread wakes every
/// 50 ms to run Python's signal handlers; a KeyboardInterrupt (Ctrl-C) asks the
/// work to stop at its next step and is raised once it has. The request is
/// process-wide: every long call running then stops too.
pub fn detach_long<T: Send, E: Send>(py: Python<'_>, f: impl FnOnce() -> std::result::Result<T, E> + Send) -> Result<T>
where
    Error: From<E>,
{
    let p = pool::current();
    let (out, interrupt) = py.detach(|| {
        std::thread::scope(|s| {
            let (tx, rx) = mpsc::channel();
            s.spawn(move || tx.send(pool::install(p, f)));
            let mut interrupt: Option<PyErr> = None;
            loop {
                match rx.recv_timeout(SIGNAL_POLL) {
                    Ok(r) => return (Some(r), interrupt),
                    // The helper panicked; the scope re-raises its panic on exit.
                    Err(mpsc::RecvTimeoutError::Disconnected) => return (None, interrupt),
                    Err(mpsc::RecvTimeoutError::Timeout) if interrupt.is_none() => {
                        if let Err(e) = Python::attach(|py| py.check_signals()) {
                            cancel::request();
                            interrupt = Some(e);
                        }
                    }
                    Err(mpsc::RecvTimeoutError::Timeout) => {}
                }
            }
        })
    });
    if let Some(e) = interrupt {
        cancel::clear();
        return Err(e.into());
    }
    Ok(out.expect("a panic in the helper thread propagates out of the scope")?)
}

/// [`detach`] for reading a user's file: a stalled network mount can keep a read
/// waiting for as long as it likes, and nothing can stop the read itself. It runs
/// on a thread of its own while the calling thread runs Python's signal handlers
/// every 50 ms; a KeyboardInterrupt (Ctrl-C) is raised at once and the read is
/// abandoned (reading has no effect to undo; its thread ends with the read or
/// with the process).
pub fn detach_read<T: Send + 'static>(py: Python<'_>, f: impl FnOnce() -> T + Send + 'static) -> Result<T> {
    let (tx, rx) = mpsc::channel();
    let spawned = std::thread::Builder::new().name("psdm-read".into()).spawn(move || tx.send(f()));
    spawned.map_err(|e| Error::Py(PyOSError::new_err(format!("cannot start a thread to read with: {e}"))))?;
    py.detach(move || {
        loop {
            match rx.recv_timeout(SIGNAL_POLL) {
                Ok(r) => return Ok(r),
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    return Err(Error::Py(PyRuntimeError::new_err("the thread reading the file panicked")));
                }
                Err(mpsc::RecvTimeoutError::Timeout) => Python::attach(|py| py.check_signals())?,
            }
        }
    })
}
