//! What a robot's two motor values mean for its drive: their limits, a turn
//! toward one side, a curvature, and the motion of one step. Knows nothing of
//! the arena.

use crate::world::config::{Drive, RobotConfig};
use crate::world::pose::{Pose, integrate, integrate_unicycle};

impl RobotConfig {
    /// The limit of the second motor value: steering (rad) or omega (rad/s).
    pub fn turn_limit(&self) -> f64 {
        match self.drive {
            Drive::Ackermann => self.max_steering_rad,
            Drive::Differential => self.max_turn_rate_rad_per_s,
        }
    }

    /// A command clamped to the robot's limits.
    pub fn clamp(&self, cmd: [f64; 2]) -> [f64; 2] {
        let t = self.turn_limit();
        [cmd[0].clamp(-self.max_speed_m_per_s, self.max_speed_m_per_s), cmd[1].clamp(-t, t)]
    }

    /// Driving at `speed` while turning by the fraction `turn` in [-1, 1] of the
    /// sharpest turn: for a car, that fraction of full steering; for a
    /// differential drive, the path the car of `wheelbase_m` and
    /// `max_steering_rad` would drive (curvature turn x tan(max_steering) /
    /// wheelbase, so backing up turns the heading the other way), within the
    /// largest omega. A differential drive could spin on the spot; its reflexes
    /// and the operator's wander do not, so a rectangle's corners do not sweep
    /// into the wall it is backing away from.
    pub fn turning(&self, speed: f64, turn: f64) -> [f64; 2] {
        match self.drive {
            Drive::Ackermann => [speed, turn * self.max_steering_rad],
            Drive::Differential => {
                let kappa = turn * self.max_steering_rad.tan() / self.wheelbase_m;
                let t = self.max_turn_rate_rad_per_s;
                [speed, (speed * kappa).clamp(-t, t)]
            }
        }
    }

    /// Driving at `speed` along a path of curvature `kappa` (1/m, positive to
    /// the left), within the limits.
    pub fn along_curvature(&self, speed: f64, kappa: f64) -> [f64; 2] {
        let t = self.turn_limit();
        match self.drive {
            Drive::Ackermann => [speed, (self.wheelbase_m * kappa).atan().clamp(-t, t)],
            Drive::Differential => [speed, (speed * kappa).clamp(-t, t)],
        }
    }

    /// Where the command `cmd` held for `dt` seconds takes the pose, exactly.
    pub fn step(&self, pose: &Pose, cmd: [f64; 2], dt: f64) -> Pose {
        match self.drive {
            Drive::Ackermann => integrate(pose, cmd[0], cmd[1], self.wheelbase_m, dt),
            Drive::Differential => integrate_unicycle(pose, cmd[0], cmd[1], dt),
        }
    }

    /// The names of the two motor values, with units.
    pub fn motor_names(&self) -> [&'static str; 2] {
        match self.drive {
            Drive::Ackermann => ["speed (m/s)", "steering (rad)"],
            Drive::Differential => ["v (m/s)", "omega (rad/s)"],
        }
    }
}
