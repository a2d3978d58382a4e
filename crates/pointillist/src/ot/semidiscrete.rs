//! Semi-discrete optimal transport in 2D: the uniform measure on the unit
//! square (or the unit torus) to `n` points of mass `1/n`, by a damped
//! Newton method on the power-diagram weights.
//!
//! Kitagawa, Mérigot, Thibert 2019, "Convergence of a Newton algorithm for
//! semi-discrete optimal transport", JEMS 21(9), Algorithm 1: with
//! `G(w)_i = area of the power cell of i` and `ν_i = 1/n`, solve
//! `DG(w) d = ν − G(w)` and take the step `w + 2^−l d` for the least `l ≥ 0`
//! with `min_i G_i ≥ ε₀` (`ε₀ = ½ min(min_i G_i(w⁰), min_i ν_i)`) and
//! `‖G − ν‖ ≤ (1 − 2^−(l+1)) ‖G(w) − ν‖`. `DG` is the graph Laplacian of the
//! power diagram with entries `|e_ij| / (2|p_i − p_j|)` (see
//! [`super::power`]); it is singular along constant weights (the gauge), so
//! the system solved is `(DG + α 𝟙𝟙ᵀ) d = ν − G`, whose unique solution
//! has `Σ d = 0` and solves the original one exactly (since `Σ (ν − G) = 0`),
//! by conjugate gradients with a Jacobi preconditioner.
//!
//! The cost of the solution is `W₂² = Σ_i ∫_{cell_i} |x − p_i|² dx`, exact
//! for the uniform density (polygon moments), and the minimal-image
//! distance on the torus.

use super::density::PixelDensity;
use super::power::{check_sites, diagram_into, Diagram, PowerCell};
use crate::cancel::Cancel;
use crate::error::Error;

/// The power cells into `out`, with the density's moments when there is one.
fn diagram(
    sites: &[[f64; 2]],
    w: &[f64],
    periodic: bool,
    density: Option<&PixelDensity>,
    cancel: Cancel<'_>,
    out: &mut Diagram,
) -> Result<(), Error> {
    diagram_into(sites, w, periodic, cancel, out)?;
    if let Some(d) = density {
        cancel.check()?;
        d.weigh_diagram(sites, out, periodic);
    }
    Ok(())
}

/// Options of the Newton solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SdotOptions {
    /// Periodic (the unit torus) or the unit square.
    pub periodic: bool,
    /// Stop once every cell's area is within `tolerance · (1/n)` of `1/n`.
    pub tolerance: f64,
    /// At most this many Newton steps.
    pub max_steps: u32,
}

impl Default for SdotOptions {
    fn default() -> Self {
        SdotOptions {
            periodic: true,
            tolerance: 1e-10,
            max_steps: 100,
        }
    }
}

/// A semi-discrete transport solution.
#[derive(Debug, Clone, PartialEq)]
pub struct SdotSolution {
    /// The power weights (gauge: as started, Newton steps have zero sum).
    pub weights: Vec<f64>,
    /// The power cells at those weights.
    pub cells: Vec<PowerCell>,
    /// `Σ ∫_cell |x − p_i|² dx`: W₂² between the uniform measure and the
    /// points (each of mass 1/n) once converged.
    pub cost: f64,
    /// Newton steps taken.
    pub newton_steps: u32,
    /// Step halvings (damping) over all Newton steps.
    pub halvings: u32,
    /// Conjugate-gradient iterations over all Newton steps.
    pub cg_iterations: u64,
    /// `max_i |n · area_i − 1|` at the end.
    pub max_error: f64,
    /// Whether `max_error ≤ tolerance`.
    pub converged: bool,
}

/// The solution with the cells in flat arrays (what [`SdotSolution`] holds
/// as [`PowerCell`]s).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct FlatSolution {
    pub(crate) weights: Vec<f64>,
    pub(crate) diagram: Diagram,
    pub(crate) cost: f64,
    pub(crate) newton_steps: u32,
    pub(crate) halvings: u32,
    pub(crate) cg_iterations: u64,
    pub(crate) max_error: f64,
    pub(crate) converged: bool,
}

impl FlatSolution {
    fn into_solution(self) -> SdotSolution {
        SdotSolution {
            cells: self.diagram.to_cells(),
            weights: self.weights,
            cost: self.cost,
            newton_steps: self.newton_steps,
            halvings: self.halvings,
            cg_iterations: self.cg_iterations,
            max_error: self.max_error,
            converged: self.converged,
        }
    }
}

fn errors(cells: &Diagram, nu: f64) -> (f64, f64, f64) {
    let (mut l2, mut max, mut min_area) = (0.0, 0.0f64, f64::INFINITY);
    for &area in &cells.area {
        let e = area - nu;
        l2 += e * e;
        max = max.max(e.abs() / nu);
        min_area = min_area.min(area);
    }
    (l2.sqrt(), max, min_area)
}

/// Solves `(L + α 𝟙𝟙ᵀ) d = b` (Jacobi-preconditioned CG) to a relative
/// residual `rtol`; returns the iterations taken.
fn solve_laplacian(
    cells: &Diagram,
    b: &[f64],
    d: &mut [f64],
    rtol: f64,
    cancel: Cancel<'_>,
) -> Result<u64, Error> {
    let n = cells.len();
    // The Laplacian in CSR form (off-diagonal entries; the diagonal apart).
    let mut rows = Vec::with_capacity(n + 1);
    rows.push(0u32);
    let mut cols: Vec<u32> = Vec::new();
    let mut vals: Vec<f64> = Vec::new();
    let mut diag = Vec::with_capacity(n);
    for i in 0..n {
        let mut s = 0.0;
        for &(j, h) in cells.edges_of(i) {
            cols.push(j);
            vals.push(h);
            s += h;
        }
        diag.push(s);
        rows.push(cols.len() as u32);
    }
    let alpha = diag.iter().sum::<f64>() / (n as f64 * n as f64);
    let apply = |x: &[f64], out: &mut [f64]| {
        let s: f64 = alpha * x.iter().sum::<f64>();
        for i in 0..n {
            let (lo, hi) = (rows[i] as usize, rows[i + 1] as usize);
            let mut v = diag[i] * x[i] + s;
            for (&j, &h) in cols[lo..hi].iter().zip(&vals[lo..hi]) {
                v -= h * x[j as usize];
            }
            out[i] = v;
        }
    };
    let pre: Vec<f64> = diag
        .iter()
        .map(|&g| 1.0 / (g + alpha).max(1e-300))
        .collect();
    d.iter_mut().for_each(|v| *v = 0.0);
    let mut r = b.to_vec();
    let mut z: Vec<f64> = r.iter().zip(&pre).map(|(a, p)| a * p).collect();
    let mut p = z.clone();
    let mut ap = vec![0.0; n];
    let bnorm = b.iter().map(|v| v * v).sum::<f64>().sqrt();
    if bnorm == 0.0 {
        return Ok(0);
    }
    let mut rz: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
    let max_it = (10 * n).clamp(100, 100_000);
    for it in 0..max_it {
        // One iteration is O(n + edges): a few ms at n = 300,000, so every
        // iteration polls (64 between polls took 0.3-1 s to stop there).
        cancel.check()?;
        apply(&p, &mut ap);
        let pap: f64 = p.iter().zip(&ap).map(|(a, b)| a * b).sum();
        if pap <= 0.0 || !pap.is_finite() {
            return Ok(it as u64);
        }
        let a = rz / pap;
        for k in 0..n {
            d[k] += a * p[k];
            r[k] -= a * ap[k];
        }
        let rnorm = r.iter().map(|v| v * v).sum::<f64>().sqrt();
        if rnorm <= rtol * bnorm {
            return Ok(it as u64 + 1);
        }
        for k in 0..n {
            z[k] = r[k] * pre[k];
        }
        let rz2: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
        let beta = rz2 / rz;
        rz = rz2;
        for k in 0..n {
            p[k] = z[k] + beta * p[k];
        }
    }
    Ok(max_it as u64)
}

/// The damped Newton solve from `start` weights (zeros: the Voronoi
/// diagram) to cells of area `1/n` each.
///
/// # Errors
/// No sites, bad sites or weights ([`check_sites`]), a tolerance outside
/// (0, 1), a start with an empty cell (coincident sites at zero weights),
/// [`Error::Cancelled`].
pub fn solve(
    sites: &[[f64; 2]],
    start: Option<&[f64]>,
    opts: &SdotOptions,
    cancel: Cancel<'_>,
) -> Result<SdotSolution, Error> {
    solve_density(sites, start, opts, None, cancel)
}

/// [`solve`] for a piecewise-constant density on pixels (None: uniform):
/// every cell then holds mass 1/n of the normalised density, the cost is
/// `Σ ∫_cell ρ |x − p_i|²`, and a cell of zero mass at the start is refused.
///
/// # Errors
/// As [`solve`].
pub fn solve_density(
    sites: &[[f64; 2]],
    start: Option<&[f64]>,
    opts: &SdotOptions,
    density: Option<&PixelDensity>,
    cancel: Cancel<'_>,
) -> Result<SdotSolution, Error> {
    solve_flat(sites, start, opts, density, cancel).map(FlatSolution::into_solution)
}

/// [`solve_density`] with the cells in flat arrays.
///
/// # Errors
/// As [`solve`].
pub(crate) fn solve_flat(
    sites: &[[f64; 2]],
    start: Option<&[f64]>,
    opts: &SdotOptions,
    density: Option<&PixelDensity>,
    cancel: Cancel<'_>,
) -> Result<FlatSolution, Error> {
    let n = sites.len();
    if n == 0 {
        return Err(Error::param(
            "points",
            "no points; semi-discrete transport needs at least one",
        ));
    }
    if !(opts.tolerance > 0.0 && opts.tolerance < 1.0) {
        return Err(Error::param(
            "tolerance",
            format!("{} is outside (0, 1)", opts.tolerance),
        ));
    }
    let mut w = match start {
        Some(s) => s.to_vec(),
        None => crate::sampler::try_vec("n", &|| format!("n = {n} weights"), n)?,
    };
    if start.is_none() {
        w.resize(n, 0.0);
    }
    check_sites(sites, &w, opts.periodic)?;
    let nu = 1.0 / n as f64;
    let mut cells = Diagram::default();
    diagram(sites, &w, opts.periodic, density, cancel, &mut cells)?;
    let mut c2 = Diagram::default();
    let (mut norm, mut max_err, min_area) = errors(&cells, nu);
    if min_area <= 0.0 {
        let i = cells.area.iter().position(|&a| a <= 0.0).unwrap_or(0);
        return Err(Error::param(
            "points",
            format!(
                "the start leaves point {i} ({}, {}) a cell of no mass; points must be distinct{}{}",
                sites[i][0],
                sites[i][1],
                if start.is_some() {
                    " and start weights must give every cell some area"
                } else {
                    ""
                },
                if density.is_some() {
                    " and every cell must meet the density's support"
                } else {
                    ""
                }
            ),
        ));
    }
    let eps0 = 0.5 * min_area.min(nu);
    let mut out = FlatSolution {
        weights: Vec::new(),
        diagram: Diagram::default(),
        cost: 0.0,
        newton_steps: 0,
        halvings: 0,
        cg_iterations: 0,
        max_error: max_err,
        converged: false,
    };
    let mut d = vec![0.0; n];
    let mut trial = vec![0.0; n];
    while max_err > opts.tolerance && out.newton_steps < opts.max_steps {
        let b: Vec<f64> = cells.area.iter().map(|&a| nu - a).collect();
        // Inexact Newton: the linear solve only needs to be as accurate as the
        // current error (forcing term), keeping the local convergence fast.
        let rtol = (0.1 * max_err).clamp(1e-13, 1e-2);
        out.cg_iterations += solve_laplacian(&cells, &b, &mut d, rtol, cancel)?;
        let mut tau = 1.0;
        let mut accepted = false;
        for _ in 0..40 {
            for k in 0..n {
                trial[k] = w[k] + tau * d[k];
            }
            diagram(sites, &trial, opts.periodic, density, cancel, &mut c2)?;
            let (norm2, max2, min2) = errors(&c2, nu);
            if min2 >= eps0 && norm2 <= (1.0 - 0.5 * tau) * norm {
                std::mem::swap(&mut w, &mut trial);
                std::mem::swap(&mut cells, &mut c2);
                norm = norm2;
                max_err = max2;
                accepted = true;
                break;
            }
            tau *= 0.5;
            out.halvings += 1;
        }
        out.newton_steps += 1;
        if !accepted {
            break; // at the rounding floor: no step decreases the error
        }
    }
    out.cost = cells.second.iter().sum();
    out.max_error = max_err;
    out.converged = max_err <= opts.tolerance;
    out.weights = w;
    out.diagram = cells;
    Ok(out)
}
