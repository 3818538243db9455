//! The handle behind psdm.Teacher, a Python callable as a controller, and the
//! batch of trials psdm.run_trials runs (psdm.TrialResult is a Python class of
//! the arrays returned here).

use std::sync::Arc;

use psdm_sim::{
    Arena, Controller, Driver, GoalArg, Navigator, Observation, PurePursuit, TrialResult, TrialSeeds, TrialSpec,
    kidnaps_of,
};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::convert::{self, Obj, floats, natural_opt, owned, readonly, table};
use crate::errors::{NonFiniteError, ParameterError, Result};
use crate::lookup::PyNearest;
use crate::memories::PySdm;
use crate::navigator::{PyNavigator, memory_of};
use crate::sim_arena::PyArena;

#[pyclass(name = "Teacher", module = "psdm._psdm", frozen)]
pub struct PyTeacher(PurePursuit);

#[pymethods]
impl PyTeacher {
    #[new]
    fn new(arena: &PyArena, route: &str) -> Result<Self> {
        Ok(PyTeacher(PurePursuit::for_arena(&arena.0, arena.0.route(route)?)))
    }
}

/// A Python callable `f(perception, pose) -> (speed, steering)`, with an optional
/// `reset()` method; called with the GIL held. The first error it raised is kept.
struct Callable<'py> {
    f: Obj<'py>,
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
            let (v, _) = floats(&self.f.call1((p, pose))?, "controller output", 1, &[2])?;
            if v.iter().any(|x| !x.is_finite()) {
                return Err(NonFiniteError::new_err(format!("controller output {v:?} must be finite")));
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

/// A handle as the trial's controller: natively for the teacher, a navigator or
/// a bare memory (which reads the arena's perception as it is); None for a callable.
fn native_controller(obj: &Obj<'_>, arena: &Arena) -> Result<Option<Driver>> {
    if let Ok(t) = obj.cast::<PyTeacher>() {
        return Ok(Some(Driver::Teacher(t.get().0.clone())));
    }
    if let Ok(n) = obj.cast::<PyNavigator>() {
        return Ok(Some(Driver::Navigator(Box::new(n.get().lock().clone()))));
    }
    if obj.cast::<PySdm>().is_ok() || obj.cast::<PyNearest>().is_ok() {
        let nav = Navigator::bare(memory_of(obj)?, arena)?;
        return Ok(Some(Driver::Navigator(Box::new(nav))));
    }
    if obj.is_callable() {
        return Ok(None);
    }
    Err(ParameterError::new_err(
        "controller: expected a Teacher, a Navigator, a SelfOrganizingSDM/PredictiveSDM or a callable f(perception, pose) -> (speed, steering)",
    ).into())
}

/// A goal from "home", a route name, or (x, y, radius).
fn goal_arg(obj: &Obj<'_>, what: &str) -> Result<GoalArg> {
    match obj.cast::<PyString>() {
        Ok(s) => Ok(GoalArg::Named(s.to_str()?.into())),
        Err(_) => Ok(GoalArg::Region(convert::region(obj, what)?)),
    }
}

/// The spec of a trial toward `goal` (default: the arena's), ended also by `others`.
pub(crate) fn spec(
    arena: &Arena,
    goal: Option<&Obj<'_>>,
    others: Option<Vec<Obj<'_>>>,
    max_steps: Option<i128>,
) -> Result<TrialSpec> {
    let goal = goal.map(|g| goal_arg(g, "goal")).transpose()?;
    let others: Vec<GoalArg> = others.iter().flatten().map(|o| goal_arg(o, "other_goals")).collect::<Result<_>>()?;
    Ok(TrialSpec::toward(arena, goal.as_ref(), &others, natural_opt(max_steps, "max_steps")?)?)
}

/// One trial's record as a dict of arrays and metrics; a graph navigator's plans
/// are one (P, 2) array of points and the (steps + 1,) offsets where each step's begins.
pub fn trial_dict<'py>(py: Python<'py>, r: TrialResult, seed: Option<u64>) -> Result<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("outcome", r.outcome.name())?;
    d.set_item("reached", r.reached())?;
    d.set_item("goal", &r.goal)?;
    d.set_item("seed", seed)?;
    d.set_item("steps", r.steps)?;
    d.set_item("time_secs", r.time_secs)?;
    d.set_item("path_length_m", r.path_length_m)?;
    d.set_item("collisions", r.collisions)?;
    d.set_item("avoidance_steps", r.avoidance_steps)?;
    d.set_item("recovery_steps", r.recovery_steps)?;
    d.set_item("final_distance_m", r.final_distance_m)?;
    d.set_item("poses", table(py, &r.poses)?)?;
    d.set_item("perceptions", readonly(py, r.perceptions, &[r.steps, r.perception_dim])?)?;
    d.set_item("motors", table(py, &r.motors)?)?;
    d.set_item("behaviours", readonly(py, r.behaviours.iter().map(|b| *b as u8).collect(), &[r.steps])?)?;
    if let Some(g) = r.beliefs.first().map(Vec::len) {
        d.set_item("beliefs", readonly(py, r.beliefs.concat(), &[r.beliefs.len(), g])?)?;
    }
    if !r.localised.is_empty() {
        let est: Vec<[f64; 3]> = r.localised.iter().map(|l| l.estimate.unwrap_or([f64::NAN; 3])).collect();
        d.set_item("estimates", table(py, &est)?)?;
        let points: Vec<[f64; 2]> = r.localised.iter().flat_map(|l| l.plan.iter().copied()).collect();
        let offsets = std::iter::once(0).chain(r.localised.iter().scan(0, |n, l| {
            *n += l.plan.len() as i64;
            Some(*n)
        }));
        d.set_item("plan_points", table(py, &points)?)?;
        d.set_item("plan_offsets", readonly(py, offsets.collect(), &[r.localised.len() + 1])?)?;
    }
    Ok(d)
}

/// One trial from `start`; `seed`: its noise (None: noise-free).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub fn run_trial<'py>(
    py: Python<'py>,
    arena: &PyArena,
    controller: &Obj<'py>,
    start: &Obj<'py>,
    goal: Option<&Obj<'py>>,
    other_goals: Option<Vec<Obj<'py>>>,
    seed: Option<i128>,
    max_steps: Option<i128>,
) -> Result<Bound<'py, PyDict>> {
    let spec = spec(&arena.0, goal, other_goals, max_steps)?;
    let spec = TrialSpec { start: convert::pose(start, "start")?, seed: convert::seed_opt(seed, "seed")?, ..spec };
    Ok(run(py, arena, controller, vec![spec])?.remove(0))
}

/// Trials from `starts` (N, 3); `seeds`: None, an int s (trial i gets s + i) or N
/// ints; `kidnaps` (N, 4): trial i is carried to row[1..4] before step row[0].
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub fn run_trials<'py>(
    py: Python<'py>,
    arena: &PyArena,
    controller: &Obj<'py>,
    starts: &Obj<'py>,
    goal: Option<&Obj<'py>>,
    other_goals: Option<Vec<Obj<'py>>>,
    seeds: Option<&Obj<'py>>,
    max_steps: Option<i128>,
    kidnaps: Option<&Obj<'py>>,
) -> Result<Vec<Bound<'py, PyDict>>> {
    let base = spec(&arena.0, goal, other_goals, max_steps)?;
    let (flat, n) = floats(starts, "starts", 2, &[3])?;
    let kidnaps = match kidnaps {
        None => vec![None; n],
        Some(k) => kidnaps_of(&floats(k, "kidnaps", 2, &[4])?.0, n)?,
    };
    let seed = |x: i128| convert::seed(x, "seeds");
    let seeds = match seeds {
        None => TrialSeeds::None,
        Some(s) => match s.extract::<i128>() {
            Ok(b) => TrialSeeds::From(seed(b)?),
            Err(_) => TrialSeeds::Each(s.extract::<Vec<i128>>()?.into_iter().map(seed).collect::<Result<_>>()?),
        },
    };
    let specs = (flat.chunks(3).zip(seeds.expand(n)?).zip(kidnaps)).map(|((s, seed), kidnap)| TrialSpec {
        start: psdm_sim::Pose::new(s[0], s[1], s[2]),
        seed,
        kidnap,
        ..base.clone()
    });
    run(py, arena, controller, specs.collect())
}

fn run<'py>(
    py: Python<'py>,
    arena: &PyArena,
    controller: &Obj<'py>,
    specs: Vec<TrialSpec>,
) -> Result<Vec<Bound<'py, PyDict>>> {
    let a: Arc<Arena> = arena.0.clone();
    let results = match native_controller(controller, &a)? {
        Some(c) => crate::threads::detach_long(py, || psdm_sim::run_trials(&a, &c, &specs))?,
        None => {
            let mut c = Callable { f: controller.clone(), error: None };
            let mut out = Vec::with_capacity(specs.len());
            for s in &specs {
                let r = psdm_sim::run_trial(&a, &mut c, s);
                match (r, c.error.take()) {
                    (_, Some(e)) => return Err(e.into()),
                    (Err(e), None) => return Err(e.into()),
                    (Ok(r), None) => out.push(r),
                }
            }
            out
        }
    };
    results.into_iter().zip(&specs).map(|(r, s)| trial_dict(py, r, s.seed)).collect()
}
