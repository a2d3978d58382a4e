//! The two sampler traits every construction implements.

use crate::error::Error;
use crate::points::{Domain, PointSet};
use rayon::prelude::*;

/// Produces a point set of exactly `n` points.
pub trait Sampler: Send + Sync {
    /// Coordinates per point.
    fn dim(&self) -> usize;
    /// Where the points live.
    fn domain(&self) -> Domain {
        Domain::UnitCube
    }
    /// A short name used in error messages.
    fn name(&self) -> &'static str;
    /// Exactly `n` points, or an error.
    ///
    /// # Errors
    /// Whatever the sampler documents for `n` (capacity, shape constraints).
    fn sample(&self, n: usize) -> Result<PointSet, Error>;
}

/// A sampler whose point `index` does not depend on how many points are drawn.
pub trait Sequence: Sampler {
    /// Number of distinct points available (e.g. 2^32 for 32-bit Sobol').
    fn max_points(&self) -> u64;

    /// Writes the `dim` coordinates of point `index` into `out`.
    ///
    /// **Precondition:** `index < max_points()` and `out.len() == dim()`;
    /// [`Sequence::fill`] checks both.
    fn point(&self, index: u64, out: &mut [f64]);

    /// Writes points `start..start + out.len() / dim` row-major.
    ///
    /// Overridden for speed by the digital constructions; the override
    /// matches [`Sequence::point`] bit for bit (tested).
    ///
    /// # Errors
    /// [`Error::Capacity`] when the window passes `max_points()`,
    /// [`Error::Parameter`] when `out.len()` is not a multiple of `dim`.
    fn fill(&self, start: u64, out: &mut [f64]) -> Result<(), Error> {
        check_window(self, start, out.len())?;
        fill_by_points(self, start, out);
        Ok(())
    }
}

/// Fills `out` point by point with [`Sequence::point`], in parallel chunks
/// split by index range. **Precondition:** the window was checked.
pub fn fill_by_points<S: Sequence + ?Sized>(seq: &S, start: u64, out: &mut [f64]) {
    let dim = seq.dim();
    out.par_chunks_mut(dim * CHUNK)
        .enumerate()
        .for_each(|(c, chunk)| {
            let first = start + (c * CHUNK) as u64;
            for (k, p) in chunk.chunks_exact_mut(dim).enumerate() {
                seq.point(first + k as u64, p);
            }
        });
}

/// Points per parallel work item. Work is split by index range only, so the
/// output never depends on the number of threads.
pub const CHUNK: usize = 4096;

/// Checks that `out_len` coordinates starting at point `start` fit `seq`.
///
/// # Errors
/// [`Error::Parameter`] for a length that is not a multiple of `dim`,
/// [`Error::Capacity`] for a window past the end of the sequence.
pub fn check_window<S: Sequence + ?Sized>(
    seq: &S,
    start: u64,
    out_len: usize,
) -> Result<(), Error> {
    let dim = seq.dim();
    if dim == 0 || !out_len.is_multiple_of(dim) {
        return Err(Error::param(
            "out",
            format!("buffer of {out_len} values is not a multiple of dim {dim}"),
        ));
    }
    let n = (out_len / dim) as u64;
    let end = start.saturating_add(n);
    if end > seq.max_points() || (start.checked_add(n).is_none()) {
        return Err(Error::Capacity {
            sampler: seq.name(),
            start,
            end,
            max: seq.max_points(),
        });
    }
    Ok(())
}

/// Points `start..start + n` of a sequence as a new point set.
///
/// # Errors
/// As [`Sequence::fill`]; also [`Error::Parameter`] if `n * dim` overflows memory sizes.
pub fn window<S: Sequence + ?Sized>(seq: &S, start: u64, n: usize) -> Result<PointSet, Error> {
    let dim = seq.dim();
    let len = n
        .checked_mul(dim)
        .ok_or_else(|| Error::param("n", format!("{n} points of dim {dim} overflow memory")))?;
    let end = start.saturating_add(n as u64);
    if end > seq.max_points() {
        return Err(Error::Capacity {
            sampler: seq.name(),
            start,
            end,
            max: seq.max_points(),
        });
    }
    let mut data = vec![0.0; len];
    seq.fill(start, &mut data)?;
    Ok(PointSet {
        data,
        dim,
        domain: seq.domain(),
    })
}

/// The prefix `0..n`: what `Sampler::sample` means for every sequence.
///
/// # Errors
/// As [`window`].
pub fn prefix<S: Sequence + ?Sized>(seq: &S, n: usize) -> Result<PointSet, Error> {
    window(seq, 0, n)
}

/// Validates `1 <= dim <= max`.
///
/// # Errors
/// [`Error::Dim`] otherwise.
pub fn check_dim(sampler: &'static str, dim: usize, max: usize) -> Result<(), Error> {
    if dim == 0 || dim > max {
        Err(Error::Dim { sampler, dim, max })
    } else {
        Ok(())
    }
}

/// Largest `f64` below 1.0; float outputs are clamped to it.
pub const ONE_MINUS_EPSILON: f64 = 1.0 - f64::EPSILON / 2.0;

/// Validates a count or index given as a signed integer (from Python or the CLI).
///
/// # Errors
/// [`Error::Parameter`] for negative values.
pub fn non_negative(name: &'static str, value: i128) -> Result<u64, Error> {
    if value < 0 {
        return Err(Error::param(
            name,
            format!("{value} is negative; {name} must be ≥ 0"),
        ));
    }
    u64::try_from(value)
        .map_err(|_| Error::param(name, format!("{value} is above the largest index 2^64 − 1")))
}

/// Validates a dimension given as a signed integer.
///
/// # Errors
/// [`Error::Parameter`] for negative values (the constructors check the range).
pub fn dim_arg(value: i64) -> Result<usize, Error> {
    usize::try_from(value)
        .map_err(|_| Error::param("dim", format!("{value} is negative; dim must be ≥ 1")))
}

/// Validates a base given as a signed integer.
///
/// # Errors
/// [`Error::Parameter`] for values that cannot be a prime base.
pub fn base_arg(value: i64) -> Result<u32, Error> {
    u32::try_from(value).map_err(|_| Error::param("base", format!("{value} is not a prime")))
}
