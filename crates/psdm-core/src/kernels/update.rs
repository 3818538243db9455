//! The update kernels of the self-organizing / predictive SDM: equations 1, 3 and
//! 4 for every location (serially, or fused in one parallel pass) and the bank
//! sums of equation 5. A leaf beside `saliency`: [`crate::kernels::simd`] compiles the
//! serial loops per CPU level and chooses between them and the parallel pass.

use std::collections::VecDeque;

use rayon::prelude::*;

use crate::kernels::saliency::CHUNK;

/// What one training step learns from: the saliencies of the perceptions p_t,
/// p_{t-1}, ... (newest first, one per bank that learns), the perception p_t, the
/// motor m_t and the gain beta of equation 4.
pub struct Pair<'a> {
    pub ring: &'a VecDeque<Vec<f64>>,
    pub p: &'a [f64],
    pub motor: &'a [f64],
    pub beta: f64,
}

/// Equations 1, 3 and 4 for all m locations on the calling thread: the addresses
/// and counters from the newest saliency in the ring, bank i from `ring[i]`; n and
/// k follow from the lengths (w is m x n, the motor k). The body that
/// [`crate::kernels::simd`] compiles per CPU level.
#[inline(always)]
pub(crate) fn update_serial(w: &mut [f64], counts: &mut [f64], banks: &mut [f64], pair: &Pair) {
    let (m, k) = (counts.len(), pair.motor.len());
    address_rows(w, counts, &pair.ring[0], pair.p, w.len() / m);
    for (i, s_past) in pair.ring.iter().enumerate() {
        bank_rows(&mut banks[i * m * k..(i + 1) * m * k], s_past, pair.motor, pair.beta, k);
    }
}

/// Locations per group that the updates skip when all their saliencies are 0.
pub(crate) const SKIP: usize = 8;

/// Whether a group of locations learns nothing this step: every saliency is 0 (the
/// cut, [`crate::kernels::saliency::CUT`]), so each update would add exactly 0.
#[inline(always)]
fn idle(sg: &[f64]) -> bool {
    sg.iter().fold(true, |z, &s| z & (s == 0.0))
}

/// Equations 1 and 3 for a block of locations: w_j += (1/n_j) P_j (p - w_j), then
/// n_j += P_j. Groups of [`SKIP`] locations whose saliencies are all 0 are skipped
/// (their update is + 0); inside a group there is no test per location, so the
/// loop stays one the compiler can unroll. Skipping gives the same values: x + 0 is
/// x, but for an address of exactly -0.0, which the dense update turned into +0.0.
#[inline(always)]
fn address_rows(wc: &mut [f64], cc: &mut [f64], sc: &[f64], p: &[f64], n: usize) {
    if n == 16 {
        return address_rows_n::<16>(wc, cc, sc, p.try_into().expect("p has n values"));
    }
    for ((wg, cg), sg) in wc.chunks_mut(SKIP * n).zip(cc.chunks_mut(SKIP)).zip(sc.chunks(SKIP)) {
        if idle(sg) {
            continue;
        }
        for ((wj, nj), &sj) in wg.chunks_exact_mut(n).zip(cg.iter_mut()).zip(sg) {
            let g = sj / *nj;
            for (x, &pc) in wj.iter_mut().zip(p) {
                *x += g * (pc - *x);
            }
            *nj += sj;
        }
    }
}

/// [`address_rows`] with the row length known at compile time: each row is a few
/// straight-line vector steps; the same operations, and so the same bits.
#[inline(always)]
fn address_rows_n<const N: usize>(wc: &mut [f64], cc: &mut [f64], sc: &[f64], p: &[f64; N]) {
    for ((wg, cg), sg) in wc.chunks_mut(SKIP * N).zip(cc.chunks_mut(SKIP)).zip(sc.chunks(SKIP)) {
        if idle(sg) {
            continue;
        }
        for ((wj, nj), &sj) in wg.chunks_exact_mut(N).zip(cg.iter_mut()).zip(sg) {
            let wj: &mut [f64; N] = wj.try_into().expect("rows of n values");
            let g = sj / *nj;
            for c in 0..N {
                wj[c] += g * (p[c] - wj[c]);
            }
            *nj += sj;
        }
    }
}

/// Equation 4 for a block of one bank: b_j += beta P_j (m - b_j), skipping idle
/// groups as [`address_rows`] does. The motor
/// dimension k is a compile-time constant for k = 2 (speed, steering: the
/// navigator's case), so a row is two lanes of one vector instead of a loop.
#[inline(always)]
fn bank_rows(bc: &mut [f64], sc: &[f64], motor: &[f64], beta: f64, k: usize) {
    #[inline(always)]
    fn rows_k<const K: usize>(bc: &mut [f64], sc: &[f64], motor: &[f64], beta: f64) {
        let m: [f64; K] = std::array::from_fn(|c| motor[c]);
        for (bg, sg) in bc.chunks_mut(SKIP * K).zip(sc.chunks(SKIP)) {
            if idle(sg) {
                continue;
            }
            for (bj, &sj) in bg.chunks_exact_mut(K).zip(sg) {
                let g = beta * sj;
                for c in 0..K {
                    bj[c] += g * (m[c] - bj[c]);
                }
            }
        }
    }
    if k == 2 {
        return rows_k::<2>(bc, sc, motor, beta);
    }
    for (bg, sg) in bc.chunks_mut(SKIP * k).zip(sc.chunks(SKIP)) {
        if idle(sg) {
            continue;
        }
        for (bj, &sj) in bg.chunks_exact_mut(k).zip(sg) {
            let g = beta * sj;
            for (x, &mc) in bj.iter_mut().zip(motor) {
                *x += g * (mc - *x);
            }
        }
    }
}

/// Equations 1, 3 and 4 in one parallel pass over blocks of locations: each task
/// updates its block's addresses, counters and the block in every bank (one
/// fork-join per step instead of one per bank). Every location is updated exactly
/// as on the serial path, so the result is the same bits.
pub(crate) fn update_fused(w: &mut [f64], counts: &mut [f64], banks: &mut [f64], pair: &Pair) {
    let Pair { ring, p, motor, beta } = *pair;
    let (m, k) = (counts.len(), motor.len());
    let n = w.len() / m;
    // Per block of locations, that block's slice of each bank that learns this step.
    let mut per_block: Vec<Vec<&mut [f64]>> = (0..m.div_ceil(CHUNK)).map(|_| Vec::with_capacity(ring.len())).collect();
    for bank in banks.chunks_mut(m * k).take(ring.len()) {
        for (bi, c) in bank.chunks_mut(CHUNK * k).enumerate() {
            per_block[bi].push(c);
        }
    }
    w.par_chunks_mut(CHUNK * n).zip(counts.par_chunks_mut(CHUNK)).zip(per_block).enumerate().for_each(
        |(bi, ((wc, cc), bcs))| {
            let (lo, hi) = (bi * CHUNK, bi * CHUNK + cc.len());
            address_rows(wc, cc, &ring[0][lo..hi], p, n);
            for (i, bc) in bcs.into_iter().enumerate() {
                bank_rows(bc, &ring[i][lo..hi], motor, beta, k);
            }
        },
    );
}

/// Equation 5 for every bank by the dense loops: est[i] = sum_j P_j bank_i[j],
/// partial sums per chunk of locations in order, the chunks added in order. Recall
/// goes through [`crate::kernels::recall::bank_estimates`], which visits only the locations
/// with P_j > 0; this is the reference it is tested against.
#[cfg(test)]
pub(crate) fn weighted_banks(banks: &[f64], s: &[f64], m: usize, k: usize, est: &mut [f64]) {
    let h = banks.len() / (m * k);
    est.iter_mut().for_each(|e| *e = 0.0);
    for lo in (0..m).step_by(CHUNK) {
        let mut acc = vec![0.0; h * k];
        for i in 0..h {
            for j in lo..(lo + CHUNK).min(m) {
                for c in 0..k {
                    acc[i * k + c] += s[j] * banks[(i * m + j) * k + c];
                }
            }
        }
        est.iter_mut().zip(acc).for_each(|(e, a)| *e += a);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    /// Skipping the groups whose saliencies are all 0 gives what the update of every
    /// location gives (written here as the plain loops of equations 1, 3 and 4), bit
    /// for bit, with sparse saliencies whose zero runs start and end inside groups.
    #[test]
    fn skipping_idle_groups_equals_updating_every_location() {
        let mut rng = Rng::with_stream(11, 0);
        // n = 16 goes through the row form of known length (address_rows_n).
        for n in [6, 16] {
            let (m, k, h) = (5 * SKIP + 3, 2, 3);
            let w0: Vec<f64> = (0..m * n).map(|_| rng.normal()).collect();
            let c0: Vec<f64> = (0..m).map(|_| 1.0 + rng.uniform()).collect();
            let b0: Vec<f64> = (0..h * m * k).map(|_| rng.normal()).collect();
            // Zero runs: locations 0..11 (a whole group and part of the next), 20..37.
            let sal = |rng: &mut Rng| -> Vec<f64> {
                (0..m).map(|j| if j < 11 || (20..37).contains(&j) { 0.0 } else { rng.uniform() / m as f64 }).collect()
            };
            let ring: VecDeque<Vec<f64>> = (0..h).map(|_| sal(&mut rng)).collect();
            let p: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
            let motor: Vec<f64> = (0..k).map(|_| rng.normal()).collect();
            let (mut w1, mut c1, mut b1) = (w0.clone(), c0.clone(), b0.clone());
            update_serial(&mut w1, &mut c1, &mut b1, &Pair { ring: &ring, p: &p, motor: &motor, beta: 0.2 });
            let (mut w2, mut c2, mut b2) = (w0, c0, b0);
            for j in 0..m {
                let g = ring[0][j] / c2[j];
                for c in 0..n {
                    w2[j * n + c] += g * (p[c] - w2[j * n + c]);
                }
                c2[j] += ring[0][j];
                for (i, s) in ring.iter().enumerate() {
                    for c in 0..k {
                        let b = &mut b2[(i * m + j) * k + c];
                        *b += 0.2 * s[j] * (motor[c] - *b);
                    }
                }
            }
            assert_eq!((w1, c1), (w2, c2), "n {n}");
            assert_eq!(b1, b2, "n {n}");
        }
    }

    /// The fused parallel update (large m) and the serial per-bank passes give the
    /// same bits, with a full and with a partial saliency history, for k = 2 and 3.
    #[test]
    fn fused_update_equals_serial_passes() {
        let mut rng = Rng::with_stream(7, 0);
        let (m, n) = (3 * CHUNK + 17, 5);
        for (k, kept) in [(2usize, 4usize), (3, 2)] {
            let h = 4;
            let w0: Vec<f64> = (0..m * n).map(|_| rng.normal()).collect();
            let c0: Vec<f64> = (0..m).map(|_| 1.0 + rng.uniform()).collect();
            let b0: Vec<f64> = (0..h * m * k).map(|_| rng.normal()).collect();
            let ring: VecDeque<Vec<f64>> =
                (0..kept).map(|_| (0..m).map(|_| rng.uniform() / m as f64).collect()).collect();
            let p: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
            let motor: Vec<f64> = (0..k).map(|_| rng.normal()).collect();
            let pair = Pair { ring: &ring, p: &p, motor: &motor, beta: 0.2 };
            let (mut w1, mut c1, mut b1) = (w0.clone(), c0.clone(), b0.clone());
            update_fused(&mut w1, &mut c1, &mut b1, &pair);
            let (mut w2, mut c2, mut b2) = (w0, c0, b0);
            update_serial(&mut w2, &mut c2, &mut b2, &pair);
            assert_eq!((w1, c1), (w2, c2));
            assert_eq!(b1, b2);
        }
    }
}
