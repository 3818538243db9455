//! Free-form metadata: Python objects <-> JSON, through Python's own json module.

use pyo3::prelude::*;

use crate::convert::{Obj, Out};
use serde_json::Value;

use crate::errors::{ParameterError, Result};

pub fn to_json(obj: Option<&Obj<'_>>) -> Result<Value> {
    let Some(obj) = obj else {
        return Ok(Value::Null);
    };
    let text: String = obj.py().import("json")?.call_method1("dumps", (obj,))?.extract()?;
    Ok(serde_json::from_str(&text).map_err(|e| ParameterError::new_err(format!("metadata: not JSON ({e})")))?)
}

/// A Rust value of plain fields (a configuration) as Python objects, through its
/// serde form. Such a value always serialises: structs of numbers, strings, lists
/// and unit enums, no map with non-string keys.
pub fn serialised<'py, T: serde::Serialize>(py: Python<'py>, v: &T) -> Out<'py> {
    from_json(py, &serde_json::to_value(v).expect("a configuration of plain fields serialises"))
}

pub fn from_json<'py>(py: Python<'py>, v: &Value) -> Out<'py> {
    let text = v.to_string();
    Ok(py.import("json")?.call_method1("loads", (text,))?)
}
