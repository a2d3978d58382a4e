//! Sobol' sequences with the Joe–Kuo direction numbers.

use super::digital_net_b2::{DigitalNetB2, Order};
use crate::error::Error;
use crate::sampler::check_dim;
use crate::scramble::BinaryScrambler;
use crate::seed::Seed;

static TABLE: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/sobol_joe_kuo.bin"));

/// Largest dimension: 1 + the 21,200 records of Joe–Kuo `new-joe-kuo-6.21201`.
pub const SOBOL_MAX_DIM: usize = 21_201;

fn word(i: usize) -> u32 {
    u32::from_le_bytes([
        TABLE[4 * i],
        TABLE[4 * i + 1],
        TABLE[4 * i + 2],
        TABLE[4 * i + 3],
    ])
}

/// The 32 generator columns of the first `dim` Sobol' coordinates.
///
/// Coordinate 0 is van der Corput (all m_k = 1); coordinate d ≥ 1 uses the
/// primitive polynomial of degree s with coefficient bits `a` and initial
/// numbers m_1..m_s, extended by the recurrence of Bratley & Fox (1988):
/// v_k = v_{k−s} ⊕ (v_{k−s} ≫ s) ⊕ ⨁_{j=1}^{s−1} a_j v_{k−j}, with v_k = m_k · 2^{32−k}.
///
/// # Errors
/// [`Error::Dim`] for `dim` outside 1..=21201.
pub fn sobol_columns(dim: usize) -> Result<Vec<[u32; 32]>, Error> {
    check_dim("sobol", dim, SOBOL_MAX_DIM)?;
    let mut out = Vec::with_capacity(dim);
    let mut first = [0u32; 32];
    for (k, v) in first.iter_mut().enumerate() {
        *v = 1u32 << (31 - k);
    }
    out.push(first);
    let mut pos = 0usize;
    for _ in 1..dim {
        let s = word(pos) as usize;
        let a = word(pos + 1);
        let mut v = [0u32; 32];
        for (k, vk) in v.iter_mut().enumerate().take(s) {
            *vk = word(pos + 2 + k) << (31 - k);
        }
        for k in s..32 {
            let mut x = v[k - s] ^ (v[k - s] >> s);
            for j in 1..s {
                if (a >> (s - 1 - j)) & 1 == 1 {
                    x ^= v[k - j];
                }
            }
            v[k] = x;
        }
        out.push(v);
        pos += 2 + s;
    }
    Ok(out)
}

/// The Sobol' sequence: 32-bit digits, 2^32 points, point 0 at the origin.
///
/// # Limits
/// 1 ≤ dim ≤ 21,201; indices below 2^32; outputs are multiples of 2^-32 in [0,1).
///
/// # Examples
/// ```
/// use pointillist::prelude::*;
/// let s = sobol(2, Unscrambled, Order::Natural, None).unwrap();
/// let p = s.sample(4).unwrap();
/// assert_eq!(p.data, vec![0.0, 0.0, 0.5, 0.5, 0.25, 0.75, 0.75, 0.25]);
/// ```
///
/// # References
/// 1. I. M. Sobol' (1967). On the distribution of points in a cube and the
///    approximate evaluation of integrals. USSR Comput. Math. Math. Phys. 7(4):86–112.
/// 2. S. Joe, F. Y. Kuo (2008). Constructing Sobol sequences with better
///    two-dimensional projections. SIAM J. Sci. Comput. 30(5):2635–2654. doi:10.1137/070709359
/// 3. P. Bratley, B. L. Fox (1988). Algorithm 659: Implementing Sobol's
///    quasirandom sequence generator. ACM TOMS 14(1):88–100. doi:10.1145/42288.214372
///
/// # Errors
/// [`Error::Dim`] for `dim` outside 1..=21201.
pub fn sobol<S: BinaryScrambler>(
    dim: usize,
    scrambler: S,
    order: Order,
    shuffle: Option<Seed>,
) -> Result<DigitalNetB2<S>, Error> {
    DigitalNetB2::from_columns("sobol", sobol_columns(dim)?, 32, &scrambler, order, shuffle)
}
