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

use psdm_core::rng::Rng;

use crate::navigator::destination::sq_dist;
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
/// How far beyond the nodes' box a pose may be, each way (m).
const WIDEN_M: f64 = 2.0;
/// The weight of each reading's evidence from the landmarks: their model errors
/// (no occlusion, the fitted positions) are shared by the readings of a pose.
const LANDMARK_WEIGHT: f64 = 0.3;
/// A reading the landmarks miss by more than this many sigmas counts as this many
/// (an occluded source, a field of view's edge: what the model leaves out).
const OUTLIER_SIGMAS: f64 = 3.0;
/// The least residual sigma of the landmarks' fit (perception units).
const MIN_SIGMA: f64 = 0.02;
/// The particle filter.
#[derive(Clone, Debug)]
pub struct Localiser {
    particles: Vec<[f64; 3]>,
    loglik: Vec<f64>,
    /// Each particle's log-weight since the last resampling.
    logw: Vec<f64>,
    rng: Rng,
    w_slow: f64,
    w_fast: f64,
    /// The estimate after the last step, and the weight within its cluster.
    estimate: Option<([f64; 3], f64)>,
    /// The step's squared distances of the perception to the nodes', each
    /// computed the first time a particle looks at its node.
    d2: NodeDistances,
}

/// Squared perception distances to the nodes, each computed at most once per
/// step and only where asked (the same value as computing every one).
#[derive(Clone, Debug, Default)]
struct NodeDistances {
    value: Vec<f64>,
    /// The step each value was computed at.
    at: Vec<u32>,
    step: u32,
}

impl NodeDistances {
    /// A new step: every value is stale.
    fn start(&mut self, nodes: usize) {
        if self.at.len() != nodes || self.step == u32::MAX {
            (self.value, self.at, self.step) = (vec![0.0; nodes], vec![0; nodes], 0);
        }
        self.step += 1;
    }

    fn get(&mut self, graph: &RouteGraph, perception: &[f64], u: usize) -> f64 {
        if self.at[u] != self.step {
            (self.value[u], self.at[u]) = (sq_dist(perception, graph.perception(u)), self.step);
        }
        self.value[u]
    }

    /// Every node's value.
    fn all(&mut self, graph: &RouteGraph, perception: &[f64]) -> &[f64] {
        for u in 0..self.value.len() {
            self.get(graph, perception, u);
        }
        &self.value
    }
}

impl Localiser {
    pub fn new(graph: &RouteGraph) -> Localiser {
        let mut l = Localiser {
            particles: Vec::new(),
            loglik: Vec::new(),
            logw: Vec::new(),
            rng: Rng::new(SEED),
            w_slow: 0.0,
            w_fast: 0.0,
            estimate: None,
            d2: NodeDistances::default(),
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

    /// The particles' weights, summing to 1.
    pub fn weights(&self) -> Vec<f64> {
        let top = self.logw.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let w: Vec<f64> = self.logw.iter().map(|l| (l - top).exp()).collect();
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
        for p in self.particles.iter_mut() {
            let (a, b) = normal_pair(rng);
            let (f, l, t) = match odometry {
                Some([f, l, t]) => (f * (1.0 + 0.05 * a), l, t + turn_sd * b),
                // No odometry: a random walk of 0.03 m forward and 0.05 rad.
                None => (0.03 * a, 0.0, 0.05 * b),
            };
            let (x, y) = normal_pair(rng);
            let (s, c) = p[2].sin_cos();
            p[0] += c * f - s * l + 0.005 * x;
            p[1] += s * f + c * l + 0.005 * y;
            p[2] = wrap(p[2] + t);
        }
        let unknown = -0.5 * UNKNOWN_SIGMAS * UNKNOWN_SIGMAS;
        let c = &graph.config;
        self.loglik.resize(self.particles.len(), 0.0);
        let weigh = landmarks.map(|l| Weigh::new(l, raw));
        // The perception's squared distance to the nodes the particles match.
        self.d2.start(graph.nodes.len());
        for (p, ll) in self.particles.iter().zip(self.loglik.iter_mut()) {
            let mut best = f64::INFINITY;
            graph.matching(*p, |u| best = best.min(self.d2.get(graph, perception, u)));
            // The appearance along the routes, relative to a pose off them.
            let appearance = if best.is_finite() {
                let z = (best.sqrt() / tau).min(WORST_SIGMAS);
                -0.5 * z * z - unknown
            } else {
                0.0
            };
            *ll = appearance + weigh.as_ref().map_or(0.0, |w| w.loglik(*p));
        }
        // The mean likelihood of this step under the weights so far (augmented MCL).
        self.logw.resize(self.particles.len(), 0.0);
        let lw_top = self.logw.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let prior: Vec<f64> = self.logw.iter().map(|l| (l - lw_top).exp()).collect();
        let prior_total: f64 = prior.iter().sum();
        let mean = (prior.iter().zip(&self.loglik).map(|(p, l)| p * l.exp()).sum::<f64>() / prior_total).max(1e-300);
        for (lw, ll) in self.logw.iter_mut().zip(&self.loglik) {
            *lw += ll;
        }
        let top = self.logw.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let w: Vec<f64> = self.logw.iter().map(|l| (l - top).exp()).collect();
        let total: f64 = w.iter().sum();
        if self.w_slow == 0.0 {
            self.w_slow = mean;
            self.w_fast = mean;
        } else {
            self.w_slow += 0.05 * (mean - self.w_slow);
            self.w_fast += 0.5 * (mean - self.w_fast);
        }
        let w: Vec<f64> = w.iter().map(|x| x / total).collect();
        self.estimate = Some(cluster(&self.particles, &w, c.cluster_radius_m, c.cluster_heading_rad));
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
        let mut next = systematic(&self.particles, &w, n - m, self.rng.uniform());
        if m / 2 > 0 {
            let mut d2 = std::mem::take(&mut self.d2);
            next.extend(self.fresh(graph, d2.all(graph, perception), m / 2));
            self.d2 = d2;
        }
        next.extend(self.fresh_anywhere(graph, weigh.as_ref(), m - m / 2));
        self.particles = next;
        self.logw = vec![0.0; self.particles.len()];
    }

    /// `m` particles: of 10 m poses drawn uniformly (at most as many as the
    /// configured particles), those the landmarks explain best (without
    /// landmarks, the first m).
    fn fresh_anywhere(&mut self, graph: &RouteGraph, weigh: Option<&Weigh>, m: usize) -> Vec<[f64; 3]> {
        let draws = (10 * m).min(graph.config.particles).max(m);
        let mut cands: Vec<(f64, [f64; 3])> = (0..draws)
            .map(|_| {
                let p = uniform_pose(&mut self.rng, graph.bounds());
                (weigh.map_or(0.0, |w| w.loglik(p)), p)
            })
            .collect();
        cands.sort_by(|a, b| b.0.total_cmp(&a.0));
        cands.into_iter().take(m).map(|(_, p)| p).collect()
    }

    /// `m` particles at the nodes whose perceptions are nearest (`d2`: the squared
    /// distance of every node's).
    fn fresh(&mut self, graph: &RouteGraph, d2: &[f64], m: usize) -> Vec<[f64; 3]> {
        if m == 0 {
            return Vec::new();
        }
        let k = graph.nodes.len();
        let mut d: Vec<(f64, usize)> = d2.iter().copied().zip(0..k).collect();
        let pool = (4 * m).min(k);
        d.select_nth_unstable_by(pool - 1, |a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        d.truncate(pool);
        d.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        (0..m)
            .map(|_| {
                let u = d[self.rng.below(pool as u64) as usize].1;
                let q = graph.nodes.pose[u];
                [
                    q[0] + 0.05 * self.rng.normal(),
                    q[1] + 0.05 * self.rng.normal(),
                    wrap(q[2] + 0.05 * self.rng.normal()),
                ]
            })
            .collect()
    }
}

/// `count` particles drawn by systematic resampling with weights `w` (summing to 1).
fn systematic(particles: &[[f64; 3]], w: &[f64], count: usize, u0: f64) -> Vec<[f64; 3]> {
    let mut out = Vec::with_capacity(particles.len());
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
        out.push(particles[i]);
    }
    out
}

/// Two independent standard normals from one Box-Muller draw.
fn normal_pair(rng: &mut Rng) -> (f64, f64) {
    let u1 = 1.0 - rng.uniform();
    let u2 = rng.uniform();
    let r = (-2.0 * u1.ln()).sqrt();
    let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
    (r * c, r * s)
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
    photo: [f64; PHOTOS],
    ir: [f64; IRS],
    sigma: (f64, f64),
}

impl<'a> Weigh<'a> {
    fn new(landmarks: &'a Landmarks, raw: &[f64]) -> Weigh<'a> {
        let floor = |s: f64| if s.is_finite() { s.max(MIN_SIGMA) } else { f64::INFINITY };
        let (photo, ir) = landmarks.model.split(raw);
        Weigh { landmarks, photo, ir, sigma: (floor(landmarks.rms_photo), floor(landmarks.rms_ir)) }
    }

    fn loglik(&self, p: [f64; 3]) -> f64 {
        let (photo, ir) = self.landmarks.predict(p);
        let z2 = |a: &f64, b: &f64, s: f64| ((a - b) / s).powi(2).min(OUTLIER_SIGMAS * OUTLIER_SIGMAS);
        let zp: f64 = photo.iter().zip(&self.photo).map(|(a, b)| z2(a, b, self.sigma.0)).sum();
        let zi: f64 = ir.iter().zip(&self.ir).map(|(a, b)| z2(a, b, self.sigma.1)).sum();
        -0.5 * LANDMARK_WEIGHT * (zp + zi)
    }
}

/// Candidates for the centre of the densest cluster: the heaviest particles.
const CENTRES: usize = 32;

/// The densest cluster: of the CENTRES heaviest particles, the one with the most
/// weight within (r, h) of it, and the weighted mean pose of that neighbourhood;
/// with the weight in it.
fn cluster(particles: &[[f64; 3]], w: &[f64], r: f64, h: f64) -> ([f64; 3], f64) {
    let r2 = r * r;
    let near = |a: &[f64; 3], b: &[f64; 3]| {
        let (dx, dy) = (a[0] - b[0], a[1] - b[1]);
        dx * dx + dy * dy <= r2 && wrap(a[2] - b[2]).abs() <= h
    };
    // The CENTRES heaviest, heaviest first (the first on a tie).
    let heavier = |a: &usize, b: &usize| w[*b].total_cmp(&w[*a]).then(a.cmp(b));
    let mut order: Vec<usize> = (0..particles.len()).collect();
    if order.len() > CENTRES {
        order.select_nth_unstable_by(CENTRES - 1, heavier);
        order.truncate(CENTRES);
    }
    order.sort_by(heavier);
    let mut best = (0.0, 0);
    for &i in &order {
        let a = &particles[i];
        let s: f64 = particles.iter().zip(w).filter(|(b, _)| near(a, b)).map(|(_, x)| x).sum();
        if s > best.0 {
            best = (s, i);
        }
    }
    let centre = particles[best.1];
    let (mut x, mut y, mut sx, mut cx, mut tot) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (b, &wi) in particles.iter().zip(w) {
        if near(&centre, b) {
            x += wi * b[0];
            y += wi * b[1];
            sx += wi * b[2].sin();
            cx += wi * b[2].cos();
            tot += wi;
        }
    }
    if tot <= 0.0 {
        return (centre, 0.0);
    }
    ([x / tot, y / tot, sx.atan2(cx)], best.0)
}
