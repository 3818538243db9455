//! Controllers, trials and their results as Python classes and functions.

use std::sync::Arc;

use psdm_sim::{
    Arena, Controller, Driver, Navigator, Observation, Outcome, PurePursuit, Region, Scaler, TrialResult, TrialSeeds,
    TrialSpec, kidnap_of,
};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::convert::{self, floats, natural_opt, owned, readonly};
use crate::errors::{Error, ParameterError, Result};
use crate::lookup::PyNearest;
use crate::memories::{PyPredictive, PySelfOrganizing};
use crate::navigator::{PyNavigator, memory_of, region_of};
use crate::sim_arena::{PyArena, pose_arg};

/// The teacher (pure pursuit along a route) as a trial controller.
#[pyclass(name = "Teacher", module = "psdm._psdm", frozen)]
pub struct PyTeacher(PurePursuit);

#[pymethods]
impl PyTeacher {
    #[new]
    fn new(arena: &PyArena, route: &str) -> Result<Self> {
        let r = arena.0.route(route)?;
        Ok(PyTeacher(PurePursuit::for_arena(&arena.0, r)))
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
            let p = owned(py, obs.perception.to_vec(), &[obs.perception.len()])?;
            let pose = owned(py, vec![obs.pose.x, obs.pose.y, obs.pose.heading_rad], &[3])?;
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
    Native(Driver),
    Callable(Bound<'py, PyAny>),
}

fn controller_arg<'py>(obj: &Bound<'py, PyAny>, arena: &Arena) -> Result<Ctl<'py>> {
    if let Ok(t) = obj.cast::<PyTeacher>() {
        return Ok(Ctl::Native(Driver::Teacher(t.get().0.clone())));
    }
    if let Ok(n) = obj.cast::<PyNavigator>() {
        return Ok(Ctl::Native(Driver::Navigator(Box::new(n.get().lock().clone()))));
    }
    if obj.cast::<PyPredictive>().is_ok() || obj.cast::<PySelfOrganizing>().is_ok() || obj.cast::<PyNearest>().is_ok() {
        // A bare memory reads the arena's perception as it is (identity scalers).
        let mem = memory_of(obj)?;
        let n = mem.dims().0;
        let mut nav = Navigator::new(mem, Scaler::identity(n), Scaler::identity(2), 0)?;
        if n == arena.body.layout.dim() {
            nav.set_layout(arena.body.layout.clone())?;
        }
        return Ok(Ctl::Native(Driver::Navigator(Box::new(nav))));
    }
    if obj.is_callable() {
        return Ok(Ctl::Callable(obj.clone()));
    }
    Err(ParameterError::new_err(
        "controller: expected a Teacher, a Navigator, a SelfOrganizingSDM/PredictiveSDM or a callable f(perception, pose) -> (speed, steering)",
    ).into())
}

/// A goal region from "home", a route name, or (x, y, radius).
fn region_arg(arena: &Arena, obj: &Bound<'_, PyAny>, what: &str) -> Result<(String, Region)> {
    if let Ok(s) = obj.cast::<PyString>() {
        let name = s.to_str()?;
        let r = arena.goal_region(name).map_err(|e| ParameterError::new_err(format!("{what}: {e}")))?;
        return Ok((name.into(), r));
    }
    let r = region_of(obj, what)?;
    Ok((r.label(), r))
}

pub(crate) fn goals(
    arena: &Arena,
    goal: Option<&Bound<'_, PyAny>>,
    others: Option<&Bound<'_, PyAny>>,
) -> Result<Goals> {
    let (name, region) = match goal {
        Some(g) => region_arg(arena, g, "goal")?,
        None => arena.named_goal(None)?,
    };
    let other = match others {
        Some(o) => o.try_iter()?.map(|item| region_arg(arena, &item?, "other_goals")).collect::<Result<_>>()?,
        None => Vec::new(),
    };
    Ok((name, region, other))
}

/// The goal's name and region, and the other goals.
pub(crate) type Goals = (String, Region, Vec<(String, Region)>);

/// The record of one trial.
#[pyclass(name = "TrialResult", module = "psdm._psdm", frozen)]
pub struct PyTrialResult {
    pub(crate) r: TrialResult,
    pub(crate) seed: Option<u64>,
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
        self.r.reached()
    }
    /// The goal the trial sought: "home", a route name or "(x, y)".
    #[getter]
    fn goal(&self) -> &str {
        &self.r.goal
    }
    /// The noise seed of the trial (None: noise-free).
    #[getter]
    fn seed(&self) -> Option<u64> {
        self.seed
    }
    /// Whether the trial ended in its goal.
    #[getter]
    fn success(&self) -> bool {
        self.r.outcome == Outcome::Success
    }
    /// Poses (steps + 1, 3): before every step, and the last.
    #[getter]
    fn poses<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
        readonly(py, self.r.poses.iter().flatten().copied().collect(), &[self.r.poses.len(), 3])
    }
    /// Perceptions (T, n) along the trial in the body's layout, as the memory saw them.
    #[getter]
    fn perceptions<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
        readonly(py, self.r.perceptions.clone(), &[self.r.steps, self.r.perception_dim])
    }
    /// Executed commands (steps, 2).
    #[getter]
    fn motors<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
        readonly(py, self.r.motors.iter().flatten().copied().collect(), &[self.r.steps, 2])
    }
    /// The navigator's belief over its destinations after each step (steps, G);
    /// None for controllers without one (docs/memories.md).
    #[getter]
    fn beliefs<'py>(&self, py: Python<'py>) -> Result<Option<Bound<'py, PyAny>>> {
        if self.r.beliefs.is_empty() {
            return Ok(None);
        }
        let g = self.r.beliefs[0].len();
        readonly(py, self.r.beliefs.iter().flatten().copied().collect(), &[self.r.beliefs.len(), g]).map(Some)
    }
    /// Where the graph navigator believed it was at each step, (steps, 3) (x, y,
    /// heading; NaN where it was not confident); None for the other controllers.
    #[getter]
    fn estimates<'py>(&self, py: Python<'py>) -> Result<Option<Bound<'py, PyAny>>> {
        if self.r.localised.is_empty() {
            return Ok(None);
        }
        let v = self.r.localised.iter().flat_map(|l| l.estimate.unwrap_or([f64::NAN; 3])).collect();
        readonly(py, v, &[self.r.localised.len(), 3]).map(Some)
    }
    /// The graph navigator's plan at each step: one (K, 2) array of the points it
    /// aims along (K = 0: lost); None for the other controllers.
    #[getter]
    fn plans<'py>(&self, py: Python<'py>) -> Result<Option<Vec<Bound<'py, PyAny>>>> {
        if self.r.localised.is_empty() {
            return Ok(None);
        }
        let plan =
            |l: &psdm_sim::Localised| readonly(py, l.plan.iter().flatten().copied().collect(), &[l.plan.len(), 2]);
        self.r.localised.iter().map(plan).collect::<Result<_>>().map(Some)
    }
    /// The behaviour in control per step: 0 navigation, 1 avoidance, 2 recovery.
    #[getter]
    fn behaviours<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
        readonly(py, self.r.behaviours.iter().map(|b| *b as u8).collect(), &[self.r.steps])
    }
    /// Steps taken.
    #[getter]
    fn steps(&self) -> usize {
        self.r.steps
    }
    /// Simulated seconds taken.
    #[getter]
    fn time_secs(&self) -> f64 {
        self.r.time_secs
    }
    /// Length of the path driven, m.
    #[getter]
    fn path_length_m(&self) -> f64 {
        self.r.path_length_m
    }
    /// Steps that ended blocked by a wall or an obstacle.
    #[getter]
    fn collisions(&self) -> usize {
        self.r.collisions
    }
    /// Steps in which the obstacle-avoidance layer was in charge.
    #[getter]
    fn avoidance_steps(&self) -> usize {
        self.r.avoidance_steps
    }
    /// Steps in which the collision-recovery layer was in charge.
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
    fn metrics<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("outcome", self.outcome())?;
        d.set_item("reached", self.reached())?;
        d.set_item("goal", &self.r.goal)?;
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
/// or (x, y, radius); `other_goals`: regions that end the trial as a wrong goal when
/// the robot comes into one; `seed`: sensor and actuator noise (None: noise-free).
#[pyfunction]
#[pyo3(signature = (arena, controller, start, *, goal=None, other_goals=None, seed=None, max_steps=None))]
#[allow(clippy::too_many_arguments)] // one per Python argument
pub fn run_trial(
    py: Python<'_>,
    arena: &PyArena,
    controller: &Bound<'_, PyAny>,
    start: &Bound<'_, PyAny>,
    goal: Option<&Bound<'_, PyAny>>,
    other_goals: Option<&Bound<'_, PyAny>>,
    seed: Option<i128>,
    max_steps: Option<i128>,
) -> Result<PyTrialResult> {
    let seed = seed.map(|s| convert::seed(s, "seed")).transpose()?;
    let max_steps = natural_opt(max_steps, "max_steps")?;
    let starts = vec![pose_arg(start, "start")?];
    let ends = Ends { goal, other_goals, max_steps, kidnaps: vec![None] };
    let mut out = trials(py, arena, controller, starts, vec![seed], ends)?;
    Ok(out.remove(0))
}

/// Runs a batch of trials from `starts` (N, 3): natively and in parallel for a Teacher,
/// a Navigator or a memory; one by one for a Python callable. `seeds`: None
/// (noise-free), an int s (trial i gets s + i) or N ints. `kidnaps` (N, 4): trial
/// i is carried to (x, y, heading) = row[1..4] before step row[0] (a step < 1: never).
#[pyfunction]
#[pyo3(signature = (arena, controller, starts, *, goal=None, other_goals=None, seeds=None, max_steps=None, kidnaps=None))]
#[allow(clippy::too_many_arguments)] // one per Python argument
pub fn run_trials(
    py: Python<'_>,
    arena: &PyArena,
    controller: &Bound<'_, PyAny>,
    starts: &Bound<'_, PyAny>,
    goal: Option<&Bound<'_, PyAny>>,
    other_goals: Option<&Bound<'_, PyAny>>,
    seeds: Option<&Bound<'_, PyAny>>,
    max_steps: Option<i128>,
    kidnaps: Option<&Bound<'_, PyAny>>,
) -> Result<Vec<PyTrialResult>> {
    let max_steps = natural_opt(max_steps, "max_steps")?;
    let (flat, n) = floats(starts, "starts", 2, &[3])?;
    let kidnaps = match kidnaps {
        None => vec![None; n],
        Some(k) => {
            let (rows, m) = floats(k, "kidnaps", 2, &[4])?;
            if m != n {
                let e = format!("kidnaps: expected {n} rows (one per start), got {m}");
                return Err(crate::errors::DimensionError::new_err(e).into());
            }
            rows.chunks(4).map(|r| kidnap_of([r[0], r[1], r[2], r[3]])).collect::<psdm_sim::Result<Vec<_>>>()?
        }
    };
    let poses: Vec<psdm_sim::Pose> = flat.chunks(3).map(|c| psdm_sim::Pose::new(c[0], c[1], c[2])).collect();
    let seeds = match seeds {
        None => TrialSeeds::None,
        Some(s) => match s.extract::<i128>() {
            Ok(base) => TrialSeeds::From(convert::seed(base, "seeds")?),
            Err(_) => TrialSeeds::Each(
                s.extract::<Vec<i128>>()?.into_iter().map(|x| convert::seed(x, "seeds")).collect::<Result<_>>()?,
            ),
        },
    };
    let seed_list = seeds.expand(n)?;
    trials(py, arena, controller, poses, seed_list, Ends { goal, other_goals, max_steps, kidnaps })
}

/// What ends every trial of a batch, as the Python arguments give it.
struct Ends<'a, 'py> {
    goal: Option<&'a Bound<'py, PyAny>>,
    other_goals: Option<&'a Bound<'py, PyAny>>,
    max_steps: Option<usize>,
    /// Per trial, the kidnapping (step, pose), if any.
    kidnaps: Vec<Option<(usize, psdm_sim::Pose)>>,
}

fn trials(
    py: Python<'_>,
    arena: &PyArena,
    controller: &Bound<'_, PyAny>,
    starts: Vec<psdm_sim::Pose>,
    seeds: Vec<Option<u64>>,
    ends: Ends<'_, '_>,
) -> Result<Vec<PyTrialResult>> {
    let a: Arc<Arena> = arena.0.clone();
    let max_steps = ends.max_steps;
    let (goal_name, region, others) = goals(&a, ends.goal, ends.other_goals)?;
    let specs: Vec<TrialSpec> = starts
        .iter()
        .zip(&seeds)
        .zip(&ends.kidnaps)
        .map(|((s, seed), kidnap)| TrialSpec {
            start: *s,
            goal: region,
            goal_name: goal_name.clone(),
            other_goals: others.clone(),
            seed: *seed,
            max_steps,
            kidnap: *kidnap,
        })
        .collect();
    let results = match controller_arg(controller, &a)? {
        Ctl::Native(c) => crate::threads::detach_long(py, || psdm_sim::run_trials(&a, &c, &specs))?,
        Ctl::Callable(f) => {
            let mut c = Callable { f, error: None };
            let mut out = Vec::with_capacity(specs.len());
            for s in &specs {
                match psdm_sim::run_trial(&a, &mut c, s) {
                    Ok(r) => out.push(r),
                    Err(e) => return Err(c.error.take().map_or(Error::Sim(e), Error::Py)),
                }
                if let Some(e) = c.error.take() {
                    return Err(e.into());
                }
            }
            out
        }
    };
    Ok(results.into_iter().zip(seeds).map(|(r, seed)| PyTrialResult { r, seed }).collect())
}
