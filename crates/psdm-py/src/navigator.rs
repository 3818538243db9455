//! The Navigator class: conversions around psdm_sim::Navigator.

use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard};

use psdm_core::{Memory, Model};
use psdm_sim::navigator::file as navigator_file;
use psdm_sim::{Controller, DestinationConfig, DestinationMode, Layout, Navigator, Region, Scaler, TrainingDemo};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde_json::Value;

use crate::convert::{floats, natural, owned, readonly};
use crate::errors::{ParameterError, Result};
use crate::json::{from_json, to_json};
use crate::lookup::PyNearest;
use crate::memories::{PyPredictive, PySelfOrganizing, demo_item};
use crate::sim_arena::{PyDemonstration, PyLayout, layout_arg, layout_py};

/// The memory behind a Python memory object (a copy).
pub fn memory_of(obj: &Bound<'_, PyAny>) -> Result<Box<dyn Memory>> {
    if let Ok(t) = obj.cast::<PyNearest>() {
        return Ok(Box::new(t.get().lock().clone()));
    }
    if let Ok(p) = obj.cast::<PyPredictive>() {
        return Ok(Box::new(p.get().0.lock().clone()));
    }
    if let Ok(s) = obj.cast::<PySelfOrganizing>() {
        return Ok(Box::new(s.get().0.lock().clone()));
    }
    Err(ParameterError::new_err("memory: expected a SelfOrganizingSDM, a PredictiveSDM or a NearestNeighbour").into())
}

/// Puts a fitted memory back into the Python object it was copied from.
fn write_back(obj: &Bound<'_, PyAny>, mem: &dyn Memory) {
    if let Ok(o) = obj.cast::<PyNearest>()
        && let Some(Model::NearestNeighbour(t)) = mem.to_model()
    {
        *o.get().lock() = t;
    } else if let Ok(o) = obj.cast::<PyPredictive>()
        && let Some(Model::Predictive(p)) = mem.to_model()
    {
        *o.get().0.lock() = p;
    } else if let Ok(o) = obj.cast::<PySelfOrganizing>()
        && let Some(Model::SelfOrganizing(s)) = mem.to_model()
    {
        *o.get().0.lock() = s;
    }
}

/// A demonstration as `fit` takes it: what `demo_item` takes (a (P, M) pair or an
/// object with `.perception` and `.motor`) and, from an object, `.pose` (its last
/// row is where the demonstration ended) and `.route`.
fn training_demo(item: &Bound<'_, PyAny>, i: usize, layout: &Layout) -> Result<TrainingDemo> {
    if let Ok(d) = item.cast::<PyDemonstration>()
        && d.get().d.layout != *layout
    {
        return Err(ParameterError::new_err(format!(
            "demonstrations[{i}]: its perception is {}; the navigator's is {}",
            d.get().d.layout.describe(),
            layout.describe()
        ))
        .into());
    }
    let (perception, motor) = demo_item(item, i, layout.dim(), 2)?;
    if !(item.hasattr("perception")? && item.hasattr("motor")?) {
        return Ok(TrainingDemo { perception, motor, ..TrainingDemo::default() });
    }
    let route = if item.hasattr("route")? { item.getattr("route")?.extract().ok().flatten() } else { None };
    if !item.hasattr("pose")? {
        return Ok(TrainingDemo { perception, motor, route, ..TrainingDemo::default() });
    }
    let what = format!("demonstration {i}: pose");
    let (poses, _) = floats(&item.getattr("pose")?, &what, 2, &[3])?;
    Ok(TrainingDemo::with_poses(perception, motor, &poses, route, &what)?)
}

/// One demonstration or an iterable of them, as `memories::demos` takes them.
fn demos_arg(data: &Bound<'_, PyAny>, layout: &Layout) -> Result<Vec<TrainingDemo>> {
    if data.hasattr("perception")? && data.hasattr("motor")? {
        return Ok(vec![training_demo(data, 0, layout)?]);
    }
    if data.hasattr("ndim")? {
        return Err(ParameterError::new_err(
            "demonstrations: expected a list of demonstrations ((P, M) pairs or Demonstration objects), not one array",
        )
        .into());
    }
    data.try_iter()?.enumerate().map(|(i, it)| training_demo(&it?, i, layout)).collect()
}

/// The layout a navigator of `memory` (with `context_lag`) fits on: `given`, else
/// the first demonstration's if it is a Demonstration, else the one of the
/// memory's perception dimension.
fn fit_layout(
    given: Option<&Bound<'_, PyAny>>,
    demonstrations: &Bound<'_, PyAny>,
    memory: &dyn Memory,
    context_lag: usize,
) -> Result<Layout> {
    if let Some(l) = given {
        return layout_arg(l, "layout");
    }
    let first = if demonstrations.cast::<PyDemonstration>().is_ok() {
        Some(demonstrations.clone())
    } else if demonstrations.hasattr("ndim")? {
        None
    } else {
        demonstrations.try_iter().ok().and_then(|mut it| it.next()).and_then(|r| r.ok())
    };
    if let Some(d) = first.as_ref().and_then(|f| f.cast::<PyDemonstration>().ok()) {
        return Ok(d.get().d.layout.clone());
    }
    let n = memory.dims().0;
    Ok(Layout::for_dim(if context_lag == 0 { n } else { n / 2 }))
}

fn scaler_arg(
    center: Option<&Bound<'_, PyAny>>,
    scale: Option<&Bound<'_, PyAny>>,
    dim: usize,
    what: &str,
) -> Result<Scaler> {
    let c = match center {
        Some(o) => floats(o, &format!("{what}_center"), 1, &[dim])?.0,
        None => vec![0.0; dim],
    };
    let s = match scale {
        Some(o) => floats(o, &format!("{what}_scale"), 1, &[dim])?.0,
        None => vec![1.0; dim],
    };
    Ok(Scaler::new(c, s)?)
}

/// (x, y, radius) as a region.
pub fn region_of(obj: &Bound<'_, PyAny>, what: &str) -> Result<Region> {
    let (v, _) = floats(obj, what, 1, &[3])?;
    if !(v[2] > 0.0 && v.iter().all(|x| x.is_finite())) {
        return Err(ParameterError::new_err(format!("{what}: (x, y, radius) {v:?} needs a finite radius > 0")).into());
    }
    Ok(Region { center: [v[0], v[1]], radius: v[2] })
}

/// A memory behind its perception and motor scalers: the robot's navigation controller.
#[pyclass(name = "Navigator", module = "psdm._psdm", frozen)]
pub struct PyNavigator(pub Mutex<Navigator>);

impl PyNavigator {
    pub fn lock(&self) -> MutexGuard<'_, Navigator> {
        self.0.lock().unwrap_or_else(|e| e.into_inner())
    }
}

#[pymethods]
impl PyNavigator {
    /// Wraps a copy of `memory` with scalers: the memory sees (perception - center) /
    /// scale, and its output o is turned into the motor command o * motor_scale +
    /// motor_center. Defaults: identity. With `context_lag` L > 0 the memory is
    /// addressed with the scaled perception and the one L steps back (input_dim 2 n);
    /// with 0 (the default, the seed's navigator) with the perception alone (n). The
    /// perception has `layout`'s values (default: the seed's 16).
    #[new]
    #[pyo3(signature = (memory, *, perception_center=None, perception_scale=None, motor_center=None, motor_scale=None, context_lag=0, layout=None))]
    fn new(
        memory: &Bound<'_, PyAny>,
        perception_center: Option<&Bound<'_, PyAny>>,
        perception_scale: Option<&Bound<'_, PyAny>>,
        motor_center: Option<&Bound<'_, PyAny>>,
        motor_scale: Option<&Bound<'_, PyAny>>,
        context_lag: i128,
        layout: Option<&Bound<'_, PyAny>>,
    ) -> Result<Self> {
        let context_lag = natural(context_lag, "context_lag")?;
        let mem = memory_of(memory)?;
        let layout = layout.map(|l| layout_arg(l, "layout")).transpose()?.unwrap_or_else(Layout::seed);
        let ps = scaler_arg(perception_center, perception_scale, layout.dim(), "perception")?;
        let ms = scaler_arg(motor_center, motor_scale, 2, "motor")?;
        let mut nav = Navigator::new(mem, ps, ms, context_lag)?;
        nav.set_layout(layout)?;
        Ok(PyNavigator(Mutex::new(nav)))
    }

    /// Fits scalers on the demonstrations (per-dimension mean and standard deviation
    /// of perceptions and motors), then fits `memory` in place on the scaled data
    /// (with `context_lag` > 0: on the context addresses), and returns the navigator
    /// around a copy of it.
    ///
    /// `destination`: None (the seed's navigator), "belief" (the destination code in
    /// the address comes from the route belief, inferred from the perceptions alone),
    /// "goal" (told the goal by `set_goal` or `run_trial(goal=...)`) or "graph" (told
    /// the goal, and localising itself on a graph of the demonstrations to plan
    /// across them; each demonstration needs `.pose` at every step) or "recognise"
    /// (a baseline, not told: the destination nearest the first 3 s of perceptions,
    /// by vote, then held as if told). Destinations
    /// are the groups of demonstrations that end within `destination_radius_m` of
    /// each other, so each demonstration needs `.pose`; the fitted memory then has
    /// one more input dimension per destination. docs/memories.md has the equations.
    ///
    /// `layout`: what the perception's values are, (name, start, stop, unit) per
    /// group as `Arena.perception_layout` gives it; default: the demonstrations'
    /// own (Demonstration objects), else the seed's for a memory of 16 (32 with a
    /// context) inputs, else one group. The model file records it.
    #[staticmethod]
    #[pyo3(signature = (memory, demonstrations, *, epochs=1, context_lag=0, destination=None, destination_radius_m=None, layout=None))]
    #[allow(clippy::too_many_arguments)]
    fn fit(
        py: Python<'_>,
        memory: &Bound<'_, PyAny>,
        demonstrations: &Bound<'_, PyAny>,
        epochs: i128,
        context_lag: i128,
        destination: Option<&str>,
        destination_radius_m: Option<f64>,
        layout: Option<&Bound<'_, PyAny>>,
    ) -> Result<Self> {
        let (epochs, context_lag) = (natural(epochs, "epochs")?, natural(context_lag, "context_lag")?);
        let template = memory_of(memory)?;
        let layout = fit_layout(layout, demonstrations, template.as_ref(), context_lag)?;
        let data = demos_arg(demonstrations, &layout)?;
        let dest = match destination {
            None => {
                if destination_radius_m.is_some() {
                    return Err(ParameterError::new_err(
                        "destination_radius_m: only used with destination='belief', 'goal' or 'graph'",
                    )
                    .into());
                }
                None
            }
            Some(s) => {
                let mut cfg = DestinationConfig::default();
                if let Some(r) = destination_radius_m {
                    cfg.radius_m = r;
                }
                Some((DestinationMode::parse(s)?, cfg))
            }
        };
        let nav = crate::threads::detach_long(py, || {
            Navigator::fit(template.as_ref(), &data, epochs, context_lag, dest, &layout)
        })?;
        write_back(memory, nav.memory.as_ref());
        Ok(PyNavigator(Mutex::new(nav)))
    }

    /// What the perception's values are: (name, start, stop, unit) per group.
    #[getter]
    fn layout(&self) -> PyLayout {
        layout_py(self.lock().layout())
    }

    /// Steps back of the perception that joins the current one in the memory's
    /// address (0: the perception alone).
    #[getter]
    fn context_lag(&self) -> usize {
        self.lock().context_lag()
    }

    /// None, "belief", "goal", "graph" or "recognise": where the destination code in the address comes from.
    #[getter]
    fn destination(&self) -> Option<&'static str> {
        self.lock().destinations().map(|d| d.mode.name())
    }

    /// The destinations, as (name, (x, y)): the route names of the demonstrations
    /// that end there and their mean final position. Empty without destinations.
    #[getter]
    fn destinations(&self) -> Vec<(String, (f64, f64))> {
        self.lock()
            .destinations()
            .map(|d| d.list.iter().map(|x| (x.name.clone(), (x.center[0], x.center[1]))).collect())
            .unwrap_or_default()
    }

    /// The route belief's noise floor tau (scaled perception units); None without destinations.
    #[getter]
    fn noise_floor(&self) -> Option<f64> {
        self.lock().destinations().map(|d| d.noise_floor())
    }

    /// The belief over destinations after the last step (None without destinations).
    #[getter]
    fn belief<'py>(&self, py: Python<'py>) -> Result<Option<Bound<'py, PyAny>>> {
        let b = Controller::belief(&*self.lock());
        b.map(|v| {
            let n = v.len();
            readonly(py, v, &[n])
        })
        .transpose()
    }

    /// Tells the navigator the goal (x, y, radius); only a navigator fitted with
    /// destination="goal" uses it, the others ignore it.
    fn set_goal(&self, goal: &Bound<'_, PyAny>) -> Result<()> {
        let g = region_of(goal, "goal")?;
        Ok(self.lock().set_goal(&g)?)
    }

    /// The motor command (speed, steering) for a raw perception (n,); extends the history.
    fn act<'py>(&self, py: Python<'py>, perception: &Bound<'py, PyAny>) -> Result<Bound<'py, PyAny>> {
        let n = self.lock().layout().dim();
        let (p, _) = floats(perception, "perception", 1, &[n])?;
        let out = crate::threads::detach(py, || self.lock().act(&p))?;
        owned(py, out.to_vec(), &[2])
    }

    /// The commands (T, 2) for a sequence of raw perceptions (T, n), from an empty
    /// history (and, with `goal`, told that goal); the navigator's own state is left
    /// untouched.
    #[pyo3(signature = (perceptions, *, goal=None))]
    fn predict<'py>(
        &self,
        py: Python<'py>,
        perceptions: &Bound<'py, PyAny>,
        goal: Option<&Bound<'py, PyAny>>,
    ) -> Result<Bound<'py, PyAny>> {
        let n = self.lock().layout().dim();
        let (p, t) = floats(perceptions, "perceptions", 2, &[n])?;
        let goal = goal.map(|g| region_of(g, "goal")).transpose()?;
        // Navigator::predict runs on its own copy: the navigator's state is untouched.
        let out = crate::threads::detach_steps(py, t, || self.lock().predict(&p, goal.as_ref()))?;
        owned(py, out, &[t, 2])
    }

    /// What the navigator recalls along a sequence of raw perceptions (T, n), from an
    /// empty history (told `goal` if given), as `predict` runs it: a dict of "top"
    /// (T, k) location indices (-1: fewer than k with saliency > 0), "saliency" (T, k),
    /// "where" (T, k, 2) where each was learned (NaN if not known), "weights" (T, H)
    /// and "estimates" (T, H, 2) the terms equation 6 fused, newest first (NaN
    /// while the history fills; one term for a plain memory), and "commands" (T, 2).
    #[pyo3(signature = (perceptions, *, goal=None, k=5))]
    fn recall<'py>(
        &self,
        py: Python<'py>,
        perceptions: &Bound<'py, PyAny>,
        goal: Option<&Bound<'py, PyAny>>,
        k: i128,
    ) -> Result<Bound<'py, pyo3::types::PyDict>> {
        let k = natural(k, "k")?.max(1);
        let n = self.lock().layout().dim();
        let (p, t) = floats(perceptions, "perceptions", 2, &[n])?;
        let goal = goal.map(|g| region_of(g, "goal")).transpose()?;
        let nav = self.lock().clone();
        let r = crate::threads::detach_steps(py, t, || nav.recall_table(&p, goal.as_ref(), k))?;
        let (h, d) = (r.h, pyo3::types::PyDict::new(py));
        d.set_item("top", numpy::PyArrayMethods::reshape(&numpy::PyArray1::from_vec(py, r.top), [t, k])?)?;
        d.set_item("saliency", owned(py, r.saliency, &[t, k])?)?;
        d.set_item("where", owned(py, r.at, &[t, k, 2])?)?;
        d.set_item("weights", owned(py, r.weights, &[t, h])?)?;
        d.set_item("estimates", owned(py, r.estimates, &[t, h, 2])?)?;
        d.set_item("commands", owned(py, r.commands, &[t, 2])?)?;
        Ok(d)
    }

    /// Where on the training routes each location was learned (m, 2): the position of
    /// the training step whose address is nearest the location's; None if the
    /// demonstrations had no poses.
    #[getter]
    fn location_xy<'py>(&self, py: Python<'py>) -> Result<Option<Bound<'py, PyAny>>> {
        let nav = self.lock();
        nav.location_xy().map(|xy| readonly(py, xy.to_vec(), &[xy.len() / 2, 2])).transpose()
    }

    /// The graph navigator's route graph: its nodes' (x, y, heading), (K, 3); None
    /// for the other navigators.
    #[getter]
    fn graph_nodes<'py>(&self, py: Python<'py>) -> Result<Option<Bound<'py, PyAny>>> {
        let nav = self.lock();
        nav.graph()
            .map(|g| {
                let v: Vec<f64> = g.graph.nodes.pose.iter().flatten().copied().collect();
                readonly(py, v, &[g.graph.nodes.len(), 3])
            })
            .transpose()
    }

    /// The graph navigator's landmarks, fitted on the demonstrations: {"light": (x,
    /// y, intensity), "beacons": [(x, y, intensity), ...]}; None for the others
    /// and for a perception without the seed's photoreceptors and IR receivers.
    #[getter]
    fn landmarks<'py>(&self, py: Python<'py>) -> Result<Option<Bound<'py, PyDict>>> {
        let nav = self.lock();
        let Some(l) = nav.graph().and_then(|g| g.landmarks.as_ref()) else { return Ok(None) };
        let d = PyDict::new(py);
        d.set_item("light", (l.light.0[0], l.light.0[1], l.light.1))?;
        d.set_item("beacons", l.beacons.iter().map(|b| (b.0[0], b.0[1], b.1)).collect::<Vec<_>>())?;
        Ok(Some(d))
    }

    /// `predict` for a list of sequences (each (T_i, n)), in parallel; `goals`: one
    /// (x, y, radius) per sequence for a navigator told the goal.
    #[pyo3(signature = (sequences, *, goals=None))]
    fn predict_many<'py>(
        &self,
        py: Python<'py>,
        sequences: &Bound<'py, PyAny>,
        goals: Option<&Bound<'py, PyAny>>,
    ) -> Result<Vec<Bound<'py, PyAny>>> {
        let mut seqs = Vec::new();
        let n = self.lock().layout().dim();
        for (i, s) in sequences.try_iter()?.enumerate() {
            seqs.push(floats(&s?, &format!("sequences[{i}]"), 2, &[n])?);
        }
        let goals: Option<Vec<Region>> = match goals {
            None => None,
            Some(g) => Some(
                g.try_iter()?
                    .enumerate()
                    .map(|(i, x)| region_of(&x?, &format!("goals[{i}]")))
                    .collect::<Result<_>>()?,
            ),
        };
        let views: Vec<&[f64]> = seqs.iter().map(|(p, _)| p.as_slice()).collect();
        let out = crate::threads::detach_long(py, || self.lock().predict_many(&views, goals.as_deref()))?;
        out.into_iter().zip(&seqs).map(|(o, (_, t))| owned(py, o, &[*t, 2])).collect()
    }

    /// Clears the perception history and the belief (a told goal stays).
    fn reset(&self) {
        Controller::reset(&mut *self.lock())
    }

    /// The perception scaler's centre (n,): the memory sees (p - center) / scale.
    #[getter]
    fn perception_center<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
        let c = self.lock().perception.center.clone();
        let n = c.len();
        readonly(py, c, &[n])
    }
    /// The perception scaler's scale (n,).
    #[getter]
    fn perception_scale<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
        let s = self.lock().perception.scale.clone();
        let n = s.len();
        readonly(py, s, &[n])
    }
    /// The motor scaler's centre (2,): the command is o * scale + center.
    #[getter]
    fn motor_center<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
        readonly(py, self.lock().motor.center.clone(), &[2])
    }
    /// The motor scaler's scale (2,).
    #[getter]
    fn motor_scale<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
        readonly(py, self.lock().motor.scale.clone(), &[2])
    }

    /// A copy of the memory: a SelfOrganizingSDM, PredictiveSDM or NearestNeighbour.
    #[getter]
    fn memory(&self, py: Python<'_>) -> Result<Py<PyAny>> {
        let model = self.lock().memory.to_model();
        let model = model.ok_or_else(|| ParameterError::new_err("memory: this kind has no Python class"))?;
        crate::py_model(py, model, Value::Null)
    }

    /// Saves the memory and the navigator's header in one model file (under the
    /// header's user metadata "navigator"; `metadata` is stored beside it).
    #[pyo3(signature = (path, *, metadata=None))]
    fn save(&self, py: Python<'_>, path: PathBuf, metadata: Option<&Bound<'_, PyAny>>) -> Result<()> {
        let extra = to_json(metadata)?;
        let nav = self.lock().clone();
        Ok(crate::threads::detach(py, || navigator_file::save(&nav, &path, &extra))?)
    }

    /// Loads a navigator saved by `save` (or by `psdm train`).
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> Result<Self> {
        let (nav, _) = crate::threads::detach_read(py, move || navigator_file::load(&path))??;
        Ok(PyNavigator(Mutex::new(nav)))
    }

    /// The metadata stored beside the navigator's header by `save(metadata=...)`.
    #[staticmethod]
    fn load_metadata<'py>(py: Python<'py>, path: PathBuf) -> Result<Bound<'py, PyAny>> {
        let (_, user) = crate::threads::detach_read(py, move || psdm_core::Model::load(&path))??;
        from_json(py, user.get("extra").unwrap_or(&Value::Null))
    }
}

/// The input_dim of the memory a navigator with this `context_lag` drives, for
/// perceptions of `perception_dim` values (the seed's 16): n for the perception
/// alone (0), 2 n for the perception and the one `context_lag` back. A navigator
/// with destinations adds one dimension per destination when it fits.
#[pyfunction]
#[pyo3(signature = (context_lag, perception_dim=psdm_sim::PERCEPTION_DIM as i128), text_signature = "(context_lag, perception_dim=16)")]
pub fn address_dim(context_lag: i128, perception_dim: i128) -> Result<usize> {
    let n = natural(perception_dim, "perception_dim")?;
    if n == 0 {
        return Err(ParameterError::new_err("perception_dim: expected at least 1").into());
    }
    Ok(psdm_sim::navigator::address_dim(n, natural(context_lag, "context_lag")?))
}
