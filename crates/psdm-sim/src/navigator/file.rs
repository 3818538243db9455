//! A navigator in a model file: the memory as psdm-core writes it, and the
//! navigator's own header (scalers, context lag, destinations) under the file's
//! user metadata "navigator", and the destinations' training perceptions as the
//! arrays "x.destination.G", and where each location was learned in "x.location_xy"
//! (docs/model-format.md).

use std::path::Path;

use psdm_core::{CoreError, Extra, Model};

use serde_json::{Value, json};

use crate::world::body::{Group, Layout};

use crate::control::demo::rows;
use crate::error::Result;
use crate::navigator::destination::{Destination, DestinationConfig};
use crate::navigator::landmarks::{Landmarks, SensorModel, Source};
use crate::navigator::route_graph::{GraphConfig, Nodes};
use crate::navigator::scaler::Scaler;
use crate::navigator::{DestinationMode, DestinationSetup, Navigator};

fn scaler_json(s: &Scaler) -> Value {
    json!({"center": s.center, "scale": s.scale})
}

/// The header a navigator writes beside its memory.
pub fn header(nav: &Navigator) -> Value {
    let mut h = json!({
        "perception": scaler_json(&nav.perception),
        "motor": scaler_json(&nav.motor),
        "context_lag": nav.context_lag(),
        "layout": nav.layout(),
    });
    if let Some(d) = nav.destinations() {
        let list: Vec<Value> =
            d.list.iter().map(|x| json!({"name": x.name, "center": x.center, "ends": x.ends})).collect();
        h["destinations"] = json!({
            "mode": d.mode.name(),
            "list": list,
            "radius_m": d.config.radius_m,
            "code_scale": d.config.code_scale,
            "noise_quantile": d.config.noise_quantile,
            "cap": d.config.cap,
            "sharpness": d.config.sharpness,
            "recognise_steps": d.config.recognise_steps,
            "noise_floor": d.noise_floor(),
        });
    }
    if let Some(g) = nav.graph() {
        let c = &g.graph.config;
        h["graph"] = json!({
            "node_spacing_m": c.node_spacing_m,
            "join_radius_m": c.join_radius_m,
            "join_heading_rad": c.join_heading_rad,
            "turn_cost_m_per_rad": c.turn_cost_m_per_rad,
            "hop_radius_m": c.hop_radius_m,
            "hop_cost_factor": c.hop_cost_factor,
            "avoid_radius_m": c.avoid_radius_m,
            "lookahead_m": c.lookahead_m,
            "particles": c.particles,
            "match_radius_m": c.match_radius_m,
            "match_heading_rad": c.match_heading_rad,
            "confidence": c.confidence,
            "cluster_radius_m": c.cluster_radius_m,
            "cluster_heading_rad": c.cluster_heading_rad,
            "landmarks": g.landmarks.as_ref().map_or(Value::Null, landmarks_json),
        });
    }
    h
}

/// The fitted landmarks: each source as [x, y, intensity]; an RMS that the fit
/// could not give (NaN) is null.
fn landmarks_json(l: &Landmarks) -> Value {
    let source = |s: &Source| json!([s.0[0], s.0[1], s.1]);
    let rms = |v: f64| if v.is_finite() { json!(v) } else { Value::Null };
    json!({
        "light": source(&l.light),
        "beacons": l.beacons.iter().map(source).collect::<Vec<_>>(),
        "rms_photo": rms(l.rms_photo),
        "rms_ir": rms(l.rms_ir),
    })
}

/// [`landmarks_json`] read back; `bad` names what is wrong.
fn landmarks_of(
    v: &Value,
    model: SensorModel,
    bad: impl Fn(String) -> CoreError,
) -> std::result::Result<Landmarks, CoreError> {
    let source = |s: &Value| -> Option<Source> {
        let a: [f64; 3] = serde_json::from_value(s.clone()).ok()?;
        (a.iter().all(|x| x.is_finite()) && a[2] >= 0.0).then_some(([a[0], a[1]], a[2]))
    };
    let light = v
        .get("light")
        .and_then(source)
        .ok_or_else(|| bad("navigator.graph.landmarks.light is not [x, y, intensity >= 0]".into()))?;
    let beacons = v
        .get("beacons")
        .and_then(Value::as_array)
        .and_then(|b| b.iter().map(source).collect::<Option<Vec<_>>>())
        .ok_or_else(|| bad("navigator.graph.landmarks.beacons is not a list of [x, y, intensity >= 0]".into()))?;
    let rms = |k: &str| -> std::result::Result<f64, CoreError> {
        match v.get(k) {
            Some(Value::Null) => Ok(f64::NAN),
            Some(x) => x
                .as_f64()
                .filter(|r| *r >= 0.0)
                .ok_or_else(|| bad(format!("navigator.graph.landmarks.{k} is not a number >= 0 or null"))),
            None => Err(bad(format!("navigator.graph.landmarks.{k} is missing"))),
        }
    };
    Ok(Landmarks { model, light, beacons, rms_photo: rms("rms_photo")?, rms_ir: rms("rms_ir")? })
}

/// The arrays of the route graph's nodes: name, columns (0: the perception's).
const GRAPH_ARRAYS: [(&str, usize); 5] =
    [("graph.pose", 3), ("graph.perception", 0), ("graph.motor", 2), ("graph.demo", 1), ("graph.destination", 1)];

fn graph_arrays(n: &Nodes) -> Vec<Extra> {
    let k = n.len();
    let data: [Vec<f64>; 5] = [
        n.pose.iter().flatten().copied().collect(),
        n.perception.clone(),
        n.motor.iter().flatten().copied().collect(),
        n.demo.iter().map(|&d| d as f64).collect(),
        n.destination.iter().map(|&d| d as f64).collect(),
    ];
    GRAPH_ARRAYS
        .iter()
        .zip(data)
        .map(|(&(name, cols), data)| Extra {
            name: name.into(),
            shape: vec![k, if cols == 0 { n.dim } else { cols }],
            data,
        })
        .collect()
}

/// The array of where each location was learned (m x 2).
const LOCATION_XY: &str = "location_xy";

/// Saves the navigator (atomically); `extra` is stored beside its header.
pub fn save(nav: &Navigator, path: &Path, extra: &Value) -> Result<()> {
    let model = nav.memory.to_model().ok_or_else(|| {
        crate::error::SimError::argument(
            "memory",
            format!("a memory of kind '{}' has no model-file form and cannot be saved", nav.memory.kind()),
        )
    })?;
    let dim = nav.layout().dim();
    let mut arrays: Vec<Extra> = nav
        .destinations()
        .map(|d| {
            d.index()
                .iter()
                .enumerate()
                .map(|(g, rows)| Extra {
                    name: format!("destination.{g}"),
                    shape: vec![rows.len() / dim, dim],
                    data: rows.clone(),
                })
                .collect()
        })
        .unwrap_or_default();
    if let Some(g) = nav.graph() {
        arrays.extend(graph_arrays(&g.graph.nodes));
    }
    if let Some(xy) = nav.location_xy() {
        arrays.push(Extra { name: LOCATION_XY.into(), shape: vec![xy.len() / 2, 2], data: xy.to_vec() });
    }
    Ok(model.save_with(path, &json!({"navigator": header(nav), "extra": extra}), &arrays)?)
}

/// Loads a navigator saved by [`save`]; returns it and the stored `extra`.
pub fn load(path: &Path) -> Result<(Navigator, Value)> {
    let bytes = psdm_core::file::read_bounded(path, psdm_core::file::MAX_MODEL_BYTES)
        .map_err(|e| CoreError::Io { path: path.display().to_string(), source: e })?;
    from_bytes(&bytes, &path.display().to_string())
}

/// [`load`] from the bytes of a model file; `origin` names it in errors.
pub fn from_bytes(bytes: &[u8], origin: &str) -> Result<(Navigator, Value)> {
    let bad = |reason: String| CoreError::ModelFile { origin: origin.to_string(), reason };
    let (model, user, arrays) = Model::from_bytes_with(bytes, origin)?;
    let nav = user.get("navigator").ok_or_else(|| bad("holds a memory without navigator scalers".into()))?;
    let scaler = |what: &str| -> Result<Scaler> {
        let get = |k: &str| -> std::result::Result<Vec<f64>, CoreError> {
            serde_json::from_value(nav.get(what).and_then(|v| v.get(k)).cloned().unwrap_or(Value::Null))
                .map_err(|_| bad(format!("navigator metadata: {what}.{k} is missing or not a list of numbers")))
        };
        Scaler::new(get("center")?, get("scale")?).map_err(|e| bad(e.to_string()).into())
    };
    let (ps, ms) = (scaler("perception")?, scaler("motor")?);
    let dim = ps.center.len();
    // Files written before bodies were data have no layout: the one of their dim.
    let layout = match nav.get("layout") {
        None => Layout::for_dim(dim),
        Some(v) => serde_json::from_value::<Vec<Group>>(v.clone())
            .ok()
            .and_then(|groups| Layout::new(groups).ok())
            .filter(|l| l.dim() == dim)
            .ok_or_else(|| bad(format!("navigator.layout is not a list of contiguous groups (name, start, stop, unit) of {dim} values in all")))?,
    };
    // Files written before the context address have no "context_lag": 0.
    let lag = match nav.get("context_lag") {
        None => 0,
        Some(v) => v
            .as_u64()
            .map(|l| l as usize)
            .ok_or_else(|| bad("navigator.context_lag is not a non-negative integer".into()))?,
    };
    let mem = model.into_memory(origin)?;
    let nav_header_graph = nav.get("graph").cloned();
    let built = match nav.get("destinations") {
        None => Navigator::new(mem, ps, ms, lag),
        Some(d) => {
            let num = |k: &str| -> std::result::Result<f64, CoreError> {
                d.get(k)
                    .and_then(Value::as_f64)
                    .ok_or_else(|| bad(format!("navigator.destinations.{k} is not a number")))
            };
            let mode = d
                .get("mode")
                .and_then(Value::as_str)
                .ok_or_else(|| bad("navigator.destinations.mode is not a string".into()))?;
            let mode = DestinationMode::parse(mode).map_err(|e| bad(e.to_string()))?;
            let list: Vec<Destination> = d
                .get("list")
                .and_then(Value::as_array)
                .ok_or_else(|| bad("navigator.destinations.list is not a list".into()))?
                .iter()
                .map(|x| {
                    let name = x.get("name").and_then(Value::as_str);
                    let c: Option<[f64; 2]> = x.get("center").and_then(|c| serde_json::from_value(c.clone()).ok());
                    let e: Option<Vec<[f64; 2]>> = x.get("ends").and_then(|e| serde_json::from_value(e.clone()).ok());
                    match (name, c, e) {
                        (Some(n), Some(center), Some(ends)) if !ends.is_empty() => {
                            Ok(Destination { name: n.to_string(), center, ends })
                        }
                        _ => Err(bad("navigator.destinations.list: an entry without name, center and ends".into())),
                    }
                })
                .collect::<std::result::Result<_, _>>()?;
            let config =
                DestinationConfig {
                    radius_m: num("radius_m")?,
                    code_scale: num("code_scale")?,
                    noise_quantile: num("noise_quantile")?,
                    cap: num("cap")?,
                    sharpness: num("sharpness")?,
                    // Files written before the recognise baseline have none: the default.
                    recognise_steps: match d.get("recognise_steps") {
                        None => DestinationConfig::default().recognise_steps,
                        Some(v) => v.as_u64().filter(|&n| (1..=1_000_000).contains(&n)).ok_or_else(|| {
                            bad("navigator.destinations.recognise_steps: expected an integer >= 1".into())
                        })? as usize,
                    },
                };
            let mut index = Vec::with_capacity(list.len());
            for g in 0..list.len() {
                let name = format!("destination.{g}");
                let a = arrays
                    .iter()
                    .find(|a| a.name == name)
                    .ok_or_else(|| bad(format!("array 'x.{name}' (destination {g}'s perceptions) is missing")))?;
                if a.shape.len() != 2 || a.shape[1] != dim {
                    return Err(bad(format!("array 'x.{name}' has shape {:?}; expected (N, {dim})", a.shape)).into());
                }
                index.push(a.data.clone());
            }
            let setup = DestinationSetup { mode, list, config, index, noise_floor: num("noise_floor")? };
            Navigator::with_destinations(mem, (ps, ms), lag, setup)
        }
    };
    let mut nav = built.map_err(|e| bad(e.to_string()))?;
    nav.set_layout(layout.clone()).map_err(|e| bad(e.to_string()))?;
    // Files written before the replay have no positions of the locations.
    if let Some(a) = arrays.iter().find(|a| a.name == LOCATION_XY) {
        if a.shape != [nav.locations(), 2] {
            return Err(bad(format!(
                "array 'x.{LOCATION_XY}' has shape {:?}; expected ({}, 2)",
                a.shape,
                nav.locations()
            ))
            .into());
        }
        nav.set_location_xy(Some(a.data.clone())).map_err(|e| bad(e.to_string()))?;
    }
    if let Some(g) = nav_header_graph {
        let num = |k: &str| -> std::result::Result<f64, CoreError> {
            g.get(k).and_then(Value::as_f64).ok_or_else(|| bad(format!("navigator.graph.{k} is not a number")))
        };
        let particles = g
            .get("particles")
            .and_then(Value::as_u64)
            .ok_or_else(|| bad("navigator.graph.particles is not a whole number".into()))?;
        let config = GraphConfig {
            node_spacing_m: num("node_spacing_m")?,
            join_radius_m: num("join_radius_m")?,
            join_heading_rad: num("join_heading_rad")?,
            turn_cost_m_per_rad: num("turn_cost_m_per_rad")?,
            hop_radius_m: num("hop_radius_m")?,
            hop_cost_factor: num("hop_cost_factor")?,
            avoid_radius_m: num("avoid_radius_m")?,
            lookahead_m: num("lookahead_m")?,
            particles: usize::try_from(particles).unwrap_or(usize::MAX),
            match_radius_m: num("match_radius_m")?,
            match_heading_rad: num("match_heading_rad")?,
            confidence: num("confidence")?,
            cluster_radius_m: num("cluster_radius_m")?,
            cluster_heading_rad: num("cluster_heading_rad")?,
        };
        let mut cols: Vec<&[f64]> = Vec::new();
        let mut k = None;
        for (name, c) in GRAPH_ARRAYS {
            let c = if c == 0 { dim } else { c };
            let a = arrays
                .iter()
                .find(|a| a.name == name)
                .ok_or_else(|| bad(format!("array 'x.{name}' (the route graph) is missing")))?;
            let rows = a.shape.first().copied().unwrap_or(0);
            if a.shape != [rows, c] || k.is_some_and(|k| k != rows) {
                return Err(bad(format!(
                    "array 'x.{name}' has shape {:?}; expected (N, {c}), N as the others",
                    a.shape
                ))
                .into());
            }
            k = Some(rows);
            cols.push(&a.data);
        }
        let index = |v: f64, what: &str| -> std::result::Result<usize, CoreError> {
            if v >= 0.0 && v.fract() == 0.0 && v < u32::MAX as f64 {
                Ok(v as usize)
            } else {
                Err(bad(format!("array 'x.graph.{what}' holds {v}; expected whole numbers >= 0")))
            }
        };
        let nodes = Nodes {
            pose: rows(cols[0]),
            perception: cols[1].to_vec(),
            dim,
            motor: rows(cols[2]),
            demo: cols[3].iter().map(|&v| index(v, "demo")).collect::<std::result::Result<_, _>>()?,
            destination: cols[4].iter().map(|&v| index(v, "destination")).collect::<std::result::Result<_, _>>()?,
        };
        let landmarks = match (g.get("landmarks"), SensorModel::seed(&layout)) {
            (None, _) => return Err(bad("navigator.graph.landmarks is missing".into()).into()),
            (Some(Value::Null), _) => None,
            (Some(_), None) => {
                let msg = format!(
                    "navigator.graph.landmarks is given, but perceptions {} have no photoreceptors and IR receivers to place them",
                    layout.describe()
                );
                return Err(bad(msg).into());
            }
            (Some(l), Some(model)) => Some(landmarks_of(l, model, bad)?),
        };
        nav.set_graph(nodes, config, landmarks).map_err(|e| bad(e.to_string()))?;
    } else if nav.destinations().is_some_and(|d| d.mode == DestinationMode::Graph) {
        return Err(bad("a graph navigator without navigator.graph".into()).into());
    }
    Ok((nav, user.get("extra").cloned().unwrap_or(Value::Null)))
}
