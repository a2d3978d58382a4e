//! Bounds on the star discrepancy where the exact value is out of reach.
//!
//! - **Lower bound**: threshold accepting after Gnewuch, Wahlström and
//!   Winzen (2012, "A new randomized algorithm to approximate the star
//!   discrepancy based on threshold accepting"): the search moves over the
//!   grid of point coordinates, in the volume scale `u = y^d` (so a step
//!   changes the box volume by similar amounts everywhere), the neighbourhood
//!   and the threshold shrink over the run, and every box visited is
//!   *snapped* to a critical box before it is valued: for the open side
//!   (`vol − count`) each coordinate grows, in a random order, until it meets
//!   a point (the volume grows, the count stays); for the closed side
//!   (`count − vol`) each coordinate shrinks to the largest coordinate of the
//!   points inside. Half the restarts search each side. The value is the
//!   local discrepancy of a box, so it is a certified lower bound.
//! - **Upper bound**: bracketing in the sense of Thiémard (2001, "An
//!   algorithm to compute bounds for the star discrepancy"): for a box
//!   `[a, b]` of corners, every corner `y` in it has
//!   `vol(y) − A_open(y)/n ≤ vol(b) − A_open(a)/n` and
//!   `A_closed(y)/n − vol(y) ≤ A_closed(b)/n − vol(a)`, so the largest such
//!   bracket over a cover of `[0, 1]^d` bounds `D*`. Instead of a fixed
//!   δ-cover the cover is refined where it matters: best first, the box of
//!   the largest bracket is halved along the coordinate that shrinks
//!   `vol(b) − vol(a)` most, and boxes whose bracket is already under the
//!   lower bound are dropped. Each box keeps the points of `[0, b] \ [0, a)`,
//!   so a split costs that many points. The bound holds after any number of
//!   splits; `upper − lower` is the stated gap.

use crate::cancel::Cancel;
use crate::error::Error;
use crate::points::PointsView;
use crate::seed::{next_below, next_f64, Seed, Stream};
use rayon::prelude::*;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Options of [`star_bracket`].
#[derive(Debug, Clone, Copy)]
pub struct BracketOptions {
    /// Threshold-accepting iterations per restart (default 20,000).
    pub iterations: u32,
    /// Restarts, half on each side of the local discrepancy (default 8).
    pub restarts: u32,
    /// Box splits of the upper bound (default 2^22, at most [`MAX_SPLITS`];
    /// the Python binding's default is [`default_max_splits`]`(n, d)`,
    /// fewer in high dimension).
    pub max_splits: usize,
    /// Memory of the best-first cover in 4-byte words (default 2^25, 128 MiB).
    pub max_kept: usize,
    /// Seed of the threshold accepting.
    pub seed: Seed,
}

impl Default for BracketOptions {
    fn default() -> Self {
        BracketOptions {
            iterations: 20_000,
            restarts: 8,
            max_splits: 1 << 22,
            max_kept: 1 << 25,
            seed: Seed(0),
        }
    }
}

/// Lower and upper bounds on the star discrepancy and how they were reached.
#[derive(Debug, Clone, PartialEq)]
pub struct StarBracket {
    /// The local discrepancy of the best box found (a certified lower bound).
    pub lower: f64,
    /// A certified upper bound, `≥ lower`.
    pub upper: f64,
    /// The corner of the best box found (empty when `lower_by` is `"grid"`).
    pub corner: Vec<f64>,
    /// Whether the best box is closed (`count − vol`) or open (`vol − count`).
    pub closed: bool,
    /// Box splits the upper bound took.
    pub splits: usize,
    /// Why the refinement stopped: `"closed"` (gap 0), `"splits"` (budget
    /// spent), `"memory"` (the allocator refused, or a depth-first stack
    /// would hold more than `max_kept` words) or `"resolution"` (the
    /// boxes left can no longer be halved in floating point).
    pub stopped: &'static str,
    /// Which search gave `lower`: `"snapping"` (the improved threshold
    /// accepting) or `"grid"` (the basic one of [`super::star::star_lower_bound`]).
    pub lower_by: &'static str,
}

/// Coordinates by column, with the per-axis grids of distinct values.
struct Cols {
    n: usize,
    d: usize,
    cols: Vec<Vec<f64>>,
    /// Sorted distinct coordinates of each axis, then 1.
    grids: Vec<Vec<f64>>,
}

impl Cols {
    fn new(points: PointsView<'_>) -> Cols {
        let (n, d) = (points.n(), points.dim);
        let cols: Vec<Vec<f64>> = (0..d)
            .map(|k| points.column(k).into_iter().map(|v| v + 0.0).collect())
            .collect();
        let grids = cols
            .iter()
            .map(|c| {
                let mut g = c.clone();
                g.push(1.0);
                g.sort_unstable_by(f64::total_cmp);
                g.dedup();
                g
            })
            .collect();
        Cols { n, d, cols, grids }
    }

    /// Open side: grows `z` (a copy of `y`) coordinate by coordinate in
    /// `order` until each meets a point; returns `vol(z) − #[0, z)/n`.
    #[allow(clippy::needless_range_loop)]
    fn snap_open(&self, y: &[f64], order: &[usize], viol: &mut Vec<u8>, z: &mut [f64]) -> f64 {
        let (n, d) = (self.n, self.d);
        z.copy_from_slice(y);
        viol.clear();
        viol.resize(n, 0);
        for k in 0..d {
            let c = &self.cols[k];
            let zk = z[k];
            for (v, &x) in viol.iter_mut().zip(c) {
                *v += (x >= zk) as u8;
            }
        }
        for &j in order {
            let c = &self.cols[j];
            let zj = z[j];
            let mut m: f64 = 1.0;
            for (&v, &x) in viol.iter().zip(c) {
                if v == 1 && x >= zj && x < m {
                    m = x;
                }
            }
            if m > zj {
                for (v, &x) in viol.iter_mut().zip(c) {
                    if x >= zj && x < m {
                        *v -= 1;
                    }
                }
                z[j] = m;
            }
        }
        let inside = viol.iter().filter(|&&v| v == 0).count();
        let vol: f64 = z.iter().product();
        vol - inside as f64 / n as f64
    }

    /// Closed side: shrinks `z` to the smallest box `[0, z]` holding the
    /// points of `[0, y]`; returns `#[0, z]/n − vol(z)`.
    #[allow(clippy::needless_range_loop)]
    fn snap_closed(&self, y: &[f64], inside: &mut Vec<u8>, z: &mut [f64]) -> f64 {
        let (n, d) = (self.n, self.d);
        inside.clear();
        inside.resize(n, 1);
        for k in 0..d {
            let yk = y[k];
            for (v, &x) in inside.iter_mut().zip(&self.cols[k]) {
                *v &= (x <= yk) as u8;
            }
        }
        let count = inside.iter().filter(|&&v| v == 1).count();
        for k in 0..d {
            let mut m: f64 = 0.0;
            for (&v, &x) in inside.iter().zip(&self.cols[k]) {
                if v == 1 && x > m {
                    m = x;
                }
            }
            z[k] = m;
        }
        let vol: f64 = z.iter().product();
        count as f64 / n as f64 - vol
    }

    /// Rounds `u^{1/d}` to the grid of axis `k`: up (open side) or down
    /// (closed side, 0 below the smallest coordinate).
    fn round(&self, k: usize, u: f64, up: bool) -> f64 {
        let y = u.clamp(0.0, 1.0).powf(1.0 / self.d as f64);
        let g = &self.grids[k];
        let i = g.partition_point(|&v| v < y);
        if up {
            g[i.min(g.len() - 1)]
        } else if i < g.len() && g[i] == y {
            y
        } else if i == 0 {
            0.0
        } else {
            g[i - 1]
        }
    }
}

struct Search<'a> {
    c: &'a Cols,
    closed: bool,
    order: Vec<usize>,
    scratch: Vec<u8>,
    z: Vec<f64>,
}

impl Search<'_> {
    fn eval(&mut self, y: &[f64], rng: &mut rand_pcg::Pcg64Mcg) -> f64 {
        if self.closed {
            self.c.snap_closed(y, &mut self.scratch, &mut self.z)
        } else {
            // A random order of the coordinates for the greedy growth.
            for i in (1..self.order.len()).rev() {
                let j = next_below(rng, i as u64 + 1) as usize;
                self.order.swap(i, j);
            }
            self.c
                .snap_open(y, &self.order, &mut self.scratch, &mut self.z)
        }
    }

    fn neighbour(&self, y: &[f64], w: f64, rng: &mut rand_pcg::Pcg64Mcg, out: &mut [f64]) {
        let d = self.c.d;
        out.copy_from_slice(y);
        // Move mc random coordinates, mc uniform in 1..=d.
        let mc = 1 + next_below(rng, d as u64) as usize;
        for _ in 0..mc {
            let k = next_below(rng, d as u64) as usize;
            let u = y[k].powi(d as i32) + (2.0 * next_f64(rng) - 1.0) * w;
            out[k] = self.c.round(k, u, !self.closed);
        }
    }
}

/// One restart of threshold accepting; returns (value, corner).
fn restart(
    c: &Cols,
    closed: bool,
    iters: usize,
    seed: Seed,
    r: u64,
    cancel: Cancel<'_>,
) -> (f64, Vec<f64>) {
    let d = c.d;
    let mut rng = seed.rng(Stream::Block, r);
    let mut s = Search {
        c,
        closed,
        order: (0..d).collect(),
        scratch: Vec::new(),
        z: vec![0.0; d],
    };
    let mut y: Vec<f64> = (0..d)
        .map(|k| c.round(k, next_f64(&mut rng), !closed))
        .collect();
    let mut cur = s.eval(&y, &mut rng);
    let mut best = cur;
    let mut best_z = s.z.clone();
    let mut cand = vec![0.0; d];
    // Threshold scale: mean change to a wide neighbour, sampled.
    let samples = 16.min(iters).max(1);
    let mut t0 = 0.0;
    for _ in 0..samples {
        s.neighbour(&y, 0.25, &mut rng, &mut cand);
        t0 += (s.eval(&cand, &mut rng) - cur).abs();
    }
    t0 /= samples as f64;
    for it in 0..iters {
        if it % 64 == 0 && cancel.is_set() {
            break;
        }
        let frac = 1.0 - it as f64 / iters as f64;
        let w = 0.25 * frac * frac + 0.5 / c.n as f64;
        let threshold = 0.5 * t0 * frac * frac;
        s.neighbour(&y, w, &mut rng, &mut cand);
        let v = s.eval(&cand, &mut rng);
        if v > best {
            best = v;
            best_z.copy_from_slice(&s.z);
        }
        if v >= cur - threshold {
            std::mem::swap(&mut y, &mut cand);
            cur = v;
        }
    }
    (best, best_z)
}

/// A lower bound by improved threshold accepting; returns (value, corner,
/// closed side).
///
/// # Errors
/// Bad points, zero iterations or restarts, [`Error::Cancelled`].
pub fn star_lower_bound_ta(
    points: PointsView<'_>,
    iterations: u32,
    restarts: u32,
    seed: Seed,
    cancel: Cancel<'_>,
) -> Result<(f64, Vec<f64>, bool), Error> {
    points.check_unit_cube("star discrepancy")?;
    if iterations == 0 || restarts == 0 {
        return Err(Error::param(
            "iterations",
            "threshold accepting needs iterations >= 1 and restarts >= 1",
        ));
    }
    let c = Cols::new(points);
    let runs: Vec<(f64, Vec<f64>, bool)> = (0..restarts as u64)
        .into_par_iter()
        .map(|r| {
            let closed = r % 2 == 1;
            let (v, z) = restart(&c, closed, iterations as usize, seed, r, cancel);
            (v, z, closed)
        })
        .collect();
    cancel.check()?;
    // The first restart with the largest value (independent of threads).
    let mut best = runs[0].clone();
    for r in runs.into_iter().skip(1) {
        if r.0 > best.0 {
            best = r;
        }
    }
    Ok(best)
}

struct Box_ {
    bound: f64,
    a: Vec<f64>,
    b: Vec<f64>,
    open_a: usize,
    /// The points of `[0, b] \ [0, a)`.
    rel: Vec<u32>,
    /// Per point of `rel`, the axes `k` with `x_k ≥ a_k` (≥ 1: the point
    /// is not in `[0, a)`); empty beyond [`VIOL_MAX_DIM`] dimensions.
    viol: Vec<u8>,
}

/// Dimensions up to which boxes count each point's violated axes (`u8`).
const VIOL_MAX_DIM: usize = 255;

impl Box_ {
    /// Heap bytes of the point references.
    fn ref_bytes(&self) -> usize {
        self.rel.len() * 4 + self.viol.len()
    }
}

impl PartialEq for Box_ {
    fn eq(&self, o: &Self) -> bool {
        self.bound.total_cmp(&o.bound) == Ordering::Equal
    }
}
impl Eq for Box_ {}
impl PartialOrd for Box_ {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Box_ {
    fn cmp(&self, o: &Self) -> Ordering {
        self.bound.total_cmp(&o.bound)
    }
}

fn bracket(va: f64, vb: f64, open_a: usize, rel: usize, inv: f64) -> f64 {
    (vb - open_a as f64 * inv).max((open_a + rel) as f64 * inv - va)
}

/// Gap below which the bracketing counts a box as closed.
pub const CLOSE_GAP: f64 = 1e-12;

/// Largest split budget of [`star_bracket`] (2^24): the depth-first phase
/// holds no memory, so the budget alone bounds its time.
pub const MAX_SPLITS: usize = 1 << 24;

/// Reused buffers of [`split`]'s candidate child lists.
#[derive(Default)]
struct Scratch {
    rel_lo: Vec<u32>,
    viol_lo: Vec<u8>,
    rel_hi: Vec<u32>,
    viol_hi: Vec<u8>,
}

impl Scratch {
    fn grow(&mut self, m: usize) {
        if self.rel_lo.len() < m {
            self.rel_lo.resize(m, 0);
            self.viol_lo.resize(m, 0);
            self.rel_hi.resize(m, 0);
            self.viol_hi.resize(m, 0);
        }
    }
}

/// The default split budget for `n` points in `d` dimensions: 2^22, fewer
/// where a split costs more (a split touches up to `n` point references
/// and `O(d)` corner coordinates): `2^35 / (512 d + n)`, at least 2^12. A
/// few seconds of CPU at d = 6, n = 4,096; half a second at d = 1,000.
pub fn default_max_splits(n: usize, d: usize) -> usize {
    let cost = 512usize.saturating_mul(d).saturating_add(n).max(1);
    ((1usize << 35) / cost).clamp(1 << 12, 1 << 22)
}

/// Halves `bx` (see [`star_upper_bound_bracketing`]) into its lower and
/// upper child; `None` when no axis can be halved in floating point any
/// more (the box's bracket is final). Each child is its bracket and, when
/// `need(bracket)`, the box itself (a child to refine needs its points;
/// one that is dropped or a leaf only needs its count).
fn split(
    c: &Cols,
    bx: &Box_,
    inv: f64,
    need: impl Fn(f64) -> bool,
    sc: &mut Scratch,
) -> Option<[(f64, Option<Box_>); 2]> {
    let d = c.d;
    // The axis whose halving removes the most of vol(b) − vol(a): the
    // largest (b_k − a_k) Π_{i≠k} b_i = vol(b) (1 − a_k / b_k), so the
    // smallest a_k / b_k (b_k > 0: b only halves towards a ≥ 0). O(d)
    // a split; the product form was O(d²), 0.7 ms a split in 1000-D,
    // and underflowed to ties in high dimension. Axes whose midpoint is
    // no longer strictly inside (adjacent floats) are skipped.
    let mut j = usize::MAX;
    let mut ratio = f64::INFINITY;
    for k in 0..d {
        let r = bx.a[k] / bx.b[k];
        let s = 0.5 * (bx.a[k] + bx.b[k]);
        if r < ratio && s > bx.a[k] && s < bx.b[k] {
            ratio = r;
            j = k;
        }
    }
    if j == usize::MAX {
        return None;
    }
    let s = 0.5 * (bx.a[j] + bx.b[j]);
    let aj = bx.a[j];
    let col = &c.cols[j];
    let counted = !bx.viol.is_empty();
    // Lower child (b_j = s): the points with x_j ≤ s. Upper child
    // (a_j = s): the points not moved into [0, a), those whose only
    // violated axis was j with a_j ≤ x_j < s. One branch-free pass
    // writes both candidate lists into the scratch.
    let m = bx.rel.len();
    sc.grow(m);
    let (rl, vl, rh, vh) = (
        &mut sc.rel_lo[..m],
        &mut sc.viol_lo[..m],
        &mut sc.rel_hi[..m],
        &mut sc.viol_hi[..m],
    );
    let (mut n_lo, mut n_hi) = (0usize, 0usize);
    if counted {
        for (&p, &v) in bx.rel.iter().zip(&bx.viol) {
            let xj = col[p as usize];
            let inside = (xj >= aj) & (xj < s);
            let moves = (v == 1) & inside;
            rl[n_lo] = p;
            vl[n_lo] = v;
            n_lo += (xj <= s) as usize;
            rh[n_hi] = p;
            vh[n_hi] = v - inside as u8;
            n_hi += (!moves) as usize;
        }
    } else {
        for &p in &bx.rel {
            let xj = col[p as usize];
            let moves = xj < s && (0..d).all(|k| k == j || c.cols[k][p as usize] < bx.a[k]);
            rl[n_lo] = p;
            n_lo += (xj <= s) as usize;
            rh[n_hi] = p;
            n_hi += (!moves) as usize;
        }
    }
    let moved = m - n_hi;
    // The children's corners differ from the parent's in axis j only:
    // their volumes need no copies (the same products, so the same bits).
    let with = |x: &[f64]| -> f64 {
        x.iter()
            .enumerate()
            .map(|(k, &v)| if k == j { s } else { v })
            .product()
    };
    let (va, vb): (f64, f64) = (bx.a.iter().product(), bx.b.iter().product());
    let bound_lo = bracket(va, with(&bx.b), bx.open_a, n_lo, inv);
    let bound_hi = bracket(with(&bx.a), vb, bx.open_a + moved, n_hi, inv);
    let keep = |v: &[u8], k: usize| if counted { v[..k].to_vec() } else { Vec::new() };
    let lo = need(bound_lo).then(|| {
        let mut b = bx.b.clone();
        b[j] = s;
        Box_ {
            bound: bound_lo,
            a: bx.a.clone(),
            b,
            open_a: bx.open_a,
            rel: rl[..n_lo].to_vec(),
            viol: keep(vl, n_lo),
        }
    });
    let hi = need(bound_hi).then(|| {
        let mut a = bx.a.clone();
        a[j] = s;
        Box_ {
            bound: bound_hi,
            a,
            b: bx.b.clone(),
            open_a: bx.open_a + moved,
            rel: rh[..n_hi].to_vec(),
            viol: keep(vh, n_hi),
        }
    });
    Some([(bound_lo, lo), (bound_hi, hi)])
}

/// One depth-first pass at threshold `u` over the live boxes: every box
/// whose bracket exceeds `u` is halved until each leaf's is at most `u`
/// (or can no longer be halved). Returns the largest leaf bracket (a
/// certified bound over the boxes' union, `≤ u` but for unsplittable
/// leaves) and the splits taken, or `None` when more than `budget` splits
/// were needed. Memory is the depth-first stack, not the cover. The
/// outcome is the same on any thread count: the pass fails exactly when
/// the splits it needs exceed `budget`.
#[allow(clippy::too_many_arguments)]
fn deepen(
    c: &Cols,
    live: &[Box_],
    u: f64,
    floor: f64,
    budget: usize,
    stack_cap: usize,
    inv: f64,
    cancel: Cancel<'_>,
) -> Result<Pass, Error> {
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering as AO};
    let used = AtomicUsize::new(0);
    let over = AtomicBool::new(false);
    let full = AtomicBool::new(false);
    let stopped = AtomicBool::new(false);
    let per_box = |root: &Box_| -> (f64, usize) {
        let mut worst = f64::NEG_INFINITY;
        let mut stack: Vec<Box_> = Vec::new();
        // Bytes of point references on the stack, held to `stack_cap`.
        let held = std::cell::Cell::new(0usize);
        let mut local = 0usize;
        let mut total = 0usize;
        let sc = std::cell::RefCell::new(Scratch::default());
        let visit = |bx: &Box_, stack: &mut Vec<Box_>, worst: &mut f64| -> bool {
            match split(c, bx, inv, |v| v > u, &mut sc.borrow_mut()) {
                None => {
                    *worst = worst.max(bx.bound);
                    false
                }
                Some(children) => {
                    for (bound, child) in children {
                        match child {
                            Some(child) => {
                                held.set(held.get() + child.ref_bytes());
                                stack.push(child);
                            }
                            None if bound > floor => *worst = worst.max(bound),
                            None => {}
                        }
                    }
                    if held.get() > stack_cap {
                        full.store(true, AO::Relaxed);
                    }
                    true
                }
            }
        };
        let mut step = |bx: &Box_, stack: &mut Vec<Box_>, worst: &mut f64| -> bool {
            if visit(bx, stack, worst) {
                local += 1;
                total += 1;
                if local == 256 {
                    let now = used.fetch_add(local, AO::Relaxed) + local;
                    local = 0;
                    if now > budget {
                        over.store(true, AO::Relaxed);
                    }
                    if cancel.is_set() {
                        stopped.store(true, AO::Relaxed);
                    }
                }
            }
            !(over.load(AO::Relaxed) || full.load(AO::Relaxed) || stopped.load(AO::Relaxed))
        };
        if step(root, &mut stack, &mut worst) {
            while let Some(bx) = stack.pop() {
                held.set(held.get() - bx.ref_bytes());
                if !step(&bx, &mut stack, &mut worst) {
                    break;
                }
            }
        }
        let now = used.fetch_add(local, AO::Relaxed) + local;
        if now > budget {
            over.store(true, AO::Relaxed);
        }
        (worst, total)
    };
    let roots: Vec<&Box_> = live.iter().filter(|b| b.bound > u).collect();
    let (worst, total) = roots
        .par_iter()
        .with_max_len(1)
        .map(|b| per_box(b))
        .reduce(|| (f64::NEG_INFINITY, 0), |x, y| (x.0.max(y.0), x.1 + y.1));
    cancel.check()?;
    // A stack over its cap (deterministic: each root's walk is sequential)
    // ends the pass even where the budget would also have run out.
    if full.load(AO::Relaxed) {
        return Ok(Pass::Memory);
    }
    if over.load(AO::Relaxed) || total > budget {
        return Ok(Pass::Budget);
    }
    // Boxes already at or under u keep their own brackets.
    let kept = live
        .iter()
        .filter(|b| b.bound <= u)
        .fold(worst, |w, b| w.max(b.bound));
    Ok(Pass::Done(kept, total))
}

/// How a depth-first pass ended.
enum Pass {
    /// Certified: the largest leaf bracket, and the splits taken.
    Done(f64, usize),
    /// More splits needed than the budget left.
    Budget,
    /// A stack held more than its cap of point references.
    Memory,
}

/// An upper bound by adaptive bracketing, dropping boxes under `lower`;
/// returns (upper, splits, why it stopped). Boxes whose bracket is within
/// [`CLOSE_GAP`] of `lower` count as closed, so a closed bracket's upper
/// bound is `lower + CLOSE_GAP`. `max_kept` caps the live boxes' memory
/// in 4-byte units (one per point reference, `4d + 8` per box).
///
/// Two phases share the `max_splits` budget. Best first, the box of the
/// largest bracket is halved until the cover closes, the budget is spent
/// or the live boxes reach `max_kept`. From there the cover is refined
/// depth first against a threshold `u` (each pass certifies `D* ≤ u` and
/// holds only its stack), `u` lowered towards the floor by the gap the
/// remaining budget is predicted to reach (pass cost ∝ gap^−e, `e` fitted
/// from the passes so far, `d` at first). A pass that would exceed the
/// budget stops the refinement at the last certified `u`, as does a pass
/// whose stack (on any thread) would hold more than `max_kept` words.
///
/// # Errors
/// Bad points, [`Error::Cancelled`].
pub fn star_upper_bound_bracketing(
    points: PointsView<'_>,
    lower: f64,
    max_splits: usize,
    max_kept: usize,
    cancel: Cancel<'_>,
) -> Result<(f64, usize, &'static str), Error> {
    points.check_unit_cube("star discrepancy")?;
    if max_splits > MAX_SPLITS {
        return Err(Error::param(
            "max_splits",
            format!("the bracketing takes at most MAX_SPLITS = 2^24 = {MAX_SPLITS} splits, got {max_splits}"),
        ));
    }
    let c = Cols::new(points);
    let (n, d) = (c.n, c.d);
    let inv = 1.0 / n as f64;
    let mut heap = BinaryHeap::new();
    let root_a = vec![0.0; d];
    let root_b = vec![1.0; d];
    let rel: Vec<u32> = (0..n as u32).collect();
    // Every point violates every axis of a = 0.
    let viol = if d <= VIOL_MAX_DIM {
        vec![d as u8; n]
    } else {
        Vec::new()
    };
    let root = Box_ {
        bound: bracket(root_a.iter().product(), root_b.iter().product(), 0, n, inv),
        a: root_a,
        b: root_b,
        open_a: 0,
        rel,
        viol,
    };
    // Boxes within CLOSE_GAP of the lower bound count as closed: the
    // brackets converge on the maximum from above and may never reach it
    // in floating point (one point in 1-D refined forever otherwise).
    let floor = lower + CLOSE_GAP;
    // Memory in 4-byte units: each live box holds its 2d corner
    // coordinates (f64) and about 8 more words, each point reference one
    // (and a byte of violated axes up to VIOL_MAX_DIM dimensions).
    let per_box = 4 * (4 * d + 8);
    let cap = max_kept.saturating_mul(4);
    let mut kept = root.ref_bytes();
    heap.push(root);
    let mut splits = 0usize;
    let mut stopped = "splits";
    let mut refused = f64::NEG_INFINITY;
    // Boxes that can no longer be halved: their brackets are final.
    let mut fixed = f64::NEG_INFINITY;
    let mut sc = Scratch::default();
    while let Some(top) = heap.peek() {
        if top.bound <= floor {
            stopped = "closed";
            break;
        }
        if splits >= max_splits {
            break;
        }
        if kept.saturating_add(heap.len().saturating_mul(per_box)) > cap {
            stopped = "memory";
            break;
        }
        if splits.is_multiple_of(1024) {
            cancel.check()?;
        }
        let bx = heap.pop().unwrap_or_else(|| unreachable!());
        kept -= bx.ref_bytes();
        let Some(children) = split(&c, &bx, inv, |v| v > floor, &mut sc) else {
            fixed = fixed.max(bx.bound);
            continue;
        };
        splits += 1;
        if heap.try_reserve(2).is_err() {
            // The allocator refused: stop, keeping the children's bound.
            stopped = "memory";
            refused = refused.max(children[0].0).max(children[1].0);
            break;
        }
        for child in children.into_iter().filter_map(|(_, b)| b) {
            kept += child.ref_bytes();
            heap.push(child);
        }
    }
    if heap.is_empty() {
        stopped = "closed"; // every box dropped: nothing above the floor is left
    }
    let mut upper = heap
        .peek()
        .map_or(floor, |t| t.bound.max(floor))
        .max(refused)
        .max(fixed);
    if stopped == "memory" && refused == f64::NEG_INFINITY && splits == max_splits {
        stopped = "splits"; // the cover was full when the budget ran out
    }
    if stopped == "memory" && refused == f64::NEG_INFINITY && splits < max_splits {
        let live = heap.into_vec();
        // The last pass: (gap reached, splits it took); the best-first
        // phase counts as the first.
        let mut last = (upper - floor, splits.max(1));
        let mut expo = d as f64;
        stopped = "splits";
        loop {
            let left = max_splits - splits;
            if left == 0 {
                break;
            }
            // The gap whose pass is predicted to take half what is left.
            let want = 0.5 * left as f64;
            let ratio = (last.1 as f64 / want).powf(1.0 / expo).clamp(0.05, 0.9);
            let gap = (upper - floor) * ratio;
            let u = if gap <= CLOSE_GAP { floor } else { floor + gap };
            let (worst, used) = match deepen(&c, &live, u, floor, left, cap, inv, cancel)? {
                Pass::Done(worst, used) => (worst, used),
                Pass::Budget => {
                    splits = max_splits;
                    break;
                }
                Pass::Memory => {
                    stopped = "memory";
                    break;
                }
            };
            splits += used;
            let reached = worst.max(floor).max(fixed);
            if reached >= upper {
                // Held by boxes that can no longer be halved.
                upper = reached.min(upper);
                stopped = "resolution";
                break;
            }
            let g = (reached - floor).max(CLOSE_GAP);
            if last.0 > g && used > last.1 {
                let e = (used as f64 / last.1 as f64).ln() / (last.0 / g).ln();
                expo = e.clamp(1.0, 2.0 * d as f64);
            }
            last = (g, used.max(1));
            upper = reached;
            if upper <= floor {
                stopped = "closed";
                break;
            }
        }
    }
    if stopped == "closed" && fixed > floor {
        stopped = "resolution";
    }
    Ok((upper.min(1.0).max(lower), splits, stopped))
}

/// Lower and upper bounds on the star discrepancy: threshold accepting,
/// then bracketing refined against that lower bound.
///
/// # Errors
/// Bad points or options, [`Error::Cancelled`].
pub fn star_bracket(
    points: PointsView<'_>,
    opts: &BracketOptions,
    cancel: Cancel<'_>,
) -> Result<StarBracket, Error> {
    let (ta, corner, closed) =
        star_lower_bound_ta(points, opts.iterations, opts.restarts, opts.seed, cancel)?;
    // The basic search over the grid finds the maximum of small sets more
    // often; the snapping search wins in higher dimension. Keep the better.
    let basic = super::star::StarOptions {
        iterations: opts.iterations,
        restarts: opts.restarts,
        seed: opts.seed,
        ..Default::default()
    };
    let grid = super::star::star_lower_bound_with(points, &basic, cancel)?;
    let (lower, lower_by, corner, closed) = if grid > ta {
        (grid, "grid", Vec::new(), false)
    } else {
        (ta, "snapping", corner, closed)
    };
    let (upper, splits, stopped) =
        star_upper_bound_bracketing(points, lower, opts.max_splits, opts.max_kept, cancel)?;
    Ok(StarBracket {
        lower,
        upper,
        corner,
        closed,
        splits,
        stopped,
        lower_by,
    })
}
