//! The memory's address, built by one builder both when the navigator is fitted
//! (every step of a demonstration) and when it acts (one step at a time), so the
//! two agree bit for bit by construction:
//! - the scaled perception p_t (always);
//! - with `context_lag` L > 0, the scaled perception of L steps back, p_{t-L}
//!   (p_0 while t < L): the context address, beyond the seed;
//! - with destinations, one value per destination: the code the navigator writes
//!   (at fit time, `code_scale` times the one-hot code of the demonstration's
//!   destination).

use std::collections::VecDeque;

/// The address's length for a navigator of perceptions of `perception_dim`
/// values with this context lag and no destinations; destinations add one value
/// each.
pub fn address_dim(perception_dim: usize, context_lag: usize) -> usize {
    if context_lag == 0 { perception_dim } else { 2 * perception_dim }
}

/// The address of the current step, and the perceptions it needs of the past.
#[derive(Clone, Debug)]
pub struct Address {
    dim: usize,
    lag: usize,
    /// The scaled perceptions of the last lag + 1 steps, newest first.
    recent: VecDeque<Vec<f64>>,
    value: Vec<f64>,
}

impl Address {
    /// A builder for addresses of `address_dim(perception_dim, context_lag) + codes` values.
    pub fn new(perception_dim: usize, context_lag: usize, codes: usize) -> Address {
        Address {
            dim: perception_dim,
            lag: context_lag,
            recent: VecDeque::new(),
            value: vec![0.0; address_dim(perception_dim, context_lag) + codes],
        }
    }

    /// Forgets the past perceptions (a new trial or demonstration).
    pub fn reset(&mut self) {
        self.recent.clear();
    }

    /// Where the destination code starts in the address.
    pub fn code_start(&self) -> usize {
        address_dim(self.dim, self.lag)
    }

    /// Takes the step's scaled perception: the address's perception and context
    /// are set, its code is left as the last step wrote it.
    pub fn push(&mut self, scaled: &[f64]) {
        let n = self.dim;
        debug_assert_eq!(scaled.len(), n);
        let mut slot =
            if self.recent.len() > self.lag { self.recent.pop_back().unwrap_or_default() } else { Vec::new() };
        slot.clear();
        slot.extend_from_slice(scaled);
        self.recent.push_front(slot);
        self.value[..n].copy_from_slice(scaled);
        if self.lag > 0 {
            // The oldest kept perception: L steps back once there are L + 1, else p_0.
            let back = self.recent.back().map_or(scaled, Vec::as_slice);
            self.value[n..2 * n].copy_from_slice(back);
        }
    }

    /// The destination code's values, to be written by the caller.
    pub fn code_mut(&mut self) -> &mut [f64] {
        let start = self.code_start();
        &mut self.value[start..]
    }

    /// The whole address of the step.
    pub fn value(&self) -> &[f64] {
        &self.value
    }

    /// The addresses of every step of a scaled sequence (rows of the perception dim),
    /// from an empty past, with the code `code` (destination g of the codes,
    /// times `scale`; None: no code values), one row per step.
    pub fn rows(&mut self, scaled: &[f64], code: Option<(usize, f64)>) -> Vec<f64> {
        self.reset();
        let steps = scaled.len() / self.dim;
        let mut out = Vec::with_capacity(steps * self.value.len());
        for row in scaled.chunks_exact(self.dim) {
            self.push(row);
            if let Some((g, scale)) = code {
                for (h, c) in self.code_mut().iter_mut().enumerate() {
                    *c = if h == g { scale } else { 0.0 };
                }
            }
            out.extend_from_slice(&self.value);
        }
        self.reset();
        out
    }
}
