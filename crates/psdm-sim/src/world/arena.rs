//! Arenas: the TOML format (docs/arena-format.md), its validation, and the world it builds.

use serde::Deserialize;

use crate::error::{Result, SimError};
use crate::world::body::Body;
use crate::world::config::{BehaviourConfig, RobotConfig, SensorConfig, SensorSpec, TrialConfig};
use crate::world::geometry::{World, is_convex};

/// Exactly N numbers: serde's fixed-size arrays would take a longer TOML array and
/// drop the rest (`size = [10, 10, 3]`).
#[derive(Clone, Copy, Debug)]
struct Fixed<const N: usize>([f64; N]);

impl<'de, const N: usize> Deserialize<'de> for Fixed<N> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let v = Vec::<f64>::deserialize(d)?;
        <[f64; N]>::try_from(v.as_slice())
            .map(Fixed)
            .map_err(|_| serde::de::Error::custom(format!("expected {N} numbers, got {}", v.len())))
    }
}

fn exact<'de, D: serde::Deserializer<'de>, const N: usize>(d: D) -> std::result::Result<[f64; N], D::Error> {
    Ok(Fixed::<N>::deserialize(d)?.0)
}

fn exact_opt<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Option<[f64; 2]>, D::Error> {
    Ok(Option::<Fixed<2>>::deserialize(d)?.map(|f| f.0))
}

fn exact_vec<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Vec<[f64; 2]>, D::Error> {
    Ok(Vec::<Fixed<2>>::deserialize(d)?.into_iter().map(|f| f.0).collect())
}

fn exact_opt_vec<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Option<Vec<[f64; 2]>>, D::Error> {
    Ok(Option::<Vec<Fixed<2>>>::deserialize(d)?.map(|v| v.into_iter().map(|f| f.0).collect()))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ArenaFile {
    name: String,
    arena: SizeFile,
    #[serde(default)]
    floor: FloorFile,
    light: Option<SourceFile>,
    #[serde(default)]
    beacons: Vec<SourceFile>,
    #[serde(default)]
    obstacles: Vec<ObstacleFile>,
    #[serde(default)]
    routes: Vec<RouteFile>,
    home: Option<HomeFile>,
    #[serde(default)]
    robot: RobotConfig,
    #[serde(default)]
    sensors: SensorConfig,
    #[serde(default)]
    behaviours: BehaviourConfig,
    #[serde(default)]
    trial: TrialConfig,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SizeFile {
    #[serde(deserialize_with = "exact")]
    size: [f64; 2],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FloorFile {
    #[serde(default = "half")]
    grey: f64,
    #[serde(default)]
    patches: Vec<PatchFile>,
}

impl Default for FloorFile {
    fn default() -> Self {
        FloorFile { grey: 0.5, patches: Vec::new() }
    }
}

fn half() -> f64 {
    0.5
}
fn one() -> f64 {
    1.0
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PatchFile {
    #[serde(deserialize_with = "exact")]
    rect: [f64; 4],
    grey: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SourceFile {
    #[serde(deserialize_with = "exact")]
    position: [f64; 2],
    #[serde(default = "one")]
    intensity: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObstacleFile {
    #[serde(default, deserialize_with = "exact_opt")]
    center: Option<[f64; 2]>,
    side: Option<f64>,
    #[serde(default)]
    angle_deg: f64,
    #[serde(default, deserialize_with = "exact_opt_vec")]
    polygon: Option<Vec<[f64; 2]>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RouteFile {
    name: String,
    #[serde(deserialize_with = "exact_vec")]
    waypoints: Vec<[f64; 2]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct HomeFile {
    #[serde(deserialize_with = "exact")]
    position: [f64; 2],
    #[serde(default = "default_home_radius")]
    radius: f64,
}

fn default_home_radius() -> f64 {
    0.4
}

/// A floor patch: the rectangle [x_min, y_min] - [x_max, y_max] and its grey level.
#[derive(Clone, Debug, PartialEq)]
pub struct Patch {
    pub rect: [f64; 4],
    pub grey: f64,
}

/// A point source of light or modulated infrared.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Source {
    pub position: [f64; 2],
    pub intensity: f64,
}

/// A named waypoint polyline; its goal is the last waypoint.
#[derive(Clone, Debug, PartialEq)]
pub struct Route {
    pub name: String,
    pub waypoints: Vec<[f64; 2]>,
}

impl Route {
    pub fn goal(&self) -> [f64; 2] {
        self.waypoints[self.waypoints.len() - 1]
    }
    pub fn length(&self) -> f64 {
        self.waypoints.windows(2).map(|w| dist(w[0], w[1])).sum()
    }
}

/// A disc: a goal or the home.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Region {
    pub center: [f64; 2],
    pub radius: f64,
}

impl Region {
    pub fn contains(&self, p: [f64; 2]) -> bool {
        dist(p, self.center) <= self.radius
    }

    /// The name a goal given as a region goes by in results: "(x, y)".
    pub fn label(&self) -> String {
        format!("({}, {})", self.center[0], self.center[1])
    }
}

pub fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

/// The goal a trial seeks when none is named: the arena's [home].
pub const DEFAULT_GOAL: &str = "home";

/// A validated arena with its parry world; immutable and shared between trials.
pub struct Arena {
    pub name: String,
    pub width: f64,
    pub height: f64,
    pub floor_grey: f64,
    pub patches: Vec<Patch>,
    /// None: a robot without photoreceptors needs no light.
    pub light: Option<Source>,
    pub beacons: Vec<Source>,
    /// Every obstacle as a convex polygon (a square's four corners).
    pub obstacles: Vec<Vec<[f64; 2]>>,
    pub routes: Vec<Route>,
    pub home: Option<Region>,
    pub robot: RobotConfig,
    pub sensors: SensorConfig,
    pub behaviours: BehaviourConfig,
    pub trial: TrialConfig,
    pub world: World,
    /// The robot's body: outline, sensor mounts, bump sectors.
    pub body: Body,
}

impl std::fmt::Debug for Arena {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Arena({:?}, {} x {} m)", self.name, self.width, self.height)
    }
}

/// A parser message in plain words: serde names Rust types ("expected usize").
fn plain(message: &str) -> String {
    let mut m = message.to_string();
    for (rust, words) in [
        ("expected usize", "expected an integer >= 0"),
        ("expected u64", "expected an integer >= 0"),
        ("expected u32", "expected an integer >= 0"),
        ("expected i64", "expected an integer"),
        ("expected f64", "expected a number"),
        ("expected f32", "expected a number"),
    ] {
        m = m.replace(rust, words);
    }
    m
}

fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

/// The largest arena file psdm reads (64 MiB: an arena of thousands of obstacles is kilobytes).
pub const MAX_ARENA_BYTES: u64 = 64 << 20;

impl Arena {
    pub fn load(path: &std::path::Path) -> Result<Arena> {
        let text = psdm_core::file::read_text_bounded(path, MAX_ARENA_BYTES)
            .map_err(|e| SimError::Io { path: path.display().to_string(), source: e })?;
        Arena::from_toml(&text, &path.display().to_string())
    }

    /// Parses and validates an arena; `origin` names it in errors.
    pub fn from_toml(text: &str, origin: &str) -> Result<Arena> {
        let file: ArenaFile = toml::from_str(text).map_err(|e| {
            let at = e.span().map(|s| format!("line {}", line_of(text, s.start))).unwrap_or_else(|| "file".into());
            SimError::arena(origin, at, plain(e.message().trim()))
        })?;
        Arena::build(file, origin)
    }

    fn build(f: ArenaFile, origin: &str) -> Result<Arena> {
        let err = |field: String, msg: String| SimError::arena(origin, field, msg);
        let [w, h] = f.arena.size;
        if !(w > 0.0 && h > 0.0 && w.is_finite() && h.is_finite()) {
            return Err(err("arena.size".into(), format!("{:?} must be two positive widths in metres", f.arena.size)));
        }
        check_grey(f.floor.grey, "grey").map_err(|m| err("floor.grey".into(), m))?;
        for (i, p) in f.floor.patches.iter().enumerate() {
            let field = format!("floor.patches[{i}]");
            check_grey(p.grey, "grey").map_err(|m| err(field.clone(), m))?;
            let [x0, y0, x1, y1] = p.rect;
            if !(x1 > x0 && y1 > y0) || p.rect.iter().any(|v| !v.is_finite()) {
                return Err(err(
                    field,
                    format!(
                        "rect {:?} must be [x_min, y_min, x_max, y_max] with x_max > x_min and y_max > y_min",
                        p.rect
                    ),
                ));
            }
        }
        let mut obstacles = Vec::new();
        for (i, o) in f.obstacles.iter().enumerate() {
            let field = format!("obstacles[{i}]");
            let poly = match (&o.center, o.side, &o.polygon) {
                (Some(c), Some(s), None) => {
                    if !(s > 0.0 && s.is_finite()) {
                        return Err(err(field, format!("side = {s}: must be > 0")));
                    }
                    if !c.iter().all(|v| v.is_finite()) {
                        return Err(err(field, format!("center = {c:?}: must be finite")));
                    }
                    if !o.angle_deg.is_finite() {
                        return Err(err(field, format!("angle_deg = {}: must be finite", o.angle_deg)));
                    }
                    square(*c, s, o.angle_deg.to_radians())
                }
                (None, None, Some(p)) => {
                    if let Some(k) = p.iter().position(|v| !v.iter().all(|x| x.is_finite())) {
                        return Err(err(field, format!("polygon vertex {k} {:?} must be finite", p[k])));
                    }
                    if p.len() < 3 || !is_convex(p) {
                        return Err(err(
                            field,
                            format!("polygon {p:?} must have at least 3 vertices and be simple and convex"),
                        ));
                    }
                    p.clone()
                }
                _ => {
                    return Err(err(field, "give either `center` and `side` (a square) or `polygon`".into()));
                }
            };
            obstacles.push(poly);
        }
        let world = World::new(w, h, &obstacles);
        let inside_obstacle = |p: [f64; 2]| (0..obstacles.len()).find(|&j| point_in_convex(&obstacles[j], p));
        // A source may stand on or beyond the low walls (they cast no shadow), but
        // a NaN or infinite one would make every receptor read 0 without a word.
        let finite = |field: String, p: [f64; 2]| {
            if p.iter().all(|v| v.is_finite()) { Ok(()) } else { Err(err(field, format!("{p:?} must be finite"))) }
        };
        if let Some(light) = &f.light {
            finite("light.position".into(), light.position)?;
            if let Some(j) = inside_obstacle(light.position) {
                return Err(err("light.position".into(), format!("{:?} lies inside obstacle {j}", light.position)));
            }
            check_intensity(light.intensity).map_err(|m| err("light.intensity".into(), m))?;
        } else if f.robot.sensors.contains(&SensorSpec::Photo) {
            return Err(err(
                "light".into(),
                "missing: the robot's photoreceptors need a light (or leave \"photo\" out of robot.sensors)".into(),
            ));
        }
        for (i, b) in f.beacons.iter().enumerate() {
            finite(format!("beacons[{i}].position"), b.position)?;
        }
        for (i, b) in f.beacons.iter().enumerate() {
            if let Some(j) = inside_obstacle(b.position) {
                return Err(err(
                    format!("beacons[{i}].position"),
                    format!("{:?} lies inside obstacle {j}", b.position),
                ));
            }
            check_intensity(b.intensity).map_err(|m| err(format!("beacons[{i}].intensity"), m))?;
        }
        let mut names = std::collections::HashSet::new();
        for (i, r) in f.routes.iter().enumerate() {
            let field = format!("routes[{i}] '{}'", r.name);
            if r.name.is_empty() || !names.insert(r.name.clone()) {
                return Err(err(field, "route names must be non-empty and unique".into()));
            }
            if r.waypoints.len() < 2 {
                return Err(err(field, format!("has {} waypoint(s); a route needs at least 2", r.waypoints.len())));
            }
            for (k, p) in r.waypoints.iter().enumerate() {
                if !world.inside_walls(p[0], p[1]) {
                    return Err(err(field, format!("waypoint {k} {p:?} lies outside the walls (0..{w}, 0..{h})")));
                }
                if let Some(j) = inside_obstacle(*p) {
                    return Err(err(field, format!("waypoint {k} {p:?} lies inside obstacle {j}")));
                }
            }
        }
        let home = match f.home {
            None => None,
            Some(hf) => {
                if !(hf.radius > 0.0 && hf.radius.is_finite()) {
                    return Err(err("home.radius".into(), format!("{}: must be > 0", hf.radius)));
                }
                if !world.inside_walls(hf.position[0], hf.position[1]) {
                    return Err(err("home.position".into(), format!("{:?} lies outside the walls", hf.position)));
                }
                if let Some(j) = inside_obstacle(hf.position) {
                    return Err(err("home.position".into(), format!("{:?} lies inside obstacle {j}", hf.position)));
                }
                Some(Region { center: hf.position, radius: hf.radius })
            }
        };
        let body = Body::new(&f.robot, &f.sensors).map_err(|(field, m)| err(field, m))?;
        check_robot(&f.robot).map_err(|(field, m)| err(format!("robot.{field}"), m))?;
        check_behaviours(&f.behaviours).map_err(|(field, m)| err(format!("behaviours.{field}"), m))?;
        check_trial(&f.trial).map_err(|(field, m)| err(format!("trial.{field}"), m))?;
        Ok(Arena {
            name: f.name,
            width: w,
            height: h,
            floor_grey: f.floor.grey,
            patches: f.floor.patches.into_iter().map(|p| Patch { rect: p.rect, grey: p.grey }).collect(),
            light: f.light.map(|l| Source { position: l.position, intensity: l.intensity }),
            beacons: f.beacons.into_iter().map(|b| Source { position: b.position, intensity: b.intensity }).collect(),
            obstacles,
            routes: f.routes.into_iter().map(|r| Route { name: r.name, waypoints: r.waypoints }).collect(),
            home,
            robot: f.robot,
            sensors: f.sensors,
            behaviours: f.behaviours,
            trial: f.trial,
            world,
            body,
        })
    }

    /// The floor's grey level at a point: the last patch containing it, else the base grey.
    pub fn floor_at(&self, x: f64, y: f64) -> f64 {
        self.patches
            .iter()
            .rev()
            .find(|p| x >= p.rect[0] && x <= p.rect[2] && y >= p.rect[1] && y <= p.rect[3])
            .map_or(self.floor_grey, |p| p.grey)
    }

    pub fn route(&self, name: &str) -> Result<&Route> {
        self.routes.iter().find(|r| r.name == name).ok_or_else(|| {
            let known: Vec<&str> = self.routes.iter().map(|r| r.name.as_str()).collect();
            SimError::argument("route", format!("'{name}' is not a route of arena '{}' (routes: {known:?})", self.name))
        })
    }

    /// The goal region of a route: a disc of the trial's goal radius around its last waypoint.
    pub fn route_goal(&self, route: &Route) -> Region {
        Region { center: route.goal(), radius: self.trial.goal_radius_m }
    }

    /// A goal by name: "home" (the arena's [home]) or a route's name (its goal).
    pub fn goal_region(&self, name: &str) -> Result<Region> {
        if name == DEFAULT_GOAL {
            return self
                .home
                .ok_or_else(|| SimError::argument("goal", format!("'home': arena '{}' has no [home]", self.name)));
        }
        Ok(self.route_goal(self.route(name)?))
    }

    /// A trial's goal by name, and its region; None: home, the default goal (an
    /// error naming the arena if it has no [home]).
    pub fn named_goal(&self, given: Option<&str>) -> Result<(String, Region)> {
        let name = given.unwrap_or(DEFAULT_GOAL);
        let region = self.goal_region(name).map_err(|e| match (given, self.home) {
            (None, None) => SimError::argument(
                "goal",
                format!("not given, and arena '{}' has no [home]; pass a route name or (x, y, radius)", self.name),
            ),
            _ => e,
        })?;
        Ok((name.to_string(), region))
    }

    /// The goals that end a trial toward `goal` as a wrong goal: every other
    /// route's when `goal` is a route (the aliasing suite's rule, and `psdm
    /// navigate`'s), none toward home (every route ends there).
    pub fn rival_goals(&self, goal: &str) -> Result<Vec<String>> {
        if goal == DEFAULT_GOAL {
            self.goal_region(goal)?;
            return Ok(Vec::new());
        }
        self.route(goal)?;
        Ok(self.routes.iter().filter(|r| r.name != goal).map(|r| r.name.clone()).collect())
    }
}

fn check_grey(g: f64, name: &str) -> std::result::Result<(), String> {
    if (0.0..=1.0).contains(&g) { Ok(()) } else { Err(format!("{name} = {g}: a grey level must lie in [0, 1]")) }
}

fn check_intensity(i: f64) -> std::result::Result<(), String> {
    if i > 0.0 && i.is_finite() { Ok(()) } else { Err(format!("{i}: must be > 0")) }
}

fn check_robot(r: &RobotConfig) -> std::result::Result<(), (String, String)> {
    let positive = [
        ("wheelbase_m", r.wheelbase_m),
        ("length_m", r.length_m),
        ("width_m", r.width_m),
        ("max_speed_m_per_s", r.max_speed_m_per_s),
        ("max_steering_rad", r.max_steering_rad),
        ("max_turn_rate_rad_per_s", r.max_turn_rate_rad_per_s),
        ("dt_secs", r.dt_secs),
    ];
    for (name, v) in positive {
        if !(v > 0.0 && v.is_finite()) {
            return Err((name.into(), format!("{v}: must be > 0")));
        }
    }
    if r.max_steering_rad >= std::f64::consts::FRAC_PI_2 {
        return Err(("max_steering_rad".into(), format!("{}: must be < pi/2", r.max_steering_rad)));
    }
    if !r.body_offset_m.is_finite() {
        return Err(("body_offset_m".into(), format!("{}: must be finite", r.body_offset_m)));
    }
    for (name, v) in [("speed_noise", r.speed_noise), ("steering_noise_rad", r.steering_noise_rad)] {
        if !(v >= 0.0 && v.is_finite()) {
            return Err((name.into(), format!("{v}: must be >= 0")));
        }
    }
    Ok(())
}

/// Every value in `positive` must be finite and > 0, in `non_negative` finite and >= 0.
fn check_values(positive: &[(&str, f64)], non_negative: &[(&str, f64)]) -> std::result::Result<(), (String, String)> {
    for &(name, v) in positive {
        if !(v > 0.0 && v.is_finite()) {
            return Err((name.into(), format!("{v}: must be > 0")));
        }
    }
    for &(name, v) in non_negative {
        if !(v >= 0.0 && v.is_finite()) {
            return Err((name.into(), format!("{v}: must be >= 0")));
        }
    }
    Ok(())
}

fn check_behaviours(b: &BehaviourConfig) -> std::result::Result<(), (String, String)> {
    let f = b.teacher_goal_fraction;
    if !(f > 0.0 && f <= 1.0) {
        return Err(("teacher_goal_fraction".into(), format!("{f}: must be in (0, 1]")));
    }
    check_values(
        &[
            ("cruise_speed_m_per_s", b.cruise_speed_m_per_s),
            ("avoid_speed_m_per_s", b.avoid_speed_m_per_s),
            ("obstacle_threshold", b.obstacle_threshold),
            ("obstacle_range_m", b.obstacle_range_m),
            ("recovery_speed_m_per_s", b.recovery_speed_m_per_s),
            ("lookahead_m", b.lookahead_m),
            ("teacher_wander_secs", b.teacher_wander_secs),
        ],
        &[("teacher_wander_rad", b.teacher_wander_rad)],
    )
}

fn check_trial(t: &TrialConfig) -> std::result::Result<(), (String, String)> {
    for (name, v) in [("max_steps", t.max_steps), ("stuck_window", t.stuck_window)] {
        if v == 0 {
            return Err((name.into(), "0: must be >= 1".into()));
        }
    }
    check_values(&[("goal_radius_m", t.goal_radius_m)], &[("stuck_distance_m", t.stuck_distance_m)])
}

/// The corners of a square of side `side` centred at `c`, rotated by `angle`.
fn square(c: [f64; 2], side: f64, angle: f64) -> Vec<[f64; 2]> {
    let (s, co) = angle.sin_cos();
    let hs = side / 2.0;
    [(-hs, -hs), (hs, -hs), (hs, hs), (-hs, hs)]
        .iter()
        .map(|&(x, y)| [c[0] + co * x - s * y, c[1] + s * x + co * y])
        .collect()
}

/// Whether a point lies inside (or on) a convex polygon of either orientation.
pub fn point_in_convex(poly: &[[f64; 2]], p: [f64; 2]) -> bool {
    let n = poly.len();
    let mut sign = 0.0f64;
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        let cross = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
        if cross != 0.0 {
            if sign != 0.0 && cross.signum() != sign {
                return false;
            }
            sign = cross.signum();
        }
    }
    true
}
