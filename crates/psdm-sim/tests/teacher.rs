//! The teacher on the example arenas, and the teleoperation log format.

use std::path::PathBuf;

use psdm_sim::Controller;
use psdm_sim::{Arena, Demonstration, Drive, PurePursuit, TrialSpec, record, run_trial, run_trials};

fn example(name: &str) -> Arena {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/arenas").join(name);
    Arena::load(&p).unwrap()
}

#[test]
fn teacher_drives_every_route_of_both_examples_without_collision() {
    for name in ["homing.toml", "aliasing.toml", "lidar-homing.toml", "lidar-aliasing.toml"] {
        let a = example(name);
        for route in &a.routes {
            for seed in [None, Some(1), Some(2)] {
                let rep = record(&a, route, None, seed, None).unwrap();
                assert!(rep.reached_goal, "{name} {}: goal not reached (seed {seed:?})", route.name);
                assert_eq!(rep.collisions, 0, "{name} {}: blocked", route.name);
                let d = &rep.demonstration;
                assert!(d.len() > 20);
                // No bump and no obstacle in front of the teacher along the way.
                let last = d.pose[d.len() - 1];
                let g = route.goal();
                assert!(((last[0] - g[0]).powi(2) + (last[1] - g[1]).powi(2)).sqrt() < 0.5);
            }
        }
    }
}

#[test]
fn teacher_as_a_trial_controller_succeeds_under_the_layers() {
    for name in ["homing.toml", "aliasing.toml", "lidar-homing.toml", "lidar-aliasing.toml"] {
        let a = example(name);
        for route in &a.routes {
            let mut t = PurePursuit::for_arena(&a, route);
            let spec = TrialSpec {
                start: t.start_pose(),
                goal: a.route_goal(route),
                goal_name: route.name.clone(),
                other_goals: vec![],
                seed: Some(3),
                max_steps: None,
                kidnap: None,
            };
            t.reset();
            let res = run_trial(&a, &mut t as &mut dyn Controller, &spec).unwrap();
            assert_eq!(res.outcome.name(), "success", "{name} {}", route.name);
            assert_eq!(res.collisions, 0, "{name} {}", route.name);
        }
    }
}

#[test]
fn csv_round_trip_is_exact() {
    let a = example("aliasing.toml");
    let d = record(&a, &a.routes[0], None, Some(5), None).unwrap().demonstration;
    let text = d.to_csv();
    let back = Demonstration::from_csv(&text, "mem.csv").unwrap();
    assert_eq!(back, d);
    assert!(text.starts_with("time,x,y,heading,photo_0,"));
}

#[test]
fn arrays_without_poses_or_times_get_zeros_and_step_numbers() {
    let (p, m) = ((0..8).map(f64::from).collect::<Vec<_>>(), vec![0.1, 0.2, 0.3, 0.4]);
    let d = Demonstration::from_arrays((p.clone(), 2), (m.clone(), 2), None, None, None, Drive::Ackermann).unwrap();
    assert_eq!((d.time.clone(), d.pose.clone(), d.dim()), (vec![0.0, 1.0], vec![[0.0; 3]; 2], 4));
    assert_eq!((d.perception_flat(), d.motor_flat()), (p.clone(), m.clone()));
    let pose = Some((vec![1.0, 2.0, 0.5, 1.5, 2.0, 0.5], 2));
    let d =
        Demonstration::from_arrays((p.clone(), 2), (m.clone(), 2), pose, Some(vec![0.0, 0.25]), None, Drive::Ackermann);
    assert_eq!(d.unwrap().pose[1], [1.5, 2.0, 0.5]);
    let e = Demonstration::from_arrays((p, 2), (m[..2].to_vec(), 1), None, None, None, Drive::Ackermann).unwrap_err();
    assert_eq!(
        e.to_string(),
        "demonstration: expected as many rows in each array, got perception has 2 rows, motor 1, pose 2"
    );
}

#[test]
fn csv_errors_name_the_line_and_column() {
    let a = example("aliasing.toml");
    let d = record(&a, &a.routes[0], None, None, Some(3)).unwrap().demonstration;
    let text = d.to_csv();
    let bad = text.replacen("time,", "tim,", 1);
    let e = Demonstration::from_csv(&bad, "log.csv").unwrap_err().to_string();
    assert!(e.contains("log.csv") && e.contains("missing column 'time'"), "{e}");
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut f: Vec<&str> = lines[2].split(',').collect();
    f[1] = "abc";
    lines[2] = f.join(",");
    let e = Demonstration::from_csv(&lines.join("\n"), "log.csv").unwrap_err().to_string();
    assert!(e.contains("line 3, column 'x': 'abc' is not a number"), "{e}");
    let mut f: Vec<&str> = text.lines().nth(1).unwrap().split(',').collect();
    f[5] = "NaN";
    let e = Demonstration::from_csv(&format!("{}\n{}\n", text.lines().next().unwrap(), f.join(",")), "log.csv")
        .unwrap_err()
        .to_string();
    assert!(e.contains("column 'photo_1'") && e.contains("not finite"), "{e}");
    let e = Demonstration::from_csv(text.lines().next().unwrap(), "log.csv").unwrap_err().to_string();
    assert!(e.contains("no steps"), "{e}");
}

#[test]
fn trial_batches_do_not_depend_on_the_thread_count() {
    let a = example("homing.toml");
    let home = a.home.unwrap();
    let route = &a.routes[1];
    let t = PurePursuit::for_arena(&a, route);
    let specs: Vec<TrialSpec> = (0..12)
        .map(|i| TrialSpec {
            start: t.start_pose(),
            goal: home,
            goal_name: "home".into(),
            other_goals: vec![],
            seed: Some(100 + i),
            max_steps: None,
            kidnap: None,
        })
        .collect();
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| run_trials(&a, &t, &specs).unwrap())
    };
    let one = run(1);
    let two = run(2);
    assert_eq!(one.len(), 12);
    for (x, y) in one.iter().zip(&two) {
        assert_eq!(x.poses, y.poses);
        assert_eq!(x.motors, y.motors);
        assert_eq!(x.outcome, y.outcome);
    }
    // Different seeds, different noise.
    assert_ne!(one[0].poses, one[1].poses);
}
