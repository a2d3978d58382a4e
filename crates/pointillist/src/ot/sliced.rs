//! Sliced optimal transport sampling in the d-ball and the d-cube.
//!
//! Paulin, Bonneel, Coeurjolly, Iehl, Webanck, Desbrun, Ostromoukhov 2020,
//! "Sliced Optimal Transport Sampling", ACM TOG 39(4):99. The n points
//! start uniform in the unit d-ball. Each iteration draws m directions,
//! solves the 1D optimal transport of the projected points to the ball's
//! projected (Radon) marginal by sorting — the point of rank i goes to the
//! target t_i — and moves every point by the average over the m slices of
//! its 1D displacement times the direction (step 1, as the reference
//! code). Targets: `Midpoint` t_i = F⁻¹((i + ½)/n) (the reference code's
//! choice, and our default) or `Centroid` t_i = n ∫ t dF over the i-th
//! quantile bin (the barycentric projection of the semi-discrete 1D plan).
//!
//! Directions (ours: the paper leaves the strategy open; the reference code
//! rejects close directions): in 2D, m angles stratified over [0, π) with
//! one random offset per iteration; in d ≥ 3, ⌈m/d⌉ random orthonormal
//! frames. For [0, 1)^d output the optimised ball is mapped to the cube by
//! the volume-preserving generalised Shirley–Chiu map of the paper.
//!
//! Slices are solved in parallel and their displacements summed in slice
//! order, so the result is bit-identical for any thread count.

use super::ball::{BallMarginal, BallToCube};
use crate::cancel::Cancel;
use crate::error::Error;
use crate::iterative::{Field, Iterative, Report, Run, StepOutcome};
use crate::points::{Domain, PointSet};
use crate::sampler::ONE_MINUS_EPSILON;
use crate::seed::{next_f64, Seed, Stream};
use rayon::prelude::*;

/// Which 1D target positions the sorted projections go to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SotTarget {
    /// F⁻¹((i + ½)/n).
    Midpoint,
    /// The centroid of the i-th quantile bin.
    Centroid,
}

/// Where the output lives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SotOutput {
    /// The unit ball (coordinates in [−1, 1]).
    Ball,
    /// [0, 1)^d, through the ball → cube map.
    Cube,
}

/// Sliced optimal transport sampling.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlicedOt {
    dim: usize,
    iterations: u32,
    slices: usize,
    target: SotTarget,
    output: SotOutput,
    seed: Seed,
}

/// The 1D targets of n points for the d-ball.
pub fn ball_targets(d: usize, n: usize, target: SotTarget) -> Vec<f64> {
    let m = BallMarginal::new(d);
    match target {
        SotTarget::Midpoint => (0..n)
            .into_par_iter()
            .map(|i| m.quantile((i as f64 + 0.5) / n as f64))
            .collect(),
        SotTarget::Centroid => {
            let edges: Vec<f64> = (0..=n)
                .into_par_iter()
                .map(|i| m.quantile(i as f64 / n as f64))
                .collect();
            (0..n)
                .map(|i| n as f64 * m.first_moment(edges[i], edges[i + 1]))
                .collect()
        }
    }
}

/// Sorts packed keys (see [`pack`]) with an LSD radix sort.
pub(crate) fn sort_projections(keys: &mut [u64], buf: &mut Vec<u64>) {
    let n = keys.len();
    if n < 256 {
        keys.sort_unstable();
        return;
    }
    buf.resize(n, 0);
    // Skip the passes whose byte is the same for every key.
    let (mut and, mut or) = (u64::MAX, 0u64);
    for &k in keys.iter() {
        and &= k;
        or |= k;
    }
    let varying = and ^ or;
    let mut src_is_keys = true;
    for pass in 0..8 {
        let shift = 8 * pass;
        if (varying >> shift) & 0xff == 0 {
            continue;
        }
        let (src, dst) = if src_is_keys {
            (&keys[..], &mut buf[..])
        } else {
            (&buf[..], &mut keys[..])
        };
        let mut count = [0usize; 257];
        for &k in src {
            count[((k >> shift) & 0xff) as usize + 1] += 1;
        }
        for b in 0..256 {
            count[b + 1] += count[b];
        }
        for &k in src {
            let b = ((k >> shift) & 0xff) as usize;
            dst[count[b]] = k;
            count[b] += 1;
        }
        src_is_keys = !src_is_keys;
    }
    if !src_is_keys {
        keys.copy_from_slice(buf);
    }
}

/// Sorts distinct keys (see [`pack_key`]) by one counting pass into about
/// 2n buckets of the keys' values, then an insertion sort (each key moves only
/// within its bucket); a skewed distribution that would make the insertion
/// sort slow falls back to [`sort_projections`]. Keys are distinct, so the
/// result is the one sorted order whatever the path. `buf` and `count` are
/// reused scratch space.
pub(crate) fn sort_keys(keys: &mut [u64], buf: &mut Vec<u64>, count: &mut Vec<u32>) {
    let n = keys.len();
    if n < 256 {
        keys.sort_unstable();
        return;
    }
    // Buckets of the keys' values (monotone in the key order, as every step
    // of `bucket` is a monotone rounding), about half a key per bucket for the
    // near-uniform projections of a sampler.
    let (mut lo, mut hi) = (u64::MAX, 0u64);
    for &k in keys.iter() {
        lo = lo.min(k);
        hi = hi.max(k);
    }
    let (x0, x1) = (unordered(lo), unordered(hi));
    // Two buckets per key: fewer keys share one, so fewer mispredicted
    // moves in the insertion sort (a third less time at n = 1024).
    let nb = (2 * n.next_power_of_two()).min(1 << 24);
    let scale = nb as f64 / (x1 - x0);
    if !(x0.is_finite() && x1.is_finite() && scale.is_finite() && scale > 0.0) {
        sort_projections(keys, buf);
        return;
    }
    let top = nb - 1;
    let bucket = |k: u64| (((unordered(k) - x0) * scale) as usize).min(top);
    // Counts, then each key's bucket (computed once for both passes).
    count.clear();
    count.resize(nb + 1 + n, 0);
    let (counts, ids) = count.split_at_mut(nb + 1);
    for (&k, id) in keys.iter().zip(ids.iter_mut()) {
        let b = bucket(k);
        *id = b as u32;
        counts[b + 1] += 1;
    }
    for b in 0..nb {
        counts[b + 1] += counts[b];
    }
    buf.clear();
    buf.resize(n, 0);
    for (&k, &b) in keys.iter().zip(ids.iter()) {
        let c = &mut counts[b as usize];
        buf[*c as usize] = k;
        *c += 1;
    }
    if insertion_sort_bounded(buf, 8 * n) {
        keys.copy_from_slice(buf);
    } else {
        let mut tmp = std::mem::take(buf);
        sort_projections(&mut tmp, buf);
        keys.copy_from_slice(&tmp);
        *buf = tmp;
    }
}

/// Projections of all points on θ.
#[inline]
fn project(pts: &[f64], th: &[f64], out: &mut Vec<f64>) {
    out.clear();
    if th.len() == 2 {
        let (a, b) = (th[0], th[1]);
        out.extend(pts.chunks_exact(2).map(|p| p[0] * a + p[1] * b));
    } else {
        out.extend(
            pts.chunks_exact(th.len())
                .map(|p| p.iter().zip(th).map(|(x, t)| x * t).sum::<f64>()),
        );
    }
}

/// 1D transport of sorted keys to the targets: writes each point's shift, returns Σ shift².
#[inline]
fn transport(keys: &[u64], mask: u64, proj: &[f64], targets: &[f64], shift: &mut [f64]) -> f64 {
    let mut c = 0.0;
    for (rank, &k) in keys.iter().enumerate() {
        let i = (k & mask) as usize;
        let s = targets[rank] - proj[i];
        shift[i] = s;
        c += s * s;
    }
    c
}

/// [`transport`] that also records the sorted order of the point indices.
#[inline]
fn transport_order(
    keys: &[u64],
    mask: u64,
    proj: &[f64],
    targets: &[f64],
    shift: &mut [f64],
    order: &mut [u32],
) -> f64 {
    let mut c = 0.0;
    for ((rank, &k), o) in keys.iter().enumerate().zip(order.iter_mut()) {
        let i = (k & mask) as usize;
        *o = i as u32;
        let s = targets[rank] - proj[i];
        shift[i] = s;
        c += s * s;
    }
    c
}

/// A sort key: the order-preserving bits of the projection with its lowest
/// `bits` bits replaced by the point index (bits = ⌈log₂ n⌉). Keys differ
/// for every point, so the order is total and deterministic; two
/// projections closer than 2^(bits − 53) relative may be ordered by index,
/// which changes a 1D transport cost by less than that gap times 1/n.
#[inline]
pub(crate) fn pack_key(x: f64, i: usize, mask: u64) -> u64 {
    (ordered_bits(x) & !mask) | i as u64
}

/// Insertion sort; gives up (returning false, the slice
/// then only partly sorted) after `budget` element moves.
fn insertion_sort_bounded(keys: &mut [u64], budget: usize) -> bool {
    let mut moved = 0usize;
    for i in 1..keys.len() {
        let cur = keys[i];
        let mut j = i;
        while j > 0 && keys[j - 1] > cur {
            keys[j] = keys[j - 1];
            j -= 1;
        }
        keys[j] = cur;
        moved += i - j;
        if moved > budget {
            return false;
        }
    }
    true
}

/// The inverse of [`ordered_bits`].
#[inline]
fn unordered(k: u64) -> f64 {
    f64::from_bits(if k >> 63 == 1 { k & !(1 << 63) } else { !k })
}

/// The order-preserving u64 image of an f64 (total order, −0 < +0).
#[inline]
pub(crate) fn ordered_bits(x: f64) -> u64 {
    let b = x.to_bits();
    if b >> 63 == 1 {
        !b
    } else {
        b | (1 << 63)
    }
}

/// The random angular offset of iteration `iteration`'s 2D directions.
fn offset_2d(seed: Seed, iteration: u64) -> f64 {
    next_f64(&mut seed.rng(Stream::Iteration, iteration))
}

/// m unit directions in R^d for one iteration.
pub(crate) fn directions(d: usize, m: usize, seed: Seed, iteration: u64) -> Vec<f64> {
    let mut rng = seed.rng(Stream::Iteration, iteration);
    let mut out = vec![0.0; m * d];
    if d == 1 {
        out.iter_mut().for_each(|v| *v = 1.0);
        return out;
    }
    if d == 2 {
        let u = offset_2d(seed, iteration);
        for k in 0..m {
            let a = std::f64::consts::PI * (k as f64 + u) / m as f64;
            out[2 * k] = a.cos();
            out[2 * k + 1] = a.sin();
        }
        return out;
    }
    let mut k = 0;
    while k < m {
        // One random orthonormal frame: Gram–Schmidt of Gaussian vectors.
        let start = k;
        for _ in 0..d {
            if k == m {
                break;
            }
            loop {
                let v: Vec<f64> = (0..d)
                    .map(|_| crate::warp::normal_quantile(next_f64(&mut rng).max(1e-300)))
                    .collect();
                let mut w = v;
                for j in start..k {
                    let e = &out[j * d..(j + 1) * d];
                    let dot: f64 = w.iter().zip(e).map(|(a, b)| a * b).sum();
                    w.iter_mut().zip(e).for_each(|(a, b)| *a -= dot * b);
                }
                let norm = w.iter().map(|a| a * a).sum::<f64>().sqrt();
                if norm > 1e-8 {
                    out[k * d..(k + 1) * d]
                        .iter_mut()
                        .zip(&w)
                        .for_each(|(o, a)| *o = a / norm);
                    break;
                }
            }
            k += 1;
        }
    }
    out
}

/// Uniform points in the unit d-ball (Gaussian direction, radius u^{1/d}).
pub(crate) fn uniform_ball(n: usize, d: usize, seed: Seed) -> Vec<f64> {
    let mut rng = seed.rng(Stream::Start, 0);
    let mut out = vec![0.0; n * d];
    for p in out.chunks_exact_mut(d) {
        let mut norm = 0.0;
        for v in p.iter_mut() {
            *v = crate::warp::normal_quantile(next_f64(&mut rng).max(1e-300));
            norm += *v * *v;
        }
        let r = next_f64(&mut rng).powf(1.0 / d as f64) / norm.sqrt().max(1e-300);
        p.iter_mut().for_each(|v| *v *= r);
    }
    out
}

impl SlicedOt {
    /// SOT of `dim`-dimensional points: `iterations` × `slices` (the
    /// reference code's defaults are 4096 × 64).
    ///
    /// # Errors
    /// dim outside 1..=64, slices outside 1..=65536.
    pub fn new(
        dim: usize,
        iterations: u32,
        slices: usize,
        target: SotTarget,
        output: SotOutput,
        seed: Seed,
    ) -> Result<Self, Error> {
        if !(1..=64).contains(&dim) {
            return Err(Error::param(
                "dim",
                format!("{dim} is outside 1..=64 for sliced optimal transport"),
            ));
        }
        super::check_slices(slices)?;
        Ok(SlicedOt {
            dim,
            iterations,
            slices,
            target,
            output,
            seed,
        })
    }
}

/// What a sliced OT run did. SOT has no convergence criterion: it runs its
/// budget.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SotReport {
    /// Iterations run.
    pub iterations: u32,
    /// The last iteration's mean sliced transport cost
    /// `Σ_slices Σ_i δ_i² / (n m)`: the mean squared 1D displacement from the
    /// projected points to their targets (the ball's projected marginal),
    /// before the move, in squared ball radii (an estimate of SW₂² to the
    /// uniform ball); NaN when no iteration ran.
    pub cost: f64,
    /// The largest move of a point in the last iteration, in ball radii (in
    /// the ball, before any map to the cube); NaN when no iteration ran.
    pub max_move: f64,
}

impl Report for SotReport {
    fn fields(&self) -> Vec<(&'static str, Field)> {
        vec![
            ("iterations", Field::Count(self.iterations.into())),
            ("cost", Field::Real(self.cost)),
            ("max_move", Field::Real(self.max_move)),
        ]
    }
}

/// The state of a sliced OT run between iterations.
#[derive(Debug, Clone)]
pub struct SotState {
    n: usize,
    pts: Vec<f64>,
    targets: Vec<f64>,
    /// Slices solved together (memory: group × n displacements).
    group: usize,
    /// Whether each slice keeps its last order (2D).
    coherent: bool,
    orders: Vec<Vec<u32>>,
    shifts: Vec<Vec<f64>>,
    mask: u64,
    moves: Vec<f64>,
    u_prev: f64,
    max_move: f64,
}

impl Iterative for SlicedOt {
    type State = SotState;
    type Report = SotReport;
    fn name(&self) -> &'static str {
        "sot"
    }
    fn dim(&self) -> usize {
        self.dim
    }
    fn domain(&self) -> Domain {
        match self.output {
            SotOutput::Ball => Domain::Ball,
            SotOutput::Cube => Domain::UnitCube,
        }
    }
    fn budget(&self) -> u32 {
        self.iterations
    }
    /// # Errors
    /// n ≥ 2^31.
    fn init(&self, n: usize) -> Result<SotState, Error> {
        super::check_count(n)?;
        let d = self.dim;
        let m = self.slices;
        let group = m.min(((1usize << 22) / n.max(1)).max(1));
        // Each slice keeps its last order: in 2D a slice's direction moves by
        // less than π/m between iterations, so the order is nearly sorted
        // and an insertion sort (with a bounded fallback) is as fast as a
        // full sort for small n. From n = 512 the bucket sort of
        // `sort_keys` is faster (its mispredicted exits cost the insertion
        // sort about 2 moves per key at n = 1024, m = 64, 9 at n = 4096).
        let coherent = d == 2 && m * n <= 1 << 24 && n < 512;
        let (nu, du) = (n as u128, d as u128);
        let orders = if coherent {
            (m as u128 * nu).div_ceil(2)
        } else {
            0
        };
        super::check_state(n, d, 3 * nu * du + group as u128 * nu + orders)?;
        Ok(SotState {
            n,
            pts: uniform_ball(n, d, self.seed),
            targets: ball_targets(d, n, self.target),
            group,
            coherent,
            orders: if coherent {
                vec![(0..n as u32).collect(); m]
            } else {
                Vec::new()
            },
            shifts: vec![vec![0.0; n]; group],
            mask: (n.max(2) as u64).next_power_of_two() - 1,
            moves: vec![0.0; n * d],
            u_prev: 0.0,
            max_move: f64::NAN,
        })
    }
    fn step(
        &self,
        st: &mut SotState,
        iteration: u32,
        cancel: Cancel<'_>,
    ) -> Result<StepOutcome, Error> {
        let (n, d, m) = (st.n, self.dim, self.slices);
        let (group, coherent, mask) = (st.group, st.coherent, st.mask);
        let it = iteration;
        let dirs = directions(d, m, self.seed, u64::from(it));
        if coherent && it > 0 {
            // Reuse for slice k the order of the previous slice with the
            // nearest angle: k, or k ± 1 (the wrapped one reversed, its
            // angle being π away).
            let u = offset_2d(self.seed, u64::from(it));
            let delta = u - st.u_prev;
            if delta > 0.5 {
                st.orders.rotate_left(1);
                st.orders[m - 1].reverse();
            } else if delta < -0.5 {
                st.orders.rotate_right(1);
                st.orders[0].reverse();
            }
            st.u_prev = u;
        } else if coherent {
            st.u_prev = offset_2d(self.seed, 0);
        }
        st.moves.iter_mut().for_each(|v| *v = 0.0);
        let mut cost = 0.0;
        for g0 in (0..m).step_by(group) {
            cancel.check()?;
            let g1 = (g0 + group).min(m);
            let pts_ref = &st.pts;
            let targets_ref = &st.targets;
            let dirs_ref = &dirs;
            let order_slice: &mut [Vec<u32>] = if coherent {
                &mut st.orders[g0..g1]
            } else {
                &mut []
            };
            // A set `cancel` skips the remaining slices (checked below).
            let costs: Vec<f64> = if coherent {
                st.shifts[..g1 - g0]
                    .par_iter_mut()
                    .zip(order_slice.par_iter_mut())
                    .enumerate()
                    .map_init(
                        || (Vec::with_capacity(n), Vec::new(), Vec::new()),
                        |(proj, keys, buf), (j, (shift, order))| {
                            if cancel.is_set() {
                                return 0.0;
                            }
                            let th = &dirs_ref[(g0 + j) * d..(g0 + j + 1) * d];
                            project(pts_ref, th, proj);
                            keys.clear();
                            keys.extend(
                                order
                                    .iter()
                                    .map(|&i| pack_key(proj[i as usize], i as usize, mask)),
                            );
                            if !insertion_sort_bounded(keys, 16 * n) {
                                sort_projections(keys, buf);
                            }
                            transport_order(keys, mask, proj, targets_ref, shift, order)
                        },
                    )
                    .collect()
            } else {
                st.shifts[..g1 - g0]
                    .par_iter_mut()
                    .enumerate()
                    .map_init(
                        || (Vec::with_capacity(n), Vec::new(), Vec::new(), Vec::new()),
                        |(proj, keys, buf, count), (j, shift)| {
                            if cancel.is_set() {
                                return 0.0;
                            }
                            let th = &dirs_ref[(g0 + j) * d..(g0 + j + 1) * d];
                            project(pts_ref, th, proj);
                            keys.clear();
                            keys.extend(
                                proj.iter().enumerate().map(|(i, &x)| pack_key(x, i, mask)),
                            );
                            // Keys are distinct: any sort gives the same order.
                            sort_keys(keys, buf, count);
                            transport(keys, mask, proj, targets_ref, shift)
                        },
                    )
                    .collect()
            };
            cancel.check()?;
            cost += costs.iter().sum::<f64>();
            // Accumulate in slice order for every point (thread-independent).
            let shifts_ref = &st.shifts[..g1 - g0];
            // Small blocks, so that 2 threads share even n = 1024.
            const BLOCK: usize = 256;
            st.moves
                .par_chunks_mut(d * BLOCK)
                .enumerate()
                .for_each(|(b, block)| {
                    let lo = b * BLOCK;
                    for (j, sh) in shifts_ref.iter().enumerate() {
                        let th = &dirs_ref[(g0 + j) * d..(g0 + j + 1) * d];
                        let sh = &sh[lo..lo + block.len() / d];
                        if d == 2 {
                            let (c, s) = (th[0], th[1]);
                            for (mv, &v) in block.chunks_exact_mut(2).zip(sh) {
                                mv[0] += v * c;
                                mv[1] += v * s;
                            }
                        } else {
                            for (mv, &v) in block.chunks_exact_mut(d).zip(sh) {
                                mv.iter_mut().zip(th).for_each(|(a, t)| *a += v * t);
                            }
                        }
                    }
                });
        }
        let inv = 1.0 / m as f64;
        st.max_move = st
            .pts
            .par_chunks_mut(d * 256)
            .zip(st.moves.par_chunks(d * 256))
            .map(|(pb, mb)| {
                let mut q: f64 = 0.0;
                for (p, mv) in pb.chunks_exact_mut(d).zip(mb.chunks_exact(d)) {
                    let mut s = 0.0;
                    for (a, b) in p.iter_mut().zip(mv) {
                        *a += b * inv;
                        s += (b * inv) * (b * inv);
                    }
                    q = q.max(s);
                }
                q
            })
            .reduce(|| 0.0, f64::max)
            .sqrt();
        Ok(StepOutcome::running(cost / (n as f64 * m as f64)))
    }
    fn finish(&self, st: SotState, run: &Run) -> (PointSet, SotReport) {
        let report = SotReport {
            iterations: run.iterations,
            cost: run.energy,
            max_move: st.max_move,
        };
        (self.map_output(st.pts), report)
    }
    fn empty_report(&self) -> SotReport {
        SotReport {
            iterations: 0,
            cost: 0.0,
            max_move: 0.0,
        }
    }
}

impl SlicedOt {
    /// Maps optimised ball points to the requested output.
    fn map_output(&self, mut pts: Vec<f64>) -> PointSet {
        let d = self.dim;
        match self.output {
            SotOutput::Ball => PointSet {
                data: pts,
                dim: d,
                domain: Domain::Ball,
            },
            SotOutput::Cube => {
                let map = BallToCube::new(d);
                pts.par_chunks_exact_mut(d).for_each(|p| {
                    // Points can leave the ball by rounding; pull them back.
                    let r = p.iter().map(|v| v * v).sum::<f64>().sqrt();
                    if r > 1.0 {
                        p.iter_mut().for_each(|v| *v /= r);
                    }
                    map.map(p);
                    for v in p.iter_mut() {
                        *v = (0.5 * (*v + 1.0)).clamp(0.0, ONE_MINUS_EPSILON);
                    }
                });
                PointSet {
                    data: pts,
                    dim: d,
                    domain: Domain::UnitCube,
                }
            }
        }
    }
}

#[cfg(test)]
mod sort_tests {
    use super::*;

    #[test]
    fn sort_keys_and_radix_sort_match_sort_unstable() {
        let mut rng = Seed(11).rng(Stream::Start, 0);
        let mut buf = Vec::new();
        let mut count = Vec::new();
        for (n, kind) in [
            (300, 0),
            (1024, 0),
            (4096, 1),
            (5000, 2),
            (2000, 3),
            (257, 1),
            (999, 4),
            (3000, 5),
        ] {
            let mask = (n as u64).next_power_of_two() - 1;
            let keys: Vec<u64> = (0..n)
                .map(|i| {
                    let u = next_f64(&mut rng);
                    let x = match kind {
                        0 => u,             // uniform in [0, 1)
                        1 => 2.0 * u - 1.0, // both signs
                        2 => {
                            if i == 0 {
                                1e300
                            } else {
                                u * 1e-9
                            }
                        } // one outlier: all in one bucket
                        3 => (u * 8.0).floor(), // many near-ties (broken by index)
                        4 => {
                            if i == 1 {
                                f64::NAN
                            } else {
                                u
                            }
                        } // a NaN: the radix fallback
                        _ => u.powi(8) - 0.5, // skewed
                    };
                    pack_key(x, i, mask)
                })
                .collect();
            let mut want = keys.clone();
            want.sort_unstable();
            let mut a = keys.clone();
            sort_keys(&mut a, &mut buf, &mut count);
            assert_eq!(a, want, "sort_keys n {n} kind {kind}");
            let mut b = keys.clone();
            sort_projections(&mut b, &mut buf);
            assert_eq!(b, want, "radix n {n} kind {kind}");
        }
    }

    #[test]
    fn coherent_insertion_and_bucket_sorts_give_the_same_points() {
        // From n = 512 the 2D run sorts afresh (sort_keys); the coherent
        // insertion path it replaced must give the same points bit for bit.
        for (n, m) in [(600usize, 16usize), (1024, 64)] {
            let s = SlicedOt::new(2, 6, m, SotTarget::Midpoint, SotOutput::Ball, Seed(5)).unwrap();
            let mut fresh = s.init(n).unwrap();
            assert!(!fresh.coherent);
            let mut coherent = s.init(n).unwrap();
            coherent.coherent = true;
            coherent.orders = vec![(0..n as u32).collect(); m];
            for it in 0..6 {
                let a = s.step(&mut fresh, it, Cancel::NEVER).unwrap();
                let b = s.step(&mut coherent, it, Cancel::NEVER).unwrap();
                assert_eq!(
                    a.energy.to_bits(),
                    b.energy.to_bits(),
                    "n {n} iteration {it}"
                );
            }
            for (x, y) in fresh.pts.iter().zip(&coherent.pts) {
                assert_eq!(x.to_bits(), y.to_bits(), "n {n}");
            }
        }
    }
}
