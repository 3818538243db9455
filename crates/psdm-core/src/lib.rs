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
pub mod config;
pub mod demo;
pub mod error;
pub mod hamming;
pub mod index;
pub mod kanerva;
pub mod model_file;
pub mod nearest;
pub mod nnls;
pub mod predictive;
pub mod recall;
pub mod rng;
pub mod saliency;
pub mod schedule;
pub mod self_organizing;
pub mod simd;
pub mod update;

pub use config::{DEFAULT_GAMMA, DEFAULT_HISTORY, GammaMode, InitKind, SdmConfig};
pub use demo::{Demo, OwnedDemo};
pub use error::{CoreError, Result};
pub use kanerva::KanervaSDM;
pub use model_file::{Extra, FORMAT_VERSION, Model};
pub use nearest::NearestNeighbour;
pub use predictive::PredictiveSDM;
pub use schedule::ScheduleKind;
pub use self_organizing::SelfOrganizingSDM;
