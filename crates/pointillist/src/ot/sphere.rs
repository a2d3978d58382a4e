//! Non-Euclidean sliced OT sampling on the sphere S^{d−1} ⊂ R^d (NESOTS).
//!
//! Genest, Courty, Coeurjolly 2024, "Non-Euclidean Sliced Optimal Transport
//! Sampling", Computer Graphics Forum 43(2) (Eurographics). Each iteration
//! draws `slices` random great circles (orthonormal e₁, e₂). On a circle,
//! every point x has the abscissa s = (π + atan2(x·e₂, x·e₁)) / 2π; the
//! sorted abscissas are matched to the target's sorted ones with the
//! optimal cyclic shift (circular 1D OT). The point moves by the rotation
//! of the slice plane that carries its projection to its match: the
//! per-slice tangent vector is θ · (−c₂ e₁ + c₁ e₂) (c_k = x·e_k, θ the
//! signed angle), which is the Log of the advected point of the reference
//! code to first order in θ. The per-slice vectors of a point are
//! aggregated by their geometric median (≤ 3 Weiszfeld steps; the paper's
//! choice, robust for non-uniform targets) or mean, and the point moves by
//! Exp_x(ε_t · v) with the reference schedule ε_t = 0.9 · 0.999^t.
//!
//! Targets: `Uniform` — the projection of the uniform measure on a great
//! circle is uniform in angle, so the targets are the grid (i + ½)/n
//! shifted by the optimal offset, which for the quadratic cost is the mean
//! residual (closed form); `Samples` — n target points drawn per slice
//! (with replacement) from the given ones, the cyclic shift chosen by
//! exact evaluation around the mean residual.
//!
//! Slices run in parallel and are combined per point in slice order, so
//! results are bit-identical for any thread count.

use super::unit_gaussian;
use crate::cancel::Cancel;
use crate::error::Error;
use crate::iterative::{Field, Iterative, Report, Run, StepOutcome};
use crate::points::{Domain, PointSet};
use crate::seed::{next_below, next_f64, Seed, Stream};
use rayon::prelude::*;
use std::f64::consts::PI;

/// The target measure on the sphere.
#[derive(Debug, Clone, PartialEq)]
pub enum SphereTarget {
    /// Uniform.
    Uniform,
    /// Given by samples (row-major, unit vectors).
    Samples(Vec<f64>),
}

/// How a point's per-slice displacements are combined.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Aggregate {
    /// Geometric median (Weiszfeld).
    Median,
    /// Mean.
    Mean,
}

/// NESOTS on the sphere.
#[derive(Debug, Clone, PartialEq)]
pub struct SphereSot {
    dim: usize,
    iterations: u32,
    slices: usize,
    target: SphereTarget,
    aggregate: Aggregate,
    seed: Seed,
    antipodal: bool,
}

/// Geometric median of `k` vectors of dimension d (rows of `v`) by
/// Weiszfeld's iteration from the mean (at most 3 steps — as good as 10 for
/// the sampler's SW² — stopping early when a step moves less than 1e-7 of
/// the vectors' scale).
fn geometric_median(v: &[f64], d: usize, out: &mut [f64]) {
    let k = v.len() / d;
    out.iter_mut().for_each(|o| *o = 0.0);
    for row in v.chunks_exact(d) {
        out.iter_mut().zip(row).for_each(|(o, x)| *o += x);
    }
    out.iter_mut().for_each(|o| *o /= k as f64);
    let scale: f64 = v.iter().map(|x| x.abs()).fold(0.0, f64::max);
    if scale == 0.0 {
        return;
    }
    let floor = 1e-12 * scale;
    if d == 3 {
        let (mut m0, mut m1, mut m2) = (out[0], out[1], out[2]);
        for _ in 0..3 {
            let (mut a0, mut a1, mut a2, mut ws) = (0.0, 0.0, 0.0, 0.0);
            for row in v.chunks_exact(3) {
                let (d0, d1, d2) = (row[0] - m0, row[1] - m1, row[2] - m2);
                let w = 1.0 / (d0 * d0 + d1 * d1 + d2 * d2).sqrt().max(floor);
                ws += w;
                a0 += w * row[0];
                a1 += w * row[1];
                a2 += w * row[2];
            }
            let (n0, n1, n2) = (a0 / ws, a1 / ws, a2 / ws);
            let change =
                ((n0 - m0) * (n0 - m0) + (n1 - m1) * (n1 - m1) + (n2 - m2) * (n2 - m2)).sqrt();
            (m0, m1, m2) = (n0, n1, n2);
            if change < 1e-7 * scale {
                break;
            }
        }
        out.copy_from_slice(&[m0, m1, m2]);
        return;
    }
    let mut next = vec![0.0; d];
    for _ in 0..3 {
        next.iter_mut().for_each(|o| *o = 0.0);
        let mut wsum = 0.0;
        for row in v.chunks_exact(d) {
            let dist = row
                .iter()
                .zip(out.iter())
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt();
            let w = 1.0 / dist.max(floor);
            wsum += w;
            next.iter_mut().zip(row).for_each(|(o, x)| *o += w * x);
        }
        let mut change = 0.0;
        for (o, nx) in out.iter_mut().zip(&next) {
            let v = nx / wsum;
            change += (v - *o) * (v - *o);
            *o = v;
        }
        if change.sqrt() < 1e-7 * scale {
            break;
        }
    }
}

/// [`geometric_median`] of two points' k vectors in R³ at once, in the two
/// lanes of SSE2 registers: `v` holds row r, coordinate q, point l at
/// `v[6r + 2q + l]`. Every lane runs the scalar version's operations in its
/// order (IEEE add, mul, div and sqrt per lane; `max` with the floor second,
/// as `f64::max` for non-NaN floors), so the medians are bit-identical to
/// it (tested); lanes that stop early keep their value while the other runs.
#[cfg(target_arch = "x86_64")]
fn geometric_median3_x2(v: &[f64], out: &mut [[f64; 3]; 2]) {
    // SAFETY: SSE2 is part of the x86_64 baseline, always present.
    unsafe { geometric_median3_x2_sse2(v, out) }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "sse2")]
unsafe fn geometric_median3_x2_sse2(v: &[f64], out: &mut [[f64; 3]; 2]) {
    use std::arch::x86_64::*;
    let k = v.len() / 6;
    let split = |x: __m128d| -> [f64; 2] {
        let mut o = [0.0; 2];
        // SAFETY: `o` holds two f64 (unaligned store).
        _mm_storeu_pd(o.as_mut_ptr(), x);
        o
    };
    let load = |i: usize| -> __m128d {
        let s = &v[i..i + 2];
        // SAFETY: `s` holds two f64 (unaligned load).
        _mm_loadu_pd(s.as_ptr())
    };
    let sign = _mm_set1_pd(-0.0);
    let (mut m0, mut m1, mut m2) = (_mm_setzero_pd(), _mm_setzero_pd(), _mm_setzero_pd());
    let mut scale = _mm_setzero_pd();
    for r in 0..k {
        let (x0, x1, x2) = (load(6 * r), load(6 * r + 2), load(6 * r + 4));
        m0 = _mm_add_pd(m0, x0);
        m1 = _mm_add_pd(m1, x1);
        m2 = _mm_add_pd(m2, x2);
        scale = _mm_max_pd(_mm_andnot_pd(sign, x0), scale);
        scale = _mm_max_pd(_mm_andnot_pd(sign, x1), scale);
        scale = _mm_max_pd(_mm_andnot_pd(sign, x2), scale);
    }
    let kk = _mm_set1_pd(k as f64);
    m0 = _mm_div_pd(m0, kk);
    m1 = _mm_div_pd(m1, kk);
    m2 = _mm_div_pd(m2, kk);
    let sc = split(scale);
    if sc[0] == 0.0 || sc[1] == 0.0 {
        // A lane without displacements: the scalar version per point.
        for (l, o) in out.iter_mut().enumerate() {
            let rows: Vec<f64> = (0..3 * k).map(|j| v[2 * j + l]).collect();
            geometric_median(&rows, 3, o);
        }
        return;
    }
    let floor = _mm_mul_pd(_mm_set1_pd(1e-12), scale);
    let tol = _mm_mul_pd(_mm_set1_pd(1e-7), scale);
    let one = _mm_set1_pd(1.0);
    // All ones in a lane still iterating.
    let mut active = _mm_cmpeq_pd(one, one);
    for _ in 0..3 {
        let (mut a0, mut a1, mut a2, mut ws) = (
            _mm_setzero_pd(),
            _mm_setzero_pd(),
            _mm_setzero_pd(),
            _mm_setzero_pd(),
        );
        for r in 0..k {
            let (x0, x1, x2) = (load(6 * r), load(6 * r + 2), load(6 * r + 4));
            let (d0, d1, d2) = (_mm_sub_pd(x0, m0), _mm_sub_pd(x1, m1), _mm_sub_pd(x2, m2));
            let s = _mm_add_pd(
                _mm_add_pd(_mm_mul_pd(d0, d0), _mm_mul_pd(d1, d1)),
                _mm_mul_pd(d2, d2),
            );
            let w = _mm_div_pd(one, _mm_max_pd(_mm_sqrt_pd(s), floor));
            ws = _mm_add_pd(ws, w);
            a0 = _mm_add_pd(a0, _mm_mul_pd(w, x0));
            a1 = _mm_add_pd(a1, _mm_mul_pd(w, x1));
            a2 = _mm_add_pd(a2, _mm_mul_pd(w, x2));
        }
        let (n0, n1, n2) = (_mm_div_pd(a0, ws), _mm_div_pd(a1, ws), _mm_div_pd(a2, ws));
        let (e0, e1, e2) = (_mm_sub_pd(n0, m0), _mm_sub_pd(n1, m1), _mm_sub_pd(n2, m2));
        let change = _mm_sqrt_pd(_mm_add_pd(
            _mm_add_pd(_mm_mul_pd(e0, e0), _mm_mul_pd(e1, e1)),
            _mm_mul_pd(e2, e2),
        ));
        let pick = |new: __m128d, old: __m128d| {
            _mm_or_pd(_mm_and_pd(active, new), _mm_andnot_pd(active, old))
        };
        m0 = pick(n0, m0);
        m1 = pick(n1, m1);
        m2 = pick(n2, m2);
        // A lane stops after the step that moved less than 1e-7 of its scale.
        active = _mm_andnot_pd(_mm_cmplt_pd(change, tol), active);
        if _mm_movemask_pd(active) == 0 {
            break;
        }
    }
    let (o0, o1, o2) = (split(m0), split(m1), split(m2));
    for (l, o) in out.iter_mut().enumerate() {
        *o = [o0[l], o1[l], o2[l]];
    }
}

/// The portable form of [`geometric_median3_x2`]: the scalar version per point.
#[cfg(not(target_arch = "x86_64"))]
fn geometric_median3_x2(v: &[f64], out: &mut [[f64; 3]; 2]) {
    let k = v.len() / 6;
    for (l, o) in out.iter_mut().enumerate() {
        let rows: Vec<f64> = (0..3 * k).map(|j| v[2 * j + l]).collect();
        geometric_median(&rows, 3, o);
    }
}

/// Moves `p` by Exp_p(step · g) after removing g's normal part; returns the
/// geodesic length of the step.
#[inline]
fn exp_step(p: &mut [f64], g: &mut [f64], step: f64) -> f64 {
    let dot: f64 = g.iter().zip(p.iter()).map(|(a, b)| a * b).sum();
    g.iter_mut().zip(p.iter()).for_each(|(a, b)| *a -= dot * b);
    let len = g.iter().map(|a| a * a).sum::<f64>().sqrt() * step;
    if len > 0.0 {
        let (s, c) = len.sin_cos();
        for (x, a) in p.iter_mut().zip(g.iter()) {
            *x = c * *x + s * (a * step / len);
        }
        let nn = p.iter().map(|x| x * x).sum::<f64>().sqrt();
        p.iter_mut().for_each(|x| *x /= nn);
    }
    len
}

/// atan2(y, x) in (−π, π] by range reduction to |z| ≤ tan(π/12) and the
/// odd Taylor series to z¹⁵: absolute error below 2e-11, pure arithmetic
/// (identical on every platform), about 4× faster than libm's.
#[inline]
pub(crate) fn fast_atan2(y: f64, x: f64) -> f64 {
    const TAN_PI_12: f64 = 0.267_949_192_431_122_7;
    const SQRT3: f64 = 1.732_050_807_568_877_2;
    let (ax, ay) = (x.abs(), y.abs());
    if ax == 0.0 && ay == 0.0 {
        return if x.is_sign_negative() {
            PI.copysign(y)
        } else {
            0.0f64.copysign(y)
        };
    }
    let swap = ay > ax;
    let z = if swap { ax / ay } else { ay / ax };
    let (z, base) = if z > TAN_PI_12 {
        ((z * SQRT3 - 1.0) / (z + SQRT3), PI / 6.0)
    } else {
        (z, 0.0)
    };
    let mut a = base + atan_poly(z);
    if swap {
        a = PI / 2.0 - a;
    }
    if x < 0.0 {
        a = PI - a;
    }
    a.copysign(y)
}

/// The odd Taylor polynomial of atan to z^15 (|z| ≤ tan(π/12)), in Horner
/// form: shared by [`fast_atan2`] and [`fast_atan2_slices`] so both round alike.
#[inline(always)]
fn atan_poly(z: f64) -> f64 {
    let z2 = z * z;
    z * (1.0
        + z2 * (-1.0 / 3.0
            + z2 * (1.0 / 5.0
                + z2 * (-1.0 / 7.0
                    + z2 * (1.0 / 9.0
                        + z2 * (-1.0 / 11.0 + z2 * (1.0 / 13.0 + z2 * (-1.0 / 15.0))))))))
}

/// [`fast_atan2`] of `y[i], x[i]` into `out[i]`, written without branches
/// (selects) so that it vectorises: the same operations on the same values,
/// so bit-identical to it (tested).
fn fast_atan2_slices(y: &[f64], x: &[f64], out: &mut [f64]) {
    const TAN_PI_12: f64 = 0.267_949_192_431_122_7;
    const SQRT3: f64 = 1.732_050_807_568_877_2;
    for ((o, &y), &x) in out.iter_mut().zip(y).zip(x) {
        let (ax, ay) = (x.abs(), y.abs());
        let swap = ay > ax;
        let (num, den) = if swap { (ax, ay) } else { (ay, ax) };
        let z = num / den;
        let reduce = z > TAN_PI_12;
        let zr = (z * SQRT3 - 1.0) / (z + SQRT3);
        let (z, base) = if reduce { (zr, PI / 6.0) } else { (z, 0.0) };
        let a = base + atan_poly(z);
        let a = if swap { PI / 2.0 - a } else { a };
        let a = if x < 0.0 { PI - a } else { a };
        *o = a.copysign(y);
    }
    // 0/0 above: the signed zeros' cases, as fast_atan2.
    for ((o, &y), &x) in out.iter_mut().zip(y).zip(x) {
        if x == 0.0 && y == 0.0 {
            *o = fast_atan2(y, x);
        }
    }
}

/// Per-thread scratch of a slice: c₁, c₂ and the abscissa per point
/// (columns), sort keys, sort buffer, sorted abscissas, bucket counts.
#[derive(Default)]
struct SliceScratch {
    c1: Vec<f64>,
    c2: Vec<f64>,
    abscissa: Vec<f64>,
    keys: Vec<u64>,
    buf: Vec<u64>,
    sorted: Vec<f64>,
    count: Vec<u32>,
}

/// Circular distance on [0, 1).
#[inline]
fn circ(a: f64) -> f64 {
    let a = a - a.floor();
    a.min(1.0 - a)
}

impl SphereSot {
    /// NESOTS of points on S^{dim−1} ⊂ R^dim (dim ≥ 2; the reference
    /// runs 1000 iterations of 32 slices).
    ///
    /// # Errors
    /// dim < 2 or > 1024, slices 0, target samples of the wrong size,
    /// non-finite, or not of unit norm.
    pub fn new(
        dim: usize,
        iterations: u32,
        slices: usize,
        target: SphereTarget,
        aggregate: Aggregate,
        seed: Seed,
    ) -> Result<Self, Error> {
        if !(2..=1024).contains(&dim) {
            return Err(Error::param(
                "dim",
                format!("the sphere S^(d-1) needs an ambient dim in 2..=1024, got {dim}"),
            ));
        }
        super::check_slices(slices)?;
        if let SphereTarget::Samples(t) = &target {
            if t.is_empty() || t.len() % dim != 0 {
                return Err(Error::param(
                    "target",
                    format!(
                        "target samples need an (m, {dim}) array, got {} values",
                        t.len()
                    ),
                ));
            }
            for p in t.chunks_exact(dim) {
                let n2: f64 = p.iter().map(|v| v * v).sum();
                if !n2.is_finite() || (n2.sqrt() - 1.0).abs() > 1e-6 {
                    return Err(Error::param(
                        "target",
                        format!(
                            "target samples must be finite unit vectors (found norm {})",
                            n2.sqrt()
                        ),
                    ));
                }
            }
        }
        Ok(SphereSot {
            dim,
            iterations,
            slices,
            target,
            aggregate,
            seed,
            antipodal: false,
        })
    }

    /// Projective space P^{d−1} = S^{d−1}/±: every point stands for the
    /// pair ±x. Slices transport the symmetrised set {±x_i} (2n points) to
    /// the symmetrised target, and a point moves by the median of its own
    /// per-slice vectors and the negated ones of its antipode (the
    /// reference code's scheme). With d = 4 the points are unit quaternions
    /// of rotations (q and −q are the same rotation).
    pub fn projective(mut self, antipodal: bool) -> Self {
        self.antipodal = antipodal;
        self
    }
}

/// What a NESOTS run did. It has no convergence criterion: it runs its
/// budget.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SphereSotReport {
    /// Iterations run.
    pub iterations: u32,
    /// The last iteration's mean sliced circular transport cost
    /// `Σ_slices Σ_i θ_i² / (n' m)`: the mean squared angle (radians²) from
    /// each point's projection on a slice's great circle to its matched
    /// target, before the move (n' = n, or 2n in projective space where
    /// the antipodes are transported too); NaN when no iteration ran.
    pub cost: f64,
    /// The largest geodesic step of a point in the last iteration, in
    /// radians; NaN when no iteration ran.
    pub max_move: f64,
}

impl Report for SphereSotReport {
    fn fields(&self) -> Vec<(&'static str, Field)> {
        vec![
            ("iterations", Field::Count(self.iterations.into())),
            ("cost", Field::Real(self.cost)),
            ("max_move", Field::Real(self.max_move)),
        ]
    }
}

/// The state of a NESOTS run between iterations.
#[derive(Debug, Clone)]
pub struct SphereSotState {
    n: usize,
    pts: Vec<f64>,
    /// Per-slice tangent vectors, slice-major and reused: vecs[k][j·d ..].
    vecs: Vec<Vec<f64>>,
    /// The step ε_t.
    eps: f64,
    max_move: f64,
}

impl Iterative for SphereSot {
    type State = SphereSotState;
    type Report = SphereSotReport;
    fn name(&self) -> &'static str {
        if self.antipodal {
            "projective_sot"
        } else {
            "sphere_sot"
        }
    }
    fn dim(&self) -> usize {
        self.dim
    }
    fn domain(&self) -> Domain {
        if self.antipodal {
            Domain::Projective
        } else {
            Domain::Sphere
        }
    }
    fn budget(&self) -> u32 {
        self.iterations
    }
    /// # Errors
    /// n ≥ 2^31.
    fn init(&self, n: usize) -> Result<SphereSotState, Error> {
        super::check_count(n)?;
        let d = self.dim;
        let nn = if self.antipodal {
            2 * n as u128
        } else {
            n as u128
        };
        super::check_state(n, d, (n as u128 + self.slices as u128 * nn) * d as u128)?;
        let mut pts = vec![0.0; n * d];
        let mut rng = self.seed.rng(Stream::Start, 0);
        match &self.target {
            SphereTarget::Uniform => {
                for p in pts.chunks_exact_mut(d) {
                    unit_gaussian(&mut rng, p);
                }
            }
            SphereTarget::Samples(t) => {
                // Start from a subsample of the target, as the reference code.
                let k = (t.len() / d) as u64;
                for p in pts.chunks_exact_mut(d) {
                    let j = next_below(&mut rng, k) as usize;
                    p.copy_from_slice(&t[j * d..(j + 1) * d]);
                }
            }
        }
        // The transported set: the points, and their antipodes in P^{d−1}.
        let nn = if self.antipodal { 2 * n } else { n };
        Ok(SphereSotState {
            n,
            pts,
            vecs: vec![vec![0.0; nn * d]; self.slices],
            eps: 0.9,
            max_move: f64::NAN,
        })
    }
    fn step(
        &self,
        st: &mut SphereSotState,
        iteration: u32,
        cancel: Cancel<'_>,
    ) -> Result<StepOutcome, Error> {
        let (n, d, m, it) = (st.n, self.dim, self.slices, iteration);
        let antipodal = self.antipodal;
        let nn = if antipodal { 2 * n } else { n };
        let mask: u64 = (nn.max(2) as u64).next_power_of_two() - 1;
        let pts_ref = &st.pts;
        let target = &self.target;
        let seed = self.seed;
        let costs: Vec<f64> = st
            .vecs
            .par_iter_mut()
            .enumerate()
            .map_init(SliceScratch::default, |sc: &mut SliceScratch, (k, out)| {
                if cancel.is_set() {
                    return 0.0;
                }
                let mut rng = seed.rng(Stream::Iteration, (u64::from(it) << 20) | k as u64);
                // A random great circle.
                let mut e1 = vec![0.0; d];
                let mut e2 = vec![0.0; d];
                unit_gaussian(&mut rng, &mut e1);
                loop {
                    unit_gaussian(&mut rng, &mut e2);
                    let dot: f64 = e1.iter().zip(&e2).map(|(a, b)| a * b).sum();
                    if dot.abs() < 0.999 {
                        e2.iter_mut().zip(&e1).for_each(|(b, a)| *b -= dot * a);
                        let nn = e2.iter().map(|v| v * v).sum::<f64>().sqrt();
                        e2.iter_mut().for_each(|v| *v /= nn);
                        break;
                    }
                }
                let (c1s, c2s, ss) = (&mut sc.c1, &mut sc.c2, &mut sc.abscissa);
                c1s.clear();
                c2s.clear();
                let dots = |p: &[f64]| -> (f64, f64) {
                    if d == 3 {
                        (
                            p[0] * e1[0] + p[1] * e1[1] + p[2] * e1[2],
                            p[0] * e2[0] + p[1] * e2[1] + p[2] * e2[2],
                        )
                    } else {
                        (
                            p.iter().zip(&e1).map(|(a, b)| a * b).sum(),
                            p.iter().zip(&e2).map(|(a, b)| a * b).sum(),
                        )
                    }
                };
                for p in pts_ref.chunks_exact(d) {
                    let (c1, c2) = dots(p);
                    c1s.push(c1);
                    c2s.push(c2);
                }
                if antipodal {
                    let mut neg = vec![0.0; d];
                    for p in pts_ref.chunks_exact(d) {
                        neg.iter_mut().zip(p).for_each(|(a, b)| *a = -b);
                        let (c1, c2) = dots(&neg);
                        c1s.push(c1);
                        c2s.push(c2);
                    }
                }
                // Abscissas (π + atan2(c₂, c₁)) / 2π and their keys, by columns
                // (vectorised; the same values as point by point).
                ss.clear();
                ss.resize(nn, 0.0);
                fast_atan2_slices(c2s, c1s, ss);
                ss.iter_mut().for_each(|s| *s = (PI + *s) / (2.0 * PI));
                let keys = &mut sc.keys;
                keys.clear();
                keys.extend(
                    ss.iter()
                        .enumerate()
                        .map(|(j, &s)| crate::ot::sliced::pack_key(s, j, mask)),
                );
                // Keys are distinct: any sort gives the same order.
                crate::ot::sliced::sort_keys(keys, &mut sc.buf, &mut sc.count);
                let keys = &sc.keys[..];
                let (c1s, c2s, ss) = (&sc.c1[..], &sc.c2[..], &sc.abscissa[..]);
                let abscissa = |p: &[f64]| -> f64 {
                    let (c1, c2) = dots(p);
                    (PI + fast_atan2(c2, c1)) / (2.0 * PI)
                };
                let sorted = &mut sc.sorted;
                sorted.clear();
                sorted.extend(keys.iter().map(|&key| ss[(key & mask) as usize]));
                let sorted = &sorted[..];
                // Targets (sorted abscissas) and the cyclic shift.
                let theta: Vec<f64> = match target {
                    SphereTarget::Uniform => {
                        let alpha = sorted
                            .iter()
                            .enumerate()
                            .map(|(r, &s)| s - (r as f64 + 0.5) / nn as f64)
                            .sum::<f64>()
                            / nn as f64;
                        sorted
                            .iter()
                            .enumerate()
                            .map(|(r, &s)| (r as f64 + 0.5) / nn as f64 + alpha - s)
                            .collect()
                    }
                    SphereTarget::Samples(t) => {
                        let tm = (t.len() / d) as u64;
                        let mut tk: Vec<f64> = (0..nn)
                            .map(|_| {
                                let j = next_below(&mut rng, tm) as usize;
                                let q = &t[j * d..(j + 1) * d];
                                if antipodal && next_f64(&mut rng) < 0.5 {
                                    let neg: Vec<f64> = q.iter().map(|v| -v).collect();
                                    abscissa(&neg)
                                } else {
                                    abscissa(q)
                                }
                            })
                            .collect();
                        tk.sort_unstable_by(f64::total_cmp);
                        let cost = |shift: i64| -> f64 {
                            (0..nn)
                                .map(|r| {
                                    let j = (r as i64 + shift).rem_euclid(nn as i64) as usize;
                                    let dd = circ(sorted[r] - tk[j]);
                                    dd * dd
                                })
                                .sum()
                        };
                        let mean =
                            sorted.iter().zip(&tk).map(|(s, t)| s - t).sum::<f64>() / nn as f64;
                        let k0 = -(mean * nn as f64).round() as i64;
                        let best = (k0 - 3..=k0 + 3)
                            .chain(std::iter::once(0))
                            .map(|sh| (cost(sh), sh))
                            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)))
                            .map_or(0, |b| b.1);
                        (0..nn)
                            .map(|r| {
                                let j = (r as i64 + best).rem_euclid(nn as i64) as usize;
                                let mut dd = tk[j] - sorted[r];
                                dd -= dd.round();
                                dd
                            })
                            .collect()
                    }
                };
                // Per-point tangent vectors θ·(−c₂ e₁ + c₁ e₂) with θ in radians.
                let mut cost = 0.0;
                for (r, &key) in keys.iter().enumerate() {
                    let i = (key & mask) as usize;
                    let mut dt = theta[r];
                    // Wrap to [−½, ½) by branches (`round` is a libm call).
                    if dt >= 0.5 {
                        dt -= 1.0;
                    } else if dt < -0.5 {
                        dt += 1.0;
                    }
                    let ang = 2.0 * PI * dt;
                    cost += ang * ang;
                    let (c1, c2) = (c1s[i], c2s[i]);
                    let o = &mut out[i * d..(i + 1) * d];
                    for q in 0..d {
                        o[q] = ang * (-c2 * e1[q] + c1 * e2[q]);
                    }
                }
                cost
            })
            .collect();
        cancel.check()?;
        let sliced_cost: f64 = costs.iter().sum();
        let aggregate = self.aggregate;
        let step = st.eps;
        let vecs_ref = &st.vecs;
        let max_move = if d == 3 && !antipodal && aggregate == Aggregate::Median {
            // Two points at a time: their medians in the two SIMD lanes.
            st.pts
                .par_chunks_mut(6)
                .enumerate()
                .map_init(
                    || vec![0.0; 6 * m],
                    |v, (c, pp)| {
                        if cancel.is_set() {
                            return 0.0;
                        }
                        let i = 2 * c;
                        if pp.len() < 6 {
                            for (k, sl) in vecs_ref.iter().enumerate() {
                                v[k * 3..k * 3 + 3].copy_from_slice(&sl[i * 3..i * 3 + 3]);
                            }
                            let mut g = [0.0; 3];
                            geometric_median(&v[..3 * m], 3, &mut g);
                            return exp_step(pp, &mut g, step);
                        }
                        // Row k, coordinate q, point l at v[6k + 2q + l].
                        for (k, sl) in vecs_ref.iter().enumerate() {
                            let (a, o) = (&sl[i * 3..i * 3 + 6], &mut v[k * 6..k * 6 + 6]);
                            o[0] = a[0];
                            o[1] = a[3];
                            o[2] = a[1];
                            o[3] = a[4];
                            o[4] = a[2];
                            o[5] = a[5];
                        }
                        let mut g = [[0.0; 3]; 2];
                        geometric_median3_x2(v, &mut g);
                        let (pa, pb) = pp.split_at_mut(3);
                        let [ga, gb] = &mut g;
                        exp_step(pa, ga, step).max(exp_step(pb, gb, step))
                    },
                )
                .reduce(|| 0.0, f64::max)
        } else {
            st.pts
                .par_chunks_exact_mut(d)
                .enumerate()
                .map_init(
                    || {
                        (
                            vec![0.0; d],
                            vec![0.0; if antipodal { 2 * m * d } else { m * d }],
                        )
                    },
                    |(g, v), (i, p)| {
                        if cancel.is_set() {
                            return 0.0;
                        }
                        // Gather this point's per-slice vectors (and, in P^{d−1},
                        // the negated vectors of its antipode).
                        for (k, sl) in vecs_ref.iter().enumerate() {
                            if d == 3 {
                                // Three loads and stores, not a memcpy call.
                                let (a, o) = (&sl[i * 3..i * 3 + 3], &mut v[k * 3..k * 3 + 3]);
                                o[0] = a[0];
                                o[1] = a[1];
                                o[2] = a[2];
                            } else {
                                v[k * d..(k + 1) * d].copy_from_slice(&sl[i * d..(i + 1) * d]);
                            }
                            if antipodal {
                                let a = &sl[(i + n) * d..(i + n + 1) * d];
                                for q in 0..d {
                                    v[(m + k) * d + q] = -a[q];
                                }
                            }
                        }
                        let (g, v) = (&mut g[..], &v[..]);
                        match aggregate {
                            Aggregate::Median => geometric_median(v, d, g),
                            Aggregate::Mean => {
                                g.iter_mut().for_each(|x| *x = 0.0);
                                let rows = (v.len() / d) as f64;
                                for row in v.chunks_exact(d) {
                                    g.iter_mut().zip(row).for_each(|(a, b)| *a += b / rows);
                                }
                            }
                        }
                        // Keep the step tangent, then Exp_x(step · g).
                        exp_step(p, g, step)
                    },
                )
                .reduce(|| 0.0, f64::max)
        };
        // A set `cancel` skipped the remaining points.
        cancel.check()?;
        st.eps *= 0.999;
        st.max_move = max_move;
        Ok(StepOutcome::running(sliced_cost / (nn as f64 * m as f64)))
    }
    fn finish(&self, st: SphereSotState, run: &Run) -> (PointSet, SphereSotReport) {
        let report = SphereSotReport {
            iterations: run.iterations,
            cost: run.energy,
            max_move: st.max_move,
        };
        (
            PointSet {
                data: st.pts,
                dim: self.dim,
                domain: Iterative::domain(self),
            },
            report,
        )
    }
    fn empty_report(&self) -> SphereSotReport {
        SphereSotReport {
            iterations: 0,
            cost: 0.0,
            max_move: 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paired_geometric_median_is_the_scalar_one_bit_for_bit() {
        let mut rng = Seed(9).rng(Stream::Start, 0);
        for case in 0..400 {
            let k = [1, 2, 3, 7, 32, 33][case % 6];
            let mut rows = [vec![0.0; 3 * k], vec![0.0; 3 * k]];
            for (l, r) in rows.iter_mut().enumerate() {
                let scale = if case % 7 == 3 && l == 1 { 0.0 } else { 1e-3 };
                for x in r.iter_mut() {
                    *x = scale * (2.0 * next_f64(&mut rng) - 1.0);
                }
                if case % 5 == 2 {
                    // Repeated rows: distances at the floor.
                    let first = [r[0], r[1], r[2]];
                    for row in r.chunks_exact_mut(3) {
                        row.copy_from_slice(&first);
                    }
                }
            }
            let mut v = vec![0.0; 6 * k];
            for j in 0..3 * k {
                v[2 * j] = rows[0][j];
                v[2 * j + 1] = rows[1][j];
            }
            let mut got = [[0.0; 3]; 2];
            geometric_median3_x2(&v, &mut got);
            for (l, r) in rows.iter().enumerate() {
                let mut want = [0.0; 3];
                geometric_median(r, 3, &mut want);
                for q in 0..3 {
                    assert_eq!(
                        got[l][q].to_bits(),
                        want[q].to_bits(),
                        "case {case} lane {l}"
                    );
                }
            }
        }
    }

    #[test]
    fn fast_atan2_slices_is_fast_atan2_bit_for_bit() {
        let mut rng = Seed(5).rng(Stream::Start, 0);
        let (mut ys, mut xs) = (Vec::new(), Vec::new());
        for i in 0..20000 {
            let (u, v) = (next_f64(&mut rng), next_f64(&mut rng));
            let (y, x) = match i % 8 {
                0 => (0.0, 2.0 * v - 1.0),
                1 => (2.0 * u - 1.0, -0.0),
                2 => (u, u),
                3 => (-u, u),
                4 => (u * 1e-300, -v),
                _ => (2.0 * u - 1.0, 2.0 * v - 1.0),
            };
            ys.push(y);
            xs.push(x);
        }
        for (y, x) in [(0.0, 0.0), (-0.0, 0.0), (0.0, -0.0), (-0.0, -0.0)] {
            ys.push(y);
            xs.push(x);
        }
        let mut out = vec![0.0; ys.len()];
        fast_atan2_slices(&ys, &xs, &mut out);
        for ((&y, &x), &o) in ys.iter().zip(&xs).zip(&out) {
            assert_eq!(o.to_bits(), fast_atan2(y, x).to_bits(), "({y}, {x})");
        }
    }

    #[test]
    fn fast_atan2_matches_libm() {
        let mut worst: f64 = 0.0;
        for i in 0..20000 {
            let a = -PI + 2.0 * PI * (i as f64 + 0.37) / 20000.0;
            for r in [1e-300, 1e-8, 0.5, 1.0, 3e7] {
                let (y, x) = (r * a.sin(), r * a.cos());
                worst = worst.max((fast_atan2(y, x) - y.atan2(x)).abs());
            }
        }
        assert!(worst < 2e-11, "worst error {worst}");
        for (y, x) in [
            (0.0, 1.0),
            (0.0, -1.0),
            (1.0, 0.0),
            (-1.0, 0.0),
            (-0.0, -1.0),
            (0.0, 0.0),
        ] {
            assert!(
                (fast_atan2(y, x) - f64::atan2(y, x)).abs() < 1e-15,
                "({y}, {x})"
            );
        }
    }
}
