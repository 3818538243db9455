//! How many threads a call may use: `psdm.threads(n)` (a context manager in
//! Python) sets a rayon pool of n threads for the calling Python thread, and every
//! binding runs its Rust work inside it with the GIL released ([`detach`]). With
//! none set, rayon's global pool (one thread per core). Each Python thread builds
//! its own pools, once per size, and keeps them while it lives (building one
//! costs a thread spawn per worker): two Python threads under `threads(1)` then
//! run side by side instead of queueing for one shared worker. Results do not
//! depend on the thread count (docs/memories.md).
//!
//! A call that may run long goes through [`detach_long`]: Ctrl-C then stops it
//! within a step, whatever the number of threads (psdm_core::cancel).

use std::cell::RefCell;
use std::collections::HashMap;
use std::sync::{Arc, mpsc};
use std::time::Duration;

use pyo3::exceptions::{PyOSError, PyRuntimeError};
use pyo3::prelude::*;
use rayon::{ThreadPool, ThreadPoolBuilder};

use crate::errors::{Error, ParameterError, Result};

thread_local! {
    static CURRENT: RefCell<Option<(usize, Arc<ThreadPool>)>> = const { RefCell::new(None) };
    /// This thread's pools, by size.
    static POOLS: RefCell<HashMap<usize, Arc<ThreadPool>>> = RefCell::new(HashMap::new());
}

/// The most threads a pool may have: four per core (more only thrash; 10,000
/// froze a 2-core machine).
#[pyfunction]
pub fn max_threads() -> usize {
    4 * std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Sets the pool of the calling Python thread to `n` threads (None: rayon's global
/// pool); returns the previous setting. `psdm.threads` wraps it.
#[pyfunction]
#[pyo3(signature = (n))]
pub fn set_threads(n: Option<i128>) -> Result<Option<usize>> {
    let pool = match crate::convert::natural_opt(n, "threads")? {
        None => None,
        Some(n) => {
            let most = max_threads();
            if !(1..=most).contains(&n) {
                return Err(ParameterError::new_err(format!(
                    "threads = {n}: expected an integer from 1 to {most} (4 per core on this machine)"
                ))
                .into());
            }
            let cached = POOLS.with(|c| c.borrow().get(&n).cloned());
            let pool = match cached {
                Some(p) => p,
                None => {
                    let p = ThreadPoolBuilder::new().num_threads(n).build().map_err(|e| {
                        ParameterError::new_err(format!("threads = {n}: could not start the threads ({e})"))
                    })?;
                    let p = Arc::new(p);
                    POOLS.with(|c| c.borrow_mut().insert(n, p.clone()));
                    p
                }
            };
            Some((n, pool))
        }
    };
    Ok(CURRENT.with(|c| c.replace(pool)).map(|(n, _)| n))
}

/// The calling Python thread's setting (None: rayon's global pool).
#[pyfunction]
pub fn get_threads() -> Option<usize> {
    CURRENT.with(|c| c.borrow().as_ref().map(|(n, _)| *n))
}

/// How many threads a call from here runs on: the pool's size if one is set, else
/// the global pool's.
#[pyfunction]
pub fn threads_in_use(py: Python<'_>) -> usize {
    detach(py, rayon::current_num_threads)
}

/// The calling Python thread's pool, if `set_threads` set one.
fn current_pool() -> Option<Arc<ThreadPool>> {
    CURRENT.with(|c| c.borrow().as_ref().map(|(_, p)| p.clone()))
}

/// Runs `f` with the GIL released, inside the calling thread's pool if one is set.
pub fn detach<T, F>(py: Python<'_>, f: F) -> T
where
    F: FnOnce() -> T + Send,
    T: Send,
{
    let pool = current_pool();
    py.detach(|| match pool {
        Some(p) => p.install(f),
        None => f(),
    })
}

/// Asks every running psdm call, on every thread, to stop at its next step (it
/// then raises KeyboardInterrupt); `clear_stop` ends the request once they have.
/// For a Python thread that waits on others when Ctrl-C reaches it.
#[pyfunction]
pub fn request_stop() {
    psdm_core::cancel::request();
}

/// Ends a request made by `request_stop`.
#[pyfunction]
pub fn clear_stop() {
    psdm_core::cancel::clear();
}

/// Calls of fewer steps than this run as a plain [`detach`]: the helper thread of
/// [`detach_long`] costs some 60 us, twenty times a small memory's training step
/// (a `partial_fit` per pair from Python ran at 15,000 steps/s through it), and
/// such a call ends long before a Ctrl-C would be waited for.
const SHORT_CALL_STEPS: usize = 256;

/// [`detach_long`] for a call of `steps` steps (rows, pairs), [`detach`] when it is short.
pub fn detach_steps<T, E, F>(py: Python<'_>, steps: usize, f: F) -> Result<T>
where
    F: FnOnce() -> std::result::Result<T, E> + Send,
    T: Send,
    E: Send,
    Error: From<E>,
{
    if steps < SHORT_CALL_STEPS { Ok(detach(py, f)?) } else { detach_long(py, f) }
}

/// How often a long call's waiting thread runs Python's signal handlers.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// [`detach`] for a call that may run long (training, trials, recordings, batched
/// recall). The work runs on a helper thread while the calling thread wakes every
/// 50 ms to run Python's signal handlers; a KeyboardInterrupt (Ctrl-C) asks the
/// work to stop at its next step (`psdm_core::cancel`) and is raised once it has.
/// The request is process-wide: every long call running then stops too.
pub fn detach_long<T, E, F>(py: Python<'_>, f: F) -> Result<T>
where
    F: FnOnce() -> std::result::Result<T, E> + Send,
    T: Send,
    E: Send,
    Error: From<E>,
{
    let pool = current_pool();
    let (out, interrupt) = py.detach(|| {
        std::thread::scope(|s| {
            let (tx, rx) = mpsc::channel();
            s.spawn(move || {
                let r = match pool {
                    Some(p) => p.install(f),
                    None => f(),
                };
                let _ = tx.send(r);
            });
            let mut interrupt: Option<PyErr> = None;
            loop {
                match rx.recv_timeout(SIGNAL_POLL) {
                    Ok(r) => return (Some(r), interrupt),
                    // The helper panicked; the scope re-raises its panic on exit.
                    Err(mpsc::RecvTimeoutError::Disconnected) => return (None, interrupt),
                    Err(mpsc::RecvTimeoutError::Timeout) => {
                        if interrupt.is_none()
                            && let Err(e) = Python::attach(|py| py.check_signals())
                        {
                            psdm_core::cancel::request();
                            interrupt = Some(e);
                        }
                    }
                }
            }
        })
    });
    if let Some(e) = interrupt {
        psdm_core::cancel::clear();
        return Err(e.into());
    }
    match out {
        Some(r) => Ok(r?),
        None => unreachable!("a panic in the helper thread propagates out of the scope"),
    }
}

/// [`detach`] for reading a user's file: a stalled network mount can keep a read
/// waiting for as long as it likes, and nothing can stop the read itself. It runs
/// on a thread of its own while the calling thread wakes every 50 ms to run
/// Python's signal handlers; a KeyboardInterrupt (Ctrl-C) is raised at once and
/// the read is abandoned (reading has no effect to undo; its thread ends with the
/// read or with the process).
pub fn detach_read<T, F>(py: Python<'_>, f: F) -> Result<T>
where
    F: FnOnce() -> T + Send + 'static,
    T: Send + 'static,
{
    let (tx, rx) = mpsc::channel();
    std::thread::Builder::new()
        .name("psdm-read".into())
        .spawn(move || {
            let _ = tx.send(f());
        })
        .map_err(|e| Error::Py(PyOSError::new_err(format!("cannot start a thread to read with: {e}"))))?;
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
