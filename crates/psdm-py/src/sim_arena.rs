//! Arenas, sensor readings and demonstrations as Python classes.

use std::path::PathBuf;
use std::sync::Arc;

use psdm_core::rng::Rng;
use psdm_sim::{Arena, Demonstration, Drive, Group, Layout, Pose, Readings};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{self, floats, natural_opt, owned, readonly};
use crate::errors::Result;
use crate::json::serialised;

/// A pose from any sequence of three floats (x m, y m, heading rad).
pub fn pose_arg(obj: &Bound<'_, PyAny>, what: &str) -> Result<Pose> {
    let (v, _) = floats(obj, what, 1, &[3])?;
    if v.iter().any(|x| !x.is_finite()) {
        return Err(crate::errors::NonFiniteError::new_err(format!("{what}: {v:?} must be finite")).into());
    }
    Ok(Pose::new(v[0], v[1], v[2]))
}

/// A perception layout as Python sees it: (name, start, stop, unit) per group.
pub type PyLayout = Vec<(String, usize, usize, String)>;

/// A layout for Python.
pub fn layout_py(l: &Layout) -> PyLayout {
    l.0.iter().map(|g| (g.name.clone(), g.start, g.stop, g.unit.clone())).collect()
}

/// A layout from Python's (name, start, stop, unit) tuples: contiguous from 0.
pub fn layout_arg(obj: &Bound<'_, PyAny>, what: &str) -> Result<Layout> {
    let groups: PyLayout = obj.extract().map_err(|_| {
        crate::errors::DimensionError::new_err(format!(
            "{what}: expected a list of (name, start, stop, unit) tuples, as Arena.perception_layout gives"
        ))
    })?;
    let groups = groups.into_iter().map(|(name, start, stop, unit)| Group { name, start, stop, unit }).collect();
    // "[i] (...)" names the group; "no groups" stands after a colon.
    Layout::new(groups).map_err(|m| {
        let sep = if m.starts_with('[') { "" } else { ": " };
        crate::errors::DimensionError::new_err(format!("{what}{sep}{m}")).into()
    })
}

/// A drive by name: "ackermann" or "differential".
pub fn drive_arg(name: &str) -> Result<Drive> {
    match name {
        "ackermann" => Ok(Drive::Ackermann),
        "differential" => Ok(Drive::Differential),
        _ => {
            Err(psdm_sim::SimError::argument("drive", format!("{name:?}: expected 'ackermann' or 'differential'"))
                .into())
        }
    }
}

/// A drive's name.
pub fn drive_name(d: Drive) -> &'static str {
    match d {
        Drive::Ackermann => "ackermann",
        Drive::Differential => "differential",
    }
}

/// An arena (docs/arena-format.md): walls, floor, light, beacons, obstacles, routes, home.
#[pyclass(name = "Arena", module = "psdm._psdm", frozen)]
pub struct PyArena(pub Arc<Arena>);

#[pymethods]
impl PyArena {
    /// Reads and validates an arena TOML file.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> Result<Self> {
        let a = crate::threads::detach_read(py, move || Arena::load(&path))??;
        Ok(PyArena(Arc::new(a)))
    }

    /// Parses an arena from TOML text; `origin` names it in errors.
    #[staticmethod]
    #[pyo3(signature = (text, origin="<string>"))]
    fn from_toml(text: &str, origin: &str) -> Result<Self> {
        Ok(PyArena(Arc::new(Arena::from_toml(text, origin)?)))
    }

    /// The arena's name from its file.

    #[getter]
    fn name(&self) -> &str {
        &self.0.name
    }
    /// (width, height) in metres.
    #[getter]
    fn size(&self) -> (f64, f64) {
        (self.0.width, self.0.height)
    }
    /// The floor's base grey level (patches may differ).
    #[getter]
    fn floor_grey(&self) -> f64 {
        self.0.floor_grey
    }
    /// Floor patches as ((x_min, y_min, x_max, y_max), grey).
    #[getter]
    fn patches(&self) -> Vec<((f64, f64, f64, f64), f64)> {
        self.0.patches.iter().map(|p| ((p.rect[0], p.rect[1], p.rect[2], p.rect[3]), p.grey)).collect()
    }
    /// (x, y, intensity) of the light; None in an arena without one.
    #[getter]
    fn light(&self) -> Option<(f64, f64, f64)> {
        self.0.light.as_ref().map(|l| (l.position[0], l.position[1], l.intensity))
    }
    /// (x, y, intensity) of each beacon.
    #[getter]
    fn beacons(&self) -> Vec<(f64, f64, f64)> {
        self.0.beacons.iter().map(|b| (b.position[0], b.position[1], b.intensity)).collect()
    }
    /// Each obstacle as a (V, 2) array of its vertices.
    #[getter]
    fn obstacles<'py>(&self, py: Python<'py>) -> Result<Vec<Bound<'py, PyAny>>> {
        self.0.obstacles.iter().map(|v| readonly(py, v.iter().flatten().copied().collect(), &[v.len(), 2])).collect()
    }
    /// Route names, in file order.
    #[getter]
    fn route_names(&self) -> Vec<String> {
        self.0.routes.iter().map(|r| r.name.clone()).collect()
    }
    /// The goals that end a trial toward `goal` (default "home") as a wrong goal:
    /// every other route's when `goal` is a route, none toward home.
    #[pyo3(signature = (goal=None))]
    fn rival_goals(&self, goal: Option<&str>) -> Result<Vec<String>> {
        Ok(self.0.rival_goals(goal.unwrap_or(psdm_sim::DEFAULT_GOAL))?)
    }
    /// The waypoints (W, 2) of a route.
    fn waypoints<'py>(&self, py: Python<'py>, route: &str) -> Result<Bound<'py, PyAny>> {
        let r = self.0.route(route)?;
        readonly(py, r.waypoints.iter().flatten().copied().collect(), &[r.waypoints.len(), 2])
    }
    /// (x, y, radius) of a route's goal region.
    fn goal(&self, route: &str) -> Result<(f64, f64, f64)> {
        let r = self.0.route(route)?;
        let g = self.0.route_goal(r);
        Ok((g.center[0], g.center[1], g.radius))
    }
    /// (x, y, radius) of a goal by name: "home" or a route's name.
    fn goal_region(&self, name: &str) -> Result<(f64, f64, f64)> {
        let g = self.0.goal_region(name)?;
        Ok((g.center[0], g.center[1], g.radius))
    }
    /// The teacher's start pose (x, y, heading) of a route.
    fn start_pose(&self, route: &str) -> Result<(f64, f64, f64)> {
        let r = self.0.route(route)?;
        let p = psdm_sim::PurePursuit::for_arena(&self.0, r).start_pose();
        Ok((p.x, p.y, p.heading_rad))
    }
    /// (x, y, radius) of the home, or None.
    #[getter]
    fn home(&self) -> Option<(f64, f64, f64)> {
        self.0.home.map(|h| (h.center[0], h.center[1], h.radius))
    }
    /// The robot's perception layout: (name, start, stop, unit) per group, in order.
    #[getter]
    fn perception_layout(&self) -> PyLayout {
        layout_py(&self.0.body.layout)
    }
    /// The values of the robot's perception.
    #[getter]
    fn perception_dim(&self) -> usize {
        self.0.body.layout.dim()
    }
    /// The robot's drive: "ackermann" (speed m/s, steering rad) or
    /// "differential" (v m/s, omega rad/s).
    #[getter]
    fn drive(&self) -> &'static str {
        drive_name(self.0.robot.drive)
    }
    /// The motor commands' limits: (max |speed| m/s, max |steering| rad or |omega| rad/s).
    #[getter]
    fn motor_limits(&self) -> (f64, f64) {
        (self.0.robot.max_speed_m_per_s, self.0.robot.turn_limit())
    }
    /// The range finder's beam angles (rad from the heading), or None.
    #[getter]
    fn scan_angles<'py>(&self, py: Python<'py>) -> Result<Option<Bound<'py, PyAny>>> {
        self.0.body.scanner.as_ref().map(|s| readonly(py, s.angles_rad.clone(), &[s.angles_rad.len()])).transpose()
    }
    /// The angle at the middle of each of the range finder's bins (rad from the
    /// heading), in perception order, or None.
    #[getter]
    fn scan_bin_angles<'py>(&self, py: Python<'py>) -> Result<Option<Bound<'py, PyAny>>> {
        self.0
            .body
            .scanner
            .as_ref()
            .map(|s| readonly(py, s.bin_angles_rad.clone(), &[s.bin_angles_rad.len()]))
            .transpose()
    }
    /// The [robot], [sensors], [behaviours] and [trial] parameters in force, as dicts.
    #[getter]
    fn config<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("robot", serialised(py, &self.0.robot)?)?;
        d.set_item("sensors", serialised(py, &self.0.sensors)?)?;
        d.set_item("behaviours", serialised(py, &self.0.behaviours)?)?;
        d.set_item("trial", serialised(py, &self.0.trial)?)?;
        Ok(d)
    }
    /// The floor's grey level at a point.
    fn floor_at(&self, x: f64, y: f64) -> f64 {
        self.0.floor_at(x, y)
    }
    /// Whether the robot's body at `pose` overlaps a wall or an obstacle.
    fn collides(&self, pose: &Bound<'_, PyAny>) -> Result<bool> {
        Ok(psdm_sim::world::robot::collides(&self.0, &pose_arg(pose, "pose")?))
    }
    /// Whether a point lies inside an obstacle.
    fn in_obstacle(&self, x: f64, y: f64) -> bool {
        self.0.world.in_obstacle(x, y)
    }

    /// The raw readings of one pose; with `noise`, the configured noise drawn from `seed`.
    #[pyo3(signature = (pose, *, noise=false, seed=0))]
    fn sense(&self, pose: &Bound<'_, PyAny>, noise: bool, seed: i128) -> Result<PyReadings> {
        let seed = convert::seed(seed, "seed")?;
        let p = pose_arg(pose, "pose")?;
        let mut rng = Rng::with_stream(seed, psdm_core::rng::stream::SENSE);
        let r = psdm_sim::sense(&self.0, &p, if noise { Some(&mut rng) } else { None });
        let perception = r.perception(&self.0.body, &self.0.sensors);
        Ok(PyReadings { r, perception })
    }

    /// The teacher drives `route` (from `start`, default the route's start pose):
    /// the teleoperation log (a Demonstration).
    #[pyo3(signature = (route, *, start=None, noise=false, seed=0, max_steps=None))]
    fn record(
        &self,
        py: Python<'_>,
        route: &str,
        start: Option<&Bound<'_, PyAny>>,
        noise: bool,
        seed: i128,
        max_steps: Option<i128>,
    ) -> Result<PyDemonstration> {
        let (seed, max_steps) = (convert::seed(seed, "seed")?, natural_opt(max_steps, "max_steps")?);
        let start = start.map(|s| pose_arg(s, "start")).transpose()?;
        let arena = self.0.clone();
        let r = arena.route(route)?.clone();
        let rep =
            crate::threads::detach_long(py, || psdm_sim::record(&arena, &r, start, noise.then_some(seed), max_steps))?;
        let t = rep.demonstration.len();
        let scans = (!rep.scans.is_empty()).then(|| {
            let beams = rep.scans.len() / t.max(1);
            (rep.scans, beams)
        });
        Ok(PyDemonstration {
            d: rep.demonstration,
            route: Some(route.to_string()),
            reached_goal: Some(rep.reached_goal),
            collisions: Some(rep.collisions),
            scans,
        })
    }

    /// The perception of raw scans (T, beams) as this robot's range finder makes
    /// it (T, bins): +inf (no return) reads max_range_m, -inf min_range_m, then
    /// clamped, rounded to float32 as a LaserScan carries it, and binned to the
    /// least range; a NaN range or a scan of another beam count is an error.
    fn perceive_scans<'py>(&self, py: Python<'py>, scans: &Bound<'py, PyAny>) -> Result<Bound<'py, PyAny>> {
        let sc = self.0.body.scanner.as_ref().ok_or_else(|| {
            psdm_sim::SimError::argument("scans", format!("the robot of {} has no range finder", self.0.name))
        })?;
        let (v, t) = floats(scans, "scans", 2, &[])?;
        let p = sc.perceive(&v, t)?;
        owned(py, p, &[t, sc.config.bins])
    }

    fn __repr__(&self) -> String {
        format!(
            "Arena(name={:?}, size=({}, {}), obstacles={}, routes={:?})",
            self.0.name,
            self.0.width,
            self.0.height,
            self.0.obstacles.len(),
            self.route_names()
        )
    }
}

/// The readings of one pose: bump (5,), photo (6,), tilted (6,), ir (4,), ranges
/// (beams,), contact, and the perception in the body's layout.
#[pyclass(name = "Readings", module = "psdm._psdm", frozen)]
pub struct PyReadings {
    pub(crate) r: Readings,
    pub(crate) perception: Vec<f64>,
}

#[pymethods]
impl PyReadings {
    /// The five bump switches (5,), closed = True.
    #[getter]
    fn bump<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
        readonly(py, self.r.bump.to_vec(), &[psdm_sim::BUMPS])
    }
    /// Light intensity at the six horizontal photoreceptors (6,), m^-2.
    #[getter]
    fn photo<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
        readonly(py, self.r.photo.to_vec(), &[psdm_sim::PHOTOS])
    }
    /// Grey level seen by the six tilted receptors (6,), or the obstacle value.
    #[getter]
    fn tilted<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
        readonly(py, self.r.tilted.to_vec(), &[psdm_sim::TILTED])
    }
    /// Summed beacon intensity at the four infrared receivers (4,), m^-2.
    #[getter]
    fn ir<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
        readonly(py, self.r.ir.to_vec(), &[psdm_sim::IRS])
    }
    /// The range finder's beams (beams,), m; empty without one.
    #[getter]
    fn ranges<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
        readonly(py, self.r.ranges.clone(), &[self.r.ranges.len()])
    }
    /// For a body without bump switches: the direction (rad from the heading) where
    /// the body touches a wall or an obstacle, or None.
    #[getter]
    fn contact(&self) -> Option<f64> {
        self.r.contact
    }
    /// The values the memory sees, in the body's layout (the seed's 16:
    /// log-compressed photo and IR, tilted greys).
    #[getter]
    fn perception<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
        readonly(py, self.perception.clone(), &[self.perception.len()])
    }
}

/// A demonstration (teleoperation log): time (T,), pose (T, 3), perception (T, n)
/// in its layout, motor (T, 2) as its drive says: (speed m/s, steering rad) or
/// (v m/s, omega rad/s).
#[pyclass(name = "Demonstration", module = "psdm._psdm", frozen)]
pub struct PyDemonstration {
    pub d: Demonstration,
    route: Option<String>,
    reached_goal: Option<bool>,
    collisions: Option<usize>,
    /// A range finder's raw beams per step (T x beams), where known: a recording's
    /// or a bag's, not a log's (a log keeps the bins).
    scans: Option<(Vec<f64>, usize)>,
}

fn rows<const N: usize>(flat: Vec<f64>, t: usize) -> Vec<[f64; N]> {
    (0..t).map(|i| std::array::from_fn(|c| flat[i * N + c])).collect()
}

#[pymethods]
impl PyDemonstration {
    /// A demonstration from arrays (a log recorded elsewhere, on a real robot say).
    /// `pose` and `time` default to zeros and 0, dt, 2 dt, ... with dt = 1;
    /// `layout` (default: the seed's for 16 values, else one group) names the
    /// perception's values, `drive` what the motor's are.
    #[new]
    #[pyo3(signature = (perception, motor, *, pose=None, time=None, route=None, layout=None, drive="ackermann", scans=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        perception: &Bound<'_, PyAny>,
        motor: &Bound<'_, PyAny>,
        pose: Option<&Bound<'_, PyAny>>,
        time: Option<&Bound<'_, PyAny>>,
        route: Option<String>,
        layout: Option<&Bound<'_, PyAny>>,
        drive: &str,
        scans: Option<&Bound<'_, PyAny>>,
    ) -> Result<Self> {
        let drive = drive_arg(drive)?;
        let layout = layout.map(|l| layout_arg(l, "layout")).transpose()?;
        let want: Vec<usize> = layout.iter().map(Layout::dim).collect();
        let (p, t) = floats(perception, "perception", 2, &want)?;
        let layout = match layout {
            Some(l) => l,
            None => Layout::for_dim(p.len().checked_div(t).unwrap_or(psdm_sim::PERCEPTION_DIM)),
        };
        let (m, tm) = floats(motor, "motor", 2, &[2])?;
        let (pose_v, tp) = match pose {
            Some(o) => floats(o, "pose", 2, &[3])?,
            None => (vec![0.0; t * 3], t),
        };
        let (time_v, tt) = match time {
            // floats checks the shape is exactly (T,).
            Some(o) => (floats(o, "time", 1, &[t])?.0, t),
            None => ((0..t).map(|i| i as f64).collect(), t),
        };
        if tm != t || tp != t || tt != t {
            return Err(crate::errors::DimensionError::new_err(format!(
                "demonstration: perception has {t} rows, motor {tm}, pose {tp}, time {tt}; they must agree"
            ))
            .into());
        }
        let d = Demonstration::from_parts(time_v, rows(pose_v, t), p, rows(m, t), layout, drive, "demonstration")?;
        let scans = match scans {
            None => None,
            Some(s) => {
                let (v, ts) = floats(s, "scans", 2, &[])?;
                if ts != t {
                    return Err(crate::errors::DimensionError::new_err(format!(
                        "demonstration: scans has {ts} rows, perception {t}; they must agree"
                    ))
                    .into());
                }
                let beams = v.len() / ts.max(1);
                Some((v, beams))
            }
        };
        Ok(PyDemonstration { d, route, reached_goal: None, collisions: None, scans })
    }

    /// Parses a CSV log; `origin` (a path) names it in errors.
    #[staticmethod]
    #[pyo3(signature = (text, origin="<string>"))]
    fn from_csv(text: &str, origin: &str) -> Result<Self> {
        let d = Demonstration::from_csv(text, origin)?;
        Ok(PyDemonstration { d, route: None, reached_goal: None, collisions: None, scans: None })
    }

    /// The CSV text of the log (columns in docs/simulator.md; floats round-trip exactly).
    fn to_csv(&self) -> String {
        self.d.to_csv()
    }

    /// The CSV column names of a body (default: the seed's car).
    #[staticmethod]
    #[pyo3(signature = (layout=None, drive="ackermann"))]
    fn csv_columns(layout: Option<&Bound<'_, PyAny>>, drive: &str) -> Result<Vec<String>> {
        let layout = layout.map(|l| layout_arg(l, "layout")).transpose()?.unwrap_or_else(Layout::seed);
        Ok(psdm_sim::csv_columns(&layout, drive_arg(drive)?))
    }

    /// The perception's layout: (name, start, stop, unit) per group.
    #[getter]
    fn layout(&self) -> PyLayout {
        layout_py(&self.d.layout)
    }
    /// "ackermann" (speed, steering) or "differential" (v, omega).
    #[getter]
    fn drive(&self) -> &'static str {
        drive_name(self.d.drive)
    }

    /// Seconds since the start (T,).

    #[getter]
    fn time<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
        readonly(py, self.d.time.clone(), &[self.d.len()])
    }
    /// Poses (T, 3): x, y (m) and heading (rad) of the rear axle.
    #[getter]
    fn pose<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
        readonly(py, self.d.pose.iter().flatten().copied().collect(), &[self.d.len(), 3])
    }
    /// Perceptions (T, n), as the memory sees them.
    #[getter]
    fn perception<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
        readonly(py, self.d.perception_flat(), &[self.d.len(), self.d.dim()])
    }
    /// Motor commands (T, 2): speed (m/s) and steering (rad), or v (m/s) and omega (rad/s).
    #[getter]
    fn motor<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
        readonly(py, self.d.motor_flat(), &[self.d.len(), 2])
    }
    /// A range finder's raw beams (T, beams), m, where known (a recording's or a
    /// bag's; a log keeps only the perception's bins); None otherwise.
    #[getter]
    fn scans<'py>(&self, py: Python<'py>) -> Result<Option<Bound<'py, PyAny>>> {
        self.scans.as_ref().map(|(v, b)| readonly(py, v.clone(), &[self.d.len(), *b])).transpose()
    }
    /// The route the teacher drove, if recorded in an arena.
    #[getter]
    fn route(&self) -> Option<String> {
        self.route.clone()
    }
    /// Whether the teacher reached the goal (recorded logs only).
    #[getter]
    fn reached_goal(&self) -> Option<bool> {
        self.reached_goal
    }
    /// Steps at which the teacher's motion was blocked (recorded logs only).
    #[getter]
    fn collisions(&self) -> Option<usize> {
        self.collisions
    }
    fn __len__(&self) -> usize {
        self.d.len()
    }
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.cast::<PyDemonstration>().is_ok_and(|o| o.get().d == self.d)
    }
    fn __repr__(&self) -> String {
        format!("Demonstration(steps={}, route={:?})", self.d.len(), self.route)
    }
}
