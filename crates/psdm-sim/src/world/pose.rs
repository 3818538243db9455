//! Where the robot is and how it moves: the pose of the rear axle and the bicycle
//! kinematics, integrated exactly over a time step. Knows nothing of the arena.

use nalgebra::{Isometry2, Vector2};

use crate::world::config::RobotConfig;

/// x, y of the rear axle midpoint (m) and heading (rad, counter-clockwise from +x).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub x: f64,
    pub y: f64,
    pub heading_rad: f64,
}

impl Pose {
    pub fn new(x: f64, y: f64, heading_rad: f64) -> Pose {
        Pose { x, y, heading_rad }
    }

    pub fn xy(&self) -> [f64; 2] {
        [self.x, self.y]
    }

    pub fn body_centre(&self, r: &RobotConfig) -> [f64; 2] {
        let (s, c) = self.heading_rad.sin_cos();
        [self.x + r.body_offset_m * c, self.y + r.body_offset_m * s]
    }

    /// The body's placement for parry: world_from_body.
    pub fn world_from_body(&self, r: &RobotConfig) -> Isometry2<f32> {
        let c = self.body_centre(r);
        Isometry2::new(Vector2::new(c[0] as f32, c[1] as f32), self.heading_rad as f32)
    }
}

/// Wraps an angle to (-pi, pi].
pub fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    // fmod returns an |a| < t unchanged; skipping it is the same value, cheaper.
    let mut x = if a.abs() < t { a } else { a % t };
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
        let (s, c) = (p.heading_rad + dth / 2.0).sin_cos();
        return Pose::new(p.x + ds * c, p.y + ds * s, wrap(p.heading_rad + dth));
    }
    let radius = 1.0 / curvature;
    let h1 = p.heading_rad + dth;
    Pose::new(
        p.x + radius * (h1.sin() - p.heading_rad.sin()),
        p.y + radius * (p.heading_rad.cos() - h1.cos()),
        wrap(h1),
    )
}

/// Differential-drive (unicycle) kinematics integrated exactly over `dt` for
/// constant v and omega: the axle midpoint moves on a circle of radius v / omega.
pub fn integrate_unicycle(p: &Pose, v: f64, omega: f64, dt: f64) -> Pose {
    let (ds, dth) = (v * dt, omega * dt);
    if dth.abs() < 1e-9 {
        let (s, c) = (p.heading_rad + dth / 2.0).sin_cos();
        return Pose::new(p.x + ds * c, p.y + ds * s, wrap(p.heading_rad + dth));
    }
    let radius = v / omega;
    let h1 = p.heading_rad + dth;
    Pose::new(
        p.x + radius * (h1.sin() - p.heading_rad.sin()),
        p.y + radius * (p.heading_rad.cos() - h1.cos()),
        wrap(h1),
    )
}
