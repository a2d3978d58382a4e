//! Niederreiter's sequence in base 2 (Bratley–Fox–Niederreiter, Algorithm 738).

use super::digital_net_b2::{DigitalNetB2, Order};
use crate::error::Error;
use crate::sampler::check_dim;
use crate::scramble::BinaryScrambler;
use crate::seed::Seed;

static GFPLYS: &str = include_str!("../../data/niederreiter/gfplys.txt");

/// Largest dimension: the 50 irreducible polynomials over GF(2) of Algorithm 738's table.
pub const NIEDERREITER_MAX_DIM: usize = 50;

/// The irreducible polynomials over GF(2) of `gfplys.txt`, as bit masks
/// (bit k = coefficient of x^k), in table order.
pub fn niederreiter_polynomials() -> Vec<u64> {
    let mut lines = GFPLYS.lines();
    let _base = lines.next();
    let mut polys = Vec::new();
    for line in lines {
        let f: Vec<u64> = line
            .split_whitespace()
            .filter_map(|t| t.parse().ok())
            .collect();
        if f.len() < 2 {
            break;
        }
        let degree = f[0] as usize;
        let mut mask = 0u64;
        for (k, &c) in f[1..].iter().take(degree + 1).enumerate() {
            mask |= (c & 1) << k;
        }
        polys.push(mask);
    }
    polys
}

/// The 32 generator columns of the first `dim` Niederreiter coordinates.
///
/// For coordinate i with irreducible p_i of degree e, output digit j
/// (j = Q·e + u, 0 ≤ u < e) and index digit r, c_{j,r} is the coefficient of
/// x^{−r−1} in the Laurent expansion of x^u / p_i(x)^{Q+1} (Algorithm 738's
/// CALCC2/CALCV2 with its choice of numerators). The sequence is a
/// (t, s)-sequence with t = Σ_i (e_i − 1).
///
/// # Errors
/// [`Error::Dim`] for `dim` outside 1..=50.
pub fn niederreiter_columns(dim: usize) -> Result<Vec<[u32; 32]>, Error> {
    check_dim("niederreiter", dim, NIEDERREITER_MAX_DIM)?;
    let polys = niederreiter_polynomials();
    let mut out = Vec::with_capacity(dim);
    for &p in polys.iter().take(dim) {
        let e = 63 - p.leading_zeros() as usize;
        let mut cols = [0u32; 32];
        let mut b: u128 = 1;
        for j in 0..32usize {
            let u = j % e;
            if u == 0 {
                b = gf2_mul(b, p as u128);
            }
            let v = laurent_inverse(b, 32 + u);
            for (r, col) in cols.iter_mut().enumerate() {
                if v[r + u] {
                    *col |= 1u32 << (31 - j);
                }
            }
        }
        out.push(cols);
    }
    Ok(out)
}

/// Product of two GF(2) polynomials given as bit masks.
fn gf2_mul(a: u128, b: u128) -> u128 {
    let mut out = 0u128;
    let mut bb = b;
    let mut k = 0;
    while bb != 0 {
        if bb & 1 == 1 {
            out ^= a << k;
        }
        bb >>= 1;
        k += 1;
    }
    out
}

/// Coefficients v_r (r = 0..len) of x^{−r−1} in 1 / b(x) over GF(2).
fn laurent_inverse(b: u128, len: usize) -> Vec<bool> {
    let m = 127 - b.leading_zeros() as usize;
    let mut v = vec![false; len.max(m)];
    // 1/b starts at x^{-m} with coefficient 1 (b is monic); b · series = 1
    // gives v_{r+m} = Σ_{k<m} b_k v_{r+k}.
    v[m - 1] = true;
    for r in 0..len.saturating_sub(m) {
        let mut s = false;
        for k in 0..m {
            if (b >> k) & 1 == 1 {
                s ^= v[r + k];
            }
        }
        v[r + m] = s;
    }
    v.truncate(len);
    v
}

/// Niederreiter's base-2 sequence: 32-bit digits, 2^32 points.
///
/// # Limits
/// 1 ≤ dim ≤ 50 (the polynomial table of Algorithm 738).
///
/// # Errors
/// [`Error::Dim`] for `dim` outside 1..=50.
///
/// # References
/// 1. H. Niederreiter (1988). Low-discrepancy and low-dispersion sequences.
///    J. Number Theory 30(1):51–70. doi:10.1016/0022-314X(88)90025-X
/// 2. P. Bratley, B. L. Fox, H. Niederreiter (1992). Implementation and tests
///    of low-discrepancy sequences. ACM TOMACS 2(3):195–213. doi:10.1145/146382.146385
pub fn niederreiter<S: BinaryScrambler>(
    dim: usize,
    scrambler: S,
    order: Order,
    shuffle: Option<Seed>,
) -> Result<DigitalNetB2<S>, Error> {
    DigitalNetB2::from_columns(
        "niederreiter",
        niederreiter_columns(dim)?,
        32,
        &scrambler,
        order,
        shuffle,
    )
}
