//! `Episode`: a trial one step at a time, for environments driven from Python
//! (`psdm.gym`). The stepping is psdm-sim's `Episode`, the one `run_trial` loops over.

use std::sync::Arc;

use psdm_sim::{Arena, Episode, Outcome, TrialSpec};
use pyo3::prelude::*;

use crate::convert::{self, natural_opt};
use crate::errors::{DimensionError, Result};
use crate::sim_arena::{PyArena, PyReadings, pose_arg};
use crate::sim_trial::{PyTrialResult, goals};

/// A trial driven one step at a time: `sense()` reads the sensors at the current
/// pose (drawing their noise), `act((speed, steering), reflexes=True)` takes a step.
/// Driven by a controller's commands it is the trial `run_trial` runs with the same
/// seed, step for step. The arguments are `run_trial`'s.
#[pyclass(name = "Episode", module = "psdm._psdm")]
pub struct PyEpisode {
    arena: Arc<Arena>,
    ep: Episode,
    seed: Option<u64>,
}

#[pymethods]
impl PyEpisode {
    #[new]
    #[pyo3(signature = (arena, start, *, goal=None, other_goals=None, seed=None, max_steps=None))]
    #[allow(clippy::too_many_arguments)] // one per Python argument
    fn new(
        arena: &PyArena,
        start: &Bound<'_, PyAny>,
        goal: Option<&Bound<'_, PyAny>>,
        other_goals: Option<&Bound<'_, PyAny>>,
        seed: Option<i128>,
        max_steps: Option<i128>,
    ) -> Result<Self> {
        let seed = seed.map(|s| convert::seed(s, "seed")).transpose()?;
        let max_steps = natural_opt(max_steps, "max_steps")?;
        let start = pose_arg(start, "start")?;
        let a = arena.0.clone();
        let (goal_name, region, others) = goals(&a, goal, other_goals)?;
        let spec = TrialSpec { start, goal: region, goal_name, other_goals: others, seed, max_steps, kidnap: None };
        let ep = Episode::start(&a, &spec)?;
        Ok(PyEpisode { arena: a, ep, seed })
    }

    /// Reads the sensors at the current pose; the readings the next `act` decides on.
    fn sense(&mut self) -> PyReadings {
        let (r, p) = self.ep.sense(&self.arena);
        PyReadings { r: r.clone(), perception: p.to_vec() }
    }

    /// One step with the navigation command (speed m/s, steering rad), clamped to the
    /// robot's limits; with `reflexes` the collision recovery and obstacle avoidance
    /// layers may inhibit it. Returns (behaviour, executed command, collision began).
    #[pyo3(signature = (action, *, reflexes=true))]
    fn act(&mut self, action: &Bound<'_, PyAny>, reflexes: bool) -> Result<(&'static str, (f64, f64), bool)> {
        let a: Vec<f64> = action.extract()?;
        if a.len() != 2 {
            return Err(DimensionError::new_err(format!(
                "action: expected 2 values (speed m/s, steering rad), got {}",
                a.len()
            ))
            .into());
        }
        let r = self.ep.act(&self.arena, [a[0], a[1]], reflexes)?;
        Ok((r.behaviour.name(), (r.command[0], r.command[1]), r.collision))
    }

    /// The pose now (x, y, heading).
    #[getter]
    fn pose(&self) -> (f64, f64, f64) {
        let p = self.ep.pose();
        (p.x, p.y, p.heading_rad)
    }
    /// Steps taken.
    #[getter]
    fn steps(&self) -> usize {
        self.ep.steps()
    }
    /// Whether the trial has ended (an outcome, or max_steps taken).
    #[getter]
    fn done(&self) -> bool {
        self.ep.done()
    }
    /// "success", "wrong_goal", "collisions" or "stuck" once the trial ended so, else None
    /// (also at max_steps: that ends a trial as a timeout only in `result()`).
    #[getter]
    fn outcome(&self) -> Option<&'static str> {
        self.ep.outcome().map(Outcome::name)
    }
    /// The goal the robot is in, once it reached one: the trial's goal or another's name.
    #[getter]
    fn reached(&self) -> Option<String> {
        self.ep.outcome()?.reached(self.ep.goal_name())
    }
    /// The trial so far as a TrialResult (a timeout if it has not ended otherwise).
    fn result(&self) -> PyTrialResult {
        PyTrialResult { r: self.ep.clone().finish(&self.arena), seed: self.seed }
    }
}
