//! Every arena validation error names the field and the value.

use psdm_sim::Arena;

const BASE: &str = r#"
name = "v"
[arena]
size = [10.0, 8.0]
[floor]
grey = 0.5
[light]
position = [5.0, 9.0]
[[obstacles]]
center = [5.0, 4.0]
side = 1.0
"#;

fn err(extra: &str) -> String {
    Arena::from_toml(&format!("{BASE}{extra}"), "v.toml").unwrap_err().to_string()
}

fn has(e: &str, parts: &[&str]) {
    for p in parts {
        assert!(e.contains(p), "{p:?} not in {e:?}");
    }
}

#[test]
fn valid_base_parses() {
    let a = Arena::from_toml(BASE, "v.toml").unwrap();
    assert_eq!(a.obstacles.len(), 1);
    assert_eq!(a.floor_at(1.0, 1.0), 0.5);
}

#[test]
fn waypoint_inside_an_obstacle() {
    let e = err("[[routes]]\nname = \"A\"\nwaypoints = [[1.0, 1.0], [5.2, 4.1]]\n");
    has(&e, &["v.toml", "routes[0] 'A'", "waypoint 1 [5.2, 4.1] lies inside obstacle 0"]);
}

#[test]
fn waypoint_outside_the_walls() {
    let e = err("[[routes]]\nname = \"A\"\nwaypoints = [[1.0, 1.0], [11.0, 4.0]]\n");
    has(&e, &["routes[0] 'A'", "waypoint 1 [11.0, 4.0] lies outside the walls"]);
}

#[test]
fn route_with_one_waypoint() {
    let e = err("[[routes]]\nname = \"A\"\nwaypoints = [[1.0, 1.0]]\n");
    has(&e, &["routes[0] 'A'", "has 1 waypoint(s); a route needs at least 2"]);
}

#[test]
fn unknown_field() {
    let e = Arena::from_toml(&BASE.replace("grey = 0.5", "grey = 0.5\ncolour = 3"), "v.toml").unwrap_err().to_string();
    has(&e, &["v.toml", "line 7", "unknown field `colour`"]);
}

#[test]
fn grey_outside_unit_interval() {
    let e = Arena::from_toml(&BASE.replace("grey = 0.5", "grey = 1.5"), "v.toml").unwrap_err().to_string();
    has(&e, &["floor.grey", "1.5", "[0, 1]"]);
    let e = Arena::from_toml(
        &BASE.replace("grey = 0.5", "patches = [ { rect = [0.0, 0.0, 1.0, 1.0], grey = -0.1 } ]"),
        "v.toml",
    )
    .unwrap_err()
    .to_string();
    has(&e, &["floor.patches[0]", "-0.1", "[0, 1]"]);
}

#[test]
fn beacon_inside_an_obstacle() {
    let e = err("[[beacons]]\nposition = [0.0, 0.0]\n[[beacons]]\nposition = [5.1, 3.9]\n");
    has(&e, &["beacons[1].position", "[5.1, 3.9] lies inside obstacle 0"]);
}

#[test]
fn malformed_obstacles_and_sensors() {
    let e = err("[[obstacles]]\npolygon = [[0.0, 0.0], [2.0, 0.0], [1.0, 0.5], [2.0, 2.0], [0.0, 2.0]]\n");
    has(&e, &["obstacles[1]", "convex"]);
    let e = err("[[obstacles]]\ncenter = [1.0, 1.0]\n");
    has(&e, &["obstacles[1]", "either `center` and `side`"]);
    let e = err("[sensors]\nphoto_angles_deg = [0.0, 90.0]\n");
    has(&e, &["sensors.photo_angles_deg", "2 angles given; the robot has exactly 6"]);
    let e = err("[home]\nposition = [5.0, 4.0]\n");
    has(&e, &["home.position", "inside obstacle 0"]);
}

#[test]
fn polygon_obstacles_of_either_orientation() {
    for poly in ["[[1.0, 1.0], [2.0, 1.0], [2.0, 2.0]]", "[[1.0, 1.0], [2.0, 2.0], [2.0, 1.0]]"] {
        let a = Arena::from_toml(&format!("{BASE}[[obstacles]]\npolygon = {poly}\n"), "v.toml").unwrap();
        assert!(a.world.in_obstacle(1.8, 1.3));
        assert!(!a.world.in_obstacle(1.2, 1.8));
    }
}

#[test]
fn behaviours_and_trial_values() {
    has(&err("[behaviours]\nlookahead_m = -0.5\n"), &["v.toml", "behaviours.lookahead_m", "-0.5: must be > 0"]);
    has(&err("[behaviours]\nteacher_wander_rad = -0.1\n"), &["behaviours.teacher_wander_rad", "must be >= 0"]);
    has(&err("[behaviours]\ncruise_speed_m_per_s = 0.0\n"), &["behaviours.cruise_speed_m_per_s", "must be > 0"]);
    has(&err("[trial]\nmax_steps = 0\n"), &["trial.max_steps", "must be >= 1"]);
    has(&err("[trial]\ngoal_radius_m = 0.0\n"), &["trial.goal_radius_m", "must be > 0"]);
    has(&err("[trial]\nstuck_distance_m = -1.0\n"), &["trial.stuck_distance_m", "must be >= 0"]);
    // Zero wander is allowed: a teacher that does not drift.
    Arena::from_toml(&format!("{BASE}[behaviours]\nteacher_wander_rad = 0.0\n"), "v.toml").unwrap();
}

/// Issue 13 item 6: a source that is not a finite point, an array of the wrong
/// length, and parser messages in plain words instead of Rust's type names.
#[test]
fn non_finite_sources_are_refused() {
    let nan_light = BASE.replace("position = [5.0, 9.0]", "position = [nan, 9.0]");
    let e = Arena::from_toml(&nan_light, "v.toml").unwrap_err().to_string();
    has(&e, &["v.toml", "light.position", "[NaN, 9.0] must be finite"]);
    let inf_light = BASE.replace("position = [5.0, 9.0]", "position = [inf, 9.0]");
    has(&Arena::from_toml(&inf_light, "v.toml").unwrap_err().to_string(), &["light.position", "must be finite"]);
    let e = err("[[beacons]]\nposition = [1.0, nan]\n");
    has(&e, &["beacons[0].position", "[1.0, NaN] must be finite"]);
}

#[test]
fn arrays_of_the_wrong_length_are_refused() {
    let e = Arena::from_toml(&BASE.replace("size = [10.0, 8.0]", "size = [10.0, 8.0, 3.0]"), "v.toml")
        .unwrap_err()
        .to_string();
    has(&e, &["v.toml", "expected 2 numbers, got 3"]);
    has(&err("[[routes]]\nname = \"A\"\nwaypoints = [[1.0, 1.0], [2.0]]\n"), &["expected 2 numbers, got 1"]);
    has(&err("[home]\nposition = [1.0, 1.0, 1.0]\n"), &["expected 2 numbers, got 3"]);
}

#[test]
fn parser_messages_use_plain_words() {
    let e = err("[trial]\nmax_steps = -5\n");
    has(&e, &["v.toml", "expected an integer >= 0"]);
    assert!(!e.contains("usize"), "{e}");
    let e = err("[robot]\nwheelbase_m = \"x\"\n");
    has(&e, &["expected a number"]);
    assert!(!e.contains("f64"), "{e}");
}

/// Issue 25 item 4: fields that made an obstacle vanish or a sensor read nothing
/// without a word (a non-finite centre, angle, vertex, body offset or sensor
/// angle; an obstacle reading outside [0, 1]), and polygons that turn one way at
/// every vertex but are not simple (a pentagram winds twice).
#[test]
fn non_finite_geometry_and_star_polygons_are_refused() {
    has(&err("[[obstacles]]\ncenter = [nan, 1.0]\nside = 0.5\n"), &["obstacles[1]", "center = [NaN, 1.0]", "finite"]);
    has(
        &err("[[obstacles]]\ncenter = [1.0, 1.0]\nside = 0.5\nangle_deg = inf\n"),
        &["obstacles[1]", "angle_deg = inf"],
    );
    has(
        &err("[[obstacles]]\npolygon = [[1.0, 1.0], [2.0, nan], [2.0, 2.0]]\n"),
        &["obstacles[1]", "polygon vertex 1", "finite"],
    );
    let star: Vec<String> = (0..5)
        .map(|k| {
            let a = std::f64::consts::FRAC_PI_2 + k as f64 * 4.0 * std::f64::consts::PI / 5.0;
            format!("[{:.6}, {:.6}]", 2.0 + a.cos(), 2.0 + a.sin())
        })
        .collect();
    has(&err(&format!("[[obstacles]]\npolygon = [{}]\n", star.join(", "))), &["obstacles[1]", "simple and convex"]);
    has(&err("[robot]\nbody_offset_m = nan\n"), &["robot.body_offset_m", "must be finite"]);
    has(
        &err("[sensors]\nir_angles_deg = [0.0, 90.0, nan, 270.0]\n"),
        &["sensors.ir_angles_deg[2]", "finite number of degrees"],
    );
    has(&err("[sensors]\nobstacle_value = 2.0\n"), &["sensors.obstacle_value", "[0, 1]"]);
    // A regular pentagon, the star's convex hull, is a valid obstacle.
    let pentagon: Vec<String> = (0..5)
        .map(|k| {
            let a = k as f64 * 2.0 * std::f64::consts::PI / 5.0;
            format!("[{:.6}, {:.6}]", 2.0 + a.cos(), 2.0 + a.sin())
        })
        .collect();
    Arena::from_toml(&format!("{BASE}[[obstacles]]\npolygon = [{}]\n", pentagon.join(", ")), "v.toml").unwrap();
}
