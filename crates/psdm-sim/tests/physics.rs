//! Sensor physics and kinematics against the laws they model.

use psdm_sim::world::pose::integrate;
use psdm_sim::world::robot::{advance, bumps, collides};
use psdm_sim::{Arena, Pose, sense};

/// An open arena: a light, one obstacle that can be placed, no noise.
fn arena(extra: &str) -> Arena {
    let text = format!(
        r#"
name = "test"
[arena]
size = [20.0, 20.0]
[floor]
grey = 0.5
patches = [ {{ rect = [14.0, 14.0, 18.0, 18.0], grey = 0.2 }} ]
[light]
position = [10.0, 10.0]
{extra}
"#
    );
    Arena::from_toml(&text, "test.toml").unwrap()
}

/// The pose that puts photoreceptor 0 (facing ahead) at `at`, facing `heading`.
fn pose_with_receptor_at(a: &Arena, at: [f64; 2], heading: f64) -> Pose {
    let off = a.robot.body_offset_m + a.sensors.photo_mount_radius_m;
    Pose::new(at[0] - off * heading.cos(), at[1] - off * heading.sin(), heading)
}

#[test]
fn doubling_distance_quarters_a_facing_receptor() {
    let a = arena("");
    // Receptor 0 faces the light along +x.
    let r1 = sense(&a, &pose_with_receptor_at(&a, [8.0, 10.0], 0.0), None).photo[0];
    let r2 = sense(&a, &pose_with_receptor_at(&a, [6.0, 10.0], 0.0), None).photo[0];
    assert!((r1 - 1.0 / 4.0).abs() < 1e-12, "{r1}");
    assert!((r1 / r2 - 4.0).abs() < 1e-9, "{r1} {r2}");
}

#[test]
fn turning_by_theta_scales_by_cos_theta() {
    let a = arena("");
    let facing = sense(&a, &pose_with_receptor_at(&a, [7.0, 10.0], 0.0), None).photo[0];
    for deg in [10.0f64, 30.0, 60.0, 85.0] {
        let th = deg.to_radians();
        // Keep the receptor at the same place, turned by theta.
        let r = sense(&a, &pose_with_receptor_at(&a, [7.0, 10.0], th), None).photo[0];
        assert!((r / facing - th.cos()).abs() < 1e-9, "{deg}: {}", r / facing);
    }
}

#[test]
fn receptor_facing_away_reads_zero() {
    let a = arena("");
    let r = sense(&a, &pose_with_receptor_at(&a, [7.0, 10.0], std::f64::consts::PI), None);
    assert_eq!(r.photo[0], 0.0);
    assert!(r.photo[3] > 0.0); // the rear receptor faces the light
}

#[test]
fn obstacle_between_light_and_robot_zeroes_it() {
    let a = arena("[[obstacles]]\ncenter = [8.5, 10.0]\nside = 0.5\n");
    let r = sense(&a, &pose_with_receptor_at(&a, [7.0, 10.0], 0.0), None);
    assert_eq!(r.photo[0], 0.0);
    // Off the shadow, the same receptor reads again.
    let r = sense(&a, &pose_with_receptor_at(&a, [7.0, 12.0], 0.0), None);
    assert!(r.photo[0] > 0.0);
}

#[test]
fn walls_do_not_cast_shadows() {
    // The light stands outside the low walls.
    let text = "name = \"t\"\n[arena]\nsize = [10.0, 10.0]\n[light]\nposition = [5.0, 11.0]\n";
    let a = Arena::from_toml(text, "t").unwrap();
    let r = sense(&a, &pose_with_receptor_at(&a, [5.0, 8.0], std::f64::consts::FRAC_PI_2), None);
    assert!((r.photo[0] - 1.0 / 9.0).abs() < 1e-12, "{}", r.photo[0]);
}

#[test]
fn tilted_receptor_reads_patch_grey_and_obstacle_value() {
    let a = arena("[[obstacles]]\ncenter = [4.0, 4.0]\nside = 1.0\n");
    let reach = a.sensors.tilted_reach_m;
    let i = 2; // a tilted receptor; put its floor spot inside the patch
    let ang = a.sensors.tilted_angles_deg[i].to_radians();
    let spot = [16.0, 16.0];
    let heading: f64 = 0.3;
    let c = [spot[0] - reach * (heading + ang).cos(), spot[1] - reach * (heading + ang).sin()];
    let pose =
        Pose::new(c[0] - a.robot.body_offset_m * heading.cos(), c[1] - a.robot.body_offset_m * heading.sin(), heading);
    let r = sense(&a, &pose, None);
    assert_eq!(r.tilted[i], 0.2);
    // Elsewhere on the base floor.
    let r = sense(&a, &Pose::new(10.0, 5.0, 0.0), None);
    assert!(r.tilted.iter().all(|&g| g == 0.5));
    // In front of the obstacle, the spots that fall on it read the obstacle value.
    let r = sense(&a, &Pose::new(4.0 - 0.5 - 0.3 - a.robot.body_offset_m, 4.0, 0.0), None);
    assert!(r.tilted.contains(&a.sensors.obstacle_value));
}

#[test]
fn ir_sums_beacons_in_the_field_of_view_with_occlusion() {
    let a = arena(
        "[[beacons]]\nposition = [12.0, 5.0]\n[[beacons]]\nposition = [12.0, 5.3]\n[[beacons]]\nposition = [5.0, 12.0]\n",
    );
    let pose = Pose::new(6.0 - a.robot.body_offset_m - a.sensors.photo_mount_radius_m, 5.0, 0.0);
    let at = [6.0, 5.0];
    let r = sense(&a, &pose, None);
    let expect: f64 = [[12.0, 5.0], [12.0, 5.3]]
        .iter()
        .map(|b: &[f64; 2]| {
            let (vx, vy) = (b[0] - at[0], b[1] - at[1]);
            let r2 = vx * vx + vy * vy;
            (vx / r2.sqrt()) / r2
        })
        .sum();
    assert!((r.ir[0] - expect).abs() < 1e-12, "{} {expect}", r.ir[0]);
    // The beacon at (5, 12) is 98 degrees off the heading: outside receiver 0's field.
    let b = arena("[[beacons]]\nposition = [5.0, 12.0]\n");
    assert_eq!(sense(&b, &pose, None).ir[0], 0.0);
    // An obstacle on the line of sight hides a beacon.
    let c = arena("[[beacons]]\nposition = [12.0, 5.0]\n[[obstacles]]\ncenter = [9.0, 5.0]\nside = 0.5\n");
    assert_eq!(sense(&c, &pose, None).ir[0], 0.0);
}

#[test]
fn constant_steering_traces_the_bicycle_circle() {
    let a = arena("");
    for steer in [0.2f64, 0.4, -0.55] {
        let radius = a.robot.wheelbase_m / steer.tan();
        let mut p = Pose::new(10.0, 10.0, 0.0);
        let centre = [10.0 - radius * 0.0f64.sin(), 10.0 + radius];
        for _ in 0..400 {
            p = integrate(&p, 0.3, steer, a.robot.wheelbase_m, a.robot.dt_secs);
            let d = ((p.x - centre[0]).powi(2) + (p.y - centre[1]).powi(2)).sqrt();
            assert!((d - radius.abs()).abs() < 1e-9, "steer {steer}: {d} vs {radius}");
        }
    }
}

#[test]
fn bumps_fire_on_contact_and_only_then() {
    let a = arena("");
    let front = a.robot.body_offset_m + a.robot.length_m / 2.0;
    // Facing the wall at x = 20 with the nose 5 mm away: the front bumper closes
    // (the front switch and the two front corner ones share the flat nose).
    let p = Pose::new(20.0 - front - 0.005, 10.0, 0.0);
    assert_eq!(bumps(&a, &p), [true, true, true, false, false]);
    // Turned a little to the left, only the front-right corner touches.
    let th: f64 = 0.25;
    let r = &a.robot;
    let corner = r.body_offset_m * th.cos() + r.length_m / 2.0 * th.cos() + r.width_m / 2.0 * th.sin();
    let p = Pose::new(20.0 - corner - 0.005, 10.0, th);
    let b = bumps(&a, &p);
    assert_eq!(b, [false, false, true, false, false], "{b:?}");
    // 5 cm away: nothing.
    assert_eq!(bumps(&a, &Pose::new(20.0 - front - 0.05, 10.0, 0.0)), [false; 5]);
    // Backing into the wall: a rear switch.
    let back = a.robot.length_m / 2.0 - a.robot.body_offset_m;
    let b = bumps(&a, &Pose::new(20.0 - back - 0.005, 10.0 - 0.08, std::f64::consts::PI));
    assert!(b[3] || b[4], "{b:?}");
    assert!(!b[0] && !b[1] && !b[2]);
    // Free in the middle of the arena.
    assert_eq!(sense(&a, &Pose::new(5.0, 5.0, 1.0), None).bump, [false; 5]);
}

#[test]
fn the_robot_never_passes_through_walls_or_obstacles() {
    let a = arena("[[obstacles]]\ncenter = [10.0, 5.0]\nside = 1.0\n");
    for (start, heading) in [([6.0, 5.0], 0.0), ([10.0, 1.0], std::f64::consts::FRAC_PI_2), ([17.0, 17.0], 0.7)] {
        let mut p = Pose::new(start[0], start[1], heading);
        let mut blocked = 0;
        for _ in 0..400 {
            let (next, b) = advance(&a, &p, [0.4, 0.0]);
            assert!(!collides(&a, &next));
            blocked += usize::from(b);
            p = next;
        }
        assert!(blocked > 0, "it should have hit something from {start:?}");
        // And it is pressed against what stopped it.
        assert!(sense(&a, &p, None).bump.iter().any(|&x| x));
    }
}
