//! Where the light and the infrared beacons are, as the demonstrations show them:
//! the graph navigator's map of landmarks, fitted on the demonstrations'
//! readings and odometry with the sensors' own law (intensity cos(theta)/r^2,
//! the receptors' facings and the IR field of view), so that it can weigh a pose
//! anywhere, not only along the routes (docs/memories.md, "The graph navigator").
//!
//! - The light: the position and intensity that best explain the photoreceptor
//!   readings (least squares in the perception's units; a grid over the box of
//!   the demonstrations widened by 5 m, refined twice; each grid's points ranked
//!   on every 8th pose, the best 48 of them weighed on every pose).
//! - The beacons, one at a time: the position and intensity that best explain
//!   what the IR receivers read beyond the beacons found so far, kept while each
//!   explains at least 5% of what remains (at most MAX_BEACONS).
//!
//! The fit faces each reading as the robot's recorded heading says (its
//! receptors face it, not the direction of travel). Occlusion by obstacles is not
//! modelled (the navigator has no map of them): the fits leave out the readings
//! of 0 (a source occluded or behind) and the sigmas the largest residuals.

use rayon::prelude::*;

use crate::world::body::{IRS, Layout, Mounts, PHOTOS};
use crate::world::config::{RobotConfig, SensorConfig};
use crate::world::sensors::lambert;

const MAX_BEACONS: usize = 8;
const WIDEN_M: f64 = 5.0;
const GRID_M: f64 = 0.5;
/// Candidate sources a search weighs at once ([`drops`]).
const LANES: usize = 4;

/// The sensors' geometry the landmarks are fitted and predicted with: the seed's
/// photoreceptors and IR receivers (the default sensors and robot, as every arena
/// without its own `[sensors]` and `[robot]` tables has), and where their values
/// sit in the perception.
#[derive(Clone, Debug)]
pub struct SensorModel {
    mounts: Mounts,
    mount_radius_m: f64,
    body_offset_m: f64,
    reference_intensity: f64,
    /// CONE_MARGIN times the square of the IR field of view's half-angle cosine.
    ir_cone2: f64,
    /// Where the photoreceptors' and the IR receivers' values start in a perception.
    photo_at: usize,
    ir_at: usize,
}

impl SensorModel {
    /// The seed's receptors where `layout` holds them; None for a perception
    /// without both the photoreceptor ring and the IR receivers (no landmarks).
    pub fn seed(layout: &Layout) -> Option<SensorModel> {
        let (photo, ir) = (layout.slice("photo")?, layout.slice("ir")?);
        let s = SensorConfig::default();
        let mounts = Mounts::new(&s).expect("the default sensors are valid");
        let ir_cone2 = CONE_MARGIN * mounts.ir_cos_half_fov * mounts.ir_cos_half_fov;
        Some(SensorModel {
            ir_cone2,
            mounts,
            mount_radius_m: s.photo_mount_radius_m,
            body_offset_m: RobotConfig::default().body_offset_m,
            reference_intensity: s.reference_intensity,
            photo_at: photo.start,
            ir_at: ir.start,
        })
    }

    /// The photoreceptors' and the IR receivers' values of a perception.
    pub fn split(&self, raw: &[f64]) -> ([f64; PHOTOS], [f64; IRS]) {
        (std::array::from_fn(|j| raw[self.photo_at + j]), std::array::from_fn(|j| raw[self.ir_at + j]))
    }

    /// The reading (perception units) of a raw intensity `i`: compress(0) =
    /// log10(1 + 0) = 0, so a receptor that sees nothing costs no logarithm.
    pub fn reading(&self, i: f64) -> f64 {
        if i == 0.0 { 0.0 } else { self.compress(i) }
    }

    fn compress(&self, i: f64) -> f64 {
        (1.0 + i / self.reference_intensity).log10()
    }

    /// The photoreceptors' facings in the robot's frame (unit vectors).
    pub fn photo_facings(&self) -> &[(f64, f64); PHOTOS] {
        &self.mounts.photo
    }

    pub fn expand(&self, x: f64) -> f64 {
        self.reference_intensity * (10f64.powf(x) - 1.0)
    }

    /// Where each receptor of `dirs` sits and faces at `pose` (x, y, heading).
    fn receptors<const N: usize>(&self, pose: [f64; 3], dirs: &[(f64, f64); N]) -> [([f64; 2], (f64, f64)); N] {
        self.receptors_turned(pose, pose[2].sin_cos(), dirs)
    }

    /// [`Self::receptors`] given the heading's (sine, cosine).
    fn receptors_turned<const N: usize>(
        &self,
        pose: [f64; 3],
        (s, c): (f64, f64),
        dirs: &[(f64, f64); N],
    ) -> [([f64; 2], (f64, f64)); N] {
        let centre = [pose[0] + self.body_offset_m * c, pose[1] + self.body_offset_m * s];
        std::array::from_fn(|i| {
            let d = dirs[i];
            let w = (c * d.0 - s * d.1, s * d.0 + c * d.1);
            ([centre[0] + self.mount_radius_m * w.0, centre[1] + self.mount_radius_m * w.1], w)
        })
    }

    /// cos/r^2 of a unit source at `source` for every photoreceptor of `rx` (where
    /// they sit and face at one pose: `receptors`, computed once per pose).
    fn photo_gain(&self, rx: &[Receptor; PHOTOS], source: [f64; 2]) -> [f64; PHOTOS] {
        rx.map(|(p, d)| self.photo_term(p, d, source, 1.0))
    }

    /// What a photoreceptor at `at` facing `dir` reads of a light of `intensity`
    /// at `source`: [`lambert`]'s cos/r^2, with no square root or division for a
    /// light behind it.
    fn photo_term(&self, at: [f64; 2], dir: (f64, f64), source: [f64; 2], intensity: f64) -> f64 {
        if faces(at, dir, source) { lambert(at, dir, source, intensity).1 } else { 0.0 }
    }

    /// cos/r^2 of a unit source for every IR receiver of `rx`, within its field of view.
    fn ir_gain(&self, rx: &[Receptor; IRS], source: [f64; 2]) -> [f64; IRS] {
        rx.map(|(p, d)| self.ir_term(p, d, source, 1.0))
    }

    /// What an IR receiver at `at` facing `dir` reads of a source of `intensity`
    /// at `source`: [`lambert`]'s cos/r^2 within the field of view, else 0. A
    /// source surely outside the field of view ([`outside_cone`]) costs no square
    /// root or division; the others get lambert's own test, so the value is the
    /// same.
    fn ir_term(&self, at: [f64; 2], dir: (f64, f64), source: [f64; 2], intensity: f64) -> f64 {
        if outside_cone(at, dir, source, self.ir_cone2) {
            return 0.0;
        }
        let (cos, v) = lambert(at, dir, source, intensity);
        if cos >= self.mounts.ir_cos_half_fov { v } else { 0.0 }
    }
}

/// Whether a receptor at `at` facing `dir` has `source` in front of it (cos > 0):
/// [`lambert`] is 0 for one that does not, which this tells without its square
/// root and divisions (the same product it computes).
fn faces(at: [f64; 2], dir: (f64, f64), source: [f64; 2]) -> bool {
    dir.0 * (source[0] - at[0]) + dir.1 * (source[1] - at[1]) > 0.0
}

/// How far inside the cone's edge [`outside_cone`] must find a source before it
/// says so: the rounding of its products and of lambert's quotient is some
/// 1e-15 relative, so a source it calls outside is outside by lambert's own test.
const CONE_MARGIN: f64 = 1.0 - 1e-9;

/// Whether `source` lies surely outside the cone of cosine c around `dir` seen
/// from `at` (`cone2` = CONE_MARGIN c^2, c > 0): behind it, or dot^2 < cone2 r^2,
/// with no square root or division. False near the edge, where lambert decides.
fn outside_cone(at: [f64; 2], dir: (f64, f64), source: [f64; 2], cone2: f64) -> bool {
    let (vx, vy) = (source[0] - at[0], source[1] - at[1]);
    let dot = dir.0 * vx + dir.1 * vy;
    dot <= 0.0 || dot * dot < cone2 * (vx * vx + vy * vy)
}

/// Where a receptor sits and the unit vector it faces.
type Receptor = ([f64; 2], (f64, f64));

/// A source: position and intensity.
pub type Source = ([f64; 2], f64);

/// The fitted landmarks and how well they explain the readings.
#[derive(Clone, Debug)]
pub struct Landmarks {
    pub model: SensorModel,
    pub light: Source,
    pub beacons: Vec<Source>,
    /// The RMS of the fit's residuals (perception units), photoreceptors and IR,
    /// without the largest OUTLIER_SHARE of them.
    pub rms_photo: f64,
    pub rms_ir: f64,
}

impl Landmarks {
    /// Fits the landmarks on poses (x, y, heading) and the raw perceptions there.
    pub fn fit(model: SensorModel, poses: &[[f64; 3]], raw: &[&[f64]]) -> Landmarks {
        let (mut x0, mut y0, mut x1, mut y1) = (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
        for p in poses {
            (x0, y0, x1, y1) = (x0.min(p[0]), y0.min(p[1]), x1.max(p[0]), y1.max(p[1]));
        }
        let region = [x0 - WIDEN_M, y0 - WIDEN_M, x1 + WIDEN_M, y1 + WIDEN_M];
        let (photo_obs, ir_obs): (Vec<[f64; PHOTOS]>, Vec<[f64; IRS]>) = raw.iter().map(|r| model.split(r)).unzip();
        // The receptors at every pose, once: the candidate sources of the searches
        // below change, the poses do not (the same values as computed per call).
        let photo_rx: Vec<[Receptor; PHOTOS]> =
            poses.iter().map(|&p| model.receptors(p, &model.mounts.photo)).collect();
        let ir_rx: Vec<[Receptor; IRS]> = poses.iter().map(|&p| model.receptors(p, &model.mounts.ir)).collect();
        let explained0 = vec![[0.0; PHOTOS]; poses.len()];
        let (photo, ir) = (|p: &_, c| model.photo_gain(p, c), |p: &_, c| model.ir_gain(p, c));
        let light = fit_source(&model, &photo_rx, &photo_obs, &explained0, region, photo);
        let (light, has_light) = match light {
            Some((src, _)) => (src, true),
            None => (([0.0, 0.0], 0.0), false),
        };
        let mut beacons: Vec<Source> = Vec::new();
        let mut explained: Vec<[f64; IRS]> = vec![[0.0; IRS]; poses.len()];
        let mut remaining = squared_error(&model, &ir_obs, &explained);
        for _ in 0..MAX_BEACONS {
            let Some(((c, k), e)) = fit_source(&model, &ir_rx, &ir_obs, &explained, region, ir) else {
                break;
            };
            if e > 0.95 * remaining {
                break;
            }
            for (ex, p) in explained.iter_mut().zip(&ir_rx) {
                let g = model.ir_gain(p, c);
                for j in 0..IRS {
                    ex[j] += k * g[j];
                }
            }
            remaining = e;
            beacons.push((c, k));
        }
        // Each beacon again given the others, twice (within 2 m of where it was).
        for _ in 0..2 {
            for b in 0..beacons.len() {
                let (c, k) = beacons[b];
                let others: Vec<[f64; IRS]> = explained
                    .iter()
                    .zip(&ir_rx)
                    .map(|(ex, p)| {
                        let g = model.ir_gain(p, c);
                        std::array::from_fn(|j| ex[j] - k * g[j])
                    })
                    .collect();
                let near = [c[0] - 2.0, c[1] - 2.0, c[0] + 2.0, c[1] + 2.0];
                if let Some(((c2, k2), e)) = fit_source(&model, &ir_rx, &ir_obs, &others, near, ir)
                    && e < remaining
                {
                    explained = others
                        .iter()
                        .zip(&ir_rx)
                        .map(|(o, p)| {
                            let g = model.ir_gain(p, c2);
                            std::array::from_fn(|j| o[j] + k2 * g[j])
                        })
                        .collect();
                    beacons[b] = (c2, k2);
                    remaining = e;
                }
            }
        }
        let mut out = Landmarks { model, light, beacons, rms_photo: f64::NAN, rms_ir: f64::NAN };
        let (mut photo_res, mut ir_res) = (Vec::new(), Vec::new());
        for (i, &p) in poses.iter().enumerate() {
            let (photo, ir) = out.predict(p);
            photo_res.extend((0..PHOTOS).map(|j| photo[j] - photo_obs[i][j]));
            ir_res.extend((0..IRS).map(|j| ir[j] - ir_obs[i][j]));
        }
        if has_light {
            out.rms_photo = inlier_rms(photo_res);
        }
        out.rms_ir = inlier_rms(ir_res);
        out
    }

    /// The photoreceptor and IR readings (perception units) predicted at `pose`.
    pub fn predict(&self, pose: [f64; 3]) -> ([f64; PHOTOS], [f64; IRS]) {
        let (photo, ir) = self.intensities(pose, pose[2].sin_cos());
        (photo.map(|v| self.model.reading(v)), ir.map(|v| self.model.reading(v)))
    }

    /// The raw intensities [`Self::predict`] compresses, at `pose` with its
    /// heading's (sine, cosine) `turn`.
    pub fn intensities(&self, pose: [f64; 3], turn: (f64, f64)) -> ([f64; PHOTOS], [f64; IRS]) {
        let m = &self.model;
        let (light, k) = self.light;
        let photo = m.receptors_turned(pose, turn, &m.mounts.photo).map(|(p, d)| m.photo_term(p, d, light, k));
        (photo, self.ir_intensities(pose, turn))
    }

    /// The IR receivers' intensities at `pose` (heading's sine and cosine `turn`).
    fn ir_intensities(&self, pose: [f64; 3], turn: (f64, f64)) -> [f64; IRS] {
        let m = &self.model;
        let irs = m.receptors_turned(pose, turn, &m.mounts.ir);
        irs.map(|(p, d)| self.beacons.iter().map(|&(c, k)| m.ir_term(p, d, c, k)).fold(0.0, |a, b| a + b))
    }
}

/// The share of the largest residuals [`inlier_rms`] leaves out: readings the
/// model cannot explain (a source occluded by an obstacle, a receiver's field of
/// view met at its edge).
const OUTLIER_SHARE: f64 = 0.05;

/// The RMS of `residuals` without the largest OUTLIER_SHARE of them (NaN for none).
fn inlier_rms(mut residuals: Vec<f64>) -> f64 {
    residuals.iter_mut().for_each(|r| *r = r.abs());
    residuals.sort_by(f64::total_cmp);
    let keep = residuals.len() - (residuals.len() as f64 * OUTLIER_SHARE).floor() as usize;
    let kept = &residuals[..keep];
    if kept.is_empty() {
        return f64::NAN;
    }
    (kept.iter().map(|r| r * r).sum::<f64>() / kept.len() as f64).sqrt()
}

/// The squared error, in perception units, of `explained` (raw intensities) against `obs`.
fn squared_error<const N: usize>(m: &SensorModel, obs: &[[f64; N]], explained: &[[f64; N]]) -> f64 {
    obs.iter().zip(explained).map(|(o, e)| (0..N).map(|j| (m.compress(e[j]) - o[j]).powi(2)).sum::<f64>()).sum()
}

/// The source (position, intensity > 0) that best explains `obs` beyond
/// `explained`, with `gain(pose, position)` the receptors' gains of a unit
/// source, and the squared error (perception units) with it; None if no
/// source of positive intensity helps. The search weighs the raw residual as the
/// compression linearises it (a closed form per position); the intensity at the
/// position found is then refined in perception units.
fn fit_source<const N: usize>(
    m: &SensorModel,
    poses: &[[Receptor; N]],
    obs: &[[f64; N]],
    explained: &[[f64; N]],
    region: [f64; 4],
    gain: impl Fn(&[Receptor; N], [f64; 2]) -> [f64; N] + Sync,
) -> Option<(Source, f64)> {
    // Residual raw intensity and its weight, per reading.
    let r: Vec<[f64; N]> =
        obs.iter().zip(explained).map(|(o, e)| std::array::from_fn(|j| m.expand(o[j]) - e[j])).collect();
    // A reading of 0 (the source occluded, or behind the receptor) counts for
    // nothing, in the search and in the intensity's refinement: the model has no
    // occlusion, and fitted to shadows too the source comes out dimmer and nearer
    // than it is.
    let counted = |o: f64| o != 0.0;
    let weight = |o: f64| if counted(o) { 1.0 / (m.reference_intensity + m.expand(o)).powi(2) } else { 0.0 };
    let w: Vec<[f64; N]> = obs.iter().map(|o| std::array::from_fn(|j| weight(o[j]))).collect();
    // Every SCREEN_STRIDE-th reading ranks a grid's points ([`search`]).
    let every = |v: &[[f64; N]]| -> Vec<[f64; N]> { v.iter().step_by(SCREEN_STRIDE).copied().collect() };
    let few: Vec<[Receptor; N]> = poses.iter().step_by(SCREEN_STRIDE).copied().collect();
    let (few_r, few_w) = (every(&r), every(&w));
    let c = search(
        region,
        |cs| drops(&few, &few_r, &few_w, &gain, cs).map(|d| d.0),
        |cs| drops(poses, &r, &w, &gain, cs).map(|d| d.0),
    );
    let (_, k0) = drops(poses, &r, &w, &gain, [c])[0];
    if k0.is_nan() || k0 <= 0.0 {
        return None;
    }
    let gains: Vec<[f64; N]> = poses.iter().map(|p| gain(p, c)).collect();
    // A reading the source does not reach (gain 0) has the same term at every k
    // (e + k 0 = e): computed once, and summed where it was.
    let term = |g: f64, o: f64, e: f64, k: f64| if counted(o) { (m.compress(e + k * g) - o).powi(2) } else { 0.0 };
    let fixed: Vec<[f64; N]> = (gains.iter().zip(obs).zip(explained))
        .map(|((g, o), e)| std::array::from_fn(|j| if g[j] == 0.0 { term(0.0, o[j], e[j], 1.0) } else { 0.0 }))
        .collect();
    let err = |k: f64| -> f64 {
        (gains.iter().zip(obs).zip(explained).zip(&fixed))
            .map(|(((g, o), e), f)| {
                (0..N).map(|j| if g[j] == 0.0 { f[j] } else { term(g[j], o[j], e[j], k) }).sum::<f64>()
            })
            .sum()
    };
    // Golden-section search over log k within a decade of the closed form.
    let (mut a, mut b) = ((k0 / 10.0).ln(), (k0 * 10.0).ln());
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    let (mut x, mut y) = (b - phi * (b - a), a + phi * (b - a));
    let (mut fx, mut fy) = (err(x.exp()), err(y.exp()));
    for _ in 0..40 {
        if fx < fy {
            (b, y, fy) = (y, x, fx);
            x = b - phi * (b - a);
            fx = err(x.exp());
        } else {
            (a, x, fx) = (x, y, fy);
            y = a + phi * (b - a);
            fy = err(y.exp());
        }
    }
    let k = (0.5 * (a + b)).exp();
    Some(((c, k), err(k)))
}

/// For each candidate position `cs[l]`: how much a source there lowers the
/// weighted squared error of the raw residuals `r` (weights `w`) at its best
/// intensity, as (minus the drop, the intensity) ((0, 0) if no intensity > 0
/// helps): the error falls by num^2 / den at k = num / den. Each lane adds its
/// terms in the same order whatever L, so a candidate gets the same bits alone
/// or among others; a search weighs LANES at once, whose chains of sums the CPU
/// overlaps.
fn drops<const N: usize, const L: usize>(
    poses: &[[Receptor; N]],
    r: &[[f64; N]],
    w: &[[f64; N]],
    gain: &impl Fn(&[Receptor; N], [f64; 2]) -> [f64; N],
    cs: [[f64; 2]; L],
) -> [(f64, f64); L] {
    let (mut num, mut den) = ([0.0; L], [0.0; L]);
    for ((p, ri), wi) in poses.iter().zip(r).zip(w) {
        let g: [[f64; N]; L] = cs.map(|c| gain(p, c));
        for j in 0..N {
            for l in 0..L {
                num[l] += wi[j] * g[l][j] * ri[j];
                den[l] += wi[j] * g[l][j] * g[l][j];
            }
        }
    }
    std::array::from_fn(|l| {
        let (n, d) = (num[l], den[l]);
        if d > 0.0 && n > 0.0 { (-n * n / d, n / d) } else { (0.0, 0.0) }
    })
}

/// A grid's points are ranked on every SCREEN_STRIDE-th reading ...
const SCREEN_STRIDE: usize = 8;
/// ... and the SCREEN_KEEP best of that ranking weighed on every reading.
const SCREEN_KEEP: usize = 48;

/// The point of `region` (x0, y0, x1, y1) with the least `err`: a grid of GRID_M,
/// then two finer grids around the best point. Ties go to the first point.
/// `rough` (the error on a share of the readings) ranks a grid's points, and of
/// the SCREEN_KEEP it ranks best, the one with the least `err` wins: the point a
/// scan of every point with `err` finds whenever it is among them. Both weigh
/// LANES points at once (the last batch padded with its last point).
fn search(
    region: [f64; 4],
    rough: impl Fn([[f64; 2]; LANES]) -> [f64; LANES] + Sync,
    err: impl Fn([[f64; 2]; LANES]) -> [f64; LANES] + Sync,
) -> [f64; 2] {
    let weigh = |pts: &[[f64; 2]], f: &(dyn Fn([[f64; 2]; LANES]) -> [f64; LANES] + Sync)| -> Vec<f64> {
        let batch = |b: &[[f64; 2]]| f(std::array::from_fn(|l| b[l.min(b.len() - 1)]));
        pts.par_chunks(LANES).flat_map_iter(|b| batch(b).into_iter().take(b.len())).collect()
    };
    let grid = |x0: f64, y0: f64, x1: f64, y1: f64, step: f64| -> [f64; 2] {
        let nx = ((x1 - x0) / step).ceil() as usize + 1;
        let ny = ((y1 - y0) / step).ceil() as usize + 1;
        let mut pts: Vec<[f64; 2]> =
            (0..nx).flat_map(|i| (0..ny).map(move |j| [x0 + i as f64 * step, y0 + j as f64 * step])).collect();
        if pts.len() > 2 * SCREEN_KEEP {
            // The SCREEN_KEEP best ranked, in grid order (so ties still go first).
            let ranks = weigh(&pts, &rough);
            let mut keep: Vec<usize> = (0..pts.len()).collect();
            keep.select_nth_unstable_by(SCREEN_KEEP - 1, |a, b| ranks[*a].total_cmp(&ranks[*b]).then(a.cmp(b)));
            keep.truncate(SCREEN_KEEP);
            keep.sort_unstable();
            pts = keep.into_iter().map(|i| pts[i]).collect();
        }
        let errs = weigh(&pts, &err);
        let mut best = 0;
        for (i, e) in errs.iter().enumerate() {
            if e < &errs[best] {
                best = i;
            }
        }
        pts[best]
    };
    let mut p = grid(region[0], region[1], region[2], region[3], GRID_M);
    for step in [GRID_M / 5.0, GRID_M / 25.0] {
        let r = step * 5.0;
        p = grid(p[0] - r, p[1] - r, p[0] + r, p[1] + r, step);
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;
    use psdm_core::rng::Rng;

    /// The seed's receptors at random poses, with residuals and weights.
    struct Scene<const N: usize> {
        rx: Vec<[Receptor; N]>,
        r: Vec<[f64; N]>,
        w: Vec<[f64; N]>,
    }

    fn scene<const N: usize>(rng: &mut Rng, n: usize, dirs: &[(f64, f64); N], model: &SensorModel) -> Scene<N> {
        let mut pose = || [6.0 * rng.uniform(), 6.0 * rng.uniform(), 6.3 * rng.uniform()];
        let rx = (0..n).map(|_| model.receptors(pose(), dirs)).collect();
        let r = (0..n).map(|_| std::array::from_fn(|_| rng.uniform() - 0.3)).collect();
        let w = (0..n).map(|_| std::array::from_fn(|_| 0.5 + rng.uniform())).collect();
        Scene { rx, r, w }
    }

    fn candidates(rng: &mut Rng) -> [[f64; 2]; LANES] {
        std::array::from_fn(|_| [-2.0 + 10.0 * rng.uniform(), -2.0 + 10.0 * rng.uniform()])
    }

    #[test]
    fn the_cone_test_gives_lamberts_bits_inside_outside_and_on_the_edge() {
        let model = SensorModel::seed(&Layout::seed()).unwrap();
        let c = model.mounts.ir_cos_half_fov;
        let plain = |at, dir, src, k| {
            let (cos, v) = lambert(at, dir, src, k);
            if cos >= c { v } else { 0.0 }
        };
        let mut rng = Rng::new(3);
        let (mut skipped, mut edge) = (0, 0);
        for i in 0..200_000 {
            let at = [4.0 * rng.uniform(), 4.0 * rng.uniform()];
            let (s, co) = (std::f64::consts::TAU * rng.uniform()).sin_cos();
            let dir = (co, s);
            // Every other source on the cone's edge, give or take a few ulps.
            let angle = if i % 2 == 0 {
                std::f64::consts::PI * (2.0 * rng.uniform() - 1.0)
            } else {
                let a = c.acos() * (1.0 + 1e-15 * (rng.uniform() - 0.5));
                if rng.uniform() < 0.5 { a } else { -a }
            };
            let r = 0.05 + 5.0 * rng.uniform();
            let (sa, ca) = angle.sin_cos();
            let w = (co * ca - s * sa, s * ca + co * sa);
            let src = [at[0] + r * w.0, at[1] + r * w.1];
            let k = 0.5 + rng.uniform();
            assert_eq!(
                model.ir_term(at, dir, src, k).to_bits(),
                plain(at, dir, src, k).to_bits(),
                "{at:?} {dir:?} {src:?}"
            );
            skipped += usize::from(outside_cone(at, dir, src, model.ir_cone2));
            edge += usize::from(i % 2 == 1 && plain(at, dir, src, k) > 0.0);
        }
        // The test skips most sources off the edge and meets both sides of it.
        assert!(skipped > 80_000, "{skipped}");
        assert!(edge > 10_000 && edge < 90_000, "{edge}");
        for _ in 0..10_000 {
            let rx =
                model.receptors([4.0 * rng.uniform(), 4.0 * rng.uniform(), 6.3 * rng.uniform()], &model.mounts.photo);
            let src = [-2.0 + 8.0 * rng.uniform(), -2.0 + 8.0 * rng.uniform()];
            let want = rx.map(|(p, d)| lambert(p, d, src, 1.0).1);
            assert_eq!(model.photo_gain(&rx, src).map(f64::to_bits), want.map(f64::to_bits));
        }
    }

    #[test]
    fn candidates_weighed_side_by_side_get_the_bits_of_each_alone() {
        let model = SensorModel::seed(&Layout::seed()).unwrap();
        let mut rng = Rng::new(7);
        let ir = scene(&mut rng, 300, &model.mounts.ir, &model);
        let photo = scene(&mut rng, 300, &model.mounts.photo, &model);
        for _ in 0..50 {
            let cs = candidates(&mut rng);
            let gain = |p: &_, c| model.ir_gain(p, c);
            let together = drops(&ir.rx, &ir.r, &ir.w, &gain, cs);
            for (l, c) in cs.iter().enumerate() {
                let alone = drops(&ir.rx, &ir.r, &ir.w, &gain, [*c])[0];
                assert_eq!((together[l].0.to_bits(), together[l].1.to_bits()), (alone.0.to_bits(), alone.1.to_bits()));
            }
            let gain = |p: &_, c| model.photo_gain(p, c);
            let together = drops(&photo.rx, &photo.r, &photo.w, &gain, cs);
            for (l, c) in cs.iter().enumerate() {
                let alone = drops(&photo.rx, &photo.r, &photo.w, &gain, [*c])[0];
                assert_eq!((together[l].0.to_bits(), together[l].1.to_bits()), (alone.0.to_bits(), alone.1.to_bits()));
            }
        }
    }

    #[test]
    fn the_batched_search_finds_the_point_a_scan_of_one_at_a_time_finds() {
        let model = SensorModel::seed(&Layout::seed()).unwrap();
        let mut rng = Rng::new(11);
        let ir = scene(&mut rng, 200, &model.mounts.ir, &model);
        let gain = |p: &_, c| model.ir_gain(p, c);
        let err = |c: [f64; 2]| drops(&ir.rx, &ir.r, &ir.w, &gain, [c])[0].0;
        // The search as a scan of every point, one at a time, ties to the first.
        let grid = |x0: f64, y0: f64, x1: f64, y1: f64, step: f64| -> [f64; 2] {
            let nx = ((x1 - x0) / step).ceil() as usize + 1;
            let ny = ((y1 - y0) / step).ceil() as usize + 1;
            let mut best = ([x0, y0], f64::INFINITY);
            for i in 0..nx {
                for j in 0..ny {
                    let p = [x0 + i as f64 * step, y0 + j as f64 * step];
                    let e = err(p);
                    if e < best.1 {
                        best = (p, e);
                    }
                }
            }
            best.0
        };
        // Regions whose grids leave 0 to 3 points in the last batch.
        for region in [[-1.0, -1.0, 7.0, 7.0], [-1.3, -0.7, 6.2, 7.9], [0.0, 0.0, 1.0, 1.5], [2.0, 2.0, 2.4, 3.1]] {
            let mut want = grid(region[0], region[1], region[2], region[3], GRID_M);
            for step in [GRID_M / 5.0, GRID_M / 25.0] {
                let h = step * 5.0;
                want = grid(want[0] - h, want[1] - h, want[0] + h, want[1] + h, step);
            }
            let err = |cs| drops(&ir.rx, &ir.r, &ir.w, &gain, cs).map(|d| d.0);
            let got = search(region, err, err);
            assert_eq!(got, want, "{region:?}");
        }
    }
}
