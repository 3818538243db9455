//! When a trial ends: a robot that stays where it is (still, or turning on the
//! spot) is stuck after `stuck_window` steps, and a robot that drives a loop back
//! to where it was a window ago is not; another goal is reached by coming into
//! its region, not by starting inside it.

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
    run_with(arena, command, vec![], None)
}

fn run_with(
    arena: &Arena,
    command: [f64; 2],
    other_goals: Vec<(String, Region)>,
    max_steps: Option<usize>,
) -> psdm_sim::TrialResult {
    let spec = TrialSpec {
        start: Pose::new(3.0, 2.5, 0.0),
        // A goal no loop of these reaches.
        goal: Region { center: [5.5, 5.5], radius: 0.2 },
        goal_name: "corner".into(),
        other_goals,
        seed: Some(3),
        max_steps,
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

#[test]
fn another_goal_is_reached_by_coming_into_it_not_by_starting_there() {
    let arena = open_room();
    let dt = arena.robot.dt_secs;
    let here = vec![("B".to_string(), Region { center: [3.0, 2.5], radius: 0.2 })];
    // Straight out of B's region: never reached.
    let r = run_with(&arena, [0.2, 0.0], here.clone(), Some(40));
    assert_eq!((r.outcome, r.steps), (Outcome::Timeout, 40));
    // Out and round a circle back into it: reached on the way back in.
    let omega = 2.0 * PI / (60.0 * dt);
    let r = run_with(&arena, [0.2, omega], here, None);
    assert_eq!(r.outcome, Outcome::WrongGoal("B".into()));
    assert!((50..60).contains(&r.steps), "back in B after most of a turn: step {}", r.steps);
    // A region the robot does not start in ends the trial as soon as it enters.
    let ahead = vec![("C".to_string(), Region { center: [3.6, 2.5], radius: 0.2 })];
    let r = run_with(&arena, [0.2, 0.0], ahead, None);
    assert_eq!(r.outcome, Outcome::WrongGoal("C".into()));
    assert!(r.steps <= 40, "{}", r.steps);
    // Put inside B by a kidnapping, and straight out again: never reached.
    let spec = TrialSpec {
        start: Pose::new(1.0, 1.0, 0.0),
        goal: Region { center: [5.5, 5.5], radius: 0.2 },
        goal_name: "corner".into(),
        other_goals: vec![("B".to_string(), Region { center: [3.0, 2.5], radius: 0.2 })],
        seed: Some(3),
        max_steps: Some(40),
        kidnap: Some((5, Pose::new(3.0, 2.5, 0.0))),
    };
    let r = run_trial(&arena, &mut Constant([0.2, 0.0]), &spec).unwrap();
    assert_eq!((r.outcome, r.steps), (Outcome::Timeout, 40));
    assert_eq!(r.poses[5][..2], [3.0, 2.5]);
}
