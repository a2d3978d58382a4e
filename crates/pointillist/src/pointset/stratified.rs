use super::grid::cell;
use crate::error::Error;
use crate::points::{Domain, PointSet};
use crate::sampler::{check_dim, Sampler, CHUNK, ONE_MINUS_EPSILON};
use crate::seed::{next_f64, Seed, Stream};
use rayon::prelude::*;

/// Stratified (jittered) sampling: one uniform point in each cell of a
/// k^dim grid, n = k^dim, cells in row-major order.
///
/// # Errors
/// [`Error::Parameter`] when n is not a perfect dim-th power.
///
/// # References
/// 1. R. L. Cook (1986). Stochastic sampling in computer graphics. ACM TOG
///    5(1):51–72. doi:10.1145/7529.8927
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Stratified {
    dim: usize,
    seed: Seed,
}

impl Stratified {
    /// Jittered sampling in `dim` dimensions.
    ///
    /// # Errors
    /// [`Error::Dim`] for `dim` outside 1..=64.
    pub fn new(dim: usize, seed: Seed) -> Result<Self, Error> {
        check_dim("stratified", dim, 64)?;
        Ok(Self { dim, seed })
    }
}

impl Sampler for Stratified {
    fn dim(&self) -> usize {
        self.dim
    }
    fn name(&self) -> &'static str {
        "stratified"
    }
    fn sample(&self, n: usize) -> Result<PointSet, Error> {
        let dim = self.dim;
        let k =
            super::exact_root(n, dim).ok_or_else(|| super::not_a_power("stratified", n, dim))?;
        let mut data = super::alloc(n, dim)?;
        data.par_chunks_mut(dim * CHUNK)
            .enumerate()
            .for_each(|(b, chunk)| {
                let mut rng = self.seed.rng(Stream::Block, b as u64);
                let mut c = vec![0usize; dim];
                for (r, row) in chunk.chunks_exact_mut(dim).enumerate() {
                    cell(b * CHUNK + r, k, &mut c);
                    for (x, &ci) in row.iter_mut().zip(&c) {
                        *x = ((ci as f64 + next_f64(&mut rng)) / k as f64).min(ONE_MINUS_EPSILON);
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
