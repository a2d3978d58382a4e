//! Sample-based Lloyd relaxation in any dimension (probabilistic CVT).
//!
//! Each iteration draws `probes_per_point · n` uniform probes in the unit
//! cube, assigns every probe to its nearest point, and moves each point to
//! the mean of its probes (MacQueen 1967; Ju, Du, Gunzburger 2002,
//! "Probabilistic methods for centroidal Voronoi tessellations", Parallel
//! Computing 28, Algorithm 1 with α = (0, 1)). It needs no Voronoi
//! geometry, so it works in any dimension; the Monte-Carlo centroids make
//! the energy decrease up to probe noise. Probes of iteration t come from
//! the seed's stream t, and the nearest-point search is exhaustive, so the
//! result does not depend on the thread count. Cost O(iterations · probes ·
//! n · d).

use crate::cancel::Cancel;
use crate::error::Error;
use crate::points::{Domain, PointSet};
use crate::pointset::RelaxationReport;
use crate::sampler::{Sampler, ONE_MINUS_EPSILON};
use crate::seed::{next_f64, Seed, Stream};
use rayon::prelude::*;

/// Sample-based Lloyd relaxation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleLloyd {
    dim: usize,
    iterations: u32,
    probes_per_point: u32,
    seed: Seed,
}

impl SampleLloyd {
    /// `probes_per_point` ≥ 1 (the energy estimate's noise falls as its root).
    ///
    /// # Errors
    /// dim outside 1..=64 or probes_per_point of 0.
    pub fn new(
        dim: usize,
        iterations: u32,
        probes_per_point: u32,
        seed: Seed,
    ) -> Result<Self, Error> {
        if !(1..=64).contains(&dim) {
            return Err(Error::Dim {
                sampler: "sample_lloyd",
                dim,
                max: 64,
            });
        }
        if probes_per_point == 0 {
            return Err(Error::param(
                "probes_per_point",
                "need at least 1 probe per point",
            ));
        }
        Ok(SampleLloyd {
            dim,
            iterations,
            probes_per_point,
            seed,
        })
    }

    /// Runs the relaxation; `observer(iteration, energy)` gets the probe
    /// estimate of the CVT energy before each move (false stops).
    ///
    /// # Errors
    /// n of 0 or past 2^20, or [`Error::Cancelled`].
    pub fn run(
        &self,
        n: usize,
        observer: &mut dyn FnMut(u32, f64) -> bool,
        cancel: Cancel<'_>,
    ) -> Result<(PointSet, RelaxationReport), Error> {
        if !(1..=1 << 20).contains(&n) {
            return Err(Error::param(
                "n",
                format!("sample-based Lloyd needs 1 <= n <= 2^20, got {n}"),
            ));
        }
        let d = self.dim;
        let mut rng = self.seed.rng(Stream::Block, 0);
        let mut pts: Vec<f64> = (0..n * d).map(|_| next_f64(&mut rng)).collect();
        let m = n * self.probes_per_point as usize;
        let mut report = RelaxationReport {
            iterations: 0,
            energy: f64::NAN,
            max_shift: f64::NAN,
            converged: true,
        };
        for it in 0..self.iterations {
            cancel.check()?;
            // Probes in fixed chunks, each from its own stream (thread-count independent).
            const CH: usize = 4096;
            let chunks = m.div_ceil(CH);
            let chunk = |c: usize| {
                let mut prng = self.seed.rng(Stream::Shift, ((it as u64) << 32) | c as u64);
                let mut sums = vec![0.0; n * d];
                let mut counts = vec![0u32; n];
                let mut energy = 0.0;
                let mut probe = vec![0.0; d];
                for _ in 0..CH.min(m - c * CH) {
                    probe.iter_mut().for_each(|v| *v = next_f64(&mut prng));
                    let (mut best, mut bd) = (0usize, f64::INFINITY);
                    for (j, q) in pts.chunks_exact(d).enumerate() {
                        let mut s = 0.0;
                        for k in 0..d {
                            let e = probe[k] - q[k];
                            s += e * e;
                        }
                        if s < bd {
                            bd = s;
                            best = j;
                        }
                    }
                    counts[best] += 1;
                    energy += bd;
                    for k in 0..d {
                        sums[best * d + k] += probe[k];
                    }
                }
                (sums, counts, energy)
            };
            // Chunks in parallel, batch by batch; partial sums added in chunk
            // order, so the rounding does not depend on the thread count.
            let (mut sums, mut counts, mut energy) = (vec![0.0; n * d], vec![0u32; n], 0.0);
            let batch = 2 * rayon::current_num_threads().max(1);
            let mut c0 = 0;
            while c0 < chunks {
                let parts: Vec<_> = (c0..(c0 + batch).min(chunks))
                    .into_par_iter()
                    .map(chunk)
                    .collect();
                for (s_, k_, e_) in parts {
                    sums.iter_mut().zip(&s_).for_each(|(x, y)| *x += y);
                    counts.iter_mut().zip(&k_).for_each(|(x, y)| *x += y);
                    energy += e_;
                }
                c0 += batch;
            }
            let energy = energy / m as f64;
            let mut shift: f64 = 0.0;
            for j in 0..n {
                if counts[j] == 0 {
                    continue;
                }
                let mut s = 0.0;
                for k in 0..d {
                    let c = (sums[j * d + k] / counts[j] as f64).min(ONE_MINUS_EPSILON);
                    s += (c - pts[j * d + k]).powi(2);
                    pts[j * d + k] = c;
                }
                shift = shift.max(s.sqrt());
            }
            report = RelaxationReport {
                iterations: it + 1,
                energy,
                max_shift: shift * (n as f64).powf(1.0 / d as f64),
                converged: true,
            };
            if !observer(it + 1, energy) {
                break;
            }
        }
        Ok((
            PointSet {
                data: pts,
                dim: d,
                domain: Domain::UnitCube,
            },
            report,
        ))
    }
}

impl Sampler for SampleLloyd {
    fn dim(&self) -> usize {
        self.dim
    }
    fn name(&self) -> &'static str {
        "sample_lloyd"
    }
    fn sample(&self, n: usize) -> Result<PointSet, Error> {
        if n == 0 {
            return Ok(PointSet::empty(self.dim));
        }
        Ok(self.run(n, &mut |_, _| true, Cancel::NEVER)?.0)
    }
}
