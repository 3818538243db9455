//! A demonstration: T consecutive (perception, motor) pairs, row-major, borrowed.

use crate::error::{CoreError, Result, check_finite};

/// An owned demonstration: perceptions (T x n) and motors (T x k), row-major;
/// [`Demo::new`] borrows and checks one.
pub type OwnedDemo = (Vec<f64>, Vec<f64>);

#[derive(Clone, Copy, Debug)]
pub struct Demo<'a> {
    /// T x n perceptions, row-major.
    pub perception: &'a [f64],
    /// T x k motor vectors, row-major.
    pub motor: &'a [f64],
    pub len: usize,
}

impl<'a> Demo<'a> {
    /// Builds a demonstration from row-major arrays, checking shapes and finiteness.
    /// `index` names the demonstration in error messages.
    pub fn new(perception: &'a [f64], motor: &'a [f64], n: usize, k: usize, index: usize) -> Result<Self> {
        let what = |s: &str| format!("demonstration {index}: {s}");
        if perception.len() % n != 0 {
            return Err(CoreError::dimension(
                &what("perceptions"),
                format!("rows of {n} values (input_dim)"),
                format!("{} values", perception.len()),
            ));
        }
        let len = perception.len() / n;
        if len == 0 {
            return Err(CoreError::Empty(what("no steps; a demonstration needs at least one")));
        }
        if motor.len() != len * k {
            return Err(CoreError::dimension(
                &what("motors"),
                format!("shape ({len}, {k}) to match {len} perceptions and output_dim {k}"),
                format!("{} values", motor.len()),
            ));
        }
        check_finite(&what("perceptions"), perception)?;
        check_finite(&what("motors"), motor)?;
        Ok(Demo { perception, motor, len })
    }

    pub fn p(&self, t: usize, n: usize) -> &'a [f64] {
        &self.perception[t * n..(t + 1) * n]
    }

    pub fn m(&self, t: usize, k: usize) -> &'a [f64] {
        &self.motor[t * k..(t + 1) * k]
    }
}
