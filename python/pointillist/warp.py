"""Warps from the unit square to other domains, applied to any point set.

Each takes an ``(n, 2)`` (or ``(n, d)`` for :func:`gaussian`) array of
points in [0, 1) and returns a new array; invalid input raises
:class:`~pointillist.ParameterError`.
"""

from __future__ import annotations

import numpy as np

from pointillist import _core

__all__ = ["disk_concentric", "hemisphere_cosine", "sphere_equal_area", "triangle_low_distortion", "gaussian"]


def _points(points: np.ndarray) -> np.ndarray:
    arr = np.ascontiguousarray(points, dtype=np.float64)
    if arr.ndim != 2:
        from pointillist.errors import ParameterError

        raise ParameterError(f"invalid points: expected a 2-D (n, dim) array, got {arr.ndim} dimensions")
    return arr


def disk_concentric(points: np.ndarray) -> np.ndarray:
    """Shirley–Chiu concentric map onto the unit disk, ``(n, 2)`` → ``(n, 2)`` (area-preserving).

    References
    ----------
    .. [1] P. Shirley, K. Chiu (1997). A low distortion map between disk and square. JGT 2(3):45–52.
    """
    return _core.disk_concentric(_points(points))


def hemisphere_cosine(points: np.ndarray) -> np.ndarray:
    """Cosine-weighted hemisphere (Malley's method), ``(n, 2)`` → ``(n, 3)`` unit vectors, z ≥ 0."""
    return _core.hemisphere_cosine(_points(points))


def sphere_equal_area(points: np.ndarray) -> np.ndarray:
    """Equal-area (Lambert cylindrical) map onto the unit sphere, ``(n, 2)`` → ``(n, 3)``."""
    return _core.sphere_equal_area(_points(points))


def triangle_low_distortion(points: np.ndarray) -> np.ndarray:
    """Heitz 2019 low-distortion map onto a triangle, ``(n, 2)`` → barycentrics ``(n, 3)``."""
    return _core.triangle_low_distortion(_points(points))


def gaussian(points: np.ndarray) -> np.ndarray:
    """Standard normal points by the inverse CDF (AS241), coordinate-wise; needs coordinates in (0, 1)."""
    return _core.gaussian(_points(points))
