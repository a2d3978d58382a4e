use crate::error::Error;
use crate::points::{Domain, PointSet};
use crate::sampler::{check_dim, Sampler, CHUNK};
use crate::seed::{next_f64, Seed, Stream};
use rayon::prelude::*;

/// Largest dimension offered by the whole-set samplers.
pub const MAX_DIM: usize = 1 << 20;

/// Independent uniform points (Monte Carlo).
///
/// Block b of 4096 points draws from `seed.rng(Block, b)`, so the output
/// is the same on any number of threads.
///
/// # Errors
/// [`Error::Dim`] for `dim` 0.
///
/// # References
/// 1. N. Metropolis, S. Ulam (1949). The Monte Carlo method. J. Amer. Statist.
///    Assoc. 44(247):335–341. doi:10.1080/01621459.1949.10483310
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WhiteNoise {
    dim: usize,
    seed: Seed,
}

impl WhiteNoise {
    /// White noise in `dim` dimensions.
    ///
    /// # Errors
    /// [`Error::Dim`] for `dim` outside 1..=2^20.
    pub fn new(dim: usize, seed: Seed) -> Result<Self, Error> {
        check_dim("white_noise", dim, MAX_DIM)?;
        Ok(Self { dim, seed })
    }
}

impl Sampler for WhiteNoise {
    fn dim(&self) -> usize {
        self.dim
    }
    fn name(&self) -> &'static str {
        "white_noise"
    }
    fn sample(&self, n: usize) -> Result<PointSet, Error> {
        let mut data = super::alloc(n, self.dim)?;
        data.par_chunks_mut(self.dim * CHUNK)
            .enumerate()
            .for_each(|(b, chunk)| {
                let mut rng = self.seed.rng(Stream::Block, b as u64);
                for x in chunk.iter_mut() {
                    *x = next_f64(&mut rng);
                }
            });
        Ok(PointSet {
            data,
            dim: self.dim,
            domain: Domain::UnitCube,
        })
    }
}
