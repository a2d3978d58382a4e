//! Faure sequences.

use super::digital_net_base_b::{index_digits, is_prime, output_digits, AxisSpec, DigitalNetBaseB};
use crate::error::Error;
use crate::sampler::check_dim;
use crate::scramble::DigitPermuter;

/// Largest dimension offered for Faure (base up to 1009).
pub const FAURE_MAX_DIM: usize = 1000;

/// The smallest prime ≥ max(dim, 2): the Faure base.
pub fn faure_base(dim: usize) -> u32 {
    let mut b = dim.max(2) as u64;
    while !is_prime(b) {
        b += 1;
    }
    b as u32
}

/// The Faure generator matrix of coordinate `axis` in `base`: the
/// `axis`-th power of the Pascal matrix mod b, C_{r,k} = C(k, r) · axis^{k−r}.
pub fn faure_matrix(axis: u32, base: u32, size: usize) -> Vec<u32> {
    let b = base as u64;
    // binom[k][r] mod b by Pascal's rule.
    let mut binom = vec![vec![0u64; size]; size];
    for k in 0..size {
        binom[k][0] = 1;
        for r in 1..=k {
            binom[k][r] = (binom[k - 1][r - 1] + if r < k { binom[k - 1][r] } else { 0 }) % b;
        }
    }
    let mut m = vec![0u32; size * size];
    for r in 0..size {
        for k in r..size {
            let mut pw = 1u64;
            for _ in 0..(k - r) {
                pw = pw * (axis as u64 % b) % b;
            }
            m[r * size + k] = (binom[k][r] * pw % b) as u32;
        }
    }
    m
}

/// The Faure sequence: a (0, s)-sequence in the prime base b ≥ s; coordinate
/// a uses the a-th power of the Pascal matrix.
///
/// # Limits
/// 1 ≤ dim ≤ 1000, indices below 2^32.
///
/// # Errors
/// [`Error::Dim`] for `dim` outside 1..=1000.
///
/// # References
/// 1. H. Faure (1982). Discrépance de suites associées à un système de
///    numération (en dimension s). Acta Arith. 41(4):337–351. doi:10.4064/aa-41-4-337-351
pub fn faure<P: DigitPermuter>(dim: usize, permuter: P) -> Result<DigitalNetBaseB<P>, Error> {
    check_dim("faure", dim, FAURE_MAX_DIM)?;
    let base = faure_base(dim);
    let size = index_digits(base, output_digits(base));
    let specs = (0..dim as u32)
        .map(|a| AxisSpec {
            base,
            matrix: Some((faure_matrix(a, base, size), size, size)),
        })
        .collect();
    DigitalNetBaseB::new("faure", specs, &permuter, 1u64 << 32)
}

/// A digital net or sequence in a prime base from user generator matrices.
///
/// `matrices` holds `dim` matrices of `rows × cols` digits (row r = output
/// digit r of weight b^{−r−1}, column c = index digit c), row-major.
/// The construction has b^cols distinct points (at most 2^32).
///
/// # Errors
/// [`Error::Parameter`] for a non-prime base, a size mismatch or entries
/// outside 0..base.
///
/// # References
/// 1. H. Niederreiter (1992). Random Number Generation and Quasi-Monte Carlo
///    Methods. SIAM, ch. 4 (digital (t, m, s)-nets). doi:10.1137/1.9781611970081
pub fn digital_net<P: DigitPermuter>(
    base: u32,
    matrices: &[u32],
    dim: usize,
    rows: usize,
    cols: usize,
    permuter: P,
) -> Result<DigitalNetBaseB<P>, Error> {
    if !is_prime(base as u64) {
        return Err(Error::param("base", format!("{base} is not a prime")));
    }
    let expected = dim.checked_mul(rows).and_then(|v| v.checked_mul(cols));
    if dim == 0 || rows == 0 || cols == 0 || expected != Some(matrices.len()) {
        return Err(Error::param(
            "matrices",
            format!(
                "expected {dim} non-empty matrices of {rows} × {cols} entries, got {} entries",
                matrices.len()
            ),
        ));
    }
    let mut max = 1u64;
    for _ in 0..cols {
        max = max.saturating_mul(base as u64).min(1u64 << 32);
    }
    let specs = matrices
        .chunks_exact(rows * cols)
        .map(|m| AxisSpec {
            base,
            matrix: Some((m.to_vec(), rows, cols)),
        })
        .collect();
    DigitalNetBaseB::new("digital_net", specs, &permuter, max)
}
