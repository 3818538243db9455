//! Where the robot is on the route graph: a particle filter over poses in the
//! frame of the demonstrations' odometry (docs/memories.md, "The graph
//! navigator"). It is given the scaled perception and the wheel odometry of each
//! step, never the true pose.
//!
//! - Motion: each particle moves by the odometry, with noise.
//! - Measurement: a particle near nodes (within `match_radius_m` and
//!   `match_heading_rad`) weighs exp(-min(d/tau, 3)^2 / 2), d the distance of the
//!   perception to the nearest of those nodes' perceptions and tau the noise
//!   floor; a particle near no node (off the routes) weighs exp(-1.5^2 / 2), as
//!   if it matched at 1.5 tau: the routes are the only places it knows.
//! - Resampling every step, with a fraction of the particles drawn afresh at the
//!   nodes whose perception is nearest the current one (sensor resetting). The
//!   fraction grows when the particles explain the perceptions worse than they
//!   used to (the short- and long-term averages of the weight, augmented MCL):
//!   that is how a kidnapped robot finds itself again.

use std::collections::BinaryHeap;

use psdm_core::rng::Rng;

use crate::navigator::landmarks::Landmarks;
use crate::navigator::route_graph::RouteGraph;
use crate::world::body::{IRS, PHOTOS};
use crate::world::pose::wrap;

/// The particles' own random stream: a fixed seed, so that a trial's result
/// depends only on its spec.
const SEED: u64 = 0x5eed_9a17;
const UNKNOWN_SIGMAS: f64 = 1.5;
const WORST_SIGMAS: f64 = 3.0;
const MIN_FRESH: f64 = 0.02;
const MAX_FRESH: f64 = 0.5;
/// The particles at the start, in multiples of the configured number.
const INITIAL: usize = 10;
/// How far beyond the nodes' box a pose is drawn, each way (m): the robot is
/// taken to start within a metre of the box of the places it was taught
/// (docs/memories.md, "Localisation").
const WIDEN_M: f64 = 1.0;
/// The weight of each reading's evidence from the landmarks: their model errors
/// (no occlusion, the fitted positions) are shared by the readings of a pose.
const LANDMARK_WEIGHT: f64 = 0.3;
/// A reading the landmarks miss by more than this many sigmas counts as this many
/// (an occluded source, a field of view's edge: what the model leaves out).
const OUTLIER_SIGMAS: f64 = 3.0;
/// The least residual sigma of the landmarks' fit (perception units).
const MIN_SIGMA: f64 = 0.02;
/// The spread (rad) of a fresh particle's heading about the one that puts the
/// light at the bearing the photoreceptors read.
const BEARING_SD: f64 = 0.1;
/// The particle filter.
#[derive(Clone, Debug)]
pub struct Localiser {
    particles: Vec<[f64; 3]>,
    /// The (sine, cosine) of each particle's heading.
    turn: Vec<(f64, f64)>,
    loglik: Vec<f64>,
    /// Each particle's log-weight since the last resampling.
    logw: Vec<f64>,
    rng: Rng,
    w_slow: f64,
    w_fast: f64,
    /// The estimate after the last step, and the weight within its cluster.
    estimate: Option<([f64; 3], f64)>,
    /// The step's squared distances of the perception to every node's, in the
    /// graph's match order ([`RouteGraph::match_distances`]).
    d2: Vec<f64>,
}

impl Localiser {
    pub fn new(graph: &RouteGraph) -> Localiser {
        let mut l = Localiser {
            particles: Vec::new(),
            turn: Vec::new(),
            loglik: Vec::new(),
            logw: Vec::new(),
            rng: Rng::new(SEED),
            w_slow: 0.0,
            w_fast: 0.0,
            estimate: None,
            d2: Vec::new(),
        };
        l.reset(graph);
        l
    }

    /// INITIAL times the particles, uniform over the box of the nodes (WIDEN_M
    /// wider each way), any heading; they halve at each step down to the
    /// configured number.
    pub fn reset(&mut self, graph: &RouteGraph) {
        self.rng = Rng::new(SEED);
        let n = INITIAL * graph.config.particles;
        self.particles = (0..n).map(|_| uniform_pose(&mut self.rng, graph.bounds())).collect();
        self.turn = self.particles.iter().map(|p| p[2].sin_cos()).collect();
        self.loglik = vec![0.0; n];
        self.logw = vec![0.0; n];
        self.w_slow = 0.0;
        self.w_fast = 0.0;
        self.estimate = None;
    }

    /// The pose estimate and the fraction of the weight that supports it.
    pub fn estimate(&self) -> Option<([f64; 3], f64)> {
        self.estimate
    }

    pub fn particles(&self) -> &[[f64; 3]] {
        &self.particles
    }

    /// The (sine, cosine) of each particle's heading.
    pub fn turns(&self) -> &[(f64, f64)] {
        &self.turn
    }

    /// The particles' weights, summing to 1.
    pub fn weights(&self) -> Vec<f64> {
        let w = from_top(&self.logw);
        let total: f64 = w.iter().sum();
        w.into_iter().map(|x| x / total).collect()
    }

    /// One step: move by `odometry` (None: unknown motion, a wider diffusion),
    /// weigh by the scaled `perception`, estimate, resample.
    /// `raw` the perception as the sensors read it, `perception` scaled.
    pub fn step(
        &mut self,
        graph: &RouteGraph,
        landmarks: Option<&Landmarks>,
        raw: &[f64],
        perception: &[f64],
        odometry: Option<[f64; 3]>,
        tau: f64,
    ) {
        let rng = &mut self.rng;
        // The turn's noise grows with the distance driven (the same every particle).
        let turn_sd = odometry.map_or(0.0, |[f, l, _]| 0.1 * f.hypot(l) + 0.005);
        for (p, turn) in self.particles.iter_mut().zip(self.turn.iter_mut()) {
            let (a, b) = normal_pair(rng);
            let (f, l, t) = match odometry {
                Some([f, l, t]) => (f * (1.0 + 0.05 * a), l, t + turn_sd * b),
                // No odometry: a random walk of 0.03 m forward and 0.05 rad.
                None => (0.03 * a, 0.0, 0.05 * b),
            };
            let (x, y) = normal_pair(rng);
            let (s, c) = *turn;
            p[0] += c * f - s * l + 0.005 * x;
            p[1] += s * f + c * l + 0.005 * y;
            p[2] = wrap(p[2] + t);
            *turn = p[2].sin_cos();
        }
        let unknown = -0.5 * UNKNOWN_SIGMAS * UNKNOWN_SIGMAS;
        let c = &graph.config;
        self.loglik.resize(self.particles.len(), 0.0);
        let weigh = landmarks.map(|l| Weigh::new(l, raw));
        // The perception's squared distance to every node's.
        graph.match_distances(perception, &mut self.d2);
        for ((p, turn), ll) in self.particles.iter().zip(&self.turn).zip(self.loglik.iter_mut()) {
            let best = graph.least_matching(*p, &self.d2);
            // The appearance along the routes, relative to a pose off them.
            let appearance = if best.is_finite() {
                let z = (best.sqrt() / tau).min(WORST_SIGMAS);
                -0.5 * z * z - unknown
            } else {
                0.0
            };
            *ll = appearance + weigh.as_ref().map_or(0.0, |w| w.loglik(*p, *turn));
        }
        // The mean likelihood of this step under the weights so far (augmented MCL).
        self.logw.resize(self.particles.len(), 0.0);
        let prior = from_top(&self.logw);
        let prior_total: f64 = prior.iter().sum();
        // The weights after this step: the prior times the likelihood (the largest
        // prior is 1 and a likelihood at least exp(-14), so the total is not 0).
        let mut w: Vec<f64> = prior.iter().zip(&self.loglik).map(|(p, l)| p * l.exp()).collect();
        let total: f64 = w.iter().sum();
        let mean = (total / prior_total).max(1e-300);
        for (lw, ll) in self.logw.iter_mut().zip(&self.loglik) {
            *lw += ll;
        }
        if self.w_slow == 0.0 {
            self.w_slow = mean;
            self.w_fast = mean;
        } else {
            self.w_slow += 0.05 * (mean - self.w_slow);
            self.w_fast += 0.5 * (mean - self.w_fast);
        }
        w.iter_mut().for_each(|x| *x /= total);
        self.estimate = Some(cluster(&self.particles, &self.turn, &w, c.cluster_radius_m, c.cluster_heading_rad));
        // Resample when the weight sits on few particles, when the particles explain
        // the perceptions worse than they used to, or while there are more than the
        // configured number; and draw some afresh where the perception is known.
        let ess = 1.0 / w.iter().map(|x| x * x).sum::<f64>();
        let fresh = (1.0 - self.w_fast / self.w_slow).clamp(MIN_FRESH, MAX_FRESH);
        let len = self.particles.len();
        if ess >= 0.5 * len as f64 && fresh <= 2.0 * MIN_FRESH && len <= c.particles {
            return;
        }
        let n = (len / 2).max(c.particles);
        let m = ((fresh * n as f64).round() as usize).min(n);
        let kept = systematic(&w, n - m, self.rng.uniform());
        let mut next: Vec<([f64; 3], (f64, f64))> = kept.iter().map(|&i| (self.particles[i], self.turn[i])).collect();
        next.extend(self.fresh(graph, m / 2));
        next.extend(self.fresh_anywhere(graph, weigh.as_ref(), m - m / 2));
        (self.particles, self.turn) = next.into_iter().unzip();
        self.logw = vec![0.0; self.particles.len()];
    }

    /// `m` particles: of 10 m poses drawn uniformly (at most as many as the
    /// configured particles), those the landmarks explain best (without
    /// landmarks, the first m). Where the photoreceptors see the light, a drawn
    /// position faces the heading that puts the light at the bearing they read
    /// (within BEARING_SD): the draws then search the plane, not the plane times
    /// every heading (docs/memories.md, "Localisation").
    fn fresh_anywhere(&mut self, graph: &RouteGraph, weigh: Option<&Weigh>, m: usize) -> Vec<([f64; 3], (f64, f64))> {
        let draws = (10 * m).min(graph.config.particles).max(m);
        let light = weigh.and_then(|w| Some((w.landmarks.light.0, w.light_bearing?)));
        let cands: Vec<(f64, [f64; 3], (f64, f64))> = (0..draws)
            .map(|_| {
                let mut p = uniform_pose(&mut self.rng, graph.bounds());
                if let Some((l, bearing)) = light {
                    p[2] = wrap((l[1] - p[1]).atan2(l[0] - p[0]) - bearing + BEARING_SD * self.rng.normal());
                }
                let turn = p[2].sin_cos();
                (weigh.map_or(0.0, |w| w.loglik(p, turn)), p, turn)
            })
            .collect();
        // The m best, best first (the first drawn on a tie).
        let best = first(cands.len(), m, |a, b| cands[b].0.total_cmp(&cands[a].0));
        best.into_iter().map(|i| (cands[i].1, cands[i].2)).collect()
    }

    /// `m` particles at the 4m nodes whose perceptions are nearest this step's
    /// (drawn uniformly among them, then jittered).
    fn fresh(&mut self, graph: &RouteGraph, m: usize) -> Vec<([f64; 3], (f64, f64))> {
        if m == 0 {
            return Vec::new();
        }
        // The 4m nearest, kept in a heap with the farthest on top (a squared
        // distance, never negative, orders as its bits; the first place on a tie).
        let pool = 4 * m;
        let mut near: BinaryHeap<(u64, usize)> = BinaryHeap::with_capacity(pool + 1);
        for (k, d) in self.d2.iter().enumerate() {
            let key = (d.to_bits(), k);
            if near.len() < pool {
                near.push(key);
            } else if near.peek().is_some_and(|top| key < *top) {
                near.pop();
                near.push(key);
            }
        }
        let d = near.into_sorted_vec();
        let pool = d.len();
        (0..m)
            .map(|_| {
                let u = graph.match_node(d[self.rng.below(pool as u64) as usize].1);
                let q = graph.nodes.pose[u];
                let p = [
                    q[0] + 0.05 * self.rng.normal(),
                    q[1] + 0.05 * self.rng.normal(),
                    wrap(q[2] + 0.05 * self.rng.normal()),
                ];
                (p, p[2].sin_cos())
            })
            .collect()
    }
}

/// exp(l - top) of each log-weight l, top the largest: relative weights. exp(0) =
/// 1 for the top (after a resampling, every particle) costs no exp.
fn from_top(logw: &[f64]) -> Vec<f64> {
    let top = logw.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    logw.iter().map(|&l| if l == top { 1.0 } else { (l - top).exp() }).collect()
}

/// The first `m` of the indices 0..n in the order `cmp` (the lower index first on
/// a tie), in that order: a selection, then a sort of those m only.
fn first(n: usize, m: usize, cmp: impl Fn(usize, usize) -> std::cmp::Ordering) -> Vec<usize> {
    let by = |a: &usize, b: &usize| cmp(*a, *b).then(a.cmp(b));
    let mut order: Vec<usize> = (0..n).collect();
    if m > 0 && m < n {
        order.select_nth_unstable_by(m - 1, by);
    }
    order.truncate(m);
    order.sort_by(by);
    order
}

/// The indices of `count` particles drawn by systematic resampling with weights
/// `w` (summing to 1).
fn systematic(w: &[f64], count: usize, u0: f64) -> Vec<usize> {
    let mut out = Vec::with_capacity(count);
    if count == 0 {
        return out;
    }
    let step = 1.0 / count as f64;
    let (mut acc, mut i) = (w[0], 0);
    for j in 0..count {
        let u = (u0 + j as f64) * step;
        while u > acc && i + 1 < w.len() {
            i += 1;
            acc += w[i];
        }
        out.push(i);
    }
    out
}

/// Two independent standard normals by Marsaglia's polar method (a point
/// uniform in the unit disc, scaled: no sine or cosine, one draw in 4/pi kept).
fn normal_pair(rng: &mut Rng) -> (f64, f64) {
    loop {
        let (u, v) = (2.0 * rng.uniform() - 1.0, 2.0 * rng.uniform() - 1.0);
        let s = u * u + v * v;
        if s > 0.0 && s < 1.0 {
            let f = (-2.0 * s.ln() / s).sqrt();
            return (u * f, v * f);
        }
    }
}

/// A pose uniform over `bounds` widened by WIDEN_M, any heading.
fn uniform_pose(rng: &mut Rng, bounds: [f64; 4]) -> [f64; 3] {
    let [x0, y0, x1, y1] = bounds;
    let x = x0 - WIDEN_M + (x1 - x0 + 2.0 * WIDEN_M) * rng.uniform();
    let y = y0 - WIDEN_M + (y1 - y0 + 2.0 * WIDEN_M) * rng.uniform();
    [x, y, std::f64::consts::PI * (2.0 * rng.uniform() - 1.0)]
}

/// How well the landmarks explain the photoreceptor and IR readings at a pose:
/// -w/2 sum z^2 over the readings, z the residual over the fit's RMS.
struct Weigh<'a> {
    landmarks: &'a Landmarks,
    photo: [Band; PHOTOS],
    ir: [Band; IRS],
    /// The light's bearing from the heading as the photoreceptors read it (their
    /// facings summed, each times its intensity); None where they read nothing
    /// or the landmarks have no light.
    light_bearing: Option<f64>,
}

/// One reading's observed value and sigma, and the raw intensities below `lo` or
/// above `hi` that miss it by more than OUTLIER_SIGMAS (plus BAND_MARGIN, far
/// beyond the roundings): they count OUTLIER_SIGMAS^2 with no logarithm.
#[derive(Clone, Copy)]
struct Band {
    observed: f64,
    sigma: f64,
    lo: f64,
    hi: f64,
}

/// How far (perception units) beyond OUTLIER_SIGMAS a band's edges lie.
const BAND_MARGIN: f64 = 1e-9;

impl<'a> Weigh<'a> {
    fn new(landmarks: &'a Landmarks, raw: &[f64]) -> Weigh<'a> {
        let m = &landmarks.model;
        let floor = |s: f64| if s.is_finite() { s.max(MIN_SIGMA) } else { f64::INFINITY };
        let band = |observed: f64, sigma: f64| {
            let reach = OUTLIER_SIGMAS * sigma + BAND_MARGIN;
            Band { observed, sigma, lo: m.expand(observed - reach), hi: m.expand(observed + reach) }
        };
        let (photo, ir) = m.split(raw);
        let (sp, si) = (floor(landmarks.rms_photo), floor(landmarks.rms_ir));
        let (mut bx, mut by) = (0.0, 0.0);
        for (o, d) in photo.iter().zip(m.photo_facings()) {
            let i = m.expand(*o).max(0.0);
            (bx, by) = (bx + i * d.0, by + i * d.1);
        }
        let light_bearing = (landmarks.light.1 > 0.0 && (bx != 0.0 || by != 0.0)).then(|| by.atan2(bx));
        Weigh { landmarks, photo: photo.map(|o| band(o, sp)), ir: ir.map(|o| band(o, si)), light_bearing }
    }

    /// The log-weight at pose `p`, whose heading's (sine, cosine) is `turn`.
    fn loglik(&self, p: [f64; 3], turn: (f64, f64)) -> f64 {
        let m = &self.landmarks.model;
        let (photo, ir) = self.landmarks.intensities(p, turn);
        let worst = OUTLIER_SIGMAS * OUTLIER_SIGMAS;
        let z2 = |v: &f64, b: &Band| {
            if *v < b.lo || *v > b.hi { worst } else { ((m.reading(*v) - b.observed) / b.sigma).powi(2).min(worst) }
        };
        let zp: f64 = photo.iter().zip(&self.photo).map(|(v, b)| z2(v, b)).sum();
        let zi: f64 = ir.iter().zip(&self.ir).map(|(v, b)| z2(v, b)).sum();
        -0.5 * LANDMARK_WEIGHT * (zp + zi)
    }
}

/// Candidates for the centre of the densest cluster: the heaviest particles.
const CENTRES: usize = 32;

/// The densest cluster: of the CENTRES heaviest particles, the one with the most
/// weight within (r, h) of it, and the weighted mean pose of that neighbourhood;
/// with the weight in it.
fn cluster(particles: &[[f64; 3]], turn: &[(f64, f64)], w: &[f64], r: f64, h: f64) -> ([f64; 3], f64) {
    let r2 = r * r;
    // |wrap(a - b)| <= h as cos(a - b) >= cos h, from the headings' sines and cosines.
    let cos_h = if h >= std::f64::consts::PI { f64::NEG_INFINITY } else { h.cos() };
    let near = |i: usize, j: usize| {
        let (a, b) = (&particles[i], &particles[j]);
        let (dx, dy) = (a[0] - b[0], a[1] - b[1]);
        let ((sa, ca), (sb, cb)) = (turn[i], turn[j]);
        (dx * dx + dy * dy <= r2) & (ca * cb + sa * sb >= cos_h)
    };
    // The CENTRES heaviest, heaviest first (the first on a tie).
    let order = first(particles.len(), CENTRES, |a, b| w[b].total_cmp(&w[a]));
    let mut best = (0.0, 0);
    for &i in &order {
        let s: f64 = (0..particles.len()).filter(|&j| near(i, j)).map(|j| w[j]).sum();
        if s > best.0 {
            best = (s, i);
        }
    }
    let (mut x, mut y, mut sx, mut cx, mut tot) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for j in (0..particles.len()).filter(|&j| near(best.1, j)) {
        let (b, wj) = (&particles[j], w[j]);
        x += wj * b[0];
        y += wj * b[1];
        sx += wj * turn[j].0;
        cx += wj * turn[j].1;
        tot += wj;
    }
    let centre = particles[best.1];
    if tot <= 0.0 {
        return (centre, 0.0);
    }
    ([x / tot, y / tot, sx.atan2(cx)], best.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::navigator::landmarks::SensorModel;
    use crate::world::body::Layout;
    use std::f64::consts::PI;

    fn landmarks(light: f64, rms_photo: f64) -> Landmarks {
        let model = SensorModel::seed(&Layout::seed()).unwrap();
        let beacons = vec![([0.0, 0.0], 1.0), ([10.0, 0.0], 0.9), ([10.0, 10.0], 1.1), ([0.0, 10.0], 1.0)];
        Landmarks { model, light: ([5.0, 10.5], light), beacons, rms_photo, rms_ir: 0.03 }
    }

    /// The weight from the bands is the clamped sum of squares over every reading,
    /// bit for bit, near the observed pose (where the logarithms count) and far.
    #[test]
    fn the_bands_give_the_weight_of_every_reading_clamped() {
        for lm in [landmarks(0.8, 0.01), landmarks(2.5, 0.05), landmarks(0.0, f64::NAN)] {
            bands_match(&lm);
        }
    }

    fn bands_match(lm: &Landmarks) {
        let layout = Layout::seed();
        let mut rng = Rng::new(5);
        let (photo_at, ir_at) = (layout.slice("photo").unwrap().start, layout.slice("ir").unwrap().start);
        let (mut clamped, mut counted) = (0, 0);
        for _ in 0..200 {
            let truth = [10.0 * rng.uniform(), 10.0 * rng.uniform(), PI * (2.0 * rng.uniform() - 1.0)];
            let (photo, ir) = lm.predict(truth);
            let mut raw = vec![0.0; layout.dim()];
            for (j, v) in photo.iter().enumerate() {
                raw[photo_at + j] = v + 0.01 * rng.normal();
            }
            for (j, v) in ir.iter().enumerate() {
                raw[ir_at + j] = (v + 0.02 * rng.normal()).max(0.0);
            }
            let weigh = Weigh::new(lm, &raw);
            for i in 0..50 {
                let spread = if i % 2 == 0 { 0.05 } else { 3.0 };
                let p =
                    [truth[0] + spread * rng.normal(), truth[1] + spread * rng.normal(), truth[2] + 0.3 * rng.normal()];
                let (pp, pi) = lm.predict(p);
                let z2 = |a: f64, b: f64, s: f64| ((a - b) / s).powi(2).min(OUTLIER_SIGMAS * OUTLIER_SIGMAS);
                let floor = |s: f64| if s.is_finite() { s.max(MIN_SIGMA) } else { f64::INFINITY };
                let (sp, si) = (floor(lm.rms_photo), floor(lm.rms_ir));
                let zp: f64 = (0..PHOTOS).map(|j| z2(pp[j], raw[photo_at + j], sp)).sum();
                let zi: f64 = (0..IRS).map(|j| z2(pi[j], raw[ir_at + j], si)).sum();
                let want = -0.5 * LANDMARK_WEIGHT * (zp + zi);
                assert_eq!(weigh.loglik(p, p[2].sin_cos()).to_bits(), want.to_bits(), "{p:?}");
                for (j, v) in pp.iter().enumerate() {
                    let z = ((v - raw[photo_at + j]) / sp).abs();
                    clamped += usize::from(z > OUTLIER_SIGMAS);
                    counted += usize::from(z <= OUTLIER_SIGMAS);
                }
            }
        }
        // Both sides of the bands are met (with a light).
        assert!(lm.light.1 == 0.0 || (clamped > 3_000 && counted > 3_000), "{clamped} {counted}");
    }

    /// The light's bearing read from the photoreceptors: the true bearing from the
    /// heading, wherever the light is seen (within 0.15 rad with the readings'
    /// noise: the ring of 6 receptors and their cosine law bias it by up to 0.13);
    /// None where the readings are all 0.
    #[test]
    fn the_light_s_bearing_is_read_from_the_photoreceptors() {
        let (lm, layout) = (landmarks(1.0, 0.01), Layout::seed());
        let photo_at = layout.slice("photo").unwrap().start;
        let mut rng = Rng::new(11);
        let mut worst: f64 = 0.0;
        for _ in 0..500 {
            let truth = [10.0 * rng.uniform(), 10.0 * rng.uniform(), PI * (2.0 * rng.uniform() - 1.0)];
            let (photo, _) = lm.predict(truth);
            let mut raw = vec![0.0; layout.dim()];
            for (j, v) in photo.iter().enumerate() {
                raw[photo_at + j] = v * (1.0 + 0.01 * rng.normal());
            }
            let b = Weigh::new(&lm, &raw).light_bearing.expect("the light is seen");
            let want = (lm.light.0[1] - truth[1]).atan2(lm.light.0[0] - truth[0]) - truth[2];
            worst = worst.max(wrap(b - want).abs());
        }
        assert!(worst < 0.15, "{worst}");
        let dark = vec![0.0; layout.dim()];
        assert!(Weigh::new(&lm, &dark).light_bearing.is_none());
    }

    /// The pairs are standard normal and independent: the first four moments of
    /// each, their correlation, and the share beyond 1.96.
    #[test]
    fn normal_pairs_are_independent_standard_normals() {
        let mut rng = Rng::new(1);
        let n = 400_000;
        let (mut m, mut tail) = ([[0.0; 4]; 2], 0usize);
        let mut cross = 0.0;
        for _ in 0..n {
            let (a, b) = normal_pair(&mut rng);
            for (k, x) in [a, b].into_iter().enumerate() {
                for (p, acc) in m[k].iter_mut().enumerate() {
                    *acc += x.powi(p as i32 + 1) / n as f64;
                }
                tail += usize::from(x.abs() > 1.96);
            }
            cross += a * b / n as f64;
        }
        for mk in m {
            assert!(mk[0].abs() < 0.006 && (mk[1] - 1.0).abs() < 0.008, "{mk:?}");
            assert!(mk[2].abs() < 0.02 && (mk[3] - 3.0).abs() < 0.05, "{mk:?}");
        }
        assert!(cross.abs() < 0.006, "{cross}");
        assert!((tail as f64 / (2 * n) as f64 - 0.05).abs() < 0.002, "{tail}");
    }

    /// The cluster as its definition reads: of the CENTRES heaviest particles, the
    /// one with the most weight within (r, h) by distance and wrapped heading.
    #[test]
    fn the_cluster_is_the_heaviest_neighbourhood_of_the_heaviest_particles() {
        let mut rng = Rng::new(9);
        for trial in 0..50 {
            let n = 40 + 20 * (trial % 10);
            let centre = [5.0 * rng.uniform(), 5.0 * rng.uniform(), PI * (2.0 * rng.uniform() - 1.0)];
            let particles: Vec<[f64; 3]> = (0..n)
                .map(|i| {
                    let s = if i % 3 == 0 { 2.0 } else { 0.2 };
                    [centre[0] + s * rng.normal(), centre[1] + s * rng.normal(), wrap(centre[2] + s * rng.normal())]
                })
                .collect();
            let raw: Vec<f64> = (0..n).map(|_| rng.uniform()).collect();
            let total: f64 = raw.iter().sum();
            let w: Vec<f64> = raw.iter().map(|x| x / total).collect();
            let turn: Vec<(f64, f64)> = particles.iter().map(|p| p[2].sin_cos()).collect();
            let (r, h) = (0.5, 0.4);
            let near =
                |a: &[f64; 3], b: &[f64; 3]| (a[0] - b[0]).hypot(a[1] - b[1]) <= r && wrap(a[2] - b[2]).abs() <= h;
            let mut order: Vec<usize> = (0..n).collect();
            order.sort_by(|a, b| w[*b].total_cmp(&w[*a]).then(a.cmp(b)));
            let (best, i) = order[..CENTRES.min(n)]
                .iter()
                .map(|&i| ((0..n).filter(|&j| near(&particles[i], &particles[j])).map(|j| w[j]).sum::<f64>(), i))
                .fold((0.0, 0), |acc, x| if x.0 > acc.0 { x } else { acc });
            let (pose, weight) = cluster(&particles, &turn, &w, r, h);
            assert!((weight - best).abs() < 1e-12, "{weight} {best}");
            let members: Vec<usize> = (0..n).filter(|&j| near(&particles[i], &particles[j])).collect();
            let tot: f64 = members.iter().map(|&j| w[j]).sum();
            let x = members.iter().map(|&j| w[j] * particles[j][0]).sum::<f64>() / tot;
            let y = members.iter().map(|&j| w[j] * particles[j][1]).sum::<f64>() / tot;
            let s: f64 = members.iter().map(|&j| w[j] * particles[j][2].sin()).sum();
            let c: f64 = members.iter().map(|&j| w[j] * particles[j][2].cos()).sum();
            assert!((pose[0] - x).abs() < 1e-12 && (pose[1] - y).abs() < 1e-12, "{pose:?}");
            assert!(wrap(pose[2] - s.atan2(c)).abs() < 1e-12, "{pose:?}");
        }
    }
}
