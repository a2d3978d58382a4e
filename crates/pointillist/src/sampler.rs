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
    /// matches [`Sequence::point`] bit for bit (tested). Every value of
    /// `out` is written and none is read first (the Python bindings pass
    /// an uninitialised NumPy array), and so is every value of `point`'s
    /// `out`.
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
/// As [`Sequence::fill`]; also [`Error::Parameter`] when the `n × dim`
/// buffer is over [`MAX_ALLOC_BYTES`] or cannot be allocated ([`alloc_points`]).
pub fn window<S: Sequence + ?Sized>(seq: &S, start: u64, n: usize) -> Result<PointSet, Error> {
    let dim = seq.dim();
    check_window_alloc(seq, start, n)?;
    let mut data = alloc_points(n, dim)?;
    seq.fill(start, &mut data)?;
    Ok(PointSet {
        data,
        dim,
        domain: seq.domain(),
    })
}

/// The checks of [`window`] before it allocates: points `start..start + n`
/// exist, and their `n × dim` buffer is within [`MAX_ALLOC_BYTES`]. For
/// callers that allocate the output themselves (the Python bindings fill
/// a NumPy array in place) and then call [`Sequence::fill`].
///
/// # Errors
/// [`Error::Capacity`] or [`Error::Parameter`], as [`window`].
pub fn check_window_alloc<S: Sequence + ?Sized>(
    seq: &S,
    start: u64,
    n: usize,
) -> Result<(), Error> {
    let dim = seq.dim();
    let end = start.saturating_add(n as u64);
    if end > seq.max_points() || start.checked_add(n as u64).is_none() {
        return Err(Error::Capacity {
            sampler: seq.name(),
            start,
            end,
            max: seq.max_points(),
        });
    }
    let what = || format!("n = {n} points of dim {dim}");
    let bytes = n as u128 * dim as u128 * std::mem::size_of::<f64>() as u128;
    if n.checked_mul(dim).is_none() || bytes > MAX_ALLOC_BYTES as u128 {
        return Err(Error::param(
            "n",
            format!(
                "{} need {}, over the limit of {} (2^36 bytes) for one call; ask for fewer points",
                what(),
                format_bytes(bytes),
                format_bytes(MAX_ALLOC_BYTES as u128)
            ),
        ));
    }
    Ok(())
}

/// Largest buffer, in bytes, that one call allocates for a size the user
/// chose: 2^36 bytes = 64 GiB (2^32 points of dim 2, 2^31 of dim 4).
///
/// A request above it is refused before anything is allocated, so a typo
/// in `n` fails at once instead of swapping or being killed by the kernel.
/// Below it the allocation is fallible ([`Vec::try_reserve_exact`]): a
/// request the system cannot satisfy is an error too, never an abort.
pub const MAX_ALLOC_BYTES: u64 = 1 << 36;

/// Refuses a run whose estimated working memory `bytes` (the sampler's
/// stated memory model: every buffer it holds at its peak, not only the
/// output) is over [`MAX_ALLOC_BYTES`], before anything is allocated. The
/// message names the request (`what()`), the estimate and the limit.
///
/// # Errors
/// [`Error::Parameter`] on `name` when `bytes > MAX_ALLOC_BYTES`.
pub fn check_memory(
    name: &'static str,
    what: &dyn Fn() -> String,
    bytes: u128,
) -> Result<(), Error> {
    if bytes > MAX_ALLOC_BYTES as u128 {
        return Err(Error::param(
            name,
            format!(
                "{} needs about {} of working memory, over the limit of {} (2^36 bytes) for one call; ask for fewer points",
                what(),
                format_bytes(bytes),
                format_bytes(MAX_ALLOC_BYTES as u128)
            ),
        ));
    }
    Ok(())
}

/// `bytes` in binary units, e.g. `16 TiB`, `1.5 GiB`, `512 B`.
pub fn format_bytes(bytes: u128) -> String {
    const UNITS: [&str; 7] = ["B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
    let mut unit = 0;
    let mut v = bytes as f64;
    while v >= 1024.0 && unit + 1 < UNITS.len() {
        v /= 1024.0;
        unit += 1;
    }
    if unit == 0 || v.fract() == 0.0 {
        format!("{v:.0} {}", UNITS[unit])
    } else {
        format!("{v:.1} {}", UNITS[unit])
    }
}

/// What to lower when a request sized by option `name` is too large.
fn ask(name: &str) -> String {
    match name {
        "n" => "ask for fewer points".to_string(),
        "mesh" => "use a smaller mesh".to_string(),
        other => format!("lower {other}"),
    }
}

/// An empty vector with room for `len` values of `T`: the one checked
/// allocation for every buffer sized by user input (points, permutations,
/// tables). `what` describes the request in the message, e.g.
/// `"n = 1024 points of dim 2"`.
///
/// # Errors
/// [`Error::Parameter`] (named `name`) when `len` values take more than
/// [`MAX_ALLOC_BYTES`] or the allocation fails.
pub fn try_vec<T>(
    name: &'static str,
    what: &dyn Fn() -> String,
    len: usize,
) -> Result<Vec<T>, Error> {
    let bytes = (len as u128) * (std::mem::size_of::<T>() as u128);
    if bytes > MAX_ALLOC_BYTES as u128 {
        return Err(Error::param(
            name,
            format!(
                "{} need {}, over the limit of {} (2^36 bytes) for one call; {}",
                what(),
                format_bytes(bytes),
                format_bytes(MAX_ALLOC_BYTES as u128),
                ask(name)
            ),
        ));
    }
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| {
        Error::param(
            name,
            format!(
                "{} need {}, which could not be allocated; {}",
                what(),
                format_bytes(bytes),
                ask(name)
            ),
        )
    })?;
    Ok(v)
}

/// `n × dim` zeros for a point set, through [`try_vec`].
///
/// # Errors
/// [`Error::Parameter`] for `n` when `n × dim` coordinates overflow, pass
/// [`MAX_ALLOC_BYTES`] or cannot be allocated; the message names `n`,
/// `dim` and the memory they need.
pub fn alloc_points(n: usize, dim: usize) -> Result<Vec<f64>, Error> {
    let what = || format!("n = {n} points of dim {dim}");
    let Some(len) = n.checked_mul(dim) else {
        return Err(Error::param(
            "n",
            format!(
                "{} need {}, over the limit of {} (2^36 bytes) for one call; ask for fewer points",
                what(),
                format_bytes(n as u128 * dim as u128 * 8),
                format_bytes(MAX_ALLOC_BYTES as u128)
            ),
        ));
    };
    zeroed_vec("n", &what, len)
}

/// `len` zeros through the allocator's zeroed allocation (`calloc`), with
/// the checks of [`try_vec`].
///
/// A large request gets fresh pages that the kernel maps as zeros, so
/// nothing is written here: the pages are touched first by the fill that
/// follows (in its parallel chunks), instead of once by a zero-fill and
/// again by the fill. Sound because zero bits are a valid `f64` (`0.0`).
///
/// # Errors
/// As [`try_vec`].
fn zeroed_vec(
    name: &'static str,
    what: &dyn Fn() -> String,
    len: usize,
) -> Result<Vec<f64>, Error> {
    let bytes = (len as u128) * (std::mem::size_of::<f64>() as u128);
    if bytes > MAX_ALLOC_BYTES as u128 {
        // The same refusal as `try_vec`, before anything is allocated.
        return try_vec(name, what, len);
    }
    if len == 0 {
        return Ok(Vec::new());
    }
    let fail = || {
        Error::param(
            name,
            format!(
                "{} need {}, which could not be allocated; {}",
                what(),
                format_bytes(bytes),
                ask(name)
            ),
        )
    };
    let layout = std::alloc::Layout::array::<f64>(len).map_err(|_| fail())?;
    // SAFETY: `layout` has a non-zero size (len > 0). A non-null result is
    // an allocation of the global allocator with exactly the layout `Vec`
    // uses for capacity `len`, and its `len` values are initialised (all
    // zero bits, which is 0.0), so `from_raw_parts(ptr, len, len)` holds
    // every requirement of `Vec`.
    unsafe {
        let ptr = std::alloc::alloc_zeroed(layout) as *mut f64;
        if ptr.is_null() {
            return Err(fail());
        }
        Ok(Vec::from_raw_parts(ptr, len, len))
    }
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
pub fn dim_arg(value: impl Into<i128>) -> Result<usize, Error> {
    let value: i128 = value.into();
    if value < 0 {
        return Err(Error::param(
            "dim",
            format!("{value} is negative; dim must be ≥ 1"),
        ));
    }
    crate::args::count("dim", value)
}

/// Validates a base given as a signed integer (the constructors check primality).
///
/// # Errors
/// [`Error::Parameter`] for values outside the `u32` range of bases, naming
/// the allowed range.
pub fn base_arg(value: impl Into<i128>) -> Result<u32, Error> {
    let value: i128 = value.into();
    u32::try_from(value).map_err(|_| {
        Error::param(
            "base",
            format!("{value} is outside 2..=4294967291 (bases are primes below 2^32)"),
        )
    })
}
