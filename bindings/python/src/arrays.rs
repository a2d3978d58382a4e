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

/// A new C-ordered `(n, dim)` float64 array, allocated by NumPy (which
/// asks the kernel for huge pages on large arrays) and **not initialised**
/// (`numpy.empty`: a zero fill would cost a pass over the memory, as much
/// as a fast fill), for [`Sequence::fill`] in place, which writes every
/// value. A refused allocation is the core's allocation error (invalid
/// `n`, naming the memory), never a panic.
///
/// [`Sequence::fill`]: pointillist::sampler::Sequence::fill
pub fn empty_points(py: Python<'_>, n: usize, dim: usize) -> PyResult<Bound<'_, PyArray2<f64>>> {
    use numpy::npyffi::{npy_intp, PY_ARRAY_API};
    use numpy::{Element, PyArrayDescrMethods};
    let fail = || {
        let bytes = n as u128 * dim as u128 * 8;
        PyErr::from(crate::errors::CoreError(Error::param(
            "n",
            format!(
                "n = {n} points of dim {dim} need {}, which could not be allocated; ask for fewer points",
                pointillist::sampler::format_bytes(bytes)
            ),
        )))
    };
    let (Ok(rows), Ok(cols)) = (npy_intp::try_from(n), npy_intp::try_from(dim)) else {
        return Err(fail());
    };
    let mut dims = [rows, cols];
    // SAFETY: `dims` holds 2 sizes; PyArray_Empty steals the new reference
    // to the descriptor and returns a new reference to a float64 array of
    // that shape, or null with a Python exception set.
    unsafe {
        let ptr = PY_ARRAY_API.PyArray_Empty(
            py,
            2,
            dims.as_mut_ptr(),
            f64::get_dtype(py).into_dtype_ptr(),
            0,
        );
        if ptr.is_null() {
            let _ = PyErr::take(py);
            return Err(fail());
        }
        Ok(Bound::from_owned_ptr(py, ptr).cast_into_unchecked())
    }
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
