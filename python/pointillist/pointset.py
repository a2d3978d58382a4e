"""Whole-set samplers: the points depend on ``n`` (no random access)."""

from __future__ import annotations

import dataclasses
from typing import Any, Callable, Dict, Literal, Optional, Tuple
from typing import Sequence as Seq

import numpy as np

from pointillist import _core
from pointillist._rng import RngLike
from pointillist.errors import ParameterError
from pointillist.sampler import IterativeSampler, Report, Sampler, _as_int

__all__ = [
    "WhiteNoise",
    "Grid",
    "Stratified",
    "LatinHypercube",
    "Hammersley",
    "CascadedSobol",
    "Rank1Lattice",
    "Fibonacci",
    "MultiJittered",
    "CorrelatedMultiJittered",
    "Pmj02",
    "Pmj02bn",
    "PoissonDisk",
    "SampleElimination",
    "ForcedRandom",
    "Ldbn",
    "StepBlueNoise",
    "Fattal",
    "Ccvt",
    "Fpo",
    "Lloyd",
    "GaussianBlueNoise",
    "void_and_cluster",
    "SampleLloyd",
]


class WhiteNoise(Sampler):
    """Independent uniform points (plain Monte Carlo), seeded and thread-count independent.

    References
    ----------
    .. [1] N. Metropolis, S. Ulam (1949). J. Amer. Statist. Assoc. 44(247):335–341.
    """

    name = "white_noise"
    randomizations = ("random",)

    def __init__(self, dim: int, *, rng: RngLike = None) -> None:
        self.dim = _as_int("dim", dim)
        self._init_seed(rng, True)
        self._sample(0)
        self._freeze()

    def _params(self) -> Dict[str, Any]:
        return {"dim": self.dim}

    def _sample(self, n: int) -> np.ndarray:
        return _core.white_noise(self.dim, self.seed or 0, n)


class Grid(Sampler):
    """The regular grid of cell centres; ``n`` must be ``k**dim``."""

    name = "grid"

    def __init__(self, dim: int, *, rng: RngLike = None) -> None:
        self.dim = _as_int("dim", dim)
        self._init_seed(rng, False)
        self._sample(0)
        self._freeze()

    def _params(self) -> Dict[str, Any]:
        return {"dim": self.dim}

    def _sample(self, n: int) -> np.ndarray:
        return _core.grid(self.dim, n)


class Stratified(Sampler):
    """Jittered sampling: one uniform point per cell of a ``k**dim`` grid (``n = k**dim``).

    References
    ----------
    .. [1] R. L. Cook (1986). Stochastic sampling in computer graphics. ACM TOG 5(1):51–72.
    """

    name = "stratified"
    randomizations = ("random",)

    def __init__(self, dim: int, *, rng: RngLike = None) -> None:
        self.dim = _as_int("dim", dim)
        self._init_seed(rng, True)
        self._sample(0)
        self._freeze()

    def _params(self) -> Dict[str, Any]:
        return {"dim": self.dim}

    def _sample(self, n: int) -> np.ndarray:
        return _core.stratified(self.dim, self.seed or 0, n)


class LatinHypercube(Sampler):
    """Latin hypercube / N-rooks sampling: one point per row and column stratum.

    ``strength=2`` is the orthogonal-array-based Latin hypercube of SciPy's
    ``qmc.LatinHypercube(strength=2)`` (Tang 1993): n = p² with p prime and
    dim ≤ p + 1; every 1-D projection is a Latin hypercube of n strata and
    every 2-D projection is stratified on the p × p grid.

    Parameters
    ----------
    centered : bool
        Put each point at its stratum's centre instead of jittering it.
    strength : int
        1 (plain LHS) or 2 (OA-based LHS), in 1..=2.

    References
    ----------
    .. [1] M. D. McKay, R. J. Beckman, W. J. Conover (1979). Technometrics 21(2):239–245.
    .. [2] B. Tang (1993). Orthogonal array-based Latin hypercubes. JASA 88(424):1392–1397.
    """

    name = "latin_hypercube"
    randomizations = ("random",)

    def __init__(self, dim: int, *, centered: bool = False, strength: int = 1, rng: RngLike = None) -> None:
        self.dim = _as_int("dim", dim)
        self.centered = bool(centered)
        self.strength = _as_int("strength", strength)
        self._init_seed(rng, True)
        self._sample(0)
        self._freeze()

    def _params(self) -> Dict[str, Any]:
        if self.strength == 1:
            return {"dim": self.dim, "centered": self.centered}
        return {"dim": self.dim, "centered": self.centered, "strength": self.strength}

    def _sample(self, n: int) -> np.ndarray:
        if self.strength == 1:
            return _core.latin_hypercube(self.dim, self.seed or 0, self.centered, n)
        return _core.latin_hypercube_strength(self.dim, self.seed or 0, self.centered, self.strength, n)


class Hammersley(Sampler):
    """The Hammersley set (i/n, φ_b1(i), ...); radical-inverse bases default to the first primes.

    References
    ----------
    .. [1] J. M. Hammersley (1960). Ann. New York Acad. Sci. 86(3):844–874.
    """

    name = "hammersley"
    randomizations = tuple(_core.BASE_B_SCRAMBLES)

    def __init__(
        self,
        dim: int,
        *,
        bases: Optional[Seq[int]] = None,
        scramble: str = "none",
        rng: RngLike = None,
    ) -> None:
        self.dim = _as_int("dim", dim)
        if self.dim < 1:
            raise ParameterError(f"invalid dim: {self.dim} must be at least 1 for hammersley")
        self.bases = list(_core.primes(self.dim - 1)) if bases is None else [_as_int("base", b) for b in bases]
        if len(self.bases) != self.dim - 1:
            raise ParameterError(f"invalid bases: {len(self.bases)} bases for dim {self.dim} (need dim - 1)")
        if scramble not in self.randomizations:
            raise ParameterError(f"invalid scramble: {scramble!r} is not one of {', '.join(self.randomizations)}")
        self.scramble = scramble
        self._init_seed(rng, scramble != "none")
        self._sample(0)
        self._freeze()

    def _params(self) -> Dict[str, Any]:
        return {"dim": self.dim, "bases": self.bases, "scramble": self.scramble}

    def _sample(self, n: int) -> np.ndarray:
        if any(b < 0 for b in self.bases):
            raise ParameterError(f"invalid base: {min(self.bases)} is not a prime")
        return _core.hammersley(self.bases, self.scramble, self.seed or 0, n)


class CascadedSobol(Sampler):
    """Cascaded Sobol': each coordinate is a 1-D Sobol' net indexed by the digits of the previous one.

    Point i of ``n`` (``2**m ≥ n``): ``x_0 = C_0 · i`` (van der Corput) and
    ``x_{j+1} = C_{j+1} · floor(2**m x_j)``, with the optimised initial
    direction numbers of Paulin et al. Every coordinate is stratified and
    every consecutive pair ``(x_j, x_{j+1})`` is a (0, m, 2)-net for every
    m; ``n`` not a power of two gives the first n points of the 2**m net.

    Parameters
    ----------
    dim : int
        Number of coordinates. Range: 1..=1116
    scramble : {"owen", "digital_shift", "none"}
        Randomisation of the output digits (the cascade uses the plain
        digits, so scrambled pairs are still (0, m, 2)-nets); ``True`` is
        ``"owen"``, ``False`` is ``"none"``.
    rng : int, Generator, SeedSequence or None
        Seed of the randomisation.

    References
    ----------
    .. [1] L. Paulin, D. Coeurjolly, J.-C. Iehl, N. Bonneel, A. Keller,
       V. Ostromoukhov (2021). Cascaded Sobol' Sampling. ACM Trans. Graph.
       40(6):274 (SIGGRAPH Asia). doi:10.1145/3478513.3480482

    Examples
    --------
    >>> import pointillist
    >>> pointillist.CascadedSobol(2, scramble="none").sample(4).tolist()
    [[0.0, 0.0], [0.5, 0.75], [0.25, 0.5], [0.75, 0.25]]
    """

    name = "cascaded_sobol"
    max_dim = int(_core.CASCADED_SOBOL_MAX_DIM)
    randomizations = tuple(_core.CASCADED_SOBOL_SCRAMBLES)

    def __init__(
        self,
        dim: int,
        *,
        scramble: Literal["owen", "digital_shift", "none"] = "owen",
        rng: RngLike = None,
    ) -> None:
        self.dim = _as_int("dim", dim)
        self.scramble = str(scramble)
        self._init_seed(rng, self.scramble != "none")
        self._sample(0)
        self._freeze()

    def _params(self) -> Dict[str, Any]:
        return {"dim": self.dim, "scramble": self.scramble}

    def _sample(self, n: int) -> np.ndarray:
        return _core.cascaded_sobol(self.dim, self.scramble, self.seed or 0, n)


class Rank1Lattice(Sampler):
    """A rank-1 lattice frac(i·z/n), from a generating vector or Korobov's (1, a, a², ...).

    Parameters
    ----------
    dim : int
    generating_vector : sequence of int, optional
    korobov : int, optional
        Exactly one of ``generating_vector`` and ``korobov`` is required.
    randomize : {"none", "rotation"}
        Cranley–Patterson rotation (unbiased, does not keep nets).

    References
    ----------
    .. [1] I. H. Sloan, S. Joe (1994). Lattice Methods for Multiple Integration. OUP.
    .. [2] R. Cranley, T. N. L. Patterson (1976). SIAM J. Numer. Anal. 13(6):904–914.
    """

    name = "rank1_lattice"
    randomizations = ("none", "rotation")

    def __init__(
        self,
        dim: int,
        *,
        generating_vector: Optional[Seq[int]] = None,
        korobov: Optional[int] = None,
        randomize: Literal["none", "rotation"] = "none",
        rng: RngLike = None,
    ) -> None:
        self.dim = _as_int("dim", dim)
        self.generating_vector = None if generating_vector is None else [_as_int("z", z) for z in generating_vector]
        self.korobov = None if korobov is None else _as_int("korobov", korobov)
        if (self.generating_vector is None) == (self.korobov is None):
            raise ParameterError("invalid generating_vector: give exactly one of generating_vector=[...] or korobov=a")
        if self.generating_vector is not None:
            if len(self.generating_vector) != self.dim:
                raise ParameterError(
                    f"invalid generating_vector: {len(self.generating_vector)} entries for dim {self.dim}"
                )
            if any(z < 0 for z in self.generating_vector):
                raise ParameterError("invalid generating_vector: entries must be ≥ 0")
        if self.korobov is not None and self.korobov < 0:
            raise ParameterError(f"invalid korobov: {self.korobov} is negative")
        if randomize not in self.randomizations:
            raise ParameterError(f"invalid randomize: {randomize!r} is not one of none, rotation")
        self.randomize = randomize
        self._init_seed(rng, randomize != "none")
        self._sample(0)
        self._freeze()

    def _params(self) -> Dict[str, Any]:
        return {
            "dim": self.dim,
            "generating_vector": self.generating_vector,
            "korobov": self.korobov,
            "randomize": self.randomize,
        }

    def _sample(self, n: int) -> np.ndarray:
        return _core.rank1_lattice(self.generating_vector, self.korobov, self.dim, self.randomize, self.seed or 0, n)


class Fibonacci(Sampler):
    """The 2D Fibonacci lattice; ``n`` must be a Fibonacci number.

    References
    ----------
    .. [1] I. H. Sloan, S. Joe (1994). Lattice Methods for Multiple Integration. OUP.
    """

    name = "fibonacci"
    randomizations = ("none", "rotation")

    def __init__(self, dim: int = 2, *, randomize: Literal["none", "rotation"] = "none", rng: RngLike = None) -> None:
        self.dim = _as_int("dim", dim)
        if self.dim != 2:
            raise ParameterError(f"dim {self.dim} is outside 2..=2 for fibonacci")
        if randomize not in self.randomizations:
            raise ParameterError(f"invalid randomize: {randomize!r} is not one of none, rotation")
        self.randomize = randomize
        self._init_seed(rng, randomize != "none")
        self._freeze()

    def _params(self) -> Dict[str, Any]:
        return {"dim": self.dim, "randomize": self.randomize}

    def _sample(self, n: int) -> np.ndarray:
        return _core.fibonacci(self.randomize, self.seed or 0, n)


def _dim2(name: str, dim: int) -> int:
    d = _as_int("dim", dim)
    if d != 2:
        raise ParameterError(f"dim {d} is outside 2..=2 for {name}")
    return d


class _Seeded2D(Sampler):
    """A seeded 2D whole-set sampler whose only parameter is the seed."""

    randomizations = ("random",)

    def __init__(self, dim: int = 2, *, rng: RngLike = None) -> None:
        self.dim = _dim2(self.name, dim)
        self._init_seed(rng, True)
        self._freeze()

    def _params(self) -> Dict[str, Any]:
        return {"dim": self.dim}


class MultiJittered(_Seeded2D):
    """Multi-jittered 2D sampling: jittered on an m×k grid and N-rooks at once.

    ``m`` is the largest divisor of n with m ≤ √n. Sub-column and sub-row
    shuffles are independent per column and row.

    References
    ----------
    .. [1] K. Chiu, P. Shirley, C. Wang (1994). Multi-jittered sampling. Graphics Gems IV, 370–374.
    """

    name = "multi_jittered"
    randomizations = ("random",)
    _correlated = False

    def _sample(self, n: int) -> np.ndarray:
        return _core.multi_jittered(self._correlated, self.seed or 0, n)


class CorrelatedMultiJittered(MultiJittered):
    """Correlated multi-jittered 2D sampling: one shuffle shared by every column
    and one by every row, which lowers variance further.

    References
    ----------
    .. [1] A. Kensler (2013). Correlated multi-jittered sampling. Pixar Technical Memo 13-01.
    """

    name = "correlated_multi_jittered"
    _correlated = True


class Pmj02(_Seeded2D):
    """Progressive multi-jittered (0,2) sequence: every prefix and every aligned
    block of 2^k points is a (0, k, 2)-net; ``sample(n)`` is a prefix of
    ``sample(N)`` for N ≥ n.

    References
    ----------
    .. [1] P. Christensen, A. Kensler, C. Kilpatrick (2018). Progressive multi-jittered
       sample sequences. Computer Graphics Forum 37(4):21–33.
    .. [2] M. Pharr (2019). Efficient generation of points that satisfy two-dimensional
       elementary intervals. JCGT 8(1):56–68.
    """

    name = "pmj02"
    randomizations = ("random",)
    _candidates = 1

    def _sample(self, n: int) -> np.ndarray:
        return _core.pmj02(self._candidates, self.seed or 0, n)


class Pmj02bn(Pmj02):
    """pmj02 with blue noise: the Sobol' (0,2)-sequence under an Owen tree
    optimised for blue noise; every prefix and aligned block of 2^k points is
    still a (0, k, 2)-net and ``sample(n)`` a prefix of ``sample(N)``.

    Christensen et al.'s best candidates (farthest of 10 valid positions)
    gain nothing once every prefix and aligned block is a (0,2)-net: exactly
    one x and one y stratum is valid for each new point, so the candidates
    only move it inside one 1/n × 1/n cell (measured: mean ρ 0.117 against
    pmj02's 0.124 at n = 1024). The remaining freedom is the choice of
    Owen-scrambling flips (pmj02 is distributed as Owen-scrambled Sobol',
    Helmer et al. 2021), so the flips of the top 14 levels are chosen jointly
    by differentiable Owen scrambling (Doignies et al. 2024) descending the
    toroidal Gaussian blue-noise energy (σ = 0.6) of the first 1024 points,
    96 Adam steps, seeded by ``rng``; the same as
    ``OptimizedOwen(Sobol(2, scramble="none"), loss="gbn", depth=14,
    iterations=96, sigma=0.6, learning_rate=0.1, rng=seed).fit(1024)``.
    At n = 1024 (8 seeds) the mean minimum-distance ρ is about 2× pmj02's
    and the power at 1 ≤ |k| ≤ 8 about 2× lower. Beyond 1024 points the
    extra points keep the (0,2) structure but only the coarse blue noise: at
    n = 2048 the power at |k| ≤ 11 is 1.7× below pmj02's while the mean ρ is
    0.85× (``benchmarks/bench_pmj02bn.py``). The first call with a seed
    fits the tree (a few tenths of a second on one core, whatever n); the
    process keeps the trees of the last 64 seeds.

    References
    ----------
    .. [1] P. Christensen, A. Kensler, C. Kilpatrick (2018). Progressive multi-jittered
       sample sequences. Computer Graphics Forum 37(4):21–33.
    .. [2] A. Helmer, P. Christensen, A. Kensler (2021). Stochastic generation of (t, s)
       sample sequences. EGSR 2021.
    .. [3] B. Doignies, D. Coeurjolly, N. Bonneel, J. Digne, J.-C. Iehl, V. Ostromoukhov
       (2024). Differentiable Owen scrambling. ACM TOG 43(6):255.
    """

    name = "pmj02bn"
    _candidates = 10

    def _sample(self, n: int) -> np.ndarray:
        return _core.pmj02bn(self.seed or 0, n)


class PoissonDisk(Sampler):
    """Poisson-disk sampling in 1–8 dimensions, every pair at least a distance apart.

    Give ``rho`` (relative radius ρ ∈ (0, 1]: the distance is 2ρ·r_max(n), with
    r_max the densest-packing radius of Lagae–Dutré; 0.75 is typical) or an
    absolute ``radius``. ``sample(n)`` runs to saturation and keeps a seeded
    random n of the points, or raises when fewer than n fit.

    Parameters
    ----------
    rho, radius : float, optional
        At most one: ρ in (0, 1] (the minimum distance is 2ρ·r_max(n, d)) or an
        absolute minimum distance. Neither (the default): the radius is fitted
        to n, starting at ρ = 0.75 (Bridson in 2D: 0.725, where one run
        usually holds n points) and lowered until exactly n points fit
        (Bridson in 2D reaches ρ ≈ 0.73; every n and seed succeeds).
    method : {"bridson", "dart_throwing", "maximal", "parallel"}
        ``maximal`` (2D, Ebeida et al. 2011) leaves no point of the square
        farther than the radius from the set. ``parallel`` (dims 1–4; Wei 2008,
        Bowers et al. 2010) throws one dart per open grid cell a round from
        per-cell seeded streams, accepted in a random priority order, on all
        cores with the same output on any thread count; it is nearly maximal
        (ρ ≈ 0.76 in 2D, 0.78 in 3D), and its default radius starts at
        ρ = 0.75 (3D: 0.76), so the exact-n output keeps ρ ≥ 0.75. With the
        default radius a parallel run stops after the first round that holds
        n points (its later rounds would only add points the random subset
        drops), so that output is not saturated; explicit ``rho``/``radius``
        and ``fill()`` run to saturation.
    candidates : int
        Bridson's k, annulus candidates per active point (30).
    max_failures : int
        Dart throwing stops after this many consecutive rejections.
    toroidal : bool
        Distances on the unit torus (the default, as for every measure in
        pointillist); False keeps pairs apart across the square's edges only.

    References
    ----------
    .. [1] R. Bridson (2007). Fast Poisson disk sampling in arbitrary dimensions. SIGGRAPH sketches.
    .. [2] A. Lagae, P. Dutré (2008). A comparison of methods for generating Poisson disk
       distributions. Computer Graphics Forum 27(1):114–129.
    .. [3] M. S. Ebeida, A. Patney, S. A. Mitchell, A. Davidson, P. M. Knupp, J. D. Owens
       (2011). Efficient maximal Poisson-disk sampling. ACM TOG 30(4):49.
    .. [4] L.-Y. Wei (2008). Parallel Poisson disk sampling. ACM TOG 27(3):20.
    .. [5] J. Bowers, R. Wang, L.-Y. Wei, D. Maletz (2010). Parallel Poisson disk sampling
       with spectrum analysis on surfaces. ACM TOG 29(6):166.
    """

    name = "poisson_disk"
    randomizations = ("random",)

    def __init__(
        self,
        dim: int = 2,
        *,
        rho: Optional[float] = None,
        radius: Optional[float] = None,
        method: Literal["bridson", "dart_throwing", "maximal", "parallel"] = "bridson",
        candidates: int = 30,
        max_failures: int = 10000,
        toroidal: bool = True,
        rng: RngLike = None,
    ) -> None:
        self.dim = _as_int("dim", dim)
        self.rho = None if rho is None else float(rho)
        self.radius = None if radius is None else float(radius)
        self.method = method
        self.candidates = _as_int("candidates", candidates)
        self.max_failures = _as_int("max_failures", max_failures)
        self.toroidal = bool(toroidal)
        object.__setattr__(self, "domain", "torus" if self.toroidal else "unit_cube")
        self._init_seed(rng, True)
        self._sample(0)
        self._freeze()

    def _params(self) -> Dict[str, Any]:
        return {
            "dim": self.dim,
            "rho": self.rho,
            "radius": self.radius,
            "method": self.method,
            "candidates": self.candidates,
            "max_failures": self.max_failures,
            "toroidal": self.toroidal,
        }

    def _args(self) -> Tuple[int, Optional[float], Optional[float], str, int, int, bool, int]:
        return (
            self.dim,
            self.radius,
            self.rho,
            self.method,
            self.candidates,
            self.max_failures,
            self.toroidal,
            self.seed or 0,
        )

    def _sample(self, n: int) -> np.ndarray:
        return _core.poisson_disk(*self._args(), n)

    def fill(self) -> np.ndarray:
        """Every point of one saturated run at the absolute ``radius`` (count decided by the process)."""
        if self.radius is None:
            raise ParameterError("invalid radius: fill() needs an absolute radius (rho depends on n)")
        d, _, _, m, c, f, t, s = self._args()
        return _core.poisson_disk_fill(d, self.radius, m, c, f, t, s)


class SampleElimination(Sampler):
    """Poisson-disk-like sets of exactly n points by weighted sample elimination:
    ``factor · n`` uniform candidates, the most crowded removed one by one.

    Parameters
    ----------
    factor : float
        Candidates per output point (5 in the paper), in [1.5, 100].
    toroidal : bool
        Distances on the unit torus (the default, as for every measure in
        pointillist); False keeps pairs apart across the square's edges only.

    References
    ----------
    .. [1] C. Yuksel (2015). Sample elimination for generating Poisson disk sample sets.
       Computer Graphics Forum 34(2):25–32.
    """

    name = "sample_elimination"
    randomizations = ("random",)

    def __init__(self, dim: int = 2, *, factor: float = 5.0, toroidal: bool = True, rng: RngLike = None) -> None:
        self.dim = _as_int("dim", dim)
        self.factor = float(factor)
        self.toroidal = bool(toroidal)
        object.__setattr__(self, "domain", "torus" if self.toroidal else "unit_cube")
        self._init_seed(rng, True)
        self._sample(0)
        self._freeze()

    def _params(self) -> Dict[str, Any]:
        return {"dim": self.dim, "factor": self.factor, "toroidal": self.toroidal}

    def _sample(self, n: int) -> np.ndarray:
        return _core.sample_elimination(self.dim, self.factor, self.toroidal, self.seed or 0, n)


class ForcedRandom(_Seeded2D):
    """Forced Random sampling (2D, uniform density): the n pixels of smallest rank
    in a 512×512 blue-noise dither matrix, jittered inside their pixels and
    shifted on the torus by the seed; progressive, n ≤ 262,144.

    References
    ----------
    .. [1] D. Cornel, R. F. Tobler, H. Sakai, C. Luksch, M. Wimmer (2017). Forced random
       sampling: fast generation of importance-guided blue-noise samples. The Visual
       Computer 33:833–843. Matrix from the UTK tool kit (BSD).
    """

    name = "forced_random"
    randomizations = ("random",)

    def _sample(self, n: int) -> np.ndarray:
        return _core.forced_random(self.seed or 0, n)


class Ldbn(Sampler):
    """Low-discrepancy blue noise (2D): the k×k LD arrangement whose in-cell offsets
    are permuted inside chunks by tables optimised for a blue-noise spectrum.

    Every cell of the k×k grid and every one of the n columns and rows of width
    1/n holds exactly one point (n-rooks), and the spectrum is blue. n must be
    4^j. ``randomize="shift"`` moves the tile by a seeded chunk-aligned offset,
    which keeps all of this; ``"none"`` reads the published tile as it is.

    Parameters
    ----------
    target : {"bnot", "step"}
        The spectrum the tables were optimised for (BNOT, or Heck et al.'s step).
    tile, chunk : int
        Table side and permutation chunk: bnot has tiles 64, 128, 256 with chunks
        1, 2, ..., tile; step has 128/16. Grids smaller than the chunk use the
        table with chunk k.

    References
    ----------
    .. [1] A. G. M. Ahmed, H. Perrier, D. Coeurjolly, V. Ostromoukhov, J. Guo, D.-M. Yan,
       H. Huang, O. Deussen (2016). Low-discrepancy blue noise sampling. ACM TOG 35(6):247.
       Tables from the UTK tool kit (BSD).
    """

    name = "ldbn"
    randomizations = ("none", "shift")

    def __init__(
        self,
        dim: int = 2,
        *,
        target: Literal["bnot", "step"] = "bnot",
        tile: int = 128,
        chunk: int = 16,
        randomize: Literal["none", "shift"] = "none",
        rng: RngLike = None,
    ) -> None:
        self.dim = _dim2(self.name, dim)
        self.target = str(target)
        self.tile = _as_int("tile", tile)
        self.chunk = _as_int("chunk", chunk)
        if randomize not in self.randomizations:
            raise ParameterError(f"invalid randomize: {randomize!r} is not one of none, shift")
        self.randomize = randomize
        self._init_seed(rng, randomize != "none")
        self._sample(0)
        self._freeze()

    def _params(self) -> Dict[str, Any]:
        return {
            "dim": self.dim,
            "target": self.target,
            "tile": self.tile,
            "chunk": self.chunk,
            "randomize": self.randomize,
        }

    def _sample(self, n: int) -> np.ndarray:
        seed = self.seed if self.randomize == "shift" else None
        return _core.ldbn(self.target, self.tile, self.chunk, seed, n)

    @staticmethod
    def tables(target: str = "bnot") -> "list[tuple[int, int]]":
        """The shipped ``(tile, chunk)`` tables of a target (chunk 1 is always available)."""
        return list(_core.ldbn_tables(target))


@dataclasses.dataclass(frozen=True)
class LloydReport(Report):
    """What a :class:`Lloyd` run did.

    Attributes
    ----------
    iterations : int
        Iterations run.
    energy : float
        CVT energy Σ ∫_{V_i} |x − p_i|² dx of the last iteration's cells (NaN if none ran).
    max_shift : float
        Largest centroid move of the last iteration, in mean spacings 1/√n.
    converged : bool
        Whether the largest move fell below ``tolerance``.
    """

    iterations: int
    energy: float
    max_shift: float
    converged: bool


class Lloyd(IterativeSampler):
    """Lloyd relaxation to a centroidal Voronoi tessellation on the 2D torus.

    Starts from seeded white noise; each iteration moves every point to the
    centroid of its exact Voronoi cell (Delaunay of the point and its periodic
    copies). Stops after ``iterations`` or when the largest move is below
    ``tolerance`` mean spacings. A run that stops on the budget warns
    (:class:`~pointillist.ConvergenceWarning`); Ctrl-C stops it.

    References
    ----------
    .. [1] S. Lloyd (1982). Least squares quantization in PCM. IEEE Trans. Inf. Theory 28(2):129–137.
    .. [2] Q. Du, V. Faber, M. Gunzburger (1999). Centroidal Voronoi tessellations:
       applications and algorithms. SIAM Review 41(4):637–676.
    """

    name = "lloyd"
    domain = "torus"
    randomizations = ("random",)

    def __init__(
        self,
        dim: int = 2,
        *,
        iterations: int = 200,
        tolerance: float = 0.02,
        progress: bool = False,
        rng: RngLike = None,
    ) -> None:
        self.dim = _dim2(self.name, dim)
        self.iterations = _as_int("iterations", iterations)
        self.tolerance = float(tolerance)
        self.progress = bool(progress)
        self._init_seed(rng, True)
        self._freeze()

    def _params(self) -> Dict[str, Any]:
        return {"dim": self.dim, "iterations": self.iterations, "tolerance": self.tolerance, "progress": self.progress}

    report_type = LloydReport

    def _iterate(self, n: int, tick: Callable[[int], None]) -> Tuple[np.ndarray, Dict[str, Any]]:
        return _core.lloyd(self.iterations, self.tolerance, self.seed or 0, n, tick)

    def _unconverged(self, report: Any) -> str:
        return f"largest move {report.max_shift:.3g} spacings, tolerance {self.tolerance}"


@dataclasses.dataclass(frozen=True)
class GaussianBlueNoiseReport(Report):
    """What a :class:`GaussianBlueNoise` run did (no convergence criterion: it runs its budget).

    Attributes
    ----------
    iterations : int
        Gradient steps taken.
    energy : float
        Kernel pair energy Σ_i Σ_{j≠i} k(p_i − p_j) before the last step (dimensionless).
    max_shift : float
        Largest move of the last step, in mean spacings 1/√n.
    """

    iterations: int
    energy: float
    max_shift: float


class GaussianBlueNoise(IterativeSampler):
    """Gaussian blue noise (2D): gradient descent from white noise on a Gaussian
    kernel energy, with the uniform density's attraction on the square
    (``toroidal=False``) or on the torus.

    Parameters
    ----------
    iterations : int
        Gradient steps (300: about 2 s for 4,096 points on 2 cores; more
        iterations keep raising the minimum distance).
    sigma : float
        Kernel (filter) width in mean spacings (1, the reference code's default).
    step : float
        Step size (0.25, as the reference code).

    References
    ----------
    .. [1] A. G. M. Ahmed, J. Ren, P. Wonka (2022). Gaussian blue noise. ACM TOG 41(6):260.
    """

    name = "gaussian_blue_noise"
    domain = "torus"
    randomizations = ("random",)

    def __init__(
        self,
        dim: int = 2,
        *,
        iterations: int = 300,
        sigma: float = 1.0,
        step: float = 0.25,
        toroidal: bool = True,
        progress: bool = False,
        rng: RngLike = None,
    ) -> None:
        self.dim = _dim2(self.name, dim)
        self.iterations = _as_int("iterations", iterations)
        self.sigma = float(sigma)
        self.step = float(step)
        self.toroidal = bool(toroidal)
        object.__setattr__(self, "domain", "torus" if self.toroidal else "unit_cube")
        self.progress = bool(progress)
        self._init_seed(rng, True)
        self._freeze()

    def _params(self) -> Dict[str, Any]:
        return {
            "dim": self.dim,
            "iterations": self.iterations,
            "sigma": self.sigma,
            "step": self.step,
            "toroidal": self.toroidal,
            "progress": self.progress,
        }

    report_type = GaussianBlueNoiseReport

    def _iterate(self, n: int, tick: Callable[[int], None]) -> Tuple[np.ndarray, Dict[str, Any]]:
        return _core.gaussian_blue_noise(self.iterations, self.sigma, self.step, self.toroidal, self.seed or 0, n, tick)


@dataclasses.dataclass(frozen=True)
class StepBlueNoiseReport(Report):
    """What a :class:`StepBlueNoise` run did.

    Attributes
    ----------
    iterations : int
        Gradient steps taken.
    energy : float
        The best (lowest) smoothed-PCF mismatch E = Σ_b h (ĝ(r_b) − t_b)² reached, that of
        the returned set (a length: h is the bin width on the unit torus).
    temperature : float
        The final step size T: the largest move of a step, in mean spacings 1/√n.
    converged : bool
        Whether T fell below 10⁻³ (the paper's stopping rule) within the budget.
    """

    iterations: int
    energy: float
    temperature: float
    converged: bool


class StepBlueNoise(IterativeSampler):
    """Step blue noise (2D torus): gradient descent on the pair correlation
    function towards that of a step power spectrum (0 below ν₀, 1 above).

    Starts from equal-area jittered points; each iteration is one exact
    gradient step of the smoothed-PCF mismatch over ``radius`` mean spacings,
    with the paper's temperature control (largest move T spacings, T from 1
    to 10⁻³, ×0.9 after 5 steps without a new best). The best set is returned.
    Stops when T reaches 10⁻³ (``converged``) or after ``iterations``, warning
    (:class:`~pointillist.ConvergenceWarning`) in the second case.

    Parameters
    ----------
    critical : float
        ν₀ relative to the hexagonal lattice frequency √(√3 n / 2); 0.606 (the
        paper's choice) is the largest step whose PCF stays non-negative.
    radius : float
        PCF range matched, in mean spacings (8).

    References
    ----------
    .. [1] D. Heck, T. Schlömer, O. Deussen (2013). Blue noise sampling with controlled
       aliasing. ACM TOG 32(3):25.
    """

    name = "step_blue_noise"
    domain = "torus"
    randomizations = ("random",)

    def __init__(
        self,
        dim: int = 2,
        *,
        iterations: int = 2000,
        critical: float = 0.606,
        radius: float = 8.0,
        progress: bool = False,
        rng: RngLike = None,
    ) -> None:
        self.dim = _dim2(self.name, dim)
        self.iterations = _as_int("iterations", iterations)
        self.critical = float(critical)
        self.radius = float(radius)
        self.progress = bool(progress)
        self._init_seed(rng, True)
        self._freeze()

    def _params(self) -> Dict[str, Any]:
        return {
            "dim": self.dim,
            "iterations": self.iterations,
            "critical": self.critical,
            "radius": self.radius,
            "progress": self.progress,
        }

    report_type = StepBlueNoiseReport

    def _iterate(self, n: int, tick: Callable[[int], None]) -> Tuple[np.ndarray, Dict[str, Any]]:
        return _core.step_blue_noise(self.iterations, self.critical, self.radius, self.seed or 0, n, tick)

    def _unconverged(self, report: Any) -> str:
        return f"temperature {report.temperature:.3g} > 1e-3"


@dataclasses.dataclass(frozen=True)
class FattalReport(Report):
    """What a :class:`Fattal` run did (Metropolis sampling has no convergence
    criterion: it runs its budget of sweeps).

    Attributes
    ----------
    sweeps : int
        Metropolis sweeps run (one proposal per point each).
    energy : float
        Pair energy Σ_{i<j} φ(r_ij) after the last sweep, in units of φ(0) (the
        energy of two coincident kernels; the start's when no sweep ran).
    acceptance : float
        Fraction of the last sweep's proposals that were accepted (0 when none ran).
    """

    sweeps: int
    energy: float
    acceptance: float


class Fattal(IterativeSampler):
    """Kernel density model sampling (2D torus, uniform density): Metropolis
    sweeps drawing the points from the Gibbs distribution ``exp(-E/T)`` of
    the kernel density mismatch, which for a uniform density is the Gaussian
    pair energy ``E = Σ exp(-r²/(2σ²))``.

    Parameters
    ----------
    sweeps : int
        Metropolis sweeps (one proposal per point each), from an equal-area jittered start.
    temperature : float
        T ≥ 0 in units of the energy of two coincident kernels. 0 is descent
        (crystalline, sharp spectral peaks); the default 0.005 gives isotropic
        blue noise. The paper's T (0.5) is in its own normalisation.
    sigma : float
        Kernel width in mean spacings (1).
    step : float
        Proposal scale in mean spacings (0.25).

    The report's ``acceptance`` is the last sweep's accepted fraction.

    References
    ----------
    .. [1] R. Fattal (2011). Blue-noise point sampling using kernel density model.
       ACM TOG 30(4):48.
    """

    name = "fattal"
    domain = "torus"
    randomizations = ("random",)

    def __init__(
        self,
        dim: int = 2,
        *,
        sweeps: int = 100,
        temperature: float = 0.005,
        sigma: float = 1.0,
        step: float = 0.25,
        progress: bool = False,
        rng: RngLike = None,
    ) -> None:
        self.dim = _dim2(self.name, dim)
        self.sweeps = _as_int("sweeps", sweeps)
        self.temperature = float(temperature)
        self.sigma = float(sigma)
        self.step = float(step)
        self.progress = bool(progress)
        self._init_seed(rng, True)
        self._freeze()

    def _params(self) -> Dict[str, Any]:
        return {
            "dim": self.dim,
            "sweeps": self.sweeps,
            "temperature": self.temperature,
            "sigma": self.sigma,
            "step": self.step,
            "progress": self.progress,
        }

    report_type = FattalReport
    budget_option = "sweeps"

    def _iterate(self, n: int, tick: Callable[[int], None]) -> Tuple[np.ndarray, Dict[str, Any]]:
        return _core.fattal(self.sweeps, self.temperature, self.sigma, self.step, self.seed or 0, n, tick)


@dataclasses.dataclass(frozen=True)
class CcvtReport(Report):
    """What a :class:`Ccvt` run did.

    Attributes
    ----------
    iterations : int
        Iterations run (exchange passes, each followed by a move to the centroids).
    energy : float
        CCVT energy Σ_x |x − s(x)|² / (n · capacity) after the last iteration: the mean
        squared torus distance of a sample to its site (squared unit-torus lengths).
    max_shift : float
        Largest site move to its centroid in the last iteration, in mean spacings 1/√n.
    converged : bool
        Whether an iteration made no exchange (the paper's stopping rule).
    """

    iterations: int
    energy: float
    max_shift: float
    converged: bool


class Ccvt(IterativeSampler):
    """Capacity-constrained Voronoi tessellation on the 2D torus: every site
    owns exactly ``capacity`` of ``n · capacity`` uniform samples; neighbouring
    sites exchange samples while that lowers the energy, then move to their
    centroids. Stops after an iteration without exchanges (``converged``) or on
    the budget, warning (:class:`~pointillist.ConvergenceWarning`) then.

    Parameters
    ----------
    capacity : int
        Samples per site (128; the paper uses 1024), 4..4096.
    neighbors : int
        Exchange partners per site (8 nearest), 1..32.

    References
    ----------
    .. [1] M. Balzer, T. Schlömer, O. Deussen (2009). Capacity-constrained point
       distributions: a variant of Lloyd's method. ACM TOG 28(3):86.
    """

    name = "ccvt"
    domain = "torus"
    randomizations = ("random",)

    def __init__(
        self,
        dim: int = 2,
        *,
        iterations: int = 200,
        capacity: int = 128,
        neighbors: int = 8,
        progress: bool = False,
        rng: RngLike = None,
    ) -> None:
        self.dim = _dim2(self.name, dim)
        self.iterations = _as_int("iterations", iterations)
        self.capacity = _as_int("capacity", capacity)
        self.neighbors = _as_int("neighbors", neighbors)
        self.progress = bool(progress)
        self._init_seed(rng, True)
        self._freeze()

    def _params(self) -> Dict[str, Any]:
        return {
            "dim": self.dim,
            "iterations": self.iterations,
            "capacity": self.capacity,
            "neighbors": self.neighbors,
            "progress": self.progress,
        }

    report_type = CcvtReport

    def _iterate(self, n: int, tick: Callable[[int], None]) -> Tuple[np.ndarray, Dict[str, Any]]:
        return _core.ccvt(self.iterations, self.capacity, self.neighbors, self.seed or 0, n, tick)

    def _unconverged(self, report: Any) -> str:
        return "samples were still exchanged"


@dataclasses.dataclass(frozen=True)
class FpoReport(Report):
    """What an :class:`Fpo` run did.

    Attributes
    ----------
    iterations : int
        Sweeps run (every point moved once per sweep).
    min_distance : float
        Minimum nearest-neighbour distance on the torus after the last sweep, relative to
        the hexagonal spacing √(2/(√3 n)) (the paper's δ); never falls from sweep to sweep.
    mean_distance : float
        Mean nearest-neighbour distance after the last sweep, relative to the same spacing.
    converged : bool
        Whether the last sweep raised the mean distance by less than ``tolerance`` (relative).
    """

    iterations: int
    min_distance: float
    mean_distance: float
    converged: bool


class Fpo(IterativeSampler):
    """Farthest-point optimisation on the 2D torus (local variant): each point in
    turn is moved to the centre of the largest empty circle of its hole, so the
    minimum distance never decreases (δ ≈ 0.92 of the hexagonal spacing).

    Stops when a sweep raises the mean nearest-neighbour distance by less than
    ``tolerance`` (relative; ``converged``) or after ``iterations`` sweeps,
    warning (:class:`~pointillist.ConvergenceWarning`) then. The report gives
    ``min_distance`` and ``mean_distance`` relative to √(2/(√3 n)) (the paper's δ).

    References
    ----------
    .. [1] T. Schlömer, D. Heck, O. Deussen (2011). Farthest-point optimized point sets
       with maximized minimum distance. Proc. High Performance Graphics, 135–142.
    """

    name = "fpo"
    domain = "torus"
    randomizations = ("random",)

    def __init__(
        self,
        dim: int = 2,
        *,
        iterations: int = 200,
        tolerance: float = 1e-5,
        progress: bool = False,
        rng: RngLike = None,
    ) -> None:
        self.dim = _dim2(self.name, dim)
        self.iterations = _as_int("iterations", iterations)
        self.tolerance = float(tolerance)
        self.progress = bool(progress)
        self._init_seed(rng, True)
        self._freeze()

    def _params(self) -> Dict[str, Any]:
        return {"dim": self.dim, "iterations": self.iterations, "tolerance": self.tolerance, "progress": self.progress}

    report_type = FpoReport

    def _iterate(self, n: int, tick: Callable[[int], None]) -> Tuple[np.ndarray, Dict[str, Any]]:
        return _core.fpo(self.iterations, self.tolerance, self.seed or 0, n, tick)

    def _unconverged(self, report: Any) -> str:
        return f"tolerance {self.tolerance} not reached"


def void_and_cluster(size: int = 64, *, sigma: float = 1.5, rng: RngLike = None) -> np.ndarray:
    """A ``(size, size)`` void-and-cluster dither mask: a permutation of the
    ranks ``0 .. size**2 - 1`` whose every threshold set is blue noise on the
    torus (Gaussian filter of ``sigma`` pixels; size 4..128, cost O(size⁴)).

    >>> m = void_and_cluster(16, rng=1)
    >>> m.shape, sorted(m.ravel().tolist()) == list(range(256))
    ((16, 16), True)

    References
    ----------
    .. [1] R. Ulichney (1993). The void-and-cluster method for dither array generation.
       Proc. SPIE 1913:332–343.
    """
    from pointillist._rng import resolve
    from pointillist.metrics._points import as_int

    return _core.void_and_cluster(as_int("size", size, 4, 128), float(sigma), resolve(rng))


@dataclasses.dataclass(frozen=True)
class SampleLloydReport(Report):
    """What a :class:`SampleLloyd` run did (no convergence criterion: probe noise
    never lets the moves vanish, so it runs its budget).

    Attributes
    ----------
    iterations : int
        Iterations run.
    energy : float
        Probe estimate of the CVT energy of the last iteration before the points moved:
        the mean squared distance of a probe to its nearest point (NaN if none ran).
    max_shift : float
        Largest move of the last iteration, in mean spacings n^(−1/d) (NaN if none ran).
    """

    iterations: int
    energy: float
    max_shift: float


class SampleLloyd(IterativeSampler):
    """Sample-based (probabilistic) Lloyd relaxation in any dimension: probes
    drawn each iteration are assigned to their nearest point, which moves to
    their mean. No Voronoi geometry, so any dim; cost O(iterations · probes · n · d).

    References
    ----------
    .. [1] L. Ju, Q. Du, M. Gunzburger (2002). Probabilistic methods for centroidal Voronoi
       tessellations and their parallel implementations. Parallel Computing 28:1477–1500.
    """

    name = "sample_lloyd"
    randomizations = ("random",)

    def __init__(
        self,
        dim: int,
        *,
        iterations: int = 30,
        probes_per_point: int = 64,
        progress: bool = False,
        rng: RngLike = None,
    ) -> None:
        self.dim = _as_int("dim", dim)
        self.iterations = _as_int("iterations", iterations)
        self.probes_per_point = _as_int("probes_per_point", probes_per_point)
        self.progress = bool(progress)
        self._init_seed(rng, True)
        self._freeze()

    def _params(self) -> Dict[str, Any]:
        return {
            "dim": self.dim,
            "iterations": self.iterations,
            "probes_per_point": self.probes_per_point,
            "progress": self.progress,
        }

    report_type = SampleLloydReport

    def _iterate(self, n: int, tick: Callable[[int], None]) -> Tuple[np.ndarray, Dict[str, Any]]:
        return _core.sample_lloyd(self.dim, self.iterations, self.probes_per_point, self.seed or 0, n, tick)
