"""Optimal-transport sampling and its metrics.

>>> import pointillist as pt
>>> x = pt.SlicedOT(2, iterations=64, slices=16, rng=1).sample(256)
>>> x.shape, bool(((x >= 0) & (x < 1)).all())
((256, 2), True)
>>> w = pt.WhiteNoise(2, rng=1).sample(256)
>>> bool(sliced_wasserstein(x) < sliced_wasserstein(w) / 5)
True
"""

from __future__ import annotations

from typing import Any, Dict, Literal

import numpy as np

from pointillist import _core
from pointillist._rng import RngLike
from pointillist.errors import ParameterError
from pointillist.sampler import Sampler, _as_int

__all__ = ["SlicedOT", "sliced_wasserstein"]


class SlicedOT(Sampler):
    """Sliced optimal transport sampling (Paulin et al. 2020) in the unit d-ball,
    mapped to [0, 1)^d by the paper's volume-preserving generalised Shirley–Chiu map.

    Each iteration draws ``slices`` directions (2D: angles stratified over [0, π)
    with a random offset; higher d: random orthonormal frames), solves each 1D
    transport to the ball's projected marginal by sorting, and moves every point
    by the average displacement. Results are bit-identical for a seed on any
    number of threads; Ctrl-C stops a run and ``progress=True`` shows a bar.

    Parameters
    ----------
    iterations, slices : int
        4096 × 64 by default (the reference code's defaults).
    target : {"midpoint", "centroid"}
        1D targets: the quantiles F⁻¹((i + ½)/n) of the reference code, or the
        centroids of the n equal-mass bins.
    output : {"cube", "ball"}
        ``"ball"`` returns the optimised ball points (coordinates in [−1, 1]).

    References
    ----------
    .. [1] L. Paulin, N. Bonneel, D. Coeurjolly, J.-C. Iehl, A. Webanck, M. Desbrun,
       V. Ostromoukhov (2020). Sliced optimal transport sampling. ACM TOG 39(4):99.
    """

    name = "sot"
    randomizations = ("random",)

    def __init__(
        self,
        dim: int = 2,
        *,
        iterations: int = 4096,
        slices: int = 64,
        target: Literal["midpoint", "centroid"] = "midpoint",
        output: Literal["cube", "ball"] = "cube",
        progress: bool = False,
        rng: RngLike = None,
    ) -> None:
        self.dim = _as_int("dim", dim)
        self.iterations = _as_int("iterations", iterations)
        if self.iterations < 0:
            raise ParameterError(f"invalid iterations: {self.iterations} is negative; iterations must be >= 0")
        self.slices = _as_int("slices", slices)
        if target not in ("midpoint", "centroid"):
            raise ParameterError(f"invalid target: {target!r} is not one of midpoint, centroid")
        if output not in ("cube", "ball"):
            raise ParameterError(f"invalid output: {output!r} is not one of cube, ball")
        self.target = target
        self.output = output
        self.progress = bool(progress)
        self._init_seed(rng, True)
        self._freeze()

    def _params(self) -> Dict[str, Any]:
        return {"dim": self.dim, "iterations": self.iterations, "slices": self.slices,
                "target": self.target, "output": self.output, "progress": self.progress}

    def run(self, n: int) -> "tuple[np.ndarray, Dict[str, Any]]":
        """``(points, report)``; the report has iterations, cost (last mean sliced
        squared displacement) and max_move."""
        from pointillist.pointset import _relax

        n = _as_int("n", n)
        x, (its, cost, move, _) = _relax(
            "sliced OT", self.iterations, self.progress,
            lambda tick: _core.sot(self.dim, self.iterations, self.slices, self.target, self.output,
                                   self.seed or 0, n, tick),
        )
        return x, {"iterations": its, "cost": cost, "max_move": move}

    def _sample(self, n: int) -> np.ndarray:
        return self.run(n)[0]


def sliced_wasserstein(
    points: Any,
    target: Literal["cube", "ball", "sphere"] = "cube",
    *,
    directions: int = 512,
    seed: int = 0,
) -> float:
    """Squared sliced Wasserstein-2 distance of ``points`` to the uniform measure
    on the unit cube, ball or sphere, over ``directions`` seeded directions with
    the exact projected quantiles F⁻¹((i + ½)/n) of the target (cube: d ≤ 10).

    >>> import numpy as np
    >>> g = ((np.arange(100) + 0.5) / 100)[:, None]
    >>> sliced_wasserstein(g) < 1e-20
    True
    """
    x = np.ascontiguousarray(points, dtype=np.float64)
    if x.ndim == 1:
        x = x[:, None]
    if x.ndim != 2:
        raise ParameterError(f"invalid points: expected an (n, dim) array, got shape {x.shape}")
    return float(_core.sliced_wasserstein(x, target, _as_int("directions", directions), _as_int("seed", seed)))
