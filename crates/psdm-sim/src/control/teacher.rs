//! The teacher that stands in for teleoperation: pure pursuit along a route.

use crate::world::arena::{Arena, Route, dist};
use crate::world::config::{Drive, RobotConfig};
use crate::world::pose::{Pose, wrap};

#[derive(Clone, Debug)]
pub struct PurePursuit {
    waypoints: Vec<[f64; 2]>,
    /// Arc length at each waypoint.
    cumulative: Vec<f64>,
    /// Arc length of the robot's projection on the route; it only moves forward.
    progress: f64,
    lookahead: f64,
    speed: f64,
    robot: RobotConfig,
}

impl PurePursuit {
    /// The teacher of `route` for the robot `robot` (its drive and limits).
    pub fn new(route: &Route, lookahead: f64, speed: f64, robot: &RobotConfig) -> Self {
        let mut cumulative = vec![0.0];
        for w in route.waypoints.windows(2) {
            let last = cumulative[cumulative.len() - 1];
            cumulative.push(last + dist(w[0], w[1]));
        }
        PurePursuit {
            waypoints: route.waypoints.clone(),
            cumulative,
            progress: 0.0,
            lookahead,
            speed,
            robot: robot.clone(),
        }
    }

    /// The teacher of an arena: its lookahead and cruising speed, its robot's limits.
    pub fn for_arena(arena: &Arena, route: &Route) -> Self {
        let b = &arena.behaviours;
        PurePursuit::new(route, b.lookahead_m, b.cruise_speed_m_per_s, &arena.robot)
    }

    pub fn reset(&mut self) {
        self.progress = 0.0;
    }

    pub fn length(&self) -> f64 {
        self.cumulative[self.cumulative.len() - 1]
    }

    /// The point at arc length s (clamped to the route).
    pub fn point_at(&self, s: f64) -> [f64; 2] {
        let s = s.clamp(0.0, self.length());
        let i = self.cumulative.partition_point(|&c| c <= s).clamp(1, self.waypoints.len() - 1);
        let (a, b) = (self.waypoints[i - 1], self.waypoints[i]);
        let seg = self.cumulative[i] - self.cumulative[i - 1];
        let f = if seg > 0.0 { (s - self.cumulative[i - 1]) / seg } else { 0.0 };
        [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])]
    }

    /// The heading of the route at its start (toward the lookahead point).
    pub fn start_pose(&self) -> Pose {
        let a = self.waypoints[0];
        let b = self.point_at(self.lookahead.min(self.length()));
        Pose::new(a[0], a[1], (b[1] - a[1]).atan2(b[0] - a[0]))
    }

    /// Projects p on the route within a window ahead of the current progress.
    fn project(&self, p: [f64; 2]) -> f64 {
        let window = self.progress + 3.0 * self.lookahead;
        let mut best = (f64::INFINITY, self.progress);
        for i in 1..self.waypoints.len() {
            let (s0, s1) = (self.cumulative[i - 1], self.cumulative[i]);
            if s1 < self.progress || s0 > window {
                continue;
            }
            let (a, b) = (self.waypoints[i - 1], self.waypoints[i]);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let len2 = dx * dx + dy * dy;
            let f = if len2 > 0.0 { (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0) } else { 0.0 };
            let q = [a[0] + f * dx, a[1] + f * dy];
            let s = (s0 + f * (s1 - s0)).max(self.progress);
            let d = dist(p, q);
            if d < best.0 {
                best = (d, s);
            }
        }
        best.1
    }

    /// The command for the robot at `pose`: the arc through the lookahead point,
    /// curvature 2 sin(alpha) / ld, or the sharpest turn toward it when it lies
    /// behind.
    pub fn command(&mut self, pose: &Pose) -> [f64; 2] {
        self.progress = self.project(pose.xy());
        let target = self.point_at(self.progress + self.lookahead);
        let (dx, dy) = (target[0] - pose.x, target[1] - pose.y);
        let ld = (dx * dx + dy * dy).sqrt().max(1e-6);
        let alpha = wrap(dy.atan2(dx) - pose.heading_rad);
        if alpha.abs() > std::f64::consts::FRAC_PI_2 {
            self.robot.turning(self.speed, alpha.signum())
        } else {
            let r = &self.robot;
            match r.drive {
                // atan(wheelbase * curvature), in the order the seed's results were computed in.
                Drive::Ackermann => [
                    self.speed,
                    (2.0 * r.wheelbase_m * alpha.sin() / ld).atan().clamp(-r.max_steering_rad, r.max_steering_rad),
                ],
                Drive::Differential => r.along_curvature(self.speed, 2.0 * alpha.sin() / ld),
            }
        }
    }
}
