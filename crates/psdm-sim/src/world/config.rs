//! Robot, sensor, behaviour and trial parameters with their documented defaults.
//! Each struct is also an optional table of the arena TOML ([robot], [sensors],
//! [behaviours], [trial]); a missing field takes the default written here.

use serde::{Deserialize, Serialize};

/// How the robot moves, and what its two motor values mean.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Drive {
    /// The seed's car: rear drive motor and front steering servo, bicycle
    /// kinematics; the motor is (speed m/s, steering rad), the pose the midpoint
    /// of the rear axle.
    #[default]
    Ackermann,
    /// Two driven wheels on one axle: the motor is (v m/s, omega rad/s), the pose
    /// the midpoint of the axle.
    Differential,
}

impl Drive {
    /// The drive's name, as the arena file and the logs write it.
    pub fn name(self) -> &'static str {
        match self {
            Drive::Ackermann => "ackermann",
            Drive::Differential => "differential",
        }
    }

    /// A drive by name: "ackermann" or "differential".
    pub fn parse(name: &str) -> crate::Result<Drive> {
        match name {
            "ackermann" => Ok(Drive::Ackermann),
            "differential" => Ok(Drive::Differential),
            _ => Err(crate::SimError::argument("drive", format!("{name:?}: expected 'ackermann' or 'differential'"))),
        }
    }
}

/// A 2-D laser scanner at the body centre: `beams` rays over `fov_deg`
/// (counter-clockwise from the heading; a full circle starts at the heading,
/// a narrower field is centred on it), each reading the distance to the nearest
/// wall or obstacle. A ray with no return within `max_range_m` reads
/// `max_range_m`; readings are clamped to [min, max] after the noise. The
/// perception holds `bins` values: the minimum over each run of
/// `beams / bins` consecutive beams.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RangeConfig {
    pub beams: usize,
    pub fov_deg: f64,
    pub min_range_m: f64,
    pub max_range_m: f64,
    /// Range noise: plus N(0, s) metres.
    pub noise_m: f64,
    pub bins: usize,
}

impl RangeConfig {
    /// Whether the beams span a full circle (the first one at the heading).
    pub fn full_circle(&self) -> bool {
        (self.fov_deg - 360.0).abs() < 1e-9
    }
}

impl Default for RangeConfig {
    fn default() -> Self {
        RangeConfig { beams: 360, fov_deg: 360.0, min_range_m: 0.12, max_range_m: 3.5, noise_m: 0.01, bins: 24 }
    }
}

/// One sensor of the body, in the order its values enter the perception. The
/// seed's kinds take their mounts and noise from the `[sensors]` table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum SensorSpec {
    /// The horizontal photoreceptor ring (`photo_*` of `[sensors]`).
    Photo,
    /// The tilted floor receptors (`tilted_*`).
    Tilted,
    /// The infrared receivers (`ir_*`).
    Ir,
    /// The bump switches (`bump_*`): they drive collision recovery and add
    /// nothing to the perception.
    Bumps,
    /// A range-finder ring.
    Range(RangeConfig),
}

impl SensorSpec {
    /// The kind's name, as the arena file's `kind` and the perception layout's
    /// groups spell it.
    pub fn kind(&self) -> &'static str {
        match self {
            SensorSpec::Photo => "photo",
            SensorSpec::Tilted => "tilted",
            SensorSpec::Ir => "ir",
            SensorSpec::Bumps => "bumps",
            SensorSpec::Range(_) => "range",
        }
    }
}

/// The seed's sensors, in the seed's order.
pub fn seed_sensors() -> Vec<SensorSpec> {
    vec![SensorSpec::Bumps, SensorSpec::Photo, SensorSpec::Tilted, SensorSpec::Ir]
}

/// The robot: its drive, limits, outline and sensors. The default is the
/// seed's car: rear drive motor, front steering servo, bicycle kinematics, the
/// pose the midpoint of the rear axle; the body is a rectangle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotConfig {
    pub drive: Drive,
    /// The sensors, in perception order (the seed's: bumps, photo, tilted, ir).
    pub sensors: Vec<SensorSpec>,
    /// The largest |omega| of a differential drive (unused by ackermann).
    pub max_turn_rate_rad_per_s: f64,
    pub wheelbase_m: f64,
    pub length_m: f64,
    pub width_m: f64,
    /// Distance from the rear axle forward to the centre of the body.
    pub body_offset_m: f64,
    pub max_speed_m_per_s: f64,
    pub max_steering_rad: f64,
    pub dt_secs: f64,
    /// Actuator noise: speed multiplied by (1 + N(0, s)), steering (or omega)
    /// plus N(0, s) rad (rad/s).
    pub speed_noise: f64,
    pub steering_noise_rad: f64,
}

impl Default for RobotConfig {
    fn default() -> Self {
        RobotConfig {
            drive: Drive::Ackermann,
            sensors: seed_sensors(),
            max_turn_rate_rad_per_s: 2.0,
            wheelbase_m: 0.2,
            length_m: 0.3,
            width_m: 0.2,
            body_offset_m: 0.1,
            max_speed_m_per_s: 0.4,
            max_steering_rad: 0.6,
            dt_secs: 0.25,
            speed_noise: 0.03,
            steering_noise_rad: 0.02,
        }
    }
}

/// The 21 sensors. Angles are in degrees in this table (file format), counter-clockwise
/// from the robot's heading; positions are relative to the body centre.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorConfig {
    /// Bump switches: angles around the body outline (5).
    pub bump_angles_deg: Vec<f64>,
    /// A switch closes when an obstacle is within this distance of the body there.
    pub bump_reach_m: f64,
    /// Horizontal photoreceptors: facing directions (6), mounted on a circle of this radius.
    pub photo_angles_deg: Vec<f64>,
    pub photo_mount_radius_m: f64,
    /// Tilted photoreceptors: directions (6) and distance ahead of the body centre of
    /// the floor spot each one sees.
    pub tilted_angles_deg: Vec<f64>,
    pub tilted_reach_m: f64,
    /// What a tilted receptor reads where an obstacle or a wall stands (obstacles are white).
    pub obstacle_value: f64,
    /// Infrared receivers: facing directions (4) and half the field of view.
    pub ir_angles_deg: Vec<f64>,
    pub ir_half_fov_deg: f64,
    /// Noise: photo and IR multiplied by (1 + N(0, s)); tilted plus N(0, s).
    pub photo_noise: f64,
    pub tilted_noise: f64,
    pub ir_noise: f64,
    /// Compression of light and IR for the perception vector:
    /// x = log10(1 + I / reference_intensity), I in m^-2.
    pub reference_intensity: f64,
}

impl Default for SensorConfig {
    fn default() -> Self {
        SensorConfig {
            bump_angles_deg: vec![0.0, 40.0, -40.0, 150.0, -150.0],
            bump_reach_m: 0.01,
            photo_angles_deg: vec![0.0, 60.0, 120.0, 180.0, -120.0, -60.0],
            photo_mount_radius_m: 0.1,
            tilted_angles_deg: vec![-55.0, -30.0, -10.0, 10.0, 30.0, 55.0],
            tilted_reach_m: 0.45,
            obstacle_value: 1.0,
            ir_angles_deg: vec![0.0, 90.0, 180.0, -90.0],
            ir_half_fov_deg: 25.0,
            photo_noise: 0.02,
            tilted_noise: 0.01,
            ir_noise: 0.02,
            reference_intensity: 0.01,
        }
    }
}

/// The layered behaviours of the seed's figure 3(d).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BehaviourConfig {
    /// The teacher's cruising speed.
    pub cruise_speed_m_per_s: f64,
    /// Obstacle avoidance: speed while steering away.
    pub avoid_speed_m_per_s: f64,
    /// A tilted reading at or above this means "obstacle" to the avoidance layer.
    pub obstacle_threshold: f64,
    /// A range-finder bin within 60 degrees of the heading reading less than
    /// this (m, from the body centre) means "obstacle" to the avoidance layer.
    pub obstacle_range_m: f64,
    /// Collision recovery: steps of backing off (or driving forward after a rear bump).
    pub recovery_steps: usize,
    pub recovery_speed_m_per_s: f64,
    /// Pure pursuit lookahead of the teacher.
    pub lookahead_m: f64,
    /// While recording with noise: a slowly varying steering disturbance (an
    /// Ornstein-Uhlenbeck process of this standard deviation and correlation time)
    /// is added to what the robot executes, so that the log holds the teacher's
    /// corrections back onto the route, as a human operator's would.
    pub teacher_wander_rad: f64,
    pub teacher_wander_secs: f64,
    /// A recording ends within this fraction of the goal radius of the goal's
    /// centre: the operator drives into the goal, not to its edge, so that a robot
    /// that follows the demonstrations a little off still enters it (1: stop at
    /// the edge). A pass that only grazes the goal comes round again.
    pub teacher_goal_fraction: f64,
}

impl Default for BehaviourConfig {
    fn default() -> Self {
        BehaviourConfig {
            cruise_speed_m_per_s: 0.3,
            avoid_speed_m_per_s: 0.15,
            obstacle_threshold: 0.95,
            obstacle_range_m: 0.3,
            recovery_steps: 8,
            recovery_speed_m_per_s: 0.2,
            lookahead_m: 0.5,
            teacher_wander_rad: 0.3,
            teacher_wander_secs: 2.0,
            teacher_goal_fraction: 0.5,
        }
    }
}

/// When a trial ends.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrialConfig {
    pub max_steps: usize,
    /// Radius of a route's goal region around its last waypoint.
    pub goal_radius_m: f64,
    /// More collisions (bumps that start a recovery) than this end the trial.
    pub max_collisions: usize,
    /// Stuck: every pose of the last `stuck_window` steps lies within
    /// `stuck_distance_m` of the robot's position.
    pub stuck_window: usize,
    pub stuck_distance_m: f64,
}

impl Default for TrialConfig {
    fn default() -> Self {
        TrialConfig {
            max_steps: 1200,
            goal_radius_m: 0.4,
            max_collisions: 20,
            stuck_window: 60,
            stuck_distance_m: 0.15,
        }
    }
}
