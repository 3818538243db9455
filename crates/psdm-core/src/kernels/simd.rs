//! The entry points of the SDM kernels ([`saliency_into`], [`update_into`]): a
//! parallel pass where it pays, else the serial inner loops of `saliency` and
//! `update` (equation 2; equations 1, 3 and 4), compiled up to three times:
//! for the crate's x86-64-v2 target (two f64 lanes), for AVX2 (four) and for
//! AVX-512 (eight), the widest one the CPU has chosen at run time once. The
//! bodies are the portable `#[inline(always)]` loops of `saliency` and
//! `update`; a wrapper with `#[target_feature]` only lets the compiler use
//! the wider registers for them. At m = 256, n = 16 (a step that lives in the L2
//! cache) this is a quarter of the step time.
//!
//! Rust never fuses a multiply and an add on its own, and none of these loops
//! reorders a floating-point reduction, so every variant computes the same
//! operations in the same order: the same bits (a test trains with each).

use crate::kernels::saliency::{distance_rows, parallel, saliency_serial, softmax_in_place, squared_distances};
use crate::kernels::update::{Pair, update_fused, update_serial};

/// The variant named by environment variable `var` if it is among `available`
/// (slowest first, never empty), else the last, fastest one. Shared by this
/// module's [`Level`] and [`crate::kernels::hamming::Kernel`].
pub(crate) fn choose<T: Copy>(available: Vec<T>, var: &str, name: fn(T) -> &'static str) -> T {
    let forced = std::env::var(var).ok();
    let best = *available.last().expect("the portable variant is always available");
    available.into_iter().find(|&v| forced.as_deref() == Some(name(v))).unwrap_or(best)
}

/// Which compiled variant the serial SDM loops use on this CPU.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Level {
    Portable,
    Avx2,
    Avx512,
}

impl Level {
    /// The widest variant this CPU runs (`PSDM_SIMD=portable|avx2|avx512` forces
    /// one that the CPU supports, for benchmarks and tests).
    pub fn detect() -> Level {
        static CHOSEN: std::sync::OnceLock<Level> = std::sync::OnceLock::new();
        *CHOSEN.get_or_init(|| choose(Level::available(), "PSDM_SIMD", Level::name))
    }

    /// Every variant this CPU can run, narrowest first.
    pub fn available() -> Vec<Level> {
        #[allow(unused_mut)]
        let mut out = vec![Level::Portable];
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") {
                out.push(Level::Avx2);
            }
            if std::arch::is_x86_feature_detected!("avx512f") {
                out.push(Level::Avx512);
            }
        }
        out
    }

    pub fn name(self) -> &'static str {
        match self {
            Level::Portable => "portable",
            Level::Avx2 => "avx2",
            Level::Avx512 => "avx512",
        }
    }

    /// The saliency of `p` over all m rows of `w` on the calling thread
    /// (`saliency::saliency_serial`).
    // Unsafe code is allowed here and in `hamming` only: calling a function
    // compiled for CPU features is unsafe in Rust until the CPU is known to have them.
    #[allow(unsafe_code)]
    pub fn saliency(self, w: &[f64], n: usize, p: &[f64], lambda: f64, out: &mut [f64]) {
        match self {
            Level::Portable => saliency_serial(w, n, p, lambda, out),
            // SAFETY: these variants are only chosen by `detect`/`available`, after
            // the CPU was checked for the features they were compiled for.
            #[cfg(target_arch = "x86_64")]
            Level::Avx2 => unsafe { avx2::saliency(w, n, p, lambda, out) },
            #[cfg(target_arch = "x86_64")]
            Level::Avx512 => unsafe { avx512::saliency(w, n, p, lambda, out) },
            #[cfg(not(target_arch = "x86_64"))]
            _ => saliency_serial(w, n, p, lambda, out),
        }
    }

    /// Equations 1, 3 and 4 over all locations on the calling thread
    /// (`update::update_serial`).
    #[allow(unsafe_code)]
    pub(crate) fn update(self, w: &mut [f64], counts: &mut [f64], banks: &mut [f64], pair: &Pair) {
        match self {
            Level::Portable => update_serial(w, counts, banks, pair),
            // SAFETY: as above.
            #[cfg(target_arch = "x86_64")]
            Level::Avx2 => unsafe { avx2::update(w, counts, banks, pair) },
            #[cfg(target_arch = "x86_64")]
            Level::Avx512 => unsafe { avx512::update(w, counts, banks, pair) },
            #[cfg(not(target_arch = "x86_64"))]
            _ => update_serial(w, counts, banks, pair),
        }
    }

    /// Squared distances of `p` to the rows of `w` (n values each) into `out`, on
    /// the calling thread (`saliency::distance_rows`).
    #[allow(unsafe_code)]
    pub fn distances(self, w: &[f64], n: usize, p: &[f64], out: &mut [f64]) {
        match self {
            Level::Portable => distance_rows(out, w, n, p),
            // SAFETY: as above.
            #[cfg(target_arch = "x86_64")]
            Level::Avx2 => unsafe { avx2::distances(w, n, p, out) },
            #[cfg(target_arch = "x86_64")]
            Level::Avx512 => unsafe { avx512::distances(w, n, p, out) },
            #[cfg(not(target_arch = "x86_64"))]
            _ => distance_rows(out, w, n, p),
        }
    }
}

/// The saliency vector of perception `p` over addresses `w` (m x n) at temperature
/// `lambda`: spread over threads where it pays, else the serial loops compiled for
/// this CPU's vectors ([`Level`]).
pub fn saliency_into(w: &[f64], n: usize, p: &[f64], lambda: f64, out: &mut [f64]) {
    if parallel(out.len(), n) {
        squared_distances(w, n, p, out);
        softmax_in_place(out, lambda, true);
    } else {
        Level::detect().saliency(w, n, p, lambda, out);
    }
}

/// Equations 1, 3 and 4 for one training pair over all locations: one fused
/// parallel pass where the address update alone pays for a fork-join (the banks'
/// k-wide rows add little work per location), else the serial loops compiled for
/// this CPU. The same bits either way (tested in `update`).
pub fn update_into(w: &mut [f64], counts: &mut [f64], banks: &mut [f64], pair: &Pair) {
    let m = counts.len();
    if parallel(m, w.len() / m.max(1)) {
        update_fused(w, counts, banks, pair);
    } else {
        Level::detect().update(w, counts, banks, pair);
    }
}

/// One copy of the serial loops compiled with `$features` enabled, as module `$m`.
macro_rules! compiled_with {
    ($m:ident, $features:literal) => {
        #[cfg(target_arch = "x86_64")]
        mod $m {
            use crate::kernels::update::Pair;

            #[target_feature(enable = $features)]
            pub(super) fn saliency(w: &[f64], n: usize, p: &[f64], lambda: f64, out: &mut [f64]) {
                crate::kernels::saliency::saliency_serial(w, n, p, lambda, out)
            }

            #[target_feature(enable = $features)]
            pub(super) fn distances(w: &[f64], n: usize, p: &[f64], out: &mut [f64]) {
                crate::kernels::saliency::distance_rows(out, w, n, p)
            }

            #[target_feature(enable = $features)]
            pub(super) fn update(w: &mut [f64], counts: &mut [f64], banks: &mut [f64], pair: &Pair) {
                crate::kernels::update::update_serial(w, counts, banks, pair)
            }
        }
    };
}

compiled_with!(avx2, "avx2");
compiled_with!(avx512, "avx512f");

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use std::collections::VecDeque;

    /// Every compiled variant gives the same bits as the portable loops: the
    /// saliency at temperatures from sharp to flat, and the updates of a full and
    /// a partial history, for k = 2 and 3 and row lengths that leave remainders.
    #[test]
    fn every_level_gives_the_same_bits() {
        let mut rng = Rng::with_stream(11, 0);
        for (m, n, k, kept) in [(256usize, 16usize, 2usize, 9usize), (37, 5, 2, 3), (100, 7, 3, 4)] {
            let w0: Vec<f64> = (0..m * n).map(|_| rng.normal()).collect();
            let c0: Vec<f64> = (0..m).map(|_| 1.0 + rng.uniform()).collect();
            let b0: Vec<f64> = (0..kept * m * k).map(|_| rng.normal()).collect();
            let ring: VecDeque<Vec<f64>> =
                (0..kept).map(|_| (0..m).map(|_| rng.uniform() / m as f64).collect()).collect();
            let p: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
            let motor: Vec<f64> = (0..k).map(|_| rng.normal()).collect();
            let mut want = vec![0.0; m];
            Level::Portable.distances(&w0, n, &p, &mut want);
            for level in Level::available() {
                let mut got = vec![f64::NAN; m];
                level.distances(&w0, n, &p, &mut got);
                assert_eq!(got, want, "distances, {}, m {m}", level.name());
            }
            for lambda in [1e-3, 0.5, 1e3] {
                let mut want = vec![0.0; m];
                Level::Portable.saliency(&w0, n, &p, lambda, &mut want);
                for level in Level::available() {
                    let mut got = vec![0.0; m];
                    level.saliency(&w0, n, &p, lambda, &mut got);
                    assert_eq!(got, want, "saliency, {}, m {m}, lambda {lambda}", level.name());
                }
            }
            let pair = Pair { ring: &ring, p: &p, motor: &motor, beta: 0.2 };
            let (mut w1, mut c1, mut b1) = (w0.clone(), c0.clone(), b0.clone());
            Level::Portable.update(&mut w1, &mut c1, &mut b1, &pair);
            for level in Level::available() {
                let (mut w2, mut c2, mut b2) = (w0.clone(), c0.clone(), b0.clone());
                level.update(&mut w2, &mut c2, &mut b2, &pair);
                assert_eq!((&w2, &c2, &b2), (&w1, &c1, &b1), "update, {}, m {m}", level.name());
            }
        }
    }
}
