//! The self-organizing SDM (seed section 3): a predictive SDM with no history, so one
//! motor bank; its output is equation 5. Wrapping keeps one implementation of the
//! equations, and makes `history = 0` equal to this memory by construction.

use crate::config::{Gamma, SdmConfig};
use crate::demo::Demo;
use crate::error::Result;
use crate::memories::predictive::PredictiveSDM;

#[derive(Clone, Debug)]
pub struct SelfOrganizingSDM {
    pub(crate) inner: PredictiveSDM,
}

impl SelfOrganizingSDM {
    pub fn new(cfg: SdmConfig) -> Result<Self> {
        Ok(SelfOrganizingSDM { inner: PredictiveSDM::new(cfg, 0, Gamma::Uniform)? })
    }

    /// Wraps a predictive memory of history 0 (the same memory seen as section 3's).
    pub fn from_predictive(inner: PredictiveSDM) -> Result<Self> {
        if inner.history() != 0 {
            return Err(crate::error::CoreError::parameter("history", inner.history(), "0 for a self-organizing SDM"));
        }
        Ok(SelfOrganizingSDM { inner })
    }

    pub fn config(&self) -> &SdmConfig {
        self.inner.config()
    }
    pub fn addresses(&self) -> &[f64] {
        self.inner.addresses()
    }
    pub fn counts(&self) -> &[f64] {
        self.inner.counts()
    }
    /// Motor prototypes m_j, m x k.
    pub fn motors(&self) -> &[f64] {
        self.inner.banks()
    }
    pub fn temperature(&self) -> f64 {
        self.inner.temperature()
    }
    pub fn steps_trained(&self) -> u64 {
        self.inner.steps_trained()
    }
    pub fn is_fitted(&self) -> bool {
        self.inner.is_fitted()
    }

    pub fn saliency(&self, p: &[f64], temperature: Option<f64>) -> Result<Vec<f64>> {
        self.inner.saliency(p, temperature)
    }
    pub fn fit(&mut self, demos: &[Demo], epochs: usize, warm_start: bool) -> Result<()> {
        self.inner.fit(demos, epochs, warm_start)
    }
    pub fn initialize(&mut self, demos: &[Demo]) -> Result<()> {
        self.inner.initialize(demos)
    }
    pub fn partial_fit(&mut self, p: &[f64], m: &[f64]) -> Result<()> {
        self.inner.partial_fit(p, m)
    }
    /// The output o = sum_j P_j m_j (equation 5); no state is kept between calls.
    pub fn act(&mut self, p: &[f64], temperature: Option<f64>) -> Result<Vec<f64>> {
        self.inner.act(p, temperature)
    }
    pub fn act_into(&mut self, p: &[f64], temperature: Option<f64>, out: &mut [f64]) -> Result<()> {
        self.inner.act_into(p, temperature, out)
    }
    pub fn predict(&self, perceptions: &[f64], temperature: Option<f64>) -> Result<Vec<f64>> {
        self.inner.predict(perceptions, temperature)
    }
    pub fn reset(&mut self) {
        self.inner.reset()
    }
    pub fn as_predictive(&self) -> &PredictiveSDM {
        &self.inner
    }
}
