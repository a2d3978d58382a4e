use super::{BinaryScrambler, DigitPermuter};
use crate::scramble::digital_shift::DigitalShiftB;
use crate::seed::{next_below, Seed, Stream};
use rand_core::Rng;

/// Random linear matrix scrambling (LMS): C ← L·C with L random, lower
/// triangular (MSB-first), unit diagonal.
///
/// L is invertible and lower triangular, so every elementary interval of
/// the net maps onto one of the same shape and the t-value is kept. LMS
/// is not Owen scrambling: it has fewer degrees of freedom and does not
/// get Owen's variance bounds. It is applied once, to the generator
/// matrices, so it costs nothing per point.
///
/// # References
/// 1. J. Matoušek (1998). On the L2-discrepancy for anchored boxes.
///    J. Complexity 14(4):527–556. doi:10.1006/jcom.1998.0489 (random linear scrambling).
/// 2. A. B. Owen (2003). Variance with alternative scramblings of digital
///    nets. ACM TOMACS 13(4):363–378. doi:10.1145/945511.945518
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Lms {
    seed: Seed,
}

impl Lms {
    /// An LMS keyed by `seed`.
    pub fn new(seed: Seed) -> Self {
        Self { seed }
    }
}

/// Multiplies the 32 generator columns by a random unit lower-triangular matrix.
fn lms_columns(seed: Seed, axis: usize, columns: &mut [u32; 32]) {
    let mut rng = seed.rng(Stream::Matrix, axis as u64);
    let mut l = [0u32; 32];
    for (q, col) in l.iter_mut().enumerate() {
        let diag = 1u32 << (31 - q);
        *col = diag | (rng.next_u32() & (diag - 1));
    }
    for c in columns.iter_mut() {
        let mut y = 0u32;
        let mut bits = *c;
        while bits != 0 {
            let q = bits.leading_zeros() as usize;
            y ^= l[q];
            bits &= !(1u32 << (31 - q));
        }
        *c = y;
    }
}

impl BinaryScrambler for Lms {
    type Axis = ();
    fn axis(&self, axis: usize, columns: &mut [u32; 32]) {
        lms_columns(self.seed, axis, columns);
    }
    #[inline(always)]
    fn apply(_state: &(), digits: u32) -> u32 {
        digits
    }
}

/// LMS followed by a random digital shift (SciPy's default for Sobol').
///
/// # References
/// 1. J. Matoušek (1998). On the L2-discrepancy for anchored boxes.
///    J. Complexity 14(4):527–556. doi:10.1006/jcom.1998.0489
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LmsShift {
    seed: Seed,
}

impl LmsShift {
    /// LMS + shift keyed by `seed`.
    pub fn new(seed: Seed) -> Self {
        Self { seed }
    }
}

impl BinaryScrambler for LmsShift {
    type Axis = u32;
    fn axis(&self, axis: usize, columns: &mut [u32; 32]) -> u32 {
        lms_columns(self.seed, axis, columns);
        self.seed.key32(Stream::Shift, axis as u64)
    }
    #[inline(always)]
    fn apply(state: &u32, digits: u32) -> u32 {
        digits ^ state
    }
}

/// Multiplies a `rows × cols` base-b matrix by a random lower-triangular
/// `rows × rows` matrix with non-zero diagonal.
fn lms_matrix(seed: Seed, axis: usize, base: u32, matrix: &mut [u32], rows: usize, cols: usize) {
    let mut rng = seed.rng(Stream::Matrix, axis as u64);
    let b = base as u64;
    let mut l = vec![0u64; rows * rows];
    for r in 0..rows {
        for c in 0..r {
            l[r * rows + c] = next_below(&mut rng, b);
        }
        l[r * rows + r] = 1 + next_below(&mut rng, b - 1);
    }
    let old: Vec<u64> = matrix.iter().map(|&v| v as u64).collect();
    for r in 0..rows {
        for c in 0..cols {
            let mut acc = 0u64;
            for k in 0..=r {
                acc = (acc + l[r * rows + k] * old[k * cols + c]) % b;
            }
            matrix[r * cols + c] = acc as u32;
        }
    }
}

/// Base-b LMS: C ← L·C, L random lower triangular with non-zero diagonal.
///
/// # References
/// 1. J. Matoušek (1998). On the L2-discrepancy for anchored boxes.
///    J. Complexity 14(4):527–556. doi:10.1006/jcom.1998.0489
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LmsB {
    seed: Seed,
}

impl LmsB {
    /// A base-b LMS keyed by `seed`.
    pub fn new(seed: Seed) -> Self {
        Self { seed }
    }
}

impl DigitPermuter for LmsB {
    type Axis = ();
    fn axis(&self, axis: usize, base: u32, matrix: &mut Vec<u32>, rows: usize, cols: usize) {
        lms_matrix(self.seed, axis, base, matrix, rows, cols);
    }
    const LINEAR: bool = true;
    #[inline(always)]
    fn apply(_state: &(), _base: u32, _digits: &mut [u32], _cols: usize) {}
}

/// Base-b LMS followed by a base-b digital shift.
///
/// # References
/// 1. J. Matoušek (1998). On the L2-discrepancy for anchored boxes.
///    J. Complexity 14(4):527–556. doi:10.1006/jcom.1998.0489
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LmsShiftB {
    seed: Seed,
}

impl LmsShiftB {
    /// Base-b LMS + shift keyed by `seed`.
    pub fn new(seed: Seed) -> Self {
        Self { seed }
    }
}

impl DigitPermuter for LmsShiftB {
    type Axis = Vec<u32>;
    fn axis(
        &self,
        axis: usize,
        base: u32,
        matrix: &mut Vec<u32>,
        rows: usize,
        cols: usize,
    ) -> Vec<u32> {
        lms_matrix(self.seed, axis, base, matrix, rows, cols);
        DigitalShiftB::shifts(self.seed, axis, base, rows)
    }
    const LINEAR: bool = true;
    #[inline]
    fn apply(state: &Vec<u32>, base: u32, digits: &mut [u32], cols: usize) {
        <DigitalShiftB as DigitPermuter>::apply(state, base, digits, cols)
    }
}
