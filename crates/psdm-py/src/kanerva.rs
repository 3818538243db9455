//! The handle behind psdm.KanervaSDM (documented there).

use psdm_core::{KanervaSDM, Model};
use pyo3::prelude::*;
use serde_json::Value;

use crate::convert::{Obj, Out, bits, natural, owned, readonly, seed};
use crate::errors::Result;
use crate::json::serialised;
use crate::shared::Shared;
use crate::threads::detach;

#[pyclass(name = "KanervaSDM", module = "psdm._psdm", frozen)]
pub struct PyKanerva(pub Shared<KanervaSDM>);

impl PyKanerva {
    fn dims(&self) -> (usize, usize, usize) {
        let g = self.0.lock();
        (g.locations(), g.address_bits(), g.data_bits())
    }
}

#[pymethods]
impl PyKanerva {
    #[staticmethod]
    fn kernel() -> &'static str {
        psdm_core::HammingKernel::detect().name()
    }

    #[new]
    fn new(locations: i128, address_bits: i128, radius: i128, data_bits: Option<i128>, seed_: i128) -> Result<Self> {
        let (m, n) = (natural(locations, "locations")?, natural(address_bits, "address_bits")?);
        let k = data_bits.map(|d| natural(d, "data_bits")).transpose()?.unwrap_or(n);
        let mem = KanervaSDM::new(m, n, k, natural(radius, "radius")?, seed(seed_, "seed")?)?;
        Ok(PyKanerva(Shared::new(mem, Value::Null)))
    }

    /// One row (`ndim` 1) or N rows (2) written in order: how many locations each reached.
    fn write<'py>(&self, py: Python<'py>, address: &Obj<'py>, data: &Obj<'py>, ndim: usize) -> Out<'py> {
        let ((_, n, k), what) = (self.dims(), if ndim == 1 { "address" } else { "addresses" });
        let ((a, rows), (d, _)) = (bits(address, what, ndim, n)?, bits(data, "data", ndim, k)?);
        let counts = detach(py, || self.0.lock().write_many(&a, &d))?;
        let shape: &[usize] = if ndim == 1 { &[] } else { &[rows] };
        owned(py, counts.into_iter().map(|c| c as i64).collect(), shape)
    }

    /// The word read at one address (`ndim` 1) or at N (2).
    fn read<'py>(&self, py: Python<'py>, address: &Obj<'py>, iterations: i128, ndim: usize) -> Out<'py> {
        let ((_, n, k), iterations) = (self.dims(), natural(iterations, "iterations")?);
        let (a, rows) = bits(address, if ndim == 1 { "address" } else { "addresses" }, ndim, n)?;
        let shape: &[usize] = if ndim == 1 { &[k] } else { &[rows, k] };
        owned(py, detach(py, || self.0.lock().read_many(&a, iterations))?, shape)
    }

    fn activated<'py>(&self, py: Python<'py>, address: &Obj<'py>) -> Out<'py> {
        let (a, _) = bits(address, "address", 1, self.dims().1)?;
        let idx: Vec<i64> = detach(py, || self.0.lock().activated(&a))?.into_iter().map(|i| i as i64).collect();
        let len = idx.len();
        owned(py, idx, &[len])
    }

    fn distances<'py>(&self, py: Python<'py>, address: &Obj<'py>) -> Out<'py> {
        let (m, n, _) = self.dims();
        let packed = KanervaSDM::pack(&bits(address, "address", 1, n)?.0, n, "address")?;
        owned(py, detach(py, || self.0.lock().distances(&packed)), &[m])
    }

    fn info<'py>(&self, py: Python<'py>) -> Out<'py> {
        serialised(py, &self.0.lock().info())
    }

    /// "addresses" (m, n) as 0/1 uint8, or "counters" (m, k), a read-only copy.
    fn array<'py>(&self, py: Python<'py>, name: &str) -> Out<'py> {
        let g = self.0.lock();
        let (m, n, k) = (g.locations(), g.address_bits(), g.data_bits());
        if name == "counters" {
            return readonly(py, g.counters().to_vec(), &[m, k]);
        }
        readonly(py, g.unpacked_addresses(), &[m, n])
    }

    fn metadata<'py>(&self, py: Python<'py>) -> Out<'py> {
        self.0.metadata(py)
    }

    fn save(&self, py: Python<'_>, path: std::path::PathBuf, metadata: Option<&Obj<'_>>) -> Result<()> {
        self.0.save(py, Model::Kanerva(self.0.lock().clone()), &path, metadata)
    }
}
