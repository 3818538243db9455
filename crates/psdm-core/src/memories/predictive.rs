//! The predictive SDM (seed section 4): one self-organizing sensory address space and
//! H = history + 1 motor banks; bank i learns the action i steps after a perception,
//! and navigation fuses the banks' estimates of the current action (equation 6).
//!
//! With history = 0 this is exactly the self-organizing SDM of section 3, which
//! [`crate::SelfOrganizingSDM`] wraps.

use std::collections::VecDeque;

use rayon::prelude::*;

use crate::config::{Gamma, GammaMode, InitKind, SdmConfig, check_temperature};
use crate::demo::Demo;
use crate::error::{CoreError, Result, check_finite, check_len, try_vec};
use crate::kernels::index::{KdTree, LazyIndex};
use crate::kernels::nnls::nnls_gram;
use crate::kernels::saliency::parallel;
use crate::kernels::simd::{saliency_into, update_into};
use crate::kernels::update::Pair;
use crate::rng::Rng;

/// A memory's saved state, as a model file holds it (see [`PredictiveSDM::from_parts`]).
pub(crate) struct Parts {
    pub w: Vec<f64>,
    pub counts: Vec<f64>,
    pub banks: Vec<f64>,
    pub gamma_mode: GammaMode,
    pub gamma: Vec<f64>,
    pub temperature: f64,
    pub steps_trained: u64,
    pub fitted: bool,
}

/// A predictive memory's sizes, training state and gamma ([`PredictiveSDM::info`]).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SdmInfo {
    pub locations: usize,
    pub input_dim: usize,
    pub output_dim: usize,
    pub temperature: f64,
    pub steps_trained: u64,
    pub fitted: bool,
    pub history: usize,
    pub gamma_mode: GammaMode,
}

/// The predictive sparse distributed memory.
#[derive(Debug)]
pub struct PredictiveSDM {
    pub(crate) cfg: SdmConfig,
    pub(crate) history: usize,
    pub(crate) gamma_mode: GammaMode,
    /// gamma_i, i = 0..H.
    pub(crate) gamma: Vec<f64>,
    /// Sensory addresses w_j, m x n.
    pub(crate) w: Vec<f64>,
    /// Counters n_j, m.
    pub(crate) counts: Vec<f64>,
    /// Motor banks, H x m x k: bank i, location j, component c at (i * m + j) * k + c.
    pub(crate) banks: Vec<f64>,
    /// The temperature of the next training step; also the recall temperature.
    pub(crate) temperature: f64,
    pub(crate) steps_trained: u64,
    pub(crate) fitted: bool,
    /// Saliencies of the last H training perceptions, newest first (for partial_fit streams).
    train_ring: VecDeque<Vec<f64>>,
    /// Bank estimates (H x k) of the last H navigation perceptions, newest first.
    nav_ring: VecDeque<Vec<f64>>,
    /// Perceptions of navigation steps [`Self::observe`]d since, oldest first (at
    /// most `history`): the next act estimates them before its own.
    deferred: VecDeque<Vec<f64>>,
    /// The index over the addresses for recall, built at the first recall after
    /// training (addresses no longer move) and dropped by any training; shared
    /// by the copies a batch of trials makes.
    index: LazyIndex,
}

impl Clone for PredictiveSDM {
    /// A copy. A fitted memory builds its recall index first (once), so that the
    /// copy and every later one share it (an `Arc`) instead of each building its
    /// own: a batch of trials and an open-loop pass copy the navigator per trial
    /// and per sequence. The index is exact, so copies recall the same bits either way.
    fn clone(&self) -> Self {
        if self.fitted {
            self.recall_index();
        }
        PredictiveSDM {
            cfg: self.cfg.clone(),
            history: self.history,
            gamma_mode: self.gamma_mode,
            gamma: self.gamma.clone(),
            w: self.w.clone(),
            counts: self.counts.clone(),
            banks: self.banks.clone(),
            temperature: self.temperature,
            steps_trained: self.steps_trained,
            fitted: self.fitted,
            train_ring: self.train_ring.clone(),
            nav_ring: self.nav_ring.clone(),
            deferred: self.deferred.clone(),
            index: self.index.clone(),
        }
    }
}

impl PredictiveSDM {
    /// A fresh memory: addresses uniform in [0, 1)^n, motor banks 0, counters at
    /// `initial_count`, temperature at `temperature_start`. `fit` re-initialises from
    /// the data; `partial_fit` trains from this state.
    pub fn new(cfg: SdmConfig, history: usize, gamma: Gamma) -> Result<Self> {
        cfg.validate()?;
        let h = history.checked_add(1).ok_or_else(|| CoreError::parameter("history", history, "a smaller integer"))?;
        let (m, n, k) = (cfg.locations, cfg.input_dim, cfg.output_dim);
        // Every array is sized before any is filled: an impossible size is one error.
        let mut w = try_vec(m.checked_mul(n), 0.0, "locations x input_dim")?;
        let banks =
            try_vec(h.checked_mul(m).and_then(|x| x.checked_mul(k)), 0.0, "(history + 1) x locations x output_dim")?;
        let counts = try_vec(Some(m), cfg.initial_count, "locations")?;
        let gamma_mode = gamma.mode();
        let gamma = match gamma {
            Gamma::Given(g) => check_gamma(g, h)?,
            Gamma::Uniform | Gamma::Learned => try_vec(Some(h), 1.0 / h as f64, "history + 1")?,
        };
        let mut rng = Rng::with_stream(cfg.seed, crate::rng::stream::ADDRESSES);
        w.iter_mut().for_each(|x| *x = rng.uniform());
        Ok(PredictiveSDM {
            counts,
            banks,
            temperature: cfg.temperature_start,
            steps_trained: 0,
            fitted: false,
            // The rings grow to H as the steps come; reserving H up front would
            // allocate for a history the memory may never see.
            train_ring: VecDeque::new(),
            nav_ring: VecDeque::new(),
            deferred: VecDeque::new(),
            index: LazyIndex::default(),
            w,
            cfg,
            history,
            gamma_mode,
            gamma,
        })
    }

    pub fn config(&self) -> &SdmConfig {
        &self.cfg
    }
    pub fn history(&self) -> usize {
        self.history
    }
    /// H, the number of motor banks.
    pub fn banks_count(&self) -> usize {
        self.history + 1
    }
    pub fn gamma(&self) -> &[f64] {
        &self.gamma
    }
    pub fn gamma_mode(&self) -> GammaMode {
        self.gamma_mode
    }
    /// The gamma this memory was built with, to build another like it: a learned
    /// gamma is learned again, a given one given again.
    pub fn gamma_spec(&self) -> Gamma {
        match self.gamma_mode {
            GammaMode::Uniform => Gamma::Uniform,
            GammaMode::Given => Gamma::Given(self.gamma.clone()),
            GammaMode::Learned => Gamma::Learned,
        }
    }
    pub fn addresses(&self) -> &[f64] {
        &self.w
    }
    pub fn counts(&self) -> &[f64] {
        &self.counts
    }
    pub fn banks(&self) -> &[f64] {
        &self.banks
    }
    pub fn temperature(&self) -> f64 {
        self.temperature
    }
    pub fn steps_trained(&self) -> u64 {
        self.steps_trained
    }
    pub fn is_fitted(&self) -> bool {
        self.fitted
    }

    /// Its sizes, its training state and its gamma, as one record.
    pub fn info(&self) -> SdmInfo {
        let c = &self.cfg;
        SdmInfo {
            locations: c.locations,
            input_dim: c.input_dim,
            output_dim: c.output_dim,
            temperature: self.temperature,
            steps_trained: self.steps_trained,
            fitted: self.fitted,
            history: self.history,
            gamma_mode: self.gamma_mode,
        }
    }

    /// Sets gamma explicitly (length H, non-negative, not all 0).
    pub fn set_gamma(&mut self, gamma: Vec<f64>) -> Result<()> {
        self.gamma = check_gamma(gamma, self.banks_count())?;
        self.gamma_mode = GammaMode::Given;
        Ok(())
    }

    fn recall_temperature(&self, temperature: Option<f64>) -> Result<f64> {
        match temperature {
            Some(t) => {
                check_temperature("temperature", t)?;
                Ok(t)
            }
            None => Ok(self.temperature),
        }
    }

    /// Recall needs a trained memory: a fresh one's banks are 0 and would answer 0
    /// for every perception without a word. `fit`, or one `partial_fit` step, trains it.
    fn check_trained(&self) -> Result<()> {
        if self.fitted || self.steps_trained > 0 {
            Ok(())
        } else {
            Err(CoreError::Empty("the memory is not trained: fit it (or partial_fit) first".into()))
        }
    }

    fn check_perception(&self, p: &[f64]) -> Result<()> {
        check_len("perception", p.len(), self.cfg.input_dim)?;
        check_finite("perception", p)
    }

    /// The saliency vector P (length m) of perception `p` (equation 2).
    pub fn saliency(&self, p: &[f64], temperature: Option<f64>) -> Result<Vec<f64>> {
        self.check_perception(p)?;
        let t = self.recall_temperature(temperature)?;
        let mut out = vec![0.0; self.cfg.locations];
        saliency_into(&self.w, self.cfg.input_dim, p, t, &mut out);
        Ok(out)
    }

    /// Trains on whole demonstrations (histories never cross from one into the next),
    /// `epochs` passes in the given order, re-initialising the memory from the data
    /// first. The temperature follows the schedule over all epochs * sum(T) steps and
    /// ends at `temperature_end`. With `gamma` learned, gamma is fitted afterwards.
    ///
    /// With `warm_start` the memory is not re-initialised: training continues from
    /// the current addresses, counters and banks (the schedule still runs from
    /// `temperature_start` to `temperature_end` over this call's steps).
    pub fn fit(&mut self, demos: &[Demo], epochs: usize, warm_start: bool) -> Result<()> {
        if epochs == 0 {
            return Err(CoreError::parameter("epochs", 0, "an integer >= 1"));
        }
        if warm_start {
            self.check_demos(demos)?;
        } else {
            self.initialize(demos)?;
        }
        let total: u64 = epochs as u64 * demos.iter().map(|d| d.len as u64).sum::<u64>();
        let (start, end, kind) = (self.cfg.temperature_start, self.cfg.temperature_end, self.cfg.schedule);
        let mut s = 0u64;
        for _ in 0..epochs {
            for d in demos {
                self.train_ring.clear();
                for t in 0..d.len {
                    crate::cancel::check()?;
                    let lambda = kind.temperature(start, end, s, total);
                    self.train_step(d.p(t, self.cfg.input_dim), d.m(t, self.cfg.output_dim), lambda);
                    s += 1;
                }
            }
        }
        self.temperature = end;
        self.steps_trained = total;
        self.fitted = true;
        self.train_ring.clear();
        self.nav_ring.clear();
        self.deferred.clear();
        if self.gamma_mode == GammaMode::Learned {
            self.gamma = self.learn_gamma(demos)?;
        }
        Ok(())
    }

    /// One online training step at the current temperature (held where it is). The
    /// step continues the demonstration of the previous `partial_fit` calls;
    /// [`Self::reset`] starts a new one.
    pub fn partial_fit(&mut self, p: &[f64], m: &[f64]) -> Result<()> {
        self.check_perception(p)?;
        check_len("motor", m.len(), self.cfg.output_dim)?;
        check_finite("motor", m)?;
        let lambda = self.temperature;
        self.train_step(p, m, lambda);
        self.steps_trained += 1;
        Ok(())
    }

    /// One navigation step: the fused action for perception `p` (equation 6), using
    /// and extending the perception history.
    pub fn act(&mut self, p: &[f64], temperature: Option<f64>) -> Result<Vec<f64>> {
        let mut out = vec![0.0; self.cfg.output_dim];
        self.act_into(p, temperature, &mut out)?;
        Ok(out)
    }

    /// [`Self::act`] into a caller's buffer of length k: no allocation once the history is full.
    pub fn act_into(&mut self, p: &[f64], temperature: Option<f64>, out: &mut [f64]) -> Result<()> {
        self.check_trained()?;
        self.check_perception(p)?;
        check_len("action buffer", out.len(), self.cfg.output_dim)?;
        let t = self.recall_temperature(temperature)?;
        // The steps observed since the last act, as if each had been acted on.
        let lambda = self.temperature;
        while let Some(q) = self.deferred.pop_front() {
            self.push_estimates(&q, lambda);
        }
        self.push_estimates(p, t);
        fuse(&self.nav_ring, &self.gamma, self.cfg.output_dim, out);
        Ok(())
    }

    /// Extends the perception history by `p` without recalling: what a step whose
    /// action is not needed (another controller drives) costs. The next
    /// [`Self::act`] (at the memory's own temperature) fuses exactly what it would
    /// have had every step been acted on; [`Self::fused_terms`] is that of the last act.
    pub fn observe(&mut self, p: &[f64]) -> Result<()> {
        self.check_trained()?;
        self.check_perception(p)?;
        if self.history == 0 {
            return Ok(());
        }
        let mut q = if self.deferred.len() == self.history {
            self.deferred.pop_front().unwrap_or_default()
        } else {
            Vec::new()
        };
        q.clear();
        q.extend_from_slice(p);
        self.deferred.push_back(q);
        Ok(())
    }

    /// Bank estimates of `p` at temperature `t`, pushed into the navigation ring.
    fn push_estimates(&mut self, p: &[f64], t: f64) {
        let h = self.banks_count();
        let mut est = if self.nav_ring.len() == h { self.nav_ring.pop_back().unwrap_or_default() } else { Vec::new() };
        est.resize(h * self.cfg.output_dim, 0.0);
        self.estimates_into(p, t, &mut est);
        self.nav_ring.push_front(est);
    }

    /// The terms equation 6 fused at the last [`Self::act`], newest first: (the weight
    /// gamma_i / sum of the gammas in use, bank i's estimate from the perception i
    /// steps back, k values). Fewer than H while the history fills; empty before the
    /// first step.
    pub fn fused_terms(&self) -> Vec<(f64, Vec<f64>)> {
        let k = self.cfg.output_dim;
        let n = self.nav_ring.len();
        let den: f64 = (0..n).map(|i| self.gamma[i]).sum();
        self.nav_ring
            .iter()
            .enumerate()
            .map(|(i, e)| {
                let w = if den > 0.0 { self.gamma[i] / den } else { 1.0 / n as f64 };
                (w, e[i * k..(i + 1) * k].to_vec())
            })
            .collect()
    }

    /// Clears the perception history (a new trial, or a new partial_fit demonstration).
    pub fn reset(&mut self) {
        self.nav_ring.clear();
        self.deferred.clear();
        self.train_ring.clear();
    }

    /// The fused actions for a whole sequence of perceptions (T x n, row-major) from an
    /// empty history; the memory's own navigation history is left untouched.
    pub fn predict(&self, perceptions: &[f64], temperature: Option<f64>) -> Result<Vec<f64>> {
        self.check_trained()?;
        let n = self.cfg.input_dim;
        if perceptions.len() % n != 0 {
            return Err(CoreError::dimension(
                "perceptions",
                format!("rows of {n} values (input_dim)"),
                format!("{} values", perceptions.len()),
            ));
        }
        check_finite("perceptions", perceptions)?;
        let t = self.recall_temperature(temperature)?;
        let est = self.sequence_estimates(perceptions, t);
        let k = self.cfg.output_dim;
        let h = self.banks_count();
        let steps = perceptions.len() / n;
        let mut out = vec![0.0; steps * k];
        let mut ring: VecDeque<Vec<f64>> = VecDeque::with_capacity(h);
        for (s, e) in est.into_iter().enumerate() {
            if ring.len() == h {
                ring.pop_back();
            }
            ring.push_front(e);
            fuse(&ring, &self.gamma, k, &mut out[s * k..(s + 1) * k]);
        }
        Ok(out)
    }

    /// Every bank's estimate for perception `p`: H x k, row i = sum_j P_j bank_i[j].
    pub fn bank_estimates(&self, p: &[f64], temperature: Option<f64>) -> Result<Vec<f64>> {
        self.check_trained()?;
        self.check_perception(p)?;
        let t = self.recall_temperature(temperature)?;
        let mut est = vec![0.0; self.banks_count() * self.cfg.output_dim];
        self.estimates_into(p, t, &mut est);
        Ok(est)
    }

    /// Reassembles a memory from its saved parts (see `model_file`); the history is empty.
    pub(crate) fn from_parts(cfg: SdmConfig, history: usize, parts: Parts) -> Result<Self> {
        let Parts { w, counts, banks, gamma_mode, gamma, temperature, steps_trained, fitted } = parts;
        let mut mem = PredictiveSDM::new(cfg, history, Gamma::Uniform)?;
        let (m, n, k) = (mem.cfg.locations, mem.cfg.input_dim, mem.cfg.output_dim);
        check_len("addresses", w.len(), m * n)?;
        check_len("counts", counts.len(), m)?;
        check_len("banks", banks.len(), (history + 1) * m * k)?;
        check_temperature("temperature", temperature)?;
        mem.gamma = check_gamma(gamma, history + 1)?;
        mem.gamma_mode = gamma_mode;
        mem.w = w;
        mem.counts = counts;
        mem.banks = banks;
        mem.temperature = temperature;
        mem.steps_trained = steps_trained;
        mem.fitted = fitted;
        Ok(mem)
    }

    // ---- internals -------------------------------------------------------------

    fn check_demos(&self, demos: &[Demo]) -> Result<()> {
        if demos.is_empty() {
            return Err(CoreError::Empty("no demonstrations given".into()));
        }
        let (n, k) = (self.cfg.input_dim, self.cfg.output_dim);
        for (i, d) in demos.iter().enumerate() {
            if d.perception.len() != d.len * n || d.motor.len() != d.len * k {
                return Err(CoreError::dimension(
                    &format!("demonstration {i}"),
                    format!("perceptions ({}, {n}) and motors ({}, {k})", d.len, d.len),
                    format!("{} and {} values", d.perception.len(), d.motor.len()),
                ));
            }
        }
        Ok(())
    }

    /// Draws the initial addresses and motor prototypes from the data (`init`:
    /// "random" in the per-dimension range of the data, or "samples"), sets every
    /// counter to `initial_count` and the temperature to `temperature_start`, and
    /// clears the histories. `fit` starts with this unless `warm_start` is set.
    pub fn initialize(&mut self, demos: &[Demo]) -> Result<()> {
        self.check_demos(demos)?;
        self.initialise_from(demos);
        Ok(())
    }

    fn initialise_from(&mut self, demos: &[Demo]) {
        self.index = LazyIndex::default();
        let (m, n, k) = (self.cfg.locations, self.cfg.input_dim, self.cfg.output_dim);
        let h = self.banks_count();
        let mut rng = Rng::with_stream(self.cfg.seed, crate::rng::stream::FIT);
        let (p_lo, p_hi) = column_range(demos.iter().map(|d| (d.perception, d.len)), n);
        let (m_lo, m_hi) = column_range(demos.iter().map(|d| (d.motor, d.len)), k);
        // A random location: an address and one motor prototype in the data's range,
        // the same in every bank (nothing says what it will come to predict).
        let random_row = |rng: &mut Rng, j: usize, w: &mut [f64], banks: &mut [f64]| {
            for c in 0..n {
                w[j * n + c] = p_lo[c] + (p_hi[c] - p_lo[c]) * rng.uniform();
            }
            for c in 0..k {
                let v = m_lo[c] + (m_hi[c] - m_lo[c]) * rng.uniform();
                for i in 0..h {
                    banks[(i * m + j) * k + c] = v;
                }
            }
        };
        match self.cfg.init {
            InitKind::Random => {
                for j in 0..m {
                    random_row(&mut rng, j, &mut self.w, &mut self.banks);
                }
            }
            InitKind::Samples | InitKind::SamplesCurrent => {
                let ahead = self.cfg.init == InitKind::Samples;
                // Partial Fisher-Yates over all samples: distinct samples while there
                // are enough; locations beyond the number of samples copy the samples
                // again in the same shuffled order (location j the sample of location
                // j mod T), so that every location starts where the data is. Random
                // ones would lie anywhere in the data's box, also in dimensions that
                // are a code (the destination navigator's), and win recalls there.
                // A sampled location copies the perception p_tau, and bank i the motor
                // m_{tau+i} of the same demonstration (clamped at its end): bank i
                // indexed by p_tau predicts the action i steps later (equation 4 per
                // bank), so it starts at what it is to learn ("samples-current":
                // every bank at m_tau).
                let index: Vec<(usize, usize)> =
                    demos.iter().enumerate().flat_map(|(di, d)| (0..d.len).map(move |t| (di, t))).collect();
                // Fewer locations than pairs: the pairs are drawn spread over the
                // perceptions (k-means++), not uniformly, so that a stretch few pairs
                // cover (a turn into a goal) keeps locations of its own.
                let drawn = m < index.len();
                let mut order: Vec<usize> =
                    if drawn { spread_samples(&index, demos, n, m, &mut rng) } else { (0..index.len()).collect() };
                for j in 0..m {
                    if order.is_empty() {
                        // Demonstrations of no steps: nothing to copy.
                        random_row(&mut rng, j, &mut self.w, &mut self.banks);
                        continue;
                    }
                    if !drawn && j < order.len() {
                        let r = j + rng.below((order.len() - j) as u64) as usize;
                        order.swap(j, r);
                    }
                    let (di, t) = index[order[j % order.len()]];
                    let d = &demos[di];
                    self.w[j * n..(j + 1) * n].copy_from_slice(d.p(t, n));
                    for i in 0..h {
                        let at = if ahead { (t + i).min(d.len - 1) } else { t };
                        self.banks[(i * m + j) * k..(i * m + j + 1) * k].copy_from_slice(d.m(at, k));
                    }
                }
            }
        }
        self.counts.iter_mut().for_each(|c| *c = self.cfg.initial_count);
        self.temperature = self.cfg.temperature_start;
        self.steps_trained = 0;
        self.fitted = false;
        self.train_ring.clear();
        self.nav_ring.clear();
        self.deferred.clear();
    }

    /// Equations 1-4 for one training pair (p_t, m_t) at temperature lambda.
    fn train_step(&mut self, p: &[f64], motor: &[f64], lambda: f64) {
        if self.index.is_built() {
            self.index = LazyIndex::default(); // the addresses move
        }
        let (m, n) = (self.cfg.locations, self.cfg.input_dim);
        let h = self.banks_count();
        let mut s =
            if self.train_ring.len() == h { self.train_ring.pop_back().unwrap_or_default() } else { Vec::new() };
        s.resize(m, 0.0);
        // Equation 2 with the addresses w^t, before they move.
        saliency_into(&self.w, n, p, lambda, &mut s);
        self.train_ring.push_front(s);
        // Equations 1 and 3 with P(p_t); bank i learns m_t from the saliency of
        // p_{t-i} (equation 4 per bank).
        let pair = Pair { ring: &self.train_ring, p, motor, beta: self.cfg.beta };
        update_into(&mut self.w, &mut self.counts, &mut self.banks, &pair);
    }

    /// Estimates (H x k) of perception `p`: row i = sum_j P_j(p) bank_i[j].
    fn estimates_into(&self, p: &[f64], lambda: f64, est: &mut [f64]) {
        let (m, n, k) = (self.cfg.locations, self.cfg.input_dim, self.cfg.output_dim);
        let index = self.recall_index();
        let addresses = crate::kernels::recall::Addresses { w: &self.w, m, n, index };
        crate::kernels::recall::bank_estimates(&addresses, p, lambda, &self.banks, k, est);
    }

    /// The index over the addresses (built at the first call after training), or
    /// None for a memory too small to need one or with `PSDM_INDEX=off`.
    fn recall_index(&self) -> Option<&KdTree> {
        self.index.get(&self.w, self.cfg.input_dim)
    }

    /// Bank estimates for every step of a sequence, each computed from its own
    /// perception only (so in parallel over steps, with the same values as serially).
    fn sequence_estimates(&self, perceptions: &[f64], lambda: f64) -> Vec<Vec<f64>> {
        let (n, k) = (self.cfg.input_dim, self.cfg.output_dim);
        let h = self.banks_count();
        let one = |p: &[f64]| {
            let mut e = vec![0.0; h * k];
            if !crate::cancel::requested() {
                self.estimates_into(p, lambda, &mut e); // else the caller's check returns
            }
            e
        };
        if parallel(self.cfg.locations, n) {
            perceptions.par_chunks(n).map(one).collect()
        } else {
            perceptions.chunks(n).map(one).collect()
        }
    }

    /// gamma by non-negative least squares of the recorded motors on the H bank
    /// estimates, over the steps of every demonstration where all H estimates exist.
    fn learn_gamma(&self, demos: &[Demo]) -> Result<Vec<f64>> {
        let k = self.cfg.output_dim;
        let h = self.banks_count();
        let lambda = self.temperature;
        let mut g = vec![0.0; h * h];
        let mut c = vec![0.0; h];
        let mut rows = 0usize;
        for d in demos {
            let est = self.sequence_estimates(d.perception, lambda);
            crate::cancel::check()?;
            for t in self.history..d.len {
                for comp in 0..k {
                    let a: Vec<f64> = (0..h).map(|i| est[t - i][i * k + comp]).collect();
                    let b = d.m(t, k)[comp];
                    for i in 0..h {
                        c[i] += a[i] * b;
                        for j in 0..h {
                            g[i * h + j] += a[i] * a[j];
                        }
                    }
                }
                rows += 1;
            }
        }
        if rows == 0 {
            return Err(CoreError::Empty(format!(
                "gamma='learned' needs a demonstration longer than history = {} steps",
                self.history
            )));
        }
        let x = nnls_gram(&g, &c, h);
        let sum: f64 = x.iter().sum();
        if !(sum > 0.0 && sum.is_finite()) {
            return Err(CoreError::Empty(
                "gamma='learned': the least-squares weights are all 0 (the recorded motors are 0 or orthogonal to every bank estimate); give gamma explicitly".into(),
            ));
        }
        Ok(x.into_iter().map(|v| v / sum).collect())
    }
}

/// Validates explicit fusion weights: length H, finite, >= 0, sum > 0.
fn check_gamma(gamma: Vec<f64>, h: usize) -> Result<Vec<f64>> {
    if gamma.len() != h {
        return Err(CoreError::dimension(
            "gamma",
            format!("{h} weights (history + 1)"),
            format!("{} weights", gamma.len()),
        ));
    }
    check_finite("gamma", &gamma)?;
    if gamma.iter().any(|g| *g < 0.0) || gamma.iter().sum::<f64>() <= 0.0 {
        return Err(CoreError::parameter("gamma", format!("{gamma:?}"), "non-negative weights that are not all 0"));
    }
    Ok(gamma)
}

/// Per-column minimum and maximum over the rows of several row-major blocks.
fn column_range<'a>(blocks: impl Iterator<Item = (&'a [f64], usize)>, cols: usize) -> (Vec<f64>, Vec<f64>) {
    let mut lo = vec![f64::INFINITY; cols];
    let mut hi = vec![f64::NEG_INFINITY; cols];
    for (data, _) in blocks {
        for row in data.chunks_exact(cols) {
            for c in 0..cols {
                lo[c] = lo[c].min(row[c]);
                hi[c] = hi[c].max(row[c]);
            }
        }
    }
    (lo, hi)
}

/// Equation 6 over the estimates that exist: ring[i] holds the H x k estimates of
/// p_{t-i}; bank i of it estimates a_t. a_t = sum_i gamma_i a_t^i / sum_i gamma_i.
/// If the weights of the available estimates are all 0 (a learned gamma may put no
/// weight on the short offsets at the start of a run), their plain mean is used.
/// `m` of the pairs `index` (demonstration, step) by k-means++ seeding (Arthur and
/// Vassilvitskii 2007): the first uniformly, each next one with probability
/// proportional to the squared distance of its perception to the nearest drawn.
/// Deterministic for `rng`: the distances are updated in parallel, summed in order.
///
/// A pair whose nearest drawn pair c_a is at d from it cannot come nearer a new
/// pair c with |c - c_a| >= 2 d (the triangle inequality), so its distance is
/// not computed (with a margin far above the rounding: the same draws as
/// computing every distance, which the tests check).
fn spread_samples(index: &[(usize, usize)], demos: &[Demo], n: usize, m: usize, rng: &mut Rng) -> Vec<usize> {
    use rayon::prelude::*;
    let at = |q: usize| {
        let (di, t) = index[q];
        demos[di].p(t, n)
    };
    let sq = |a: &[f64], b: &[f64]| -> f64 { a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum() };
    let mut d2 = vec![f64::INFINITY; index.len()];
    // Each pair's nearest drawn pair, as a position in `drawn`.
    let mut near = vec![0usize; index.len()];
    // The squared distance of each drawn pair to the newest.
    let mut dc: Vec<f64> = Vec::with_capacity(m);
    let mut drawn = Vec::with_capacity(m);
    let mut next = rng.below(index.len() as u64) as usize;
    for _ in 0..m {
        drawn.push(next);
        let (c, newest) = (at(next), drawn.len() - 1);
        dc.clear();
        dc.extend(drawn.iter().map(|&j| sq(at(j), c)));
        d2.par_iter_mut().zip(near.par_iter_mut()).enumerate().with_min_len(1024).for_each(|(q, (dq, a))| {
            if dq.is_finite() && dc[*a] > 4.0 * *dq * (1.0 + PRUNE_MARGIN) {
                return;
            }
            let v = sq(at(q), c);
            if v < *dq {
                *dq = v;
                *a = newest;
            }
        });
        let total: f64 = d2.iter().sum();
        if total.is_nan() || total <= 0.0 {
            // Every pair is where a drawn one is: the rest in order.
            let rest: Vec<usize> = (0..index.len()).filter(|q| !drawn.contains(q)).collect();
            drawn.extend(rest.into_iter().take(m - drawn.len()));
            break;
        }
        next = weighted_pick(&d2, rng.uniform() * total);
    }
    drawn
}

/// The index where the running sum of `weights` first reaches `u` (a draw with
/// probability proportional to the weight, for u uniform in [0, sum)), never a
/// zero weight; the last positive one where rounding leaves u beyond the sum.
fn weighted_pick(weights: &[f64], mut u: f64) -> usize {
    for (q, &w) in weights.iter().enumerate() {
        u -= w;
        if u <= 0.0 && w > 0.0 {
            return q;
        }
    }
    weights.iter().rposition(|&w| w > 0.0).unwrap_or(0)
}

/// The relative margin of the spread draws' pruning: rounding errors of a
/// squared distance are some 1e-16 of it.
const PRUNE_MARGIN: f64 = 1e-9;

fn fuse(ring: &VecDeque<Vec<f64>>, gamma: &[f64], k: usize, out: &mut [f64]) {
    let den: f64 = (0..ring.len()).map(|i| gamma[i]).sum();
    out.iter_mut().for_each(|o| *o = 0.0);
    for (i, e) in ring.iter().enumerate() {
        let wgt = if den > 0.0 { gamma[i] / den } else { 1.0 / ring.len() as f64 };
        for c in 0..k {
            out[c] += wgt * e[i * k + c];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Recall from a memory that was never trained is an error, not zeros; one
    /// partial_fit step is training.
    #[test]
    fn an_untrained_memory_refuses_to_recall() {
        let cfg = SdmConfig { locations: 4, input_dim: 2, output_dim: 1, ..SdmConfig::default() };
        let mut mem = PredictiveSDM::new(cfg, 1, Gamma::Uniform).unwrap();
        let msg = mem.act(&[0.1, 0.2], None).unwrap_err().to_string();
        assert!(msg.contains("not trained"), "{msg}");
        assert!(mem.predict(&[0.1, 0.2], None).is_err() && mem.bank_estimates(&[0.1, 0.2], None).is_err());
        mem.partial_fit(&[0.1, 0.2], &[0.5]).unwrap();
        assert!(mem.act(&[0.1, 0.2], None).is_ok());
    }

    /// Copies of a fitted memory share one recall index, built once in the
    /// original, and recall what the original recalls; an unfitted memory's copy
    /// builds nothing.
    #[test]
    fn copies_of_a_fitted_memory_share_its_index() {
        let (m, n, t) = (crate::kernels::index::MIN_ROWS + 5, 4, 1500);
        let mut rng = Rng::with_stream(2, 0);
        let p: Vec<f64> = (0..t * n).map(|_| rng.normal()).collect();
        let a: Vec<f64> = (0..t * 2).map(|_| rng.normal()).collect();
        let demo = Demo::new(&p, &a, n, 2, 0).unwrap();
        let cfg = SdmConfig { locations: m, input_dim: n, output_dim: 2, ..SdmConfig::default() };
        let mut mem = PredictiveSDM::new(cfg, 2, Gamma::Uniform).unwrap();
        mem.initialize(&[demo]).unwrap();
        assert!(!mem.index.is_built() && !mem.clone().index.is_built(), "an unfitted copy builds no index");
        mem.fit(&[demo], 1, true).unwrap();
        let (one, two) = (mem.clone(), mem.clone());
        if crate::kernels::index::allowed() {
            assert!(one.index.shared_with(&mem.index) && two.index.shared_with(&one.index));
        }
        let probe = &p[..40 * n];
        assert_eq!(one.predict(probe, None).unwrap(), mem.predict(probe, None).unwrap());
    }

    /// With fewer locations than pairs, the initial addresses are spread over the
    /// perceptions: a cluster of 2% of the pairs far from the rest gets a
    /// location from k-means++ seeding at every seed tried, where drawing 5 of
    /// 1,000 pairs uniformly misses it 90% of the time (0.98^5). One location per
    /// pair copies every pair, as before.
    #[test]
    fn fewer_locations_than_pairs_start_spread_over_the_perceptions() {
        let t = 1000;
        // 980 perceptions near 0, 20 near 10 (one dimension).
        let p: Vec<f64> = (0..t)
            .map(|i| if i % 50 == 7 { 10.0 + 0.01 * i as f64 / t as f64 } else { 0.001 * (i % 13) as f64 })
            .collect();
        let a: Vec<f64> = p.iter().map(|x| 0.1 * x).collect();
        let demo = Demo::new(&p, &a, 1, 1, 0).unwrap();
        for seed in 0..20 {
            let cfg = SdmConfig { locations: 5, input_dim: 1, output_dim: 1, seed, ..SdmConfig::default() };
            let mut mem = PredictiveSDM::new(cfg, 0, Gamma::Uniform).unwrap();
            mem.initialize(&[demo]).unwrap();
            assert!(mem.w.iter().any(|&x| x > 5.0), "seed {seed}: no location by the far cluster: {:?}", mem.w);
            // Every address is one of the pairs' perceptions, no two the same pair.
            assert!(mem.w.iter().all(|x| p.contains(x)));
        }
        let cfg = SdmConfig { locations: t, input_dim: 1, output_dim: 1, ..SdmConfig::default() };
        let mut all = PredictiveSDM::new(cfg, 0, Gamma::Uniform).unwrap();
        all.initialize(&[demo]).unwrap();
        let (mut got, mut want) = (all.w.clone(), p.clone());
        got.sort_by(f64::total_cmp);
        want.sort_by(f64::total_cmp);
        assert_eq!(got, want, "one location per pair copies every pair");
    }

    /// The pruned spread draws are the draws of computing every distance (a
    /// transcription of k-means++ seeding without the pruning), on clustered and
    /// on uniform perceptions.
    #[test]
    fn pruned_spread_draws_are_the_plain_draws() {
        fn plain(index: &[(usize, usize)], demos: &[Demo], n: usize, m: usize, rng: &mut Rng) -> Vec<usize> {
            let at = |q: usize| demos[index[q].0].p(index[q].1, n);
            let mut d2 = vec![f64::INFINITY; index.len()];
            let mut drawn = Vec::new();
            let mut next = rng.below(index.len() as u64) as usize;
            for _ in 0..m {
                drawn.push(next);
                for (q, dq) in d2.iter_mut().enumerate() {
                    let v: f64 = at(q).iter().zip(at(next)).map(|(a, b)| (a - b) * (a - b)).sum();
                    if v < *dq {
                        *dq = v;
                    }
                }
                let total: f64 = d2.iter().sum();
                next = weighted_pick(&d2, rng.uniform() * total);
            }
            drawn
        }
        let mut rng = Rng::with_stream(9, 0);
        for clustered in [true, false] {
            let (t, n) = (3000, 4);
            let p: Vec<f64> = (0..t * n)
                .map(|i| if clustered { (i / n % 7) as f64 * 3.0 + 0.1 * rng.normal() } else { rng.uniform() })
                .collect();
            let a = vec![0.0; t];
            let demo = Demo::new(&p, &a, n, 1, 0).unwrap();
            let index: Vec<(usize, usize)> = (0..t).map(|s| (0, s)).collect();
            for m in [1, 10, 500] {
                let (mut r1, mut r2) = (Rng::new(m as u64), Rng::new(m as u64));
                let got = spread_samples(&index, &[demo], n, m, &mut r1);
                assert_eq!(got, plain(&index, &[demo], n, m, &mut r2), "clustered {clustered}, m {m}");
            }
        }
    }

    /// The info record holds what the getters say, before and after fitting.
    #[test]
    fn info_is_the_getters_before_and_after_fitting() {
        let (mut rng, n) = (Rng::with_stream(9, 0), 3);
        let p: Vec<f64> = (0..50 * n).map(|_| rng.normal()).collect();
        let a: Vec<f64> = (0..50 * 2).map(|_| rng.normal()).collect();
        let cfg = SdmConfig { locations: 20, input_dim: n, output_dim: 2, ..SdmConfig::default() };
        let mut mem = PredictiveSDM::new(cfg, 2, Gamma::Learned).unwrap();
        for fitted in [false, true] {
            let want = SdmInfo {
                locations: 20,
                input_dim: n,
                output_dim: 2,
                temperature: mem.temperature(),
                steps_trained: mem.steps_trained(),
                fitted,
                history: 2,
                gamma_mode: GammaMode::Learned,
            };
            assert_eq!(mem.info(), want);
            mem.fit(&[Demo::new(&p, &a, n, 2, 0).unwrap()], 1, false).unwrap();
        }
        assert_eq!(mem.info().steps_trained, 50);
    }

    /// Observing steps instead of acting on them changes no later act: runs of
    /// observed steps shorter than, as long as and longer than the history, at the
    /// start and in the middle of a trial, give the bits of acting every step.
    #[test]
    fn observed_steps_fuse_as_acted_ones() {
        let (m, n, t) = (crate::kernels::index::MIN_ROWS + 5, 3, 600);
        let mut rng = Rng::with_stream(5, 0);
        let p: Vec<f64> = (0..t * n).map(|_| rng.normal()).collect();
        let a: Vec<f64> = (0..t * 2).map(|_| rng.normal()).collect();
        let demo = Demo::new(&p, &a, n, 2, 0).unwrap();
        let cfg = SdmConfig { locations: m, input_dim: n, output_dim: 2, ..SdmConfig::default() };
        let mut mem = PredictiveSDM::new(cfg, 4, Gamma::Learned).unwrap();
        mem.fit(&[demo], 1, false).unwrap();
        let (mut eager, mut lazy) = (mem.clone(), mem.clone());
        // Acted at these steps, observed at the others.
        let acted = [3usize, 4, 9, 10, 30, 31, 32, 39];
        for s in 0..40 {
            let q = &p[s * n..(s + 1) * n];
            let full = eager.act(q, None).unwrap();
            if acted.contains(&s) {
                assert_eq!(lazy.act(q, None).unwrap(), full, "step {s}");
                assert_eq!(lazy.fused_terms(), eager.fused_terms(), "step {s}");
            } else {
                lazy.observe(q).unwrap();
            }
        }
        assert!(lazy.observe(&[0.0; 2]).is_err(), "a perception of the wrong length");
    }

    /// A stream whose action is a function of the perception `lag` steps back
    /// (m_t = p_{t-lag}[0]; the perceptions are independent): bank `lag`, indexed by
    /// p_{t-lag}, must learn it, and then estimates the first component of the
    /// perception it is given. Returns the correlation and RMS of that estimate with
    /// p[0] on fresh perceptions, after one epoch from the given initialisation.
    fn lagged_bank_fit(lag: usize, old_init: bool) -> (f64, f64) {
        let (n, t_len, history) = (3, 1200, 4);
        let stream = |seed: u64| {
            let mut rng = Rng::with_stream(seed, 0);
            let p: Vec<f64> = (0..t_len * n).map(|_| rng.uniform()).collect();
            let m: Vec<f64> = (0..t_len).map(|t| if t >= lag { p[(t - lag) * n] } else { 0.5 }).collect();
            (p, m)
        };
        let (p, m) = stream(11);
        let demo = Demo::new(&p, &m, n, 1, 0).unwrap();
        // "samples-current": every bank a copy of the sampled pair's current motor.
        let init = if old_init { InitKind::SamplesCurrent } else { InitKind::Samples };
        let cfg = SdmConfig { locations: t_len, input_dim: n, output_dim: 1, init, ..SdmConfig::default() };
        let mut mem = PredictiveSDM::new(cfg, history, Gamma::Uniform).unwrap();
        mem.fit(&[demo], 1, false).unwrap();
        let (q, _) = stream(12);
        let (mut est, mut truth) = (Vec::new(), Vec::new());
        for row in q.chunks_exact(n).take(400) {
            est.push(mem.bank_estimates(row, None).unwrap()[lag]);
            truth.push(row[0]);
        }
        (correlation(&est, &truth), rms(&est, &truth))
    }

    fn correlation(a: &[f64], b: &[f64]) -> f64 {
        let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
        let (ma, mb) = (mean(a), mean(b));
        let cov: f64 = a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum();
        let va: f64 = a.iter().map(|x| (x - ma).powi(2)).sum();
        let vb: f64 = b.iter().map(|y| (y - mb).powi(2)).sum();
        cov / (va * vb).sqrt()
    }

    fn rms(a: &[f64], b: &[f64]) -> f64 {
        (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.len() as f64).sqrt()
    }

    /// Bank i learns the action i steps after its perception when it starts from
    /// m_{tau+i} (the initialisation from samples); it does not when every bank
    /// starts from m_tau, the sampled pair's current motor. p[0] is uniform on
    /// [0, 1): a guess of its mean has RMS 0.29 and correlation 0. The tolerance is
    /// RMS 0.1 (measured: 0.075 at lags 1 and 3; the old start 0.27-0.28).
    #[test]
    fn bank_i_learns_the_action_i_steps_later() {
        for lag in [1, 3] {
            let (corr, err) = lagged_bank_fit(lag, false);
            assert!(corr > 0.95 && err < 0.1, "bank {lag}: correlation {corr:.3}, RMS {err:.3}");
            let (corr_old, err_old) = lagged_bank_fit(lag, true);
            assert!(corr_old < 0.9 && err_old > 0.2, "old bank {lag}: correlation {corr_old:.3}, RMS {err_old:.3}");
        }
    }
}
