//! Nearest-neighbour distances and the neighbour grid shared with the PCF.
//!
//! Distances are Euclidean in the unit cube or on the unit torus
//! (`toroidal`: each coordinate difference wraps, `min(|Δ|, 1 − |Δ|)`).
//! In 1–3 dimensions a uniform grid of cells finds neighbours in O(n)
//! expected time for spread-out points; in 4–8 a k-d tree, O(n log n)
//! expected; beyond that the search is a parallel O(n²·d) scan. All give
//! bit-identical distances (a minimum of the same squared distances).

use crate::cancel::Cancel;
use crate::error::Error;
use crate::points::PointsView;
use rayon::prelude::*;

/// Exact duplicates of a point set collapsed: the distinct points in order
/// of first occurrence, their multiplicities, and the distinct index of
/// every input point. Found by sorting, O(n log n), so any number of
/// copies costs near-linear time in the neighbour searches.
pub(crate) struct Distinct {
    /// Distinct points, row-major.
    pub data: Vec<f64>,
    /// Copies of each distinct point.
    pub mult: Vec<u64>,
    /// Distinct index of each input point.
    pub of: Vec<u32>,
}

/// SplitMix64's finaliser: a bijective 64-bit mix.
#[inline]
fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The distinct points of `points`, or `None` when every point is distinct,
/// polling `cancel` between phases and every 2^16 points.
///
/// Points are sorted by a 64-bit hash of their coordinates' bit patterns
/// (pairs of integers: a cache-friendly parallel sort), and only runs of
/// equal hashes are compared coordinate by coordinate, so the result is
/// exact whatever the collisions.
///
/// # Errors
/// [`Error::Cancelled`].
pub(crate) fn distinct_with(
    points: PointsView<'_>,
    cancel: Cancel<'_>,
) -> Result<Option<Distinct>, Error> {
    let (n, dim) = (points.n(), points.dim);
    // +0.0 maps −0.0 to 0.0, so the bit patterns compare as the values do.
    let key = |i: usize| points.point(i).iter().map(|&x| x + 0.0);
    let hash = |i: usize| {
        key(i).fold(0x9e37_79b9_7f4a_7c15u64, |h, x| {
            mix64(h ^ x.to_bits()).wrapping_add(0x9e37_79b9_7f4a_7c15)
        })
    };
    let mut keyed: Vec<(u64, u32)> = (0..n)
        .into_par_iter()
        .map(|i| (hash(i), i as u32))
        .collect();
    cancel.check()?;
    keyed.par_sort_unstable();
    cancel.check()?;
    let full = |a: &u32, b: &u32| {
        key(*a as usize)
            .zip(key(*b as usize))
            .map(|(x, y)| x.total_cmp(&y))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
            .then(a.cmp(b))
    };
    let same = |a: u32, b: u32| key(a as usize).eq(key(b as usize));
    // rep[i]: the first (smallest) index of i's group.
    let mut rep: Vec<u32> = (0..n as u32).collect();
    let mut dup = false;
    let mut group: Vec<u32> = Vec::new();
    let (mut start, mut polled) = (0usize, 0usize);
    while start < n {
        let h = keyed[start].0;
        let mut end = start + 1;
        while end < n && keyed[end].0 == h {
            end += 1;
        }
        if end - start > 1 {
            group.clear();
            group.extend(keyed[start..end].iter().map(|k| k.1));
            group.sort_unstable_by(full);
            for w in group.windows(2) {
                if same(w[0], w[1]) {
                    rep[w[1] as usize] = rep[w[0] as usize];
                    dup = true;
                }
            }
        }
        if end - polled >= 1 << 16 {
            cancel.check()?;
            polled = end;
        }
        start = end;
    }
    if !dup {
        return Ok(None);
    }
    let mut of = vec![0u32; n];
    let mut data = Vec::new();
    let mut mult = Vec::new();
    for i in 0..n {
        let r = rep[i] as usize;
        if r == i {
            of[i] = mult.len() as u32;
            mult.push(0);
            data.extend_from_slice(points.point(i));
        } else {
            of[i] = of[r];
        }
        mult[of[i] as usize] += 1;
    }
    debug_assert_eq!(data.len(), mult.len() * dim);
    Ok(Some(Distinct { data, mult, of }))
}

/// Difference of two coordinates, wrapped when `toroidal`.
#[inline(always)]
pub(crate) fn delta(a: f64, b: f64, toroidal: bool) -> f64 {
    let d = (a - b).abs();
    if toroidal {
        d.min(1.0 - d)
    } else {
        d
    }
}

/// Squared distance between two points.
#[inline(always)]
pub(crate) fn dist2(p: &[f64], q: &[f64], toroidal: bool) -> f64 {
    p.iter()
        .zip(q)
        .map(|(&a, &b)| delta(a, b, toroidal).powi(2))
        .sum()
}

/// A uniform grid of `g^d` cells over the unit cube (d ≤ 3): points sorted
/// by cell (counting sort), `start[c]..start[c+1]` indexing cell c.
pub(crate) struct CellGrid {
    pub g: usize,
    pub dim: usize,
    pub start: Vec<u32>,
    pub order: Vec<u32>,
}

impl CellGrid {
    /// A grid of `g` cells per axis.
    pub fn new(points: PointsView<'_>, g: usize) -> CellGrid {
        let dim = points.dim;
        let cells = g.pow(dim as u32);
        let cell_of = |p: &[f64]| -> usize {
            p.iter().fold(0usize, |acc, &x| {
                acc * g + ((x * g as f64) as usize).min(g - 1)
            })
        };
        let mut start = vec![0u32; cells + 1];
        let ids: Vec<usize> = points.data.chunks_exact(dim).map(cell_of).collect();
        for &c in &ids {
            start[c + 1] += 1;
        }
        for c in 0..cells {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut order = vec![0u32; ids.len()];
        for (i, &c) in ids.iter().enumerate() {
            order[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
        CellGrid {
            g,
            dim,
            start,
            order,
        }
    }

    /// Cell coordinates of cell index `c`.
    pub fn coords(&self, mut c: usize) -> [usize; 3] {
        let mut out = [0usize; 3];
        for k in (0..self.dim).rev() {
            out[k] = c % self.g;
            c /= self.g;
        }
        out
    }

    /// The points of the cell at (possibly out-of-range) coordinates, wrapped
    /// when `toroidal`, or `None` off the cube.
    pub fn cell(&self, at: &[i64], toroidal: bool) -> Option<&[u32]> {
        let g = self.g as i64;
        let mut c = 0usize;
        for &a in &at[..self.dim] {
            let a = if toroidal {
                a.rem_euclid(g)
            } else if (0..g).contains(&a) {
                a
            } else {
                return None;
            };
            c = c * self.g + a as usize;
        }
        Some(&self.order[self.start[c] as usize..self.start[c + 1] as usize])
    }
}

/// Nearest-neighbour statistics.
#[derive(Debug, Clone, PartialEq)]
pub struct NearestNeighbors {
    /// Distance from each point to its nearest other point.
    pub distances: Vec<f64>,
    /// The smallest of them: the minimum pairwise distance.
    pub min: f64,
    /// Their mean.
    pub mean: f64,
    /// Their standard deviation (population).
    pub std: f64,
}

/// The nearest-neighbour distance of every point (0 for a point with an
/// exact copy). Exact duplicates are collapsed first (O(n log n)), so many
/// copies of a point do not make the search quadratic.
///
/// # Errors
/// Bad points or fewer than two points.
pub fn nearest_neighbors(
    points: PointsView<'_>,
    toroidal: bool,
) -> Result<NearestNeighbors, Error> {
    nearest_neighbors_with(points, toroidal, Cancel::NEVER)
}

/// [`nearest_neighbors`] that stops early when `cancel` is set.
///
/// # Errors
/// As [`nearest_neighbors`], and [`Error::Cancelled`].
pub fn nearest_neighbors_with(
    points: PointsView<'_>,
    toroidal: bool,
    cancel: Cancel<'_>,
) -> Result<NearestNeighbors, Error> {
    points.check_unit_cube("nearest neighbours")?;
    let (n, dim) = (points.n(), points.dim);
    if n < 2 {
        return Err(Error::param(
            "points",
            "nearest neighbours need at least 2 points",
        ));
    }
    let distances: Vec<f64> = match distinct_with(points, cancel)? {
        None => nn_distinct(points, toroidal, cancel)?,
        Some(d) => {
            let u = d.mult.len();
            let nn = if u >= 2 {
                nn_distinct(
                    PointsView {
                        data: &d.data,
                        dim,
                        domain: points.domain,
                    },
                    toroidal,
                    cancel,
                )?
            } else {
                vec![0.0]
            };
            d.of.iter()
                .map(|&k| {
                    if d.mult[k as usize] > 1 {
                        0.0
                    } else {
                        nn[k as usize]
                    }
                })
                .collect()
        }
    };
    let min = distances.iter().copied().fold(f64::INFINITY, f64::min);
    let mean = distances.iter().sum::<f64>() / n as f64;
    let var = distances.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / n as f64;
    Ok(NearestNeighbors {
        distances,
        min,
        mean,
        std: var.sqrt(),
    })
}

/// Nearest-neighbour distances of at least two distinct points.
fn nn_distinct(
    points: PointsView<'_>,
    toroidal: bool,
    cancel: Cancel<'_>,
) -> Result<Vec<f64>, Error> {
    let (n, dim) = (points.n(), points.dim);
    let d: Vec<f64> = if (4..=KD_MAX_DIM).contains(&dim) && n >= 64 {
        let tree = KdTree::new(points);
        // Queries in tree order (neighbouring queries share the cache), each
        // written to its original slot.
        let mut out = vec![0.0; n];
        let near: Vec<f64> = (0..n)
            .into_par_iter()
            .with_min_len(256)
            .map(|q| {
                if cancel.is_set() {
                    return f64::NAN;
                }
                tree.nearest(q, toroidal).sqrt()
            })
            .collect();
        for (q, v) in near.into_iter().enumerate() {
            out[tree.idx[q] as usize] = v;
        }
        out
    } else if dim <= NN_GRID_MAX_DIM && n >= 64 {
        let g = ((n as f64 / 2.0).powf(1.0 / dim as f64) as usize).max(1);
        let grid = CellGrid::new(points, g);
        (0..n)
            .into_par_iter()
            .map(|i| {
                if cancel.is_set() {
                    return f64::NAN;
                }
                nn_grid(points, &grid, i, toroidal)
            })
            .collect()
    } else {
        (0..n)
            .into_par_iter()
            .map(|i| {
                if cancel.is_set() {
                    return f64::NAN;
                }
                let p = points.point(i);
                (0..n)
                    .filter(|&j| j != i)
                    .map(|j| dist2(p, points.point(j), toroidal))
                    .fold(f64::INFINITY, f64::min)
                    .sqrt()
            })
            .collect()
    };
    cancel.check()?;
    Ok(d)
}

/// The largest dimension searched with the k-d tree (from 4D; 1–3D use the grid).
pub(crate) const KD_MAX_DIM: usize = 8;

/// A k-d tree over the points (Friedman, Bentley, Finkel 1977): median
/// splits on the widest axis, leaves of at most 8 points, a bounding box
/// per node; the search visits the nearer child first and prunes every
/// box farther than the best squared distance so far (per-axis gaps taken
/// on the circle when toroidal). Exact: the minimum over the same
/// [`dist2`] values as the scan.
pub(crate) struct KdTree {
    dim: usize,
    /// Point indices, permuted so each node is a contiguous range.
    idx: Vec<u32>,
    /// The points in `idx` order, row-major.
    pts: Vec<f64>,
    /// Nodes: range `lo..hi` of `idx`, children (0 for a leaf), box.
    nodes: Vec<KdNode>,
    /// `2·dim` box bounds per node: mins then maxes.
    boxes: Vec<f64>,
    /// The leaves' points again, axis-major in blocks of [`LANES`] (block
    /// `b`, axis `k`, lane `l` at `(b·dim + k)·LANES + l`; lanes past a
    /// leaf's end hold 0 and are never read), so the distances from one
    /// point to a block vectorise.
    soa: Vec<f64>,
    /// The node boxes again in `f32`, `dim` centres then `dim` half-widths
    /// per node, rounded outwards (each `f32` box holds the `f64` one): the
    /// cheap conservative pruning test of [`KdTree::pair_d2_from`].
    boxes32: Vec<f32>,
    /// The leaves' blocks again in `f32`, each axis's 8 lanes twice (16
    /// lanes), for the prefilter of [`KdTree::pair_d2_from`].
    soa32: Vec<f32>,
}

/// The pairs of one block of [`KdTree::pair_d2_from`]: squared distances
/// and, when asked for, cube edge products.
#[derive(Default)]
pub(crate) struct PairBuf {
    pub d2: Vec<f64>,
    pub w: Vec<f64>,
}

/// Points per block of a leaf (leaves hold at most 8 distinct points).
pub(crate) const LANES: usize = 8;

struct KdNode {
    lo: u32,
    hi: u32,
    left: u32,
    right: u32,
    /// A leaf's first block in `soa`.
    blk: u32,
}

/// A block of up to [`LANES`] points of one leaf: tree positions
/// `q0..q0 + len`.
#[derive(Clone, Copy)]
pub(crate) struct Block {
    blk: u32,
    q0: u32,
    len: u32,
}

impl Block {
    /// The tree positions of the block's points.
    pub(crate) fn range(&self) -> std::ops::Range<usize> {
        self.q0 as usize..(self.q0 + self.len) as usize
    }
}

/// Calls `$f::<D, T>($args)` for the dimension `D = $dim` (4..=8) and
/// `T = $toroidal`, compiled for AVX-512 or AVX2 where the CPU has it (the
/// same operations in the same order: no FMA contraction, identical results).
macro_rules! dispatch {
    ($dim:expr, $toroidal:expr, $f:ident, $avx2:ident, $avx512:ident, ($($arg:expr),*)) => {{
        #[cfg(target_arch = "x86_64")]
        let (wide, wider) = (
            std::arch::is_x86_feature_detected!("avx2"),
            std::arch::is_x86_feature_detected!("avx512f"),
        );
        macro_rules! one {
            ($d:literal, $t:literal) => {{
                #[cfg(target_arch = "x86_64")]
                if wider {
                    // SAFETY: AVX-512 F was detected at run time just above.
                    return unsafe { $avx512::<$d, $t>($($arg),*) };
                }
                #[cfg(target_arch = "x86_64")]
                if wide {
                    // SAFETY: AVX2 was detected at run time just above.
                    return unsafe { $avx2::<$d, $t>($($arg),*) };
                }
                return $f::<$d, $t>($($arg),*);
            }};
        }
        match ($dim, $toroidal) {
            (4, false) => one!(4, false),
            (5, false) => one!(5, false),
            (6, false) => one!(6, false),
            (7, false) => one!(7, false),
            (8, false) => one!(8, false),
            (4, true) => one!(4, true),
            (5, true) => one!(5, true),
            (6, true) => one!(6, true),
            (7, true) => one!(7, true),
            (8, true) => one!(8, true),
            _ => unreachable!("the k-d tree serves 4..=8 dimensions"),
        }
    }};
}

/// Lower bound of the squared distance from `p` to the box `lo..hi`
/// (`b` = mins then maxes), the per-axis gap taken round the circle when `T`.
/// Branch free: with `a = lo − x`, `b = x − hi` the gap is `max(a, b, 0)`
/// in the cube and `max(0, min(max(a, b), 1 + min(a, b)))` on the torus.
#[inline(always)]
fn gap<const T: bool>(a: f64, b: f64) -> f64 {
    let mut g = if a > b { a } else { b };
    if T {
        let o = 1.0 + if a < b { a } else { b };
        g = if o < g { o } else { g };
    }
    if g > 0.0 {
        g
    } else {
        0.0
    }
}

impl KdTree {
    /// The tree over `points` (any `n`; one leaf below 9 points).
    pub(crate) fn new(points: PointsView<'_>) -> KdTree {
        KdTree::build_all(points, Cancel::NEVER, false)
    }

    /// [`KdTree::new`] that stops building when `cancel` is set, with the
    /// `f32` copies the range walk of [`KdTree::pair_d2_from`] prunes by
    /// (the nearest-neighbour searches do not read them).
    pub(crate) fn new_with(points: PointsView<'_>, cancel: Cancel<'_>) -> Result<KdTree, Error> {
        let t = KdTree::build_all(points, cancel, true);
        cancel.check()?;
        Ok(t)
    }

    fn build_all(points: PointsView<'_>, cancel: Cancel<'_>, f32_copies: bool) -> KdTree {
        let (n, dim) = (points.n(), points.dim);
        let mut t = KdTree {
            dim,
            idx: (0..n as u32).collect(),
            pts: Vec::new(),
            nodes: Vec::new(),
            boxes: Vec::new(),
            soa: Vec::new(),
            boxes32: Vec::new(),
            soa32: Vec::new(),
        };
        t.build(points, 0, n, cancel);
        if cancel.is_set() {
            // The caller discards a cancelled tree: skip the copies.
            return t;
        }
        t.pts = t
            .idx
            .iter()
            .flat_map(|&i| points.point(i as usize).iter().copied())
            .collect();
        let mut blocks = 0u32;
        for c in 0..t.nodes.len() {
            let (lo, hi) = (t.nodes[c].lo as usize, t.nodes[c].hi as usize);
            if t.nodes[c].left != 0 {
                continue;
            }
            t.nodes[c].blk = blocks;
            for q0 in (lo..hi).step_by(LANES) {
                for k in 0..dim {
                    for q in q0..q0 + LANES {
                        t.soa.push(if q < hi { t.pts[q * dim + k] } else { 0.0 });
                    }
                }
                blocks += 1;
            }
        }
        if !f32_copies {
            return t;
        }
        for row in t.soa.chunks_exact(LANES) {
            let r32: Vec<f32> = row.iter().map(|&x| x as f32).collect();
            t.soa32.extend_from_slice(&r32);
            t.soa32.extend_from_slice(&r32);
        }
        for b in t.boxes.chunks_exact(2 * dim) {
            let (lo, hi) = b.split_at(dim);
            let c: Vec<f64> = lo.iter().zip(hi).map(|(&l, &h)| 0.5 * (l + h)).collect();
            let c32: Vec<f32> = c.iter().map(|&c| c as f32).collect();
            t.boxes32.extend_from_slice(&c32);
            for k in 0..dim {
                // Half-width plus the centre's rounding, rounded up.
                let need = 0.5 * (hi[k] - lo[k]) + (c[k] - f64::from(c32[k])).abs();
                let mut h = need as f32;
                while f64::from(h) < need {
                    h = h.next_up();
                }
                t.boxes32.push(h);
            }
        }
        t
    }

    /// The blocks of all leaves, in tree order.
    pub(crate) fn blocks(&self) -> Vec<Block> {
        let mut out = Vec::new();
        let mut stack = vec![0u32];
        while let Some(c) = stack.pop() {
            let node = &self.nodes[c as usize];
            if node.left == 0 {
                for (b, q0) in (node.lo..node.hi).step_by(LANES).enumerate() {
                    out.push(Block {
                        blk: node.blk + b as u32,
                        q0,
                        len: (node.hi - q0).min(LANES as u32),
                    });
                }
                continue;
            }
            stack.push(node.right);
            stack.push(node.left);
        }
        out
    }

    /// The original index of the point at tree position `q`.
    #[inline]
    pub(crate) fn index(&self, q: usize) -> u32 {
        self.idx[q]
    }

    /// The coordinates of the point at tree position `q`.
    #[inline]
    pub(crate) fn coords(&self, q: usize) -> &[f64] {
        &self.pts[q * self.dim..(q + 1) * self.dim]
    }

    /// Squared distances from `p` to the points of block `blk` (the same
    /// sums as [`dist2`], lane by lane).
    #[inline(always)]
    fn block_d2<const D: usize, const T: bool>(&self, blk: usize, p: &[f64; D]) -> [f64; LANES] {
        let s = &self.soa[blk * D * LANES..(blk + 1) * D * LANES];
        let mut acc = [0.0f64; LANES];
        for (k, &x) in p.iter().enumerate() {
            let row: &[f64; LANES] = s[k * LANES..(k + 1) * LANES].try_into().unwrap();
            for (a, &y) in acc.iter_mut().zip(row) {
                // `delta` as a plain select (no NaN here): the same value.
                let mut d = (y - x).abs();
                if T {
                    let o = 1.0 - d;
                    d = if o < d { o } else { d };
                }
                *a += d * d;
            }
        }
        acc
    }

    /// Lower bound of the squared distance from `p` to node `c`'s box (see [`gap`]).
    #[inline(always)]
    fn box_d2<const D: usize, const T: bool>(&self, c: usize, p: &[f64; D]) -> f64 {
        let b = &self.boxes[2 * D * c..2 * D * (c + 1)];
        let mut s = 0.0;
        for k in 0..D {
            let g = gap::<T>(b[k] - p[k], p[k] - b[D + k]);
            s += g * g;
        }
        s
    }

    /// [`KdTree::box_d2`] for the points of block `blk`, lane by lane.
    #[inline(always)]
    fn group_box_d2<const D: usize, const T: bool>(&self, c: usize, blk: usize) -> [f64; LANES] {
        let b = &self.boxes[2 * D * c..2 * D * (c + 1)];
        let s = &self.soa[blk * D * LANES..(blk + 1) * D * LANES];
        let mut acc = [0.0f64; LANES];
        for k in 0..D {
            let (lo, hi) = (b[k], b[D + k]);
            let row: &[f64; LANES] = s[k * LANES..(k + 1) * LANES].try_into().unwrap();
            for (a, &x) in acc.iter_mut().zip(row) {
                let g = gap::<T>(lo - x, x - hi);
                *a += g * g;
            }
        }
        acc
    }

    /// Calls `f(qa, qb, d2)` for every pair of tree positions `qa < qb`
    /// with `qa` in `block` and squared distance `d2 <= reach2` (the [`dist2`]
    /// value), in a fixed order: depth first, left before right, the
    /// block's points in turn at each leaf. The points of the block
    /// descend the tree together, so a node is pruned once for all of them
    /// (each still by its own point-to-box distance).
    pub(crate) fn for_each_pair_from<F: FnMut(usize, usize, f64)>(
        &self,
        block: Block,
        reach2: f64,
        toroidal: bool,
        f: &mut F,
    ) {
        fn run<const D: usize, const T: bool>(
            t: &KdTree,
            block: Block,
            reach2: f64,
            f: &mut impl FnMut(usize, usize, f64),
        ) {
            t.pairs_from::<D, T>(block, reach2, f)
        }
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2")]
        unsafe fn run_avx2<const D: usize, const T: bool>(
            t: &KdTree,
            block: Block,
            reach2: f64,
            f: &mut impl FnMut(usize, usize, f64),
        ) {
            t.pairs_from::<D, T>(block, reach2, f)
        }
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx512f")]
        unsafe fn run_avx512<const D: usize, const T: bool>(
            t: &KdTree,
            block: Block,
            reach2: f64,
            f: &mut impl FnMut(usize, usize, f64),
        ) {
            t.pairs_from::<D, T>(block, reach2, f)
        }
        dispatch!(
            self.dim,
            toroidal,
            run,
            run_avx2,
            run_avx512,
            (self, block, reach2, f)
        )
    }

    #[inline(always)]
    fn pairs_from<const D: usize, const T: bool>(
        &self,
        block: Block,
        reach2: f64,
        f: &mut impl FnMut(usize, usize, f64),
    ) {
        let limit = reach2 * (1.0 + 1e-9);
        let (q0, len) = (block.q0 as usize, block.len as usize);
        let mut stack: Vec<u32> = Vec::with_capacity(64);
        stack.push(0);
        while let Some(c) = stack.pop() {
            let node = &self.nodes[c as usize];
            // Every point of the node comes before the block: no pair qa < qb.
            if node.hi as usize <= q0 {
                continue;
            }
            let bd = self.group_box_d2::<D, T>(c as usize, block.blk as usize);
            let mut near = 0u32;
            for (l, &v) in bd.iter().enumerate().take(len) {
                near |= u32::from(v <= limit) << l;
            }
            if near == 0 {
                continue;
            }
            if node.left != 0 {
                stack.push(node.right);
                stack.push(node.left);
                continue;
            }
            let (lo, hi) = (node.lo as usize, node.hi as usize);
            for l in 0..len {
                if near & (1 << l) == 0 {
                    continue;
                }
                let qa = q0 + l;
                let p: &[f64; D] = self.pts[qa * D..(qa + 1) * D].try_into().unwrap();
                for (b, qb0) in (lo..hi).step_by(LANES).enumerate() {
                    if qb0 + LANES <= qa + 1 {
                        continue;
                    }
                    let d2 = self.block_d2::<D, T>(node.blk as usize + b, p);
                    // Lanes within reach (a vector compare), then those
                    // past the block's end or not after qa cleared.
                    let mut bits = 0u32;
                    for (m, &v) in d2.iter().enumerate() {
                        bits |= u32::from(v <= reach2) << m;
                    }
                    bits &= (1u32 << (hi - qb0).min(LANES)) - 1;
                    if qb0 <= qa {
                        bits &= !((2u32 << (qa - qb0)) - 1);
                    }
                    while bits != 0 {
                        let m = bits.trailing_zeros() as usize;
                        f(qa, qb0 + m, d2[m]);
                        bits &= bits - 1;
                    }
                }
            }
        }
    }

    /// The pairs of [`KdTree::for_each_pair_from`] for each of `blocks`
    /// (one or two, consecutive), block `i`'s appended to `out[i]`: the same
    /// pairs, squared distances and order; with `want_w`, each pair's cube
    /// edge product `Π_k (1 − |Δ_k|)` (the factors in axis order, from 1)
    /// too. Where the CPU has AVX-512 F and DQ the two blocks descend the tree
    /// together, pruned by an `f32` box test of all 16 points at once (with
    /// a margin far above its rounding, so it keeps every node the exact
    /// test keeps), and the leaf distances are taken 8 at a time as
    /// [`KdTree::block_d2`] takes them, those within reach compressed into
    /// the buffers: no call per pair. On the torus each difference is
    /// wrapped by one `vreduce` (`Δ − round(Δ)`) instead of `delta`'s
    /// abs, subtract and min: the same squares bit for bit.
    pub(crate) fn pair_d2_from(
        &self,
        blocks: &[Block],
        reach2: f64,
        toroidal: bool,
        want_w: bool,
        out: &mut [PairBuf; 2],
    ) {
        debug_assert!((1..=2).contains(&blocks.len()));
        // The vector walk has no edge products on the torus (they are a
        // cube's): such a call takes the walk below, which has them.
        // A tree built without the f32 copies (`KdTree::new`) too.
        #[cfg(target_arch = "x86_64")]
        if !(self.boxes32.is_empty() || toroidal && want_w)
            && std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512dq")
            && std::arch::is_x86_feature_detected!("fma")
        {
            macro_rules! go {
                ($d:literal, $t:literal) => {{
                    // SAFETY: AVX-512 F and DQ and FMA were detected at run time just above.
                    unsafe { self.pair_d2_avx512::<$d, $t>(blocks, reach2, want_w, out) };
                    return;
                }};
            }
            match (self.dim, toroidal) {
                (4, false) => go!(4, false),
                (5, false) => go!(5, false),
                (6, false) => go!(6, false),
                (7, false) => go!(7, false),
                (8, false) => go!(8, false),
                (4, true) => go!(4, true),
                (5, true) => go!(5, true),
                (6, true) => go!(6, true),
                (7, true) => go!(7, true),
                (8, true) => go!(8, true),
                _ => {} // not a k-d tree dimension: the portable walk below
            }
        }
        for (blk, o) in blocks.iter().zip(out.iter_mut()) {
            let PairBuf { d2, w } = o;
            self.for_each_pair_from(*blk, reach2, toroidal, &mut |qa, qb, v| {
                d2.push(v);
                if want_w {
                    let mut e = 1.0;
                    for (&a, &b) in self.coords(qa).iter().zip(self.coords(qb)) {
                        e *= 1.0 - delta(a, b, false);
                    }
                    w.push(e);
                }
            });
        }
    }

    /// [`KdTree::pair_d2_from`] in AVX-512 F and DQ. A pair is kept exactly when
    /// its `f64` squared distance is within `reach2` (the test of
    /// [`KdTree::pairs_from`]); a node is skipped only when no point of it
    /// can be (the `f32` bound exceeds reach by far more than its
    /// rounding), and the leaves come in the same depth-first order, so
    /// each block gets the pairs of its own walk, in order.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512dq,fma,popcnt,bmi1")]
    unsafe fn pair_d2_avx512<const D: usize, const T: bool>(
        &self,
        blocks: &[Block],
        reach2: f64,
        want_w: bool,
        out: &mut [PairBuf; 2],
    ) {
        use std::arch::x86_64::*;
        let want_w = want_w && !T;
        // The f32 bound is within ~1e-6 of the exact one (coordinates in
        // [0, 1], a few roundings of 2^-24 per axis): this limit keeps
        // every node within reach.
        let lim32 = {
            let r = reach2.sqrt() * (1.0 + 1e-5) + 1e-5;
            let mut l = (r * r) as f32;
            while f64::from(l) < r * r {
                l = l.next_up();
            }
            _mm512_set1_ps(l)
        };
        let reach = _mm512_set1_pd(reach2);
        let (one, zero) = (_mm512_set1_pd(1.0), _mm512_setzero_pd());
        let zero32 = _mm512_setzero_ps();
        // `vreduce` immediate: x − round(x), ties to even, 0 fraction bits
        // kept, exceptions suppressed.
        const ROUND_NEAREST: i32 = 0x08;
        // The group's points in f32, 16 lanes per axis (block i in lanes 8i..8i+8).
        let mut lanes = 0u16;
        let mut xs = [[0.0f32; 16]; D];
        for (i, blk) in blocks.iter().enumerate() {
            lanes |= (((1u32 << blk.len) - 1) << (8 * i)) as u16;
            let s = &self.soa[blk.blk as usize * D * LANES..(blk.blk as usize + 1) * D * LANES];
            for (k, x) in xs.iter_mut().enumerate() {
                for l in 0..LANES {
                    x[8 * i + l] = s[k * LANES + l] as f32;
                }
            }
        }
        let mut xq = [zero32; D];
        for (v, x) in xq.iter_mut().zip(&xs) {
            *v = _mm512_loadu_ps(x.as_ptr());
        }
        let q0 = blocks[0].q0 as usize;
        let mut stack: Vec<u32> = Vec::with_capacity(64);
        stack.push(0);
        while let Some(c) = stack.pop() {
            let node = &self.nodes[c as usize];
            // Every point of the node comes before the group: no pair qa < qb.
            if node.hi as usize <= q0 {
                continue;
            }
            // Per axis the gap from the box: |x − c| (round the circle when
            // T) less the half-width, at least 0.
            // Two sums (even and odd axes) halve the chain the prune
            // branch waits on; the bound's rounding is as small either way.
            let b = &self.boxes32[2 * D * c as usize..2 * D * (c as usize + 1)];
            let mut acc = [zero32; 2];
            for k in 0..D {
                let mut u = _mm512_sub_ps(xq[k], _mm512_set1_ps(b[k]));
                if T {
                    // u − round(u) (one `vreduceps`): the gap round the circle.
                    u = _mm512_reduce_ps::<ROUND_NEAREST>(u);
                }
                let u = _mm512_abs_ps(u);
                let g = _mm512_max_ps(_mm512_sub_ps(u, _mm512_set1_ps(b[D + k])), zero32);
                acc[k & 1] = _mm512_fmadd_ps(g, g, acc[k & 1]);
            }
            let acc = _mm512_add_ps(acc[0], acc[1]);
            let near = _mm512_mask_cmp_ps_mask::<_CMP_LE_OQ>(lanes, acc, lim32);
            if near == 0 {
                continue;
            }
            if node.left != 0 {
                stack.push(node.right);
                stack.push(node.left);
                continue;
            }
            let (lo, hi) = (node.lo as usize, node.hi as usize);
            // (Cube) a leaf of one block: its distances from the near
            // points in f32 first, two points at a time (16 lanes), with the
            // same conservative limit; a point none of whose lanes passes
            // has no pair in the leaf and skips the exact test. (On the
            // torus the f32 wrap costs about what it saves: measured.)
            let prefilter = !T && hi - lo <= LANES;
            let mut pre = [0xffu8; 16];
            if prefilter {
                let s32 = &self.soa32[node.blk as usize * D * 16..(node.blk as usize + 1) * D * 16];
                let mut rest = near;
                while rest != 0 {
                    let a = rest.trailing_zeros() as usize;
                    rest &= rest - 1;
                    let b = if rest != 0 {
                        let b = rest.trailing_zeros() as usize;
                        rest &= rest - 1;
                        b
                    } else {
                        a
                    };
                    let mut acc = zero32;
                    for k in 0..D {
                        let x = _mm512_mask_blend_ps(
                            0xff00,
                            _mm512_set1_ps(xs[k][a]),
                            _mm512_set1_ps(xs[k][b]),
                        );
                        let y = _mm512_loadu_ps(s32[k * 16..].as_ptr());
                        let u = _mm512_sub_ps(y, x);
                        acc = _mm512_fmadd_ps(u, u, acc);
                    }
                    let m = _mm512_cmp_ps_mask::<_CMP_LE_OQ>(acc, lim32);
                    pre[a] = m as u8;
                    pre[b] = (m >> 8) as u8;
                }
            }
            let leaf_blocks = (hi - lo).div_ceil(LANES);
            // Room for every store of this leaf at once: the stores below
            // are then unconditional (no branch on whether a lane is within
            // reach, no capacity check per store). The lengths are kept in
            // registers over the leaf (written back below), so each store's
            // address waits only on an add.
            let mut d2p = [std::ptr::null_mut::<f64>(); 2];
            let mut wp = [std::ptr::null_mut::<f64>(); 2];
            let (mut d2n, mut wn, mut cap) = ([0usize; 2], [0usize; 2], [0usize; 2]);
            for (i, o) in out.iter_mut().enumerate().take(blocks.len()) {
                let room = ((near >> (8 * i)) as u8).count_ones() as usize * leaf_blocks * LANES;
                o.d2.reserve(room);
                if want_w {
                    o.w.reserve(room);
                }
                (d2p[i], wp[i]) = (o.d2.as_mut_ptr(), o.w.as_mut_ptr());
                (d2n[i], wn[i]) = (o.d2.len(), o.w.len());
                cap[i] =
                    o.d2.capacity()
                        .min(if want_w { o.w.capacity() } else { usize::MAX });
            }
            // One loop over the near lanes of both blocks (lane 8i + l is
            // point l of block i): block 0's points in turn, then block 1's,
            // each block's pairs to its own buffer in the order of its walk.
            let mut rest = near;
            while rest != 0 {
                let lane = rest.trailing_zeros() as usize;
                rest &= rest - 1;
                let (i, l) = (lane / LANES, lane % LANES);
                let qa = blocks[i].q0 as usize + l;
                // (Prefiltered) no lane within reach, or none after qa.
                let after = if !prefilter {
                    0xff
                } else if lo <= qa {
                    if qa + 1 >= lo + LANES {
                        0
                    } else {
                        !(((2u32 << (qa - lo)) - 1) as u8)
                    }
                } else {
                    0xff
                };
                if prefilter && pre[lane] & after == 0 {
                    continue;
                }
                let p = &self.pts[qa * D..(qa + 1) * D];
                let mut pv = [zero; D];
                for (v, &x) in pv.iter_mut().zip(p) {
                    *v = _mm512_set1_pd(x);
                }
                for (bi, qb0) in (lo..hi).step_by(LANES).enumerate() {
                    if qb0 + LANES <= qa + 1 {
                        continue;
                    }
                    let lb = node.blk as usize + bi;
                    let s = &self.soa[lb * D * LANES..(lb + 1) * D * LANES];
                    let mut acc = zero;
                    let mut e = one;
                    for k in 0..D {
                        let y = _mm512_loadu_pd(s[k * LANES..].as_ptr());
                        let mut d = _mm512_sub_pd(y, pv[k]);
                        if T {
                            // `Δ − round(Δ)` (one `vreducepd`, exact by
                            // Sterbenz's lemma for |Δ| < 1) is ±`delta`'s
                            // `min(|Δ|, 1 − |Δ|)`: the same square.
                            d = _mm512_reduce_pd::<ROUND_NEAREST>(d);
                        } else {
                            d = _mm512_abs_pd(d);
                        }
                        // No FMA: the values of `block_d2` and `dist2`.
                        acc = _mm512_add_pd(acc, _mm512_mul_pd(d, d));
                        if want_w {
                            e = _mm512_mul_pd(e, _mm512_sub_pd(one, d));
                        }
                    }
                    // Lanes within reach, past the block's end or not after qa cleared.
                    let mut bits = ((1u32 << (hi - qb0).min(LANES)) - 1) as u8;
                    if qb0 <= qa {
                        bits &= !(((2u32 << (qa - qb0)) - 1) as u8);
                    }
                    let bits = _mm512_mask_cmp_pd_mask::<_CMP_LE_OQ>(bits, acc, reach);
                    let cnt = bits.count_ones() as usize;
                    debug_assert!(d2n[i] + LANES <= cap[i]);
                    // SAFETY: the leaf's stores were reserved (at most
                    // one per point and leaf block, each advancing the
                    // length by at most LANES).
                    _mm512_storeu_pd(d2p[i].add(d2n[i]), _mm512_maskz_compress_pd(bits, acc));
                    d2n[i] += cnt;
                    if want_w {
                        debug_assert!(wn[i] + LANES <= cap[i]);
                        // SAFETY: as for `d2`.
                        _mm512_storeu_pd(wp[i].add(wn[i]), _mm512_maskz_compress_pd(bits, e));
                        wn[i] += cnt;
                    }
                }
            }
            for (i, o) in out.iter_mut().enumerate().take(blocks.len()) {
                // SAFETY: within the reserved room, and the first `d2n`
                // (`wn`) values written.
                o.d2.set_len(d2n[i]);
                if want_w {
                    o.w.set_len(wn[i]);
                }
            }
        }
    }

    fn build(&mut self, points: PointsView<'_>, lo: usize, hi: usize, cancel: Cancel<'_>) -> u32 {
        let dim = self.dim;
        let me = self.nodes.len();
        self.nodes.push(KdNode {
            lo: lo as u32,
            hi: hi as u32,
            left: 0,
            right: 0,
            blk: 0,
        });
        let mut bx = vec![f64::INFINITY; dim];
        bx.extend(std::iter::repeat_n(f64::NEG_INFINITY, dim));
        for &i in &self.idx[lo..hi] {
            for (k, &x) in points.point(i as usize).iter().enumerate() {
                bx[k] = bx[k].min(x);
                bx[dim + k] = bx[dim + k].max(x);
            }
        }
        let axis = (0..dim)
            .max_by(|&a, &b| (bx[dim + a] - bx[a]).total_cmp(&(bx[dim + b] - bx[b])))
            .unwrap_or(0);
        let wide = bx[dim + axis] > bx[axis];
        self.boxes.extend_from_slice(&bx);
        if hi - lo > 8 && wide && !(hi - lo >= 4096 && cancel.is_set()) {
            // The median rounded to a multiple of LANES, so leaves fill their blocks.
            let mid = lo + (hi - lo).div_ceil(LANES) / 2 * LANES;
            let mid = if mid <= lo || mid >= hi {
                (lo + hi) / 2
            } else {
                mid
            };
            self.idx[lo..hi].select_nth_unstable_by(mid - lo, |&a, &b| {
                points.point(a as usize)[axis].total_cmp(&points.point(b as usize)[axis])
            });
            let l = self.build(points, lo, mid, cancel);
            let r = self.build(points, mid, hi, cancel);
            self.nodes[me].left = l;
            self.nodes[me].right = r;
        }
        me as u32
    }

    /// Squared distance from the point at tree position `q` to its nearest
    /// other point.
    fn nearest(&self, q: usize, toroidal: bool) -> f64 {
        fn run<const D: usize, const T: bool>(t: &KdTree, q: usize) -> f64 {
            t.nearest_in::<D, T>(q)
        }
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2")]
        unsafe fn run_avx2<const D: usize, const T: bool>(t: &KdTree, q: usize) -> f64 {
            t.nearest_in::<D, T>(q)
        }
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx512f")]
        unsafe fn run_avx512<const D: usize, const T: bool>(t: &KdTree, q: usize) -> f64 {
            t.nearest_in::<D, T>(q)
        }
        dispatch!(self.dim, toroidal, run, run_avx2, run_avx512, (self, q))
    }

    #[inline(always)]
    fn nearest_in<const D: usize, const T: bool>(&self, me: usize) -> f64 {
        let p: &[f64; D] = self.pts[me * D..(me + 1) * D].try_into().unwrap();
        let mut best = f64::INFINITY;
        let mut stack: Vec<(u32, f64)> = Vec::with_capacity(64);
        stack.push((0, 0.0));
        while let Some((c, bound)) = stack.pop() {
            // Pruned only when strictly farther (a margin for the rounding of the bound).
            if bound > best * (1.0 + 1e-9) {
                continue;
            }
            let node = &self.nodes[c as usize];
            if node.left == 0 {
                let (lo, hi) = (node.lo as usize, node.hi as usize);
                for (b, q0) in (lo..hi).step_by(LANES).enumerate() {
                    let d2 = self.block_d2::<D, T>(node.blk as usize + b, p);
                    for (m, &v) in d2.iter().enumerate().take(hi - q0) {
                        if q0 + m != me && v < best {
                            best = v;
                        }
                    }
                }
                continue;
            }
            let (l, r) = (node.left as usize, node.right as usize);
            let (bl, br) = (self.box_d2::<D, T>(l, p), self.box_d2::<D, T>(r, p));
            // Push the farther first so the nearer is searched first.
            if bl <= br {
                stack.push((r as u32, br));
                stack.push((l as u32, bl));
            } else {
                stack.push((l as u32, bl));
                stack.push((r as u32, br));
            }
        }
        best
    }
}

/// The largest dimension searched on a grid (the ring of 3^d cells).
const NN_GRID_MAX_DIM: usize = 8;

/// Ring-by-ring search of the grid around point `i`.
fn nn_grid(points: PointsView<'_>, grid: &CellGrid, i: usize, toroidal: bool) -> f64 {
    let dim = points.dim;
    let p = points.point(i);
    let g = grid.g as i64;
    let h = 1.0 / grid.g as f64;
    let home: Vec<i64> = p
        .iter()
        .map(|&x| ((x * grid.g as f64) as i64).min(g - 1))
        .collect();
    let mut best = f64::INFINITY;
    let max_ring = if toroidal { g / 2 + 1 } else { g };
    for r in 0..=max_ring {
        // Points outside rings 0..r are at least r·h away.
        if best.sqrt() <= (r as f64 - 1.0).max(0.0) * h && r > 0 {
            break;
        }
        let mut off = vec![-r; dim];
        loop {
            if off.iter().any(|&o| o.abs() == r) {
                let mut at = [0i64; NN_GRID_MAX_DIM];
                for ((a, &h), &o) in at.iter_mut().zip(&home).zip(&off) {
                    *a = h + o;
                }
                if let Some(cell) = grid.cell(&at[..dim], toroidal) {
                    for &j in cell {
                        if j as usize != i {
                            best = best.min(dist2(p, points.point(j as usize), toroidal));
                        }
                    }
                }
            }
            // Next offset in [-r, r]^dim.
            let mut k = 0;
            loop {
                if k == dim {
                    break;
                }
                off[k] += 1;
                if off[k] <= r {
                    break;
                }
                off[k] = -r;
                k += 1;
            }
            if k == dim {
                break;
            }
        }
        // On the torus a ring past g/2 revisits cells; the search is complete.
        if toroidal && 2 * r + 1 >= g {
            break;
        }
    }
    best.sqrt()
}

/// Densest known packing density η_d in dimensions 1–8 (Conway, Sloane 1999, Table 1.2).
pub(crate) const PACKING_DENSITY: [f64; 8] = [
    1.0,
    0.906_899_682_117_108_9, // π/(2√3)
    0.740_480_489_693_061,   // π/(3√2)
    0.616_850_275_068_084_9, // π²/16
    0.465_257_613_309_258_6, // π²/(15√2)
    0.372_947_545_582_064_9, // π³/(48√3)
    0.295_297_873_145_712_3, // π³/105
    0.253_669_507_901_048,   // π⁴/384
];

/// The largest radius `r_max` of `n` equal non-overlapping balls at the
/// densest known packing in the unit volume (Lagae, Dutré 2008 in 2D:
/// `r_max = sqrt(1 / (2√3 n))`); the relative radius of a point set is
/// `ρ = (min distance / 2) / r_max`.
///
/// # Errors
/// `dim` outside 1..=8 or `n` = 0.
pub fn packing_radius(n: usize, dim: usize) -> Result<f64, Error> {
    if !(1..=8).contains(&dim) || n == 0 {
        return Err(Error::param(
            "dim",
            format!("packing radius is tabulated for dim 1..=8 and n >= 1, got dim {dim}, n {n}"),
        ));
    }
    let unit_ball =
        std::f64::consts::PI.powf(dim as f64 / 2.0) / libm::tgamma(dim as f64 / 2.0 + 1.0);
    Ok((PACKING_DENSITY[dim - 1] / (n as f64 * unit_ball)).powf(1.0 / dim as f64))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::points::Domain;

    /// [`KdTree::pair_d2_from`] (AVX-512 where the CPU has it) gives each
    /// block the pairs, squared distances, edge products and order of
    /// [`KdTree::for_each_pair_from`], appended after what the buffers
    /// already hold (tight capacity): on uniform points, and on two points
    /// of 40 copies each (leaves of 5 blocks).
    #[test]
    fn pair_d2_from_matches_for_each_pair_from() {
        for dim in 4..=KD_MAX_DIM {
            let u = |i: usize| (mix64((i + 977 * dim) as u64) >> 11) as f64 / (1u64 << 53) as f64;
            let uniform: Vec<f64> = (0..700 * dim).map(u).collect();
            let twins: Vec<f64> = (0..80 * dim).map(|i| u(i % (2 * dim))).collect();
            for (data, several) in [(uniform, false), (twins, true)] {
                for toroidal in [true, false] {
                    check(&data, dim, toroidal, several, 0.04 * dim as f64);
                }
            }
        }
    }

    /// As [`pair_d2_from_matches_for_each_pair_from`] on a deep tree (2^14
    /// points in 6-D, reach 0.3), where the walks prune most of the tree.
    #[test]
    fn pair_d2_from_matches_on_a_deep_tree() {
        let (n, dim) = (1 << 14, 6);
        let data: Vec<f64> = (0..n * dim)
            .map(|i| (mix64(i as u64 ^ 0x5eed) >> 11) as f64 / (1u64 << 53) as f64)
            .collect();
        for toroidal in [true, false] {
            check(&data, dim, toroidal, false, 0.09);
        }
    }

    /// The torus wrap of the AVX-512 walk, `Δ − round(Δ)` by `vreducepd`,
    /// squares to [`delta`]'s square bit for bit: at the ties ±1/2, next to
    /// them, at 0 and ±(1 − ε), and on many random differences.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn vreduce_wrap_squares_as_delta() {
        if !(std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512dq"))
        {
            return;
        }
        #[target_feature(enable = "avx512f,avx512dq")]
        fn wrap(d: [f64; 8]) -> [f64; 8] {
            use std::arch::x86_64::*;
            let mut out = [0.0; 8];
            // SAFETY: 8 values read and written.
            unsafe {
                let v = _mm512_reduce_pd::<0x08>(_mm512_loadu_pd(d.as_ptr()));
                _mm512_storeu_pd(out.as_mut_ptr(), v);
            }
            out
        }
        let u = |i: u64| (mix64(i) >> 11) as f64 / (1u64 << 53) as f64;
        let half = 0.5f64;
        let mut cases = vec![
            half,
            -half,
            half.next_up(),
            half.next_down(),
            -half.next_up(),
            0.0,
            -0.0,
            1.0f64.next_down(),
            -1.0f64.next_down(),
        ];
        cases.extend((0..80_000).map(|i| u(2 * i) - u(2 * i + 1)));
        for c in cases.chunks(8) {
            let mut d = [0.0; 8];
            d[..c.len()].copy_from_slice(c);
            // SAFETY: AVX-512 F and DQ were detected above.
            let w = unsafe { wrap(d) };
            for (&x, &y) in d.iter().zip(&w) {
                let want = delta(x, 0.0, true).powi(2);
                assert_eq!((y * y).to_bits(), want.to_bits(), "{x}");
            }
        }
    }

    fn check(data: &[f64], dim: usize, toroidal: bool, several: bool, reach2: f64) {
        let points = PointsView {
            data,
            dim,
            domain: Domain::UnitCube,
        };
        let tree = KdTree::new_with(points, Cancel::NEVER).unwrap();
        // Built without the f32 copies: the portable walk, same pairs.
        let plain = KdTree::new(points);
        assert!(plain.boxes32.is_empty() && !tree.boxes32.is_empty());
        let blocks = tree.blocks();
        let leaves = tree.nodes.iter().filter(|c| c.left == 0).count();
        assert_eq!(blocks.len() > leaves, several);
        let want_w = !toroidal;
        let mut total = 0;
        for two in blocks.chunks(2) {
            let mut got: [PairBuf; 2] = Default::default();
            for o in &mut got {
                o.d2 = vec![-1.0];
                o.w = if want_w { vec![-2.0] } else { Vec::new() };
                o.d2.shrink_to_fit();
                o.w.shrink_to_fit();
            }
            tree.pair_d2_from(two, reach2, toroidal, want_w, &mut got);
            let mut via_plain: [PairBuf; 2] = Default::default();
            plain.pair_d2_from(two, reach2, toroidal, want_w, &mut via_plain);
            for (o, p) in got.iter().zip(&via_plain).take(two.len()) {
                assert_eq!(o.d2[1..], p.d2[..], "dim {dim} toroidal {toroidal}");
            }
            for (blk, o) in two.iter().zip(&got) {
                let mut d2 = vec![-1.0];
                let mut w = if want_w { vec![-2.0] } else { Vec::new() };
                tree.for_each_pair_from(*blk, reach2, toroidal, &mut |qa, qb, v| {
                    d2.push(v);
                    if want_w {
                        let mut e = 1.0;
                        for (&a, &b) in tree.coords(qa).iter().zip(tree.coords(qb)) {
                            e *= 1.0 - delta(a, b, false);
                        }
                        w.push(e);
                    }
                });
                total += d2.len() - 1;
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&o.d2), bits(&d2), "dim {dim} toroidal {toroidal}");
                assert_eq!(bits(&o.w), bits(&w), "dim {dim} toroidal {toroidal}");
            }
        }
        assert!(total > 1000, "dim {dim}: {total} pairs");
    }
}
