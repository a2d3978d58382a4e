//! The GIL funnel: every core call that can take more than microseconds
//! runs here, with the GIL released, and its error converted once.

use crate::errors::CoreError;
use pyo3::prelude::*;

/// Runs `f` without the GIL and converts its error.
pub fn run<T, F>(py: Python<'_>, f: F) -> PyResult<T>
where
    T: Send,
    F: Send + FnOnce() -> Result<T, pointillist::Error>,
{
    py.detach(f).map_err(|e| PyErr::from(CoreError(e)))
}
