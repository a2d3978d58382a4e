//! Capacity-constrained Voronoi tessellation (CCVT) on the 2D torus.
//!
//! Balzer, Schlömer, Deussen 2009, "Capacity-Constrained Point
//! Distributions: A Variant of Lloyd's Method", ACM TOG 28(3):86. The
//! density is represented by `n · capacity` uniform samples, and every
//! site owns exactly `capacity` of them, so every cell has the same area.
//! Each iteration visits the pairs of neighbouring sites (each site and its
//! `neighbors` nearest) and exchanges samples between the two: with
//! `a_x = |x − s_i|² − |x − s_j|²` for the samples of i and `b_y` likewise
//! for those of j, both sorted decreasingly, the k-th pair is swapped while
//! `a_k + b_k > 0` (each swap lowers the energy by that amount, and the
//! greedy order is optimal for the pair). Then every site moves to the
//! centroid of its samples. The energy `Σ |x − s(x)|² / (n · capacity)`
//! never rises; the run stops (converged) after an iteration without a
//! swap — the paper's stopping rule — or after `iterations`.
//!
//! Ours: the initial assignment sends each sample, in random order, to the
//! nearest site with room left (the paper starts from any assignment, and
//! a random one takes many more exchanges; a space-filling-curve one leaves
//! axis-aligned rows that the exchanges never undo), and the
//! neighbour pairs are recomputed each iteration from a cell grid instead
//! of the paper's all-pairs or Delaunay variants. Swaps run sequentially in
//! a fixed pair order, so results do not depend on the thread count.

use crate::cancel::Cancel;
use crate::error::Error;
use crate::points::{Domain, PointSet};
use crate::pointset::pairs::{min_image, wrap};
use crate::pointset::RelaxationReport;
use crate::sampler::Sampler;
use crate::seed::{next_f64, Seed, Stream};
use rayon::prelude::*;

/// The CCVT sampler.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ccvt {
    iterations: u32,
    capacity: usize,
    neighbors: usize,
    seed: Seed,
}

/// The initial assignment: samples, in their (random) order, each go to
/// the nearest site with room left, searched in growing rings of a cell
/// grid (nearest among the first ring with room and the next one).
/// Returns `owned` with the c samples of site i at `i * c .. (i + 1) * c`.
fn greedy_assignment(sites: &[[f64; 2]], samples: &[[f64; 2]], c: usize) -> Vec<u32> {
    let n = sites.len();
    let g = (((n as f64) / 2.0).sqrt().floor() as usize).max(1);
    let cell_of = |p: [f64; 2]| {
        (
            ((p[0] * g as f64) as usize).min(g - 1),
            ((p[1] * g as f64) as usize).min(g - 1),
        )
    };
    // Sites with room, per cell (removed when full).
    let mut cells: Vec<Vec<u32>> = vec![Vec::new(); g * g];
    for (i, &s) in sites.iter().enumerate() {
        let (cx, cy) = cell_of(s);
        cells[cy * g + cx].push(i as u32);
    }
    let mut count = vec![0usize; n];
    let mut owned = vec![0u32; n * c];
    let gi = g as i64;
    for (x, &p) in samples.iter().enumerate() {
        let (cx, cy) = cell_of(p);
        let mut best: Option<(f64, u32)> = None;
        let mut found_at: Option<i64> = None;
        let mut ring = 0i64;
        while ring <= gi {
            if let Some(f) = found_at {
                if ring > f + 1 {
                    break;
                }
            }
            for oy in -ring..=ring {
                for ox in -ring..=ring {
                    if ox.abs() != ring && oy.abs() != ring {
                        continue; // inside the ring: already visited
                    }
                    let (ux, uy) = (
                        (cx as i64 + ox).rem_euclid(gi) as usize,
                        (cy as i64 + oy).rem_euclid(gi) as usize,
                    );
                    for &i in &cells[uy * g + ux] {
                        let d = d2(p, sites[i as usize]);
                        if best.is_none_or(|b| (d, i) < b) {
                            best = Some((d, i));
                        }
                    }
                }
            }
            if best.is_some() && found_at.is_none() {
                found_at = Some(ring);
            }
            ring += 1;
        }
        // Room for all n·c samples exists, so a site is always found.
        debug_assert!(best.is_some());
        let Some((_, i)) = best else {
            continue;
        };
        let i = i as usize;
        owned[i * c + count[i]] = x as u32;
        count[i] += 1;
        if count[i] == c {
            let (sx, sy) = cell_of(sites[i]);
            cells[sy * g + sx].retain(|&j| j as usize != i);
        }
    }
    owned
}

#[inline]
fn d2(a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (min_image(a[0] - b[0]), min_image(a[1] - b[1]));
    dx * dx + dy * dy
}

impl Ccvt {
    /// At most `iterations` iterations with `capacity` samples per site
    /// (the paper uses 1024; 128 costs an eighth per step with a similar
    /// spectrum) and `neighbors` partner sites per site (8).
    ///
    /// # Errors
    /// capacity outside 4..=4096, neighbors outside 1..=32.
    pub fn new(
        iterations: u32,
        capacity: usize,
        neighbors: usize,
        seed: Seed,
    ) -> Result<Self, Error> {
        if !(4..=4096).contains(&capacity) {
            return Err(Error::param(
                "capacity",
                format!("{capacity} samples per site is outside 4..=4096"),
            ));
        }
        if !(1..=32).contains(&neighbors) {
            return Err(Error::param(
                "neighbors",
                format!("{neighbors} is outside 1..=32"),
            ));
        }
        Ok(Ccvt {
            iterations,
            capacity,
            neighbors,
            seed,
        })
    }

    /// Runs the iterations; `observer(iteration, energy)` after each (false
    /// stops), `cancel` polled every iteration. The report's `max_shift` is
    /// the largest site move of the last iteration in mean spacings.
    ///
    /// # Errors
    /// n outside 2..2^20, more than 2^28 samples, or [`Error::Cancelled`].
    pub fn run(
        &self,
        n: usize,
        observer: &mut dyn FnMut(u32, f64) -> bool,
        cancel: Cancel<'_>,
    ) -> Result<(PointSet, RelaxationReport), Error> {
        if !(2..1 << 20).contains(&n) {
            return Err(Error::param(
                "n",
                format!("ccvt needs 2 <= n < 1048576, got {n}"),
            ));
        }
        let c = self.capacity;
        let m = n * c;
        if m > 1 << 28 {
            return Err(Error::param(
                "capacity",
                format!("{n} sites × {c} samples exceed 2^28 samples; lower capacity"),
            ));
        }
        let spacing = 1.0 / (n as f64).sqrt();
        let mut rng = self.seed.rng(Stream::Block, 0);
        let mut sites: Vec<[f64; 2]> = (0..n)
            .map(|_| [next_f64(&mut rng), next_f64(&mut rng)])
            .collect();
        let mut rng = self.seed.rng(Stream::Block, 1);
        let samples: Vec<[f64; 2]> = (0..m)
            .map(|_| [next_f64(&mut rng), next_f64(&mut rng)])
            .collect();
        // owned[i * c .. (i + 1) * c]: the samples of site i.
        let mut owned = greedy_assignment(&sites, &samples, c);
        let energy_of = |sites: &[[f64; 2]], owned: &[u32]| -> f64 {
            owned
                .par_chunks(c)
                .enumerate()
                .map(|(i, own)| {
                    own.iter()
                        .map(|&x| d2(samples[x as usize], sites[i]))
                        .sum::<f64>()
                })
                .collect::<Vec<f64>>()
                .iter()
                .sum::<f64>()
                / m as f64
        };
        let recenter = |sites: &mut [[f64; 2]], owned: &[u32]| -> f64 {
            let moved: Vec<([f64; 2], f64)> = owned
                .par_chunks(c)
                .enumerate()
                .map(|(i, own)| {
                    let s = sites[i];
                    let (mut sx, mut sy) = (0.0, 0.0);
                    for &x in own {
                        let q = samples[x as usize];
                        sx += min_image(q[0] - s[0]);
                        sy += min_image(q[1] - s[1]);
                    }
                    let (dx, dy) = (sx / c as f64, sy / c as f64);
                    (
                        [wrap(s[0] + dx), wrap(s[1] + dy)],
                        (dx * dx + dy * dy).sqrt(),
                    )
                })
                .collect();
            let mut shift: f64 = 0.0;
            for (s, (p, d)) in sites.iter_mut().zip(moved) {
                *s = p;
                shift = shift.max(d);
            }
            shift / spacing
        };
        let mut shift = recenter(&mut sites, &owned);
        let mut report = RelaxationReport {
            iterations: 0,
            energy: energy_of(&sites, &owned),
            max_shift: shift,
            converged: false,
        };
        let k = self.neighbors.min(n - 1);
        let mut a: Vec<(f64, u32)> = Vec::with_capacity(c);
        let mut b: Vec<(f64, u32)> = Vec::with_capacity(c);
        for it in 0..self.iterations {
            cancel.check()?;
            let pairs = neighbor_pairs(&sites, k);
            let mut swaps = 0usize;
            for &(i, j) in &pairs {
                let (i, j) = (i as usize, j as usize);
                let (si, sj) = (sites[i], sites[j]);
                a.clear();
                b.clear();
                a.extend(owned[i * c..(i + 1) * c].iter().enumerate().map(|(t, &x)| {
                    let q = samples[x as usize];
                    (d2(q, si) - d2(q, sj), t as u32)
                }));
                b.extend(owned[j * c..(j + 1) * c].iter().enumerate().map(|(t, &y)| {
                    let q = samples[y as usize];
                    (d2(q, sj) - d2(q, si), t as u32)
                }));
                // Cheap exit: no positive pair sum is possible.
                let amax = a.iter().map(|e| e.0).fold(f64::NEG_INFINITY, f64::max);
                let bmax = b.iter().map(|e| e.0).fold(f64::NEG_INFINITY, f64::max);
                if amax + bmax <= 0.0 {
                    continue;
                }
                a.sort_unstable_by(|x, y| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1)));
                b.sort_unstable_by(|x, y| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1)));
                for (ea, eb) in a.iter().zip(b.iter()) {
                    if ea.0 + eb.0 <= 0.0 {
                        break;
                    }
                    owned.swap(i * c + ea.1 as usize, j * c + eb.1 as usize);
                    swaps += 1;
                }
            }
            shift = recenter(&mut sites, &owned);
            let energy = energy_of(&sites, &owned);
            report = RelaxationReport {
                iterations: it + 1,
                energy,
                max_shift: shift,
                converged: swaps == 0,
            };
            if !observer(it + 1, energy) || swaps == 0 {
                break;
            }
        }
        Ok((PointSet::from_pairs(&sites), report))
    }
}

/// The unordered pairs (i < j) of each site and its k nearest sites on the
/// torus, sorted.
fn neighbor_pairs(sites: &[[f64; 2]], k: usize) -> Vec<(u32, u32)> {
    let n = sites.len();
    // A radius holding about 2k sites on average, grown until every site has k.
    let mut radius = ((2.0 * k as f64) / (std::f64::consts::PI * n as f64)).sqrt();
    loop {
        let r = radius.min(0.5);
        let grid = super::pairs::TorusPairs::new(sites, r);
        let lists: Vec<Option<Vec<(u32, u32)>>> = (0..n)
            .into_par_iter()
            .map(|i| {
                let mut near: Vec<(f64, u32)> = Vec::new();
                grid.visit(i, |j, _, _, r2| near.push((r2, j as u32)));
                if near.len() < k && r < 0.5 {
                    return None;
                }
                near.sort_unstable_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
                Some(
                    near.iter()
                        .take(k)
                        .map(|&(_, j)| {
                            let (a, b) = (i as u32, j);
                            (a.min(b), a.max(b))
                        })
                        .collect(),
                )
            })
            .collect();
        if lists.iter().all(Option::is_some) {
            let mut pairs: Vec<(u32, u32)> = lists.into_iter().flatten().flatten().collect();
            pairs.sort_unstable();
            pairs.dedup();
            return pairs;
        }
        radius *= 1.5;
    }
}

impl Sampler for Ccvt {
    fn dim(&self) -> usize {
        2
    }
    fn name(&self) -> &'static str {
        "ccvt"
    }
    fn sample(&self, n: usize) -> Result<PointSet, Error> {
        if n == 0 {
            return Ok(PointSet::empty(2));
        }
        if n == 1 {
            let mut rng = self.seed.rng(Stream::Block, 0);
            return Ok(PointSet {
                data: vec![next_f64(&mut rng), next_f64(&mut rng)],
                dim: 2,
                domain: Domain::UnitCube,
            });
        }
        Ok(self.run(n, &mut |_, _| true, Cancel::NEVER)?.0)
    }
}
