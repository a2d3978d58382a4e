use crate::error::Error;
use crate::points::{Domain, PointSet};
use crate::sampler::{Sampler, Sequence, CHUNK};
use crate::scramble::DigitPermuter;
use crate::sequence::digital_net_base_b::{AxisSpec, DigitalNetBaseB};
use rayon::prelude::*;

/// The Hammersley point set: point i of n is (i/n, φ_{b_1}(i), …, φ_{b_{s−1}}(i)).
///
/// The radical-inverse coordinates take any digit permuter (the first
/// coordinate i/n is kept as is, so a scrambled base-2 Hammersley set of
/// n = 2^m points is still a (0, m, 2)-net).
///
/// # Limits
/// n ≤ 2^32.
///
/// # Errors
/// [`Error::Parameter`] for a non-prime base or n above 2^32.
///
/// # References
/// 1. J. M. Hammersley (1960). Monte Carlo methods for solving multivariable
///    problems. Ann. New York Acad. Sci. 86(3):844–874. doi:10.1111/j.1749-6632.1960.tb42846.x
#[derive(Debug, Clone)]
pub struct Hammersley<P: DigitPermuter> {
    radical: Option<DigitalNetBaseB<P>>,
}

impl<P: DigitPermuter> Hammersley<P> {
    /// Hammersley with radical-inverse `bases` (dim = bases.len() + 1).
    ///
    /// # Errors
    /// [`Error::Parameter`] for a non-prime base.
    pub fn new(bases: &[u32], permuter: P) -> Result<Self, Error> {
        let radical = if bases.is_empty() {
            None
        } else {
            let specs = bases
                .iter()
                .map(|&base| AxisSpec { base, matrix: None })
                .collect();
            Some(DigitalNetBaseB::new(
                "hammersley",
                specs,
                &permuter,
                1u64 << 32,
            )?)
        };
        Ok(Self { radical })
    }
}

impl<P: DigitPermuter> Sampler for Hammersley<P> {
    fn dim(&self) -> usize {
        1 + self.radical.as_ref().map_or(0, |r| r.dim())
    }
    fn name(&self) -> &'static str {
        "hammersley"
    }
    fn sample(&self, n: usize) -> Result<PointSet, Error> {
        if n as u64 > 1u64 << 32 {
            return Err(Error::Capacity {
                sampler: "hammersley",
                start: 0,
                end: n as u64,
                max: 1 << 32,
            });
        }
        let dim = self.dim();
        let mut data = super::alloc(n, dim)?;
        data.par_chunks_mut(dim * CHUNK)
            .enumerate()
            .for_each(|(c, chunk)| {
                for (k, row) in chunk.chunks_exact_mut(dim).enumerate() {
                    let i = c * CHUNK + k;
                    row[0] = i as f64 / n as f64;
                    if let Some(r) = &self.radical {
                        r.point(i as u64, &mut row[1..]);
                    }
                }
            });
        Ok(PointSet {
            data,
            dim,
            domain: Domain::UnitCube,
        })
    }
}
