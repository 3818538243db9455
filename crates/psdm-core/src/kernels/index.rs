//! An exact spatial index over fixed addresses (a k-d tree), for recall: it finds
//! the nearest address and then every address whose saliency survives the cut
//! ([`crate::kernels::saliency::CUT`]), without computing the distance to the others.
//!
//! Exact means the same set and the same values as a full scan. Distances of the
//! points visited are computed by the scan's own loop (a leaf's rows are
//! contiguous: `simd::Level::distances`, the per-CPU loop over them), so the
//! smallest is the scan's; a subtree is skipped only when the squared distance
//! from the query to its bounding box, less a margin far above its rounding
//! error (1e-9 relative), already exceeds the bound. Every skipped address then
//! has a true squared distance beyond the bound, so its weight is exactly 0 in
//! the full scan too (tested against it).

use std::sync::{Arc, OnceLock};

use crate::kernels::saliency::{CUT, weight};
use crate::kernels::simd::Level;

/// Whether recall may use an index (`PSDM_INDEX=off` forces the full scan, for
/// benchmarks and tests; the results are the same bits either way).
pub fn allowed() -> bool {
    static ALLOWED: OnceLock<bool> = OnceLock::new();
    *ALLOWED.get_or_init(|| std::env::var("PSDM_INDEX").map_or(true, |v| v != "off"))
}

/// Below this many rows a full scan is as fast as the index.
pub(crate) const MIN_ROWS: usize = 1024;

/// The index of a memory's rows, built at their first lookup after they stop
/// moving and shared (an `Arc`) by every copy made after that; the memory replaces
/// it with an empty one when the rows move. None below [`MIN_ROWS`] rows or with
/// `PSDM_INDEX=off`.
#[derive(Clone, Debug, Default)]
pub(crate) struct LazyIndex(OnceLock<Option<Arc<KdTree>>>);

impl LazyIndex {
    /// The index over `rows` (n values each), built at the first call.
    pub(crate) fn get(&self, rows: &[f64], n: usize) -> Option<&KdTree> {
        let m = rows.len() / n.max(1);
        self.0.get_or_init(|| (m >= MIN_ROWS && allowed()).then(|| Arc::new(KdTree::new(rows, n)))).as_deref()
    }

    /// Whether a lookup has built (or declined to build) the index yet.
    pub(crate) fn is_built(&self) -> bool {
        self.0.get().is_some()
    }

    /// Whether this and `other` share one built index (tests).
    #[cfg(test)]
    pub(crate) fn shared_with(&self, other: &LazyIndex) -> bool {
        matches!((self.0.get(), other.0.get()), (Some(Some(a)), Some(Some(b))) if Arc::ptr_eq(a, b))
    }
}

/// Addresses per leaf.
const LEAF: usize = 16;
/// The relative margin by which a box's distance must exceed a bound to be skipped.
const MARGIN: f64 = 1e-9;

#[derive(Clone, Debug)]
struct Node {
    /// The addresses of this node: `order[lo..hi]`, `pts` rows lo..hi.
    lo: usize,
    hi: usize,
    /// Children (None: a leaf).
    kids: Option<(usize, usize)>,
}

/// A k-d tree over m addresses of n values.
#[derive(Clone, Debug)]
pub struct KdTree {
    n: usize,
    /// The original index of each row of `pts`.
    order: Vec<usize>,
    /// The addresses, rows permuted so that each node's rows are contiguous.
    pts: Vec<f64>,
    nodes: Vec<Node>,
    /// Per node: n minima, then n maxima.
    boxes: Vec<f64>,
}

impl KdTree {
    /// The tree over `w` (m x n, row-major).
    pub fn new(w: &[f64], n: usize) -> KdTree {
        let m = w.len() / n.max(1);
        let mut order: Vec<usize> = (0..m).collect();
        let mut t = KdTree { n, order: Vec::new(), pts: Vec::new(), nodes: Vec::new(), boxes: Vec::new() };
        t.build(w, &mut order, 0, m);
        t.pts = order.iter().flat_map(|&j| w[j * n..(j + 1) * n].iter().copied()).collect();
        t.order = order;
        t
    }

    fn build(&mut self, w: &[f64], order: &mut [usize], lo: usize, hi: usize) -> usize {
        let n = self.n;
        let id = self.nodes.len();
        self.nodes.push(Node { lo, hi, kids: None });
        let (mut mins, mut maxs) = (vec![f64::INFINITY; n], vec![f64::NEG_INFINITY; n]);
        for &j in &order[lo..hi] {
            for c in 0..n {
                mins[c] = mins[c].min(w[j * n + c]);
                maxs[c] = maxs[c].max(w[j * n + c]);
            }
        }
        let split = (0..n).max_by(|&a, &b| (maxs[a] - mins[a]).total_cmp(&(maxs[b] - mins[b])));
        self.boxes.extend_from_slice(&mins);
        self.boxes.extend_from_slice(&maxs);
        let Some(c) = split else { return id };
        if hi - lo <= LEAF || maxs[c] <= mins[c] {
            return id;
        }
        let mid = lo + (hi - lo) / 2;
        order[lo..hi].select_nth_unstable_by(mid - lo, |&a, &b| w[a * n + c].total_cmp(&w[b * n + c]));
        let left = self.build(w, order, lo, mid);
        let right = self.build(w, order, mid, hi);
        self.nodes[id].kids = Some((left, right));
        id
    }

    /// The squared distance from `p` to node `id`'s bounding box (0 inside it). Four
    /// partial sums (a chain of n dependent additions would be the slowest part of
    /// a visit); the order only moves the value by a rounding, far inside [`MARGIN`].
    fn box_distance(&self, id: usize, p: &[f64]) -> f64 {
        let n = self.n;
        let (lo, hi) = self.boxes[id * 2 * n..(id + 1) * 2 * n].split_at(n);
        let mut acc = [0.0f64; 4];
        for (c, ((&l, &h), &x)) in lo.iter().zip(hi).zip(p).enumerate() {
            let d = (l - x).max(x - h).max(0.0);
            acc[c % 4] += d * d;
        }
        (acc[0] + acc[1]) + (acc[2] + acc[3])
    }

    /// The squared distances of `p` to the rows of a leaf into `d2` (resized), by
    /// the per-CPU distance loop over the leaf's contiguous rows: the bits of the
    /// scan's `squared_distance` (saliency's tests).
    fn leaf_distances<'a>(&self, node: &Node, p: &[f64], level: Level, d2: &'a mut Vec<f64>) -> &'a [f64] {
        d2.resize(node.hi - node.lo, 0.0);
        level.distances(&self.pts[node.lo * self.n..node.hi * self.n], self.n, p, d2);
        d2
    }

    /// Node `id`'s children as (node, box distance), the farther first: pushed in
    /// that order, the nearer is searched first.
    fn children(&self, a: usize, b: usize, p: &[f64]) -> [(usize, f64); 2] {
        let (da, db) = (self.box_distance(a, p), self.box_distance(b, p));
        if da <= db { [(b, db), (a, da)] } else { [(a, da), (b, db)] }
    }

    /// The smallest squared distance from `p` to an address, as a full scan computes it.
    pub fn nearest(&self, p: &[f64]) -> f64 {
        self.nearest_index(p).0
    }

    /// The smallest squared distance and the (original) index of the address at
    /// it; of several at the same distance, the lowest index, as a scan in order
    /// that keeps the first minimum finds.
    pub fn nearest_index(&self, p: &[f64]) -> (f64, usize) {
        let level = Level::detect();
        let mut best = (f64::INFINITY, usize::MAX);
        let mut d2 = Vec::with_capacity(LEAF);
        let mut stack = vec![(0usize, self.box_distance(0, p))];
        while let Some((id, bd)) = stack.pop() {
            if bd * (1.0 - MARGIN) > best.0 {
                continue;
            }
            let node = &self.nodes[id];
            match node.kids {
                None => {
                    for (r, &d) in (node.lo..node.hi).zip(self.leaf_distances(node, p, level, &mut d2)) {
                        let j = self.order[r];
                        if d < best.0 || (d == best.0 && j < best.1) {
                            best = (d, j);
                        }
                    }
                }
                Some((a, b)) => stack.extend(self.children(a, b, p)),
            }
        }
        best
    }

    /// Every address whose weight at temperature `lambda` is not cut to 0, as
    /// (original index, squared distance), in index order, and the smallest
    /// squared distance.
    ///
    /// One descent, nearer child first, for both: the bound d2_min + CUT lambda
    /// is applied with the smallest distance found so far, which only falls, so
    /// it never skips what the final bound keeps; the candidates are then held to
    /// the final smallest distance. The smallest distance is the true one (no box
    /// nearer than it is ever skipped), computed as the scan computes it.
    pub fn within_cut(&self, p: &[f64], lambda: f64) -> (f64, Vec<(usize, f64)>) {
        let slack = CUT * lambda;
        let level = Level::detect();
        let mut best = f64::INFINITY;
        let mut out = Vec::new();
        let mut d2 = Vec::with_capacity(LEAF);
        let mut stack = vec![(0usize, self.box_distance(0, p))];
        while let Some((id, bd)) = stack.pop() {
            let bound = (best + slack) * (1.0 + MARGIN);
            if bd * (1.0 - MARGIN) > bound {
                continue;
            }
            let node = &self.nodes[id];
            match node.kids {
                None => {
                    for (r, &d) in (node.lo..node.hi).zip(self.leaf_distances(node, p, level, &mut d2)) {
                        best = best.min(d);
                        if d <= (best + slack) * (1.0 + MARGIN) {
                            out.push((self.order[r], d));
                        }
                    }
                }
                Some((a, b)) => stack.extend(self.children(a, b, p)),
            }
        }
        out.retain(|&(_, d)| weight(d, best, lambda) != 0.0);
        out.sort_unstable_by_key(|&(j, _)| j);
        (best, out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernels::saliency::squared_distances;
    use crate::rng::Rng;

    /// The tree finds the full scan's smallest distance and exactly the addresses
    /// the scan keeps, with the same distances: random clouds, points on curves
    /// (as a route's perceptions lie), duplicates, from sharp to flat temperatures.
    #[test]
    fn the_tree_keeps_what_a_full_scan_keeps() {
        let mut rng = Rng::with_stream(21, 0);
        for (m, n, curve) in
            [(1usize, 3usize, false), (40, 2, false), (3000, 16, true), (2000, 32, false), (5000, 20, true)]
        {
            let w: Vec<f64> = (0..m * n)
                .map(|i| if curve { ((i / n) as f64 * 0.01 * (1 + i % n) as f64).sin() } else { rng.normal() })
                .collect();
            let mut w = w;
            if m > 10 {
                let dup = w[..n].to_vec();
                w[n..2 * n].copy_from_slice(&dup); // two equal addresses
            }
            let tree = KdTree::new(&w, n);
            for lambda in [1e-4, 0.05, 1.0, 50.0] {
                for q in 0..5 {
                    let p: Vec<f64> = (0..n).map(|c| w[(q * 7 % m) * n + c] + 0.3 * rng.normal()).collect();
                    let mut d2 = vec![0.0; m];
                    squared_distances(&w, n, &p, &mut d2);
                    let min = d2.iter().copied().fold(f64::INFINITY, f64::min);
                    let want: Vec<(usize, f64)> =
                        (0..m).filter(|&j| weight(d2[j], min, lambda) != 0.0).map(|j| (j, d2[j])).collect();
                    let (got_min, got) = tree.within_cut(&p, lambda);
                    assert_eq!(got_min.to_bits(), min.to_bits(), "m {m} n {n}");
                    let first = d2.iter().position(|&d| d == min).unwrap();
                    assert_eq!(tree.nearest_index(&p), (min, first), "the lowest index among equals");
                    assert_eq!(got, want, "m {m} n {n} lambda {lambda}");
                }
            }
        }
    }
}
