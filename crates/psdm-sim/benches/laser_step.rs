//! The navigation step of a laser robot (issue "any robot": at most 1 ms): one
//! step = a 360-beam scan with noise, binned to 24, the navigator's act, the
//! layers, the motion with contact. The navigators are trained as the suites
//! train them (12 noisy demonstrations per route of the example lidar-aliasing
//! arena, one location per pair); every trial runs its full budget. One thread;
//! `cargo bench -p psdm-sim --bench laser_step`.

use std::path::PathBuf;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use psdm_core::{Gamma, Memory, PredictiveSDM, SdmConfig};
use psdm_sim::{Arena, DestinationConfig, DestinationMode, Navigator, PurePursuit, TrainingDemo, TrialSpec};
use psdm_sim::{record, run_trials, sense};

fn bench(c: &mut Criterion) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/arenas/lidar-aliasing.toml");
    let mut a = Arena::load(&path).unwrap();
    let mut demos = Vec::new();
    for (r, route) in a.routes.iter().enumerate() {
        for i in 0..12u64 {
            let d = record(&a, route, None, Some(1000 * r as u64 + i), None).unwrap().demonstration;
            let poses: Vec<f64> = d.pose.iter().flatten().copied().collect();
            let motor = d.motor.iter().flatten().copied().collect();
            let route = Some(route.name.clone());
            demos.push(TrainingDemo::with_poses(d.perception.clone(), motor, &poses, route, "demo").unwrap());
        }
    }
    let pairs: usize = demos.iter().map(|d| d.motor.len() / 2).sum();
    let n = a.body.layout.dim();
    let cfg = SdmConfig { locations: pairs, input_dim: n, ..SdmConfig::default() };
    let h8 = PredictiveSDM::new(cfg, 8, Gamma::Uniform).unwrap();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let fit = |t: &dyn Memory, d| pool.install(|| Navigator::fit(t, &demos, 1, 0, d, &a.body.layout).unwrap());
    let belief = fit(&h8, Some((DestinationMode::Belief, DestinationConfig::default())));
    let told = fit(&h8, Some((DestinationMode::Goal, DestinationConfig::default())));
    // Every trial runs the full budget: no goal is reached, nothing ends it early.
    a.trial.stuck_window = usize::MAX;
    a.trial.max_collisions = usize::MAX;
    let steps = 200;
    let start = PurePursuit::for_arena(&a, &a.routes[0]).start_pose();
    let spec = TrialSpec {
        start,
        goal: psdm_sim::Region { center: [-100.0, -100.0], radius: 0.1 },
        goal_name: "nowhere".into(),
        other_goals: vec![],
        seed: Some(1),
        max_steps: Some(steps),
        kidnap: None,
    };
    let one = [spec];
    let mut g = c.benchmark_group(format!("laser step (360 beams, 24 bins), m = {pairs}"));
    g.sample_size(10);
    let mut rng = psdm_core::rng::Rng::new(3);
    g.throughput(Throughput::Elements(1));
    g.bench_function("scan alone", |b| b.iter(|| sense(&a, &start, Some(&mut rng))));
    g.throughput(Throughput::Elements(steps as u64));
    assert_eq!(pool.install(|| run_trials(&a, &belief, &one).unwrap())[0].steps, steps);
    g.bench_function("predictive-h8-belief: trial step", |b| {
        b.iter(|| pool.install(|| run_trials(&a, &belief, &one).unwrap()))
    });
    // Told route D's goal from route A's start: the trial's own steps are the count.
    let mut to_d = one[0].clone();
    to_d.goal = a.goal_region("D").unwrap();
    let to_d = [to_d];
    let taken = pool.install(|| run_trials(&a, &told, &to_d).unwrap())[0].steps;
    g.throughput(Throughput::Elements(taken as u64));
    g.bench_function(format!("predictive-h8-goal: trial step ({taken} steps)"), |b| {
        b.iter(|| pool.install(|| run_trials(&a, &told, &to_d).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
