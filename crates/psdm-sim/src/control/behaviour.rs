//! The layered control of the seed's figure 3(d): collision recovery inhibits obstacle
//! avoidance, which inhibits navigation (the learned memory, or any controller).

use crate::world::arena::Arena;
use crate::world::body::{BUMPS, TILTED};
use crate::world::sensors::Readings;

/// Which layer was in control of a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Behaviour {
    Navigation = 0,
    Avoidance = 1,
    Recovery = 2,
}

impl Behaviour {
    pub fn name(self) -> &'static str {
        match self {
            Behaviour::Navigation => "navigation",
            Behaviour::Avoidance => "avoidance",
            Behaviour::Recovery => "recovery",
        }
    }
}

/// The state of the two reflex layers.
#[derive(Clone, Debug, Default)]
pub struct Layers {
    recovery_left: usize,
    recovery_cmd: [f64; 2],
    /// The side avoidance last turned to (+1 left, -1 right), kept when both sides look alike.
    avoid_turn: f64,
}

/// What the layers decided for one step.
pub struct Decision {
    pub behaviour: Behaviour,
    pub command: [f64; 2],
    /// A bump started (or restarted) a recovery: one collision.
    pub collision: bool,
}

impl Layers {
    pub fn new() -> Layers {
        Layers { avoid_turn: 1.0, ..Layers::default() }
    }

    /// Decides the command of one step from the readings and the navigation command.
    pub fn decide(&mut self, arena: &Arena, r: &Readings, navigation: [f64; 2]) -> Decision {
        let b = &arena.behaviours;
        let robot = &arena.robot;
        if let Some(a) = bumped_at(arena, r) {
            let front = a.cos() > 0.0;
            // A bump ahead: back off, steering toward the bumped side, which turns the
            // heading away from it. Behind: drive forward, steering away from it.
            // A bump dead ahead turns away from the side where the obstacle sensors see more.
            let side = if a.abs() < 1e-9 { self.obstacle_side(arena, r) } else { a.signum() };
            let moving_into = self.recovery_left > 0 && (self.recovery_cmd[0] > 0.0) == front;
            if self.recovery_left == 0 || moving_into {
                self.recovery_cmd = if front {
                    robot.turning(-b.recovery_speed_m_per_s, side)
                } else {
                    robot.turning(b.recovery_speed_m_per_s, -side)
                };
                self.recovery_left = b.recovery_steps;
                self.recovery_left -= 1;
                return Decision { behaviour: Behaviour::Recovery, command: self.recovery_cmd, collision: true };
            }
        }
        if self.recovery_left > 0 {
            self.recovery_left -= 1;
            return Decision { behaviour: Behaviour::Recovery, command: self.recovery_cmd, collision: false };
        }
        if obstacle_seen(arena, r) {
            let side = self.obstacle_side(arena, r);
            if side != 0.0 {
                self.avoid_turn = -side;
            }
            return Decision {
                behaviour: Behaviour::Avoidance,
                command: robot.turning(b.avoid_speed_m_per_s, self.avoid_turn),
                collision: false,
            };
        }
        Decision { behaviour: Behaviour::Navigation, command: navigation, collision: false }
    }

    /// +1 when the obstacle sensors see more obstacle on the left, -1 on the
    /// right, else the side opposite to the last avoidance turn.
    fn obstacle_side(&self, arena: &Arena, r: &Readings) -> f64 {
        let mut left = 0.0;
        let mut right = 0.0;
        // Nearer the heading weighs more: it is the more urgent spot.
        for a in obstacles(arena, r) {
            let w = a.cos();
            if a > 0.0 {
                left += w;
            } else if a < 0.0 {
                right += w;
            }
        }
        if left > right {
            1.0
        } else if right > left {
            -1.0
        } else {
            -self.avoid_turn
        }
    }
}

/// The direction (rad from the heading) of a contact: the first closed bump
/// switch's mount, or, for a body without switches, where the body touches.
fn bumped_at(arena: &Arena, r: &Readings) -> Option<f64> {
    let angles = &arena.body.mounts.bump_angles_rad;
    if arena.body.has_bumps() {
        return (0..BUMPS).find(|&i| r.bump[i]).map(|i| angles[i]);
    }
    r.contact
}

/// Range-finder bins within this angle of the heading watch for obstacles.
const RANGE_WATCH_RAD: f64 = std::f64::consts::FRAC_PI_3;

/// The directions (rad from the heading) where the body's obstacle sensors see
/// an obstacle: each tilted floor spot reading `obstacle_threshold` or more, and
/// each range-finder bin within 60 degrees of the heading reading less than
/// `obstacle_range_m`.
fn obstacles<'a>(arena: &'a Arena, r: &'a Readings) -> impl Iterator<Item = f64> + 'a {
    let b = &arena.behaviours;
    let body = &arena.body;
    let floor_spots = if body.has("tilted") { 0..TILTED } else { 0..0 };
    let tilted = floor_spots
        .filter(move |&i| r.tilted[i] >= b.obstacle_threshold)
        .map(move |i| body.mounts.tilted_angles_rad[i]);
    let range = body.scanner.iter().flat_map(move |sc| {
        r.bins
            .iter()
            .zip(&sc.bin_angles_rad)
            .filter(move |(v, a)| a.abs() <= RANGE_WATCH_RAD && **v < b.obstacle_range_m)
            .map(|(_, &a)| a)
    });
    tilted.chain(range)
}

/// Whether the avoidance layer sees an obstacle.
pub fn obstacle_seen(arena: &Arena, r: &Readings) -> bool {
    obstacles(arena, r).next().is_some()
}
