//! What a trial is and what it leaves: the spec it runs from, how it ended and its
//! record. A leaf that [`crate::episode`] (the stepping) and [`crate::trial`] (the
//! loops over it) share.

use crate::arena::Region;
use crate::behaviour::Behaviour;
use crate::body::PERCEPTION_DIM;
use crate::pose::Pose;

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
}

/// One trial to run.
#[derive(Clone, Debug)]
pub struct TrialSpec {
    pub start: Pose,
    pub goal: Region,
    /// Other goal regions, by name: entering one ends the trial as a wrong goal.
    pub other_goals: Vec<(String, Region)>,
    /// Noise seed; `None` runs noise-free.
    pub seed: Option<u64>,
    pub max_steps: Option<usize>,
    /// Kidnapping: before step k, the robot is carried to this pose, and its
    /// odometry does not see it (the `kidnapped` start set).
    pub kidnap: Option<(usize, Pose)>,
}

/// Everything a trial recorded, per step, and its metrics.
#[derive(Clone, Debug)]
pub struct TrialResult {
    /// Poses before each step and the final pose: steps + 1 rows.
    pub poses: Vec<[f64; 3]>,
    pub perceptions: Vec<[f64; PERCEPTION_DIM]>,
    /// The executed commands (after the layers, before actuator noise).
    pub motors: Vec<[f64; 2]>,
    pub behaviours: Vec<Behaviour>,
    /// The controller's belief over destinations after each step (empty for
    /// controllers without one).
    pub beliefs: Vec<Vec<f64>>,
    pub outcome: Outcome,
    pub steps: usize,
    pub time_secs: f64,
    pub path_length_m: f64,
    pub collisions: usize,
    pub avoidance_steps: usize,
    pub recovery_steps: usize,
    pub final_distance_m: f64,
}
