//! Simulation steps per second with all 21 sensors on, in both example arenas:
//! one step = sense (5 bumps, 6 photo, 6 tilted, 4 IR, with noise) + layers + motion.
//! Single thread (one trial) and all threads (a batch of trials).

use std::path::PathBuf;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use psdm_sim::{Arena, PurePursuit, TrialSpec, run_trials};

fn example(name: &str) -> Arena {
    Arena::load(&PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/arenas").join(name)).unwrap()
}

fn bench(c: &mut Criterion) {
    for name in ["homing.toml", "aliasing.toml"] {
        let mut a = example(name);
        // Run every trial for the full budget: no stuck or collision cut-off.
        a.trial.stuck_window = usize::MAX;
        a.trial.max_collisions = usize::MAX;
        let route = &a.routes[0];
        let teacher = PurePursuit::for_arena(&a, route);
        // A goal nobody reaches: every trial runs the full step budget.
        let steps = 1000;
        let spec = |seed| TrialSpec {
            start: teacher.start_pose(),
            goal: psdm_sim::Region { center: [-100.0, -100.0], radius: 0.1 },
            goal_name: "nowhere".into(),
            other_goals: vec![],
            seed: Some(seed),
            max_steps: Some(steps),
            kidnap: None,
        };
        let mut g = c.benchmark_group(format!("sim/{name}"));
        g.throughput(Throughput::Elements(steps as u64));
        let one = [spec(1)];
        assert_eq!(run_trials(&a, &teacher, &one).unwrap()[0].steps, steps);
        let pool1 = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        g.bench_function("1 thread", |bch| bch.iter(|| pool1.install(|| run_trials(&a, &teacher, &one).unwrap())));
        let threads = rayon::current_num_threads();
        let batch: Vec<TrialSpec> = (0..8 * threads as u64).map(spec).collect();
        g.throughput(Throughput::Elements((steps * batch.len()) as u64));
        g.bench_function(format!("{threads} threads, batch of {}", batch.len()), |bch| {
            bch.iter(|| run_trials(&a, &teacher, &batch).unwrap())
        });
        g.finish();
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench
}
criterion_main!(benches);
