//! The handle behind psdm.Navigator (documented there): conversions around
//! psdm_sim::Navigator.

use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard};

use psdm_core::{Memory, Model};
use psdm_sim::navigator::file as navigator_file;
use psdm_sim::{Controller, DestinationMode, Layout, Navigator, Region, Scaler, TrainingDemo};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde_json::Value;

use crate::convert::{
    Obj, Out, PyLayout, floats, layout_of, layout_opt, layout_py, natural, owned, readonly, region, table,
};
use crate::errors::{ParameterError, Result};
use crate::json::{from_json, to_json};
use crate::lookup::PyNearest;
use crate::memories::PySdm;
use crate::threads::{detach, detach_long, detach_read, detach_steps};

/// The memory behind a memory handle (a copy).
pub fn memory_of(obj: &Obj<'_>) -> Result<Box<dyn Memory>> {
    if let Ok(t) = obj.cast::<PyNearest>() {
        return Ok(Box::new(t.get().0.lock().clone()));
    }
    if let Ok(s) = obj.cast::<PySdm>() {
        return Ok(s.get().memory());
    }
    Err(ParameterError::new_err("memory: expected a SelfOrganizingSDM, a PredictiveSDM or a NearestNeighbour").into())
}

/// Puts a fitted memory back into the handle it was copied from.
fn write_back(obj: &Obj<'_>, mem: &dyn Memory) {
    match (mem.to_model(), obj.cast::<PySdm>(), obj.cast::<PyNearest>()) {
        (Some(Model::NearestNeighbour(t)), _, Ok(o)) => *o.get().0.lock() = t,
        (Some(Model::Predictive(p)), Ok(o), _) => *o.get().mem.lock() = p,
        (Some(Model::SelfOrganizing(s)), Ok(o), _) => *o.get().mem.lock() = s.as_predictive().clone(),
        _ => {}
    }
}

/// A demonstration as psdm.Navigator.fit passes it: (perception, motor, pose or
/// None, route or None, layout or None).
type DemoArgs<'py> = (Obj<'py>, Obj<'py>, Option<Obj<'py>>, Option<String>, Option<PyLayout>);

fn training_demo(i: usize, d: DemoArgs<'_>, layout: &Layout) -> Result<TrainingDemo> {
    let (p, m, pose, route, own) = d;
    let own = own.map(|l| layout_of(l, &format!("demonstrations[{i}]: layout"))).transpose()?;
    let n = own.as_ref().map_or(layout.dim(), Layout::dim);
    let perception = floats(&p, &format!("demonstration {i}: perceptions"), 2, &[n])?.0;
    let motor = floats(&m, &format!("demonstration {i}: motors"), 2, &[2])?.0;
    let d = match pose {
        None => TrainingDemo { perception, motor, route, ..TrainingDemo::default() },
        Some(pose) => {
            let what = format!("demonstration {i}: pose");
            TrainingDemo::with_poses(perception, motor, &floats(&pose, &what, 2, &[3])?.0, route, &what)?
        }
    };
    Ok(TrainingDemo { layout: own, ..d })
}

fn scaler(center: Option<&Obj<'_>>, scale: Option<&Obj<'_>>, dim: usize, what: &str) -> Result<Scaler> {
    let c = center.map(|o| floats(o, &format!("{what}_center"), 1, &[dim])).transpose()?;
    let s = scale.map(|o| floats(o, &format!("{what}_scale"), 1, &[dim])).transpose()?;
    Ok(Scaler::new(c.map_or(vec![0.0; dim], |c| c.0), s.map_or(vec![1.0; dim], |s| s.0))?)
}

fn goal_opt(goal: Option<&Obj<'_>>) -> Result<Option<Region>> {
    goal.map(|g| region(g, "goal")).transpose()
}

#[pyclass(name = "Navigator", module = "psdm._psdm", frozen)]
pub struct PyNavigator(pub Mutex<Navigator>);

impl PyNavigator {
    pub fn lock(&self) -> MutexGuard<'_, Navigator> {
        self.0.lock().unwrap_or_else(|e| e.into_inner())
    }
    fn dim(&self) -> usize {
        self.lock().layout().dim()
    }
}

#[pymethods]
impl PyNavigator {
    #[new]
    #[allow(clippy::too_many_arguments)]
    fn new(
        memory: &Obj<'_>,
        perception_center: Option<&Obj<'_>>,
        perception_scale: Option<&Obj<'_>>,
        motor_center: Option<&Obj<'_>>,
        motor_scale: Option<&Obj<'_>>,
        context_lag: i128,
        layout: Option<&Obj<'_>>,
    ) -> Result<Self> {
        let (context_lag, mem) = (natural(context_lag, "context_lag")?, memory_of(memory)?);
        let layout = layout_opt(layout, "layout")?.unwrap_or_else(Layout::seed);
        let ps = scaler(perception_center, perception_scale, layout.dim(), "perception")?;
        let mut nav = Navigator::new(mem, ps, scaler(motor_center, motor_scale, 2, "motor")?, context_lag)?;
        nav.set_layout(layout)?;
        Ok(PyNavigator(Mutex::new(nav)))
    }

    /// `layout` None: the seed's for the memory's dimension (with `context_lag`).
    #[staticmethod]
    #[allow(clippy::too_many_arguments)]
    fn fit(
        py: Python<'_>,
        memory: &Obj<'_>,
        demos: Vec<DemoArgs<'_>>,
        epochs: i128,
        context_lag: i128,
        destination: Option<&str>,
        radius_m: Option<f64>,
        layout: Option<&Obj<'_>>,
    ) -> Result<Self> {
        let (epochs, context_lag) = (natural(epochs, "epochs")?, natural(context_lag, "context_lag")?);
        let template = memory_of(memory)?;
        let n = template.dims().0;
        let layout =
            layout_opt(layout, "layout")?.unwrap_or_else(|| Layout::for_dim(if context_lag == 0 { n } else { n / 2 }));
        let data =
            demos.into_iter().enumerate().map(|(i, d)| training_demo(i, d, &layout)).collect::<Result<Vec<_>>>()?;
        let dest = DestinationMode::chosen(destination, radius_m)?;
        let nav = detach_long(py, || Navigator::fit(template.as_ref(), &data, epochs, context_lag, dest, &layout))?;
        write_back(memory, nav.memory.as_ref());
        Ok(PyNavigator(Mutex::new(nav)))
    }

    /// The scalars and small lists: layout, context_lag, destination(s), noise floor, landmarks.
    fn info<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyDict>> {
        let (nav, d) = (self.lock(), PyDict::new(py));
        d.set_item("layout", layout_py(nav.layout()))?;
        d.set_item("context_lag", nav.context_lag())?;
        let dest = nav.destinations();
        d.set_item("destination", dest.map(|d| d.mode.name()))?;
        let list =
            dest.map(|d| d.list.iter().map(|x| (x.name.clone(), (x.center[0], x.center[1]))).collect::<Vec<_>>());
        d.set_item("destinations", list.unwrap_or_default())?;
        d.set_item("noise_floor", dest.map(|d| d.noise_floor()))?;
        if let Some(l) = nav.graph().and_then(|g| g.landmarks.as_ref()) {
            let beacons: Vec<_> = l.beacons.iter().map(|b| (b.0[0], b.0[1], b.1)).collect();
            d.set_item("landmarks", (("light", (l.light.0[0], l.light.0[1], l.light.1)), ("beacons", beacons)))?;
        }
        Ok(d)
    }

    /// "perception_center", "perception_scale", "motor_center", "motor_scale",
    /// "belief", "location_xy" or "graph_nodes", a read-only copy; None where there is none.
    fn array<'py>(&self, py: Python<'py>, name: &str) -> Result<Option<Obj<'py>>> {
        let nav = self.lock();
        let flat = |v: Vec<f64>| readonly(py, v.clone(), &[v.len()]).map(Some);
        match name {
            "perception_center" => flat(nav.perception.center.clone()),
            "perception_scale" => flat(nav.perception.scale.clone()),
            "motor_center" => flat(nav.motor.center.clone()),
            "motor_scale" => flat(nav.motor.scale.clone()),
            "belief" => Controller::belief(&*nav).map_or(Ok(None), flat),
            "location_xy" => nav.location_xy().map(|xy| readonly(py, xy.to_vec(), &[xy.len() / 2, 2])).transpose(),
            _ => nav.graph().map(|g| table(py, &g.graph.nodes.pose)).transpose(),
        }
    }

    fn set_goal(&self, goal: &Obj<'_>) -> Result<()> {
        Ok(self.lock().set_goal(&region(goal, "goal")?)?)
    }

    fn act<'py>(&self, py: Python<'py>, perception: &Obj<'py>) -> Out<'py> {
        let (p, _) = floats(perception, "perception", 1, &[self.dim()])?;
        owned(py, detach(py, || self.lock().act(&p))?.to_vec(), &[2])
    }

    fn predict<'py>(&self, py: Python<'py>, ps: &Obj<'py>, goal: Option<&Obj<'py>>) -> Out<'py> {
        let ((p, t), goal) = (floats(ps, "perceptions", 2, &[self.dim()])?, goal_opt(goal)?);
        // Navigator::predict runs on its own copy: the navigator's state is untouched.
        owned(py, detach_steps(py, t, || self.lock().predict(&p, goal.as_ref()))?, &[t, 2])
    }

    fn recall<'py>(
        &self,
        py: Python<'py>,
        ps: &Obj<'py>,
        goal: Option<&Obj<'py>>,
        k: i128,
    ) -> Result<Bound<'py, PyDict>> {
        let k = natural(k, "k")?.max(1);
        let ((p, t), goal) = (floats(ps, "perceptions", 2, &[self.dim()])?, goal_opt(goal)?);
        let nav = self.lock().clone();
        let r = detach_steps(py, t, || nav.recall_table(&p, goal.as_ref(), k))?;
        let (h, d) = (r.h, PyDict::new(py));
        d.set_item("top", owned(py, r.top, &[t, k])?)?;
        d.set_item("saliency", owned(py, r.saliency, &[t, k])?)?;
        d.set_item("where", owned(py, r.at, &[t, k, 2])?)?;
        d.set_item("weights", owned(py, r.weights, &[t, h])?)?;
        d.set_item("estimates", owned(py, r.estimates, &[t, h, 2])?)?;
        d.set_item("commands", owned(py, r.commands, &[t, 2])?)?;
        Ok(d)
    }

    fn predict_many<'py>(
        &self,
        py: Python<'py>,
        seqs: Vec<Obj<'py>>,
        goals: Option<Vec<Obj<'py>>>,
    ) -> Result<Vec<Obj<'py>>> {
        let n = self.dim();
        let seqs: Vec<_> = seqs
            .iter()
            .enumerate()
            .map(|(i, s)| floats(s, &format!("sequences[{i}]"), 2, &[n]))
            .collect::<Result<_>>()?;
        let region_at = |(i, g): (usize, &Obj<'py>)| region(g, &format!("goals[{i}]"));
        let goals: Option<Vec<Region>> = goals.map(|g| g.iter().enumerate().map(region_at).collect()).transpose()?;
        let views: Vec<&[f64]> = seqs.iter().map(|(p, _)| p.as_slice()).collect();
        let out = detach_long(py, || self.lock().predict_many(&views, goals.as_deref()))?;
        out.into_iter().zip(&seqs).map(|(o, (_, t))| owned(py, o, &[*t, 2])).collect()
    }

    fn reset(&self) {
        Controller::reset(&mut *self.lock())
    }

    /// A copy of the memory, as a memory handle.
    fn memory(&self, py: Python<'_>) -> Result<Py<PyAny>> {
        let model = self.lock().memory.to_model();
        let model = model.ok_or_else(|| ParameterError::new_err("memory: this kind has no Python class"))?;
        crate::py_model(py, model, Value::Null)
    }

    fn save(&self, py: Python<'_>, path: PathBuf, metadata: Option<&Obj<'_>>) -> Result<()> {
        let (extra, nav) = (to_json(metadata)?, self.lock().clone());
        Ok(detach(py, || navigator_file::save(&nav, &path, &extra))?)
    }

    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> Result<Self> {
        let (nav, _) = detach_read(py, move || navigator_file::load(&path))??;
        Ok(PyNavigator(Mutex::new(nav)))
    }

    #[staticmethod]
    fn load_metadata<'py>(py: Python<'py>, path: PathBuf) -> Out<'py> {
        let (_, user) = detach_read(py, move || Model::load(&path))??;
        from_json(py, user.get("extra").unwrap_or(&Value::Null))
    }
}

#[pyfunction]
pub fn address_dim(context_lag: i128, perception_dim: i128) -> Result<usize> {
    let n = natural(perception_dim, "perception_dim")?;
    if n == 0 {
        return Err(ParameterError::new_err("perception_dim: expected at least 1").into());
    }
    Ok(psdm_sim::navigator::address_dim(n, natural(context_lag, "context_lag")?))
}
