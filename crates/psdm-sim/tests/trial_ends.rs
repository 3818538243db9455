//! When a trial ends stuck: a robot that stays where it is (still, or turning on
//! the spot) is stuck after `stuck_window` steps; a robot that drives a loop and
//! comes back to where it was a window ago is not.

use std::f64::consts::PI;

use psdm_sim::{Arena, Controller, Observation, Outcome, Pose, Region, Result, TrialSpec, run_trial};

/// A differential robot alone in an open 6 x 6 m room, a window of 60 steps.
fn open_room() -> Arena {
    let text = r#"
name = "open"
[arena]
size = [6.0, 6.0]
[robot]
drive = "differential"
length_m = 0.14
width_m = 0.18
body_offset_m = 0.0
sensors = [{ kind = "range", beams = 72, bins = 12, noise_m = 0.0 }]
[trial]
max_steps = 200
stuck_window = 60
stuck_distance_m = 0.15
"#;
    Arena::from_toml(text, "open.toml").unwrap()
}

/// Sends one command, always: (v m/s, omega rad/s).
#[derive(Clone)]
struct Constant([f64; 2]);

impl Controller for Constant {
    fn reset(&mut self) {}
    fn command(&mut self, _obs: &Observation) -> Result<[f64; 2]> {
        Ok(self.0)
    }
}

fn run(arena: &Arena, command: [f64; 2]) -> psdm_sim::TrialResult {
    let spec = TrialSpec {
        start: Pose::new(3.0, 2.5, 0.0),
        // A goal no loop of these reaches.
        goal: Region { center: [5.5, 5.5], radius: 0.2 },
        goal_name: "corner".into(),
        other_goals: vec![],
        seed: Some(3),
        max_steps: None,
        kidnap: None,
    };
    run_trial(arena, &mut Constant(command), &spec).unwrap()
}

#[test]
fn a_robot_that_stays_put_is_stuck_after_one_window() {
    let arena = open_room();
    for command in [[0.0, 0.0], [0.0, 1.0]] {
        let r = run(&arena, command);
        assert_eq!(r.outcome, Outcome::Stuck, "{command:?}");
        assert_eq!(r.steps, 60, "{command:?}");
    }
}

#[test]
fn a_loop_back_to_where_the_robot_was_a_window_ago_is_not_stuck() {
    let arena = open_room();
    let dt = arena.robot.dt_secs;
    // One turn of a circle takes exactly the window: at every step from the 60th
    // the robot is where it was 60 steps before, on a circle of radius 0.48 m.
    let omega = 2.0 * PI / (60.0 * dt);
    let r = run(&arena, [0.2, omega]);
    let p = &r.poses;
    let back = ((p[60][0] - p[0][0]).powi(2) + (p[60][1] - p[0][1]).powi(2)).sqrt();
    // Within the stuck distance: the rule that compared only the two ends called this stuck.
    assert!(back < 0.05, "the loop closes after one window: {back} m");
    let far = p.iter().map(|q| ((q[0] - p[0][0]).powi(2) + (q[1] - p[0][1]).powi(2)).sqrt());
    assert!(far.fold(0.0, f64::max) > 0.9, "the loop leaves the start");
    assert_eq!(r.outcome, Outcome::Timeout);
    assert_eq!(r.steps, 200);
}
