//! Model files: one safetensors file holding the arrays, with a JSON header under
//! the metadata key "psdm" (format version, kind, every parameter, schedule state,
//! and a free-form "user" object for the layers above). Never pickle.

use std::collections::HashMap;
use std::io::Write;
use std::path::Path;

use safetensors::tensor::{Dtype, SafeTensors, TensorView};
use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::config::GammaMode;
use crate::config::SdmConfig;
use crate::error::{CoreError, Result, check_finite};
use crate::memories::kanerva::KanervaSDM;
use crate::memories::nearest::NearestNeighbour;
use crate::memories::predictive::{Parts, PredictiveSDM};
use crate::memories::self_organizing::SelfOrganizingSDM;

/// The version this psdm writes; it reads every version up to this one.
pub const FORMAT_VERSION: u64 = 2;

/// The first format version whose files must carry the arrays' checksum: from 2 on
/// a header without one is refused (deleting it does not turn the check off);
/// version 1 files were written before it and load unchecked.
const CHECKSUM_FROM: u64 = 2;
const KEY: &str = "psdm";

/// A named f64 array stored beside a memory by the layers above (a navigator's
/// index, say); its tensor is named "x." + `name` in the file.
#[derive(Clone, Debug, PartialEq)]
pub struct Extra {
    pub name: String,
    pub shape: Vec<usize>,
    pub data: Vec<f64>,
}

const EXTRA_PREFIX: &str = "x.";

/// Any memory that can live in a model file.
#[derive(Clone, Debug)]
pub enum Model {
    Kanerva(KanervaSDM),
    SelfOrganizing(SelfOrganizingSDM),
    Predictive(PredictiveSDM),
    NearestNeighbour(NearestNeighbour),
}

#[derive(Serialize, Deserialize)]
struct Header {
    format_version: u64,
    /// "kind" and what that kind needs.
    #[serde(flatten)]
    body: Body,
    #[serde(default)]
    user: Value,
    /// FNV-1a (64 bits, hex) over every array: name, dtype, shape and bytes, in
    /// name order. Required from format version 2; version 1 files may lack it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    checksum: Option<String>,
}

/// The header's part that depends on the kind, tagged by "kind".
#[derive(Serialize, Deserialize)]
#[serde(tag = "kind")]
enum Body {
    #[serde(rename = "kanerva")]
    Kanerva { kanerva: KanervaParams },
    #[serde(rename = "self-organizing")]
    SelfOrganizing(SdmHeader),
    #[serde(rename = "predictive")]
    Predictive(SdmHeader),
    #[serde(rename = "nearest-neighbour")]
    NearestNeighbour { table: TableParams },
}

/// The kinds a header may name (Body's tags).
const KINDS: [&str; 4] = ["kanerva", "self-organizing", "predictive", "nearest-neighbour"];

#[derive(Serialize, Deserialize)]
struct SdmHeader {
    config: SdmConfig,
    history: usize,
    gamma_mode: GammaMode,
    state: State,
}

/// The integrity check of a file's arrays (docs/model-format.md: it catches
/// corruption, it is not a signature).
fn checksum<'a>(arrays: impl Iterator<Item = (&'a str, Dtype, &'a [usize], &'a [u8])>) -> String {
    let mut all: Vec<(&str, Dtype, &[usize], &[u8])> = arrays.collect();
    all.sort_by(|a, b| a.0.cmp(b.0));
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |bytes: &[u8]| {
        for &b in bytes {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    };
    for (name, dtype, shape, data) in all {
        eat(name.as_bytes());
        eat(format!("{dtype:?}").as_bytes());
        for d in shape {
            eat(&(*d as u64).to_le_bytes());
        }
        eat(data);
    }
    format!("{h:016x}")
}

#[derive(Serialize, Deserialize)]
struct TableParams {
    input_dim: usize,
    output_dim: usize,
    len: usize,
}

#[derive(Serialize, Deserialize)]
struct State {
    temperature: f64,
    steps_trained: u64,
    fitted: bool,
}

#[derive(Serialize, Deserialize)]
struct KanervaParams {
    locations: usize,
    address_bits: usize,
    data_bits: usize,
    radius: usize,
    seed: u64,
}

fn f64_bytes(v: &[f64]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

impl Model {
    pub fn kind(&self) -> &'static str {
        match self {
            Model::Kanerva(_) => "kanerva",
            Model::SelfOrganizing(_) => "self-organizing",
            Model::Predictive(_) => "predictive",
            Model::NearestNeighbour(_) => "nearest-neighbour",
        }
    }

    /// The model file's bytes; `user` is stored as the header's "user" object.
    pub fn to_bytes(&self, user: &Value) -> Result<Vec<u8>> {
        self.to_bytes_with(user, &[])
    }

    /// The model file's bytes with `extra` arrays stored beside the memory's.
    pub fn to_bytes_with(&self, user: &Value, extra: &[Extra]) -> Result<Vec<u8>> {
        let mut arrays: Vec<(String, Dtype, Vec<usize>, Vec<u8>)> = Vec::new();
        let body = match self {
            Model::Kanerva(k) => {
                let a: Vec<u8> = k.addresses.iter().flat_map(|x| x.to_le_bytes()).collect();
                let c: Vec<u8> = k.counters.iter().flat_map(|x| x.to_le_bytes()).collect();
                arrays.push(("addresses".into(), Dtype::U64, vec![k.locations, k.words], a));
                arrays.push(("counters".into(), Dtype::I32, vec![k.locations, k.data_bits], c));
                Body::Kanerva {
                    kanerva: KanervaParams {
                        locations: k.locations,
                        address_bits: k.address_bits,
                        data_bits: k.data_bits,
                        radius: k.radius,
                        seed: k.seed,
                    },
                }
            }
            Model::SelfOrganizing(s) => Body::SelfOrganizing(predictive_parts(&s.inner, &mut arrays)),
            Model::Predictive(p) => Body::Predictive(predictive_parts(p, &mut arrays)),
            Model::NearestNeighbour(t) => {
                arrays.push(("keys".into(), Dtype::F64, vec![t.len(), t.input_dim()], f64_bytes(t.keys())));
                arrays.push(("values".into(), Dtype::F64, vec![t.len(), t.output_dim()], f64_bytes(t.values())));
                Body::NearestNeighbour {
                    table: TableParams { input_dim: t.input_dim(), output_dim: t.output_dim(), len: t.len() },
                }
            }
        };
        let mut header = Header { format_version: FORMAT_VERSION, body, user: user.clone(), checksum: None };
        for x in extra {
            if x.shape.iter().product::<usize>() != x.data.len() {
                return Err(CoreError::ModelFile {
                    origin: "<memory>".into(),
                    reason: format!("extra array '{}': shape {:?} but {} values", x.name, x.shape, x.data.len()),
                });
            }
            arrays.push((format!("{EXTRA_PREFIX}{}", x.name), Dtype::F64, x.shape.clone(), f64_bytes(&x.data)));
        }
        header.checksum =
            Some(checksum(arrays.iter().map(|(n, d, sh, b)| (n.as_str(), *d, sh.as_slice(), b.as_slice()))));
        let json = serde_json::to_string(&header).map_err(|e| CoreError::ModelFile {
            origin: "<memory>".into(),
            reason: format!("cannot encode the header: {e}"),
        })?;
        let views: Vec<(&str, TensorView)> = arrays
            .iter()
            .map(|(name, dt, shape, data)| {
                TensorView::new(*dt, shape.clone(), data).map(|v| (name.as_str(), v)).map_err(|e| {
                    CoreError::ModelFile { origin: "<memory>".into(), reason: format!("array '{name}': {e}") }
                })
            })
            .collect::<Result<_>>()?;
        let meta = HashMap::from([(KEY.to_string(), json)]);
        safetensors::serialize(views, Some(meta))
            .map_err(|e| CoreError::ModelFile { origin: "<memory>".into(), reason: e.to_string() })
    }

    /// Reads a model from bytes; `origin` (a path) names it in errors.
    pub fn from_bytes(bytes: &[u8], origin: &str) -> Result<(Model, Value)> {
        Model::from_bytes_with(bytes, origin).map(|(m, u, _)| (m, u))
    }

    /// Reads a model and the extra arrays stored beside it.
    pub fn from_bytes_with(bytes: &[u8], origin: &str) -> Result<(Model, Value, Vec<Extra>)> {
        let bad = |reason: String| CoreError::ModelFile { origin: origin.to_string(), reason };
        let st =
            SafeTensors::deserialize(bytes).map_err(|e| bad(format!("not a safetensors file or truncated ({e})")))?;
        let (_, meta) = SafeTensors::read_metadata(bytes).map_err(|e| bad(format!("unreadable header ({e})")))?;
        let json = meta
            .metadata()
            .as_ref()
            .and_then(|m| m.get(KEY))
            .ok_or_else(|| bad("a safetensors file without a psdm header: not a psdm model".into()))?;
        let raw: Value = serde_json::from_str(json).map_err(|e| bad(format!("psdm header is not JSON ({e})")))?;
        let version = raw
            .get("format_version")
            .and_then(Value::as_u64)
            .ok_or_else(|| bad("psdm header has no integer format_version".into()))?;
        if version == 0 {
            return Err(bad("psdm header has format_version 0; psdm's model files start at 1".into()));
        }
        if version > FORMAT_VERSION {
            return Err(CoreError::ModelVersion {
                origin: origin.to_string(),
                found: version,
                supported: FORMAT_VERSION,
            });
        }
        match raw.get("kind").and_then(Value::as_str) {
            Some(k) if KINDS.contains(&k) => {}
            Some(other) => return Err(bad(format!("unknown model kind '{other}'"))),
            None => return Err(bad("psdm header has no kind".into())),
        }
        let header: Header = serde_json::from_value(raw).map_err(|e| bad(format!("psdm header: {e}")))?;
        if header.checksum.is_none() && version >= CHECKSUM_FROM {
            return Err(bad(format!(
                "psdm header (format version {version}) has no checksum: the file was edited or is not psdm's"
            )));
        }
        if let Some(want) = &header.checksum {
            let tensors = st.tensors();
            let got = checksum(tensors.iter().map(|(n, t)| (n.as_str(), t.dtype(), t.shape(), t.data())));
            if &got != want {
                return Err(bad(format!(
                    "checksum mismatch (header {want}, arrays {got}): the arrays were changed or corrupted"
                )));
            }
        }
        let array = |name: &str, dtype: Dtype, shape: &[usize]| -> Result<Vec<u8>> {
            let t = st.tensor(name).map_err(|_| bad(format!("array '{name}' is missing")))?;
            if t.dtype() != dtype || t.shape() != shape {
                return Err(bad(format!(
                    "array '{name}' is {:?} {:?}; expected {dtype:?} {shape:?}",
                    t.dtype(),
                    t.shape()
                )));
            }
            Ok(t.data().to_vec())
        };
        let f64s = |name: &str, shape: &[usize]| -> Result<Vec<f64>> {
            let b = array(name, Dtype::F64, shape)?;
            let v: Vec<f64> = b.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8]))).collect();
            check_finite(&format!("model file '{origin}': array '{name}'"), &v)?;
            Ok(v)
        };
        let model = match header.body {
            Body::Kanerva { kanerva: p } => {
                let mut k = KanervaSDM::new(p.locations, p.address_bits, p.data_bits, p.radius, p.seed)?;
                let a = array("addresses", Dtype::U64, &[p.locations, k.words])?;
                let c = array("counters", Dtype::I32, &[p.locations, p.data_bits])?;
                k.addresses = a.chunks_exact(8).map(|x| u64::from_le_bytes(x.try_into().unwrap_or([0; 8]))).collect();
                k.counters = c.chunks_exact(4).map(|x| i32::from_le_bytes(x.try_into().unwrap_or([0; 4]))).collect();
                k.written = k.counters.iter().any(|&c| c != 0);
                Model::Kanerva(k)
            }
            Body::Predictive(h) => {
                Model::Predictive(PredictiveSDM::from_parts(h.config.clone(), h.history, sdm_parts(&h, &f64s)?)?)
            }
            Body::SelfOrganizing(h) => {
                if h.history != 0 {
                    return Err(bad(format!("a self-organizing model with history {}", h.history)));
                }
                let inner = PredictiveSDM::from_parts(h.config.clone(), h.history, sdm_parts(&h, &f64s)?)?;
                Model::SelfOrganizing(SelfOrganizingSDM { inner })
            }
            Body::NearestNeighbour { table: p } => {
                let keys = f64s("keys", &[p.len, p.input_dim])?;
                let values = f64s("values", &[p.len, p.output_dim])?;
                Model::NearestNeighbour(NearestNeighbour::from_parts(p.input_dim, p.output_dim, keys, values)?)
            }
        };
        let mut extra = Vec::new();
        let mut names: Vec<String> =
            st.names().into_iter().filter(|n| n.starts_with(EXTRA_PREFIX)).map(str::to_string).collect();
        names.sort();
        for full in names {
            let t = st.tensor(&full).map_err(|e| bad(format!("array '{full}': {e}")))?;
            if t.dtype() != Dtype::F64 {
                return Err(bad(format!("array '{full}' is {:?}; expected F64", t.dtype())));
            }
            let shape = t.shape().to_vec();
            let data = f64s(&full, &shape)?;
            extra.push(Extra { name: full[EXTRA_PREFIX.len()..].to_string(), shape, data });
        }
        Ok((model, header.user, extra))
    }

    /// Writes the model atomically: to a temporary file beside `path`, then renamed.
    pub fn save(&self, path: &Path, user: &Value) -> Result<()> {
        self.save_with(path, user, &[])
    }

    /// `save` with extra arrays beside the memory's.
    pub fn save_with(&self, path: &Path, user: &Value, extra: &[Extra]) -> Result<()> {
        let bytes = self.to_bytes_with(user, extra)?;
        write_atomic(path, &bytes)
    }

    pub fn load(path: &Path) -> Result<(Model, Value)> {
        Model::load_with(path).map(|(m, u, _)| (m, u))
    }

    /// `load`, with the extra arrays stored beside the memory.
    pub fn load_with(path: &Path) -> Result<(Model, Value, Vec<Extra>)> {
        let bytes = read_bounded(path, MAX_MODEL_BYTES)
            .map_err(|e| CoreError::Io { path: path.display().to_string(), source: e })?;
        Model::from_bytes_with(&bytes, &path.display().to_string())
    }
}

fn predictive_parts(p: &PredictiveSDM, arrays: &mut Vec<(String, Dtype, Vec<usize>, Vec<u8>)>) -> SdmHeader {
    let c = &p.cfg;
    let (m, n, k, h) = (c.locations, c.input_dim, c.output_dim, p.history + 1);
    arrays.push(("addresses".into(), Dtype::F64, vec![m, n], f64_bytes(&p.w)));
    arrays.push(("counts".into(), Dtype::F64, vec![m], f64_bytes(&p.counts)));
    arrays.push(("banks".into(), Dtype::F64, vec![h, m, k], f64_bytes(&p.banks)));
    arrays.push(("gamma".into(), Dtype::F64, vec![h], f64_bytes(&p.gamma)));
    SdmHeader {
        config: c.clone(),
        history: p.history,
        gamma_mode: p.gamma_mode,
        state: State { temperature: p.temperature, steps_trained: p.steps_trained, fitted: p.fitted },
    }
}

/// Reads a named f64 array of a given shape from the file.
type ReadF64s<'a> = &'a dyn Fn(&str, &[usize]) -> Result<Vec<f64>>;

/// The arrays of an SDM's header, read by `f64s` (name, shape).
fn sdm_parts(h: &SdmHeader, f64s: ReadF64s<'_>) -> Result<Parts> {
    let (m, n, k, b) = (h.config.locations, h.config.input_dim, h.config.output_dim, h.history + 1);
    Ok(Parts {
        w: f64s("addresses", &[m, n])?,
        counts: f64s("counts", &[m])?,
        banks: f64s("banks", &[b, m, k])?,
        gamma_mode: h.gamma_mode,
        gamma: f64s("gamma", &[b])?,
        temperature: h.state.temperature,
        steps_trained: h.state.steps_trained,
        fitted: h.state.fitted,
    })
}

/// The bytes of `path`, which must be a regular file of at most `limit` bytes: a
/// FIFO would block the read (and Ctrl-C with it), a device such as /dev/zero would
/// never end. Shared by every reader of user files (arenas, logs, model files).
pub fn read_bounded(path: &Path, limit: u64) -> std::io::Result<Vec<u8>> {
    use std::io::{Error, ErrorKind, Read};
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(Error::new(ErrorKind::InvalidInput, "not a regular file (a FIFO, a device or a directory)"));
    }
    if meta.len() > limit {
        return Err(Error::new(
            ErrorKind::InvalidData,
            format!("{} bytes, more than the {limit} this file may hold", meta.len()),
        ));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    std::fs::File::open(path)?.take(limit + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(Error::new(ErrorKind::InvalidData, format!("grew past {limit} bytes while it was read")));
    }
    Ok(bytes)
}

/// [`read_bounded`] as UTF-8 text (a leading byte-order mark dropped, as
/// spreadsheets write one).
pub fn read_text_bounded(path: &Path, limit: u64) -> std::io::Result<String> {
    let text = String::from_utf8(read_bounded(path, limit)?)
        .map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidData, e))?;
    Ok(match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_string(),
        None => text,
    })
}

/// The largest model file psdm reads (64 GiB: far above any memory it can train).
pub const MAX_MODEL_BYTES: u64 = 64 << 30;

/// Writes `bytes` to `path` so that a reader sees the old file or the whole new
/// one, never a part: a temporary file in the same directory, synced, then renamed.
/// A `path` that is a symbolic link is written through (the file it points to is
/// replaced, the link stays). The temporary name is unique per process and call,
/// so threads saving to one path do not share it.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    static CALLS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let io = |e: std::io::Error| CoreError::Io { path: path.display().to_string(), source: e };
    let linked = std::fs::symlink_metadata(path).map(|m| m.file_type().is_symlink()).unwrap_or(false);
    let resolved = if linked { std::fs::canonicalize(path).ok() } else { None };
    let path = resolved.as_deref().unwrap_or(path);
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let tmp = dir.join(format!(".{name}.tmp-{}-{call}", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(io)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn memory() -> PredictiveSDM {
        let cfg = SdmConfig { locations: 8, input_dim: 3, ..SdmConfig::default() };
        PredictiveSDM::new(cfg, 2, crate::Gamma::Uniform).unwrap()
    }

    /// The offset of the first data byte: 8 bytes of header length, then the header.
    fn data_start(bytes: &[u8]) -> usize {
        8 + u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize
    }

    #[test]
    fn a_flipped_data_byte_is_a_checksum_mismatch() {
        let mut bytes = Model::Predictive(memory()).to_bytes(&Value::Null).unwrap();
        assert!(Model::from_bytes(&bytes, "f").is_ok());
        let at = data_start(&bytes) + 17;
        bytes[at] ^= 0x40;
        let e = Model::from_bytes(&bytes, "f").unwrap_err().to_string();
        assert!(e.contains("model file 'f'") && e.contains("checksum mismatch"), "{e}");
    }

    #[test]
    fn a_non_finite_array_is_refused_by_name() {
        let mut m = memory();
        m.w[5] = f64::NAN;
        let bytes = Model::Predictive(m).to_bytes(&Value::Null).unwrap();
        match Model::from_bytes(&bytes, "f").unwrap_err() {
            CoreError::NonFinite { what, index, .. } => {
                assert_eq!(what, "model file 'f': array 'addresses'");
                assert_eq!(index, 5);
            }
            other => panic!("{other}"),
        }
    }

    /// The header with `edit` applied to its JSON, re-signed: what a hand-edited file holds.
    fn with_header(edit: impl Fn(&mut Value)) -> Vec<u8> {
        let bytes = Model::Predictive(memory()).to_bytes(&Value::Null).unwrap();
        let st = SafeTensors::deserialize(&bytes).unwrap();
        let (_, meta) = SafeTensors::read_metadata(&bytes).unwrap();
        let mut header: Value = serde_json::from_str(&meta.metadata().as_ref().unwrap()[KEY]).unwrap();
        edit(&mut header);
        let views: Vec<(String, TensorView)> = st.tensors();
        let meta = HashMap::from([(KEY.to_string(), header.to_string())]);
        safetensors::serialize(views, Some(meta)).unwrap()
    }

    #[test]
    fn the_header_needs_what_its_kind_needs() {
        let e = Model::from_bytes(&with_header(|h| h["kind"] = "walker".into()), "f").unwrap_err().to_string();
        assert_eq!(e, "model file 'f': unknown model kind 'walker'");
        let e = Model::from_bytes(&with_header(|h| h["kind"] = Value::Null), "f").unwrap_err().to_string();
        assert_eq!(e, "model file 'f': psdm header has no kind");
        let drop_config = |h: &mut Value| {
            h.as_object_mut().unwrap().remove("config");
        };
        let e = Model::from_bytes(&with_header(drop_config), "f").unwrap_err().to_string();
        assert!(e.contains("psdm header: missing field `config`"), "{e}");
        // A predictive header read as a lookup table's lacks the table's parameters.
        let e = Model::from_bytes(&with_header(|h| h["kind"] = "nearest-neighbour".into()), "f");
        assert!(e.unwrap_err().to_string().contains("missing field `table`"));
    }

    #[test]
    fn extra_arrays_round_trip_under_the_checksum() {
        let x = Extra { name: "destination.0".into(), shape: vec![2, 2], data: vec![1.0, 2.0, 3.0, 4.0] };
        let bytes = Model::Predictive(memory()).to_bytes_with(&Value::Null, std::slice::from_ref(&x)).unwrap();
        let (_, _, back) = Model::from_bytes_with(&bytes, "f").unwrap();
        assert_eq!(back, vec![x]);
    }
}
