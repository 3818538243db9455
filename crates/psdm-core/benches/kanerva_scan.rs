//! Kanerva's scan at the classic size (n = 1000 bits, m = 10^6 locations, radius
//! 451) against this machine's limit: a parallel sum over the same 125 MB of
//! packed addresses, with the same threads and the same chunks, is the read
//! bandwidth bound a scan cannot beat. Every distance kernel the CPU runs, on 1
//! and 2 threads; throughput is in bytes of addresses read.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use psdm_core::HammingKernel as Kernel;
use psdm_core::KanervaSDM;
use rayon::prelude::*;

const M: usize = 1_000_000;
const BITS: usize = 1000;

fn bench(c: &mut Criterion) {
    let mem = KanervaSDM::new(M, BITS, 8, 451, 0).unwrap();
    let q: Vec<u8> = (0..BITS).map(|i| ((i * 7 + 3) % 5 % 2) as u8).collect();
    let packed = KanervaSDM::pack(&q, BITS, "q").unwrap();
    let addresses = mem.packed_addresses();
    let mut g = c.benchmark_group("kanerva_scan");
    g.sample_size(20);
    g.throughput(Throughput::Bytes((addresses.len() * 8) as u64));
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        g.bench_function(BenchmarkId::new("read_bound", threads), |b| {
            b.iter(|| {
                pool.install(|| {
                    addresses
                        .par_chunks(8192 * 16)
                        .map(|c| c.iter().fold(0u64, |a, &w| a ^ w))
                        .reduce(|| 0, |a, b| a ^ b)
                })
            })
        });
        for k in Kernel::available() {
            g.bench_function(BenchmarkId::new(format!("scan_{}", k.name()), threads), |b| {
                b.iter(|| pool.install(|| mem.activated_with(&packed, k)))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
