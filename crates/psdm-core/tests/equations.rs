//! The seed's equations 1-6, transcribed here as plain loops (libm's exp, no
//! chunking, no SIMD, no threads) and held against the memories' own steps. The
//! Python reference tests (tests/reference.py) check the same against numpy.

use psdm_core::{Demo, Gamma, PredictiveSDM, SdmConfig, SelfOrganizingSDM};

const M: usize = 37; // leaves remainders in every chunked and unrolled loop
const N: usize = 5;
const K: usize = 2;

fn cfg() -> SdmConfig {
    SdmConfig { locations: M, input_dim: N, output_dim: K, seed: 3, temperature_start: 2.0, ..Default::default() }
}

/// A smooth random walk of T steps: perceptions (T x N) and motors (T x K).
fn walk(t: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let mut rng = psdm_core::rng::Rng::with_stream(seed, 0);
    let mut p = vec![0.0; t * N];
    for i in 0..t * N {
        p[i] = if i >= N { p[i - N] } else { 0.0 } + 0.4 * rng.normal();
    }
    let m = (0..t * K).map(|i| (p[(i / K) * N + i % K]).tanh()).collect();
    (p, m)
}

/// Equation 2: P_j = exp(-|p - w_j|^2 / lambda) / sum_l exp(-|p - w_l|^2 / lambda).
fn saliency(w: &[f64], p: &[f64], lambda: f64) -> Vec<f64> {
    let d2: Vec<f64> = w.chunks(N).map(|wj| wj.iter().zip(p).map(|(a, b)| (a - b) * (a - b)).sum()).collect();
    let min = d2.iter().copied().fold(f64::INFINITY, f64::min);
    let e: Vec<f64> = d2.iter().map(|d| (-(d - min) / lambda).exp()).collect();
    let z: f64 = e.iter().sum();
    e.iter().map(|x| x / z).collect()
}

fn close(got: &[f64], want: &[f64], what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!((g - w).abs() <= 1e-12 * (1.0 + w.abs()), "{what}[{i}]: {g} vs {w}");
    }
}

fn initialized(history: usize, gamma: Option<Vec<f64>>) -> (PredictiveSDM, Vec<f64>, Vec<f64>) {
    let (p, m) = walk(40, 1);
    let mut mem = PredictiveSDM::new(cfg(), history, gamma.map_or(Gamma::Uniform, Gamma::Given)).unwrap();
    mem.initialize(&[Demo::new(&p, &m, N, K, 0).unwrap()]).unwrap();
    (mem, p, m)
}

#[test]
fn equation_2_saliency() {
    let (mem, p, _) = initialized(0, None);
    for lambda in [1e-3, 0.3, 2.0, 50.0] {
        for t in [0, 17, 39] {
            let x = &p[t * N..(t + 1) * N];
            let got = mem.saliency(x, Some(lambda)).unwrap();
            close(&got, &saliency(mem.addresses(), x, lambda), "saliency");
            assert!((got.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
    }
}

/// Equations 1, 3 and 4 over four consecutive training steps of a memory with two
/// past offsets: the addresses move toward p_t by P_j(p_t) / n_j, the counts grow by
/// P_j(p_t), and bank i learns m_t with gain beta from the saliency of p_{t-i}
/// computed when p_{t-i} was seen.
#[test]
fn equations_1_3_4_training_step() {
    let history = 2;
    let (mut mem, p, m) = initialized(history, None);
    let lambda = mem.temperature();
    let beta = mem.config().beta;
    let mut w = mem.addresses().to_vec();
    let mut n = mem.counts().to_vec();
    let mut b = mem.banks().to_vec();
    let mut past: Vec<Vec<f64>> = Vec::new(); // saliencies, newest first
    for t in 0..4 {
        let (x, mt) = (&p[t * N..(t + 1) * N], &m[t * K..(t + 1) * K]);
        let s = saliency(&w, x, lambda);
        past.insert(0, s.clone());
        past.truncate(history + 1);
        for j in 0..M {
            for c in 0..N {
                w[j * N + c] += s[j] / n[j] * (x[c] - w[j * N + c]); // eq. 1
            }
            n[j] += s[j]; // eq. 3
        }
        for (i, si) in past.iter().enumerate() {
            for j in 0..M {
                for c in 0..K {
                    let v = &mut b[(i * M + j) * K + c];
                    *v += beta * si[j] * (mt[c] - *v); // eq. 4, bank i
                }
            }
        }
        mem.partial_fit(x, mt).unwrap();
        close(mem.addresses(), &w, &format!("addresses after step {t}"));
        close(mem.counts(), &n, &format!("counts after step {t}"));
        close(mem.banks(), &b, &format!("banks after step {t}"));
    }
    assert_eq!(mem.temperature(), lambda, "partial_fit holds the temperature");
}

/// Equation 5: the self-organizing memory's output is sum_j P_j m_j.
#[test]
fn equation_5_output() {
    let (p, m) = walk(40, 2);
    let mut so = SelfOrganizingSDM::new(cfg()).unwrap();
    so.fit(&[Demo::new(&p, &m, N, K, 0).unwrap()], 2, false).unwrap();
    for t in [0, 11, 39] {
        let x = &p[t * N..(t + 1) * N];
        let s = saliency(so.addresses(), x, so.temperature());
        let want: Vec<f64> = (0..K).map(|c| (0..M).map(|j| s[j] * so.motors()[j * K + c]).sum()).collect();
        close(&so.act(x, None).unwrap(), &want, "eq. 5");
    }
}

/// Equation 6: a_t = sum_i gamma_i a_t^i / sum_i gamma_i, with a_t^i bank i's
/// estimate from p_{t-i}; while fewer than H perceptions exist, the sums run over
/// the offsets that exist.
#[test]
fn equation_6_fusion() {
    let gamma = vec![0.5, 0.3, 0.2];
    let (mut mem, p, m) = initialized(2, Some(gamma.clone()));
    mem.fit(&[Demo::new(&p, &m, N, K, 0).unwrap()], 1, true).unwrap();
    let lambda = mem.temperature();
    let banks = mem.banks().to_vec();
    let estimate = |i: usize, x: &[f64]| -> Vec<f64> {
        let s = saliency(mem.addresses(), x, lambda);
        (0..K).map(|c| (0..M).map(|j| s[j] * banks[(i * M + j) * K + c]).sum()).collect()
    };
    let mut want = Vec::new();
    for t in 0..6 {
        let offsets = (t + 1).min(3);
        let den: f64 = gamma[..offsets].iter().sum();
        let mut a = [0.0; K];
        for i in 0..offsets {
            let e = estimate(i, &p[(t - i) * N..(t - i + 1) * N]);
            for c in 0..K {
                a[c] += gamma[i] / den * e[c];
            }
        }
        want.extend_from_slice(&a);
    }
    let mut got = Vec::new();
    mem.reset();
    for t in 0..6 {
        got.extend(mem.act(&p[t * N..(t + 1) * N], None).unwrap());
    }
    close(&got, &want, "eq. 6, step by step");
    close(&mem.predict(&p[..6 * N], None).unwrap(), &want, "eq. 6, predict");
}
