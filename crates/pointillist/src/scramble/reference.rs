//! Slow, obviously correct scramblers, used as test oracles and for users
//! who want Owen scrambling from an explicit random tree.

use super::BinaryScrambler;
use crate::seed::{mix64, Seed, Stream};
use rand_core::Rng;

/// Exact Owen scrambling with an explicit random tree of flips.
///
/// The first `depth` levels of the binary digit tree (`2^depth − 1` nodes)
/// hold independent random flip bits drawn from the pinned PRNG; every node
/// below gets its own flip bit from a hash of its full path. Digit k of the
/// output is digit k of the input XOR the flip bit of the node reached by
/// the k preceding digits. This is Owen's definition verbatim, one digit at
/// a time, so it also serves as the oracle for [`super::Owen`].
///
/// # Limits
/// `depth <= 24` (a 2 MiB table per coordinate at the maximum).
///
/// # References
/// 1. A. B. Owen (1995). Randomly permuted (t,m,s)-nets and (t,s)-sequences.
///    LNS 106:299–317.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OwenTree {
    seed: Seed,
    depth: u32,
}

/// Largest tree depth stored explicitly.
pub const MAX_TREE_DEPTH: u32 = 24;

impl OwenTree {
    /// An exact Owen tree keyed by `seed`, explicit for the first `depth` digits.
    ///
    /// # Errors
    /// [`crate::Error::Parameter`] for `depth > 24`.
    pub fn new(seed: Seed, depth: u32) -> Result<Self, crate::Error> {
        if depth > MAX_TREE_DEPTH {
            return Err(crate::Error::param(
                "depth",
                format!("tree depth {depth} is above the maximum {MAX_TREE_DEPTH}"),
            ));
        }
        Ok(Self { seed, depth })
    }
}

/// Per-coordinate tree: explicit bits for the top levels, a key for the rest.
#[derive(Debug, Clone)]
pub struct OwenTreeAxis {
    bits: Vec<u64>,
    depth: u32,
    key: u64,
}

impl BinaryScrambler for OwenTree {
    type Axis = OwenTreeAxis;
    fn axis(&self, axis: usize, _columns: &mut [u32; 32]) -> OwenTreeAxis {
        let nodes = (1usize << self.depth) - 1;
        let mut rng = self.seed.rng(Stream::Axis, axis as u64);
        let bits = (0..nodes.div_ceil(64)).map(|_| rng.next_u64()).collect();
        OwenTreeAxis {
            bits,
            depth: self.depth,
            key: self.seed.derive(Stream::Axis, axis as u64).0,
        }
    }
    fn apply(t: &OwenTreeAxis, digits: u32) -> u32 {
        let mut out = 0u32;
        for level in 0..32u32 {
            // The node at `level` is named by the `level` digits above it.
            let path = if level == 0 {
                0
            } else {
                (digits >> (32 - level)) as u64
            };
            let flip = if level < t.depth {
                let node = ((1u64 << level) - 1 + path) as usize;
                (t.bits[node / 64] >> (node % 64)) & 1
            } else {
                mix64(t.key ^ mix64(((level as u64) << 32) | path)) & 1
            };
            let bit = (digits >> (31 - level)) & 1;
            out |= ((bit as u64 ^ flip) as u32) << (31 - level);
        }
        out
    }
}
