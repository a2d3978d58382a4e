//! Progressive multi-jittered (0,2) sequences: pmj02, and Christensen et
//! al.'s best-candidate variant (`pmj02_candidates`; the registry's
//! `pmj02bn` is the optimised Owen tree of [`super::pmj02bn`]).
//!
//! Christensen, Kensler, Kilpatrick 2018, "Progressive Multi-Jittered Sample
//! Sequences", Computer Graphics Forum 37(4), §5 (pmj02) and §6 (blue-noise
//! best candidates). Every prefix of 2^k points is a (0, k, 2)-net: each new
//! point goes into the subquadrant left empty by the earlier ones (first the
//! diagonally opposite subquadrant, then the two others), at a position whose
//! x and y strata avoid every occupied elementary interval. The valid strata
//! are found by the tree walk of Pharr 2019 ("Efficient generation of points
//! that satisfy two-dimensional elementary intervals", JCGT 8(1)), whose x
//! and y choices are independent. The subquadrant choice of the second half
//! of each power of four takes the xor-shuffled half of the existing points
//! (the balancing of Helmer, Christensen, Kensler 2021, §4), so that aligned
//! blocks of 2^k points are (0, k, 2)-nets too, not only prefixes.
//!
//! The candidate variant draws `candidates` valid positions per point and
//! keeps the one farthest (on the torus) from the points already placed.
//!
//! The sequence is generated in index order and the n points of `sample(n)`
//! are a prefix of those of any larger n with the same seed.

use crate::cancel::Cancel;
use crate::error::Error;
use crate::points::{Domain, PointSet};
use crate::sampler::{Sampler, ONE_MINUS_EPSILON};
use crate::seed::{next_below, next_f64, Seed, Stream};
use rand_pcg::Pcg64Mcg;

/// pmj02 (`candidates = 1`) or its best-candidate variant (`candidates > 1`,
/// 10 in the paper; named `pmj02_candidates`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Pmj02 {
    seed: Seed,
    candidates: usize,
}

/// Largest n (the strata tables hold 2n booleans per level).
pub const PMJ_MAX_POINTS: usize = 1 << 24;

impl Pmj02 {
    /// pmj02 with `candidates = 1`; the best-candidate variant with more (1..=64).
    ///
    /// # Errors
    /// `candidates` outside 1..=64.
    pub fn new(seed: Seed, candidates: usize) -> Result<Self, Error> {
        if !(1..=64).contains(&candidates) {
            return Err(Error::param(
                "candidates",
                format!("{candidates} is outside 1..=64"),
            ));
        }
        Ok(Pmj02 { seed, candidates })
    }
}

struct State {
    pts: Vec<[f64; 2]>,
    /// strata[l][y * (n >> l) + x]: level l has n >> l columns and 2^l rows.
    strata: Vec<Vec<bool>>,
    n: usize,
    pow4: bool,
    dim: usize,
    /// Point index + 1 of the occupant of each dim × dim cell (0 = empty).
    grid: Vec<u32>,
    rng: Pcg64Mcg,
    candidates: usize,
}

impl State {
    fn levels(&self) -> usize {
        self.strata.len()
    }

    fn mark(&mut self, p: [f64; 2]) {
        let n = self.n;
        for (l, s) in self.strata.iter_mut().enumerate() {
            let (xw, yw) = (n >> l, 1usize << l);
            let (xi, yi) = ((p[0] * xw as f64) as usize, (p[1] * yw as f64) as usize);
            s[yi * xw + xi] = true;
        }
    }

    fn subdivide(&mut self) {
        self.n *= 2;
        self.pow4 = !self.pow4;
        if !self.pow4 {
            self.dim *= 2;
        }
        let levels = self.n.trailing_zeros() as usize + 1;
        self.strata = vec![vec![false; self.n]; levels];
        self.grid = vec![0; self.dim * self.dim];
        for i in 0..self.pts.len() {
            let p = self.pts[i];
            self.mark(p);
            let c = self.cell(p);
            self.grid[c] = i as u32 + 1;
        }
    }

    fn cell(&self, p: [f64; 2]) -> usize {
        let (x, y) = (
            (p[0] * self.dim as f64) as usize,
            (p[1] * self.dim as f64) as usize,
        );
        y * self.dim + x
    }

    fn x_strata(&self, x: usize, y: usize, l: usize, out: &mut Vec<usize>) {
        let xw = self.n >> l;
        if self.strata[l][y * xw + x] {
            return;
        }
        if l == 0 {
            out.push(x);
        } else {
            self.x_strata(2 * x, y / 2, l - 1, out);
            self.x_strata(2 * x + 1, y / 2, l - 1, out);
        }
    }

    fn y_strata(&self, x: usize, y: usize, l: usize, out: &mut Vec<usize>) {
        let xw = self.n >> l;
        if self.strata[l][y * xw + x] {
            return;
        }
        if xw == 1 {
            out.push(y);
        } else {
            self.y_strata(x / 2, 2 * y, l + 1, out);
            self.y_strata(x / 2, 2 * y + 1, l + 1, out);
        }
    }

    /// Squared toroidal distance to the nearest placed point (grid search).
    fn nearest2(&self, p: [f64; 2]) -> f64 {
        let d = self.dim as i64;
        let (cx, cy) = ((p[0] * d as f64) as i64, (p[1] * d as f64) as i64);
        let mut best = f64::INFINITY;
        let reach = 3.min(d / 2);
        for dy in -reach..=reach {
            for dx in -reach..=reach {
                let c = ((cy + dy).rem_euclid(d) * d + (cx + dx).rem_euclid(d)) as usize;
                let o = self.grid[c];
                if o != 0 {
                    let q = self.pts[o as usize - 1];
                    let mut ex = (p[0] - q[0]).abs();
                    let mut ey = (p[1] - q[1]).abs();
                    ex = ex.min(1.0 - ex);
                    ey = ey.min(1.0 - ey);
                    best = best.min(ex * ex + ey * ey);
                }
            }
        }
        if best.is_infinite() {
            for q in &self.pts {
                let ex = (p[0] - q[0]).abs();
                let ey = (p[1] - q[1]).abs();
                best = best.min(ex.min(1.0 - ex).powi(2) + ey.min(1.0 - ey).powi(2));
            }
        }
        best
    }

    /// Places a point in subquadrant cell (x, y) of the dim × dim grid.
    fn place(&mut self, x: usize, y: usize) -> Result<(), Error> {
        let levels = self.levels();
        let (mut xs, mut ys) = (Vec::new(), Vec::new());
        if levels % 2 == 1 {
            self.x_strata(x, y, levels / 2, &mut xs);
            self.y_strata(x, y, levels / 2, &mut ys);
        } else {
            self.x_strata(x, y / 2, levels / 2 - 1, &mut xs);
            self.y_strata(x / 2, y, levels / 2, &mut ys);
        }
        if xs.is_empty() || ys.is_empty() {
            return Err(Error::param(
                "pmj02",
                "internal error: no valid stratum (please report)",
            ));
        }
        let w = 1.0 / self.n as f64;
        let mut best = [0.0; 2];
        let mut best_d = -1.0;
        for _ in 0..self.candidates {
            let sx = xs[next_below(&mut self.rng, xs.len() as u64) as usize];
            let sy = ys[next_below(&mut self.rng, ys.len() as u64) as usize];
            let p = [
                ((sx as f64 + next_f64(&mut self.rng)) * w).min(ONE_MINUS_EPSILON),
                ((sy as f64 + next_f64(&mut self.rng)) * w).min(ONE_MINUS_EPSILON),
            ];
            if self.candidates == 1 {
                best = p;
                break;
            }
            let d = self.nearest2(p);
            if d > best_d {
                best_d = d;
                best = p;
            }
        }
        self.mark(best);
        let c = self.cell(best);
        self.pts.push(best);
        self.grid[c] = self.pts.len() as u32;
        Ok(())
    }
}

impl Sampler for Pmj02 {
    fn dim(&self) -> usize {
        2
    }
    fn name(&self) -> &'static str {
        if self.candidates == 1 {
            "pmj02"
        } else {
            // Not "pmj02bn": that registry name is the optimised Owen tree
            // of `pmj02bn.rs`; this is Christensen et al.'s candidate method.
            "pmj02_candidates"
        }
    }
    fn sample(&self, n: usize) -> Result<PointSet, Error> {
        self.sample_with(n, Cancel::NEVER)
    }
}

/// Points placed between two polls of the [`Cancel`] flag.
const CANCEL_POLL: usize = 4096;

impl Pmj02 {
    /// As [`Sampler::sample`], polling `cancel` every 4096 points, so that a
    /// long run (n up to 2^24) stops promptly on Ctrl-C.
    ///
    /// # Errors
    /// As [`Sampler::sample`], and [`Error::Cancelled`].
    pub fn sample_with(&self, n: usize, cancel: Cancel<'_>) -> Result<PointSet, Error> {
        if n > PMJ_MAX_POINTS {
            return Err(Error::param(
                "n",
                format!("{} supports n <= 2^24, got {n}", self.name()),
            ));
        }
        let mut data = Vec::with_capacity(2 * n);
        if n == 0 {
            return Ok(PointSet::empty(2));
        }
        let mut rng = self.seed.rng(Stream::Block, 0);
        let first = [next_f64(&mut rng), next_f64(&mut rng)];
        let mut st = State {
            pts: vec![first],
            strata: vec![vec![true]],
            n: 1,
            pow4: true,
            dim: 1,
            grid: vec![1],
            rng,
            candidates: self.candidates,
        };
        let mut prev = 1;
        while prev < n {
            // Diagonal subquadrants of the first `prev` points.
            st.subdivide();
            let r = next_below(&mut st.rng, prev as u64) as usize;
            for i in 0..prev.min(n - prev) {
                if i % CANCEL_POLL == 0 {
                    cancel.check()?;
                }
                let p = st.pts[i ^ r];
                let (x, y) = (
                    (p[0] * st.dim as f64) as usize,
                    (p[1] * st.dim as f64) as usize,
                );
                st.place(x ^ 1, y ^ 1)?;
            }
            if 2 * prev >= n {
                break;
            }
            // The two remaining subquadrants, chosen from an xor-shuffled half.
            st.subdivide();
            let r = next_below(&mut st.rng, 2 * prev as u64) as usize;
            let choices: Vec<(usize, usize)> = (0..prev)
                .map(|i| {
                    let p = st.pts[i ^ r];
                    (
                        ((p[0] * st.dim as f64) as usize) ^ 1,
                        (p[1] * st.dim as f64) as usize,
                    )
                })
                .collect();
            for (i, &(x, y)) in choices.iter().take(n - 2 * prev).enumerate() {
                if i % CANCEL_POLL == 0 {
                    cancel.check()?;
                }
                st.place(x, y)?;
            }
            for (i, &(x, y)) in choices.iter().take(n.saturating_sub(3 * prev)).enumerate() {
                if i % CANCEL_POLL == 0 {
                    cancel.check()?;
                }
                st.place(x ^ 1, y ^ 1)?;
            }
            prev *= 4;
        }
        for p in &st.pts[..n] {
            data.extend_from_slice(p);
        }
        Ok(PointSet {
            data,
            dim: 2,
            domain: Domain::UnitCube,
        })
    }
}
