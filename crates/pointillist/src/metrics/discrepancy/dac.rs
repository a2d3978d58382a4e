//! Divide-and-conquer double sums of L2-discrepancy product kernels in any
//! dimension (Heinrich 1996, "Efficient algorithms for computing the
//! L2-discrepancy", Math. Comp. 65; Frank, Heinrich 1996).
//!
//! For a pair whose lower point on axis k (in the total order by value,
//! then index) is `a` and upper point `b`, every kernel of [`super::l2`]
//! is a short sum of separable terms:
//! `α + γκ(x_a, x_b) = Σ_p φ_kp(a) ψ_kp(b)` (|x − y| = max − min). The
//! product over the axes is a sum over multi-indices p of products of
//! such rank-one factors; each is summed over all pairs by the
//! multidimensional divide and conquer of orthogonal range sums: split on
//! axis k at the median, the cross pairs get their axis-k factor
//! (lower half φ, upper half ψ) and go on as a bichromatic problem on the
//! remaining axes; the last two axes are one merge sort whose merges add
//! the cross pairs with running sums (the 2D dominance-sum technique).
//! O(r^d · n log^(d−1) n) for rank r; leaves of a few points are summed directly.
//!
//! Every node keeps its points in the order of one axis (`pos`, the first
//! of the last two), so the recursion never sorts: the splits on axis 0
//! are ranges of ranks, the others a selection and stable partitions, and
//! the last two axes merge-sort from that order. Leaves of up to a few
//! hundred points (and bichromatic ones of up to 2^16–2^24 pairs, more the
//! more axes remain, see [`leaf_pairs`]) are summed directly over
//! contiguous copies (vectorised).
//!
//! Sums across nodes, the running sums of the merges and the sum of the
//! rows of a leaf are compensated (double-double); a row of a leaf (at most
//! [`ROW`] terms) is a plain sum in eight lanes, whose rounding errors are
//! independent between the many rows and vanish against the total (the
//! tests check 1e-9 relative against the direct sum on low-discrepancy
//! sets, where D² is ~10⁻⁸ of the sums). Products are single, unbiased
//! roundings; for the L2-star family (ψ ≡ 1, φ increasing) a factor is
//! `min(φ_a, φ_b)`, the same value with one operation. Ties are resolved by
//! one fixed total order per axis, so each pair's factorisation is
//! consistent across the multi-indices and the terms add up to the kernel.

use crate::cancel::Cancel;
use crate::metrics::accurate::Dd;
use rayon::prelude::*;

/// One separable term per axis: values `φ(i)`, `ψ(i)` per point.
pub(crate) struct Term {
    pub phi: Vec<f64>,
    pub psi: Vec<f64>,
}

macro_rules! wide_dispatch {
    ($ctx:expr, $imp:path, $wide:path, ($($arg:expr),*)) => {{
        #[cfg(target_arch = "x86_64")]
        if $ctx.wide {
            // SAFETY: AVX2 was detected at run time (`Ctx::wide`).
            return unsafe { $wide($($arg),*) };
        }
        $imp($($arg),*)
    }};
}

/// The problem: per-axis rank (position in the total order) and terms.
struct Ctx<'a> {
    rank: &'a [Vec<u32>],
    phi: Vec<&'a [f64]>,
    psi: Vec<&'a [f64]>,
    d: usize,
    /// AVX2 detected: the leaves run compiled for it.
    wide: bool,
    /// Per axis: ψ ≡ 1 and φ non-decreasing in rank (the L2-star family),
    /// so a pair's factor is `min(φ_a, φ_b)`, the same value as `φ(lower)·1`.
    min: Vec<bool>,
}

#[derive(Clone, Copy)]
struct Item {
    idx: u32,
    a: bool,
    w: f64,
}

/// Leaves of at most this many points are summed directly.
const LEAF_MONO: usize = 256;

/// Bichromatic problems on `axes` remaining axes with at most this many
/// pairs are summed directly.
///
/// The recursion's work grows like log^(axes − 1) of the size while a
/// direct pair costs ~0.25 ns per axis (vectorised), so the more axes
/// remain, the larger a leaf pays: measured on one core, 65,536 random
/// points, `l2_star`, CPU time, against a flat 2^16 pairs: 6D 1.57–1.63 s
/// → 1.33–1.38 s, 5D 0.73–0.85 s → 0.69–0.77 s, 4D ~0.29 s → ~0.27 s.
/// Even so, in 6D about half of all n²/2 pairs end in leaves at 65,536
/// points (`benchmarks/bench_metrics.py --l2` for the times).
fn leaf_pairs(axes: usize) -> usize {
    match axes {
        0..=2 => 1 << 16,
        3 => 1 << 18,
        4 => 1 << 22,
        _ => 1 << 24,
    }
}
/// The longest plain (uncompensated) sum: one row of a leaf.
const ROW: usize = 256;
const _: () = assert!(LEAF_MONO <= ROW && LEAF_MERGE <= ROW);
/// Nodes larger than this split their work across threads.
const PAR_MIN: usize = 2048;

/// The axis every node keeps its points sorted on: the first of the last
/// two (merge-sorted from it), the last one in 2D (swept in it).
fn pos_axis(d: usize) -> usize {
    match d {
        0 | 1 => 0,
        2 => 1,
        _ => d - 2,
    }
}

/// Ranks of each column in the total order (value, index).
pub(crate) fn ranks(cols: &[Vec<f64>]) -> Vec<Vec<u32>> {
    cols.par_iter()
        .map(|c| {
            let mut order: Vec<u32> = (0..c.len() as u32).collect();
            order
                .sort_unstable_by(|&i, &j| c[i as usize].total_cmp(&c[j as usize]).then(i.cmp(&j)));
            let mut r = vec![0u32; c.len()];
            for (p, &i) in order.iter().enumerate() {
                r[i as usize] = p as u32;
            }
            r
        })
        .collect()
}

/// `Σ_{i<j} Π_k Σ_p φ_kp(lo_k) ψ_kp(hi_k)` over unordered pairs.
pub(crate) fn off_diagonal(rank: &[Vec<u32>], terms: &[Vec<Term>], cancel: Cancel<'_>) -> Dd {
    let d = rank.len();
    let n = rank[0].len();
    // Multi-indices, enumerated in a fixed order.
    let mut multi: Vec<Vec<usize>> = vec![Vec::new()];
    for t in terms {
        multi = multi
            .into_iter()
            .flat_map(|m| {
                (0..t.len()).map(move |p| {
                    let mut m = m.clone();
                    m.push(p);
                    m
                })
            })
            .collect();
    }
    // The points in the order of each axis (the nodes keep that of `pos_axis`).
    let orders: Vec<Vec<u32>> = rank
        .iter()
        .map(|rk| {
            let mut order = vec![0u32; n];
            for (i, &r) in rk.iter().enumerate() {
                order[r as usize] = i as u32;
            }
            order
        })
        .collect();
    let order = &orders[pos_axis(d)];
    #[cfg(target_arch = "x86_64")]
    let wide = is_x86_feature_detected!("avx2");
    #[cfg(not(target_arch = "x86_64"))]
    let wide = false;
    let parts: Vec<Dd> = multi
        .par_iter()
        .map(|m| {
            if cancel.is_set() {
                return Dd::ZERO;
            }
            let phi: Vec<&[f64]> = (0..d).map(|k| terms[k][m[k]].phi.as_slice()).collect();
            let psi: Vec<&[f64]> = (0..d).map(|k| terms[k][m[k]].psi.as_slice()).collect();
            let min = (0..d)
                .map(|k| {
                    psi[k].iter().all(|&v| v == 1.0)
                        && orders[k]
                            .windows(2)
                            .all(|w| phi[k][w[0] as usize] <= phi[k][w[1] as usize])
                })
                .collect();
            let ctx = Ctx {
                rank,
                phi,
                psi,
                d,
                wide,
                min,
            };
            mono(&ctx, order, 0, cancel)
        })
        .collect();
    let mut s = Dd::ZERO;
    for p in parts {
        s += p;
    }
    s
}

/// All pairs inside `items` (sorted on the kept axis), whose axis-0 ranks
/// are the range `r0..r0 + items.len()`.
fn mono(ctx: &Ctx<'_>, items: &[u32], r0: u32, cancel: Cancel<'_>) -> Dd {
    let m = items.len();
    if m <= LEAF_MONO {
        return leaf_mono(ctx, items);
    }
    if cancel.is_set() {
        return Dd::ZERO;
    }
    let half = m / 2;
    let cut = r0 + half as u32;
    let rk = &ctx.rank[0];
    let (phi, psi) = (ctx.phi[0], ctx.psi[0]);
    let mut lo = Vec::with_capacity(half);
    let mut hi = Vec::with_capacity(m - half);
    let cross: Vec<Item> = items
        .iter()
        .map(|&i| {
            let a = rk[i as usize] < cut;
            if a {
                lo.push(i);
            } else {
                hi.push(i);
            }
            let w = if a { phi[i as usize] } else { psi[i as usize] };
            Item { idx: i, a, w }
        })
        .collect();
    if m > PAR_MIN {
        let ((x, y), z) = rayon::join(
            || {
                rayon::join(
                    || mono(ctx, &lo, r0, cancel),
                    || mono(ctx, &hi, cut, cancel),
                )
            },
            || bi(ctx, &cross, 1, cancel),
        );
        x + y + z
    } else {
        mono(ctx, &lo, r0, cancel) + mono(ctx, &hi, cut, cancel) + bi(ctx, &cross, 1, cancel)
    }
}

/// `Σ_{a∈A, b∈B} w_a w_b Π_{kk≥k} factor` (axes below k resolved into w;
/// `items` sorted on the kept axis).
fn bi(ctx: &Ctx<'_>, items: &[Item], k: usize, cancel: Cancel<'_>) -> Dd {
    let m = items.len();
    let na = items.iter().filter(|it| it.a).count();
    let nb = m - na;
    if na == 0 || nb == 0 {
        return Dd::ZERO;
    }
    if k == ctx.d {
        let (mut sa, mut sb) = (Dd::ZERO, Dd::ZERO);
        for it in items {
            if it.a {
                sa.add_f64(it.w);
            } else {
                sb.add_f64(it.w);
            }
        }
        return sa * sb;
    }
    if na * nb <= leaf_pairs(ctx.d - k) {
        return leaf_bi(ctx, items, k);
    }
    if k + 2 == ctx.d {
        return last_two(ctx, items, k);
    }
    let r = &ctx.rank[k];
    let (phi, psi) = (ctx.phi[k], ctx.psi[k]);
    if k + 1 == ctx.d {
        // Last axis (2D), points in its order: prefix sums of w·φ per side.
        let (mut pa, mut pb, mut acc) = (Dd::ZERO, Dd::ZERO, Dd::ZERO);
        for it in items {
            let i = it.idx as usize;
            let up = it.w * psi[i];
            if it.a {
                acc.add_f64(up * pb.value());
                pa.add_f64(it.w * phi[i]);
            } else {
                acc.add_f64(up * pa.value());
                pb.add_f64(it.w * phi[i]);
            }
        }
        return acc;
    }
    if cancel.is_set() {
        return Dd::ZERO;
    }
    let half = m / 2;
    let mut keys: Vec<u32> = items.iter().map(|it| r[it.idx as usize]).collect();
    let cut = *keys.select_nth_unstable(half).1;
    // Stable partitions keep the order of the kept axis. Cross pairs:
    // A below with B above (c1), A above with B below (c2).
    let mut lo = Vec::with_capacity(half);
    let mut hi = Vec::with_capacity(m - half);
    let mut c1 = Vec::with_capacity(m / 2);
    let mut c2 = Vec::with_capacity(m / 2);
    for it in items {
        let i = it.idx as usize;
        let low = r[i] < cut;
        let f = if low { phi[i] } else { psi[i] };
        let t = Item { w: it.w * f, ..*it };
        if low {
            lo.push(*it);
        } else {
            hi.push(*it);
        }
        if low == it.a {
            c1.push(t);
        } else {
            c2.push(t);
        }
    }
    if m > PAR_MIN {
        let ((x, y), (z, u)) = rayon::join(
            || rayon::join(|| bi(ctx, &lo, k, cancel), || bi(ctx, &hi, k, cancel)),
            || {
                rayon::join(
                    || bi(ctx, &c1, k + 1, cancel),
                    || bi(ctx, &c2, k + 1, cancel),
                )
            },
        );
        x + y + z + u
    } else {
        bi(ctx, &lo, k, cancel)
            + bi(ctx, &hi, k, cancel)
            + bi(ctx, &c1, k + 1, cancel)
            + bi(ctx, &c2, k + 1, cancel)
    }
}

/// The last two axes `k`, `k + 1` of a bichromatic problem in O(m log m),
/// the points sorted on axis k: a merge sort on axis k + 1 whose merges
/// add the cross pairs (lower half on axis k: φ_k, upper: ψ_k) with
/// running sums of `w·X·φ_{k+1}` per half and colour.
fn last_two(ctx: &Ctx<'_>, items: &[Item], k: usize) -> Dd {
    let (phi, psi) = (ctx.phi[k], ctx.psi[k]);
    let (phi1, psi1, r2) = (ctx.phi[k + 1], ctx.psi[k + 1], &ctx.rank[k + 1]);
    let mut s: Vec<Q> = items
        .iter()
        .map(|it| {
            let i = it.idx as usize;
            Q {
                r2: r2[i],
                a: it.a,
                wphi: it.w * phi[i],
                wpsi: it.w * psi[i],
                phi1: phi1[i],
                psi1: psi1[i],
            }
        })
        .collect();
    let mut tmp = s.clone();
    merge_pairs(ctx, &mut s, &mut tmp, k + 1, true)
}

/// A point of [`last_two`]: its weight times the axis-k factors, its
/// axis-(k+1) factors and rank.
#[derive(Clone, Copy)]
struct Q {
    r2: u32,
    a: bool,
    wphi: f64,
    wpsi: f64,
    phi1: f64,
    psi1: f64,
}

/// Leaves of [`merge_pairs`] summed directly.
const LEAF_MERGE: usize = 64;

/// The cross pairs of the block `s` (in the order of axis k) and its sort
/// on axis k + 1, into `tmp` if `into_tmp`, else into `s` (the halves
/// sort into the other buffer, so no level copies back).
fn merge_pairs(ctx: &Ctx<'_>, s: &mut [Q], tmp: &mut [Q], k1: usize, into_tmp: bool) -> Dd {
    let m = s.len();
    if m <= LEAF_MERGE {
        return leaf_merge(ctx, s, tmp, k1, into_tmp);
    }
    let mid = m / 2;
    let (left, right) = {
        let (sl, sr) = s.split_at_mut(mid);
        let (tl, tr) = tmp.split_at_mut(mid);
        if m > PAR_MIN {
            rayon::join(
                || merge_pairs(ctx, sl, tl, k1, !into_tmp),
                || merge_pairs(ctx, sr, tr, k1, !into_tmp),
            )
        } else {
            (
                merge_pairs(ctx, sl, tl, k1, !into_tmp),
                merge_pairs(ctx, sr, tr, k1, !into_tmp),
            )
        }
    };
    let acc = if into_tmp {
        merge_in(ctx, s, tmp, mid)
    } else {
        merge_in(ctx, tmp, s, mid)
    };
    left + right + acc
}

fn merge_in(ctx: &Ctx<'_>, src: &[Q], dst: &mut [Q], mid: usize) -> Dd {
    wide_dispatch!(ctx, merge, merge_avx2, (src, dst, mid))
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn merge_avx2(s: &[Q], tmp: &mut [Q], mid: usize) -> Dd {
    merge(s, tmp, mid)
}

/// Merges the sorted halves `s[..mid]`, `s[mid..]` on the rank of axis
/// k + 1 into `tmp`, returning the sum over their cross pairs.
#[inline(always)]
fn merge(s: &[Q], tmp: &mut [Q], mid: usize) -> Dd {
    let m = s.len();
    // run[2·half + colour A?]: Σ w·X·φ_{k+1} of the merged points.
    let mut run = [Dd::ZERO; 4];
    let mut acc = Dd::ZERO;
    let (mut p, mut q, mut o) = (0, mid, 0);
    // Branch-free selection: which half leads is unpredictable.
    while p < mid && q < m {
        let take_l = s[p].r2 < s[q].r2;
        let e = s[if take_l { p } else { q }];
        let h = usize::from(!take_l);
        let v = if take_l { e.wphi } else { e.wpsi };
        let other = run[2 * (1 - h) + usize::from(!e.a)].value();
        acc.add_f64(v * e.psi1 * other);
        run[2 * h + usize::from(e.a)].add_f64(v * e.phi1);
        tmp[o] = e;
        o += 1;
        p += usize::from(take_l);
        q += usize::from(!take_l);
    }
    // One half is used up: the rest meet its complete running sums.
    let done = [
        run[0].value(),
        run[1].value(),
        run[2].value(),
        run[3].value(),
    ];
    for e in &s[p..mid] {
        acc.add_f64(e.wphi * e.psi1 * done[2 + usize::from(!e.a)]);
    }
    for e in &s[q..m] {
        acc.add_f64(e.wpsi * e.psi1 * done[usize::from(!e.a)]);
    }
    tmp[o..o + (mid - p)].copy_from_slice(&s[p..mid]);
    let o = o + (mid - p);
    tmp[o..].copy_from_slice(&s[q..m]);
    acc
}

/// Eight-lane sum of `x` (plain: a row of a leaf, see the module doc).
#[inline(always)]
fn lane_sum(x: &[f64]) -> f64 {
    let mut s = [0.0f64; 8];
    let mut it = x.chunks_exact(8);
    for c in &mut it {
        for (t, &v) in s.iter_mut().zip(c) {
            *t += v;
        }
    }
    let mut r = it.remainder().iter().sum::<f64>();
    for t in s {
        r += t;
    }
    r
}

/// Per-point copies of one axis for a leaf: rank (as f64, exact), φ, ψ.
struct Cols {
    rank: Vec<f64>,
    phi: Vec<f64>,
    psi: Vec<f64>,
}

fn gather(ctx: &Ctx<'_>, k: usize, idx: impl Iterator<Item = usize> + Clone) -> Cols {
    let (r, phi, psi) = (&ctx.rank[k], ctx.phi[k], ctx.psi[k]);
    Cols {
        rank: idx.clone().map(|i| r[i] as f64).collect(),
        phi: idx.clone().map(|i| phi[i]).collect(),
        psi: idx.map(|i| psi[i]).collect(),
    }
}

/// `q_b *= factor(x, b)` for every b: x's factor on one axis against the
/// points of `c` (lower by rank gives φ, upper ψ).
#[inline(always)]
fn mul_factor(q: &mut [f64], c: &Cols, from: usize, xr: f64, xphi: f64, xpsi: f64, min: bool) {
    let n = q.len();
    let (r, phi, psi) = (
        &c.rank[from..from + n],
        &c.phi[from..from + n],
        &c.psi[from..from + n],
    );
    if min {
        for b in 0..n {
            q[b] *= pick(xphi < phi[b], xphi, phi[b]);
        }
        return;
    }
    for b in 0..n {
        q[b] *= pick(xr < r[b], xphi * psi[b], phi[b] * xpsi);
    }
}

/// `if c { x } else { y }` with both computed: a blend, not a branch or a
/// conditional load (which stop the loops from vectorising).
#[inline(always)]
fn pick(c: bool, x: f64, y: f64) -> f64 {
    let m = (c as u64).wrapping_neg();
    f64::from_bits((x.to_bits() & m) | (y.to_bits() & !m))
}

fn leaf_mono(ctx: &Ctx<'_>, items: &[u32]) -> Dd {
    wide_dispatch!(ctx, leaf_mono_imp, leaf_mono_avx2, (ctx, items))
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn leaf_mono_avx2(ctx: &Ctx<'_>, items: &[u32]) -> Dd {
    leaf_mono_imp(ctx, items)
}

/// All pairs of a small set directly: one row per point against the later ones.
#[inline(always)]
fn leaf_mono_imp(ctx: &Ctx<'_>, items: &[u32]) -> Dd {
    let m = items.len();
    let cols: Vec<Cols> = (0..ctx.d)
        .map(|k| gather(ctx, k, items.iter().map(|&i| i as usize)))
        .collect();
    let mut q = vec![0.0; m];
    let mut acc = Dd::ZERO;
    for p in 0..m.saturating_sub(1) {
        let row = &mut q[..m - p - 1];
        row.fill(1.0);
        for (c, &min) in cols.iter().zip(&ctx.min) {
            mul_factor(row, c, p + 1, c.rank[p], c.phi[p], c.psi[p], min);
        }
        acc.add_f64(lane_sum(row));
    }
    acc
}

fn leaf_bi(ctx: &Ctx<'_>, items: &[Item], k: usize) -> Dd {
    wide_dispatch!(ctx, leaf_bi_imp, leaf_bi_avx2, (ctx, items, k))
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn leaf_bi_avx2(ctx: &Ctx<'_>, items: &[Item], k: usize) -> Dd {
    leaf_bi_imp(ctx, items, k)
}

/// A small bichromatic problem directly: one row per A point against all B points.
#[inline(always)]
fn leaf_bi_imp(ctx: &Ctx<'_>, items: &[Item], k: usize) -> Dd {
    let bs = || items.iter().filter(|it| !it.a).map(|it| it.idx as usize);
    let wb: Vec<f64> = items.iter().filter(|it| !it.a).map(|it| it.w).collect();
    let cols: Vec<(usize, Cols)> = (k..ctx.d).map(|kk| (kk, gather(ctx, kk, bs()))).collect();
    let mut q = wb.clone();
    let mut acc = Dd::ZERO;
    for x in items.iter().filter(|it| it.a) {
        let i = x.idx as usize;
        q.copy_from_slice(&wb);
        for (kk, c) in &cols {
            let xr = ctx.rank[*kk][i] as f64;
            let (phi, psi) = (ctx.phi[*kk][i], ctx.psi[*kk][i]);
            mul_factor(&mut q, c, 0, xr, phi, psi, ctx.min[*kk]);
        }
        for c in q.chunks(ROW) {
            acc.add_f64(x.w * lane_sum(c));
        }
    }
    acc
}

fn leaf_merge(ctx: &Ctx<'_>, s: &mut [Q], tmp: &mut [Q], k1: usize, into_tmp: bool) -> Dd {
    if ctx.min[k1] {
        wide_dispatch!(
            ctx,
            leaf_merge_imp::<true>,
            leaf_merge_avx2::<true>,
            (s, tmp, into_tmp)
        )
    } else {
        wide_dispatch!(
            ctx,
            leaf_merge_imp::<false>,
            leaf_merge_avx2::<false>,
            (s, tmp, into_tmp)
        )
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn leaf_merge_avx2<const MIN: bool>(s: &mut [Q], tmp: &mut [Q], into_tmp: bool) -> Dd {
    leaf_merge_imp::<MIN>(s, tmp, into_tmp)
}

/// The cross pairs of a small block of [`merge_pairs`] directly (in the
/// order of axis k, so the earlier point of a pair is the lower there),
/// then sorts the block on axis k + 1 (into `tmp`, and back into `s` unless
/// `into_tmp`) by the counts the pairs' comparisons give.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // Six arrays in lockstep, two offsets: indices read clearer.
fn leaf_merge_imp<const MIN: bool>(s: &mut [Q], tmp: &mut [Q], into_tmp: bool) -> Dd {
    let m = s.len();
    let mut r2 = [0.0f64; LEAF_MERGE];
    let mut col = [0.0f64; LEAF_MERGE];
    let mut wpsi = [0.0f64; LEAF_MERGE];
    let mut phi1 = [0.0f64; LEAF_MERGE];
    let mut psi1 = [0.0f64; LEAF_MERGE];
    for (p, e) in s.iter().enumerate() {
        r2[p] = e.r2 as f64;
        col[p] = if e.a { 1.0 } else { 0.0 };
        wpsi[p] = e.wpsi;
        phi1[p] = e.phi1;
        psi1[p] = e.psi1;
    }
    let mut acc = Dd::ZERO;
    let mut row = [0.0f64; LEAF_MERGE];
    // below[p]: how many points of the block rank lower on axis k + 1.
    let mut below = [0u32; LEAF_MERGE];
    for (p, x) in s.iter().enumerate().take(m.saturating_sub(1)) {
        let xa = col[p];
        let n = m - p - 1;
        let mut above = 0u32;
        for b in 0..n {
            let j = p + 1 + b;
            let c = r2[p] < r2[j];
            let f1 = if MIN {
                pick(x.phi1 < phi1[j], x.phi1, phi1[j])
            } else {
                pick(c, x.phi1 * psi1[j], phi1[j] * x.psi1)
            };
            // Only pairs of different colours: |xa − col| is 1 or 0.
            row[b] = (xa - col[j]).abs() * wpsi[j] * f1;
            below[j] += u32::from(c);
            above += u32::from(c);
        }
        below[p] += n as u32 - above;
        acc.add_f64(x.wphi * lane_sum(&row[..n]));
    }
    for (p, e) in s.iter().enumerate() {
        tmp[below[p] as usize] = *e;
    }
    if !into_tmp {
        s.copy_from_slice(&tmp[..m]);
    }
    acc
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::{next_f64, Seed, Stream};

    /// The `min(φ_a, φ_b)` factor of the L2-star family is the value of
    /// the general `φ(lower)·ψ(upper)`, bit for bit, through every path.
    #[test]
    fn min_factor_is_the_general_factor() {
        for (d, n) in [(3usize, 3000usize), (4, 1500), (2, 4000)] {
            let mut rng = Seed(5 + d as u64).rng(Stream::Block, 0);
            // Coarse values: ties across points as well.
            let cols: Vec<Vec<f64>> = (0..d)
                .map(|_| {
                    (0..n)
                        .map(|_| (next_f64(&mut rng) * 512.0).floor() / 512.0)
                        .collect()
                })
                .collect();
            let rank = ranks(&cols);
            let phi: Vec<Vec<f64>> = cols
                .iter()
                .map(|c| c.iter().map(|&u| 0.5 + 1.5 * u).collect())
                .collect();
            let ones = vec![1.0; n];
            let order = {
                let mut o = vec![0u32; n];
                for (i, &r) in rank[pos_axis(d)].iter().enumerate() {
                    o[r as usize] = i as u32;
                }
                o
            };
            let run = |min: bool| {
                let ctx = Ctx {
                    rank: &rank,
                    phi: phi.iter().map(|p| p.as_slice()).collect(),
                    psi: vec![ones.as_slice(); d],
                    d,
                    wide: false,
                    min: vec![min; d],
                };
                mono(&ctx, &order, 0, Cancel::NEVER)
            };
            let (a, b) = (run(true), run(false));
            assert_eq!(
                (a.hi.to_bits(), a.lo.to_bits()),
                (b.hi.to_bits(), b.lo.to_bits())
            );
        }
    }
}
