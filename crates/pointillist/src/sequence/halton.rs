//! Halton sequences.

use super::digital_net_base_b::{primes, AxisSpec, DigitalNetBaseB};
use crate::error::Error;
use crate::sampler::check_dim;
use crate::scramble::DigitPermuter;

/// Largest dimension: bases are the first 1000 primes (2..=7919).
pub const HALTON_MAX_DIM: usize = 1000;

/// The Halton sequence: coordinate a is the radical inverse of the index in
/// the a-th prime base, counted from index 0 (point 0 is the origin).
///
/// With a scrambler it is the randomised Halton sequence: `PermutationB`
/// gives random digit permutations (as SciPy), `OwenB` nested (Owen)
/// base-b scrambling, `DigitalShiftB` / `LmsB` the linear variants. All keep
/// the stratification of every (b_1^{k_1}, …, b_s^{k_s}) box of an aligned
/// index block of Π b_a^{k_a} points.
///
/// # Limits
/// 1 ≤ dim ≤ 1000, indices below 2^32. Each coordinate carries the largest
/// number D of base-b digits with b^D ≤ 2^53 and is rounded once to `f64`.
///
/// # Errors
/// [`Error::Dim`] for `dim` outside 1..=1000.
///
/// # References
/// 1. J. H. Halton (1960). On the efficiency of certain quasi-random sequences
///    of points in evaluating multi-dimensional integrals. Numer. Math. 2:84–90.
///    doi:10.1007/BF01386213
/// 2. A. B. Owen (2017). A randomized Halton algorithm in R. arXiv:1706.02808.
pub fn halton<P: DigitPermuter>(dim: usize, permuter: P) -> Result<DigitalNetBaseB<P>, Error> {
    check_dim("halton", dim, HALTON_MAX_DIM)?;
    let specs = primes(dim)
        .into_iter()
        .map(|base| AxisSpec { base, matrix: None })
        .collect();
    DigitalNetBaseB::new("halton", specs, &permuter, 1u64 << 32)
}

/// The van der Corput sequence in any prime base: the radical inverse of the index.
///
/// # Limits
/// Indices below 2^32.
///
/// # Errors
/// [`Error::Parameter`] if `base` is not prime.
///
/// # References
/// 1. J. G. van der Corput (1935). Verteilungsfunktionen. Proc. Akad. Wet.
///    Amsterdam 38:813–821.
pub fn van_der_corput<P: DigitPermuter>(
    base: u32,
    permuter: P,
) -> Result<DigitalNetBaseB<P>, Error> {
    DigitalNetBaseB::new(
        "van_der_corput",
        vec![AxisSpec { base, matrix: None }],
        &permuter,
        1u64 << 32,
    )
}
