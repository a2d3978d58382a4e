//! The fast path of `bsp_matching`: the same BSP-OT trees (median
//! splits, Gaussian slicing, random orthogonalised directions below 50
//! points, one pre-order direction stream per tree), built on compact
//! records and merged on relabelled indices.
//!
//! - **Records.** Each cloud is centred on its mean, scaled into [−1, 1] and
//!   stored as `d` f32 coordinates plus the point's id (`d + 1` u32 words),
//!   so a 3-D point is one 16-byte record. Ranks along a direction do not
//!   change under a per-cloud shift and positive scale; the covariances of
//!   Gaussian slicing are scaled back. A projection is an f32 dot product.
//! - **Selection.** A node's median split is one pass: the records are
//!   classified against two pivots drawn from a sorted sample of about
//!   m^(2/3) keys bracketing the median rank (Floyd–Rivest), written
//!   branch-free into a second buffer (left from the front, right from the
//!   back, the bracket into a side buffer), and only the bracket is selected
//!   exactly. The two buffers alternate by depth, so nothing is copied back.
//!   Keys are (order-preserving projection bits, position): a total order, so
//!   the split is exact and deterministic.
//! - **Small leaves.** A node of 2 or 3 points takes the optimal assignment
//!   among its points (never above a split's cost).
//! - **Relabelling.** The first tree's leaf orders renumber both clouds for
//!   the merges (its matching becomes the identity), so every merge and
//!   2-swap reads neighbouring memory for neighbouring points.
//! - **Merge.** Each tree is merged by alternating cycles (the cheaper side of
//!   each cycle, as before; below 2^17 points), then by a guided pass (Genest et al.'s): every
//!   x tries the target the new tree gives it, swapping with that target's
//!   current owner when the pair's cost drops. The final 2-swaps along all
//!   leaf orders are unchanged. Merges and 2-swaps prefetch their random
//!   accesses a few steps ahead (they are bound by memory latency).
//! - **d ≤ 4.** Moments and Gaussian-slicing directions live in fixed arrays
//!   ([`Small`]), one eigen-decomposition of A gives A^½ and A^−½, and a
//!   node whose two children both take Gaussian directions solves their
//!   eigenproblems in pairs (interleaved Jacobi sweeps); each child then only
//!   draws its eigenvector, in pre-order as before. The arithmetic is the
//!   heap path's, in the same order: the same directions bit for bit.

use super::bsp::{final_rounds, sq_dist, Matching, Moments, Tree};
use crate::cancel::Cancel;
use crate::error::Error;
use crate::seed::{next_below, Seed, Stream};
use rayon::prelude::*;

/// Nodes below this size are split by a plain select on their keys.
const SMALL: usize = 160;
/// Nodes of at least this many points poll the cancel flag.
const CANCEL_NODE: usize = 1 << 15;

/// An order-preserving u32 of an f32.
#[inline(always)]
fn key32(v: f32) -> u32 {
    let b = v.to_bits();
    if b >> 31 == 1 {
        !b
    } else {
        b | 0x8000_0000
    }
}

/// One cloud as records (`s = d + 1` u32 words: f32 coordinate bits, id),
/// with the mean and scale that made them.
pub(super) struct Records {
    pub(super) words: Vec<u32>,
    /// The centre subtracted from the points.
    pub(super) mean: Vec<f64>,
    /// Coordinates were multiplied by this after centring.
    pub(super) scale: f64,
}

pub(super) fn records(src: &[f64], d: usize) -> Records {
    let n = src.len() / d;
    let mut mean = vec![0.0; d];
    for p in src.chunks_exact(d) {
        mean.iter_mut().zip(p).for_each(|(m, v)| *m += v);
    }
    mean.iter_mut().for_each(|m| *m /= n as f64);
    let mut amax = 0.0f64;
    for p in src.chunks_exact(d) {
        for (v, m) in p.iter().zip(&mean) {
            amax = amax.max((v - m).abs());
        }
    }
    let scale = if amax > 0.0 && amax.is_finite() {
        1.0 / amax
    } else {
        1.0
    };
    let s = d + 1;
    let mut words = vec![0u32; n * s];
    for (i, (p, r)) in src
        .chunks_exact(d)
        .zip(words.chunks_exact_mut(s))
        .enumerate()
    {
        for c in 0..d {
            r[c] = (((p[c] - mean[c]) * scale) as f32).to_bits();
        }
        r[d] = i as u32;
    }
    Records { words, mean, scale }
}

/// Per-tree scratch: ping-pong buffers of both clouds and key buffers.
struct Scratch {
    a: [Vec<u32>; 2],
    b: [Vec<u32>; 2],
    midkeys: Vec<u64>,
    keys: Vec<u64>,
}

impl Scratch {
    fn new(n: usize, s: usize) -> Self {
        Scratch {
            a: [vec![0; n * s], vec![0; n * s]],
            b: [vec![0; n * s], vec![0; n * s]],
            midkeys: vec![0; n],
            keys: Vec::new(),
        }
    }
}

#[inline(always)]
fn dot<const S: usize>(r: &[u32], dir: &[f32], d: usize) -> f32 {
    let d = if S == 0 { d } else { S - 1 };
    let mut acc = 0.0f32;
    for c in 0..d {
        acc += f32::from_bits(r[c]) * dir[c];
    }
    acc
}

/// Writes into `dst` the `m = src.len() / s` records of `src` so that the
/// first `k` are the `k` smallest by (projection on `dir`, position).
#[allow(clippy::too_many_arguments)]
fn partition<const S: usize>(
    src: &[u32],
    dst: &mut [u32],
    k: usize,
    dir: &[f32],
    d: usize,
    keys: &mut Vec<u64>,
    midkeys: &mut [u64],
) {
    let s = if S == 0 { d + 1 } else { S };
    let m = src.len() / s;
    if m > SMALL {
        let ns = ((m as f64).powf(2.0 / 3.0) as usize).clamp(32, m / 4);
        let step = m / ns;
        keys.clear();
        for t in 0..ns {
            let i = t * step + step / 2;
            let kk = ((key32(dot::<S>(&src[i * s..i * s + s], dir, d)) as u64) << 32) | i as u64;
            keys.push(kk);
        }
        keys.sort_unstable();
        let r = k * ns / m;
        let g = (1.75 * (ns as f64).sqrt()) as usize + 1;
        let lo = if r >= g { keys[r - g] } else { 0 };
        let hi = if r + g < ns { keys[r + g] } else { u64::MAX };
        let (mut l, mut rr, mut nm) = (0usize, m, 0usize);
        for (i, rec) in src.chunks_exact(s).enumerate() {
            let kk = ((key32(dot::<S>(rec, dir, d)) as u64) << 32) | i as u64;
            let left = kk < lo;
            let right = kk > hi;
            dst[l * s..l * s + s].copy_from_slice(rec);
            dst[(rr - 1) * s..(rr - 1) * s + s].copy_from_slice(rec);
            midkeys[nm] = kk;
            l += left as usize;
            rr -= right as usize;
            nm += (!left & !right) as usize;
        }
        if l <= k && k <= l + nm {
            let mk = &mut midkeys[..nm];
            if k > l && k < l + nm {
                mk.select_nth_unstable(k - l);
            }
            for (j, &kk) in mk.iter().enumerate() {
                let i = (kk & 0xffff_ffff) as usize;
                let o = (l + j) * s;
                dst[o..o + s].copy_from_slice(&src[i * s..i * s + s]);
            }
            return;
        }
        // The bracket missed the median (rare): an exact select on all keys.
    }
    keys.clear();
    keys.extend(
        src.chunks_exact(s)
            .enumerate()
            .map(|(i, rec)| ((key32(dot::<S>(rec, dir, d)) as u64) << 32) | i as u64),
    );
    keys.select_nth_unstable(k);
    for (j, &kk) in keys.iter().enumerate() {
        let i = (kk & 0xffff_ffff) as usize;
        dst[j * s..j * s + s].copy_from_slice(&src[i * s..i * s + s]);
    }
}

/// Raw moments (about the centre, in scaled units) of a block of records.
fn sums(recs: &[u32], d: usize) -> Moments {
    let s = d + 1;
    let mut s1 = vec![0.0; d];
    let mut s2 = vec![0.0; d * d];
    if d == 3 {
        // Two interleaved accumulator sets (the sums are latency-bound).
        let mut acc = [[0.0f64; 9]; 2];
        let mut pairs = recs.chunks_exact(8);
        let add = |a: &mut [f64; 9], r: &[u32]| {
            let c0 = f32::from_bits(r[0]) as f64;
            let c1 = f32::from_bits(r[1]) as f64;
            let c2 = f32::from_bits(r[2]) as f64;
            a[0] += c0;
            a[1] += c1;
            a[2] += c2;
            a[3] += c0 * c0;
            a[4] += c0 * c1;
            a[5] += c0 * c2;
            a[6] += c1 * c1;
            a[7] += c1 * c2;
            a[8] += c2 * c2;
        };
        for r in &mut pairs {
            add(&mut acc[0], &r[..4]);
            add(&mut acc[1], &r[4..]);
        }
        if pairs.remainder().len() == 4 {
            add(&mut acc[0], pairs.remainder());
        }
        let t: Vec<f64> = (0..9).map(|k| acc[0][k] + acc[1][k]).collect();
        s1.copy_from_slice(&t[..3]);
        s2[0] = t[3];
        s2[1] = t[4];
        s2[2] = t[5];
        s2[4] = t[6];
        s2[5] = t[7];
        s2[8] = t[8];
    } else {
        let mut c = vec![0.0; d];
        for r in recs.chunks_exact(s) {
            for k in 0..d {
                c[k] = f32::from_bits(r[k]) as f64;
                s1[k] += c[k];
            }
            for a in 0..d {
                for q in a..d {
                    s2[a * d + q] += c[a] * c[q];
                }
            }
        }
    }
    Moments {
        count: (recs.len() / s) as f64,
        s1,
        s2,
    }
}

/// A node's moments for Gaussian slicing, and the split direction they
/// give: heap vectors for any `d` ([`Moments`]), or arrays for d ≤ 4
/// ([`Small`]: the same arithmetic in the same order, without the ~30
/// small allocations a node's direction took).
trait NodeMoments: Sized {
    /// The raw moments of a block of records.
    fn of(recs: &[u32], d: usize) -> Self;
    /// The moments of the rest of a block (`self` minus a part `o`).
    fn minus(&self, o: &Self) -> Self;
    /// Writes the Gaussian-slicing direction of the node with moments
    /// `(a, b)` (covariances scaled by `unscale`) into `tree.pool` at `depth`.
    fn direction(a: &Self, b: &Self, unscale: (f64, f64), tree: &mut Tree<'_>, depth: usize);
    /// What `direction` computes before its random draw, for two sibling
    /// nodes at once (None: not precomputed, `direction` does it all).
    type Pre: Copy;
    fn pair(
        left: (&Self, &Self),
        right: (&Self, &Self),
        unscale: (f64, f64),
    ) -> Option<[Self::Pre; 2]>;
    /// `direction` from its precomputed part.
    fn draw(pre: &Self::Pre, tree: &mut Tree<'_>, depth: usize);
}

impl NodeMoments for Moments {
    fn of(recs: &[u32], d: usize) -> Self {
        sums(recs, d)
    }

    fn minus(&self, o: &Self) -> Self {
        Moments::minus(self, o)
    }

    fn direction(a: &Self, b: &Self, unscale: (f64, f64), tree: &mut Tree<'_>, depth: usize) {
        let d = tree.d;
        let mut ca = a.covariance(d);
        let mut cb = b.covariance(d);
        ca.iter_mut().for_each(|v| *v *= unscale.0);
        cb.iter_mut().for_each(|v| *v *= unscale.1);
        let dir = tree.gaussian_direction(&ca, &cb);
        tree.pool[depth * d..(depth + 1) * d].copy_from_slice(&dir);
    }

    type Pre = ();
    fn pair(_: (&Self, &Self), _: (&Self, &Self), _: (f64, f64)) -> Option<[(); 2]> {
        None
    }
    fn draw(_: &(), _: &mut Tree<'_>, _: usize) {}
}

/// A `D × D` matrix (D ≤ 4), row-major in the first `D²` entries.
type Mat = [f64; 16];

/// [`Moments`] of `D ≤ 4` coordinates in arrays (`s2[r·D + q]`, upper
/// triangle).
#[derive(Clone, Copy)]
struct Small<const D: usize> {
    count: f64,
    s1: [f64; 4],
    s2: Mat,
}

/// One cyclic Jacobi sweep of `bsp::symmetric_eigen` on a `D × D` array
/// (the same operations): true, with nothing changed, once converged.
#[inline(always)]
fn jacobi_sweep<const D: usize>(m: &mut Mat, v: &mut Mat) -> bool {
    let off: f64 = (0..D)
        .flat_map(|i| (0..D).filter(move |&j| j != i).map(move |j| (i, j)))
        .map(|(i, j)| m[i * D + j] * m[i * D + j])
        .sum();
    let diag: f64 = (0..D).map(|i| m[i * D + i] * m[i * D + i]).sum();
    if off <= 1e-30 * diag.max(1e-300) {
        return true;
    }
    for p in 0..D {
        for q in p + 1..D {
            let apq = m[p * D + q];
            if apq.abs() < 1e-300 {
                continue;
            }
            let (app, aqq) = (m[p * D + p], m[q * D + q]);
            let theta = (aqq - app) / (2.0 * apq);
            let sign = if theta >= 0.0 { 1.0 } else { -1.0 };
            let t = sign / (theta.abs() + (theta * theta + 1.0).sqrt());
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            for k in 0..D {
                let (mkp, mkq) = (m[k * D + p], m[k * D + q]);
                m[k * D + p] = c * mkp - s * mkq;
                m[k * D + q] = s * mkp + c * mkq;
            }
            for k in 0..D {
                let (mpk, mqk) = (m[p * D + k], m[q * D + k]);
                m[p * D + k] = c * mpk - s * mqk;
                m[q * D + k] = s * mpk + c * mqk;
            }
            for k in 0..D {
                let (vkp, vkq) = (v[k * D + p], v[k * D + q]);
                v[k * D + p] = c * vkp - s * vkq;
                v[k * D + q] = s * vkp + c * vkq;
            }
        }
    }
    false
}

/// Eigen-decomposition of two `D × D` arrays at once, sweep by sweep (two
/// independent dependency chains: the solve is bound by the latency of its
/// divisions and square roots). Each is `bsp::symmetric_eigen`'s result.
fn eigen_pair<const D: usize>(a: [&Mat; 2]) -> [([f64; 4], Mat); 2] {
    let mut m = [*a[0], *a[1]];
    let mut v = [[0.0; 16]; 2];
    for vz in &mut v {
        for i in 0..D {
            vz[i * D + i] = 1.0;
        }
    }
    let mut done = [false; 2];
    for _sweep in 0..64 {
        let [m0, m1] = &mut m;
        let [v0, v1] = &mut v;
        if !done[0] {
            done[0] = jacobi_sweep::<D>(m0, v0);
        }
        if !done[1] {
            done[1] = jacobi_sweep::<D>(m1, v1);
        }
        if done[0] && done[1] {
            break;
        }
    }
    std::array::from_fn(|z| {
        (
            std::array::from_fn(|i| if i < D { m[z][i * D + i] } else { 0.0 }),
            v[z],
        )
    })
}

/// `bsp::symmetric_eigen` on a `D × D` array: the same Jacobi sweeps.
fn eigen_small<const D: usize>(a: &Mat) -> ([f64; 4], Mat) {
    let mut m = *a;
    let mut v = [0.0; 16];
    for i in 0..D {
        v[i * D + i] = 1.0;
    }
    for _sweep in 0..64 {
        if jacobi_sweep::<D>(&mut m, &mut v) {
            break;
        }
    }
    let mut w = [0.0; 4];
    for i in 0..D {
        w[i] = m[i * D + i];
    }
    (w, v)
}

/// `bsp::spectral` on a `D × D` array.
fn spectral_small<const D: usize>(s: &Mat, f: impl Fn(f64) -> f64) -> Mat {
    let (w, v) = eigen_small::<D>(s);
    from_eigen::<D>(&w, &v, f)
}

/// f(S) from the eigen-decomposition `(w, v)` of S (as `bsp::spectral`).
fn from_eigen<const D: usize>(w: &[f64; 4], v: &Mat, f: impl Fn(f64) -> f64) -> Mat {
    let mut fw = [0.0; 4];
    for k in 0..D {
        fw[k] = f(w[k].max(0.0));
    }
    let mut out = [0.0; 16];
    for i in 0..D {
        for j in 0..D {
            out[i * D + j] = (0..D).map(|k| v[i * D + k] * fw[k] * v[j * D + k]).sum();
        }
    }
    out
}

/// `bsp::matmul` on `D × D` arrays.
fn matmul_small<const D: usize>(a: &Mat, b: &Mat) -> Mat {
    let mut out = [0.0; 16];
    for i in 0..D {
        for k in 0..D {
            let aik = a[i * D + k];
            for j in 0..D {
                out[i * D + j] += aik * b[k * D + j];
            }
        }
    }
    out
}

impl<const D: usize> Small<D> {
    /// `Moments::covariance` times `unscale`.
    fn covariance(&self, unscale: f64) -> Mat {
        let m = self.count;
        let mut cov = [0.0; 16];
        for r in 0..D {
            for q in r..D {
                let v = self.s2[r * D + q] / m - (self.s1[r] / m) * (self.s1[q] / m);
                cov[r * D + q] = v;
                cov[q * D + r] = v;
            }
        }
        let tr: f64 = (0..D).map(|i| cov[i * D + i]).sum::<f64>().max(0.0);
        for i in 0..D {
            cov[i * D + i] = cov[i * D + i].max(0.0) + 1e-12 * tr.max(1e-300);
        }
        cov[..D * D].iter_mut().for_each(|v| *v *= unscale);
        cov
    }

    /// A^{½} B A^{½} from the eigen-decomposition `(wa, va)` of A.
    fn mid(wa: &[f64; 4], va: &Mat, cb: &Mat) -> Mat {
        let sa = from_eigen::<D>(wa, va, f64::sqrt);
        matmul_small::<D>(&matmul_small::<D>(&sa, cb), &sa)
    }

    /// T = A^{-½} M A^{-½}, symmetrised against rounding, from the
    /// eigen-decomposition of A and M = (A^{½} B A^{½})^{½}.
    fn t(wa: &[f64; 4], va: &Mat, mid_sqrt: &Mat) -> Mat {
        let sai = from_eigen::<D>(wa, va, |w| if w > 0.0 { 1.0 / w.sqrt() } else { 0.0 });
        let t = matmul_small::<D>(&matmul_small::<D>(&sai, mid_sqrt), &sai);
        let mut ts = [0.0; 16];
        for k in 0..D * D {
            ts[k] = 0.5 * (t[k] + t[(k % D) * D + k / D]);
        }
        ts
    }
}

impl<const D: usize> NodeMoments for Small<D> {
    fn of(recs: &[u32], d: usize) -> Self {
        debug_assert_eq!(d, D);
        let mut s1 = [0.0; 4];
        let mut s2 = [0.0; 16];
        if D == 3 {
            // As `sums`: two interleaved accumulator sets.
            let mut acc = [[0.0f64; 9]; 2];
            let mut pairs = recs.chunks_exact(8);
            let add = |a: &mut [f64; 9], r: &[u32]| {
                let c0 = f32::from_bits(r[0]) as f64;
                let c1 = f32::from_bits(r[1]) as f64;
                let c2 = f32::from_bits(r[2]) as f64;
                a[0] += c0;
                a[1] += c1;
                a[2] += c2;
                a[3] += c0 * c0;
                a[4] += c0 * c1;
                a[5] += c0 * c2;
                a[6] += c1 * c1;
                a[7] += c1 * c2;
                a[8] += c2 * c2;
            };
            for r in &mut pairs {
                add(&mut acc[0], &r[..4]);
                add(&mut acc[1], &r[4..]);
            }
            if pairs.remainder().len() == 4 {
                add(&mut acc[0], pairs.remainder());
            }
            let t: [f64; 9] = std::array::from_fn(|k| acc[0][k] + acc[1][k]);
            s1[..3].copy_from_slice(&t[..3]);
            s2[0] = t[3];
            s2[1] = t[4];
            s2[2] = t[5];
            s2[4] = t[6];
            s2[5] = t[7];
            s2[8] = t[8];
        } else {
            let mut c = [0.0; 4];
            for r in recs.chunks_exact(D + 1) {
                for k in 0..D {
                    c[k] = f32::from_bits(r[k]) as f64;
                    s1[k] += c[k];
                }
                for a in 0..D {
                    for q in a..D {
                        s2[a * D + q] += c[a] * c[q];
                    }
                }
            }
        }
        Small {
            count: (recs.len() / (D + 1)) as f64,
            s1,
            s2,
        }
    }

    fn minus(&self, o: &Self) -> Self {
        Small {
            count: self.count - o.count,
            s1: std::array::from_fn(|k| self.s1[k] - o.s1[k]),
            s2: std::array::from_fn(|k| self.s2[k] - o.s2[k]),
        }
    }

    /// `Tree::gaussian_direction` on arrays: the same operations in order.
    fn direction(a: &Self, b: &Self, unscale: (f64, f64), tree: &mut Tree<'_>, depth: usize) {
        let (ca, cb) = (a.covariance(unscale.0), b.covariance(unscale.1));
        // One eigen-decomposition of `ca` for both of its functions (the
        // heap path solves the same, deterministic, problem twice).
        let (wa, va) = eigen_small::<D>(&ca);
        let mid = Self::mid(&wa, &va, &cb);
        let t = Self::t(&wa, &va, &spectral_small::<D>(&mid, f64::sqrt));
        let (_, v) = eigen_small::<D>(&t);
        Self::draw(&v, tree, depth);
    }

    /// The eigenvectors of T (columns); the draw picks one.
    type Pre = Mat;

    /// `direction` of two siblings up to the draw, their eigenproblems
    /// solved in pairs.
    fn pair(left: (&Self, &Self), right: (&Self, &Self), unscale: (f64, f64)) -> Option<[Mat; 2]> {
        let ca = [left.0.covariance(unscale.0), right.0.covariance(unscale.0)];
        let cb = [left.1.covariance(unscale.1), right.1.covariance(unscale.1)];
        let ea = eigen_pair::<D>([&ca[0], &ca[1]]);
        let mid: [Mat; 2] = std::array::from_fn(|z| Self::mid(&ea[z].0, &ea[z].1, &cb[z]));
        let em = eigen_pair::<D>([&mid[0], &mid[1]]);
        let t: [Mat; 2] = std::array::from_fn(|z| {
            Self::t(
                &ea[z].0,
                &ea[z].1,
                &from_eigen::<D>(&em[z].0, &em[z].1, f64::sqrt),
            )
        });
        let et = eigen_pair::<D>([&t[0], &t[1]]);
        Some([et[0].1, et[1].1])
    }

    fn draw(v: &Mat, tree: &mut Tree<'_>, depth: usize) {
        let c = next_below(&mut tree.rng, D as u64) as usize;
        for r in 0..D {
            tree.pool[depth * D + r] = v[r * D + c];
        }
    }
}

struct Builder<'c, 's, 'p, const S: usize, M> {
    dirs: Tree<'c>,
    /// The two clouds' records (for their centres and scales).
    clouds: (&'p Records, &'p Records),
    scr: &'s mut Scratch,
    /// Covariance factors 1/scale² of the two clouds.
    unscale: (f64, f64),
    order_a: Vec<u32>,
    order_b: Vec<u32>,
    dir32: Vec<f32>,
    _moments: std::marker::PhantomData<M>,
}

impl<const S: usize, M: NodeMoments> Builder<'_, '_, '_, S, M> {
    /// A node of 2 or 3 points: the optimal assignment among its points
    /// (at most any split's cost), X in position order.
    fn exact_leaf(&mut self, lo: usize, m: usize, buf: usize) {
        let d = self.dirs.d;
        let s = d + 1;
        // Approximate coordinates back from the records (f32 relative to the
        // clouds' spreads), in cache, rather than the points by id.
        let (ra, rb) = (&self.scr.a[buf], &self.scr.b[buf]);
        let (xa, yb) = self.clouds;
        let pa = |i: usize, c: usize| {
            xa.mean[c] + f32::from_bits(ra[(lo + i) * s + c]) as f64 / xa.scale
        };
        let pb = |i: usize, c: usize| {
            yb.mean[c] + f32::from_bits(rb[(lo + i) * s + c]) as f64 / yb.scale
        };
        let mut c = [[0.0f64; 3]; 3];
        for (i, row) in c.iter_mut().enumerate().take(m) {
            for (j, v) in row.iter_mut().enumerate().take(m) {
                *v = (0..d).map(|k| (pa(i, k) - pb(j, k)).powi(2)).sum();
            }
        }
        let ia: [u32; 3] = std::array::from_fn(|i| if i < m { ra[(lo + i) * s + d] } else { 0 });
        let ib: [u32; 3] = std::array::from_fn(|i| if i < m { rb[(lo + i) * s + d] } else { 0 });
        const P2: [[usize; 3]; 2] = [[0, 1, 2], [1, 0, 2]];
        const P3: [[usize; 3]; 6] = [
            [0, 1, 2],
            [0, 2, 1],
            [1, 0, 2],
            [1, 2, 0],
            [2, 0, 1],
            [2, 1, 0],
        ];
        let perms: &[[usize; 3]] = if m == 2 { &P2 } else { &P3 };
        let mut best = (f64::INFINITY, 0);
        for (k, p) in perms.iter().enumerate() {
            let v: f64 = (0..m).map(|i| c[i][p[i]]).sum();
            if v < best.0 {
                best = (v, k);
            }
        }
        let p = perms[best.1];
        for i in 0..m {
            self.order_a[lo + i] = ia[i];
            self.order_b[lo + i] = ib[p[i]];
        }
    }

    fn split(
        &mut self,
        lo: usize,
        hi: usize,
        depth: usize,
        buf: usize,
        moments: Option<(M, M)>,
        pre: Option<M::Pre>,
    ) {
        let m = hi - lo;
        let d = self.dirs.d;
        let s = d + 1;
        if m == 1 {
            self.order_a[lo] = self.scr.a[buf][lo * s + d];
            self.order_b[lo] = self.scr.b[buf][lo * s + d];
            return;
        }
        if m <= 3 {
            self.exact_leaf(lo, m, buf);
            return;
        }
        if m >= CANCEL_NODE && self.dirs.cancel.is_set() {
            return;
        }
        if self.dirs.pool.len() < (depth + 1) * d {
            self.dirs.pool.resize((depth + 1) * d, 0.0);
        }
        let gaussian = self.dirs.gaussian;
        match (&moments, gaussian && m >= 50) {
            (Some((ma, mb)), true) => match &pre {
                Some(p) => M::draw(p, &mut self.dirs, depth),
                None => M::direction(ma, mb, self.unscale, &mut self.dirs, depth),
            },
            _ => self.dirs.random_direction(depth),
        }
        for c in 0..d {
            self.dir32[c] = self.dirs.pool[depth * d + c] as f32;
        }
        let k = m / 2;
        let (nb, r) = (1 - buf, lo * s..hi * s);
        {
            let scr = &mut *self.scr;
            let [a0, a1] = &mut scr.a;
            let (src, dst) = if buf == 0 { (&*a0, a1) } else { (&*a1, a0) };
            partition::<S>(
                &src[r.clone()],
                &mut dst[r.clone()],
                k,
                &self.dir32,
                d,
                &mut scr.keys,
                &mut scr.midkeys,
            );
            let [b0, b1] = &mut scr.b;
            let (src, dst) = if buf == 0 { (&*b0, b1) } else { (&*b1, b0) };
            partition::<S>(
                &src[r.clone()],
                &mut dst[r],
                k,
                &self.dir32,
                d,
                &mut scr.keys,
                &mut scr.midkeys,
            );
        }
        let pivot = lo + k;
        let (left, right) = match moments {
            Some((ma, mb)) if gaussian && k >= 50 => {
                let la = M::of(&self.scr.a[nb][lo * s..pivot * s], d);
                let lb = M::of(&self.scr.b[nb][lo * s..pivot * s], d);
                let (ra, rb) = (ma.minus(&la), mb.minus(&lb));
                (Some((la, lb)), Some((ra, rb)))
            }
            _ => (None, None),
        };
        // Both children have ≥ 50 points when they have moments, so both
        // take Gaussian directions: their eigenproblems are solved here in
        // pairs, and each child only draws its eigenvector (in pre-order, as
        // before: the draws are the only use of the random stream).
        let pre = match (&left, &right) {
            (Some((la, lb)), Some((ra, rb))) => M::pair((la, lb), (ra, rb), self.unscale),
            _ => None,
        };
        let (pl, pr) = match pre {
            Some([pl, pr]) => (Some(pl), Some(pr)),
            None => (None, None),
        };
        self.split(lo, pivot, depth + 1, nb, left, pl);
        self.split(pivot, hi, depth + 1, nb, right, pr);
    }
}

/// One tree: the leaf orders (X ids, Y ids) by position; incomplete (to be
/// discarded) once `cancel` is set.
#[allow(clippy::too_many_arguments)]
fn build<const S: usize, M: NodeMoments>(
    xa: &Records,
    yb: &Records,
    n: usize,
    d: usize,
    gaussian: bool,
    seed: Seed,
    cancel: Cancel<'_>,
    scr: &mut Scratch,
) -> (Vec<u32>, Vec<u32>) {
    scr.a[0].copy_from_slice(&xa.words);
    scr.b[0].copy_from_slice(&yb.words);
    let mut b = Builder::<S, M> {
        dirs: Tree {
            cancel,
            d,
            gaussian,
            rng: seed.rng(Stream::Block, 0),
            pool: vec![0.0; 40 * d],
        },
        clouds: (xa, yb),
        scr,
        unscale: (1.0 / (xa.scale * xa.scale), 1.0 / (yb.scale * yb.scale)),
        order_a: vec![0; n],
        order_b: vec![0; n],
        dir32: vec![0.0; d],
        _moments: std::marker::PhantomData,
    };
    let moments = gaussian.then(|| (M::of(&b.scr.a[0], d), M::of(&b.scr.b[0], d)));
    b.split(0, n, 0, 0, moments, None);
    (b.order_a, b.order_b)
}

#[allow(clippy::too_many_arguments)]
fn build_any(
    xa: &Records,
    yb: &Records,
    n: usize,
    d: usize,
    gaussian: bool,
    seed: Seed,
    cancel: Cancel<'_>,
    scr: &mut Scratch,
) -> (Vec<u32>, Vec<u32>) {
    match d {
        1 => build::<2, Small<1>>(xa, yb, n, d, gaussian, seed, cancel, scr),
        2 => build::<3, Small<2>>(xa, yb, n, d, gaussian, seed, cancel, scr),
        3 => build::<4, Small<3>>(xa, yb, n, d, gaussian, seed, cancel, scr),
        4 => build::<5, Small<4>>(xa, yb, n, d, gaussian, seed, cancel, scr),
        _ => build::<0, Moments>(xa, yb, n, d, gaussian, seed, cancel, scr),
    }
}

fn gather_points(src: &[f64], order: &[u32], d: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(src.len());
    for &i in order {
        out.extend_from_slice(&src[i as usize * d..i as usize * d + d]);
    }
    out
}

/// How many steps ahead the merge and swap loops prefetch their random
/// accesses (they are bound by memory latency at 10^6 points).
const AHEAD: usize = 16;

/// A hint to bring `v[i]` into cache (nothing when `i` is out of range).
#[inline(always)]
fn prefetch<T>(v: &[T], i: usize) {
    #[cfg(target_arch = "x86_64")]
    if let Some(r) = v.get(i) {
        // SAFETY: a prefetch is only a hint to the cache; it never faults
        // and reads nothing into the program, and `r` is a valid reference.
        unsafe {
            std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(
                (r as *const T).cast(),
            )
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (v, i);
}

/// The `d` coordinates of point `i` (`D` = d known at compile time, or 0).
#[inline(always)]
fn pt<const D: usize>(v: &[f64], i: usize, d: usize) -> &[f64] {
    let d = if D == 0 { d } else { D };
    &v[i * d..i * d + d]
}

/// `bsp::two_swaps` (the same swaps in the same order, so the same
/// result), with the random accesses of the steps ahead prefetched.
fn two_swaps<const D: usize>(
    x: &[f64],
    y: &[f64],
    d: usize,
    perm: &mut [u32],
    cost: &mut [f64],
    order: &[u32],
) -> usize {
    let dd = if D == 0 { d } else { D };
    let c = |i: u32, j: u32| sq_dist(pt::<D>(x, i as usize, d), pt::<D>(y, j as usize, d));
    let mut swaps = 0;
    for k in 1..order.len() {
        if let Some(&f) = order.get(k + 2 * AHEAD) {
            let f = f as usize;
            prefetch(perm, f);
            prefetch(cost, f);
            prefetch(x, f * dd);
            prefetch(x, f * dd + dd - 1);
        }
        if let Some(&f) = order.get(k + AHEAD) {
            let j = perm[f as usize] as usize;
            prefetch(y, j * dd);
            prefetch(y, j * dd + dd - 1);
        }
        let (a, b) = (order[k - 1], order[k]);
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

/// Merges the bijection `q` (with its per-point costs `qc`) into `cur`:
/// alternating cycles take the cheaper side (with `cycles`), then every x
/// tries `q`'s target, swapping with its current owner when that lowers the
/// pair's cost.
#[allow(clippy::too_many_arguments)]
fn merge_guided<const D: usize>(
    x: &[f64],
    y: &[f64],
    d: usize,
    cur: &mut [u32],
    cc: &mut [f64],
    inv: &mut [u32],
    q: &[u32],
    qc: &[f64],
    seen: &mut [bool],
    cycle: &mut Vec<u32>,
    cycles: bool,
) {
    let n = cur.len();
    // inv_q is built in `inv`'s place, then inv is rebuilt from cur.
    for (i, &j) in q.iter().enumerate() {
        if let Some(&f) = q.get(i + AHEAD) {
            prefetch(inv, f as usize);
        }
        inv[j as usize] = i as u32;
    }
    seen.iter_mut().for_each(|s| *s = false);
    for start in 0..n {
        if !cycles || seen[start] || cur[start] == q[start] {
            continue;
        }
        cycle.clear();
        let mut i = start;
        let (mut cp, mut cq) = (0.0, 0.0);
        loop {
            seen[i] = true;
            cycle.push(i as u32);
            cp += cc[i];
            cq += qc[i];
            i = inv[cur[i] as usize] as usize;
            if i == start {
                break;
            }
        }
        if cq < cp {
            for &k in cycle.iter() {
                cur[k as usize] = q[k as usize];
                cc[k as usize] = qc[k as usize];
            }
        }
    }
    for (i, &j) in cur.iter().enumerate() {
        if let Some(&f) = cur.get(i + AHEAD) {
            prefetch(inv, f as usize);
        }
        inv[j as usize] = i as u32;
    }
    let dd = if D == 0 { d } else { D };
    let c = |i: usize, j: usize| sq_dist(pt::<D>(x, i, d), pt::<D>(y, j, d));
    for a in 0..n {
        // Prefetches (hints only; `inv` may change before they are used).
        if let Some(&f) = q.get(a + 2 * AHEAD) {
            prefetch(inv, f as usize);
        }
        if a + AHEAD < n {
            let f = inv[q[a + AHEAD] as usize] as usize;
            prefetch(cc, f);
            prefetch(x, f * dd);
            prefetch(x, f * dd + dd - 1);
            let g = cur[a + AHEAD] as usize;
            prefetch(y, g * dd);
            prefetch(y, g * dd + dd - 1);
        }
        let (b, bp) = (cur[a], q[a]);
        if b == bp {
            continue;
        }
        let ap = inv[bp as usize] as usize;
        let old = cc[a] + cc[ap];
        let cabp = qc[a];
        if cabp >= old {
            continue;
        }
        let capb = c(ap, b as usize);
        if cabp + capb < old {
            cur[a] = bp;
            cur[ap] = b;
            inv[bp as usize] = a as u32;
            inv[b as usize] = ap as u32;
            cc[a] = cabp;
            cc[ap] = capb;
        }
    }
}

/// Alternating-cycle merges only below this size (above, the guided pass
/// alone: the cycle walk is pointer chasing and gained 0.7 % of cost for a
/// fifth of the time at 10^6 points).
const CYCLE_MERGE_MAX: usize = 1 << 17;

/// The merged state, in the labels of the first tree's leaf orders.
struct State {
    oa: Vec<u32>,
    ob: Vec<u32>,
    inv_a: Vec<u32>,
    inv_b: Vec<u32>,
    xr: Vec<f64>,
    yr: Vec<f64>,
    cur: Vec<u32>,
    cc: Vec<f64>,
    inv: Vec<u32>,
    qc: Vec<f64>,
    seen: Vec<bool>,
    cycle: Vec<u32>,
    orders: Vec<Vec<u32>>,
}

impl State {
    fn new(x: &[f64], y: &[f64], d: usize, oa: Vec<u32>, ob: Vec<u32>, trees: usize) -> State {
        let n = oa.len();
        let (xr, yr) = (gather_points(x, &oa, d), gather_points(y, &ob, d));
        let inverse = |o: &[u32]| {
            let mut v = vec![0u32; n];
            for (k, &i) in o.iter().enumerate() {
                v[i as usize] = k as u32;
            }
            v
        };
        let cc = (0..n)
            .map(|i| sq_dist(&xr[i * d..i * d + d], &yr[i * d..i * d + d]))
            .collect();
        let mut orders = Vec::with_capacity(trees);
        orders.push((0..n as u32).collect());
        State {
            inv_a: inverse(&oa),
            inv_b: inverse(&ob),
            oa,
            ob,
            xr,
            yr,
            cur: (0..n as u32).collect(),
            cc,
            inv: vec![0; n],
            qc: vec![0.0; n],
            seen: vec![false; n],
            cycle: Vec::new(),
            orders,
        }
    }

    /// Merges one more tree (leaf orders in the original labels).
    fn merge(&mut self, d: usize, ta: &[u32], tb: &[u32]) {
        let n = ta.len();
        let mut q = vec![0u32; n];
        let mut order = vec![0u32; n];
        for (k, (&i, &j)) in ta.iter().zip(tb).enumerate() {
            if let (Some(&f), Some(&g)) = (ta.get(k + 2 * AHEAD), tb.get(k + 2 * AHEAD)) {
                prefetch(&self.inv_a, f as usize);
                prefetch(&self.inv_b, g as usize);
            }
            if let Some(&f) = ta.get(k + AHEAD) {
                prefetch(&q, self.inv_a[f as usize] as usize);
            }
            let (i, j) = (self.inv_a[i as usize], self.inv_b[j as usize]);
            q[i as usize] = j;
            order[k] = i;
        }
        let (xr, yr) = (&self.xr, &self.yr);
        self.qc.par_iter_mut().enumerate().for_each(|(i, c)| {
            if let Some(&f) = q.get(i + AHEAD) {
                prefetch(yr, f as usize * d);
            }
            let j = q[i] as usize;
            *c = sq_dist(&xr[i * d..i * d + d], &yr[j * d..j * d + d]);
        });
        let guided = match d {
            2 => merge_guided::<2>,
            3 => merge_guided::<3>,
            _ => merge_guided::<0>,
        };
        guided(
            xr,
            yr,
            d,
            &mut self.cur,
            &mut self.cc,
            &mut self.inv,
            &q,
            &self.qc,
            &mut self.seen,
            &mut self.cycle,
            n < CYCLE_MERGE_MAX,
        );
        self.orders.push(order);
    }
}

/// The fast BSP-OT bijection (inputs validated by the caller: equal sizes,
/// n ≥ 1, finite, trees ≥ 1, n < 2^32). Trees are built in batches of the
/// thread count; a batch is merged (in tree order) while the next builds.
pub(super) fn run(
    x: &[f64],
    y: &[f64],
    d: usize,
    trees: usize,
    gaussian: bool,
    seed: Seed,
    cancel: Cancel<'_>,
) -> Result<Matching, Error> {
    let n = x.len() / d;
    let s = d + 1;
    let (rx, ry) = (records(x, d), records(y, d));
    let batch = rayon::current_num_threads().max(1);
    // One scratch per concurrent tree, reused by every batch.
    let mut pool: Vec<Scratch> = (0..batch.min(trees)).map(|_| Scratch::new(n, s)).collect();
    let build_batch = |b0: usize, pool: &mut Vec<Scratch>| -> Vec<(Vec<u32>, Vec<u32>)> {
        let b1 = (b0 + batch).min(trees);
        pool[..b1 - b0]
            .par_iter_mut()
            .enumerate()
            .map(|(k, scr)| {
                let seed = seed.derive(Stream::Replicate, (b0 + k) as u64);
                build_any(&rx, &ry, n, d, gaussian, seed, cancel, scr)
            })
            .collect()
    };
    let mut state: Option<State> = None;
    let absorb =
        |state: &mut Option<State>, built: Vec<(Vec<u32>, Vec<u32>)>| -> Result<(), Error> {
            for (ta, tb) in built {
                cancel.check()?;
                match state {
                    None => *state = Some(State::new(x, y, d, ta, tb, trees)),
                    Some(st) => st.merge(d, &ta, &tb),
                }
            }
            Ok(())
        };
    let mut pending: Vec<(Vec<u32>, Vec<u32>)> = Vec::new();
    for b0 in (0..trees).step_by(batch) {
        cancel.check()?;
        let (merged, built) = rayon::join(
            || absorb(&mut state, std::mem::take(&mut pending)),
            || build_batch(b0, &mut pool),
        );
        merged?;
        cancel.check()?; // a cancelled tree is incomplete
        pending = built;
    }
    absorb(&mut state, pending)?;
    let mut st = state.ok_or(Error::Cancelled)?;
    let swap = match d {
        2 => two_swaps::<2>,
        3 => two_swaps::<3>,
        _ => two_swaps::<0>,
    };
    for _ in 0..final_rounds(n) {
        cancel.check()?;
        let mut swaps = 0usize;
        for o in &st.orders {
            cancel.check()?;
            swaps += swap(&st.xr, &st.yr, d, &mut st.cur, &mut st.cc, o);
        }
        if swaps == 0 {
            break;
        }
    }
    let cost = st.cc.iter().sum();
    let mut perm = vec![0u32; n];
    for (i, &j) in st.cur.iter().enumerate() {
        perm[st.oa[i] as usize] = st.ob[j as usize];
    }
    Ok(Matching { perm, cost })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::next_f64;

    fn tree(seed: u64, d: usize) -> Tree<'static> {
        Tree {
            cancel: Cancel::NEVER,
            d,
            gaussian: true,
            rng: Seed(seed).rng(Stream::Block, 0),
            pool: vec![0.0; 4 * d],
        }
    }

    /// Random records of `n` points: coordinates in [−1, 1], skewed per axis.
    fn recs(n: usize, d: usize, seed: u64) -> Vec<u32> {
        let mut rng = Seed(seed).rng(Stream::Block, 1);
        let mut w = Vec::with_capacity(n * (d + 1));
        for i in 0..n {
            for c in 0..d {
                let v = (2.0 * next_f64(&mut rng) - 1.0) * (1.0 + c as f64) / (d as f64);
                w.push((v as f32).to_bits());
            }
            w.push(i as u32);
        }
        w
    }

    /// The array moments and directions of d ≤ 4 are bit-identical to the
    /// heap path's (which `bsp_matching` used for every d before).
    fn small_matches_heap<const D: usize>() {
        let s = D + 1;
        for (n, seed) in [
            (1usize, 1u64),
            (2, 2),
            (7, 3),
            (100, 4),
            (1001, 5),
            (4096, 6),
        ] {
            let (ra, rb) = (recs(n, D, seed), recs(n, D, seed + 100));
            let k = n / 2;
            let (ha, hb) = (Moments::of(&ra, D), Moments::of(&rb, D));
            let (fa, fb) = (Small::<D>::of(&ra, D), Small::<D>::of(&rb, D));
            let (hl, fl) = (
                Moments::of(&ra[..k * s], D),
                Small::<D>::of(&ra[..k * s], D),
            );
            let (hr, fr) = (ha.minus(&hl), fa.minus(&fl));
            for (h, f) in [(&ha, &fa), (&hb, &fb), (&hl, &fl), (&hr, &fr)] {
                assert_eq!(h.count.to_bits(), f.count.to_bits());
                for r in 0..D {
                    assert_eq!(h.s1[r].to_bits(), f.s1[r].to_bits());
                    for q in r..D {
                        assert_eq!(h.s2[r * D + q].to_bits(), f.s2[r * D + q].to_bits());
                    }
                }
            }
            for (pair_h, pair_f) in [((&ha, &hb), (&fa, &fb)), ((&hr, &hb), (&fr, &fb))] {
                let unscale = (1.7, 0.3);
                let (mut th, mut tf) = (tree(seed, D), tree(seed, D));
                for depth in 0..3 {
                    Moments::direction(pair_h.0, pair_h.1, unscale, &mut th, depth);
                    Small::<D>::direction(pair_f.0, pair_f.1, unscale, &mut tf, depth);
                }
                let bits = |t: &Tree| t.pool.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&th), bits(&tf), "D = {D}, n = {n}");
                assert_eq!(
                    next_below(&mut th.rng, 1 << 40),
                    next_below(&mut tf.rng, 1 << 40)
                );
            }
            // Siblings solved in pairs, then drawn in order, as one by one.
            let unscale = (0.9, 2.5);
            let (mut th, mut tf) = (tree(seed, D), tree(seed, D));
            Moments::direction(&hl, &hb, unscale, &mut th, 0);
            Moments::direction(&hr, &ha, unscale, &mut th, 1);
            let [pl, pr] = Small::<D>::pair((&fl, &fb), (&fr, &fa), unscale).unwrap();
            Small::<D>::draw(&pl, &mut tf, 0);
            Small::<D>::draw(&pr, &mut tf, 1);
            let bits = |t: &Tree| t.pool.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&th), bits(&tf), "pairs: D = {D}, n = {n}");
        }
    }

    #[test]
    fn small_moments_and_directions_are_bit_identical_to_the_heap_path() {
        small_matches_heap::<1>();
        small_matches_heap::<2>();
        small_matches_heap::<3>();
        small_matches_heap::<4>();
    }

    /// The prefetching 2-swaps make the same swaps as `bsp::two_swaps`.
    #[test]
    fn prefetched_two_swaps_match_the_reference() {
        let mut rng = Seed(9).rng(Stream::Block, 0);
        let mut shuffled = |n: usize| {
            let mut v: Vec<u32> = (0..n as u32).collect();
            for i in (1..n).rev() {
                v.swap(i, next_below(&mut rng, i as u64 + 1) as usize);
            }
            v
        };
        for d in [1usize, 2, 3, 5] {
            for n in [1usize, 2, 3, 40, 3000] {
                let mut r = Seed(n as u64 + d as u64).rng(Stream::Block, 2);
                let x: Vec<f64> = (0..n * d).map(|_| next_f64(&mut r)).collect();
                let y: Vec<f64> = (0..n * d).map(|_| next_f64(&mut r)).collect();
                let perm0 = shuffled(n);
                let order = shuffled(n);
                let cost0: Vec<f64> = (0..n)
                    .map(|i| {
                        let j = perm0[i] as usize;
                        sq_dist(&x[i * d..i * d + d], &y[j * d..j * d + d])
                    })
                    .collect();
                let (mut p1, mut c1) = (perm0.clone(), cost0.clone());
                let s1 = super::super::bsp::two_swaps(&x, &y, d, &mut p1, &mut c1, &order);
                let fast = match d {
                    2 => two_swaps::<2>,
                    3 => two_swaps::<3>,
                    _ => two_swaps::<0>,
                };
                let (mut p2, mut c2) = (perm0.clone(), cost0.clone());
                let s2 = fast(&x, &y, d, &mut p2, &mut c2, &order);
                assert_eq!((s1, &p1), (s2, &p2));
                let bits = |c: &[f64]| c.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&c1), bits(&c2));
                assert!(n < 40 || s1 > 0);
            }
        }
    }
}
