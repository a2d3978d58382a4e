use super::{BinaryScrambler, DigitPermuter};
use crate::seed::{next_below, Seed, Stream};

/// Random digital shift: XOR of every coordinate's digit word with a random word.
///
/// Keeps every (t, m, s)-net a (t, m, s)-net; each point is uniform on the cube.
///
/// # References
/// 1. P. L'Ecuyer, C. Lemieux (2002). Recent advances in randomized quasi-Monte
///    Carlo methods. In Modeling Uncertainty, Kluwer, pp. 419–474. §4 (digital shift).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DigitalShift {
    seed: Seed,
}

impl DigitalShift {
    /// A digital shift keyed by `seed`.
    pub fn new(seed: Seed) -> Self {
        Self { seed }
    }
}

impl BinaryScrambler for DigitalShift {
    type Axis = u32;
    fn axis(&self, axis: usize, _columns: &mut [u32; 32]) -> u32 {
        self.seed.key32(Stream::Shift, axis as u64)
    }
    #[inline(always)]
    fn apply(state: &u32, digits: u32) -> u32 {
        digits ^ state
    }
}

/// Random digital shift in base b: digit k becomes (d_k + s_k) mod b.
///
/// # References
/// 1. P. L'Ecuyer, C. Lemieux (2002). Recent advances in randomized quasi-Monte
///    Carlo methods. In Modeling Uncertainty, Kluwer, pp. 419–474. §4.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DigitalShiftB {
    seed: Seed,
}

impl DigitalShiftB {
    /// A base-b digital shift keyed by `seed`.
    pub fn new(seed: Seed) -> Self {
        Self { seed }
    }

    pub(crate) fn shifts(seed: Seed, axis: usize, base: u32, rows: usize) -> Vec<u32> {
        let mut rng = seed.rng(Stream::Shift, axis as u64);
        (0..rows)
            .map(|_| next_below(&mut rng, base as u64) as u32)
            .collect()
    }
}

impl DigitPermuter for DigitalShiftB {
    type Axis = Vec<u32>;
    fn axis(
        &self,
        axis: usize,
        base: u32,
        _m: &mut Vec<u32>,
        rows: usize,
        _cols: usize,
    ) -> Vec<u32> {
        Self::shifts(self.seed, axis, base, rows)
    }
    #[inline]
    fn apply(state: &Vec<u32>, base: u32, digits: &mut [u32], _cols: usize) {
        for (d, s) in digits.iter_mut().zip(state) {
            let v = *d + s;
            *d = if v >= base { v - base } else { v };
        }
    }
}
