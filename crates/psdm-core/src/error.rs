//! The one error type of psdm-core: each variant is a sentence a user can act on.

use thiserror::Error;

pub type Result<T> = std::result::Result<T, CoreError>;

#[derive(Debug, Error)]
pub enum CoreError {
    /// An array of the wrong shape.
    #[error("{what}: expected {expected}, got {got}")]
    Dimension { what: String, expected: String, got: String },
    /// NaN or infinity in an input.
    #[error("{what}: element {index} is {value}; inputs must be finite")]
    NonFinite { what: String, index: usize, value: f64 },
    /// No data where some is needed.
    #[error("{0}")]
    Empty(String),
    /// A parameter outside its range.
    #[error("{name} = {value}: expected {expected}")]
    Parameter { name: String, value: String, expected: String },
    /// A model file that cannot be read as a psdm model.
    #[error("model file '{origin}': {reason}")]
    ModelFile { origin: String, reason: String },
    /// A model file written by a newer psdm.
    #[error(
        "model file '{origin}' has format version {found}; this psdm reads versions up to {supported}: upgrade psdm to load it"
    )]
    ModelVersion { origin: String, found: u64, supported: u64 },
    /// A failed read or write of a file.
    #[error("{path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
}

impl CoreError {
    pub fn parameter(name: &str, value: impl std::fmt::Display, expected: &str) -> Self {
        CoreError::Parameter { name: name.to_string(), value: value.to_string(), expected: expected.to_string() }
    }

    pub fn dimension(what: &str, expected: impl std::fmt::Display, got: impl std::fmt::Display) -> Self {
        CoreError::Dimension { what: what.to_string(), expected: expected.to_string(), got: got.to_string() }
    }
}

/// Checks that every value is finite; the error names the input and the element.
pub fn check_finite(what: &str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(index) => Err(CoreError::NonFinite { what: what.to_string(), index, value: values[index] }),
    }
}

/// Checks a slice length against an expected one.
pub fn check_len(what: &str, got: usize, expected: usize) -> Result<()> {
    if got == expected {
        Ok(())
    } else {
        Err(CoreError::dimension(what, format!("length {expected}"), format!("length {got}")))
    }
}
