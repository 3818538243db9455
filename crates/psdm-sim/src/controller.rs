//! Controllers: what drives the navigation layer. The teacher, and a memory behind
//! its perception and motor scalers (the controller that `psdm train` builds).
//!
//! A navigator can also address its memory with context: with `context_lag` L > 0
//! the memory's address is the scaled perception of now followed by the scaled
//! perception of L steps back, [p_t, p_{t-L}] (p_0 stands in while t < L), so
//! that places that look alike but were reached along different routes are
//! different addresses. This is an extension beyond the seed (docs/memories.md).

use std::collections::VecDeque;

use psdm_core::{NearestNeighbour, PredictiveSDM, SelfOrganizingSDM};

use crate::error::{Result, SimError};
use crate::robot::Pose;
use crate::sensors::{PERCEPTION_DIM, Readings};
use crate::teacher::PurePursuit;

/// What a controller sees at a step.
pub struct Observation<'a> {
    pub step: usize,
    pub pose: &'a Pose,
    pub readings: &'a Readings,
    pub perception: &'a [f64; PERCEPTION_DIM],
}

/// A navigation controller. It is consulted at every step, also when a reflex layer
/// inhibits it, so that a memory's perception history stays continuous in time.
pub trait Controller {
    /// A new trial.
    fn reset(&mut self);
    /// (speed m/s, steering rad).
    fn command(&mut self, obs: &Observation) -> Result<[f64; 2]>;
}

impl Controller for PurePursuit {
    fn reset(&mut self) {
        PurePursuit::reset(self)
    }
    fn command(&mut self, obs: &Observation) -> Result<[f64; 2]> {
        Ok(PurePursuit::command(self, obs.pose))
    }
}

/// Per-dimension affine scaling: scaled = (raw - center) / scale.
#[derive(Clone, Debug, PartialEq)]
pub struct Scaler {
    pub center: Vec<f64>,
    pub scale: Vec<f64>,
}

impl Scaler {
    pub fn identity(dim: usize) -> Scaler {
        Scaler { center: vec![0.0; dim], scale: vec![1.0; dim] }
    }

    /// Mean and standard deviation of every column of row-major `rows`; a constant
    /// column gets scale 1 (it carries no information, and must not divide by 0).
    pub fn fit(rows: &[f64], dim: usize) -> Result<Scaler> {
        let n = rows.len() / dim;
        if n == 0 || rows.len() % dim != 0 {
            return Err(SimError::argument("scaler", format!("needs rows of {dim} values, got {}", rows.len())));
        }
        let mut center = vec![0.0; dim];
        for r in rows.chunks_exact(dim) {
            for c in 0..dim {
                center[c] += r[c];
            }
        }
        center.iter_mut().for_each(|c| *c /= n as f64);
        let mut var = vec![0.0; dim];
        for r in rows.chunks_exact(dim) {
            for c in 0..dim {
                var[c] += (r[c] - center[c]).powi(2);
            }
        }
        let scale = var.iter().map(|v| (v / n as f64).sqrt()).map(|s| if s > 1e-12 { s } else { 1.0 }).collect();
        Ok(Scaler { center, scale })
    }

    pub fn new(center: Vec<f64>, scale: Vec<f64>) -> Result<Scaler> {
        if center.len() != scale.len() {
            return Err(SimError::argument("scaler", "center and scale differ in length"));
        }
        if scale.iter().any(|s| !(*s > 0.0 && s.is_finite())) || center.iter().any(|c| !c.is_finite()) {
            return Err(SimError::argument("scaler", "scales must be finite and > 0, centers finite"));
        }
        Ok(Scaler { center, scale })
    }

    pub fn forward(&self, raw: &[f64], out: &mut [f64]) {
        for i in 0..raw.len() {
            out[i] = (raw[i] - self.center[i]) / self.scale[i];
        }
    }

    /// Scales every row of a row-major block.
    pub fn forward_rows(&self, raw: &[f64]) -> Vec<f64> {
        let dim = self.center.len();
        let mut out = vec![0.0; raw.len()];
        raw.chunks(dim).zip(out.chunks_mut(dim)).for_each(|(a, b)| self.forward(a, b));
        out
    }

    pub fn inverse(&self, scaled: &[f64], out: &mut [f64]) {
        for i in 0..scaled.len() {
            out[i] = scaled[i] * self.scale[i] + self.center[i];
        }
    }
}

/// A demonstration as owned row-major (perceptions, motors).
pub type RowsPair = (Vec<f64>, Vec<f64>);

/// The navigator's scalers fitted on demonstrations (row-major perceptions with
/// PERCEPTION_DIM columns and motors with 2), and the demonstrations as the memory
/// sees them: scaled, and with `context_lag` > 0 each row followed by the scaled
/// perception `context_lag` steps back (see [`context_rows`]).
pub fn scale_demonstrations(demos: &[RowsPair], context_lag: usize) -> Result<(Scaler, Scaler, Vec<RowsPair>)> {
    let all_p: Vec<f64> = demos.iter().flat_map(|(p, _)| p.iter().copied()).collect();
    let all_m: Vec<f64> = demos.iter().flat_map(|(_, m)| m.iter().copied()).collect();
    let ps = Scaler::fit(&all_p, PERCEPTION_DIM)?;
    let ms = Scaler::fit(&all_m, 2)?;
    let scaled =
        demos.iter().map(|(p, m)| (context_rows(&ps.forward_rows(p), context_lag), ms.forward_rows(m))).collect();
    Ok((ps, ms, scaled))
}

/// The memory's address dimension for a navigator with this context lag.
pub fn address_dim(context_lag: usize) -> usize {
    if context_lag == 0 { PERCEPTION_DIM } else { 2 * PERCEPTION_DIM }
}

/// Rows [p_t, p_{t-L}] of a scaled sequence (PERCEPTION_DIM columns), with p_0 in
/// place of p_{t-L} while t < L: what the navigator builds step by step in `act`.
/// With L = 0 the rows are returned as they are.
pub fn context_rows(scaled: &[f64], lag: usize) -> Vec<f64> {
    if lag == 0 {
        return scaled.to_vec();
    }
    let n = PERCEPTION_DIM;
    let steps = scaled.len() / n;
    let mut out = Vec::with_capacity(2 * scaled.len());
    for t in 0..steps {
        let back = t.saturating_sub(lag);
        out.extend_from_slice(&scaled[t * n..(t + 1) * n]);
        out.extend_from_slice(&scaled[back * n..(back + 1) * n]);
    }
    out
}

/// The memories a navigator can drive.
#[derive(Clone, Debug)]
pub enum NavMemory {
    SelfOrganizing(SelfOrganizingSDM),
    Predictive(PredictiveSDM),
    /// The seed's straw man: the motor of the closest stored perception.
    NearestNeighbour(NearestNeighbour),
}

impl NavMemory {
    pub fn dims(&self) -> (usize, usize) {
        let c = match self {
            NavMemory::SelfOrganizing(m) => m.config(),
            NavMemory::Predictive(m) => m.config(),
            NavMemory::NearestNeighbour(t) => return (t.input_dim(), t.output_dim()),
        };
        (c.input_dim, c.output_dim)
    }
}

/// A memory behind its scalers: perception -> scaled (-> with context) -> memory ->
/// unscaled motor.
#[derive(Clone, Debug)]
pub struct Navigator {
    pub memory: NavMemory,
    pub perception: Scaler,
    pub motor: Scaler,
    context_lag: usize,
    /// The scaled perceptions of the last context_lag + 1 steps, newest first.
    recent: VecDeque<[f64; PERCEPTION_DIM]>,
    address: Vec<f64>,
    action: Vec<f64>,
}

impl Navigator {
    /// `context_lag` = 0 addresses the memory with the perception alone (the seed);
    /// L > 0 with [p_t, p_{t-L}], and then the memory's input_dim must be 2 x 16.
    pub fn new(memory: NavMemory, perception: Scaler, motor: Scaler, context_lag: usize) -> Result<Navigator> {
        let (n, k) = memory.dims();
        let want = address_dim(context_lag);
        if n != want {
            let why = if context_lag == 0 {
                format!("the robot's perception has {PERCEPTION_DIM} values")
            } else {
                format!(
                    "a navigator with context_lag {context_lag} addresses it with {want} values (the perception and the one {context_lag} steps back)"
                )
            };
            return Err(SimError::argument("memory", format!("input_dim is {n}; {why}")));
        }
        if k != 2 {
            return Err(SimError::argument(
                "memory",
                format!("output_dim is {k}; the robot takes 2 (speed, steering)"),
            ));
        }
        if perception.center.len() != PERCEPTION_DIM || motor.center.len() != k {
            return Err(SimError::argument(
                "scaler",
                format!("expected {PERCEPTION_DIM} perception and {k} motor dimensions"),
            ));
        }
        Ok(Navigator {
            memory,
            perception,
            motor,
            context_lag,
            recent: VecDeque::new(),
            address: vec![0.0; n],
            action: vec![0.0; k],
        })
    }

    pub fn context_lag(&self) -> usize {
        self.context_lag
    }

    /// The motor command for a raw perception; extends the perception history.
    pub fn act(&mut self, perception: &[f64]) -> Result<[f64; 2]> {
        if perception.len() != PERCEPTION_DIM {
            return Err(SimError::argument(
                "perception",
                format!("expected {PERCEPTION_DIM} values, got {}", perception.len()),
            ));
        }
        let n = PERCEPTION_DIM;
        let mut now = if self.recent.len() > self.context_lag {
            self.recent.pop_back().unwrap_or([0.0; PERCEPTION_DIM])
        } else {
            [0.0; PERCEPTION_DIM]
        };
        self.perception.forward(perception, &mut now);
        self.recent.push_front(now);
        self.address[..n].copy_from_slice(&now);
        if self.context_lag > 0 {
            // The oldest kept perception: L steps back once there are L + 1, else p_0.
            let back = self.recent.back().copied().unwrap_or(now);
            self.address[n..].copy_from_slice(&back);
        }
        match &mut self.memory {
            NavMemory::SelfOrganizing(m) => m.act_into(&self.address, None, &mut self.action)?,
            NavMemory::Predictive(m) => m.act_into(&self.address, None, &mut self.action)?,
            NavMemory::NearestNeighbour(t) => t.act_into(&self.address, &mut self.action)?,
        }
        let mut out = [0.0; 2];
        self.motor.inverse(&self.action, &mut out);
        Ok(out)
    }
}

impl Controller for Navigator {
    fn reset(&mut self) {
        self.recent.clear();
        match &mut self.memory {
            NavMemory::SelfOrganizing(m) => m.reset(),
            NavMemory::Predictive(m) => m.reset(),
            NavMemory::NearestNeighbour(_) => {}
        }
    }
    fn command(&mut self, obs: &Observation) -> Result<[f64; 2]> {
        self.act(obs.perception)
    }
}
