//! The robot's body as an arena carries it: how many sensors of each kind, where
//! they are mounted, the body's outline and the piece of it each bump switch
//! covers. Built once from the arena file's `[robot]` and `[sensors]` tables;
//! depends on the configuration only, so the arena, the contact tests and the
//! sensors all read it without reading each other.

use nalgebra::{Point2, Vector2};
use parry2d::shape::{Cuboid, Segment};

use serde::{Deserialize, Serialize};

use crate::world::config::{RangeConfig, RobotConfig, SensorConfig, SensorSpec, seed_sensors};
use crate::world::pose::wrap;

pub const BUMPS: usize = 5;
pub const PHOTOS: usize = 6;
pub const TILTED: usize = 6;
pub const IRS: usize = 4;
/// The seed's perception vector: 6 photo, 6 tilted, 4 IR.
pub const PERCEPTION_DIM: usize = PHOTOS + TILTED + IRS;

/// One group of the perception vector: the sensor kind it comes from, the
/// slice of its values (start, stop) and what a value is.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Group {
    pub name: String,
    pub start: usize,
    pub stop: usize,
    pub unit: String,
}

/// The perception vector's layout, in order. Everything that reads a perception
/// by its parts (the Gymnasium bounds, the replay's bars, the graph navigator's
/// landmarks) takes it from here; model files record it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Layout(pub Vec<Group>);

const PHOTO_UNIT: &str = "log10(1 + I / reference_intensity), I the light's cos(theta)/r^2";
const TILTED_UNIT: &str = "the floor's grey in [0, 1] (obstacle_value on an obstacle)";
const IR_UNIT: &str = "log10(1 + I / reference_intensity), I the beacons' cos(theta)/r^2";
const RANGE_UNIT: &str = "m, the least range of the bin's beams (max_range_m: no return)";

impl Layout {
    /// A layout of these groups: at least one, contiguous from 0, each with at
    /// least one value; else what is wrong, naming the group.
    pub fn new(groups: Vec<Group>) -> Result<Layout, String> {
        if groups.is_empty() {
            return Err("no groups".into());
        }
        let mut at = 0;
        for (i, g) in groups.iter().enumerate() {
            if g.start != at || g.stop <= g.start {
                return Err(format!(
                    "[{i}] ({:?}, {}, {}): groups must be contiguous from 0, each with at least one value",
                    g.name, g.start, g.stop
                ));
            }
            at = g.stop;
        }
        Ok(Layout(groups))
    }

    /// The layout of a body with these sensors, in order.
    pub fn of(sensors: &[SensorSpec]) -> Layout {
        let mut groups = Vec::new();
        let mut at = 0;
        for s in sensors {
            let (n, unit) = match s {
                SensorSpec::Photo => (PHOTOS, PHOTO_UNIT),
                SensorSpec::Tilted => (TILTED, TILTED_UNIT),
                SensorSpec::Ir => (IRS, IR_UNIT),
                SensorSpec::Range(r) => (r.bins, RANGE_UNIT),
                SensorSpec::Bumps => continue,
            };
            groups.push(Group { name: s.kind().into(), start: at, stop: at + n, unit: unit.into() });
            at += n;
        }
        Layout(groups)
    }

    /// The seed's layout: photo, tilted, ir.
    pub fn seed() -> Layout {
        Layout::of(&seed_sensors())
    }

    /// The layout a perception of `n` values is taken to have when none is
    /// named: the seed's for 16, else one group "perception".
    pub fn for_dim(n: usize) -> Layout {
        if n == PERCEPTION_DIM {
            return Layout::seed();
        }
        Layout(vec![Group { name: "perception".into(), start: 0, stop: n, unit: "as given".into() }])
    }

    /// How many values a perception holds.
    pub fn dim(&self) -> usize {
        self.0.last().map_or(0, |g| g.stop)
    }

    /// The slice of the group `name`, if the layout has one.
    pub fn slice(&self, name: &str) -> Option<std::ops::Range<usize>> {
        self.0.iter().find(|g| g.name == name).map(|g| g.start..g.stop)
    }

    /// The layout in one line, e.g. "photo[6] tilted[6] ir[4]".
    pub fn describe(&self) -> String {
        let parts: Vec<String> = self.0.iter().map(|g| format!("{}[{}]", g.name, g.stop - g.start)).collect();
        if parts.is_empty() { "no values".into() } else { parts.join(" ") }
    }
}

/// A range finder's beams: each one's direction in the robot frame, with its
/// configuration.
#[derive(Clone, Debug)]
pub struct Scanner {
    pub config: RangeConfig,
    pub dirs: Vec<(f64, f64)>,
    /// The angle of each beam (rad, counter-clockwise from the heading).
    pub angles_rad: Vec<f64>,
    /// The angle at the middle of each bin.
    pub bin_angles_rad: Vec<f64>,
}

impl Scanner {
    pub fn new(r: &RangeConfig) -> Result<Scanner, (String, String)> {
        if r.beams == 0 || r.bins == 0 || r.beams % r.bins != 0 {
            return Err((
                "beams".into(),
                format!("{} beams in {} bins: bins must be > 0 and divide beams", r.beams, r.bins),
            ));
        }
        if !(r.fov_deg > 0.0 && r.fov_deg <= 360.0) {
            return Err(("fov_deg".into(), format!("{}: must lie in (0, 360]", r.fov_deg)));
        }
        if !(r.min_range_m >= 0.0 && r.max_range_m > r.min_range_m && r.max_range_m.is_finite()) {
            return Err((
                "max_range_m".into(),
                format!("[{}, {}]: need 0 <= min_range_m < max_range_m, finite", r.min_range_m, r.max_range_m),
            ));
        }
        if !(r.noise_m >= 0.0 && r.noise_m.is_finite()) {
            return Err(("noise_m".into(), format!("{}: must be >= 0", r.noise_m)));
        }
        let fov = r.fov_deg.to_radians();
        let full = r.full_circle();
        let angles_rad: Vec<f64> = (0..r.beams)
            .map(|i| {
                if full {
                    wrap(fov * i as f64 / r.beams as f64)
                } else if r.beams == 1 {
                    0.0
                } else {
                    -fov / 2.0 + fov * i as f64 / (r.beams - 1) as f64
                }
            })
            .collect();
        let dirs = angles_rad.iter().map(|a| (a.cos(), a.sin())).collect();
        let mut sc = Scanner { config: r.clone(), dirs, angles_rad, bin_angles_rad: Vec::new() };
        sc.bin_angles_rad = (0..r.bins).map(|b| sc.bin_angle(b)).collect();
        Ok(sc)
    }

    /// A range as the perception takes it, from the simulator or a LaserScan
    /// (REP 117): +inf (no return) reads max_range_m and -inf (too near to
    /// measure) min_range_m; then clamped to [min_range_m, max_range_m] and
    /// rounded to f32, as a LaserScan carries it, so that a scan written to a
    /// bag and read back gives the same perception to the bit. NaN stays NaN
    /// (the bag reader refuses it).
    pub fn condition(&self, v: f64) -> f64 {
        let c = &self.config;
        let v = if v == f64::INFINITY {
            c.max_range_m
        } else if v == f64::NEG_INFINITY {
            c.min_range_m
        } else {
            v
        };
        f64::from(v.clamp(c.min_range_m, c.max_range_m) as f32)
    }

    /// The perception of raw scans (rows of `beams` ranges, row-major), each
    /// range conditioned, then binned; an error (of the argument `scans`) names
    /// the first scan of the wrong length or with a NaN range.
    pub fn perceive(&self, scans: &[f64], rows: usize) -> crate::error::Result<Vec<f64>> {
        let n = self.config.beams;
        let bad = |m: String| crate::error::SimError::argument("scans", m);
        if scans.len() != rows * n {
            return Err(bad(format!("{} ranges in {rows} scans; the body's scanner has {n} beams", scans.len())));
        }
        let mut out = Vec::with_capacity(rows * self.config.bins);
        for (i, scan) in scans.chunks_exact(n).enumerate() {
            if let Some(j) = scan.iter().position(|v| v.is_nan()) {
                return Err(bad(format!("scan {i}: range {j} is NaN (an invalid reading, REP 117)")));
            }
            let conditioned: Vec<f64> = scan.iter().map(|&v| self.condition(v)).collect();
            out.extend(self.bin(&conditioned));
        }
        Ok(out)
    }

    /// The beams of bin `b`, in order: runs of `beams / bins` consecutive beams;
    /// on a full circle bin 0 is centred on the heading (beam 0), so the bins
    /// lie symmetric about it.
    pub fn bin_beams(&self, b: usize) -> impl Iterator<Item = usize> + '_ {
        let (n, per) = (self.config.beams, self.config.beams / self.config.bins);
        let shift = if self.config.full_circle() { per / 2 } else { 0 };
        (0..per).map(move |k| (b * per + k + n - shift) % n)
    }

    /// The perception of the beams `ranges`: the least range of each bin.
    pub fn bin<'a>(&'a self, ranges: &'a [f64]) -> impl Iterator<Item = f64> + 'a {
        (0..self.config.bins).map(move |b| self.bin_beams(b).map(|i| ranges[i]).fold(f64::INFINITY, f64::min))
    }

    /// The angle at the middle of bin `b` (rad, from the heading): the circular
    /// mean of its beams' angles.
    fn bin_angle(&self, b: usize) -> f64 {
        let (s, c) =
            self.bin_beams(b).map(|i| self.angles_rad[i]).fold((0.0, 0.0), |(s, c), a| (s + a.sin(), c + a.cos()));
        s.atan2(c)
    }
}

/// Mounting directions as unit vectors in the robot frame, computed once per arena.
#[derive(Clone, Debug)]
pub struct Mounts {
    pub bump: [(f64, f64); BUMPS],
    pub photo: [(f64, f64); PHOTOS],
    pub tilted: [(f64, f64); TILTED],
    pub ir: [(f64, f64); IRS],
    pub bump_angles_rad: [f64; BUMPS],
    pub tilted_angles_rad: [f64; TILTED],
    pub ir_cos_half_fov: f64,
}

fn dirs<const N: usize>(angles_deg: &[f64], field: &str) -> Result<[(f64, f64); N], (String, String)> {
    if angles_deg.len() != N {
        return Err((field.into(), format!("{} angles given; the robot has exactly {N}", angles_deg.len())));
    }
    let mut out = [(0.0, 0.0); N];
    for (i, (o, a)) in out.iter_mut().zip(angles_deg).enumerate() {
        if !a.is_finite() {
            return Err((format!("{field}[{i}]"), format!("{a}: an angle must be a finite number of degrees")));
        }
        let (s, c) = a.to_radians().sin_cos();
        *o = (c, s);
    }
    Ok(out)
}

impl Mounts {
    pub fn new(s: &SensorConfig) -> Result<Mounts, (String, String)> {
        let non_negative = [
            ("bump_reach_m", s.bump_reach_m),
            ("photo_mount_radius_m", s.photo_mount_radius_m),
            ("photo_noise", s.photo_noise),
            ("tilted_noise", s.tilted_noise),
            ("ir_noise", s.ir_noise),
        ];
        for (name, v) in non_negative {
            if !(v >= 0.0 && v.is_finite()) {
                return Err((name.into(), format!("{v}: must be >= 0")));
            }
        }
        for (name, v) in [("tilted_reach_m", s.tilted_reach_m), ("reference_intensity", s.reference_intensity)] {
            if !(v > 0.0 && v.is_finite()) {
                return Err((name.into(), format!("{v}: must be > 0")));
            }
        }
        if !(0.0..=1.0).contains(&s.obstacle_value) {
            return Err(("obstacle_value".into(), format!("{}: a reading must lie in [0, 1]", s.obstacle_value)));
        }
        if !(s.ir_half_fov_deg > 0.0 && s.ir_half_fov_deg <= 90.0) {
            return Err(("ir_half_fov_deg".into(), format!("{}: must lie in (0, 90]", s.ir_half_fov_deg)));
        }
        let mut bump_angles = [0.0; BUMPS];
        let mut tilted_angles = [0.0; TILTED];
        Ok(Mounts {
            bump: dirs(&s.bump_angles_deg, "bump_angles_deg")?,
            photo: dirs(&s.photo_angles_deg, "photo_angles_deg")?,
            tilted: dirs(&s.tilted_angles_deg, "tilted_angles_deg")?,
            ir: dirs(&s.ir_angles_deg, "ir_angles_deg")?,
            bump_angles_rad: {
                bump_angles.iter_mut().zip(&s.bump_angles_deg).for_each(|(o, a)| *o = a.to_radians());
                bump_angles
            },
            tilted_angles_rad: {
                tilted_angles.iter_mut().zip(&s.tilted_angles_deg).for_each(|(o, a)| *o = a.to_radians());
                tilted_angles
            },
            ir_cos_half_fov: s.ir_half_fov_deg.to_radians().cos(),
        })
    }
}

/// The body of one arena's robot: its outline, its sensors in perception order,
/// their mounts and the bump sectors, computed once.
#[derive(Clone, Debug)]
pub struct Body {
    /// The outline as a parry shape, centred on the body centre.
    pub shape: Cuboid,
    pub mounts: Mounts,
    /// The outline piece of each bump switch, body frame (none without switches).
    pub bump_sectors: Vec<Vec<Segment>>,
    pub sensors: Vec<SensorSpec>,
    pub layout: Layout,
    /// The range finder, if the body has one.
    pub scanner: Option<Scanner>,
}

impl Body {
    /// The body of `robot` with the sensors of `sensors`; an invalid value is
    /// (field, reason), the field named as in the arena file (`sensors.x` or
    /// `robot.sensors[i].x`).
    pub fn new(robot: &RobotConfig, sensors: &SensorConfig) -> Result<Body, (String, String)> {
        let mounts = Mounts::new(sensors).map_err(|(f, m)| (format!("sensors.{f}"), m))?;
        let mut scanner = None;
        let mut seen: Vec<&str> = Vec::new();
        for (i, s) in robot.sensors.iter().enumerate() {
            if let SensorSpec::Range(r) = s {
                scanner = Some(Scanner::new(r).map_err(|(f, m)| (format!("robot.sensors[{i}].{f}"), m))?);
            }
            let kind = s.kind();
            if seen.contains(&kind) {
                return Err((
                    format!("robot.sensors[{i}]"),
                    format!("a second {kind:?} sensor; a body has one of each kind"),
                ));
            }
            seen.push(kind);
        }
        let layout = Layout::of(&robot.sensors);
        if layout.dim() == 0 {
            return Err(("robot.sensors".into(), "no sensor gives the perception a value".into()));
        }
        let bump_sectors =
            if seen.contains(&"bumps") { bump_sectors(robot, &mounts.bump_angles_rad) } else { Vec::new() };
        let shape = Cuboid::new(Vector2::new((robot.length_m / 2.0) as f32, (robot.width_m / 2.0) as f32));
        Ok(Body { shape, mounts, bump_sectors, sensors: robot.sensors.clone(), layout, scanner })
    }

    /// Whether the body has bump switches (else collision recovery reads contacts).
    pub fn has_bumps(&self) -> bool {
        !self.bump_sectors.is_empty()
    }

    /// Whether the body has the sensor kind `name` (as the layout names it).
    pub fn has(&self, name: &str) -> bool {
        self.layout.slice(name).is_some()
    }
}

/// The piece of the body outline each bump switch covers: the outline is split at the
/// angles halfway between neighbouring switches, so every point of it belongs to the
/// switch mounted nearest (by angle). Segments in the body frame, centred.
pub fn bump_sectors(r: &RobotConfig, bump_angles: &[f64]) -> Vec<Vec<Segment>> {
    let (hx, hy) = (r.length_m / 2.0, r.width_m / 2.0);
    let boundary = |a: f64| {
        let t = (hx / a.cos().abs().max(1e-12)).min(hy / a.sin().abs().max(1e-12));
        Point2::new((t * a.cos()) as f32, (t * a.sin()) as f32)
    };
    let corners = [hy.atan2(hx), hy.atan2(-hx), (-hy).atan2(-hx), (-hy).atan2(hx)];
    let n = bump_angles.len();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| wrap(bump_angles[a]).total_cmp(&wrap(bump_angles[b])));
    let mut sectors = vec![Vec::new(); n];
    for (k, &j) in order.iter().enumerate() {
        let a = wrap(bump_angles[j]);
        let prev = wrap(bump_angles[order[(k + n - 1) % n]]);
        let next = wrap(bump_angles[order[(k + 1) % n]]);
        let gap_lo = if n == 1 { std::f64::consts::PI } else { wrap(a - prev).rem_euclid(std::f64::consts::TAU) / 2.0 };
        let gap_hi = if n == 1 { std::f64::consts::PI } else { wrap(next - a).rem_euclid(std::f64::consts::TAU) / 2.0 };
        let (lo, hi) = (a - gap_lo, a + gap_hi);
        let mut cuts: Vec<f64> = corners
            .iter()
            .flat_map(|&c| [c - std::f64::consts::TAU, c, c + std::f64::consts::TAU])
            .filter(|&c| c > lo && c < hi)
            .collect();
        cuts.sort_by(f64::total_cmp);
        let mut pts = vec![boundary(lo)];
        pts.extend(cuts.iter().map(|&c| boundary(c)));
        pts.push(boundary(hi));
        sectors[j] = pts.windows(2).map(|w| Segment::new(w[0], w[1])).collect();
    }
    sectors
}
