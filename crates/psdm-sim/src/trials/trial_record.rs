//! What a trial is and what it leaves: the spec it runs from, how it ended and its
//! record. A leaf that [`crate::trials::episode`] (the stepping) and [`crate::trials::trial`] (the
//! loops over it) share.

use crate::control::behaviour::Behaviour;
use crate::world::arena::{Arena, Region};
use crate::world::pose::Pose;

/// How a trial ended.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// Inside the goal region.
    Success,
    /// Inside another goal's region (named) first.
    WrongGoal(String),
    Timeout,
    Collisions,
    Stuck,
}

impl Outcome {
    pub fn name(&self) -> &'static str {
        match self {
            Outcome::Success => "success",
            Outcome::WrongGoal(_) => "wrong_goal",
            Outcome::Timeout => "timeout",
            Outcome::Collisions => "collisions",
            Outcome::Stuck => "stuck",
        }
    }

    /// The goal the robot ended in: `goal` (the trial's goal's name) on a success,
    /// the other goal's name on a wrong goal, None otherwise.
    pub fn reached(&self, goal: &str) -> Option<String> {
        match self {
            Outcome::Success => Some(goal.to_string()),
            Outcome::WrongGoal(n) => Some(n.clone()),
            _ => None,
        }
    }
}

impl TrialResult {
    /// The goal the robot ended in: the trial's goal's name on a success, the
    /// other goal's on a wrong goal, None otherwise.
    pub fn reached(&self) -> Option<String> {
        self.outcome.reached(&self.goal)
    }
}

/// The noise seeds of a batch of trials: none (noise-free), one base seed
/// (trial i gets base + i), or one per trial.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum TrialSeeds {
    None,
    From(u64),
    Each(Vec<u64>),
}

impl TrialSeeds {
    /// One seed (or None) per trial of `n`; an error if a base seed's last trial
    /// would pass u64::MAX or the list is not one per trial.
    pub fn expand(&self, n: usize) -> crate::error::Result<Vec<Option<u64>>> {
        match self {
            TrialSeeds::None => Ok(vec![None; n]),
            TrialSeeds::From(base) => {
                base.checked_add(n.saturating_sub(1) as u64).ok_or_else(|| {
                    crate::error::SimError::argument(
                        "seeds",
                        format!("{base}: the last trial's seed, seeds + {} - 1, passes 2^64 - 1", n),
                    )
                })?;
                Ok((0..n as u64).map(|i| Some(base + i)).collect())
            }
            TrialSeeds::Each(v) if v.len() == n => Ok(v.iter().copied().map(Some).collect()),
            TrialSeeds::Each(v) => Err(crate::error::SimError::argument(
                "seeds",
                format!("expected {n} seeds (one per start), got {}", v.len()),
            )),
        }
    }
}

/// A kidnapping from a row (step, x, y, heading): before step `step` (>= 1, whole)
/// the robot is carried to the pose; a step below 1 is no kidnapping.
pub fn kidnap_of(row: [f64; 4]) -> crate::error::Result<Option<(usize, Pose)>> {
    let [step, x, y, heading] = row;
    if step < 1.0 {
        return Ok(None);
    }
    if step > u32::MAX as f64 || step.fract() != 0.0 {
        return Err(crate::error::SimError::argument("kidnaps", format!("step {step} is not a whole number of steps")));
    }
    Ok(Some((step as usize, Pose::new(x, y, heading))))
}

/// The kidnappings of `n` trials from `rows` (one row of four per trial, row-major,
/// as [`kidnap_of`] reads each).
pub fn kidnaps_of(rows: &[f64], n: usize) -> crate::error::Result<Vec<Option<(usize, Pose)>>> {
    if rows.len() != 4 * n {
        let got = format!("{} rows", rows.len() / 4);
        return Err(psdm_core::CoreError::dimension("kidnaps", format!("{n} rows (one per start)"), got).into());
    }
    rows.chunks(4).map(|r| kidnap_of([r[0], r[1], r[2], r[3]])).collect()
}

/// One trial to run.
#[derive(Clone, Debug)]
pub struct TrialSpec {
    pub start: Pose,
    pub goal: Region,
    /// The goal's name, as results report it: "home", a route's name, or a
    /// region's label "(x, y)".
    pub goal_name: String,
    /// Other goal regions, by name: entering one ends the trial as a wrong goal.
    pub other_goals: Vec<(String, Region)>,
    /// Noise seed; `None` runs noise-free.
    pub seed: Option<u64>,
    pub max_steps: Option<usize>,
    /// Kidnapping: before step k, the robot is carried to this pose, and its
    /// odometry does not see it (the `kidnapped` start set).
    pub kidnap: Option<(usize, Pose)>,
}

/// A goal as a caller gives it: "home" or a route's name, or a region of its own.
#[derive(Clone, Debug)]
pub enum GoalArg {
    Named(String),
    Region(Region),
}

impl GoalArg {
    /// The goal's name and region in `arena` (a region's name is its label);
    /// an error naming the argument `what`.
    pub fn resolve(&self, arena: &Arena, what: &str) -> crate::error::Result<(String, Region)> {
        match self {
            GoalArg::Named(name) => {
                let r = arena.goal_region(name).map_err(|e| crate::SimError::argument(what, e.to_string()))?;
                Ok((name.clone(), r))
            }
            GoalArg::Region(r) => Ok((r.label(), *r)),
        }
    }
}

impl TrialSpec {
    /// A noise-free trial from the origin toward `goal` (None: the arena's
    /// default goal, home), ended also by entering one of `others`.
    pub fn toward(
        arena: &Arena,
        goal: Option<&GoalArg>,
        others: &[GoalArg],
        max_steps: Option<usize>,
    ) -> crate::error::Result<TrialSpec> {
        let (goal_name, goal) = match goal {
            Some(g) => g.resolve(arena, "goal")?,
            None => arena.named_goal(None)?,
        };
        let other_goals =
            others.iter().map(|o| o.resolve(arena, "other_goals")).collect::<crate::error::Result<_>>()?;
        let start = Pose::new(0.0, 0.0, 0.0);
        Ok(TrialSpec { start, goal, goal_name, other_goals, seed: None, max_steps, kidnap: None })
    }
}

/// Everything a trial recorded, per step, and its metrics.
#[derive(Clone, Debug)]
pub struct TrialResult {
    /// Poses before each step and the final pose: steps + 1 rows.
    pub poses: Vec<[f64; 3]>,
    /// The perception read before each step, row-major: `perception_dim` values
    /// per step.
    pub perceptions: Vec<f64>,
    pub perception_dim: usize,
    /// The executed commands (after the layers, before actuator noise).
    pub motors: Vec<[f64; 2]>,
    pub behaviours: Vec<Behaviour>,
    /// The controller's belief over destinations after each step (empty for
    /// controllers without one).
    pub beliefs: Vec<Vec<f64>>,
    /// The goal's name (the spec's).
    pub goal: String,
    /// Where the controller believed it was and what it planned after each step
    /// (empty for controllers that do not localise themselves).
    pub localised: Vec<crate::control::controller::Localised>,
    pub outcome: Outcome,
    pub steps: usize,
    pub time_secs: f64,
    pub path_length_m: f64,
    pub collisions: usize,
    pub avoidance_steps: usize,
    pub recovery_steps: usize,
    pub final_distance_m: f64,
}
