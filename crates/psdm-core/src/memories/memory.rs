//! The one interface every memory a navigator drives offers, in the style of
//! parry's `Shape` beside `TypedShape`: [`Memory`] holds what a navigator calls
//! (the dimensions, fit, act, recall), and [`Memory::to_model`] is the typed view,
//! the memory as the model file knows it. A navigator holds a `Box<dyn Memory>`
//! and never asks which kind it holds; only `Model::into_memory` (here, so that
//! the file format does not depend on this trait), which builds a memory from
//! what a file holds, matches over kinds.
//!
//! A new kind implements this trait (docs/architecture.md, "How to add a memory
//! kind"); it runs in a navigator at once, and can be saved once the model file
//! knows it.

use std::fmt::Debug;

use crate::demo::Demo;
use crate::error::{CoreError, Result};
use crate::file::Model;
use crate::memories::nearest::NearestNeighbour;
use crate::memories::predictive::PredictiveSDM;
use crate::memories::self_organizing::SelfOrganizingSDM;

/// What a memory recalled for one address: the locations that answered, with
/// their weights (highest first), and, for a memory that fuses several estimates
/// (the predictive memory's banks, equation 6), the terms it fused as (weight,
/// estimate in the memory's own units), newest first. `terms` is empty for a
/// memory whose answer is one estimate, the output itself.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Recall {
    pub top: Vec<(usize, f64)>,
    pub terms: Vec<(f64, Vec<f64>)>,
}

/// A memory from perception addresses to motor outputs, as a navigator drives it.
pub trait Memory: Debug + Send + Sync {
    /// The kind's name, as the model file writes it ("predictive", ...).
    fn kind(&self) -> &'static str;
    /// (input_dim, output_dim): the address's length and the output's.
    fn dims(&self) -> (usize, usize);
    /// Fits the memory from scratch on demonstrations of its own dimensions.
    fn fit(&mut self, demos: &[Demo<'_>], epochs: usize) -> Result<()>;
    /// The output for one address into `out` (output_dim values); a memory with
    /// a history extends it.
    fn act_into(&mut self, address: &[f64], out: &mut [f64]) -> Result<()>;
    /// Extends the history by `address` without computing the output (a step
    /// another controller drives): the next `act_into` returns what it would have
    /// had every step been acted on. Nothing for a memory without a history.
    fn observe(&mut self, address: &[f64]) -> Result<()> {
        let _ = address;
        Ok(())
    }
    /// Forgets the history of addresses (a new trial); nothing for a memory without one.
    fn reset(&mut self) {}
    /// The recall temperature lambda of a memory that weighs its locations by
    /// exp(-d^2 / lambda); None for one that does not (the lookup table).
    fn recall_temperature(&self) -> Option<f64> {
        None
    }
    /// How many locations (stored addresses) it has.
    fn locations(&self) -> usize;
    /// The locations' addresses, locations x input_dim, row-major.
    fn addresses(&self) -> &[f64];
    /// What the last `act_into` recalled: the `k` locations of highest weight for
    /// `address` (the address of that step) and the fused terms.
    fn recall(&self, address: &[f64], k: usize) -> Result<Recall>;
    /// A fresh, unfitted memory with every parameter of this one but the input
    /// dimension (the destination navigator widens the address by its code).
    fn with_input_dim(&self, input_dim: usize) -> Result<Box<dyn Memory>>;
    /// The memory as the model file stores it; None for a kind the file format
    /// does not know (it then cannot be saved, and saving says so).
    fn to_model(&self) -> Option<Model>;
    /// A boxed copy (`Box<dyn Memory>` is `Clone` through it).
    fn clone_box(&self) -> Box<dyn Memory>;
}

impl Model {
    /// The memory a navigator drives; Kanerva's SDM, binary and addressed by
    /// bits, drives none (an error naming `origin`, the file).
    pub fn into_memory(self, origin: &str) -> Result<Box<dyn Memory>> {
        Ok(match self {
            Model::Kanerva(_) => {
                return Err(CoreError::ModelFile {
                    origin: origin.into(),
                    reason: "a KanervaSDM cannot drive the robot".into(),
                });
            }
            Model::SelfOrganizing(s) => Box::new(s),
            Model::Predictive(p) => Box::new(p),
            Model::NearestNeighbour(t) => Box::new(t),
        })
    }
}

impl Clone for Box<dyn Memory> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

/// The `k` entries of highest weight among the positive ones of `weights`,
/// highest first (ties: the lower index first).
pub fn top_k(weights: &[f64], k: usize) -> Vec<(usize, f64)> {
    let mut idx: Vec<usize> = (0..weights.len()).filter(|&j| weights[j] > 0.0).collect();
    idx.sort_by(|&a, &b| weights[b].total_cmp(&weights[a]).then(a.cmp(&b)));
    idx.into_iter().take(k).map(|j| (j, weights[j])).collect()
}

impl Memory for PredictiveSDM {
    fn kind(&self) -> &'static str {
        "predictive"
    }
    fn dims(&self) -> (usize, usize) {
        (self.config().input_dim, self.config().output_dim)
    }
    fn fit(&mut self, demos: &[Demo<'_>], epochs: usize) -> Result<()> {
        PredictiveSDM::fit(self, demos, epochs, false)
    }
    fn act_into(&mut self, address: &[f64], out: &mut [f64]) -> Result<()> {
        PredictiveSDM::act_into(self, address, None, out)
    }
    fn observe(&mut self, address: &[f64]) -> Result<()> {
        PredictiveSDM::observe(self, address)
    }
    fn reset(&mut self) {
        PredictiveSDM::reset(self)
    }
    fn recall_temperature(&self) -> Option<f64> {
        Some(self.temperature())
    }
    fn locations(&self) -> usize {
        self.config().locations
    }
    fn addresses(&self) -> &[f64] {
        PredictiveSDM::addresses(self)
    }
    fn recall(&self, address: &[f64], k: usize) -> Result<Recall> {
        Ok(Recall { top: top_k(&self.saliency(address, None)?, k), terms: self.fused_terms() })
    }
    fn with_input_dim(&self, input_dim: usize) -> Result<Box<dyn Memory>> {
        let cfg = crate::SdmConfig { input_dim, ..self.config().clone() };
        Ok(Box::new(PredictiveSDM::new(cfg, self.history(), self.gamma_spec())?))
    }
    fn to_model(&self) -> Option<Model> {
        Some(Model::Predictive(self.clone()))
    }
    fn clone_box(&self) -> Box<dyn Memory> {
        Box::new(self.clone())
    }
}

/// The history-0 predictive memory it wraps, but for its name, its recall (equation
/// 5's one estimate, no fused terms) and what it builds and saves as.
impl Memory for SelfOrganizingSDM {
    fn kind(&self) -> &'static str {
        "self-organizing"
    }
    fn dims(&self) -> (usize, usize) {
        Memory::dims(&self.inner)
    }
    fn fit(&mut self, demos: &[Demo<'_>], epochs: usize) -> Result<()> {
        Memory::fit(&mut self.inner, demos, epochs)
    }
    fn act_into(&mut self, address: &[f64], out: &mut [f64]) -> Result<()> {
        Memory::act_into(&mut self.inner, address, out)
    }
    fn reset(&mut self) {
        Memory::reset(&mut self.inner)
    }
    fn recall_temperature(&self) -> Option<f64> {
        Memory::recall_temperature(&self.inner)
    }
    fn locations(&self) -> usize {
        Memory::locations(&self.inner)
    }
    fn addresses(&self) -> &[f64] {
        Memory::addresses(&self.inner)
    }
    /// Equation 5's one estimate: no terms.
    fn recall(&self, address: &[f64], k: usize) -> Result<Recall> {
        Ok(Recall { top: top_k(&self.saliency(address, None)?, k), terms: Vec::new() })
    }
    fn with_input_dim(&self, input_dim: usize) -> Result<Box<dyn Memory>> {
        let cfg = crate::SdmConfig { input_dim, ..self.config().clone() };
        Ok(Box::new(SelfOrganizingSDM::new(cfg)?))
    }
    fn to_model(&self) -> Option<Model> {
        Some(Model::SelfOrganizing(self.clone()))
    }
    fn clone_box(&self) -> Box<dyn Memory> {
        Box::new(self.clone())
    }
}

impl Memory for NearestNeighbour {
    fn kind(&self) -> &'static str {
        "nearest-neighbour"
    }
    fn dims(&self) -> (usize, usize) {
        (self.input_dim(), self.output_dim())
    }
    fn fit(&mut self, demos: &[Demo<'_>], _epochs: usize) -> Result<()> {
        NearestNeighbour::fit(self, demos)
    }
    fn act_into(&mut self, address: &[f64], out: &mut [f64]) -> Result<()> {
        NearestNeighbour::act_into(self, address, out)
    }
    fn locations(&self) -> usize {
        self.len()
    }
    fn addresses(&self) -> &[f64] {
        self.keys()
    }
    /// The nearest pair, weight 1; no terms.
    fn recall(&self, address: &[f64], _k: usize) -> Result<Recall> {
        Ok(Recall { top: vec![(self.nearest(address)?, 1.0)], terms: Vec::new() })
    }
    fn with_input_dim(&self, input_dim: usize) -> Result<Box<dyn Memory>> {
        Ok(Box::new(NearestNeighbour::new(input_dim, self.output_dim())?))
    }
    fn to_model(&self) -> Option<Model> {
        Some(Model::NearestNeighbour(self.clone()))
    }
    fn clone_box(&self) -> Box<dyn Memory> {
        Box::new(self.clone())
    }
}
