//! psdm._psdm: the PyO3 bindings. Conversions, GIL release and error mapping only.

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
use crate::memories::{PyPredictive, PySelfOrganizing};
use crate::shared::Shared;

/// Which compiled variant ("avx512", "avx2" or "portable") the self-organizing and
/// predictive memories' serial loops use on this CPU (`PSDM_SIMD` forces one).
#[pyfunction]
fn simd_level() -> &'static str {
    psdm_core::SimdLevel::detect().name()
}

/// Loads a model file written by `save`: a KanervaSDM, SelfOrganizingSDM, PredictiveSDM
/// or NearestNeighbour.
#[pyfunction]
fn load(py: Python<'_>, path: PathBuf) -> errors::Result<Py<PyAny>> {
    let (model, user) = crate::threads::detach_read(py, move || Model::load(&path))??;
    py_model(py, model, user)
}

/// The Python object of a memory as the model file holds it: the one place
/// where the bindings choose a class by the memory's kind.
pub(crate) fn py_model(py: Python<'_>, model: Model, user: serde_json::Value) -> errors::Result<Py<PyAny>> {
    Ok(match model {
        Model::Kanerva(k) => Py::new(py, PyKanerva(Shared::new(k, user)))?.into_any(),
        Model::SelfOrganizing(s) => Py::new(py, PySelfOrganizing(Shared::new(s, user)))?.into_any(),
        Model::Predictive(p) => Py::new(py, PyPredictive(Shared::new(p, user)))?.into_any(),
        Model::NearestNeighbour(t) => Py::new(py, lookup::PyNearest(Shared::new(t, user)))?.into_any(),
    })
}

#[pymodule]
fn _psdm(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("FORMAT_VERSION", psdm_core::FORMAT_VERSION)?;
    m.add("MAX_ARENA_BYTES", psdm_sim::MAX_ARENA_BYTES)?;
    m.add("PERCEPTION_DIM", psdm_sim::PERCEPTION_DIM)?;
    m.add("PERCEPTION_LAYOUT", sim_arena::layout_py(&psdm_sim::Layout::seed()))?;
    m.add("DEFAULTS", memories::defaults(m.py())?)?;
    m.add_class::<PyKanerva>()?;
    m.add_class::<PySelfOrganizing>()?;
    m.add_class::<PyPredictive>()?;
    m.add_class::<lookup::PyNearest>()?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(simd_level, m)?)?;
    m.add_function(wrap_pyfunction!(threads::set_threads, m)?)?;
    m.add_function(wrap_pyfunction!(threads::get_threads, m)?)?;
    m.add_function(wrap_pyfunction!(threads::max_threads, m)?)?;
    m.add_function(wrap_pyfunction!(threads::threads_in_use, m)?)?;
    m.add_function(wrap_pyfunction!(threads::request_stop, m)?)?;
    m.add_function(wrap_pyfunction!(threads::clear_stop, m)?)?;
    m.add_class::<sim_arena::PyArena>()?;
    m.add_class::<sim_arena::PyReadings>()?;
    m.add_class::<sim_arena::PyDemonstration>()?;
    m.add_class::<sim_trial::PyTeacher>()?;
    m.add_class::<navigator::PyNavigator>()?;
    m.add_class::<sim_trial::PyTrialResult>()?;
    m.add_class::<sim_episode::PyEpisode>()?;
    m.add_function(wrap_pyfunction!(sim_trial::run_trial, m)?)?;
    m.add_function(wrap_pyfunction!(sim_trial::run_trials, m)?)?;
    m.add_function(wrap_pyfunction!(navigator::address_dim, m)?)?;
    errors::register(m)?;
    Ok(())
}
