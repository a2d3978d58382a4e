//! The star discrepancy `D*_n = sup_y | #{x_i ∈ [0, y)}/n − Π y_k |`.
//!
//! Computing it is NP-hard in the dimension (Giannopoulos, Knauer, Wahlström,
//! Werner 2012), so this module gives:
//! - **exact** values by the critical-box enumeration of Bundschuh and Zhu
//!   (1993): sort by one coordinate, grow the prefix, recurse; the last two
//!   coordinates are handled in O(k) per prefix with an insertion-sorted list.
//!   Cost O(n²) in 2D, O(n^d / (d−1)!)-ish beyond; refused past
//!   [`StarOptions::max_exact_work`].
//! - in 3 to 12 dimensions, **exact** values by the decomposition of
//!   Dobkin, Eppstein and Mitchell (1996), O(n^{1+d/2}), used whenever its
//!   estimate [`dem_work`] is below [`exact_work`] ([`star_exact_work`] is
//!   the smaller of the two).
//! - a **lower bound** by threshold accepting over the critical grid
//!   (Winker, Fang 1997; Gnewuch, Wahlström, Winzen 2012): the best local
//!   discrepancy of a box found, cost `iterations · n · d` per restart;
//! - an **upper bound** by bracketing with a uniform dyadic grid of `m` cells
//!   per axis (the δ-cover idea of Thiémard 2001 with a product grid):
//!   `D* ≤ max_cells max(vol(b) − A_open(a)/n, A_closed(b)/n − vol(a))`, where
//!   `[a, b]` is a grid cell; tight to within `vol(b) − vol(a) ≤ d/m`.

pub use super::dem::dem_work;
use super::dem::{star_exact_dem, MAX_DIM as DEM_MAX_DIM};
use crate::cancel::Cancel;
use crate::error::Error;
use crate::points::PointsView;
use crate::seed::{next_below, next_f64, Seed, Stream};
use rayon::prelude::*;

/// Options of [`star_discrepancy`].
#[derive(Debug, Clone, Copy)]
pub struct StarOptions {
    /// Largest exact enumeration accepted, in elementary steps (default 4e10,
    /// about a minute on 2 cores). Beyond it only bounds are computed.
    pub max_exact_work: f64,
    /// Threshold-accepting iterations per restart (default 20,000).
    pub iterations: u32,
    /// Independent threshold-accepting restarts (default 8).
    pub restarts: u32,
    /// Grid cells of the upper bound, in total (default 2^22); the grid has
    /// the largest power of two `m` per axis with `(m+1)^d` within it.
    pub max_cells: usize,
    /// Seed of the threshold-accepting search.
    pub seed: Seed,
}

impl Default for StarOptions {
    fn default() -> Self {
        StarOptions {
            max_exact_work: 4e10,
            iterations: 20_000,
            restarts: 8,
            max_cells: 1 << 22,
            seed: Seed(0),
        }
    }
}

/// The star discrepancy or bounds on it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StarDiscrepancy {
    /// A certified lower bound (the value of a box); equals `upper` when exact.
    pub lower: f64,
    /// A certified upper bound; equals `lower` when exact.
    pub upper: f64,
    /// Whether the value is exact.
    pub exact: bool,
}

/// Steps of the exact enumeration for `n` points in `d` dimensions
/// (`f64::INFINITY` past 1e300).
///
/// Counts the recursion as it runs: a call on `k` points with `r > 2`
/// coordinates left sorts them and recurses on each of its `k + 1`
/// prefixes, `W_r(k) = k + 1 + Σ_{j ≤ k} W_{r−1}(j)`, the last two
/// coordinates cost `W_2(k) = k²/2 + k + 1`, and the top level recurses on
/// both sides of each prefix. Empty prefixes recurse too, so the cost
/// grows like `d^n` when `d ≫ n`, not only like `n^d / (d − 1)!`.
pub fn exact_work(n: usize, d: usize) -> f64 {
    const CAP: f64 = 1e300;
    let nf = n as f64;
    match d {
        0 => 0.0,
        1 => nf * nf.log2().max(1.0),
        2 => nf * nf / 2.0 + nf + 1.0,
        _ => {
            // w[k] = W_r(k) for r = 2, 3, …, d − 1.
            let mut w: Vec<f64> = (0..=n)
                .map(|k| {
                    let k = k as f64;
                    k * k / 2.0 + k + 1.0
                })
                .collect();
            for _ in 3..d {
                let mut acc = 0.0;
                for (k, v) in w.iter_mut().enumerate() {
                    acc += *v;
                    *v = k as f64 + 1.0 + acc;
                }
                if w[n] > CAP {
                    return f64::INFINITY;
                }
            }
            let total = nf + 1.0 + 2.0 * w.iter().sum::<f64>();
            if total > CAP {
                f64::INFINITY
            } else {
                total
            }
        }
    }
}

/// Checks a work limit: a number in `[0, 1e300]` (NaN or ∞ would disable it).
///
/// # Errors
/// [`Error::Parameter`] naming `max_work`.
pub fn check_max_work(max_work: f64) -> Result<(), Error> {
    if !(0.0..=1e300).contains(&max_work) {
        return Err(Error::param(
            "max_work",
            format!("{max_work} is outside [0, 1e300]"),
        ));
    }
    Ok(())
}

/// The star discrepancy: exact when [`exact_work`] is within
/// `opts.max_exact_work`, otherwise lower and upper bounds.
///
/// # Errors
/// Bad points (empty, NaN, outside [0, 1]^d) or bad options.
pub fn star_discrepancy(
    points: PointsView<'_>,
    opts: &StarOptions,
) -> Result<StarDiscrepancy, Error> {
    points.check_unit_cube("star discrepancy")?;
    check_max_work(opts.max_exact_work)?;
    if star_exact_work(points.n(), points.dim) <= opts.max_exact_work {
        let v = star_exact(points, opts.max_exact_work)?;
        return Ok(StarDiscrepancy {
            lower: v,
            upper: v,
            exact: true,
        });
    }
    let lower = star_lower_bound(points, opts)?;
    let upper = star_upper_bound(points, opts.max_cells)?;
    Ok(StarDiscrepancy {
        lower,
        upper: upper.max(lower),
        exact: false,
    })
}

/// The exact star discrepancy.
///
/// # Errors
/// Bad points, or [`exact_work`] over `max_work` (the message gives the
/// size and points to the bounds).
pub fn star_exact(points: PointsView<'_>, max_work: f64) -> Result<f64, Error> {
    star_exact_with(points, max_work, Cancel::NEVER)
}

/// [`star_exact`] that stops early when `cancel` is set.
///
/// # Errors
/// As [`star_exact`], and [`Error::Cancelled`].
pub fn star_exact_with(
    points: PointsView<'_>,
    max_work: f64,
    cancel: Cancel<'_>,
) -> Result<f64, Error> {
    star_exact_method(points, max_work, ExactMethod::Auto, cancel)
}

/// Which exact algorithm [`star_exact_method`] runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExactMethod {
    /// The one with the smaller estimate ([`star_exact_work`]).
    Auto,
    /// The Bundschuh–Zhu enumeration, any dimension ([`exact_work`]).
    Enumeration,
    /// Dobkin–Eppstein–Mitchell, 3 to 12 dimensions ([`dem_work`]).
    Dem,
}

impl ExactMethod {
    /// Parses `auto`, `enumeration` (alias `bz`) or `dem`.
    ///
    /// # Errors
    /// [`Error::Parameter`] naming `method`.
    pub fn parse(s: &str) -> Result<Self, Error> {
        match s {
            "auto" => Ok(ExactMethod::Auto),
            "enumeration" | "bz" => Ok(ExactMethod::Enumeration),
            "dem" => Ok(ExactMethod::Dem),
            _ => Err(Error::param(
                "method",
                format!("{s:?} is not one of auto, enumeration, dem"),
            )),
        }
    }
}

/// Steps of the cheaper exact algorithm: the smaller of [`exact_work`] and,
/// in 3 to 12 dimensions, [`dem_work`].
pub fn star_exact_work(n: usize, d: usize) -> f64 {
    exact_work(n, d).min(dem_work(n, d))
}

/// The exact star discrepancy by the chosen algorithm; stops early when
/// `cancel` is set.
///
/// # Errors
/// Bad points, the work estimate of the algorithm over `max_work`, `Dem`
/// outside 3 to 12 dimensions, and [`Error::Cancelled`].
pub fn star_exact_method(
    points: PointsView<'_>,
    max_work: f64,
    method: ExactMethod,
    cancel: Cancel<'_>,
) -> Result<f64, Error> {
    points.check_unit_cube("star discrepancy")?;
    check_max_work(max_work)?;
    let (n, d) = (points.n(), points.dim);
    if method == ExactMethod::Dem && !(3..=DEM_MAX_DIM).contains(&d) {
        return Err(Error::param(
            "method",
            format!("the Dobkin–Eppstein–Mitchell algorithm takes 3 to {DEM_MAX_DIM} dimensions, not {d}"),
        ));
    }
    let (bz, dem) = (exact_work(n, d), dem_work(n, d));
    let use_dem = match method {
        ExactMethod::Auto => dem < bz,
        ExactMethod::Enumeration => false,
        ExactMethod::Dem => true,
    };
    let work = if use_dem { dem } else { bz };
    if work > max_work {
        return Err(Error::param(
            "points",
            format!(
                "exact star discrepancy of {n} points in {d}D needs ~{work:.1e} steps, over the limit {max_work:.1e}; use the bounds (lower/upper) instead"
            ),
        ));
    }
    if use_dem {
        let (v, _) = star_exact_dem(points.data, d, cancel);
        cancel.check()?;
        return Ok(v);
    }
    let pts: Vec<&[f64]> = (0..n).map(|i| points.point(i)).collect();
    let nf = n as f64;
    let v = match d {
        1 => {
            let mut v: Vec<f64> = pts.iter().map(|p| p[0]).collect();
            v.sort_unstable_by(f64::total_cmp);
            let (up, low) = last_one(&v, 1.0, 1.0, nf);
            up.max(low)
        }
        _ if d <= SHALLOW_DIM => rec(&pts, 0, d, 1.0, 1.0, nf, true, cancel),
        _ => deep(d, || rec(&pts, 0, d, 1.0, 1.0, nf, false, cancel))?,
    };
    cancel.check()?;
    Ok(v)
}

/// Dimensions up to which the enumeration, which recurses once per
/// coordinate (a few hundred bytes of stack a level), runs on rayon's
/// threads; deeper ones run on a thread of their own with a stack sized for
/// them (one point in 20,000-D overflowed a worker's 2 MiB stack: found by
/// `tests/test_fuzz.py`).
const SHALLOW_DIM: usize = 512;

/// The most coordinates the enumeration takes (a 1 GiB stack at most).
pub const ENUM_MAX_DIM: usize = 1 << 20;

/// Runs `f` on a scoped thread with room for a recursion `d` levels deep.
fn deep<T: Send>(d: usize, f: impl FnOnce() -> T + Send) -> Result<T, Error> {
    if d > ENUM_MAX_DIM {
        return Err(Error::param(
            "points",
            format!("the exact enumeration recurses once per coordinate and takes at most {ENUM_MAX_DIM} dimensions, got {d}; use the bounds (lower/upper) instead"),
        ));
    }
    let stack = (4usize << 20) + d * 1024;
    std::thread::scope(|s| {
        let worker = std::thread::Builder::new()
            .stack_size(stack)
            .spawn_scoped(s, f)
            .map_err(|e| {
                Error::param(
                    "points",
                    format!("a thread with a {stack}-byte stack for {d} dimensions could not start ({e}); use the bounds instead"),
                )
            })?;
        worker.join().map_err(|_| {
            Error::param(
                "points",
                format!("the enumeration in {d} dimensions failed"),
            )
        })
    })
}

/// Recursion over coordinates `c..d` of the subset `pts`, with the box volume
/// so far `scale_up` (upper: vol − count) and `scale_low` (lower: count − vol).
#[allow(clippy::too_many_arguments)]
fn rec(
    pts: &[&[f64]],
    c: usize,
    d: usize,
    scale_up: f64,
    scale_low: f64,
    nf: f64,
    top: bool,
    cancel: Cancel<'_>,
) -> f64 {
    if d - c == 2 {
        return last_two(pts, c, scale_up, scale_low, nf, top, cancel);
    }
    let mut sorted: Vec<&[f64]> = pts.to_vec();
    sorted.sort_unstable_by(|a, b| a[c].total_cmp(&b[c]));
    let m = sorted.len();
    let step = |k: usize| -> f64 {
        if cancel.is_set() {
            return 0.0;
        }
        // Prefix of k points. Upper: ξ = next coordinate (1 past the end);
        // lower: ξ = the k-th coordinate.
        let xi_up = if k < m { sorted[k][c] } else { 1.0 };
        let up = rec_sided(&sorted[..k], c + 1, d, scale_up * xi_up, nf, true, cancel);
        let low = if k > 0 {
            rec_sided(
                &sorted[..k],
                c + 1,
                d,
                scale_low * sorted[k - 1][c],
                nf,
                false,
                cancel,
            )
        } else {
            0.0
        };
        up.max(low)
    };
    if top {
        (0..=m).into_par_iter().map(step).reduce(|| 0.0, f64::max)
    } else {
        (0..=m).map(step).fold(0.0, f64::max)
    }
}

fn rec_sided(
    pts: &[&[f64]],
    c: usize,
    d: usize,
    scale: f64,
    nf: f64,
    upper: bool,
    cancel: Cancel<'_>,
) -> f64 {
    if cancel.is_set() {
        return 0.0;
    }
    if pts.is_empty() {
        // No point in the box: its best upper value is the whole remaining
        // volume (every later ξ = 1), exactly what the recursion returns,
        // and no lower value. Without this shortcut the empty prefixes of
        // every level recursed to the last coordinate: O(d²) for one point.
        return if upper { scale } else { 0.0 };
    }
    if d - c == 2 {
        let (s_up, s_low) = if upper {
            (scale, f64::NAN)
        } else {
            (f64::NAN, scale)
        };
        return last_two_sided(pts, c, s_up, s_low, nf, cancel);
    }
    let mut sorted: Vec<&[f64]> = pts.to_vec();
    sorted.sort_unstable_by(|a, b| a[c].total_cmp(&b[c]));
    let m = sorted.len();
    let mut best: f64 = 0.0;
    for k in 0..=m {
        if upper {
            let xi = if k < m { sorted[k][c] } else { 1.0 };
            best = best.max(rec_sided(
                &sorted[..k],
                c + 1,
                d,
                scale * xi,
                nf,
                true,
                cancel,
            ));
        } else if k > 0 {
            best = best.max(rec_sided(
                &sorted[..k],
                c + 1,
                d,
                scale * sorted[k - 1][c],
                nf,
                false,
                cancel,
            ));
        }
    }
    best
}

fn last_two(
    pts: &[&[f64]],
    c: usize,
    scale_up: f64,
    scale_low: f64,
    nf: f64,
    top: bool,
    cancel: Cancel<'_>,
) -> f64 {
    if !top || pts.len() < 4096 {
        return last_two_sided(pts, c, scale_up, scale_low, nf, cancel);
    }
    // Split the prefix range into chunks; each sorts its starting prefix.
    let mut sorted: Vec<&[f64]> = pts.to_vec();
    sorted.sort_unstable_by(|a, b| a[c].total_cmp(&b[c]));
    let m = sorted.len();
    let chunks = 4 * rayon::current_num_threads();
    // Equal work per chunk: the cost of prefix k is ~k, so split k² evenly.
    let bounds: Vec<usize> = (0..=chunks)
        .map(|t| ((t as f64 / chunks as f64).sqrt() * (m + 1) as f64) as usize)
        .collect();
    (0..chunks)
        .into_par_iter()
        .map(|t| {
            sweep(
                &sorted,
                c,
                bounds[t],
                bounds[t + 1].min(m + 1),
                scale_up,
                scale_low,
                nf,
                cancel,
            )
        })
        .reduce(|| 0.0, f64::max)
}

/// The last two coordinates: prefixes in coordinate `c` order, the
/// coordinate `c+1` values of the prefix kept sorted. NaN scales skip a side.
fn last_two_sided(
    pts: &[&[f64]],
    c: usize,
    scale_up: f64,
    scale_low: f64,
    nf: f64,
    cancel: Cancel<'_>,
) -> f64 {
    let mut sorted: Vec<&[f64]> = pts.to_vec();
    sorted.sort_unstable_by(|a, b| a[c].total_cmp(&b[c]));
    let m = sorted.len();
    sweep(&sorted, c, 0, m + 1, scale_up, scale_low, nf, cancel)
}

/// Prefixes `k0..k1` of `sorted` (ascending in coordinate `c`).
#[allow(clippy::too_many_arguments, clippy::needless_range_loop)]
fn sweep(
    sorted: &[&[f64]],
    c: usize,
    k0: usize,
    k1: usize,
    scale_up: f64,
    scale_low: f64,
    nf: f64,
    cancel: Cancel<'_>,
) -> f64 {
    let m = sorted.len();
    let mut ys: Vec<f64> = sorted[..k0.min(m)].iter().map(|p| p[c + 1]).collect();
    ys.sort_unstable_by(f64::total_cmp);
    ys.reserve(m);
    let inv = 1.0 / nf;
    let mut best: f64 = 0.0;
    for k in k0..k1 {
        if k % 256 == 0 && cancel.is_set() {
            break;
        }
        // Upper side on the prefix of k points, ξ the next first coordinate.
        if !scale_up.is_nan() {
            let xi = scale_up * if k < m { sorted[k][c] } else { 1.0 };
            let mut b = xi * 1.0 - k as f64 * inv; // η_{k+1} = 1
            for (l, &y) in ys.iter().enumerate() {
                b = b.max(xi * y - l as f64 * inv);
            }
            best = best.max(b);
        }
        if k == m {
            break;
        }
        // Insert point k, then the lower side on the prefix of k+1 points.
        let y = sorted[k][c + 1];
        let pos = ys.partition_point(|&v| v <= y);
        ys.insert(pos, y);
        if !scale_low.is_nan() {
            let xi = scale_low * sorted[k][c];
            let mut b: f64 = 0.0;
            for (l, &y) in ys.iter().enumerate() {
                b = b.max((l + 1) as f64 * inv - xi * y);
            }
            best = best.max(b);
        }
    }
    best
}

/// One coordinate left, values sorted: (upper, lower) sides.
fn last_one(v: &[f64], scale_up: f64, scale_low: f64, nf: f64) -> (f64, f64) {
    let m = v.len();
    let mut up: f64 = scale_up - m as f64 / nf;
    let mut low: f64 = 0.0;
    for (l, &y) in v.iter().enumerate() {
        up = up.max(scale_up * y - l as f64 / nf);
        low = low.max((l + 1) as f64 / nf - scale_low * y);
    }
    (up, low)
}

/// The local discrepancy of the grid point `y`: max(vol − open count, closed count − vol).
fn local(points: PointsView<'_>, y: &[f64]) -> f64 {
    let (mut open, mut closed) = (0usize, 0usize);
    for p in points.data.chunks_exact(points.dim) {
        let mut lt = true;
        let mut le = true;
        for (a, b) in p.iter().zip(y) {
            lt &= a < b;
            le &= a <= b;
        }
        open += lt as usize;
        closed += le as usize;
    }
    let vol: f64 = y.iter().product();
    let nf = points.n() as f64;
    (vol - open as f64 / nf).max(closed as f64 / nf - vol)
}

/// A lower bound by threshold accepting on the grid of point coordinates
/// (Gnewuch, Wahlström, Winzen 2012, Algorithm TA_basic, with restarts).
///
/// # Errors
/// Bad points, or zero iterations/restarts.
pub fn star_lower_bound(points: PointsView<'_>, opts: &StarOptions) -> Result<f64, Error> {
    star_lower_bound_with(points, opts, Cancel::NEVER)
}

/// [`star_lower_bound`] that stops early when `cancel` is set.
///
/// # Errors
/// As [`star_lower_bound`], and [`Error::Cancelled`].
pub fn star_lower_bound_with(
    points: PointsView<'_>,
    opts: &StarOptions,
    cancel: Cancel<'_>,
) -> Result<f64, Error> {
    points.check_unit_cube("star discrepancy")?;
    if opts.iterations == 0 || opts.restarts == 0 {
        return Err(Error::param(
            "iterations",
            "threshold accepting needs iterations >= 1 and restarts >= 1",
        ));
    }
    let d = points.dim;
    // Per-axis grids: the sorted distinct coordinates and 1.
    let grids: Vec<Vec<f64>> = (0..d)
        .map(|k| {
            let mut g = points.column(k);
            g.push(1.0);
            g.sort_unstable_by(f64::total_cmp);
            g.dedup();
            g
        })
        .collect();
    let iters = opts.iterations as usize;
    let best = (0..opts.restarts)
        .into_par_iter()
        .map(|r| {
            let mut rng = opts.seed.rng(Stream::Block, r as u64);
            let mut cur: Vec<usize> = grids
                .iter()
                .map(|g| next_below(&mut rng, g.len() as u64) as usize)
                .collect();
            let eval = |idx: &[usize]| -> f64 {
                let y: Vec<f64> = idx.iter().zip(&grids).map(|(&i, g)| g[i]).collect();
                local(points, &y)
            };
            let mut cur_v = eval(&cur);
            let mut best = cur_v;
            // Thresholds from a sample of neighbour differences, shrinking to 0.
            let mut t0: f64 = 0.0;
            for _ in 0..16.min(iters) {
                let cand = neighbour(&cur, &grids, 0.5, &mut rng);
                t0 = t0.max((eval(&cand) - cur_v).abs());
            }
            for it in 0..iters {
                if it % 256 == 0 && cancel.is_set() {
                    break;
                }
                let frac = 1.0 - it as f64 / iters as f64;
                let threshold = t0 * frac * 0.5;
                let cand = neighbour(&cur, &grids, 0.05 + 0.45 * frac, &mut rng);
                let v = eval(&cand);
                if v >= cur_v - threshold {
                    cur = cand;
                    cur_v = v;
                }
                best = best.max(v);
            }
            best
        })
        .reduce(|| 0.0, f64::max);
    cancel.check()?;
    Ok(best)
}

fn neighbour(
    cur: &[usize],
    grids: &[Vec<f64>],
    reach: f64,
    rng: &mut rand_pcg::Pcg64Mcg,
) -> Vec<usize> {
    cur.iter()
        .zip(grids)
        .map(|(&i, g)| {
            let span = ((g.len() as f64 * reach * 0.5) as i64).max(1);
            let step = (next_f64(rng) * (2 * span + 1) as f64) as i64 - span;
            (i as i64 + step).clamp(0, g.len() as i64 - 1) as usize
        })
        .collect()
}

/// An upper bound by bracketing on a dyadic grid with at most `max_cells`
/// corner counts.
///
/// # Errors
/// Bad points, or `max_cells` too small for a 2-cell grid in this dimension.
pub fn star_upper_bound(points: PointsView<'_>, max_cells: usize) -> Result<f64, Error> {
    points.check_unit_cube("star discrepancy")?;
    let d = points.dim;
    if max_cells > 1 << 28 {
        return Err(Error::param(
            "max_cells",
            format!("{max_cells} is over the limit 2^28 (two u32 counts per cell)"),
        ));
    }
    let mut q = 0u32;
    while q < 26
        && ((1usize << (q + 1)) + 1)
            .checked_pow(d as u32)
            .is_some_and(|c| c <= max_cells)
    {
        q += 1;
    }
    if q == 0 {
        return Err(Error::param(
            "max_cells",
            format!("{max_cells} corner counts cannot make a grid of 2 cells per axis in {d}D (needs 3^{d})"),
        ));
    }
    let m = 1usize << q;
    let side = m + 1;
    let total = side.pow(d as u32);
    // Histograms on corner indices: floor(x·m) for open counts (x < j/m ⟺
    // floor(x m) < j, exact because m is a power of two) and ceil(x·m) for
    // closed counts (x ≤ j/m ⟺ ceil(x m) ≤ j).
    let mut open = vec![0u32; total];
    let mut closed = vec![0u32; total];
    for p in points.data.chunks_exact(d) {
        let (mut io, mut ic) = (0usize, 0usize);
        for &x in p {
            let s = x * m as f64;
            io = io * side + s.floor() as usize;
            ic = ic * side + s.ceil() as usize;
        }
        open[io] += 1;
        closed[ic] += 1;
    }
    // Open: A_open(j) = #{floor < j} = prefix sum over indices ≤ j−1 →
    // inclusive prefix sums, read at j−1. Closed: inclusive prefix, read at j.
    for h in [&mut open, &mut closed] {
        let mut stride = 1;
        for _ in 0..d {
            for idx in 0..total {
                if (idx / stride) % side != 0 {
                    h[idx] += h[idx - stride];
                }
            }
            stride *= side;
        }
    }
    let nf = points.n() as f64;
    let inv_m = 1.0 / m as f64;
    let best = (0..total)
        .into_par_iter()
        .map(|idx| {
            // Corner b = idx (every coordinate index ≥ 1); a = b − 1 per axis.
            let mut rest = idx;
            let mut digits = [0usize; 64];
            for k in (0..d).rev() {
                digits[k] = rest % side;
                rest /= side;
            }
            if digits[..d].contains(&0) {
                return 0.0;
            }
            let (mut vb, mut va) = (1.0, 1.0);
            for &j in &digits[..d] {
                vb *= j as f64 * inv_m;
                va *= (j - 1) as f64 * inv_m;
            }
            // A_open(a) = #{x < a} = inclusive open prefix at a − 1 per axis,
            // which is zero when some a_k = 0.
            let open_a = if digits[..d].contains(&1) {
                0
            } else {
                let mut ia1 = 0usize;
                for &j in &digits[..d] {
                    ia1 = ia1 * side + (j - 2);
                }
                open[ia1]
            };
            (vb - open_a as f64 / nf).max(closed[idx] as f64 / nf - va)
        })
        .reduce(|| 0.0, f64::max);
    Ok(best)
}
