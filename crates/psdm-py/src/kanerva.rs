//! Kanerva's binary SDM as a Python class.

use std::sync::MutexGuard;

use psdm_core::{KanervaSDM, Model};
use pyo3::prelude::*;
use serde_json::Value;

use crate::convert::{self, bits, natural, natural_opt, owned, readonly};
use crate::errors::Result;
use crate::shared::Shared;

/// Kanerva's sparse distributed memory (seed section 2.1).
#[pyclass(name = "KanervaSDM", module = "psdm._psdm", frozen)]
pub struct PyKanerva(pub Shared<KanervaSDM>);

impl PyKanerva {
    fn lock(&self) -> MutexGuard<'_, KanervaSDM> {
        self.0.lock()
    }
    fn dims(&self) -> (usize, usize, usize) {
        let g = self.lock();
        (g.locations(), g.address_bits(), g.data_bits())
    }
}

#[pymethods]
impl PyKanerva {
    /// The Hamming-distance kernel this CPU runs the scans with: "avx512"
    /// (VPOPCNTDQ), "avx2" or "portable" (`PSDM_HAMMING` forces one it supports).
    /// Every kernel gives the same results.
    #[staticmethod]
    fn kernel() -> &'static str {
        psdm_core::HammingKernel::detect().name()
    }

    /// m random hard locations of `address_bits` bits; `data_bits` defaults to
    /// `address_bits` (an autoassociative memory); activation radius D inclusive.
    #[new]
    #[pyo3(signature = (*, locations, address_bits, radius, data_bits=None, seed=0))]
    fn new(locations: i128, address_bits: i128, radius: i128, data_bits: Option<i128>, seed: i128) -> Result<Self> {
        let (locations, address_bits) = (natural(locations, "locations")?, natural(address_bits, "address_bits")?);
        let (radius, seed) = (natural(radius, "radius")?, convert::seed(seed, "seed")?);
        let k = natural_opt(data_bits, "data_bits")?.unwrap_or(address_bits);
        let mem = KanervaSDM::new(locations, address_bits, k, radius, seed)?;
        Ok(PyKanerva(Shared::new(mem, Value::Null)))
    }

    /// Adds the bipolar word to every location within the radius; returns how many.
    fn write(&self, py: Python<'_>, address: &Bound<'_, PyAny>, data: &Bound<'_, PyAny>) -> Result<usize> {
        let (_, n, k) = self.dims();
        let (a, _) = bits(address, "address", 1, n)?;
        let (d, _) = bits(data, "data", 1, k)?;
        Ok(crate::threads::detach(py, || self.lock().write(&a, &d))?)
    }

    /// Reads the word (data_bits,) at an address; with iterations > 1, feeds it back
    /// until a fixed point or the count runs out.
    #[pyo3(signature = (address, *, iterations=1))]
    fn read<'py>(&self, py: Python<'py>, address: &Bound<'py, PyAny>, iterations: i128) -> Result<Bound<'py, PyAny>> {
        let iterations = natural(iterations, "iterations")?;
        let (_, n, k) = self.dims();
        let (a, _) = bits(address, "address", 1, n)?;
        let out = crate::threads::detach(py, || self.lock().read(&a, iterations))?;
        owned(py, out, &[k])
    }

    /// Indices of the locations within the radius of an address, ascending.
    fn activated<'py>(&self, py: Python<'py>, address: &Bound<'py, PyAny>) -> Result<Bound<'py, PyAny>> {
        let (_, n, _) = self.dims();
        let (a, _) = bits(address, "address", 1, n)?;
        let idx = crate::threads::detach(py, || self.lock().activated(&a))?;
        let len = idx.len();
        owned(py, idx.into_iter().map(|i| i as i64).collect::<Vec<_>>(), &[len])
    }

    /// Hamming distances (m,) from an address to every location.
    fn distances<'py>(&self, py: Python<'py>, address: &Bound<'py, PyAny>) -> Result<Bound<'py, PyAny>> {
        let (m, n, _) = self.dims();
        let (a, _) = bits(address, "address", 1, n)?;
        let packed = KanervaSDM::pack(&a, n, "address")?;
        let d = crate::threads::detach(py, || self.lock().distances(&packed));
        owned(py, d, &[m])
    }

    /// Writes N rows in order; returns the number of locations written per row.
    fn write_many<'py>(
        &self,
        py: Python<'py>,
        addresses: &Bound<'py, PyAny>,
        data: &Bound<'py, PyAny>,
    ) -> Result<Bound<'py, PyAny>> {
        let (_, n, k) = self.dims();
        let (a, rows) = bits(addresses, "addresses", 2, n)?;
        let (d, _) = bits(data, "data", 2, k)?;
        let counts = crate::threads::detach(py, || self.lock().write_many(&a, &d))?;
        owned(py, counts.into_iter().map(|c| c as i64).collect::<Vec<_>>(), &[rows])
    }

    /// Reads N addresses (N, address_bits) -> (N, data_bits).
    #[pyo3(signature = (addresses, *, iterations=1))]
    fn read_many<'py>(
        &self,
        py: Python<'py>,
        addresses: &Bound<'py, PyAny>,
        iterations: i128,
    ) -> Result<Bound<'py, PyAny>> {
        let iterations = natural(iterations, "iterations")?;
        let (_, n, k) = self.dims();
        let (a, rows) = bits(addresses, "addresses", 2, n)?;
        let out = crate::threads::detach(py, || self.lock().read_many(&a, iterations))?;
        owned(py, out, &[rows, k])
    }

    /// m, the number of hard locations.

    #[getter]
    fn locations(&self) -> usize {
        self.dims().0
    }
    /// n, the bits of an address.
    #[getter]
    fn address_bits(&self) -> usize {
        self.dims().1
    }
    /// k, the bits of a stored word.
    #[getter]
    fn data_bits(&self) -> usize {
        self.dims().2
    }
    /// The activation radius D (Hamming distance, inclusive).
    #[getter]
    fn radius(&self) -> usize {
        self.lock().radius()
    }
    /// The seed the hard locations were drawn with.
    #[getter]
    fn seed(&self) -> u64 {
        self.lock().seed()
    }

    /// The hard locations' addresses (m, address_bits) as 0/1 uint8, a read-only copy.
    #[getter]
    fn addresses<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
        let g = self.lock();
        let (m, n) = (g.locations(), g.address_bits());
        let words = n.div_ceil(64);
        let packed = g.packed_addresses();
        let mut out = Vec::with_capacity(m * n);
        for j in 0..m {
            for b in 0..n {
                out.push(((packed[j * words + b / 64] >> (b % 64)) & 1) as u8);
            }
        }
        readonly(py, out, &[m, n])
    }

    /// The counters (m, data_bits), a read-only copy.
    #[getter]
    fn counters<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
        let g = self.lock();
        readonly(py, g.counters().to_vec(), &[g.locations(), g.data_bits()])
    }

    /// Free-form JSON metadata saved with the model (None if there is none).

    #[getter]
    fn metadata<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
        self.0.metadata(py)
    }

    /// Writes the memory to one safetensors file, atomically.
    #[pyo3(signature = (path, *, metadata=None))]
    fn save(&self, py: Python<'_>, path: std::path::PathBuf, metadata: Option<&Bound<'_, PyAny>>) -> Result<()> {
        self.0.save(py, Model::Kanerva(self.lock().clone()), &path, metadata)
    }

    fn __repr__(&self) -> String {
        let g = self.lock();
        format!(
            "KanervaSDM(locations={}, address_bits={}, data_bits={}, radius={}, seed={})",
            g.locations(),
            g.address_bits(),
            g.data_bits(),
            g.radius(),
            g.seed()
        )
    }
}
