//! The one error type of psdm-sim.

use thiserror::Error;

pub type Result<T> = std::result::Result<T, SimError>;

#[derive(Debug, Error)]
pub enum SimError {
    /// An arena file or description that is malformed or inconsistent.
    #[error("{origin}: {field}: {message}")]
    Arena { origin: String, field: String, message: String },
    /// A teleoperation log that cannot be read.
    #[error("{origin}: {message}")]
    Log { origin: String, message: String },
    /// A bad argument to a simulation call (a start pose inside an obstacle, an unknown route).
    #[error("{name}: {message}")]
    Argument { name: String, message: String },
    /// An error from the memory a controller drives.
    #[error(transparent)]
    Core(#[from] psdm_core::CoreError),
    #[error("{path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
}

impl SimError {
    pub fn arena(origin: &str, field: impl Into<String>, message: impl Into<String>) -> Self {
        SimError::Arena { origin: origin.to_string(), field: field.into(), message: message.into() }
    }
    pub fn argument(name: &str, message: impl Into<String>) -> Self {
        SimError::Argument { name: name.to_string(), message: message.into() }
    }
}
