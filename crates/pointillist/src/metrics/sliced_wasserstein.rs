//! Sliced Wasserstein distances of a point set to uniform measures.
//!
//! `SW₂²(X, μ) ≈ (1/L) Σ_ℓ (1/n) Σ_i (⟨x, θ_ℓ⟩_(i) − F_ℓ⁻¹((i + ½)/n))²`
//! over L seeded uniform directions θ_ℓ, with the exact projected quantile
//! functions F_ℓ⁻¹ of the target (the fixed estimator of issue 5):
//! - the cube [0, 1]^d: ⟨U, θ⟩ is a sum of independent uniforms, whose CDF
//!   is the exact piecewise polynomial
//!   `F(s) = Σ_{S ⊆ K} (−1)^{|S|} (s − c − Σ_{k∈S} a_k)_+^d / (d! Π a_k)`
//!   (a_k = |θ_k|, c the sum of the negative θ_k; components below 1e-9 are
//!   dropped), inverted by safeguarded Newton; d ≤ 10;
//! - the unit ball B^d: the Radon marginal `∝ (1 − t²)^((d−1)/2)` (any d);
//! - the unit sphere S^{d−1} ⊂ R^d: `∝ (1 − t²)^((d−3)/2)` (d ≥ 2).

use crate::cancel::Cancel;
use crate::error::Error;
use crate::ot::ball::BallMarginal;
use crate::seed::{next_f64, Seed, Stream};
use rayon::prelude::*;

/// The reference measure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SwTarget {
    /// Uniform on [0, 1]^d.
    Cube,
    /// Uniform in the unit ball.
    Ball,
    /// Uniform on the unit sphere.
    Sphere,
}

impl SwTarget {
    /// Parses "cube", "ball" or "sphere".
    ///
    /// # Errors
    /// [`Error::Parameter`] for another name.
    pub fn parse(s: &str) -> Result<Self, Error> {
        match s {
            "cube" => Ok(SwTarget::Cube),
            "ball" => Ok(SwTarget::Ball),
            "sphere" => Ok(SwTarget::Sphere),
            other => Err(Error::param(
                "target",
                format!("unknown sliced Wasserstein target {other:?}; allowed: cube, ball, sphere"),
            )),
        }
    }
}

/// CDF and density of ⟨U, θ⟩ for U uniform in the unit cube.
struct CubeProjection {
    d: i32,
    c: f64,
    /// Subset sums and signs (−1)^{|S|}.
    corners: Vec<(f64, f64)>,
    norm: f64,
    lo: f64,
    hi: f64,
}

impl CubeProjection {
    fn new(theta: &[f64]) -> Self {
        let c: f64 = theta.iter().filter(|&&t| t < 0.0).sum();
        let a: Vec<f64> = theta
            .iter()
            .map(|t| t.abs())
            .filter(|&t| t > 1e-9)
            .collect();
        let d = a.len();
        let mut corners = Vec::with_capacity(1 << d);
        for mask in 0usize..(1 << d) {
            let s: f64 = (0..d).filter(|k| mask >> k & 1 == 1).map(|k| a[k]).sum();
            let sign = if mask.count_ones() % 2 == 0 {
                1.0
            } else {
                -1.0
            };
            corners.push((s, sign));
        }
        let fact: f64 = (1..=d).map(|k| k as f64).product();
        let prod: f64 = a.iter().product();
        CubeProjection {
            d: d as i32,
            c,
            corners,
            norm: 1.0 / (fact * prod),
            lo: c,
            hi: c + a.iter().sum::<f64>(),
        }
    }

    fn cdf(&self, s: f64) -> f64 {
        if s <= self.lo {
            return 0.0;
        }
        if s >= self.hi {
            return 1.0;
        }
        let x = s - self.c;
        let v: f64 = self
            .corners
            .iter()
            .map(|&(cs, sign)| {
                let t = x - cs;
                if t > 0.0 {
                    sign * t.powi(self.d)
                } else {
                    0.0
                }
            })
            .sum();
        (v * self.norm).clamp(0.0, 1.0)
    }

    fn pdf(&self, s: f64) -> f64 {
        if s <= self.lo || s >= self.hi || self.d == 0 {
            return 0.0;
        }
        let x = s - self.c;
        let v: f64 = self
            .corners
            .iter()
            .map(|&(cs, sign)| {
                let t = x - cs;
                if t > 0.0 {
                    sign * t.powi(self.d - 1)
                } else {
                    0.0
                }
            })
            .sum();
        (v * self.norm * f64::from(self.d)).max(0.0)
    }

    /// `(cdf(s), pdf(s))` in one pass over the corners, for `D = self.d`:
    /// the same operations in the same order as [`Self::cdf`] and
    /// [`Self::pdf`] (bit-identical), with the powers inlined.
    #[inline]
    fn cdf_pdf<const D: u32>(&self, s: f64) -> (f64, f64) {
        if s <= self.lo {
            return (0.0, 0.0);
        }
        if s >= self.hi {
            return (1.0, 0.0);
        }
        let x = s - self.c;
        // `Sum` for f64 folds from −0.0.
        let (mut vc, mut vp) = (-0.0f64, -0.0f64);
        for &(cs, sign) in &self.corners {
            let t = x - cs;
            let (tc, tp) = if t > 0.0 {
                (sign * powi_exact(t, D), sign * powi_exact(t, D - 1))
            } else {
                (0.0, 0.0)
            };
            vc += tc;
            vp += tp;
        }
        (
            (vc * self.norm).clamp(0.0, 1.0),
            (vp * self.norm * f64::from(self.d)).max(0.0),
        )
    }

    /// Quantiles of increasing probabilities, each Newton run started from the previous.
    fn quantiles(&self, us: impl Iterator<Item = f64>) -> Vec<f64> {
        match self.d {
            1 => self.quantiles_by(us, |t| self.cdf_pdf::<1>(t)),
            2 => self.quantiles_by(us, |t| self.cdf_pdf::<2>(t)),
            3 => self.quantiles_by(us, |t| self.cdf_pdf::<3>(t)),
            4 => self.quantiles_by(us, |t| self.cdf_pdf::<4>(t)),
            5 => self.quantiles_by(us, |t| self.cdf_pdf::<5>(t)),
            6 => self.quantiles_by(us, |t| self.cdf_pdf::<6>(t)),
            7 => self.quantiles_by(us, |t| self.cdf_pdf::<7>(t)),
            8 => self.quantiles_by(us, |t| self.cdf_pdf::<8>(t)),
            9 => self.quantiles_by(us, |t| self.cdf_pdf::<9>(t)),
            10 => self.quantiles_by(us, |t| self.cdf_pdf::<10>(t)),
            _ => self.quantiles_by(us, |t| (self.cdf(t), self.pdf(t))),
        }
    }

    /// [`Self::quantiles`] with `eval(t) = (cdf(t), pdf(t))`.
    #[inline]
    fn quantiles_by(
        &self,
        us: impl Iterator<Item = f64>,
        eval: impl Fn(f64) -> (f64, f64),
    ) -> Vec<f64> {
        let mut out = Vec::with_capacity(us.size_hint().0);
        let mut lo_bound = self.lo;
        for u in us {
            let (mut lo, mut hi) = (lo_bound, self.hi);
            let mut t = if out.is_empty() {
                0.5 * (lo + hi)
            } else {
                lo_bound
            };
            for _ in 0..100 {
                let (cdf, p) = eval(t);
                let f = cdf - u;
                if f > 0.0 {
                    hi = t;
                } else {
                    lo = t;
                }
                let mut next = if p > 0.0 { t - f / p } else { f64::NAN };
                if !(next > lo && next < hi) {
                    next = 0.5 * (lo + hi);
                }
                if (next - t).abs() <= 1e-14 * (1.0 + t.abs()) || hi - lo <= 1e-15 {
                    t = next;
                    break;
                }
                t = next;
            }
            lo_bound = t;
            out.push(t);
        }
        out
    }
}

/// `a.powi(b)` by binary powering from the low bit, as compiler-builtins'
/// `__powidf2` computes it (so bit-identical to `f64::powi`, tested), but
/// inlined and unrolled for a constant `b`.
#[inline(always)]
fn powi_exact(mut a: f64, mut b: u32) -> f64 {
    let mut r = 1.0;
    loop {
        if b & 1 != 0 {
            r *= a;
        }
        b >>= 1;
        if b == 0 {
            break;
        }
        a *= a;
    }
    r
}

/// The midpoint quantiles F⁻¹((i + ½)/n) of ⟨U, θ⟩ for U uniform in the cube.
pub(crate) fn cube_quantiles(theta: &[f64], n: usize) -> Vec<f64> {
    CubeProjection::new(theta).quantiles((0..n).map(|i| (i as f64 + 0.5) / n as f64))
}

/// [`cube_quantiles`] by the piecewise-polynomial form of the CDF, for the
/// sliced OT loops (projective SOT in 4D: 5× less CPU in all; agrees with
/// it to 1e-12 on well-conditioned directions, tested).
///
/// Between consecutive sorted corner sums b_j the CDF is one polynomial of
/// degree d, `Σ_k q_k y^k` in `y = x − b_j`, with
/// `q_k = C(d, k) Σ_{cs ≤ b_j} (−1)^{|S|} (b_j − cs)^{d−k} / (d! Π a)`;
/// each quantile is found by safeguarded Newton on that polynomial (Horner)
/// from the previous one. Only the lower half is solved: the projected cube
/// is symmetric about its centre, so `F⁻¹(1 − u) = lo + hi − F⁻¹(u)`,
/// which also keeps every evaluation in the low-cancellation half.
/// `corners` and `coef` are reused scratch space.
pub(crate) fn cube_quantiles_piecewise(
    theta: &[f64],
    n: usize,
    out: &mut Vec<f64>,
    corners: &mut Vec<(f64, f64)>,
    coef: &mut Vec<f64>,
) {
    let cp = CubeProjection::new(theta);
    out.clear();
    out.resize(n, 0.0);
    let d = cp.d as usize;
    let total = cp.hi - cp.lo;
    if d == 0 || n == 0 || total.is_nan() || total <= 0.0 {
        out.iter_mut().for_each(|v| *v = cp.lo);
        return;
    }
    corners.clear();
    corners.extend_from_slice(&cp.corners);
    corners.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
    let half = 0.5 * total;
    // F at a breakpoint x (the corners strictly below x are active).
    let cdf_at = |x: f64, corners: &[(f64, f64)]| -> f64 {
        let mut v = 0.0;
        for &(cs, sign) in corners {
            if cs >= x {
                break;
            }
            v += sign * powi_exact(x - cs, d as u32);
        }
        v * cp.norm
    };
    let binom = |k: usize| -> f64 {
        let mut c = 1.0;
        for j in 0..k {
            c = c * (d - j) as f64 / (j + 1) as f64;
        }
        c
    };
    coef.clear();
    coef.resize(d + 1, 0.0);
    let set_coef = |b: f64, corners: &[(f64, f64)], coef: &mut [f64]| {
        coef.iter_mut().for_each(|q| *q = 0.0);
        for &(cs, sign) in corners {
            if cs > b {
                break;
            }
            // Powers h^0 … h^d of h = b − cs; q_k gets h^(d−k).
            let h = b - cs;
            let mut p = sign;
            for k in (0..=d).rev() {
                coef[k] += p;
                p *= h;
            }
        }
        for (k, q) in coef.iter_mut().enumerate() {
            *q *= cp.norm * binom(k);
        }
    };
    let nh = n / 2;
    // Piece j spans [corners[j].0, corners[j + 1].0) (empty ones skipped).
    let last = corners.len() - 1;
    let mut j = 0usize;
    while j < last && corners[j + 1].0 <= corners[j].0 {
        j += 1;
    }
    let mut b = corners[j].0;
    let mut next_b = if j < last { corners[j + 1].0 } else { total };
    let mut f_end = if j < last {
        cdf_at(next_b, corners)
    } else {
        1.0
    };
    set_coef(b, corners, coef);
    let mut y = 0.0f64;
    // F′ and F″/2 at the last evaluation, for the next quantile's predictor;
    // None at the start of a piece.
    let mut slope: Option<(f64, f64)> = None;
    let du = 1.0 / n as f64;
    for i in 0..nh {
        let u = (i as f64 + 0.5) / n as f64;
        if u > f_end && next_b < half {
            while j < last && (corners[j + 1].0 <= b || (u > f_end && corners[j + 1].0 < half)) {
                j += 1;
                b = corners[j].0;
                next_b = if j < last { corners[j + 1].0 } else { total };
                if next_b > b {
                    f_end = if j < last {
                        cdf_at(next_b, corners)
                    } else {
                        1.0
                    };
                }
            }
            set_coef(b, corners, coef);
            y = 0.0;
            slope = None;
        }
        let w = next_b - b;
        let (mut lo, mut hi) = (y, w);
        // Second-order Taylor step from the previous quantile (F rises by 1/n):
        // its error is O(n⁻³), so one Newton step usually finishes.
        let mut t = y;
        if let Some((p, q)) = slope {
            if p > 0.0 {
                let g = du / p;
                let next = y + g - q * g * g / p;
                if next > y && next < w {
                    t = next;
                }
            }
        }
        for _ in 0..100 {
            // Horner for F, F′ and F″/2.
            let (mut f, mut p, mut q) = (coef[d], 0.0, 0.0);
            for k in (0..d).rev() {
                q = q * t + p;
                p = p * t + f;
                f = f * t + coef[k];
            }
            let f = f - u;
            if f > 0.0 {
                hi = t;
            } else {
                lo = t;
            }
            slope = Some((p, q));
            let mut next = if p > 0.0 { t - f / p } else { f64::NAN };
            let scale = 1.0 + b + t;
            let done = if next > lo && next < hi {
                // Newton's next error is about (F″/2F′) · step².
                let step = (next - t).abs();
                step <= 1e-14 * scale || (q / p).abs() * step * step <= 1e-17 * scale
            } else {
                next = 0.5 * (lo + hi);
                (next - t).abs() <= 1e-14 * scale || hi - lo <= 1e-15
            };
            t = next;
            if done {
                break;
            }
        }
        y = t;
        out[i] = cp.lo + (b + t);
        out[n - 1 - i] = cp.lo + (total - (b + t));
    }
    if n % 2 == 1 {
        out[nh] = cp.lo + half;
    }
}

/// L uniform unit directions in R^d from a seed (one generator per direction).
pub(crate) fn random_directions(d: usize, count: usize, seed: Seed) -> Vec<f64> {
    let mut out = vec![0.0; count * d];
    fill_random_directions(d, seed, &mut out);
    out
}

/// [`random_directions`] into `out` (`out.len() / d` directions).
fn fill_random_directions(d: usize, seed: Seed, out: &mut [f64]) {
    for (l, th) in out.chunks_exact_mut(d).enumerate() {
        let mut rng = seed.rng(Stream::Directions, l as u64);
        loop {
            let mut norm = 0.0;
            for v in th.iter_mut() {
                *v = crate::warp::normal_quantile(next_f64(&mut rng).max(1e-300));
                norm += *v * *v;
            }
            let norm = norm.sqrt();
            if norm > 1e-12 {
                th.iter_mut().for_each(|v| *v /= norm);
                break;
            }
        }
    }
}

/// The most directions of [`sliced_wasserstein2`]: its Monte Carlo error
/// falls as 1/√L, so 2^24 directions are far past any use, and each costs
/// an O(n log n) sort (2^31 once aborted the process; found by
/// `tests/test_fuzz.py`).
pub const MAX_DIRECTIONS: usize = 1 << 24;

/// The squared sliced Wasserstein-2 distance of `points` (row-major, `dim`
/// coordinates) to the uniform `target`, over `directions` seeded directions.
///
/// # Errors
/// No points, dim 0, a cube of more than 10 dimensions, a sphere in R^1,
/// directions outside 1..=[`MAX_DIRECTIONS`] or × dim over the memory
/// limit, or non-finite coordinates.
pub fn sliced_wasserstein2(
    points: &[f64],
    dim: usize,
    target: SwTarget,
    directions: usize,
    seed: Seed,
) -> Result<f64, Error> {
    sliced_wasserstein2_with(points, dim, target, directions, seed, Cancel::NEVER)
}

/// [`sliced_wasserstein2`] that stops early (per direction) when `cancel` is set.
///
/// # Errors
/// As [`sliced_wasserstein2`], and [`Error::Cancelled`].
pub fn sliced_wasserstein2_with(
    points: &[f64],
    dim: usize,
    target: SwTarget,
    directions: usize,
    seed: Seed,
    cancel: Cancel<'_>,
) -> Result<f64, Error> {
    if dim == 0 || points.is_empty() || !points.len().is_multiple_of(dim) {
        return Err(Error::param(
            "points",
            format!(
                "need a non-empty n × dim array, got {} values for dim {dim}",
                points.len()
            ),
        ));
    }
    if points.iter().any(|v| !v.is_finite()) {
        return Err(Error::param(
            "points",
            "coordinates must be finite (found NaN or inf)",
        ));
    }
    if directions == 0 || directions > MAX_DIRECTIONS {
        return Err(Error::param(
            "directions",
            format!("{directions} is outside 1..={MAX_DIRECTIONS}"),
        ));
    }
    if target == SwTarget::Cube && dim > 10 {
        return Err(Error::param(
            "dim",
            format!("the exact cube projections are limited to dim <= 10, got {dim}; use target=\"ball\""),
        ));
    }
    if target == SwTarget::Sphere && dim < 2 {
        return Err(Error::param("dim", "the sphere needs dim >= 2 (ambient)"));
    }
    let n = points.len() / dim;
    // The directions are held at once: checked before they are built (2^31
    // directions once aborted the process; found by tests/test_fuzz.py).
    let len = directions.saturating_mul(dim);
    let mut dirs: Vec<f64> = crate::sampler::try_vec(
        "directions",
        &|| format!("{directions} directions in {dim} dimensions"),
        len,
    )?;
    dirs.resize(len, 0.0);
    fill_random_directions(dim, seed, &mut dirs);
    let us = move || (0..n).map(move |i| (i as f64 + 0.5) / n as f64);
    let isotropic: Option<Vec<f64>> = match target {
        SwTarget::Cube => None,
        SwTarget::Ball => {
            let m = BallMarginal::new(dim);
            Some(us().map(|u| m.quantile(u)).collect())
        }
        SwTarget::Sphere => {
            let m = BallMarginal::new(dim - 2);
            Some(us().map(|u| m.quantile(u)).collect())
        }
    };
    let per: Vec<f64> = dirs
        .par_chunks_exact(dim)
        .map(|th| {
            if cancel.is_set() {
                return 0.0;
            }
            let mut proj: Vec<f64> = points
                .chunks_exact(dim)
                .map(|p| p.iter().zip(th).map(|(a, b)| a * b).sum())
                .collect();
            proj.sort_unstable_by(f64::total_cmp);
            let q = match &isotropic {
                Some(q) => q.clone(),
                None => CubeProjection::new(th).quantiles(us()),
            };
            proj.iter()
                .zip(&q)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                / n as f64
        })
        .collect();
    cancel.check()?;
    Ok(per.iter().sum::<f64>() / directions as f64)
}

#[cfg(test)]
mod fast_quantile_tests {
    use super::*;

    fn rng_dirs(d: usize, count: usize) -> Vec<f64> {
        random_directions(d, count, Seed(7))
    }

    #[test]
    fn powi_exact_is_powi_bit_for_bit() {
        let mut rng = Seed(3).rng(Stream::Start, 0);
        for _ in 0..20000 {
            let x = (next_f64(&mut rng) - 0.25) * 4.0 * 10f64.powi(next_below_i(&mut rng));
            for b in 0..=11u32 {
                assert_eq!(
                    powi_exact(x, b).to_bits(),
                    x.powi(b as i32).to_bits(),
                    "{x}^{b}"
                );
            }
        }
    }

    fn next_below_i(rng: &mut rand_pcg::Pcg64Mcg) -> i32 {
        (next_f64(rng) * 12.0) as i32 - 6
    }

    /// Double-double (hi, lo) sum and product.
    fn dd_add(a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
        let s = a.0 + b.0;
        let v = s - a.0;
        let e = (a.0 - (s - v)) + (b.0 - v) + a.1 + b.1;
        let h = s + e;
        (h, e - (h - s))
    }

    fn dd_mul(a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
        let p = a.0 * b.0;
        let e = a.0.mul_add(b.0, -p) + a.0 * b.1 + a.1 * b.0;
        let h = p + e;
        (h, e - (h - p))
    }

    /// The projected cube CDF at s in double-double arithmetic (same dropped
    /// components as [`CubeProjection`]): the reference for quantile errors.
    fn cdf_dd(theta: &[f64], s: f64) -> f64 {
        let a: Vec<f64> = theta
            .iter()
            .map(|t| t.abs())
            .filter(|&t| t > 1e-9)
            .collect();
        let mut x = (s, 0.0);
        for &t in theta.iter().filter(|&&t| t < 0.0) {
            x = dd_add(x, (-t, 0.0));
        }
        let d = a.len();
        let mut v = (0.0, 0.0);
        for mask in 0usize..(1 << d) {
            let mut t = x;
            for (k, &ak) in a.iter().enumerate() {
                if mask >> k & 1 == 1 {
                    t = dd_add(t, (-ak, 0.0));
                }
            }
            if t.0 <= 0.0 {
                continue;
            }
            let mut p = (1.0, 0.0);
            for _ in 0..d {
                p = dd_mul(p, t);
            }
            if mask.count_ones() % 2 == 1 {
                p = (-p.0, -p.1);
            }
            v = dd_add(v, p);
        }
        let fact: f64 = (1..=d).map(|k| k as f64).product();
        (v.0 + v.1) / (fact * a.iter().product::<f64>())
    }

    #[test]
    fn piecewise_quantiles_are_as_accurate_as_newton_on_the_corner_sum() {
        let (mut out, mut corners, mut coef) = (Vec::new(), Vec::new(), Vec::new());
        let (mut worst_new, mut worst_old, mut worst_diff): (f64, f64, f64) = (0.0, 0.0, 0.0);
        for d in 1..=6 {
            for (l, th) in rng_dirs(d, 24).chunks_exact(d).enumerate() {
                let mut th = th.to_vec();
                // Exact zeros (coordinate projections), ties and tiny components.
                if d > 2 && l % 4 == 1 {
                    th[0] = 0.0;
                }
                if d > 1 && l % 4 == 2 {
                    th[1] = -th[0];
                }
                if d > 1 && l % 4 == 3 {
                    th[0] = 1e-7;
                }
                let cp = CubeProjection::new(&th);
                for n in [1usize, 2, 3, 16, 257, 1024] {
                    let old = cube_quantiles(&th, n);
                    cube_quantiles_piecewise(&th, n, &mut out, &mut corners, &mut coef);
                    assert_eq!(out.len(), n);
                    for (i, (&a, &b)) in out.iter().zip(&old).enumerate() {
                        // First-order quantile errors from the exact CDF.
                        let u = (i as f64 + 0.5) / n as f64;
                        let err = |q: f64| (cdf_dd(&th, q) - u).abs() / cp.pdf(q).max(1e-300);
                        let (en, eo) = (err(a), err(b));
                        worst_new = worst_new.max(en);
                        worst_old = worst_old.max(eo);
                        // Within 1e-12, or within the rounding bound of the corner
                        // sum, 2^d ε norm (hi − lo)^d / pdf, where a tiny component
                        // makes it cancel (norm = 1/(d! Π a)): that limits both.
                        let p = cp.pdf(a).max(1e-300);
                        let bound = (1u64 << d) as f64
                            * f64::EPSILON
                            * cp.norm
                            * (cp.hi - cp.lo).powi(d as i32)
                            / p;
                        assert!(
                            en <= 1e-12_f64.max(bound),
                            "d {d} n {n} i {i} θ {th:?}: new {a} (error {en:e}) old {b} ({eo:e})"
                        );
                        if eo <= 1e-13 && bound <= 1e-12 {
                            worst_diff = worst_diff.max((a - b).abs());
                            assert!((a - b).abs() <= 1e-12, "d {d} n {n} i {i}: {a} vs {b}");
                        }
                    }
                    let (lo, hi) = (out[0], out[n - 1]);
                    for i in 0..n / 2 {
                        let m = (out[i] - lo) - (hi - out[n - 1 - i]);
                        assert!(m.abs() <= 1e-15, "d {d} n {n}: not symmetric");
                    }
                    assert!(out.windows(2).all(|w| w[0] <= w[1]), "d {d} n {n} θ {th:?}");
                }
            }
        }
        eprintln!(
            "quantile error: new {worst_new:e}, old {worst_old:e}; |new - old| {worst_diff:e} where old is within 1e-13 (well-conditioned)"
        );
    }

    #[test]
    fn fused_quantiles_match_separate_cdf_pdf() {
        for d in 1..=6 {
            for th in rng_dirs(d, 12).chunks_exact(d) {
                // Some directions with exact zeros (coordinate projections).
                let mut th = th.to_vec();
                if d > 2 {
                    th[0] = 0.0;
                }
                let cp = CubeProjection::new(&th);
                let n = 257;
                let us = || (0..n).map(|i| (i as f64 + 0.5) / n as f64);
                let fast = cp.quantiles(us());
                let slow = cp.quantiles_by(us(), |t| (cp.cdf(t), cp.pdf(t)));
                for (a, b) in fast.iter().zip(&slow) {
                    assert_eq!(a.to_bits(), b.to_bits(), "d {d} θ {th:?}");
                }
            }
        }
    }
}
