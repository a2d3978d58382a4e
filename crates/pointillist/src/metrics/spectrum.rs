//! Power spectra of point sets on the unit torus.
//!
//! The periodogram of `n` points is `P(k) = |Σ_j e^{−2πi k·x_j}|² / n` on the
//! integer frequencies `k ∈ {−K/2, …, K/2 − 1}^d` (cycles per unit length).
//! It is 1 on average for white noise at every k ≠ 0 (PITFALLS: "white
//! noise must average 1"). The DC term `P(0) = n` is **excluded**: the
//! array holds 0 there, and radial averages skip it.
//!
//! The sums are a type-1 non-uniform FFT by Gaussian gridding (Greengard,
//! Lee 2004, "Accelerating the nonuniform fast Fourier transform", SIAM
//! Review 46, §2): oversampling R = 2, a spreading half-width `M_sp` chosen
//! for the requested relative accuracy (`M_sp = ⌈−ln ε · R / (π (R − ½))⌉ + 1`,
//! their eq. 9 and Table 1), FFTs by `rustfft`, and the exact Gaussian
//! deconvolution. Accuracy is the relative l2 error of the Fourier sums
//! (the FINUFFT convention), tested against the direct O(n K^d) sum.

use crate::error::Error;
use crate::points::PointsView;
use rayon::prelude::*;
use rustfft::num_complex::Complex64;
use rustfft::FftPlanner;
use std::f64::consts::PI;

/// How the Fourier sums are computed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum SpectrumMethod {
    /// Non-uniform FFT at the given relative accuracy (default 1e-10).
    Nufft {
        /// Requested relative l2 accuracy of the Fourier sums, in [1e-14, 1e-1].
        tolerance: f64,
    },
    /// The direct sum (exact to rounding), O(n K^d).
    Direct,
    /// NUFFT at 1e-10.
    #[default]
    Auto,
}

/// Options of [`power_spectrum`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpectrumConfig {
    /// Frequencies per axis K (even, 2..=4096 in 2D): k ∈ [−K/2, K/2).
    pub resolution: usize,
    /// How the sums are computed.
    pub method: SpectrumMethod,
}

impl Default for SpectrumConfig {
    fn default() -> Self {
        SpectrumConfig {
            resolution: 256,
            method: SpectrumMethod::Auto,
        }
    }
}

/// A power spectrum on the grid `[−K/2, K/2)^d`, row-major, with the
/// frequency `k` at index `k + K/2` per axis (DC at the centre, value 0).
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    /// Frequencies per axis.
    pub resolution: usize,
    /// Dimension.
    pub dim: usize,
    /// `K^d` periodogram values averaged over the realisations.
    pub power: Vec<f64>,
    /// Number of realisations averaged.
    pub realizations: usize,
}

/// A radial profile: annulus `b` (b = 1, …, K/2 − 1) holds the frequencies
/// with `b − ½ ≤ |k| < b + ½`.
#[derive(Debug, Clone, PartialEq)]
pub struct RadialProfile {
    /// Annulus radii b (cycles per unit length).
    pub radii: Vec<f64>,
    /// Mean power of each annulus.
    pub mean: Vec<f64>,
    /// Anisotropy `10 log10(s² / mean²)` in dB, s² the sample variance over
    /// the annulus (Ulichney 1987). For the average of R white-noise
    /// periodograms the reference level is `−10 log10 R` dB.
    pub anisotropy: Vec<f64>,
    /// Frequencies in each annulus.
    pub counts: Vec<usize>,
}

fn check_config(dim: usize, cfg: &SpectrumConfig) -> Result<(), Error> {
    let k = cfg.resolution;
    let max = match dim {
        1 => 1 << 20,
        2 => 4096,
        3 => 256,
        _ => {
            return Err(Error::param(
                "points",
                format!("spectra are computed for dim 1..=3, got {dim}"),
            ))
        }
    };
    if k < 2 || !k.is_multiple_of(2) || k > max {
        return Err(Error::param(
            "resolution",
            format!("{k} is not an even number in 2..={max} for dim {dim}"),
        ));
    }
    if let SpectrumMethod::Nufft { tolerance } = cfg.method {
        if !(1e-14..=1e-1).contains(&tolerance) {
            return Err(Error::param(
                "tolerance",
                format!("{tolerance} is outside [1e-14, 1e-1]"),
            ));
        }
    }
    Ok(())
}

/// The mean periodogram of one or more point sets (same `dim`).
///
/// # Errors
/// Bad points, no sets, mixed dims, dim > 3, bad resolution or tolerance.
pub fn power_spectrum(sets: &[PointsView<'_>], cfg: &SpectrumConfig) -> Result<Spectrum, Error> {
    if sets.is_empty() {
        return Err(Error::param("points", "need at least one point set"));
    }
    let dim = sets[0].dim;
    for s in sets {
        s.check_unit_cube("power spectrum")?;
        if s.dim != dim {
            return Err(Error::param(
                "points",
                format!("sets of dim {dim} and {} cannot be averaged", s.dim),
            ));
        }
    }
    check_config(dim, cfg)?;
    let k = cfg.resolution;
    let total = k.pow(dim as u32);
    let per_set: Vec<Vec<f64>> = sets
        .par_iter()
        .map(|s| {
            let f = match cfg.method {
                SpectrumMethod::Direct => direct_sums(*s, k),
                SpectrumMethod::Nufft { tolerance } => nufft_sums(*s, k, tolerance),
                SpectrumMethod::Auto => nufft_sums(*s, k, 1e-10),
            };
            let n = s.n() as f64;
            f.iter().map(|c| c.norm_sqr() / n).collect()
        })
        .collect();
    let mut power = vec![0.0; total];
    for p in &per_set {
        for (a, b) in power.iter_mut().zip(p) {
            *a += b;
        }
    }
    let r = sets.len() as f64;
    power.iter_mut().for_each(|v| *v /= r);
    // DC excluded.
    let centre: usize = (0..dim).fold(0, |acc, _| acc * k + k / 2);
    power[centre] = 0.0;
    Ok(Spectrum {
        resolution: k,
        dim,
        power,
        realizations: sets.len(),
    })
}

/// Fourier sums `F(k) = Σ_j e^{−2πi k·x_j}` on the centred grid, directly.
pub fn direct_sums(points: PointsView<'_>, k: usize) -> Vec<Complex64> {
    let dim = points.dim;
    let total = k.pow(dim as u32);
    let half = (k / 2) as f64;
    points
        .data
        .par_chunks(dim * 256)
        .map(|chunk| {
            let mut acc = vec![Complex64::new(0.0, 0.0); total];
            let mut axis = vec![vec![Complex64::new(0.0, 0.0); k]; dim];
            for p in chunk.chunks_exact(dim) {
                for (a, &x) in axis.iter_mut().zip(p) {
                    for (i, v) in a.iter_mut().enumerate() {
                        let f = i as f64 - half;
                        // Reduce f·x mod 1 before the trig for accuracy.
                        let t = (f * x).rem_euclid(1.0);
                        *v = Complex64::from_polar(1.0, -2.0 * PI * t);
                    }
                }
                for (idx, out) in acc.iter_mut().enumerate() {
                    let mut rest = idx;
                    let mut v = Complex64::new(1.0, 0.0);
                    for a in axis.iter().rev() {
                        v *= a[rest % k];
                        rest /= k;
                    }
                    *out += v;
                }
            }
            acc
        })
        .reduce(
            || vec![Complex64::new(0.0, 0.0); total],
            |mut a, b| {
                for (x, y) in a.iter_mut().zip(b) {
                    *x += y;
                }
                a
            },
        )
}

/// Fourier sums by Gaussian gridding (type-1 NUFFT), row-major centred grid.
#[allow(clippy::needless_range_loop)]
pub fn nufft_sums(points: PointsView<'_>, k: usize, tolerance: f64) -> Vec<Complex64> {
    let dim = points.dim;
    const R: f64 = 2.0;
    // One point of margin over eq. 9: the bound is per dimension and adds up.
    let msp = ((-tolerance.ln()) * R / (PI * (R - 0.5))).ceil().max(2.0) as i64 + 1;
    let mr = 2 * k; // oversampled grid per axis
    let kf = k as f64;
    let tau = PI * msp as f64 / (kf * kf * R * (R - 0.5));
    let h = 2.0 * PI / mr as f64;
    let w = (2 * msp) as usize; // grid points per axis touched by a point
    let total = mr.pow(dim as u32);
    // Spread: f_τ(m h) = Σ_j Σ_l exp(−(x_j − m h − 2πl)² / (4τ)).
    let spread_chunk = |chunk: &[f64]| -> Vec<Complex64> {
        let mut grid = vec![Complex64::new(0.0, 0.0); total];
        let mut wts = vec![0.0f64; dim * w];
        let mut base = vec![0i64; dim];
        for p in chunk.chunks_exact(dim) {
            for (a, &u) in p.iter().enumerate() {
                let x = 2.0 * PI * u;
                let m0 = (x / h).floor() as i64 - msp + 1;
                base[a] = m0;
                for t in 0..w {
                    let dx = x - (m0 + t as i64) as f64 * h;
                    wts[a * w + t] = (-dx * dx / (4.0 * tau)).exp();
                }
            }
            match dim {
                1 => {
                    for t in 0..w {
                        let i = (base[0] + t as i64).rem_euclid(mr as i64) as usize;
                        grid[i].re += wts[t];
                    }
                }
                2 => {
                    for t0 in 0..w {
                        let i0 = (base[0] + t0 as i64).rem_euclid(mr as i64) as usize;
                        let w0 = wts[t0];
                        let row = &mut grid[i0 * mr..(i0 + 1) * mr];
                        let start = base[1].rem_euclid(mr as i64) as usize;
                        let wy = &wts[w..2 * w];
                        if start + w <= mr {
                            for (g, &w1) in row[start..start + w].iter_mut().zip(wy) {
                                g.re += w0 * w1;
                            }
                        } else {
                            for (t1, &w1) in wy.iter().enumerate() {
                                row[(start + t1) % mr].re += w0 * w1;
                            }
                        }
                    }
                }
                _ => {
                    for t0 in 0..w {
                        let i0 = (base[0] + t0 as i64).rem_euclid(mr as i64) as usize;
                        for t1 in 0..w {
                            let i1 = (base[1] + t1 as i64).rem_euclid(mr as i64) as usize;
                            let w01 = wts[t0] * wts[w + t1];
                            for t2 in 0..w {
                                let i2 = (base[2] + t2 as i64).rem_euclid(mr as i64) as usize;
                                grid[(i0 * mr + i1) * mr + i2].re += w01 * wts[2 * w + t2];
                            }
                        }
                    }
                }
            }
        }
        grid
    };
    let chunk_pts = (points.n() / rayon::current_num_threads()).max(1024);
    let mut grid = points
        .data
        .par_chunks(dim * chunk_pts)
        .map(spread_chunk)
        .reduce_with(|mut a, b| {
            for (x, y) in a.iter_mut().zip(b) {
                *x += y;
            }
            a
        })
        .unwrap_or_else(|| vec![Complex64::new(0.0, 0.0); total]);
    fft_nd(&mut grid, mr, dim);
    // Deconvolve: F(k) = (sqrt(π/τ))^d e^{|k|² τ} F_τ(k), F_τ = FFT / M_r^d.
    let scale = (PI / tau).sqrt() / mr as f64;
    let half = (k / 2) as i64;
    let deconv: Vec<f64> = (0..k)
        .map(|i| {
            let f = (i as i64 - half) as f64;
            scale * (f * f * tau).exp()
        })
        .collect();
    let src = |i: usize| -> usize { ((i as i64 - half).rem_euclid(mr as i64)) as usize };
    let out_total = k.pow(dim as u32);
    let mut out = vec![Complex64::new(0.0, 0.0); out_total];
    out.par_iter_mut().enumerate().for_each(|(idx, o)| {
        let mut rest = idx;
        let mut gi = 0usize;
        let mut stride = 1usize;
        let mut factor = 1.0;
        for _ in 0..dim {
            let i = rest % k;
            rest /= k;
            gi += src(i) * stride;
            stride *= mr;
            factor *= deconv[i];
        }
        *o = grid[gi] * factor;
    });
    out
}

/// In-place forward FFT of a row-major `m^dim` grid along every axis.
fn fft_nd(grid: &mut [Complex64], m: usize, dim: usize) {
    let mut planner = FftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(m);
    let mut stride = 1;
    for _ in 0..dim {
        if stride == 1 {
            grid.par_chunks_mut(m).for_each(|row| fft.process(row));
        } else {
            // Lines along this axis: gather, transform, scatter (per block).
            let block = stride * m;
            grid.par_chunks_mut(block).for_each(|blk| {
                let mut line = vec![Complex64::new(0.0, 0.0); m];
                for off in 0..stride {
                    for (t, v) in line.iter_mut().enumerate() {
                        *v = blk[off + t * stride];
                    }
                    fft.process(&mut line);
                    for (t, v) in line.iter().enumerate() {
                        blk[off + t * stride] = *v;
                    }
                }
            });
        }
        stride *= m;
    }
}

/// Radial mean and anisotropy of a spectrum (DC skipped).
pub fn radial_profile(s: &Spectrum) -> RadialProfile {
    let k = s.resolution;
    let nb = k / 2;
    let mut sum = vec![0.0; nb];
    let mut sum2 = vec![0.0; nb];
    let mut counts = vec![0usize; nb];
    let half = (k / 2) as i64;
    for (idx, &p) in s.power.iter().enumerate() {
        let mut rest = idx;
        let mut r2 = 0i64;
        for _ in 0..s.dim {
            let f = (rest % k) as i64 - half;
            rest /= k;
            r2 += f * f;
        }
        if r2 == 0 {
            continue;
        }
        let b = ((r2 as f64).sqrt() + 0.5).floor() as usize;
        if b < nb {
            sum[b] += p;
            sum2[b] += p * p;
            counts[b] += 1;
        }
    }
    let mut out = RadialProfile {
        radii: vec![],
        mean: vec![],
        anisotropy: vec![],
        counts: vec![],
    };
    for b in 1..nb {
        let c = counts[b] as f64;
        let mean = sum[b] / c;
        let var = if counts[b] > 1 {
            (sum2[b] - c * mean * mean).max(0.0) / (c - 1.0)
        } else {
            0.0
        };
        out.radii.push(b as f64);
        out.mean.push(mean);
        out.anisotropy.push(10.0 * (var / (mean * mean)).log10());
        out.counts.push(counts[b]);
    }
    out
}

/// An isotropic integrand family on the 2D torus for the variance prediction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RadialIntegrand {
    /// `exp(−|x − c|² / (2σ²))`: `|f̂(ρ)|² = (2πσ²)² e^{−4π²σ²ρ²}`.
    Gaussian {
        /// σ.
        sigma: f64,
    },
    /// The indicator of a disk of radius R: `|f̂(ρ)|² = (R J₁(2πRρ) / ρ)²`.
    Disk {
        /// R.
        radius: f64,
    },
}

/// The variance of the estimator `(1/n) Σ f(x_i)` predicted from the power
/// spectrum (Pilleboue, Singh, Coeurjolly, Kazhdan, Ostromoukhov 2015,
/// "Variance analysis for Monte Carlo integration", eq. 10, in its discrete
/// torus form): `Var = (1/n) Σ_{k≠0} |f̂(k)|² P(k)`. Exact for point sets
/// randomised by a uniform toroidal shift when the grid holds every
/// frequency where `f̂` matters; the tail beyond K/2 is cut. 2D only.
///
/// # Errors
/// A spectrum that is not 2D, or a non-positive σ or radius.
pub fn variance_prediction(
    spectrum: &Spectrum,
    n: usize,
    f: RadialIntegrand,
) -> Result<f64, Error> {
    if spectrum.dim != 2 {
        return Err(Error::param(
            "spectrum",
            format!(
                "the variance prediction is 2D, got a {}D spectrum",
                spectrum.dim
            ),
        ));
    }
    let ok = match f {
        RadialIntegrand::Gaussian { sigma } => sigma > 0.0,
        RadialIntegrand::Disk { radius } => radius > 0.0 && radius <= 0.5,
    };
    if !ok || n == 0 {
        return Err(Error::param(
            "integrand",
            format!("{f:?} needs sigma > 0 or 0 < radius <= 0.5, and n >= 1"),
        ));
    }
    let fhat2 = |rho: f64| -> f64 {
        match f {
            RadialIntegrand::Gaussian { sigma } => {
                (2.0 * PI * sigma * sigma).powi(2)
                    * (-4.0 * PI * PI * sigma * sigma * rho * rho).exp()
            }
            RadialIntegrand::Disk { radius } => {
                (radius * libm::j1(2.0 * PI * radius * rho) / rho).powi(2)
            }
        }
    };
    let k = spectrum.resolution;
    let half = (k / 2) as i64;
    let mut s = 0.0;
    for (idx, &p) in spectrum.power.iter().enumerate() {
        let (a, b) = ((idx / k) as i64 - half, (idx % k) as i64 - half);
        if a == 0 && b == 0 {
            continue;
        }
        s += fhat2(((a * a + b * b) as f64).sqrt()) * p;
    }
    Ok(s / n as f64)
}
