"""The pair correlation function by a Gaussian-kernel estimator.

``ĝ(r) = Σ_{i≠j} w_ij k_σ(r − |x_i − x_j|) / (n(n−1) · S_σ(r))`` with the
kernel-smoothed sphere area ``S_σ`` so that white noise gives 1 at every r.
Toroidal distances by default; ``toroidal=False`` uses cube distances with
the translation edge correction ``w_ij = 1/Π(1 − |Δ_k|)``. Defaults, in
units of the mean spacing ``δ = n^(−1/d)``: ``r_max = 2.5 δ``,
``σ = 0.05 δ``, 100 bins on ``(r_min, r_max)`` with centres
``r_min + (b + ½) Δ``.

>>> import pointillist
>>> from pointillist.metrics import pair_correlation
>>> sets = [pointillist.WhiteNoise(2, rng=r).sample(4096) for r in range(5)]
>>> g = pair_correlation.pair_correlation(sets)
>>> bool(abs(g.values[20:].mean() - 1) < 0.05)
True
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional, Sequence, Union

import numpy as np

from pointillist import _core
from pointillist.metrics._points import as_int, as_sets

__all__ = ["PairCorrelation", "pair_correlation"]


@dataclass(frozen=True)
class PairCorrelation:
    """ĝ at the bin centres ``radii`` (cube units), and the kernel width."""

    radii: np.ndarray
    values: np.ndarray
    sigma: float
    toroidal: bool


def pair_correlation(
    x: Union[Any, Sequence[Any]],
    *,
    r_min: float = 0.0,
    r_max: Optional[float] = None,
    bins: Optional[int] = None,
    sigma: Optional[float] = None,
    toroidal: bool = True,
) -> PairCorrelation:
    """The PCF of a point set, or the mean over a list of sets."""
    sets = as_sets(x)
    n, dim = sets[0].shape
    d_rmin, d_rmax, d_bins, d_sigma = _core.pcf_defaults(n, dim)
    r_max = d_rmax if r_max is None else float(r_max)
    bins = d_bins if bins is None else as_int("bins", bins, 1, 1_000_000)
    sigma = d_sigma if sigma is None else float(sigma)
    radii, values = _core.pair_correlation(sets, float(r_min), r_max, bins, sigma, bool(toroidal))
    return PairCorrelation(radii, values, sigma, bool(toroidal))
