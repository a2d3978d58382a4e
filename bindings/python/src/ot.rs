//! Bindings of `pointillist::ot`: sliced optimal transport sampling and the
//! sliced Wasserstein metrics.

use crate::arrays::borrow;
use crate::detach::run;
use crate::errors::py_err;
use crate::pointset::{relax, Relaxed};
use numpy::PyReadonlyArray2;
use pointillist::ot::sw::{sliced_wasserstein2, SwTarget};
use pointillist::ot::{SlicedOt, SotOutput, SotTarget};
use pointillist::seed::Seed;
use pointillist::Error;
use pyo3::prelude::*;

/// Sliced OT sampling: `(points, (iterations, cost, max_move, true))`.
#[pyfunction]
#[pyo3(signature = (dim, iterations, slices, target, output, seed, n, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn sot<'py>(
    py: Python<'py>,
    dim: i64,
    iterations: u32,
    slices: i64,
    target: &str,
    output: &str,
    seed: u64,
    n: i128,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Relaxed<'py>> {
    let target = match target {
        "midpoint" => SotTarget::Midpoint,
        "centroid" => SotTarget::Centroid,
        other => {
            return Err(py_err(Error::param(
                "target",
                format!("{other:?} is not one of midpoint, centroid"),
            )))
        }
    };
    let output = match output {
        "cube" => SotOutput::Cube,
        "ball" => SotOutput::Ball,
        other => {
            return Err(py_err(Error::param(
                "output",
                format!("{other:?} is not one of cube, ball"),
            )))
        }
    };
    let size = |v: i64| usize::try_from(v).unwrap_or(0);
    let s = SlicedOt::new(
        size(dim),
        iterations,
        size(slices),
        target,
        output,
        Seed(seed),
    )
    .map_err(py_err)?;
    let d = size(dim);
    relax(py, n, d, progress, move |n, obs, c| s.run(n, obs, c))
}

/// Squared sliced Wasserstein-2 distance to a uniform measure.
#[pyfunction]
#[pyo3(signature = (points, target, directions, seed))]
pub fn sliced_wasserstein<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    target: &str,
    directions: i64,
    seed: u64,
) -> PyResult<f64> {
    let target = SwTarget::parse(target).map_err(py_err)?;
    let (data, dim) = borrow(&points).map_err(py_err)?;
    let directions = usize::try_from(directions).unwrap_or(0);
    run(py, move || {
        sliced_wasserstein2(data, dim, target, directions, Seed(seed))
    })
}

/// BSP-OT bijection between two equal-size clouds: `(perm, cost)` with
/// X[i] → Y[perm[i]] and cost Σ |X_i − Y_perm(i)|².
#[pyfunction]
#[pyo3(signature = (x, y, trees, gaussian, seed))]
pub fn bsp_matching<'py>(
    py: Python<'py>,
    x: PyReadonlyArray2<'py, f64>,
    y: PyReadonlyArray2<'py, f64>,
    trees: i64,
    gaussian: Option<bool>,
    seed: u64,
) -> PyResult<(Bound<'py, numpy::PyArray1<i64>>, f64)> {
    use numpy::IntoPyArray;
    let (xd, dx) = borrow(&x).map_err(py_err)?;
    let (yd, dy) = borrow(&y).map_err(py_err)?;
    if dx != dy {
        return Err(py_err(Error::param(
            "y",
            format!("the clouds have {dx} and {dy} coordinates per point; they must match"),
        )));
    }
    let opts = pointillist::ot::BspOptions {
        trees: usize::try_from(trees).unwrap_or(0),
        gaussian,
        seed: Seed(seed),
    };
    let m = crate::detach::run_cancellable(py, move |c| {
        pointillist::ot::bsp_matching(xd, yd, dx, &opts, c)
    })?;
    let perm: Vec<i64> = m.perm.iter().map(|&j| i64::from(j)).collect();
    Ok((perm.into_pyarray(py), m.cost))
}

/// NESOTS on S^{dim−1}: `(points, (iterations, cost, max_move, true))`.
#[pyfunction]
#[pyo3(signature = (dim, iterations, slices, target, median, projective, seed, n, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn sphere_sot<'py>(
    py: Python<'py>,
    dim: i64,
    iterations: u32,
    slices: i64,
    target: Option<PyReadonlyArray2<'py, f64>>,
    median: bool,
    projective: bool,
    seed: u64,
    n: i128,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Relaxed<'py>> {
    use pointillist::ot::{Aggregate, SphereSot, SphereTarget};
    let d = usize::try_from(dim).unwrap_or(0);
    let target = match &target {
        None => SphereTarget::Uniform,
        Some(t) => {
            let (data, td) = borrow(t).map_err(py_err)?;
            if td != d {
                return Err(py_err(Error::param(
                    "target",
                    format!("target samples have {td} coordinates, the sphere lives in R^{d}"),
                )));
            }
            SphereTarget::Samples(data.to_vec())
        }
    };
    let agg = if median {
        Aggregate::Median
    } else {
        Aggregate::Mean
    };
    let s = SphereSot::new(
        d,
        iterations,
        usize::try_from(slices).unwrap_or(0),
        target,
        agg,
        Seed(seed),
    )
    .map_err(py_err)?
    .projective(projective);
    relax(py, n, d, progress, move |n, obs, c| s.run(n, obs, c))
}

/// Riesz s-energy of unit vectors (s = 0: logarithmic).
#[pyfunction]
pub fn riesz_energy<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    s: f64,
) -> PyResult<f64> {
    let (data, dim) = borrow(&points).map_err(py_err)?;
    run(py, move || {
        pointillist::ot::sphere_metrics::riesz_energy(data, dim, s)
    })
}

/// Nearest-neighbour geodesic angles of unit vectors.
#[pyfunction]
pub fn nearest_angles<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
    use numpy::IntoPyArray;
    let (data, dim) = borrow(&points).map_err(py_err)?;
    let v = run(py, move || {
        pointillist::ot::sphere_metrics::nearest_angles(data, dim)
    })?;
    Ok(v.into_pyarray(py))
}

/// Spherical cap discrepancy estimate (exact over radii, max over seeded centres).
#[pyfunction]
pub fn cap_discrepancy<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    centers: i64,
    seed: u64,
) -> PyResult<f64> {
    let (data, dim) = borrow(&points).map_err(py_err)?;
    let c = usize::try_from(centers).unwrap_or(0);
    run(py, move || {
        pointillist::ot::sphere_metrics::cap_discrepancy(data, dim, c, Seed(seed))
    })
}

/// Spherical Fibonacci points on S².
#[pyfunction]
pub fn spherical_fibonacci<'py>(
    py: Python<'py>,
    n: i128,
) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
    let n = crate::sequence::count_arg(n).map_err(py_err)?;
    crate::arrays::to_numpy(
        py,
        pointillist::ot::sphere_metrics::spherical_fibonacci(n),
        3,
    )
}

/// Sliced OT in the cube (projective, or towards target samples):
/// `(points, (iterations, cost, max_move, true))`.
#[pyfunction]
#[pyo3(signature = (dim, iterations, slices, projections, target, seed, n, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn cube_sot<'py>(
    py: Python<'py>,
    dim: i64,
    iterations: u32,
    slices: i64,
    projections: Vec<(Vec<i64>, i64, f64)>,
    target: Option<PyReadonlyArray2<'py, f64>>,
    seed: u64,
    n: i128,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Relaxed<'py>> {
    use pointillist::ot::{CubeSot, CubeTarget, Projection};
    let d = usize::try_from(dim).unwrap_or(0);
    let size = |v: i64| usize::try_from(v).unwrap_or(usize::MAX);
    let projections = projections
        .into_iter()
        .map(|(axes, s, w)| Projection {
            axes: axes.into_iter().map(size).collect(),
            slices: usize::try_from(s).unwrap_or(0),
            weight: w,
        })
        .collect();
    let target = match &target {
        None => CubeTarget::Uniform,
        Some(t) => {
            let (data, td) = borrow(t).map_err(py_err)?;
            if td != d {
                return Err(py_err(Error::param(
                    "target",
                    format!("target samples have {td} coordinates, the points {d}"),
                )));
            }
            CubeTarget::Samples(data.to_vec())
        }
    };
    let s = CubeSot::new(
        d,
        iterations,
        usize::try_from(slices).unwrap_or(usize::MAX),
        projections,
        target,
        Seed(seed),
    )
    .map_err(py_err)?;
    relax(py, n, d, progress, move |n, obs, c| s.run(n, obs, c))
}

/// NESOTS on H^dim: `(points (n, dim + 1) Lorentz, (iterations, cost, max_move, true))`.
#[pyfunction]
#[pyo3(signature = (dim, iterations, slices, radius, target, median, seed, n, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn hyperbolic_sot<'py>(
    py: Python<'py>,
    dim: i64,
    iterations: u32,
    slices: i64,
    radius: f64,
    target: Option<PyReadonlyArray2<'py, f64>>,
    median: bool,
    seed: u64,
    n: i128,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Relaxed<'py>> {
    use pointillist::ot::{HyperbolicSot, HyperbolicTarget};
    let d = usize::try_from(dim).unwrap_or(0);
    let target = match &target {
        None => HyperbolicTarget::Disk(radius),
        Some(t) => {
            let (data, td) = borrow(t).map_err(py_err)?;
            if td != d + 1 {
                return Err(py_err(Error::param(
                    "target",
                    format!(
                        "target samples have {td} coordinates; H^{d} in the Lorentz model needs {}",
                        d + 1
                    ),
                )));
            }
            HyperbolicTarget::Samples(data.to_vec())
        }
    };
    let s = HyperbolicSot::new(
        d,
        iterations,
        usize::try_from(slices).unwrap_or(0),
        target,
        median,
        Seed(seed),
    )
    .map_err(py_err)?;
    relax(py, n, d + 1, progress, move |n, obs, c| s.run(n, obs, c))
}
