//! Demonstrations (teleoperation logs): recording with the teacher, and CSV in and out.

use std::fmt::Write as _;
use std::path::Path;

use psdm_core::rng::Rng;

use crate::control::teacher::PurePursuit;
use crate::error::{Result, SimError};
use crate::world::arena::{Arena, Route};
use crate::world::body::PERCEPTION_DIM;
use crate::world::pose::Pose;
use crate::world::robot::advance;
use crate::world::sensors::sense;

/// One demonstration: per step the pose, the perception and the motor command.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Demonstration {
    pub time: Vec<f64>,
    pub pose: Vec<[f64; 3]>,
    pub perception: Vec<[f64; PERCEPTION_DIM]>,
    pub motor: Vec<[f64; 2]>,
}

/// The CSV columns, in order.
pub fn csv_columns() -> Vec<String> {
    let mut c: Vec<String> = ["time", "x", "y", "heading"].iter().map(|s| s.to_string()).collect();
    c.extend((0..6).map(|i| format!("photo_{i}")));
    c.extend((0..6).map(|i| format!("tilted_{i}")));
    c.extend((0..4).map(|i| format!("ir_{i}")));
    c.push("speed".into());
    c.push("steering".into());
    c
}

/// The largest CSV log psdm reads (4 GiB, as psdm.logs.MAX_LOG_BYTES: hours at 100 Hz are a few MB).
pub const MAX_LOG_BYTES: u64 = 4 << 30;

impl Demonstration {
    pub fn len(&self) -> usize {
        self.time.len()
    }
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    pub fn perception_flat(&self) -> Vec<f64> {
        self.perception.iter().flatten().copied().collect()
    }
    pub fn motor_flat(&self) -> Vec<f64> {
        self.motor.iter().flatten().copied().collect()
    }

    /// Builds a demonstration from columns, checking lengths and finiteness.
    pub fn from_parts(
        time: Vec<f64>,
        pose: Vec<[f64; 3]>,
        perception: Vec<[f64; PERCEPTION_DIM]>,
        motor: Vec<[f64; 2]>,
        origin: &str,
    ) -> Result<Demonstration> {
        let t = time.len();
        if t == 0 {
            return Err(SimError::Log {
                origin: origin.into(),
                message: "no steps; a demonstration needs at least one".into(),
            });
        }
        if pose.len() != t || perception.len() != t || motor.len() != t {
            return Err(SimError::Log {
                origin: origin.into(),
                message: format!(
                    "{t} times but {} poses, {} perceptions, {} motors",
                    pose.len(),
                    perception.len(),
                    motor.len()
                ),
            });
        }
        let d = Demonstration { time, pose, perception, motor };
        let cols = csv_columns();
        for s in 0..t {
            for (c, v) in d.row(s).iter().enumerate() {
                if !v.is_finite() {
                    return Err(SimError::Log {
                        origin: origin.into(),
                        message: format!("step {s}, column '{}': {v} is not finite", cols[c]),
                    });
                }
            }
        }
        Ok(d)
    }

    fn row(&self, s: usize) -> Vec<f64> {
        let mut r = vec![self.time[s]];
        r.extend_from_slice(&self.pose[s]);
        r.extend_from_slice(&self.perception[s]);
        r.extend_from_slice(&self.motor[s]);
        r
    }

    /// CSV text; floats in shortest round-trip form, so reading it back is exact.
    pub fn to_csv(&self) -> String {
        let mut out = csv_columns().join(",");
        out.push('\n');
        for s in 0..self.len() {
            let row = self.row(s);
            for (i, v) in row.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                let _ = write!(out, "{v:?}");
            }
            out.push('\n');
        }
        out
    }

    pub fn from_csv(text: &str, origin: &str) -> Result<Demonstration> {
        let err = |message: String| SimError::Log { origin: origin.into(), message };
        let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
        let (_, header) = lines.next().ok_or_else(|| err("empty file; expected a header line".into()))?;
        let names: Vec<&str> = header.split(',').map(str::trim).collect();
        let cols = csv_columns();
        let index: Vec<usize> = cols
            .iter()
            .map(|c| {
                names
                    .iter()
                    .position(|n| n == c)
                    .ok_or_else(|| err(format!("missing column '{c}' (expected columns: {})", cols.join(","))))
            })
            .collect::<Result<_>>()?;
        let (mut time, mut pose, mut perception, mut motor) = (vec![], vec![], vec![], vec![]);
        for (ln, line) in lines {
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            if fields.len() != names.len() {
                return Err(err(format!("line {}: {} fields, the header has {}", ln + 1, fields.len(), names.len())));
            }
            let mut v = [0.0f64; 23];
            for (k, &j) in index.iter().enumerate() {
                v[k] = fields[j].parse::<f64>().map_err(|_| {
                    err(format!("line {}, column '{}': '{}' is not a number", ln + 1, cols[k], fields[j]))
                })?;
                if !v[k].is_finite() {
                    return Err(err(format!("line {}, column '{}': {} is not finite", ln + 1, cols[k], fields[j])));
                }
            }
            time.push(v[0]);
            pose.push([v[1], v[2], v[3]]);
            let mut p = [0.0; PERCEPTION_DIM];
            p.copy_from_slice(&v[4..20]);
            perception.push(p);
            motor.push([v[20], v[21]]);
        }
        Demonstration::from_parts(time, pose, perception, motor, origin)
    }

    pub fn load_csv(path: &Path) -> Result<Demonstration> {
        let text = psdm_core::file::read_text_bounded(path, MAX_LOG_BYTES)
            .map_err(|e| SimError::Io { path: path.display().to_string(), source: e })?;
        Demonstration::from_csv(&text, &path.display().to_string())
    }

    pub fn save_csv(&self, path: &Path) -> Result<()> {
        psdm_core::file::write_atomic(path, self.to_csv().as_bytes()).map_err(|e| SimError::Io {
            path: path.display().to_string(),
            source: std::io::Error::other(e.to_string()),
        })
    }
}

/// What `record` returns besides the log.
#[derive(Clone, Debug)]
pub struct RecordReport {
    pub demonstration: Demonstration,
    pub reached_goal: bool,
    /// Steps at which the teacher's motion was blocked by a wall or an obstacle.
    pub collisions: usize,
}

/// The teacher drives `route` to its goal from `start` (default: its first waypoint,
/// heading along it; from elsewhere the teacher first steers back onto the route).
/// With `seed`, sensor and actuator noise are on (seeded); the log holds the commands
/// the teacher gave, as a joystick log would.
pub fn record(
    arena: &Arena,
    route: &Route,
    start: Option<Pose>,
    seed: Option<u64>,
    max_steps: Option<usize>,
) -> Result<RecordReport> {
    let b = &arena.behaviours;
    let r = &arena.robot;
    let mut teacher = PurePursuit::for_arena(arena, route);
    let mut pose: Pose = start.unwrap_or_else(|| teacher.start_pose());
    if !arena.world.inside_walls(pose.x, pose.y) || crate::world::robot::collides(arena, &pose) {
        return Err(SimError::argument(
            "start",
            format!("pose ({}, {}, {}) puts the robot inside a wall or an obstacle", pose.x, pose.y, pose.heading_rad),
        ));
    }
    let goal = arena.route_goal(route);
    let deep = goal.radius * b.teacher_goal_fraction;
    let mut rng = seed.map(|s| Rng::with_stream(s, psdm_core::rng::stream::RECORDING));
    let mut d = Demonstration::default();
    let mut collisions = 0;
    let limit = max_steps.unwrap_or(arena.trial.max_steps);
    let mut reached = false;
    // The wander disturbance: x <- a x + s sqrt(1 - a^2) N(0, 1) keeps std s stationary.
    let decay = (-r.dt_secs / b.teacher_wander_secs.max(1e-9)).exp();
    let wander_kick = b.teacher_wander_rad * (1.0 - decay * decay).sqrt();
    let mut wander = 0.0;
    for step in 0..limit {
        psdm_core::cancel::check()?;
        // The operator drives into the goal, to within `teacher_goal_fraction` of
        // its radius of the centre (a pass that only grazes it comes round again).
        if crate::world::arena::dist(pose.xy(), goal.center) <= deep {
            reached = true;
            break;
        }
        let readings = sense(arena, &pose, rng.as_mut());
        let cmd = teacher.command(&pose);
        d.time.push(step as f64 * r.dt_secs);
        d.pose.push([pose.x, pose.y, pose.heading_rad]);
        d.perception.push(readings.perception(&arena.sensors));
        d.motor.push(cmd);
        let (speed, steer) = match rng.as_mut() {
            Some(g) => {
                wander = wander * decay + wander_kick * g.normal();
                // Near an obstacle or a wall an operator stops drifting and lets the
                // teacher steer: the wander is held at 0 while a tilted receptor sees one.
                if readings.tilted.iter().any(|&v| v >= b.obstacle_threshold) {
                    wander = 0.0;
                }
                (cmd[0] * (1.0 + r.speed_noise * g.normal()), cmd[1] + r.steering_noise_rad * g.normal() + wander)
            }
            None => (cmd[0], cmd[1]),
        };
        let (next, blocked) = advance(arena, &pose, speed, steer.clamp(-r.max_steering_rad, r.max_steering_rad));
        collisions += usize::from(blocked);
        pose = next;
    }
    if d.is_empty() {
        return Err(SimError::argument("route", format!("'{}' starts inside its own goal region", route.name)));
    }
    Ok(RecordReport { demonstration: d, reached_goal: reached, collisions })
}
