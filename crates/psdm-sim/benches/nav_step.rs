//! The navigation step of the memories, against the work the seed's equations
//! ask for: one saliency over all m addresses plus the bank sums (the dense
//! kernels, the reference of issue 14's "within 2x"). The navigators are trained
//! as the suites train them, one location per pair, on the example aliasing
//! arena's teacher recordings (4 routes x 12 noisy demonstrations, about 7,000
//! pairs); the told navigators go to route A's goal, the graph navigator without
//! odometry (`predict`). A second group replays what the graph navigator saw in
//! closed loop (perceptions and wheel odometry, from every route's start to every
//! goal) through both told navigators: the step as a trial runs it. One thread;
//! `cargo bench -p psdm-sim --bench nav_step`.

use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use psdm_core::{Gamma, Memory, PredictiveSDM, SdmConfig, SelfOrganizingSDM};
use psdm_sim::{
    Arena, Controller, DestinationConfig, DestinationMode, Episode, Layout, Navigator, Observation, Pose, Region,
    TrainingDemo, TrialSpec, record,
};

fn demos() -> Vec<TrainingDemo> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/arenas/aliasing.toml");
    let a = Arena::load(&path).unwrap();
    let mut out = Vec::new();
    for (r, route) in a.routes.iter().enumerate() {
        for i in 0..12u64 {
            let d = record(&a, route, None, Some(1000 * r as u64 + i), None).unwrap().demonstration;
            let poses: Vec<f64> = d.pose.iter().flatten().copied().collect();
            let motor = d.motor.iter().flatten().copied().collect();
            let route = Some(route.name.clone());
            out.push(TrainingDemo::with_poses(d.perception.clone(), motor, &poses, route, "demo").unwrap());
        }
    }
    out
}

fn bench(c: &mut Criterion) {
    // One thread: every measured call runs inside a one-thread pool.
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let demos = demos();
    let pairs: usize = demos.iter().map(|d| d.motor.len() / 2).sum();
    let cfg = SdmConfig { locations: pairs, ..SdmConfig::default() };
    let probe: Vec<f64> = demos.iter().flat_map(|d| d.perception.iter().copied()).take(2000 * 16).collect();
    let so = SelfOrganizingSDM::new(cfg.clone()).unwrap();
    let h8 = PredictiveSDM::new(cfg, 8, Gamma::Uniform).unwrap();
    let belief = Some((DestinationMode::Belief, DestinationConfig::default()));
    let fit = |t: &dyn Memory, d| pool.install(|| Navigator::fit(t, &demos, 1, 0, d, &Layout::seed()).unwrap());
    let told = |m| Some((m, DestinationConfig::default()));
    let navs = [
        ("self-organizing", fit(&so, None)),
        ("predictive-h8", fit(&h8, None)),
        ("predictive-h8-belief", fit(&h8, belief)),
        ("predictive-h8-goal", fit(&h8, told(DestinationMode::Goal))),
        ("predictive-h8-graph", fit(&h8, told(DestinationMode::Graph))),
    ];
    // The told navigators go to route A's goal.
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/arenas/aliasing.toml");
    let goal = Arena::load(&path).unwrap().goal_region("A").unwrap();
    let mut g = c.benchmark_group(format!("navigation step, m = {pairs}"));
    g.sample_size(10);
    for (name, nav) in &navs {
        let goal = nav.destinations().is_some_and(|d| d.mode.told()).then_some(&goal);
        g.bench_function(format!("{name}, 2,000 steps"), |b| {
            b.iter(|| pool.install(|| nav.predict(&probe, goal).unwrap()))
        });
    }
    // The reference: one dense saliency over all m addresses plus the H = 9 bank
    // sums, per step, on the trained predictive memory's addresses.
    let Some(psdm_core::Model::Predictive(mem)) = navs[1].1.memory.to_model() else { unreachable!() };
    let (m, n, k) = (pairs, 16, 2);
    let scaled = navs[1].1.perception.forward_rows(&probe);
    g.bench_function("dense saliency + 9 bank sums, 2,000 steps", |b| {
        b.iter(|| {
            pool.install(|| {
                let mut s = vec![0.0; m];
                let mut est = vec![0.0; 9 * k];
                for p in scaled.chunks(n) {
                    psdm_core::dense_saliency_into(mem.addresses(), n, p, mem.temperature(), &mut s);
                    for (i, e) in est.chunks_mut(k).enumerate() {
                        let bank = &mem.banks()[i * m * k..(i + 1) * m * k];
                        for c in 0..k {
                            e[c] = s.iter().zip(bank.chunks(k)).map(|(sj, b)| sj * b[c]).sum();
                        }
                    }
                }
                est
            })
        })
    });
    g.finish();

    // In closed loop: what the graph navigator saw on its way to A's goal from each
    // route's start (perceptions and wheel odometry, noisy as in a trial), replayed
    // step by step through `Controller::command` for both told navigators.
    let arena = Arena::load(&path).unwrap();
    let mut runs = Vec::new();
    for to in &arena.routes {
        let goal = arena.goal_region(&to.name).unwrap();
        for from in &arena.routes {
            runs.push((goal, drive(&arena, &navs[4].1, from, &goal)));
        }
    }
    let steps: usize = runs.iter().map(|r| r.1.len()).sum();
    let mut g = c.benchmark_group(format!("closed-loop step, m = {pairs}, every route's start to every goal"));
    g.sample_size(10);
    g.throughput(criterion::Throughput::Elements(steps as u64));
    for (name, nav) in navs.iter().filter(|(_, n)| n.destinations().is_some_and(|d| d.mode.told())) {
        g.bench_function(*name, |b| {
            b.iter(|| {
                pool.install(|| {
                    let mut nav = nav.clone();
                    let mut last = [0.0; 2];
                    for (goal, run) in &runs {
                        Controller::reset(&mut nav);
                        nav.set_goal(goal).unwrap();
                        for (perception, odometry) in run {
                            last = nav.act_moved(perception, Some(*odometry)).unwrap();
                        }
                    }
                    last
                })
            })
        });
    }
    g.finish();
}

/// A trial of `nav` from the start of `route` (facing its first leg) told `goal`,
/// no other goal ending it: the perception and the odometry of every step.
fn drive(arena: &Arena, nav: &Navigator, route: &psdm_sim::Route, goal: &Region) -> Vec<(Vec<f64>, [f64; 3])> {
    let [a, b] = [route.waypoints[0], route.waypoints[1]];
    let start = Pose::new(a[0], a[1], (b[1] - a[1]).atan2(b[0] - a[0]));
    let spec = TrialSpec {
        start,
        goal: *goal,
        goal_name: "told".into(),
        other_goals: Vec::new(),
        seed: Some(7),
        max_steps: None,
        kidnap: None,
    };
    let mut nav = nav.clone();
    Controller::reset(&mut nav);
    nav.set_goal(goal).unwrap();
    let mut ep = Episode::start(arena, &spec).unwrap();
    let mut out = Vec::new();
    while !ep.done() {
        let (step, pose, odometry) = (ep.steps(), *ep.pose(), ep.odometry());
        let (readings, perception) = ep.sense(arena);
        let obs = Observation { step, pose: &pose, readings, perception, odometry };
        let command = nav.command(&obs).unwrap();
        out.push((perception.to_vec(), odometry));
        ep.act(arena, command, true).unwrap();
    }
    out
}

criterion_group!(benches, bench);
criterion_main!(benches);
