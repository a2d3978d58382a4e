//! L2-type discrepancies through their reproducing kernels.
//!
//! Every discrepancy here is the worst-case integration error in a
//! reproducing-kernel Hilbert space with a product kernel
//! `K(x, y) = Π_k (α + γ_k κ(x_k, y_k))` (Hickernell 1998, "A generalized
//! discrepancy and quadrature error bound", Math. Comp. 67, eqs. 3.4–3.6):
//!
//! `D² = ∫∫K − (2/n) Σ_i ∫K(x_i, y) dy + (1/n²) Σ_i Σ_j K(x_i, x_j)`.
//!
//! | kind | κ(x, y) | α | source |
//! |---|---|---|---|
//! | `l2_star` | 1 − max(x, y) | 0 | Warnock 1972 |
//! | `generalized` | 1 − max(x, y) | 1 | Hickernell 1998 (modified L2-star, all projections) |
//! | `centered` | ½\|x−½\| + ½\|y−½\| − ½\|x−y\| | 1 | Hickernell 1998 eq. 3.9 |
//! | `wrap_around` | ½ − \|x−y\| + (x−y)² | 1 | Hickernell 1998 eq. 3.10 |
//! | `mixture` | 7/8 − ¼\|x−½\| − ¼\|y−½\| − ¾\|x−y\| + ½(x−y)² | 1 | Zhou, Fang, Ning 2013 eq. 13 |
//! | `symmetric` | 1 − 2\|x−y\| | 1 | Hickernell 1998 eq. 3.11 |
//! | `unanchored` | min(x, y) − xy | 0 | Morokoff, Caflisch 1994 (extreme L2) |
//! | `diaphony` | 2π² B₂(\|x−y\|) | 1 | Zinterhof 1976, normalised by (1+π²/3)^d − 1 |
//!
//! With α = 1, `D²` is the sum over all non-empty coordinate sets u of
//! `γ_u D_u²`, the weighted discrepancies of the projections with product
//! weights `γ_u = Π_{k∈u} γ_k` (Sloan, Woźniakowski 1998). The two α = 0
//! kinds measure the full-dimensional box only; with weights they switch to
//! the all-projections form (for `l2_star` that is `generalized`).
//!
//! Three algorithms compute the double sum: a direct parallel O(n²·d) sum for
//! any d, in 2D an exact O(n log n) one (see the `fast2d` module), and in
//! any d the divide and conquer over dominance, O(r^d·n·log^(d−1) n) for r
//! separable terms per axis (see the `dac` module). All
//! accumulate in double-double, so the result keeps its digits when
//! `D² ≈ 10⁻¹⁰` while the sums are O(1) (PITFALLS: catastrophic cancellation).

use super::{dac, fast2d};
use crate::cancel::Cancel;
use crate::error::Error;
use crate::metrics::accurate::{two_sum, Dd};
use crate::points::PointsView;
use rayon::prelude::*;

/// The kinds of L2 discrepancy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum L2Kind {
    /// Warnock's L2-star discrepancy (anchored boxes [0, y)).
    L2Star,
    /// Hickernell's generalised (modified) L2-star: all projections.
    Generalized,
    /// Centred L2 discrepancy (boxes anchored at the nearest corner).
    Centered,
    /// Wrap-around L2 discrepancy (boxes on the torus).
    WrapAround,
    /// Mixture discrepancy of Zhou, Fang and Ning.
    Mixture,
    /// Symmetric L2 discrepancy.
    Symmetric,
    /// Unanchored (extreme) L2 discrepancy: all boxes [a, b).
    Unanchored,
    /// Zinterhof's diaphony (normalised to [0, 1]).
    Diaphony,
}

impl L2Kind {
    /// Every kind, in documentation order.
    pub const ALL: [L2Kind; 8] = [
        L2Kind::L2Star,
        L2Kind::Generalized,
        L2Kind::Centered,
        L2Kind::WrapAround,
        L2Kind::Mixture,
        L2Kind::Symmetric,
        L2Kind::Unanchored,
        L2Kind::Diaphony,
    ];

    /// The snake_case name used in Python and the CLI.
    pub fn name(self) -> &'static str {
        match self {
            L2Kind::L2Star => "l2_star",
            L2Kind::Generalized => "generalized",
            L2Kind::Centered => "centered",
            L2Kind::WrapAround => "wrap_around",
            L2Kind::Mixture => "mixture",
            L2Kind::Symmetric => "symmetric",
            L2Kind::Unanchored => "unanchored",
            L2Kind::Diaphony => "diaphony",
        }
    }

    /// Parses a name from [`L2Kind::name`].
    ///
    /// # Errors
    /// [`Error::Parameter`] listing the names.
    pub fn parse(name: &str) -> Result<L2Kind, Error> {
        L2Kind::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| {
                let names: Vec<_> = L2Kind::ALL.iter().map(|k| k.name()).collect();
                Error::param(
                    "kind",
                    format!("{name:?} is not one of {}", names.join(", ")),
                )
            })
    }

    fn alpha(self, weighted: bool) -> f64 {
        match self {
            L2Kind::L2Star | L2Kind::Unanchored if !weighted => 0.0,
            _ => 1.0,
        }
    }
}

/// How to evaluate the double sum.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// The O(n log n) algorithm in 2D; the divide and conquer where it pays
    /// (the rank-one kernels in 3D–6D from n = 1,024–2,048, the rank-two
    /// ones in 3D from 16,384; see [`dac_crossover`]); the direct sum otherwise.
    #[default]
    Auto,
    /// The direct parallel O(n²·d) sum.
    Direct,
    /// The O(n log n) algorithm (2D only).
    Fast2d,
    /// The divide and conquer over dominance, O(r^d n log^d n) (any dim ≥ 2).
    DivideConquer,
}

/// A discrepancy value: the discrepancy and its square.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct L2Discrepancy {
    /// The discrepancy itself (root taken; 0 when rounding makes the square negative).
    pub value: f64,
    /// The squared discrepancy as computed (may be −1e-17-ish by rounding).
    pub squared: f64,
}

/// The one-dimensional kernel pieces of a kind.
///
/// `κ(x, y) = e + f(x) + f(y) + s·x·y + c·min(x, y)` (used by the 2D
/// algorithm), `G(x) = ∫κ(x, y) dy = g0 + r(x)` with `g0` a rational
/// constant kept in double-double, and `A = ∫∫κ = a_num / a_den`.
#[derive(Clone, Copy)]
pub(crate) struct Pieces {
    pub e: f64,
    pub f: fn(f64) -> f64,
    pub s: f64,
    pub c: f64,
    g0: (f64, f64),
    r: fn(f64) -> f64,
    a: (f64, f64),
}

const PI2: f64 = std::f64::consts::PI * std::f64::consts::PI;

pub(crate) fn pieces(kind: L2Kind) -> Pieces {
    match kind {
        L2Kind::L2Star | L2Kind::Generalized => Pieces {
            e: 1.0,
            f: |x| -x,
            s: 0.0,
            c: 1.0,
            g0: (1.0, 2.0),
            r: |x| -0.5 * x * x,
            a: (1.0, 3.0),
        },
        L2Kind::Centered => Pieces {
            e: 0.0,
            f: |x| 0.5 * (x - 0.5).abs() - 0.5 * x,
            s: 0.0,
            c: 1.0,
            g0: (0.0, 1.0),
            r: |x| 0.5 * (x - 0.5).abs() - 0.5 * (x - 0.5) * (x - 0.5),
            a: (1.0, 12.0),
        },
        L2Kind::WrapAround => Pieces {
            e: 0.5,
            f: |x| x * x - x,
            s: -2.0,
            c: 2.0,
            g0: (1.0, 3.0),
            r: |_| 0.0,
            a: (1.0, 3.0),
        },
        L2Kind::Mixture => Pieces {
            e: 0.875,
            f: |x| -0.25 * (x - 0.5).abs() - 0.75 * x + 0.5 * x * x,
            s: -1.0,
            c: 1.5,
            g0: (2.0, 3.0),
            r: |x| -0.25 * (x - 0.5).abs() - 0.25 * (x - 0.5) * (x - 0.5),
            a: (7.0, 12.0),
        },
        L2Kind::Symmetric => Pieces {
            e: 1.0,
            f: |x| -2.0 * x,
            s: 0.0,
            c: 4.0,
            g0: (0.0, 1.0),
            r: |x| 2.0 * x - 2.0 * x * x,
            a: (1.0, 3.0),
        },
        L2Kind::Unanchored => Pieces {
            e: 0.0,
            f: |_| 0.0,
            s: -1.0,
            c: 1.0,
            g0: (0.0, 1.0),
            r: |x| 0.5 * x * (1.0 - x),
            a: (1.0, 12.0),
        },
        L2Kind::Diaphony => Pieces {
            e: PI2 / 3.0,
            f: |x| 2.0 * PI2 * (x * x - x),
            s: -4.0 * PI2,
            c: 4.0 * PI2,
            g0: (0.0, 1.0),
            r: |_| 0.0,
            a: (0.0, 1.0),
        },
    }
}

/// Calls `$body` with `$k` bound to the per-pair kernel `κ` of `$kind`,
/// written directly (tighter than the pieces) and monomorphised per kind.
macro_rules! with_kappa {
    ($kind:expr, |$k:ident| $body:expr) => {
        match $kind {
            L2Kind::L2Star | L2Kind::Generalized => {
                let $k = |x: f64, y: f64| 1.0 - if x > y { x } else { y };
                $body
            }
            L2Kind::Centered => {
                let $k = |x: f64, y: f64| 0.5 * ((x - 0.5).abs() + (y - 0.5).abs() - (x - y).abs());
                $body
            }
            L2Kind::WrapAround => {
                let $k = |x: f64, y: f64| {
                    let t = (x - y).abs();
                    0.5 - t * (1.0 - t)
                };
                $body
            }
            L2Kind::Mixture => {
                let $k = |x: f64, y: f64| {
                    let t = (x - y).abs();
                    0.875 - 0.25 * (x - 0.5).abs() - 0.25 * (y - 0.5).abs() - 0.75 * t + 0.5 * t * t
                };
                $body
            }
            L2Kind::Symmetric => {
                let $k = |x: f64, y: f64| 1.0 - 2.0 * (x - y).abs();
                $body
            }
            L2Kind::Unanchored => {
                let $k = |x: f64, y: f64| (if x < y { x } else { y }) - x * y;
                $body
            }
            L2Kind::Diaphony => {
                let $k = |x: f64, y: f64| {
                    let t = (x - y).abs();
                    2.0 * PI2 * (t * t - t + 1.0 / 6.0)
                };
                $body
            }
        }
    };
}

/// The largest `log10 Π_k max(1, γ_k)` the weights may reach.
pub const MAX_WEIGHT_PRODUCT_LOG10: f64 = 100.0;

/// Per-axis kernel scale: `h_k = alpha + gamma_k κ`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Axis {
    pub alpha: f64,
    pub gamma: f64,
}

fn axes(kind: L2Kind, dim: usize, weights: Option<&[f64]>) -> Result<Vec<Axis>, Error> {
    let alpha = kind.alpha(weights.is_some());
    match weights {
        None => Ok(vec![Axis { alpha, gamma: 1.0 }; dim]),
        Some(w) => {
            if w.len() != dim {
                return Err(Error::param(
                    "weights",
                    format!(
                        "got {} weights for {dim} coordinates; give one per coordinate",
                        w.len()
                    ),
                ));
            }
            if let Some(g) = w.iter().find(|g| !(g.is_finite() && **g >= 0.0)) {
                return Err(Error::param(
                    "weights",
                    format!("{g} is not a finite weight >= 0"),
                ));
            }
            // Π max(1, γ_k) bounds the size of every product kernel term;
            // past 1e100 the squared discrepancy and its sums overflow.
            let log10: f64 = w.iter().map(|g| g.max(1.0).log10()).sum();
            if log10 > MAX_WEIGHT_PRODUCT_LOG10 {
                return Err(Error::param(
                    "weights",
                    format!(
                        "the product of the weights above 1 is about 1e{log10:.0}, over the 1e{MAX_WEIGHT_PRODUCT_LOG10:.0} limit where the squared discrepancy overflows; rescale the weights"
                    ),
                ));
            }
            Ok(w.iter().map(|&gamma| Axis { alpha, gamma }).collect())
        }
    }
}

/// The largest `n · n · dim` the direct sum accepts (about a minute on 2 cores).
pub const DIRECT_MAX_WORK: f64 = 2e12;

/// A discrepancy of `kind` for `points` in the unit cube.
///
/// Cost: O(n log n) in 2D, O(r^d·n log^(d−1) n) by the divide and conquer
/// past [`dac_crossover`] (the L2-star family in 3D–6D), O(n²·d/2)
/// otherwise (parallel). `weights` are the
/// product weights γ_k (one per coordinate, ≥ 0).
///
/// # Errors
/// Bad points (empty, NaN, outside [0, 1]^d), bad weights, `Fast2d` off 2D,
/// or a direct sum larger than [`DIRECT_MAX_WORK`].
pub fn l2_discrepancy(
    points: PointsView<'_>,
    kind: L2Kind,
    weights: Option<&[f64]>,
    method: Method,
) -> Result<L2Discrepancy, Error> {
    l2_discrepancy_with(points, kind, weights, method, Cancel::NEVER)
}

/// [`l2_discrepancy`] that stops early when `cancel` is set.
///
/// # Errors
/// As [`l2_discrepancy`], and [`Error::Cancelled`].
pub fn l2_discrepancy_with(
    points: PointsView<'_>,
    kind: L2Kind,
    weights: Option<&[f64]>,
    method: Method,
    cancel: Cancel<'_>,
) -> Result<L2Discrepancy, Error> {
    let metric = kind.name();
    points.check_unit_cube(metric)?;
    let (n, dim) = (points.n(), points.dim);
    let ax = axes(kind, dim, weights)?;
    let p = pieces(kind);
    let use_dac = match method {
        Method::DivideConquer => true,
        Method::Auto => dim > 2 && dac_pays(kind, weights.is_some(), n, dim),
        _ => false,
    };
    let use_fast = match method {
        Method::Auto => dim == 2,
        Method::DivideConquer => false,
        Method::Fast2d if dim != 2 => {
            return Err(Error::param(
                "method",
                format!("fast2d needs dim 2, got {dim}"),
            ))
        }
        Method::Fast2d => true,
        Method::Direct => false,
    };
    if !use_fast && !use_dac && (n as f64) * (n as f64) * dim as f64 > DIRECT_MAX_WORK {
        return Err(Error::param(
            "points",
            format!(
                "{n} points in {dim}D need n²·d = {:.1e} kernel terms, over the {DIRECT_MAX_WORK:.0e} limit of the direct sum",
                (n as f64) * (n as f64) * dim as f64
            ),
        ));
    }
    let double = if use_dac {
        dac_double_sum(points, kind, &ax, cancel)
    } else if use_fast {
        match kind {
            // 1 − max(x, y) = min(1 − x, 1 − y): only the dominance sum is left.
            L2Kind::L2Star | L2Kind::Generalized => {
                let reflected = Pieces {
                    e: 0.0,
                    f: |_| 0.0,
                    s: 0.0,
                    c: 1.0,
                    ..pieces(kind)
                };
                fast2d::double_sum(points, &reflected, [ax[0], ax[1]], true)
            }
            _ => fast2d::double_sum(points, &p, [ax[0], ax[1]], false),
        }
    } else {
        direct_double_sum(points, kind, &ax, cancel)
    };
    cancel.check()?;
    // A = Π (α + γ A_κ), B = Σ_i Π (α + γ G(x_ik)), all in double-double.
    let a_k = Dd::ratio(p.a.0, p.a.1);
    let g0 = Dd::ratio(p.g0.0, p.g0.1);
    let mut a = Dd::from(1.0);
    for x in &ax {
        a = a * (Dd::from(x.alpha) + a_k.mul_f64(x.gamma));
    }
    // g_k(x) = C_k + γ_k r(x); when every C_k is an exact double the
    // per-point products are single roundings (unbiased) and the sum is compensated.
    let consts: Vec<Dd> = ax
        .iter()
        .map(|x| g0.mul_f64(x.gamma) + Dd::from(x.alpha))
        .collect();
    let exact_consts = consts.iter().all(|c| c.lo == 0.0);
    let b: Dd = points
        .data
        .par_chunks(dim * 1024)
        .map(|chunk| {
            let mut s = Dd::ZERO;
            if exact_consts {
                // Every term compensated: B/n carries the O(1) magnitude of D²'s cancellation.
                for pt in chunk.chunks_exact(dim) {
                    let mut prod = 1.0;
                    for (k, &x) in pt.iter().enumerate() {
                        prod *= consts[k].hi + ax[k].gamma * (p.r)(x);
                    }
                    s.add_f64(prod);
                }
            } else {
                for pt in chunk.chunks_exact(dim) {
                    let mut prod = Dd::from(1.0);
                    for (k, &x) in pt.iter().enumerate() {
                        prod = prod * (consts[k] + Dd::from(ax[k].gamma * (p.r)(x)));
                    }
                    s += prod;
                }
            }
            s
        })
        .sum();
    let nf = n as f64;
    let sq =
        a - b.mul_f64(2.0 / nf) + Dd::from(double.hi / (nf * nf)) + Dd::from(double.lo / (nf * nf));
    let mut squared = sq.value();
    if kind == L2Kind::Diaphony {
        let mut norm = Dd::from(1.0);
        for x in &ax {
            norm = norm * (Dd::from(1.0) + Dd::from(PI2 / 3.0).mul_f64(x.gamma));
        }
        let norm = (norm - Dd::from(1.0)).value();
        squared = if norm > 0.0 { squared / norm } else { 0.0 };
    }
    if !squared.is_finite() {
        return Err(Error::param(
            if weights.is_some() { "weights" } else { "points" },
            format!("the squared {metric} discrepancy is {squared} in dim {dim} (overflow); use smaller weights or fewer coordinates"),
        ));
    }
    Ok(L2Discrepancy {
        value: squared.max(0.0).sqrt(),
        squared,
    })
}

/// `Σ_i Σ_j Π_k (α + γ_k κ(x_ik, x_jk))` by the direct O(n²·d) sum:
/// rows in parallel, the pairs j > i of a row in blocks of 64 (plain sums
/// of same-sign terms), blocks and rows in double-double.
fn direct_double_sum(points: PointsView<'_>, kind: L2Kind, ax: &[Axis], cancel: Cancel<'_>) -> Dd {
    let mut cols: Vec<Vec<f64>> = (0..points.dim).map(|k| points.column(k)).collect();
    let plain = ax.iter().all(|a| a.gamma == 1.0);
    if matches!(kind, L2Kind::L2Star | L2Kind::Generalized) {
        // 1 − max(x, y) = min(1 − x, 1 − y): one operation per term.
        for c in &mut cols {
            c.iter_mut().for_each(|v| *v = 1.0 - *v);
        }
        let kap = |x: f64, y: f64| if x < y { x } else { y };
        return if plain {
            direct_with::<_, true>(&cols, kap, ax, cancel)
        } else {
            direct_with::<_, false>(&cols, kap, ax, cancel)
        };
    }
    with_kappa!(kind, |kap| if plain {
        direct_with::<_, true>(&cols, kap, ax, cancel)
    } else {
        direct_with::<_, false>(&cols, kap, ax, cancel)
    })
}

fn direct_with<K: Fn(f64, f64) -> f64 + Copy + Send + Sync, const PLAIN: bool>(
    cols: &[Vec<f64>],
    kap: K,
    ax: &[Axis],
    cancel: Cancel<'_>,
) -> Dd {
    let n = cols[0].len();
    #[cfg(target_arch = "x86_64")]
    let wide = is_x86_feature_detected!("avx2");
    let rows: Dd = (0..n.div_ceil(TILE))
        .into_par_iter()
        .with_min_len(4)
        .map(|t| {
            if cancel.is_set() {
                return Dd::ZERO;
            }
            #[cfg(target_arch = "x86_64")]
            if wide {
                // SAFETY: AVX2 was detected at run time just above.
                return unsafe { rows_tile_avx2::<K, PLAIN>(t * TILE, cols, kap, ax) };
            }
            rows_tile::<K, PLAIN>(t * TILE, cols, kap, ax)
        })
        .sum();
    let (hi, lo) = two_sum(rows.hi, rows.lo);
    Dd { hi, lo }
}

/// [`rows_tile`] compiled for AVX2 (same operations, same rounding: no FMA contraction).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn rows_tile_avx2<K: Fn(f64, f64) -> f64 + Copy, const PLAIN: bool>(
    i: usize,
    cols: &[Vec<f64>],
    kap: K,
    ax: &[Axis],
) -> Dd {
    rows_tile::<K, PLAIN>(i, cols, kap, ax)
}

/// Rows `i0..i0+R` of the double sum: `Σ_i [K(x_i, x_i) + 2 Σ_{j>i} K(x_i, x_j)]`
/// (`PLAIN`: every γ is 1, so the factor is `α + κ`). Products of blocks
/// of 64 terms build up coordinate by coordinate in buffers (vectorised),
/// one buffer per row of the tile so each loaded `x_j` serves `R` rows;
/// every term is added with TwoSum (four lanes), so no digit of the O(1)
/// sums is lost to rounding.
#[inline(always)]
fn rows_tile<K: Fn(f64, f64) -> f64 + Copy, const PLAIN: bool>(
    i0: usize,
    cols: &[Vec<f64>],
    kap: K,
    ax: &[Axis],
) -> Dd {
    const B: usize = 64;
    let n = cols[0].len();
    let rows = TILE.min(n - i0);
    let factor = |k: usize, xi: f64, y: f64| -> f64 {
        let a = ax[k];
        if PLAIN {
            a.alpha + kap(xi, y)
        } else {
            a.alpha + a.gamma * kap(xi, y)
        }
    };
    let mut acc = Dd::ZERO;
    let mut near = 0.0; // pairs inside the tile (counted twice) and the diagonal
    for r in 0..rows {
        let i = i0 + r;
        for j in i..i0 + rows {
            let mut q = 1.0;
            for (k, col) in cols.iter().enumerate() {
                q *= factor(k, col[i], col[j]);
            }
            near += if j == i { q } else { 2.0 * q };
        }
    }
    acc.add_f64(near);
    let mut buf = [[0.0f64; B]; TILE];
    let mut j0 = i0 + rows;
    while j0 < n {
        let len = B.min(n - j0);
        for b in buf.iter_mut().take(rows) {
            b[..len].fill(1.0);
        }
        for (k, col) in cols.iter().enumerate() {
            let ys = &col[j0..j0 + len];
            for (r, b) in buf.iter_mut().take(rows).enumerate() {
                let xi = col[i0 + r];
                for (v, &y) in b[..len].iter_mut().zip(ys) {
                    *v *= factor(k, xi, y);
                }
            }
        }
        // Sixteen-lane compensated sums (TwoSum per term, vectorised; the
        // lanes hide the add latency of the dependent TwoSum chain).
        let (mut s, mut e) = ([0.0f64; 16], [0.0f64; 16]);
        for b in buf.iter().take(rows) {
            for c in b[..len].chunks(16) {
                for ((t, err), &v) in s.iter_mut().zip(e.iter_mut()).zip(c) {
                    let (sum, r) = two_sum(*t, v);
                    *t = sum;
                    *err += r;
                }
            }
        }
        for (t, err) in s.iter().zip(&e) {
            acc.add_f64(2.0 * t);
            acc.add_f64(2.0 * err);
        }
        j0 += len;
    }
    acc
}

/// The separable terms `α + γκ(x_a, x_b) = Σ_p φ_p(a) ψ_p(b)` of one axis
/// for `a` the lower point (in `cols`, reflected for the L2-star family).
fn axis_terms(kind: L2Kind, col: &[f64], a: Axis) -> Vec<dac::Term> {
    let map = |f: &dyn Fn(f64) -> f64| -> Vec<f64> { col.iter().map(|&v| f(v)).collect() };
    let ones = || vec![1.0; col.len()];
    let g = a.gamma;
    match kind {
        // α + γ min(u_a, u_b) = α + γ u_a.
        L2Kind::L2Star | L2Kind::Generalized => vec![dac::Term {
            phi: map(&|u| a.alpha + g * u),
            psi: ones(),
        }],
        // α + γ x_a (1 − x_b).
        L2Kind::Unanchored => {
            let mut t = vec![dac::Term {
                phi: map(&|x| g * x),
                psi: map(&|x| 1.0 - x),
            }];
            if a.alpha != 0.0 {
                t.push(dac::Term {
                    phi: vec![a.alpha; col.len()],
                    psi: ones(),
                });
            }
            t
        }
        _ => {
            // e + f(x_a) + f(x_b) + s x_a x_b + c x_a.
            let p = pieces(kind);
            let c0 = a.alpha + g * p.e;
            let mut t = vec![
                dac::Term {
                    phi: map(&|x| c0 + g * (p.f)(x) + g * p.c * x),
                    psi: ones(),
                },
                dac::Term {
                    phi: ones(),
                    psi: map(&|x| g * (p.f)(x)),
                },
            ];
            if p.s != 0.0 {
                t.push(dac::Term {
                    phi: map(&|x| g * p.s * x),
                    psi: col.to_vec(),
                });
            }
            t
        }
    }
}

/// Separable terms per axis of `kind` (the rank r of the divide and conquer).
fn kind_rank(kind: L2Kind, weighted: bool) -> usize {
    match kind {
        L2Kind::L2Star | L2Kind::Generalized => 1,
        L2Kind::Unanchored => 1 + weighted as usize,
        L2Kind::Centered | L2Kind::Symmetric => 2,
        _ => 3,
    }
}

/// Whether the divide and conquer beats the direct sum (see [`dac_crossover`]).
fn dac_pays(kind: L2Kind, weighted: bool, n: usize, dim: usize) -> bool {
    dac_crossover(kind, weighted, dim).is_some_and(|c| n >= c)
}

/// The smallest n at which `Auto` takes the divide and conquer for `kind`
/// in `dim` (≥ 3) dimensions, or `None` where the direct sum always wins.
///
/// Measured with `benchmarks/bench_metrics.py --l2` on one core, random
/// points (CPU time, dac against direct): the rank-one kernels (`l2_star`,
/// `generalized`, unweighted `unanchored`) gain from 1,024 points in 3D
/// (5.5× at 8,192, ~27× at 65,536), 2,048 in 4D (3.5× at 16,384, ~8× at
/// 65,536), 2,048 in 5D (1.3× there, 1.7× at 8,192, ~4× at 65,536) and
/// 2,048 in 6D (1.2× there, 1.6× at 16,384, ~2.3× at 65,536);
/// rank two (`centered`, `symmetric`) from 16,384 in 3D (5× at 65,536).
/// Past that the r^d factor loses to the vectorised direct sum (`centered`
/// in 4D: 0.4× at 32,768), and past 6D nothing was measured. Rank three
/// (`wrap_around`, `mixture`, `diaphony`) stays direct: 1.3× at 65,536 in
/// 3D, but its separable terms cancel (the pieces are O(1), the kernel
/// less), so on Sobol' points there it is only within ~1e-8 of the direct
/// sum (rank one and two: within 1e-9, most within 1e-10).
pub fn dac_crossover(kind: L2Kind, weighted: bool, dim: usize) -> Option<usize> {
    match (kind_rank(kind, weighted), dim) {
        (1, 3) => Some(DAC_CROSSOVER_3D),
        (1, 4) => Some(DAC_CROSSOVER_4D),
        (1, 5) => Some(2048),
        (1, 6) => Some(2048),
        (2, 3) => Some(16384),
        _ => None,
    }
}

/// Smallest n at which `Auto` takes the divide and conquer in 3D (rank one).
pub const DAC_CROSSOVER_3D: usize = 1024;
/// Smallest n at which `Auto` takes the divide and conquer in 4D (rank one).
pub const DAC_CROSSOVER_4D: usize = 2048;

/// `Σ_i Σ_j Π_k (α + γ_k κ(x_ik, x_jk))` by the divide and conquer.
fn dac_double_sum(points: PointsView<'_>, kind: L2Kind, ax: &[Axis], cancel: Cancel<'_>) -> Dd {
    let mut cols: Vec<Vec<f64>> = (0..points.dim).map(|k| points.column(k)).collect();
    let reflect = matches!(kind, L2Kind::L2Star | L2Kind::Generalized);
    if reflect {
        for c in &mut cols {
            c.iter_mut().for_each(|v| *v = 1.0 - *v);
        }
    }
    let rank = dac::ranks(&cols);
    let terms: Vec<Vec<dac::Term>> = cols
        .iter()
        .zip(ax)
        .map(|(c, &a)| axis_terms(kind, c, a))
        .collect();
    let off = dac::off_diagonal(&rank, &terms, cancel);
    // The diagonal K(x_i, x_i), directly.
    let n = points.n();
    let mut diag = Dd::ZERO;
    let diag_term = |i: usize, kap: &dyn Fn(f64, f64) -> f64| -> f64 {
        let mut q = 1.0;
        for (k, c) in cols.iter().enumerate() {
            q *= ax[k].alpha + ax[k].gamma * kap(c[i], c[i]);
        }
        q
    };
    if reflect {
        for i in 0..n {
            diag.add_f64(diag_term(i, &|u, _| u));
        }
    } else {
        with_kappa!(kind, |kap| for i in 0..n {
            diag.add_f64(diag_term(i, &kap));
        });
    }
    diag + off + off
}

/// Rows per tile of the direct sum.
const TILE: usize = 4;
