//! Free-form metadata: Python objects <-> JSON, through Python's own json module.

use std::path::Path;
use std::sync::Mutex;

use psdm_core::Model;
use pyo3::prelude::*;
use serde_json::Value;

use crate::errors::{ParameterError, core_err};

pub fn to_json(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Value> {
    let Some(obj) = obj else {
        return Ok(Value::Null);
    };
    let text: String = obj.py().import("json")?.call_method1("dumps", (obj,))?.extract()?;
    serde_json::from_str(&text).map_err(|e| ParameterError::new_err(format!("metadata: not JSON ({e})")))
}

pub fn from_json<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    let text = v.to_string();
    py.import("json")?.call_method1("loads", (text,))
}

/// The metadata an object carries, as a Python object (None if there is none).
pub fn metadata_of<'py>(py: Python<'py>, user: &Mutex<Value>) -> PyResult<Bound<'py, PyAny>> {
    from_json(py, &user.lock().unwrap_or_else(|e| e.into_inner()))
}

/// Saves a model with `metadata` (or, when None, the metadata the object carries),
/// atomically and with the GIL released; the object then carries what was saved.
pub fn save_model(
    py: Python<'_>,
    model: Model,
    path: &Path,
    metadata: Option<&Bound<'_, PyAny>>,
    user: &Mutex<Value>,
) -> PyResult<()> {
    let value = match metadata {
        Some(m) => to_json(Some(m))?,
        None => user.lock().unwrap_or_else(|e| e.into_inner()).clone(),
    };
    py.detach(|| model.save(path, &value)).map_err(core_err)?;
    *user.lock().unwrap_or_else(|e| e.into_inner()) = value;
    Ok(())
}
