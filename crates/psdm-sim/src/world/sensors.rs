//! The sensors of a body and its perception vector: the seed's 21 (section 5:
//! bumps, photoreceptors, tilted floor receptors, infrared receivers; a
//! 16-value perception) and a range-finder ring.
//!
//! Light and infrared follow the seed's cos(theta)/r^2: the intensity at a receptor
//! facing at angle theta from the source, r metres away, assuming unit receptor area.
//! A range finder's beam reads the distance to the nearest wall or obstacle.

use psdm_core::rng::Rng;

use crate::world::arena::Arena;
use crate::world::body::{BUMPS, Body, IRS, PHOTOS, TILTED};
use crate::world::config::{SensorConfig, SensorSpec};
use crate::world::pose::Pose;

/// The raw readings of one pose; a sensor the body lacks reads zeros (and no
/// beams).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Readings {
    pub bump: [bool; BUMPS],
    /// Light intensity, m^-2.
    pub photo: [f64; PHOTOS],
    /// Grey level seen on the floor ahead, or the obstacle value.
    pub tilted: [f64; TILTED],
    /// Summed beacon intensity, m^-2.
    pub ir: [f64; IRS],
    /// The range finder's beams, m.
    pub ranges: Vec<f64>,
    /// Their least range per bin, m (the perception's range values).
    pub bins: Vec<f64>,
    /// Without bump switches: the direction (rad from the heading, from the body
    /// centre) of the point where the body is within `bump_reach_m` of a wall or
    /// an obstacle, if it is.
    pub contact: Option<f64>,
}

impl Readings {
    /// The vector the memory sees, in the body's layout: log10(1 + I / reference)
    /// for light and IR (raw 1/r^2 spans decades, the logarithm keeps distances
    /// between perceptions meaningful), tilted greys as read, and the range
    /// finder's least range per bin.
    pub fn perception(&self, body: &Body, cfg: &SensorConfig) -> Vec<f64> {
        let c = |i: f64| (1.0 + i / cfg.reference_intensity).log10();
        let mut out = Vec::with_capacity(body.layout.dim());
        for s in &body.sensors {
            match s {
                SensorSpec::Photo => out.extend(self.photo.iter().map(|&v| c(v))),
                SensorSpec::Tilted => out.extend_from_slice(&self.tilted),
                SensorSpec::Ir => out.extend(self.ir.iter().map(|&v| c(v))),
                SensorSpec::Range(_) => out.extend_from_slice(&self.bins),
                SensorSpec::Bumps => {}
            }
        }
        out
    }

    /// Whether a bump switch is closed, or (without switches) the body touches.
    pub fn touching(&self) -> bool {
        self.bump.iter().any(|&b| b) || self.contact.is_some()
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

/// Senses the arena from `pose`, sensor by sensor in the body's order. With
/// `noise`, readings get the configured noise.
pub fn sense(arena: &Arena, pose: &Pose, mut noise: Option<&mut Rng>) -> Readings {
    let body = &arena.body;
    let mut r = Readings::default();
    for s in &body.sensors {
        match s {
            SensorSpec::Bumps => r.bump = crate::world::robot::bumps(arena, pose),
            SensorSpec::Photo => photo(arena, pose, noise.as_deref_mut(), &mut r.photo),
            SensorSpec::Tilted => tilted(arena, pose, noise.as_deref_mut(), &mut r.tilted),
            SensorSpec::Ir => ir(arena, pose, noise.as_deref_mut(), &mut r.ir),
            SensorSpec::Range(_) => {
                r.ranges = ranges(arena, pose, noise.as_deref_mut());
                r.bins = body.scanner.as_ref().map_or_else(Vec::new, |sc| sc.bin(&r.ranges).collect());
            }
        }
    }
    if !body.has_bumps() {
        r.contact = crate::world::robot::contact(arena, pose);
    }
    r
}

fn photo(arena: &Arena, pose: &Pose, mut noise: Option<&mut Rng>, out: &mut [f64; PHOTOS]) {
    let cfg = &arena.sensors;
    let m = &arena.body.mounts;
    let centre = pose.body_centre(&arena.robot);
    let Some(light) = &arena.light else { return };
    for i in 0..PHOTOS {
        let d = world_dir(pose, m.photo[i]);
        let at = [centre[0] + cfg.photo_mount_radius_m * d.0, centre[1] + cfg.photo_mount_radius_m * d.1];
        let (_, mut v) = lambert(at, d, light.position, light.intensity);
        if v > 0.0 && arena.world.occluded(at, light.position) {
            v = 0.0;
        }
        if let Some(rng) = noise.as_deref_mut() {
            v *= (1.0 + cfg.photo_noise * rng.normal()).max(0.0);
        }
        out[i] = v;
    }
}

fn tilted(arena: &Arena, pose: &Pose, mut noise: Option<&mut Rng>, out: &mut [f64; TILTED]) {
    let cfg = &arena.sensors;
    let m = &arena.body.mounts;
    let centre = pose.body_centre(&arena.robot);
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
        out[i] = v;
    }
}

fn ir(arena: &Arena, pose: &Pose, mut noise: Option<&mut Rng>, out: &mut [f64; IRS]) {
    let cfg = &arena.sensors;
    let m = &arena.body.mounts;
    let centre = pose.body_centre(&arena.robot);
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
        out[i] = sum;
    }
}

/// The range finder's beams from the body centre: the distance along each beam
/// to the nearest wall or obstacle (max_range_m where none is within it), plus
/// the noise, conditioned as [`crate::world::body::Scanner::condition`] does a LaserScan's.
fn ranges(arena: &Arena, pose: &Pose, mut noise: Option<&mut Rng>) -> Vec<f64> {
    let Some(sc) = &arena.body.scanner else {
        return Vec::new();
    };
    let c = &sc.config;
    let centre = pose.body_centre(&arena.robot);
    sc.dirs
        .iter()
        .map(|&d| {
            let mut v = arena.world.ray_distance(centre, world_dir(pose, d), c.max_range_m);
            if let Some(rng) = noise.as_deref_mut() {
                v += c.noise_m * rng.normal();
            }
            sc.condition(v)
        })
        .collect()
}
