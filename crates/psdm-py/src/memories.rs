//! The handle behind psdm.SelfOrganizingSDM and psdm.PredictiveSDM (documented
//! there). Both are one core `PredictiveSDM`: the self-organizing SDM is the
//! predictive one of history 0 (psdm_core's `SelfOrganizingSDM` wraps it so), and
//! the handle remembers which of the two the model file calls it.

use psdm_core::{
    Demo, Gamma, InitKind, Memory, Model, OwnedDemo, PredictiveSDM, ScheduleKind, SdmConfig, SelfOrganizingSDM,
};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use serde_json::Value;

use crate::convert::{Obj, Out, Pairs, floats, natural, owned, readonly, seed};
use crate::errors::{DimensionError, ParameterError, Result};
use crate::json::serialised;
use crate::shared::Shared;
use crate::threads::{detach, detach_long, detach_steps};

/// The memory's `SdmConfig` from the constructor arguments given (the rest default).
fn config(args: &Bound<'_, PyDict>) -> Result<SdmConfig> {
    let mut c = SdmConfig::default();
    for (k, v) in args.iter() {
        let key: String = k.extract()?;
        match key.as_str() {
            "locations" => c.locations = natural(v.extract()?, "locations")?,
            "input_dim" => c.input_dim = natural(v.extract()?, "input_dim")?,
            "output_dim" => c.output_dim = natural(v.extract()?, "output_dim")?,
            "seed" => c.seed = seed(v.extract()?, "seed")?,
            "temperature_start" => c.temperature_start = v.extract()?,
            "temperature_end" => c.temperature_end = v.extract()?,
            "schedule" => c.schedule = ScheduleKind::parse(v.extract()?)?,
            "beta" => c.beta = v.extract()?,
            "initial_count" => c.initial_count = v.extract()?,
            "init" => c.init = InitKind::parse(v.extract()?)?,
            _ => return Err(ParameterError::new_err(format!("{key}: not a parameter of a memory")).into()),
        }
    }
    Ok(c)
}

/// The documented defaults, for `psdm.DEFAULTS`: the config's, the history and gamma.
pub fn defaults<'py>(py: Python<'py>) -> Out<'py> {
    let out = serialised(py, &SdmConfig::default())?;
    out.set_item("history", psdm_core::DEFAULT_HISTORY)?;
    out.set_item("gamma", psdm_core::DEFAULT_GAMMA.name())?;
    Ok(out)
}

/// (perceptions, motors) pairs, checked against the memory's n and k.
pub(crate) fn demos(pairs: Pairs<'_>, n: usize, k: usize) -> Result<Vec<OwnedDemo>> {
    let one = |(i, (p, m)): (usize, (Obj<'_>, Obj<'_>))| -> Result<OwnedDemo> {
        let (pv, _) = floats(&p, &format!("demonstration {i}: perceptions"), 2, &[n])?;
        Ok((pv, floats(&m, &format!("demonstration {i}: motors"), 2, &[k])?.0))
    };
    pairs.into_iter().enumerate().map(one).collect()
}

/// Borrowed views of owned demonstrations.
pub(crate) fn borrowed(data: &[OwnedDemo], n: usize, k: usize) -> psdm_core::Result<Vec<Demo<'_>>> {
    data.iter().enumerate().map(|(i, (p, m))| Demo::new(p, m, n, k, i)).collect()
}

fn gamma_arg(gamma: Option<&Obj<'_>>) -> Result<Gamma> {
    match gamma.map(|g| (g, g.cast::<PyString>())) {
        None => Ok(Gamma::Uniform),
        Some((_, Ok(s))) => Ok(Gamma::named(s.to_str()?)?),
        Some((g, Err(_))) => Ok(Gamma::Given(floats(g, "gamma", 1, &[g.len()?])?.0)),
    }
}

#[pyclass(name = "Sdm", module = "psdm._psdm", frozen)]
pub struct PySdm {
    pub mem: Shared<PredictiveSDM>,
    /// A SelfOrganizingSDM (history 0), not a PredictiveSDM, to the model file.
    pub self_organizing: bool,
}

impl PySdm {
    pub fn of_model(model: Model, user: Value) -> Option<PySdm> {
        match model {
            Model::SelfOrganizing(s) => {
                Some(PySdm { mem: Shared::new(s.as_predictive().clone(), user), self_organizing: true })
            }
            Model::Predictive(p) => Some(PySdm { mem: Shared::new(p, user), self_organizing: false }),
            _ => None,
        }
    }
    /// The memory as the model file and a navigator know it.
    pub fn memory(&self) -> Box<dyn Memory> {
        let p = self.mem.lock().clone();
        if !self.self_organizing {
            return Box::new(p);
        }
        Box::new(SelfOrganizingSDM::from_predictive(p).expect("a self-organizing handle holds history 0"))
    }
    fn dims(&self) -> (usize, usize) {
        let (n, k, _, _) = self.sizes();
        (n, k)
    }
    /// (input_dim, output_dim, locations, banks), under one lock.
    fn sizes(&self) -> (usize, usize, usize, usize) {
        let g = self.mem.lock();
        let c = g.config();
        (c.input_dim, c.output_dim, c.locations, g.banks_count())
    }
}

#[pymethods]
impl PySdm {
    #[new]
    fn new(
        args: &Bound<'_, PyDict>,
        history: Option<i128>,
        gamma: Option<&Obj<'_>>,
        self_organizing: bool,
    ) -> Result<Self> {
        let history = history.map(|h| natural(h, "history")).transpose()?.unwrap_or(psdm_core::DEFAULT_HISTORY);
        let mem = PredictiveSDM::new(config(args)?, if self_organizing { 0 } else { history }, gamma_arg(gamma)?)?;
        Ok(PySdm { mem: Shared::new(mem, Value::Null), self_organizing })
    }

    fn fit(&self, py: Python<'_>, pairs: Pairs<'_>, epochs: i128, warm: bool) -> Result<()> {
        let ((n, k), epochs) = (self.dims(), natural(epochs, "epochs")?);
        let d = demos(pairs, n, k)?;
        detach_long(py, || self.mem.lock().fit(&borrowed(&d, n, k)?, epochs, warm))
    }

    fn initialize(&self, py: Python<'_>, pairs: Pairs<'_>) -> Result<()> {
        let (n, k) = self.dims();
        let d = demos(pairs, n, k)?;
        detach_long(py, || self.mem.lock().initialize(&borrowed(&d, n, k)?))
    }

    fn partial_fit(&self, py: Python<'_>, p: &Obj<'_>, m: &Obj<'_>, ndim: usize) -> Result<()> {
        let (n, k) = self.dims();
        let (pv, mv) = (floats(p, "p", ndim, &[n])?.0, floats(m, "m", ndim, &[k])?.0);
        if pv.len() / n != mv.len() / k {
            let e = format!("m: expected {} rows to match p, got {}", pv.len() / n, mv.len() / k);
            return Err(DimensionError::new_err(e).into());
        }
        detach_steps(py, pv.len() / n, || {
            let mut mem = self.mem.lock();
            pv.chunks(n).zip(mv.chunks(k)).try_for_each(|(a, b)| mem.partial_fit(a, b))
        })
    }

    /// "act" (k,), "saliency" (m,) or "bank_estimates" (H, k) for one perception.
    fn step<'py>(&self, py: Python<'py>, what: &str, p: &Obj<'py>, temperature: Option<f64>) -> Out<'py> {
        let (n, k, m, h) = self.sizes();
        let (pv, _) = floats(p, "p", 1, &[n])?;
        let out = detach(py, || {
            let mut g = self.mem.lock();
            match what {
                "act" => g.act(&pv, temperature),
                "saliency" => g.saliency(&pv, temperature),
                _ => g.bank_estimates(&pv, temperature),
            }
        })?;
        owned(
            py,
            out,
            &(match what {
                "act" => vec![k],
                "saliency" => vec![m],
                _ => vec![h, k],
            }),
        )
    }

    fn predict<'py>(&self, py: Python<'py>, ps: &Obj<'py>, temperature: Option<f64>) -> Out<'py> {
        let (n, k) = self.dims();
        let (pv, t) = floats(ps, "perceptions", 2, &[n])?;
        owned(py, detach_steps(py, t, || self.mem.lock().predict(&pv, temperature))?, &[t, k])
    }

    fn reset(&self) {
        self.mem.lock().reset()
    }

    /// Every parameter, as `get_params` gives them.
    fn params<'py>(&self, py: Python<'py>) -> Out<'py> {
        serialised(py, self.mem.lock().config())
    }

    /// The scalars: the dims, the temperature, the steps trained, the history.
    fn info<'py>(&self, py: Python<'py>) -> Out<'py> {
        let d = serialised(py, &self.mem.lock().info())?;
        d.set_item("self_organizing", self.self_organizing)?;
        Ok(d)
    }

    /// "addresses" (m, n), "counts" (m,), "banks" (H, m, k) or "gamma" (H,), a read-only copy.
    fn array<'py>(&self, py: Python<'py>, name: &str) -> Out<'py> {
        let g = self.mem.lock();
        let (h, m, n, k) = (g.banks_count(), g.config().locations, g.config().input_dim, g.config().output_dim);
        match name {
            "addresses" => readonly(py, g.addresses().to_vec(), &[m, n]),
            "counts" => readonly(py, g.counts().to_vec(), &[m]),
            "banks" => readonly(py, g.banks().to_vec(), &[h, m, k]),
            _ => readonly(py, g.gamma().to_vec(), &[h]),
        }
    }

    fn metadata<'py>(&self, py: Python<'py>) -> Out<'py> {
        self.mem.metadata(py)
    }

    fn save(&self, py: Python<'_>, path: std::path::PathBuf, metadata: Option<&Obj<'_>>) -> Result<()> {
        let model = self.memory().to_model().expect("both kinds have a model file");
        self.mem.save(py, model, &path, metadata)
    }
}
