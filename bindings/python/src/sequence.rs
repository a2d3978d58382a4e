//! Bindings of `pointillist::sequence` and `pointillist::pointset`:
//! extract → build and fill in the core without the GIL → move into NumPy.

use crate::args::Int;
use crate::arrays::points_to_numpy;
use crate::detach::run;
use numpy::{PyArray2, PyReadonlyArray3};
use numpy::{PyArrayMethods, PyUntypedArrayMethods};
use pointillist::sampler::{
    base_arg, check_window_alloc, dim_arg, non_negative, Sampler, Sequence,
};
use pointillist::sequence::select;
use pointillist::Error;
use pyo3::prelude::*;

pub(crate) fn count_arg(n: i128) -> Result<usize, Error> {
    pointillist::args::count("n", n)
}

/// Builds a sequence and fills points `start..start + n` without the GIL,
/// straight into a NumPy array (its allocator asks the kernel for huge
/// pages on large arrays: a 32 MiB output takes 16 page faults instead of
/// 8,192, which cost more than the fill).
fn sequence_window<'py>(
    py: Python<'py>,
    start: i128,
    n: i128,
    build: impl Send + FnOnce() -> Result<Box<dyn Sequence>, Error>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (seq, start, n) = run(py, || {
        let start = non_negative("start", start)?;
        let seq = build()?;
        let n = count_arg(n)?;
        check_window_alloc(&*seq, start, n)?;
        Ok((seq, start, n))
    })?;
    let dim = seq.dim();
    let arr = crate::arrays::empty_points(py, n, dim)?;
    {
        // SAFETY: `arr` was just created here and no other reference to
        // its data exists while this borrow lives; a new array is
        // contiguous. Its values are not initialised: `fill` only writes
        // them (every one, by its contract), and the array reaches Python
        // only after it returned Ok.
        let out = unsafe { arr.as_slice_mut() }.map_err(|e| {
            crate::errors::ParameterError::new_err(format!("internal array error: {e}"))
        })?;
        run(py, || seq.fill(start, out))?;
    }
    Ok(arr)
}

/// Builds a whole-set sampler and draws `n` points without the GIL.
pub(crate) fn whole_set<'py>(
    py: Python<'py>,
    n: i128,
    build: impl Send + FnOnce() -> Result<Box<dyn Sampler>, Error>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let p = run(py, || build()?.sample(count_arg(n)?))?;
    points_to_numpy(py, p)
}

fn vec_arg(z: Option<Vec<i64>>) -> Result<Option<Vec<u64>>, Error> {
    z.map(|v| {
        v.into_iter()
            .map(|x| non_negative("generating_vector", x as i128))
            .collect()
    })
    .transpose()
}

/// Points `start..start+n` of Sobol'.
#[pyfunction]
#[pyo3(signature = (dim, scramble, seed, order, shuffle, start, n))]
#[allow(clippy::too_many_arguments)]
pub fn sobol<'py>(
    py: Python<'py>,
    dim: Int,
    scramble: &str,
    seed: u64,
    order: &str,
    shuffle: bool,
    start: i128,
    n: i128,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    sequence_window(py, start, n, || {
        select::sobol(dim_arg(dim.0)?, scramble, seed, order, shuffle)
    })
}

/// Points `start..start+n` of Niederreiter (base 2).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub fn niederreiter<'py>(
    py: Python<'py>,
    dim: Int,
    scramble: &str,
    seed: u64,
    order: &str,
    shuffle: bool,
    start: i128,
    n: i128,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    sequence_window(py, start, n, || {
        select::niederreiter(dim_arg(dim.0)?, scramble, seed, order, shuffle)
    })
}

/// Points of a base-2 digital net from `(dim, rows, cols)` bit matrices.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub fn digital_net_b2<'py>(
    py: Python<'py>,
    matrices: PyReadonlyArray3<'py, u8>,
    scramble: &str,
    seed: u64,
    order: &str,
    shuffle: bool,
    start: i128,
    n: i128,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let shape = matrices.shape().to_vec();
    let bits = matrices
        .as_slice()
        .map_err(|_| crate::errors::ParameterError::new_err("matrices must be C-contiguous"))?;
    sequence_window(py, start, n, || {
        select::digital_net_b2(
            bits, shape[0], shape[1], shape[2], scramble, seed, order, shuffle,
        )
    })
}

/// Points of a prime-base digital net from `(dim, rows, cols)` digit matrices.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub fn digital_net<'py>(
    py: Python<'py>,
    base: Int,
    matrices: PyReadonlyArray3<'py, u32>,
    scramble: &str,
    seed: u64,
    start: i128,
    n: i128,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let shape = matrices.shape().to_vec();
    let m = matrices
        .as_slice()
        .map_err(|_| crate::errors::ParameterError::new_err("matrices must be C-contiguous"))?;
    sequence_window(py, start, n, || {
        select::digital_net(
            base_arg(base.0)?,
            m,
            shape[0],
            shape[1],
            shape[2],
            scramble,
            seed,
        )
    })
}

/// Points `start..start+n` of Halton.
#[pyfunction]
pub fn halton<'py>(
    py: Python<'py>,
    dim: Int,
    scramble: &str,
    seed: u64,
    start: i128,
    n: i128,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    sequence_window(py, start, n, || {
        select::halton(dim_arg(dim.0)?, scramble, seed)
    })
}

/// Points `start..start+n` of Faure.
#[pyfunction]
pub fn faure<'py>(
    py: Python<'py>,
    dim: Int,
    scramble: &str,
    seed: u64,
    start: i128,
    n: i128,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    sequence_window(py, start, n, || {
        select::faure(dim_arg(dim.0)?, scramble, seed)
    })
}

/// Points `start..start+n` of van der Corput in `base`.
#[pyfunction]
pub fn van_der_corput<'py>(
    py: Python<'py>,
    base: Int,
    scramble: &str,
    seed: u64,
    start: i128,
    n: i128,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    sequence_window(py, start, n, || {
        select::van_der_corput(base_arg(base.0)?, scramble, seed)
    })
}

/// The n-point Hammersley set with radical-inverse `bases`.
#[pyfunction]
pub fn hammersley<'py>(
    py: Python<'py>,
    bases: Vec<Int>,
    scramble: &str,
    seed: u64,
    n: i128,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    whole_set(py, n, || {
        select::hammersley(
            &bases
                .iter()
                .map(|&b| base_arg(b.0))
                .collect::<Result<Vec<_>, _>>()?,
            scramble,
            seed,
        )
    })
}

/// Points `start..start+n` of a Kronecker sequence (R_d unless `alpha`).
#[pyfunction]
#[pyo3(signature = (dim, alpha, randomize, seed, start, n))]
pub fn kronecker<'py>(
    py: Python<'py>,
    dim: Int,
    alpha: Option<Vec<f64>>,
    randomize: &str,
    seed: u64,
    start: i128,
    n: i128,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    sequence_window(py, start, n, || {
        select::kronecker(dim_arg(dim.0)?, alpha.as_deref(), randomize, seed)
    })
}

/// The n-point rank-1 lattice (vector `z` or Korobov `a` in `dim` dimensions).
#[pyfunction]
#[pyo3(signature = (z, korobov, dim, randomize, seed, n))]
pub fn rank1_lattice<'py>(
    py: Python<'py>,
    z: Option<Vec<i64>>,
    korobov: Option<Int>,
    dim: Int,
    randomize: &str,
    seed: u64,
    n: i128,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    whole_set(py, n, || {
        select::rank1_lattice(
            vec_arg(z)?,
            korobov
                .map(|a| Ok::<_, Error>((dim_arg(dim.0)?, non_negative("korobov", a.0)?)))
                .transpose()?,
            randomize,
            seed,
        )
    })
}

/// The n-point 2D Fibonacci lattice.
#[pyfunction]
pub fn fibonacci<'py>(
    py: Python<'py>,
    randomize: &str,
    seed: u64,
    n: i128,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    whole_set(py, n, || select::fibonacci(randomize, seed))
}

/// n white-noise points.
#[pyfunction]
pub fn white_noise<'py>(
    py: Python<'py>,
    dim: Int,
    seed: u64,
    n: i128,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    whole_set(py, n, || {
        Ok(Box::new(pointillist::pointset::WhiteNoise::new(
            dim_arg(dim.0)?,
            pointillist::seed::Seed(seed),
        )?) as Box<dyn Sampler>)
    })
}

/// The regular grid of n = k^dim cell centres.
#[pyfunction]
pub fn grid<'py>(py: Python<'py>, dim: Int, n: i128) -> PyResult<Bound<'py, PyArray2<f64>>> {
    whole_set(py, n, || {
        Ok(Box::new(pointillist::pointset::Grid::new(dim_arg(dim.0)?)?) as Box<dyn Sampler>)
    })
}

/// Jittered sampling of n = k^dim points.
#[pyfunction]
pub fn stratified<'py>(
    py: Python<'py>,
    dim: Int,
    seed: u64,
    n: i128,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    whole_set(py, n, || {
        Ok(Box::new(pointillist::pointset::Stratified::new(
            dim_arg(dim.0)?,
            pointillist::seed::Seed(seed),
        )?) as Box<dyn Sampler>)
    })
}

/// Latin hypercube (N-rooks) sampling.
#[pyfunction]
pub fn latin_hypercube<'py>(
    py: Python<'py>,
    dim: Int,
    seed: u64,
    centered: bool,
    n: i128,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    whole_set(py, n, || {
        Ok(Box::new(pointillist::pointset::LatinHypercube::new(
            dim_arg(dim.0)?,
            pointillist::seed::Seed(seed),
            centered,
        )?) as Box<dyn Sampler>)
    })
}

/// Generator columns (`dim × 32` uint32 words, column j = image of index
/// bit j, MSB-first) of a base-2 construction, after any linear scrambling.
#[pyfunction]
pub fn generator_columns<'py>(
    py: Python<'py>,
    name: &str,
    dim: Int,
    scramble: &str,
    seed: u64,
) -> PyResult<Bound<'py, numpy::PyArray2<u32>>> {
    use pointillist::scramble::{Lms, Unscrambled};
    use pointillist::sequence::DigitalNetB2;
    let cols = run(py, || {
        let raw = match name {
            "sobol" => pointillist::sequence::sobol_columns(dim_arg(dim.0)?)?,
            "niederreiter" => {
                pointillist::sequence::niederreiter::niederreiter_columns(dim_arg(dim.0)?)?
            }
            _ => {
                return Err(Error::param(
                    "name",
                    format!("{name:?} is not one of sobol, niederreiter"),
                ))
            }
        };
        let order = pointillist::sequence::Order::Natural;
        let cols = match scramble {
            "none" => DigitalNetB2::from_columns("sobol", raw, 32, &Unscrambled, order, None)?
                .columns()
                .to_vec(),
            "lms" => DigitalNetB2::from_columns(
                "sobol",
                raw,
                32,
                &Lms::new(pointillist::seed::Seed(seed)),
                order,
                None,
            )?
            .columns()
            .to_vec(),
            _ => {
                return Err(Error::param(
                    "scramble",
                    format!("{scramble:?} is not one of none, lms"),
                ))
            }
        };
        Ok(cols)
    })?;
    let flat: Vec<u32> = cols.iter().flat_map(|c| c.iter().copied()).collect();
    let arr = numpy::ndarray::Array2::from_shape_vec((cols.len(), 32), flat)
        .map_err(|e| crate::errors::ParameterError::new_err(e.to_string()))?;
    Ok(numpy::IntoPyArray::into_pyarray(arr, py))
}
