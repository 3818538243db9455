//! The saliency kernel (equation 2): squared distances to all m addresses and a
//! numerically stable softmax of -d^2 / lambda.
//!
//! Work is split in fixed chunks of locations. Every value is computed from its own
//! row only, and the one reduction (the normaliser) adds the per-chunk partial sums
//! in chunk order, so the result is bit-identical whatever the number of threads,
//! and whether or not rayon is used at all. A leaf: [`crate::kernels::simd::saliency_into`]
//! chooses between these loops' parallel and per-CPU serial forms.

use rayon::prelude::*;

/// Locations per task.
pub const CHUNK: usize = 256;
/// Saliencies are cut to exactly 0 where the unnormalised weight
/// exp(-(d_j^2 - min d^2) / lambda) is below e^-CUT (about 2.6e-23) of the
/// winner's 1: with up to 4 million locations the weight dropped is below 2^-53
/// of the normaliser, under the rounding of the normaliser's own sum. Every
/// saliency, in training and in recall, is computed with this cut, so a recall
/// that visits only the locations within it ([`crate::kernels::recall`]) gives the same
/// bits as a full pass.
pub const CUT: f64 = 52.0;
/// Below this many multiply-adds (m * n) a call stays on the calling thread: a step
/// makes four parallel passes, and a rayon join costs a few microseconds, more than
/// the whole pass below about 10^5 multiply-adds.
pub const PAR_MIN_WORK: usize = 1 << 17;

/// Whether a scan over `m` rows of `n` values is worth spreading over threads:
/// large enough, and more than one thread in the pool it runs on. On one thread
/// (a pool of one, as the suites train each method on) the serial loops compiled
/// for the CPU's vectors ([`crate::kernels::simd`]) run instead of the parallel pass, which
/// would only split the work into tasks for that one thread: the same bits (tested).
pub fn parallel(m: usize, n: usize) -> bool {
    m > CHUNK && m * n.max(4) >= PAR_MIN_WORK && rayon::current_num_threads() > 1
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
    if parallel(out.len(), n) {
        out.par_chunks_mut(CHUNK).zip(w.par_chunks(CHUNK * n)).for_each(|(o, wc)| distance_rows(o, wc, n, p));
    } else {
        distance_rows(out, w, n, p);
    }
}

/// [`squared_distance`] for every row. For the robot's 16 perception values the
/// row length is a compile-time constant, so each row is four straight-line vector
/// steps with no loop around them; the operations, and so the bits, are those of
/// the general loop (tested).
#[inline(always)]
pub(crate) fn distance_rows(out: &mut [f64], w: &[f64], n: usize, p: &[f64]) {
    if n == 16 {
        let p: &[f64; 16] = p.try_into().expect("p has n values");
        for (oj, wj) in out.iter_mut().zip(w.chunks_exact(16)) {
            *oj = squared_distance_n::<16>(wj.try_into().expect("rows of n values"), p);
        }
        return;
    }
    for (oj, wj) in out.iter_mut().zip(w.chunks_exact(n)) {
        *oj = squared_distance(wj, p);
    }
}

/// [`squared_distance`] with the row length known at compile time (a multiple of 4).
#[inline(always)]
fn squared_distance_n<const N: usize>(w: &[f64; N], p: &[f64; N]) -> f64 {
    let mut acc = [0.0f64; 4];
    for c in (0..N).step_by(4) {
        for l in 0..4 {
            let d = w[c + l] - p[c + l];
            acc[l] += d * d;
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + 0.0
}

/// exp(x) for x <= 0 (the only exponents a saliency has), within two units in the
/// last place of `f64::exp` (tested), in straight-line arithmetic the compiler
/// vectorises: a call into libm per location was a fifth of a training step at
/// m = 256. The same operations in the same order on every machine and thread
/// count, so its bits are as deterministic as the rest of the step.
///
/// x = n ln 2 + r with n = round(x / ln 2) and |r| <= ln 2 / 2 (Cody-Waite: ln 2
/// in two parts, the first with trailing zero bits so n * LN2_HI is exact); e^r by
/// its Taylor series to r^13 (the first omitted term is below 2^-57 of e^r), in
/// Horner form; e^x = e^r * 2^a * 2^b with a + b = n, both halves normal numbers
/// for every n down to -1075, so results in the subnormal range need no branch.
/// Below -745.2 (where e^x rounds to 0) the result is 0; above 0 it is not used.
#[inline(always)]
pub fn exp_nonpositive(x: f64) -> f64 {
    const LOG2E: f64 = std::f64::consts::LOG2_E;
    const LN2_HI: f64 = f64::from_bits(0x3FE6_2E42_FEE0_0000); // 0.693147180369123816...
    const LN2_LO: f64 = f64::from_bits(0x3DEA_39EF_3579_3C76); // ln 2 - LN2_HI, 1.9082149e-10
    // 1.5 * 2^52: adding it rounds to an integer (to nearest, ties to even), and
    // the integer sits in the low bits of the sum.
    const SHIFTER: f64 = 6_755_399_441_055_744.0;
    let xc = x.max(-746.0);
    let t = xc * LOG2E + SHIFTER;
    let nf = t - SHIFTER;
    let n = t.to_bits() as i64 - SHIFTER.to_bits() as i64;
    let r = (xc - nf * LN2_HI) - nf * LN2_LO;
    let mut e = 1.0 / 6_227_020_800.0; // 1/13!
    for c in [
        1.0 / 479_001_600.0,
        1.0 / 39_916_800.0,
        1.0 / 3_628_800.0,
        1.0 / 362_880.0,
        1.0 / 40_320.0,
        1.0 / 5_040.0,
        1.0 / 720.0,
        1.0 / 120.0,
        1.0 / 24.0,
        1.0 / 6.0,
        0.5,
        1.0,
        1.0,
    ] {
        e = e * r + c;
    }
    let a = n >> 1;
    let b = n - a;
    let pow2 = |k: i64| f64::from_bits(((k + 1023) as u64) << 52);
    let v = e * pow2(a) * pow2(b);
    if x < -745.2 { 0.0 } else { v }
}

/// The unnormalised weight of a location at squared distance `d2`: exp(-(d2 -
/// d2_min) / lambda), or exactly 0 below e^-[`CUT`].
#[inline(always)]
pub fn weight(d2: f64, d2_min: f64, lambda: f64) -> f64 {
    let x = -(d2 - d2_min) / lambda;
    if x < -CUT { 0.0 } else { exp_nonpositive(x) }
}

/// Turns squared distances (in `out`) into saliencies P_j in place (equation 2):
/// P_j = exp(-(d_j^2 - min d^2) / lambda) / sum_k exp(-(d_k^2 - min d^2) / lambda).
/// Subtracting the smallest squared distance (the largest exponent) keeps every
/// exponent <= 0, so nothing overflows, the winner's term is exactly 1 and the
/// normaliser is >= 1: no NaN or inf for any finite lambda > 0.
pub fn softmax_in_place(out: &mut [f64], lambda: f64, par: bool) {
    if !par {
        return softmax_serial(out, lambda);
    }
    let d2_min = out.par_chunks(CHUNK).map(chunk_min).collect::<Vec<f64>>().into_iter().fold(f64::INFINITY, f64::min);
    // The normaliser: chunk sums added in chunk order on both paths, so the bits agree.
    let total: f64 = out.par_chunks_mut(CHUNK).map(|c| exp_chunk(c, d2_min, lambda)).collect::<Vec<f64>>().iter().sum();
    out.par_chunks_mut(CHUNK).for_each(|c| c.iter_mut().for_each(|v| *v /= total));
}

/// [`softmax_in_place`] on the calling thread.
#[inline(always)]
fn softmax_serial(out: &mut [f64], lambda: f64) {
    let d2_min = chunk_min(out);
    // A plain loop, not an iterator fold: a fold over a closure may be outlined into
    // a function of its own, which would not be compiled for the caller's CPU level.
    let mut total = 0.0;
    for c in out.chunks_mut(CHUNK) {
        total += exp_chunk(c, d2_min, lambda);
    }
    out.iter_mut().for_each(|v| *v /= total);
}

/// The smallest value (min is exact, so any split of the scan gives the same value).
#[inline(always)]
fn chunk_min(c: &[f64]) -> f64 {
    c.iter().copied().fold(f64::INFINITY, f64::min)
}

/// exp(-(d^2 - d2_min) / lambda) in place; returns the chunk's sum. The sum keeps
/// eight partial sums (value j goes to sum j mod 8) added pairwise at the end: a
/// fixed order, so the same bits on every path, and eight independent additions
/// per round instead of one chain of dependent ones.
#[inline(always)]
fn exp_chunk(c: &mut [f64], d2_min: f64, lambda: f64) -> f64 {
    for v in c.iter_mut() {
        *v = weight(*v, d2_min, lambda);
    }
    let mut acc = [0.0f64; 8];
    let mut rows = c.chunks_exact(8);
    for r in &mut rows {
        for l in 0..8 {
            acc[l] += r[l];
        }
    }
    for (l, v) in rows.remainder().iter().enumerate() {
        acc[l] += v;
    }
    ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]))
}

/// The saliency of `p` over all m rows of `w` on the calling thread, the body that
/// [`crate::kernels::simd`] compiles per CPU level.
#[inline(always)]
pub fn saliency_serial(w: &[f64], n: usize, p: &[f64], lambda: f64, out: &mut [f64]) {
    distance_rows(out, w, n, p);
    softmax_serial(out, lambda);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernels::simd::saliency_into;

    /// The distance loop (with its n = 16 form) gives each row the general
    /// function's bits, for every n, with and without a tail.
    #[test]
    fn distance_rows_equal_the_general_function() {
        let mut rng = crate::rng::Rng::with_stream(3, 0);
        for n in 1..=19 {
            for m in [1usize, 3, 64, 257] {
                let w: Vec<f64> = (0..m * n).map(|_| rng.normal() * 3.0).collect();
                let p: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
                let mut out = vec![f64::NAN; m];
                distance_rows(&mut out, &w, n, &p);
                for (j, o) in out.iter().enumerate() {
                    let one = squared_distance(&w[j * n..(j + 1) * n], &p);
                    assert_eq!(o.to_bits(), one.to_bits(), "n {n} m {m} row {j}");
                }
            }
        }
    }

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

    /// exp_nonpositive against libm's exp: within 2 ulp in relative terms over the
    /// normal range, exact at 0, 0 below the underflow, monotone.
    #[test]
    fn exp_matches_libm() {
        let mut worst = 0.0f64;
        let mut prev = 0.0;
        for i in 0..=2_000_000 {
            let x = -745.0 * (i as f64 / 2_000_000.0).powf(1.7);
            let (got, want) = (exp_nonpositive(x), x.exp());
            if want > f64::MIN_POSITIVE {
                worst = worst.max(((got - want) / want).abs());
            } else {
                assert!((got - want).abs() <= 2.0 * 4.9e-324, "x {x}: {got} vs {want}");
            }
            assert!(got <= prev || i == 0, "not monotone at {x}");
            prev = got;
        }
        assert!(worst <= 2.0 * f64::EPSILON, "worst relative error {worst:e}");
        assert_eq!(exp_nonpositive(0.0), 1.0);
        assert_eq!(exp_nonpositive(-0.0), 1.0);
        for x in [-745.3, -800.0, -1e300, f64::NEG_INFINITY] {
            assert_eq!(exp_nonpositive(x), 0.0, "x {x}");
        }
    }

    #[test]
    fn distance_matches_plain_sum() {
        let w = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0];
        let p = [0.5; 7];
        let plain: f64 = w.iter().map(|x| (x - 0.5) * (x - 0.5)).sum();
        assert!((squared_distance(&w, &p) - plain).abs() < 1e-12);
    }
}
