//! The graph navigator on the example aliasing arena: composing routes, being
//! kidnapped, keeping clear of the goals it is not told, its landmarks and model
//! file; and the wheel odometry and kidnapping of a trial.

use std::f64::consts::{PI, TAU};
use std::path::PathBuf;

use psdm_core::{SdmConfig, SelfOrganizingSDM};
use psdm_sim::navigator::address_dim;
use psdm_sim::navigator::route_graph::{DemoRows, GraphConfig, Nodes, RouteGraph};
use psdm_sim::{
    Arena, DestinationConfig, DestinationMode, Episode, Navigator, Outcome, Pose, Region, TrainingDemo, TrialSpec,
    record, run_trial,
};
use psdm_sim::{Layout, PERCEPTION_DIM};

fn example(name: &str) -> Arena {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/arenas").join(name);
    Arena::load(&p).unwrap()
}

/// A graph navigator trained on `per_route` noisy demonstrations of every route.
fn graph_navigator(arena: &Arena, per_route: u64) -> Navigator {
    let mut demos = Vec::new();
    for (i, r) in arena.routes.iter().enumerate() {
        for k in 0..per_route {
            let d = record(arena, r, None, Some(1000 * i as u64 + k), None).unwrap().demonstration;
            let motor = d.motor.iter().flatten().copied().collect();
            let poses: Vec<f64> = d.pose.iter().flatten().copied().collect();
            let route = Some(r.name.clone());
            demos.push(TrainingDemo::with_poses(d.perception.clone(), motor, &poses, route, "demo").unwrap());
        }
    }
    let pairs: usize = demos.iter().map(|d| d.motor.len() / 2).sum();
    let cfg = SdmConfig {
        locations: pairs,
        input_dim: address_dim(PERCEPTION_DIM, 0),
        output_dim: 2,
        seed: 3,
        ..SdmConfig::default()
    };
    let mem = SelfOrganizingSDM::new(cfg).unwrap();
    let dest = Some((DestinationMode::Graph, DestinationConfig::default()));
    Navigator::fit(&mem, &demos, 1, 0, dest, &Layout::seed()).unwrap()
}

fn spec(arena: &Arena, start: Pose, goal: &str, seed: u64, kidnap: Option<(usize, Pose)>) -> TrialSpec {
    let others: Vec<(String, Region)> = arena
        .routes
        .iter()
        .filter(|r| r.name != goal)
        .map(|r| (r.name.clone(), arena.goal_region(&r.name).unwrap()))
        .collect();
    TrialSpec {
        start,
        goal: arena.goal_region(goal).unwrap(),
        goal_name: goal.to_string(),
        other_goals: others,
        seed: Some(seed),
        max_steps: None,
        kidnap,
    }
}

fn route_start(arena: &Arena, name: &str) -> Pose {
    let w = &arena.routes.iter().find(|r| r.name == name).unwrap().waypoints;
    Pose::new(w[0][0], w[0][1], (w[1][1] - w[0][1]).atan2(w[1][0] - w[0][0]))
}

/// Route C runs west to east across the arena; A's last leg crosses it on its way
/// north-west to A's goal. No demonstration drives from C's start to A's goal:
/// the robot must leave C where A crosses it.
#[test]
fn a_robot_on_route_c_told_goal_a_switches_routes_where_they_cross() {
    let arena = example("aliasing.toml");
    let nav = graph_navigator(&arena, 6);
    let start = route_start(&arena, "C");
    let mut reached = 0;
    for seed in 0..5 {
        let mut c = nav.clone();
        let r = run_trial(&arena, &mut c, &spec(&arena, start, "A", seed, None)).unwrap();
        reached += usize::from(r.outcome == Outcome::Success);
        // It leaves C: it never gets within 1 m of C's end.
        let c_end = arena.goal_region("C").unwrap().center;
        assert!(
            r.poses.iter().all(|p| (p[0] - c_end[0]).hypot(p[1] - c_end[1]) > 1.0),
            "seed {seed}: drove on to C's goal"
        );
    }
    assert!(reached >= 4, "reached A from C's start in {reached} of 5 trials");
}

/// Carried from route A's first stretch to route D's start mid-run, unseen by its
/// odometry, the robot finds itself again on D and still reaches A's goal, which
/// D crosses A's route on the way to.
#[test]
fn a_kidnapped_robot_finds_itself_again_and_reaches_its_goal() {
    let arena = example("aliasing.toml");
    let nav = graph_navigator(&arena, 6);
    let to = route_start(&arena, "D");
    let mut reached = 0;
    for seed in 0..5 {
        let mut c = nav.clone();
        let s = spec(&arena, route_start(&arena, "A"), "A", seed, Some((60, to)));
        let r = run_trial(&arena, &mut c, &s).unwrap();
        // The trial's record shows the carry: the pose after step 60 is D's start.
        assert_eq!(r.poses[60], [to.x, to.y, to.heading_rad]);
        reached += usize::from(r.outcome == Outcome::Success);
    }
    assert!(reached >= 4, "reached A after the kidnapping in {reached} of 5 trials");
}

#[test]
fn the_graph_navigator_survives_its_model_file() {
    let arena = example("aliasing.toml");
    let nav = graph_navigator(&arena, 3);
    let dir = std::env::temp_dir().join(format!("psdm-graph-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("g.psdm");
    psdm_sim::navigator::file::save(&nav, &path, &serde_json::Value::Null).unwrap();
    let (back, _) = psdm_sim::navigator::file::load(&path).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    let (a, b) = (nav.graph().unwrap(), back.graph().unwrap());
    assert_eq!(a.graph.nodes, b.graph.nodes);
    assert_eq!(a.graph.config, b.graph.config);
    // The landmarks are read back, not fitted again: the same to the bit.
    let (la, lb) = (a.landmarks.as_ref().unwrap(), b.landmarks.as_ref().unwrap());
    assert_eq!((la.light, &la.beacons), (lb.light, &lb.beacons));
    assert_eq!((la.rms_photo.to_bits(), la.rms_ir.to_bits()), (lb.rms_photo.to_bits(), lb.rms_ir.to_bits()));
    let start = route_start(&arena, "B");
    let s = spec(&arena, start, "B", 9, None);
    let (mut x, mut y) = (nav.clone(), back);
    let (rx, ry) = (run_trial(&arena, &mut x, &s).unwrap(), run_trial(&arena, &mut y, &s).unwrap());
    assert_eq!(rx.poses, ry.poses);
}

/// Two parallel demonstrations, the second a metre to the side: the cost-to-go
/// runs along each, a hop joins them, and a node of the goal's demonstration
/// needs no hop.
#[test]
fn cost_to_go_follows_the_demonstrations_and_hops_between_them() {
    let n = psdm_sim::PERCEPTION_DIM;
    let mut rows = Vec::new();
    let mut data = Vec::new();
    for (d, y) in [(0usize, 0.0), (1, 1.0)] {
        let xy: Vec<f64> = (0..50).flat_map(|t| [0.1 * t as f64, y + 0.001 * (t * t) as f64]).collect();
        data.push((vec![0.0; 50 * n], [0.3, 0.1].repeat(50), xy, d));
    }
    for (p, m, xy, d) in &data {
        rows.push(DemoRows { perception: p, motor: m, xy, heading: None, destination: *d });
    }
    let nodes = Nodes::sample(&rows, 0.1);
    let g = RouteGraph::new(nodes, GraphConfig::default()).unwrap();
    let ctg = g.cost_to_go(&[1], &[]);
    let k = g.nodes.len();
    let last1 = k - 1;
    assert_eq!(ctg[last1], 0.0);
    // Along demonstration 1, the cost falls toward its end.
    let of1: Vec<usize> = (0..k).filter(|&u| g.nodes.demo[u] == 1).collect();
    assert!(of1.windows(2).all(|w| ctg[w[0]] > ctg[w[1]]));
    // Demonstration 0 reaches it only by a hop: at least 3 times the metre between.
    let first0 = 0;
    assert!(ctg[first0].is_finite() && ctg[first0] > ctg[of1[0]]);
    // Keeping away from demonstration 1's end blocks nothing of destination 1 itself.
    assert_eq!(g.cost_to_go(&[1], &[[g.nodes.pose[last1][0], g.nodes.pose[last1][1]]])[first0], ctg[first0]);
}

/// The odometry measures the motion in the robot's frame (noise-free: exactly);
/// a kidnapping moves the robot without the odometry seeing it.
#[test]
fn odometry_measures_each_step_and_misses_a_kidnapping() {
    let arena = example("aliasing.toml");
    let start = Pose::new(2.0, 2.0, 0.3);
    let to = Pose::new(7.0, 7.0, -1.0);
    let goal = Region { center: [9.0, 9.5], radius: 0.3 };
    let goal_name = goal.label();
    let s = TrialSpec {
        start,
        goal,
        goal_name,
        other_goals: vec![],
        seed: None,
        max_steps: Some(30),
        kidnap: Some((10, to)),
    };
    let mut ep = Episode::start(&arena, &s).unwrap();
    assert_eq!(ep.odometry(), [0.0; 3]);
    for step in 0..20 {
        let before = *ep.pose();
        ep.act(&arena, [0.3, 0.2], false).unwrap();
        let after = if step == 9 { None } else { Some(*ep.pose()) };
        let [f, l, t] = ep.odometry();
        if let Some(a) = after {
            let (sn, cs) = before.heading_rad.sin_cos();
            let (dx, dy) = (a.x - before.x, a.y - before.y);
            assert!((f - (cs * dx + sn * dy)).abs() < 1e-12 && (l - (-sn * dx + cs * dy)).abs() < 1e-12);
            assert!((t - psdm_sim::world::pose::wrap(a.heading_rad - before.heading_rad)).abs() < 1e-12);
        } else {
            // Step 10 ends at the kidnap pose; its odometry is the short step driven.
            assert_eq!(*ep.pose(), to);
            assert!(f.hypot(l) < 0.1, "the odometry saw the carry: {f}, {l}");
        }
    }
    let bad = TrialSpec { kidnap: Some((5, Pose::new(-1.0, 5.0, 0.0))), ..s };
    assert!(Episode::start(&arena, &bad).is_err());
}

/// The record of a graph navigator's trial holds, after every step, where it
/// believed it was and the path it planned: what the replay draws. Where it was
/// confident, its estimate lies near the true pose, and its plan starts near it.
#[test]
fn a_graph_trial_records_the_estimate_and_the_plan_at_every_step() {
    let arena = example("aliasing.toml");
    let nav = graph_navigator(&arena, 6);
    let mut c = nav.clone();
    let r = run_trial(&arena, &mut c, &spec(&arena, route_start(&arena, "C"), "A", 0, None)).unwrap();
    assert_eq!(r.localised.len(), r.steps);
    let confident: Vec<(usize, [f64; 3])> =
        r.localised.iter().enumerate().filter_map(|(t, l)| l.estimate.map(|e| (t, e))).collect();
    assert!(confident.len() > r.steps / 2, "confident at {} of {} steps", confident.len(), r.steps);
    // The estimate of step t against the pose it sensed from (before the step).
    let near = confident.iter().filter(|(t, e)| (e[0] - r.poses[*t][0]).hypot(e[1] - r.poses[*t][1]) < 0.5);
    assert!(near.count() * 10 >= confident.len() * 9, "confident estimates within 0.5 m of the truth");
    let planned: Vec<usize> = (0..r.steps).filter(|&t| !r.localised[t].plan.is_empty()).collect();
    assert!(!planned.is_empty());
    for &t in &planned {
        let (first, e) = (r.localised[t].plan[0], r.localised[t].estimate);
        if let Some(e) = e {
            assert!((first[0] - e[0]).hypot(first[1] - e[1]) < 2.0, "step {t}: the plan starts near the estimate");
        }
    }
    // A navigator without a graph records none.
    let teacher = psdm_sim::PurePursuit::for_arena(&arena, arena.route("C").unwrap());
    let mut t = psdm_sim::Driver::Teacher(teacher);
    let r = run_trial(&arena, &mut t, &spec(&arena, route_start(&arena, "C"), "C", 0, None)).unwrap();
    assert!(r.localised.is_empty());
}

/// The landmarks are fitted with the sensors' law on the demonstrations alone,
/// and land where the arena file puts the beacons and the light: the fit sees
/// the robot's recorded heading, which its receivers face.
#[test]
fn the_landmarks_lie_where_the_arena_puts_the_beacons_and_the_light() {
    let arena = example("aliasing.toml");
    let nav = graph_navigator(&arena, 6);
    let lm = nav.graph().unwrap().landmarks.as_ref().unwrap();
    assert_eq!(lm.beacons.len(), arena.beacons.len());
    for b in &arena.beacons {
        let dist = |c: &[f64; 2]| (c[0] - b.position[0]).hypot(c[1] - b.position[1]);
        let (c, k) = lm.beacons.iter().min_by(|x, y| dist(&x.0).total_cmp(&dist(&y.0))).unwrap();
        assert!(
            dist(c) < 0.25,
            "beacon {:?}: the nearest fitted one is {:.3} m away ({:?})",
            b.position,
            dist(c),
            lm.beacons
        );
        assert!((k / b.intensity - 1.0).abs() < 0.15, "beacon {:?}: intensity {k} for {}", b.position, b.intensity);
    }
    // The fit leaves the readings of 0 (the obstacles' shadows) out: fitted to
    // them too, the light came out 0.1 m nearer here, and 0.22 m nearer and 13%
    // dimmer on seed 0 of the aliasing suite.
    let light = arena.light.as_ref().unwrap();
    let d = (lm.light.0[0] - light.position[0]).hypot(lm.light.0[1] - light.position[1]);
    assert!(d < 0.1, "the light fitted at {:?}, {d:.3} m from {:?}", lm.light.0, light.position);
    assert!(
        (lm.light.1 / light.intensity - 1.0).abs() < 0.05,
        "the light's intensity {} for {}",
        lm.light.1,
        light.intensity
    );
    // The receivers' residual without the occluded readings (0.027 here; the true
    // beacons, seen facing the direction of travel, miss the readings by 0.17 RMS).
    assert!(lm.rms_ir < 0.04, "rms_ir {}", lm.rms_ir);
}

/// The nodes face the direction of travel; `facings` gives the recorded heading
/// of the same steps, for the landmarks.
#[test]
fn nodes_face_the_direction_of_travel_and_facings_the_recorded_heading() {
    let n = psdm_sim::PERCEPTION_DIM;
    // Steps of 0.07 m: every other one is a node.
    let xy: Vec<f64> = (0..40).flat_map(|t| [0.07 * t as f64, 0.0]).collect();
    let heading: Vec<f64> = (0..40).map(|t| 0.01 * t as f64).collect();
    let (p, m) = (vec![0.0; 40 * n], [0.3, 0.0].repeat(40));
    let rows = [DemoRows { perception: &p, motor: &m, xy: &xy, heading: Some(&heading), destination: 0 }];
    let nodes = Nodes::sample(&rows, 0.1);
    let facing = Nodes::facings(&rows, 0.1).unwrap();
    assert_eq!(nodes.len(), 20);
    assert_eq!(facing.len(), nodes.len());
    for (u, f) in facing.iter().enumerate() {
        assert_eq!(nodes.pose[u][2], 0.0);
        assert_eq!(*f, heading[2 * u]);
    }
    let without = [DemoRows { heading: None, ..rows[0] }];
    assert_eq!(Nodes::facings(&without, 0.1), None);
}

/// Off the routes, the approach skips a node whose straight line passes where
/// another destination's demonstrations ended, and takes one that does not.
#[test]
fn the_approach_keeps_clear_of_another_destinations_end() {
    let n = psdm_sim::PERCEPTION_DIM;
    // One demonstration along y = 0 from x = 0 to 4.9.
    let xy: Vec<f64> = (0..50).flat_map(|t| [0.1 * t as f64, 0.0]).collect();
    let (p, m) = (vec![0.0; 50 * n], [0.3, 0.0].repeat(50));
    let rows = [DemoRows { perception: &p, motor: &m, xy: &xy, heading: None, destination: 0 }];
    let g = RouteGraph::new(Nodes::sample(&rows, 0.1), GraphConfig::default()).unwrap();
    let ctg = g.cost_to_go(&[0], &[]);
    let pose = [2.0, 2.0, -std::f64::consts::FRAC_PI_2];
    let straight = g.approach(pose, &ctg, &[]).unwrap();
    let q = g.nodes.pose[straight];
    // Put another destination's end just beside that node.
    let end = [q[0], q[1] + 0.3];
    let around = g.approach(pose, &ctg, &[end]).unwrap();
    assert_ne!(around, straight);
    let r = g.nodes.pose[around];
    let (dx, dy) = (r[0] - pose[0], r[1] - pose[1]);
    let t = (((end[0] - pose[0]) * dx + (end[1] - pose[1]) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
    let gap = (pose[0] + t * dx - end[0]).hypot(pose[1] + t * dy - end[1]);
    assert!(gap >= GraphConfig::default().avoid_radius_m.min((end[0] - pose[0]).hypot(end[1] - pose[1])));
}

/// The graph navigator keeps clear of the goals it is not told: started a metre
/// before another destination's goal and facing it, the robot turns or backs away
/// once it knows where it is, and goes on to its own goal.
#[test]
fn started_facing_another_goal_a_metre_away_the_robot_keeps_clear_of_it() {
    let arena = example("aliasing.toml");
    let nav = graph_navigator(&arena, 6);
    let (mut trials, mut reached) = (0, 0);
    for (rival, goal) in [("C", "B"), ("B", "C"), ("A", "C"), ("D", "A")] {
        let g = arena.goal_region(rival).unwrap();
        for k in 0..12 {
            let a = TAU * k as f64 / 12.0;
            let start = Pose::new(g.center[0] + a.cos(), g.center[1] + a.sin(), a + PI);
            let inside = start.x > 0.3 && start.x < 9.7 && start.y > 0.3 && start.y < 9.7;
            if !inside || psdm_sim::world::robot::collides(&arena, &start) {
                continue;
            }
            let r = run_trial(&arena, &mut nav.clone(), &spec(&arena, start, goal, 7 + k, None)).unwrap();
            trials += 1;
            reached += usize::from(r.outcome == Outcome::Success);
        }
    }
    // Without the guard (rolling a command out before it is driven), 17 of these
    // 40 trials reached the told goal.
    assert!(reached * 10 >= trials * 7, "reached the told goal in {reached} of {trials} trials");
}

/// The match grid's lookups and the approach's pruned search find what a scan of
/// every node finds, at poses on, beside and far off the routes.
#[test]
fn the_grid_lookups_find_what_a_scan_of_every_node_finds() {
    let arena = example("aliasing.toml");
    let nav = graph_navigator(&arena, 2);
    let g = &nav.graph().unwrap().graph;
    let c = &g.config;
    let [x0, y0, x1, y1] = g.bounds();
    let mut rng = psdm_core::rng::Rng::new(11);
    let ctg = g.cost_to_go(&[0], &[]);
    let ends = [[2.0, 5.0], [12.0, 3.0]];
    let angle = |a: f64, b: f64| {
        let d: f64 = (a - b).abs();
        if d > PI { TAU - d } else { d }
    };
    let seg = |a: [f64; 2], b: [f64; 2], p: [f64; 2]| {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len2 = dx * dx + dy * dy;
        let t = if len2 > 0.0 { (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0) } else { 0.0 };
        (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
    };
    let mut found = 0;
    for i in 0..400 {
        // Half the poses at a node (nudged), half anywhere in and around the box.
        let pose = if i % 2 == 0 {
            let q = g.nodes.pose[rng.below(g.nodes.len() as u64) as usize];
            [q[0] + 0.2 * rng.normal(), q[1] + 0.2 * rng.normal(), q[2] + 0.3 * rng.normal()]
        } else {
            let (u, v) = (rng.uniform(), rng.uniform());
            [x0 - 3.0 + u * (x1 - x0 + 6.0), y0 - 3.0 + v * (y1 - y0 + 6.0), TAU * rng.uniform() - PI]
        };
        let pose = [pose[0], pose[1], (pose[2] + PI).rem_euclid(TAU) - PI];
        let mut got = Vec::new();
        g.matching(pose, |u| got.push(u));
        got.sort_unstable();
        let want: Vec<usize> = (0..g.nodes.len())
            .filter(|&u| {
                let q = g.nodes.pose[u];
                let (dx, dy) = (q[0] - pose[0], q[1] - pose[1]);
                dx * dx + dy * dy <= c.match_radius_m * c.match_radius_m && angle(q[2], pose[2]) <= c.match_heading_rad
            })
            .collect();
        assert_eq!(got, want, "pose {pose:?}");
        found += want.len();
        // The least perception distance over them, from the distances in match order.
        let perception = g.perception(rng.below(g.nodes.len() as u64) as usize).to_vec();
        let mut d2 = Vec::new();
        g.match_distances(&perception, &mut d2);
        let sq = |u: usize| g.perception(u).iter().zip(&perception).map(|(a, b)| (a - b) * (a - b)).sum::<f64>();
        for (k, d) in d2.iter().enumerate() {
            assert!((d - sq(g.match_node(k))).abs() <= 1e-12 * (1.0 + d), "place {k}");
        }
        let least = want
            .iter()
            .map(|&u| d2[(0..d2.len()).find(|&k| g.match_node(k) == u).unwrap()])
            .fold(f64::INFINITY, f64::min);
        assert_eq!(g.least_matching(pose, &d2).to_bits(), least.to_bits(), "pose {pose:?}");
        // The approach: the least cost of the nodes whose line keeps clear of the ends.
        let here = [pose[0], pose[1]];
        let clear: Vec<f64> =
            ends.iter().map(|e| (e[0] - here[0]).hypot(e[1] - here[1]).min(c.avoid_radius_m)).collect();
        let best = |keep: &dyn Fn(usize) -> bool| {
            (0..g.nodes.len())
                .filter(|&u| ctg[u].is_finite() && keep(u))
                .map(|u| {
                    let q = g.nodes.pose[u];
                    (c.hop_cost_factor * (q[0] - here[0]).hypot(q[1] - here[1]) + ctg[u], u)
                })
                .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)))
                .map(|(_, u)| u)
        };
        let keeps = |u: usize| {
            let q = g.nodes.pose[u];
            ends.iter().zip(&clear).all(|(e, &r)| seg(here, [q[0], q[1]], *e) >= r)
        };
        let want = best(&keeps).or_else(|| best(&|_| true));
        assert_eq!(g.approach(pose, &ctg, &ends), want, "pose {pose:?}");
    }
    assert!(found > 200, "the poses at nodes match some: {found}");
}
