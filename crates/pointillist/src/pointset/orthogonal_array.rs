//! Orthogonal arrays OA(N, k, s, t) over GF(q) and orthogonal-array sampling.
//!
//! An orthogonal array of strength t is an N × k array of levels `0..s` in
//! which every t columns contain each of the s^t level tuples equally often
//! (λ = N / s^t times). As a point set (Jarosz et al. 2019) each row is one
//! point, each level one stratum of width 1/s: every t-dimensional
//! projection is then stratified on the s^t grid.
//!
//! # Constructions and their row order
//! Field elements are coded as in [`crate::gf`] (for a prime, the residue).
//! - **Bose** (1938), OA(q², k ≤ q+1, q, 2), q a prime power. Row
//!   `r = i·q + j` for `i, j` in GF(q) is `(i, j, i + 1·j, i + 2·j, …,
//!   i + (q−1)·j)`, the multipliers being the field elements coded 1..q−1.
//!   For q = 3 the rows are 0000, 0112, 0221, 1011, 1120, 1202, 2022, 2101, 2210.
//! - **Bush** (1952), OA(q^t, k ≤ q+1, q, t), q a prime power, t ≥ 2. Row r
//!   is the polynomial `a(x) = Σ a_l x^l` (degree < t) whose coefficients are
//!   the base-q digits of r (`a_0` least significant); column c < q is
//!   `a(c)` and column q is the leading coefficient `a_{t−1}` (the point at
//!   infinity). When t > k the array has strength k (index q^{t−k}).
//! - **Bose–Bush** (1952), OA(2s², k ≤ 2s+1, s, 2), s = 2^r ≥ 2. The
//!   classical construction (λ = 2, u = 1) works in GF(2s) and maps it onto
//!   the additive group of GF(s) by dropping the top coefficient (φ(x) =
//!   x mod s). Row `r = i·s + l` (i in GF(2s), l in `0..s`) has column c <
//!   2s equal to `φ(i·c) ⊕ l` and column 2s equal to `φ(i)`. Domain: Bose
//!   and Bush's theorem gives OA(λs², λs+1, s, 2) whenever λ and s are
//!   powers of one prime p; N = 2s² is λ = 2, so p = 2 and s a power of 2
//!   (as in Owen's `oa` library and Jarosz et al.). Other s have no 2s²
//!   construction here (odd prime powers: Addelman–Kempthorne).
//! - **Addelman–Kempthorne** (1961), OA(2q², k ≤ 2q+1, q, 2), q an odd prime
//!   power. With κ a non-square of GF(q) and, for m = 1..q−1,
//!   `b_m = (κ−1)/(4κm)`, `k_m = κm`, `c_m = m²(κ−1)/4`: rows `i·q + j` are
//!   `(j, i + m·j [m = 1..q−1], j + m·i + i² [m = 0..q−1], i)` and rows
//!   `q² + i·q + j` are `(j, i + m·j + b_m [m = 1..q−1], κi² + j, j + κi² +
//!   k_m·i + c_m [m = 1..q−1], i)`.
//!
//! With all 2q + 1 columns, Bose–Bush and Addelman–Kempthorne arrays keep
//! strength 2, but some pairs of rows then agree in three columns (the last
//! column is involved; Owen's `oa` library warns of this "defect").
//!
//! Every array is verified (every t-subset of columns counted) before it is
//! returned, where that costs at most 2^26 cell visits.
//!
//! # References
//! 1. W. Jarosz, A. Enayet, A. Kensler, C. Kilpatrick, P. Christensen (2019).
//!    Orthogonal array sampling for Monte Carlo rendering. Computer Graphics
//!    Forum 38(4) (EGSR):135–147. doi:10.1111/cgf.13777
//! 2. R. C. Bose (1938). On the application of the properties of Galois
//!    fields to the problem of construction of hyper-Graeco-Latin squares.
//!    Sankhyā 3(4):323–338.
//! 3. K. A. Bush (1952). Orthogonal arrays of index unity. Ann. Math.
//!    Statist. 23(3):426–434.
//! 4. R. C. Bose, K. A. Bush (1952). Orthogonal arrays of strength two and
//!    three. Ann. Math. Statist. 23(4):508–524.
//! 5. S. Addelman, O. Kempthorne (1961). Some main-effect plans and
//!    orthogonal arrays of strength two. Ann. Math. Statist. 32(4):1167–1176.
//! 6. B. Tang (1993). Orthogonal array-based Latin hypercubes. J. Amer.
//!    Statist. Assoc. 88(424):1392–1397.
//! 7. A. S. Hedayat, N. J. A. Sloane, J. Stufken (1999). Orthogonal Arrays:
//!    Theory and Applications. Springer.

use crate::cancel::Cancel;
use crate::error::Error;
use crate::gf::{nearest_text, prime_power, GaloisField, MAX_ORDER};
use crate::points::{Domain, PointSet};
use crate::sampler::{check_dim, try_vec, Sampler, ONE_MINUS_EPSILON};
use crate::seed::{next_below, next_f64, Seed, Stream};
use rand_pcg::Pcg64Mcg;
use rayon::prelude::*;

/// The largest strength of a Bush array.
pub const MAX_STRENGTH: u32 = 16;

/// The largest number of factors (columns): 2q + 1 for q = [`MAX_ORDER`].
pub const MAX_FACTORS: usize = 2 * MAX_ORDER as usize + 1;

/// An orthogonal-array construction.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Construction {
    /// Bose (1938): OA(q², q+1, q, 2).
    Bose,
    /// Bush (1952): OA(q^t, q+1, q, t).
    Bush,
    /// Bose–Bush (1952): OA(2s², 2s+1, s, 2), s a power of 2.
    BoseBush,
    /// Addelman–Kempthorne (1961): OA(2q², 2q+1, q, 2), q an odd prime power.
    AddelmanKempthorne,
}

impl Construction {
    /// Every construction, in documentation order.
    pub const ALL: [Construction; 4] = [
        Construction::Bose,
        Construction::Bush,
        Construction::BoseBush,
        Construction::AddelmanKempthorne,
    ];

    /// The option token (`"bose"`, `"bush"`, `"bose_bush"`, `"addelman_kempthorne"`).
    pub fn as_str(self) -> &'static str {
        match self {
            Construction::Bose => "bose",
            Construction::Bush => "bush",
            Construction::BoseBush => "bose_bush",
            Construction::AddelmanKempthorne => "addelman_kempthorne",
        }
    }

    /// Parses an option token.
    ///
    /// # Errors
    /// [`Error::Parameter`] (`construction`) for an unknown token.
    pub fn parse(s: &str) -> Result<Self, Error> {
        Self::ALL
            .into_iter()
            .find(|c| c.as_str() == s)
            .ok_or_else(|| {
                Error::param(
                    "construction",
                    format!("{s:?} is not one of bose, bush, bose_bush, addelman_kempthorne"),
                )
            })
    }

    /// Whether `s` levels are allowed (ignoring the number of factors).
    pub fn levels_ok(self, s: u64) -> bool {
        if !(2..=self.max_levels()).contains(&s) {
            return false;
        }
        match (self, prime_power(s)) {
            (_, None) => false,
            (Construction::BoseBush, Some((p, _))) => p == 2,
            (Construction::AddelmanKempthorne, Some((p, _))) => p != 2,
            _ => true,
        }
    }

    fn max_levels(self) -> u64 {
        match self {
            Construction::BoseBush => MAX_ORDER / 2,
            _ => MAX_ORDER,
        }
    }

    /// The most factors (columns) with `s` levels.
    pub fn max_factors(self, s: u64) -> u64 {
        match self {
            Construction::Bose | Construction::Bush => s + 1,
            Construction::BoseBush | Construction::AddelmanKempthorne => 2 * s + 1,
        }
    }

    /// The number of runs (rows) N with `s` levels and strength `t`.
    pub fn runs(self, s: u64, t: u32) -> Option<u64> {
        match self {
            Construction::Bose => s.checked_mul(s),
            Construction::Bush => s.checked_pow(t),
            Construction::BoseBush | Construction::AddelmanKempthorne => {
                s.checked_mul(s)?.checked_mul(2)
            }
        }
    }

    fn levels_text(self) -> &'static str {
        match self {
            Construction::Bose | Construction::Bush => "a prime power",
            Construction::BoseBush => "a power of 2",
            Construction::AddelmanKempthorne => "an odd prime power",
        }
    }

    fn size_text(self, t: u32) -> String {
        match self {
            Construction::Bose => "n = q²".to_owned(),
            Construction::Bush => format!("n = q^{t}"),
            Construction::BoseBush | Construction::AddelmanKempthorne => "n = 2q²".to_owned(),
        }
    }
}

/// Checks a construction's strength.
///
/// # Errors
/// [`Error::Parameter`] (`strength`): Bose, Bose–Bush and Addelman–Kempthorne
/// have strength 2; Bush takes 2..=[`MAX_STRENGTH`].
pub fn check_strength(construction: Construction, strength: u32) -> Result<(), Error> {
    match construction {
        Construction::Bush if (2..=MAX_STRENGTH).contains(&strength) => Ok(()),
        Construction::Bush => Err(Error::param(
            "strength",
            format!("bush needs strength in 2..={MAX_STRENGTH}, got {strength}"),
        )),
        _ if strength == 2 => Ok(()),
        c => Err(Error::param(
            "strength",
            format!(
                "{} has strength 2, got {strength} (use construction=\"bush\" for strength t)",
                c.as_str()
            ),
        )),
    }
}

/// An integer orthogonal array, row-major `runs × factors` levels.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Design {
    /// Number of rows N.
    pub runs: usize,
    /// Number of columns k.
    pub factors: usize,
    /// Number of levels s.
    pub levels: u32,
    /// The strength t the array is guaranteed to have (capped at `factors`).
    pub strength: u32,
    /// `runs × factors` levels in `0..levels`, row-major.
    pub data: Vec<u32>,
}

/// The orthogonal array of `construction` with `levels` levels, strength
/// `strength` and `factors` columns, in the documented row order.
///
/// # Errors
/// [`Error::Parameter`] for a strength the construction lacks, levels it
/// cannot use (the message names the nearest valid ones), more factors than
/// it gives, or an array too large to allocate.
pub fn design(
    construction: Construction,
    strength: u32,
    levels: u64,
    factors: usize,
) -> Result<Design, Error> {
    design_with(construction, strength, levels, factors, Cancel::NEVER)
}

/// As [`design`], polling `cancel` every [`ROWS_PER_POLL`] rows.
///
/// # Errors
/// As [`design`], and [`Error::Cancelled`].
pub fn design_with(
    construction: Construction,
    strength: u32,
    levels: u64,
    factors: usize,
    cancel: Cancel<'_>,
) -> Result<Design, Error> {
    check_strength(construction, strength)?;
    if !construction.levels_ok(levels) {
        let ok = |v| construction.levels_ok(v);
        let (lo, hi) = crate::gf::nearest(levels, ok);
        return Err(Error::param(
            "levels",
            format!(
                "{} needs levels {} (at most {}), got {levels}; {}",
                construction.as_str(),
                construction.levels_text(),
                construction.max_levels(),
                nearest_text(lo, hi)
            ),
        ));
    }
    let max = construction.max_factors(levels);
    if factors == 0 || factors as u64 > max {
        return Err(Error::param(
            "factors",
            format!(
                "{} with {levels} levels gives 1..={max} factors, got {factors}",
                construction.as_str()
            ),
        ));
    }
    let runs = construction
        .runs(levels, strength)
        .and_then(|r| usize::try_from(r).ok())
        .ok_or_else(|| too_big(construction, levels, strength))?;
    let len = runs
        .checked_mul(factors)
        .ok_or_else(|| too_big(construction, levels, strength))?;
    let what = || format!("an orthogonal array of {runs} runs × {factors} factors");
    let mut data: Vec<u32> = try_vec("levels", &what, len)?;
    data.resize(len, 0);
    let s = levels as u32;
    match construction {
        Construction::Bose => bose(
            &GaloisField::new("levels", levels)?,
            factors,
            &mut data,
            cancel,
        )?,
        Construction::Bush => bush(
            &GaloisField::new("levels", levels)?,
            strength,
            factors,
            &mut data,
            cancel,
        )?,
        Construction::BoseBush => bose_bush(
            &GaloisField::new("levels", 2 * levels)?,
            s,
            factors,
            &mut data,
            cancel,
        )?,
        Construction::AddelmanKempthorne => addelman_kempthorne(
            &GaloisField::new("levels", levels)?,
            factors,
            &mut data,
            cancel,
        )?,
    }
    cancel.check()?;
    let design = Design {
        runs,
        factors,
        levels: s,
        strength: strength.min(factors as u32),
        data,
    };
    let subsets = binomial(factors as u64, design.strength as u64);
    if subsets.saturating_mul(runs as u64) <= 1 << 26
        && !has_strength_with(&design, design.strength, cancel)?
    {
        return Err(Error::param(
            "levels",
            format!(
                "internal error: the {} array with {levels} levels failed its strength check",
                construction.as_str()
            ),
        ));
    }
    Ok(design)
}

fn too_big(c: Construction, levels: u64, t: u32) -> Error {
    Error::param(
        "levels",
        format!(
            "{} with {levels} levels and strength {t} has too many runs to allocate",
            c.as_str()
        ),
    )
}

fn binomial(n: u64, k: u64) -> u64 {
    let mut r: u64 = 1;
    for i in 0..k.min(n) {
        r = r.saturating_mul(n - i) / (i + 1);
    }
    r
}

/// Rows built between two cancellation polls (about a millisecond of work).
pub const ROWS_PER_POLL: usize = 1 << 14;

/// `Err(Error::Cancelled)` at every [`ROWS_PER_POLL`]-th row once asked.
#[inline]
fn poll(r: usize, cancel: Cancel<'_>) -> Result<(), Error> {
    if r.is_multiple_of(ROWS_PER_POLL) {
        cancel.check()
    } else {
        Ok(())
    }
}

fn bose(f: &GaloisField, factors: usize, out: &mut [u32], cancel: Cancel<'_>) -> Result<(), Error> {
    let q = f.order();
    for (r, row) in out.chunks_exact_mut(factors).enumerate() {
        poll(r, cancel)?;
        let (i, j) = (r as u32 / q, r as u32 % q);
        for (c, x) in row.iter_mut().enumerate() {
            *x = match c {
                0 => i,
                1 => j,
                _ => f.add(i, f.mul(c as u32 - 1, j)),
            };
        }
    }
    Ok(())
}

fn bush(
    f: &GaloisField,
    t: u32,
    factors: usize,
    out: &mut [u32],
    cancel: Cancel<'_>,
) -> Result<(), Error> {
    // Row r = a_0 + q·r', so a(c) = a_0 + c·a'(c), where a' (coefficients
    // a_1..a_{t-1}) is row r' < r: one multiply-add per entry (Horner by rows).
    let q = f.order() as usize;
    let lead = q.pow(t - 1);
    let runs = out.len() / factors;
    for r in 0..runs {
        poll(r, cancel)?;
        let (a0, parent) = ((r % q) as u32, r / q);
        for c in 0..factors {
            out[r * factors + c] = if c == q {
                (r / lead) as u32
            } else {
                f.add(a0, f.mul(c as u32, out[parent * factors + c]))
            };
        }
    }
    Ok(())
}

fn bose_bush(
    f: &GaloisField,
    s: u32,
    factors: usize,
    out: &mut [u32],
    cancel: Cancel<'_>,
) -> Result<(), Error> {
    // f = GF(2s); φ keeps the low r bits (drops the top coefficient), an
    // additive map onto GF(s) = (Z_2^r, ⊕).
    for (r, row) in out.chunks_exact_mut(factors).enumerate() {
        poll(r, cancel)?;
        let (i, l) = (r as u32 / s, r as u32 % s);
        for (c, x) in row.iter_mut().enumerate() {
            *x = if c as u32 == 2 * s {
                i % s
            } else {
                (f.mul(i, c as u32) % s) ^ l
            };
        }
    }
    Ok(())
}

fn addelman_kempthorne(
    f: &GaloisField,
    factors: usize,
    out: &mut [u32],
    cancel: Cancel<'_>,
) -> Result<(), Error> {
    let q = f.order();
    // κ: the first non-square (q odd, so half the non-zero elements are squares).
    let mut square = vec![false; q as usize];
    for a in 0..q {
        square[f.mul(a, a) as usize] = true;
    }
    let kappa = (1..q).find(|&a| !square[a as usize]).unwrap_or(1);
    let four = f.from_int(4);
    let num = f.add(kappa, f.neg(1)); // κ − 1
    let inv4 = f.inv(four);
    let b: Vec<u32> = (0..q)
        .map(|m| f.mul(num, f.inv(f.mul(f.mul(kappa, four), m))))
        .collect();
    let k: Vec<u32> = (0..q).map(|m| f.mul(kappa, m)).collect();
    let c: Vec<u32> = (0..q)
        .map(|m| f.mul(f.mul(f.mul(m, m), num), inv4))
        .collect();
    let qq = (q * q) as usize;
    for (r, row) in out.chunks_exact_mut(factors).enumerate() {
        poll(r, cancel)?;
        let second = r >= qq;
        let rr = (r % qq) as u32;
        let (i, j) = (rr / q, rr % q);
        let sq = f.mul(i, i);
        let ksq = f.mul(kappa, sq);
        for (col, x) in row.iter_mut().enumerate() {
            let col = col as u32;
            *x = if col == 0 {
                j
            } else if col < q {
                let m = col;
                let v = f.add(i, f.mul(m, j));
                if second {
                    f.add(v, b[m as usize])
                } else {
                    v
                }
            } else if col < 2 * q {
                let m = col - q;
                if !second {
                    f.add(f.add(j, f.mul(m, i)), sq)
                } else if m == 0 {
                    f.add(ksq, j)
                } else {
                    f.add(f.add(f.add(j, ksq), f.mul(i, k[m as usize])), c[m as usize])
                }
            } else {
                i
            };
        }
    }
    Ok(())
}

/// Whether every `t`-subset of the design's columns holds every level tuple
/// equally often (counted).
pub fn has_strength(d: &Design, t: u32) -> bool {
    has_strength_with(d, t, Cancel::NEVER).unwrap_or(false)
}

/// [`has_strength`], polling `cancel` every [`ROWS_PER_POLL`] rows.
///
/// # Errors
/// [`Error::Cancelled`].
pub fn has_strength_with(d: &Design, t: u32, cancel: Cancel<'_>) -> Result<bool, Error> {
    let t = t as usize;
    if t == 0 {
        return Ok(true);
    }
    if t > d.factors {
        return Ok(false);
    }
    let s = d.levels as usize;
    let Some(cells) = s.checked_pow(t as u32) else {
        return Ok(false);
    };
    if !d.runs.is_multiple_of(cells) {
        return Ok(false);
    }
    let lambda = d.runs / cells;
    let mut count = vec![0usize; cells];
    let mut cols: Vec<usize> = (0..t).collect();
    loop {
        count.iter_mut().for_each(|c| *c = 0);
        for (r, row) in d.data.chunks_exact(d.factors).enumerate() {
            poll(r, cancel)?;
            let cell = cols
                .iter()
                .fold(0usize, |acc, &c| acc * s + row[c] as usize);
            count[cell] += 1;
        }
        if count.iter().any(|&c| c != lambda) {
            return Ok(false);
        }
        // Next t-subset in lexicographic order.
        let mut i = t;
        while i > 0 && cols[i - 1] == d.factors - t + i - 1 {
            i -= 1;
        }
        if i == 0 {
            return Ok(true);
        }
        cols[i - 1] += 1;
        for j in i..t {
            cols[j] = cols[j - 1] + 1;
        }
    }
}

/// Replaces each column's levels by a seeded random permutation of them
/// (column c uses `seed`'s [`Stream::Axis`] index c); the strength is kept.
pub fn permute_levels(d: &mut Design, seed: Seed) {
    // Cannot fail without a cancel flag.
    let _ = permute_levels_with(d, seed, Cancel::NEVER);
}

/// [`permute_levels`], in parallel over blocks of [`ROWS_PER_POLL`] rows,
/// polling `cancel` per block (the same output on any thread count: the
/// permutations are drawn first, one stream per column).
///
/// # Errors
/// [`Error::Cancelled`].
pub fn permute_levels_with(d: &mut Design, seed: Seed, cancel: Cancel<'_>) -> Result<(), Error> {
    let s = d.levels as usize;
    let factors = d.factors;
    let perms: Vec<Vec<usize>> = (0..factors)
        .map(|c| shuffled(&mut seed.rng(Stream::Axis, c as u64), s, cancel))
        .collect::<Result<_, _>>()?;
    d.data
        .par_chunks_mut(factors * ROWS_PER_POLL)
        .try_for_each(|block| {
            cancel.check()?;
            for row in block.chunks_exact_mut(factors) {
                for (x, perm) in row.iter_mut().zip(&perms) {
                    *x = perm[*x as usize] as u32;
                }
            }
            Ok(())
        })
}

fn shuffled(rng: &mut Pcg64Mcg, n: usize, cancel: Cancel<'_>) -> Result<Vec<usize>, Error> {
    let mut p: Vec<usize> = (0..n).collect();
    shuffle(rng, &mut p, cancel)?;
    Ok(p)
}

/// Fisher–Yates, polling `cancel` every [`ROWS_PER_POLL`] swaps (the
/// sub-strata of 3^15 rows are shuffles of 4.8 million: 0.6 s unpolled).
fn shuffle(rng: &mut Pcg64Mcg, p: &mut [usize], cancel: Cancel<'_>) -> Result<(), Error> {
    for i in (1..p.len()).rev() {
        poll(i, cancel)?;
        let j = next_below(rng, i as u64 + 1) as usize;
        p.swap(i, j);
    }
    Ok(())
}

/// Where a point lies inside its stratum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Offset {
    /// The stratum's centre.
    Centered,
    /// Uniform in the stratum.
    Jittered,
    /// Each stratum split into N/s sub-strata, one per row holding that
    /// level, in an independent random order per column and level: every 1-D
    /// projection is a Latin hypercube of N strata (Tang 1993; Jarosz et al. 2019).
    MultiJittered,
    /// As [`Offset::MultiJittered`] with one sub-stratum order per column,
    /// shared by all its levels (Kensler 2013's correlation).
    CorrelatedMultiJittered,
}

impl Offset {
    /// The option token.
    pub fn as_str(self) -> &'static str {
        match self {
            Offset::Centered => "centered",
            Offset::Jittered => "jittered",
            Offset::MultiJittered => "multi_jittered",
            Offset::CorrelatedMultiJittered => "correlated_multi_jittered",
        }
    }

    /// Parses an option token.
    ///
    /// # Errors
    /// [`Error::Parameter`] (`offset`) for an unknown token.
    pub fn parse(s: &str) -> Result<Self, Error> {
        [
            Offset::Centered,
            Offset::Jittered,
            Offset::MultiJittered,
            Offset::CorrelatedMultiJittered,
        ]
        .into_iter()
        .find(|o| o.as_str() == s)
        .ok_or_else(|| {
            Error::param(
                "offset",
                format!(
                    "{s:?} is not one of centered, jittered, multi_jittered, correlated_multi_jittered"
                ),
            )
        })
    }
}

/// Points from an integer design: row i, column c at level a becomes
/// `(a + u)/s` (centred or jittered) or `(a·m + π(rank) + u)/N` with m = N/s
/// (multi-jittered), where rank is the row's index among the rows holding
/// level a in column c. Column c draws from `seed`'s [`Stream::Block`] and
/// [`Stream::Selection`] streams at index c, so the output is independent of
/// the thread count.
///
/// # Errors
/// [`Error::Parameter`] (`n`) when the points cannot be allocated.
pub fn points_from_design(d: &Design, offset: Offset, seed: Seed) -> Result<PointSet, Error> {
    points_with(d, offset, offset != Offset::Centered, true, seed)
}

/// [`points_from_design`], with `jitter = false` putting each point at the
/// centre of its (sub-)stratum and `shuffle = false` giving the rows holding
/// a level its sub-strata in row order (no randomness at all when both are off).
pub(crate) fn points_with(
    d: &Design,
    offset: Offset,
    jitter: bool,
    shuffle_sub: bool,
    seed: Seed,
) -> Result<PointSet, Error> {
    points_with_cancel(d, offset, jitter, shuffle_sub, seed, Cancel::NEVER)
}

/// [`points_with`], polling `cancel` every [`ROWS_PER_POLL`] rows of each column.
fn points_with_cancel(
    d: &Design,
    offset: Offset,
    jitter: bool,
    shuffle_sub: bool,
    seed: Seed,
    cancel: Cancel<'_>,
) -> Result<PointSet, Error> {
    let (n, dim, s) = (d.runs, d.factors, d.levels as usize);
    let mut data = super::alloc(n, dim)?;
    let what = || format!("n = {n} points of dim {dim}");
    let mut cols: Vec<Vec<f64>> = try_vec("n", &what, dim)?;
    for _ in 0..dim {
        let mut v: Vec<f64> = try_vec("n", &what, n)?;
        v.resize(n, 0.0);
        cols.push(v);
    }
    let m = n / s.max(1);
    cols.par_iter_mut().enumerate().try_for_each(|(c, col)| {
        let mut jit = seed.rng(Stream::Block, c as u64);
        let mut u = || if jitter { next_f64(&mut jit) } else { 0.5 };
        match offset {
            Offset::Centered | Offset::Jittered => {
                for (r, (x, row)) in col.iter_mut().zip(d.data.chunks_exact(dim)).enumerate() {
                    poll(r, cancel)?;
                    *x = ((row[c] as f64 + u()) / s as f64).min(ONE_MINUS_EPSILON);
                }
            }
            Offset::MultiJittered | Offset::CorrelatedMultiJittered => {
                let mut sel = seed.rng(Stream::Selection, c as u64);
                // perm[a·m + rank]: sub-stratum of the rank-th row at level a.
                let mut perm: Vec<usize> = Vec::with_capacity(n);
                if !shuffle_sub {
                    for _ in 0..s {
                        perm.extend(0..m);
                    }
                } else if offset == Offset::CorrelatedMultiJittered {
                    let shared = shuffled(&mut sel, m, cancel)?;
                    for _ in 0..s {
                        perm.extend_from_slice(&shared);
                    }
                } else {
                    for _ in 0..s {
                        let start = perm.len();
                        perm.extend(0..m);
                        shuffle(&mut sel, &mut perm[start..], cancel)?;
                    }
                }
                cancel.check()?;
                let mut rank = vec![0usize; s];
                for (r, (x, row)) in col.iter_mut().zip(d.data.chunks_exact(dim)).enumerate() {
                    poll(r, cancel)?;
                    let a = row[c] as usize;
                    let sub = perm[a * m + rank[a]];
                    rank[a] += 1;
                    *x = (((a * m + sub) as f64 + u()) / n as f64).min(ONE_MINUS_EPSILON);
                }
            }
        }
        Ok::<(), Error>(())
    })?;
    data.par_chunks_mut(dim * ROWS_PER_POLL)
        .enumerate()
        .try_for_each(|(b, block)| {
            cancel.check()?;
            let first = b * ROWS_PER_POLL;
            for (i, row) in block.chunks_exact_mut(dim).enumerate() {
                for (x, col) in row.iter_mut().zip(&cols) {
                    *x = col[first + i];
                }
            }
            Ok::<(), Error>(())
        })?;
    Ok(PointSet {
        data,
        dim,
        domain: Domain::UnitCube,
    })
}

/// Orthogonal-array sampling (Jarosz et al. 2019): the rows of an
/// OA(N, dim, s, t) as points, stratified on the s^t grid in every t
/// coordinates, with per-column random level permutations and offsets
/// inside each stratum.
///
/// `sample(n)` needs an n the construction gives with at least `dim`
/// factors (Bose q², Bush q^t, Bose–Bush and Addelman–Kempthorne 2q²);
/// other n are refused with the nearest valid sizes.
///
/// # Errors
/// [`Error::Dim`], [`Error::Parameter`] for the strength or n.
///
/// # References
/// See the [module documentation](self).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OrthogonalArray {
    dim: usize,
    construction: Construction,
    strength: u32,
    offset: Offset,
    permute: bool,
    seed: Seed,
}

impl OrthogonalArray {
    /// OA sampling in `dim` dimensions; `permute` applies the random level
    /// permutations and the random offsets (without it the points are
    /// deterministic: each at the centre of its stratum, or of its
    /// sub-stratum for the multi-jittered offsets, sub-strata in row order).
    ///
    /// # Errors
    /// [`Error::Dim`] for `dim` outside 1..=[`MAX_FACTORS`];
    /// [`Error::Parameter`] for a strength the construction lacks.
    pub fn new(
        dim: usize,
        construction: Construction,
        strength: u32,
        offset: Offset,
        permute: bool,
        seed: Seed,
    ) -> Result<Self, Error> {
        check_dim("orthogonal_array", dim, MAX_FACTORS)?;
        check_strength(construction, strength)?;
        Ok(Self {
            dim,
            construction,
            strength,
            offset,
            permute,
            seed,
        })
    }

    fn levels_fit(&self, s: u64) -> bool {
        self.construction.levels_ok(s) && self.construction.max_factors(s) >= self.dim as u64
    }

    /// The number of levels s with `n` runs, or an error naming the valid sizes.
    ///
    /// # Errors
    /// [`Error::Parameter`] (`n`) when no allowed s gives n runs.
    pub fn levels_for(&self, n: usize) -> Result<u64, Error> {
        let (c, t) = (self.construction, self.strength);
        let size = |s: u64| c.runs(s, t);
        let max_s = c.max_levels();
        let mut s = 2u64;
        let mut below = None;
        let mut above = None;
        let mut first = Vec::new();
        while s <= max_s {
            if self.levels_fit(s) {
                let Some(r) = size(s) else { break };
                if first.len() < 5 {
                    first.push(r.to_string());
                }
                if r == n as u64 {
                    return Ok(s);
                }
                if r < n as u64 {
                    below = Some(r);
                } else {
                    above = above.or(Some(r));
                    if first.len() >= 5 {
                        break;
                    }
                }
            }
            s += 1;
        }
        let valid = if first.is_empty() {
            "none fit".to_owned()
        } else {
            format!("{}, …", first.join(", "))
        };
        Err(Error::param(
            "n",
            format!(
                "orthogonal_array ({}, strength {t}, dim {}) needs {} with q {} and {} ≥ dim: {valid}; {n} is not, {}",
                c.as_str(),
                self.dim,
                c.size_text(t),
                c.levels_text(),
                match c {
                    Construction::Bose | Construction::Bush => "q + 1",
                    _ => "2q + 1",
                },
                nearest_text(below, above)
            ),
        ))
    }
}

impl Sampler for OrthogonalArray {
    fn dim(&self) -> usize {
        self.dim
    }
    fn name(&self) -> &'static str {
        "orthogonal_array"
    }
    fn sample(&self, n: usize) -> Result<PointSet, Error> {
        self.sample_with(n, Cancel::NEVER)
    }
}

impl OrthogonalArray {
    /// [`Sampler::sample`], polling `cancel` while the array is built and
    /// turned into points (every [`ROWS_PER_POLL`] rows).
    ///
    /// # Errors
    /// As [`Sampler::sample`], and [`Error::Cancelled`].
    pub fn sample_with(&self, n: usize, cancel: Cancel<'_>) -> Result<PointSet, Error> {
        if n == 0 {
            return Ok(PointSet {
                data: Vec::new(),
                dim: self.dim,
                domain: Domain::UnitCube,
            });
        }
        let s = self.levels_for(n)?;
        let mut d = design_with(self.construction, self.strength, s, self.dim, cancel)?;
        if !self.permute {
            // No randomisation: the array's own levels, sub-strata in row
            // order, every point at the centre of its (sub-)stratum.
            return points_with_cancel(&d, self.offset, false, false, self.seed, cancel);
        }
        permute_levels_with(&mut d, self.seed, cancel)?;
        let jitter = self.offset != Offset::Centered;
        points_with_cancel(&d, self.offset, jitter, true, self.seed, cancel)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bose_3_literal_rows() {
        let d = design(Construction::Bose, 2, 3, 4).unwrap();
        let rows: Vec<String> = d
            .data
            .chunks(4)
            .map(|r| r.iter().map(|x| x.to_string()).collect())
            .collect();
        assert_eq!(
            rows,
            ["0000", "0112", "0221", "1011", "1120", "1202", "2022", "2101", "2210"]
        );
    }

    #[test]
    fn every_construction_has_its_strength() {
        for q in [2u64, 3, 4, 5, 7, 8, 9] {
            let d = design(Construction::Bose, 2, q, q as usize + 1).unwrap();
            assert!(has_strength(&d, 2), "bose {q}");
            for t in [2u32, 3, 4] {
                let k = (q as usize + 1).max(t as usize);
                let k = k.min(q as usize + 1);
                let d = design(Construction::Bush, t, q, k).unwrap();
                assert!(has_strength(&d, t.min(k as u32)), "bush {q} {t}");
            }
        }
        for s in [2u64, 4, 8] {
            let d = design(Construction::BoseBush, 2, s, 2 * s as usize + 1).unwrap();
            assert_eq!(d.runs, 2 * (s * s) as usize);
            assert!(has_strength(&d, 2), "bose_bush {s}");
        }
        for q in [3u64, 5, 7, 9, 11, 25, 27] {
            let d = design(Construction::AddelmanKempthorne, 2, q, 2 * q as usize + 1).unwrap();
            assert!(has_strength(&d, 2), "ak {q}");
        }
    }

    #[test]
    fn strength_check_catches_a_broken_array() {
        let mut d = design(Construction::Bose, 2, 5, 6).unwrap();
        assert!(!has_strength(&d, 3));
        d.data[7] = (d.data[7] + 1) % 5;
        assert!(!has_strength(&d, 2));
    }

    #[test]
    fn bad_arguments_are_errors() {
        let e = design(Construction::Bose, 2, 6, 3).unwrap_err().to_string();
        assert!(e.contains("5 and 7"), "{e}");
        let e = design(Construction::BoseBush, 2, 6, 3)
            .unwrap_err()
            .to_string();
        assert!(e.contains("power of 2") && e.contains("4 and 8"), "{e}");
        let e = design(Construction::AddelmanKempthorne, 2, 4, 3)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("odd prime power") && e.contains("3 and 5"),
            "{e}"
        );
        assert!(design(Construction::Bose, 3, 5, 3).is_err());
        assert!(design(Construction::Bose, 2, 5, 7).is_err());
        assert!(design(Construction::Bush, 1, 5, 3).is_err());
        let oa = OrthogonalArray::new(
            4,
            Construction::Bose,
            2,
            Offset::MultiJittered,
            true,
            Seed(1),
        )
        .unwrap();
        let e = oa.sample(10).unwrap_err().to_string();
        assert!(
            e.contains("9 and 16") && e.contains("9, 16, 25, 49, 64"),
            "{e}"
        );
        assert_eq!(oa.sample(49).unwrap().data.len(), 49 * 4);
    }

    #[test]
    fn multi_jittered_is_latin_in_every_axis() {
        for (c, t, n) in [
            (Construction::Bose, 2, 49),
            (Construction::Bush, 3, 125),
            (Construction::BoseBush, 2, 32),
            (Construction::AddelmanKempthorne, 2, 50),
        ] {
            for off in [Offset::MultiJittered, Offset::CorrelatedMultiJittered] {
                let oa = OrthogonalArray::new(5, c, t, off, true, Seed(3)).unwrap();
                let p = oa.sample(n).unwrap();
                for a in 0..5 {
                    let mut seen = vec![false; n];
                    for i in 0..n {
                        seen[(p.data[i * 5 + a] * n as f64) as usize] = true;
                    }
                    assert!(seen.iter().all(|&s| s), "{c:?} {off:?} axis {a}");
                }
            }
        }
    }
}
