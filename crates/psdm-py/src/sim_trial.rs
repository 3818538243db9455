//! Controllers, trials and their results as Python classes and functions.

use std::path::PathBuf;
use std::sync::{Arc, Mutex, MutexGuard};

use psdm_core::{Demo, Model};
use psdm_sim::controller::{Controller, NavMemory, Navigator, Observation, Scaler, scale_demonstrations};
use psdm_sim::{Arena, Outcome, PERCEPTION_DIM, PurePursuit, Region, Route, TrialResult, TrialSpec};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use serde_json::{Value, json};

use crate::convert::{floats, owned, readonly};
use crate::errors::{ParameterError, core_err, sim_err};
use crate::json::{from_json, to_json};
use crate::lookup::PyNearest;
use crate::memories::{PyPredictive, PySelfOrganizing, Shared, demos};
use crate::sim_arena::{PyArena, pose_arg};

pub fn teacher_for(arena: &Arena, route: &Route) -> PurePursuit {
    PurePursuit::for_arena(arena, route)
}

/// The teacher (pure pursuit along a route) as a trial controller.
#[pyclass(name = "Teacher", module = "psdm._psdm", frozen)]
pub struct PyTeacher(PurePursuit);

#[pymethods]
impl PyTeacher {
    #[new]
    fn new(arena: &PyArena, route: &str) -> PyResult<Self> {
        let r = arena.0.route(route).map_err(sim_err)?;
        Ok(PyTeacher(teacher_for(&arena.0, r)))
    }
}

fn memory_of(obj: &Bound<'_, PyAny>) -> PyResult<NavMemory> {
    if let Ok(t) = obj.cast::<PyNearest>() {
        return Ok(NavMemory::NearestNeighbour(t.get().lock().clone()));
    }
    if let Ok(p) = obj.cast::<PyPredictive>() {
        return Ok(NavMemory::Predictive(p.get().0.lock().clone()));
    }
    if let Ok(s) = obj.cast::<PySelfOrganizing>() {
        let inner = s.get().0.lock().clone();
        return Ok(NavMemory::SelfOrganizing(psdm_core::SelfOrganizingSDM::from_predictive(inner).map_err(core_err)?));
    }
    Err(ParameterError::new_err("memory: expected a SelfOrganizingSDM or a PredictiveSDM"))
}

/// Fits a memory object in place on scaled demonstrations (GIL released).
fn fit_memory(
    py: Python<'_>,
    memory: &Bound<'_, PyAny>,
    scaled: &[psdm_sim::controller::RowsPair],
    epochs: usize,
    context_lag: usize,
) -> PyResult<()> {
    let want = psdm_sim::controller::address_dim(context_lag);
    let dims = |n: usize, k: usize| -> PyResult<()> {
        if n != want || k != 2 {
            let ctx = if context_lag > 0 { format!(" with context_lag {context_lag}") } else { String::new() };
            return Err(ParameterError::new_err(format!(
                "memory: input_dim {n} and output_dim {k}; a navigator{ctx} needs {want} and 2"
            )));
        }
        Ok(())
    };
    let demos = || -> psdm_core::Result<Vec<Demo>> {
        scaled.iter().enumerate().map(|(i, (p, m))| Demo::new(p, m, want, 2, i)).collect()
    };
    if let Ok(t) = memory.cast::<PyNearest>() {
        let t = t.get();
        let (n, k) = {
            let g = t.lock();
            (g.input_dim(), g.output_dim())
        };
        dims(n, k)?;
        return py.detach(|| t.lock().fit(&demos()?)).map_err(core_err);
    }
    let shared = shared_of(memory)?;
    let (n, k) = {
        let g = shared.lock();
        (g.config().input_dim, g.config().output_dim)
    };
    dims(n, k)?;
    py.detach(|| shared.lock().fit(&demos()?, epochs, false)).map_err(core_err)
}

fn shared_of<'a>(obj: &'a Bound<'_, PyAny>) -> PyResult<&'a Shared> {
    if let Ok(p) = obj.cast::<PyPredictive>() {
        return Ok(&p.get().0);
    }
    if let Ok(s) = obj.cast::<PySelfOrganizing>() {
        return Ok(&s.get().0);
    }
    Err(ParameterError::new_err("memory: expected a SelfOrganizingSDM or a PredictiveSDM"))
}

fn scaler_arg(
    center: Option<&Bound<'_, PyAny>>,
    scale: Option<&Bound<'_, PyAny>>,
    dim: usize,
    what: &str,
) -> PyResult<Scaler> {
    let c = match center {
        Some(o) => floats(o, &format!("{what}_center"), 1, &[dim])?.0,
        None => vec![0.0; dim],
    };
    let s = match scale {
        Some(o) => floats(o, &format!("{what}_scale"), 1, &[dim])?.0,
        None => vec![1.0; dim],
    };
    Scaler::new(c, s).map_err(sim_err)
}

/// A memory behind its perception and motor scalers: the robot's navigation controller.
#[pyclass(name = "Navigator", module = "psdm._psdm", frozen)]
pub struct PyNavigator(Mutex<Navigator>);

impl PyNavigator {
    fn lock(&self) -> MutexGuard<'_, Navigator> {
        self.0.lock().unwrap_or_else(|e| e.into_inner())
    }
}

fn scaler_json(s: &Scaler) -> Value {
    json!({"center": s.center, "scale": s.scale})
}

fn scaler_from_json(v: &Value, what: &str) -> PyResult<Scaler> {
    let get = |k: &str| -> PyResult<Vec<f64>> {
        serde_json::from_value(v.get(k).cloned().unwrap_or(Value::Null)).map_err(|_| {
            crate::errors::ModelFileError::new_err(format!(
                "navigator metadata: {what}.{k} is missing or not a list of numbers"
            ))
        })
    };
    Scaler::new(get("center")?, get("scale")?).map_err(sim_err)
}

#[pymethods]
impl PyNavigator {
    /// Wraps a copy of `memory` with scalers: the memory sees (perception - center) /
    /// scale, and its output o is turned into the motor command o * motor_scale +
    /// motor_center. Defaults: identity. With `context_lag` L > 0 the memory is
    /// addressed with the scaled perception and the one L steps back (input_dim 32);
    /// with 0 (the default, the seed's navigator) with the perception alone (16).
    #[new]
    #[pyo3(signature = (memory, *, perception_center=None, perception_scale=None, motor_center=None, motor_scale=None, context_lag=0))]
    fn new(
        memory: &Bound<'_, PyAny>,
        perception_center: Option<&Bound<'_, PyAny>>,
        perception_scale: Option<&Bound<'_, PyAny>>,
        motor_center: Option<&Bound<'_, PyAny>>,
        motor_scale: Option<&Bound<'_, PyAny>>,
        context_lag: usize,
    ) -> PyResult<Self> {
        let mem = memory_of(memory)?;
        let ps = scaler_arg(perception_center, perception_scale, PERCEPTION_DIM, "perception")?;
        let ms = scaler_arg(motor_center, motor_scale, 2, "motor")?;
        Ok(PyNavigator(Mutex::new(Navigator::new(mem, ps, ms, context_lag).map_err(sim_err)?)))
    }

    /// Fits scalers on the demonstrations (per-dimension mean and standard deviation
    /// of perceptions and motors), then fits `memory` in place on the scaled data
    /// (with `context_lag` > 0: on the context addresses), and returns the navigator
    /// around a copy of it.
    #[staticmethod]
    #[pyo3(signature = (memory, demonstrations, *, epochs=1, context_lag=0))]
    fn fit(
        py: Python<'_>,
        memory: &Bound<'_, PyAny>,
        demonstrations: &Bound<'_, PyAny>,
        epochs: usize,
        context_lag: usize,
    ) -> PyResult<Self> {
        let data = demos(demonstrations, None, PERCEPTION_DIM, 2)?;
        let (ps, ms, scaled) = py.detach(|| scale_demonstrations(&data, context_lag)).map_err(sim_err)?;
        fit_memory(py, memory, &scaled, epochs, context_lag)?;
        Ok(PyNavigator(Mutex::new(Navigator::new(memory_of(memory)?, ps, ms, context_lag).map_err(sim_err)?)))
    }

    /// Steps back of the perception that joins the current one in the memory's
    /// address (0: the perception alone).
    #[getter]
    fn context_lag(&self) -> usize {
        self.lock().context_lag()
    }

    /// The motor command (speed, steering) for a raw perception (16,); extends the history.
    fn act<'py>(&self, py: Python<'py>, perception: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (p, _) = floats(perception, "perception", 1, &[PERCEPTION_DIM])?;
        let out = py.detach(|| self.lock().act(&p)).map_err(sim_err)?;
        owned(py, out.to_vec(), &[2])
    }

    /// The commands (T, 2) for a sequence of raw perceptions (T, 16), from an empty
    /// history; the navigator's own history is left untouched.
    fn predict<'py>(&self, py: Python<'py>, perceptions: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (p, t) = floats(perceptions, "perceptions", 2, &[PERCEPTION_DIM])?;
        let mut nav = self.lock().clone();
        let out = py
            .detach(|| -> psdm_sim::Result<Vec<f64>> {
                Controller::reset(&mut nav);
                let mut out = Vec::with_capacity(t * 2);
                for row in p.chunks(PERCEPTION_DIM) {
                    out.extend_from_slice(&nav.act(row)?);
                }
                Ok(out)
            })
            .map_err(sim_err)?;
        owned(py, out, &[t, 2])
    }

    /// Clears the memory's perception history.
    fn reset(&self) {
        Controller::reset(&mut *self.lock())
    }

    #[getter]
    fn perception_center<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        readonly(py, self.lock().perception.center.clone(), &[PERCEPTION_DIM])
    }
    #[getter]
    fn perception_scale<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        readonly(py, self.lock().perception.scale.clone(), &[PERCEPTION_DIM])
    }
    #[getter]
    fn motor_center<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        readonly(py, self.lock().motor.center.clone(), &[2])
    }
    #[getter]
    fn motor_scale<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        readonly(py, self.lock().motor.scale.clone(), &[2])
    }

    /// A copy of the memory: a SelfOrganizingSDM, PredictiveSDM or NearestNeighbour.
    #[getter]
    fn memory(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let mem = self.lock().memory.clone();
        Ok(match mem {
            NavMemory::Predictive(p) => Py::new(py, PyPredictive(Shared::new(p, Value::Null)))?.into_any(),
            NavMemory::SelfOrganizing(s) => {
                Py::new(py, PySelfOrganizing(Shared::new(s.as_predictive().clone(), Value::Null)))?.into_any()
            }
            NavMemory::NearestNeighbour(t) => Py::new(py, PyNearest::wrap(t, Value::Null))?.into_any(),
        })
    }

    /// Saves the memory and the scalers in one model file (the scalers under the
    /// header's user metadata "navigator"; `metadata` is stored beside them).
    #[pyo3(signature = (path, *, metadata=None))]
    fn save(&self, py: Python<'_>, path: PathBuf, metadata: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        let extra = to_json(metadata)?;
        let (model, user) = {
            let g = self.lock();
            let model = match &g.memory {
                NavMemory::Predictive(p) => Model::Predictive(p.clone()),
                NavMemory::SelfOrganizing(s) => Model::SelfOrganizing(s.clone()),
                NavMemory::NearestNeighbour(t) => Model::NearestNeighbour(t.clone()),
            };
            let user = json!({"navigator": {"perception": scaler_json(&g.perception), "motor": scaler_json(&g.motor), "context_lag": g.context_lag()}, "extra": extra});
            (model, user)
        };
        py.detach(|| model.save(&path, &user)).map_err(core_err)
    }

    /// Loads a navigator saved by `save` (or by `psdm train`).
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let (model, user) = py.detach(|| Model::load(&path)).map_err(core_err)?;
        let nav = user.get("navigator").ok_or_else(|| {
            crate::errors::ModelFileError::new_err(format!(
                "model file '{}': holds a memory without navigator scalers",
                path.display()
            ))
        })?;
        let ps = scaler_from_json(&nav["perception"], "perception")?;
        let ms = scaler_from_json(&nav["motor"], "motor")?;
        // Files written before the context address have no "context_lag": 0.
        let lag = match nav.get("context_lag") {
            None => 0,
            Some(v) => v.as_u64().map(|l| l as usize).ok_or_else(|| {
                crate::errors::ModelFileError::new_err(format!(
                    "model file '{}': navigator.context_lag is not a non-negative integer",
                    path.display()
                ))
            })?,
        };
        let mem = match model {
            Model::Predictive(p) => NavMemory::Predictive(p),
            Model::SelfOrganizing(s) => NavMemory::SelfOrganizing(s),
            Model::NearestNeighbour(t) => NavMemory::NearestNeighbour(t),
            Model::Kanerva(_) => {
                return Err(crate::errors::ModelFileError::new_err(format!(
                    "model file '{}': a KanervaSDM cannot drive the robot",
                    path.display()
                )));
            }
        };
        let nav = Navigator::new(mem, ps, ms, lag)
            .map_err(|e| crate::errors::ModelFileError::new_err(format!("model file '{}': {e}", path.display())))?;
        Ok(PyNavigator(Mutex::new(nav)))
    }

    /// The metadata stored beside the scalers by `save(metadata=...)`.
    #[staticmethod]
    fn load_metadata<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyAny>> {
        let (_, user) = py.detach(|| Model::load(&path)).map_err(core_err)?;
        from_json(py, user.get("extra").unwrap_or(&Value::Null))
    }
}

/// The input_dim of the memory a navigator with this `context_lag` drives: 16 for
/// the perception alone (0), 32 for the perception and the one `context_lag` back.
#[pyfunction]
pub fn address_dim(context_lag: usize) -> usize {
    psdm_sim::controller::address_dim(context_lag)
}

/// The controllers that run natively (in parallel, without the GIL).
#[derive(Clone)]
enum Native {
    Teacher(PurePursuit),
    Navigator(Box<Navigator>),
}

impl Controller for Native {
    fn reset(&mut self) {
        match self {
            Native::Teacher(t) => Controller::reset(t),
            Native::Navigator(n) => Controller::reset(n.as_mut()),
        }
    }
    fn command(&mut self, obs: &Observation) -> psdm_sim::Result<[f64; 2]> {
        match self {
            Native::Teacher(t) => Controller::command(t, obs),
            Native::Navigator(n) => n.command(obs),
        }
    }
}

/// A Python callable `f(perception, pose) -> (speed, steering)`, with an optional
/// `reset()` method; called with the GIL held.
struct Callable<'py> {
    f: Bound<'py, PyAny>,
    error: Option<PyErr>,
}

impl Controller for Callable<'_> {
    fn reset(&mut self) {
        if let Ok(r) = self.f.getattr("reset")
            && let Err(e) = r.call0()
        {
            self.error.get_or_insert(e);
        }
    }
    fn command(&mut self, obs: &Observation) -> psdm_sim::Result<[f64; 2]> {
        let py = self.f.py();
        let run = || -> PyResult<[f64; 2]> {
            let p = owned(py, obs.perception.to_vec(), &[PERCEPTION_DIM])?;
            let pose = owned(py, vec![obs.pose.x, obs.pose.y, obs.pose.heading], &[3])?;
            let out = self.f.call1((p, pose))?;
            let (v, _) = floats(&out, "controller output", 1, &[2])?;
            if v.iter().any(|x| !x.is_finite()) {
                return Err(crate::errors::NonFiniteError::new_err(format!("controller output {v:?} must be finite")));
            }
            Ok([v[0], v[1]])
        };
        run().map_err(|e| {
            let msg = e.to_string();
            self.error.get_or_insert(e);
            psdm_sim::SimError::argument("controller", msg)
        })
    }
}

enum Ctl<'py> {
    Native(Native),
    Callable(Bound<'py, PyAny>),
}

fn controller_arg<'py>(obj: &Bound<'py, PyAny>) -> PyResult<Ctl<'py>> {
    if let Ok(t) = obj.cast::<PyTeacher>() {
        return Ok(Ctl::Native(Native::Teacher(t.get().0.clone())));
    }
    if let Ok(n) = obj.cast::<PyNavigator>() {
        return Ok(Ctl::Native(Native::Navigator(Box::new(n.get().lock().clone()))));
    }
    if obj.cast::<PyPredictive>().is_ok() || obj.cast::<PySelfOrganizing>().is_ok() || obj.cast::<PyNearest>().is_ok() {
        let nav = Navigator::new(memory_of(obj)?, Scaler::identity(PERCEPTION_DIM), Scaler::identity(2), 0)
            .map_err(sim_err)?;
        return Ok(Ctl::Native(Native::Navigator(Box::new(nav))));
    }
    if obj.is_callable() {
        return Ok(Ctl::Callable(obj.clone()));
    }
    Err(ParameterError::new_err(
        "controller: expected a Teacher, a Navigator, a SelfOrganizingSDM/PredictiveSDM or a callable f(perception, pose) -> (speed, steering)",
    ))
}

/// A goal region from "home", a route name, or (x, y, radius).
fn region_arg(arena: &Arena, obj: &Bound<'_, PyAny>, what: &str) -> PyResult<(String, Region)> {
    if let Ok(s) = obj.cast::<PyString>() {
        let name = s.to_str()?;
        if name == "home" {
            let h = arena
                .home
                .ok_or_else(|| ParameterError::new_err(format!("{what}: arena '{}' has no [home]", arena.name)))?;
            return Ok(("home".into(), h));
        }
        let r = arena.route(name).map_err(sim_err)?;
        return Ok((name.into(), arena.route_goal(r)));
    }
    let (v, _) = floats(obj, what, 1, &[3])?;
    if !(v[2] > 0.0 && v.iter().all(|x| x.is_finite())) {
        return Err(ParameterError::new_err(format!("{what}: (x, y, radius) {v:?} needs a finite radius > 0")));
    }
    Ok((format!("({}, {})", v[0], v[1]), Region { center: [v[0], v[1]], radius: v[2] }))
}

fn goals(arena: &Arena, goal: Option<&Bound<'_, PyAny>>, others: Option<&Bound<'_, PyAny>>) -> PyResult<Goals> {
    let (name, region) = match goal {
        Some(g) => region_arg(arena, g, "goal")?,
        None => {
            let h = arena.home.ok_or_else(|| {
                ParameterError::new_err(format!(
                    "goal: not given, and arena '{}' has no [home]; pass a route name or (x, y, radius)",
                    arena.name
                ))
            })?;
            ("home".into(), h)
        }
    };
    let mut other = Vec::new();
    if let Some(o) = others {
        for item in o.try_iter()? {
            other.push(region_arg(arena, &item?, "other_goals")?);
        }
    }
    Ok((name, region, other))
}

/// The goal's name and region, and the other goals.
type Goals = (String, Region, Vec<(String, Region)>);

/// The record of one trial.
#[pyclass(name = "TrialResult", module = "psdm._psdm", frozen)]
pub struct PyTrialResult {
    r: TrialResult,
    goal: String,
    seed: Option<u64>,
}

#[pymethods]
impl PyTrialResult {
    /// "success", "wrong_goal", "timeout", "collisions" or "stuck".
    #[getter]
    fn outcome(&self) -> &'static str {
        self.r.outcome.name()
    }
    /// The other goal reached first, for a wrong goal.
    #[getter]
    fn reached(&self) -> Option<String> {
        match &self.r.outcome {
            Outcome::WrongGoal(n) => Some(n.clone()),
            Outcome::Success => Some(self.goal.clone()),
            _ => None,
        }
    }
    #[getter]
    fn goal(&self) -> &str {
        &self.goal
    }
    #[getter]
    fn seed(&self) -> Option<u64> {
        self.seed
    }
    #[getter]
    fn success(&self) -> bool {
        self.r.outcome == Outcome::Success
    }
    /// Poses (steps + 1, 3): before every step, and the last.
    #[getter]
    fn poses<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        readonly(py, self.r.poses.iter().flatten().copied().collect(), &[self.r.poses.len(), 3])
    }
    #[getter]
    fn perceptions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        readonly(py, self.r.perceptions.iter().flatten().copied().collect(), &[self.r.steps, PERCEPTION_DIM])
    }
    /// Executed commands (steps, 2).
    #[getter]
    fn motors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        readonly(py, self.r.motors.iter().flatten().copied().collect(), &[self.r.steps, 2])
    }
    /// The behaviour in control per step: 0 navigation, 1 avoidance, 2 recovery.
    #[getter]
    fn behaviours<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        readonly(py, self.r.behaviours.iter().map(|b| *b as u8).collect(), &[self.r.steps])
    }
    #[getter]
    fn steps(&self) -> usize {
        self.r.steps
    }
    #[getter]
    fn time_secs(&self) -> f64 {
        self.r.time_secs
    }
    #[getter]
    fn path_length_m(&self) -> f64 {
        self.r.path_length_m
    }
    #[getter]
    fn collisions(&self) -> usize {
        self.r.collisions
    }
    #[getter]
    fn avoidance_steps(&self) -> usize {
        self.r.avoidance_steps
    }
    #[getter]
    fn recovery_steps(&self) -> usize {
        self.r.recovery_steps
    }
    /// Distance from the final pose to the goal's centre.
    #[getter]
    fn final_distance_m(&self) -> f64 {
        self.r.final_distance_m
    }
    /// The metrics as a dict (no arrays).
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("outcome", self.outcome())?;
        d.set_item("reached", self.reached())?;
        d.set_item("goal", &self.goal)?;
        d.set_item("seed", self.seed)?;
        d.set_item("steps", self.r.steps)?;
        d.set_item("time_secs", self.r.time_secs)?;
        d.set_item("path_length_m", self.r.path_length_m)?;
        d.set_item("collisions", self.r.collisions)?;
        d.set_item("avoidance_steps", self.r.avoidance_steps)?;
        d.set_item("recovery_steps", self.r.recovery_steps)?;
        d.set_item("final_distance_m", self.r.final_distance_m)?;
        Ok(d)
    }
    fn __repr__(&self) -> String {
        format!("TrialResult(outcome={:?}, steps={}, collisions={})", self.outcome(), self.r.steps, self.r.collisions)
    }
}

/// Runs one trial from `start` (x, y, heading). `goal`: "home" (default), a route name,
/// or (x, y, radius); `other_goals`: regions that end the trial as a wrong goal;
/// `seed`: sensor and actuator noise (None: noise-free).
#[pyfunction]
#[pyo3(signature = (arena, controller, start, *, goal=None, other_goals=None, seed=None, max_steps=None))]
pub fn run_trial(
    py: Python<'_>,
    arena: &PyArena,
    controller: &Bound<'_, PyAny>,
    start: &Bound<'_, PyAny>,
    goal: Option<&Bound<'_, PyAny>>,
    other_goals: Option<&Bound<'_, PyAny>>,
    seed: Option<u64>,
    max_steps: Option<usize>,
) -> PyResult<PyTrialResult> {
    let starts = vec![pose_arg(start, "start")?];
    let mut out = trials(py, arena, controller, starts, goal, other_goals, vec![seed], max_steps)?;
    Ok(out.remove(0))
}

/// Runs a batch of trials from `starts` (N, 3): natively and in parallel for a Teacher,
/// a Navigator or a memory; one by one for a Python callable. `seeds`: None
/// (noise-free), an int s (trial i gets s + i) or N ints.
#[pyfunction]
#[pyo3(signature = (arena, controller, starts, *, goal=None, other_goals=None, seeds=None, max_steps=None))]
pub fn run_trials(
    py: Python<'_>,
    arena: &PyArena,
    controller: &Bound<'_, PyAny>,
    starts: &Bound<'_, PyAny>,
    goal: Option<&Bound<'_, PyAny>>,
    other_goals: Option<&Bound<'_, PyAny>>,
    seeds: Option<&Bound<'_, PyAny>>,
    max_steps: Option<usize>,
) -> PyResult<Vec<PyTrialResult>> {
    let (flat, n) = floats(starts, "starts", 2, &[3])?;
    let poses: Vec<psdm_sim::Pose> = flat.chunks(3).map(|c| psdm_sim::Pose::new(c[0], c[1], c[2])).collect();
    let seed_list: Vec<Option<u64>> = match seeds {
        None => vec![None; n],
        Some(s) => {
            if let Ok(base) = s.extract::<u64>() {
                (0..n as u64).map(|i| Some(base + i)).collect()
            } else {
                let v: Vec<u64> = s.extract()?;
                if v.len() != n {
                    return Err(crate::errors::DimensionError::new_err(format!(
                        "seeds: expected {n} seeds (one per start), got {}",
                        v.len()
                    )));
                }
                v.into_iter().map(Some).collect()
            }
        }
    };
    trials(py, arena, controller, poses, goal, other_goals, seed_list, max_steps)
}

fn trials(
    py: Python<'_>,
    arena: &PyArena,
    controller: &Bound<'_, PyAny>,
    starts: Vec<psdm_sim::Pose>,
    goal: Option<&Bound<'_, PyAny>>,
    other_goals: Option<&Bound<'_, PyAny>>,
    seeds: Vec<Option<u64>>,
    max_steps: Option<usize>,
) -> PyResult<Vec<PyTrialResult>> {
    let a: Arc<Arena> = arena.0.clone();
    let (goal_name, region, others) = goals(&a, goal, other_goals)?;
    let specs: Vec<TrialSpec> = starts
        .iter()
        .zip(&seeds)
        .map(|(s, seed)| TrialSpec { start: *s, goal: region, other_goals: others.clone(), seed: *seed, max_steps })
        .collect();
    let results = match controller_arg(controller)? {
        Ctl::Native(c) => py.detach(|| psdm_sim::run_trials(&a, &c, &specs)).map_err(sim_err)?,
        Ctl::Callable(f) => {
            let mut c = Callable { f, error: None };
            let mut out = Vec::with_capacity(specs.len());
            for s in &specs {
                match psdm_sim::run_trial(&a, &mut c, s) {
                    Ok(r) => out.push(r),
                    Err(e) => return Err(c.error.take().unwrap_or_else(|| sim_err(e))),
                }
                if let Some(e) = c.error.take() {
                    return Err(e);
                }
            }
            out
        }
    };
    Ok(results.into_iter().zip(seeds).map(|(r, seed)| PyTrialResult { r, goal: goal_name.clone(), seed }).collect())
}
