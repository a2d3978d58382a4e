//! Bindings of the star-discrepancy bounds (`metrics::discrepancy::bracket`).

use crate::arrays::borrow;
use crate::detach::run_cancellable;
use crate::errors::py_err;
use numpy::PyReadonlyArray2;
use pointillist::metrics::discrepancy::bracket::{
    default_max_splits, star_bracket, BracketOptions,
};
use pointillist::points::PointsView;
use pyo3::prelude::*;

/// Bounds on the star discrepancy by improved threshold accepting and
/// adaptive bracketing: `(lower, upper, corner, closed, splits, stopped, lower_by)`.
#[pyfunction]
#[pyo3(signature = (points, iterations=20000, restarts=8, max_splits=None, max_kept=33554432, seed=0))]
#[pyo3(name = "star_bracket")]
#[allow(clippy::type_complexity)]
pub fn star_bracket_py(
    py: Python<'_>,
    points: PyReadonlyArray2<'_, f64>,
    iterations: u32,
    restarts: u32,
    max_splits: Option<usize>,
    max_kept: usize,
    seed: u64,
) -> PyResult<(f64, f64, Vec<f64>, bool, usize, &'static str, &'static str)> {
    let (data, dim) = borrow(&points).map_err(py_err)?;
    let v = PointsView::unit_cube(data, dim, "star discrepancy").map_err(py_err)?;
    let opts = BracketOptions {
        iterations,
        restarts,
        max_splits: max_splits.unwrap_or_else(|| default_max_splits(v.n(), dim)),
        max_kept,
        seed: pointillist::seed::Seed(seed),
    };
    let r = run_cancellable(py, |c| star_bracket(v, &opts, c))?;
    Ok((
        r.lower, r.upper, r.corner, r.closed, r.splits, r.stopped, r.lower_by,
    ))
}
