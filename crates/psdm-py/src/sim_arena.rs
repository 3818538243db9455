//! The handle behind psdm.Arena, and the conversions of readings and
//! demonstrations (psdm.Readings and psdm.Demonstration are Python classes of
//! arrays; documented there).

use std::path::PathBuf;
use std::sync::Arc;

use psdm_core::rng::Rng;
use psdm_sim::{Arena, Demonstration, Drive, Layout, Readings};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{self, Obj, Out, floats, layout_opt, layout_py, natural_opt, owned, pose, readonly, table};
use crate::errors::Result;
use crate::json::serialised;
use crate::threads::{detach_long, detach_read};

/// The readings of one pose as a dict of arrays, with the perception.
pub fn readings<'py>(py: Python<'py>, r: &Readings, perception: &[f64]) -> Result<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("bump", readonly(py, r.bump.to_vec(), &[psdm_sim::BUMPS])?)?;
    d.set_item("photo", readonly(py, r.photo.to_vec(), &[psdm_sim::PHOTOS])?)?;
    d.set_item("tilted", readonly(py, r.tilted.to_vec(), &[psdm_sim::TILTED])?)?;
    d.set_item("ir", readonly(py, r.ir.to_vec(), &[psdm_sim::IRS])?)?;
    d.set_item("ranges", readonly(py, r.ranges.clone(), &[r.ranges.len()])?)?;
    d.set_item("contact", r.contact)?;
    d.set_item("perception", readonly(py, perception.to_vec(), &[perception.len()])?)?;
    Ok(d)
}

/// A demonstration as a dict of arrays: time, pose, perception, motor, layout, drive.
fn demo_dict<'py>(py: Python<'py>, d: &Demonstration) -> Result<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("time", readonly(py, d.time.clone(), &[d.len()])?)?;
    out.set_item("pose", table(py, &d.pose)?)?;
    out.set_item("perception", readonly(py, d.perception_flat(), &[d.len(), d.dim()])?)?;
    out.set_item("motor", table(py, &d.motor)?)?;
    out.set_item("layout", layout_py(&d.layout))?;
    out.set_item("drive", d.drive.name())?;
    Ok(out)
}

/// A demonstration from arrays, checked (psdm_sim's `Demonstration::from_arrays`).
fn demonstration(
    perception: &Obj<'_>,
    motor: &Obj<'_>,
    pose: Option<&Obj<'_>>,
    time: Option<&Obj<'_>>,
    layout: Option<&Obj<'_>>,
    drive: &str,
) -> Result<Demonstration> {
    let (drive, layout) = (Drive::parse(drive)?, layout_opt(layout, "layout")?);
    let want: Vec<usize> = layout.iter().map(Layout::dim).collect();
    let p = floats(perception, "perception", 2, &want)?;
    let (m, pose) = (floats(motor, "motor", 2, &[2])?, pose.map(|o| floats(o, "pose", 2, &[3])).transpose()?);
    // floats checks the shape is exactly (T,).
    let time = time.map(|o| floats(o, "time", 1, &[p.1]).map(|v| v.0)).transpose()?;
    Ok(Demonstration::from_arrays(p, m, pose, time, layout, drive)?)
}

/// The checked arrays of a demonstration (psdm.Demonstration's constructor).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub fn demonstration_arrays<'py>(
    py: Python<'py>,
    perception: &Obj<'py>,
    motor: &Obj<'py>,
    pose: Option<&Obj<'py>>,
    time: Option<&Obj<'py>>,
    layout: Option<&Obj<'py>>,
    drive: &str,
) -> Result<Bound<'py, PyDict>> {
    demo_dict(py, &demonstration(perception, motor, pose, time, layout, drive)?)
}

#[pyfunction]
pub fn demonstration_csv(
    perception: &Obj<'_>,
    motor: &Obj<'_>,
    pose: &Obj<'_>,
    time: &Obj<'_>,
    layout: &Obj<'_>,
    drive: &str,
) -> Result<String> {
    Ok(demonstration(perception, motor, Some(pose), Some(time), Some(layout), drive)?.to_csv())
}

#[pyfunction]
pub fn demonstration_from_csv<'py>(py: Python<'py>, text: &str, origin: &str) -> Result<Bound<'py, PyDict>> {
    demo_dict(py, &Demonstration::from_csv(text, origin)?)
}

#[pyfunction]
pub fn csv_columns(layout: Option<&Obj<'_>>, drive: &str) -> Result<Vec<String>> {
    Ok(psdm_sim::csv_columns(&layout_opt(layout, "layout")?.unwrap_or_else(Layout::seed), Drive::parse(drive)?))
}

#[pyclass(name = "Arena", module = "psdm._psdm", frozen)]
pub struct PyArena(pub Arc<Arena>);

fn xyr(g: psdm_sim::Region) -> (f64, f64, f64) {
    (g.center[0], g.center[1], g.radius)
}

#[pymethods]
impl PyArena {
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> Result<Self> {
        Ok(PyArena(Arc::new(detach_read(py, move || Arena::load(&path))??)))
    }

    #[staticmethod]
    fn from_toml(text: &str, origin: &str) -> Result<Self> {
        Ok(PyArena(Arc::new(Arena::from_toml(text, origin)?)))
    }

    /// Everything fixed about the arena, as psdm.Arena's properties give it.
    fn info<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyDict>> {
        let (a, d) = (&self.0, PyDict::new(py));
        d.set_item("name", &a.name)?;
        d.set_item("size", (a.width, a.height))?;
        d.set_item("floor_grey", a.floor_grey)?;
        let patches: Vec<_> =
            a.patches.iter().map(|p| ((p.rect[0], p.rect[1], p.rect[2], p.rect[3]), p.grey)).collect();
        d.set_item("patches", patches)?;
        d.set_item("light", a.light.as_ref().map(|l| (l.position[0], l.position[1], l.intensity)))?;
        d.set_item(
            "beacons",
            a.beacons.iter().map(|b| (b.position[0], b.position[1], b.intensity)).collect::<Vec<_>>(),
        )?;
        d.set_item("obstacles", a.obstacles.iter().map(|v| table(py, v)).collect::<Result<Vec<_>>>()?)?;
        d.set_item("route_names", a.routes.iter().map(|r| r.name.clone()).collect::<Vec<_>>())?;
        d.set_item("home", a.home.map(xyr))?;
        d.set_item("perception_layout", layout_py(&a.body.layout))?;
        d.set_item("perception_dim", a.body.layout.dim())?;
        d.set_item("drive", a.robot.drive.name())?;
        d.set_item("motor_limits", (a.robot.max_speed_m_per_s, a.robot.turn_limit()))?;
        let scanner = a.body.scanner.as_ref();
        let angles = |v: &Vec<f64>| readonly(py, v.clone(), &[v.len()]);
        d.set_item("scan_angles", scanner.map(|s| angles(&s.angles_rad)).transpose()?)?;
        d.set_item("scan_bin_angles", scanner.map(|s| angles(&s.bin_angles_rad)).transpose()?)?;
        let config = PyDict::new(py);
        config.set_item("robot", serialised(py, &a.robot)?)?;
        config.set_item("sensors", serialised(py, &a.sensors)?)?;
        config.set_item("behaviours", serialised(py, &a.behaviours)?)?;
        config.set_item("trial", serialised(py, &a.trial)?)?;
        d.set_item("config", config)?;
        Ok(d)
    }

    fn rival_goals(&self, goal: Option<&str>) -> Result<Vec<String>> {
        Ok(self.0.rival_goals(goal.unwrap_or(psdm_sim::DEFAULT_GOAL))?)
    }

    fn waypoints<'py>(&self, py: Python<'py>, route: &str) -> Out<'py> {
        table(py, &self.0.route(route)?.waypoints)
    }

    fn goal(&self, route: &str) -> Result<(f64, f64, f64)> {
        Ok(xyr(self.0.route_goal(self.0.route(route)?)))
    }

    fn goal_region(&self, name: &str) -> Result<(f64, f64, f64)> {
        Ok(xyr(self.0.goal_region(name)?))
    }

    fn start_pose(&self, route: &str) -> Result<(f64, f64, f64)> {
        let p = psdm_sim::PurePursuit::for_arena(&self.0, self.0.route(route)?).start_pose();
        Ok((p.x, p.y, p.heading_rad))
    }

    fn floor_at(&self, x: f64, y: f64) -> f64 {
        self.0.floor_at(x, y)
    }

    fn collides(&self, at: &Obj<'_>) -> Result<bool> {
        Ok(psdm_sim::world::robot::collides(&self.0, &pose(at, "pose")?))
    }

    fn in_obstacle(&self, x: f64, y: f64) -> bool {
        self.0.world.in_obstacle(x, y)
    }

    fn sense<'py>(&self, py: Python<'py>, at: &Obj<'py>, noise: bool, seed: i128) -> Result<Bound<'py, PyDict>> {
        let (seed, p) = (convert::seed(seed, "seed")?, pose(at, "pose")?);
        let mut rng = Rng::with_stream(seed, psdm_core::rng::stream::SENSE);
        let r = psdm_sim::sense(&self.0, &p, if noise { Some(&mut rng) } else { None });
        readings(py, &r, &r.perception(&self.0.body, &self.0.sensors))
    }

    /// The teacher's log of `route`: the demonstration's arrays with reached_goal,
    /// collisions and the raw scans (None without a range finder).
    fn record<'py>(
        &self,
        py: Python<'py>,
        route: &str,
        start: Option<&Obj<'py>>,
        noise: bool,
        seed: i128,
        max_steps: Option<i128>,
    ) -> Result<Bound<'py, PyDict>> {
        let (seed, max_steps) = (convert::seed(seed, "seed")?, natural_opt(max_steps, "max_steps")?);
        let start = start.map(|s| pose(s, "start")).transpose()?;
        let (arena, r) = (self.0.clone(), self.0.route(route)?.clone());
        let rep = detach_long(py, || psdm_sim::record(&arena, &r, start, noise.then_some(seed), max_steps))?;
        let (d, t) = (demo_dict(py, &rep.demonstration)?, rep.demonstration.len());
        d.set_item("reached_goal", rep.reached_goal)?;
        d.set_item("collisions", rep.collisions)?;
        let beams = rep.scans.len() / t.max(1);
        d.set_item("scans", (!rep.scans.is_empty()).then(|| readonly(py, rep.scans, &[t, beams])).transpose()?)?;
        Ok(d)
    }

    fn perceive_scans<'py>(&self, py: Python<'py>, scans: &Obj<'py>) -> Out<'py> {
        let sc = self.0.body.scanner.as_ref().ok_or_else(|| {
            psdm_sim::SimError::argument("scans", format!("the robot of {} has no range finder", self.0.name))
        })?;
        let (v, t) = floats(scans, "scans", 2, &[])?;
        owned(py, sc.perceive(&v, t)?, &[t, sc.config.bins])
    }
}
