//! The route graph: the demonstrations as a graph of places, on which the graph
//! navigator localises itself and plans to the goal it is told, so that it can
//! compose routes that were never demonstrated end to end (docs/memories.md,
//! "The graph navigator").
//!
//! - A node is a step of a demonstration, one every `node_spacing_m` along it,
//!   with where the demonstration's odometry put it (x, y, heading), what it
//!   perceived (scaled) and the speed it was driven at.
//! - An edge runs from each node to the next of its demonstration (cost: the
//!   distance), and from each node to the nearest node of every other
//!   demonstration within `join_radius_m` whose heading differs by at most
//!   `join_heading_rad` (cost: the distance plus `turn_cost_m_per_rad` times
//!   the turn). Those join routes where they cross, merge or share a stretch.
//!   They are geometric, from the recorded positions, not perceptual: a
//!   perceptual look-alike in another part of the arena never becomes an edge.
//! - Told a goal, the cost-to-go of every node is the shortest path to the last
//!   node of a demonstration of the goal's destinations (Dijkstra).

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};

use psdm_core::SimdLevel;

use crate::error::{Result, SimError};
use crate::world::pose::wrap;

/// The graph navigator's settings; every arena uses the same.
#[derive(Clone, Debug, PartialEq)]
pub struct GraphConfig {
    /// One node every this many metres along a demonstration.
    pub node_spacing_m: f64,
    /// Nodes of different demonstrations this close are joined.
    pub join_radius_m: f64,
    /// ... if their headings differ by at most this much.
    pub join_heading_rad: f64,
    /// The cost of a join per radian of turn, in metres.
    pub turn_cost_m_per_rad: f64,
    /// Nodes of different demonstrations this close are joined by a hop through
    /// space no demonstration drove (any headings) ...
    pub hop_radius_m: f64,
    /// ... at this many times the cost of its length.
    pub hop_cost_factor: f64,
    /// No plan passes within this distance of where another destination's
    /// demonstrations ended (its goal ends a trial as a wrong goal).
    pub avoid_radius_m: f64,
    /// How far along the plan the pursuit aims.
    pub lookahead_m: f64,
    /// The localiser's particles.
    pub particles: usize,
    /// A particle is compared with the nodes within this distance ...
    pub match_radius_m: f64,
    /// ... and this heading of it.
    pub match_heading_rad: f64,
    /// The plan is followed when this fraction of the particles' weight lies
    /// within `cluster_radius_m` and `cluster_heading_rad` of the estimate.
    pub confidence: f64,
    pub cluster_radius_m: f64,
    pub cluster_heading_rad: f64,
}

impl Default for GraphConfig {
    fn default() -> Self {
        GraphConfig {
            node_spacing_m: 0.1,
            join_radius_m: 0.3,
            join_heading_rad: 100f64.to_radians(),
            turn_cost_m_per_rad: 0.5,
            hop_radius_m: 1.5,
            hop_cost_factor: 3.0,
            avoid_radius_m: 1.0,
            lookahead_m: 0.5,
            particles: 300,
            match_radius_m: 0.25,
            match_heading_rad: 20f64.to_radians(),
            confidence: 0.5,
            cluster_radius_m: 0.4,
            cluster_heading_rad: 30f64.to_radians(),
        }
    }
}

impl GraphConfig {
    pub fn validate(&self) -> Result<()> {
        let positive = [
            ("graph.node_spacing_m", self.node_spacing_m),
            ("graph.join_radius_m", self.join_radius_m),
            ("graph.join_heading_rad", self.join_heading_rad),
            ("graph.lookahead_m", self.lookahead_m),
            ("graph.hop_radius_m", self.hop_radius_m),
            ("graph.avoid_radius_m", self.avoid_radius_m),
            ("graph.match_radius_m", self.match_radius_m),
            ("graph.match_heading_rad", self.match_heading_rad),
            ("graph.cluster_radius_m", self.cluster_radius_m),
            ("graph.cluster_heading_rad", self.cluster_heading_rad),
        ];
        for (name, v) in positive {
            if !(v > 0.0 && v.is_finite()) {
                return Err(SimError::argument(name, format!("{v}: expected a finite number > 0")));
            }
        }
        if !(self.hop_cost_factor >= 1.0 && self.hop_cost_factor.is_finite()) {
            return Err(SimError::argument(
                "graph.hop_cost_factor",
                format!("{}: expected a finite number >= 1", self.hop_cost_factor),
            ));
        }
        if !(self.turn_cost_m_per_rad >= 0.0 && self.turn_cost_m_per_rad.is_finite()) {
            return Err(SimError::argument(
                "graph.turn_cost_m_per_rad",
                format!("{}: expected a finite number >= 0", self.turn_cost_m_per_rad),
            ));
        }
        if !(self.confidence > 0.0 && self.confidence <= 1.0) {
            return Err(SimError::argument("graph.confidence", format!("{}: expected (0, 1]", self.confidence)));
        }
        if !(1..=100_000).contains(&self.particles) {
            return Err(SimError::argument("graph.particles", format!("{}: expected 1 to 100000", self.particles)));
        }
        Ok(())
    }
}

/// A demonstration as the graph samples it.
pub struct DemoRows<'a> {
    /// Scaled perceptions (T x n) and raw motors (T x 2), row-major.
    pub perception: &'a [f64],
    pub motor: &'a [f64],
    /// Positions (T x 2) and, if known, headings (T).
    pub xy: &'a [f64],
    pub heading: Option<&'a [f64]>,
    pub destination: usize,
}

/// The nodes of a route graph: what a model file stores (the edges are rebuilt).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Nodes {
    /// Position (m) and heading (rad) of each node.
    pub pose: Vec<[f64; 3]>,
    /// Scaled perceptions, `dim` per node.
    pub perception: Vec<f64>,
    /// Values per perception.
    pub dim: usize,
    /// The speed and steering the demonstration was driven with at the node.
    pub motor: Vec<[f64; 2]>,
    /// The demonstration and destination of each node.
    pub demo: Vec<usize>,
    pub destination: Vec<usize>,
}

impl Nodes {
    pub fn len(&self) -> usize {
        self.pose.len()
    }
    pub fn is_empty(&self) -> bool {
        self.pose.is_empty()
    }

    /// The scaled perception of node `u`.
    pub fn perception_of(&self, u: usize) -> &[f64] {
        &self.perception[u * self.dim..(u + 1) * self.dim]
    }

    /// Nodes every `spacing` m along each demonstration, facing the direction to
    /// the next node (the last one, from the one before).
    pub fn sample(demos: &[DemoRows], spacing: f64) -> Nodes {
        let mut out = Nodes::default();
        for (i, d) in demos.iter().enumerate() {
            let steps = d.xy.len() / 2;
            let n = d.perception.len() / steps.max(1);
            out.dim = n;
            let at = |t: usize| [d.xy[2 * t], d.xy[2 * t + 1]];
            let kept = kept_steps(d.xy, spacing);
            for (j, &t) in kept.iter().enumerate() {
                let heading = if j + 1 < kept.len() {
                    let (a, b) = (at(t), at(kept[j + 1]));
                    (b[1] - a[1]).atan2(b[0] - a[0])
                } else if j > 0 {
                    let (a, b) = (at(kept[j - 1]), at(t));
                    (b[1] - a[1]).atan2(b[0] - a[0])
                } else {
                    0.0
                };
                out.pose.push([at(t)[0], at(t)[1], heading]);
                out.perception.extend_from_slice(&d.perception[t * n..(t + 1) * n]);
                out.motor.push([d.motor[2 * t], d.motor[2 * t + 1]]);
                out.demo.push(i);
                out.destination.push(d.destination);
            }
        }
        out
    }

    /// The recorded heading of the step of every node [`Self::sample`] makes, in
    /// its order; None unless every demonstration has its headings. The nodes'
    /// own headings, the direction of travel, are what the graph joins and
    /// matches; the sensors face the robot's heading, which on a curve is a few
    /// degrees off it (median 3, 90th percentile 9 on the example aliasing
    /// arena), and the landmarks' fit needs that heading.
    pub fn facings(demos: &[DemoRows], spacing: f64) -> Option<Vec<f64>> {
        let mut out = Vec::new();
        for d in demos {
            let h = d.heading?;
            out.extend(kept_steps(d.xy, spacing).into_iter().map(|t| h[t]));
        }
        Some(out)
    }
}

/// The steps of a demonstration (positions T x 2) that become nodes: the first,
/// then each one at least `spacing` from the last kept.
fn kept_steps(xy: &[f64], spacing: f64) -> Vec<usize> {
    let at = |t: usize| [xy[2 * t], xy[2 * t + 1]];
    let mut kept: Vec<usize> = Vec::new();
    for t in 0..xy.len() / 2 {
        match kept.last() {
            Some(&l) if dist(at(l), at(t)) < spacing => {}
            _ => kept.push(t),
        }
    }
    kept
}

/// The distance of two points (a square root: hypot's care for overflow costs
/// four times as much, and positions are metres).
fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (a[0] - b[0], a[1] - b[1]);
    (dx * dx + dy * dy).sqrt()
}

/// The distance from `p` to the segment from `a` to `b`.
fn segment_dist(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 { (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0) } else { 0.0 };
    dist(p, [a[0] + t * dx, a[1] + t * dy])
}

/// The route graph over its nodes, with a grid of them for lookups by position.
#[derive(Clone, Debug)]
pub struct RouteGraph {
    pub nodes: Nodes,
    pub config: GraphConfig,
    /// Out-edges of every node: (node, cost).
    edges: Vec<Vec<(usize, f64)>>,
    cell: f64,
    grid: HashMap<(i64, i64), Vec<usize>>,
    /// The nodes by position (cells of `match_radius_m` over the nodes' box) and
    /// heading (bins of `match_heading_rad`), as offsets into `match_nodes`: what
    /// the localiser compares a particle with.
    match_start: Vec<usize>,
    match_nodes: Vec<usize>,
    /// The poses of `match_nodes`, in the same order (read in a row, not by index).
    match_pose: Vec<[f64; 3]>,
    /// The scaled perceptions of `match_nodes`, in the same order, `nodes.dim` each.
    match_perception: Vec<f64>,
    match_dims: [i64; 3],
    /// Steering per unit of path curvature, fitted on the demonstrations.
    steer_per_curvature: f64,
    bounds: [f64; 4],
}

impl RouteGraph {
    pub fn new(nodes: Nodes, config: GraphConfig) -> Result<RouteGraph> {
        config.validate()?;
        let k = nodes.len();
        if k < 2
            || nodes.dim == 0
            || nodes.perception.len() != k * nodes.dim
            || nodes.motor.len() != k
            || nodes.demo.len() != k
            || nodes.destination.len() != k
        {
            return Err(SimError::argument(
                "graph",
                format!("{k} nodes with inconsistent fields; expected at least 2 with one value of each per node"),
            ));
        }
        if nodes.pose.iter().flatten().chain(&nodes.perception).any(|v| !v.is_finite()) {
            return Err(SimError::argument("graph", "a node's pose or perception is not finite"));
        }
        let cell = config.join_radius_m.max(config.match_radius_m).max(config.cluster_radius_m);
        let mut grid: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
        for (u, p) in nodes.pose.iter().enumerate() {
            grid.entry(key(p[0], p[1], cell)).or_default().push(u);
        }
        let mut g = RouteGraph {
            nodes,
            config,
            edges: vec![Vec::new(); k],
            cell,
            grid,
            match_start: Vec::new(),
            match_nodes: Vec::new(),
            match_pose: Vec::new(),
            match_perception: Vec::new(),
            match_dims: [0; 3],
            steer_per_curvature: 0.0,
            bounds: [f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY],
        };
        for p in &g.nodes.pose {
            g.bounds = [g.bounds[0].min(p[0]), g.bounds[1].min(p[1]), g.bounds[2].max(p[0]), g.bounds[3].max(p[1])];
        }
        g.build_match_grid();
        g.build_edges();
        g.steer_per_curvature = g.fit_steering();
        Ok(g)
    }

    fn build_match_grid(&mut self) {
        let (cell, bin) = (self.config.match_radius_m, self.config.match_heading_rad);
        let bins = (std::f64::consts::TAU / bin).floor().max(1.0) as i64;
        let nx = ((self.bounds[2] - self.bounds[0]) / cell).floor() as i64 + 1;
        let ny = ((self.bounds[3] - self.bounds[1]) / cell).floor() as i64 + 1;
        self.match_dims = [nx, ny, bins];
        let mut cells: Vec<Vec<usize>> = vec![Vec::new(); (nx * ny * bins) as usize];
        for (u, p) in self.nodes.pose.iter().enumerate() {
            let (i, j) = (self.match_index(p[0], 0), self.match_index(p[1], 1));
            cells[((i * ny + j) * bins + heading_bin(p[2], bins)) as usize].push(u);
        }
        self.match_start = Vec::with_capacity(cells.len() + 1);
        self.match_nodes = Vec::with_capacity(self.nodes.len());
        for c in &cells {
            self.match_start.push(self.match_nodes.len());
            self.match_nodes.extend_from_slice(c);
        }
        self.match_start.push(self.match_nodes.len());
        self.match_pose = self.match_nodes.iter().map(|&u| self.nodes.pose[u]).collect();
        self.match_perception = self.match_nodes.iter().flat_map(|&u| self.nodes.perception_of(u)).copied().collect();
    }

    /// The match grid's column (axis 0) or row (axis 1) of coordinate `v`, clamped
    /// to the grid (floor is monotone: an interval's ends bound its cells).
    fn match_index(&self, v: f64, axis: usize) -> i64 {
        let i = ((v - self.bounds[axis]) / self.config.match_radius_m).floor();
        if i > 0.0 { (i as i64).min(self.match_dims[axis] - 1) } else { 0 }
    }

    fn build_edges(&mut self) {
        let c = &self.config;
        let k = self.nodes.len();
        let mut edges = vec![Vec::new(); k];
        for u in 0..k {
            let pu = self.nodes.pose[u];
            if u + 1 < k && self.nodes.demo[u + 1] == self.nodes.demo[u] {
                let pv = self.nodes.pose[u + 1];
                edges[u].push((u + 1, dist([pu[0], pu[1]], [pv[0], pv[1]])));
            }
            // The cheapest join (or else hop) to every other demonstration.
            let mut best: HashMap<usize, (f64, usize)> = HashMap::new();
            for v in self.within(pu[0], pu[1], c.hop_radius_m.max(c.join_radius_m)) {
                let dv = self.nodes.demo[v];
                if dv == self.nodes.demo[u] {
                    continue;
                }
                let pv = self.nodes.pose[v];
                let d = dist([pu[0], pu[1]], [pv[0], pv[1]]);
                let turn = wrap(pv[2] - pu[2]).abs();
                let cost = if d <= c.join_radius_m && turn <= c.join_heading_rad {
                    d + c.turn_cost_m_per_rad * turn
                } else if d <= c.hop_radius_m {
                    // Turn toward v, drive straight to it, turn to its heading.
                    let dir = (pv[1] - pu[1]).atan2(pv[0] - pu[0]);
                    let turns = wrap(dir - pu[2]).abs() + wrap(pv[2] - dir).abs();
                    c.hop_cost_factor * d + c.turn_cost_m_per_rad * turns
                } else {
                    continue;
                };
                let e = best.entry(dv).or_insert((f64::INFINITY, v));
                if (cost, v) < (e.0, e.1) {
                    *e = (cost, v);
                }
            }
            let mut joins: Vec<(usize, f64)> = best.into_values().map(|(cost, v)| (v, cost)).collect();
            joins.sort_by_key(|&(v, _)| v);
            edges[u].extend(joins);
        }
        self.edges = edges;
    }

    /// Least squares of the demonstrated steering on the path's curvature at each
    /// node: the gain of the pursuit, learned from the demonstrations.
    fn fit_steering(&self) -> f64 {
        let (mut sxy, mut sxx) = (0.0, 0.0);
        let p = &self.nodes.pose;
        for u in 1..self.nodes.len() {
            if self.nodes.demo[u - 1] != self.nodes.demo[u] {
                continue;
            }
            let ds = dist([p[u][0], p[u][1]], [p[u - 1][0], p[u - 1][1]]);
            if ds <= 0.0 {
                continue;
            }
            let kappa = wrap(p[u][2] - p[u - 1][2]) / ds;
            sxy += kappa * self.nodes.motor[u][1];
            sxx += kappa * kappa;
        }
        if sxx > 0.0 { sxy / sxx } else { 0.0 }
    }

    /// Steering per unit of curvature that the demonstrations show.
    pub fn steer_per_curvature(&self) -> f64 {
        self.steer_per_curvature
    }

    /// The nodes in the grid cells around (x, y) (within one cell).
    pub fn near(&self, x: f64, y: f64) -> impl Iterator<Item = usize> + '_ {
        let (i, j) = key(x, y, self.cell);
        (-1..=1).flat_map(move |di| {
            (-1..=1).flat_map(move |dj| self.grid.get(&(i + di, j + dj)).into_iter().flatten().copied())
        })
    }

    /// The nodes within `match_radius_m` and `match_heading_rad` of `pose`. The
    /// grid's cells are the radius wide and its heading bins the heading: the cells
    /// that meet the disc and the bins that meet the arc are scanned, each in a row
    /// of `match_pose`.
    pub fn matching(&self, pose: [f64; 3], mut each: impl FnMut(usize)) {
        self.scan_matching(pose, |k| each(self.match_nodes[k]));
    }

    /// The squared distances of `perception` to every node's, in the match
    /// order ([`Self::match_node`] names the node at a place), by the per-CPU
    /// distance loop.
    pub fn match_distances(&self, perception: &[f64], out: &mut Vec<f64>) {
        out.resize(self.match_nodes.len(), 0.0);
        SimdLevel::detect().distances(&self.match_perception, self.nodes.dim, perception, out);
    }

    /// The node at place `k` of the match order.
    pub fn match_node(&self, k: usize) -> usize {
        self.match_nodes[k]
    }

    /// The least of `d2` (in the match order, [`Self::match_distances`]) over the
    /// nodes [`Self::matching`] `pose`; infinite for none.
    pub fn least_matching(&self, pose: [f64; 3], d2: &[f64]) -> f64 {
        let mut best = f64::INFINITY;
        // A place no nearer in perception than the best so far cannot lower it:
        // its position and heading go untested (the same least value).
        self.match_ranges(pose, |from, to| {
            for (k, q) in (from..to).zip(&self.match_pose[from..to]) {
                if d2[k] < best && self.matches(q, pose) {
                    best = d2[k];
                }
            }
        });
        best
    }

    /// [`Self::matching`] by places in the match order.
    fn scan_matching(&self, pose: [f64; 3], mut each: impl FnMut(usize)) {
        self.match_ranges(pose, |from, to| {
            for (k, q) in (from..to).zip(&self.match_pose[from..to]) {
                if self.matches(q, pose) {
                    each(k);
                }
            }
        });
    }

    /// Whether a node at `q` matches `pose`: within `match_radius_m` and
    /// `match_heading_rad` of it.
    #[inline]
    fn matches(&self, q: &[f64; 3], pose: [f64; 3]) -> bool {
        let (r, h) = (self.config.match_radius_m, self.config.match_heading_rad);
        let (dx, dy) = (q[0] - pose[0], q[1] - pose[1]);
        dx * dx + dy * dy <= r * r && angle(q[2], pose[2]) <= h
    }

    /// The ranges of the match order whose cells meet the disc of the match
    /// radius around `pose` and whose heading bins meet the arc of the match
    /// heading: where [`Self::matching`] looks.
    fn match_ranges(&self, pose: [f64; 3], mut scan: impl FnMut(usize, usize)) {
        let (r, h) = (self.config.match_radius_m, self.config.match_heading_rad);
        let [_, ny, bins] = self.match_dims;
        let cell = r;
        // The bins from lo to hi (cyclically) hold every heading within h (a
        // margin for the rounding); the whole circle where the arc nearly is one.
        let (lo, hi) = if 2.0 * (h + SLACK) + std::f64::consts::TAU / bins as f64 >= std::f64::consts::TAU {
            (0, bins - 1)
        } else {
            (heading_bin(pose[2] - h - SLACK, bins), heading_bin(pose[2] + h + SLACK, bins))
        };
        let reach = (r + SLACK) * (r + SLACK);
        for i in self.match_index(pose[0] - r, 0)..=self.match_index(pose[0] + r, 0) {
            // How far the cell's column lies from the pose, along x.
            let x0 = self.bounds[0] + i as f64 * cell;
            let gx = (x0 - pose[0]).max(pose[0] - (x0 + cell)).max(0.0);
            for j in self.match_index(pose[1] - r, 1)..=self.match_index(pose[1] + r, 1) {
                let y0 = self.bounds[1] + j as f64 * cell;
                let gy = (y0 - pose[1]).max(pose[1] - (y0 + cell)).max(0.0);
                if gx * gx + gy * gy > reach {
                    continue;
                }
                let base = ((i * ny + j) * bins) as usize;
                let at = |b: i64| self.match_start[base + b as usize];
                if lo <= hi {
                    scan(at(lo), at(hi + 1));
                } else {
                    scan(at(lo), at(bins));
                    scan(at(0), at(hi + 1));
                }
            }
        }
    }

    /// The nodes in the grid cells that reach within `r` of (x, y).
    pub fn within(&self, x: f64, y: f64, r: f64) -> impl Iterator<Item = usize> + '_ {
        let (i, j) = key(x, y, self.cell);
        let k = (r / self.cell).ceil() as i64;
        (-k..=k).flat_map(move |di| {
            (-k..=k).flat_map(move |dj| self.grid.get(&(i + di, j + dj)).into_iter().flatten().copied())
        })
    }

    /// The box the nodes lie in (x0, y0, x1, y1).
    pub fn bounds(&self) -> [f64; 4] {
        self.bounds
    }

    pub fn edges(&self, u: usize) -> &[(usize, f64)] {
        &self.edges[u]
    }

    pub fn perception(&self, u: usize) -> &[f64] {
        self.nodes.perception_of(u)
    }

    /// The cost-to-go of every node to the last node of a demonstration of one of
    /// `destinations` (infinite where none can be reached), over paths that keep
    /// `avoid_radius_m` from `avoid` (where the other destinations' demonstrations
    /// ended).
    pub fn cost_to_go(&self, destinations: &[usize], avoid: &[[f64; 2]]) -> Vec<f64> {
        let k = self.nodes.len();
        let r = self.config.avoid_radius_m;
        let blocked: Vec<bool> = (0..k)
            .map(|u| {
                let p = self.nodes.pose[u];
                !destinations.contains(&self.nodes.destination[u]) && avoid.iter().any(|a| dist(*a, [p[0], p[1]]) < r)
            })
            .collect();
        let mut reverse = vec![Vec::new(); k];
        for u in 0..k {
            for &(v, c) in &self.edges[u] {
                reverse[v].push((u, c));
            }
        }
        let mut ctg = vec![f64::INFINITY; k];
        let mut heap = BinaryHeap::new();
        for u in 0..k {
            let last = u + 1 == k || self.nodes.demo[u + 1] != self.nodes.demo[u];
            if last && destinations.contains(&self.nodes.destination[u]) {
                ctg[u] = 0.0;
                heap.push(Reverse((0u64, u)));
            }
        }
        while let Some(Reverse((bits, u))) = heap.pop() {
            let c = f64::from_bits(bits);
            if c > ctg[u] {
                continue;
            }
            for &(w, e) in &reverse[u] {
                if blocked[w] {
                    continue;
                }
                let nc = c + e;
                if nc < ctg[w] {
                    ctg[w] = nc;
                    // Non-negative costs order as their bit patterns.
                    heap.push(Reverse((nc.to_bits(), w)));
                }
            }
        }
        ctg
    }

    /// The node to start the plan from at `pose`: the one within the cluster
    /// limits of it with the least cost-to-go plus twice the distance to it.
    pub fn entry(&self, pose: [f64; 3], ctg: &[f64]) -> Option<usize> {
        let c = &self.config;
        let mut best: Option<(f64, usize)> = None;
        for u in self.near(pose[0], pose[1]) {
            let p = self.nodes.pose[u];
            let d = dist([p[0], p[1]], [pose[0], pose[1]]);
            if d > c.cluster_radius_m || wrap(p[2] - pose[2]).abs() > 2.0 * c.cluster_heading_rad || !ctg[u].is_finite()
            {
                continue;
            }
            let score = ctg[u] + 2.0 * d;
            if best.is_none_or(|(s, b)| (score, u) < (s, b)) {
                best = Some((score, u));
            }
        }
        best.map(|(_, u)| u)
    }

    /// Off the routes at `pose`: the node that costs least to reach and go on
    /// from, hop_cost_factor times the straight distance to it plus its cost-to-go,
    /// of those whose straight line from `pose` comes no nearer any point of
    /// `avoid` than `avoid_radius_m` or than `pose` is (the ends of the other
    /// destinations' demonstrations: their goals end a trial as a wrong goal);
    /// of every node where none does.
    pub fn approach(&self, pose: [f64; 3], ctg: &[f64], avoid: &[[f64; 2]]) -> Option<usize> {
        let here = [pose[0], pose[1]];
        let clear: Vec<f64> = avoid.iter().map(|a| dist(*a, here).min(self.config.avoid_radius_m)).collect();
        let keeps_clear = |u: usize| {
            let p = self.nodes.pose[u];
            avoid.iter().zip(&clear).all(|(a, &c)| segment_dist(here, [p[0], p[1]], *a) >= c)
        };
        self.approach_among(pose, ctg, keeps_clear).or_else(|| self.approach_among(pose, ctg, |_| true))
    }

    /// The least (cost, node) of the nodes `keep` accepts. A node whose cost's
    /// lower bound (the larger of |dx| and |dy| for the distance) already exceeds
    /// the best so far is passed over, and `keep` is asked only of a node that
    /// would be the best: the same node as a scan of them all, far cheaper.
    fn approach_among(&self, pose: [f64; 3], ctg: &[f64], keep: impl Fn(usize) -> bool) -> Option<usize> {
        let f = self.config.hop_cost_factor;
        let mut best: Option<(f64, usize)> = None;
        for (u, p) in self.nodes.pose.iter().enumerate() {
            if !ctg[u].is_finite() {
                continue;
            }
            if let Some((b, _)) = best
                && f * (p[0] - pose[0]).abs().max((p[1] - pose[1]).abs()) + ctg[u] > b
            {
                continue;
            }
            let cost = f * dist([p[0], p[1]], [pose[0], pose[1]]) + ctg[u];
            let better = best.is_none_or(|(b, v)| cost.total_cmp(&b).then(u.cmp(&v)).is_lt());
            if better && keep(u) {
                best = Some((cost, u));
            }
        }
        best.map(|(_, u)| u)
    }

    /// The plan from node `u`: the nodes the shortest path passes, up to
    /// `lookahead_m` along it (at least one step, unless `u` is a goal node).
    pub fn plan(&self, u: usize, ctg: &[f64], length_m: f64) -> Vec<usize> {
        let mut path = vec![u];
        let mut along = 0.0;
        let mut v = u;
        while along < length_m && path.len() < 10_000 {
            let next = self.edges[v]
                .iter()
                .filter(|&&(w, _)| ctg[w].is_finite())
                .min_by(|a, b| (a.1 + ctg[a.0]).total_cmp(&(b.1 + ctg[b.0])).then(a.0.cmp(&b.0)));
            let Some(&(w, _)) = next else { break };
            if ctg[w] >= ctg[v] {
                break;
            }
            let (a, b) = (self.nodes.pose[v], self.nodes.pose[w]);
            along += dist([a[0], a[1]], [b[0], b[1]]);
            path.push(w);
            v = w;
        }
        path
    }
}

/// A margin (m, rad) for the rounding of the match grid's bounds.
const SLACK: f64 = 1e-9;

/// The bin (of `bins` over the circle) of a heading in (-pi, pi].
fn heading_bin(h: f64, bins: i64) -> i64 {
    let t = (h + std::f64::consts::PI) / std::f64::consts::TAU;
    ((t * bins as f64).floor() as i64).rem_euclid(bins)
}

fn key(x: f64, y: f64, cell: f64) -> (i64, i64) {
    ((x / cell).floor() as i64, (y / cell).floor() as i64)
}

/// |a - b| for headings in [-pi, pi], wrapped to [0, pi].
fn angle(a: f64, b: f64) -> f64 {
    let d = (a - b).abs();
    if d > std::f64::consts::PI { std::f64::consts::TAU - d } else { d }
}
