//! Conversions between numpy arrays and the flat, row-major slices of the core.

use numpy::ndarray::{Array, ArrayD, IxDyn};
use numpy::{AllowTypeChange, IntoPyArray, PyArrayLikeDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::errors::{DimensionError, ParameterError, Result};

fn shape_str(shape: &[usize]) -> String {
    match shape {
        [one] => format!("({one},)"),
        s => format!("({})", s.iter().map(|d| d.to_string()).collect::<Vec<_>>().join(", ")),
    }
}

/// A float array of exactly `ndim` dimensions whose trailing dimensions are `tail`;
/// returns the values in row-major order and the leading length.
pub fn floats(obj: &Bound<'_, PyAny>, what: &str, ndim: usize, tail: &[usize]) -> Result<(Vec<f64>, usize)> {
    let arr: PyArrayLikeDyn<f64, AllowTypeChange> = obj.extract()?;
    let shape = arr.shape().to_vec();
    let want_tail_ok = shape.len() == ndim && shape[ndim - tail.len()..] == *tail;
    if !want_tail_ok {
        let expected = match (ndim, tail) {
            (1, [n]) => format!("shape ({n},)"),
            (2, [n]) => format!("shape (T, {n})"),
            _ => format!("{ndim} dimensions ending in {tail:?}"),
        };
        return Err(
            DimensionError::new_err(format!("{what}: expected {expected}, got shape {}", shape_str(&shape))).into()
        );
    }
    let lead = if ndim > tail.len() { shape[0] } else { 1 };
    Ok((arr.as_array().iter().copied().collect(), lead))
}

/// A 0/1 array (bool or integer) of `ndim` dimensions with trailing length `bits`.
pub fn bits(obj: &Bound<'_, PyAny>, what: &str, ndim: usize, bits: usize) -> Result<(Vec<u8>, usize)> {
    let arr: PyArrayLikeDyn<u8, AllowTypeChange> = obj.extract()?;
    let shape = arr.shape().to_vec();
    if shape.len() != ndim || shape[ndim - 1] != bits {
        let expected = if ndim == 1 { format!("({bits},)") } else { format!("(N, {bits})") };
        return Err(DimensionError::new_err(format!(
            "{what}: expected shape {expected}, got shape {}",
            shape_str(&shape)
        ))
        .into());
    }
    let lead = if ndim == 2 { shape[0] } else { 1 };
    Ok((arr.as_array().iter().copied().collect(), lead))
}

/// A read-only numpy array of the given shape holding `data`.
pub fn readonly<'py, T: numpy::Element>(py: Python<'py>, data: Vec<T>, shape: &[usize]) -> Result<Bound<'py, PyAny>> {
    let arr = owned(py, data, shape)?;
    arr.getattr("flags")?.setattr("writeable", false)?;
    Ok(arr)
}

/// A writable numpy array of the given shape holding `data` (results the caller owns).
pub fn owned<'py, T: numpy::Element>(py: Python<'py>, data: Vec<T>, shape: &[usize]) -> Result<Bound<'py, PyAny>> {
    let a: ArrayD<T> = Array::from_shape_vec(IxDyn(shape), data)
        .map_err(|e| DimensionError::new_err(format!("internal shape error: {e}")))?;
    Ok(a.into_pyarray(py).into_any())
}

/// A count, a size or an index from Python: an int >= 0. Taken as i128 so that a
/// negative value is refused here, naming the argument, instead of as a bare
/// OverflowError by the conversion.
pub fn natural(v: i128, what: &str) -> Result<usize> {
    usize::try_from(v).map_err(|_| ParameterError::new_err(format!("{what} = {v}: expected an integer >= 0")).into())
}

/// [`natural`] of an optional argument.
pub fn natural_opt(v: Option<i128>, what: &str) -> Result<Option<usize>> {
    v.map(|v| natural(v, what)).transpose()
}

/// A seed from Python: an int in [0, 2^64).
pub fn seed(v: i128, what: &str) -> Result<u64> {
    u64::try_from(v)
        .map_err(|_| ParameterError::new_err(format!("{what} = {v}: expected an integer in [0, 2^64)")).into())
}
