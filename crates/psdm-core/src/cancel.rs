//! Cooperative cancellation of long calls: a process-wide flag that the training
//! loops of the memories and the simulator's trial and recording loops read once
//! per step (one relaxed atomic load), returning [`CoreError::Interrupted`] when it
//! is set. The Python bindings set it when Ctrl-C arrives during a call, so that
//! a run of many threads stops within a step instead of at its end. Reading it
//! changes no result: an uninterrupted call computes the same bits.

use std::sync::atomic::{AtomicBool, Ordering};

use crate::error::{CoreError, Result};

static CANCEL: AtomicBool = AtomicBool::new(false);

/// Asks every running call to stop at its next step.
pub fn request() {
    CANCEL.store(true, Ordering::Relaxed);
}

/// Clears the request (after the interrupted call has returned).
pub fn clear() {
    CANCEL.store(false, Ordering::Relaxed);
}

/// Whether a stop was requested.
pub fn requested() -> bool {
    CANCEL.load(Ordering::Relaxed)
}

/// `Err(Interrupted)` if a stop was requested: `cancel::check()?` in a loop.
#[inline]
pub fn check() -> Result<()> {
    if requested() { Err(CoreError::Interrupted) } else { Ok(()) }
}
