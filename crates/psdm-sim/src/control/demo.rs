//! Demonstrations (teleoperation logs): recording with the teacher, and CSV in and out.

use std::fmt::Write as _;
use std::path::Path;

use psdm_core::rng::Rng;

use crate::control::teacher::PurePursuit;
use crate::error::{Result, SimError};
use crate::world::arena::{Arena, Route};
use crate::world::body::{IRS, Layout, PERCEPTION_DIM, PHOTOS, TILTED};
use crate::world::config::{Drive, RangeConfig, SensorSpec};
use crate::world::pose::Pose;
use crate::world::robot::advance;
use crate::world::sensors::sense;

/// One demonstration: per step the pose, the perception and the motor command,
/// with the body's perception layout and drive that say what the values are.
#[derive(Clone, Debug, PartialEq)]
pub struct Demonstration {
    pub time: Vec<f64>,
    pub pose: Vec<[f64; 3]>,
    /// Row-major: `layout.dim()` values per step.
    pub perception: Vec<f64>,
    pub motor: Vec<[f64; 2]>,
    pub layout: Layout,
    pub drive: Drive,
}

impl Default for Demonstration {
    fn default() -> Self {
        Demonstration::empty(Layout::seed(), Drive::Ackermann)
    }
}

/// The CSV names of a drive's two motor columns.
pub fn motor_columns(drive: Drive) -> [&'static str; 2] {
    match drive {
        Drive::Ackermann => ["speed", "steering"],
        Drive::Differential => ["v", "omega"],
    }
}

/// The CSV columns of a body, in order: time, the pose, `{group}_{i}` for every
/// value of the perception layout, the two motor columns.
pub fn csv_columns(layout: &Layout, drive: Drive) -> Vec<String> {
    let mut c: Vec<String> = ["time", "x", "y", "heading"].iter().map(|s| s.to_string()).collect();
    for g in &layout.0 {
        c.extend((0..g.stop - g.start).map(|i| format!("{}_{i}", g.name)));
    }
    c.extend(motor_columns(drive).map(String::from));
    c
}

/// The largest CSV log psdm reads (4 GiB, as psdm.logs.MAX_LOG_BYTES: hours at 100 Hz are a few MB).
pub const MAX_LOG_BYTES: u64 = 4 << 30;

/// Rows of N values of a flat row-major array (a partial last row is dropped).
pub(crate) fn rows<const N: usize>(flat: &[f64]) -> Vec<[f64; N]> {
    flat.chunks_exact(N).map(|c| std::array::from_fn(|i| c[i])).collect()
}

impl Demonstration {
    /// No steps yet, of a body with this layout and drive.
    pub fn empty(layout: Layout, drive: Drive) -> Demonstration {
        Demonstration { time: vec![], pose: vec![], perception: vec![], motor: vec![], layout, drive }
    }

    pub fn len(&self) -> usize {
        self.time.len()
    }
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }
    /// Values per perception.
    pub fn dim(&self) -> usize {
        self.layout.dim()
    }
    /// The perception of step `s`.
    pub fn perception_at(&self, s: usize) -> &[f64] {
        let n = self.dim();
        &self.perception[s * n..(s + 1) * n]
    }

    pub fn perception_flat(&self) -> Vec<f64> {
        self.perception.clone()
    }
    pub fn motor_flat(&self) -> Vec<f64> {
        self.motor.iter().flatten().copied().collect()
    }

    /// A demonstration from flat row-major arrays as a caller has them, each with
    /// its row count: `perception` (rows of `layout`'s values; layout None: one
    /// group of as many values as a row has), `motor` (rows of 2), and optionally
    /// `pose` (rows of 3; None: zeros) and `time` (None: 0, 1, 2, ...). An error
    /// if the row counts differ, then as [`Self::from_parts`].
    pub fn from_arrays(
        (perception, t): (Vec<f64>, usize),
        (motor, tm): (Vec<f64>, usize),
        pose: Option<(Vec<f64>, usize)>,
        time: Option<Vec<f64>>,
        layout: Option<Layout>,
        drive: Drive,
    ) -> Result<Demonstration> {
        let n = perception.len().checked_div(t).unwrap_or(PERCEPTION_DIM);
        let layout = layout.unwrap_or_else(|| Layout::for_dim(n));
        let (pose, tp) = pose.unwrap_or_else(|| (vec![0.0; 3 * t], t));
        if tm != t || tp != t {
            let got = format!("perception has {t} rows, motor {tm}, pose {tp}");
            return Err(psdm_core::CoreError::dimension("demonstration", "as many rows in each array", got).into());
        }
        let time = time.unwrap_or_else(|| (0..t).map(|i| i as f64).collect());
        Demonstration::from_parts(time, rows(&pose), perception, rows(&motor), layout, drive, "demonstration")
    }

    /// Builds a demonstration from columns (`perception` row-major, the layout's
    /// dim per step), checking lengths and finiteness.
    pub fn from_parts(
        time: Vec<f64>,
        pose: Vec<[f64; 3]>,
        perception: Vec<f64>,
        motor: Vec<[f64; 2]>,
        layout: Layout,
        drive: Drive,
        origin: &str,
    ) -> Result<Demonstration> {
        let t = time.len();
        let log = |message: String| SimError::Log { origin: origin.into(), message };
        if t == 0 {
            return Err(log("no steps; a demonstration needs at least one".into()));
        }
        let n = layout.dim();
        if n == 0 {
            return Err(log("a perception of no values; a demonstration needs at least one".into()));
        }
        if pose.len() != t || perception.len() != t * n || motor.len() != t {
            return Err(log(format!(
                "{t} times but {} poses, {} perceptions of {n} values ({}), {} motors",
                pose.len(),
                perception.len() as f64 / n.max(1) as f64,
                layout.describe(),
                motor.len()
            )));
        }
        let d = Demonstration { time, pose, perception, motor, layout, drive };
        let cols = csv_columns(&d.layout, d.drive);
        for s in 0..t {
            for (c, v) in d.row(s).iter().enumerate() {
                if !v.is_finite() {
                    return Err(log(format!("step {s}, column '{}': {v} is not finite", cols[c])));
                }
            }
        }
        Ok(d)
    }

    fn row(&self, s: usize) -> Vec<f64> {
        let mut r = vec![self.time[s]];
        r.extend_from_slice(&self.pose[s]);
        r.extend_from_slice(self.perception_at(s));
        r.extend_from_slice(&self.motor[s]);
        r
    }

    /// CSV text; floats in shortest round-trip form, so reading it back is exact.
    pub fn to_csv(&self) -> String {
        let mut out = csv_columns(&self.layout, self.drive).join(",");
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

    /// Reads a CSV log; its header says the body: the perception groups
    /// (`photo_i`, `tilted_i`, `ir_i`, `range_i`, in the order they first
    /// appear) and the drive (`speed,steering` a car, `v,omega` a differential
    /// drive). Columns may come in any order; others are ignored.
    pub fn from_csv(text: &str, origin: &str) -> Result<Demonstration> {
        let err = |message: String| SimError::Log { origin: origin.into(), message };
        let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
        let (_, header) = lines.next().ok_or_else(|| err("empty file; expected a header line".into()))?;
        let names: Vec<&str> = header.split(',').map(str::trim).collect();
        let (layout, drive) = body_of_header(&names).map_err(err)?;
        let cols = csv_columns(&layout, drive);
        let index: Vec<usize> = cols
            .iter()
            .map(|c| {
                names
                    .iter()
                    .position(|n| n == c)
                    .ok_or_else(|| err(format!("missing column '{c}' (expected columns: {})", cols.join(","))))
            })
            .collect::<Result<_>>()?;
        let n = layout.dim();
        let (mut time, mut pose, mut perception, mut motor) = (vec![], vec![], vec![], vec![]);
        let mut v = vec![0.0f64; cols.len()];
        for (ln, line) in lines {
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            if fields.len() != names.len() {
                return Err(err(format!("line {}: {} fields, the header has {}", ln + 1, fields.len(), names.len())));
            }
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
            perception.extend_from_slice(&v[4..4 + n]);
            motor.push([v[4 + n], v[5 + n]]);
        }
        Demonstration::from_parts(time, pose, perception, motor, layout, drive, origin)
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
    /// The range finder's raw beams per step (T x beams, row-major; empty without
    /// one): what a LaserScan topic carries, which the log keeps only as bins.
    pub scans: Vec<f64>,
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
    let mut d = Demonstration::empty(arena.body.layout.clone(), r.drive);
    let mut collisions = 0;
    let mut scans = Vec::new();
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
        d.perception.extend(readings.perception(&arena.body, &arena.sensors));
        scans.extend_from_slice(&readings.ranges);
        d.motor.push(cmd);
        let executed = match rng.as_mut() {
            Some(g) => {
                wander = wander * decay + wander_kick * g.normal();
                // Near an obstacle or a wall an operator stops drifting and lets the
                // teacher steer: the wander is held at 0 while the avoidance layer
                // would see one.
                if crate::control::behaviour::obstacle_seen(arena, &readings) {
                    wander = 0.0;
                }
                // The wander is a steering angle; a differential drive turns by
                // the rate that angle would give the car at this speed.
                let wander = match r.drive {
                    Drive::Ackermann => wander,
                    Drive::Differential => cmd[0] * wander.tan() / r.wheelbase_m,
                };
                [cmd[0] * (1.0 + r.speed_noise * g.normal()), cmd[1] + r.steering_noise_rad * g.normal() + wander]
            }
            None => cmd,
        };
        let (next, blocked) = advance(arena, &pose, r.clamp(executed));
        collisions += usize::from(blocked);
        pose = next;
    }
    if d.is_empty() {
        return Err(SimError::argument("route", format!("'{}' starts inside its own goal region", route.name)));
    }
    Ok(RecordReport { demonstration: d, scans, reached_goal: reached, collisions })
}

/// The layout and drive a CSV header names (see [`Demonstration::from_csv`]).
fn body_of_header(names: &[&str]) -> std::result::Result<(Layout, Drive), String> {
    let drive = if names.contains(&"speed") || names.contains(&"steering") {
        Drive::Ackermann
    } else if names.contains(&"v") || names.contains(&"omega") {
        Drive::Differential
    } else {
        return Err("no motor columns: expected 'speed,steering' (a car) or 'v,omega' (a differential drive)".into());
    };
    let mut sensors: Vec<SensorSpec> = Vec::new();
    for n in names {
        let Some((kind, i)) = n.rsplit_once('_') else { continue };
        if i.parse::<usize>().is_err() {
            continue;
        }
        let spec = match kind {
            "photo" => SensorSpec::Photo,
            "tilted" => SensorSpec::Tilted,
            "ir" => SensorSpec::Ir,
            "range" => {
                let bins = (0..).take_while(|k| names.contains(&format!("range_{k}").as_str())).count();
                SensorSpec::Range(RangeConfig { beams: bins.max(1), bins: bins.max(1), ..RangeConfig::default() })
            }
            _ => continue,
        };
        if !sensors.iter().any(|s| s.kind() == spec.kind()) {
            sensors.push(spec);
        }
    }
    let layout = Layout::of(&sensors);
    if layout.dim() == 0 {
        return Err(format!(
            "no perception columns: expected photo_0..{}, tilted_0..{}, ir_0..{} or range_0, range_1, ...",
            PHOTOS - 1,
            TILTED - 1,
            IRS - 1
        ));
    }
    Ok((layout, drive))
}
