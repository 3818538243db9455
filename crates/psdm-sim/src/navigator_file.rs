//! A navigator in a model file: the memory as psdm-core writes it, and the
//! navigator's own header (scalers, context lag, destinations) under the file's
//! user metadata "navigator", and the destinations' training perceptions as the
//! arrays "x.destination.G", and where each location was learned in "x.location_xy"
//! (docs/model-format.md).

use std::path::Path;

use psdm_core::{CoreError, Extra, Model};

use crate::body::PERCEPTION_DIM;
use serde_json::{Value, json};

use crate::destination::{Destination, DestinationConfig};
use crate::error::Result;
use crate::navigator::{DestinationMode, DestinationSetup, NavMemory, Navigator};
use crate::scaler::Scaler;

fn scaler_json(s: &Scaler) -> Value {
    json!({"center": s.center, "scale": s.scale})
}

/// The header a navigator writes beside its memory.
pub fn header(nav: &Navigator) -> Value {
    let mut h = json!({
        "perception": scaler_json(&nav.perception),
        "motor": scaler_json(&nav.motor),
        "context_lag": nav.context_lag(),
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
            "noise_floor": d.noise_floor(),
        });
    }
    h
}

/// The array of where each location was learned (m x 2).
const LOCATION_XY: &str = "location_xy";

/// Saves the navigator (atomically); `extra` is stored beside its header.
pub fn save(nav: &Navigator, path: &Path, extra: &Value) -> Result<()> {
    let model = match &nav.memory {
        NavMemory::Predictive(p) => Model::Predictive(p.clone()),
        NavMemory::SelfOrganizing(s) => Model::SelfOrganizing(s.clone()),
        NavMemory::NearestNeighbour(t) => Model::NearestNeighbour(t.clone()),
    };
    let mut arrays: Vec<Extra> = nav
        .destinations()
        .map(|d| {
            d.index()
                .iter()
                .enumerate()
                .map(|(g, rows)| Extra {
                    name: format!("destination.{g}"),
                    shape: vec![rows.len() / PERCEPTION_DIM, PERCEPTION_DIM],
                    data: rows.clone(),
                })
                .collect()
        })
        .unwrap_or_default();
    if let Some(xy) = nav.location_xy() {
        arrays.push(Extra { name: LOCATION_XY.into(), shape: vec![xy.len() / 2, 2], data: xy.to_vec() });
    }
    Ok(model.save_with(path, &json!({"navigator": header(nav), "extra": extra}), &arrays)?)
}

/// Loads a navigator saved by [`save`]; returns it and the stored `extra`.
pub fn load(path: &Path) -> Result<(Navigator, Value)> {
    let bytes = psdm_core::model_file::read_bounded(path, psdm_core::model_file::MAX_MODEL_BYTES)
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
    // Files written before the context address have no "context_lag": 0.
    let lag = match nav.get("context_lag") {
        None => 0,
        Some(v) => v
            .as_u64()
            .map(|l| l as usize)
            .ok_or_else(|| bad("navigator.context_lag is not a non-negative integer".into()))?,
    };
    let mem = match model {
        Model::Predictive(p) => NavMemory::Predictive(p),
        Model::SelfOrganizing(s) => NavMemory::SelfOrganizing(s),
        Model::NearestNeighbour(t) => NavMemory::NearestNeighbour(t),
        Model::Kanerva(_) => return Err(bad("a KanervaSDM cannot drive the robot".into()).into()),
    };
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
            let config = DestinationConfig {
                radius_m: num("radius_m")?,
                code_scale: num("code_scale")?,
                noise_quantile: num("noise_quantile")?,
                cap: num("cap")?,
                sharpness: num("sharpness")?,
            };
            let mut index = Vec::with_capacity(list.len());
            for g in 0..list.len() {
                let name = format!("destination.{g}");
                let a = arrays
                    .iter()
                    .find(|a| a.name == name)
                    .ok_or_else(|| bad(format!("array 'x.{name}' (destination {g}'s perceptions) is missing")))?;
                if a.shape.len() != 2 || a.shape[1] != PERCEPTION_DIM {
                    return Err(bad(format!("array 'x.{name}' has shape {:?}; expected (N, 16)", a.shape)).into());
                }
                index.push(a.data.clone());
            }
            let setup = DestinationSetup { mode, list, config, index, noise_floor: num("noise_floor")? };
            Navigator::with_destinations(mem, (ps, ms), lag, setup)
        }
    };
    let mut nav = built.map_err(|e| bad(e.to_string()))?;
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
    Ok((nav, user.get("extra").cloned().unwrap_or(Value::Null)))
}
