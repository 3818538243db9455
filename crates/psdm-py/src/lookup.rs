//! The nearest-neighbour lookup table (the seed's straw man) as a Python class.

use std::sync::{Mutex, MutexGuard};

use psdm_core::{Demo, Model, NearestNeighbour};
use pyo3::prelude::*;
use serde_json::Value;

use crate::convert::{floats, owned, readonly};
use crate::errors::core_err;
use crate::json::{metadata_of, save_model};
use crate::memories::demos;

/// Stores every training pair; answers with the motor of the closest stored perception.
#[pyclass(name = "NearestNeighbour", module = "psdm._psdm", frozen)]
pub struct PyNearest {
    pub table: Mutex<NearestNeighbour>,
    pub user: Mutex<Value>,
}

impl PyNearest {
    pub fn wrap(t: NearestNeighbour, user: Value) -> Self {
        PyNearest { table: Mutex::new(t), user: Mutex::new(user) }
    }
    pub fn lock(&self) -> MutexGuard<'_, NearestNeighbour> {
        self.table.lock().unwrap_or_else(|e| e.into_inner())
    }
    fn dims(&self) -> (usize, usize) {
        let g = self.lock();
        (g.input_dim(), g.output_dim())
    }
}

#[pymethods]
impl PyNearest {
    #[new]
    #[pyo3(signature = (input_dim=16, output_dim=2))]
    fn new(input_dim: usize, output_dim: usize) -> PyResult<Self> {
        Ok(PyNearest::wrap(NearestNeighbour::new(input_dim, output_dim).map_err(core_err)?, Value::Null))
    }

    /// Stores the pairs of one demonstration `fit(P, M)` or several. Returns self.
    #[pyo3(signature = (data, motors=None))]
    fn fit<'py>(
        slf: Bound<'py, Self>,
        data: &Bound<'py, PyAny>,
        motors: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, Self>> {
        let (n, k) = slf.get().dims();
        let d = demos(data, motors, n, k)?;
        let this = slf.get();
        slf.py()
            .detach(|| {
                let ds: Vec<Demo> = d
                    .iter()
                    .enumerate()
                    .map(|(i, (p, m))| Demo::new(p, m, n, k, i))
                    .collect::<psdm_core::Result<_>>()?;
                this.lock().fit(&ds)
            })
            .map_err(core_err)?;
        Ok(slf)
    }

    /// The motor (k,) of the stored perception nearest to p.
    fn act<'py>(&self, py: Python<'py>, p: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (n, k) = self.dims();
        let (pv, _) = floats(p, "p", 1, &[n])?;
        let mut out = vec![0.0; k];
        py.detach(|| self.lock().act_into(&pv, &mut out)).map_err(core_err)?;
        owned(py, out, &[k])
    }

    /// The motors (T, k) for perceptions (T, n).
    fn predict<'py>(&self, py: Python<'py>, perceptions: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (n, k) = self.dims();
        let (pv, t) = floats(perceptions, "perceptions", 2, &[n])?;
        let out = py
            .detach(|| -> psdm_core::Result<Vec<f64>> {
                let g = self.lock();
                let mut out = vec![0.0; t * k];
                for (p, o) in pv.chunks(n).zip(out.chunks_mut(k)) {
                    g.act_into(p, o)?;
                }
                Ok(out)
            })
            .map_err(core_err)?;
        owned(py, out, &[t, k])
    }

    /// Nothing to clear: the table keeps no history.
    fn reset(&self) {}

    #[getter]
    fn input_dim(&self) -> usize {
        self.dims().0
    }
    #[getter]
    fn output_dim(&self) -> usize {
        self.dims().1
    }
    fn __len__(&self) -> usize {
        self.lock().len()
    }
    /// Stored perceptions (N, n), a read-only copy.
    #[getter]
    fn keys<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let g = self.lock();
        readonly(py, g.keys().to_vec(), &[g.len(), g.input_dim()])
    }
    /// Stored motors (N, k), a read-only copy.
    #[getter]
    fn values<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let g = self.lock();
        readonly(py, g.values().to_vec(), &[g.len(), g.output_dim()])
    }
    #[getter]
    fn metadata<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        metadata_of(py, &self.user)
    }
    /// Writes the table to one safetensors file, atomically.
    #[pyo3(signature = (path, *, metadata=None))]
    fn save(&self, py: Python<'_>, path: std::path::PathBuf, metadata: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        save_model(py, Model::NearestNeighbour(self.lock().clone()), &path, metadata, &self.user)
    }
    fn __repr__(&self) -> String {
        let (n, k) = self.dims();
        format!("NearestNeighbour(input_dim={n}, output_dim={k}, stored={})", self.lock().len())
    }
}
