//! Per-dimension affine scaling of perceptions and motors, fitted on demonstrations.

use crate::error::{Result, SimError};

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

    /// Mean and standard deviation of every column of row-major `rows` (`what`
    /// names them in errors); a constant column gets scale 1 (it carries no
    /// information, and must not divide by 0). Values so large that the mean or
    /// the spread overflows (|x| near 1e154 and beyond) are refused: every later
    /// step would be NaN.
    pub fn fit(rows: &[f64], dim: usize, what: &str) -> Result<Scaler> {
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
        let scale: Vec<f64> =
            var.iter().map(|v| (v / n as f64).sqrt()).map(|s| if s > 1e-12 { s } else { 1.0 }).collect();
        if let Some(c) = (0..dim).find(|&c| !(center[c].is_finite() && scale[c].is_finite())) {
            let why = if rows.chunks_exact(dim).any(|r| !r[c].is_finite()) {
                "holds NaN or infinity".to_string()
            } else {
                format!("has values too large to scale (mean {:e}, spread {:e})", center[c], scale[c])
            };
            return Err(SimError::argument(what, format!("column {c} {why}")));
        }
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
