//! NumPy conversions: owned outputs move into NumPy without a copy;
//! inputs are borrowed C-contiguous float64 arrays.

use numpy::ndarray::Array2;
use numpy::PyUntypedArrayMethods;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray2};
use pointillist::points::PointSet;
use pointillist::Error;
use pyo3::prelude::*;

/// Moves a row-major buffer into an `(n, dim)` NumPy array (no copy).
pub fn to_numpy(py: Python<'_>, data: Vec<f64>, dim: usize) -> PyResult<Bound<'_, PyArray2<f64>>> {
    let n = data.len().checked_div(dim).unwrap_or(0);
    let arr = Array2::from_shape_vec((n, dim), data).map_err(|e| {
        crate::errors::ParameterError::new_err(format!("internal shape error: {e}"))
    })?;
    Ok(arr.into_pyarray(py))
}

/// Moves a point set into NumPy.
pub fn points_to_numpy(py: Python<'_>, p: PointSet) -> PyResult<Bound<'_, PyArray2<f64>>> {
    let dim = p.dim;
    to_numpy(py, p.data, dim)
}

/// Borrows a C-contiguous `(n, dim)` float64 array as a slice.
pub fn borrow<'a>(arr: &'a PyReadonlyArray2<'_, f64>) -> Result<(&'a [f64], usize), Error> {
    let dim = arr.shape()[1];
    let slice = arr.as_slice().map_err(|_| {
        Error::param(
            "points",
            "array must be C-contiguous float64 (use np.ascontiguousarray)",
        )
    })?;
    Ok((slice, dim))
}
