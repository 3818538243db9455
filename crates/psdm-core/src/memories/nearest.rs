//! The seed's straw man (section 2): a nearest-neighbour lookup table that stores
//! every training pair and answers with the motor vector of the closest stored
//! perception (Euclidean; ties go to the earliest stored pair).

use rayon::prelude::*;

use crate::demo::Demo;
use crate::error::{CoreError, Result, check_finite, check_len};
use crate::kernels::index::{KdTree, LazyIndex};
use crate::kernels::saliency::{CHUNK, parallel, squared_distance};

/// A lookup table's sizes and the pairs it holds ([`NearestNeighbour::info`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct NearestInfo {
    pub input_dim: usize,
    pub output_dim: usize,
    pub stored: usize,
}

#[derive(Debug)]
pub struct NearestNeighbour {
    input_dim: usize,
    output_dim: usize,
    keys: Vec<f64>,
    values: Vec<f64>,
    /// The index over the keys, built at the first lookup of a large table and
    /// dropped by `fit`; the same answers as the scan (see [`crate::kernels::index`]).
    index: LazyIndex,
}

impl Clone for NearestNeighbour {
    /// A copy. A filled table builds its index first (once), so that every copy
    /// shares it instead of building its own (a batch of trials copies the
    /// navigator per trial); the index is exact, so the answers are the same.
    fn clone(&self) -> Self {
        if !self.is_empty() {
            self.lookup_index();
        }
        NearestNeighbour {
            input_dim: self.input_dim,
            output_dim: self.output_dim,
            keys: self.keys.clone(),
            values: self.values.clone(),
            index: self.index.clone(),
        }
    }
}

impl NearestNeighbour {
    pub fn new(input_dim: usize, output_dim: usize) -> Result<Self> {
        if input_dim == 0 || output_dim == 0 {
            return Err(CoreError::parameter(
                "input_dim/output_dim",
                format!("{input_dim}/{output_dim}"),
                "integers >= 1",
            ));
        }
        Ok(NearestNeighbour {
            input_dim,
            output_dim,
            keys: Vec::new(),
            values: Vec::new(),
            index: LazyIndex::default(),
        })
    }

    /// Reassembles a table from its saved arrays.
    pub fn from_parts(input_dim: usize, output_dim: usize, keys: Vec<f64>, values: Vec<f64>) -> Result<Self> {
        let mut t = NearestNeighbour::new(input_dim, output_dim)?;
        if keys.len() % input_dim != 0 || values.len() != keys.len() / input_dim * output_dim {
            return Err(CoreError::dimension(
                "lookup table",
                "keys (N, n) and values (N, k)",
                format!("{} and {} values", keys.len(), values.len()),
            ));
        }
        t.keys = keys;
        t.values = values;
        Ok(t)
    }

    pub fn input_dim(&self) -> usize {
        self.input_dim
    }
    pub fn output_dim(&self) -> usize {
        self.output_dim
    }
    /// Its sizes and the pairs it holds, as one record.
    pub fn info(&self) -> NearestInfo {
        NearestInfo { input_dim: self.input_dim(), output_dim: self.output_dim(), stored: self.len() }
    }
    /// The number of stored pairs.
    pub fn len(&self) -> usize {
        self.keys.len() / self.input_dim
    }
    pub fn is_empty(&self) -> bool {
        self.keys.is_empty()
    }
    pub fn keys(&self) -> &[f64] {
        &self.keys
    }
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Stores every pair of the demonstrations, replacing what was stored.
    pub fn fit(&mut self, demos: &[Demo]) -> Result<()> {
        if demos.is_empty() {
            return Err(CoreError::Empty("no demonstrations given".into()));
        }
        self.keys.clear();
        self.values.clear();
        self.index = LazyIndex::default();
        for d in demos {
            check_len("perceptions", d.perception.len(), d.len * self.input_dim)?;
            check_len("motors", d.motor.len(), d.len * self.output_dim)?;
            self.keys.extend_from_slice(d.perception);
            self.values.extend_from_slice(d.motor);
        }
        Ok(())
    }

    /// The index over the keys (built at the first call after `fit`), or None for
    /// a table too small to need one or with `PSDM_INDEX=off`.
    fn lookup_index(&self) -> Option<&KdTree> {
        self.index.get(&self.keys, self.input_dim)
    }

    /// Index of the stored perception closest to `p`.
    pub fn nearest(&self, p: &[f64]) -> Result<usize> {
        check_len("perception", p.len(), self.input_dim)?;
        check_finite("perception", p)?;
        if self.is_empty() {
            return Err(CoreError::Empty("the lookup table is empty: fit it first".into()));
        }
        let n = self.input_dim;
        if let Some(tree) = self.lookup_index() {
            return Ok(tree.nearest_index(p).1);
        }
        let best_in = |(ci, c): (usize, &[f64])| {
            let mut best = (f64::INFINITY, 0usize);
            for (j, row) in c.chunks_exact(n).enumerate() {
                let d = squared_distance(row, p);
                if d < best.0 {
                    best = (d, ci * CHUNK + j);
                }
            }
            best
        };
        // Chunk minima are compared in chunk order, so ties resolve the same way
        // with any thread count.
        let parts: Vec<(f64, usize)> = if parallel(self.len(), n) {
            self.keys.par_chunks(CHUNK * n).enumerate().map(best_in).collect()
        } else {
            self.keys.chunks(CHUNK * n).enumerate().map(best_in).collect()
        };
        Ok(parts.into_iter().fold((f64::INFINITY, 0), |a, b| if b.0 < a.0 { b } else { a }).1)
    }

    /// The motor vector of the nearest stored perception, into `out` (length k).
    pub fn act_into(&self, p: &[f64], out: &mut [f64]) -> Result<()> {
        check_len("action buffer", out.len(), self.output_dim)?;
        let j = self.nearest(p)?;
        let k = self.output_dim;
        out.copy_from_slice(&self.values[j * k..(j + 1) * k]);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn returns_the_motor_of_the_closest_perception() {
        let p = [0.0, 0.0, 1.0, 1.0, 5.0, 5.0];
        let m = [10.0, 20.0, 30.0];
        let mut t = NearestNeighbour::new(2, 1).unwrap();
        t.fit(&[Demo::new(&p, &m, 2, 1, 0).unwrap()]).unwrap();
        let mut out = [0.0];
        t.act_into(&[0.9, 1.2], &mut out).unwrap();
        assert_eq!(out, [20.0]);
        t.act_into(&[4.0, 4.0], &mut out).unwrap();
        assert_eq!(out, [30.0]);
        assert_eq!(t.nearest(&[0.5, 0.5]).unwrap(), 0); // a tie: the earlier pair
    }
}
