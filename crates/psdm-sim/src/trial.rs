//! Trials: from a start pose, a controller drives under the reflex layers until the
//! goal, another goal, too many collisions, the time limit, or being stuck.

use psdm_core::rng::Rng;
use rayon::prelude::*;

use crate::arena::{Arena, Region, dist};
use crate::behaviour::{Behaviour, Layers};
use crate::body::PERCEPTION_DIM;
use crate::controller::{Controller, Observation};
use crate::error::{Result, SimError};
use crate::pose::Pose;
use crate::robot::{advance, collides};
use crate::sensors::sense;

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

/// Runs one trial. The controller is reset first.
pub fn run_trial(arena: &Arena, controller: &mut dyn Controller, spec: &TrialSpec) -> Result<TrialResult> {
    if !arena.world.inside_walls(spec.start.x, spec.start.y) || collides(arena, &spec.start) {
        return Err(SimError::argument(
            "start",
            format!(
                "pose ({}, {}, {}) puts the robot inside a wall or an obstacle",
                spec.start.x, spec.start.y, spec.start.heading_rad
            ),
        ));
    }
    let r = &arena.robot;
    let tc = &arena.trial;
    let max_steps = spec.max_steps.unwrap_or(tc.max_steps);
    let mut rng = spec.seed.map(|s| Rng::with_stream(s, 13));
    let mut layers = Layers::new();
    controller.reset();
    controller.set_goal(&spec.goal)?;
    let mut pose = spec.start;
    let mut res = TrialResult {
        poses: vec![[pose.x, pose.y, pose.heading_rad]],
        perceptions: Vec::with_capacity(max_steps.min(1 << 16)),
        motors: Vec::with_capacity(max_steps.min(1 << 16)),
        behaviours: Vec::with_capacity(max_steps.min(1 << 16)),
        beliefs: Vec::new(),
        outcome: Outcome::Timeout,
        steps: 0,
        time_secs: 0.0,
        path_length_m: 0.0,
        collisions: 0,
        avoidance_steps: 0,
        recovery_steps: 0,
        final_distance_m: 0.0,
    };
    let ended = |p: &Pose| -> Option<Outcome> {
        if spec.goal.contains(p.xy()) {
            return Some(Outcome::Success);
        }
        spec.other_goals.iter().find(|(_, g)| g.contains(p.xy())).map(|(n, _)| Outcome::WrongGoal(n.clone()))
    };
    let mut outcome = ended(&pose);
    let mut step = 0;
    while outcome.is_none() && step < max_steps {
        psdm_core::cancel::check()?;
        let readings = sense(arena, &pose, rng.as_mut());
        let perception = readings.perception(&arena.sensors);
        let nav =
            controller.command(&Observation { step, pose: &pose, readings: &readings, perception: &perception })?;
        if let Some(b) = controller.belief() {
            res.beliefs.push(b);
        }
        let nav = [
            nav[0].clamp(-r.max_speed_m_per_s, r.max_speed_m_per_s),
            nav[1].clamp(-r.max_steering_rad, r.max_steering_rad),
        ];
        let d = layers.decide(arena, &readings, nav);
        res.collisions += usize::from(d.collision);
        match d.behaviour {
            Behaviour::Avoidance => res.avoidance_steps += 1,
            Behaviour::Recovery => res.recovery_steps += 1,
            Behaviour::Navigation => {}
        }
        let (speed, steer) = match rng.as_mut() {
            Some(g) => {
                (d.command[0] * (1.0 + r.speed_noise * g.normal()), d.command[1] + r.steering_noise_rad * g.normal())
            }
            None => (d.command[0], d.command[1]),
        };
        let (next, _) = advance(arena, &pose, speed, steer.clamp(-r.max_steering_rad, r.max_steering_rad));
        res.path_length_m += dist(pose.xy(), next.xy());
        res.perceptions.push(perception);
        res.motors.push(d.command);
        res.behaviours.push(d.behaviour);
        pose = next;
        res.poses.push([pose.x, pose.y, pose.heading_rad]);
        step += 1;
        outcome = ended(&pose);
        if outcome.is_none() {
            if res.collisions > tc.max_collisions {
                outcome = Some(Outcome::Collisions);
            } else if step >= tc.stuck_window {
                let back = res.poses[step - tc.stuck_window];
                if dist([back[0], back[1]], pose.xy()) < tc.stuck_distance_m {
                    outcome = Some(Outcome::Stuck);
                }
            }
        }
    }
    res.outcome = outcome.unwrap_or(Outcome::Timeout);
    res.steps = step;
    res.time_secs = step as f64 * r.dt_secs;
    res.final_distance_m = dist(pose.xy(), spec.goal.center);
    Ok(res)
}

/// Runs trials in parallel, each with its own copy of the controller. Every trial
/// depends only on its spec (and its seed), so the results are the same whatever
/// the number of threads.
pub fn run_trials<C: Controller + Clone + Send + Sync>(
    arena: &Arena,
    controller: &C,
    specs: &[TrialSpec],
) -> Result<Vec<TrialResult>> {
    specs
        .par_iter()
        .map(|s| {
            let mut c = controller.clone();
            run_trial(arena, &mut c, s)
        })
        .collect()
}
