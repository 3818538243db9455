//! Conversions between Python values and the core's and the simulator's: numpy
//! arrays to and from flat row-major slices, counts, seeds, poses, goals, layouts.

use numpy::ndarray::{Array, ArrayD, IxDyn};
use numpy::{AllowTypeChange, IntoPyArray, PyArrayLikeDyn, PyUntypedArrayMethods};
use psdm_sim::{Group, Layout, Pose, Region};
use pyo3::prelude::*;

use crate::errors::{DimensionError, NonFiniteError, ParameterError, Result};

/// Any Python object, and a binding's result that is one.
pub type Obj<'py> = Bound<'py, PyAny>;
pub type Out<'py> = Result<Bound<'py, PyAny>>;
/// Demonstrations as (perceptions, motors) pairs.
pub type Pairs<'py> = Vec<(Obj<'py>, Obj<'py>)>;

fn shape_str(shape: &[usize]) -> String {
    match shape {
        [one] => format!("({one},)"),
        s => format!("({})", s.iter().map(|d| d.to_string()).collect::<Vec<_>>().join(", ")),
    }
}

fn shape_error<T>(what: &str, expected: String, shape: &[usize]) -> Result<T> {
    Err(DimensionError::new_err(format!("{what}: expected {expected}, got shape {}", shape_str(shape))).into())
}

/// A float array of exactly `ndim` dimensions whose trailing dimensions are `tail`;
/// returns the values in row-major order and the leading length.
pub fn floats(obj: &Obj<'_>, what: &str, ndim: usize, tail: &[usize]) -> Result<(Vec<f64>, usize)> {
    let arr: PyArrayLikeDyn<f64, AllowTypeChange> = obj.extract()?;
    let shape = arr.shape().to_vec();
    if !(shape.len() == ndim && shape[ndim - tail.len()..] == *tail) {
        let expected = match (ndim, tail) {
            (1, [n]) => format!("shape ({n},)"),
            (2, [n]) => format!("shape (T, {n})"),
            _ => format!("{ndim} dimensions ending in {tail:?}"),
        };
        return shape_error(what, expected, &shape);
    }
    let lead = if ndim > tail.len() { shape[0] } else { 1 };
    Ok((arr.as_array().iter().copied().collect(), lead))
}

/// A 0/1 array (bool or integer) of `ndim` dimensions with trailing length `bits`.
pub fn bits(obj: &Obj<'_>, what: &str, ndim: usize, bits: usize) -> Result<(Vec<u8>, usize)> {
    let arr: PyArrayLikeDyn<u8, AllowTypeChange> = obj.extract()?;
    let shape = arr.shape().to_vec();
    if shape.len() != ndim || shape[ndim - 1] != bits {
        let expected = if ndim == 1 { format!("shape ({bits},)") } else { format!("shape (N, {bits})") };
        return shape_error(what, expected, &shape);
    }
    let lead = if ndim == 2 { shape[0] } else { 1 };
    Ok((arr.as_array().iter().copied().collect(), lead))
}

/// A read-only numpy array of the given shape holding `data`.
pub fn readonly<'py, T: numpy::Element>(py: Python<'py>, data: Vec<T>, shape: &[usize]) -> Out<'py> {
    let arr = owned(py, data, shape)?;
    arr.getattr("flags")?.setattr("writeable", false)?;
    Ok(arr)
}

/// A writable numpy array of the given shape holding `data` (results the caller owns).
pub fn owned<'py, T: numpy::Element>(py: Python<'py>, data: Vec<T>, shape: &[usize]) -> Out<'py> {
    let a: ArrayD<T> = Array::from_shape_vec(IxDyn(shape), data)
        .map_err(|e| DimensionError::new_err(format!("internal shape error: {e}")))?;
    Ok(a.into_pyarray(py).into_any())
}

/// Rows of N values as a read-only (rows, N) array.
pub fn table<'py, const N: usize>(py: Python<'py>, rows: &[[f64; N]]) -> Out<'py> {
    readonly(py, rows.iter().flatten().copied().collect(), &[rows.len(), N])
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

/// [`seed`] of an optional argument.
pub fn seed_opt(v: Option<i128>, what: &str) -> Result<Option<u64>> {
    v.map(|v| seed(v, what)).transpose()
}

/// A pose from any sequence of three finite floats (x m, y m, heading rad).
pub fn pose(obj: &Obj<'_>, what: &str) -> Result<Pose> {
    let (v, _) = floats(obj, what, 1, &[3])?;
    if v.iter().any(|x| !x.is_finite()) {
        return Err(NonFiniteError::new_err(format!("{what}: {v:?} must be finite")).into());
    }
    Ok(Pose::new(v[0], v[1], v[2]))
}

/// (x, y, radius) as a region.
pub fn region(obj: &Obj<'_>, what: &str) -> Result<Region> {
    let (v, _) = floats(obj, what, 1, &[3])?;
    if !(v[2] > 0.0 && v.iter().all(|x| x.is_finite())) {
        return Err(ParameterError::new_err(format!("{what}: (x, y, radius) {v:?} needs a finite radius > 0")).into());
    }
    Ok(Region { center: [v[0], v[1]], radius: v[2] })
}

/// A perception layout as Python sees it: (name, start, stop, unit) per group.
pub type PyLayout = Vec<(String, usize, usize, String)>;

pub fn layout_py(l: &Layout) -> PyLayout {
    l.0.iter().map(|g| (g.name.clone(), g.start, g.stop, g.unit.clone())).collect()
}

/// A layout from Python's (name, start, stop, unit) tuples: contiguous from 0.
pub fn layout(obj: &Obj<'_>, what: &str) -> Result<Layout> {
    let groups: PyLayout = obj.extract().map_err(|_| {
        DimensionError::new_err(format!(
            "{what}: expected a list of (name, start, stop, unit) tuples, as Arena.perception_layout gives"
        ))
    })?;
    layout_of(groups, what)
}

/// [`layout`] of tuples already extracted.
pub fn layout_of(groups: PyLayout, what: &str) -> Result<Layout> {
    let groups = groups.into_iter().map(|(name, start, stop, unit)| Group { name, start, stop, unit }).collect();
    // "[i] (...)" names the group; "no groups" stands after a colon.
    Layout::new(groups).map_err(|m| {
        let sep = if m.starts_with('[') { "" } else { ": " };
        DimensionError::new_err(format!("{what}{sep}{m}")).into()
    })
}

/// [`layout`] of an optional argument.
pub fn layout_opt(obj: Option<&Obj<'_>>, what: &str) -> Result<Option<Layout>> {
    obj.map(|l| layout(l, what)).transpose()
}
