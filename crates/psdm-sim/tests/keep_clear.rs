//! The graph navigator keeps clear of the goals it is not told: started a metre
//! before another destination's goal and facing it, the robot turns or backs
//! away once it knows where it is, and goes on to its own goal.

use std::f64::consts::{PI, TAU};
use std::path::PathBuf;

use psdm_core::{SdmConfig, SelfOrganizingSDM};
use psdm_sim::navigator::address_dim;
use psdm_sim::{
    Arena, DestinationConfig, DestinationMode, Layout, Navigator, Outcome, PERCEPTION_DIM, Pose, Region, TrainingDemo,
    TrialSpec, record, run_trial,
};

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
    let input_dim = address_dim(PERCEPTION_DIM, 0);
    let cfg = SdmConfig { locations: pairs, input_dim, output_dim: 2, seed: 3, ..SdmConfig::default() };
    let mem = SelfOrganizingSDM::new(cfg).unwrap();
    let dest = Some((DestinationMode::Graph, DestinationConfig::default()));
    Navigator::fit(&mem, &demos, 1, 0, dest, &Layout::seed()).unwrap()
}

#[test]
fn started_facing_another_goal_a_metre_away_the_robot_keeps_clear_of_it() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/arenas/aliasing.toml");
    let arena = Arena::load(&path).unwrap();
    let nav = graph_navigator(&arena, 6);
    let (mut trials, mut reached) = (0, 0);
    for (rival, goal) in [("C", "B"), ("B", "C"), ("A", "C"), ("D", "A")] {
        let g = arena.goal_region(rival).unwrap();
        let others: Vec<(String, Region)> = arena
            .routes
            .iter()
            .filter(|r| r.name != goal)
            .map(|r| (r.name.clone(), arena.goal_region(&r.name).unwrap()))
            .collect();
        for k in 0..12 {
            let a = TAU * k as f64 / 12.0;
            let start = Pose::new(g.center[0] + a.cos(), g.center[1] + a.sin(), a + PI);
            let inside = start.x > 0.3 && start.x < 9.7 && start.y > 0.3 && start.y < 9.7;
            if !inside || psdm_sim::world::robot::collides(&arena, &start) {
                continue;
            }
            let spec = TrialSpec {
                start,
                goal: arena.goal_region(goal).unwrap(),
                goal_name: goal.to_string(),
                other_goals: others.clone(),
                seed: Some(7 + k),
                max_steps: None,
                kidnap: None,
            };
            let r = run_trial(&arena, &mut nav.clone(), &spec).unwrap();
            trials += 1;
            reached += usize::from(r.outcome == Outcome::Success);
        }
    }
    // Without the guard (rolling a command out before it is driven), 17 of these
    // 40 trials reached the told goal.
    assert!(reached * 10 >= trials * 7, "reached the told goal in {reached} of {trials} trials");
}
