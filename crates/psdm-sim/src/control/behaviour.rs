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
        let max_steer = arena.robot.max_steering_rad;
        let angles = &arena.body.mounts.bump_angles_rad;
        if let Some(i) = (0..BUMPS).find(|&i| r.bump[i]) {
            let a = angles[i];
            let front = a.cos() > 0.0;
            // A bump ahead: back off, steering toward the bumped side, which turns the
            // heading away from it. Behind: drive forward, steering away from it.
            // A bump dead ahead turns away from the side where the floor spots see more obstacle.
            let side = if a.abs() < 1e-9 { self.obstacle_side(arena, r) } else { a.signum() };
            let moving_into = self.recovery_left > 0 && (self.recovery_cmd[0] > 0.0) == front;
            if self.recovery_left == 0 || moving_into {
                self.recovery_cmd = if front {
                    [-b.recovery_speed_m_per_s, side * max_steer]
                } else {
                    [b.recovery_speed_m_per_s, -side * max_steer]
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
        let seen: Vec<usize> = (0..TILTED).filter(|&i| r.tilted[i] >= b.obstacle_threshold).collect();
        if !seen.is_empty() {
            let side = self.obstacle_side(arena, r);
            if side != 0.0 {
                self.avoid_turn = -side;
            }
            return Decision {
                behaviour: Behaviour::Avoidance,
                command: [b.avoid_speed_m_per_s, self.avoid_turn * max_steer],
                collision: false,
            };
        }
        Decision { behaviour: Behaviour::Navigation, command: navigation, collision: false }
    }

    /// +1 when the tilted receptors see more obstacle on the left, -1 on the right, else
    /// the side opposite to the last avoidance turn.
    fn obstacle_side(&self, arena: &Arena, r: &Readings) -> f64 {
        let th = arena.behaviours.obstacle_threshold;
        let mut left = 0.0;
        let mut right = 0.0;
        for i in 0..TILTED {
            if r.tilted[i] >= th {
                let a = arena.body.mounts.tilted_angles_rad[i];
                // Nearer the heading weighs more: it is the more urgent spot.
                let w = a.cos();
                if a > 0.0 {
                    left += w;
                } else if a < 0.0 {
                    right += w;
                }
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
