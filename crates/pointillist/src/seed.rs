//! Seeds, stream derivation and the pinned PRNG.
//!
//! Every random choice in pointillist comes from a [`Seed`] split by purpose
//! ([`Stream`]) and index with one mixing function, [`Seed::derive`]. Nothing
//! is ever seeded from time, thread id or a shared generator.

use rand_core::Rng;
use rand_pcg::Pcg64Mcg;

/// The one seed type: a 64-bit key identifying a randomisation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Seed(pub u64);

/// The purposes a seed is split for; two purposes can never collide.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u64)]
pub enum Stream {
    /// Per-coordinate keys of a scrambler.
    Axis = 1,
    /// Independent re-randomisations of one sampler.
    Replicate = 2,
    /// Burley's nested uniform shuffle of the index.
    IndexShuffle = 3,
    /// A digital shift applied after a linear scramble.
    Shift = 4,
    /// A block of points of a whole-set sampler (splitting by index range).
    Block = 5,
    /// Random matrices (LMS).
    Matrix = 6,
    /// The starting configuration of an iterative sampler (or a dither
    /// mask's initial pattern).
    Start = 7,
    /// Per-step randomness of an iterative sampler (proposals, probes, slice
    /// directions), indexed by the step and a sub-index.
    Iteration = 8,
    /// Choosing a subset of a set (Poisson disk's exact-n subset, resampling).
    Selection = 9,
    /// Float-level Cranley–Patterson rotations and toroidal shifts.
    Rotation = 10,
    /// Samples of a target density (CCVT's discretisation, NESOTS pools).
    Target = 11,
    /// Random directions or centres of a metric (sliced Wasserstein, caps).
    Directions = 12,
}

/// Multiplier of the golden ratio, 2^64 / φ, used to spread stream tags.
const GOLDEN_GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// The SplitMix64 finaliser (Steele, Lea, Flood 2014), a bijective 64-bit mixer.
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Seed {
    /// Derives the child seed for `(stream, index)`.
    ///
    /// Two rounds of SplitMix64 over the parent, the stream tag and the index;
    /// children of different streams or indices are unrelated.
    pub fn derive(self, stream: Stream, index: u64) -> Seed {
        let a = mix64(self.0 ^ (stream as u64).wrapping_mul(GOLDEN_GAMMA));
        Seed(mix64(a ^ mix64(index.wrapping_add(GOLDEN_GAMMA))))
    }

    /// The pinned PRNG (`Pcg64Mcg`) for one stream and index.
    pub fn rng(self, stream: Stream, index: u64) -> Pcg64Mcg {
        Pcg64Mcg::new(self.rng_state(stream, index))
    }

    /// The starting state of [`Seed::rng`]'s generator, for kernels that
    /// step the same generator themselves (in batches).
    pub(crate) fn rng_state(self, stream: Stream, index: u64) -> u128 {
        let s = self.derive(stream, index).0;
        ((mix64(s) as u128) << 64) | (s as u128) | 1
    }

    /// The low 32 bits of the derived seed, for 32-bit scrambler keys.
    pub fn key32(self, stream: Stream, index: u64) -> u32 {
        self.derive(stream, index).0 as u32
    }
}

/// Converts 64 random bits to a uniform `f64` in [0, 1) (top 53 bits × 2⁻⁵³).
#[inline]
pub fn unit_f64(bits: u64) -> f64 {
    (bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A uniform `f64` in [0, 1) from the pinned generator.
#[inline]
pub fn next_f64(rng: &mut Pcg64Mcg) -> f64 {
    unit_f64(rng.next_u64())
}

/// A uniform integer in `0..bound` without modulo bias (Lemire 2019).
#[inline]
pub fn next_below(rng: &mut Pcg64Mcg, bound: u64) -> u64 {
    debug_assert!(bound > 0);
    let threshold = bound.wrapping_neg() % bound;
    loop {
        let m = (rng.next_u64() as u128) * (bound as u128);
        if (m as u64) >= threshold {
            return (m >> 64) as u64;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derive_separates_streams_and_indices() {
        let s = Seed(7);
        assert_ne!(s.derive(Stream::Axis, 0), s.derive(Stream::Replicate, 0));
        assert_ne!(s.derive(Stream::Axis, 0), s.derive(Stream::Axis, 1));
        assert_eq!(s.derive(Stream::Axis, 3), Seed(7).derive(Stream::Axis, 3));
    }

    #[test]
    fn unit_f64_never_one() {
        assert!(unit_f64(u64::MAX) < 1.0);
        assert_eq!(unit_f64(0), 0.0);
    }

    #[test]
    fn next_below_in_range() {
        let mut r = Seed(1).rng(Stream::Block, 0);
        for b in 1..50u64 {
            for _ in 0..50 {
                assert!(next_below(&mut r, b) < b);
            }
        }
    }
}
