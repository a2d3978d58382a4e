//! Whole-set samplers: the points depend on `n` (no random access).

mod cascaded_sobol;
mod ccvt;
mod fattal;
mod forced_random;
mod fpo;
mod gaussian_blue_noise;
mod grid;
mod hammersley;
mod latin_hypercube;
mod ldbn;
mod lloyd;
mod multi_jitter;
pub mod orthogonal_array;
mod pairs;
mod pmj;
mod pmj02bn;
mod poisson_disk;
pub mod poisson_parallel;
mod rank1_lattice;
mod sample_elimination;
mod sample_lloyd;
mod step_blue_noise;
mod stratified;
mod void_and_cluster;
mod white_noise;

pub use cascaded_sobol::{
    cascaded_sobol, cascaded_sobol_columns, CascadedSobol, CASCADED_SOBOL_MAX_DIM,
    CASCADED_SOBOL_SCRAMBLES,
};
pub use ccvt::{Ccvt, CcvtReport, CcvtState};
pub use fattal::{Fattal, FattalReport, FattalState};
pub use forced_random::{pixel_of_rank, ForcedRandom, FORCED_RANDOM_MAX_POINTS};
pub use fpo::{Fpo, FpoReport, FpoState};
pub use gaussian_blue_noise::{GaussianBlueNoise, GaussianBlueNoiseReport, GaussianBlueNoiseState};
pub use grid::Grid;
pub use hammersley::Hammersley;
pub use latin_hypercube::LatinHypercube;
pub use ldbn::{ldbn_tables, Ldbn, LdbnTarget, LDBN_MAX_POINTS};
pub(crate) use lloyd::triangulate_cancellable;
pub use lloyd::{centroids as voronoi_centroids, Lloyd, LloydReport, LloydState};
pub use multi_jitter::{grid_shape, CorrelatedMultiJittered, MultiJittered};
pub use orthogonal_array::{Construction, Design, Offset, OrthogonalArray};
pub use pmj::{Pmj02, PMJ_MAX_POINTS};
pub use pmj02bn::{
    Pmj02bn, PMJ02BN_DEPTH, PMJ02BN_DESIGN_POINTS, PMJ02BN_ITERATIONS, PMJ02BN_SIGMA,
};
pub use poisson_disk::{
    PoissonDisk, PoissonMethod, PoissonRadius, BRIDSON_AUTO_START_RHO_2D, PARALLEL_AUTO_START_RHO,
    POISSON_AUTO_START_RHO, POISSON_MAX_CELLS,
};
pub use rank1_lattice::{fibonacci_numbers, FibonacciLattice, Rank1Lattice};
pub use sample_elimination::SampleElimination;
pub use sample_lloyd::{SampleLloyd, SampleLloydReport, SampleLloydState};
pub use step_blue_noise::{step_pcf, StepBlueNoise, StepBlueNoiseReport, StepBlueNoiseState};
pub use stratified::Stratified;
pub use void_and_cluster::{
    void_and_cluster, void_and_cluster_memory_bytes, VOID_AND_CLUSTER_MAX_SIZE,
};
pub use white_noise::WhiteNoise;

use crate::error::Error;

/// Allocates `n × dim` zeros through the one checked helper,
/// [`crate::sampler::alloc_points`] (capped at
/// [`crate::sampler::MAX_ALLOC_BYTES`], fallible below it).
pub(crate) fn alloc(n: usize, dim: usize) -> Result<Vec<f64>, Error> {
    crate::sampler::alloc_points(n, dim)
}

/// The integer k with k^dim = n, if there is one.
pub(crate) fn exact_root(n: usize, dim: usize) -> Option<usize> {
    if n == 0 {
        return Some(0);
    }
    let guess = (n as f64).powf(1.0 / dim as f64).round() as usize;
    (guess.saturating_sub(1)..=guess.saturating_add(1))
        .find(|&k| k > 0 && k.checked_pow(dim as u32) == Some(n))
}

/// Error for an `n` that is not a perfect `dim`-th power, naming the nearest valid sizes.
pub(crate) fn not_a_power(sampler: &str, n: usize, dim: usize) -> Error {
    let pow = |k: usize| k.checked_pow(dim as u32);
    // k = ⌊n^{1/dim}⌋ exactly: the float guess corrected in integers.
    let mut k = ((n as f64).powf(1.0 / dim as f64).floor() as usize).max(1);
    while k > 1 && pow(k).is_none_or(|p| p > n) {
        k -= 1;
    }
    while k.checked_add(1).and_then(pow).is_some_and(|p| p <= n) {
        k += 1;
    }
    let lo = pow(k).unwrap_or(1);
    let nearest = match k.checked_add(1).and_then(pow) {
        Some(hi) => format!("nearest are {lo} and {hi}"),
        None => format!("nearest is {lo} ({}^{dim} does not fit in 64 bits)", k + 1),
    };
    Error::param(
        "n",
        format!("{sampler} needs n = k^{dim} points (one per cell of a k^{dim} grid); {n} is not, {nearest}"),
    )
}
