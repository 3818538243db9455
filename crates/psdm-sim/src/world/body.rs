//! The robot's body as an arena carries it: how many sensors of each kind, where
//! they are mounted, the body's outline and the piece of it each bump switch
//! covers. Built once from the arena file's `[robot]` and `[sensors]` tables;
//! depends on the configuration only, so the arena, the contact tests and the
//! sensors all read it without reading each other.

use nalgebra::{Point2, Vector2};
use parry2d::shape::{Cuboid, Segment};

use crate::world::config::{RobotConfig, SensorConfig};
use crate::world::pose::wrap;

pub const BUMPS: usize = 5;
pub const PHOTOS: usize = 6;
pub const TILTED: usize = 6;
pub const IRS: usize = 4;
/// The perception vector: 6 photo, 6 tilted, 4 IR.
pub const PERCEPTION_DIM: usize = PHOTOS + TILTED + IRS;

/// The perception vector's layout, in order: each group's name, its values'
/// slice (start, stop) and what a value is. Everything that reads a perception
/// by its parts (the Gymnasium bounds, the replay's bars) takes it from here.
pub const PERCEPTION_LAYOUT: [(&str, usize, usize, &str); 3] = [
    ("photo", 0, PHOTOS, "log10(1 + I / reference_intensity), I the light's cos(theta)/r^2"),
    ("tilted", PHOTOS, PHOTOS + TILTED, "the floor's grey in [0, 1] (obstacle_value on an obstacle)"),
    ("ir", PHOTOS + TILTED, PERCEPTION_DIM, "log10(1 + I / reference_intensity), I the beacons' cos(theta)/r^2"),
];

/// Mounting directions as unit vectors in the robot frame, computed once per arena.
#[derive(Clone, Debug)]
pub struct Mounts {
    pub bump: [(f64, f64); BUMPS],
    pub photo: [(f64, f64); PHOTOS],
    pub tilted: [(f64, f64); TILTED],
    pub ir: [(f64, f64); IRS],
    pub bump_angles_rad: [f64; BUMPS],
    pub tilted_angles_rad: [f64; TILTED],
    pub ir_cos_half_fov: f64,
}

fn dirs<const N: usize>(angles_deg: &[f64], field: &str) -> Result<[(f64, f64); N], (String, String)> {
    if angles_deg.len() != N {
        return Err((field.into(), format!("{} angles given; the robot has exactly {N}", angles_deg.len())));
    }
    let mut out = [(0.0, 0.0); N];
    for (i, (o, a)) in out.iter_mut().zip(angles_deg).enumerate() {
        if !a.is_finite() {
            return Err((format!("{field}[{i}]"), format!("{a}: an angle must be a finite number of degrees")));
        }
        let (s, c) = a.to_radians().sin_cos();
        *o = (c, s);
    }
    Ok(out)
}

impl Mounts {
    pub fn new(s: &SensorConfig) -> Result<Mounts, (String, String)> {
        let non_negative = [
            ("bump_reach_m", s.bump_reach_m),
            ("photo_mount_radius_m", s.photo_mount_radius_m),
            ("photo_noise", s.photo_noise),
            ("tilted_noise", s.tilted_noise),
            ("ir_noise", s.ir_noise),
        ];
        for (name, v) in non_negative {
            if !(v >= 0.0 && v.is_finite()) {
                return Err((name.into(), format!("{v}: must be >= 0")));
            }
        }
        for (name, v) in [("tilted_reach_m", s.tilted_reach_m), ("reference_intensity", s.reference_intensity)] {
            if !(v > 0.0 && v.is_finite()) {
                return Err((name.into(), format!("{v}: must be > 0")));
            }
        }
        if !(0.0..=1.0).contains(&s.obstacle_value) {
            return Err(("obstacle_value".into(), format!("{}: a reading must lie in [0, 1]", s.obstacle_value)));
        }
        if !(s.ir_half_fov_deg > 0.0 && s.ir_half_fov_deg <= 90.0) {
            return Err(("ir_half_fov_deg".into(), format!("{}: must lie in (0, 90]", s.ir_half_fov_deg)));
        }
        let mut bump_angles = [0.0; BUMPS];
        let mut tilted_angles = [0.0; TILTED];
        Ok(Mounts {
            bump: dirs(&s.bump_angles_deg, "bump_angles_deg")?,
            photo: dirs(&s.photo_angles_deg, "photo_angles_deg")?,
            tilted: dirs(&s.tilted_angles_deg, "tilted_angles_deg")?,
            ir: dirs(&s.ir_angles_deg, "ir_angles_deg")?,
            bump_angles_rad: {
                bump_angles.iter_mut().zip(&s.bump_angles_deg).for_each(|(o, a)| *o = a.to_radians());
                bump_angles
            },
            tilted_angles_rad: {
                tilted_angles.iter_mut().zip(&s.tilted_angles_deg).for_each(|(o, a)| *o = a.to_radians());
                tilted_angles
            },
            ir_cos_half_fov: s.ir_half_fov_deg.to_radians().cos(),
        })
    }
}

/// The body of one arena's robot: its outline, its sensor mounts and the bump
/// sectors, computed once.
#[derive(Clone, Debug)]
pub struct Body {
    /// The outline as a parry shape, centred on the body centre.
    pub shape: Cuboid,
    pub mounts: Mounts,
    /// The outline piece of each bump switch, body frame.
    pub bump_sectors: Vec<Vec<Segment>>,
}

impl Body {
    /// The body of `robot` with the sensors of `sensors`; an invalid sensor value
    /// is (field, reason), the field named as in the arena file's `[sensors]`.
    pub fn new(robot: &RobotConfig, sensors: &SensorConfig) -> Result<Body, (String, String)> {
        let mounts = Mounts::new(sensors)?;
        let bump_sectors = bump_sectors(robot, &mounts.bump_angles_rad);
        let shape = Cuboid::new(Vector2::new((robot.length_m / 2.0) as f32, (robot.width_m / 2.0) as f32));
        Ok(Body { shape, mounts, bump_sectors })
    }
}

/// The piece of the body outline each bump switch covers: the outline is split at the
/// angles halfway between neighbouring switches, so every point of it belongs to the
/// switch mounted nearest (by angle). Segments in the body frame, centred.
pub fn bump_sectors(r: &RobotConfig, bump_angles: &[f64]) -> Vec<Vec<Segment>> {
    let (hx, hy) = (r.length_m / 2.0, r.width_m / 2.0);
    let boundary = |a: f64| {
        let t = (hx / a.cos().abs().max(1e-12)).min(hy / a.sin().abs().max(1e-12));
        Point2::new((t * a.cos()) as f32, (t * a.sin()) as f32)
    };
    let corners = [hy.atan2(hx), hy.atan2(-hx), (-hy).atan2(-hx), (-hy).atan2(hx)];
    let n = bump_angles.len();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| wrap(bump_angles[a]).total_cmp(&wrap(bump_angles[b])));
    let mut sectors = vec![Vec::new(); n];
    for (k, &j) in order.iter().enumerate() {
        let a = wrap(bump_angles[j]);
        let prev = wrap(bump_angles[order[(k + n - 1) % n]]);
        let next = wrap(bump_angles[order[(k + 1) % n]]);
        let gap_lo = if n == 1 { std::f64::consts::PI } else { wrap(a - prev).rem_euclid(std::f64::consts::TAU) / 2.0 };
        let gap_hi = if n == 1 { std::f64::consts::PI } else { wrap(next - a).rem_euclid(std::f64::consts::TAU) / 2.0 };
        let (lo, hi) = (a - gap_lo, a + gap_hi);
        let mut cuts: Vec<f64> = corners
            .iter()
            .flat_map(|&c| [c - std::f64::consts::TAU, c, c + std::f64::consts::TAU])
            .filter(|&c| c > lo && c < hi)
            .collect();
        cuts.sort_by(f64::total_cmp);
        let mut pts = vec![boundary(lo)];
        pts.extend(cuts.iter().map(|&c| boundary(c)));
        pts.push(boundary(hi));
        sectors[j] = pts.windows(2).map(|w| Segment::new(w[0], w[1])).collect();
    }
    sectors
}
