//! psdm._psdm: the PyO3 bindings, the handles behind the classes of the psdm
//! package (which holds their documentation). Conversions, GIL release and
//! error mapping only.

mod convert;
mod errors;
mod json;
mod kanerva;
mod lookup;
mod memories;
mod navigator;
mod shared;
mod sim_arena;
mod sim_episode;
mod sim_trial;
mod threads;

use std::path::PathBuf;

use psdm_core::Model;
use pyo3::prelude::*;

use crate::kanerva::PyKanerva;
use crate::memories::PySdm;
use crate::shared::Shared;

#[pyfunction]
fn simd_level() -> &'static str {
    psdm_core::SimdLevel::detect().name()
}

#[pyfunction]
fn load(py: Python<'_>, path: PathBuf) -> errors::Result<Py<PyAny>> {
    let (model, user) = threads::detach_read(py, move || Model::load(&path))??;
    py_model(py, model, user)
}

/// The handle of a memory as the model file holds it: the one place where the
/// bindings choose a class by the memory's kind.
pub(crate) fn py_model(py: Python<'_>, model: Model, user: serde_json::Value) -> errors::Result<Py<PyAny>> {
    Ok(match model {
        Model::Kanerva(k) => Py::new(py, PyKanerva(Shared::new(k, user)))?.into_any(),
        Model::NearestNeighbour(t) => Py::new(py, lookup::PyNearest(Shared::new(t, user)))?.into_any(),
        sdm => Py::new(py, PySdm::of_model(sdm, user).expect("the rest are SDMs"))?.into_any(),
    })
}

#[pymodule]
fn _psdm(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("FORMAT_VERSION", psdm_core::FORMAT_VERSION)?;
    m.add("MAX_ARENA_BYTES", psdm_sim::MAX_ARENA_BYTES)?;
    m.add("PERCEPTION_DIM", psdm_sim::PERCEPTION_DIM)?;
    m.add("PERCEPTION_LAYOUT", convert::layout_py(&psdm_sim::Layout::seed()))?;
    m.add("DEFAULTS", memories::defaults(m.py())?)?;
    m.add_class::<PyKanerva>()?;
    m.add_class::<PySdm>()?;
    m.add_class::<lookup::PyNearest>()?;
    m.add_class::<sim_arena::PyArena>()?;
    m.add_class::<sim_trial::PyTeacher>()?;
    m.add_class::<navigator::PyNavigator>()?;
    m.add_class::<sim_episode::PyEpisode>()?;
    let functions = [
        wrap_pyfunction!(load, m)?,
        wrap_pyfunction!(simd_level, m)?,
        wrap_pyfunction!(threads::set_threads, m)?,
        wrap_pyfunction!(threads::get_threads, m)?,
        wrap_pyfunction!(threads::max_threads, m)?,
        wrap_pyfunction!(threads::threads_in_use, m)?,
        wrap_pyfunction!(threads::request_stop, m)?,
        wrap_pyfunction!(threads::clear_stop, m)?,
        wrap_pyfunction!(sim_trial::run_trial, m)?,
        wrap_pyfunction!(sim_trial::run_trials, m)?,
        wrap_pyfunction!(navigator::address_dim, m)?,
        wrap_pyfunction!(sim_arena::demonstration_arrays, m)?,
        wrap_pyfunction!(sim_arena::demonstration_csv, m)?,
        wrap_pyfunction!(sim_arena::demonstration_from_csv, m)?,
        wrap_pyfunction!(sim_arena::csv_columns, m)?,
    ];
    functions.iter().try_for_each(|f| m.add_function(f.clone()))?;
    errors::register(m)
}
