//! The 21 sensors of the seed's section 5 and the 16-value perception vector.
//!
//! Light and infrared follow the seed's cos(theta)/r^2: the intensity at a receptor
//! facing at angle theta from the source, r metres away, assuming unit receptor area.

use psdm_core::rng::Rng;

use crate::world::arena::Arena;
use crate::world::body::{BUMPS, IRS, PERCEPTION_DIM, PHOTOS, TILTED};
use crate::world::config::SensorConfig;
use crate::world::pose::Pose;

/// The raw readings of one pose.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Readings {
    pub bump: [bool; BUMPS],
    /// Light intensity, m^-2.
    pub photo: [f64; PHOTOS],
    /// Grey level seen on the floor ahead, or the obstacle value.
    pub tilted: [f64; TILTED],
    /// Summed beacon intensity, m^-2.
    pub ir: [f64; IRS],
}

impl Readings {
    /// The vector the memory sees: log10(1 + I / reference) for light and IR (raw
    /// 1/r^2 spans decades, the logarithm keeps distances between perceptions
    /// meaningful), tilted greys as read.
    pub fn perception(&self, cfg: &SensorConfig) -> [f64; PERCEPTION_DIM] {
        let c = |i: f64| (1.0 + i / cfg.reference_intensity).log10();
        let mut out = [0.0; PERCEPTION_DIM];
        for i in 0..PHOTOS {
            out[i] = c(self.photo[i]);
        }
        out[PHOTOS..PHOTOS + TILTED].copy_from_slice(&self.tilted);
        for i in 0..IRS {
            out[PHOTOS + TILTED + i] = c(self.ir[i]);
        }
        out
    }
}

/// Rotates a robot-frame direction into the world.
#[inline]
fn world_dir(pose: &Pose, d: (f64, f64)) -> (f64, f64) {
    let (s, c) = pose.heading_rad.sin_cos();
    (c * d.0 - s * d.1, s * d.0 + c * d.1)
}

/// cos(theta) / r^2 of a source seen from `at` by a receptor facing `dir` (unit), with
/// theta the angle between the facing direction and the source; 0 behind.
#[inline]
pub fn lambert(at: [f64; 2], dir: (f64, f64), source: [f64; 2], intensity: f64) -> (f64, f64) {
    let (vx, vy) = (source[0] - at[0], source[1] - at[1]);
    let r2 = vx * vx + vy * vy;
    let r = r2.sqrt();
    let cos = (dir.0 * vx + dir.1 * vy) / r;
    (cos, if cos > 0.0 { intensity * cos / r2 } else { 0.0 })
}

/// Senses the arena from `pose`. With `noise`, readings get the configured noise.
pub fn sense(arena: &Arena, pose: &Pose, mut noise: Option<&mut Rng>) -> Readings {
    let cfg = &arena.sensors;
    let m = &arena.body.mounts;
    let centre = pose.body_centre(&arena.robot);
    let mut r = Readings { bump: crate::world::robot::bumps(arena, pose), ..Readings::default() };
    for i in 0..PHOTOS {
        let d = world_dir(pose, m.photo[i]);
        let at = [centre[0] + cfg.photo_mount_radius_m * d.0, centre[1] + cfg.photo_mount_radius_m * d.1];
        let (_, mut v) = lambert(at, d, arena.light.position, arena.light.intensity);
        if v > 0.0 && arena.world.occluded(at, arena.light.position) {
            v = 0.0;
        }
        if let Some(rng) = noise.as_deref_mut() {
            v *= (1.0 + cfg.photo_noise * rng.normal()).max(0.0);
        }
        r.photo[i] = v;
    }
    for i in 0..TILTED {
        let d = world_dir(pose, m.tilted[i]);
        let (x, y) = (centre[0] + cfg.tilted_reach_m * d.0, centre[1] + cfg.tilted_reach_m * d.1);
        let mut v = if !arena.world.inside_walls(x, y) || arena.world.in_obstacle(x, y) {
            cfg.obstacle_value
        } else {
            arena.floor_at(x, y)
        };
        if let Some(rng) = noise.as_deref_mut() {
            v = (v + cfg.tilted_noise * rng.normal()).clamp(0.0, 1.0);
        }
        r.tilted[i] = v;
    }
    for i in 0..IRS {
        let d = world_dir(pose, m.ir[i]);
        let at = [centre[0] + cfg.photo_mount_radius_m * d.0, centre[1] + cfg.photo_mount_radius_m * d.1];
        let mut sum = 0.0;
        for b in &arena.beacons {
            let (cos, v) = lambert(at, d, b.position, b.intensity);
            if cos >= m.ir_cos_half_fov && !arena.world.occluded(at, b.position) {
                sum += v;
            }
        }
        if let Some(rng) = noise.as_deref_mut() {
            sum *= (1.0 + cfg.ir_noise * rng.normal()).max(0.0);
        }
        r.ir[i] = sum;
    }
    r
}
