//! BSP-OT: bijective transport matchings by binary space partitioning.
//!
//! Genest, Bonneel, Nivoliers, Coeurjolly 2025, "BSP-OT: Sparse transport
//! plans between discrete measures in loglinear time", ACM TOG (SIGGRAPH
//! Asia). A BSP matching splits both clouds (equal sizes) at the median of
//! their projections on one direction and recurses on the two halves, so
//! the i-th leaf of X is matched to the i-th leaf of Y: O(n log n). With
//! Gaussian slicing (default for d ≤ 64) the direction at each node is an
//! eigenvector, drawn at random, of the W2 transport map between Gaussian
//! fits of the two sub-clouds, `T = A^{-½} (A^{½} B A^{½})^{½} A^{-½}`;
//! below 50 points, and without Gaussian slicing, directions are random,
//! orthogonalised against the parent's. Several trees give several
//! bijections, merged in tree order: the union of two bijections splits
//! into alternating cycles, on each of which either one is a perfect
//! matching, and the cheaper one is kept (cost never above either input);
//! then pairs of X points adjacent in a tree's leaf order swap their
//! targets when that lowers the cost (2-swaps), in sweeps over all trees'
//! orders once every tree is merged (4 rounds up to 2^17 points, 2 above). Cost: squared Euclidean.
//!
//! Trees are built in parallel from per-tree seeds and merged in order, so
//! the result does not depend on the thread count. The fast path (compact
//! f32 records, one-pass median splits, exact 2–3-point leaves, a guided
//! merge after the cycle merge, merges on relabelled indices) is in
//! `bsp_fast`; [`bsp_matching_reference`] keeps the previous path.

use crate::cancel::Cancel;
use crate::error::Error;
use crate::seed::{next_below, next_f64, Seed, Stream};
use rayon::prelude::*;

/// 2-swap sweeps over all trees' orders after the merges: up to 4 rounds
/// below 2^17 points, 2 above (where a round costs about a tree). Sweeping
/// after every merge instead costs more and gained nothing in our tests.
pub(super) fn final_rounds(n: usize) -> usize {
    if n <= 1 << 17 {
        4
    } else {
        2
    }
}

/// A bijection `X[i] → Y[perm[i]]` and its cost Σ |X_i − Y_perm(i)|².
#[derive(Debug, Clone, PartialEq)]
pub struct Matching {
    /// The permutation.
    pub perm: Vec<u32>,
    /// Total squared Euclidean cost.
    pub cost: f64,
}

/// The most BSP trees one call builds: each costs O(n log n) and keeps an
/// O(n) plan, and beyond a few dozen the matching no longer improves.
pub const MAX_TREES: usize = 65_536;

/// Refuses 0 trees or more than [`MAX_TREES`] (2^31 trees once aborted the
/// process allocating their plans; found by `tests/test_fuzz.py`).
pub(super) fn check_trees(trees: usize) -> Result<(), Error> {
    if trees == 0 || trees > MAX_TREES {
        return Err(Error::param(
            "trees",
            format!("{trees} is outside 1..={MAX_TREES}; at least one tree is needed, and a few dozen are plenty"),
        ));
    }
    Ok(())
}

/// Options of [`bsp_matching`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BspOptions {
    /// Number of BSP trees (16).
    pub trees: usize,
    /// Gaussian slicing (None: for d ≤ 64).
    pub gaussian: Option<bool>,
    /// The seed of the random directions.
    pub seed: Seed,
}

impl Default for BspOptions {
    fn default() -> Self {
        BspOptions {
            trees: 16,
            gaussian: None,
            seed: Seed(0),
        }
    }
}

#[inline]
pub(super) fn sq_dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// Cost Σ |X_i − Y_perm(i)|² of a bijection.
pub fn matching_cost(x: &[f64], y: &[f64], dim: usize, perm: &[u32]) -> f64 {
    x.par_chunks_exact(dim)
        .zip(perm.par_iter())
        .map(|(p, &j)| sq_dist(p, &y[j as usize * dim..(j as usize + 1) * dim]))
        .collect::<Vec<f64>>()
        .iter()
        .sum()
}

/// Eigen-decomposition of a symmetric d × d matrix (row-major) by cyclic
/// Jacobi rotations: (eigenvalues, eigenvectors as columns).
pub(super) fn symmetric_eigen(a: &[f64], d: usize) -> (Vec<f64>, Vec<f64>) {
    let mut m = a.to_vec();
    let mut v = vec![0.0; d * d];
    for i in 0..d {
        v[i * d + i] = 1.0;
    }
    for _sweep in 0..64 {
        let off: f64 = (0..d)
            .flat_map(|i| (0..d).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| m[i * d + j] * m[i * d + j])
            .sum();
        let diag: f64 = (0..d).map(|i| m[i * d + i] * m[i * d + i]).sum();
        if off <= 1e-30 * diag.max(1e-300) {
            break;
        }
        for p in 0..d {
            for q in p + 1..d {
                let apq = m[p * d + q];
                if apq.abs() < 1e-300 {
                    continue;
                }
                let (app, aqq) = (m[p * d + p], m[q * d + q]);
                let theta = (aqq - app) / (2.0 * apq);
                let sign = if theta >= 0.0 { 1.0 } else { -1.0 };
                let t = sign / (theta.abs() + (theta * theta + 1.0).sqrt());
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..d {
                    let (mkp, mkq) = (m[k * d + p], m[k * d + q]);
                    m[k * d + p] = c * mkp - s * mkq;
                    m[k * d + q] = s * mkp + c * mkq;
                }
                for k in 0..d {
                    let (mpk, mqk) = (m[p * d + k], m[q * d + k]);
                    m[p * d + k] = c * mpk - s * mqk;
                    m[q * d + k] = s * mpk + c * mqk;
                }
                for k in 0..d {
                    let (vkp, vkq) = (v[k * d + p], v[k * d + q]);
                    v[k * d + p] = c * vkp - s * vkq;
                    v[k * d + q] = s * vkp + c * vkq;
                }
            }
        }
    }
    ((0..d).map(|i| m[i * d + i]).collect(), v)
}

/// f(S) for a symmetric positive semi-definite S, through its eigenvalues.
pub(super) fn spectral(s: &[f64], d: usize, f: impl Fn(f64) -> f64) -> Vec<f64> {
    let (w, v) = symmetric_eigen(s, d);
    let fw: Vec<f64> = w.iter().map(|&x| f(x.max(0.0))).collect();
    let mut out = vec![0.0; d * d];
    for i in 0..d {
        for j in 0..d {
            out[i * d + j] = (0..d).map(|k| v[i * d + k] * fw[k] * v[j * d + k]).sum();
        }
    }
    out
}

pub(super) fn matmul(a: &[f64], b: &[f64], d: usize) -> Vec<f64> {
    let mut out = vec![0.0; d * d];
    for i in 0..d {
        for k in 0..d {
            let aik = a[i * d + k];
            for j in 0..d {
                out[i * d + j] += aik * b[k * d + j];
            }
        }
    }
    out
}

/// An order-preserving u64 key of `x` whose low bits (`mask`) hold `i`.
#[inline]
fn pack(x: f64, i: usize, mask: u64) -> u64 {
    let b = x.to_bits();
    let o = if b >> 63 == 1 { !b } else { b | (1 << 63) };
    (o & !mask) | i as u64
}

/// One cloud being partitioned: original indices and a copy of the
/// coordinates, all permuted together so every pass reads memory in order.
struct Cloud {
    d: usize,
    ids: Vec<u32>,
    pts: Vec<f64>,
    scratch_order: Vec<u64>,
    scratch_pts: Vec<f64>,
    scratch_ids: Vec<u32>,
}

impl Cloud {
    fn new(src: &[f64], d: usize) -> Self {
        let n = src.len() / d;
        Cloud {
            d,
            ids: (0..n as u32).collect(),
            pts: src.to_vec(),
            scratch_order: Vec::new(),
            scratch_pts: Vec::new(),
            scratch_ids: Vec::new(),
        }
    }

    /// Reorders [lo, hi) so that its first `k − lo` points have the smallest
    /// projections on `dir`. Keys pack the projection's order-preserving bits
    /// with the position in their low ⌈log₂ m⌉ bits (a total, deterministic
    /// order; projections closer than 2^(bits−53) relative are ordered by
    /// position), so the standard library's introselect runs on plain u64.
    fn partition(&mut self, lo: usize, hi: usize, k: usize, dir: &[f64]) {
        let d = self.d;
        let m = hi - lo;
        let mask = (m as u64).next_power_of_two() - 1;
        let order = &mut self.scratch_order;
        order.clear();
        let pts = &self.pts[lo * d..hi * d];
        if d == 3 {
            let (u, v, w) = (dir[0], dir[1], dir[2]);
            order.extend(
                pts.chunks_exact(3)
                    .enumerate()
                    .map(|(i, p)| pack(p[0] * u + p[1] * v + p[2] * w, i, mask)),
            );
        } else {
            order.extend(
                pts.chunks_exact(d)
                    .enumerate()
                    .map(|(i, p)| pack(p.iter().zip(dir).map(|(a, b)| a * b).sum(), i, mask)),
            );
        }
        order.select_nth_unstable(k - lo);
        let buf = &mut self.scratch_pts;
        buf.resize(m * d, 0.0);
        let ids = &mut self.scratch_ids;
        ids.resize(m, 0);
        let src_ids = &self.ids[lo..hi];
        // Element-wise copies: a slice copy of d values would call memmove.
        if d == 3 {
            for (j, &key) in order.iter().enumerate() {
                let i = (key & mask) as usize;
                buf[3 * j] = pts[3 * i];
                buf[3 * j + 1] = pts[3 * i + 1];
                buf[3 * j + 2] = pts[3 * i + 2];
                ids[j] = src_ids[i];
            }
        } else {
            for (j, &key) in order.iter().enumerate() {
                let i = (key & mask) as usize;
                for c in 0..d {
                    buf[j * d + c] = pts[i * d + c];
                }
                ids[j] = src_ids[i];
            }
        }
        self.pts[lo * d..hi * d].copy_from_slice(buf);
        self.ids[lo..hi].copy_from_slice(ids);
    }

    /// Raw moments of [lo, hi) about `origin`: (Σ c, Σ c cᵀ upper triangle), c = p − origin.
    fn sums(&self, lo: usize, hi: usize, origin: &[f64]) -> Moments {
        let d = self.d;
        let pts = &self.pts[lo * d..hi * d];
        let mut s1 = vec![0.0; d];
        let mut s2 = vec![0.0; d * d];
        if d == 3 {
            let (o0, o1, o2) = (origin[0], origin[1], origin[2]);
            let (mut a0, mut a1, mut a2) = (0.0, 0.0, 0.0);
            let (mut b00, mut b01, mut b02, mut b11, mut b12, mut b22) =
                (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
            for p in pts.chunks_exact(3) {
                let (c0, c1, c2) = (p[0] - o0, p[1] - o1, p[2] - o2);
                a0 += c0;
                a1 += c1;
                a2 += c2;
                b00 += c0 * c0;
                b01 += c0 * c1;
                b02 += c0 * c2;
                b11 += c1 * c1;
                b12 += c1 * c2;
                b22 += c2 * c2;
            }
            s1.copy_from_slice(&[a0, a1, a2]);
            s2[0] = b00;
            s2[1] = b01;
            s2[2] = b02;
            s2[4] = b11;
            s2[5] = b12;
            s2[8] = b22;
        } else {
            let mut c = vec![0.0; d];
            for p in pts.chunks_exact(d) {
                for k in 0..d {
                    c[k] = p[k] - origin[k];
                    s1[k] += c[k];
                }
                for r in 0..d {
                    for q in r..d {
                        s2[r * d + q] += c[r] * c[q];
                    }
                }
            }
        }
        Moments {
            count: (hi - lo) as f64,
            s1,
            s2,
        }
    }
}

/// Raw first and second moments of a sub-cloud about a fixed origin;
/// additive, so a right child's are its parent's minus the left child's.
#[derive(Clone)]
pub(super) struct Moments {
    pub(super) count: f64,
    pub(super) s1: Vec<f64>,
    pub(super) s2: Vec<f64>,
}

impl Moments {
    pub(super) fn minus(&self, o: &Moments) -> Moments {
        Moments {
            count: self.count - o.count,
            s1: self.s1.iter().zip(&o.s1).map(|(a, b)| a - b).collect(),
            s2: self.s2.iter().zip(&o.s2).map(|(a, b)| a - b).collect(),
        }
    }

    /// The covariance (regularised by 1e-12 of its trace).
    pub(super) fn covariance(&self, d: usize) -> Vec<f64> {
        let m = self.count;
        let mut cov = vec![0.0; d * d];
        for r in 0..d {
            for q in r..d {
                let v = self.s2[r * d + q] / m - (self.s1[r] / m) * (self.s1[q] / m);
                cov[r * d + q] = v;
                cov[q * d + r] = v;
            }
        }
        let tr: f64 = (0..d).map(|i| cov[i * d + i]).sum::<f64>().max(0.0);
        for i in 0..d {
            cov[i * d + i] = cov[i * d + i].max(0.0) + 1e-12 * tr.max(1e-300);
        }
        cov
    }
}

pub(super) struct Tree<'c> {
    /// Polled at large nodes; a cancelled tree stops splitting (its result
    /// is then discarded by the caller's check).
    pub(super) cancel: Cancel<'c>,
    pub(super) d: usize,
    pub(super) gaussian: bool,
    pub(super) rng: rand_pcg::Pcg64Mcg,
    /// Directions by depth: `pool[k·d .. (k+1)·d]` is the split at depth k.
    pub(super) pool: Vec<f64>,
}

impl Tree<'_> {
    /// A uniform random unit direction at depth `depth`, orthogonalised
    /// against the parent's (depth − 1).
    pub(super) fn random_direction(&mut self, depth: usize) {
        let d = self.d;
        let (head, tail) = self.pool.split_at_mut(depth * d);
        let v = &mut tail[..d];
        let prev = (depth > 0).then(|| &head[(depth - 1) * d..depth * d]);
        loop {
            if d <= 4 {
                // Uniform in the ball by rejection from the cube, then normalised.
                loop {
                    let mut r2 = 0.0;
                    for x in v.iter_mut() {
                        *x = 2.0 * next_f64(&mut self.rng) - 1.0;
                        r2 += *x * *x;
                    }
                    if r2 <= 1.0 && r2 > 1e-12 {
                        break;
                    }
                }
            } else {
                for x in v.iter_mut() {
                    *x = crate::warp::normal_quantile(next_f64(&mut self.rng).max(1e-300));
                }
            }
            if let Some(p) = prev {
                if d > 1 {
                    let dot: f64 = v.iter().zip(p).map(|(a, b)| a * b).sum();
                    v.iter_mut().zip(p).for_each(|(a, b)| *a -= dot * b);
                }
            }
            let n = v.iter().map(|a| a * a).sum::<f64>().sqrt();
            if n > 1e-9 {
                v.iter_mut().for_each(|a| *a /= n);
                return;
            }
        }
    }

    pub(super) fn gaussian_direction(&mut self, ca: &[f64], cb: &[f64]) -> Vec<f64> {
        let d = self.d;
        let sa = spectral(ca, d, f64::sqrt);
        let sai = spectral(ca, d, |w| if w > 0.0 { 1.0 / w.sqrt() } else { 0.0 });
        let mid = spectral(&matmul(&matmul(&sa, cb, d), &sa, d), d, f64::sqrt);
        let t = matmul(&matmul(&sai, &mid, d), &sai, d);
        // Symmetrise against rounding.
        let t: Vec<f64> = (0..d * d)
            .map(|k| 0.5 * (t[k] + t[(k % d) * d + k / d]))
            .collect();
        let (_, v) = symmetric_eigen(&t, d);
        let c = next_below(&mut self.rng, d as u64) as usize;
        (0..d).map(|r| v[r * d + c]).collect()
    }

    #[allow(clippy::too_many_arguments)]
    fn split(
        &mut self,
        a: &mut Cloud,
        b: &mut Cloud,
        lo: usize,
        hi: usize,
        depth: usize,
        moments: Option<(Moments, Moments)>,
        origins: &(Vec<f64>, Vec<f64>),
    ) {
        let m = hi - lo;
        if m <= 1 || (m >= CANCEL_NODE && self.cancel.is_set()) {
            return;
        }
        let d = self.d;
        if self.pool.len() < (depth + 1) * d {
            self.pool.resize((depth + 1) * d, 0.0);
        }
        match (&moments, self.gaussian && m >= 50) {
            (Some((ma, mb)), true) => {
                let (ca, cb) = (ma.covariance(d), mb.covariance(d));
                let dir = self.gaussian_direction(&ca, &cb);
                self.pool[depth * d..(depth + 1) * d].copy_from_slice(&dir);
            }
            _ => self.random_direction(depth),
        }
        let dir = &self.pool[depth * d..(depth + 1) * d];
        let pivot = lo + m / 2;
        a.partition(lo, hi, pivot, dir);
        b.partition(lo, hi, pivot, dir);
        // Children's moments: the left half summed, the right by difference.
        let (left, right) = match moments {
            Some((ma, mb)) if self.gaussian && pivot - lo >= 50 => {
                let la = a.sums(lo, pivot, &origins.0);
                let lb = b.sums(lo, pivot, &origins.1);
                let (ra, rb) = (ma.minus(&la), mb.minus(&lb));
                (Some((la, lb)), Some((ra, rb)))
            }
            _ => (None, None),
        };
        self.split(a, b, lo, pivot, depth + 1, left, origins);
        self.split(a, b, pivot, hi, depth + 1, right, origins);
    }
}

/// Nodes of at least this many points poll the cancel flag (a node of
/// 2^15 points takes well under 0.1 s to split).
const CANCEL_NODE: usize = 1 << 15;

/// One BSP matching: (perm, the X leaf order); cut short (and to be
/// discarded) once `cancel` is set.
fn one_tree(
    x: &[f64],
    y: &[f64],
    d: usize,
    gaussian: bool,
    seed: Seed,
    cancel: Cancel<'_>,
) -> (Vec<u32>, Vec<u32>) {
    let n = x.len() / d;
    let (mut a, mut b) = (Cloud::new(x, d), Cloud::new(y, d));
    let mut t = Tree {
        cancel,
        d,
        gaussian,
        rng: seed.rng(Stream::Block, 0),
        pool: vec![0.0; 40 * d],
    };
    let mean = |c: &Cloud| -> Vec<f64> {
        let mut m = vec![0.0; d];
        for p in c.pts.chunks_exact(d) {
            m.iter_mut().zip(p).for_each(|(a, b)| *a += b);
        }
        m.iter_mut().for_each(|v| *v /= n as f64);
        m
    };
    let origins = (mean(&a), mean(&b));
    let moments = gaussian.then(|| (a.sums(0, n, &origins.0), b.sums(0, n, &origins.1)));
    t.split(&mut a, &mut b, 0, n, 0, moments, &origins);
    let mut perm = vec![0u32; n];
    for (&ia, &ib) in a.ids.iter().zip(&b.ids) {
        perm[ia as usize] = ib;
    }
    (perm, a.ids)
}

/// Merges two bijections: on each alternating cycle of their union, the
/// cheaper of the two. The cost is at most that of either.
pub fn merge(x: &[f64], y: &[f64], d: usize, p: &[u32], q: &[u32]) -> Vec<u32> {
    let mut out = p.to_vec();
    let mut cost: Vec<f64> = (0..p.len())
        .map(|i| {
            sq_dist(
                &x[i * d..(i + 1) * d],
                &y[p[i] as usize * d..(p[i] as usize + 1) * d],
            )
        })
        .collect();
    merge_into(x, y, d, &mut out, &mut cost, q);
    out
}

/// [`merge`] in place, with the per-point costs of `cur` kept up to date.
pub(super) fn merge_into(
    x: &[f64],
    y: &[f64],
    d: usize,
    cur: &mut [u32],
    cur_cost: &mut [f64],
    q: &[u32],
) {
    let n = cur.len();
    // inv_q[y] = the x matched to y by q.
    let mut inv_q = vec![0u32; n];
    for (i, &j) in q.iter().enumerate() {
        inv_q[j as usize] = i as u32;
    }
    let mut seen = vec![false; n];
    let mut cycle: Vec<(u32, f64)> = Vec::new();
    for start in 0..n {
        if seen[start] {
            continue;
        }
        if cur[start] == q[start] {
            seen[start] = true;
            continue; // a fixed point: both agree
        }
        // x → cur(x) → q⁻¹(cur(x)) → … back to start.
        cycle.clear();
        let mut i = start;
        let (mut cp, mut cq) = (0.0, 0.0);
        loop {
            seen[i] = true;
            let c = sq_dist(
                &x[i * d..(i + 1) * d],
                &y[q[i] as usize * d..(q[i] as usize + 1) * d],
            );
            cycle.push((i as u32, c));
            cp += cur_cost[i];
            cq += c;
            i = inv_q[cur[i] as usize] as usize;
            if i == start {
                break;
            }
        }
        if cq < cp {
            for &(k, c) in &cycle {
                cur[k as usize] = q[k as usize];
                cur_cost[k as usize] = c;
            }
        }
    }
}

/// 2-swaps along a leaf order: X points adjacent in `order` exchange their
/// targets when that lowers the cost. Returns the number of swaps.
pub(super) fn two_swaps(
    x: &[f64],
    y: &[f64],
    d: usize,
    perm: &mut [u32],
    cost: &mut [f64],
    order: &[u32],
) -> usize {
    let c = |i: u32, j: u32| {
        sq_dist(
            &x[i as usize * d..(i as usize + 1) * d],
            &y[j as usize * d..(j as usize + 1) * d],
        )
    };
    let mut swaps = 0;
    for w in order.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (pa, pb) = (perm[a as usize], perm[b as usize]);
        let (cab, cba) = (c(a, pb), c(b, pa));
        if cab + cba < cost[a as usize] + cost[b as usize] {
            perm[a as usize] = pb;
            perm[b as usize] = pa;
            cost[a as usize] = cab;
            cost[b as usize] = cba;
            swaps += 1;
        }
    }
    swaps
}

/// Checks the inputs of [`bsp_matching`]; the number of points.
fn validate(x: &[f64], y: &[f64], dim: usize, opts: &BspOptions) -> Result<usize, Error> {
    if dim == 0 || x.is_empty() || !x.len().is_multiple_of(dim) {
        return Err(Error::param(
            "x",
            format!(
                "need a non-empty n × dim array, got {} values for dim {dim}",
                x.len()
            ),
        ));
    }
    if x.len() != y.len() {
        return Err(Error::param(
            "y",
            format!(
                "a bijection needs clouds of equal size: {} and {} points",
                x.len() / dim,
                y.len() / dim
            ),
        ));
    }
    if x.iter().chain(y).any(|v| !v.is_finite()) {
        return Err(Error::param(
            "x",
            "coordinates must be finite (found NaN or inf)",
        ));
    }
    check_trees(opts.trees)?;
    let n = x.len() / dim;
    if n > u32::MAX as usize {
        return Err(Error::param("x", format!("{n} points exceed 2^32 - 1")));
    }
    Ok(n)
}

/// A low-cost bijection between two equal-size clouds of `dim`-dimensional
/// points by BSP-OT (see the module docs; the trees are built and merged by
/// the fast path of `bsp_fast`: compact f32 records, one-pass
/// Floyd–Rivest median splits, relabelling by the first tree, cycle and
/// guided merges, then the 2-swaps).
///
/// # Errors
/// Mismatched or empty clouds, dim 0, non-finite coordinates, trees outside
/// 1..=[`MAX_TREES`], more than 2^32 − 1 points, or [`Error::Cancelled`].
pub fn bsp_matching(
    x: &[f64],
    y: &[f64],
    dim: usize,
    opts: &BspOptions,
    cancel: Cancel<'_>,
) -> Result<Matching, Error> {
    validate(x, y, dim, opts)?;
    let gaussian = opts.gaussian.unwrap_or(dim <= 64);
    super::bsp_fast::run(x, y, dim, opts.trees, gaussian, opts.seed, cancel)
}

/// The previous BSP-OT path (f64 copies, an introselect per node, cycle
/// merges only): kept as the reference the fast path is tested against.
///
/// # Errors
/// As [`bsp_matching`].
#[doc(hidden)]
pub fn bsp_matching_reference(
    x: &[f64],
    y: &[f64],
    dim: usize,
    opts: &BspOptions,
    cancel: Cancel<'_>,
) -> Result<Matching, Error> {
    let n = validate(x, y, dim, opts)?;
    let gaussian = opts.gaussian.unwrap_or(dim <= 64);
    let mut best: Option<(Vec<u32>, Vec<f64>)> = None;
    let mut orders: Vec<Vec<u32>> = Vec::with_capacity(opts.trees);
    // Trees in parallel batches, merged in tree order.
    let batch = rayon::current_num_threads().max(1);
    for b0 in (0..opts.trees).step_by(batch) {
        cancel.check()?;
        let b1 = (b0 + batch).min(opts.trees);
        let trees: Vec<(Vec<u32>, Vec<u32>)> = (b0..b1)
            .into_par_iter()
            .map(|t| {
                one_tree(
                    x,
                    y,
                    dim,
                    gaussian,
                    opts.seed.derive(Stream::Replicate, t as u64),
                    cancel,
                )
            })
            .collect();
        cancel.check()?; // a cancelled tree is incomplete
        for (perm, order) in trees {
            cancel.check()?;
            orders.push(order);
            let (cur, cost) = match best.take() {
                None => {
                    let cost = (0..n)
                        .map(|i| {
                            let j = perm[i] as usize;
                            sq_dist(&x[i * dim..(i + 1) * dim], &y[j * dim..(j + 1) * dim])
                        })
                        .collect();
                    (perm, cost)
                }
                Some((mut cur, mut cost)) => {
                    merge_into(x, y, dim, &mut cur, &mut cost, &perm);
                    (cur, cost)
                }
            };
            best = Some((cur, cost));
        }
    }
    // Final 2-swap sweeps along every tree's leaf order, until none helps
    // (see `final_rounds`).
    if let Some((cur, cost)) = best.as_mut() {
        for _ in 0..final_rounds(n) {
            cancel.check()?;
            let mut swaps = 0usize;
            for o in &orders {
                cancel.check()?;
                swaps += two_swaps(x, y, dim, cur, cost, o);
            }
            if swaps == 0 {
                break;
            }
        }
    }
    // The per-point costs are kept up to date by the merges and swaps.
    let (perm, costs) = best.unwrap_or_default();
    let cost = costs.iter().sum();
    Ok(Matching { perm, cost })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobi_reconstructs_symmetric_matrices() {
        let a = [4.0, 1.0, -2.0, 1.0, 3.0, 0.5, -2.0, 0.5, 5.0];
        let (w, v) = symmetric_eigen(&a, 3);
        for i in 0..3 {
            for j in 0..3 {
                let r: f64 = (0..3).map(|k| v[i * 3 + k] * w[k] * v[j * 3 + k]).sum();
                assert!((r - a[i * 3 + j]).abs() < 1e-12);
            }
        }
        // The W2 map between N(0, A) and N(0, 4A) is 2I.
        let b: Vec<f64> = a.iter().map(|x| 4.0 * x).collect();
        let sa = spectral(&a, 3, f64::sqrt);
        let sai = spectral(&a, 3, |w| 1.0 / w.sqrt());
        let mid = spectral(&matmul(&matmul(&sa, &b, 3), &sa, 3), 3, f64::sqrt);
        let t = matmul(&matmul(&sai, &mid, 3), &sai, 3);
        for i in 0..3 {
            for j in 0..3 {
                let want = if i == j { 2.0 } else { 0.0 };
                assert!((t[i * 3 + j] - want).abs() < 1e-10, "{t:?}");
            }
        }
    }
}
