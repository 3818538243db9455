//! Controllers: what drives the navigation layer. The teacher here; the memory
//! behind its scalers in `navigator`.

use crate::control::teacher::PurePursuit;
use crate::error::{Result, SimError};
use crate::world::arena::{Arena, Region};
use crate::world::body::Layout;
use crate::world::pose::Pose;
use crate::world::sensors::Readings;

/// What a controller sees at a step.
pub struct Observation<'a> {
    pub step: usize,
    pub pose: &'a Pose,
    pub readings: &'a Readings,
    pub perception: &'a [f64],
    /// What the wheel odometry measured of the last step (forward m, leftward m,
    /// turn rad): the robot's own motion, which a controller may integrate. The
    /// pose is the truth, for the teacher; a learned controller never reads it.
    pub odometry: [f64; 3],
}

/// Where a controller that localises itself believes the robot is after a step,
/// and the path it plans from there (the graph navigator's, docs/memories.md).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Localised {
    /// The estimated pose (x, y, heading); None while the estimate is not confident.
    pub estimate: Option<[f64; 3]>,
    /// The points the plan aims along (x, y), nearest first; empty: no plan (lost).
    pub plan: Vec<[f64; 2]>,
}

/// A navigation controller. It is consulted at every step, also when a reflex layer
/// inhibits it, so that a memory's perception history stays continuous in time.
pub trait Controller {
    /// A new trial.
    fn reset(&mut self);
    /// The trial's goal, told after `reset`. Controllers that are not told the goal
    /// ignore it (the default).
    fn set_goal(&mut self, _goal: &Region) -> Result<()> {
        Ok(())
    }
    /// (speed m/s, steering rad).
    fn command(&mut self, obs: &Observation) -> Result<[f64; 2]>;
    /// What the controller believes about where it is heading after the last
    /// command, one probability per destination; None for controllers without one.
    fn belief(&self) -> Option<Vec<f64>> {
        None
    }
    /// Where it believes it is and what it plans after the last command; None for
    /// controllers that do not localise themselves.
    fn localised(&self) -> Option<Localised> {
        None
    }
    /// The perception layout the controller was trained on; None for controllers
    /// that read any body's perception (the teacher, a callable).
    fn layout(&self) -> Option<&Layout> {
        None
    }
}

/// An error unless `controller` reads the perception of `arena`'s body.
pub fn check_body(arena: &Arena, controller: &dyn Controller) -> Result<()> {
    match controller.layout() {
        Some(l) if *l != arena.body.layout => Err(SimError::argument(
            "controller",
            format!(
                "it was trained on perceptions {} but the arena's robot ({}) perceives {}",
                l.describe(),
                arena.name,
                arena.body.layout.describe()
            ),
        )),
        _ => Ok(()),
    }
}

impl Controller for PurePursuit {
    fn reset(&mut self) {
        PurePursuit::reset(self)
    }
    fn command(&mut self, obs: &Observation) -> Result<[f64; 2]> {
        Ok(PurePursuit::command(self, obs.pose))
    }
}
