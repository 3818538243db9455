//! The exception tree and the one place where core and simulator errors become
//! Python exceptions: [`Error`] takes either (and a `PyErr`) through `From`, so a
//! binding writes `?` on any of them, and turns into the exception once, on the
//! way out to Python.

use psdm_core::CoreError;
use psdm_sim::SimError;
use pyo3::create_exception;
use pyo3::exceptions::{PyFileNotFoundError, PyKeyboardInterrupt, PyOSError, PyValueError};
use pyo3::prelude::*;

/// Each exception once: its class (under its base) and its registration.
macro_rules! exceptions {
    ($($name:ident($base:ty, $doc:literal)),* $(,)?) => {
        $(create_exception!(_psdm, $name, $base, $doc);)*
        pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
            $(m.add(stringify!($name), m.py().get_type::<$name>())?;)*
            Ok(())
        }
    };
}

exceptions! {
    PsdmError(PyValueError, "Root of every error psdm raises for bad input."),
    DimensionError(PsdmError, "An array of the wrong shape or length."),
    ParameterError(PsdmError, "A parameter outside its documented range."),
    NonFiniteError(PsdmError, "NaN or infinity in an input array."),
    EmptyInputError(PsdmError, "No data where some is needed."),
    ModelFileError(PsdmError, "A model file that is truncated, foreign or inconsistent."),
    ModelVersionError(ModelFileError, "A model file written by a newer psdm."),
    ArenaError(PsdmError, "An arena file that is malformed or inconsistent."),
    LogError(PsdmError, "A teleoperation log that cannot be read."),
}

/// A missing file is FileNotFoundError, any other I/O failure OSError.
fn io_err(source: &std::io::Error, msg: String) -> PyErr {
    match source.kind() {
        std::io::ErrorKind::NotFound => PyFileNotFoundError::new_err(msg),
        _ => PyOSError::new_err(msg),
    }
}

fn core_err(e: CoreError) -> PyErr {
    let msg = e.to_string();
    match e {
        CoreError::Dimension { .. } => DimensionError::new_err(msg),
        CoreError::NonFinite { .. } => NonFiniteError::new_err(msg),
        CoreError::Empty(_) => EmptyInputError::new_err(msg),
        CoreError::Parameter { .. } => ParameterError::new_err(msg),
        CoreError::ModelFile { .. } => ModelFileError::new_err(msg),
        CoreError::ModelVersion { .. } => ModelVersionError::new_err(msg),
        CoreError::Interrupted => PyKeyboardInterrupt::new_err(msg),
        CoreError::Io { ref source, .. } => io_err(source, msg),
    }
}

/// Any error a binding meets (a core error arrives as the simulator's
/// `SimError::Core`); becomes the matching `psdm` exception.
pub enum Error {
    Sim(SimError),
    Py(PyErr),
}

/// What every binding returns.
pub type Result<T> = std::result::Result<T, Error>;

impl From<CoreError> for Error {
    fn from(e: CoreError) -> Self {
        Error::Sim(SimError::Core(e))
    }
}

impl From<SimError> for Error {
    fn from(e: SimError) -> Self {
        Error::Sim(e)
    }
}

impl From<PyErr> for Error {
    fn from(e: PyErr) -> Self {
        Error::Py(e)
    }
}

impl From<Error> for PyErr {
    fn from(e: Error) -> Self {
        let s = match e {
            Error::Py(p) => return p,
            Error::Sim(s) => s,
        };
        let msg = s.to_string();
        match s {
            SimError::Arena { .. } => ArenaError::new_err(msg),
            SimError::Log { .. } => LogError::new_err(msg),
            SimError::Argument { .. } => ParameterError::new_err(msg),
            SimError::Core(c) => core_err(c),
            SimError::Io { ref source, .. } => io_err(source, msg),
        }
    }
}
