//! Poisson-disk sampling in any dimension: Bridson's algorithm and dart throwing.
//!
//! Every pair of points is at least `radius` apart (Euclidean in the cube,
//! or on the torus when `toroidal`).
//! - **Bridson** (2007, "Fast Poisson disk sampling in arbitrary dimensions",
//!   SIGGRAPH sketches): an active list; each active point tries up to
//!   `candidates` uniform points of the annulus [r, 2r] and retires when all
//!   fail. O(n · candidates) with a background grid of cells of side r/√d.
//! - **Dart throwing** (Cook 1986; Lagae, Dutré 2008 §3): uniform candidates
//!   anywhere, kept when no accepted point is closer than r; stops after
//!   `max_failures` consecutive rejections (a bounded loop).
//! - **Maximal** (2D; Ebeida, Patney, Mitchell, Davidson, Knupp, Owens 2011,
//!   "Efficient maximal Poisson-disk sampling", ACM TOG 30(4)): darts thrown
//!   into the active (not yet covered) cells of the background grid, then
//!   every active cell split in four and the children inside one disk
//!   dropped, level after level, until no active cell remains. The result is
//!   maximal: every point of the square is within r of the set (tested on a
//!   fine probe grid). At most 48 levels; leftover cells of side 2^-48 r get
//!   their centre when it is free.
//!
//! `sample(n)` returns exactly n points: with [`PoissonRadius::Auto`] (the
//! default) the radius is lowered until a run holds n points; with a relative radius ρ
//! (`radius = 2ρ r_max(n)`, r_max the densest-packing radius of
//! Lagae–Dutré, see [`crate::metrics::neighbors::packing_radius`]) or an
//! absolute radius, the process runs to saturation and n of its points are
//! kept (a seeded random subset, which keeps the distance bound); fewer than
//! n points fitting is an error that says which ρ was reached.

use crate::cancel::Cancel;
use crate::error::Error;
use crate::metrics::neighbors::packing_radius;
use crate::points::{Domain, PointSet};
use crate::sampler::{check_memory, Sampler, ONE_MINUS_EPSILON};
use crate::seed::{next_below, next_f64, unit_f64, Seed, Stream};
use crate::warp::normal_quantile;
#[cfg(test)]
use rand_core::Rng as _;
use rand_pcg::Pcg64Mcg;

use super::poisson_parallel::{self, PARALLEL_MAX_DIM};

/// The algorithm.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PoissonMethod {
    /// Bridson's active-list algorithm.
    Bridson,
    /// Dart throwing.
    DartThrowing,
    /// Maximal Poisson-disk sampling (Ebeida et al. 2011), 2D: no point of
    /// the domain is farther than the radius from the set.
    Maximal,
    /// Parallel dart throwing over the background grid, dims 1–4 (Wei 2008;
    /// Bowers et al. 2010): rounds of one dart per open cell from per-cell
    /// seeded streams, accepted in a random priority order, with Ebeida's
    /// sub-cell coverage; nearly maximal, the same output on any thread count.
    /// See [`super::poisson_parallel`].
    Parallel,
}

/// How the radius is given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PoissonRadius {
    /// An absolute minimum distance.
    Absolute(f64),
    /// ρ ∈ (0, 1]: the minimum distance is 2ρ·r_max(n, d).
    Relative(f64),
    /// The default: the radius is fitted to n. A run starts at
    /// ρ = [`PoissonDisk::auto_start_rho`] ([`BRIDSON_AUTO_START_RHO_2D`] for
    /// Bridson in 2D, else [`POISSON_AUTO_START_RHO`]); while it holds fewer than n points,
    /// ρ is lowered to the value its count predicts (count ∝ ρ^−d), less 2 %,
    /// and the run is repeated (same seed). Every n gets exactly n points, at
    /// about the largest ρ the method reaches (Bridson in 2D: ≈ 0.73), with
    /// few points dropped by the final subset. Typically one or two runs.
    /// A parallel run stops after the first of its rounds that gives it n
    /// points (its later rounds would add points the subset drops).
    Auto,
}

/// First ρ tried by [`PoissonRadius::Auto`] where no method- and
/// dimension-specific start is known (Bridson in 2D starts at
/// [`BRIDSON_AUTO_START_RHO_2D`], the parallel method at
/// [`PARALLEL_AUTO_START_RHO`]): just above what Bridson (k = 30) reaches in
/// 2D (0.73 to 0.74 for n ≥ 1000, measured over seeds).
pub const POISSON_AUTO_START_RHO: f64 = 0.75;

/// First ρ of [`PoissonRadius::Auto`] for Bridson in 2D: a little below what
/// its saturated runs reach, so that one run holds n points (counts at this ρ,
/// measured over seeds for n = 10^3 to 10^6: 1.010 n to 1.038 n on the torus,
/// 1.013 n to 1.051 n in the square) and about 1 % of them are dropped.
/// Starting at 0.75 made almost every run fall short and repeat itself.
pub const BRIDSON_AUTO_START_RHO_2D: f64 = 0.725;

/// Most runs [`PoissonRadius::Auto`] makes before giving up (each lowers ρ by ≥ 1 %).
const POISSON_AUTO_MAX_RUNS: usize = 200;

/// A Poisson-disk sampler.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoissonDisk {
    dim: usize,
    radius: PoissonRadius,
    method: PoissonMethod,
    candidates: u32,
    max_failures: u32,
    toroidal: bool,
    seed: Seed,
}

/// Largest number of background-grid cells (each holds d doubles: 512 MiB in 2D).
pub const POISSON_MAX_CELLS: usize = 1 << 25;

impl PoissonDisk {
    /// A Poisson-disk sampler; `candidates` is Bridson's k (30 in the paper),
    /// `max_failures` the dart-throwing stop (consecutive rejections).
    ///
    /// # Errors
    /// dim outside 1..=8, radius ≤ 0 or not finite, ρ outside (0, 1],
    /// candidates or max_failures of 0.
    pub fn new(
        dim: usize,
        radius: PoissonRadius,
        method: PoissonMethod,
        candidates: u32,
        max_failures: u32,
        toroidal: bool,
        seed: Seed,
    ) -> Result<Self, Error> {
        if !(1..=8).contains(&dim) {
            return Err(Error::Dim {
                sampler: "poisson_disk",
                dim,
                max: 8,
            });
        }
        match radius {
            PoissonRadius::Absolute(r) if !(r > 0.0 && r.is_finite()) => {
                return Err(Error::param(
                    "radius",
                    format!("{r} is not a positive distance"),
                ))
            }
            PoissonRadius::Relative(rho) if !(rho > 0.0 && rho <= 1.0) => {
                return Err(Error::param("rho", format!("{rho} is outside (0, 1]")))
            }
            _ => {}
        }
        if method == PoissonMethod::Maximal && dim != 2 {
            return Err(Error::param(
                "method",
                format!("maximal Poisson-disk sampling is 2D here, got dim {dim}"),
            ));
        }
        if method == PoissonMethod::Parallel && dim > PARALLEL_MAX_DIM {
            return Err(Error::param(
                "method",
                format!("the parallel method covers dims 1 to {PARALLEL_MAX_DIM}, got dim {dim}"),
            ));
        }
        if candidates == 0 {
            return Err(Error::param("candidates", "candidates must be >= 1, got 0"));
        }
        if max_failures == 0 {
            return Err(Error::param(
                "max_failures",
                "max_failures must be >= 1, got 0",
            ));
        }
        Ok(PoissonDisk {
            dim,
            radius,
            method,
            candidates,
            max_failures,
            toroidal,
            seed,
        })
    }

    /// The minimum distance used for n points.
    ///
    /// # Errors
    /// From [`packing_radius`].
    pub fn distance(&self, n: usize) -> Result<f64, Error> {
        Ok(match self.radius {
            PoissonRadius::Absolute(r) => r,
            PoissonRadius::Relative(rho) => 2.0 * rho * packing_radius(n.max(1), self.dim)?,
            PoissonRadius::Auto => {
                2.0 * self.auto_start_rho() * packing_radius(n.max(1), self.dim)?
            }
        })
    }

    /// Every point of one saturated run at minimum distance `r`.
    ///
    /// # Errors
    /// A grid larger than [`POISSON_MAX_CELLS`].
    pub fn fill(&self, r: f64) -> Result<Vec<f64>, Error> {
        self.fill_with(r, Cancel::NEVER)
    }

    /// As [`PoissonDisk::fill`], polling `cancel` every 4096 bases and
    /// every 2^16 candidates of a base.
    ///
    /// # Errors
    /// As [`PoissonDisk::fill`], and [`Error::Cancelled`].
    pub fn fill_with(&self, r: f64, cancel: Cancel<'_>) -> Result<Vec<f64>, Error> {
        self.fill_enough(r, usize::MAX, cancel)
    }

    /// As [`PoissonDisk::fill_with`]; the parallel method stops after the
    /// first round that brings its run to `enough` points (see
    /// [`poisson_parallel::fill`]), the other methods saturate.
    fn fill_enough(&self, r: f64, enough: usize, cancel: Cancel<'_>) -> Result<Vec<f64>, Error> {
        if self.method == PoissonMethod::Parallel {
            return poisson_parallel::fill(self.dim, r, self.toroidal, self.seed, enough, cancel);
        }
        let mut g = Grid::new(self.dim, r, self.toroidal)?;
        let mut rng = self.seed.rng(Stream::Block, 0);
        match self.method {
            // The plane steps the same generator itself ([`Offsets`]).
            PoissonMethod::Bridson if self.dim == 2 => bridson_2d(
                &mut g,
                self.seed.rng_state(Stream::Block, 0),
                self.candidates,
                cancel,
            )?,
            PoissonMethod::Bridson => bridson(&mut g, &mut rng, self.candidates, cancel)?,
            PoissonMethod::DartThrowing => darts(&mut g, &mut rng, self.max_failures, cancel)?,
            PoissonMethod::Maximal => maximal(&mut g, &mut rng, cancel)?,
            PoissonMethod::Parallel => unreachable!("handled above"),
        }
        Ok(g.pts)
    }
}

/// Background grid: cells of side ≤ r/√d hold at most one point each.
struct Grid {
    dim: usize,
    r2: f64,
    g: usize,
    inv_side: f64,
    toroidal: bool,
    /// Small torus: the neighbourhood would wrap onto itself, so scan all points.
    scan_all: bool,
    /// Cell offsets that can hold a point closer than r, nearest first.
    offsets: Vec<[i64; 8]>,
    /// 2D: the same offsets as flat cell-index deltas, and their reach in cells.
    deltas: Vec<i64>,
    reach: i64,
    /// The coordinates of each cell's point (NaN when empty): one memory
    /// access per neighbour cell instead of two.
    cells: Vec<f64>,
    pts: Vec<f64>,
}

impl Grid {
    fn new(dim: usize, r: f64, toroidal: bool) -> Result<Grid, Error> {
        let g = ((dim as f64).sqrt() / r).ceil().max(1.0);
        let cells = g.powi(dim as i32);
        if cells > POISSON_MAX_CELLS as f64 {
            return Err(Error::param(
                "radius",
                format!("radius {r} in {dim}D needs {cells:.2e} grid cells, over the limit {POISSON_MAX_CELLS}; use a larger radius"),
            ));
        }
        let g = g as usize;
        let side = 1.0 / g as f64;
        let reach = (r / side).ceil() as i64;
        // Offsets whose cells come closer than r to the home cell, sorted by that gap.
        let mut offsets: Vec<(f64, [i64; 8])> = Vec::new();
        let mut off = [0i64; 8];
        for v in off.iter_mut().take(dim) {
            *v = -reach;
        }
        loop {
            let gap: f64 = off[..dim]
                .iter()
                .map(|&o| ((o.abs() - 1).max(0) as f64 * side).powi(2))
                .sum();
            if gap < r * r {
                offsets.push((gap, off));
            }
            let mut k = 0;
            while k < dim {
                off[k] += 1;
                if off[k] <= reach {
                    break;
                }
                off[k] = -reach;
                k += 1;
            }
            if k == dim {
                break;
            }
        }
        offsets.sort_by(|a, b| a.0.total_cmp(&b.0));
        Ok(Grid {
            dim,
            r2: r * r,
            g,
            inv_side: g as f64,
            toroidal,
            scan_all: toroidal && (2 * reach + 1) as usize >= g,
            deltas: offsets
                .iter()
                .map(|(_, o)| o[0] * g as i64 + o[1])
                .collect(),
            reach,
            offsets: offsets.into_iter().map(|(_, o)| o).collect(),
            cells: vec![f64::NAN; cells as usize * dim],
            pts: Vec::new(),
        })
    }

    #[inline]
    fn home(&self, p: &[f64]) -> [i64; 8] {
        let mut c = [0i64; 8];
        for (v, &x) in c.iter_mut().zip(p) {
            *v = ((x * self.inv_side) as i64).min(self.g as i64 - 1);
        }
        c
    }

    #[inline]
    fn index(&self, home: &[i64; 8], off: &[i64; 8]) -> Option<usize> {
        let g = self.g as i64;
        let mut idx = 0usize;
        for k in 0..self.dim {
            let mut v = home[k] + off[k];
            // |off| < g, so one wrap suffices (no integer division).
            if v < 0 || v >= g {
                if !self.toroidal {
                    return None;
                }
                v += if v < 0 { g } else { -g };
            }
            idx = idx * self.g + v as usize;
        }
        Some(idx)
    }

    fn far_enough(&self, p: &[f64]) -> bool {
        if self.scan_all {
            return self
                .pts
                .chunks_exact(self.dim)
                .all(|q| self.d2(p, q) >= self.r2);
        }
        if self.dim == 2 {
            return self.far_enough_2d(p[0], p[1]);
        }
        let home = self.home(p);
        for off in &self.offsets {
            if let Some(idx) = self.index(&home, off) {
                let q = &self.cells[idx * self.dim..(idx + 1) * self.dim];
                // An empty cell holds NaN, whose distance compares false.
                if self.d2(p, q) < self.r2 {
                    return false;
                }
            }
        }
        true
    }

    /// The 2D case unrolled (the hot loop of Bridson in the plane).
    #[inline(always)]
    fn far_enough_2d(&self, x: f64, y: f64) -> bool {
        let g = self.g as i64;
        let hx = ((x * self.inv_side) as i64).min(g - 1);
        let hy = ((y * self.inv_side) as i64).min(g - 1);
        let reach = self.reach;
        if hx >= reach && hx < g - reach && hy >= reach && hy < g - reach {
            // Interior cell: no wrap and no bounds checks; distances need no
            // toroidal fold because every neighbour is within 2r < 1/2.
            let cells = &self.cells;
            if reach == 2 {
                // The 5 × 5 block as 5 runs of 5 contiguous cells, each
                // tested without branches (vectorised); nearest rows first.
                for ox in [0i64, -1, 1, -2, 2] {
                    let at = 2 * ((hx + ox) * g + hy - 2) as usize;
                    let row = &cells[at..at + 10];
                    let mut hit = false;
                    for c in row.chunks_exact(2) {
                        let (dx, dy) = (x - c[0], y - c[1]);
                        hit |= dx * dx + dy * dy < self.r2;
                    }
                    if hit {
                        return false;
                    }
                }
                return true;
            }
            let base = hx * g + hy;
            for &dlt in &self.deltas {
                let idx = 2 * (base + dlt) as usize;
                let (dx, dy) = (x - cells[idx], y - cells[idx + 1]);
                if dx * dx + dy * dy < self.r2 {
                    return false;
                }
            }
            return true;
        }
        for off in &self.offsets {
            let (mut cx, mut cy) = (hx + off[0], hy + off[1]);
            if cx < 0 || cx >= g || cy < 0 || cy >= g {
                if !self.toroidal {
                    continue;
                }
                cx += if cx < 0 {
                    g
                } else if cx >= g {
                    -g
                } else {
                    0
                };
                cy += if cy < 0 {
                    g
                } else if cy >= g {
                    -g
                } else {
                    0
                };
            }
            let idx = 2 * (cx * g + cy) as usize;
            let (qx, qy) = (self.cells[idx], self.cells[idx + 1]);
            let (mut dx, mut dy) = ((x - qx).abs(), (y - qy).abs());
            if self.toroidal {
                dx = dx.min(1.0 - dx);
                dy = dy.min(1.0 - dy);
            }
            // An empty cell holds NaN, whose distance compares false.
            if dx * dx + dy * dy < self.r2 {
                return false;
            }
        }
        true
    }

    #[inline]
    fn d2(&self, p: &[f64], q: &[f64]) -> f64 {
        let mut s = 0.0;
        for (&a, &b) in p.iter().zip(q) {
            let mut d = (a - b).abs();
            if self.toroidal {
                d = d.min(1.0 - d);
            }
            s += d * d;
        }
        s
    }

    fn push(&mut self, p: &[f64]) -> usize {
        let home = self.home(p);
        let idx = self.index(&home, &[0; 8]).expect("points are in the cube");
        self.pts.extend_from_slice(p);
        self.cells[idx * self.dim..(idx + 1) * self.dim].copy_from_slice(p);
        self.pts.len() / self.dim - 1
    }
}

/// Outer-loop rounds between cancellation polls.
const POLL: u32 = 4096;

/// Candidates of one base between cancellation polls (Bridson's k is
/// unbounded: `candidates` up to 2^32 − 1 would run one base for minutes).
const CANDIDATE_POLL: u32 = 1 << 16;

/// Bridson in any dimension but 2 (the plane has [`bridson_2d`]).
fn bridson(g: &mut Grid, rng: &mut Pcg64Mcg, k: u32, cancel: Cancel<'_>) -> Result<(), Error> {
    let d = g.dim;
    let r = g.r2.sqrt();
    let first: Vec<f64> = (0..d).map(|_| next_f64(rng)).collect();
    g.push(&first);
    let mut active = vec![0usize];
    let mut cand = [0.0f64; 8];
    let mut dir = [0.0f64; 8];
    let shell = 2f64.powi(d as i32) - 1.0;
    let mut round = 0u32;
    while !active.is_empty() {
        round = round.wrapping_add(1);
        if round.is_multiple_of(POLL) {
            cancel.check()?;
        }
        let a = next_below(rng, active.len() as u64) as usize;
        let base = active[a];
        let mut placed = false;
        for t in 0..k {
            // A base of a huge k would otherwise run unpolled.
            if t % CANDIDATE_POLL == CANDIDATE_POLL - 1 {
                cancel.check()?;
            }
            // Uniform in the annulus [r, 2r]: for d ≤ 3 by rejection from the
            // cube [−2r, 2r]^d (acceptance 0.59 in 2D, 0.46 in 3D; at most 64
            // tries), otherwise a uniform direction and a radius ∝ s^{d−1}.
            let mut found = false;
            if d <= 3 {
                for _ in 0..64 {
                    let mut q = 0.0;
                    for v in dir.iter_mut().take(d) {
                        *v = (2.0 * next_f64(rng) - 1.0) * 2.0 * r;
                        q += *v * *v;
                    }
                    if q >= r * r && q <= 4.0 * r * r {
                        found = true;
                        break;
                    }
                }
            }
            if !found {
                let mut norm = 0.0;
                for v in dir.iter_mut().take(d) {
                    *v = normal_quantile(next_f64(rng).max(1e-300));
                    norm += *v * *v;
                }
                let t = 1.0 + next_f64(rng) * shell;
                let s = r * t.powf(1.0 / d as f64) / norm.sqrt();
                dir.iter_mut().take(d).for_each(|v| *v *= s);
            }
            let mut inside = true;
            for j in 0..d {
                let mut x = g.pts[base * d + j] + dir[j];
                if g.toroidal {
                    // |dir| ≤ 2r < 1: one wrap suffices.
                    if x < 0.0 {
                        x += 1.0;
                    } else if x >= 1.0 {
                        x -= 1.0;
                    }
                    x = x.min(ONE_MINUS_EPSILON);
                } else if !(0.0..1.0).contains(&x) {
                    inside = false;
                }
                cand[j] = x;
            }
            if inside && g.far_enough(&cand[..d]) {
                let idx = g.push(&cand[..d]);
                active.push(idx);
                placed = true;
                break;
            }
        }
        if !placed {
            active.swap_remove(a);
        }
    }
    Ok(())
}

/// Bridson in the plane: one 64-bit draw gives both 32-bit offsets of a
/// candidate in the square [−2r, 2r)², kept when it falls in the annulus.
///
/// A base that has failed [`GATHER_AFTER`] candidates gathers, once, the
/// points within 3r of itself (every point that can be within r of one of
/// its candidates, which lie within 2r) into a short list, and tests its
/// remaining candidates against that list without branches. A base selection
/// that retires tests all k candidates, so the list replaces most of the
/// 5 × 5-cell neighbourhood tests. The verdicts are those of the grid test
/// (the same distance, formed the same way, over a superset of the points
/// that can be closer than r), so the points are the same.
fn bridson_2d(g: &mut Grid, state: u128, k: u32, cancel: Cancel<'_>) -> Result<(), Error> {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: AVX2 was detected at run time.
        return unsafe { bridson_2d_avx2(g, state, k, cancel) };
    }
    bridson_2d_portable(g, state, k, cancel)
}

/// [`bridson_2d_portable`] compiled for AVX2 (4-wide list tests and
/// gathers; no FMA, so the same arithmetic).
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn bridson_2d_avx2(
    g: &mut Grid,
    state: u128,
    k: u32,
    cancel: Cancel<'_>,
) -> Result<(), Error> {
    bridson_2d_portable(g, state, k, cancel)
}

/// The body of [`bridson_2d`], for any target.
#[inline(always)]
fn bridson_2d_portable(g: &mut Grid, state: u128, k: u32, cancel: Cancel<'_>) -> Result<(), Error> {
    let r = g.r2.sqrt();
    let r2 = g.r2;
    let scale = 4.0 * r / 4_294_967_296.0;
    let mut rng = Box::new(Offsets::new(state, scale, r, r2));
    let first = [unit_f64(rng.next_u64()), unit_f64(rng.next_u64())];
    g.push(&first);
    // The active points by their coordinates: no second (missing) load
    // from the point array per base.
    let mut active = vec![first];
    let mut round = 0u32;
    let gi = g.g as i64;
    // Lists only for bases whose whole 11 × 11 gathering block (±5 cells: 3r
    // is under 4.25 cells of side ≥ r/√2·(1 − r), plus the base's own cell)
    // is inside the grid, which also keeps every candidate on an interior
    // cell (no wrap, no fold: the grid test's plain distance).
    let listed = !g.scan_all && g.reach == 2 && 3.0 * r * g.inv_side < 4.5 && gi > 2 * LIST_REACH;
    // (3r)² with a margin for rounding (offsets, candidates and distances
    // round at ~1e-16 relative): extra points cannot change a verdict.
    let gather2 = 9.0 * r2 * (1.0 + 1e-6);
    let half = gather_rows(1.0 / g.g as f64, gather2);
    let mut xs = [f64::INFINITY; LIST_CAP];
    let mut ys = [f64::INFINITY; LIST_CAP];
    while !active.is_empty() {
        round = round.wrapping_add(1);
        if round.is_multiple_of(POLL) {
            cancel.check()?;
        }
        let a = rng.next_below(active.len() as u64) as usize;
        let [bx, by] = active[a];
        let hx = ((bx * g.inv_side) as i64).min(gi - 1);
        let hy = ((by * g.inv_side) as i64).min(gi - 1);
        let can_list = listed
            && hx >= LIST_REACH
            && hx < gi - LIST_REACH
            && hy >= LIST_REACH
            && hy < gi - LIST_REACH;
        // Entries of the list, rounded up to a multiple of 4 (0: no list yet).
        let mut len = 0usize;
        let mut placed = false;
        for t in 0..k {
            if t % CANDIDATE_POLL == CANDIDATE_POLL - 1 {
                cancel.check()?;
            }
            let (dx, dy) = rng.next_offset();
            let (mut x, mut y) = (bx + dx, by + dy);
            let ok = if len > 0 {
                // An interior base: x and y are inside the cube.
                let mut hit = false;
                for (cx, cy) in xs[..len].chunks_exact(4).zip(ys[..len].chunks_exact(4)) {
                    for j in 0..4 {
                        let (ex, ey) = (x - cx[j], y - cy[j]);
                        hit |= ex * ex + ey * ey < r2;
                    }
                }
                !hit
            } else {
                if g.toroidal {
                    // |offset| ≤ 2r < 1: one wrap suffices.
                    x += if x < 0.0 {
                        1.0
                    } else if x >= 1.0 {
                        -1.0
                    } else {
                        0.0
                    };
                    y += if y < 0.0 {
                        1.0
                    } else if y >= 1.0 {
                        -1.0
                    } else {
                        0.0
                    };
                    x = x.min(ONE_MINUS_EPSILON);
                    y = y.min(ONE_MINUS_EPSILON);
                } else if !((0.0..1.0).contains(&x) && (0.0..1.0).contains(&y)) {
                    continue;
                }
                let ok = if g.scan_all {
                    g.far_enough(&[x, y])
                } else {
                    g.far_enough_2d(x, y)
                };
                if !ok && can_list && t + 1 == GATHER_AFTER {
                    len = gather(g, hx, hy, bx, by, gather2, &half, &mut xs, &mut ys);
                }
                ok
            };
            if ok {
                g.push(&[x, y]);
                active.push([x, y]);
                placed = true;
                break;
            }
        }
        if !placed {
            active.swap_remove(a);
        }
    }
    Ok(())
}

/// Pcg64Mcg's multiplier (rand_pcg `Mcg128Xsl64`).
const PCG_MULTIPLIER: u128 = 0x2360_ED05_1FC6_5DA4_4385_DF64_9FCC_F645;

/// The multiplier to the 4th power: four interleaved chains of the generator.
const PCG_MULTIPLIER_4: u128 = PCG_MULTIPLIER
    .wrapping_mul(PCG_MULTIPLIER)
    .wrapping_mul(PCG_MULTIPLIER)
    .wrapping_mul(PCG_MULTIPLIER);

/// Draws held by [`Offsets`] (a multiple of 64).
const OFFSETS_LEN: usize = 512;

/// Pcg64Mcg's output of a state (XSL-RR).
#[inline]
fn pcg_output(state: u128) -> u64 {
    let rot = (state >> 122) as u32;
    (((state >> 64) as u64) ^ (state as u64)).rotate_right(rot)
}

/// The pinned generator of [`Seed::rng`] (the same draws), stepped in
/// batches of four interleaved chains, with each draw's 2D offset in the
/// square [−2r, 2r)² and whether it falls in the annulus [r, 2r] computed
/// ahead without branches. Bridson's rejection loop ("draw until the offset
/// is in the annulus, at most 64 draws") then reads the next annulus bit
/// instead of branching on every draw.
struct Offsets {
    /// The state of the last draw made (index `end − 1`).
    state: u128,
    pos: usize,
    bits: [u64; OFFSETS_LEN],
    dx: [f64; OFFSETS_LEN],
    dy: [f64; OFFSETS_LEN],
    /// Bit i: draw i falls in the annulus (one spare zero word).
    annulus: [u64; OFFSETS_LEN / 64 + 1],
    scale: f64,
    r: f64,
    /// The squared distance of the grid (not r·r, which may round differently).
    r2: f64,
}

impl Offsets {
    fn new(state: u128, scale: f64, r: f64, r2: f64) -> Self {
        let mut o = Offsets {
            state,
            pos: OFFSETS_LEN,
            bits: [0; OFFSETS_LEN],
            dx: [0.0; OFFSETS_LEN],
            dy: [0.0; OFFSETS_LEN],
            annulus: [0; OFFSETS_LEN / 64 + 1],
            scale,
            r,
            r2,
        };
        o.refill();
        o
    }

    /// Moves the unread draws to the front and makes new ones behind them.
    fn refill(&mut self) {
        let keep = OFFSETS_LEN - self.pos;
        self.bits.copy_within(self.pos.., 0);
        self.dx.copy_within(self.pos.., 0);
        self.dy.copy_within(self.pos.., 0);
        self.pos = 0;
        let mut s = [0u128; 4];
        let mut t = self.state;
        for v in s.iter_mut() {
            t = t.wrapping_mul(PCG_MULTIPLIER);
            *v = t;
        }
        let (scale, two_r) = (self.scale, 2.0 * self.r);
        let mut i = keep;
        while i < OFFSETS_LEN {
            for (j, v) in s.iter_mut().enumerate() {
                if i + j < OFFSETS_LEN {
                    let b = pcg_output(*v);
                    self.bits[i + j] = b;
                    // The offsets of the rejection loop, formed as it forms them.
                    self.dx[i + j] = (b >> 32) as f64 * scale - two_r;
                    self.dy[i + j] = (b & 0xffff_ffff) as f64 * scale - two_r;
                    self.state = *v;
                }
                *v = v.wrapping_mul(PCG_MULTIPLIER_4);
            }
            i += 4;
        }
        let (r2, r4) = (self.r2, 4.0 * self.r2);
        for (w, word) in self.annulus[..OFFSETS_LEN / 64].iter_mut().enumerate() {
            let mut m = 0u64;
            for t in 0..64 {
                let (dx, dy) = (self.dx[64 * w + t], self.dy[64 * w + t]);
                let q = dx * dx + dy * dy;
                m |= u64::from(q >= r2 && q <= r4) << t;
            }
            *word = m;
        }
    }

    /// The next draw, as `Pcg64Mcg::next_u64`.
    #[inline]
    fn next_u64(&mut self) -> u64 {
        if self.pos == OFFSETS_LEN {
            self.refill();
        }
        self.pos += 1;
        self.bits[self.pos - 1]
    }

    /// As [`crate::seed::next_below`].
    #[inline]
    fn next_below(&mut self, bound: u64) -> u64 {
        debug_assert!(bound > 0);
        let threshold = bound.wrapping_neg() % bound;
        loop {
            let m = (self.next_u64() as u128) * (bound as u128);
            if (m as u64) >= threshold {
                return (m >> 64) as u64;
            }
        }
    }

    /// The offset of the first of the next draws in the annulus, the 64th
    /// draw when none of 64 is; consumes the draws up to it.
    #[inline]
    fn next_offset(&mut self) -> (f64, f64) {
        if self.pos + 64 > OFFSETS_LEN {
            self.refill();
        }
        let (w, sh) = (self.pos / 64, self.pos % 64);
        let mut window = self.annulus[w] >> sh;
        if sh > 0 {
            window |= self.annulus[w + 1] << (64 - sh);
        }
        let j = self.pos
            + if window != 0 {
                window.trailing_zeros() as usize
            } else {
                63
            };
        self.pos = j + 1;
        (self.dx[j], self.dy[j])
    }
}

/// Failed candidates after which a base gathers its neighbour list.
const GATHER_AFTER: u32 = 3;

/// Cells gathered on each side of the base's cell.
const LIST_REACH: i64 = 5;

/// Rows of the gathering block.
const LIST_ROWS: usize = (2 * LIST_REACH + 1) as usize;

/// Room for every cell of the gathering block plus the padding to 4.
const LIST_CAP: usize = LIST_ROWS * LIST_ROWS + 4;

/// The points of the cells around cell (hx, hy) (row `ox` spans
/// `half[ox + LIST_REACH]` cells each side) whose squared distance to
/// (bx, by) is under `lim`, into `xs`/`ys` (branch-free compaction), padded
/// with infinities to a multiple of 4; returns that length, at least 4.
/// **Precondition:** the block is inside the grid.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn gather(
    g: &Grid,
    hx: i64,
    hy: i64,
    bx: f64,
    by: f64,
    lim: f64,
    half: &[i64; LIST_ROWS],
    xs: &mut [f64; LIST_CAP],
    ys: &mut [f64; LIST_CAP],
) -> usize {
    let gi = g.g as i64;
    let mut m = 0usize;
    for (ox, &h) in (-LIST_REACH..=LIST_REACH).zip(half) {
        if h < 0 {
            continue;
        }
        let at = 2 * ((hx + ox) * gi + hy - h) as usize;
        let row = &g.cells[at..at + 2 * (2 * h as usize + 1)];
        for c in row.chunks_exact(2) {
            let (ex, ey) = (c[0] - bx, c[1] - by);
            // An empty cell holds NaN, whose distance compares false.
            let keep = ex * ex + ey * ey < lim;
            xs[m] = c[0];
            ys[m] = c[1];
            m += usize::from(keep);
        }
    }
    let len = (m.max(1) + 3) & !3;
    xs[m..len].fill(f64::INFINITY);
    ys[m..len].fill(f64::INFINITY);
    len
}

/// Per row of the gathering block, how many cells each side of the base's
/// column can hold a point within √lim of a point of the base's cell (the
/// gap between the cells, per axis (|offset| − 1)·side, under √lim); −1: none.
fn gather_rows(side: f64, lim: f64) -> [i64; LIST_ROWS] {
    let gap = |o: i64| ((o.abs() - 1).max(0) as f64 * side).powi(2);
    let mut half = [-1i64; LIST_ROWS];
    for (ox, h) in (-LIST_REACH..=LIST_REACH).zip(half.iter_mut()) {
        for oy in 0..=LIST_REACH {
            if gap(ox) + gap(oy) < lim {
                *h = oy;
            }
        }
    }
    half
}

/// [`bridson_2d`] as it was before the batched draws and the per-base
/// neighbour lists, on the `Pcg64Mcg` of [`Seed::rng`] (kept as the test
/// oracle: the fast loop must match it bit for bit).
#[cfg(test)]
fn bridson_2d_reference(
    g: &mut Grid,
    rng: &mut Pcg64Mcg,
    k: u32,
    cancel: Cancel<'_>,
) -> Result<(), Error> {
    let r = g.r2.sqrt();
    let (r2, r4) = (g.r2, 4.0 * g.r2);
    let scale = 4.0 * r / 4_294_967_296.0;
    let first = [next_f64(rng), next_f64(rng)];
    g.push(&first);
    let mut active = vec![0usize];
    let mut round = 0u32;
    while !active.is_empty() {
        round = round.wrapping_add(1);
        if round.is_multiple_of(POLL) {
            cancel.check()?;
        }
        let a = next_below(rng, active.len() as u64) as usize;
        let base = active[a];
        let (bx, by) = (g.pts[2 * base], g.pts[2 * base + 1]);
        let mut placed = false;
        for _ in 0..k {
            let (mut dx, mut dy);
            let mut tries = 0;
            loop {
                let bits = rng.next_u64();
                dx = (bits >> 32) as f64 * scale - 2.0 * r;
                dy = (bits & 0xffff_ffff) as f64 * scale - 2.0 * r;
                let q = dx * dx + dy * dy;
                tries += 1;
                if (q >= r2 && q <= r4) || tries == 64 {
                    break;
                }
            }
            let (mut x, mut y) = (bx + dx, by + dy);
            if g.toroidal {
                // |offset| ≤ 2r < 1: one wrap suffices.
                x += if x < 0.0 {
                    1.0
                } else if x >= 1.0 {
                    -1.0
                } else {
                    0.0
                };
                y += if y < 0.0 {
                    1.0
                } else if y >= 1.0 {
                    -1.0
                } else {
                    0.0
                };
                x = x.min(ONE_MINUS_EPSILON);
                y = y.min(ONE_MINUS_EPSILON);
            } else if !((0.0..1.0).contains(&x) && (0.0..1.0).contains(&y)) {
                continue;
            }
            let ok = if g.scan_all {
                g.far_enough(&[x, y])
            } else {
                g.far_enough_2d(x, y)
            };
            if ok {
                let idx = g.push(&[x, y]);
                active.push(idx);
                placed = true;
                break;
            }
        }
        if !placed {
            active.swap_remove(a);
        }
    }
    Ok(())
}

fn darts(
    g: &mut Grid,
    rng: &mut Pcg64Mcg,
    max_failures: u32,
    cancel: Cancel<'_>,
) -> Result<(), Error> {
    let d = g.dim;
    let mut cand = vec![0.0; d];
    let mut fails = 0;
    let mut round = 0u32;
    while fails < max_failures {
        round = round.wrapping_add(1);
        if round.is_multiple_of(POLL) {
            cancel.check()?;
        }
        for v in cand.iter_mut() {
            *v = next_f64(rng);
        }
        if g.far_enough(&cand) {
            g.push(&cand);
            fails = 0;
        } else {
            fails += 1;
        }
    }
    Ok(())
}

/// Ebeida et al.'s two-phase maximal sampling in 2D.
fn maximal(g: &mut Grid, rng: &mut Pcg64Mcg, cancel: Cancel<'_>) -> Result<(), Error> {
    assert_eq!(g.dim, 2, "maximal Poisson-disk sampling is 2D");
    let r2 = g.r2;
    let base = 1.0 / g.g as f64;
    // Active cells: (x0, y0) lower corners at the current side length.
    let mut side = base;
    let mut active: Vec<(f64, f64)> = (0..g.g * g.g)
        .map(|c| ((c % g.g) as f64 * base, (c / g.g) as f64 * base))
        .collect();
    // Whether the square [x0, x0+s]² lies inside one disk: its four corners
    // are within r of one point (a disk is convex). Only points near it matter.
    let covered = |g: &Grid, x0: f64, y0: f64, s: f64| -> bool {
        let corners = [[x0, y0], [x0 + s, y0], [x0, y0 + s], [x0 + s, y0 + s]];
        let c = [
            (x0 + s / 2.0).min(ONE_MINUS_EPSILON),
            (y0 + s / 2.0).min(ONE_MINUS_EPSILON),
        ];
        let home = g.home(&c);
        g.offsets.iter().any(|off| {
            g.index(&home, off).is_some_and(|idx| {
                let q = &g.cells[2 * idx..2 * idx + 2];
                !q[0].is_nan() && corners.iter().all(|p| g.d2(p, q) < r2)
            })
        })
    };
    for level in 0..48 {
        // Dart phase: as many darts as active cells, each in a random active cell.
        let darts = active.len();
        for t in 0..darts {
            if t % POLL as usize == 0 {
                cancel.check()?;
            }
            let (x0, y0) = active[next_below(rng, active.len() as u64) as usize];
            let p = [
                (x0 + side * next_f64(rng)).min(ONE_MINUS_EPSILON),
                (y0 + side * next_f64(rng)).min(ONE_MINUS_EPSILON),
            ];
            if g.far_enough(&p) {
                g.push(&p);
            }
        }
        // Refinement: keep the children not inside a disk.
        let half = side / 2.0;
        let mut next = Vec::with_capacity(active.len() * 2);
        for (t, &(x0, y0)) in active.iter().enumerate() {
            if t % POLL as usize == 0 {
                cancel.check()?;
            }
            if covered(g, x0, y0, side) {
                continue;
            }
            for (dx, dy) in [(0.0, 0.0), (half, 0.0), (0.0, half), (half, half)] {
                if !covered(g, x0 + dx, y0 + dy, half) {
                    next.push((x0 + dx, y0 + dy));
                }
            }
        }
        active = next;
        side = half;
        if active.is_empty() {
            return Ok(());
        }
        if level == 47 {
            for &(x0, y0) in &active {
                let p = [
                    (x0 + side / 2.0).min(ONE_MINUS_EPSILON),
                    (y0 + side / 2.0).min(ONE_MINUS_EPSILON),
                ];
                if g.far_enough(&p) {
                    g.push(&p);
                }
            }
        }
    }
    Ok(())
}

impl PoissonDisk {
    /// The first ρ of [`PoissonRadius::Auto`]: [`BRIDSON_AUTO_START_RHO_2D`]
    /// for Bridson in 2D, [`PARALLEL_AUTO_START_RHO`] of the dimension for the
    /// parallel method, otherwise [`POISSON_AUTO_START_RHO`].
    pub fn auto_start_rho(&self) -> f64 {
        match self.method {
            PoissonMethod::Parallel => PARALLEL_AUTO_START_RHO[self.dim],
            PoissonMethod::Bridson if self.dim == 2 => BRIDSON_AUTO_START_RHO_2D,
            _ => POISSON_AUTO_START_RHO,
        }
    }
}

/// First ρ of [`PoissonRadius::Auto`] for the parallel method, by dimension
/// (index 1..=4): a little below what its saturated runs reach (measured over
/// seeds), so one run usually holds n points and few are dropped.
pub const PARALLEL_AUTO_START_RHO: [f64; 5] = [0.0, 0.72, 0.75, 0.76, 0.7];

impl Sampler for PoissonDisk {
    fn dim(&self) -> usize {
        self.dim
    }
    fn name(&self) -> &'static str {
        "poisson_disk"
    }
    fn sample(&self, n: usize) -> Result<PointSet, Error> {
        self.sample_with(n, Cancel::NEVER)
    }
}

impl PoissonDisk {
    /// The memory model: the bytes a run for `n` points needs at its peak.
    /// The background grid (`⌈√d / r⌉^d` cells of `8d` bytes, at most
    /// [`POISSON_MAX_CELLS`]); the points of a saturated fill, at most the
    /// cells and at most as many as disks of radius r/2 fit, counted twice
    /// (the growing buffer, and the previous fill while the default radius
    /// is fitted) with the active list (8d + 8d + 16 bytes a point); the
    /// selection order (8 bytes a point); the n output points (8d).
    ///
    /// # Errors
    /// From [`PoissonDisk::distance`].
    pub fn memory_bytes(&self, n: usize) -> Result<u128, Error> {
        let d = self.dim;
        let r = self.distance(n)?;
        if self.method == PoissonMethod::Parallel {
            // The run's grids, the previous fill while the radius is fitted
            // (at most a point a cell), the selection order and the output.
            let g = ((d as f64).sqrt() / r).ceil().max(1.0);
            let cells = g.powi(d as i32).min(POISSON_MAX_CELLS as f64 * 2.0) as u128;
            let (d, n) = (d as u128, n as u128);
            return Ok(poisson_parallel::memory_bytes(self.dim, r)
                + cells * 8 * d
                + cells * 8
                + n * 8 * d);
        }
        let g = ((d as f64).sqrt() / r).ceil().max(1.0);
        let cells = g.powi(d as i32).min(POISSON_MAX_CELLS as f64 * 2.0);
        // Disjoint balls of radius r/2 centred in [0, 1]^d fit in (1 + r)^d.
        let fit = (1.0 + r).powi(d as i32) / (r / 2.0).powi(d as i32)
            * packing_radius(1, d)?.powi(d as i32);
        let pts = fit.min(cells).max(n as f64);
        let (d, n) = (d as u128, n as u128);
        Ok(cells as u128 * 8 * d + pts as u128 * (16 * d + 16 + 8) + n * 8 * d)
    }

    /// As [`Sampler::sample`], polling `cancel` every 4096 candidates.
    ///
    /// # Errors
    /// As [`Sampler::sample`], and [`Error::Cancelled`].
    pub fn sample_with(&self, n: usize, cancel: Cancel<'_>) -> Result<PointSet, Error> {
        let dim = self.dim;
        if n == 0 {
            return Ok(PointSet::empty(dim));
        }
        // A cell of the background grid holds at most one point.
        if n > POISSON_MAX_CELLS {
            return Err(Error::param(
                "n",
                format!(
                    "n = {n} points exceed the {POISSON_MAX_CELLS} a Poisson-disk run can hold"
                ),
            ));
        }
        check_memory(
            "n",
            &|| format!("poisson_disk of n = {n} points in {dim}D"),
            self.memory_bytes(n)?,
        )?;
        let mut r = self.distance(n)?;
        // The default radius needs only n points of a run: a parallel run
        // stops once it has them (the rounds after would add points the
        // subset drops).
        let enough = if self.radius == PoissonRadius::Auto {
            n
        } else {
            usize::MAX
        };
        let mut all = self.fill_enough(r, enough, cancel)?;
        if self.radius == PoissonRadius::Auto {
            let r_max = packing_radius(n, dim)?;
            let mut rho = self.auto_start_rho();
            for _ in 0..POISSON_AUTO_MAX_RUNS {
                let m = all.len() / dim;
                if m >= n {
                    break;
                }
                // Counts scale like ρ^−dim; aim 2 % below the prediction.
                let predicted = rho * (m as f64 / n as f64).powf(1.0 / dim as f64);
                rho = (0.98 * predicted).min(0.99 * rho);
                r = 2.0 * rho * r_max;
                all = self.fill_enough(r, enough, cancel)?;
            }
        }
        let m = all.len() / dim;
        if m < n {
            let rho = (r / 2.0) / packing_radius(n, dim)?;
            return Err(Error::param(
                "n",
                format!("only {m} points fit at distance {r:.4e} (ρ = {rho:.3} for n = {n}); lower the radius or rho"),
            ));
        }
        // A seeded random subset of n points (partial Fisher–Yates), in the order drawn.
        let mut rng = self.seed.rng(Stream::Selection, 0);
        let mut idx: Vec<usize> = (0..m).collect();
        for i in 0..n {
            let j = i + next_below(&mut rng, (m - i) as u64) as usize;
            idx.swap(i, j);
        }
        let mut data = Vec::with_capacity(n * dim);
        for &i in &idx[..n] {
            data.extend_from_slice(&all[i * dim..(i + 1) * dim]);
        }
        Ok(PointSet {
            data,
            dim,
            domain: Domain::UnitCube,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`Offsets`] gives the draws, bounded integers and annulus offsets of
    /// the `Pcg64Mcg` rejection loop it replaces, across refills.
    #[test]
    fn offsets_follow_the_pinned_generator() {
        for seed in 0..4u64 {
            let r = 0.01 + 0.02 * seed as f64;
            let r2 = r * r;
            let scale = 4.0 * r / 4_294_967_296.0;
            let mut rng = Seed(seed).rng(Stream::Block, 0);
            let mut fast = Offsets::new(Seed(seed).rng_state(Stream::Block, 0), scale, r, r2);
            for step in 0..5000u64 {
                match step % 3 {
                    0 => assert_eq!(fast.next_u64(), rng.next_u64()),
                    1 => {
                        let bound = 1 + step * 7919 % 1000;
                        assert_eq!(fast.next_below(bound), next_below(&mut rng, bound));
                    }
                    _ => {
                        let (mut dx, mut dy);
                        let mut tries = 0;
                        loop {
                            let bits = rng.next_u64();
                            dx = (bits >> 32) as f64 * scale - 2.0 * r;
                            dy = (bits & 0xffff_ffff) as f64 * scale - 2.0 * r;
                            let q = dx * dx + dy * dy;
                            tries += 1;
                            if (q >= r2 && q <= 4.0 * r2) || tries == 64 {
                                break;
                            }
                        }
                        let (fx, fy) = fast.next_offset();
                        assert_eq!((fx.to_bits(), fy.to_bits()), (dx.to_bits(), dy.to_bits()));
                    }
                }
            }
        }
    }

    /// The batched, listed Bridson loop in the plane places the points of
    /// the loop it replaces, bit for bit (square and torus, grids from one
    /// that scans every point to ones with interior bases).
    #[test]
    fn bridson_2d_matches_the_reference_loop() {
        for toroidal in [true, false] {
            for (i, &r) in [0.3, 0.07, 0.02, 0.011, 0.004].iter().enumerate() {
                for k in [2u32, 8, 30] {
                    let seed = Seed(i as u64 * 31 + u64::from(k));
                    let mut b = Grid::new(2, r, toroidal).unwrap();
                    bridson_2d_reference(&mut b, &mut seed.rng(Stream::Block, 0), k, Cancel::NEVER)
                        .unwrap();
                    for portable in [false, true] {
                        let mut a = Grid::new(2, r, toroidal).unwrap();
                        let state = seed.rng_state(Stream::Block, 0);
                        if portable {
                            bridson_2d_portable(&mut a, state, k, Cancel::NEVER).unwrap();
                        } else {
                            bridson_2d(&mut a, state, k, Cancel::NEVER).unwrap();
                        }
                        let what = format!("r {r} k {k} toroidal {toroidal} portable {portable}");
                        assert_eq!(a.pts.len(), b.pts.len(), "{what}");
                        assert!(
                            a.pts
                                .iter()
                                .zip(&b.pts)
                                .all(|(x, y)| x.to_bits() == y.to_bits()),
                            "{what}"
                        );
                    }
                }
            }
        }
    }
}
