//! psdm-core: the memories of Rao & Fuentes' predictive sparse distributed memory.
//!
//! - [`KanervaSDM`]: Kanerva's binary SDM (seed section 2.1), bit-packed addresses.
//! - [`SelfOrganizingSDM`]: soft competitive learning of sensory and motor basis
//!   vectors with an annealed temperature (seed section 3, equations 1-5).
//! - [`PredictiveSDM`]: one motor bank per time offset, gamma-weighted fusion
//!   (seed section 4, equation 6).
//!
//! Pure Rust: no Python, no I/O but (de)serialisation of model files.

pub mod cancel;
mod config;
mod demo;
mod error;
pub mod file;
mod kernels;
mod memories;
pub mod pool;
pub mod rng;
mod schedule;

pub use config::{DEFAULT_GAMMA, DEFAULT_HISTORY, Gamma, GammaMode, InitKind, SdmConfig};
pub use demo::{Demo, OwnedDemo};
pub use error::{CoreError, Result};
pub use file::{Extra, FORMAT_VERSION, Model};
/// The k-d tree over rows of f64 (exact nearest neighbours): the layers above
/// find where a location was learned with it.
pub use kernels::index::KdTree;
/// Equation 2's dense saliencies over all addresses (the reference a benchmark
/// compares the recall over the cut with).
pub use kernels::simd::saliency_into as dense_saliency_into;
/// The compiled variants of the kernels, and which one this CPU runs.
pub use kernels::{hamming::Kernel as HammingKernel, simd::Level as SimdLevel};
pub use memories::kanerva::{KanervaInfo, KanervaSDM};
pub use memories::memory::{Memory, Recall, top_k};
pub use memories::nearest::{NearestInfo, NearestNeighbour};
pub use memories::predictive::{PredictiveSDM, SdmInfo};
pub use memories::self_organizing::SelfOrganizingSDM;
pub use schedule::ScheduleKind;
