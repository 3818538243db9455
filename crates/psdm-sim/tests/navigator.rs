//! The destination navigator on synthetic perception streams, and its model file.

use psdm_core::rng::Rng;
use psdm_core::{SdmConfig, SelfOrganizingSDM};
use psdm_sim::navigator::address_dim;
use psdm_sim::{
    Controller, DestinationConfig, DestinationMode, Layout, Navigator, PERCEPTION_DIM, Region, TrainingDemo,
};

/// Route `sign` (+1 or -1): `own` steps where dimension 0 is `sign`, `shared` steps
/// whose perceptions are the same for both routes (dimension 1 ramps), then 20
/// steps where dimension 2 is `sign`; sensor noise on dimensions 0 and 2 (the
/// other 14 are noise-free). The motor is (0.3, 0), but the teacher turns toward its
/// branch (steering 0.3 * sign) in the last `TURN` shared steps, where dimension 3
/// marks the junction the same for both routes, and after them: at the junction
/// the perception cannot tell which way to go, only the history can.
const TURN: usize = 10;

fn stream(sign: f64, own: usize, shared: usize, noise: f64, rng: &mut Rng) -> TrainingDemo {
    let mut d = TrainingDemo::default();
    let mut push = |p: [f64; 4], m: [f64; 2], rng: &mut Rng| {
        let mut row = [0.0; PERCEPTION_DIM];
        for (c, v) in p.iter().enumerate() {
            // Dimension 1 is where along the route the robot is; 0 and 2 are noisy.
            row[c] = if c == 1 { *v } else { v + noise * rng.normal() };
        }
        d.perception.extend_from_slice(&row);
        d.motor.extend_from_slice(&m);
    };
    for i in 0..own {
        push([sign, i as f64 / own.max(1) as f64, 0.0, 0.0], [0.3, 0.0], rng);
    }
    for i in 0..shared {
        let junction = i + TURN >= shared;
        let steer = if junction { 0.3 * sign } else { 0.0 };
        let seen = if junction { 1.0 } else { 0.0 };
        push([0.0, 1.0 + 4.0 * i as f64 / shared as f64, 0.0, seen], [0.3, steer], rng);
    }
    for i in 0..20 {
        push([0.0, 5.0 + i as f64 / 20.0, sign, 0.0], [0.3, 0.3 * sign], rng);
    }
    d.end = Some([10.0 * sign, 0.0]);
    d.route = Some(if sign > 0.0 { "A" } else { "B" }.to_string());
    d
}

/// A self-organizing memory with one location per training pair (the protocol's).
fn template(locations: usize) -> SelfOrganizingSDM {
    let cfg = SdmConfig {
        locations,
        input_dim: address_dim(PERCEPTION_DIM, 0),
        output_dim: 2,
        seed: 3,
        ..SdmConfig::default()
    };
    SelfOrganizingSDM::new(cfg).unwrap()
}

fn fit(own: usize, shared: usize, mode: DestinationMode) -> Navigator {
    let mut rng = Rng::with_stream(7, 0);
    let demos: Vec<TrainingDemo> =
        (0..6).map(|i| stream(if i % 2 == 0 { 1.0 } else { -1.0 }, own, shared, 0.02, &mut rng)).collect();
    let pairs = demos.iter().map(|d| d.motor.len() / 2).sum();
    Navigator::fit(&template(pairs), &demos, 1, 0, Some((mode, DestinationConfig::default())), &Layout::seed()).unwrap()
}

/// The mean steering over the last TURN shared steps, driven open loop on a fresh
/// noisy stream of route `sign`.
fn turn_steering(nav: &mut Navigator, sign: f64, own: usize, shared: usize, seed: u64) -> f64 {
    let mut rng = Rng::with_stream(seed, 1);
    let d = stream(sign, own, shared, 0.02, &mut rng);
    let rows: Vec<&[f64]> = d.perception.chunks(PERCEPTION_DIM).collect();
    let mut sum = 0.0;
    for (t, p) in rows.iter().enumerate() {
        let out = nav.act(p).unwrap();
        if t >= own + shared - TURN && t < own + shared {
            sum += out[1];
        }
    }
    sum / TURN as f64
}

/// Two routes identical for `shared` steps (1000 steps: 250 s of driving, ten times
/// the context methods' lag), and no lag in the code: the belief formed
/// before the shared stretch chooses the turn at its end, either way round.
#[test]
fn a_shared_stretch_of_any_length_is_resolved_from_the_history() {
    for shared in [50usize, 1000] {
        let mut nav = fit(20, shared, DestinationMode::Belief);
        assert_eq!(nav.destinations().unwrap().list.len(), 2);
        for (sign, seed) in [(1.0, 11), (-1.0, 12)] {
            Controller::reset(&mut nav);
            let s = turn_steering(&mut nav, sign, 20, shared, seed);
            assert!(s * sign > 0.25, "shared {shared}, route {sign}: steering {s}");
            let b = Controller::belief(&nav).unwrap();
            let own = if sign > 0.0 { 0 } else { 1 };
            assert!(b[own] > 0.99, "shared {shared}: belief {b:?}");
        }
    }
}

/// Routes that share their start: the history holds nothing, so a navigator that
/// is not told the goal cannot choose the turn; told, it takes the goal's.
#[test]
fn a_navigator_told_the_goal_takes_its_branch() {
    let shared = 100;
    let mut told = fit(0, shared, DestinationMode::Goal);
    let e = told.act(&[0.0; PERCEPTION_DIM]).unwrap_err().to_string();
    assert!(e.contains("told the goal"), "{e}");
    for (sign, seed) in [(1.0, 5), (-1.0, 6)] {
        told.set_goal(&Region { center: [10.0 * sign, 0.3], radius: 0.4 }).unwrap();
        Controller::reset(&mut told);
        let s = turn_steering(&mut told, sign, 0, shared, seed);
        assert!(s * sign > 0.25, "told route {sign}: steering {s}");
    }
    // Not told, the turn is a guess: right about as often as wrong (20 streams).
    let mut blind = fit(0, shared, DestinationMode::Belief);
    let mut right = 0;
    for seed in 0..10 {
        for sign in [1.0, -1.0] {
            Controller::reset(&mut blind);
            right += usize::from(turn_steering(&mut blind, sign, 0, shared, 100 + seed) * sign > 0.0);
        }
    }
    assert!((5..=15).contains(&right), "not told, {right} of 20 turns right");
    let e = told.set_goal(&Region { center: [0.0, 7.0], radius: 0.4 }).unwrap_err().to_string();
    assert!(e.contains("no demonstration ends"), "{e}");
}

#[test]
fn a_destination_navigator_survives_its_model_file() {
    let mut nav = fit(20, 30, DestinationMode::Belief);
    let dir = std::env::temp_dir().join(format!("psdm-nav-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("nav.psdm");
    psdm_sim::navigator::file::save(&nav, &path, &serde_json::json!({"note": 1})).unwrap();
    let (mut back, extra) = psdm_sim::navigator::file::load(&path).unwrap();
    assert_eq!(extra["note"], 1);
    let d = back.destinations().unwrap();
    assert_eq!(d.mode, DestinationMode::Belief);
    assert_eq!(d.list, nav.destinations().unwrap().list);
    assert_eq!(d.noise_floor(), nav.destinations().unwrap().noise_floor());
    let mut rng = Rng::with_stream(9, 1);
    let s = stream(1.0, 20, 30, 0.02, &mut rng);
    Controller::reset(&mut nav);
    Controller::reset(&mut back);
    for p in s.perception.chunks(PERCEPTION_DIM) {
        assert_eq!(nav.act(p).unwrap(), back.act(p).unwrap());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn demonstrations_without_an_end_are_refused() {
    let mut rng = Rng::with_stream(1, 0);
    let mut d = stream(1.0, 5, 5, 0.02, &mut rng);
    d.end = None;
    let e = Navigator::fit(
        &template(16),
        &[d],
        1,
        0,
        Some((DestinationMode::Belief, DestinationConfig::default())),
        &Layout::seed(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("demonstration 0 has no final position"), "{e}");
}

/// The context address: rows [p_t, p_{t-L}], with p_0 standing in while t < L.
#[test]
fn context_rows_are_now_and_lag_back() {
    let lag = 3;
    let seq: Vec<f64> = (0..7 * PERCEPTION_DIM).map(|i| i as f64).collect();
    let rows = psdm_sim::navigator::context_rows(&seq, PERCEPTION_DIM, lag);
    assert_eq!(rows.len(), 2 * seq.len());
    let step = |t: usize| &seq[t * PERCEPTION_DIM..(t + 1) * PERCEPTION_DIM];
    for (t, row) in rows.chunks(2 * PERCEPTION_DIM).enumerate() {
        assert_eq!(&row[..PERCEPTION_DIM], step(t), "now, t = {t}");
        assert_eq!(&row[PERCEPTION_DIM..], step(t.saturating_sub(lag)), "back, t = {t}");
    }
    assert_eq!(psdm_sim::navigator::context_rows(&seq, PERCEPTION_DIM, 0), seq);
}

/// The navigator builds the same context address step by step in `act` as it
/// trained on: a lookup table on it replays a demonstration whose perceptions
/// repeat with different motors exactly, and without the context it cannot.
#[test]
fn navigator_acts_on_the_context_it_trained_on() {
    // Dimension 0: 0, 1, 2, 3, 3, 4, 4, 5, 5, ...: p_t alone repeats, (p_t, p_{t-3}) does not.
    let values: Vec<f64> =
        (0..20).map(|t: usize| if t < 3 { t as f64 } else { (3 + t.saturating_sub(3) / 2) as f64 }).collect();
    let mut demo = TrainingDemo::default();
    for (t, v) in values.iter().enumerate() {
        let mut row = [0.0; PERCEPTION_DIM];
        row[0] = *v;
        row[1] = 1.0;
        demo.perception.extend_from_slice(&row);
        demo.motor.extend_from_slice(&[0.1 + 0.01 * t as f64, -0.02 * t as f64]);
    }
    let replay = |lag: usize| {
        let table = psdm_core::NearestNeighbour::new(address_dim(PERCEPTION_DIM, lag), 2).unwrap();
        let nav = Navigator::fit(&table, std::slice::from_ref(&demo), 1, lag, None, &Layout::seed()).unwrap();
        nav.predict(&demo.perception, None).unwrap()
    };
    let err = |got: Vec<f64>| got.iter().zip(&demo.motor).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(err(replay(3)) < 1e-9, "with the context: {}", err(replay(3)));
    assert!(err(replay(0)) > 0.005, "without it the repeats alias: {}", err(replay(0)));
}
