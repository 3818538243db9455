//! The car-like robot: poses, bicycle kinematics, the body, motion blocked by contact,
//! and the bump switches.

use nalgebra::{Isometry2, Point2, Vector2};
use parry2d::shape::{Cuboid, Segment};

use crate::arena::Arena;
use crate::config::RobotConfig;
use crate::sensors::BUMPS;

/// x, y of the rear axle midpoint (m) and heading (rad, counter-clockwise from +x).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub x: f64,
    pub y: f64,
    pub heading: f64,
}

impl Pose {
    pub fn new(x: f64, y: f64, heading: f64) -> Pose {
        Pose { x, y, heading }
    }

    pub fn xy(&self) -> [f64; 2] {
        [self.x, self.y]
    }

    pub fn body_centre(&self, r: &RobotConfig) -> [f64; 2] {
        let (s, c) = self.heading.sin_cos();
        [self.x + r.body_offset_m * c, self.y + r.body_offset_m * s]
    }

    /// The body's placement for parry: world_from_body.
    pub fn world_from_body(&self, r: &RobotConfig) -> Isometry2<f32> {
        let c = self.body_centre(r);
        Isometry2::new(Vector2::new(c[0] as f32, c[1] as f32), self.heading as f32)
    }
}

pub fn body(r: &RobotConfig) -> Cuboid {
    Cuboid::new(Vector2::new((r.length_m / 2.0) as f32, (r.width_m / 2.0) as f32))
}

/// Wraps an angle to (-pi, pi].
pub fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let mut x = a % t;
    if x > std::f64::consts::PI {
        x -= t;
    } else if x <= -std::f64::consts::PI {
        x += t;
    }
    x
}

/// Bicycle kinematics integrated exactly over `dt` for constant speed and steering:
/// the rear axle moves on a circle of radius wheelbase / tan(steering).
pub fn integrate(p: &Pose, speed: f64, steering: f64, wheelbase: f64, dt: f64) -> Pose {
    let ds = speed * dt;
    let curvature = steering.tan() / wheelbase;
    let dth = ds * curvature;
    if dth.abs() < 1e-9 {
        let (s, c) = (p.heading + dth / 2.0).sin_cos();
        return Pose::new(p.x + ds * c, p.y + ds * s, wrap(p.heading + dth));
    }
    let radius = 1.0 / curvature;
    let h1 = p.heading + dth;
    Pose::new(p.x + radius * (h1.sin() - p.heading.sin()), p.y + radius * (p.heading.cos() - h1.cos()), wrap(h1))
}

/// Whether the body at `pose` overlaps a wall or an obstacle.
pub fn collides(arena: &Arena, pose: &Pose) -> bool {
    arena.world.collides(&pose.world_from_body(&arena.robot), &body(&arena.robot))
}

/// Moves for one time step; if the body would overlap a wall or an obstacle, it stops
/// where it first touches (bisection on the fraction of the step) and the step is
/// reported as blocked. The robot never passes through anything.
pub fn advance(arena: &Arena, pose: &Pose, speed: f64, steering: f64) -> (Pose, bool) {
    let r = &arena.robot;
    let next = integrate(pose, speed, steering, r.wheelbase_m, r.dt_secs);
    if !collides(arena, &next) {
        return (next, false);
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..12 {
        let mid = 0.5 * (lo + hi);
        if collides(arena, &integrate(pose, speed, steering, r.wheelbase_m, r.dt_secs * mid)) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    (integrate(pose, speed, steering, r.wheelbase_m, r.dt_secs * lo), true)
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

/// The bump switches: a switch closes where a wall or an obstacle is within
/// `bump_reach_m` of its piece of the body outline (see [`bump_sectors`]).
pub fn bumps(arena: &Arena, pose: &Pose) -> [bool; BUMPS] {
    let r = &arena.robot;
    let reach = arena.sensors.bump_reach_m;
    let mut out = [false; BUMPS];
    let iso = pose.world_from_body(r);
    // One query on the whole body first: nearly every step ends here.
    if arena.world.contact_point(&iso, &body(r), reach).is_none() {
        return out;
    }
    for (j, sector) in arena.bump_sectors.iter().enumerate() {
        out[j] = sector.iter().any(|seg| arena.world.within(&iso, seg, reach));
    }
    out
}
