//! The handle behind psdm.NearestNeighbour (documented there).

use psdm_core::{Model, NearestNeighbour};
use pyo3::prelude::*;
use serde_json::Value;

use crate::convert::{Obj, Out, Pairs, floats, natural, owned, readonly};
use crate::errors::Result;
use crate::json::serialised;
use crate::memories::{borrowed, demos};
use crate::shared::Shared;
use crate::threads::detach;

#[pyclass(name = "NearestNeighbour", module = "psdm._psdm", frozen)]
pub struct PyNearest(pub Shared<NearestNeighbour>);

impl PyNearest {
    fn dims(&self) -> (usize, usize) {
        let g = self.0.lock();
        (g.input_dim(), g.output_dim())
    }
}

#[pymethods]
impl PyNearest {
    #[new]
    fn new(input_dim: i128, output_dim: i128) -> Result<Self> {
        let (n, k) = (natural(input_dim, "input_dim")?, natural(output_dim, "output_dim")?);
        Ok(PyNearest(Shared::new(NearestNeighbour::new(n, k)?, Value::Null)))
    }

    fn fit(&self, py: Python<'_>, pairs: Pairs<'_>) -> Result<()> {
        let (n, k) = self.dims();
        let d = demos(pairs, n, k)?;
        Ok(detach(py, || self.0.lock().fit(&borrowed(&d, n, k)?))?)
    }

    fn predict<'py>(&self, py: Python<'py>, ps: &Obj<'py>, what: &str, ndim: usize) -> Out<'py> {
        let (n, k) = self.dims();
        let (pv, t) = floats(ps, what, ndim, &[n])?;
        let out = detach(py, || -> psdm_core::Result<Vec<f64>> {
            let (g, mut out) = (self.0.lock(), vec![0.0; t * k]);
            pv.chunks(n).zip(out.chunks_mut(k)).try_for_each(|(p, o)| g.act_into(p, o))?;
            Ok(out)
        })?;
        let shape = if ndim == 1 { vec![k] } else { vec![t, k] };
        owned(py, out, &shape)
    }

    fn info<'py>(&self, py: Python<'py>) -> Out<'py> {
        serialised(py, &self.0.lock().info())
    }

    /// "keys" (N, n) or "values" (N, k), a read-only copy.
    fn array<'py>(&self, py: Python<'py>, name: &str) -> Out<'py> {
        let g = self.0.lock();
        match name {
            "keys" => readonly(py, g.keys().to_vec(), &[g.len(), g.input_dim()]),
            _ => readonly(py, g.values().to_vec(), &[g.len(), g.output_dim()]),
        }
    }

    fn metadata<'py>(&self, py: Python<'py>) -> Out<'py> {
        self.0.metadata(py)
    }

    fn save(&self, py: Python<'_>, path: std::path::PathBuf, metadata: Option<&Obj<'_>>) -> Result<()> {
        self.0.save(py, Model::NearestNeighbour(self.0.lock().clone()), &path, metadata)
    }
}
