//! The saliency kernel (equation 2): squared distances to all m addresses and a
//! numerically stable softmax of -d^2 / lambda.
//!
//! Work is split in fixed chunks of locations. Every value is computed from its own
//! row only, and the one reduction (the normaliser) adds the per-chunk partial sums
//! in chunk order, so the result is bit-identical whatever the number of threads,
//! and whether or not rayon is used at all.

use rayon::prelude::*;

/// Locations per task.
pub const CHUNK: usize = 256;
/// Below this many multiply-adds (m * n) a call stays on the calling thread: a step
/// makes four parallel passes, and a rayon join costs a few microseconds, more than
/// the whole pass below about 10^5 multiply-adds.
pub const PAR_MIN_WORK: usize = 1 << 17;

/// Whether a scan over `m` rows of `n` values is worth spreading over threads.
pub fn parallel(m: usize, n: usize) -> bool {
    m > CHUNK && m * n.max(4) >= PAR_MIN_WORK
}

/// Squared Euclidean distance. Four independent accumulators let the compiler keep
/// four lanes busy (a plain fold is a serial dependency chain); the order is fixed,
/// so the result is deterministic.
#[inline]
pub fn squared_distance(w: &[f64], p: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let mut wc = w.chunks_exact(4);
    let mut pc = p.chunks_exact(4);
    for (a, b) in (&mut wc).zip(&mut pc) {
        for l in 0..4 {
            let d = a[l] - b[l];
            acc[l] += d * d;
        }
    }
    let mut tail = 0.0;
    for (a, b) in wc.remainder().iter().zip(pc.remainder()) {
        let d = a - b;
        tail += d * d;
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// Writes d_j^2 = ||w_j - p||^2 for every location into `out` (length m).
pub fn squared_distances(w: &[f64], n: usize, p: &[f64], out: &mut [f64]) {
    let rows = |o: &mut [f64], wc: &[f64]| {
        for (oj, wj) in o.iter_mut().zip(wc.chunks_exact(n)) {
            *oj = squared_distance(wj, p);
        }
    };
    if parallel(out.len(), n) {
        out.par_chunks_mut(CHUNK).zip(w.par_chunks(CHUNK * n)).for_each(|(o, wc)| rows(o, wc));
    } else {
        out.chunks_mut(CHUNK).zip(w.chunks(CHUNK * n)).for_each(|(o, wc)| rows(o, wc));
    }
}

/// Turns squared distances (in `out`) into saliencies P_j in place (equation 2):
/// P_j = exp(-(d_j^2 - min d^2) / lambda) / sum_k exp(-(d_k^2 - min d^2) / lambda).
/// Subtracting the smallest squared distance (the largest exponent) keeps every
/// exponent <= 0, so nothing overflows, the winner's term is exactly 1 and the
/// normaliser is >= 1: no NaN or inf for any finite lambda > 0.
pub fn softmax_in_place(out: &mut [f64], lambda: f64, par: bool) {
    let d2_min = out.iter().copied().fold(f64::INFINITY, f64::min);
    let exp_chunk = |c: &mut [f64]| {
        let mut s = 0.0;
        for v in c.iter_mut() {
            *v = (-(*v - d2_min) / lambda).exp();
            s += *v;
        }
        s
    };
    // The normaliser: chunk sums added in chunk order on both paths, so the bits agree.
    let total: f64 = if par {
        out.par_chunks_mut(CHUNK).map(exp_chunk).collect::<Vec<f64>>().iter().sum()
    } else {
        out.chunks_mut(CHUNK).map(exp_chunk).fold(0.0, |acc, s| acc + s)
    };
    if par {
        out.par_chunks_mut(CHUNK).for_each(|c| c.iter_mut().for_each(|v| *v /= total));
    } else {
        out.iter_mut().for_each(|v| *v /= total);
    }
}

/// The saliency vector of perception `p` over addresses `w` (m x n) at temperature `lambda`.
pub fn saliency_into(w: &[f64], n: usize, p: &[f64], lambda: f64, out: &mut [f64]) {
    squared_distances(w, n, p, out);
    softmax_in_place(out, lambda, parallel(out.len(), n));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sums_to_one_for_extreme_temperatures() {
        let w: Vec<f64> = (0..40).map(|i| (i as f64 * 0.37).sin() * 3.0).collect();
        let p = [0.1, -0.2, 0.3, 0.05];
        for lambda in [1e-12, 1e-3, 1.0, 1e3, 1e12] {
            let mut out = vec![0.0; 10];
            saliency_into(&w, 4, &p, lambda, &mut out);
            let s: f64 = out.iter().sum();
            assert!(out.iter().all(|v| v.is_finite() && *v >= 0.0));
            assert!((s - 1.0).abs() < 1e-12, "lambda {lambda}: sum {s}");
        }
    }

    #[test]
    fn parallel_equals_serial() {
        let m = 5000;
        let n = 8;
        let w: Vec<f64> = (0..m * n).map(|i| ((i * 7919) % 1000) as f64 / 250.0).collect();
        let p = vec![1.5; n];
        let mut a = vec![0.0; m];
        let mut b = vec![0.0; m];
        squared_distances(&w, n, &p, &mut a);
        b.copy_from_slice(&a);
        softmax_in_place(&mut a, 0.7, true);
        softmax_in_place(&mut b, 0.7, false);
        assert_eq!(a, b);
    }

    #[test]
    fn distance_matches_plain_sum() {
        let w = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0];
        let p = [0.5; 7];
        let plain: f64 = w.iter().map(|x| (x - 0.5) * (x - 0.5)).sum();
        assert!((squared_distance(&w, &p) - plain).abs() < 1e-12);
    }
}
