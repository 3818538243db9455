//! The self-organizing and predictive memories as Python classes: a core
//! `SelfOrganizingSDM` or `PredictiveSDM` in a [`Shared`], with one set of shared
//! methods (`shared_methods!`) for the surface both have.

use psdm_core::{Demo, Gamma, InitKind, Model, OwnedDemo, PredictiveSDM, ScheduleKind, SdmConfig, SelfOrganizingSDM};
use pyo3::prelude::*;
use pyo3::types::{PyString, PyTuple};
use serde_json::Value;

use crate::convert::{self, floats, natural, natural_opt, owned, readonly};
use crate::errors::{ParameterError, Result};
use crate::shared::Shared;

/// The constructor arguments of both memories that make their `SdmConfig`; None
/// takes the documented default.
struct ConfigArgs<'a> {
    locations: Option<i128>,
    input_dim: Option<i128>,
    output_dim: Option<i128>,
    seed: Option<i128>,
    temperature_start: Option<f64>,
    temperature_end: Option<f64>,
    schedule: Option<&'a str>,
    beta: Option<f64>,
    initial_count: Option<f64>,
    init: Option<&'a str>,
}

impl ConfigArgs<'_> {
    fn build(self) -> Result<SdmConfig> {
        let d = SdmConfig::default();
        Ok(SdmConfig {
            locations: natural_opt(self.locations, "locations")?.unwrap_or(d.locations),
            input_dim: natural_opt(self.input_dim, "input_dim")?.unwrap_or(d.input_dim),
            output_dim: natural_opt(self.output_dim, "output_dim")?.unwrap_or(d.output_dim),
            seed: self.seed.map(|v| convert::seed(v, "seed")).transpose()?.unwrap_or(d.seed),
            temperature_start: self.temperature_start.unwrap_or(d.temperature_start),
            temperature_end: self.temperature_end.unwrap_or(d.temperature_end),
            schedule: self.schedule.map(ScheduleKind::parse).transpose()?.unwrap_or(d.schedule),
            beta: self.beta.unwrap_or(d.beta),
            initial_count: self.initial_count.unwrap_or(d.initial_count),
            init: self.init.map(InitKind::parse).transpose()?.unwrap_or(d.init),
        })
    }
}

/// Every parameter of a memory, as a Python dict (the config's serde form).
fn params<'py>(py: Python<'py>, c: &SdmConfig) -> Result<Bound<'py, PyAny>> {
    crate::json::serialised(py, c)
}

/// The documented defaults, for `psdm.DEFAULTS`: the config's, the history and gamma.
pub fn defaults<'py>(py: Python<'py>) -> Result<Bound<'py, PyAny>> {
    let out = params(py, &SdmConfig::default())?;
    out.set_item("history", psdm_core::DEFAULT_HISTORY)?;
    out.set_item("gamma", psdm_core::DEFAULT_GAMMA.name())?;
    Ok(out)
}

fn one_demo(p: &Bound<'_, PyAny>, m: &Bound<'_, PyAny>, i: usize, n: usize, k: usize) -> Result<OwnedDemo> {
    let (pv, _) = floats(p, &format!("demonstration {i}: perceptions"), 2, &[n])?;
    let (mv, _) = floats(m, &format!("demonstration {i}: motors"), 2, &[k])?;
    Ok((pv, mv))
}

/// A demonstration is a (P, M) pair or an object with `.perception` and `.motor`.
pub(crate) fn demo_item(item: &Bound<'_, PyAny>, i: usize, n: usize, k: usize) -> Result<OwnedDemo> {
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
    ))
    .into())
}

pub(crate) fn demos(
    data: &Bound<'_, PyAny>,
    motors: Option<&Bound<'_, PyAny>>,
    n: usize,
    k: usize,
) -> Result<Vec<OwnedDemo>> {
    if let Some(m) = motors {
        return Ok(vec![one_demo(data, m, 0, n, k)?]);
    }
    if data.hasattr("perception")? && data.hasattr("motor")? {
        return Ok(vec![demo_item(data, 0, n, k)?]);
    }
    if data.hasattr("ndim")? {
        return Err(ParameterError::new_err(
            "motors: missing; call fit(P, M) with both arrays, or fit([(P1, M1), (P2, M2), ...])",
        )
        .into());
    }
    data.try_iter()?.enumerate().map(|(i, it)| demo_item(&it?, i, n, k)).collect()
}

/// Borrowed views of owned demonstrations, checked against the memory's n and k.
fn borrowed(data: &[OwnedDemo], n: usize, k: usize) -> psdm_core::Result<Vec<Demo<'_>>> {
    data.iter().enumerate().map(|(i, (p, m))| Demo::new(p, m, n, k, i)).collect()
}

/// The methods both memories share (seed sections 3 and 4 at the Python surface).
/// `$g => $history` gives a memory's history for its repr.
macro_rules! shared_methods {
    ($cls:ty, $g:ident => $history:expr) => {
        impl $cls {
            /// (input_dim, output_dim).
            fn dims(&self) -> (usize, usize) {
                let g = self.0.lock();
                (g.config().input_dim, g.config().output_dim)
            }
        }

        #[pymethods]
        impl $cls {
            /// Trains on one demonstration `fit(P, M)` or several `fit([(P1, M1), ...])`,
            /// re-initialising from the data first unless `warm_start`. Returns self.
            #[pyo3(signature = (data, motors=None, *, epochs=1, warm_start=false))]
            fn fit<'py>(
                slf: Bound<'py, Self>,
                data: &Bound<'py, PyAny>,
                motors: Option<&Bound<'py, PyAny>>,
                epochs: i128,
                warm_start: bool,
            ) -> Result<Bound<'py, Self>> {
                let epochs = natural(epochs, "epochs")?;
                let (n, k) = slf.get().dims();
                let d = demos(data, motors, n, k)?;
                let s = &slf.get().0;
                crate::threads::detach_long(slf.py(), || s.lock().fit(&borrowed(&d, n, k)?, epochs, warm_start))?;
                Ok(slf)
            }

            /// Draws the initial state from the data (what `fit` does first). Returns self.
            #[pyo3(signature = (data, motors=None))]
            fn initialize<'py>(
                slf: Bound<'py, Self>,
                data: &Bound<'py, PyAny>,
                motors: Option<&Bound<'py, PyAny>>,
            ) -> Result<Bound<'py, Self>> {
                let (n, k) = slf.get().dims();
                let d = demos(data, motors, n, k)?;
                let s = &slf.get().0;
                crate::threads::detach_long(slf.py(), || s.lock().initialize(&borrowed(&d, n, k)?))?;
                Ok(slf)
            }

            /// Online training on one step (p (n,), m (k,)) or consecutive steps
            /// (P (T, n), M (T, k)) at the current temperature. Returns self.
            fn partial_fit<'py>(
                slf: Bound<'py, Self>,
                p: &Bound<'py, PyAny>,
                m: &Bound<'py, PyAny>,
            ) -> Result<Bound<'py, Self>> {
                let py = slf.py();
                let (n, k) = slf.get().dims();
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
                    ))
                    .into());
                }
                let s = &slf.get().0;
                crate::threads::detach_steps(py, pv.len() / n, || {
                    let mut mem = s.lock();
                    pv.chunks(n).zip(mv.chunks(k)).try_for_each(|(a, b)| mem.partial_fit(a, b))
                })?;
                Ok(slf)
            }

            /// One navigation step: the action (k,) for perception p; extends the history.
            #[pyo3(signature = (p, *, temperature=None))]
            fn act<'py>(
                &self,
                py: Python<'py>,
                p: &Bound<'py, PyAny>,
                temperature: Option<f64>,
            ) -> Result<Bound<'py, PyAny>> {
                let (n, k) = self.dims();
                let (pv, _) = floats(p, "p", 1, &[n])?;
                let out = crate::threads::detach(py, || self.0.lock().act(&pv, temperature))?;
                owned(py, out, &[k])
            }

            /// The actions (T, k) for a sequence of perceptions (T, n), from an empty history.
            #[pyo3(signature = (perceptions, *, temperature=None))]
            fn predict<'py>(
                &self,
                py: Python<'py>,
                perceptions: &Bound<'py, PyAny>,
                temperature: Option<f64>,
            ) -> Result<Bound<'py, PyAny>> {
                let (n, k) = self.dims();
                let (pv, t) = floats(perceptions, "perceptions", 2, &[n])?;
                let out = crate::threads::detach_steps(py, t, || self.0.lock().predict(&pv, temperature))?;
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
            ) -> Result<Bound<'py, PyAny>> {
                let (n, m) = {
                    let g = self.0.lock();
                    (g.config().input_dim, g.config().locations)
                };
                let (pv, _) = floats(p, "p", 1, &[n])?;
                let out = crate::threads::detach(py, || self.0.lock().saliency(&pv, temperature))?;
                owned(py, out, &[m])
            }

            /// Sensory addresses w (m, n), a read-only copy.
            #[getter]
            fn addresses<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
                let g = self.0.lock();
                let c = g.config();
                readonly(py, g.addresses().to_vec(), &[c.locations, c.input_dim])
            }

            /// Counters n_j (m,), a read-only copy.
            #[getter]
            fn counts<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
                let g = self.0.lock();
                readonly(py, g.counts().to_vec(), &[g.config().locations])
            }

            /// The temperature of the next training step; the recall temperature.
            #[getter]
            fn temperature(&self) -> f64 {
                self.0.lock().temperature()
            }

            /// Training steps taken so far (every pair of every epoch, and partial_fit steps).

            #[getter]
            fn steps_trained(&self) -> u64 {
                self.0.lock().steps_trained()
            }

            /// Whether `fit` has run.
            #[getter]
            fn fitted(&self) -> bool {
                self.0.lock().is_fitted()
            }

            /// m, the number of locations.

            #[getter]
            fn locations(&self) -> usize {
                self.0.lock().config().locations
            }

            /// n, the length of an address.

            #[getter]
            fn input_dim(&self) -> usize {
                self.0.lock().config().input_dim
            }

            /// k, the length of a motor command.

            #[getter]
            fn output_dim(&self) -> usize {
                self.0.lock().config().output_dim
            }

            /// Every constructor parameter, as a dict.
            fn get_params<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
                params(py, self.0.lock().config())
            }

            /// Free-form JSON metadata saved with the model (None if there is none).
            #[getter]
            fn metadata<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
                self.0.metadata(py)
            }

            /// Writes the model to one safetensors file, atomically; `metadata` is any
            /// JSON-serialisable object stored in the header.
            #[pyo3(signature = (path, *, metadata=None))]
            fn save(
                &self,
                py: Python<'_>,
                path: std::path::PathBuf,
                metadata: Option<&Bound<'_, PyAny>>,
            ) -> Result<()> {
                self.0.save(py, Self::model(&self.0.lock()), &path, metadata)
            }

            fn __repr__(&self) -> String {
                let g = self.0.lock();
                let c = g.config();
                let history = {
                    let $g = &*g;
                    $history
                };
                format!(
                    "{}(locations={}, input_dim={}, output_dim={}, history={}, temperature={}, steps_trained={})",
                    Self::NAME,
                    c.locations,
                    c.input_dim,
                    c.output_dim,
                    history,
                    g.temperature(),
                    g.steps_trained()
                )
            }
        }
    };
}

/// Self-organizing SDM (seed section 3): soft competitive learning, output eq. 5.
#[pyclass(name = "SelfOrganizingSDM", module = "psdm._psdm", frozen)]
pub struct PySelfOrganizing(pub Shared<SelfOrganizingSDM>);

impl PySelfOrganizing {
    const NAME: &'static str = "SelfOrganizingSDM";
    fn model(g: &SelfOrganizingSDM) -> Model {
        Model::SelfOrganizing(g.clone())
    }
}

#[pymethods]
impl PySelfOrganizing {
    #[new]
    #[allow(clippy::too_many_arguments)] // one per Python argument
    #[pyo3(signature = (locations=None, input_dim=None, output_dim=None, *, seed=None, temperature_start=None,
        temperature_end=None, schedule=None, beta=None, initial_count=None, init=None))]
    fn new(
        locations: Option<i128>,
        input_dim: Option<i128>,
        output_dim: Option<i128>,
        seed: Option<i128>,
        temperature_start: Option<f64>,
        temperature_end: Option<f64>,
        schedule: Option<&str>,
        beta: Option<f64>,
        initial_count: Option<f64>,
        init: Option<&str>,
    ) -> Result<Self> {
        let args = ConfigArgs {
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
        };
        let cfg = args.build()?;
        Ok(PySelfOrganizing(Shared::new(SelfOrganizingSDM::new(cfg)?, Value::Null)))
    }

    /// Motor prototypes m_j (m, k), a read-only copy.
    #[getter]
    fn motors<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
        let g = self.0.lock();
        let c = g.config();
        readonly(py, g.motors().to_vec(), &[c.locations, c.output_dim])
    }
}

shared_methods!(PySelfOrganizing, _g => 0);

/// Predictive SDM (seed section 4): motor banks per time offset, fused by gamma (eq. 6).
#[pyclass(name = "PredictiveSDM", module = "psdm._psdm", frozen)]
pub struct PyPredictive(pub Shared<PredictiveSDM>);

impl PyPredictive {
    const NAME: &'static str = "PredictiveSDM";
    fn model(g: &PredictiveSDM) -> Model {
        Model::Predictive(g.clone())
    }
}

fn gamma_arg(gamma: Option<&Bound<'_, PyAny>>) -> Result<Gamma> {
    let Some(g) = gamma else {
        return Ok(Gamma::Uniform);
    };
    if let Ok(s) = g.cast::<PyString>() {
        return match s.to_str()? {
            "uniform" => Ok(Gamma::Uniform),
            "learned" => Ok(Gamma::Learned),
            other => Err(ParameterError::new_err(format!(
                "gamma = '{other}': expected 'uniform', 'learned' or a sequence of history + 1 weights"
            ))
            .into()),
        };
    }
    let (v, _) = floats(g, "gamma", 1, &[g.len()?])?;
    Ok(Gamma::Given(v))
}

#[pymethods]
impl PyPredictive {
    #[new]
    #[allow(clippy::too_many_arguments)] // one per Python argument
    #[pyo3(signature = (locations=None, input_dim=None, output_dim=None, history=None, *, seed=None,
        temperature_start=None, temperature_end=None, schedule=None, beta=None, initial_count=None, init=None,
        gamma=None))]
    fn new(
        locations: Option<i128>,
        input_dim: Option<i128>,
        output_dim: Option<i128>,
        history: Option<i128>,
        seed: Option<i128>,
        temperature_start: Option<f64>,
        temperature_end: Option<f64>,
        schedule: Option<&str>,
        beta: Option<f64>,
        initial_count: Option<f64>,
        init: Option<&str>,
        gamma: Option<&Bound<'_, PyAny>>,
    ) -> Result<Self> {
        let args = ConfigArgs {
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
        };
        let cfg = args.build()?;
        let gamma = gamma_arg(gamma)?;
        let history = natural_opt(history, "history")?.unwrap_or(psdm_core::DEFAULT_HISTORY);
        let mem = PredictiveSDM::new(cfg, history, gamma)?;
        Ok(PyPredictive(Shared::new(mem, Value::Null)))
    }

    /// How many past perceptions (offsets 1..history) predict the current action;
    /// the memory has history + 1 motor banks.

    #[getter]
    fn history(&self) -> usize {
        self.0.lock().history()
    }

    /// Motor banks (H, m, k), H = history + 1, a read-only copy.
    #[getter]
    fn banks<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
        let g = self.0.lock();
        let c = g.config();
        readonly(py, g.banks().to_vec(), &[g.banks_count(), c.locations, c.output_dim])
    }

    /// Fusion weights gamma (H,), a read-only copy.
    #[getter]
    fn gamma<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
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
    ) -> Result<Bound<'py, PyAny>> {
        let (n, h, k) = {
            let g = self.0.lock();
            (g.config().input_dim, g.banks_count(), g.config().output_dim)
        };
        let (pv, _) = floats(p, "p", 1, &[n])?;
        let out = crate::threads::detach(py, || self.0.lock().bank_estimates(&pv, temperature))?;
        owned(py, out, &[h, k])
    }
}

shared_methods!(PyPredictive, g => g.history());
