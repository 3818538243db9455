//! The controllers a batch of trials runs natively, in parallel and without
//! Python: the teacher and the navigator, as one `Clone` type.

use crate::control::controller::{Controller, Localised, Observation};
use crate::control::teacher::PurePursuit;
use crate::error::Result;
use crate::navigator::Navigator;
use crate::world::arena::Region;

/// A controller that `run_trials` copies per trial.
#[derive(Clone, Debug)]
pub enum Driver {
    Teacher(PurePursuit),
    Navigator(Box<Navigator>),
}

impl Controller for Driver {
    fn reset(&mut self) {
        match self {
            Driver::Teacher(t) => Controller::reset(t),
            Driver::Navigator(n) => Controller::reset(n.as_mut()),
        }
    }
    fn command(&mut self, obs: &Observation) -> Result<[f64; 2]> {
        match self {
            Driver::Teacher(t) => Controller::command(t, obs),
            Driver::Navigator(n) => n.command(obs),
        }
    }
    fn set_goal(&mut self, goal: &Region) -> Result<()> {
        match self {
            Driver::Teacher(_) => Ok(()),
            Driver::Navigator(n) => n.set_goal(goal),
        }
    }
    fn belief(&self) -> Option<Vec<f64>> {
        match self {
            Driver::Teacher(_) => None,
            Driver::Navigator(n) => Controller::belief(n.as_ref()),
        }
    }
    fn localised(&self) -> Option<Localised> {
        match self {
            Driver::Teacher(_) => None,
            Driver::Navigator(n) => Controller::localised(n.as_ref()),
        }
    }
    fn layout(&self) -> Option<&crate::world::body::Layout> {
        match self {
            Driver::Teacher(_) => None,
            Driver::Navigator(n) => Controller::layout(n.as_ref()),
        }
    }
}
