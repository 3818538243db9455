//! Bodies other than the seed's car: the laser scanner against ray casting by
//! hand, differential-drive kinematics against the closed form and against a
//! fine integration, and the reflex layers of a body without bumps or floor
//! receptors.

use psdm_sim::world::pose::integrate_unicycle;
use psdm_sim::world::robot::collides;
use psdm_sim::{Arena, Behaviour, Episode, Pose, Region, TrialSpec, sense};

/// A 4 x 3 m room with a box of side 0.4 at (3, 1.5) and a small one hidden
/// behind it, a differential robot with a noise-free scanner of `bins` bins and
/// `max` m of range; no light.
fn room(bins: usize, max: f64) -> Arena {
    let text = format!(
        r#"
name = "room"
[arena]
size = [4.0, 3.0]
[robot]
drive = "differential"
length_m = 0.14
width_m = 0.18
body_offset_m = 0.0
sensors = [{{ kind = "range", beams = 360, bins = {bins}, noise_m = 0.0, max_range_m = {max} }}]
[[obstacles]]
center = [3.0, 1.5]
side = 0.4
[[obstacles]]
center = [3.6, 1.5]
side = 0.2
"#
    );
    Arena::from_toml(&text, "room.toml").unwrap()
}

fn near(a: f64, b: f64, what: &str) {
    assert!((a - b).abs() < 1e-5, "{what}: {a} != {b}");
}

#[test]
fn the_scanner_reads_walls_and_boxes_as_drawn() {
    let a = room(360, 3.5);
    let r = sense(&a, &Pose::new(1.0, 1.5, 0.0), None);
    assert_eq!(r.ranges.len(), 360);
    // Ahead: the near face of the first box at x = 2.8 (the one behind it is hidden).
    near(r.ranges[0], 1.8, "ahead");
    near(r.ranges[90], 1.5, "left, the wall y = 3");
    near(r.ranges[180], 1.0, "behind, the wall x = 0");
    near(r.ranges[270], 1.5, "right, the wall y = 0");
    // 45 degrees: the wall y = 3 at 1.5 / sin(45).
    near(r.ranges[45], 1.5 / 45f64.to_radians().sin(), "45 degrees");
    // A beam grazing the box's corner (2.8, 1.7): atan(0.2 / 1.8) = 6.34 degrees;
    // beam 6 hits the face, beam 7 passes above it to the nearer of the east
    // and the north walls.
    near(r.ranges[6], 1.8 / 6f64.to_radians().cos(), "beam 6 on the face");
    let a7 = 7f64.to_radians();
    near(r.ranges[7], (3.0 / a7.cos()).min(1.5 / a7.sin()), "beam 7 past the corner");
    // The beams turn with the robot.
    let up = sense(&a, &Pose::new(1.0, 1.5, std::f64::consts::FRAC_PI_2), None);
    near(up.ranges[0], 1.5, "ahead when facing +y");
    near(up.ranges[270], 1.8, "right when facing +y: the box");
}

/// The distance from (x, y) along angle `a` to the room's walls and boxes, by the
/// slab method on each axis-aligned rectangle: independent of parry.
fn by_hand(x: f64, y: f64, a: f64) -> f64 {
    let (dx, dy) = (a.cos(), a.sin());
    let mut t = f64::INFINITY;
    // The walls: the first of x = 0, x = 4, y = 0, y = 3 ahead.
    for (p, d, wall) in [(x, dx, 0.0), (x, dx, 4.0), (y, dy, 0.0), (y, dy, 3.0)] {
        let s = (wall - p) / d;
        if s > 0.0 {
            t = t.min(s);
        }
    }
    for (cx, cy, h) in [(3.0, 1.5, 0.2), (3.6, 1.5, 0.1)] {
        let (tx0, tx1) = ((cx - h - x) / dx, (cx + h - x) / dx);
        let (ty0, ty1) = ((cy - h - y) / dy, (cy + h - y) / dy);
        let enter = tx0.min(tx1).max(ty0.min(ty1));
        let exit = tx0.max(tx1).min(ty0.max(ty1));
        if enter <= exit && enter > 0.0 {
            t = t.min(enter);
        }
    }
    t
}

#[test]
fn every_beam_and_bin_agrees_with_ray_casting_by_hand() {
    let a = room(24, 3.5);
    for (x, y, h) in [(1.0, 1.5, 0.0), (0.6, 0.7, 2.0), (2.2, 2.4, -1.0), (3.7, 0.4, 3.0)] {
        let r = sense(&a, &Pose::new(x, y, h), None);
        for (i, got) in r.ranges.iter().enumerate() {
            let want = by_hand(x, y, h + (i as f64).to_radians()).clamp(0.12, 3.5);
            near(*got, want, &format!("pose ({x}, {y}, {h}), beam {i}"));
        }
        // Bin b: the least of beams 15 b - 7 .. 15 b + 7 (bin 0 centred on the heading).
        let p = r.perception(&a.body, &a.sensors);
        for (b, got) in p.iter().enumerate() {
            let want = (0..15).map(|k| r.ranges[(15 * b + k + 360 - 7) % 360]).fold(f64::INFINITY, f64::min);
            near(*got, want, &format!("bin {b}"));
        }
    }
}

#[test]
fn ranges_are_clamped_and_binned_to_the_least() {
    // Max 1.6 m: the box at 1.8 m is no return, read as the max.
    let a = room(4, 1.6);
    let r = sense(&a, &Pose::new(1.0, 1.5, 0.0), None);
    near(r.ranges[0], 1.6, "beyond max_range_m");
    let p = r.perception(&a.body, &a.sensors);
    // Bin 0 is centred on the heading (beams -45..44), bin 1 on the left...
    assert_eq!(p.len(), 4);
    near(p[0], 1.6, "bin ahead");
    // ...where the nearest is the west wall at 134 degrees: 1 / cos(46).
    near(p[1], 1.0 / 46f64.to_radians().cos(), "bin left");
    near(p[2], 1.0, "bin behind");
    // Bin 3 holds beams 225..314: the west wall at 225 degrees, 1 / cos(45).
    near(p[3], 2f64.sqrt(), "bin right");
    // Nearer than min_range_m (0.12): clamped up to it.
    let close = sense(&a, &Pose::new(0.1, 1.5, std::f64::consts::PI), None);
    near(close.ranges[0], 0.12, "below min_range_m");
    assert_eq!(a.body.layout.describe(), "range[4]");
}

#[test]
fn scanner_noise_is_seeded_and_additive() {
    let text = std::fs::read_to_string(
        std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/arenas/lidar-homing.toml"),
    )
    .unwrap();
    let a = Arena::from_toml(&text, "lidar-homing.toml").unwrap();
    let pose = Pose::new(1.0, 1.0, 0.3);
    let clean = sense(&a, &pose, None).ranges;
    let mut g1 = psdm_core::rng::Rng::new(4);
    let mut g2 = psdm_core::rng::Rng::new(4);
    let n1 = sense(&a, &pose, Some(&mut g1)).ranges;
    assert_eq!(n1, sense(&a, &pose, Some(&mut g2)).ranges, "same seed, same scan");
    let d: Vec<f64> = n1.iter().zip(&clean).map(|(n, c)| n - c).filter(|d| d.abs() > 0.0).collect();
    let sd = (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt();
    assert!((sd - 0.01).abs() < 0.002, "noise sd {sd}, configured 0.01");
}

#[test]
fn differential_drive_follows_the_closed_form_arc() {
    let (v, w, dt) = (0.2, 0.5, 1.0);
    let p0 = Pose::new(1.0, 2.0, 0.3);
    let p = integrate_unicycle(&p0, v, w, dt);
    let r = v / w;
    near(p.x, 1.0 + r * ((0.3 + w * dt).sin() - 0.3f64.sin()), "x");
    near(p.y, 2.0 - r * ((0.3 + w * dt).cos() - 0.3f64.cos()), "y");
    near(p.heading_rad, 0.3 + w * dt, "heading");
    // Against a fine Euler integration: independent of the formula.
    let (mut x, mut y, mut h) = (1.0f64, 2.0f64, 0.3f64);
    let n = 100_000;
    for _ in 0..n {
        x += v * h.cos() * dt / n as f64;
        y += v * h.sin() * dt / n as f64;
        h += w * dt / n as f64;
    }
    assert!((p.x - x).abs() < 1e-5 && (p.y - y).abs() < 1e-5, "({}, {}) vs ({x}, {y})", p.x, p.y);
    // No turn: a straight line; turning on the spot: no translation.
    let s = integrate_unicycle(&p0, 0.2, 0.0, 2.0);
    near(s.x, 1.0 + 0.4 * 0.3f64.cos(), "straight x");
    near(s.y, 2.0 + 0.4 * 0.3f64.sin(), "straight y");
    let spin = integrate_unicycle(&p0, 0.0, 1.0, 1.0);
    near(spin.x, 1.0, "spin x");
    near(spin.heading_rad, 1.3, "spin heading");
    // The arena's robot steps by its drive.
    let a = room(24, 3.5);
    let q = a.robot.step(&p0, [v, w], dt);
    assert_eq!((q.x, q.y, q.heading_rad), (p.x, p.y, p.heading_rad));
}

/// An episode from `start` toward a far goal, noise-free.
fn episode(a: &Arena, start: Pose) -> Episode {
    let spec = TrialSpec {
        start,
        goal: Region { center: [0.5, 0.5], radius: 0.2 },
        goal_name: "corner".into(),
        other_goals: vec![],
        seed: None,
        max_steps: Some(200),
        kidnap: None,
    };
    Episode::start(a, &spec).unwrap()
}

#[test]
fn a_scanner_body_avoids_what_its_scanner_sees_and_recovers_from_contact() {
    let a = room(24, 3.5);
    // 0.25 m from the box's face, heading at it: avoidance turns away.
    let mut ep = episode(&a, Pose::new(2.55, 1.45, 0.0));
    let rep = ep.act(&a, [0.2, 0.0], true).unwrap();
    assert_eq!(rep.behaviour, Behaviour::Avoidance);
    assert!(rep.command[1] != 0.0, "it turns: {:?}", rep.command);
    // Touching the wall x = 4 (no bump switches): a contact, a recovery backing off.
    let touching = Pose::new(4.0 - 0.07 - 0.005, 2.5, 0.0);
    assert!(!collides(&a, &touching));
    let r = sense(&a, &touching, None);
    assert!(r.contact.is_some_and(|c| c.abs() < 0.5), "contact ahead: {:?}", r.contact);
    let mut ep = episode(&a, touching);
    let rep = ep.act(&a, [0.2, 0.0], true).unwrap();
    assert_eq!(rep.behaviour, Behaviour::Recovery);
    assert!(rep.collision && rep.command[0] < 0.0, "{rep:?}");
    // Driven into the wall without the layers, it never passes through.
    let mut ep = episode(&a, Pose::new(3.5, 2.5, 0.0));
    for _ in 0..20 {
        ep.act(&a, [0.22, 0.0], false).unwrap();
        assert!(!collides(&a, ep.pose()));
    }
}

#[test]
fn body_errors_name_the_field() {
    let bad = |robot: &str| {
        let t = format!("name = \"b\"\n[arena]\nsize = [2.0, 2.0]\n[robot]\n{robot}\n");
        Arena::from_toml(&t, "b.toml").unwrap_err().to_string()
    };
    let e = bad("sensors = [{ kind = \"range\", beams = 360, bins = 7 }]");
    assert!(e.contains("robot.sensors[0].beams") && e.contains("divide"), "{e}");
    let e = bad("sensors = [{ kind = \"range\" }, { kind = \"range\" }]");
    assert!(e.contains("robot.sensors[1]") && e.contains("one of each kind"), "{e}");
    let e = bad("sensors = [{ kind = \"bumps\" }]");
    assert!(e.contains("robot.sensors") && e.contains("no sensor"), "{e}");
    let e = bad("sensors = [{ kind = \"sonar\" }]");
    assert!(e.contains("sonar"), "{e}");
    let e = bad("sensors = [{ kind = \"photo\" }]");
    assert!(e.contains("light") && e.contains("photoreceptors"), "{e}");
    let e = bad("drive = \"tank\"");
    assert!(e.contains("tank"), "{e}");
}
