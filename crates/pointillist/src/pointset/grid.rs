use crate::error::Error;
use crate::points::{Domain, PointSet};
use crate::sampler::{check_dim, Sampler};

/// The regular grid: cell centres (c + ½)/k of a k^dim grid, n = k^dim.
///
/// # Errors
/// [`Error::Parameter`] when n is not a perfect dim-th power.
///
/// # References
/// 1. H. Niederreiter (1992). Random Number Generation and Quasi-Monte Carlo
///    Methods. SIAM, §2.1 (product rules). doi:10.1137/1.9781611970081
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Grid {
    dim: usize,
}

impl Grid {
    /// A grid in `dim` dimensions.
    ///
    /// # Errors
    /// [`Error::Dim`] for `dim` outside 1..=64.
    pub fn new(dim: usize) -> Result<Self, Error> {
        check_dim("grid", dim, 64)?;
        Ok(Self { dim })
    }
}

/// Writes the grid cell of flat index `i` (row-major, last axis fastest).
pub(crate) fn cell(mut i: usize, k: usize, cell: &mut [usize]) {
    for c in cell.iter_mut().rev() {
        *c = i % k;
        i /= k;
    }
}

impl Sampler for Grid {
    fn dim(&self) -> usize {
        self.dim
    }
    fn name(&self) -> &'static str {
        "grid"
    }
    fn sample(&self, n: usize) -> Result<PointSet, Error> {
        let k = super::exact_root(n, self.dim)
            .ok_or_else(|| super::not_a_power("grid", n, self.dim))?;
        let mut data = super::alloc(n, self.dim)?;
        let mut c = vec![0usize; self.dim];
        for (i, row) in data.chunks_exact_mut(self.dim).enumerate() {
            cell(i, k, &mut c);
            for (x, &ci) in row.iter_mut().zip(&c) {
                *x = (ci as f64 + 0.5) / k as f64;
            }
        }
        Ok(PointSet {
            data,
            dim: self.dim,
            domain: Domain::UnitCube,
        })
    }
}
