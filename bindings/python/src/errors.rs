//! The one conversion from core errors to Python exceptions.

use pyo3::create_exception;
use pyo3::exceptions::{PyKeyboardInterrupt, PyValueError};
use pyo3::PyErr;

create_exception!(
    pointillist,
    ParameterError,
    PyValueError,
    "A parameter or input is invalid; the message says what is allowed."
);

/// Wraps a core error so `?` converts it.
pub struct CoreError(pub pointillist::Error);

impl From<pointillist::Error> for CoreError {
    fn from(e: pointillist::Error) -> Self {
        CoreError(e)
    }
}

impl From<CoreError> for PyErr {
    fn from(e: CoreError) -> PyErr {
        match e.0 {
            pointillist::Error::Cancelled => PyKeyboardInterrupt::new_err("cancelled"),
            other => ParameterError::new_err(other.to_string()),
        }
    }
}

/// Converts a core error raised outside the funnel.
pub fn py_err(e: pointillist::Error) -> PyErr {
    PyErr::from(CoreError(e))
}
