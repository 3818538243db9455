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
    /// The call was stopped by a request to cancel it (Ctrl-C; see `cancel`).
    #[error("interrupted")]
    Interrupted,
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

/// An empty vector with room for `len` values, or a `Parameter` error naming
/// `what` and the size where the size overflows (`len` None) or the machine cannot
/// allocate it, instead of the process aborting.
pub fn try_capacity<T>(len: Option<usize>, what: &str) -> Result<Vec<T>> {
    let too_big = |size: String| CoreError::parameter(what, size, "a size this machine can allocate");
    let len = len.ok_or_else(|| too_big("more values than fit in memory".into()))?;
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| {
        let bytes = (len as u128) * (std::mem::size_of::<T>() as u128);
        too_big(format!("{len} values ({:.1} GB)", bytes as f64 / 1e9))
    })?;
    Ok(v)
}

/// `len` copies of `value`, with the errors of [`try_capacity`].
pub fn try_vec<T: Clone>(len: Option<usize>, value: T, what: &str) -> Result<Vec<T>> {
    let mut v = try_capacity(len, what)?;
    // try_capacity refused a None.
    v.resize(len.unwrap_or_default(), value);
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn impossible_sizes_are_errors_not_aborts() {
        let e = try_vec::<f64>(Some(usize::MAX / 4), 0.0, "locations x input_dim").unwrap_err().to_string();
        assert!(e.starts_with("locations x input_dim = ") && e.contains("GB"), "{e}");
        let e = try_vec::<f64>(None, 0.0, "history").unwrap_err().to_string();
        assert!(e.contains("more values than fit in memory"), "{e}");
        assert_eq!(try_vec(Some(3), 1.5, "x").unwrap(), vec![1.5; 3]);
    }
}
