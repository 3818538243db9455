//! Destinations: where the demonstrations end, and the route belief that carries
//! which destination the robot is heading to through stretches that look the same
//! for every destination (docs/memories.md, "The destination navigator").
//!
//! A destination is a group of demonstrations whose final positions lie within
//! `radius_m` of each other (single linkage): the many routes of a homing arena are
//! one destination, the routes of an aliasing arena as many as their goals.
//!
//! The belief keeps one score s_g <= 0 per destination, the log-odds of g against
//! the best destination, clipped at -cap:
//!
//!   r_g(t) = min over the training perceptions q of destination g of ||p_t - q||
//!   e_g(t) = min(1, max(0, r_g(t) - tau) / tau)
//!   s_g(t) = max(-cap, u_g - max_h u_h),  u_g = s_g(t-1) - e_g(t)
//!
//! r_g is measured against the (scaled) training perceptions of destination g, the
//! record of what its demonstrations saw, not against the memory's locations,
//! which self-organization pulls toward the densely sampled stretches. tau is the
//! noise floor: a quantile of how far a demonstration's perception lies from the
//! other demonstrations of its own destination. Where every destination
//! explains the perception within the noise (a shared stretch) no score moves,
//! however long the stretch. One step weighs at most one e-fold, so that a single
//! odd perception cannot overturn a belief: `cap` consistent steps are needed. The
//! clip at -cap bounds how much counter-evidence a wrong belief needs, so that a
//! robot knocked off its route recovers.

use rayon::prelude::*;

use crate::error::{Result, SimError};
use crate::world::arena::{Region, dist};

/// The defaults of the destination navigator; every arena uses the same.
#[derive(Clone, Debug, PartialEq)]
pub struct DestinationConfig {
    /// Demonstrations that end within this distance of each other share a destination.
    pub radius_m: f64,
    /// The destination's one-hot code in the memory's address, in units of the
    /// scaled perception (whose every dimension has unit variance).
    pub code_scale: f64,
    /// The noise floor tau is this quantile of the leave-one-demonstration-out
    /// nearest-neighbour distances.
    pub noise_quantile: f64,
    /// The largest log-odds against a destination (the clip of the scores).
    pub cap: f64,
    /// The exponent kappa of the belief in the recall: locations of destination h
    /// weigh b_h^kappa (1: the Bayesian mixture; large: the believed destination's
    /// memory alone unless the belief is undecided).
    pub sharpness: f64,
    /// The recognise-then-hold baseline: how many first steps vote (3 s at the
    /// arenas' default 0.1 s step).
    pub recognise_steps: usize,
}

impl Default for DestinationConfig {
    fn default() -> Self {
        DestinationConfig {
            radius_m: 1.0,
            code_scale: 10.0,
            noise_quantile: 0.9,
            cap: 10.0,
            sharpness: 100.0,
            recognise_steps: 30,
        }
    }
}

impl DestinationConfig {
    pub fn validate(&self) -> Result<()> {
        let positive = |name: &str, v: f64| {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(SimError::argument(name, format!("{v}: expected a finite number > 0")))
            }
        };
        positive("destination_radius_m", self.radius_m)?;
        positive("code_scale", self.code_scale)?;
        positive("belief_cap", self.cap)?;
        positive("sharpness", self.sharpness)?;
        if self.recognise_steps == 0 {
            return Err(SimError::argument("recognise_steps", "0: expected an integer >= 1"));
        }
        if !(self.noise_quantile > 0.0 && self.noise_quantile <= 1.0) {
            return Err(SimError::argument(
                "noise_quantile",
                format!("{}: expected a number in (0, 1]", self.noise_quantile),
            ));
        }
        Ok(())
    }
}

/// One destination: a name (the route names of its demonstrations, joined by "+"),
/// the mean final position of its demonstrations, and each one's final position.
#[derive(Clone, Debug, PartialEq)]
pub struct Destination {
    pub name: String,
    pub center: [f64; 2],
    pub ends: Vec<[f64; 2]>,
}

/// Groups demonstrations by where they end. Returns the destinations, in the order
/// of their first demonstration, and each demonstration's destination.
pub fn group_ends(ends: &[[f64; 2]], routes: &[Option<String>], radius_m: f64) -> (Vec<Destination>, Vec<usize>) {
    let n = ends.len();
    let mut root: Vec<usize> = (0..n).collect();
    fn find(root: &mut [usize], mut i: usize) -> usize {
        while root[i] != i {
            root[i] = root[root[i]];
            i = root[i];
        }
        i
    }
    for i in 0..n {
        for j in 0..i {
            if dist(ends[i], ends[j]) <= radius_m {
                let (a, b) = (find(&mut root, i), find(&mut root, j));
                root[a.max(b)] = a.min(b);
            }
        }
    }
    let mut group_of_root = vec![usize::MAX; n];
    let mut members: Vec<Vec<usize>> = Vec::new();
    let mut of = vec![0; n];
    for i in 0..n {
        let r = find(&mut root, i);
        if group_of_root[r] == usize::MAX {
            group_of_root[r] = members.len();
            members.push(Vec::new());
        }
        of[i] = group_of_root[r];
        members[of[i]].push(i);
    }
    let dests = members
        .iter()
        .enumerate()
        .map(|(g, ms)| {
            let mut names: Vec<&str> = Vec::new();
            for &i in ms {
                if let Some(r) = routes[i].as_deref()
                    && !names.contains(&r)
                {
                    names.push(r);
                }
            }
            let name = if names.is_empty() { format!("d{g}") } else { names.join("+") };
            let c = ms.iter().fold([0.0, 0.0], |a, &i| [a[0] + ends[i][0], a[1] + ends[i][1]]);
            let center = [c[0] / ms.len() as f64, c[1] / ms.len() as f64];
            Destination { name, center, ends: ms.iter().map(|&i| ends[i]).collect() }
        })
        .collect();
    (dests, of)
}

/// The destinations a goal region names: those with a demonstration that ended
/// within `radius_m` of the region (a demonstration stops as soon as it enters
/// its goal, so it ends at the region's edge).
pub fn destinations_for(dests: &[Destination], goal: &Region, radius_m: f64) -> Result<Vec<usize>> {
    let near = |d: &Destination| d.ends.iter().any(|e| dist(*e, goal.center) <= goal.radius + radius_m);
    let hit: Vec<usize> = (0..dests.len()).filter(|&g| near(&dests[g])).collect();
    if hit.is_empty() {
        let known: Vec<String> =
            dests.iter().map(|d| format!("{} ({:.2}, {:.2})", d.name, d.center[0], d.center[1])).collect();
        return Err(SimError::argument(
            "goal",
            format!(
                "({:.2}, {:.2}) radius {}: no demonstration ends within {} m of it; the navigator was shown {}",
                goal.center[0],
                goal.center[1],
                goal.radius,
                radius_m,
                known.join(", ")
            ),
        ));
    }
    Ok(hit)
}

/// The noise floor tau: the `quantile` of the distances from every perception of a
/// demonstration to the nearest perception of the other demonstrations of its own
/// destination. `perceptions[i]` holds demonstration i's scaled rows of `n`; a destination
/// with one demonstration contributes nothing. Deterministic whatever the threads.
pub fn noise_floor(perceptions: &[&[f64]], n: usize, of: &[usize], quantile: f64) -> Result<f64> {
    let mut d: Vec<f64> = (0..perceptions.len())
        .into_par_iter()
        .flat_map_iter(|i| {
            let others: Vec<&[f64]> =
                (0..perceptions.len()).filter(|&j| j != i && of[j] == of[i]).map(|j| perceptions[j]).collect();
            if others.is_empty() {
                return Vec::new();
            }
            perceptions[i]
                .chunks_exact(n)
                .map(|p| {
                    others
                        .iter()
                        .flat_map(|o| o.chunks_exact(n))
                        .map(|q| sq_dist(p, q))
                        .fold(f64::INFINITY, f64::min)
                        .sqrt()
                })
                .collect::<Vec<_>>()
        })
        .collect();
    if d.is_empty() {
        return Err(SimError::argument(
            "demonstrations",
            "the destination navigator needs at least two demonstrations of one destination to measure the sensor noise",
        ));
    }
    d.sort_by(f64::total_cmp);
    let k = ((quantile * d.len() as f64).ceil() as usize).clamp(1, d.len()) - 1;
    // A noise-free recording repeats itself exactly; keep tau > 0 so e_g is defined.
    Ok(d[k].max(1e-9))
}

/// The squared Euclidean distance, summed in order.
pub(crate) fn sq_dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// The route belief of the module docs.
#[derive(Clone, Debug, PartialEq)]
pub struct RouteBelief {
    tau: f64,
    cap: f64,
    /// Per destination, the scaled training perceptions (rows of `dim`).
    index: Vec<Vec<f64>>,
    dim: usize,
    /// The destinations that may be believed (all, unless a goal restricts them).
    allowed: Vec<bool>,
    scores: Vec<f64>,
}

impl RouteBelief {
    /// `index[g]`: rows of `dim` scaled perceptions that stand for destination
    /// g. A destination without rows is never believed.
    pub fn new(index: Vec<Vec<f64>>, dim: usize, tau: f64, cap: f64) -> Result<RouteBelief> {
        if index.is_empty() {
            return Err(SimError::argument("destinations", "the belief needs at least one destination"));
        }
        if !(tau > 0.0 && tau.is_finite()) {
            return Err(SimError::argument("noise_floor", format!("{tau}: expected a finite number > 0")));
        }
        if dim == 0 || index.iter().any(|r| r.len() % dim != 0) {
            return Err(SimError::argument("destinations", format!("index rows must hold {dim} values")));
        }
        let g = index.len();
        let mut b = RouteBelief { tau, cap, index, dim, allowed: vec![true; g], scores: vec![0.0; g] };
        b.reset();
        Ok(b)
    }

    pub fn tau(&self) -> f64 {
        self.tau
    }

    /// The rows of every destination.
    pub fn index(&self) -> &[Vec<f64>] {
        &self.index
    }

    /// No evidence yet: every allowed destination with locations scores 0, the
    /// others -infinity (never believed).
    pub fn reset(&mut self) {
        for g in 0..self.scores.len() {
            self.scores[g] = if self.allowed[g] && !self.index[g].is_empty() { 0.0 } else { f64::NEG_INFINITY };
        }
    }

    /// Restricts the belief to `only` (a goal told), or lifts the restriction
    /// (None); resets the scores.
    pub fn restrict(&mut self, only: Option<&[usize]>) {
        for (g, a) in self.allowed.iter_mut().enumerate() {
            *a = only.is_none_or(|o| o.contains(&g));
        }
        self.reset();
    }

    /// Takes one scaled perception; returns the believed destination (the highest
    /// score, the first on a tie).
    pub fn update(&mut self, p: &[f64]) -> usize {
        // One destination in play scores 0 whatever it sees (its score less the best);
        // a ruled-out one stays at -infinity: neither needs its distances.
        if self.scores.iter().filter(|s| s.is_finite()).count() == 1 {
            self.scores.iter_mut().filter(|s| s.is_finite()).for_each(|s| *s = 0.0);
            return self.believed();
        }
        for (g, rows) in self.index.iter().enumerate() {
            if !self.scores[g].is_finite() {
                continue;
            }
            let r = rows.chunks_exact(self.dim).map(|w| sq_dist(p, w)).fold(f64::INFINITY, f64::min).sqrt();
            if r.is_finite() {
                self.scores[g] -= ((r - self.tau).max(0.0) / self.tau).min(1.0);
            }
        }
        let best = self.scores.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if best.is_finite() {
            for s in self.scores.iter_mut().filter(|s| s.is_finite()) {
                *s = (*s - best).max(-self.cap);
            }
        }
        self.believed()
    }

    /// The allowed destination with a training perception nearest `p` (the first
    /// on a tie; None if none has rows).
    pub fn nearest(&self, p: &[f64]) -> Option<usize> {
        let mut best: Option<(usize, f64)> = None;
        for (g, rows) in self.index.iter().enumerate() {
            if !self.allowed[g] {
                continue;
            }
            let r = rows.chunks_exact(self.dim).map(|w| sq_dist(p, w)).fold(f64::INFINITY, f64::min);
            if r.is_finite() && best.is_none_or(|(_, b)| r < b) {
                best = Some((g, r));
            }
        }
        best.map(|(g, _)| g)
    }

    /// The scores s_g <= 0 (log-odds against the best; -infinity: not allowed).
    pub fn scores(&self) -> &[f64] {
        &self.scores
    }

    pub fn believed(&self) -> usize {
        let mut best = 0;
        for (g, s) in self.scores.iter().enumerate() {
            if *s > self.scores[best] {
                best = g;
            }
        }
        best
    }

    /// The scores as probabilities (a softmax of the log-odds).
    pub fn probabilities(&self) -> Vec<f64> {
        let e: Vec<f64> = self.scores.iter().map(|s| s.exp()).collect();
        let z: f64 = e.iter().sum();
        e.iter().map(|x| x / z).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::body::PERCEPTION_DIM;

    fn row(v: f64, w: f64) -> Vec<f64> {
        let mut r = vec![0.0; PERCEPTION_DIM];
        r[0] = v;
        r[1] = w;
        r
    }

    #[test]
    fn ends_group_by_distance_and_name_by_route() {
        let ends = [[0.0, 0.0], [0.5, 0.0], [5.0, 5.0], [1.2, 0.0]];
        let routes = [Some("A".to_string()), Some("B".to_string()), Some("C".to_string()), None];
        let (d, of) = group_ends(&ends, &routes, 1.0);
        assert_eq!(of, vec![0, 0, 1, 0]); // 3 joins through 1 (single linkage)
        assert_eq!(d[0].name, "A+B");
        assert_eq!(d[1].name, "C");
        assert!((d[0].center[0] - 1.7 / 3.0).abs() < 1e-12);
    }

    #[test]
    fn a_goal_names_the_destinations_near_it() {
        let d = vec![
            Destination { name: "A".into(), center: [0.0, 0.0], ends: vec![[0.0, 0.0]] },
            Destination { name: "B".into(), center: [4.0, 0.0], ends: vec![[4.5, 0.0], [3.5, 0.0]] },
        ];
        let g = Region { center: [3.8, 0.3], radius: 0.4 };
        assert_eq!(destinations_for(&d, &g, 1.0).unwrap(), vec![1]);
        let far = Region { center: [2.0, 3.0], radius: 0.4 };
        let e = destinations_for(&d, &far, 1.0).unwrap_err().to_string();
        assert!(e.contains("no demonstration ends") && e.contains("B (4.00, 0.00)"), "{e}");
    }

    #[test]
    fn the_noise_floor_is_the_quantile_of_leave_one_out_distances() {
        // Two demonstrations of one destination, 1-d offsets 0.1 and 0.3 apart.
        let a: Vec<f64> = [row(0.0, 0.0), row(1.0, 0.0)].concat();
        let b: Vec<f64> = [row(0.1, 0.0), row(1.3, 0.0)].concat();
        let lone = row(9.0, 0.0);
        let of = [0, 0, 1];
        let t = noise_floor(&[&a, &b, &lone], PERCEPTION_DIM, &of, 1.0).unwrap();
        assert!((t - 0.3).abs() < 1e-12, "{t}");
        let t = noise_floor(&[&a, &b, &lone], PERCEPTION_DIM, &of, 0.5).unwrap();
        assert!((t - 0.1).abs() < 1e-12, "{t}");
        assert!(noise_floor(&[&lone], PERCEPTION_DIM, &[0], 0.99).is_err());
    }

    /// Two routes look different for 5 steps, then the same for `n` steps: the
    /// belief formed before the shared stretch lasts through it, for any n.
    #[test]
    fn a_belief_outlasts_a_shared_stretch_of_any_length() {
        // Route 0 lives at w = +1 before the merge, route 1 at w = -1; both share the
        // line w = 0 for v in [0, 1000).
        let shared: Vec<f64> = (0..1000).flat_map(|i| row(i as f64 * 0.01, 0.0)).collect();
        let own = |w: f64| -> Vec<f64> { (0..5).flat_map(|i| row(-1.0 + i as f64 * 0.2, w)).collect() };
        let idx = vec![[own(1.0), shared.clone()].concat(), [own(-1.0), shared].concat()];
        for n in [10usize, 100, 1000, 5000] {
            let mut b = RouteBelief::new(idx.clone(), PERCEPTION_DIM, 0.05, 10.0).unwrap();
            for i in 0..5 {
                assert_eq!(b.update(&row(-1.0 + i as f64 * 0.2, 1.0)), 0);
            }
            for i in 0..n {
                // Noise within the floor, the same for both routes.
                let jitter = if i % 2 == 0 { 0.02 } else { -0.02 };
                assert_eq!(b.update(&row((i % 1000) as f64 * 0.01, jitter)), 0, "lost after {i} of {n}");
            }
            let pr = b.probabilities();
            assert!(pr[0] > 0.99, "n = {n}: {pr:?}");
        }
    }

    /// A robot knocked onto the other route's territory follows the evidence there,
    /// and comes back when the evidence comes back: the clip keeps it from locking.
    #[test]
    fn a_belief_recovers_from_counter_evidence() {
        let idx = vec![row(0.0, 1.0), row(0.0, -1.0)];
        let mut b = RouteBelief::new(idx, PERCEPTION_DIM, 0.05, 10.0).unwrap();
        for _ in 0..1000 {
            b.update(&row(0.0, 1.0));
        }
        assert_eq!(b.believed(), 0);
        // From the clip, cap = 10 steps of clear counter-evidence flip it.
        let mut steps = 1;
        while b.update(&row(0.0, -1.0)) != 1 {
            steps += 1;
            assert!(steps <= 11, "needs {steps} steps of clear counter-evidence");
        }
        assert!(steps >= 10, "a belief at the clip flipped after {steps} steps");
        // Evidence that both explain equally moves nothing.
        let before = b.probabilities();
        b.update(&row(0.0, 0.0));
        assert_eq!(b.probabilities(), before);
    }
}
