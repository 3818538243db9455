//! The self-organizing and predictive memories as Python classes. Both hold a core
//! `PredictiveSDM` (history 0 for the self-organizing one) behind a mutex, so that
//! every long call runs with the GIL released and never meets a borrow error.

use std::sync::{Mutex, MutexGuard};

use psdm_core::{Demo, InitKind, Model, PredictiveSDM, ScheduleKind, SdmConfig, SelfOrganizingSDM};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString, PyTuple};
use serde_json::Value;

use crate::convert::{floats, owned, readonly};
use crate::errors::{ParameterError, core_err};
use crate::json::{metadata_of, save_model};

pub struct Shared {
    pub mem: Mutex<PredictiveSDM>,
    pub user: Mutex<Value>,
}

impl Shared {
    pub fn new(mem: PredictiveSDM, user: Value) -> Self {
        Shared { mem: Mutex::new(mem), user: Mutex::new(user) }
    }
    pub fn lock(&self) -> MutexGuard<'_, PredictiveSDM> {
        self.mem.lock().unwrap_or_else(|e| e.into_inner())
    }
}

fn config(
    locations: Option<usize>,
    input_dim: Option<usize>,
    output_dim: Option<usize>,
    seed: Option<u64>,
    temperature_start: Option<f64>,
    temperature_end: Option<f64>,
    schedule: Option<&str>,
    beta: Option<f64>,
    initial_count: Option<f64>,
    init: Option<&str>,
) -> PyResult<SdmConfig> {
    let d = SdmConfig::default();
    Ok(SdmConfig {
        locations: locations.unwrap_or(d.locations),
        input_dim: input_dim.unwrap_or(d.input_dim),
        output_dim: output_dim.unwrap_or(d.output_dim),
        seed: seed.unwrap_or(d.seed),
        temperature_start: temperature_start.unwrap_or(d.temperature_start),
        temperature_end: temperature_end.unwrap_or(d.temperature_end),
        schedule: schedule.map(ScheduleKind::parse).transpose().map_err(core_err)?.unwrap_or(d.schedule),
        beta: beta.unwrap_or(d.beta),
        initial_count: initial_count.unwrap_or(d.initial_count),
        init: init.map(InitKind::parse).transpose().map_err(core_err)?.unwrap_or(d.init),
    })
}

/// The documented defaults, for `psdm.DEFAULTS`.
pub fn defaults<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
    let d = SdmConfig::default();
    let out = PyDict::new(py);
    out.set_item("locations", d.locations)?;
    out.set_item("input_dim", d.input_dim)?;
    out.set_item("output_dim", d.output_dim)?;
    out.set_item("history", psdm_core::DEFAULT_HISTORY)?;
    out.set_item("seed", d.seed)?;
    out.set_item("temperature_start", d.temperature_start)?;
    out.set_item("temperature_end", d.temperature_end)?;
    out.set_item("schedule", d.schedule.name())?;
    out.set_item("beta", d.beta)?;
    out.set_item("initial_count", d.initial_count)?;
    out.set_item("init", d.init.name())?;
    out.set_item("gamma", "uniform")?;
    Ok(out)
}

pub(crate) type OwnedDemo = psdm_sim::navigator::RowsPair;

fn one_demo(p: &Bound<'_, PyAny>, m: &Bound<'_, PyAny>, i: usize, n: usize, k: usize) -> PyResult<OwnedDemo> {
    let (pv, _) = floats(p, &format!("demonstration {i}: perceptions"), 2, &[n])?;
    let (mv, _) = floats(m, &format!("demonstration {i}: motors"), 2, &[k])?;
    Ok((pv, mv))
}

/// A demonstration is a (P, M) pair or an object with `.perception` and `.motor`.
pub(crate) fn demo_item(item: &Bound<'_, PyAny>, i: usize, n: usize, k: usize) -> PyResult<OwnedDemo> {
    if item.hasattr("perception")? && item.hasattr("motor")? {
        return one_demo(&item.getattr("perception")?, &item.getattr("motor")?, i, n, k);
    }
    if let Ok(t) = item.cast::<PyTuple>()
        && t.len() == 2
    {
        return one_demo(&t.get_item(0)?, &t.get_item(1)?, i, n, k);
    }
    Err(ParameterError::new_err(format!(
        "demonstration {i}: expected a (perceptions, motors) pair or an object with .perception and .motor"
    )))
}

pub(crate) fn demos(
    data: &Bound<'_, PyAny>,
    motors: Option<&Bound<'_, PyAny>>,
    n: usize,
    k: usize,
) -> PyResult<Vec<OwnedDemo>> {
    if let Some(m) = motors {
        return Ok(vec![one_demo(data, m, 0, n, k)?]);
    }
    if data.hasattr("perception")? && data.hasattr("motor")? {
        return Ok(vec![demo_item(data, 0, n, k)?]);
    }
    if data.hasattr("ndim")? {
        return Err(ParameterError::new_err(
            "motors: missing; call fit(P, M) with both arrays, or fit([(P1, M1), (P2, M2), ...])",
        ));
    }
    data.try_iter()?.enumerate().map(|(i, it)| demo_item(&it?, i, n, k)).collect()
}

/// Runs `fit` (epochs = Some) or `initialize` (None) on owned demonstrations, detached.
fn fit_owned(
    py: Python<'_>,
    s: &Shared,
    data: Vec<OwnedDemo>,
    epochs: Option<usize>,
    warm_start: bool,
) -> PyResult<()> {
    py.detach(|| {
        let mut mem = s.lock();
        let (n, k) = (mem.config().input_dim, mem.config().output_dim);
        let ds: Vec<Demo> =
            data.iter().enumerate().map(|(i, (p, m))| Demo::new(p, m, n, k, i)).collect::<psdm_core::Result<_>>()?;
        match epochs {
            Some(e) => mem.fit(&ds, e, warm_start),
            None => mem.initialize(&ds),
        }
    })
    .map_err(core_err)
}

fn dims(s: &Shared) -> (usize, usize) {
    let g = s.lock();
    (g.config().input_dim, g.config().output_dim)
}

/// The methods both memories share (seed sections 3 and 4 at the Python surface).
macro_rules! shared_methods {
    ($cls:ty) => {
        #[pymethods]
        impl $cls {
            /// Trains on one demonstration `fit(P, M)` or several `fit([(P1, M1), ...])`,
            /// re-initialising from the data first unless `warm_start`. Returns self.
            #[pyo3(signature = (data, motors=None, *, epochs=1, warm_start=false))]
            fn fit<'py>(
                slf: Bound<'py, Self>,
                data: &Bound<'py, PyAny>,
                motors: Option<&Bound<'py, PyAny>>,
                epochs: usize,
                warm_start: bool,
            ) -> PyResult<Bound<'py, Self>> {
                let (n, k) = dims(&slf.get().0);
                let d = demos(data, motors, n, k)?;
                fit_owned(slf.py(), &slf.get().0, d, Some(epochs), warm_start)?;
                Ok(slf)
            }

            /// Draws the initial state from the data (what `fit` does first). Returns self.
            #[pyo3(signature = (data, motors=None))]
            fn initialize<'py>(
                slf: Bound<'py, Self>,
                data: &Bound<'py, PyAny>,
                motors: Option<&Bound<'py, PyAny>>,
            ) -> PyResult<Bound<'py, Self>> {
                let (n, k) = dims(&slf.get().0);
                let d = demos(data, motors, n, k)?;
                fit_owned(slf.py(), &slf.get().0, d, None, false)?;
                Ok(slf)
            }

            /// Online training on one step (p (n,), m (k,)) or consecutive steps
            /// (P (T, n), M (T, k)) at the current temperature. Returns self.
            fn partial_fit<'py>(
                slf: Bound<'py, Self>,
                p: &Bound<'py, PyAny>,
                m: &Bound<'py, PyAny>,
            ) -> PyResult<Bound<'py, Self>> {
                let py = slf.py();
                let (n, k) = dims(&slf.get().0);
                let ndim: usize = p.getattr("ndim").and_then(|v| v.extract()).unwrap_or(1);
                let (pv, mv) = if ndim == 2 {
                    (floats(p, "p", 2, &[n])?.0, floats(m, "m", 2, &[k])?.0)
                } else {
                    (floats(p, "p", 1, &[n])?.0, floats(m, "m", 1, &[k])?.0)
                };
                if pv.len() / n != mv.len() / k {
                    return Err(crate::errors::DimensionError::new_err(format!(
                        "m: expected {} rows to match p, got {}",
                        pv.len() / n,
                        mv.len() / k
                    )));
                }
                let s = &slf.get().0;
                py.detach(|| {
                    let mut mem = s.lock();
                    pv.chunks(n).zip(mv.chunks(k)).try_for_each(|(a, b)| mem.partial_fit(a, b))
                })
                .map_err(core_err)?;
                Ok(slf)
            }

            /// One navigation step: the action (k,) for perception p; extends the history.
            #[pyo3(signature = (p, *, temperature=None))]
            fn act<'py>(
                &self,
                py: Python<'py>,
                p: &Bound<'py, PyAny>,
                temperature: Option<f64>,
            ) -> PyResult<Bound<'py, PyAny>> {
                let (n, k) = dims(&self.0);
                let (pv, _) = floats(p, "p", 1, &[n])?;
                let out = py.detach(|| self.0.lock().act(&pv, temperature)).map_err(core_err)?;
                owned(py, out, &[k])
            }

            /// The actions (T, k) for a sequence of perceptions (T, n), from an empty history.
            #[pyo3(signature = (perceptions, *, temperature=None))]
            fn predict<'py>(
                &self,
                py: Python<'py>,
                perceptions: &Bound<'py, PyAny>,
                temperature: Option<f64>,
            ) -> PyResult<Bound<'py, PyAny>> {
                let (n, k) = dims(&self.0);
                let (pv, t) = floats(perceptions, "perceptions", 2, &[n])?;
                let out = py.detach(|| self.0.lock().predict(&pv, temperature)).map_err(core_err)?;
                owned(py, out, &[t, k])
            }

            /// Clears the perception history (start of a new trial or demonstration).
            fn reset(&self) {
                self.0.lock().reset()
            }

            /// The saliency vector P (m,) of perception p (equation 2).
            #[pyo3(signature = (p, *, temperature=None))]
            fn saliency<'py>(
                &self,
                py: Python<'py>,
                p: &Bound<'py, PyAny>,
                temperature: Option<f64>,
            ) -> PyResult<Bound<'py, PyAny>> {
                let (n, m) = {
                    let g = self.0.lock();
                    (g.config().input_dim, g.config().locations)
                };
                let (pv, _) = floats(p, "p", 1, &[n])?;
                let out = py.detach(|| self.0.lock().saliency(&pv, temperature)).map_err(core_err)?;
                owned(py, out, &[m])
            }

            /// Sensory addresses w (m, n), a read-only copy.
            #[getter]
            fn addresses<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                let g = self.0.lock();
                let c = g.config();
                readonly(py, g.addresses().to_vec(), &[c.locations, c.input_dim])
            }

            /// Counters n_j (m,), a read-only copy.
            #[getter]
            fn counts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                let g = self.0.lock();
                readonly(py, g.counts().to_vec(), &[g.config().locations])
            }

            /// The temperature of the next training step; the recall temperature.
            #[getter]
            fn temperature(&self) -> f64 {
                self.0.lock().temperature()
            }

            #[getter]
            fn steps_trained(&self) -> u64 {
                self.0.lock().steps_trained()
            }

            /// Whether `fit` has run.
            #[getter]
            fn fitted(&self) -> bool {
                self.0.lock().is_fitted()
            }

            #[getter]
            fn locations(&self) -> usize {
                self.0.lock().config().locations
            }

            #[getter]
            fn input_dim(&self) -> usize {
                self.0.lock().config().input_dim
            }

            #[getter]
            fn output_dim(&self) -> usize {
                self.0.lock().config().output_dim
            }

            /// Every constructor parameter, as a dict.
            fn get_params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
                params(py, &self.0.lock())
            }

            /// Free-form JSON metadata saved with the model (None if there is none).
            #[getter]
            fn metadata<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                metadata_of(py, &self.0.user)
            }

            /// Writes the model to one safetensors file, atomically; `metadata` is any
            /// JSON-serialisable object stored in the header.
            #[pyo3(signature = (path, *, metadata=None))]
            fn save(
                &self,
                py: Python<'_>,
                path: std::path::PathBuf,
                metadata: Option<&Bound<'_, PyAny>>,
            ) -> PyResult<()> {
                save_model(py, Self::model(&self.0.lock()), &path, metadata, &self.0.user)
            }

            fn __repr__(&self) -> String {
                let g = self.0.lock();
                let c = g.config();
                format!(
                    "{}(locations={}, input_dim={}, output_dim={}, history={}, temperature={}, steps_trained={})",
                    Self::NAME,
                    c.locations,
                    c.input_dim,
                    c.output_dim,
                    g.history(),
                    g.temperature(),
                    g.steps_trained()
                )
            }
        }
    };
}

fn params<'py>(py: Python<'py>, g: &PredictiveSDM) -> PyResult<Bound<'py, PyDict>> {
    let c = g.config();
    let d = PyDict::new(py);
    d.set_item("locations", c.locations)?;
    d.set_item("input_dim", c.input_dim)?;
    d.set_item("output_dim", c.output_dim)?;
    d.set_item("seed", c.seed)?;
    d.set_item("temperature_start", c.temperature_start)?;
    d.set_item("temperature_end", c.temperature_end)?;
    d.set_item("schedule", c.schedule.name())?;
    d.set_item("beta", c.beta)?;
    d.set_item("initial_count", c.initial_count)?;
    d.set_item("init", c.init.name())?;
    Ok(d)
}

/// Self-organizing SDM (seed section 3): soft competitive learning, output eq. 5.
#[pyclass(name = "SelfOrganizingSDM", module = "psdm._psdm", frozen)]
pub struct PySelfOrganizing(pub Shared);

impl PySelfOrganizing {
    const NAME: &'static str = "SelfOrganizingSDM";
    fn model(g: &PredictiveSDM) -> Model {
        Model::SelfOrganizing(SelfOrganizingSDM::from_predictive(g.clone()).expect("history 0 by construction"))
    }
}

#[pymethods]
impl PySelfOrganizing {
    #[new]
    #[pyo3(signature = (locations=None, input_dim=None, output_dim=None, *, seed=None, temperature_start=None,
        temperature_end=None, schedule=None, beta=None, initial_count=None, init=None))]
    fn new(
        locations: Option<usize>,
        input_dim: Option<usize>,
        output_dim: Option<usize>,
        seed: Option<u64>,
        temperature_start: Option<f64>,
        temperature_end: Option<f64>,
        schedule: Option<&str>,
        beta: Option<f64>,
        initial_count: Option<f64>,
        init: Option<&str>,
    ) -> PyResult<Self> {
        let cfg = config(
            locations,
            input_dim,
            output_dim,
            seed,
            temperature_start,
            temperature_end,
            schedule,
            beta,
            initial_count,
            init,
        )?;
        let mem = PredictiveSDM::new(cfg, 0, None, false).map_err(core_err)?;
        Ok(PySelfOrganizing(Shared::new(mem, Value::Null)))
    }

    /// Motor prototypes m_j (m, k), a read-only copy.
    #[getter]
    fn motors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let g = self.0.lock();
        let c = g.config();
        readonly(py, g.banks().to_vec(), &[c.locations, c.output_dim])
    }
}

shared_methods!(PySelfOrganizing);

/// Predictive SDM (seed section 4): motor banks per time offset, fused by gamma (eq. 6).
#[pyclass(name = "PredictiveSDM", module = "psdm._psdm", frozen)]
pub struct PyPredictive(pub Shared);

impl PyPredictive {
    const NAME: &'static str = "PredictiveSDM";
    fn model(g: &PredictiveSDM) -> Model {
        Model::Predictive(g.clone())
    }
}

fn gamma_arg(gamma: Option<&Bound<'_, PyAny>>) -> PyResult<(Option<Vec<f64>>, bool)> {
    let Some(g) = gamma else {
        return Ok((None, false));
    };
    if let Ok(s) = g.cast::<PyString>() {
        return match s.to_str()? {
            "uniform" => Ok((None, false)),
            "learned" => Ok((None, true)),
            other => Err(ParameterError::new_err(format!(
                "gamma = '{other}': expected 'uniform', 'learned' or a sequence of history + 1 weights"
            ))),
        };
    }
    let (v, _) = floats(g, "gamma", 1, &[g.len()?])?;
    Ok((Some(v), false))
}

#[pymethods]
impl PyPredictive {
    #[new]
    #[pyo3(signature = (locations=None, input_dim=None, output_dim=None, history=None, *, seed=None,
        temperature_start=None, temperature_end=None, schedule=None, beta=None, initial_count=None, init=None,
        gamma=None))]
    fn new(
        locations: Option<usize>,
        input_dim: Option<usize>,
        output_dim: Option<usize>,
        history: Option<usize>,
        seed: Option<u64>,
        temperature_start: Option<f64>,
        temperature_end: Option<f64>,
        schedule: Option<&str>,
        beta: Option<f64>,
        initial_count: Option<f64>,
        init: Option<&str>,
        gamma: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let cfg = config(
            locations,
            input_dim,
            output_dim,
            seed,
            temperature_start,
            temperature_end,
            schedule,
            beta,
            initial_count,
            init,
        )?;
        let (given, learned) = gamma_arg(gamma)?;
        let history = history.unwrap_or(psdm_core::DEFAULT_HISTORY);
        let mem = PredictiveSDM::new(cfg, history, given, learned).map_err(core_err)?;
        Ok(PyPredictive(Shared::new(mem, Value::Null)))
    }

    #[getter]
    fn history(&self) -> usize {
        self.0.lock().history()
    }

    /// Motor banks (H, m, k), H = history + 1, a read-only copy.
    #[getter]
    fn banks<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let g = self.0.lock();
        let c = g.config();
        readonly(py, g.banks().to_vec(), &[g.banks_count(), c.locations, c.output_dim])
    }

    /// Fusion weights gamma (H,), a read-only copy.
    #[getter]
    fn gamma<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let g = self.0.lock();
        readonly(py, g.gamma().to_vec(), &[g.banks_count()])
    }

    /// "uniform", "given" or "learned".
    #[getter]
    fn gamma_mode(&self) -> &'static str {
        self.0.lock().gamma_mode().name()
    }

    /// Each bank's estimate (H, k) for perception p, without touching the history.
    #[pyo3(signature = (p, *, temperature=None))]
    fn bank_estimates<'py>(
        &self,
        py: Python<'py>,
        p: &Bound<'py, PyAny>,
        temperature: Option<f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (n, h, k) = {
            let g = self.0.lock();
            (g.config().input_dim, g.banks_count(), g.config().output_dim)
        };
        let (pv, _) = floats(p, "p", 1, &[n])?;
        let out = py.detach(|| self.0.lock().bank_estimates(&pv, temperature)).map_err(core_err)?;
        owned(py, out, &[h, k])
    }
}

shared_methods!(PyPredictive);
