//! The nearest-neighbour lookup table (the seed's straw man) as a Python class.

use std::sync::MutexGuard;

use psdm_core::{Demo, Model, NearestNeighbour};
use pyo3::prelude::*;
use serde_json::Value;

use crate::convert::{floats, natural, owned, readonly};
use crate::errors::Result;
use crate::memories::demos;
use crate::shared::Shared;

/// Stores every training pair; answers with the motor of the closest stored perception.
#[pyclass(name = "NearestNeighbour", module = "psdm._psdm", frozen)]
pub struct PyNearest(pub Shared<NearestNeighbour>);

impl PyNearest {
    pub fn lock(&self) -> MutexGuard<'_, NearestNeighbour> {
        self.0.lock()
    }
    fn dims(&self) -> (usize, usize) {
        let g = self.lock();
        (g.input_dim(), g.output_dim())
    }
}

#[pymethods]
impl PyNearest {
    #[new]
    #[pyo3(signature = (input_dim=psdm_sim::PERCEPTION_DIM as i128, output_dim=2), text_signature = "(input_dim=16, output_dim=2)")]
    fn new(input_dim: i128, output_dim: i128) -> Result<Self> {
        let (input_dim, output_dim) = (natural(input_dim, "input_dim")?, natural(output_dim, "output_dim")?);
        Ok(PyNearest(Shared::new(NearestNeighbour::new(input_dim, output_dim)?, Value::Null)))
    }

    /// Stores the pairs of one demonstration `fit(P, M)` or several. Returns self.
    #[pyo3(signature = (data, motors=None))]
    fn fit<'py>(
        slf: Bound<'py, Self>,
        data: &Bound<'py, PyAny>,
        motors: Option<&Bound<'py, PyAny>>,
    ) -> Result<Bound<'py, Self>> {
        let (n, k) = slf.get().dims();
        let d = demos(data, motors, n, k)?;
        let this = slf.get();
        crate::threads::detach(slf.py(), || {
            let ds: Vec<Demo> =
                d.iter().enumerate().map(|(i, (p, m))| Demo::new(p, m, n, k, i)).collect::<psdm_core::Result<_>>()?;
            this.lock().fit(&ds)
        })?;
        Ok(slf)
    }

    /// The motor (k,) of the stored perception nearest to p.
    fn act<'py>(&self, py: Python<'py>, p: &Bound<'py, PyAny>) -> Result<Bound<'py, PyAny>> {
        let (n, k) = self.dims();
        let (pv, _) = floats(p, "p", 1, &[n])?;
        let mut out = vec![0.0; k];
        crate::threads::detach(py, || self.lock().act_into(&pv, &mut out))?;
        owned(py, out, &[k])
    }

    /// The motors (T, k) for perceptions (T, n).
    fn predict<'py>(&self, py: Python<'py>, perceptions: &Bound<'py, PyAny>) -> Result<Bound<'py, PyAny>> {
        let (n, k) = self.dims();
        let (pv, t) = floats(perceptions, "perceptions", 2, &[n])?;
        let out = crate::threads::detach(py, || -> psdm_core::Result<Vec<f64>> {
            let g = self.lock();
            let mut out = vec![0.0; t * k];
            for (p, o) in pv.chunks(n).zip(out.chunks_mut(k)) {
                g.act_into(p, o)?;
            }
            Ok(out)
        })?;
        owned(py, out, &[t, k])
    }

    /// Nothing to clear: the table keeps no history.
    fn reset(&self) {}

    /// n, the length of a perception.

    #[getter]
    fn input_dim(&self) -> usize {
        self.dims().0
    }
    /// k, the length of a motor command.
    #[getter]
    fn output_dim(&self) -> usize {
        self.dims().1
    }
    fn __len__(&self) -> usize {
        self.lock().len()
    }
    /// Stored perceptions (N, n), a read-only copy.
    #[getter]
    fn keys<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
        let g = self.lock();
        readonly(py, g.keys().to_vec(), &[g.len(), g.input_dim()])
    }
    /// Stored motors (N, k), a read-only copy.
    #[getter]
    fn values<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
        let g = self.lock();
        readonly(py, g.values().to_vec(), &[g.len(), g.output_dim()])
    }
    /// Free-form JSON metadata saved with the model (None if there is none).
    #[getter]
    fn metadata<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
        self.0.metadata(py)
    }
    /// Writes the table to one safetensors file, atomically.
    #[pyo3(signature = (path, *, metadata=None))]
    fn save(&self, py: Python<'_>, path: std::path::PathBuf, metadata: Option<&Bound<'_, PyAny>>) -> Result<()> {
        self.0.save(py, Model::NearestNeighbour(self.lock().clone()), &path, metadata)
    }
    fn __repr__(&self) -> String {
        let (n, k) = self.dims();
        format!("NearestNeighbour(input_dim={n}, output_dim={k}, stored={})", self.lock().len())
    }
}
