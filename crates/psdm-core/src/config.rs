//! Parameters shared by the self-organizing and the predictive memory; the defaults live here.

use crate::error::{CoreError, Result};
use crate::schedule::ScheduleKind;
use serde::{Deserialize, Serialize};

/// K of a predictive memory built without a history: 8 past perceptions, 9 banks.
pub const DEFAULT_HISTORY: usize = 8;

/// Where the fusion weights gamma come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GammaMode {
    /// gamma_i = 1 / H.
    Uniform,
    /// Given by the user.
    Given,
    /// Fitted after training by non-negative least squares, normalised to sum 1.
    Learned,
}

impl GammaMode {
    pub fn name(self) -> &'static str {
        match self {
            GammaMode::Uniform => "uniform",
            GammaMode::Given => "given",
            GammaMode::Learned => "learned",
        }
    }
}

/// How a predictive memory weighs its banks' estimates (equation 6's gamma): the
/// one argument that says it, so that no impossible combination can be built.
#[derive(Clone, Debug, PartialEq, Default)]
pub enum Gamma {
    /// gamma_i = 1 / H.
    #[default]
    Uniform,
    /// Given by the user: H non-negative weights, not all 0.
    Given(Vec<f64>),
    /// Fitted after training by non-negative least squares, normalised to sum 1.
    Learned,
}

impl Gamma {
    /// The gamma named `s`: "uniform" or "learned" (given weights are a [`Gamma::Given`]).
    pub fn named(s: &str) -> Result<Gamma> {
        match s {
            "uniform" => Ok(Gamma::Uniform),
            "learned" => Ok(Gamma::Learned),
            other => Err(CoreError::parameter(
                "gamma",
                format!("'{other}'"),
                "'uniform', 'learned' or a sequence of history + 1 weights",
            )),
        }
    }

    pub fn mode(&self) -> GammaMode {
        match self {
            Gamma::Uniform => GammaMode::Uniform,
            Gamma::Given(_) => GammaMode::Given,
            Gamma::Learned => GammaMode::Learned,
        }
    }
}

/// The fusion weights of a predictive memory built without them: uniform.
pub const DEFAULT_GAMMA: GammaMode = GammaMode::Uniform;

/// How the sensory addresses (and motor prototypes) are initialised by `fit`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum InitKind {
    /// Uniform at random inside the per-dimension range of the training data.
    Random,
    /// Copies of training samples drawn at random (without replacement while possible);
    /// bank i of a location copies the motor i steps after its sample (its target).
    Samples,
    /// As `Samples`, but every bank copies the sample's own motor m_tau. With the
    /// little training one epoch gives, bank i then stays near the current action
    /// at p_{t-i}, and equation 6 is mostly a moving average of the Markov policy
    /// over the history: the smoothing that the methods beyond the seed were built
    /// and measured with (docs/memories.md, "Initialisation").
    #[serde(rename = "samples-current")]
    SamplesCurrent,
}

impl InitKind {
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "random" => Ok(InitKind::Random),
            "samples" => Ok(InitKind::Samples),
            "samples-current" => Ok(InitKind::SamplesCurrent),
            other => {
                Err(CoreError::parameter("init", format!("'{other}'"), "'random', 'samples' or 'samples-current'"))
            }
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            InitKind::Random => "random",
            InitKind::Samples => "samples",
            InitKind::SamplesCurrent => "samples-current",
        }
    }
}

/// Every parameter of a self-organizing SDM. `Default` gives the documented defaults.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SdmConfig {
    /// m, the number of locations (hidden units).
    pub locations: usize,
    /// n, the perception (address) dimension.
    pub input_dim: usize,
    /// k, the motor (data) dimension.
    pub output_dim: usize,
    pub seed: u64,
    /// lambda at the first training step.
    pub temperature_start: f64,
    /// lambda at the last training step, and the recall temperature after `fit`.
    pub temperature_end: f64,
    pub schedule: ScheduleKind,
    /// beta of equation 4, in (0, 1).
    pub beta: f64,
    /// n_j before the first update (equation 3), > 0.
    pub initial_count: f64,
    pub init: InitKind,
}

impl Default for SdmConfig {
    fn default() -> Self {
        SdmConfig {
            locations: 256,
            input_dim: 16,
            output_dim: 2,
            seed: 0,
            temperature_start: 4.0,
            temperature_end: 0.05,
            schedule: ScheduleKind::Geometric,
            beta: 0.05,
            initial_count: 1.0,
            init: InitKind::Samples,
        }
    }
}

impl SdmConfig {
    /// Checks every parameter; the error names the first one out of range.
    pub fn validate(&self) -> Result<()> {
        if self.locations == 0 {
            return Err(CoreError::parameter("locations", self.locations, "an integer >= 1"));
        }
        if self.input_dim == 0 {
            return Err(CoreError::parameter("input_dim", self.input_dim, "an integer >= 1"));
        }
        if self.output_dim == 0 {
            return Err(CoreError::parameter("output_dim", self.output_dim, "an integer >= 1"));
        }
        check_temperature("temperature_start", self.temperature_start)?;
        check_temperature("temperature_end", self.temperature_end)?;
        if !(self.beta > 0.0 && self.beta < 1.0) {
            return Err(CoreError::parameter("beta", self.beta, "a number in the open interval (0, 1)"));
        }
        if !(self.initial_count > 0.0 && self.initial_count.is_finite()) {
            return Err(CoreError::parameter("initial_count", self.initial_count, "a finite number > 0"));
        }
        Ok(())
    }
}

/// A temperature must be a finite number > 0.
pub fn check_temperature(name: &str, t: f64) -> Result<()> {
    if t > 0.0 && t.is_finite() { Ok(()) } else { Err(CoreError::parameter(name, t, "a finite number > 0")) }
}
