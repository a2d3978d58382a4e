//! Sliced optimal transport directly in the cube: non-uniform targets
//! (samples, e.g. from an image's density: stippling) and projective SOT.
//!
//! The points live in [0, 1)^d. Each iteration solves 1D transports along
//! the directions of several groups: the full space (`slices` random
//! directions; in 2D, angles stratified over [0, π)) and each requested
//! projection (a set of axes, with its own slice count and weight; its
//! directions have zero components off those axes, so the transport acts
//! on that coordinate projection only — Paulin et al. 2020, § 6). Per
//! slice the sorted projections go to the target's sorted 1D positions:
//! for the uniform cube, the exact quantiles F⁻¹((i + ½)/n) of the
//! projected cube (a sum of uniforms); for a target given by samples, n of
//! them drawn per slice with replacement and projected. A point moves by
//! `Σ_g W_g · mean_{s ∈ g}(δ_s θ_s) / Σ_g W_g` and is clamped to the cube.
//! Slices run in parallel and are summed per point in slice order
//! (thread-independent results).

use crate::cancel::Cancel;
use crate::error::Error;
use crate::iterative::{Field, Iterative, Report, Run, StepOutcome};
use crate::metrics::sliced_wasserstein::cube_quantiles_piecewise;
use crate::points::{Domain, PointSet};
use crate::sampler::ONE_MINUS_EPSILON;
use crate::seed::{next_below, next_f64, Seed, Stream};
use rayon::prelude::*;

/// The target measure in the cube.
#[derive(Debug, Clone, PartialEq)]
pub enum CubeTarget {
    /// Uniform on [0, 1]^d.
    Uniform,
    /// Given by samples (row-major, in [0, 1]^d).
    Samples(Vec<f64>),
}

/// A coordinate projection optimised together with the full space.
#[derive(Debug, Clone, PartialEq)]
pub struct Projection {
    /// The axes (distinct, < dim).
    pub axes: Vec<usize>,
    /// Slices per iteration.
    pub slices: usize,
    /// Weight of this group.
    pub weight: f64,
}

/// Sliced OT in the cube.
#[derive(Debug, Clone, PartialEq)]
pub struct CubeSot {
    dim: usize,
    iterations: u32,
    slices: usize,
    projections: Vec<Projection>,
    target: CubeTarget,
    seed: Seed,
}

/// One group of slices: its axes (None: all) and weight.
#[derive(Debug, Clone)]
struct Group {
    axes: Vec<usize>,
    slices: usize,
    weight: f64,
}

impl CubeSot {
    /// `iterations` of `slices` full-space directions (0 for projections
    /// only) plus the `projections`, towards `target`.
    ///
    /// # Errors
    /// dim outside 1..=10 for the uniform target (exact cube quantiles) or
    /// 1..=64 for samples; no slices at all; bad projection axes, slice
    /// counts or weights; target samples of the wrong size, non-finite or
    /// outside the cube.
    pub fn new(
        dim: usize,
        iterations: u32,
        slices: usize,
        projections: Vec<Projection>,
        target: CubeTarget,
        seed: Seed,
    ) -> Result<Self, Error> {
        let max_dim = if target == CubeTarget::Uniform {
            10
        } else {
            64
        };
        if !(1..=max_dim).contains(&dim) {
            return Err(Error::param(
                "dim",
                format!("{dim} is outside 1..={max_dim} for this target (the uniform cube uses exact projected quantiles)"),
            ));
        }
        if slices > 65536 {
            return Err(Error::param("slices", format!("{slices} exceeds 65536")));
        }
        for p in &projections {
            let mut seen = vec![false; dim];
            if p.axes.is_empty()
                || p.axes
                    .iter()
                    .any(|&a| a >= dim || std::mem::replace(&mut seen[a], true))
            {
                return Err(Error::param(
                    "projections",
                    format!("axes {:?} must be distinct and below dim {dim}", p.axes),
                ));
            }
            if p.slices == 0 || p.slices > 65536 || !(p.weight > 0.0 && p.weight.is_finite()) {
                return Err(Error::param(
                    "projections",
                    format!(
                        "axes {:?}: slices must be in 1..=65536 and the weight finite and > 0",
                        p.axes
                    ),
                ));
            }
        }
        if slices == 0 && projections.is_empty() {
            return Err(Error::param(
                "slices",
                "no slices: give slices > 0 or projections",
            ));
        }
        if let CubeTarget::Samples(t) = &target {
            if t.is_empty() || !t.len().is_multiple_of(dim) {
                return Err(Error::param(
                    "target",
                    format!(
                        "target samples need an (m, {dim}) array, got {} values",
                        t.len()
                    ),
                ));
            }
            if t.iter().any(|v| !(0.0..=1.0).contains(v)) {
                return Err(Error::param(
                    "target",
                    "target samples must be finite and in [0, 1]",
                ));
            }
        }
        Ok(CubeSot {
            dim,
            iterations,
            slices,
            projections,
            target,
            seed,
        })
    }

    fn groups(&self) -> Vec<Group> {
        let mut g = Vec::new();
        if self.slices > 0 {
            g.push(Group {
                axes: (0..self.dim).collect(),
                slices: self.slices,
                weight: 1.0,
            });
        }
        for p in &self.projections {
            g.push(Group {
                axes: p.axes.clone(),
                slices: p.slices,
                weight: p.weight,
            });
        }
        g
    }
}

/// What a cube SOT run did. It has no convergence criterion: it runs its
/// budget.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CubeSotReport {
    /// Iterations run.
    pub iterations: u32,
    /// The last iteration's weighted sliced transport cost
    /// `Σ_g (W_g / Σ W) · mean_{s ∈ g} (1/n) Σ_i δ_{s,i}²`: the mean squared
    /// 1D displacement from the projected points to the target's sorted
    /// projections, averaged over each group's slices and weighted by the
    /// groups, before the move, in squared cube side lengths (an estimate of
    /// the weighted SW₂² to the target); NaN when no iteration ran.
    pub cost: f64,
    /// The largest displacement of a point in the last iteration (before
    /// clamping to the cube), in cube side lengths; NaN when no iteration ran.
    pub max_move: f64,
}

impl Report for CubeSotReport {
    fn fields(&self) -> Vec<(&'static str, Field)> {
        vec![
            ("iterations", Field::Count(self.iterations.into())),
            ("cost", Field::Real(self.cost)),
            ("max_move", Field::Real(self.max_move)),
        ]
    }
}

/// Per-thread scratch of a slice: sort keys, sort buffer, bucket counts,
/// sorted targets, and the quantile solver's corners and coefficients.
type CubeScratch = (
    Vec<u64>,
    Vec<u64>,
    Vec<u32>,
    Vec<f64>,
    Vec<(f64, f64)>,
    Vec<f64>,
);

/// The state of a cube SOT run between iterations.
#[derive(Debug, Clone)]
pub struct CubeSotState {
    n: usize,
    pts: Vec<f64>,
    groups: Vec<Group>,
    total_w: f64,
    /// (group, direction) of every slice of an iteration.
    jobs: Vec<(usize, usize)>,
    mask: u64,
    moves: Vec<f64>,
    max_move: f64,
}

impl Iterative for CubeSot {
    type State = CubeSotState;
    type Report = CubeSotReport;
    fn name(&self) -> &'static str {
        "cube_sot"
    }
    fn dim(&self) -> usize {
        self.dim
    }
    fn domain(&self) -> Domain {
        Domain::UnitCube
    }
    fn budget(&self) -> u32 {
        self.iterations
    }
    /// # Errors
    /// n ≥ 2^31.
    fn init(&self, n: usize) -> Result<CubeSotState, Error> {
        super::check_count(n)?;
        let d = self.dim;
        super::check_state(n, d, 2 * n as u128 * d as u128)?;
        let mut pts = vec![0.0; n * d];
        {
            let mut rng = self.seed.rng(Stream::Start, 0);
            match &self.target {
                CubeTarget::Uniform => pts.iter_mut().for_each(|v| *v = next_f64(&mut rng)),
                CubeTarget::Samples(t) => {
                    let m = (t.len() / d) as u64;
                    for p in pts.chunks_exact_mut(d) {
                        let j = next_below(&mut rng, m) as usize;
                        p.copy_from_slice(&t[j * d..(j + 1) * d]);
                    }
                }
            }
        }
        let groups = self.groups();
        let total_w: f64 = groups.iter().map(|g| g.weight).sum();
        let jobs: Vec<(usize, usize)> = groups
            .iter()
            .enumerate()
            .flat_map(|(gi, g)| (0..g.slices).map(move |k| (gi, k)))
            .collect();
        Ok(CubeSotState {
            n,
            pts,
            groups,
            total_w,
            jobs,
            mask: (n.max(2) as u64).next_power_of_two() - 1,
            moves: vec![0.0; n * d],
            max_move: f64::NAN,
        })
    }
    fn step(
        &self,
        st: &mut CubeSotState,
        iteration: u32,
        cancel: Cancel<'_>,
    ) -> Result<StepOutcome, Error> {
        let (n, d, mask, it) = (st.n, self.dim, st.mask, iteration);
        let pts_ref = &st.pts;
        let groups = &st.groups;
        // A set `cancel` skips the remaining slices (checked below).
        let results: Vec<(Vec<f64>, Vec<f64>, f64)> = st
            .jobs
            .par_iter()
            .map_init(
                || -> CubeScratch {
                    (
                        Vec::new(),
                        Vec::new(),
                        Vec::new(),
                        Vec::new(),
                        Vec::new(),
                        Vec::new(),
                    )
                },
                |(keys, buf, count, targets, corners, coef): &mut CubeScratch, &(gi, k)| {
                    if cancel.is_set() {
                        return (Vec::new(), Vec::new(), 0.0);
                    }
                    let g = &groups[gi];
                    let mut rng = self.seed.rng(
                        Stream::Iteration,
                        (u64::from(it) << 24) | ((gi as u64) << 16) | k as u64,
                    );
                    let mut th = vec![0.0; d];
                    if g.axes.len() == 1 {
                        th[g.axes[0]] = 1.0;
                    } else if g.axes.len() == 2 {
                        let u = next_f64(&mut rng);
                        let a = std::f64::consts::PI * (k as f64 + u) / g.slices as f64;
                        th[g.axes[0]] = a.cos();
                        th[g.axes[1]] = a.sin();
                    } else {
                        let mut n2 = 0.0;
                        while n2 < 1e-24 {
                            n2 = 0.0;
                            for &ax in &g.axes {
                                th[ax] =
                                    crate::warp::normal_quantile(next_f64(&mut rng).max(1e-300));
                                n2 += th[ax] * th[ax];
                            }
                        }
                        let inv = 1.0 / n2.sqrt();
                        th.iter_mut().for_each(|v| *v *= inv);
                    }
                    let proj: Vec<f64> = pts_ref
                        .chunks_exact(d)
                        .map(|p| p.iter().zip(&th).map(|(a, b)| a * b).sum())
                        .collect();
                    keys.clear();
                    keys.extend(
                        proj.iter()
                            .enumerate()
                            .map(|(i, &x)| super::sliced::pack_key(x, i, mask)),
                    );
                    // Keys are distinct: any sort gives the same order.
                    super::sliced::sort_keys(keys, buf, count);
                    match &self.target {
                        CubeTarget::Uniform => {
                            cube_quantiles_piecewise(&th, n, targets, corners, coef);
                        }
                        CubeTarget::Samples(t) => {
                            let m = (t.len() / d) as u64;
                            targets.clear();
                            targets.extend((0..n).map(|_| {
                                let j = next_below(&mut rng, m) as usize;
                                t[j * d..(j + 1) * d]
                                    .iter()
                                    .zip(&th)
                                    .map(|(a, b)| a * b)
                                    .sum::<f64>()
                            }));
                            targets.sort_unstable_by(f64::total_cmp);
                        }
                    };
                    let mut shift = vec![0.0; n];
                    let mut cost = 0.0;
                    for (rank, &key) in keys.iter().enumerate() {
                        let i = (key & mask) as usize;
                        let s = targets[rank] - proj[i];
                        shift[i] = s;
                        cost += s * s;
                    }
                    (th, shift, cost / n as f64)
                },
            )
            .collect();
        cancel.check()?;
        let mut energy = 0.0;
        let weights: Vec<f64> = st
            .jobs
            .iter()
            .zip(&results)
            .map(|(&(gi, _), (_, _, cost))| {
                let g = &st.groups[gi];
                let w = g.weight / (g.slices as f64 * st.total_w);
                energy += w * cost;
                w
            })
            .collect();
        // Every point sums its slices in job order, whatever block it is in
        // (thread-independent results).
        const BLOCK: usize = 256;
        let (jobs, groups) = (&st.jobs, &st.groups);
        let results = &results;
        let weights = &weights;
        st.max_move = st
            .moves
            .par_chunks_mut(d * BLOCK)
            .zip(st.pts.par_chunks_mut(d * BLOCK))
            .enumerate()
            .map(|(b, (block, pblock))| {
                let lo = b * BLOCK;
                block.iter_mut().for_each(|v| *v = 0.0);
                for ((&(gi, _), (th, shift, _)), &w) in jobs.iter().zip(results).zip(weights) {
                    let axes = &groups[gi].axes;
                    let shift = &shift[lo..lo + block.len() / d];
                    for (mv, &s) in block.chunks_exact_mut(d).zip(shift) {
                        for &ax in axes {
                            mv[ax] += w * s * th[ax];
                        }
                    }
                }
                let mut max_move: f64 = 0.0;
                for (p, mv) in pblock.chunks_exact_mut(d).zip(block.chunks_exact(d)) {
                    let mut q = 0.0;
                    for (a, b) in p.iter_mut().zip(mv) {
                        *a = (*a + b).clamp(0.0, ONE_MINUS_EPSILON);
                        q += b * b;
                    }
                    max_move = max_move.max(q);
                }
                max_move
            })
            .reduce(|| 0.0, f64::max)
            .sqrt();
        Ok(StepOutcome::running(energy))
    }
    fn finish(&self, st: CubeSotState, run: &Run) -> (PointSet, CubeSotReport) {
        let report = CubeSotReport {
            iterations: run.iterations,
            cost: run.energy,
            max_move: st.max_move,
        };
        (
            PointSet {
                data: st.pts,
                dim: self.dim,
                domain: Domain::UnitCube,
            },
            report,
        )
    }
    fn empty_report(&self) -> CubeSotReport {
        CubeSotReport {
            iterations: 0,
            cost: 0.0,
            max_move: 0.0,
        }
    }
}
