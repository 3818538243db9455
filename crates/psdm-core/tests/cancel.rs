//! Cooperative cancellation (its own test binary: the flag is process-wide, and
//! the tests of one binary run in parallel threads).

use psdm_core::{CoreError, Demo, Gamma, PredictiveSDM, SdmConfig, cancel};

#[test]
fn a_requested_stop_ends_training_and_a_cleared_one_changes_nothing() {
    let p: Vec<f64> = (0..200 * 3).map(|i| (i as f64 * 0.37).sin()).collect();
    let m: Vec<f64> = (0..200 * 2).map(|i| 1.0 + p[(i / 2) * 3 + i % 2].tanh()).collect();
    let demo = [Demo::new(&p, &m, 3, 2, 0).unwrap()];
    let cfg = SdmConfig { locations: 32, input_dim: 3, output_dim: 2, ..SdmConfig::default() };
    let mut want = PredictiveSDM::new(cfg.clone(), 2, Gamma::Learned).unwrap();
    want.fit(&demo, 2, false).unwrap();

    cancel::request();
    let mut stopped = PredictiveSDM::new(cfg.clone(), 2, Gamma::Learned).unwrap();
    assert!(matches!(stopped.fit(&demo, 2, false), Err(CoreError::Interrupted)));
    assert!(!stopped.is_fitted());
    cancel::clear();

    let mut again = PredictiveSDM::new(cfg, 2, Gamma::Learned).unwrap();
    again.fit(&demo, 2, false).unwrap();
    assert_eq!(again.addresses(), want.addresses());
    assert_eq!(again.banks(), want.banks());
    assert_eq!(again.gamma(), want.gamma());
}
