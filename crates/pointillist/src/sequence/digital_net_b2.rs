//! The base-2 digital construction engine shared by Sobol', Niederreiter and
//! user generator matrices.

use crate::error::Error;
use crate::points::PointSet;
use crate::sampler::{check_window, fill_by_points, prefix, Sampler, Sequence, CHUNK};
use crate::scramble::{BinaryScrambler, IndexShuffle};
use crate::seed::Seed;
use rayon::prelude::*;

/// Index order of a base-2 digital sequence.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Order {
    /// Point i = C · digits(i): random access, the canonical order.
    Natural,
    /// Point i = natural(i ^ (i >> 1)): SciPy's Gray-code order. Same set at
    /// every n = 2^m.
    Gray,
}

impl Order {
    /// Parses `"natural"` or `"gray"`.
    ///
    /// # Errors
    /// [`Error::Parameter`] for any other token.
    pub fn parse(token: &str) -> Result<Self, Error> {
        match token {
            "natural" => Ok(Order::Natural),
            "gray" => Ok(Order::Gray),
            _ => Err(Error::param(
                "order",
                format!("{token:?} is not one of natural, gray"),
            )),
        }
    }
}

/// 2^-32, the weight of the least significant digit of a 32-bit word.
const INV_2_32: f64 = 1.0 / 4_294_967_296.0;

/// A base-2 digital net or sequence with a scrambler `S`.
///
/// Coordinate `a` of point `i` is `S(C_a · digits(i)) · 2^-32`, where `C_a`
/// is given as 32 columns (column j is the image of index bit j, an
/// MSB-first word). The output is exact in `f64` and never reaches 1.0.
/// Batch fills step through the indices with one XOR per coordinate
/// (natural order: prefix XORs of the columns; Gray order: one column).
#[derive(Debug, Clone)]
pub struct DigitalNetB2<S: BinaryScrambler> {
    name: &'static str,
    dim: usize,
    bits: u32,
    columns: Vec<[u32; 32]>,
    prefix_xor: Vec<[u32; 32]>,
    /// Bit-reversed `columns` and `prefix_xor`, for scramblers that work on
    /// reversed words (empty otherwise).
    rev_columns: Vec<[u32; 32]>,
    rev_prefix_xor: Vec<[u32; 32]>,
    axes: Vec<S::Axis>,
    order: Order,
    shuffle: Option<IndexShuffle>,
}

impl<S: BinaryScrambler> DigitalNetB2<S> {
    /// Builds the construction from per-axis columns.
    ///
    /// `bits` is log2 of the number of distinct points (32 for a sequence, m
    /// for a 2^m-point net); columns past `bits` must be zero.
    ///
    /// # Errors
    /// [`Error::Parameter`] for `bits` outside 1..=32 or an empty matrix list.
    pub fn from_columns(
        name: &'static str,
        mut columns: Vec<[u32; 32]>,
        bits: u32,
        scrambler: &S,
        order: Order,
        shuffle: Option<Seed>,
    ) -> Result<Self, Error> {
        if !(1..=32).contains(&bits) {
            return Err(Error::param("bits", format!("{bits} is outside 1..=32")));
        }
        if columns.is_empty() {
            return Err(Error::Dim {
                sampler: name,
                dim: 0,
                max: usize::MAX,
            });
        }
        let axes = columns
            .iter_mut()
            .enumerate()
            .map(|(a, c)| scrambler.axis(a, c))
            .collect();
        let prefix_xor = columns
            .iter()
            .map(|c| {
                let mut p = [0u32; 32];
                let mut acc = 0;
                for j in 0..32 {
                    acc ^= c[j];
                    p[j] = acc;
                }
                p
            })
            .collect::<Vec<[u32; 32]>>();
        let reverse = |t: &Vec<[u32; 32]>| -> Vec<[u32; 32]> {
            if S::REVERSED {
                t.iter().map(|c| c.map(u32::reverse_bits)).collect()
            } else {
                Vec::new()
            }
        };
        let rev_columns = reverse(&columns);
        let rev_prefix_xor = reverse(&prefix_xor);
        Ok(Self {
            name,
            rev_columns,
            rev_prefix_xor,
            dim: columns.len(),
            bits,
            columns,
            prefix_xor,
            axes,
            order,
            shuffle: shuffle.map(|s| IndexShuffle::new(s, bits)),
        })
    }

    /// The generator columns after any linear scrambling.
    pub fn columns(&self) -> &[[u32; 32]] {
        &self.columns
    }

    /// The position in natural order of point `index`.
    #[inline]
    fn natural_index(&self, index: u64) -> u32 {
        let mut i = index as u32;
        if let Some(s) = &self.shuffle {
            i = s.apply(i);
        }
        match self.order {
            Order::Natural => i,
            Order::Gray => i ^ (i >> 1),
        }
    }

    /// Unscrambled digit word of coordinate `axis` at natural index `i`.
    #[inline]
    fn raw(&self, axis: usize, mut i: u32) -> u32 {
        let c = &self.columns[axis];
        let mut x = 0u32;
        while i != 0 {
            let j = i.trailing_zeros() as usize;
            x ^= c[j];
            i &= i - 1;
        }
        x
    }

    /// Scrambled digit words of point `index` (integer output, for tests
    /// and net checks).
    pub fn point_digits(&self, index: u64, out: &mut [u32]) {
        let i = self.natural_index(index);
        for (a, o) in out.iter_mut().enumerate() {
            *o = S::apply(&self.axes[a], self.raw(a, i));
        }
    }

    fn fill_chunk(&self, first: u64, chunk: &mut [f64], state: &mut [u32]) {
        let dim = self.dim;
        let i0 = self.natural_index(first);
        for (a, s) in state.iter_mut().enumerate() {
            *s = if S::REVERSED {
                self.raw(a, i0).reverse_bits()
            } else {
                self.raw(a, i0)
            };
        }
        let out = |state: u32, a: usize| -> f64 {
            let digits = if S::REVERSED {
                S::apply_rev(&self.axes[a], state)
            } else {
                S::apply(&self.axes[a], state)
            };
            digits as f64 * INV_2_32
        };
        let mut rows = chunk.chunks_exact_mut(dim);
        if let Some(row) = rows.next() {
            for a in 0..dim {
                row[a] = out(state[a], a);
            }
        }
        let table = match (self.order, S::REVERSED) {
            (Order::Natural, false) => &self.prefix_xor,
            (Order::Gray, false) => &self.columns,
            (Order::Natural, true) => &self.rev_prefix_xor,
            (Order::Gray, true) => &self.rev_columns,
        };
        for (k, row) in rows.enumerate() {
            let t = ((first + k as u64 + 1) as u32).trailing_zeros() as usize;
            for a in 0..dim {
                state[a] ^= table[a][t];
                row[a] = out(state[a], a);
            }
        }
    }
}

impl<S: BinaryScrambler> Sampler for DigitalNetB2<S> {
    fn dim(&self) -> usize {
        self.dim
    }
    fn name(&self) -> &'static str {
        self.name
    }
    fn sample(&self, n: usize) -> Result<PointSet, Error> {
        prefix(self, n)
    }
}

impl<S: BinaryScrambler> Sequence for DigitalNetB2<S> {
    fn max_points(&self) -> u64 {
        1u64 << self.bits
    }

    fn point(&self, index: u64, out: &mut [f64]) {
        debug_assert!(index < self.max_points());
        let i = self.natural_index(index);
        for (a, o) in out.iter_mut().enumerate() {
            *o = S::apply(&self.axes[a], self.raw(a, i)) as f64 * INV_2_32;
        }
    }

    fn fill(&self, start: u64, out: &mut [f64]) -> Result<(), Error> {
        check_window(self, start, out.len())?;
        let dim = self.dim;
        if self.shuffle.is_some() {
            // A shuffled index has no cheap successor: evaluate each point.
            fill_by_points(self, start, out);
            return Ok(());
        }
        out.par_chunks_mut(dim * CHUNK).enumerate().for_each_init(
            || vec![0u32; dim],
            |state, (c, chunk)| self.fill_chunk(start + (c * CHUNK) as u64, chunk, state),
        );
        Ok(())
    }
}

/// Converts user generator matrices (`dim` matrices of `rows × cols` bits,
/// row r = output digit r, column j = index digit j) to column words.
///
/// # Errors
/// [`Error::Parameter`] for entries other than 0/1, more than 32 rows or
/// columns, or a size mismatch.
pub fn columns_from_bits(
    bits: &[u8],
    dim: usize,
    rows: usize,
    cols: usize,
) -> Result<Vec<[u32; 32]>, Error> {
    if dim == 0 {
        return Err(Error::param(
            "matrices",
            "no generator matrix given (dim 0)",
        ));
    }
    if rows == 0 || rows > 32 || cols == 0 || cols > 32 {
        return Err(Error::param(
            "matrices",
            format!("each matrix must have 1..=32 rows and columns, got {rows} × {cols}"),
        ));
    }
    if bits.len() != dim * rows * cols {
        return Err(Error::param(
            "matrices",
            format!(
                "expected {} entries for {dim} matrices of {rows} × {cols}, got {}",
                dim * rows * cols,
                bits.len()
            ),
        ));
    }
    let mut out = vec![[0u32; 32]; dim];
    for a in 0..dim {
        for r in 0..rows {
            for j in 0..cols {
                let v = bits[(a * rows + r) * cols + j];
                if v > 1 {
                    return Err(Error::param(
                        "matrices",
                        format!(
                            "entry {v} at matrix {a}, row {r}, column {j} is not a bit (0 or 1)"
                        ),
                    ));
                }
                out[a][j] |= (v as u32) << (31 - r);
            }
        }
    }
    Ok(out)
}
