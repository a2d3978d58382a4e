//! Parallel Poisson-disk sampling over the background grid, the same output on
//! any thread count (`PoissonMethod::Parallel`, dims 1–4).
//!
//! The background grid of Wei (2008, "Parallel Poisson disk sampling", ACM
//! TOG 27(3):20) and Bowers, Wang, Wei, Maletz (2010, "Parallel Poisson disk
//! sampling with spectrum analysis on surfaces", ACM TOG 29(6):166): cells of
//! side ≤ r/√d hold at most one point. The run is a sequence of rounds; in
//! each round every open cell (no point, not yet covered) throws one dart from
//! its own counter-based stream (keyed by seed, round and cell), uniform over
//! the cell's uncovered sub-cells (Ebeida et al. 2011's refinement: a sub-cell
//! whose farthest corner is within r of a point is dropped; a cell with none
//! left is closed). Wei's phase groups make concurrent darts independent by
//! processing a lattice of cells at a time, which leaves that lattice in the
//! spectrum (the first group of a round is a jittered grid of spacing 3 cells);
//! here every dart instead carries a random priority and a dart is accepted
//! when no point and no accepted dart of lower priority lies within r. That
//! is exactly the serial process "darts of the round in priority order",
//! computed by Jacobi sweeps (each sweep decides the darts whose lower-priority
//! rivals are decided), so the result does not depend on the schedule. Every
//! phase reads one array and writes another by slabs of the first axis.
//!
//! The torus is a halo of `reach` cells around the grid holding shifted
//! copies of the cells across the edges, so every neighbour test is a plain
//! Euclidean distance over a block of contiguous runs (branch-free); in the
//! square the halo stays empty.
//!
//! The run stops when no cell is open or after [`PARALLEL_MAX_ROUNDS`]
//! rounds, or after a round that adds under 0.2 % of the points; it is nearly
//! maximal (saturated ρ ≈ 0.76 in 2D, Bridson 0.73; ≈ 0.78 in 3D). A caller
//! that needs only so many points (the default radius of `sample(n)`) stops
//! it after the first round that reaches them: the late rounds fill slivers
//! with points its random subset would drop.
//!
//! Neighbour tests skip the runs of the block whose cells all lie farther
//! than r from the dart (by its position in its cell), and the coverage masks
//! the cells whose points cannot cover a sub-cell: the same bits, fewer tests.

use crate::cancel::Cancel;
use crate::error::Error;
use crate::sampler::{check_memory, try_vec, ONE_MINUS_EPSILON};
use crate::seed::{mix64, unit_f64, Seed, Stream};
use rayon::prelude::*;

/// Highest dimension of the parallel method (the neighbour block is 5^d cells).
pub const PARALLEL_MAX_DIM: usize = 4;

/// Most rounds of one run (each gives every open cell one dart).
pub const PARALLEL_MAX_ROUNDS: u32 = 48;

/// Rounds that throw into the whole cell before sub-cells are tracked.
const WHOLE_CELL_ROUNDS: u32 = 1;

/// A run stops after a round that adds fewer than 1/STOP_FRACTION of its points.
const STOP_FRACTION: usize = 500;

#[cfg(test)]
const OPEN: u8 = 0;
#[cfg(test)]
const POINT: u8 = 1;
#[cfg(test)]
const CLOSED: u8 = 2;

const NONE: u8 = 0;
const UNDECIDED: u8 = 1;
const ACCEPTED: u8 = 2;

const GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// Sub-cells per axis for the coverage mask (q^d ≤ 64 bits).
#[inline(always)]
fn subdivisions(d: usize) -> usize {
    match d {
        1 => 8,
        2 => 4,
        3 => 4,
        _ => 2,
    }
}

/// The bytes a run at distance `r` allocates (padded grid of points and
/// darts, priorities, two dart states, the round of each point, halo list,
/// the per-slab lists of open cells and undecided darts, output).
pub fn memory_bytes(dim: usize, r: f64) -> u128 {
    let g = ((dim as f64).sqrt() / r).ceil().max(1.0);
    let reach = (r * g).ceil();
    let padded = (g + 2.0 * reach).powi(dim as i32);
    let cells = g.powi(dim as i32);
    let per_cell = 16.0 * dim as f64 + 8.0 + 3.0;
    let halo = (padded - cells) * 12.0;
    // Per cell: the open list (u32) and the undecided darts; per padded cell:
    // the coverage mask and at most one entry (8 bytes with growth) in the
    // lists of the points placed by the previous round.
    let lists = cells * (4 + std::mem::size_of::<Dart>()) as f64 + padded * 16.0;
    // The output: at most one point a cell, typically a third of them.
    (padded * per_cell + halo + lists + cells * 8.0 * dim as f64) as u128
}

struct Layout<const D: usize> {
    g: usize,
    reach: usize,
    /// Padded cells per axis, g + 2·reach.
    p: usize,
    /// Flat stride of each axis (axis 0 slowest).
    stride: [usize; D],
    /// Cells per slab (a slab is one index of axis 0).
    slab: usize,
    /// Interior cells of a slab: local offset within the slab and the
    /// unpadded coordinates of axes 1..D.
    inner: Vec<(usize, [u32; D])>,
    /// Start of each run of 2·reach+1 contiguous cells of the neighbour
    /// block (relative to the home cell), along the last axis.
    runs: Vec<isize>,
    run_len: usize,
    /// Every cell of the block but the home one, as flat deltas.
    block: Vec<isize>,
    /// Halo cells (torus): destination, source and the shift of each axis.
    halo: Vec<(u32, u32, [i8; D])>,
}

impl<const D: usize> Layout<D> {
    fn new(r: f64, toroidal: bool) -> Result<Self, Error> {
        let g = ((D as f64).sqrt() / r).ceil().max(1.0) as usize;
        let reach = (r * g as f64).ceil().max(1.0) as usize;
        let p = g + 2 * reach;
        let mut stride = [0usize; D];
        let mut s = 1usize;
        for b in (0..D).rev() {
            stride[b] = s;
            s *= p;
        }
        let slab = stride[0];
        let mut inner = Vec::new();
        let per_slab = g.pow(D as u32 - 1);
        for t in 0..per_slab {
            let mut co = [0u32; D];
            let mut rest = t;
            let mut off = 0usize;
            for b in (1..D).rev() {
                co[b] = (rest % g) as u32;
                rest /= g;
                off += (co[b] as usize + reach) * stride[b];
            }
            inner.push((off, co));
        }
        let w = 2 * reach as isize + 1;
        let mut runs = Vec::new();
        let mut block = Vec::new();
        let mut o = vec![-(reach as isize); D];
        loop {
            let delta: isize = (0..D).map(|b| o[b] * stride[b] as isize).sum();
            if o[D - 1] == -(reach as isize) {
                runs.push(delta);
            }
            if o.iter().any(|&v| v != 0) {
                block.push(delta);
            }
            let mut b = D;
            let mut done = true;
            while b > 0 {
                b -= 1;
                o[b] += 1;
                if o[b] <= reach as isize {
                    done = false;
                    break;
                }
                o[b] = -(reach as isize);
            }
            if done {
                break;
            }
        }
        debug_assert_eq!(runs.len() * w as usize, block.len() + 1);
        let mut halo = Vec::new();
        if toroidal {
            // An odometer over the padded coordinates (last axis fastest).
            let mut pc = [0usize; D];
            let mut c = 0usize;
            while c < p.pow(D as u32) {
                // A row whose other axes are interior is halo only at its
                // two ends: jump over its interior span.
                if pc[D - 1] == reach && (0..D - 1).all(|b| pc[b] >= reach && pc[b] < reach + g) {
                    pc[D - 1] += g;
                    c += g;
                    continue;
                }
                let mut src = 0usize;
                let mut shift = [0i8; D];
                let mut outside = false;
                for b in 0..D {
                    let u = pc[b] as isize - reach as isize;
                    let wrapped = u.rem_euclid(g as isize);
                    shift[b] = (u - wrapped).div_euclid(g as isize) as i8;
                    outside |= u < 0 || u >= g as isize;
                    src += (wrapped as usize + reach) * stride[b];
                }
                if outside {
                    halo.push((c as u32, src as u32, shift));
                }
                c += 1;
                for b in (0..D).rev() {
                    pc[b] += 1;
                    if pc[b] < p {
                        break;
                    }
                    pc[b] = 0;
                }
            }
        }
        Ok(Layout {
            g,
            reach,
            p,
            stride,
            slab,
            inner,
            runs,
            run_len: w as usize,
            block,
            halo,
        })
    }

    fn total(&self) -> usize {
        self.p.pow(D as u32)
    }

    /// The padded range of the interior slabs (axis 0 in reach..reach+g).
    fn interior(&self) -> std::ops::Range<usize> {
        self.reach * self.stride[0]..(self.reach + self.g) * self.stride[0]
    }
}

/// Copies the halo of a coordinate grid from its sources, shifted across the torus.
fn refresh_coords<const D: usize>(lay: &Layout<D>, a: &mut [f64]) {
    for &(dst, src, shift) in &lay.halo {
        let (dst, src) = (dst as usize * D, src as usize * D);
        for b in 0..D {
            a[dst + b] = a[src + b] + f64::from(shift[b]);
        }
    }
}

fn refresh<T: Copy, const D: usize>(lay: &Layout<D>, a: &mut [T]) {
    for &(dst, src, _) in &lay.halo {
        a[dst as usize] = a[src as usize];
    }
}

/// A counter-based stream for one (round, cell): SplitMix64 from a keyed start.
struct Draws(u64);

impl Draws {
    #[inline]
    fn new(key: u64, cell: u64) -> Self {
        Draws(mix64(key ^ cell.wrapping_mul(0xD1B5_4A32_D192_ED03)))
    }
    #[inline]
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(GAMMA);
        mix64(self.0)
    }
}

/// A cell's dart from its stream: uniform in a uniform sub-cell among the
/// uncovered ones of `mask` (sub-cells of side `sub`, `q` a side), or in
/// the whole cell of side `side` without one; corner `lo`.
#[inline]
fn dart<const D: usize>(
    z: &mut Draws,
    lo: &[f64; D],
    mask: Option<u64>,
    q: usize,
    sub: f64,
    side: f64,
) -> [f64; D] {
    let mut x = [0.0f64; D];
    if let Some(mut m) = mask {
        let pick = ((z.next() as u128 * u128::from(m.count_ones())) >> 64) as u32;
        for _ in 0..pick {
            m &= m - 1;
        }
        let mut bit = m.trailing_zeros() as usize;
        for b in (0..D).rev() {
            let s = bit % q;
            bit /= q;
            x[b] = (lo[b] + (s as f64 + unit_f64(z.next())) * sub).min(ONE_MINUS_EPSILON);
        }
    } else {
        for b in (0..D).rev() {
            x[b] = (lo[b] + unit_f64(z.next()) * side).min(ONE_MINUS_EPSILON);
        }
    }
    x
}

/// Whether a point of `grid` in the neighbour block of cell `c` is closer than √r2 to `x`.
#[cfg(test)]
#[inline]
fn conflicts<const D: usize>(
    lay: &Layout<D>,
    grid: &[f64],
    c: usize,
    x: &[f64; D],
    r2: f64,
) -> bool {
    lay.runs.iter().any(|&st| run_hits(lay, grid, c, st, x, r2))
}

/// Whether a point of `grid` in the run at offset `st` of cell `c`'s
/// neighbour block is closer than √r2 to `x`.
#[inline(always)]
fn run_hits<const D: usize>(
    lay: &Layout<D>,
    grid: &[f64],
    c: usize,
    st: isize,
    x: &[f64; D],
    r2: f64,
) -> bool {
    let base = (c as isize + st) as usize * D;
    let row = &grid[base..base + lay.run_len * D];
    let mut hit = false;
    for q in row.chunks_exact(D) {
        let mut s = 0.0;
        for b in 0..D {
            let t = x[b] - q[b];
            s += t * t;
        }
        // An empty cell holds NaN, whose distance compares false.
        hit |= s < r2;
    }
    hit
}

/// Most cells a side of the neighbour block may have for the run culling
/// below (reach ≤ 3; a wider block, from a tiny grid, tests every run).
const CULL_WIDTH: usize = 8;

/// Relative margin of the run culling: a run is skipped only when its gap
/// exceeds the distance by far more than the rounding of any squared
/// distance, so the skipped tests are exactly those that would fail.
const CULL_MARGIN: f64 = 1e-6;

/// The squared gaps, on each axis but the last, from a dart at `x` in the
/// cell with corner `lo` (side `side`) to the cells at offsets -reach..=reach
/// (index offset + reach): 0 for its own slab, else the distance to the
/// nearer face of that cell.
#[inline(always)]
fn axis_gaps<const D: usize>(
    x: &[f64],
    lo: &[f64; D],
    side: f64,
    reach: usize,
) -> [[f64; CULL_WIDTH]; D] {
    let mut gaps = [[0.0f64; CULL_WIDTH]; D];
    for b in 0..D - 1 {
        let t = x[b] - lo[b];
        for (i, v) in gaps[b].iter_mut().enumerate().take(2 * reach + 1) {
            let o = i as f64 - reach as f64;
            let gap = if o > 0.0 {
                o * side - t
            } else if o < 0.0 {
                t + (-o - 1.0) * side
            } else {
                0.0
            };
            *v = gap * gap;
        }
    }
    gaps
}

/// Whether the run of [`Layout::runs`] with offsets `off` (index offset +
/// reach on each axis but the last) may hold a point within √near of the
/// dart whose [`axis_gaps`] are `gaps`.
#[inline(always)]
fn run_near<const D: usize>(gaps: &[[f64; CULL_WIDTH]; D], off: &[u8; D], near: f64) -> bool {
    let mut s = 0.0;
    for b in 0..D - 1 {
        s += gaps[b][off[b] as usize];
    }
    s < near
}

/// As [`conflicts`], skipping the runs whose cells all lie farther than the
/// distance from `x` ([`run_near`]): the same answer with fewer tests.
#[inline]
#[allow(clippy::too_many_arguments)]
fn conflicts_culled<const D: usize>(
    lay: &Layout<D>,
    run_offs: &[[u8; D]],
    grid: &[f64],
    c: usize,
    x: &[f64; D],
    gaps: &[[f64; CULL_WIDTH]; D],
    r2: f64,
    near: f64,
) -> bool {
    near_runs_until(lay, run_offs, gaps, near, |_, st| {
        run_hits(lay, grid, c, st, x, r2)
    })
}

/// Calls `f(index, offset)` on the runs of [`Layout::runs`] that may hold a
/// point within √near of the dart ([`run_near`]), in their order, until it
/// returns true; whether it did. Up to 64 runs, the near ones are found as
/// bits without a branch (whether an edge run is near depends on the dart's
/// place in its cell, a branch the CPU mispredicts), then visited.
#[inline(always)]
fn near_runs_until<const D: usize>(
    lay: &Layout<D>,
    run_offs: &[[u8; D]],
    gaps: &[[f64; CULL_WIDTH]; D],
    near: f64,
    mut f: impl FnMut(usize, isize) -> bool,
) -> bool {
    if lay.runs.len() <= 64 {
        let mut near_runs = 0u64;
        for (ri, off) in run_offs.iter().enumerate() {
            near_runs |= u64::from(run_near(gaps, off, near)) << ri;
        }
        while near_runs != 0 {
            let ri = near_runs.trailing_zeros() as usize;
            near_runs &= near_runs - 1;
            if f(ri, lay.runs[ri]) {
                return true;
            }
        }
        return false;
    }
    for (ri, (&st, off)) in lay.runs.iter().zip(run_offs).enumerate() {
        if run_near(gaps, off, near) && f(ri, st) {
            return true;
        }
    }
    false
}

/// Whether a point in the cell at offset `o` (cells, every axis) may cover
/// a sub-cell (side `sub`) of the home cell (side `side`): on each axis the
/// farthest corner of any sub-cell is at least sub/2 away from a point of
/// the same slab and (|o| - 1)·side + sub from one of another.
fn may_cover<const D: usize>(o: &[isize; D], side: f64, sub: f64, r2: f64) -> bool {
    let mut s = 0.0;
    for &v in o {
        let m = if v == 0 {
            sub / 2.0
        } else {
            (v.abs() - 1) as f64 * side + sub
        };
        s += m * m;
    }
    s < r2 * (1.0 + CULL_MARGIN)
}

/// The uncovered sub-cells of cell `c` (bit per sub-cell, axis 0 slowest).
#[cfg(test)]
#[inline]
fn uncovered<const D: usize>(
    lay: &Layout<D>,
    pts: &[f64],
    c: usize,
    lo: &[f64; D],
    sub: f64,
    q: usize,
    r2: f64,
) -> u64 {
    let full = if q.pow(D as u32) == 64 {
        u64::MAX
    } else {
        (1u64 << q.pow(D as u32)) - 1
    };
    let mut mask = full;
    let mut far = [[0.0f64; 8]; D];
    for &dl in &lay.block {
        let n = (c as isize + dl) as usize * D;
        let pq = &pts[n..n + D];
        if pq[0].is_nan() {
            continue;
        }
        for b in 0..D {
            for (s, f) in far[b].iter_mut().enumerate().take(q) {
                let a = lo[b] + s as f64 * sub - pq[b];
                let e = a + sub;
                *f = (a * a).max(e * e);
            }
        }
        mask &= !corner_bits_reference(&far, q, r2);
        if mask == 0 {
            return 0;
        }
    }
    mask
}

/// One run: every point, in cell order. The run saturates, or stops after
/// the first round that brings it to `enough` points (`usize::MAX`: never);
/// either way it is the same on any thread count, and a run that stops
/// early holds the points of the first rounds of the saturated one.
pub fn fill(
    dim: usize,
    r: f64,
    toroidal: bool,
    seed: Seed,
    enough: usize,
    cancel: Cancel<'_>,
) -> Result<Vec<f64>, Error> {
    match dim {
        1 => run::<1>(r, toroidal, seed, enough, cancel),
        2 => run::<2>(r, toroidal, seed, enough, cancel),
        3 => run::<3>(r, toroidal, seed, enough, cancel),
        4 => run::<4>(r, toroidal, seed, enough, cancel),
        _ => Err(Error::param(
            "method",
            format!("the parallel method covers dims 1 to {PARALLEL_MAX_DIM}, got {dim}"),
        )),
    }
}

/// Coverage bits of sub-cells of the cell at `lo` by the point `pq`: a
/// sub-cell is covered when its farthest corner is within √r2 of `pq`.
#[inline(always)]
fn covered_by<const D: usize>(lo: &[f64; D], pq: &[f64], sub: f64, r2: f64) -> u64 {
    // The sub-cells per axis as a constant of D, so the loops below unroll.
    let q = subdivisions(D);
    let mut far = [[0.0f64; 8]; D];
    // The sum of the per-axis minima bounds every sum below (fp addition is
    // monotonic and the sums are formed in the same order): a point that
    // cannot cover any sub-cell is rejected without forming the q^D sums,
    // as soon as the partial sum of the minima reaches r2 (the terms are
    // non-negative, so the full sum would too).
    let mut least = 0.0;
    for b in 0..D {
        let mut m = f64::INFINITY;
        for (s, f) in far[b].iter_mut().enumerate().take(q) {
            let a = lo[b] + s as f64 * sub - pq[b];
            let e = a + sub;
            // The inputs are finite: plain compares give f64::max / min.
            let (aa, ee) = (a * a, e * e);
            *f = if aa > ee { aa } else { ee };
            m = if *f < m { *f } else { m };
        }
        least += m;
    }
    // One test after the axes (a branch per axis was often mispredicted).
    if least >= r2 {
        return 0;
    }
    corner_bits(&far, q, r2)
}

/// The bits of the sub-cells whose farthest corner is within √r2: the
/// farthest-corner squared distances of every sub-cell, built axis by axis
/// from the per-axis ones in `far` (axis 0 slowest), without a buffer. Each
/// sum is `((0 + far[0][i0]) + far[1][i1]) + …`, the order of
/// [`corner_bits_reference`], so the bits are the same (tested).
#[inline(always)]
fn corner_bits<const D: usize>(far: &[[f64; 8]; D], q: usize, r2: f64) -> u64 {
    let last = &far[D - 1];
    // An odometer over axes 0..D-1 (axis 0 slowest) with its prefix sums:
    // pre[b] is the sum over the axes before b.
    let mut idx = [0usize; D];
    let mut pre = [0.0f64; D];
    for b in 0..D - 1 {
        pre[b + 1] = pre[b] + far[b][0];
    }
    let outer = q.pow(D as u32 - 1);
    let mut covered = 0u64;
    for t in 0..outer {
        let base = pre[D - 1];
        let mut nib = 0u64;
        for (s, &f) in last.iter().enumerate().take(q) {
            nib |= u64::from(base + f < r2) << s;
        }
        covered |= nib << (t * q);
        // Advance the odometer over axes D-2 down to 0.
        let mut b = D - 1;
        while b > 0 {
            b -= 1;
            idx[b] += 1;
            if idx[b] < q {
                break;
            }
            idx[b] = 0;
        }
        for a in b..D - 1 {
            pre[a + 1] = pre[a] + far[a][idx[a]];
        }
    }
    covered
}

/// The buffered form of [`corner_bits`] this module had before (the test
/// oracle, also used by [`run_reference`]).
#[cfg(test)]
fn corner_bits_reference<const D: usize>(far: &[[f64; 8]; D], q: usize, r2: f64) -> u64 {
    let mut sums = [0.0f64; 64];
    let mut len = 1usize;
    for fb in far.iter() {
        for i in (0..len).rev() {
            let base = sums[i];
            for s in 0..q {
                sums[i * q + s] = base + fb[s];
            }
        }
        len *= q;
    }
    let mut covered = 0u64;
    for (bit, &v) in sums[..len].iter().enumerate() {
        covered |= u64::from(v < r2) << bit;
    }
    covered
}

/// The rivals of a dart at `x` of priority `pc` among the cells of one run of
/// the block (their states, priorities and darts): the bits of the undecided
/// ones and whether an accepted one is among them. Branch-free: a rival is
/// a dart of lower priority within the distance (a cell without a dart may
/// hold a stale one, masked by its state; the home cell has the same
/// priority, so it is never its own rival).
#[inline(always)]
fn run_rivals<const D: usize>(
    states: &[u8],
    prios: &[u64],
    ys: &[f64],
    x: &[f64],
    pc: u64,
    r2: f64,
) -> (u64, bool) {
    let mut bits = 0u64;
    let mut hit_accepted = false;
    for (t, ((&sn, &pn), y)) in states.iter().zip(prios).zip(ys.chunks_exact(D)).enumerate() {
        let mut d2 = 0.0;
        for b in 0..D {
            let e = x[b] - y[b];
            d2 += e * e;
        }
        let rival = (sn != NONE) & (pn < pc) & (d2 < r2);
        hit_accepted |= rival & (sn == ACCEPTED);
        bits |= u64::from(rival & (sn == UNDECIDED)) << t;
    }
    (bits, hit_accepted)
}

/// One undecided dart of a slab: its cell's index in [`Layout::inner`] and,
/// after the first sweep of a round, its rivals: the bits (run by run of
/// [`Layout::runs`]) of the block cells holding a dart of lower priority
/// within the distance.
#[derive(Clone, Copy)]
struct Dart {
    cell: u32,
    rivals: [u64; 2],
}

/// Refuses a radius whose grid passes [`super::POISSON_MAX_CELLS`] cells or
/// whose run passes the memory limit ([`memory_bytes`]), before any of it
/// is allocated.
fn check_run<const D: usize>(r: f64) -> Result<(), Error> {
    let cells = ((D as f64).sqrt() / r).ceil().max(1.0).powi(D as i32);
    if cells > super::POISSON_MAX_CELLS as f64 {
        return Err(Error::param(
            "radius",
            format!("radius {r} in {D}D needs {cells:.2e} grid cells, over the limit {}; use a larger radius", super::POISSON_MAX_CELLS),
        ));
    }
    check_memory(
        "radius",
        &|| format!("a parallel Poisson-disk run at radius {r} in {D}D"),
        memory_bytes(D, r),
    )
}

/// `len` copies of `v`, through the checked [`try_vec`].
#[cfg(test)]
fn try_filled<T: Clone>(
    name: &'static str,
    what: &dyn Fn() -> String,
    len: usize,
    v: T,
) -> Result<Vec<T>, Error> {
    let mut out = try_vec(name, what, len)?;
    out.resize(len, v);
    Ok(out)
}

/// As [`try_filled`], written by the thread pool: the grids of a large run
/// are hundreds of MB, whose first touch (page faults) is then shared out.
/// The capacity is reserved first, so the extension does not reallocate.
fn try_filled_par<T: Clone + Send + Sync>(
    name: &'static str,
    what: &dyn Fn() -> String,
    len: usize,
    v: T,
) -> Result<Vec<T>, Error> {
    let mut out = try_vec(name, what, len)?;
    out.par_extend(rayon::iter::repeat_n(v, len));
    Ok(out)
}

/// The body of [`run`], expanded in a portable and an AVX2 function so that
/// its closures (the per-slab phases) are compiled for the same target.
macro_rules! run_body {
    ($r:ident, $toroidal:ident, $seed:ident, $enough:ident, $cancel:ident) => {{
        let (r, toroidal, seed, enough, cancel) = ($r, $toroidal, $seed, $enough, $cancel);
        check_run::<D>(r)?;
        let mut lay = Layout::<D>::new(r, toroidal)?;
        let total = lay.total();
        let what = || format!("a parallel Poisson-disk grid of {total} cells in {D}D");
        let mut pts: Vec<f64> = try_filled_par("radius", &what, total * D, f64::NAN)?;
        let mut darts: Vec<f64> = try_filled_par("radius", &what, total * D, f64::NAN)?;
        let mut prio: Vec<u64> = try_filled_par("radius", &what, total, 0)?;
        let mut state: Vec<u8> = try_filled_par("radius", &what, total, NONE)?;
        let mut next: Vec<u8> = try_filled_par("radius", &what, total, NONE)?;
        // The round a cell's point was placed in, plus one (0: no point).
        let mut born: Vec<u8> = try_filled_par("radius", &what, total, 0)?;
        let g = lay.g;
        let per_slab = lay.inner.len();
        // The uncovered sub-cells of every open cell, from the first masked round.
        let mut mask: Vec<u64> = try_filled_par("radius", &what, total, 0)?;
        let mut open: Vec<Vec<u32>> = Vec::new();
        let mut undecided: Vec<Vec<Dart>> = Vec::new();
        open.try_reserve_exact(g)
            .map_err(|_| Error::param("radius", what()))?;
        undecided
            .try_reserve_exact(g)
            .map_err(|_| Error::param("radius", what()))?;
        for _ in 0..g {
            let mut o: Vec<u32> = try_vec("radius", &what, per_slab)?;
            o.extend(0..per_slab as u32);
            open.push(o);
            undecided.push(try_vec("radius", &what, per_slab)?);
        }
        // Nearest neighbour cells first, so coverage closes a cell sooner.
        {
            let stride = lay.stride;
            let reach = lay.reach as isize;
            let gap = |dl: isize| -> isize {
                let mut rest = dl + (0..D).map(|b| reach * stride[b] as isize).sum::<isize>();
                let mut s = 0;
                for &st in &stride {
                    let o = rest / st as isize - reach;
                    rest %= st as isize;
                    s += (o.abs() - 1).max(0).pow(2);
                }
                s
            };
            lay.block.sort_by_key(|&dl| gap(dl));
            lay.runs.sort_by_key(|&dl| gap(dl));
        }
        // The block by its offset along axis 0 (index offset + reach).
        // Each entry is the flat delta and its offset on every axis.
        let mut block_rows: Vec<Vec<(isize, [isize; D])>> = vec![Vec::new(); 2 * lay.reach + 1];
        {
            let lift: isize = (0..D)
                .map(|b| lay.reach as isize * lay.stride[b] as isize)
                .sum();
            for &dl in &lay.block {
                let mut rest = dl + lift;
                let mut o = [0isize; D];
                for b in 0..D {
                    o[b] = rest / lay.stride[b] as isize - lay.reach as isize;
                    rest %= lay.stride[b] as isize;
                }
                block_rows[(dl + lift) as usize / lay.stride[0]].push((dl, o));
            }
        }
        // The flat delta of each rival bit (run by run of the block).
        let rival_at: Vec<isize> = (0..lay.runs.len() * lay.run_len)
            .map(|at| lay.runs[at / lay.run_len] + (at % lay.run_len) as isize)
            .collect();
        // Per padded slab, the cells (padded index) whose point the previous round
        // placed, halo copies included.
        let mut fresh_cells: Vec<Vec<u32>> = vec![Vec::new(); lay.p];
        // Rivals of a dart are kept as bits over the block's runs when it has at most 128 cells.
        let rival_bits = lay.runs.len() * lay.run_len <= 128;
        let interior = lay.interior();
        let interior_slabs = lay.reach..lay.reach + g;
        let r2 = r * r;
        let side = 1.0 / g as f64;
        let q = subdivisions(D);
        let sub = side / q as f64;
        let slab = lay.slab;
        let full = if q.pow(D as u32) == 64 {
            u64::MAX
        } else {
            (1u64 << q.pow(D as u32)) - 1
        };
        // Runs are culled per dart when the block is at most CULL_WIDTH wide.
        let near = r2 * (1.0 + CULL_MARGIN);
        let cull = 2 * lay.reach < CULL_WIDTH;
        let lift: isize = (0..D)
            .map(|b| lay.reach as isize * lay.stride[b] as isize)
            .sum();
        let offsets_of = |dl: isize| -> [isize; D] {
            let mut rest = dl + lift;
            let mut o = [0isize; D];
            for b in 0..D {
                o[b] = rest / lay.stride[b] as isize - lay.reach as isize;
                rest %= lay.stride[b] as isize;
            }
            o
        };
        let run_offs: Vec<[u8; D]> = lay
            .runs
            .iter()
            .map(|&dl| {
                let o = offsets_of(dl);
                // Without culling every gap is 0 and index 0 is read.
                let mut u = [0u8; D];
                if cull {
                    for b in 0..D {
                        u[b] = (o[b] + lay.reach as isize) as u8;
                    }
                }
                u
            })
            .collect();
        // The block cells whose point may cover a sub-cell ([`may_cover`]),
        // for the coverage masks (skipping the others leaves the same bits).
        // Nearest cells first: the mask is the AND over the points, the same
        // in any order, and the near points cover the most, so it reaches 0
        // (where the scan stops) sooner.
        let mut mask_block: Vec<isize> = lay
            .block
            .iter()
            .copied()
            .filter(|&dl| may_cover(&offsets_of(dl), side, sub, r2))
            .collect();
        mask_block.sort_by_key(|&dl| offsets_of(dl).iter().map(|v| v * v).sum::<isize>());
        for row in block_rows.iter_mut() {
            row.retain(|(_, o)| may_cover(o, side, sub, r2));
        }
        let mut total_points = 0usize;
        for round in 0..PARALLEL_MAX_ROUNDS {
            cancel.check()?;
            let key = seed.derive(Stream::Block, u64::from(round)).0;
            let masked = round >= WHOLE_CELL_ROUNDS;
            // Masks meet every point the first masked round, then the new ones.
            let first_masked = round == WHOLE_CELL_ROUNDS;
            let fresh = round as u8;
            let any_points = total_points > 0;
            let (pts_ref, born_ref, lay_ref) = (&pts, &born, &lay);
            if masked && !first_masked {
                // The points of the previous round meet the masks of the open
                // cells within reach (each pair once, so every mask is the AND
                // over all points, as if recomputed).
                let (fresh_ref, rows_ref) = (&fresh_cells, &block_rows);
                let reach = lay.reach;
                let stride = lay.stride;
                let p = lay.p;
                mask[interior.clone()]
                    .par_chunks_mut(slab)
                    .enumerate()
                    .for_each(|(k, mk)| {
                        if cancel.is_set() {
                            return;
                        }
                        let kk = k + reach;
                        let base = kk * stride[0];
                        for (row, deltas) in rows_ref.iter().enumerate() {
                            // A point in slab kk + reach - row reaches slab kk by this row.
                            let src = kk + reach - row;
                            for &n in &fresh_ref[src] {
                                let n = n as usize;
                                let pq = &pts_ref[n * D..n * D + D];
                                // The padded coordinates of the point's cell.
                                let mut un = [0isize; D];
                                for b in 1..D {
                                    un[b] = ((n / stride[b]) % p) as isize;
                                }
                                for &(dl, o) in deltas {
                                    // A halo point's block may wrap past the padded
                                    // rows: such targets land outside the interior
                                    // on some axis and are skipped (the target of
                                    // the flat index n + dl then lies in the halo
                                    // or another slab, as the flat test had it).
                                    let mut inside = true;
                                    for b in 1..D {
                                        let u = un[b] + o[b];
                                        inside &= u >= reach as isize && u < (reach + g) as isize;
                                    }
                                    if !inside {
                                        continue;
                                    }
                                    let c = (n as isize + dl) as usize;
                                    let off = c - base;
                                    if mk[off] == 0 || born_ref[c] != 0 {
                                        continue;
                                    }
                                    let mut lo = [0.0f64; D];
                                    lo[0] = k as f64 * side;
                                    for b in 1..D {
                                        lo[b] = ((un[b] + o[b]) as f64 - reach as f64) * side;
                                    }
                                    mk[off] &= !covered_by(&lo, pq, sub, r2);
                                }
                            }
                        }
                    });
                cancel.check()?;
            }
            // Darts: one per open cell, tested against the points.
            let (mask_block_ref, run_offs_ref) = (&mask_block, &run_offs);
            let work: usize = open.iter().map(Vec::len).sum();
            let min_len = (4096 * g / work.max(1)).max(1);
            let thrown: usize = darts[interior.start * D..interior.end * D]
                .par_chunks_mut(slab * D)
                .zip(prio[interior.clone()].par_chunks_mut(slab))
                .zip(state[interior.clone()].par_chunks_mut(slab))
                .zip(mask[interior.clone()].par_chunks_mut(slab))
                .zip(open.par_iter_mut())
                .zip(undecided.par_iter_mut())
                .enumerate()
                .with_min_len(min_len)
                .map(|(k, (((((dk, pk), sk), mk), ok), uk))| {
                    uk.clear();
                    if cancel.is_set() {
                        return 0;
                    }
                    let base = (k + lay_ref.reach) * lay_ref.stride[0];
                    let mut thrown = 0usize;
                    ok.retain(|&j| {
                        let (off, co) = lay_ref.inner[j as usize];
                        let c = base + off;
                        let mut cell = [0usize; D];
                        cell[0] = k;
                        for b in 1..D {
                            cell[b] = co[b] as usize;
                        }
                        let mut lo = [0.0f64; D];
                        for b in 0..D {
                            lo[b] = cell[b] as f64 * side;
                        }
                        if first_masked {
                            let mut m = full;
                            // The block cells holding a point as bits, found
                            // without a branch (whether a cell holds one is
                            // random, a branch the CPU mispredicts), then
                            // visited in the list order; the mask is the AND
                            // over them, so stopping at 0 leaves the same bits.
                            'chunks: for chunk in mask_block_ref.chunks(32) {
                                let mut held = 0u64;
                                for (i, &dl) in chunk.iter().enumerate() {
                                    let n = (c as isize + dl) as usize;
                                    held |= u64::from(born_ref[n] != 0) << i;
                                }
                                while held != 0 {
                                    let i = held.trailing_zeros() as usize;
                                    held &= held - 1;
                                    let n = (c as isize + chunk[i]) as usize;
                                    m &= !covered_by(&lo, &pts_ref[n * D..n * D + D], sub, r2);
                                    if m == 0 {
                                        break 'chunks;
                                    }
                                }
                            }
                            mk[off] = m;
                        }
                        if masked && mk[off] == 0 {
                            return false;
                        }
                        thrown += 1;
                        let mut id = 0u64;
                        for &v in &cell {
                            id = id * g as u64 + v as u64;
                        }
                        let mut z = Draws::new(key, id);
                        let x = dart(
                            &mut z,
                            &lo,
                            if masked { Some(mk[off]) } else { None },
                            q,
                            sub,
                            side,
                        );
                        if any_points {
                            let gaps = if cull {
                                axis_gaps::<D>(&x, &lo, side, lay_ref.reach)
                            } else {
                                [[0.0; CULL_WIDTH]; D]
                            };
                            if conflicts_culled(
                                lay_ref,
                                run_offs_ref,
                                pts_ref,
                                c,
                                &x,
                                &gaps,
                                r2,
                                near,
                            ) {
                                return true;
                            }
                        }
                        dk[off * D..off * D + D].copy_from_slice(&x);
                        // The high half random, the low half the cell: all distinct.
                        pk[off] = (z.next() & !0xFFFF_FFFF) | id;
                        sk[off] = UNDECIDED;
                        uk.push(Dart {
                            cell: j,
                            rivals: [0; 2],
                        });
                        true
                    });
                    thrown
                })
                .sum();
            cancel.check()?;
            if thrown == 0 {
                break;
            }
            if toroidal {
                refresh_coords(&lay, &mut darts);
                refresh(&lay, &mut prio);
                refresh(&lay, &mut state);
            }
            // Resolution: Jacobi sweeps until every dart is accepted or not.
            let mut first_sweep = true;
            loop {
                let (darts_ref, prio_ref, state_ref, rival_ref, run_offs_ref) =
                    (&darts, &prio, &state, &rival_at, &run_offs);
                let work: usize = undecided.iter().map(Vec::len).sum();
                if work == 0 {
                    break;
                }
                let min_len = (4096 * g / work).max(1);
                next[interior.clone()]
                    .par_chunks_mut(slab)
                    .zip(undecided.par_iter_mut())
                    .enumerate()
                    .with_min_len(min_len)
                    .for_each(|(k, (nk, uk))| {
                        // A first sweep in 3D is long: poll per slab (the
                        // verdicts left unwritten are never used).
                        if cancel.is_set() {
                            return;
                        }
                        let base = (k + lay_ref.reach) * lay_ref.stride[0];
                        for dart in uk.iter_mut() {
                            let (off, co) = lay_ref.inner[dart.cell as usize];
                            let c = base + off;
                            if !first_sweep && rival_bits {
                                // Only the rivals found in the first sweep can
                                // decide this dart (states only go from
                                // undecided to accepted or none in a round).
                                let mut verdict = ACCEPTED;
                                'words: for w in 0..2 {
                                    let mut bits = dart.rivals[w];
                                    while bits != 0 {
                                        let i = bits.trailing_zeros() as usize;
                                        bits &= bits - 1;
                                        let at = 64 * w + i;
                                        let n = (c as isize + rival_ref[at]) as usize;
                                        match state_ref[n] {
                                            ACCEPTED => {
                                                verdict = NONE;
                                                break 'words;
                                            }
                                            UNDECIDED => verdict = UNDECIDED,
                                            _ => dart.rivals[w] &= !(1u64 << i),
                                        }
                                    }
                                }
                                nk[off] = verdict;
                                continue;
                            }
                            let x = &darts_ref[c * D..c * D + D];
                            let pc = prio_ref[c];
                            // Branch-free over the block, run by contiguous run: a
                            // rival is a dart of lower priority within the
                            // distance (a cell without a dart may hold a stale
                            // one, masked by its state; the home cell has the
                            // same priority, so it is never its own rival).
                            let (mut hit_accepted, mut hit_undecided) = (false, false);
                            let w = lay_ref.run_len;
                            let gaps = if cull {
                                let mut lo = [0.0f64; D];
                                lo[0] = k as f64 * side;
                                for b in 1..D {
                                    lo[b] = co[b] as f64 * side;
                                }
                                axis_gaps::<D>(x, &lo, side, lay_ref.reach)
                            } else {
                                [[0.0; CULL_WIDTH]; D]
                            };
                            let mut visit = |ri: usize, st: isize| {
                                let n0 = (c as isize + st) as usize;
                                // The usual run of 5 cells (reach 2) with a
                                // constant length, which unrolls.
                                let (bits, acc) = if w == 5 {
                                    run_rivals::<D>(
                                        &state_ref[n0..n0 + 5],
                                        &prio_ref[n0..n0 + 5],
                                        &darts_ref[n0 * D..(n0 + 5) * D],
                                        x,
                                        pc,
                                        r2,
                                    )
                                } else {
                                    run_rivals::<D>(
                                        &state_ref[n0..n0 + w],
                                        &prio_ref[n0..n0 + w],
                                        &darts_ref[n0 * D..(n0 + w) * D],
                                        x,
                                        pc,
                                        r2,
                                    )
                                };
                                hit_accepted |= acc;
                                hit_undecided |= bits != 0;
                                // Without a branch on bits (often mispredicted):
                                // OR-ing no bits changes nothing.
                                if rival_bits {
                                    let i = ri * w;
                                    dart.rivals[i / 64] |= bits << (i % 64);
                                    if i % 64 + w > 64 {
                                        dart.rivals[i / 64 + 1] |= bits >> (64 - i % 64);
                                    }
                                }
                            };
                            // No cell of a far run is within the distance.
                            near_runs_until(lay_ref, run_offs_ref, &gaps, near, |ri, st| {
                                visit(ri, st);
                                false
                            });
                            nk[off] = if hit_accepted {
                                NONE
                            } else if hit_undecided {
                                UNDECIDED
                            } else {
                                ACCEPTED
                            };
                        }
                    });
                // The verdicts become the state; the undecided stay listed.
                let next_ref = &next;
                state[interior.clone()]
                    .par_chunks_mut(slab)
                    .zip(undecided.par_iter_mut())
                    .enumerate()
                    .with_min_len(min_len)
                    .for_each(|(k, (sk, uk))| {
                        let base = (k + lay_ref.reach) * lay_ref.stride[0];
                        uk.retain(|dart| {
                            let off = lay_ref.inner[dart.cell as usize].0;
                            let v = next_ref[base + off];
                            sk[off] = v;
                            v == UNDECIDED
                        });
                    });
                if toroidal {
                    refresh(&lay, &mut state);
                }
                first_sweep = false;
                cancel.check()?;
            }
            // Placement of the accepted darts; every dart state back to NONE.
            let darts_ref = &darts;
            let work: usize = open.iter().map(Vec::len).sum();
            let min_len = (4096 * g / work.max(1)).max(1);
            fresh_cells.iter_mut().for_each(Vec::clear);
            let accepted: usize = pts[interior.start * D..interior.end * D]
                .par_chunks_mut(slab * D)
                .zip(born[interior.clone()].par_chunks_mut(slab))
                .zip(state[interior.clone()].par_chunks_mut(slab))
                .zip(open.par_iter_mut())
                .zip(fresh_cells[interior_slabs.clone()].par_iter_mut())
                .enumerate()
                .with_min_len(min_len)
                .map(|(k, ((((pk, bk), sk), ok), fk))| {
                    let base = (k + lay_ref.reach) * lay_ref.stride[0];
                    let mut placed = 0usize;
                    ok.retain(|&j| {
                        let off = lay_ref.inner[j as usize].0;
                        let c = base + off;
                        let s = sk[off];
                        sk[off] = NONE;
                        if s == ACCEPTED {
                            pk[off * D..off * D + D].copy_from_slice(&darts_ref[c * D..c * D + D]);
                            bk[off] = fresh + 1;
                            fk.push(c as u32);
                            placed += 1;
                            return false;
                        }
                        true
                    });
                    placed
                })
                .sum();
            total_points += accepted;
            if toroidal {
                refresh_coords(&lay, &mut pts);
                refresh(&lay, &mut born);
                for &(dst, src, _) in &lay.halo {
                    if born[src as usize] == fresh + 1 {
                        fresh_cells[dst as usize / slab].push(dst);
                    }
                }
            }
            // Later rounds add little (slivers finer than the sub-cells): stop
            // once a round adds under 1/STOP_FRACTION of the points.
            if round >= WHOLE_CELL_ROUNDS && accepted * STOP_FRACTION < total_points {
                break;
            }
            // Enough points for the caller: the later rounds would only add
            // points that its subset drops.
            if total_points >= enough {
                break;
            }
        }
        cancel.check()?;
        let mut out: Vec<f64> = try_vec(
            "radius",
            &|| format!("{total_points} points in {D}D"),
            total_points * D,
        )?;
        for k in 0..g {
            let base = (k + lay.reach) * lay.stride[0];
            for &(off, _) in &lay.inner {
                let c = base + off;
                if born[c] != 0 {
                    out.extend_from_slice(&pts[c * D..c * D + D]);
                }
            }
        }
        Ok(out)
    }};
}

/// The run as a sequence of rounds over per-slab lists of the open cells
/// (and, in the resolution, of the undecided darts), so that late rounds,
/// where few cells are still open, cost in proportion to those cells and not
/// to the grid. A cell's coverage mask is kept from round to round and only
/// meets the points placed in the previous round (an AND of per-point masks
/// does not depend on their order). The same output as the full-grid scan
/// of every round (tested against it).
fn run<const D: usize>(
    r: f64,
    toroidal: bool,
    seed: Seed,
    enough: usize,
    cancel: Cancel<'_>,
) -> Result<Vec<f64>, Error> {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: AVX2 was detected at run time.
        return unsafe { run_avx2::<D>(r, toroidal, seed, enough, cancel) };
    }
    run_portable::<D>(r, toroidal, seed, enough, cancel)
}

/// [`run`] compiled for AVX2 (no FMA, so the same arithmetic).
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn run_avx2<const D: usize>(
    r: f64,
    toroidal: bool,
    seed: Seed,
    enough: usize,
    cancel: Cancel<'_>,
) -> Result<Vec<f64>, Error> {
    run_body!(r, toroidal, seed, enough, cancel)
}

/// [`run`] for any target.
fn run_portable<const D: usize>(
    r: f64,
    toroidal: bool,
    seed: Seed,
    enough: usize,
    cancel: Cancel<'_>,
) -> Result<Vec<f64>, Error> {
    run_body!(r, toroidal, seed, enough, cancel)
}

/// The full-grid implementation this module had before per-slab open lists
/// (kept as the test oracle: [`run`] must match it bit for bit).
#[cfg(test)]
fn run_reference<const D: usize>(
    r: f64,
    toroidal: bool,
    seed: Seed,
    cancel: Cancel<'_>,
) -> Result<Vec<f64>, Error> {
    check_run::<D>(r)?;
    let lay = Layout::<D>::new(r, toroidal)?;
    let total = lay.total();
    let what = || format!("a parallel Poisson-disk grid of {total} cells in {D}D");
    let mut pts: Vec<f64> = try_filled("radius", &what, total * D, f64::NAN)?;
    let mut darts: Vec<f64> = try_filled("radius", &what, total * D, f64::NAN)?;
    let mut prio: Vec<u64> = try_filled("radius", &what, total, 0)?;
    let mut state: Vec<u8> = try_filled("radius", &what, total, NONE)?;
    let mut next: Vec<u8> = try_filled("radius", &what, total, NONE)?;
    // Halo cells are never open.
    let mut status: Vec<u8> = try_filled("radius", &what, total, POINT)?;
    let interior = lay.interior();
    for slab in status[interior.clone()].chunks_mut(lay.slab) {
        for &(off, _) in &lay.inner {
            slab[off] = OPEN;
        }
    }
    let r2 = r * r;
    let side = 1.0 / lay.g as f64;
    let q = subdivisions(D);
    let sub = side / q as f64;
    let g = lay.g;
    let slab = lay.slab;
    let min_len = (4096 / lay.inner.len().max(1)).max(1);
    let mut total_points = 0usize;
    for round in 0..PARALLEL_MAX_ROUNDS {
        cancel.check()?;
        let key = seed.derive(Stream::Block, u64::from(round)).0;
        let masked = round >= WHOLE_CELL_ROUNDS;
        // Darts: one per open cell, tested against the points.
        let pts_ref = &pts;
        let lay_ref = &lay;
        let open: usize = darts[interior.start * D..interior.end * D]
            .par_chunks_mut(slab * D)
            .zip(prio[interior.clone()].par_chunks_mut(slab))
            .zip(state[interior.clone()].par_chunks_mut(slab))
            .zip(status[interior.clone()].par_chunks_mut(slab))
            .enumerate()
            .with_min_len(min_len)
            .map(|(k, (((dk, pk), sk), tk))| {
                if cancel.is_set() {
                    return 0;
                }
                let base = (k + lay_ref.reach) * lay_ref.stride[0];
                let mut open = 0usize;
                for &(off, co) in &lay_ref.inner {
                    sk[off] = NONE;
                    if tk[off] != OPEN {
                        continue;
                    }
                    let c = base + off;
                    let mut cell = [0usize; D];
                    cell[0] = k;
                    for b in 1..D {
                        cell[b] = co[b] as usize;
                    }
                    let mut lo = [0.0f64; D];
                    for b in 0..D {
                        lo[b] = cell[b] as f64 * side;
                    }
                    let mask = if masked {
                        let m = uncovered(lay_ref, pts_ref, c, &lo, sub, q, r2);
                        if m == 0 {
                            tk[off] = CLOSED;
                            continue;
                        }
                        m
                    } else {
                        0
                    };
                    open += 1;
                    let mut id = 0u64;
                    for &v in &cell {
                        id = id * g as u64 + v as u64;
                    }
                    let mut z = Draws::new(key, id);
                    let x = dart(&mut z, &lo, masked.then_some(mask), q, sub, side);
                    if conflicts(lay_ref, pts_ref, c, &x, r2) {
                        continue;
                    }
                    dk[off * D..off * D + D].copy_from_slice(&x);
                    // The high half random, the low half the cell: all distinct.
                    pk[off] = (z.next() & !0xFFFF_FFFF) | id;
                    sk[off] = UNDECIDED;
                }
                open
            })
            .sum();
        cancel.check()?;
        if open == 0 {
            break;
        }
        if toroidal {
            refresh_coords(&lay, &mut darts);
            refresh(&lay, &mut prio);
            refresh(&lay, &mut state);
        }
        // Resolution: Jacobi sweeps until every dart is accepted or not.
        loop {
            let (darts_ref, prio_ref, state_ref) = (&darts, &prio, &state);
            let undecided: usize = next[interior.clone()]
                .par_chunks_mut(slab)
                .enumerate()
                .with_min_len(min_len)
                .map(|(k, nk)| {
                    let base = (k + lay_ref.reach) * lay_ref.stride[0];
                    let mut left = 0usize;
                    for &(off, _) in &lay_ref.inner {
                        let c = base + off;
                        let s = state_ref[c];
                        if s != UNDECIDED {
                            nk[off] = s;
                            continue;
                        }
                        let x = &darts_ref[c * D..c * D + D];
                        let pc = prio_ref[c];
                        let mut verdict = ACCEPTED;
                        for &dl in &lay_ref.block {
                            let n = (c as isize + dl) as usize;
                            let sn = state_ref[n];
                            if sn == NONE || prio_ref[n] >= pc {
                                continue;
                            }
                            let y = &darts_ref[n * D..n * D + D];
                            let mut d2 = 0.0;
                            for b in 0..D {
                                let t = x[b] - y[b];
                                d2 += t * t;
                            }
                            if d2 < r2 {
                                if sn == ACCEPTED {
                                    verdict = NONE;
                                    break;
                                }
                                verdict = UNDECIDED;
                            }
                        }
                        if verdict == UNDECIDED {
                            left += 1;
                        }
                        nk[off] = verdict;
                    }
                    left
                })
                .sum();
            if toroidal {
                refresh(&lay, &mut next);
            }
            std::mem::swap(&mut state, &mut next);
            if undecided == 0 {
                break;
            }
            cancel.check()?;
        }
        // Placement of the accepted darts.
        let (darts_ref, state_ref) = (&darts, &state);
        let accepted: usize = pts[interior.start * D..interior.end * D]
            .par_chunks_mut(slab * D)
            .zip(status[interior.clone()].par_chunks_mut(slab))
            .enumerate()
            .with_min_len(min_len)
            .map(|(k, (pk, tk))| {
                let base = (k + lay_ref.reach) * lay_ref.stride[0];
                let mut placed = 0usize;
                for &(off, _) in &lay_ref.inner {
                    let c = base + off;
                    if state_ref[c] == ACCEPTED {
                        pk[off * D..off * D + D].copy_from_slice(&darts_ref[c * D..c * D + D]);
                        tk[off] = POINT;
                        placed += 1;
                    }
                }
                placed
            })
            .sum();
        total_points += accepted;
        if toroidal {
            refresh_coords(&lay, &mut pts);
        }
        // Later rounds add little (slivers finer than the sub-cells): stop
        // once a round adds under 1/STOP_FRACTION of the points.
        if round >= WHOLE_CELL_ROUNDS && accepted * STOP_FRACTION < total_points {
            break;
        }
    }
    cancel.check()?;
    let mut count = 0usize;
    for k in 0..g {
        let base = (k + lay.reach) * lay.stride[0];
        for &(off, _) in &lay.inner {
            count += usize::from(status[base + off] == POINT);
        }
    }
    let mut out: Vec<f64> = try_vec("radius", &|| format!("{count} points in {D}D"), count * D)?;
    for k in 0..g {
        let base = (k + lay.reach) * lay.stride[0];
        for &(off, _) in &lay.inner {
            let c = base + off;
            if status[c] == POINT {
                out.extend_from_slice(&pts[c * D..c * D + D]);
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The buffer-free corner bits equal the buffered ones on random inputs.
    #[test]
    fn corner_bits_match_the_buffered_sums() {
        fn same<const D: usize>(seed: u64) {
            let q = subdivisions(D);
            let mut z = Draws::new(seed, D as u64);
            for _ in 0..2000 {
                let mut far = [[0.0f64; 8]; D];
                for row in far.iter_mut() {
                    for f in row.iter_mut().take(q) {
                        *f = unit_f64(z.next()) * 0.7;
                    }
                }
                // Some thresholds equal to a sum, to test the strict compare.
                let r2 = if z.next().is_multiple_of(4) {
                    far.iter().map(|row| row[1 % q]).fold(0.0, |a, v| a + v)
                } else {
                    unit_f64(z.next()) * D as f64 * 0.7
                };
                assert_eq!(
                    corner_bits(&far, q, r2),
                    corner_bits_reference(&far, q, r2),
                    "dim {D} seed {seed}"
                );
            }
        }
        for seed in 0..4 {
            same::<1>(seed);
            same::<2>(seed);
            same::<3>(seed);
            same::<4>(seed);
        }
    }

    /// A run told it has enough points stops after the round that gets
    /// there: it holds at least that many, all of them points of the
    /// saturated run (the same first rounds), and fewer than it.
    #[test]
    fn a_run_with_enough_points_keeps_the_first_rounds() {
        fn check<const D: usize>(r: f64, toroidal: bool, seed: u64) {
            let full = run::<D>(r, toroidal, Seed(seed), usize::MAX, Cancel::NEVER).unwrap();
            let m = full.len() / D;
            let all: std::collections::HashSet<Vec<u64>> = full
                .chunks_exact(D)
                .map(|p| p.iter().map(|v| v.to_bits()).collect())
                .collect();
            let mut last = 0;
            for enough in [1, m / 2, m * 9 / 10, m * 99 / 100, m] {
                let part = run::<D>(r, toroidal, Seed(seed), enough, Cancel::NEVER).unwrap();
                let k = part.len() / D;
                let what = format!("dim {D} r {r} toroidal {toroidal} seed {seed} enough {enough}");
                assert!(k >= enough && k <= m && k >= last, "{what}: {k} of {m}");
                assert!(
                    part.chunks_exact(D)
                        .all(|p| all.contains(&p.iter().map(|v| v.to_bits()).collect::<Vec<_>>())),
                    "{what}"
                );
                last = k;
            }
            // One round is far from saturation.
            let one = run::<D>(r, toroidal, Seed(seed), 1, Cancel::NEVER).unwrap();
            assert!(
                one.len() / D < m * 19 / 20,
                "dim {D}: {} of {m}",
                one.len() / D
            );
            // A run that would stop at its last round is the saturated one.
            let at_m = run::<D>(r, toroidal, Seed(seed), m, Cancel::NEVER).unwrap();
            assert!(at_m
                .iter()
                .zip(&full)
                .all(|(a, b)| a.to_bits() == b.to_bits()));
            assert_eq!(at_m.len(), full.len());
        }
        for toroidal in [true, false] {
            for seed in 0..2 {
                check::<1>(0.002, toroidal, seed);
                check::<2>(0.01, toroidal, seed);
                check::<3>(0.04, toroidal, seed);
                check::<4>(0.15, toroidal, seed);
            }
        }
    }

    /// The per-slab open lists give the full-grid scan's output bit for bit,
    /// in the AVX2 and the portable build.
    #[test]
    fn open_lists_match_the_full_grid_scan() {
        fn same<const D: usize>(r: f64, toroidal: bool, seed: u64) {
            let a = run::<D>(r, toroidal, Seed(seed), usize::MAX, Cancel::NEVER).unwrap();
            let b = run_reference::<D>(r, toroidal, Seed(seed), Cancel::NEVER).unwrap();
            // The portable build (the dispatch takes AVX2 where the CPU has it).
            let c = run_portable::<D>(r, toroidal, Seed(seed), usize::MAX, Cancel::NEVER).unwrap();
            assert!(
                a.len() == c.len() && a.iter().zip(&c).all(|(x, y)| x.to_bits() == y.to_bits()),
                "portable: dim {D} r {r} toroidal {toroidal} seed {seed}"
            );
            assert_eq!(
                a.len(),
                b.len(),
                "dim {D} r {r} toroidal {toroidal} seed {seed}"
            );
            assert!(
                a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()),
                "dim {D} r {r} toroidal {toroidal} seed {seed}"
            );
        }
        for toroidal in [true, false] {
            for seed in 0..3 {
                same::<1>(0.001, toroidal, seed);
                same::<1>(0.3, toroidal, seed);
                same::<2>(0.01, toroidal, seed);
                same::<2>(0.2, toroidal, seed);
                same::<3>(0.05, toroidal, seed);
                same::<3>(0.4, toroidal, seed);
                same::<4>(0.15, toroidal, seed);
            }
        }
        same::<2>(0.002, true, 9);
    }
}
