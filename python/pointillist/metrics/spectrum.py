"""Power spectra on the unit torus, radial profiles and variance prediction.

The periodogram ``P(k) = |Σ_j exp(−2πi k·x_j)|² / n`` is taken on the
integer frequencies ``k ∈ [−K/2, K/2)^d`` (cycles per unit length) by a
non-uniform FFT at a stated accuracy (default relative l2 error 1e-10).
White noise averages 1 at every k ≠ 0. DC (``k = 0``) is excluded: it is
stored as 0 at the centre index ``[K/2, K/2]`` and skipped by radial
profiles.

>>> import pointillist
>>> from pointillist.metrics import spectrum
>>> sets = [pointillist.WhiteNoise(2, rng=r).sample(1024) for r in range(10)]
>>> s = spectrum.power_spectrum(sets, resolution=64)
>>> s.power.shape, float(s.power[32, 32])
((64, 64), 0.0)
>>> prof = spectrum.radial_profile(s)
>>> bool(abs(prof.mean[5:].mean() - 1) < 0.05)
True
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional, Sequence, Union

import numpy as np

from pointillist import _core
from pointillist.metrics._points import as_int, as_sets

__all__ = ["RadialProfile", "Spectrum", "power_spectrum", "radial_profile", "variance_prediction"]


@dataclass(frozen=True)
class Spectrum:
    """A mean periodogram; ``power[k0 + K/2, k1 + K/2] = P(k0, k1)``."""

    power: np.ndarray
    frequencies: np.ndarray
    realizations: int
    n: int


@dataclass(frozen=True)
class RadialProfile:
    """Annulus ``b`` holds the frequencies with ``b − ½ ≤ |k| < b + ½``.

    ``anisotropy`` is ``10 log10(variance / mean²)`` over the annulus in dB
    (Ulichney 1987); averaging R white-noise periodograms gives about
    ``−10 log10 R``.
    """

    radii: np.ndarray
    mean: np.ndarray
    anisotropy: np.ndarray
    counts: np.ndarray


def power_spectrum(
    x: Union[Any, Sequence[Any]],
    *,
    resolution: Optional[int] = None,
    tolerance: float = 1e-10,
    method: str = "nufft",
) -> Spectrum:
    """The periodogram of a point set, or the mean over a list of sets.

    ``resolution`` K frequencies per axis (K^d in all); by default 256 in 1-D
    and 2-D, and ``2**(18 // d)`` beyond (64 in 3-D, 16 in 4-D, 8 in 5-D and
    6-D), so that the default grid stays near 2^18 frequencies: 256 in 3-D
    would hold 2^24 and the NUFFT's oversampled grid 2 GiB.
    ``method="direct"`` sums exactly in O(n K^d) (for checking).
    """
    sets = as_sets(x)
    dim = sets[0].shape[1]
    if resolution is None:
        resolution = 256 if dim <= 2 else max(2, 2 ** (18 // dim))
    k = as_int("resolution", resolution, 2, 1 << 20)
    flat = _core.power_spectrum(sets, k, method, float(tolerance))
    power = flat.reshape((k,) * dim)
    freqs = np.arange(-k // 2, k // 2, dtype=np.float64)
    return Spectrum(power, freqs, len(sets), int(np.mean([s.shape[0] for s in sets])))


def radial_profile(s: Spectrum) -> RadialProfile:
    """Radial mean and anisotropy of a spectrum (annuli of width 1, DC skipped)."""
    return RadialProfile(*_core.radial_profile(np.ascontiguousarray(s.power, dtype=np.float64)))


def variance_prediction(s: Spectrum, n: int, *, integrand: str = "gaussian", size: float = 0.1) -> float:
    """The variance of ``mean(f(x_i))`` predicted from the spectrum
    (Pilleboue et al. 2015, eq. 10, torus form ``(1/n) Σ_{k≠0} |f̂(k)|² P(k)``)
    for a Gaussian of standard deviation ``size`` or a disk of radius ``size``
    (2D, toroidally shifted point sets)."""
    return _core.variance_prediction(
        np.ascontiguousarray(s.power, dtype=np.float64), as_int("n", n, 1), integrand, float(size)
    )
