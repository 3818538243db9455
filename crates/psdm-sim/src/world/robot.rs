//! The robot in its arena: motion blocked by contact, and the bump switches.

use crate::world::arena::Arena;
use crate::world::body::BUMPS;
use crate::world::pose::Pose;

/// Whether the body at `pose` overlaps a wall or an obstacle.
pub fn collides(arena: &Arena, pose: &Pose) -> bool {
    arena.world.collides(&pose.world_from_body(&arena.robot), &arena.body.shape)
}

/// Moves for one time step; if the body would overlap a wall or an obstacle, it stops
/// where it first touches (bisection on the fraction of the step) and the step is
/// reported as blocked. The robot never passes through anything.
pub fn advance(arena: &Arena, pose: &Pose, cmd: [f64; 2]) -> (Pose, bool) {
    let r = &arena.robot;
    let next = r.step(pose, cmd, r.dt_secs);
    if !collides(arena, &next) {
        return (next, false);
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..12 {
        let mid = 0.5 * (lo + hi);
        if collides(arena, &r.step(pose, cmd, r.dt_secs * mid)) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    (r.step(pose, cmd, r.dt_secs * lo), true)
}

/// Where the body touches, for a body without bump switches: the direction
/// (rad from the heading, seen from the body centre) of the point of the body
/// within `bump_reach_m` of a wall or an obstacle, if one is.
pub fn contact(arena: &Arena, pose: &Pose) -> Option<f64> {
    let iso = pose.world_from_body(&arena.robot);
    let p = arena.world.contact_point(&iso, &arena.body.shape, arena.sensors.bump_reach_m)?;
    let c = pose.body_centre(&arena.robot);
    Some(crate::world::pose::wrap((p[1] - c[1]).atan2(p[0] - c[0]) - pose.heading_rad))
}

/// The bump switches: a switch closes where a wall or an obstacle is within
/// `bump_reach_m` of its piece of the body outline (see [`crate::world::body::bump_sectors`]).
pub fn bumps(arena: &Arena, pose: &Pose) -> [bool; BUMPS] {
    let r = &arena.robot;
    let reach = arena.sensors.bump_reach_m;
    let mut out = [false; BUMPS];
    let iso = pose.world_from_body(r);
    // One query on the whole body first: nearly every step ends here.
    if arena.world.contact_point(&iso, &arena.body.shape, reach).is_none() {
        return out;
    }
    for (j, sector) in arena.body.bump_sectors.iter().enumerate() {
        out[j] = sector.iter().any(|seg| arena.world.within(&iso, seg, reach));
    }
    out
}
