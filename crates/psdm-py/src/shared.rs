//! What every memory object shares at the Python surface: the core value behind a
//! mutex, so that every long call runs with the GIL released and never meets a
//! borrow error, and the free-form JSON metadata saved with it.

use std::path::Path;
use std::sync::{Mutex, MutexGuard};

use psdm_core::Model;
use pyo3::prelude::*;

use crate::convert::{Obj, Out};
use serde_json::Value;

use crate::errors::Result;
use crate::json::{from_json, to_json};

pub struct Shared<T> {
    value: Mutex<T>,
    user: Mutex<Value>,
}

impl<T> Shared<T> {
    pub fn new(value: T, user: Value) -> Self {
        Shared { value: Mutex::new(value), user: Mutex::new(user) }
    }

    /// The core value; a panic in another call does not poison it for the next.
    pub fn lock(&self) -> MutexGuard<'_, T> {
        self.value.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn user(&self) -> MutexGuard<'_, Value> {
        self.user.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The metadata the object carries, as a Python object (None if there is none).
    pub fn metadata<'py>(&self, py: Python<'py>) -> Out<'py> {
        from_json(py, &self.user())
    }

    /// Saves `model` (built from this object's value) with `metadata`, or when None
    /// the metadata the object carries, atomically and with the GIL released; the
    /// object then carries what was saved.
    pub fn save(&self, py: Python<'_>, model: Model, path: &Path, metadata: Option<&Obj<'_>>) -> Result<()> {
        let value = match metadata {
            Some(m) => to_json(Some(m))?,
            None => self.user().clone(),
        };
        crate::threads::detach(py, || model.save(path, &value))?;
        *self.user() = value;
        Ok(())
    }
}
