//! pmj02bn: a progressive (0,2) sequence with blue noise, by an optimised
//! Owen tree over the Sobol' (0,2)-sequence.
//!
//! # Why not Christensen's best candidates
//!
//! Christensen, Kensler, Kilpatrick (2018, §6) draw each new point of pmj02
//! among candidates in the valid strata and keep the one farthest from the
//! points already placed ([`super::Pmj02`] with `candidates > 1` still does
//! that). With every prefix and every aligned block of 2^k points a
//! (0, k, 2)-net, the strata leave no choice: when point i of the block
//! [2^(k−1), 2^k) is placed, exactly one x and one y stratum of width 2^−k
//! are valid (measured in every placement), so the candidates differ only
//! by their jitter inside one 2^−k × 2^−k cell, and that jitter also fixes
//! the cells of the point's later relatives. Measured over 8 seeds at
//! n = 1024: mean ρ 0.117 with 10 candidates against 0.124 for pmj02, and
//! 14 % *more* power at |k| ≤ 8. The freedom that remains in a progressive
//! (0,2) sequence is the choice of Owen-scrambling flips (Helmer,
//! Christensen, Kensler 2021 show pmj02 is distributed as Owen-scrambled
//! Sobol'), and a greedy choice, point by point, cannot use it either: a
//! flip high in the tree moves many later points at once.
//!
//! # Method
//!
//! So pmj02bn optimises the flips jointly: the differentiable Owen
//! scrambling of Doignies et al. (2024) ([`crate::optimize::OwenOptimizer`])
//! descends the toroidal Gaussian blue-noise energy (σ = 0.6 mean spacings,
//! between the NN-oriented 0.35 and the low-frequency-oriented 1) of the
//! first [`PMJ02BN_DESIGN_POINTS`] points of the 2-D Sobol' (0,2)-sequence
//! over the tree's top [`PMJ02BN_DEPTH`] levels, seeded by the sampler's
//! seed, and rounds it to flips. The digits below are a seeded hash Owen
//! scrambling. Any Owen scrambling keeps the (0,2)-sequence, so every
//! prefix and every aligned block of 2^k points is a (0, k, 2)-net, for
//! every n up to 2^24, and `sample(n)` is a prefix of `sample(N)` for
//! N ≥ n (the tree does not depend on n). Beyond the design size the extra
//! points are still a (0,2)-sequence, with the blue noise of the first
//! 1024 only in their coarse digits.
//!
//! `Pmj02bn::new(seed)` is exactly
//! `OptimizedOwen(Sobol(2, scramble="none"), loss="gbn", depth=14,
//! iterations=96, sigma=0.6, learning_rate=0.1, rng=seed)` fitted to 1024
//! points (tested).
//!
//! Measured over 8 seeds at n = 1024 (pointillist.metrics): mean ρ about
//! 2× pmj02's, and about 2× less power in the ring 1 ≤ |k| ≤ 8.
//!
//! # References
//! 1. P. Christensen, A. Kensler, C. Kilpatrick (2018). Progressive
//!    multi-jittered sample sequences. Computer Graphics Forum 37(4):21–33.
//! 2. A. Helmer, P. Christensen, A. Kensler (2021). Stochastic generation of
//!    (t, s) sample sequences. EGSR (DL-only track).
//! 3. B. Doignies, D. Coeurjolly, N. Bonneel, J. Digne, J.-C. Iehl,
//!    V. Ostromoukhov (2024). Differentiable Owen Scrambling. ACM TOG 43(6):255.

use crate::cancel::Cancel;
use crate::error::Error;
use crate::iterative::{drive, Silent};
use crate::optimize::{BaseNet, OwenLoss, OwenOptimizer, OwenOptions};
use crate::points::{Domain, PointSet};
use crate::sampler::{alloc_points, Sampler, Sequence};
use crate::scramble::OwenFlips;
use crate::seed::Seed;
use crate::sequence::{sobol_columns, DigitalNetB2};
use std::sync::{Arc, Mutex};

use super::pmj::PMJ_MAX_POINTS;

/// Points whose blue-noise energy the tree is optimised for.
pub const PMJ02BN_DESIGN_POINTS: usize = 1024;
/// Optimised levels of the Owen tree (the digits below are hashed).
pub const PMJ02BN_DEPTH: u32 = 14;
/// Adam steps of the optimisation.
pub const PMJ02BN_ITERATIONS: u32 = 96;
/// Kernel width of the Gaussian blue-noise energy, in mean spacings.
pub const PMJ02BN_SIGMA: f64 = 0.6;

/// Fitted trees kept per process (the fit is a pure function of the seed,
/// so repeated calls with one seed, e.g. at several n, fit once). 64: a
/// convergence study cycles through its replicates' seeds at every n, and
/// with 8 kept a study of 32 replicates refitted every tree at every n (the
/// report spent 42 s there); a tree takes a few KiB.
const CACHE_SEEDS: usize = 64;

static CACHE: Mutex<Vec<(Seed, Arc<DigitalNetB2<OwenFlips>>)>> = Mutex::new(Vec::new());

/// Points filled between two polls of the [`Cancel`] flag.
const FILL_CHUNK: usize = 1 << 18;

/// pmj02bn: the 2-D Sobol' (0,2)-sequence under an Owen tree optimised for
/// blue noise (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Pmj02bn {
    seed: Seed,
}

impl Pmj02bn {
    /// pmj02bn with `seed`.
    pub fn new(seed: Seed) -> Self {
        Self { seed }
    }

    fn optimizer(&self) -> Result<OwenOptimizer, Error> {
        let net = BaseNet::new("pmj02bn", sobol_columns(2)?, 32)?;
        let options = OwenOptions {
            depth: PMJ02BN_DEPTH,
            iterations: PMJ02BN_ITERATIONS,
            learning_rate: 0.1,
            alpha_start: 8.0,
            alpha_end: 64.0,
            progressive: Vec::new(),
        };
        OwenOptimizer::new(
            net,
            OwenLoss::Gbn {
                sigma: PMJ02BN_SIGMA,
            },
            options,
            self.seed,
        )
    }

    /// The scrambled sequence: fitted, or the cached fit of this seed.
    fn sequence(&self, cancel: Cancel<'_>) -> Result<Arc<DigitalNetB2<OwenFlips>>, Error> {
        let cached = |c: &Vec<(Seed, Arc<DigitalNetB2<OwenFlips>>)>| {
            c.iter().find(|e| e.0 == self.seed).map(|e| e.1.clone())
        };
        if let Some(seq) = cached(&CACHE.lock().unwrap_or_else(|e| e.into_inner())) {
            return Ok(seq);
        }
        let opt = self.optimizer()?;
        let (_, report) = drive(&opt, PMJ02BN_DESIGN_POINTS, &mut Silent, cancel)?;
        let tree = report.tree.ok_or_else(|| {
            Error::param(
                "pmj02bn",
                "internal error: no optimised tree (please report)",
            )
        })?;
        let seq = Arc::new(opt.net().scrambled(&tree)?);
        let mut cache = CACHE.lock().unwrap_or_else(|e| e.into_inner());
        if cached(&cache).is_none() {
            if cache.len() >= CACHE_SEEDS {
                cache.remove(0);
            }
            cache.push((self.seed, seq.clone()));
        }
        Ok(seq)
    }

    /// As [`Sampler::sample`], polling `cancel` between optimisation steps
    /// and every 2^18 points of the fill.
    ///
    /// # Errors
    /// `n` above 2^24, and [`Error::Cancelled`].
    pub fn sample_with(&self, n: usize, cancel: Cancel<'_>) -> Result<PointSet, Error> {
        if n > PMJ_MAX_POINTS {
            return Err(Error::param(
                "n",
                format!("pmj02bn supports n <= 2^24, got {n}"),
            ));
        }
        if n == 0 {
            return Ok(PointSet::empty(2));
        }
        let seq = self.sequence(cancel)?;
        let mut data = alloc_points(n, 2)?;
        for (c, chunk) in data.chunks_mut(2 * FILL_CHUNK).enumerate() {
            cancel.check()?;
            seq.fill((c * FILL_CHUNK) as u64, chunk)?;
        }
        Ok(PointSet {
            data,
            dim: 2,
            domain: Domain::UnitCube,
        })
    }
}

impl Sampler for Pmj02bn {
    fn dim(&self) -> usize {
        2
    }
    fn name(&self) -> &'static str {
        "pmj02bn"
    }
    fn sample(&self, n: usize) -> Result<PointSet, Error> {
        self.sample_with(n, Cancel::NEVER)
    }
}
