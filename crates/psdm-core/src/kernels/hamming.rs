//! The Hamming-distance kernel of Kanerva's scan: the distance from one packed
//! query to every row of a block of packed addresses.
//!
//! One portable loop, compiled up to three times:
//! - as is (the crate's target: x86-64-v2 has POPCNT, so `count_ones` is one
//!   instruction per u64 word);
//! - for AVX-512 with VPOPCNTDQ (where the CPU has it, checked at run time once):
//!   LLVM then vectorises the per-row sum into 8-word `vpopcntq` lanes, which does
//!   a 1000-bit row (16 words) in two vector popcounts instead of 16 scalar ones;
//! - for AVX2 (no vector popcount instruction; LLVM's nibble-table popcount).
//!
//! Popcounts are exact integers, so every variant gives the same distances: the
//! choice changes the speed, never a result (tests compare them on random data).

/// Distances from `q` (`words` u64) to each of the rows of `block` (rows x words),
/// written to `out[..rows]`.
#[inline(always)]
fn distances_portable(block: &[u64], words: usize, q: &[u64], out: &mut [u32]) {
    for (row, o) in block.chunks_exact(words).zip(out.iter_mut()) {
        // Branch-free over the words: with a radius near n/2 an early exit would
        // almost never fire, and it would keep the loop from vectorising.
        *o = row.iter().zip(q).map(|(a, b)| (a ^ b).count_ones()).sum();
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vpopcntdq")]
fn distances_avx512(block: &[u64], words: usize, q: &[u64], out: &mut [u32]) {
    distances_portable(block, words, q, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn distances_avx2(block: &[u64], words: usize, q: &[u64], out: &mut [u32]) {
    distances_portable(block, words, q, out)
}

/// Which compiled variant the scan uses on this CPU.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kernel {
    Portable,
    Avx2,
    Avx512,
}

impl Kernel {
    /// The fastest variant this CPU runs (`PSDM_HAMMING=portable|avx2|avx512`
    /// forces one that the CPU supports, for benchmarks and tests).
    pub fn detect() -> Kernel {
        static CHOSEN: std::sync::OnceLock<Kernel> = std::sync::OnceLock::new();
        *CHOSEN.get_or_init(|| crate::kernels::simd::choose(Kernel::available(), "PSDM_HAMMING", Kernel::name))
    }

    /// Every variant this CPU can run, slowest first.
    pub fn available() -> Vec<Kernel> {
        #[allow(unused_mut)]
        let mut out = vec![Kernel::Portable];
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") {
                out.push(Kernel::Avx2);
            }
            if std::arch::is_x86_feature_detected!("avx512f") && std::arch::is_x86_feature_detected!("avx512vpopcntdq")
            {
                out.push(Kernel::Avx512);
            }
        }
        out
    }

    pub fn name(self) -> &'static str {
        match self {
            Kernel::Portable => "portable",
            Kernel::Avx2 => "avx2",
            Kernel::Avx512 => "avx512",
        }
    }

    /// Distances from `q` to the rows of `block` into `out[..block.len() / words]`.
    ///
    /// # Panics
    /// If `q.len() != words` or `out` is shorter than the number of rows.
    // The one place unsafe code is allowed in the workspace: calling a function
    // compiled for CPU features is unsafe in Rust until the CPU is known to have them.
    #[allow(unsafe_code)]
    pub fn distances(self, block: &[u64], words: usize, q: &[u64], out: &mut [u32]) {
        assert_eq!(q.len(), words, "query length");
        assert!(out.len() >= block.len() / words, "distance buffer");
        match self {
            Kernel::Portable => distances_portable(block, words, q, out),
            // SAFETY: these variants are only chosen by `detect`/`available`, after
            // the CPU was checked for the features they were compiled for.
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2 => unsafe { distances_avx2(block, words, q, out) },
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512 => unsafe { distances_avx512(block, words, q, out) },
            #[cfg(not(target_arch = "x86_64"))]
            _ => distances_portable(block, words, q, out),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    #[test]
    fn every_variant_gives_the_same_distances() {
        let mut rng = Rng::with_stream(3, 0);
        for words in [1usize, 3, 8, 16, 17] {
            let rows = 300;
            let block: Vec<u64> = (0..rows * words).map(|_| rng.next_u64()).collect();
            let q: Vec<u64> = (0..words).map(|_| rng.next_u64()).collect();
            let want: Vec<u32> =
                block.chunks(words).map(|r| r.iter().zip(&q).map(|(a, b)| (a ^ b).count_ones()).sum()).collect();
            for k in Kernel::available() {
                let mut out = vec![0u32; rows];
                k.distances(&block, words, &q, &mut out);
                assert_eq!(out, want, "{} with {words} words", k.name());
            }
        }
    }
}
