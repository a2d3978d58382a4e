//! Exact O(n log n) double sums of 2D L2-discrepancy kernels.
//!
//! Every kernel of [`super::l2`] is, per axis,
//! `h(x, y) = a0 + F(x) + F(y) + S·x·y + M·min(x, y)` (|x−y| = x + y − 2 min).
//! The product `h₀h₁` summed over all pairs splits into
//! - a separable part: products of the 3×3 moments `Σ_i φ_p(x_i0) φ_q(x_i1)`;
//! - `M₀ Σ min(x_i0, x_j0)·P₁(i, j)`: one pass in x₀ order with prefix sums
//!   (and the mirror pass in x₁ order);
//! - `M₀M₁ Σ min(x_i0, x_j0)·min(x_i1, x_j1)`: a merge-sort divide and
//!   conquer in x₀ order merging by x₁, the 2D dominance-sum technique
//!   (Heinrich 1996, "Efficient algorithms for computing the L2-discrepancy",
//!   Math. Comp. 65, computes the L2-star case this way).
//!
//! All running sums are compensated (TwoSum), products are single roundings
//! (unbiased), so the result is as accurate as the direct sum in
//! double-double — tested against exact rationals.

use super::l2::{Axis, Pieces};
use crate::metrics::accurate::Dd;
use crate::points::PointsView;

/// Σ_i Σ_j h₀(x_i0, x_j0) · h₁(x_i1, x_j1) for a 2D point set.
///
/// With `reflect`, the kernel is given in the reflected coordinates
/// `u = 1 − x` (the L2-star family: `1 − max(x, y) = min(1 − x, 1 − y)`).
pub(crate) fn double_sum(points: PointsView<'_>, p: &Pieces, ax: [Axis; 2], reflect: bool) -> Dd {
    let col = |k: usize| -> Vec<f64> {
        let c = points.column(k);
        if reflect {
            c.into_iter().map(|v| 1.0 - v).collect()
        } else {
            c
        }
    };
    let x = [col(0), col(1)];
    let n = x[0].len();
    // Per axis: a0, F values, S, M.
    let a0 = ax.map(|a| a.alpha + a.gamma * p.e);
    let s = ax.map(|a| a.gamma * p.s);
    let m = ax.map(|a| a.gamma * p.c);
    let f: Vec<Vec<f64>> = (0..2)
        .map(|k| x[k].iter().map(|&v| ax[k].gamma * (p.f)(v)).collect())
        .collect();
    // Basis φ = [1, F, x] per axis; c_k[p][q] are the coefficients of P_k.
    let coef =
        |k: usize| -> [[f64; 3]; 3] { [[a0[k], 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, s[k]]] };
    let mut acc = [[Dd::ZERO; 3]; 3];
    let separable = a0.iter().chain(&s).any(|&c| c != 0.0) || f.iter().flatten().any(|&c| c != 0.0);
    for i in 0..if separable { n } else { 0 } {
        let p0 = [1.0, f[0][i], x[0][i]];
        let p1 = [1.0, f[1][i], x[1][i]];
        for (row, &u) in acc.iter_mut().zip(&p0) {
            for (cell, &v) in row.iter_mut().zip(&p1) {
                cell.add_f64(u * v);
            }
        }
    }
    let mom = acc.map(|row| row.map(|c| c.norm()));
    let (c0, c1) = (coef(0), coef(1));
    let mut sep = Dd::ZERO;
    for p0 in 0..3 {
        for q0 in 0..3 {
            if c0[p0][q0] == 0.0 {
                continue;
            }
            for p1 in 0..3 {
                for q1 in 0..3 {
                    if c1[p1][q1] == 0.0 {
                        continue;
                    }
                    sep += (mom[p0][p1] * mom[q0][q1])
                        .mul_f64(c0[p0][q0])
                        .mul_f64(c1[p1][q1]);
                }
            }
        }
    }
    let need1 = m[1] != 0.0 && separable;
    let (order0, order1) = rayon::join(
        || sort_order(&x[0]),
        || if need1 { sort_order(&x[1]) } else { Vec::new() },
    );
    let ((mp, pm), mm) = rayon::join(
        || {
            rayon::join(
                || {
                    if m[0] == 0.0 || !separable {
                        Dd::ZERO
                    } else {
                        min_times_sep(&order0, &x[0], &f[1], &x[1], a0[1], s[1])
                    }
                },
                || {
                    if !need1 {
                        Dd::ZERO
                    } else {
                        min_times_sep(&order1, &x[1], &f[0], &x[0], a0[0], s[0])
                    }
                },
            )
        },
        || {
            if m[0] == 0.0 || m[1] == 0.0 {
                return Dd::ZERO;
            }
            let mut a: Vec<f64> = order0.iter().map(|&i| x[0][i as usize]).collect();
            let mut b: Vec<f64> = order0.iter().map(|&i| x[1][i as usize]).collect();
            let mut diag = Dd::ZERO;
            for i in 0..n {
                diag.add_f64(a[i] * b[i]);
            }
            let mut ta = vec![0.0; n];
            let mut tb = vec![0.0; n];
            let off = min_min_pairs(&mut a, &mut b, &mut ta, &mut tb, false);
            diag + off + off
        },
    );
    sep + mp.mul_f64(m[0]) + pm.mul_f64(m[1]) + mm.mul_f64(m[0]).mul_f64(m[1])
}

/// `Σ_i Σ_j min(u_i, u_j) · P(i, j)` with `P(i, j) = a0 + F_i + F_j + S·v_i·v_j`,
/// in one pass over `order` (u ascending) with compensated prefix sums.
fn min_times_sep(order: &[u32], u: &[f64], f: &[f64], v: &[f64], a0: f64, s: f64) -> Dd {
    // Q(1,1), Q(F,1) (= Q(1,F)), Q(v,v) for Q(a,b) = Σ_ij min(u_i,u_j) a_i b_j.
    let (mut s1, mut sf, mut sv) = (Dd::ZERO, Dd::ZERO, Dd::ZERO);
    let (mut q11, mut qf1, mut qvv) = (Dd::ZERO, Dd::ZERO, Dd::ZERO);
    let (mut d11, mut df1, mut dvv) = (Dd::ZERO, Dd::ZERO, Dd::ZERO);
    for &i in order {
        let i = i as usize;
        let (ui, fi, vi) = (u[i], f[i], v[i]);
        let (t1, tf, tv) = (s1.value(), sf.value(), sv.value());
        q11.add_f64(t1);
        qf1.add_f64(tf + t1 * fi);
        qvv.add_f64(tv * vi);
        d11.add_f64(ui);
        df1.add_f64(ui * fi);
        dvv.add_f64(ui * vi * vi);
        s1.add_f64(ui);
        sf.add_f64(ui * fi);
        sv.add_f64(ui * vi);
    }
    // Off-diagonal pairs were counted once per unordered pair; Q(1,1) and
    // Q(v,v) are symmetric (×2); Q(F,1) + Q(1,F) = 2·(off) in total.
    let q11 = d11 + q11 + q11;
    let q1f = df1 + qf1; // Q(F,1): diag + Σ_{p<q} u_p (F_p + F_q)
    let qvv = dvv + qvv + qvv;
    q11.mul_f64(a0) + q1f + q1f + qvv.mul_f64(s)
}

/// `Σ_{p<q} a_p · min(b_p, b_q)` for `a` ascending (the pairs start in
/// `a`, `b`); the pairs end sorted by `b` in `a`, `b` (or in `ta`, `tb` when
/// `into_tmp`). Merges alternate between the two buffers.
fn min_min_pairs(
    a: &mut [f64],
    b: &mut [f64],
    ta: &mut [f64],
    tb: &mut [f64],
    into_tmp: bool,
) -> Dd {
    let len = a.len();
    if len <= 32 {
        // Rows of ≤ 31 terms are summed plainly (their unbiased roundings
        // average out over the n/32 leaves); the leaf total is compensated.
        let mut acc = Dd::ZERO;
        for p in 0..len {
            let mut row = 0.0;
            for q in p + 1..len {
                row += b[p].min(b[q]);
            }
            acc.add_f64(a[p] * row);
        }
        // Insertion sort by b, carrying a.
        for p in 1..len {
            let (ka, kb) = (a[p], b[p]);
            let mut q = p;
            while q > 0 && b[q - 1] > kb {
                a[q] = a[q - 1];
                b[q] = b[q - 1];
                q -= 1;
            }
            a[q] = ka;
            b[q] = kb;
        }
        if into_tmp {
            ta.copy_from_slice(a);
            tb.copy_from_slice(b);
        }
        return acc;
    }
    let mid = len / 2;
    let (left, right) = {
        let (al, ar) = a.split_at_mut(mid);
        let (bl, br) = b.split_at_mut(mid);
        let (tal, tar) = ta.split_at_mut(mid);
        let (tbl, tbr) = tb.split_at_mut(mid);
        if len > 4096 {
            rayon::join(
                || min_min_pairs(al, bl, tal, tbl, !into_tmp),
                || min_min_pairs(ar, br, tar, tbr, !into_tmp),
            )
        } else {
            (
                min_min_pairs(al, bl, tal, tbl, !into_tmp),
                min_min_pairs(ar, br, tar, tbr, !into_tmp),
            )
        }
    };
    let (sa, sb_, da, db) = if into_tmp {
        (&*a, &*b, ta, tb)
    } else {
        (&*ta, &*tb, a, b)
    };
    left + right + merge_cross(sa, sb_, mid, da, db)
}

/// Merges the two `b`-sorted halves `[0, mid)`, `[mid, len)` of `(sa, sb)`
/// into `(da, db)` and returns the cross sum `Σ_{p∈L, q∈R} a_p·min(b_p, b_q)`.
/// Every term is added with TwoSum; products are single (unbiased) roundings.
fn merge_cross(sa: &[f64], sb: &[f64], mid: usize, da: &mut [f64], db: &mut [f64]) -> Dd {
    let (al, ar) = sa.split_at(mid);
    let (bl, br) = sb.split_at(mid);
    let (nl, nr) = (al.len(), ar.len());
    let (mut i, mut j, mut o) = (0, 0, 0);
    let mut run_b = Dd::ZERO; // Σ b over R pairs already merged (b below the current L pair).
    let mut acc = Dd::ZERO;
    while i < nl && j < nr {
        // Branch-free: the data decide the side, so a branch mispredicts half the time.
        let (li, ri) = (bl[i], br[j]);
        let take_l = li <= ri;
        let cnt = (nr - j) as f64;
        let add = al[i] * (li * cnt + run_b.value());
        acc.add_f64(if take_l { add } else { 0.0 });
        run_b.add_f64(if take_l { 0.0 } else { ri });
        da[o] = if take_l { al[i] } else { ar[j] };
        db[o] = if take_l { li } else { ri };
        i += take_l as usize;
        j += (!take_l) as usize;
        o += 1;
    }
    while j < nr {
        run_b.add_f64(br[j]);
        da[o] = ar[j];
        db[o] = br[j];
        j += 1;
        o += 1;
    }
    let total = run_b.value();
    while i < nl {
        acc.add_f64(al[i] * total);
        da[o] = al[i];
        db[o] = bl[i];
        i += 1;
        o += 1;
    }
    acc
}

/// Indices sorting `x` (values in [0, 1]) ascending, ties in any order.
///
/// A bucket sort: `n` buckets of width 1/n by one counting pass and one
/// scatter, then each bucket sorted on its own (insertion sort when small,
/// pattern-defeating quicksort when large). O(n) for spread-out points,
/// O(n log n) in the worst case (every point in one bucket).
pub(crate) fn sort_order(x: &[f64]) -> Vec<u32> {
    let n = x.len();
    let nb = n.max(1);
    let bucket = |v: f64| ((v * nb as f64) as usize).min(nb - 1);
    let mut start = vec![0u32; nb + 1];
    for &v in x {
        start[bucket(v) + 1] += 1;
    }
    for b in 0..nb {
        start[b + 1] += start[b];
    }
    let mut fill = start.clone();
    let mut idx = vec![0u32; n];
    for (i, &v) in x.iter().enumerate() {
        let b = bucket(v);
        idx[fill[b] as usize] = i as u32;
        fill[b] += 1;
    }
    for b in 0..nb {
        let seg = &mut idx[start[b] as usize..start[b + 1] as usize];
        if seg.len() <= 16 {
            for p in 1..seg.len() {
                let k = seg[p];
                let mut q = p;
                while q > 0 && x[seg[q - 1] as usize] > x[k as usize] {
                    seg[q] = seg[q - 1];
                    q -= 1;
                }
                seg[q] = k;
            }
        } else {
            seg.sort_unstable_by(|&i, &j| x[i as usize].total_cmp(&x[j as usize]));
        }
    }
    idx
}
