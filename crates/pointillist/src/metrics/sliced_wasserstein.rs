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

/// L uniform unit directions in R^d from a seed (one generator per direction).
pub(crate) fn random_directions(d: usize, count: usize, seed: Seed) -> Vec<f64> {
    let mut out = vec![0.0; count * d];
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
    out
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
    crate::sampler::try_vec::<f64>(
        "directions",
        &|| format!("{directions} directions in {dim} dimensions"),
        len,
    )?;
    let dirs = random_directions(dim, directions, seed);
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
