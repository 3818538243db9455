//! A trial one step at a time: what [`crate::trials::trial::run_trial`] loops over, and what
//! an environment API (Gymnasium's `reset`/`step`) drives from outside. A step
//! senses first (drawing the sensor noise), then acts (the layers, the actuator
//! noise, the motion), in the order of one random stream, so a trial driven step
//! by step is the same trial as one run whole.

use psdm_core::rng::Rng;

use crate::control::behaviour::{Behaviour, Layers};
use crate::error::{Result, SimError};
use crate::trials::trial_record::{Outcome, TrialResult, TrialSpec};
use crate::world::arena::{Arena, dist};
use crate::world::pose::Pose;
use crate::world::robot::{advance, collides};
use crate::world::sensors::{Readings, sense};

/// The odometry's relative error on the distance travelled (1 sigma).
pub const ODOMETRY_SCALE_NOISE: f64 = 0.02;
/// The odometry's error on the turn per metre travelled (1 sigma, rad/m): drift.
pub const ODOMETRY_TURN_NOISE_RAD_PER_M: f64 = 0.02;

/// The motion from `a` to `b` in `a`'s frame (forward, leftward, turn), with the
/// wheel odometry's noise if `rng` is given.
fn measure_motion(a: &Pose, b: &Pose, rng: Option<&mut Rng>) -> [f64; 3] {
    let (s, c) = a.heading_rad.sin_cos();
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let mut m = [c * dx + s * dy, -s * dx + c * dy, crate::world::pose::wrap(b.heading_rad - a.heading_rad)];
    if let Some(g) = rng {
        let k = 1.0 + ODOMETRY_SCALE_NOISE * g.normal();
        let d = m[0].hypot(m[1]);
        m[0] *= k;
        m[1] *= k;
        m[2] += ODOMETRY_TURN_NOISE_RAD_PER_M * d * g.normal();
    }
    m
}

/// What one step did.
#[derive(Clone, Debug, PartialEq)]
pub struct StepReport {
    /// The layer in charge of the step (always navigation without reflexes).
    pub behaviour: Behaviour,
    /// The command executed (after the layers and the robot's limits, before the
    /// actuator noise).
    pub command: [f64; 2],
    /// Whether this step began a contact: a bump switch closed that was open before.
    pub collision: bool,
}

/// A trial in progress.
#[derive(Clone, Debug)]
pub struct Episode {
    spec: TrialSpec,
    max_steps: usize,
    rng: Option<Rng>,
    /// The wheel odometry's own noise stream (so that every other draw, and every
    /// earlier result, is unchanged by it).
    odometry_rng: Option<Rng>,
    /// What the odometry measured of the last step (see [`Self::odometry`]).
    odometry: [f64; 3],
    layers: Layers,
    pose: Pose,
    readings: Option<(Readings, Vec<f64>)>,
    bumped: bool,
    /// Per other goal: whether the robot is inside its region without having come
    /// in (it started there, or was put there, and has not left yet).
    inside_since_start: Vec<bool>,
    outcome: Option<Outcome>,
    res: TrialResult,
}

impl Episode {
    /// Starts a trial at `spec.start`; an error if the start is inside a wall or an
    /// obstacle. A start inside the goal has already ended. Another goal counts as
    /// reached when the robot comes into its region: a robot that starts inside
    /// one (or is put inside one) reaches it only by leaving and coming back.
    pub fn start(arena: &Arena, spec: &TrialSpec) -> Result<Episode> {
        let start = spec.start;
        if !arena.world.inside_walls(start.x, start.y) || collides(arena, &start) {
            return Err(SimError::argument(
                "start",
                format!(
                    "pose ({}, {}, {}) puts the robot inside a wall or an obstacle",
                    start.x, start.y, start.heading_rad
                ),
            ));
        }
        if let Some((_, to)) = spec.kidnap
            && (!arena.world.inside_walls(to.x, to.y) || collides(arena, &to))
        {
            return Err(SimError::argument(
                "kidnap",
                format!("pose ({}, {}, {}) puts the robot inside a wall or an obstacle", to.x, to.y, to.heading_rad),
            ));
        }
        let max_steps = spec.max_steps.unwrap_or(arena.trial.max_steps);
        let cap = max_steps.min(1 << 16);
        let mut ep = Episode {
            spec: spec.clone(),
            max_steps,
            rng: spec.seed.map(|s| Rng::with_stream(s, psdm_core::rng::stream::TRIAL)),
            odometry_rng: spec.seed.map(|s| Rng::with_stream(s, psdm_core::rng::stream::ODOMETRY)),
            odometry: [0.0; 3],
            layers: Layers::new(),
            pose: start,
            readings: None,
            bumped: false,
            inside_since_start: spec.other_goals.iter().map(|(_, g)| g.contains(start.xy())).collect(),
            outcome: None,
            res: TrialResult {
                poses: vec![[start.x, start.y, start.heading_rad]],
                perceptions: Vec::with_capacity(cap * arena.body.layout.dim()),
                perception_dim: arena.body.layout.dim(),
                motors: Vec::with_capacity(cap),
                behaviours: Vec::with_capacity(cap),
                beliefs: Vec::new(),
                goal: spec.goal_name.clone(),
                localised: Vec::new(),
                outcome: Outcome::Timeout,
                steps: 0,
                time_secs: 0.0,
                path_length_m: 0.0,
                collisions: 0,
                avoidance_steps: 0,
                recovery_steps: 0,
                final_distance_m: 0.0,
            },
        };
        ep.outcome = ep.reached(&start);
        Ok(ep)
    }

    fn reached(&mut self, p: &Pose) -> Option<Outcome> {
        if self.spec.goal.contains(p.xy()) {
            return Some(Outcome::Success);
        }
        let mut out = None;
        for ((name, g), held) in self.spec.other_goals.iter().zip(self.inside_since_start.iter_mut()) {
            let inside = g.contains(p.xy());
            *held &= inside;
            if inside && !*held && out.is_none() {
                out = Some(Outcome::WrongGoal(name.clone()));
            }
        }
        out
    }

    /// What the robot's wheel odometry measured of its last step, in the robot's
    /// frame before the step: (forward m, leftward m, turn rad); zeros before the
    /// first step. The true motion with a relative error of ODOMETRY_SCALE_NOISE on
    /// the distance and ODOMETRY_TURN_NOISE_RAD_PER_M on the turn (none noise-free).
    /// A kidnapping is not seen by it.
    pub fn odometry(&self) -> [f64; 3] {
        self.odometry
    }

    /// The pose now.
    pub fn pose(&self) -> &Pose {
        &self.pose
    }
    /// Steps taken.
    pub fn steps(&self) -> usize {
        self.res.steps
    }
    /// The trial's goal's name (the spec's).
    pub fn goal_name(&self) -> &str {
        &self.spec.goal_name
    }

    /// How the trial ended, once it has: a goal, too many collisions, stuck, or the
    /// time limit.
    pub fn outcome(&self) -> Option<&Outcome> {
        self.outcome.as_ref()
    }
    /// Whether the trial has ended (an outcome, or `max_steps` taken).
    pub fn done(&self) -> bool {
        self.outcome.is_some() || self.res.steps >= self.max_steps
    }
    /// Whether the trial ended at a goal (its own or another): an outcome of the
    /// task, not a time or collision limit.
    pub fn at_a_goal(&self) -> bool {
        matches!(self.outcome, Some(Outcome::Success | Outcome::WrongGoal(_)))
    }
    /// The trial recorded so far.
    pub fn record(&self) -> &TrialResult {
        &self.res
    }

    /// Reads the sensors at the current pose (drawing their noise); the readings the
    /// next [`Self::act`] decides on. Reading twice without acting draws twice.
    pub fn sense(&mut self, arena: &Arena) -> (&Readings, &[f64]) {
        let r = sense(arena, &self.pose, self.rng.as_mut());
        let p = r.perception(&arena.body, &arena.sensors);
        let (r, p) = self.readings.insert((r, p));
        (r, p)
    }

    /// One step with the navigation command `nav` (speed m/s, steering rad), clamped
    /// to the robot's limits: with `reflexes`, the seed's collision recovery and
    /// obstacle avoidance may inhibit it, as in every trial; without, it drives
    /// the motors directly. Then the actuator noise, the motion, and the checks
    /// that end a trial. Senses first if the current pose has not been read yet.
    pub fn act(&mut self, arena: &Arena, nav: [f64; 2], reflexes: bool) -> Result<StepReport> {
        if self.done() {
            return Err(SimError::argument("step", "the trial has ended; start another"));
        }
        if !(nav[0].is_finite() && nav[1].is_finite()) {
            return Err(SimError::argument("action", format!("({}, {}) is not finite", nav[0], nav[1])));
        }
        if self.readings.is_none() {
            self.sense(arena);
        }
        let (readings, perception) = self.readings.take().expect("sensed above");
        let r = &arena.robot;
        let tc = &arena.trial;
        let nav = r.clamp(nav);
        let contact = readings.touching();
        let report = if reflexes {
            let d = self.layers.decide(arena, &readings, nav);
            StepReport { behaviour: d.behaviour, command: d.command, collision: d.collision }
        } else {
            StepReport { behaviour: Behaviour::Navigation, command: nav, collision: contact && !self.bumped }
        };
        self.bumped = contact;
        let res = &mut self.res;
        res.collisions += usize::from(report.collision);
        match report.behaviour {
            Behaviour::Avoidance => res.avoidance_steps += 1,
            Behaviour::Recovery => res.recovery_steps += 1,
            Behaviour::Navigation => {}
        }
        let [speed, turn] = report.command;
        let (speed, turn) = match self.rng.as_mut() {
            Some(g) => (speed * (1.0 + r.speed_noise * g.normal()), turn + r.steering_noise_rad * g.normal()),
            None => (speed, turn),
        };
        let t = r.turn_limit();
        let (mut next, _) = advance(arena, &self.pose, [speed, turn.clamp(-t, t)]);
        self.odometry = measure_motion(&self.pose, &next, self.odometry_rng.as_mut());
        res.path_length_m += dist(self.pose.xy(), next.xy());
        res.perceptions.extend_from_slice(&perception);
        res.motors.push(report.command);
        res.behaviours.push(report.behaviour);
        self.pose = next;
        res.poses.push([next.x, next.y, next.heading_rad]);
        res.steps += 1;
        let step = res.steps;
        if let Some((k, to)) = self.spec.kidnap
            && k == step
        {
            // The pose after step k (before step k + 1) is where the robot is put.
            next = to;
            self.pose = to;
            for ((_, g), held) in self.spec.other_goals.iter().zip(self.inside_since_start.iter_mut()) {
                *held = g.contains(to.xy());
            }
            if let Some(last) = res.poses.last_mut() {
                *last = [to.x, to.y, to.heading_rad];
            }
        }
        let mut outcome = self.reached(&next);
        if outcome.is_none() {
            if self.res.collisions > tc.max_collisions {
                outcome = Some(Outcome::Collisions);
            } else if step >= tc.stuck_window && stayed(&self.res.poses[step - tc.stuck_window..], tc.stuck_distance_m)
            {
                outcome = Some(Outcome::Stuck);
            }
        }
        self.outcome = outcome;
        Ok(report)
    }

    /// Adds a belief over destinations to the record (a controller's, after a step).
    pub fn push_belief(&mut self, belief: Vec<f64>) {
        self.res.beliefs.push(belief);
    }

    /// Adds where the controller believed it was, and its plan, to the record.
    pub fn push_localised(&mut self, l: crate::control::controller::Localised) {
        self.res.localised.push(l);
    }

    /// The whole trial, with its outcome (a timeout if none came) and metrics.
    pub fn finish(mut self, arena: &Arena) -> TrialResult {
        self.res.outcome = self.outcome.unwrap_or(Outcome::Timeout);
        self.res.time_secs = self.res.steps as f64 * arena.robot.dt_secs;
        self.res.final_distance_m = dist(self.pose.xy(), self.spec.goal.center);
        self.res
    }
}

/// Whether every pose of `window` lies within `radius` of its last: the robot has
/// not left a disc about where it is. A loop that passes where the robot was a
/// window ago is not stuck; a robot pinned at a wall, or turning on the spot, is.
fn stayed(window: &[[f64; 3]], radius: f64) -> bool {
    let Some(now) = window.last() else { return false };
    window.iter().all(|p| dist([p[0], p[1]], [now[0], now[1]]) < radius)
}
