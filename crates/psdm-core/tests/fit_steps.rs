//! `fit` is its training steps one after another: with a constant temperature, a
//! fit over several demonstrations and epochs gives the bits of `initialize` and
//! then one `partial_fit` per pair (the history reset at each demonstration).
//! Checked on the calling thread's loops and on the parallel pass (m n >= 2^17).

use psdm_core::rng::Rng;
use psdm_core::{Demo, Gamma, PredictiveSDM, SdmConfig};

fn data(len: usize, n: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let mut rng = Rng::with_stream(seed, 0);
    let p = (0..len * n).map(|_| rng.normal()).collect();
    let m = (0..len * 2).map(|_| rng.normal()).collect();
    (p, m)
}

fn check(m: usize, n: usize, history: usize, temperature: f64) {
    let cfg = SdmConfig {
        locations: m,
        input_dim: n,
        output_dim: 2,
        temperature_start: temperature,
        temperature_end: temperature,
        ..SdmConfig::default()
    };
    let recs: Vec<(Vec<f64>, Vec<f64>)> =
        [23usize, 1, 17].iter().enumerate().map(|(i, &t)| data(t, n, i as u64)).collect();
    let demos: Vec<Demo> = recs.iter().map(|(p, a)| Demo::new(p, a, n, 2, 0).unwrap()).collect();
    let mut fitted = PredictiveSDM::new(cfg.clone(), history, Gamma::Uniform).unwrap();
    fitted.fit(&demos, 2, false).unwrap();
    let mut stepped = PredictiveSDM::new(cfg, history, Gamma::Uniform).unwrap();
    stepped.initialize(&demos).unwrap();
    for _ in 0..2 {
        for d in &demos {
            stepped.reset();
            for t in 0..d.len {
                stepped.partial_fit(d.p(t, n), d.m(t, 2)).unwrap();
            }
        }
    }
    let what = format!("m {m} n {n} history {history} temperature {temperature}");
    assert_eq!(fitted.addresses(), stepped.addresses(), "addresses, {what}");
    assert_eq!(fitted.counts(), stepped.counts(), "counters, {what}");
    assert_eq!(fitted.banks(), stepped.banks(), "banks, {what}");
}

#[test]
fn fit_equals_its_steps_serial() {
    for (m, n) in [(37usize, 5usize), (256, 16), (300, 7)] {
        for history in [0usize, 3] {
            for temperature in [0.05, 1.0] {
                check(m, n, history, temperature);
            }
        }
    }
}

#[test]
fn fit_equals_its_steps_parallel() {
    check(8192 + 37, 16, 2, 0.5);
}
