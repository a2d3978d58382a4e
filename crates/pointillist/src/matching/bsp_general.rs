//! BSP-OT beyond bijections (Genest, Bonneel, Nivoliers, Coeurjolly 2025):
//! injective (partial) matchings between clouds of unequal sizes, and sparse
//! transport plans between weighted discrete measures.
//!
//! - **Partial matchings** ([`bsp_partial_matching`]): every point of the
//!   smaller cloud X (n points) gets a distinct point of Y (m ≥ n). At a node
//!   X is split at its median along a random direction; Y puts its
//!   `left` smallest and `right` largest projections aside, and the rest (the
//!   slack) is cut at the projection of the slack point nearest to X's
//!   pivot, so each side of Y keeps at least as many points as X's. A single
//!   X point takes its nearest Y point in the node. Several trees are merged
//!   by the paper's guided pass: each x tries its target in the next tree,
//!   taking it if free and cheaper, or swapping with its owner when the
//!   pair's cost drops. The matched mass is n points of X (all) and n of Y.
//! - **Transport plans** ([`bsp_transport_plan`]): X is split at its mass
//!   median along a random direction and Y at the same cumulative mass, the
//!   atom straddling the cut being split in two; at a node with one atom on
//!   either side that atom is coupled with everything in the node. A tree's
//!   plan has at most n + m − 1 entries and exact marginals up to rounding.
//!   Of `trees` random plans the cheapest is returned.
//!
//! Cost: squared Euclidean. Trees run in parallel from per-tree seeds and
//! are combined in tree order, so results do not depend on the thread count.

use super::bsp::{sq_dist, Tree};
use crate::cancel::Cancel;
use crate::error::Error;
use crate::seed::{Seed, Stream};
use rayon::prelude::*;
use std::cmp::Ordering;

/// An injective matching `X[i] → Y[assign[i]]` and its cost.
#[derive(Debug, Clone, PartialEq)]
pub struct Injective {
    /// The target of each X point (distinct).
    pub assign: Vec<u32>,
    /// Σ |X_i − Y_assign(i)|².
    pub cost: f64,
}

/// A sparse transport plan: `mass[k]` moves from `X[rows[k]]` to `Y[cols[k]]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Source indices (sorted, then by column).
    pub rows: Vec<u32>,
    /// Target indices.
    pub cols: Vec<u32>,
    /// Masses (all > 0).
    pub mass: Vec<f64>,
    /// Σ mass · |X_row − Y_col|².
    pub cost: f64,
}

const NONE: u32 = u32::MAX;
/// A plan entry (row, column, mass).
type Entry = (u32, u32, f64);
/// Nodes of at least this many points poll the cancel flag.
const CANCEL_NODE: usize = 1 << 14;

fn check_cloud(name: &'static str, v: &[f64], dim: usize) -> Result<usize, Error> {
    if dim == 0 || v.is_empty() || !v.len().is_multiple_of(dim) {
        return Err(Error::param(
            name,
            format!(
                "need a non-empty n × dim array, got {} values for dim {dim}",
                v.len()
            ),
        ));
    }
    if v.iter().any(|c| !c.is_finite()) {
        return Err(Error::param(
            name,
            "coordinates must be finite (found NaN or inf)",
        ));
    }
    let n = v.len() / dim;
    if n >= u32::MAX as usize {
        return Err(Error::param(name, format!("{n} points exceed 2^32 - 2")));
    }
    Ok(n)
}

fn dirs<'c>(d: usize, seed: Seed, cancel: Cancel<'c>) -> Tree<'c> {
    Tree {
        cancel,
        d,
        gaussian: false,
        rng: seed.rng(Stream::Block, 0),
        pool: vec![0.0; 40 * d],
    }
}

fn direction(t: &mut Tree<'_>, depth: usize) -> Vec<f64> {
    let d = t.d;
    if t.pool.len() < (depth + 1) * d {
        t.pool.resize((depth + 1) * d, 0.0);
    }
    t.random_direction(depth);
    t.pool[depth * d..(depth + 1) * d].to_vec()
}

#[inline]
fn proj(p: &[f64], dir: &[f64]) -> f64 {
    p.iter().zip(dir).map(|(a, b)| a * b).sum()
}

/// Total order on (projection, id).
#[inline]
fn by_key(a: &(f64, u32), b: &(f64, u32)) -> Ordering {
    a.0.total_cmp(&b.0).then(a.1.cmp(&b.1))
}

struct Partial<'a, 'c> {
    x: &'a [f64],
    y: &'a [f64],
    d: usize,
    t: Tree<'c>,
    ia: Vec<u32>,
    ib: Vec<u32>,
    keys: Vec<(f64, u32)>,
    plan: Vec<u32>,
}

impl Partial<'_, '_> {
    fn px(&self, i: u32) -> &[f64] {
        &self.x[i as usize * self.d..(i as usize + 1) * self.d]
    }
    fn py(&self, j: u32) -> &[f64] {
        &self.y[j as usize * self.d..(j as usize + 1) * self.d]
    }

    /// Orders `ids` (X or Y) so its first `k` have the smallest projections.
    fn select(&mut self, on_x: bool, lo: usize, hi: usize, k: usize, dir: &[f64]) {
        let ids = if on_x { &self.ia } else { &self.ib };
        let pts = if on_x { self.x } else { self.y };
        let d = self.d;
        self.keys.clear();
        self.keys.extend(
            ids[lo..hi]
                .iter()
                .map(|&i| (proj(&pts[i as usize * d..(i as usize + 1) * d], dir), i)),
        );
        if k > 0 && k < hi - lo {
            self.keys.select_nth_unstable_by(k, by_key);
        }
        let ids = if on_x { &mut self.ia } else { &mut self.ib };
        for (slot, &(_, i)) in ids[lo..hi].iter_mut().zip(&self.keys) {
            *slot = i;
        }
    }

    fn nearest(&self, p: &[f64], lo: usize, hi: usize) -> usize {
        let mut best = (f64::INFINITY, lo);
        for k in lo..hi {
            let c = sq_dist(p, self.py(self.ib[k]));
            if c < best.0 {
                best = (c, k);
            }
        }
        best.1
    }

    fn split(&mut self, a0: usize, a1: usize, b0: usize, b1: usize, depth: usize) {
        let (ga, gb) = (a1 - a0, b1 - b0);
        if ga == 1 {
            let a = self.ia[a0];
            let k = self.nearest(
                &self.x[a as usize * self.d..(a as usize + 1) * self.d],
                b0,
                b1,
            );
            self.plan[a as usize] = self.ib[k];
            return;
        }
        if ga + gb >= CANCEL_NODE && self.t.cancel.is_set() {
            return;
        }
        let dir = direction(&mut self.t, depth);
        let pa = a0 + ga / 2;
        self.select(true, a0, a1, ga / 2, &dir);
        if ga == gb {
            self.select(false, b0, b1, ga / 2, &dir);
            let pb = b0 + ga / 2;
            self.split(a0, pa, b0, pb, depth + 1);
            self.split(pa, a1, pb, b1, depth + 1);
            return;
        }
        let (nl, nr) = (pa - a0, a1 - pa);
        // The nl smallest first, the nr largest last, the slack between.
        self.select(false, b0, b1, nl, &dir);
        self.select(false, b0 + nl, b1, gb - nl - nr, &dir);
        let (s0, s1) = (b0 + nl, b1 - nr);
        let pivot = self.ia[pa];
        let c = self.nearest(self.px(pivot), s0, s1);
        let key = (proj(self.py(self.ib[c]), &dir), self.ib[c]);
        // Slack points below the chosen one go left, the rest right.
        let mut w = s0;
        for k in s0..s1 {
            let j = self.ib[k];
            if by_key(&(proj(self.py(j), &dir), j), &key) == Ordering::Less {
                self.ib.swap(w, k);
                w += 1;
            }
        }
        self.split(a0, pa, b0, w, depth + 1);
        self.split(pa, a1, w, b1, depth + 1);
    }
}

/// One partial BSP matching (X into Y, n ≤ m).
fn partial_tree(x: &[f64], y: &[f64], d: usize, seed: Seed, cancel: Cancel<'_>) -> Vec<u32> {
    let (n, m) = (x.len() / d, y.len() / d);
    let mut p = Partial {
        x,
        y,
        d,
        t: dirs(d, seed, cancel),
        ia: (0..n as u32).collect(),
        ib: (0..m as u32).collect(),
        keys: Vec::new(),
        plan: vec![NONE; n],
    };
    p.split(0, n, 0, m, 0);
    p.plan
}

/// A low-cost injective matching of the smaller cloud `x` (n points) into
/// `y` (m ≥ n points) by partial BSP-OT trees merged with the guided pass
/// (see the module docs).
///
/// # Errors
/// Empty or malformed clouds, dim 0, non-finite coordinates, `x` larger
/// than `y`, 0 trees, or [`Error::Cancelled`].
pub fn bsp_partial_matching(
    x: &[f64],
    y: &[f64],
    dim: usize,
    trees: usize,
    seed: Seed,
    cancel: Cancel<'_>,
) -> Result<Injective, Error> {
    let n = check_cloud("x", x, dim)?;
    let m = check_cloud("y", y, dim)?;
    if n > m {
        return Err(Error::param(
            "x",
            format!("a partial matching maps the smaller cloud into the larger: x has {n} points, y {m}"),
        ));
    }
    super::bsp::check_trees(trees)?;
    let plans: Vec<Vec<u32>> = (0..trees)
        .into_par_iter()
        .map(|t| partial_tree(x, y, dim, seed.derive(Stream::Replicate, t as u64), cancel))
        .collect();
    cancel.check()?;
    let c = |i: usize, j: u32| {
        sq_dist(
            &x[i * dim..(i + 1) * dim],
            &y[j as usize * dim..(j as usize + 1) * dim],
        )
    };
    let mut cur = plans[0].clone();
    let mut cc: Vec<f64> = (0..n).map(|i| c(i, cur[i])).collect();
    let mut inv = vec![NONE; m];
    for (i, &j) in cur.iter().enumerate() {
        inv[j as usize] = i as u32;
    }
    for q in &plans[1..] {
        cancel.check()?;
        for a in 0..n {
            let (b, bp) = (cur[a], q[a]);
            if b == bp {
                continue;
            }
            let cabp = c(a, bp);
            let ap = inv[bp as usize];
            if ap == NONE {
                if cabp < cc[a] {
                    inv[b as usize] = NONE;
                    inv[bp as usize] = a as u32;
                    cur[a] = bp;
                    cc[a] = cabp;
                }
                continue;
            }
            let ap = ap as usize;
            let old = cc[a] + cc[ap];
            if cabp >= old {
                continue;
            }
            let capb = c(ap, b);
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
    let cost = cc.iter().sum();
    Ok(Injective { assign: cur, cost })
}

/// Neumaier's compensated sum.
#[derive(Default)]
struct Acc {
    s: f64,
    c: f64,
}

impl Acc {
    #[inline]
    fn add(&mut self, v: f64) {
        let t = self.s + v;
        if self.s.abs() >= v.abs() {
            self.c += (self.s - t) + v;
        } else {
            self.c += (v - t) + self.s;
        }
        self.s = t;
    }
    #[inline]
    fn get(&self) -> f64 {
        self.s + self.c
    }
}

struct General<'a, 'c> {
    x: &'a [f64],
    y: &'a [f64],
    d: usize,
    t: Tree<'c>,
    /// Atoms (id, mass) of X and Y.
    mu: Vec<(u32, f64)>,
    nu: Vec<(u32, f64)>,
    keys: Vec<(f64, u32, f64)>,
    out: Vec<Entry>,
}

impl General<'_, '_> {
    fn sort(&mut self, on_x: bool, lo: usize, hi: usize, dir: &[f64]) {
        let d = self.d;
        let (atoms, pts) = if on_x {
            (&mut self.mu, self.x)
        } else {
            (&mut self.nu, self.y)
        };
        self.keys.clear();
        self.keys.extend(
            atoms[lo..hi]
                .iter()
                .map(|&(i, w)| (proj(&pts[i as usize * d..(i as usize + 1) * d], dir), i, w)),
        );
        self.keys
            .sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for (slot, &(_, i, w)) in atoms[lo..hi].iter_mut().zip(&self.keys) {
            *slot = (i, w);
        }
    }

    fn split(&mut self, a0: usize, a1: usize, b0: usize, b1: usize, depth: usize) {
        if a1 - a0 == 1 {
            let i = self.mu[a0].0;
            for k in b0..b1 {
                let (j, w) = self.nu[k];
                if w > 0.0 {
                    self.out.push((i, j, w));
                }
            }
            return;
        }
        if b1 - b0 == 1 {
            let j = self.nu[b0].0;
            for k in a0..a1 {
                let (i, w) = self.mu[k];
                if w > 0.0 {
                    self.out.push((i, j, w));
                }
            }
            return;
        }
        if (a1 - a0) + (b1 - b0) >= CANCEL_NODE && self.t.cancel.is_set() {
            return;
        }
        let dir = direction(&mut self.t, depth);
        self.sort(true, a0, a1, &dir);
        self.sort(false, b0, b1, &dir);
        // Compensated sums keep the marginals exact to a few ulps.
        let mut total = Acc::default();
        self.mu[a0..a1].iter().for_each(|a| total.add(a.1));
        let total = total.get();
        // The first cut whose left mass reaches half, keeping both sides non-empty.
        let mut acc = Acc::default();
        let mut p = a0;
        while p < a1 - 1 && (p == a0 || acc.get() < 0.5 * total) {
            acc.add(self.mu[p].1);
            p += 1;
        }
        let rho = acc.get();
        // Y's atom s straddles the cumulative mass rho.
        let mut acc = Acc::default();
        let mut s = b0;
        while s < b1 - 1 && acc.get() + self.nu[s].1 < rho {
            acc.add(self.nu[s].1);
            s += 1;
        }
        let cum = acc.get();
        let (j, w) = self.nu[s];
        let left = (rho - cum).clamp(0.0, w);
        let right = w - left;
        if right <= 0.0 && s + 1 < b1 {
            // No split needed: s goes left whole.
            self.split(a0, p, b0, s + 1, depth + 1);
            self.split(p, a1, s + 1, b1, depth + 1);
            return;
        }
        if left <= 0.0 && s > b0 {
            self.split(a0, p, b0, s, depth + 1);
            self.split(p, a1, s, b1, depth + 1);
            return;
        }
        self.nu[s] = (j, left);
        self.split(a0, p, b0, s + 1, depth + 1);
        // The left recursion may have moved atoms within [b0, s]; slot s now
        // holds the right part of the split atom.
        self.nu[s] = (j, right);
        self.split(p, a1, s, b1, depth + 1);
    }
}

fn check_weights(name: &'static str, w: &[f64], n: usize) -> Result<f64, Error> {
    if w.len() != n {
        return Err(Error::param(
            name,
            format!("expected {n} weights (one per point), got {}", w.len()),
        ));
    }
    if w.iter().any(|v| !v.is_finite() || *v < 0.0) {
        return Err(Error::param(
            name,
            "weights must be finite and non-negative (found NaN, inf or < 0)",
        ));
    }
    let s: f64 = w.iter().sum();
    if s <= 0.0 {
        return Err(Error::param(
            name,
            "the measure has zero mass (all weights are 0)",
        ));
    }
    Ok(s)
}

/// A sparse transport plan between the weighted measures Σ a_i δ_{x_i} and
/// Σ b_j δ_{y_j} (sizes may differ) by BSP-OT: the cheapest of `trees`
/// random plans (see the module docs). Total masses must agree to 1e-9
/// relative; `b` is rescaled to `a`'s total exactly.
///
/// # Errors
/// Empty or malformed clouds, mismatched weights, NaN, inf or negative
/// weights, a zero-mass measure, totals that differ, 0 trees, or
/// [`Error::Cancelled`].
#[allow(clippy::too_many_arguments)]
pub fn bsp_transport_plan(
    x: &[f64],
    a: &[f64],
    y: &[f64],
    b: &[f64],
    dim: usize,
    trees: usize,
    seed: Seed,
    cancel: Cancel<'_>,
) -> Result<Plan, Error> {
    let n = check_cloud("x", x, dim)?;
    let m = check_cloud("y", y, dim)?;
    let sa = check_weights("a", a, n)?;
    let sb = check_weights("b", b, m)?;
    if (sa - sb).abs() > 1e-9 * sa.max(sb) {
        return Err(Error::param(
            "b",
            format!("the two measures need equal total mass: {sa} and {sb}"),
        ));
    }
    super::bsp::check_trees(trees)?;
    let f = sa / sb;
    let mu: Vec<(u32, f64)> = (0..n)
        .filter(|&i| a[i] > 0.0)
        .map(|i| (i as u32, a[i]))
        .collect();
    let nu: Vec<(u32, f64)> = (0..m)
        .filter(|&j| b[j] > 0.0)
        .map(|j| (j as u32, b[j] * f))
        .collect();
    let plans: Vec<(f64, Vec<Entry>)> = (0..trees)
        .into_par_iter()
        .map(|t| {
            let mut g = General {
                x,
                y,
                d: dim,
                t: dirs(dim, seed.derive(Stream::Replicate, t as u64), cancel),
                mu: mu.clone(),
                nu: nu.clone(),
                keys: Vec::new(),
                out: Vec::new(),
            };
            let (la, lb) = (g.mu.len(), g.nu.len());
            g.split(0, la, 0, lb, 0);
            let cost = g
                .out
                .iter()
                .map(|&(i, j, w)| {
                    w * sq_dist(
                        &x[i as usize * dim..(i as usize + 1) * dim],
                        &y[j as usize * dim..(j as usize + 1) * dim],
                    )
                })
                .sum();
            (cost, g.out)
        })
        .collect();
    cancel.check()?;
    let mut best = 0;
    for (k, p) in plans.iter().enumerate() {
        if p.0 < plans[best].0 {
            best = k;
        }
    }
    let (cost, mut e) = plans.into_iter().nth(best).unwrap_or_default();
    e.sort_unstable_by_key(|p| (p.0, p.1));
    // Merge duplicate (row, col) entries (a split atom meeting the same atom twice).
    let mut out: Vec<Entry> = Vec::with_capacity(e.len());
    for t in e {
        match out.last_mut() {
            Some(l) if l.0 == t.0 && l.1 == t.1 => l.2 += t.2,
            _ => out.push(t),
        }
    }
    Ok(Plan {
        rows: out.iter().map(|t| t.0).collect(),
        cols: out.iter().map(|t| t.1).collect(),
        mass: out.iter().map(|t| t.2).collect(),
        cost,
    })
}
