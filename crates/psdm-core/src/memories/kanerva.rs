//! Kanerva's sparse distributed memory (seed section 2.1): m random binary hard
//! locations, bit-packed in u64 words; a write adds the bipolar data word to the
//! saturating i32 counters of every location within Hamming radius D; a read sums
//! them and thresholds at 0.

use std::collections::HashSet;

use rayon::prelude::*;

use crate::error::{CoreError, Result, try_capacity, try_vec};
use crate::kernels::hamming::Kernel;
use crate::rng::Rng;

/// Locations per scan task: large enough to amortise a rayon task, small enough to
/// balance two to dozens of threads at m = 10^6.
const SCAN_CHUNK: usize = 8192;
/// Rows per call of the distance kernel: the distances of a block stay in L1.
const BLOCK: usize = 256;

/// A Kanerva memory's sizes, radius and seed ([`KanervaSDM::info`]).
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct KanervaInfo {
    pub locations: usize,
    pub address_bits: usize,
    pub data_bits: usize,
    pub radius: usize,
    pub seed: u64,
}

#[derive(Clone, Debug)]
pub struct KanervaSDM {
    pub(crate) locations: usize,
    pub(crate) address_bits: usize,
    pub(crate) data_bits: usize,
    pub(crate) radius: usize,
    pub(crate) seed: u64,
    /// u64 words per address.
    pub(crate) words: usize,
    /// m x words, bits beyond `address_bits` are 0.
    pub(crate) addresses: Vec<u64>,
    /// m x data_bits.
    pub(crate) counters: Vec<i32>,
    /// Whether anything was ever written (a loaded memory: whether a counter is
    /// not 0). Reading a memory that holds nothing is an error, as for every
    /// memory that was never trained, not a word of zeros.
    pub(crate) written: bool,
}

impl KanervaSDM {
    pub fn new(locations: usize, address_bits: usize, data_bits: usize, radius: usize, seed: u64) -> Result<Self> {
        if locations == 0 {
            return Err(CoreError::parameter("locations", locations, "an integer >= 1"));
        }
        if address_bits == 0 {
            return Err(CoreError::parameter("address_bits", address_bits, "an integer >= 1"));
        }
        if data_bits == 0 {
            return Err(CoreError::parameter("data_bits", data_bits, "an integer >= 1"));
        }
        if radius > address_bits {
            return Err(CoreError::parameter(
                "radius",
                radius,
                &format!("an integer in [0, address_bits = {address_bits}]"),
            ));
        }
        if address_bits < 64 && (locations as u128) > (1u128 << address_bits) {
            return Err(CoreError::parameter(
                "locations",
                locations,
                &format!("at most 2^{address_bits} distinct addresses of {address_bits} bits"),
            ));
        }
        let words = address_bits.div_ceil(64);
        // Sized before anything is filled: an impossible size is one error, not an abort.
        let counters = try_vec(locations.checked_mul(data_bits), 0, "locations x data_bits")?;
        let mut addresses = try_capacity(locations.checked_mul(words), "locations x address words")?;
        let mut rng = Rng::with_stream(seed, crate::rng::stream::ADDRESSES);
        let last_mask = mask_of(address_bits);
        if address_bits < 64 {
            // Small spaces: reject duplicates so the m addresses are unique (seed 2.1).
            let mut seen = HashSet::with_capacity(locations);
            while addresses.len() < locations {
                let a = rng.next_u64() & last_mask;
                if seen.insert(a) {
                    addresses.push(a);
                }
            }
        } else {
            // 2^64 and more: a repeat has probability below m^2 / 2^65; not checked.
            for _ in 0..locations {
                for w in 0..words {
                    let x = rng.next_u64();
                    addresses.push(if w + 1 == words { x & last_mask } else { x });
                }
            }
        }
        Ok(KanervaSDM { locations, address_bits, data_bits, radius, seed, words, addresses, counters, written: false })
    }

    pub fn locations(&self) -> usize {
        self.locations
    }
    pub fn address_bits(&self) -> usize {
        self.address_bits
    }
    pub fn data_bits(&self) -> usize {
        self.data_bits
    }
    pub fn radius(&self) -> usize {
        self.radius
    }
    /// Its sizes, radius and seed, as one record.
    pub fn info(&self) -> KanervaInfo {
        KanervaInfo {
            locations: self.locations(),
            address_bits: self.address_bits,
            data_bits: self.data_bits,
            radius: self.radius(),
            seed: self.seed(),
        }
    }
    pub fn seed(&self) -> u64 {
        self.seed
    }
    pub fn packed_addresses(&self) -> &[u64] {
        &self.addresses
    }
    /// The addresses as 0/1 bytes (m x address_bits, row-major).
    pub fn unpacked_addresses(&self) -> Vec<u8> {
        let (n, words) = (self.address_bits, self.address_bits.div_ceil(64));
        let bit = |i: usize| ((self.addresses[(i / n) * words + (i % n) / 64] >> ((i % n) % 64)) & 1) as u8;
        (0..self.locations() * n).map(bit).collect()
    }
    pub fn counters(&self) -> &[i32] {
        &self.counters
    }

    /// Packs 0/1 bits into words; `what` names the argument in errors.
    pub fn pack(bits: &[u8], expected: usize, what: &str) -> Result<Vec<u64>> {
        if bits.len() != expected {
            return Err(CoreError::dimension(what, format!("{expected} bits"), format!("{} bits", bits.len())));
        }
        let mut out = vec![0u64; expected.div_ceil(64)];
        for (i, &b) in bits.iter().enumerate() {
            match b {
                0 => {}
                1 => out[i / 64] |= 1u64 << (i % 64),
                v => {
                    return Err(CoreError::parameter(&format!("{what}[{i}]"), v, "a bit, 0 or 1"));
                }
            }
        }
        Ok(out)
    }

    /// Hamming distance from `address` (packed) to every location, in index order.
    pub fn distances(&self, address: &[u64]) -> Vec<u32> {
        let (words, kernel) = (self.words, Kernel::detect());
        let mut out = vec![0u32; self.locations];
        self.addresses
            .par_chunks(SCAN_CHUNK * words)
            .zip(out.par_chunks_mut(SCAN_CHUNK))
            .for_each(|(c, o)| kernel.distances(c, words, address, o));
        out
    }

    /// Indices of the locations within the radius (distance <= D), ascending.
    pub fn activated_packed(&self, address: &[u64]) -> Vec<usize> {
        self.activated_with(address, Kernel::detect())
    }

    /// [`Self::activated_packed`] with a chosen distance kernel (benchmarks, tests):
    /// every kernel gives the same result.
    pub fn activated_with(&self, address: &[u64], kernel: Kernel) -> Vec<usize> {
        let words = self.words;
        let radius = self.radius as u32;
        let scan = |(ci, c): (usize, &[u64])| {
            let mut hits = Vec::new();
            let mut d = [0u32; BLOCK];
            for (bi, block) in c.chunks(BLOCK * words).enumerate() {
                kernel.distances(block, words, address, &mut d);
                let base = ci * SCAN_CHUNK + bi * BLOCK;
                let rows = block.len() / words;
                hits.extend((0..rows).filter(|&j| d[j] <= radius).map(|j| base + j));
            }
            hits
        };
        if self.locations > SCAN_CHUNK {
            let parts: Vec<Vec<usize>> = self.addresses.par_chunks(SCAN_CHUNK * words).enumerate().map(scan).collect();
            parts.concat()
        } else {
            scan((0, &self.addresses))
        }
    }

    /// The activated locations of many packed addresses at once (each list ascending).
    /// Each block of locations is read once for the whole batch, so a batch costs about
    /// one pass over the m addresses instead of one per query; blocks are scanned in
    /// parallel and their hits concatenated in block order.
    pub fn activated_batch(&self, queries: &[Vec<u64>]) -> Vec<Vec<usize>> {
        let (words, kernel) = (self.words, Kernel::detect());
        let radius = self.radius as u32;
        let scan = |(ci, c): (usize, &[u64])| {
            let mut hits: Vec<Vec<usize>> = vec![Vec::new(); queries.len()];
            let mut d = [0u32; BLOCK];
            // Blocks small enough to stay in L1/L2 while every query passes over them.
            for (bi, block) in c.chunks(BLOCK * words).enumerate() {
                let base = ci * SCAN_CHUNK + bi * BLOCK;
                let rows = block.len() / words;
                for (q, hq) in queries.iter().zip(hits.iter_mut()) {
                    kernel.distances(block, words, q, &mut d);
                    hq.extend((0..rows).filter(|&j| d[j] <= radius).map(|j| base + j));
                }
            }
            hits
        };
        let parts: Vec<Vec<Vec<usize>>> = if self.locations > SCAN_CHUNK {
            self.addresses.par_chunks(SCAN_CHUNK * words).enumerate().map(scan).collect()
        } else {
            vec![scan((0, &self.addresses))]
        };
        (0..queries.len()).map(|q| parts.iter().flat_map(|p| p[q].iter().copied()).collect()).collect()
    }

    /// Indices of the locations activated by a 0/1 address.
    pub fn activated(&self, address: &[u8]) -> Result<Vec<usize>> {
        let a = Self::pack(address, self.address_bits, "address")?;
        Ok(self.activated_packed(&a))
    }

    fn check_data(&self, data: &[u8]) -> Result<()> {
        if data.len() != self.data_bits {
            return Err(CoreError::dimension(
                "data",
                format!("{} bits", self.data_bits),
                format!("{} bits", data.len()),
            ));
        }
        if let Some(i) = data.iter().position(|&b| b > 1) {
            return Err(CoreError::parameter(&format!("data[{i}]"), data[i], "a bit, 0 or 1"));
        }
        Ok(())
    }

    /// Whether anything was ever written to the memory.
    pub fn written(&self) -> bool {
        self.written
    }

    fn check_written(&self) -> Result<()> {
        if self.written { Ok(()) } else { Err(CoreError::Empty("the memory holds nothing: write to it first".into())) }
    }

    /// Adds the bipolar word (1 -> +1, 0 -> -1) to every activated location;
    /// counters saturate at the i32 limits. Returns how many locations were written.
    pub fn write(&mut self, address: &[u8], data: &[u8]) -> Result<usize> {
        let a = Self::pack(address, self.address_bits, "address")?;
        self.check_data(data)?;
        let hits = self.activated_packed(&a);
        let k = self.data_bits;
        self.written = true;
        for &j in &hits {
            for (c, &b) in self.counters[j * k..(j + 1) * k].iter_mut().zip(data) {
                *c = c.saturating_add(if b == 1 { 1 } else { -1 });
            }
        }
        Ok(hits.len())
    }

    /// The sums of the counters of the activated locations.
    pub fn read_sums_packed(&self, address: &[u64]) -> Vec<i64> {
        let k = self.data_bits;
        let mut sums = vec![0i64; k];
        for j in self.activated_packed(address) {
            for (s, &c) in sums.iter_mut().zip(&self.counters[j * k..(j + 1) * k]) {
                *s += c as i64;
            }
        }
        sums
    }

    /// Reads a word: bit c is 1 where the sum of counters is > 0. With
    /// `iterations` > 1 the result is fed back as the next address (needs
    /// data_bits == address_bits) until it stops changing or the count runs out.
    pub fn read(&self, address: &[u8], iterations: usize) -> Result<Vec<u8>> {
        if iterations == 0 {
            return Err(CoreError::parameter("iterations", 0, "an integer >= 1"));
        }
        if iterations > 1 && self.data_bits != self.address_bits {
            return Err(CoreError::parameter(
                "iterations",
                iterations,
                &format!(
                    "1 when data_bits ({}) != address_bits ({}); iterated reading feeds the word back as an address",
                    self.data_bits, self.address_bits
                ),
            ));
        }
        let mut a = Self::pack(address, self.address_bits, "address")?;
        self.check_written()?;
        let mut word = Vec::new();
        for _ in 0..iterations {
            word = self.read_sums_packed(&a).iter().map(|&s| u8::from(s > 0)).collect();
            if iterations == 1 {
                break;
            }
            let next = Self::pack(&word, self.address_bits, "address")?;
            if next == a {
                break;
            }
            a = next;
        }
        Ok(word)
    }

    /// Writes N (address, data) rows in order: the same counters as N calls of
    /// `write` (activation does not depend on the counters, so all N scans are done
    /// first, in one batched pass, and the additions are then applied in row order).
    pub fn write_many(&mut self, addresses: &[u8], data: &[u8]) -> Result<Vec<usize>> {
        let (n, k) = (self.address_bits, self.data_bits);
        let rows = addresses.len() / n;
        if addresses.len() % n != 0 || data.len() != rows * k {
            return Err(CoreError::dimension(
                "write_many",
                format!("addresses (N, {n}) and data (N, {k})"),
                format!("{} and {} bits", addresses.len(), data.len()),
            ));
        }
        let packed: Vec<Vec<u64>> = addresses.chunks(n).map(|a| Self::pack(a, n, "address")).collect::<Result<_>>()?;
        for d in data.chunks(k) {
            self.check_data(d)?;
        }
        let hits = self.activated_batch(&packed);
        self.written |= rows > 0;
        for (h, d) in hits.iter().zip(data.chunks(k)) {
            for &j in h {
                for (c, &b) in self.counters[j * k..(j + 1) * k].iter_mut().zip(d) {
                    *c = c.saturating_add(if b == 1 { 1 } else { -1 });
                }
            }
        }
        Ok(hits.iter().map(Vec::len).collect())
    }

    /// Reads N addresses (N x address_bits), returning N x data_bits. A single read
    /// per address is one batched scan; iterated reads go address by address.
    pub fn read_many(&self, addresses: &[u8], iterations: usize) -> Result<Vec<u8>> {
        let n = self.address_bits;
        if addresses.len() % n != 0 {
            return Err(CoreError::dimension(
                "read_many",
                format!("addresses (N, {n})"),
                format!("{} bits", addresses.len()),
            ));
        }
        if iterations != 1 {
            let words: Result<Vec<Vec<u8>>> = addresses.chunks(n).map(|a| self.read(a, iterations)).collect();
            return Ok(words?.concat());
        }
        let packed: Vec<Vec<u64>> = addresses.chunks(n).map(|a| Self::pack(a, n, "address")).collect::<Result<_>>()?;
        if !packed.is_empty() {
            self.check_written()?;
        }
        let k = self.data_bits;
        let mut out = Vec::with_capacity(packed.len() * k);
        for h in self.activated_batch(&packed) {
            let mut sums = vec![0i64; k];
            for j in h {
                for (s, &c) in sums.iter_mut().zip(&self.counters[j * k..(j + 1) * k]) {
                    *s += c as i64;
                }
            }
            out.extend(sums.iter().map(|&s| u8::from(s > 0)));
        }
        Ok(out)
    }
}

fn mask_of(bits: usize) -> u64 {
    match bits % 64 {
        0 => u64::MAX,
        r => (1u64 << r) - 1,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unique_small_addresses() {
        let k = KanervaSDM::new(256, 8, 4, 2, 1).unwrap();
        let set: HashSet<u64> = k.addresses.iter().copied().collect();
        assert_eq!(set.len(), 256);
        assert!(KanervaSDM::new(257, 8, 4, 2, 1).is_err());
    }

    #[test]
    fn unpacked_addresses_pack_back_row_by_row() {
        // 130 bits: three words a row, the last one partly used.
        let k = KanervaSDM::new(50, 130, 1, 58, 3).unwrap();
        let bits = k.unpacked_addresses();
        assert_eq!(bits.len(), 50 * 130);
        assert!(bits.iter().all(|&b| b <= 1));
        let repacked: Vec<u64> = bits.chunks(130).flat_map(|row| KanervaSDM::pack(row, 130, "row").unwrap()).collect();
        assert_eq!(repacked, k.packed_addresses());
    }

    #[test]
    fn counters_saturate() {
        let mut k = KanervaSDM::new(4, 4, 1, 4, 0).unwrap();
        k.counters.iter_mut().for_each(|c| *c = i32::MAX);
        k.write(&[0, 1, 0, 1], &[1]).unwrap();
        assert!(k.counters.iter().all(|&c| c == i32::MAX));
    }

    #[test]
    fn batched_scan_equals_single_scans() {
        let k = KanervaSDM::new(30_000, 130, 1, 58, 5).unwrap();
        let mut r = Rng::new(1);
        let queries: Vec<Vec<u64>> = (0..7)
            .map(|_| {
                let bits: Vec<u8> = (0..130).map(|_| (r.next_u64() & 1) as u8).collect();
                KanervaSDM::pack(&bits, 130, "q").unwrap()
            })
            .collect();
        let batch = k.activated_batch(&queries);
        for (q, b) in queries.iter().zip(&batch) {
            assert_eq!(&k.activated_packed(q), b);
        }
    }

    #[test]
    fn activated_matches_distances() {
        let k = KanervaSDM::new(20_000, 100, 1, 45, 3).unwrap();
        let a = KanervaSDM::pack(&[1u8; 100], 100, "a").unwrap();
        let by_dist: Vec<usize> =
            k.distances(&a).iter().enumerate().filter(|(_, d)| **d <= 45).map(|(i, _)| i).collect();
        assert_eq!(k.activated_packed(&a), by_dist);
    }
}
