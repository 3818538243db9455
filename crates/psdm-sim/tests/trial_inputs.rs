//! What a batch of trials is built from, checked once in psdm-sim: the seeds per
//! trial, kidnapping rows, the default goal, and which goal a trial reached.

use std::path::PathBuf;

use psdm_sim::{Arena, GoalArg, Outcome, Region, TrialSeeds, TrialSpec, kidnap_of};

#[test]
fn a_base_seed_gives_trial_i_base_plus_i_and_never_wraps() {
    assert_eq!(TrialSeeds::None.expand(2).unwrap(), vec![None, None]);
    assert_eq!(TrialSeeds::From(7).expand(3).unwrap(), vec![Some(7), Some(8), Some(9)]);
    assert_eq!(TrialSeeds::From(u64::MAX).expand(1).unwrap(), vec![Some(u64::MAX)]);
    let e = TrialSeeds::From(u64::MAX - 1).expand(3).unwrap_err().to_string();
    assert!(e.starts_with("seeds: ") && e.contains("passes 2^64 - 1"), "{e}");
    assert_eq!(TrialSeeds::Each(vec![4, 2]).expand(2).unwrap(), vec![Some(4), Some(2)]);
    let e = TrialSeeds::Each(vec![4]).expand(2).unwrap_err().to_string();
    assert_eq!(e, "seeds: expected 2 seeds (one per start), got 1");
}

#[test]
fn a_kidnapping_row_is_a_whole_step_and_a_pose_or_none() {
    assert_eq!(kidnap_of([0.0, 1.0, 2.0, 0.5]).unwrap(), None);
    let (step, pose) = kidnap_of([12.0, 1.0, 2.0, 0.5]).unwrap().unwrap();
    assert_eq!((step, pose.x, pose.y, pose.heading_rad), (12, 1.0, 2.0, 0.5));
    let e = kidnap_of([2.5, 1.0, 2.0, 0.5]).unwrap_err().to_string();
    assert_eq!(e, "kidnaps: step 2.5 is not a whole number of steps");
    assert!(kidnap_of([f64::NAN, 0.0, 0.0, 0.0]).is_err());
    assert!(kidnap_of([1e300, 0.0, 0.0, 0.0]).is_err());
}

#[test]
fn the_default_goal_is_home_and_its_absence_names_the_arena() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/arenas");
    let homing = Arena::load(&dir.join("homing.toml")).unwrap();
    let (name, region) = homing.named_goal(None).unwrap();
    assert_eq!((name.as_str(), region), ("home", homing.home.unwrap()));
    let aliasing = Arena::load(&dir.join("aliasing.toml")).unwrap();
    let e = aliasing.named_goal(None).unwrap_err().to_string();
    assert!(e.contains("not given, and arena 'aliasing' has no [home]"), "{e}");
    let (name, _) = aliasing.named_goal(Some("A")).unwrap();
    assert_eq!(name, "A");
    assert_eq!(region.label(), format!("({}, {})", region.center[0], region.center[1]));
}

#[test]
fn the_goal_reached_is_the_trials_own_or_the_others_name() {
    assert_eq!(Outcome::Success.reached("A").as_deref(), Some("A"));
    assert_eq!(Outcome::WrongGoal("B".into()).reached("A").as_deref(), Some("B"));
    assert_eq!(Outcome::Stuck.reached("A"), None);
    assert_eq!(Outcome::Timeout.reached("A"), None);
}

#[test]
fn a_trial_result_carries_its_goals_name_and_what_it_reached() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/arenas");
    let arena = Arena::load(&dir.join("homing.toml")).unwrap();
    let route = &arena.routes[0];
    let mut teacher = psdm_sim::PurePursuit::for_arena(&arena, route);
    let (goal_name, goal) = arena.named_goal(None).unwrap();
    let start = teacher.start_pose();
    let spec = psdm_sim::TrialSpec {
        start,
        goal,
        goal_name,
        other_goals: vec![],
        seed: Some(1),
        max_steps: None,
        kidnap: None,
    };
    let r = psdm_sim::run_trial(&arena, &mut teacher, &spec).unwrap();
    assert_eq!(r.goal, "home");
    assert_eq!(r.outcome, Outcome::Success);
    assert_eq!(r.reached().as_deref(), Some("home"));
}

#[test]
fn a_trial_toward_a_named_goal_or_a_region_carries_its_name_and_its_rivals() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/arenas");
    let aliasing = Arena::load(&dir.join("aliasing.toml")).unwrap();
    let region = Region { center: [1.0, 2.0], radius: 0.5 };
    let others = [GoalArg::Named("B".into()), GoalArg::Region(region)];
    let s = TrialSpec::toward(&aliasing, Some(&GoalArg::Named("A".into())), &others, Some(9)).unwrap();
    assert_eq!((s.goal_name.as_str(), s.goal), ("A", aliasing.goal_region("A").unwrap()));
    let names: Vec<&str> = s.other_goals.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["B", "(1, 2)"]);
    assert_eq!((s.other_goals[1].1, s.max_steps, s.seed), (region, Some(9), None));
    let e = TrialSpec::toward(&aliasing, None, &[GoalArg::Named("Z".into())], None).unwrap_err().to_string();
    assert!(e.starts_with("goal: not given"), "{e}");
    let e = TrialSpec::toward(&aliasing, Some(&GoalArg::Region(region)), &[GoalArg::Named("Z".into())], None)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("other_goals: ") && e.contains("'Z'"), "{e}");
}
