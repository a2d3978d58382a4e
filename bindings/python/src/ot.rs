//! Bindings of `pointillist::ot`: sliced optimal transport sampling and the
//! sliced Wasserstein metrics.

use crate::args::Int;
use crate::arrays::borrow;
use crate::detach::{run, run_cancellable};
use crate::errors::py_err;
use crate::iterative::{iterate, Iterated};
use numpy::PyReadonlyArray2;
use pointillist::args::{budget, size_in};
use pointillist::metrics::sliced_wasserstein::{sliced_wasserstein2_with, SwTarget};
use pointillist::ot::{SlicedOt, SotOutput, SotTarget};
use pointillist::seed::Seed;
use pointillist::Error;
use pyo3::prelude::*;

/// Sliced OT sampling: `(points, report fields)`.
#[pyfunction]
#[pyo3(signature = (dim, iterations, slices, target, output, seed, n, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn sot<'py>(
    py: Python<'py>,
    dim: Int,
    iterations: Int,
    slices: Int,
    target: &str,
    output: &str,
    seed: u64,
    n: i128,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Iterated<'py>> {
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
    let s = (|| {
        SlicedOt::new(
            size_in("dim", dim.0, 1, 64)?,
            budget("iterations", iterations.0)?,
            size_in("slices", slices.0, 1, 65536)?,
            target,
            output,
            Seed(seed),
        )
    })()
    .map_err(py_err)?;
    iterate(py, s, n, progress)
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
    run_cancellable(py, move |cancel| {
        sliced_wasserstein2_with(data, dim, target, directions, Seed(seed), cancel)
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
    let opts = pointillist::matching::BspOptions {
        trees: usize::try_from(trees).unwrap_or(0),
        gaussian,
        seed: Seed(seed),
    };
    let m = crate::detach::run_cancellable(py, move |c| {
        pointillist::matching::bsp_matching(xd, yd, dx, &opts, c)
    })?;
    let perm: Vec<i64> = m.perm.iter().map(|&j| i64::from(j)).collect();
    Ok((perm.into_pyarray(py), m.cost))
}

/// NESOTS on S^{dim−1} (or P^{dim−1} when `projective`): `(points, report fields)`.
#[pyfunction]
#[pyo3(signature = (dim, iterations, slices, target, median, projective, seed, n, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn sphere_sot<'py>(
    py: Python<'py>,
    dim: Int,
    iterations: Int,
    slices: Int,
    target: Option<PyReadonlyArray2<'py, f64>>,
    median: bool,
    projective: bool,
    seed: u64,
    n: i128,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Iterated<'py>> {
    use pointillist::ot::{Aggregate, SphereSot, SphereTarget};
    let d = size_in("dim", dim.0, 2, 1024).map_err(py_err)?;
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
    let s = (|| {
        SphereSot::new(
            d,
            budget("iterations", iterations.0)?,
            size_in("slices", slices.0, 1, 65536)?,
            target,
            agg,
            Seed(seed),
        )
    })()
    .map_err(py_err)?
    .projective(projective);
    iterate(py, s, n, progress)
}

/// Riesz s-energy of unit vectors (s = 0: logarithmic).
#[pyfunction]
pub fn riesz_energy<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    s: f64,
) -> PyResult<f64> {
    let (data, dim) = borrow(&points).map_err(py_err)?;
    crate::detach::run_cancellable(py, move |cancel| {
        pointillist::metrics::sphere::riesz_energy_with(data, dim, s, cancel)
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
        pointillist::metrics::sphere::nearest_angles(data, dim)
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
        pointillist::metrics::sphere::cap_discrepancy(data, dim, c, Seed(seed))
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
        pointillist::metrics::sphere::spherical_fibonacci(n).map_err(py_err)?,
        3,
    )
}

/// Sliced OT in the cube (projective, or towards target samples):
/// `(points, report fields)`.
#[pyfunction]
#[pyo3(signature = (dim, iterations, slices, projections, target, seed, n, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn cube_sot<'py>(
    py: Python<'py>,
    dim: Int,
    iterations: Int,
    slices: Int,
    projections: Vec<(Vec<Int>, Int, f64)>,
    target: Option<PyReadonlyArray2<'py, f64>>,
    seed: u64,
    n: i128,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Iterated<'py>> {
    use pointillist::ot::{CubeSot, CubeTarget, Projection};
    let d = size_in("dim", dim.0, 1, 64).map_err(py_err)?;
    // Axes and per-projection slice counts are checked by the core, whose
    // message names the projection (out-of-range values saturate there).
    let clamp = |v: Int| usize::try_from(v.0.max(0)).unwrap_or(usize::MAX);
    let projections = projections
        .into_iter()
        .map(|(axes, s, w)| Projection {
            axes: axes
                .into_iter()
                .map(|a| if a.0 < 0 { usize::MAX } else { clamp(a) })
                .collect(),
            slices: clamp(s),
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
    let s = (|| {
        CubeSot::new(
            d,
            budget("iterations", iterations.0)?,
            size_in("slices", slices.0, 0, 65536)?,
            projections,
            target,
            Seed(seed),
        )
    })()
    .map_err(py_err)?;
    iterate(py, s, n, progress)
}

/// NESOTS on H^dim: `(points (n, dim + 1) Lorentz, report fields)`.
#[pyfunction]
#[pyo3(signature = (dim, iterations, slices, radius, target, median, seed, n, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn hyperbolic_sot<'py>(
    py: Python<'py>,
    dim: Int,
    iterations: Int,
    slices: Int,
    radius: f64,
    target: Option<PyReadonlyArray2<'py, f64>>,
    median: bool,
    seed: u64,
    n: i128,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Iterated<'py>> {
    use pointillist::ot::{HyperbolicSot, HyperbolicTarget};
    let d = size_in("dim", dim.0, 1, 64).map_err(py_err)?;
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
    let s = (|| {
        HyperbolicSot::new(
            d,
            budget("iterations", iterations.0)?,
            size_in("slices", slices.0, 1, 65536)?,
            target,
            median,
            Seed(seed),
        )
    })()
    .map_err(py_err)?;
    iterate(py, s, n, progress)
}

/// `m` seeded samples `(m, 2)` of a piecewise-constant density on [0, 1)²
/// (an `(H, W)` array of weights, row 0 at the top).
#[pyfunction]
pub fn density_samples<'py>(
    py: Python<'py>,
    density: PyReadonlyArray2<'py, f64>,
    m: Int,
    seed: u64,
) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
    use numpy::PyUntypedArrayMethods;
    let (h, w) = (density.shape()[0], density.shape()[1]);
    let (data, _) = borrow(&density).map_err(py_err)?;
    let m = pointillist::args::count("m", m.0).map_err(py_err)?;
    let out = run(py, move || {
        pointillist::ot::density_samples(data, h, w, m, Seed(seed))
    })?;
    crate::arrays::to_numpy(py, out, 2)
}

/// `k` seeded distinct indices of `0..population`, in the order drawn.
#[pyfunction]
pub fn choose_distinct<'py>(
    py: Python<'py>,
    population: Int,
    k: Int,
    seed: u64,
) -> PyResult<Bound<'py, numpy::PyArray1<i64>>> {
    use numpy::IntoPyArray;
    let population = pointillist::args::count("population", population.0).map_err(py_err)?;
    let k = pointillist::args::count("k", k.0).map_err(py_err)?;
    let idx = run(py, move || {
        pointillist::ot::choose_distinct(population, k, Seed(seed))
    })?;
    let idx: Vec<i64> = idx.into_iter().map(|i| i as i64).collect();
    Ok(idx.into_pyarray(py))
}
