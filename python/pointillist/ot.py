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

__all__ = [
    "SlicedOT",
    "sliced_wasserstein",
    "bsp_matching",
    "color_transfer",
    "sphere_sot",
    "hyperbolic_sot",
    "rotation_sot",
    "lorentz_to_poincare",
    "sot_to_samples",
    "density_samples",
    "stipple",
    "spherical_fibonacci",
    "riesz_energy",
    "nearest_angles",
    "cap_discrepancy",
]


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
    projections : list of (axes, slices, weight), optional
        Projective SOT: optimise these coordinate projections together with the
        full space, e.g. ``[((0, 1), 16, 1.0), ((2, 3), 16, 1.0)]``. The points
        are then optimised directly in the cube against its exact projected
        quantiles (no ball map); ``slices=0`` optimises the projections only.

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
        projections: Any = None,
        progress: bool = False,
        rng: RngLike = None,
    ) -> None:
        self.dim = _as_int("dim", dim)
        self.projections = _projections(projections)
        if self.projections and output != "cube":
            raise ParameterError("invalid output: projective SOT works in the cube; use output=\"cube\"")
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
        params = {"dim": self.dim, "iterations": self.iterations, "slices": self.slices,
                  "target": self.target, "output": self.output, "progress": self.progress}
        if self.projections:
            params["projections"] = self.projections
        return params

    def run(self, n: int) -> "tuple[np.ndarray, Dict[str, Any]]":
        """``(points, report)``; the report has iterations, cost (last mean sliced
        squared displacement) and max_move."""
        from pointillist.pointset import _relax

        n = _as_int("n", n)
        if self.projections:
            call = lambda tick: _core.cube_sot(self.dim, self.iterations, self.slices,  # noqa: E731
                                               self.projections, None, self.seed or 0, n, tick)
        else:
            call = lambda tick: _core.sot(self.dim, self.iterations, self.slices, self.target,  # noqa: E731
                                          self.output, self.seed or 0, n, tick)
        x, (its, cost, move, _) = _relax("sliced OT", self.iterations, self.progress, call)
        return x, {"iterations": its, "cost": cost, "max_move": move}

    def _sample(self, n: int) -> np.ndarray:
        return self.run(n)[0]


def _projections(value: Any) -> "list[tuple[list[int], int, float]]":
    """Normalises ``[(axes, slices, weight), ...]`` (weight optional, 1)."""
    if value is None:
        return []
    out = []
    for item in value:
        item = tuple(item)
        if len(item) not in (2, 3):
            raise ParameterError(f"invalid projections: {item!r} is not (axes, slices[, weight])")
        axes = [_as_int("axis", a) for a in (item[0] if np.ndim(item[0]) else [item[0]])]
        out.append((axes, _as_int("slices", item[1]), float(item[2]) if len(item) == 3 else 1.0))
    return out


def sot_to_samples(
    target: Any,
    n: int,
    *,
    iterations: int = 1000,
    slices: int = 64,
    projections: Any = None,
    progress: bool = False,
    rng: RngLike = None,
) -> "tuple[np.ndarray, Dict[str, Any]]":
    """n points in [0, 1)^d distributed like the ``target`` samples (an (m, d)
    array in [0, 1]^d), by sliced OT in the cube: per slice, n target samples are
    drawn with replacement, projected and sorted. ``projections`` as in
    :class:`SlicedOT`. Returns ``(points, report)``.

    >>> t = np.random.default_rng(0).random((5000, 2)) * 0.5      # the square [0, ½)²
    >>> x, _ = sot_to_samples(t, 200, iterations=50, rng=1)
    >>> bool((x < 0.52).all())
    True
    """
    from pointillist._rng import resolve
    from pointillist.pointset import _relax

    t = np.ascontiguousarray(target, dtype=np.float64)
    if t.ndim != 2:
        raise ParameterError(f"invalid target: expected an (m, d) array of samples, got shape {t.shape}")
    its = _as_int("iterations", iterations)
    if its < 0:
        raise ParameterError(f"invalid iterations: {its} is negative; iterations must be >= 0")
    seed = resolve(rng)
    x, (done, cost, move, _) = _relax(
        "sliced OT", its, progress,
        lambda tick: _core.cube_sot(t.shape[1], its, _as_int("slices", slices), _projections(projections),
                                    t, seed, _as_int("n", n), tick),
    )
    return x, {"iterations": done, "cost": cost, "max_move": move, "seed": seed}


def density_samples(density: Any, m: int, *, rng: RngLike = None) -> np.ndarray:
    """m points in [0, 1)² drawn from a piecewise-constant density given as an
    (H, W) array of non-negative weights (row 0 at the top, so y = 1 − row/H).

    >>> d = np.zeros((4, 4)); d[0, 3] = 1.0                       # only the top-right pixel
    >>> p = density_samples(d, 100, rng=1)
    >>> bool((p[:, 0] >= 0.75).all() and (p[:, 1] >= 0.75).all())
    True
    """
    from pointillist._rng import resolve

    w = np.asarray(density, dtype=np.float64)
    if w.ndim != 2 or w.size == 0:
        raise ParameterError(f"invalid density: expected an (H, W) array, got shape {w.shape}")
    if not np.isfinite(w).all() or (w < 0).any():
        raise ParameterError("invalid density: weights must be finite and >= 0")
    total = w.sum()
    if not total > 0:
        raise ParameterError("invalid density: the weights sum to 0; a density needs positive mass")
    g = np.random.default_rng(resolve(rng))
    h, wd = w.shape
    cells = g.choice(w.size, size=_as_int("m", m), p=(w / total).ravel())
    r, c = np.divmod(cells, wd)
    x = (c + g.random(len(cells))) / wd
    y = 1.0 - (r + g.random(len(cells))) / h
    return np.clip(np.stack([x, y], axis=1), 0.0, np.nextafter(1.0, 0.0))


def stipple(
    image: Any,
    n: int,
    *,
    invert: bool = True,
    iterations: int = 500,
    slices: int = 64,
    oversample: int = 64,
    rng: RngLike = None,
) -> np.ndarray:
    """Stippling: n blue-noise points whose density follows an image (dark regions
    dense when ``invert``), by sliced OT towards ``oversample · n`` samples of the
    image's density. ``image``: (H, W) grey levels or (H, W, 3|4) colours in [0, 1]
    (or uint8); points in [0, 1)² with y up.

    >>> img = np.ones((32, 32)); img[:, :16] = 0.0                # left half black
    >>> p = stipple(img, 300, iterations=50, rng=1)
    >>> bool((p[:, 0] < 0.55).mean() > 0.95)
    True
    """
    from pointillist._rng import resolve

    a = np.asarray(image)
    if a.dtype == np.uint8:
        a = a / 255.0
    a = np.asarray(a, dtype=np.float64)
    if a.ndim == 3:
        a = a[..., :3] @ np.array([0.2126, 0.7152, 0.0722])
    if a.ndim != 2:
        raise ParameterError(f"invalid image: expected (H, W) or (H, W, C), got shape {np.shape(image)}")
    dens = 1.0 - a if invert else a
    seed = resolve(rng)
    target = density_samples(np.clip(dens, 0.0, None), _as_int("oversample", oversample) * _as_int("n", n), rng=seed)
    return sot_to_samples(target, n, iterations=iterations, slices=slices, rng=seed)[0]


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


def bsp_matching(
    x: Any,
    y: Any,
    *,
    trees: int = 16,
    gaussian: "bool | Literal['auto']" = "auto",
    seed: int = 0,
) -> "tuple[np.ndarray, float]":
    """A low-cost bijection between two equal-size point clouds by BSP-OT
    (Genest, Bonneel, Nivoliers, Coeurjolly 2025): ``(perm, cost)`` with
    ``x[i]`` matched to ``y[perm[i]]`` and ``cost = Σ |x_i − y_perm(i)|²``
    (squared Euclidean; divide by n for POT's mean cost).

    ``trees`` random BSP matchings (median splits; Gaussian slicing for
    dim ≤ 64 when ``"auto"``) are merged cycle by cycle, then refined by
    2-swaps. O(n log n) per tree; Ctrl-C stops it.

    >>> import numpy as np
    >>> x = np.random.default_rng(0).random((500, 3))
    >>> perm, cost = bsp_matching(x, x[::-1].copy())
    >>> bool((perm == np.arange(500)[::-1]).all()), cost
    (True, 0.0)
    """
    xa = np.ascontiguousarray(x, dtype=np.float64)
    ya = np.ascontiguousarray(y, dtype=np.float64)
    if xa.ndim != 2 or ya.ndim != 2:
        raise ParameterError(f"invalid points: expected two (n, dim) arrays, got shapes {xa.shape} and {ya.shape}")
    g = None if gaussian == "auto" else bool(gaussian)
    perm, cost = _core.bsp_matching(xa, ya, _as_int("trees", trees), g, _as_int("seed", seed))
    return perm, float(cost)


def color_transfer(
    source: Any,
    target: Any,
    *,
    trees: int = 16,
    seed: int = 0,
) -> np.ndarray:
    """Optimal-transport colour transfer: every pixel of ``source`` takes the
    colour of its BSP-OT match among ``target``'s pixels, so the result has
    exactly the target's colour histogram (resampled to the source's pixel
    count when the sizes differ) and keeps the source's structure.

    ``source`` and ``target`` are (H, W, C) or (n, C) arrays of floats in
    [0, 1] (or uint8); the result has the source's shape and dtype float64.

    >>> import numpy as np
    >>> rng = np.random.default_rng(1)
    >>> src, tgt = rng.random((16, 16, 3)) * 0.5, rng.random((8, 8, 3)) * 0.5 + 0.5
    >>> out = color_transfer(src, tgt)
    >>> out.shape, bool(out.min() >= 0.5)
    ((16, 16, 3), True)
    """
    src = np.asarray(source)
    tgt = np.asarray(target)
    if src.dtype == np.uint8:
        src = src / 255.0
    if tgt.dtype == np.uint8:
        tgt = tgt / 255.0
    if src.ndim not in (2, 3) or tgt.ndim not in (2, 3) or src.shape[-1] != tgt.shape[-1]:
        raise ParameterError(
            f"invalid images: expected (H, W, C) or (n, C) arrays with the same C, got {src.shape} and {tgt.shape}"
        )
    c = src.shape[-1]
    x = np.ascontiguousarray(src.reshape(-1, c), dtype=np.float64)
    y = np.ascontiguousarray(tgt.reshape(-1, c), dtype=np.float64)
    n = len(x)
    if len(y) != n:
        # Resample the target's pixels to n: every pixel ⌊n/m⌋ times, the rest at random.
        rng = np.random.default_rng(seed)
        reps, extra = divmod(n, len(y))
        idx = np.concatenate([np.tile(np.arange(len(y)), reps), rng.choice(len(y), extra, replace=False)])
        y = np.ascontiguousarray(y[idx])
    perm, _ = bsp_matching(x, y, trees=trees, seed=seed)
    return y[perm].reshape(src.shape)


def sphere_sot(
    n: int,
    dim: int = 3,
    *,
    iterations: int = 1000,
    slices: int = 32,
    target: Any = None,
    aggregate: Literal["median", "mean"] = "median",
    projective: bool = False,
    progress: bool = False,
    rng: RngLike = None,
) -> "tuple[np.ndarray, Dict[str, Any]]":
    """Blue-noise points on the sphere S^{dim−1} ⊂ R^dim by non-Euclidean sliced
    optimal transport (NESOTS, Genest, Courty, Coeurjolly 2024): ``(points, report)``.

    Each iteration draws ``slices`` random great circles, solves the circular
    1D transport of the points' angles to the target's with the optimal cyclic
    shift, and moves every point by the geometric median (``aggregate="median"``,
    the paper's default) or mean of its per-slice rotations, with the step
    0.9 · 0.999^t of the reference code. ``target`` (an (m, dim) array of unit
    vectors) samples a non-uniform density; None is uniform. Points are unit
    vectors to 1e-12; Ctrl-C stops a run and ``progress=True`` shows a bar.

    >>> x, rep = sphere_sot(500, iterations=100, rng=1)
    >>> x.shape, bool(abs(np.linalg.norm(x, axis=1) - 1).max() < 1e-12)
    ((500, 3), True)
    """
    from pointillist._rng import resolve
    from pointillist.pointset import _relax

    if aggregate not in ("median", "mean"):
        raise ParameterError(f"invalid aggregate: {aggregate!r} is not one of median, mean")
    its = _as_int("iterations", iterations)
    if its < 0:
        raise ParameterError(f"invalid iterations: {its} is negative; iterations must be >= 0")
    t = None if target is None else np.ascontiguousarray(target, dtype=np.float64)
    seed = resolve(rng)
    x, (done, cost, move, _) = _relax(
        "NESOTS", its, progress,
        lambda tick: _core.sphere_sot(_as_int("dim", dim), its, _as_int("slices", slices), t,
                                      aggregate == "median", bool(projective), seed, _as_int("n", n), tick),
    )
    return x, {"iterations": done, "cost": cost, "max_move": move, "seed": seed}


def rotation_sot(n: int, *, iterations: int = 1000, slices: int = 32, rng: RngLike = None) -> np.ndarray:
    """n well-spread 3D rotations as unit quaternions (w, x, y, z) with w ≥ 0, by
    NESOTS in P³ (q and −q are the same rotation).

    >>> q = rotation_sot(64, iterations=50, rng=1)
    >>> q.shape, bool((q[:, 0] >= 0).all())
    ((64, 4), True)
    """
    q, _ = sphere_sot(n, 4, iterations=iterations, slices=slices, projective=True, rng=rng)
    return np.where(q[:, :1] < 0, -q, q)


def hyperbolic_sot(
    n: int,
    dim: int = 2,
    *,
    iterations: int = 1000,
    slices: int = 32,
    radius: float = 1.5,
    target: Any = None,
    aggregate: Literal["median", "mean"] = "median",
    progress: bool = False,
    rng: RngLike = None,
) -> "tuple[np.ndarray, Dict[str, Any]]":
    """Blue-noise points in hyperbolic space H^dim by NESOTS (geodesic slices
    through the origin, Lorentz model): ``(points, report)`` with points as
    (n, dim + 1) Lorentz coordinates, ⟨x, x⟩_L = −1 to 1e-12 relative.

    The target is the uniform measure on the geodesic ball of ``radius`` around
    the origin, or ``target`` samples on the hyperboloid. See
    :func:`lorentz_to_poincare` to plot them in the Poincaré ball.

    >>> x, _ = hyperbolic_sot(300, iterations=50, rng=1)
    >>> x.shape, bool(np.allclose(-x[:, 0] ** 2 + (x[:, 1:] ** 2).sum(1), -1))
    ((300, 3), True)
    """
    from pointillist._rng import resolve
    from pointillist.pointset import _relax

    if aggregate not in ("median", "mean"):
        raise ParameterError(f"invalid aggregate: {aggregate!r} is not one of median, mean")
    its = _as_int("iterations", iterations)
    if its < 0:
        raise ParameterError(f"invalid iterations: {its} is negative; iterations must be >= 0")
    t = None if target is None else np.ascontiguousarray(target, dtype=np.float64)
    seed = resolve(rng)
    x, (done, cost, move, _) = _relax(
        "NESOTS (hyperbolic)", its, progress,
        lambda tick: _core.hyperbolic_sot(_as_int("dim", dim), its, _as_int("slices", slices), float(radius), t,
                                          aggregate == "median", seed, _as_int("n", n), tick),
    )
    return x, {"iterations": done, "cost": cost, "max_move": move, "seed": seed}


def lorentz_to_poincare(x: Any) -> np.ndarray:
    """Maps Lorentz coordinates (x₀, x_s) to the Poincaré ball: x_s / (1 + x₀)."""
    a = np.asarray(x, dtype=np.float64)
    return a[:, 1:] / (1.0 + a[:, :1])


def spherical_fibonacci(n: int) -> np.ndarray:
    """The spherical Fibonacci points on S² (z = 1 − (2i + 1)/n, golden-angle longitudes).

    >>> spherical_fibonacci(4).shape
    (4, 3)
    """
    return _core.spherical_fibonacci(_as_int("n", n))


def _unit(points: Any) -> np.ndarray:
    x = np.ascontiguousarray(points, dtype=np.float64)
    if x.ndim != 2:
        raise ParameterError(f"invalid points: expected an (n, dim) array of unit vectors, got shape {x.shape}")
    return x


def riesz_energy(points: Any, s: float = 1.0) -> float:
    """Riesz s-energy Σ_{i≠j} ‖x_i − x_j‖^{−s} of points on the sphere (s = 0: the
    logarithmic energy Σ −log ‖x_i − x_j‖), over ordered pairs; O(n²)."""
    return float(_core.riesz_energy(_unit(points), float(s)))


def nearest_angles(points: Any) -> np.ndarray:
    """The geodesic angle (radians) from every point on the sphere to its nearest neighbour; O(n²)."""
    return _core.nearest_angles(_unit(points))


def cap_discrepancy(points: Any, *, centers: int = 256, seed: int = 0) -> float:
    """A lower estimate of the spherical cap discrepancy sup_C |#(X ∩ C)/n − σ(C)|:
    exact over all cap radii for each of ``centers`` seeded centres."""
    return float(_core.cap_discrepancy(_unit(points), _as_int("centers", centers), _as_int("seed", seed)))
