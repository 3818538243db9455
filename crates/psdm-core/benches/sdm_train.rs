//! Predictive SDM training (equations 1-4 with the banks) at the sizes of
//! `benches/bench_memories.py`: one `fit` over 2000 random pairs, k = 2,
//! history 8 (`fit`) and the plain memory of history 0 (`fit_plain`), temperature 1 (no saliency underflows, the slowest case).
//! Throughput is in training steps.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use psdm_core::rng::Rng;
use psdm_core::{Demo, Gamma, PredictiveSDM, SdmConfig};

const STEPS: usize = 2000;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("sdm_train");
    g.sample_size(10);
    g.throughput(Throughput::Elements(STEPS as u64));
    for (m, n) in [(256usize, 16usize), (256, 64), (4096, 16)] {
        let mut rng = Rng::with_stream(0, 0);
        let p: Vec<f64> = (0..STEPS * n).map(|_| rng.normal()).collect();
        let a: Vec<f64> = (0..STEPS * 2).map(|_| rng.normal()).collect();
        let demo = Demo::new(&p, &a, n, 2, 0).unwrap();
        let cfg = SdmConfig {
            locations: m,
            input_dim: n,
            output_dim: 2,
            temperature_start: 1.0,
            temperature_end: 1.0,
            ..SdmConfig::default()
        };
        for history in [8usize, 0] {
            let mut mem = PredictiveSDM::new(cfg.clone(), history, Gamma::Uniform).unwrap();
            mem.initialize(&[demo]).unwrap();
            let name = if history == 0 { "fit_plain" } else { "fit" };
            g.bench_function(BenchmarkId::new(name, format!("m{m}_n{n}")), |b| {
                b.iter(|| mem.fit(&[demo], 1, true).unwrap())
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
