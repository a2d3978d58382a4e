//! The base-2 digital construction engine shared by Sobol', Niederreiter and
//! user generator matrices.

use crate::error::Error;
use crate::points::PointSet;
use crate::sampler::{check_window, fill_by_points, prefix, try_vec, Sampler, Sequence, CHUNK};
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

/// Points per lane block of the vectorised shuffled fill.
const LANES: usize = 16;
/// Shuffled fills of fewer points evaluate each point (tables cost 1,024 words per axis).
const SHUFFLE_TABLE_MIN_POINTS: usize = 256;
/// Shuffled fills in more dimensions evaluate each point (tables would pass 8 MiB).
const SHUFFLE_TABLE_MAX_DIM: usize = 2048;
/// Fewest points per aligned block of the unscrambled block fill.
const BLOCK: usize = 16;
/// Words per block the unscrambled block fill aims at: blocks have
/// `max(BLOCK, 2^⌊log2(BLOCK_WORDS / dim)⌋)` points (128 at dim 1, 64 at
/// dim 2), so the per-block work is spread over at least 128 words.
const BLOCK_WORDS: usize = 128;
/// Largest dimension of the unscrambled block fill (its tables take
/// 33 · [`BLOCK`] · dim words: 33 KiB at dim 16).
const BLOCK_MAX_DIM: usize = 16;

/// Points per block of the unscrambled block fill in `dim` dimensions
/// (a power of two that divides [`CHUNK`]).
fn block_points(dim: usize) -> usize {
    let fit = (BLOCK_WORDS / dim.max(1)).max(1);
    let pow = 1usize << (usize::BITS - 1 - fit.leading_zeros());
    pow.max(BLOCK)
}

/// `x · 2^-32` for a 32-bit digit word, exactly (as `x as f64 * 2^-32`):
/// the word goes into the mantissa of 1 + x·2^-32, and 1 is subtracted.
/// Two integer operations and one subtraction, in every SIMD width.
#[inline(always)]
fn unit_from_word(x: u32) -> f64 {
    f64::from_bits(0x3FF0_0000_0000_0000 | ((x as u64) << 20)) - 1.0
}

/// Tables of the unscrambled block fill, in row-major `points × dim` words
/// (`points` = [`block_points`], written B below).
///
/// Digital constructions are linear: for a block start `base` (a multiple
/// of B) and `p < B`, the natural index of `base + p` is that of
/// `base` XOR that of `p` (natural order: disjoint bits; Gray order:
/// g(base | p) = g(base) ⊕ g(p)), so point `base + p` is
/// `X(base) ⊕ tile[p]`. Consecutive blocks differ by
/// `tile[B − 1] ⊕ step[t]`, t = tz(next base).
struct BlockTables {
    /// Points per block, B.
    points: usize,
    /// `tile[p·dim + a]`: coordinate a of the in-block offset p.
    tile: Vec<u32>,
    /// `next[t·B·dim + p·dim + a] = tile[(B−1)·dim + a] ⊕ steps[t·dim + a]`,
    /// repeated for every p so that one block's update is one XOR per word.
    next: Vec<u32>,
}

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

    /// Byte tables of the shuffled fill: for axis `a`, entry `a·1024 +
    /// 256·q + v` is the digit word (bit-reversed when `S::REVERSED`) of the
    /// natural or Gray-order index whose bit-reversed shuffled index has
    /// byte `q` equal to `v` and all other bytes zero. The word of a point
    /// is the XOR of its four byte entries (the map is linear over GF(2)).
    fn shuffle_tables(&self, shuffle: &IndexShuffle) -> Result<Vec<u32>, Error> {
        let bits = shuffle.bits() as usize;
        let what = || format!("shuffle tables of dim {}", self.dim);
        let mut tables: Vec<u32> = try_vec("dim", &what, self.dim * 1024)?;
        for c in &self.columns {
            // Bit b of the reversed shuffled index is natural-index bit bits−1−b.
            let mut rows = [0u32; 32];
            for (b, r) in rows.iter_mut().enumerate().take(bits) {
                let j = bits - 1 - b;
                let mut w = c[j];
                if self.order == Order::Gray && j > 0 {
                    // C·(j ⊕ j≫1) = ⨁_j bit_j · (C_j ⊕ C_{j−1}).
                    w ^= c[j - 1];
                }
                *r = if S::REVERSED { w.reverse_bits() } else { w };
            }
            for q in 0..4 {
                let start = tables.len();
                tables.push(0);
                for v in 1..256usize {
                    let low = v.trailing_zeros() as usize;
                    let prev = tables[start + (v & (v - 1))];
                    tables.push(prev ^ rows[8 * q + low]);
                }
            }
        }
        Ok(tables)
    }

    /// Shuffled fill in lanes of [`LANES`] points: reversed indices and
    /// their hashes, then per axis the four lookups and the scramble, each
    /// stage a loop over the lanes (vectorised under AVX-512). The tail of
    /// the chunk goes through [`Self::fill_shuffled_chunk`].
    #[inline(always)]
    fn fill_shuffled_lanes(
        &self,
        shuffle: &IndexShuffle,
        tables: &[u32],
        first: u64,
        chunk: &mut [f64],
    ) {
        let dim = self.dim;
        let drop = 32 - shuffle.bits();
        let mut blocks = chunk.chunks_exact_mut(dim * LANES);
        let mut index = first;
        for block in blocks.by_ref() {
            let mut h = [0usize; LANES];
            for (p, hp) in h.iter_mut().enumerate() {
                let rev = ((index + p as u64) as u32).reverse_bits() >> drop;
                *hp = shuffle.hash_rev(rev) as usize;
            }
            for (a, t) in tables.chunks_exact(1024).enumerate() {
                let mut v = [0f64; LANES];
                for (vp, &hp) in v.iter_mut().zip(&h) {
                    let w = t[hp & 255]
                        ^ t[256 + ((hp >> 8) & 255)]
                        ^ t[512 + ((hp >> 16) & 255)]
                        ^ t[768 + (hp >> 24)];
                    let digits = if S::REVERSED {
                        S::apply_rev(&self.axes[a], w)
                    } else {
                        S::apply(&self.axes[a], w)
                    };
                    *vp = digits as f64 * INV_2_32;
                }
                for (p, &vp) in v.iter().enumerate() {
                    block[p * dim + a] = vp;
                }
            }
            index += LANES as u64;
        }
        let rest = blocks.into_remainder();
        if !rest.is_empty() {
            self.fill_shuffled_chunk(shuffle, tables, index, rest);
        }
    }

    /// [`Self::fill_shuffled_lanes`] compiled for AVX-512 with GFNI.
    ///
    /// # Safety
    /// The CPU must support AVX-512 F/BW/VL and GFNI.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512bw,avx512vl,gfni")]
    unsafe fn fill_shuffled_avx512(
        &self,
        shuffle: &IndexShuffle,
        tables: &[u32],
        first: u64,
        chunk: &mut [f64],
    ) {
        self.fill_shuffled_lanes(shuffle, tables, first, chunk);
    }

    fn fill_shuffled_dispatch(
        &self,
        shuffle: &IndexShuffle,
        tables: &[u32],
        first: u64,
        chunk: &mut [f64],
    ) {
        #[cfg(target_arch = "x86_64")]
        if has_avx512_gfni() {
            // SAFETY: the features were detected at run time.
            unsafe { self.fill_shuffled_avx512(shuffle, tables, first, chunk) };
            return;
        }
        self.fill_shuffled_chunk(shuffle, tables, first, chunk);
    }

    /// Shuffled fill: the bit-reversed index steps by one XOR per point, its
    /// shuffle is one hash, and each coordinate is four table lookups.
    fn fill_shuffled_chunk(
        &self,
        shuffle: &IndexShuffle,
        tables: &[u32],
        first: u64,
        chunk: &mut [f64],
    ) {
        let dim = self.dim;
        let drop = 32 - shuffle.bits();
        let mut index = first as u32;
        let mut rev = index.reverse_bits() >> drop;
        let mut rows = chunk.chunks_exact_mut(dim).peekable();
        while let Some(row) = rows.next() {
            let h = shuffle.hash_rev(rev) as usize;
            let (b0, b1, b2, b3) = (h & 255, (h >> 8) & 255, (h >> 16) & 255, h >> 24);
            for (a, (o, t)) in row.iter_mut().zip(tables.chunks_exact(1024)).enumerate() {
                let w = t[b0] ^ t[256 + b1] ^ t[512 + b2] ^ t[768 + b3];
                let digits = if S::REVERSED {
                    S::apply_rev(&self.axes[a], w)
                } else {
                    S::apply(&self.axes[a], w)
                };
                *o = digits as f64 * INV_2_32;
            }
            if rows.peek().is_some() {
                // index → index + 1 flips the low t + 1 bits, t = tz(index + 1).
                index = index.wrapping_add(1);
                let t = index.trailing_zeros();
                rev ^= (u32::MAX << (31 - t)) >> drop;
            }
        }
    }

    /// The step table of the batch fill, transposed (`steps[t·dim + a]` is
    /// XORed into coordinate a when index bit t is the lowest that changes),
    /// so the per-row loop over coordinates reads contiguous words.
    fn step_table(&self) -> Result<Vec<u32>, Error> {
        let table = match (self.order, S::REVERSED) {
            (Order::Natural, false) => &self.prefix_xor,
            (Order::Gray, false) => &self.columns,
            (Order::Natural, true) => &self.rev_prefix_xor,
            (Order::Gray, true) => &self.rev_columns,
        };
        let what = || format!("step tables of dim {}", self.dim);
        let mut steps: Vec<u32> = try_vec("dim", &what, 32 * self.dim)?;
        for t in 0..32 {
            steps.extend(table.iter().map(|c| c[t]));
        }
        Ok(steps)
    }

    /// The tables of the unscrambled block fill (see [`BlockTables`]).
    fn block_tables(&self, steps: &[u32]) -> Result<BlockTables, Error> {
        let dim = self.dim;
        let points = block_points(dim);
        let w = points * dim;
        let what = || format!("block tables of dim {dim}");
        let mut tile: Vec<u32> = try_vec("dim", &what, w)?;
        for p in 0..points as u32 {
            let rel = match self.order {
                Order::Natural => p,
                Order::Gray => p ^ (p >> 1),
            };
            tile.extend((0..dim).map(|a| self.raw(a, rel)));
        }
        let last = &tile[(points - 1) * dim..];
        let mut next: Vec<u32> = try_vec("dim", &what, 32 * w)?;
        for t in 0..32 {
            let step = &steps[t * dim..(t + 1) * dim];
            for _ in 0..points {
                next.extend(last.iter().zip(step).map(|(&l, &s)| l ^ s));
            }
        }
        Ok(BlockTables { points, tile, next })
    }

    /// Unscrambled fill in aligned blocks of [`block_points`] points: each
    /// block is one XOR of the block state with the tile per word, then the
    /// exact word-to-float conversion, so the loop is over `B · dim`
    /// contiguous words whatever `dim` is. The unaligned head and the tail
    /// of the chunk go through [`Self::fill_chunk`].
    #[inline(always)]
    fn fill_blocks(
        &self,
        steps: &[u32],
        bt: &BlockTables,
        first: u64,
        chunk: &mut [f64],
        state: &mut [u32],
        xrep: &mut [u32],
    ) {
        let dim = self.dim;
        let points = bt.points;
        let w = points * dim;
        let n = chunk.len() / dim;
        let head = ((points - (first % points as u64) as usize) % points).min(n);
        let (head_rows, rest) = chunk.split_at_mut(head * dim);
        if head > 0 {
            self.fill_chunk(steps, first, head_rows, state);
        }
        let base0 = first + head as u64;
        let blocks = rest.len() / w;
        let (body, tail) = rest.split_at_mut(blocks * w);
        if blocks > 0 {
            let i0 = self.natural_index(base0);
            for a in 0..dim {
                let x = self.raw(a, i0);
                for p in 0..points {
                    xrep[p * dim + a] = x;
                }
            }
            for (b, out) in body.chunks_exact_mut(w).enumerate() {
                if b > 0 {
                    // base0 + B·b < 2^32 (the window was checked), and ≥ B.
                    let t = ((base0 + (b * points) as u64) as u32).trailing_zeros() as usize;
                    for (x, &d) in xrep.iter_mut().zip(&bt.next[t * w..(t + 1) * w]) {
                        *x ^= d;
                    }
                }
                for ((o, &x), &c) in out.iter_mut().zip(xrep.iter()).zip(&bt.tile) {
                    *o = unit_from_word(x ^ c);
                }
            }
        }
        if !tail.is_empty() {
            self.fill_chunk(steps, base0 + (blocks * points) as u64, tail, state);
        }
    }

    /// [`Self::fill_blocks`] compiled for AVX2.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn fill_blocks_avx2(
        &self,
        steps: &[u32],
        bt: &BlockTables,
        first: u64,
        chunk: &mut [f64],
        state: &mut [u32],
        xrep: &mut [u32],
    ) {
        self.fill_blocks(steps, bt, first, chunk, state, xrep);
    }

    /// [`Self::fill_blocks`] compiled for AVX-512.
    ///
    /// # Safety
    /// The CPU must support AVX-512 F/BW/VL and GFNI.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512bw,avx512vl,gfni")]
    unsafe fn fill_blocks_avx512(
        &self,
        steps: &[u32],
        bt: &BlockTables,
        first: u64,
        chunk: &mut [f64],
        state: &mut [u32],
        xrep: &mut [u32],
    ) {
        self.fill_blocks(steps, bt, first, chunk, state, xrep);
    }

    /// Runs the widest compiled [`Self::fill_blocks`] this CPU supports;
    /// `portable` forces the generic build (tests).
    #[allow(clippy::too_many_arguments)]
    fn fill_blocks_dispatch(
        &self,
        steps: &[u32],
        bt: &BlockTables,
        first: u64,
        chunk: &mut [f64],
        state: &mut [u32],
        xrep: &mut [u32],
        portable: bool,
    ) {
        #[cfg(target_arch = "x86_64")]
        if !portable && has_avx512_gfni() {
            // SAFETY: the features were detected at run time.
            unsafe { self.fill_blocks_avx512(steps, bt, first, chunk, state, xrep) };
            return;
        }
        #[cfg(target_arch = "x86_64")]
        if !portable && std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: AVX2 was detected at run time.
            unsafe { self.fill_blocks_avx2(steps, bt, first, chunk, state, xrep) };
            return;
        }
        let _ = portable;
        self.fill_blocks(steps, bt, first, chunk, state, xrep);
    }

    /// The unshuffled fill; `portable` forces the generic build of the
    /// block kernel (tests compare it with the dispatched one).
    fn fill_unshuffled(&self, start: u64, out: &mut [f64], portable: bool) -> Result<(), Error> {
        let dim = self.dim;
        let steps = self.step_table()?;
        if S::IDENTITY && !S::REVERSED && dim <= BLOCK_MAX_DIM {
            let bt = self.block_tables(&steps)?;
            out.par_chunks_mut(dim * CHUNK).enumerate().for_each_init(
                || (vec![0u32; dim], vec![0u32; bt.points * dim]),
                |(state, xrep), (c, chunk)| {
                    let first = start + (c * CHUNK) as u64;
                    self.fill_blocks_dispatch(&steps, &bt, first, chunk, state, xrep, portable)
                },
            );
            return Ok(());
        }
        out.par_chunks_mut(dim * CHUNK).enumerate().for_each_init(
            || vec![0u32; dim],
            |state, (c, chunk)| {
                self.fill_chunk_dispatch(&steps, start + (c * CHUNK) as u64, chunk, state)
            },
        );
        Ok(())
    }

    /// [`Sequence::fill`] through the portable (non-SIMD) build of the
    /// unscrambled block kernel, for tests on any CPU.
    #[cfg(test)]
    fn fill_portable(&self, start: u64, out: &mut [f64]) -> Result<(), Error> {
        check_window(self, start, out.len())?;
        if self.shuffle.is_some() {
            return self.fill(start, out);
        }
        self.fill_unshuffled(start, out, true)
    }

    #[inline(always)]
    fn fill_chunk(&self, steps: &[u32], first: u64, chunk: &mut [f64], state: &mut [u32]) {
        let dim = self.dim;
        let i0 = self.natural_index(first);
        for (a, s) in state.iter_mut().enumerate() {
            *s = if S::REVERSED {
                self.raw(a, i0).reverse_bits()
            } else {
                self.raw(a, i0)
            };
        }
        #[inline(always)]
        fn out<S: BinaryScrambler>(axis: &S::Axis, state: u32) -> f64 {
            let digits = if S::REVERSED {
                S::apply_rev(axis, state)
            } else {
                S::apply(axis, state)
            };
            digits as f64 * INV_2_32
        }
        let mut rows = chunk.chunks_exact_mut(dim);
        if let Some(row) = rows.next() {
            for ((o, &s), ax) in row.iter_mut().zip(state.iter()).zip(&self.axes) {
                *o = out::<S>(ax, s);
            }
        }
        for (k, row) in rows.enumerate() {
            let t = ((first + k as u64 + 1) as u32).trailing_zeros() as usize;
            let step = &steps[t * dim..(t + 1) * dim];
            for (((o, s), &c), ax) in row
                .iter_mut()
                .zip(state.iter_mut())
                .zip(step)
                .zip(&self.axes)
            {
                *s ^= c;
                *o = out::<S>(ax, *s);
            }
        }
    }

    /// [`Self::fill_chunk`] compiled for AVX2 (the per-row loop over
    /// coordinates vectorises: 32-bit multiplies, byte shuffles).
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn fill_chunk_avx2(
        &self,
        steps: &[u32],
        first: u64,
        chunk: &mut [f64],
        state: &mut [u32],
    ) {
        self.fill_chunk(steps, first, chunk, state);
    }

    /// [`Self::fill_chunk`] compiled for AVX-512 with GFNI (bit reversal in
    /// one affine byte transform).
    ///
    /// # Safety
    /// The CPU must support AVX-512 F/BW/VL and GFNI.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512bw,avx512vl,gfni")]
    unsafe fn fill_chunk_avx512(
        &self,
        steps: &[u32],
        first: u64,
        chunk: &mut [f64],
        state: &mut [u32],
    ) {
        self.fill_chunk(steps, first, chunk, state);
    }

    fn fill_chunk_dispatch(&self, steps: &[u32], first: u64, chunk: &mut [f64], state: &mut [u32]) {
        #[cfg(target_arch = "x86_64")]
        if has_avx512_gfni() {
            // SAFETY: the features were detected at run time.
            unsafe { self.fill_chunk_avx512(steps, first, chunk, state) };
            return;
        }
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: AVX2 was detected at run time.
            unsafe { self.fill_chunk_avx2(steps, first, chunk, state) };
            return;
        }
        self.fill_chunk(steps, first, chunk, state);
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
        if let Some(shuffle) = &self.shuffle {
            let n = out.len() / dim;
            if n < SHUFFLE_TABLE_MIN_POINTS || dim > SHUFFLE_TABLE_MAX_DIM {
                fill_by_points(self, start, out);
                return Ok(());
            }
            let tables = self.shuffle_tables(shuffle)?;
            out.par_chunks_mut(dim * CHUNK)
                .enumerate()
                .for_each(|(c, chunk)| {
                    self.fill_shuffled_dispatch(shuffle, &tables, start + (c * CHUNK) as u64, chunk)
                });
            return Ok(());
        }
        self.fill_unshuffled(start, out, false)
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

/// Whether this CPU runs the AVX-512 (F, BW, VL) + GFNI kernels of the batch fills.
#[cfg(target_arch = "x86_64")]
fn has_avx512_gfni() -> bool {
    std::arch::is_x86_feature_detected!("avx512f")
        && std::arch::is_x86_feature_detected!("avx512bw")
        && std::arch::is_x86_feature_detected!("avx512vl")
        && std::arch::is_x86_feature_detected!("gfni")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scramble::Unscrambled;
    use crate::sequence::sobol::sobol_columns;

    /// The portable build of the block kernel (what a CPU without AVX2
    /// runs) and the dispatched one both equal per-point evaluation, at
    /// every dimension of the block path and past it, in both orders, on
    /// windows with unaligned starts, odd lengths and block boundaries.
    #[test]
    fn unscrambled_block_fill_portable_and_dispatched_equal_points() {
        for dim in 1..=BLOCK_MAX_DIM + 2 {
            for order in [Order::Natural, Order::Gray] {
                let s = DigitalNetB2::from_columns(
                    "sobol",
                    sobol_columns(dim).unwrap(),
                    32,
                    &Unscrambled,
                    order,
                    None,
                )
                .unwrap();
                let windows: [(u64, usize); 9] = [
                    (0, 1),
                    (0, 17),
                    (5, 4096 + 33),
                    (16, 2 * CHUNK),
                    (4095, 3 * BLOCK + 1),
                    (64, 3 * block_points(dim) - 1),
                    (127, 2 * block_points(dim) + 1),
                    ((1 << 31) - 7, 999),
                    ((1u64 << 32) - 100, 100),
                ];
                let mut p = vec![0.0; dim];
                for (start, n) in windows {
                    for portable in [true, false] {
                        let mut out = vec![f64::NAN; n * dim];
                        if portable {
                            s.fill_portable(start, &mut out).unwrap();
                        } else {
                            s.fill(start, &mut out).unwrap();
                        }
                        for i in 0..n {
                            s.point(start + i as u64, &mut p);
                            assert_eq!(
                                &out[i * dim..(i + 1) * dim],
                                &p[..],
                                "dim {dim} {order:?} start {start} n {n} point {i} portable {portable}"
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn block_points_are_powers_of_two_dividing_chunks() {
        for dim in 1..=BLOCK_MAX_DIM {
            let p = block_points(dim);
            assert!(
                p.is_power_of_two() && p >= BLOCK && CHUNK.is_multiple_of(p),
                "dim {dim}: {p}"
            );
            assert!(p * dim <= BLOCK_WORDS.max(BLOCK * dim), "dim {dim}: {p}");
        }
        assert_eq!(
            (block_points(1), block_points(2), block_points(3)),
            (128, 64, 32)
        );
    }

    #[test]
    fn unit_from_word_is_exact() {
        for x in [0u32, 1, 2, 0x8000_0000, u32::MAX, 0x1234_5678, 0xFFFF_0001] {
            assert_eq!(unit_from_word(x).to_bits(), (x as f64 * INV_2_32).to_bits());
        }
    }
}
