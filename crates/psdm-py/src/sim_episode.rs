//! The handle behind psdm.Episode (documented there): psdm-sim's `Episode`, the
//! stepping `run_trial` loops over, one step at a time.

use std::sync::Arc;

use psdm_sim::{Arena, Episode, Outcome, TrialSpec};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{Obj, pose, seed_opt};
use crate::errors::{DimensionError, Result};
use crate::sim_arena::{PyArena, readings};
use crate::sim_trial::{spec, trial_dict};

#[pyclass(name = "Episode", module = "psdm._psdm")]
pub struct PyEpisode {
    arena: Arc<Arena>,
    ep: Episode,
    seed: Option<u64>,
}

#[pymethods]
impl PyEpisode {
    #[new]
    fn new(
        arena: &PyArena,
        start: &Obj<'_>,
        goal: Option<&Obj<'_>>,
        other_goals: Option<Vec<Obj<'_>>>,
        seed: Option<i128>,
        max_steps: Option<i128>,
    ) -> Result<Self> {
        let s = spec(&arena.0, goal, other_goals, max_steps)?;
        let s = TrialSpec { start: pose(start, "start")?, seed: seed_opt(seed, "seed")?, ..s };
        Ok(PyEpisode { arena: arena.0.clone(), ep: Episode::start(&arena.0, &s)?, seed: s.seed })
    }

    fn sense<'py>(&mut self, py: Python<'py>) -> Result<Bound<'py, PyDict>> {
        let (r, p) = self.ep.sense(&self.arena);
        readings(py, r, p)
    }

    fn act(&mut self, action: &Obj<'_>, reflexes: bool) -> Result<(&'static str, (f64, f64), bool)> {
        let a: Vec<f64> = action.extract()?;
        if a.len() != 2 {
            let e = format!("action: expected 2 values (speed m/s, steering rad), got {}", a.len());
            return Err(DimensionError::new_err(e).into());
        }
        let r = self.ep.act(&self.arena, [a[0], a[1]], reflexes)?;
        Ok((r.behaviour.name(), (r.command[0], r.command[1]), r.collision))
    }

    /// pose, steps, done, outcome and reached.
    fn state<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyDict>> {
        let (p, d) = (self.ep.pose(), PyDict::new(py));
        d.set_item("pose", (p.x, p.y, p.heading_rad))?;
        d.set_item("steps", self.ep.steps())?;
        d.set_item("done", self.ep.done())?;
        d.set_item("outcome", self.ep.outcome().map(Outcome::name))?;
        d.set_item("reached", self.ep.outcome().and_then(|o| o.reached(self.ep.goal_name())))?;
        Ok(d)
    }

    fn result<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyDict>> {
        trial_dict(py, self.ep.clone().finish(&self.arena), self.seed)
    }
}
