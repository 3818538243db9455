//! The exception tree and the one place where core and simulator errors become
//! Python exceptions: [`Error`] takes either (and a `PyErr`) through `From`, so a
//! binding writes `?` on any of them, and turns into the exception once, on the
//! way out to Python.

use psdm_core::CoreError;
use psdm_sim::SimError;
use pyo3::create_exception;
use pyo3::exceptions::{PyFileNotFoundError, PyKeyboardInterrupt, PyOSError, PyValueError};
use pyo3::prelude::*;

create_exception!(_psdm, PsdmError, PyValueError, "Root of every error psdm raises for bad input.");
create_exception!(_psdm, DimensionError, PsdmError, "An array of the wrong shape or length.");
create_exception!(_psdm, ParameterError, PsdmError, "A parameter outside its documented range.");
create_exception!(_psdm, NonFiniteError, PsdmError, "NaN or infinity in an input array.");
create_exception!(_psdm, EmptyInputError, PsdmError, "No data where some is needed.");
create_exception!(_psdm, ModelFileError, PsdmError, "A model file that is truncated, foreign or inconsistent.");
create_exception!(_psdm, ModelVersionError, ModelFileError, "A model file written by a newer psdm.");

create_exception!(_psdm, ArenaError, PsdmError, "An arena file that is malformed or inconsistent.");
create_exception!(_psdm, LogError, PsdmError, "A teleoperation log that cannot be read.");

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
        CoreError::Io { ref source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(msg)
        }
        CoreError::Io { .. } => PyOSError::new_err(msg),
    }
}

fn sim_err(e: SimError) -> PyErr {
    let msg = e.to_string();
    match e {
        SimError::Arena { .. } => ArenaError::new_err(msg),
        SimError::Log { .. } => LogError::new_err(msg),
        SimError::Argument { .. } => ParameterError::new_err(msg),
        SimError::Core(c) => core_err(c),
        SimError::Io { ref source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(msg)
        }
        SimError::Io { .. } => PyOSError::new_err(msg),
    }
}

/// Any error a binding meets; becomes the matching `psdm` exception.
pub enum Error {
    Core(CoreError),
    Sim(SimError),
    Py(PyErr),
}

/// What every binding returns.
pub type Result<T> = std::result::Result<T, Error>;

impl From<CoreError> for Error {
    fn from(e: CoreError) -> Self {
        Error::Core(e)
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
        match e {
            Error::Core(c) => core_err(c),
            Error::Sim(s) => sim_err(s),
            Error::Py(p) => p,
        }
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("PsdmError", py.get_type::<PsdmError>())?;
    m.add("DimensionError", py.get_type::<DimensionError>())?;
    m.add("ParameterError", py.get_type::<ParameterError>())?;
    m.add("NonFiniteError", py.get_type::<NonFiniteError>())?;
    m.add("EmptyInputError", py.get_type::<EmptyInputError>())?;
    m.add("ModelFileError", py.get_type::<ModelFileError>())?;
    m.add("ModelVersionError", py.get_type::<ModelVersionError>())?;
    m.add("ArenaError", py.get_type::<ArenaError>())?;
    m.add("LogError", py.get_type::<LogError>())?;
    Ok(())
}
