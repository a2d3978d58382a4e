//! Bindings of `pointillist::warp`.

use crate::arrays::{borrow, to_numpy};
use crate::detach::run;
use numpy::{PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;

macro_rules! warp_fn {
    ($name:ident, $out_dim:expr) => {
        /// See `pointillist::warp`.
        #[pyfunction]
        pub fn $name<'py>(
            py: Python<'py>,
            points: PyReadonlyArray2<'py, f64>,
        ) -> PyResult<Bound<'py, PyArray2<f64>>> {
            let out_dim: Option<usize> = $out_dim;
            let (data, dim) = borrow(&points).map_err(crate::errors::py_err)?;
            let out = run(py, || pointillist::warp::$name(data, dim))?;
            to_numpy(py, out, out_dim.unwrap_or(dim))
        }
    };
}

warp_fn!(disk_concentric, Some(2));
warp_fn!(hemisphere_cosine, Some(3));
warp_fn!(sphere_equal_area, Some(3));
warp_fn!(triangle_low_distortion, Some(3));
warp_fn!(gaussian, None);
