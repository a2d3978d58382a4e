//! The pair correlation function (PCF) by a Gaussian-kernel estimator.
//!
//! `ĝ(r) = Σ_{i≠j} w_ij k_σ(r − |x_i − x_j|) / (n(n−1) · S_σ(r))` with the
//! Gaussian kernel `k_σ` truncated at ±5σ and the kernel-smoothed sphere
//! area `S_σ(r) = ∫ k_σ(r − s) ω_d s^{d−1} ds` (ω_d the area of the unit
//! sphere), so that a Poisson process has `E ĝ(r) = 1` at every r, small r
//! included (the ratio form of Stoyan, Stoyan 1994, §15.3; Öztireli, Gross
//! 2012 use the same kernel estimator for sampling patterns).
//! - toroidal (default): distances on the unit torus, `w_ij = 1`; needs
//!   `r_max + 5σ ≤ 1/2`;
//! - otherwise: distances in the cube with the translation edge correction
//!   `w_ij = 1 / Π_k (1 − |Δ_k|)` (Ohser 1983).
//!
//! Pairs come from a cell grid of side ≥ `r_max + 5σ` (d ≤ 3), a range
//! search of the neighbours k-d tree (4–8-D, n ≥ 64; blocks of 8 points
//! descend the tree together, two at a time with AVX-512, where the pairs
//! of distinct points are collected and binned in batches: the same pairs
//! and sums as one by one) or an O(n²) scan. On the grid and the scan,
//! each pair's window is evaluated exactly with one exponential pair and a
//! multiplicative recurrence: O(n · neighbours · bins in the window). On the
//! tree, where the window spans at least 4 bins, each pair is binned once
//! into fine bins of ≤ σ/8 with 8 Hermite moments, and the kernel sums are
//! rebuilt from them to within 1.4e-12 of each pair's kernel peak (see
//! `FineBins`): O(n · neighbours) plus a rebuild independent of n.
//! Exact duplicates are collapsed first (a pair of groups of `a` and `b`
//! copies counts `a·b` times), so many copies of a point cost O(n log n).
//! Work is split by fixed ranges of cells and reduced in order: the result
//! is bit-identical for any number of threads.

use super::integration::gauss_legendre;
use super::neighbors::{delta, distinct_with, CellGrid, KdTree, PairBuf, KD_MAX_DIM};
use crate::cancel::Cancel;
use crate::error::Error;
use crate::points::PointsView;
use rayon::prelude::*;

/// Options of [`pair_correlation`]; lengths are in units of the unit cube.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PcfConfig {
    /// Smallest radius (bin centres start at `r_min + Δ/2`).
    pub r_min: f64,
    /// Largest radius.
    pub r_max: f64,
    /// Number of radius bins.
    pub bins: usize,
    /// Kernel standard deviation σ.
    pub sigma: f64,
    /// Distances on the torus (default) or in the cube with edge correction.
    pub toroidal: bool,
}

impl PcfConfig {
    /// The defaults for `n` points in `dim` dimensions, in units of the mean
    /// spacing `δ = n^{-1/d}`: `r_max = 2.5 δ`, `σ = 0.05 δ`, 100 bins.
    pub fn for_points(n: usize, dim: usize) -> PcfConfig {
        let spacing = (n.max(1) as f64).powf(-1.0 / dim.max(1) as f64);
        PcfConfig {
            r_min: 0.0,
            r_max: 2.5 * spacing,
            bins: 100,
            sigma: 0.05 * spacing,
            toroidal: true,
        }
    }
}

/// A pair correlation function.
#[derive(Debug, Clone, PartialEq)]
pub struct PairCorrelation {
    /// Bin centres.
    pub radii: Vec<f64>,
    /// ĝ at each radius (1 for a Poisson process).
    pub values: Vec<f64>,
}

fn sphere_area(dim: usize) -> f64 {
    2.0 * std::f64::consts::PI.powf(dim as f64 / 2.0) / libm::tgamma(dim as f64 / 2.0)
}

/// The largest dimension of [`pair_correlation`]: beyond it the sphere
/// area `ω_d r^{d−1}` and the edge weights leave the range of `f64`.
pub const MAX_DIM: usize = 32;

/// The PCF of a point set, or the mean over several (`sets`, same `dim`).
///
/// # Errors
/// Bad points, fewer than 2 points in a set, dim above [`MAX_DIM`],
/// `r_min ≥ r_max`, `σ ≤ 0` or below 1e-3 of the bin width (or 1e-100),
/// `bins = 0`, (toroidal) `r_max + 5σ > 1/2`, or radii where the sphere
/// area is not a positive finite number.
pub fn pair_correlation(
    sets: &[PointsView<'_>],
    cfg: &PcfConfig,
) -> Result<PairCorrelation, Error> {
    pair_correlation_with(sets, cfg, Cancel::NEVER)
}

/// [`pair_correlation`] that stops early when `cancel` is set.
///
/// # Errors
/// As [`pair_correlation`], and [`Error::Cancelled`].
pub fn pair_correlation_with(
    sets: &[PointsView<'_>],
    cfg: &PcfConfig,
    cancel: Cancel<'_>,
) -> Result<PairCorrelation, Error> {
    if sets.is_empty() {
        return Err(Error::param("points", "need at least one point set"));
    }
    for s in sets {
        s.check_unit_cube("pair correlation")?;
        if s.n() < 2 {
            return Err(Error::param(
                "points",
                "the pair correlation needs at least 2 points per set",
            ));
        }
        if s.dim != sets[0].dim {
            return Err(Error::param(
                "points",
                format!(
                    "sets of dim {} and {} cannot be averaged",
                    sets[0].dim, s.dim
                ),
            ));
        }
    }
    let dim = sets[0].dim;
    if dim > MAX_DIM {
        return Err(Error::Dim {
            sampler: "the pair correlation",
            dim,
            max: MAX_DIM,
        });
    }
    if !(cfg.sigma > 0.0 && cfg.sigma.is_finite()) {
        return Err(Error::param(
            "sigma",
            format!("{} is not a positive kernel width", cfg.sigma),
        ));
    }
    if !(cfg.r_min >= 0.0 && cfg.r_max > cfg.r_min && cfg.r_max.is_finite()) {
        return Err(Error::param(
            "r_max",
            format!(
                "need 0 <= r_min < r_max, got r_min {} and r_max {}",
                cfg.r_min, cfg.r_max
            ),
        ));
    }
    if cfg.bins == 0 || cfg.bins > 1_000_000 {
        return Err(Error::param(
            "bins",
            format!("{} is outside 1..=1000000", cfg.bins),
        ));
    }
    let width = (cfg.r_max - cfg.r_min) / cfg.bins as f64;
    let min_sigma = (1e-3 * width).max(1e-100);
    if cfg.sigma < min_sigma {
        return Err(Error::param(
            "sigma",
            format!(
                "{:?} is below {min_sigma:?}, the smallest usable kernel width (1e-3 of the bin width {width:?}, and at least 1e-100); raise sigma or use fewer bins",
                cfg.sigma
            ),
        ));
    }
    let reach = cfg.r_max + 5.0 * cfg.sigma;
    if cfg.toroidal && reach > 0.5 {
        return Err(Error::param(
            "r_max",
            format!("on the torus r_max + 5σ must be <= 0.5, got {reach}; lower r_max or sigma, or use toroidal=False"),
        ));
    }
    let radii: Vec<f64> = (0..cfg.bins)
        .map(|b| cfg.r_min + (b as f64 + 0.5) * width)
        .collect();
    // Kernel-smoothed sphere area, by 32-point Gauss–Legendre over the window.
    let (gx, gw) = gauss_legendre(32);
    let omega = sphere_area(dim);
    let norm = 1.0 / (cfg.sigma * (2.0 * std::f64::consts::PI).sqrt());
    let areas: Vec<f64> = radii
        .iter()
        .map(|&r| {
            let lo = (r - 5.0 * cfg.sigma).max(0.0);
            let hi = r + 5.0 * cfg.sigma;
            let (c, half) = ((lo + hi) / 2.0, (hi - lo) / 2.0);
            gx.iter()
                .zip(&gw)
                .map(|(&t, &w)| {
                    let s = c + half * t;
                    w * half
                        * norm
                        * (-(r - s).powi(2) / (2.0 * cfg.sigma * cfg.sigma)).exp()
                        * omega
                        * s.powi(dim as i32 - 1)
                })
                .sum()
        })
        .collect();
    if let Some((r, a)) = radii
        .iter()
        .zip(&areas)
        .find(|(_, a)| !(a.is_finite() && **a > 0.0))
    {
        return Err(Error::param(
            "r_max",
            format!(
                "the kernel-smoothed sphere area at r = {r} is {a} in dim {dim}, not a positive finite number; use radii nearer 1 (r_min {}, r_max {})",
                cfg.r_min, cfg.r_max
            ),
        ));
    }
    let mut sum = vec![0.0; cfg.bins];
    for s in sets {
        let hist = match distinct_with(*s, cancel)? {
            None => pair_histogram(*s, None, cfg, &radii, width, reach, cancel)?,
            Some(d) => {
                let u = PointsView {
                    data: &d.data,
                    dim,
                    domain: s.domain,
                };
                pair_histogram(u, Some(&d.mult), cfg, &radii, width, reach, cancel)?
            }
        };
        let n = s.n() as f64;
        for (a, h) in sum.iter_mut().zip(hist) {
            // Each unordered pair was added once: ×2 for i≠j ordered pairs.
            *a += 2.0 * h / (n * (n - 1.0));
        }
    }
    let values = areas
        .iter()
        .zip(&sum)
        .map(|(&area, &h)| h / sets.len() as f64 / area)
        .collect();
    Ok(PairCorrelation { radii, values })
}

/// Histograms per parallel task at most (fixed: independent of threads).
const MAX_TASKS: usize = 256;

/// Σ over unordered pairs within `reach` of w_ij k_σ(r_b − d_ij), per bin;
/// with `mult`, point i stands for `mult[i]` copies.
#[allow(clippy::too_many_arguments)]
fn pair_histogram(
    points: PointsView<'_>,
    mult: Option<&[u64]>,
    cfg: &PcfConfig,
    radii: &[f64],
    width: f64,
    reach: f64,
    cancel: Cancel<'_>,
) -> Result<Vec<f64>, Error> {
    pair_histogram_by(points, mult, cfg, radii, width, reach, cancel, Path::Tree)
}

/// How [`pair_histogram_by`] finds the pairs in 4–8-D.
#[derive(Clone, Copy, PartialEq)]
enum Path {
    /// The k-d tree, pairs of distinct points binned in batches.
    Tree,
    /// The k-d tree, every pair binned as it is found (the reference of
    /// the batches in the tests).
    #[cfg_attr(not(test), allow(dead_code))]
    TreePerPair,
    /// The O(n²) scan.
    #[cfg_attr(not(test), allow(dead_code))]
    Scan,
}

/// [`pair_histogram`] by the given [`Path`] (in 4–8-D; the scan and the
/// per-pair tree are the references of the tests).
#[allow(clippy::too_many_arguments)]
fn pair_histogram_by(
    points: PointsView<'_>,
    mult: Option<&[u64]>,
    cfg: &PcfConfig,
    radii: &[f64],
    width: f64,
    reach: f64,
    cancel: Cancel<'_>,
    path: Path,
) -> Result<Vec<f64>, Error> {
    let per_pair = path == Path::TreePerPair;
    let (n, dim) = (points.n(), points.dim);
    let bins = radii.len();
    let sigma = cfg.sigma;
    let norm = 1.0 / (sigma * (2.0 * std::f64::consts::PI).sqrt());
    let h = width / sigma;
    let q = (-h * h).exp();
    let m = |i: usize| mult.map_or(1.0, |m| m[i] as f64);
    // The kernel window of one pair at distance d, added exactly.
    let add_kernel = |hist: &mut [f64], d: f64, weight: f64| {
        // Bins whose centre is within 5σ of d.
        let lo = window_lo(d, sigma, cfg.r_min, width);
        let hi = window_hi(d, sigma, cfg.r_min, width, bins);
        if hi < lo as i64 {
            return;
        }
        let t0 = (radii[lo] - d) / sigma;
        let mut e = (-0.5 * t0 * t0).exp();
        let mut ratio = (-(t0 * h + 0.5 * h * h)).exp();
        for v in &mut hist[lo..=hi as usize] {
            *v += weight * e;
            e *= ratio;
            ratio *= q;
        }
    };
    let add_pair = |hist: &mut [f64], p: &[f64], r: &[f64], copies: f64| {
        let mut d2 = 0.0;
        let mut w = 1.0;
        for (&a, &b) in p.iter().zip(r) {
            let dk = delta(a, b, cfg.toroidal);
            d2 += dk * dk;
            if !cfg.toroidal {
                w *= 1.0 - dk;
            }
        }
        if d2 > reach * reach {
            return;
        }
        add_kernel(hist, d2.sqrt(), norm / w * copies);
    };
    // Pairs within a group of c copies: c(c−1)/2 at distance 0.
    let add_self = |hist: &mut [f64], i: usize| {
        let c = m(i);
        if c > 1.0 {
            let p = points.point(i);
            add_pair(hist, p, p, c * (c - 1.0) / 2.0);
        }
    };
    // Fixed task split: at most MAX_TASKS histograms, and at most 2^23
    // histogram entries in flight.
    let tasks = |items: usize| -> usize {
        let cap = ((1usize << 23) / bins).clamp(1, MAX_TASKS);
        items.min(cap).max(1)
    };
    let reduce = |parts: Vec<Vec<f64>>| -> Result<Vec<f64>, Error> {
        cancel.check()?;
        let mut out = vec![0.0; bins];
        for p in parts {
            for (x, y) in out.iter_mut().zip(p) {
                *x += y;
            }
        }
        Ok(out)
    };
    let use_grid = dim <= 3 && {
        let g = (1.0 / reach).floor() as usize;
        g >= 3
    };
    if path != Path::Scan && !use_grid && (4..=KD_MAX_DIM).contains(&dim) && n >= 64 {
        // Range search by the k-d tree: for each block of 8 points in tree
        // order (fixed ranges of blocks per task), the later points within
        // `reach`, in the tree's fixed order, so the sums do not depend on
        // the thread count.
        let tree = KdTree::new_with(points, cancel)?;
        let reach2 = reach * reach;
        let blocks = tree.blocks();
        // Multiplicities in tree order.
        let tree_mult: Option<Vec<f64>> =
            mult.map(|_| (0..n).map(|q| m(tree.index(q) as usize)).collect());
        let fine = FineBins::new(cfg, radii, width);
        // The batches hold every pair of two blocks (16 points) at once:
        // where each point has more than 2^18 neighbours in reach (as many
        // as a ball of radius `reach` holds of uniform points), 64 MiB a
        // thread, pairs are binned as they are found instead (same sums).
        let crowded = {
            let mut ball = if dim % 2 == 0 { 1.0 } else { 2.0 };
            let mut k = if dim % 2 == 0 { 2 } else { 3 };
            while k <= dim {
                ball *= 2.0 * std::f64::consts::PI / k as f64;
                k += 2;
            }
            n as f64 * (ball * reach.powi(dim as i32)).min(1.0) > (1u64 << 18) as f64
        };
        let slots = fine.as_ref().map_or(0, |f| f.count * SLOTS * MOMENTS);
        let t = blocks
            .len()
            .min(((1usize << 21) / (slots + bins)).clamp(1, MAX_TASKS))
            .max(1);
        let per = blocks.len().div_ceil(t);
        let parts: Vec<(Vec<f64>, Vec<f64>)> = (0..t)
            .into_par_iter()
            .map(|b| {
                let mut hist = vec![0.0; bins];
                let mut mom = vec![0.0; slots];
                let add = |hist: &mut Vec<f64>, mom: &mut Vec<f64>, d: f64, w: f64, copies: f64| {
                    match &fine {
                        Some(f) => f.add(mom, d, copies / w, |d, v| add_kernel(hist, d, norm * v)),
                        None => add_kernel(hist, d, norm / w * copies),
                    }
                };
                let mine = &blocks[(b * per).min(blocks.len())..((b + 1) * per).min(blocks.len())];
                if let (Some(f), None, false) = (&fine, &tree_mult, per_pair || crowded) {
                    // Distinct points binned: the pairs of two blocks at a
                    // time found, then binned in batches, block by block in
                    // order: the same sums as pair by pair below.
                    let mut bufs: [PairBuf; 2] = Default::default();
                    let want_w = !cfg.toroidal;
                    for two in mine.chunks(2) {
                        if cancel.is_set() {
                            break;
                        }
                        for o in &mut bufs {
                            o.d2.clear();
                            o.w.clear();
                        }
                        tree.pair_d2_from(two, reach2, cfg.toroidal, want_w, &mut bufs);
                        for o in &bufs[..two.len()] {
                            let w = want_w.then_some(&o.w[..]);
                            f.add_batch(&mut mom, &o.d2, w, &mut |d, v| {
                                add_kernel(&mut hist, d, norm * v)
                            });
                        }
                    }
                    return (hist, mom);
                }
                for blk in mine {
                    if cancel.is_set() {
                        break;
                    }
                    for qa in blk.range() {
                        let c = m(tree.index(qa) as usize);
                        if c > 1.0 {
                            add(&mut hist, &mut mom, 0.0, 1.0, c * (c - 1.0) / 2.0);
                        }
                    }
                    tree.for_each_pair_from(*blk, reach2, cfg.toroidal, &mut |qa, qb, d2| {
                        let mut w = 1.0;
                        if !cfg.toroidal {
                            for (&a, &b) in tree.coords(qa).iter().zip(tree.coords(qb)) {
                                w *= 1.0 - delta(a, b, false);
                            }
                        }
                        let copies = match &tree_mult {
                            Some(t) => t[qa] * t[qb],
                            None => 1.0,
                        };
                        add(&mut hist, &mut mom, d2.sqrt(), w, copies);
                    });
                }
                (hist, mom)
            })
            .collect();
        cancel.check()?;
        let mut hist = vec![0.0; bins];
        let mut mom = vec![0.0; slots];
        for (h, mo) in parts {
            for (x, y) in hist.iter_mut().zip(h) {
                *x += y;
            }
            for (x, y) in mom.iter_mut().zip(mo) {
                *x += y;
            }
        }
        if let Some(f) = &fine {
            f.expand(&mom, radii, norm, &mut hist);
        }
        return Ok(hist);
    }
    if !use_grid {
        let t = tasks(n);
        let per = n.div_ceil(t);
        let parts: Vec<Vec<f64>> = (0..t)
            .into_par_iter()
            .map(|b| {
                let mut hist = vec![0.0; bins];
                for i in b * per..((b + 1) * per).min(n) {
                    if cancel.is_set() {
                        break;
                    }
                    add_self(&mut hist, i);
                    let p = points.point(i);
                    for j in i + 1..n {
                        add_pair(&mut hist, p, points.point(j), m(i) * m(j));
                    }
                }
                hist
            })
            .collect();
        return reduce(parts);
    }
    let g = ((1.0 / reach).floor() as usize)
        .min(((n as f64).powf(1.0 / dim as f64) as usize).max(3))
        .max(3);
    let grid = CellGrid::new(points, g);
    // Half of the 3^d neighbour offsets (lexicographically positive) plus the cell itself.
    let offsets: Vec<[i64; 3]> = {
        let mut v = Vec::new();
        let r = |k: usize| if k < dim { -1..=1 } else { 0..=0 };
        for a in r(0) {
            for b in r(1) {
                for c in r(2) {
                    let o = [a, b, c];
                    if o[..dim].iter().find(|&&x| x != 0).is_some_and(|&x| x > 0) {
                        v.push(o);
                    }
                }
            }
        }
        v
    };
    let cells = g.pow(dim as u32);
    let t = tasks(cells);
    let per = cells.div_ceil(t);
    let parts: Vec<Vec<f64>> = (0..t)
        .into_par_iter()
        .map(|b| {
            let mut hist = vec![0.0; bins];
            for c in b * per..((b + 1) * per).min(cells) {
                let at = grid.coords(c);
                let Some(here) = grid.cell(&at.map(|v| v as i64), false) else {
                    continue;
                };
                for (a, &i) in here.iter().enumerate() {
                    if cancel.is_set() {
                        return hist;
                    }
                    let i = i as usize;
                    add_self(&mut hist, i);
                    let p = points.point(i);
                    for &j in &here[a + 1..] {
                        let j = j as usize;
                        add_pair(&mut hist, p, points.point(j), m(i) * m(j));
                    }
                }
                for o in &offsets {
                    let nb = [
                        at[0] as i64 + o[0],
                        at[1] as i64 + o[1],
                        at[2] as i64 + o[2],
                    ];
                    if let Some(other) = grid.cell(&nb, cfg.toroidal) {
                        for &i in here {
                            if cancel.is_set() {
                                return hist;
                            }
                            let i = i as usize;
                            let p = points.point(i);
                            for &j in other {
                                let j = j as usize;
                                add_pair(&mut hist, p, points.point(j), m(i) * m(j));
                            }
                        }
                    }
                }
            }
            hist
        })
        .collect();
    reduce(parts)
}

/// The first bin whose centre `r_min + (b + ½)·width` is within 5σ of `d`:
/// one formula for the exact path and the fine bins, which must agree.
#[inline]
fn window_lo(d: f64, sigma: f64, r_min: f64, width: f64) -> usize {
    (((d - 5.0 * sigma - r_min) / width - 0.5).ceil().max(0.0)) as usize
}

/// The last such bin, at most `bins − 1` (below the first: none).
#[inline]
fn window_hi(d: f64, sigma: f64, r_min: f64, width: f64, bins: usize) -> i64 {
    ((((d + 5.0 * sigma - r_min) / width - 0.5).floor()) as i64).min(bins as i64 - 1)
}

/// Moments kept per fine bin: `Σ v·t^k` for `k < MOMENTS`.
const MOMENTS: usize = 8;
/// Sub-bins per fine bin: where the first and last bin of the kernel
/// window change inside it (each at most once).
const SLOTS: usize = 4;
/// The largest |t| binned: fine bins of σ/8 at most.
const TAU: f64 = 1.0 / 16.0;

/// Pair distances binned into fine bins of width `h ≤ min(σ/8, Δ/2)` with
/// the moments `M_k = Σ v·t^k` of the offsets `t = (d − c_j)/σ` from the
/// fine-bin centre `c_j` (`|t| ≤ 1/16`), split where the window's first or
/// last bin changes, so each sub-bin's pairs share one window. The kernel
/// sum is rebuilt from the generating function of the Hermite polynomials,
/// `exp(−(x − t)²/2) = exp(−x²/2) Σ_k He_k(x) t^k / k!` with
/// `x = (r_b − c_j)/σ`; by Cramér's bound `|He_k(x)| e^{−x²/4} ≤ 1.0865 √k!`
/// the terms k ≥ 8 left out weigh at most `1.0865 · 16^{−8} / √8! ·
/// (1 + 1e-2) < 1.4e-12` of a pair's kernel peak. So each bin's sum is
/// within `1.4e-12 · norm · Σ v` (over the pairs within 5σ of `r_b`) of
/// the exact one, plus rounding; a pair the bins cannot place (|t| past
/// 1/16 by rounding, or a window that changes twice) is added exactly, and
/// a pair within rounding of a window edge gets the exact path's window.
struct FineBins {
    r0: f64,
    r_min: f64,
    sigma: f64,
    width: f64,
    bins: usize,
    /// Distances nearer a window edge than this are placed as the exact
    /// path places them (far above the rounding of either).
    margin: f64,
    /// The fine bin width (`centre[j] = (r0 + j·h) + h/2`).
    h: f64,
    inv_h: f64,
    inv_sigma: f64,
    count: usize,
    centre: Vec<f64>,
    /// The window's first and last bin at the fine bin's left edge.
    lo0: Vec<usize>,
    hi0: Vec<i64>,
    /// The first bin is `lo0 + 1` for `d > tlo`, the last `hi0 + 1` for `d ≥ thi`.
    tlo: Vec<f64>,
    thi: Vec<f64>,
}

impl FineBins {
    /// The fine bins of `cfg`, or `None` where the window spans few bins
    /// (the exact sum is as cheap) or the tables would be large.
    fn new(cfg: &PcfConfig, radii: &[f64], width: f64) -> Option<FineBins> {
        let (sigma, bins) = (cfg.sigma, radii.len());
        let window = 10.0 * sigma / width;
        let h = (sigma / 8.0).min(width / 2.0);
        let r0 = (cfg.r_min - 5.0 * sigma).max(0.0);
        let reach = cfg.r_max + 5.0 * sigma;
        let count = ((reach - r0) / h).floor() + 2.0;
        if window < 4.0 || count > 65536.0 || count * (window + 1.0) > 1.0e8 {
            return None;
        }
        let count = count as usize;
        let mut f = FineBins {
            r0,
            r_min: cfg.r_min,
            sigma,
            width,
            bins,
            margin: 1e-12 * (cfg.r_min + reach + width),
            h,
            inv_h: 1.0 / h,
            inv_sigma: 1.0 / sigma,
            count,
            centre: Vec::new(),
            lo0: Vec::new(),
            hi0: Vec::new(),
            tlo: Vec::new(),
            thi: Vec::new(),
        };
        let edges: Vec<f64> = (0..count).map(|j| r0 + j as f64 * h).collect();
        f.lo0 = edges.iter().map(|&e| f.lo_of(e)).collect();
        f.hi0 = edges.iter().map(|&e| f.hi_of(e)).collect();
        f.centre = edges.iter().map(|&e| e + 0.5 * h).collect();
        f.tlo = f
            .lo0
            .iter()
            .map(|&l| cfg.r_min + 5.0 * sigma + (l as f64 + 0.5) * width)
            .collect();
        f.thi = f
            .hi0
            .iter()
            .map(|&l| {
                if l >= bins as i64 - 1 {
                    f64::INFINITY
                } else {
                    cfg.r_min - 5.0 * sigma + (l as f64 + 1.5) * width
                }
            })
            .collect();
        Some(f)
    }

    /// The window's first bin for a pair at `d`, as the exact path computes it.
    #[inline]
    fn lo_of(&self, d: f64) -> usize {
        window_lo(d, self.sigma, self.r_min, self.width)
    }

    /// The window's last bin (below 0: none), as the exact path computes it.
    #[inline]
    fn hi_of(&self, d: f64) -> i64 {
        window_hi(d, self.sigma, self.r_min, self.width, self.bins)
    }

    /// Adds a pair at distance `d` of weight `v` to the moments `mom`, or
    /// hands it to `exact` where the bins cannot place it.
    #[inline(always)]
    fn add(&self, mom: &mut [f64], d: f64, v: f64, exact: impl FnOnce(f64, f64)) {
        let x = d - self.r0;
        if x < 0.0 {
            // Below r_min − 5σ: no bin is within reach.
            return;
        }
        let j = ((x * self.inv_h) as usize).min(self.count - 1);
        let t = (d - self.centre[j]) * self.inv_sigma;
        if t.abs() > TAU {
            return exact(d, v);
        }
        let (tl, th) = (self.tlo[j], self.thi[j]);
        let slot = if (d - tl).abs() > self.margin && (d - th).abs() > self.margin {
            usize::from(d > tl) + 2 * usize::from(d >= th)
        } else {
            // Within rounding of a window edge: decide as the exact path does.
            let (lo, hi) = (self.lo_of(d), self.hi_of(d));
            match (lo.checked_sub(self.lo0[j]), hi - self.hi0[j]) {
                (Some(a @ 0..=1), b @ 0..=1) => a + 2 * b as usize,
                _ => return exact(d, v),
            }
        };
        let row = &mut mom[(j * SLOTS + slot) * MOMENTS..(j * SLOTS + slot + 1) * MOMENTS];
        let t2 = t * t;
        let t4 = t2 * t2;
        let pw = [1.0, t, t2, t2 * t, t4, t4 * t, t4 * t2, t4 * t2 * t];
        for (r, p) in row.iter_mut().zip(pw) {
            *r += v * p;
        }
    }

    /// [`FineBins::add`] for the pairs at squared distances `d2` (distance
    /// `√d2`), of weight `1 / w` (`w` given) or 1, in turn: the same
    /// moments added in the same order, so the same sums. Where the CPU
    /// has AVX-512 F, 8 pairs at a time: their bins, offsets and moments
    /// in vectors, then one row of 8 moments added per pair.
    fn add_batch(
        &self,
        mom: &mut [f64],
        d2: &[f64],
        w: Option<&[f64]>,
        exact: &mut impl FnMut(f64, f64),
    ) {
        let mut done = 0;
        // The vector loads read 8 weights at a time: only with one per pair.
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx512f") && w.is_none_or(|w| w.len() >= d2.len()) {
            // SAFETY: AVX-512 F was detected at run time just above, and `w`
            // (if any) holds at least `d2.len()` weights.
            done = unsafe { self.add_batch_avx512(mom, d2, w, exact) };
        }
        for i in done..d2.len() {
            let v = w.map_or(1.0, |w| 1.0 / w[i]);
            self.add(mom, d2[i].sqrt(), v, &mut *exact);
        }
    }

    /// The leading multiple of 8 pairs of [`FineBins::add_batch`]; returns
    /// how many it took.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx2")]
    unsafe fn add_batch_avx512(
        &self,
        mom: &mut [f64],
        d2: &[f64],
        w: Option<&[f64]>,
        exact: &mut impl FnMut(f64, f64),
    ) -> usize {
        use std::arch::x86_64::*;
        let one = _mm512_set1_pd(1.0);
        let r0 = _mm512_set1_pd(self.r0);
        let inv_h = _mm512_set1_pd(self.inv_h);
        let (h, half_h) = (_mm512_set1_pd(self.h), _mm512_set1_pd(0.5 * self.h));
        let inv_sigma = _mm512_set1_pd(self.inv_sigma);
        let top = _mm512_set1_pd((self.count - 1) as f64);
        let tau = _mm512_set1_pd(TAU);
        let margin = _mm512_set1_pd(self.margin);
        let zero = _mm512_setzero_pd();
        let whole = d2.len() / 8 * 8;
        let (mut dl, mut vl) = ([0.0f64; 8], [0.0f64; 8]);
        let mut rows = [0u32; 8];
        for i in (0..whole).step_by(8) {
            let d = _mm512_sqrt_pd(_mm512_loadu_pd(d2[i..].as_ptr()));
            let v = match w {
                Some(w) => _mm512_div_pd(one, _mm512_loadu_pd(w[i..].as_ptr())),
                None => one,
            };
            let x = _mm512_sub_pd(d, r0);
            // Below r0 no bin is in reach (nothing added).
            let inside = _mm512_cmp_pd_mask::<_CMP_GE_OQ>(x, zero);
            // `((x / h) as usize).min(count − 1)`, clamped at 0 for the lanes outside.
            let jf = _mm512_min_pd(_mm512_max_pd(_mm512_mul_pd(x, inv_h), zero), top);
            let j = _mm512_cvttpd_epi32(jf);
            // `centre[j]` as `new` forms it, `(r0 + j·h) + h/2`: no gather.
            let centre = _mm512_add_pd(
                _mm512_add_pd(r0, _mm512_mul_pd(_mm512_cvtepi32_pd(j), h)),
                half_h,
            );
            let tl = _mm512_i32gather_pd::<8>(j, self.tlo.as_ptr());
            let th = _mm512_i32gather_pd::<8>(j, self.thi.as_ptr());
            let t = _mm512_mul_pd(_mm512_sub_pd(d, centre), inv_sigma);
            // Placed here: |t| ≤ τ and away from both window edges; the
            // other lanes go through `add`, in turn.
            let fast = _mm512_mask_cmp_pd_mask::<_CMP_LE_OQ>(inside, _mm512_abs_pd(t), tau)
                & _mm512_cmp_pd_mask::<_CMP_GT_OQ>(_mm512_abs_pd(_mm512_sub_pd(d, tl)), margin)
                & _mm512_cmp_pd_mask::<_CMP_GT_OQ>(_mm512_abs_pd(_mm512_sub_pd(d, th)), margin);
            let up_lo = _mm512_cmp_pd_mask::<_CMP_GT_OQ>(d, tl);
            let up_hi = _mm512_cmp_pd_mask::<_CMP_GE_OQ>(d, th);
            let mut jl = [0i32; 8];
            _mm256_storeu_si256(jl.as_mut_ptr().cast(), j);
            for (p, r) in rows.iter_mut().enumerate() {
                // Row j·SLOTS + slot, slot = [d > tlo] + 2·[d ≥ thi].
                let slot = (up_lo >> p & 1) as u32 + 2 * (up_hi >> p & 1) as u32;
                *r = jl[p] as u32 * SLOTS as u32 + slot;
            }
            // The powers as `add` forms them.
            let t2 = _mm512_mul_pd(t, t);
            let t4 = _mm512_mul_pd(t2, t2);
            let t6 = _mm512_mul_pd(t4, t2);
            let m = [
                v,
                _mm512_mul_pd(v, t),
                _mm512_mul_pd(v, t2),
                _mm512_mul_pd(v, _mm512_mul_pd(t2, t)),
                _mm512_mul_pd(v, t4),
                _mm512_mul_pd(v, _mm512_mul_pd(t4, t)),
                _mm512_mul_pd(v, t6),
                _mm512_mul_pd(v, _mm512_mul_pd(t6, t)),
            ];
            let r = transpose8(m);
            if fast != 0xff {
                _mm512_storeu_pd(dl.as_mut_ptr(), d);
                _mm512_storeu_pd(vl.as_mut_ptr(), v);
            }
            for (p, rp) in r.iter().enumerate() {
                if fast & (1 << p) != 0 {
                    let at = rows[p] as usize * MOMENTS;
                    let dst = mom[at..at + MOMENTS].as_mut_ptr();
                    _mm512_storeu_pd(dst, _mm512_add_pd(_mm512_loadu_pd(dst), *rp));
                } else {
                    self.add(mom, dl[p], vl[p], &mut *exact);
                }
            }
        }
        whole
    }

    /// Adds `norm ·` the kernel sums rebuilt from the moments to `hist`.
    fn expand(&self, mom: &[f64], radii: &[f64], norm: f64, hist: &mut [f64]) {
        let mut inv_fact = [1.0f64; MOMENTS];
        for k in 1..MOMENTS {
            inv_fact[k] = inv_fact[k - 1] / k as f64;
        }
        for j in 0..self.count {
            for slot in 0..SLOTS {
                let row = &mom[(j * SLOTS + slot) * MOMENTS..(j * SLOTS + slot + 1) * MOMENTS];
                if row[0] == 0.0 {
                    continue;
                }
                let lo = self.lo0[j] + (slot & 1);
                let hi = (self.hi0[j] + (slot >> 1) as i64).min(radii.len() as i64 - 1);
                if hi < lo as i64 {
                    continue;
                }
                for b in lo..=hi as usize {
                    let x = (radii[b] - self.centre[j]) * self.inv_sigma;
                    // Σ_k He_k(x) M_k / k! by the recurrence He_{k+1} = x He_k − k He_{k−1}.
                    let (mut h0, mut h1) = (1.0, x);
                    let mut sum = row[0] + row[1] * x;
                    for k in 2..MOMENTS {
                        let h2 = x * h1 - (k - 1) as f64 * h0;
                        sum += row[k] * h2 * inv_fact[k];
                        h0 = h1;
                        h1 = h2;
                    }
                    hist[b] += norm * (-0.5 * x * x).exp() * sum;
                }
            }
        }
    }
}

/// The 8×8 transpose of `m` (`out[p][k] = m[k][p]`).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline]
fn transpose8(m: [std::arch::x86_64::__m512d; 8]) -> [std::arch::x86_64::__m512d; 8] {
    use std::arch::x86_64::*;
    // Pairs of rows interleaved, then 128-bit lanes gathered twice.
    let t: [__m512d; 8] = std::array::from_fn(|i| {
        let (a, b) = (m[i / 2 * 2], m[i / 2 * 2 + 1]);
        if i % 2 == 0 {
            _mm512_unpacklo_pd(a, b)
        } else {
            _mm512_unpackhi_pd(a, b)
        }
    });
    // u[0..4]: rows 0–3 (from t0/t2 and t1/t3); u[4..8]: rows 4–7.
    let u = [
        _mm512_shuffle_f64x2::<0x88>(t[0], t[2]),
        _mm512_shuffle_f64x2::<0xDD>(t[0], t[2]),
        _mm512_shuffle_f64x2::<0x88>(t[1], t[3]),
        _mm512_shuffle_f64x2::<0xDD>(t[1], t[3]),
        _mm512_shuffle_f64x2::<0x88>(t[4], t[6]),
        _mm512_shuffle_f64x2::<0xDD>(t[4], t[6]),
        _mm512_shuffle_f64x2::<0x88>(t[5], t[7]),
        _mm512_shuffle_f64x2::<0xDD>(t[5], t[7]),
    ];
    // u0: columns 0, 4; u1: 2, 6; u2: 1, 5; u3: 3, 7 (likewise u4..u7).
    [
        _mm512_shuffle_f64x2::<0x88>(u[0], u[4]),
        _mm512_shuffle_f64x2::<0x88>(u[2], u[6]),
        _mm512_shuffle_f64x2::<0x88>(u[1], u[5]),
        _mm512_shuffle_f64x2::<0x88>(u[3], u[7]),
        _mm512_shuffle_f64x2::<0xDD>(u[0], u[4]),
        _mm512_shuffle_f64x2::<0xDD>(u[2], u[6]),
        _mm512_shuffle_f64x2::<0xDD>(u[1], u[5]),
        _mm512_shuffle_f64x2::<0xDD>(u[3], u[7]),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::points::Domain;

    fn uniform(n: usize, dim: usize, seed: u64) -> Vec<f64> {
        let mut s = seed;
        (0..n * dim)
            .map(|_| {
                s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
                let mut z = s;
                z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
                z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
                ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
            })
            .collect()
    }

    /// Tree and O(n²) histograms of one set, as the public entry builds them.
    fn both(data: &[f64], dim: usize, cfg: &PcfConfig) -> (Vec<f64>, Vec<f64>) {
        let (t, _, s) = all(data, dim, cfg);
        (t, s)
    }

    /// Batched tree, per-pair tree and O(n²) histograms of one set.
    fn all(data: &[f64], dim: usize, cfg: &PcfConfig) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let s = PointsView {
            data,
            dim,
            domain: Domain::UnitCube,
        };
        let width = (cfg.r_max - cfg.r_min) / cfg.bins as f64;
        let radii: Vec<f64> = (0..cfg.bins)
            .map(|b| cfg.r_min + (b as f64 + 0.5) * width)
            .collect();
        let reach = cfg.r_max + 5.0 * cfg.sigma;
        let run = |path: Path| match distinct_with(s, Cancel::NEVER).unwrap() {
            None => {
                pair_histogram_by(s, None, cfg, &radii, width, reach, Cancel::NEVER, path).unwrap()
            }
            Some(d) => {
                let u = PointsView {
                    data: &d.data,
                    dim,
                    domain: s.domain,
                };
                pair_histogram_by(
                    u,
                    Some(&d.mult),
                    cfg,
                    &radii,
                    width,
                    reach,
                    Cancel::NEVER,
                    path,
                )
                .unwrap()
            }
        };
        (run(Path::Tree), run(Path::TreePerPair), run(Path::Scan))
    }

    /// The batched pairs (AVX-512 where the CPU has it) give the per-pair
    /// path's sums bit for bit: the same pairs, values and order.
    #[test]
    fn batched_tree_is_bit_identical_to_per_pair() {
        for dim in 4..=8 {
            for toroidal in [true, false] {
                let n = 1500 + 7 * dim;
                let data = uniform(n, dim, 31 + dim as u64);
                let spacing = (n as f64).powf(-1.0 / dim as f64);
                for (r_min, r_max, bins, sigma) in [
                    (0.0, 0.45, 40, 0.01),
                    (0.0, (2.5 * spacing).min(0.45), 100, 0.05 * spacing),
                    (0.1, 0.3, 40, 0.003),
                ] {
                    let cfg = PcfConfig {
                        r_min,
                        r_max,
                        bins,
                        sigma,
                        toroidal,
                    };
                    let (batched, per_pair, _) = all(&data, dim, &cfg);
                    assert!(batched.iter().any(|&v| v != 0.0));
                    assert_eq!(
                        batched, per_pair,
                        "dim {dim} toroidal {toroidal} r_max {r_max}"
                    );
                }
            }
        }
    }

    /// The bin centres, bin width, fine bins (which these tests need) and
    /// reach of a torus configuration.
    fn fine_bins(
        r_min: f64,
        r_max: f64,
        bins: usize,
        sigma: f64,
    ) -> (Vec<f64>, f64, FineBins, f64) {
        let cfg = PcfConfig {
            r_min,
            r_max,
            bins,
            sigma,
            toroidal: true,
        };
        let width = (r_max - r_min) / bins as f64;
        let radii: Vec<f64> = (0..bins)
            .map(|b| r_min + (b as f64 + 0.5) * width)
            .collect();
        let f = FineBins::new(&cfg, &radii, width).expect("binned");
        (radii, width, f, r_max + 5.0 * sigma)
    }

    /// [`FineBins::add_batch`] against [`FineBins::add`] pair by pair, bit
    /// for bit, on distances that hit the window edges, the fine-bin edges,
    /// 0 and below r0, with and without weights, and batch lengths that
    /// leave a remainder.
    #[test]
    fn add_batch_matches_add() {
        let mut u = uniform(200_000, 1, 9).into_iter();
        for (r_min, r_max, bins, sigma) in [
            (0.0, 0.4, 100, 0.008),
            (0.1, 0.3, 40, 0.003),
            (0.02, 0.2, 300, 0.0007),
        ] {
            let (radii, _, f, reach) = fine_bins(r_min, r_max, bins, sigma);
            let n = 8 * 2000 + 5;
            let d: Vec<f64> = (0..n)
                .map(|k| {
                    let b = k / 10 % bins;
                    let tiny = (u.next().unwrap() - 0.5) * 1e-13;
                    match k % 10 {
                        0 => radii[b] + 5.0 * sigma + tiny,
                        1 => radii[b] - 5.0 * sigma + tiny,
                        2 => f.tlo[k / 10 % f.count] + tiny,
                        3 => f.thi[k / 10 % f.count].min(reach) + tiny,
                        4 => 0.0,
                        5 => f.centre[k / 10 % f.count] + 0.5 / f.inv_h + tiny,
                        _ => u.next().unwrap() * reach,
                    }
                    .clamp(0.0, reach)
                })
                .collect();
            let d2: Vec<f64> = d.iter().map(|&d| d * d).collect();
            let w: Vec<f64> = (0..n).map(|_| 0.2 + 0.8 * u.next().unwrap()).collect();
            for weighted in [false, true] {
                let w = weighted.then_some(&w[..]);
                let kernel = |hist: &mut Vec<f64>, d: f64, v: f64| {
                    for (b, &r) in radii.iter().enumerate() {
                        hist[b] += v * (-(r - d).powi(2)).exp();
                    }
                };
                let (mut mom_a, mut hist_a) =
                    (vec![0.0; f.count * SLOTS * MOMENTS], vec![0.0; bins]);
                let (mut mom_b, mut hist_b) = (mom_a.clone(), hist_a.clone());
                f.add_batch(&mut mom_a, &d2, w, &mut |d, v| kernel(&mut hist_a, d, v));
                for (i, &x) in d2.iter().enumerate() {
                    let v = w.map_or(1.0, |w| 1.0 / w[i]);
                    f.add(&mut mom_b, x.sqrt(), v, |d, v| kernel(&mut hist_b, d, v));
                }
                assert!(mom_a.iter().any(|&v| v != 0.0));
                assert_eq!(mom_a, mom_b, "sigma {sigma} weighted {weighted}");
                assert_eq!(hist_a, hist_b, "sigma {sigma} weighted {weighted}");
            }
        }
    }

    #[test]
    fn tree_matches_scan_in_4_to_8_dims() {
        for dim in 4..=8 {
            for toroidal in [true, false] {
                for dup in [false, true] {
                    let n = 500;
                    let mut data = uniform(n, dim, 7 + dim as u64);
                    if dup {
                        // Every 5th point repeats an earlier one, some thrice.
                        for i in (5..n).step_by(5) {
                            let src = (i * 7 + 3) % i;
                            let p: Vec<f64> = data[src * dim..(src + 1) * dim].to_vec();
                            data[i * dim..(i + 1) * dim].copy_from_slice(&p);
                        }
                    }
                    // Reach 0.5 (the torus limit) and a short one; windows
                    // of 9 to 60 bins (binned), one of 2 (exact), r_min > 0.
                    for (r_min, r_max, sigma) in [
                        (0.0, 0.45, 0.01),
                        (0.0, 0.2, 0.01),
                        (0.1, 0.3, 0.003),
                        (0.05, 0.35, 0.03),
                        (0.0, 0.3, 0.0015),
                    ] {
                        let cfg = PcfConfig {
                            r_min,
                            r_max,
                            bins: 40,
                            sigma,
                            toroidal,
                        };
                        let width = (r_max - r_min) / 40.0;
                        let radii: Vec<f64> =
                            (0..40).map(|b| r_min + (b as f64 + 0.5) * width).collect();
                        let binned = FineBins::new(&cfg, &radii, width).is_some();
                        assert_eq!(binned, sigma > 0.002, "r_max {r_max} sigma {sigma}");
                        let (t, s) = both(&data, dim, &cfg);
                        let scale = s.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
                        assert!(scale > 0.0, "dim {dim}: empty histogram");
                        // The binned sums: within 1.4e-12 of each pair's
                        // kernel peak (module docs), well inside 1e-10 of the
                        // largest bin; the exact path to rounding.
                        let tol = if binned { 1e-10 } else { 1e-12 };
                        for (b, (x, y)) in t.iter().zip(&s).enumerate() {
                            assert!(
                                (x - y).abs() <= tol * scale.max(y.abs()),
                                "dim {dim} toroidal {toroidal} dup {dup} r {r_min}..{r_max} sigma {sigma} bin {b}: {x} vs {y}"
                            );
                        }
                    }
                }
            }
        }
    }

    /// The fine-bin moments against the exact kernel sum, pair by pair, to
    /// the stated bound: `1.4e-12 · norm · Σ v` over the pairs within 5σ of
    /// each bin centre (plus rounding), for many random distances including
    /// ones on the window edges and at 0.
    #[test]
    fn fine_bins_meet_the_stated_accuracy() {
        let mut u = uniform(100_000, 1, 5).into_iter();
        for (r_min, r_max, bins, sigma) in [
            (0.0, 0.4, 100, 0.008),
            (0.1, 0.3, 40, 0.003),
            (0.0, 0.25, 7, 0.02),
            (0.02, 0.2, 300, 0.0007),
        ] {
            let (radii, width, f, reach) = fine_bins(r_min, r_max, bins, sigma);
            let mut mom = vec![0.0; f.count * SLOTS * MOMENTS];
            let mut exact = vec![0.0; bins];
            let mut got = vec![0.0; bins];
            let mut within = vec![0.0; bins];
            for k in 0..10_000 {
                let d = match k % 10 {
                    // Window edges and the bin centres.
                    0 => radii[k / 10 % bins] + 5.0 * sigma,
                    1 => radii[k / 10 % bins] - 5.0 * sigma,
                    2 => radii[k / 10 % bins],
                    3 => 0.0,
                    _ => u.next().unwrap() * reach,
                };
                if !(0.0..=reach).contains(&d) {
                    continue;
                }
                let v = 0.5 + u.next().unwrap();
                let lo = (((d - 5.0 * sigma - r_min) / width - 0.5).ceil().max(0.0)) as usize;
                let hi = ((((d + 5.0 * sigma - r_min) / width - 0.5).floor()) as i64)
                    .min(bins as i64 - 1);
                for b in (lo as i64..=hi).map(|b| b as usize) {
                    let t = (radii[b] - d) / sigma;
                    exact[b] += v * (-0.5 * t * t).exp();
                    within[b] += v;
                }
                f.add(&mut mom, d, v, |d, v| {
                    for b in (lo as i64..=hi).map(|b| b as usize) {
                        let t = (radii[b] - d) / sigma;
                        got[b] += v * (-0.5 * t * t).exp();
                    }
                });
            }
            f.expand(&mom, &radii, 1.0, &mut got);
            for b in 0..bins {
                let bound = 1.4e-12 * within[b] + 1e-15 * exact[b];
                assert!(
                    (got[b] - exact[b]).abs() <= bound,
                    "bins {bins} sigma {sigma} bin {b}: {} vs {} (bound {bound})",
                    got[b],
                    exact[b]
                );
            }
        }
    }

    #[test]
    fn tree_path_is_repeatable_across_thread_counts() {
        let dim = 6;
        let data = uniform(3000, dim, 11);
        let s = PointsView {
            data: &data,
            dim,
            domain: Domain::UnitCube,
        };
        // The default radii reach past 1/2 at this n: the cube (edge-corrected).
        let cfg = PcfConfig {
            toroidal: false,
            ..PcfConfig::for_points(3000, dim)
        };
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
            .install(|| pair_correlation(&[s], &cfg).unwrap());
        let three = rayon::ThreadPoolBuilder::new()
            .num_threads(3)
            .build()
            .unwrap()
            .install(|| pair_correlation(&[s], &cfg).unwrap());
        assert_eq!(one.values, three.values);
        assert_eq!(one.values, pair_correlation(&[s], &cfg).unwrap().values);
    }
}
