"""Integrand families with exact references, for convergence studies.

>>> from pointillist.metrics import integration
>>> import pointillist
>>> fam = integration.family("gaussian", dim=2, count=4, seed=0)
>>> err = fam.estimate(pointillist.Sobol(2, rng=3).sample(4096)) - fam.exact
>>> bool(abs(err).max() < 1e-4)
True

Families (Rust, see ``pointillist::metrics::integration``): ``gaussian``
(any d, closed form by erf), ``heaviside`` (d ≤ 12, exact volume),
``oscillatory`` and ``product_peak`` (Genz 1984, closed forms),
``polynomial`` (closed form), and in 2D ``disk`` (1D quadrature to 1e-14),
``phong`` and ``gaussian_mixture`` (no closed form: adaptive cubature to 1e-12).
Your own integrand is any vectorised callable ``f(points) -> (n,)`` with an
``exact`` attribute; the studies accept both.
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np

from pointillist import _core
from pointillist.errors import ParameterError
from pointillist.metrics._points import as_int, as_points

__all__ = ["FAMILIES", "Family", "family"]

FAMILIES = tuple(_core.integrand_families())


class Family:
    """``count`` random integrands of one family (seeded, reproducible)."""

    def __init__(self, name: str, dim: int, count: int, seed: int) -> None:
        if name not in FAMILIES:
            raise ParameterError(f"invalid family: {name!r} is not one of {', '.join(FAMILIES)}")
        self.name = name
        self.dim = as_int("dim", dim, 1, 4096)
        self.count = as_int("count", count, 1, 100_000)
        self.seed = as_int("seed", seed, 0, 2**64 - 1)
        self._core = _core.IntegrandFamily(name, self.dim, self.count, self.seed)
        self.exact: np.ndarray = self._core.exact()
        self.exact.setflags(write=False)

    def estimate(self, x: Any) -> np.ndarray:
        """``mean(f_m(x_i))`` for every integrand m."""
        return self._core.estimate(as_points(x))

    def __call__(self, m: int) -> Callable[[np.ndarray], np.ndarray]:
        """Integrand ``m`` as a vectorised callable (with ``.exact``)."""

        def f(x: Any) -> np.ndarray:
            return self._core.evaluate(int(m), as_points(x))

        f.exact = float(self.exact[m])  # type: ignore[attr-defined]
        return f

    def __len__(self) -> int:
        return self.count

    def __repr__(self) -> str:
        return f"Family({self.name!r}, dim={self.dim}, count={self.count}, seed={self.seed})"


def family(name: str, *, dim: int = 2, count: int = 32, seed: int = 0) -> Family:
    """``count`` random integrands of the named family in ``dim`` dimensions."""
    return Family(name, dim, count, seed)
