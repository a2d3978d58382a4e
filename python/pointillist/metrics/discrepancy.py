"""Discrepancies of point sets in the unit cube.

Every function returns the discrepancy itself (the root taken); the
``*_squared`` variants return the square. The L2-type ones are worst-case
integration errors of reproducing-kernel spaces (Hickernell 1998); in 2D
they run in O(n log n), otherwise in O(n²·d) on all cores, always with
double-double accumulation, so they keep their digits at large n where
``scipy.stats.qmc.discrepancy`` (which returns CD, WD and MD *squared*)
loses them.

``weights`` are product weights γ_k, one per coordinate (≥ 0): the result
is then ``Σ_{u≠∅} γ_u D_u²`` over the projections, rooted.

>>> import numpy as np
>>> from pointillist.metrics import discrepancy
>>> x = (np.arange(8)[:, None] + 0.5) / 8          # the centred 1D grid
>>> float(discrepancy.l2_star_squared(x)) == 1 / (12 * 8**2)
True
>>> round(discrepancy.star(x), 12)                  # D* = 1/(2n)
0.0625
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Dict, NamedTuple, Optional, Sequence, Tuple

from pointillist import _core
from pointillist.metrics._points import as_int, as_points

__all__ = [
    "ALL",
    "StarBounds",
    "centered",
    "centered_squared",
    "diaphony",
    "diaphony_squared",
    "generalized",
    "generalized_squared",
    "l2",
    "l2_star",
    "l2_star_squared",
    "mixture",
    "mixture_squared",
    "star",
    "star_bounds",
    "star_bracket",
    "StarBracket",
    "symmetric",
    "symmetric_squared",
    "unanchored",
    "unanchored_squared",
    "wrap_around",
    "wrap_around_squared",
]

KINDS = tuple(_core.l2_kinds())


def l2(x: Any, kind: str, *, weights: Optional[Sequence[float]] = None, method: str = "auto") -> "tuple[float, float]":
    """``(discrepancy, squared)`` of one of :data:`KINDS`.

    ``method``: ``"auto"`` (O(n log n) in 2D; in 3D and up the divide and
    conquer where it beats the direct sum, by a measured crossover),
    ``"direct"`` (O(n²·d)), ``"fast2d"`` or ``"dac"`` (divide and conquer
    over dominance, O(r^d·n·log^d n), any dimension).
    """
    w = None if weights is None else [float(v) for v in weights]
    return _core.l2_discrepancy(as_points(x), kind, w, method)


def _pair(kind: str, doc: str) -> "tuple[Callable[..., float], Callable[..., float]]":
    def rooted(x: Any, *, weights: Optional[Sequence[float]] = None, method: str = "auto") -> float:
        return l2(x, kind, weights=weights, method=method)[0]

    def squared(x: Any, *, weights: Optional[Sequence[float]] = None, method: str = "auto") -> float:
        return l2(x, kind, weights=weights, method=method)[1]

    rooted.__name__, squared.__name__ = kind, f"{kind}_squared"
    rooted.__qualname__, squared.__qualname__ = rooted.__name__, squared.__name__
    rooted.__doc__ = (
        f"The {doc} (rooted). Cost O(n log n) in 2D, O(n log^(d-1) n) by divide and conquer"
        " for l2_star/generalized in 3D-6D past n = 1,024-8,192 (centered/symmetric in 3D"
        " past 16,384), O(n²·d) otherwise."
    )
    squared.__doc__ = f"The square of the {doc}."
    return rooted, squared


l2_star, l2_star_squared = _pair("l2_star", "L2-star discrepancy of Warnock (anchored boxes)")
generalized, generalized_squared = _pair(
    "generalized", "generalised (modified) L2-star discrepancy of Hickernell, all projections"
)
centered, centered_squared = _pair("centered", "centred L2 discrepancy of Hickernell")
wrap_around, wrap_around_squared = _pair("wrap_around", "wrap-around L2 discrepancy of Hickernell")
mixture, mixture_squared = _pair("mixture", "mixture discrepancy of Zhou, Fang and Ning")
symmetric, symmetric_squared = _pair("symmetric", "symmetric L2 discrepancy of Hickernell")
unanchored, unanchored_squared = _pair("unanchored", "unanchored (extreme) L2 discrepancy of Morokoff and Caflisch")
diaphony, diaphony_squared = _pair("diaphony", "diaphony of Zinterhof, normalised to [0, 1]")


class StarBounds(NamedTuple):
    """Bounds on the star discrepancy; ``lower == upper`` when ``exact``."""

    lower: float
    upper: float
    exact: bool


def star(x: Any, *, max_work: float = 4e10, method: str = "auto") -> float:
    """The exact star discrepancy ``sup_y |#{x_i < y}/n − Π y_k|``.

    ``method="enumeration"``: critical-box enumeration (Bundschuh–Zhu),
    O(n²) in 2D, about O(n^d/(d−1)!) beyond. ``method="dem"``: the
    decomposition of Dobkin, Eppstein and Mitchell (1996), O(n^{1+d/2}), in
    3 to 12 dimensions (3-D, n = 4,096 and 4-D, n = 1,024 in seconds).
    ``"auto"`` runs the one with the smaller work estimate. Sizes past
    ``max_work`` steps are refused with a pointer to :func:`star_bounds`
    (the problem is NP-hard in d).
    """
    lower, _, _ = _core.star_discrepancy(as_points(x), "exact", max_work, method=method)
    return lower


def star_bounds(
    x: Any,
    *,
    iterations: int = 20000,
    restarts: int = 8,
    max_cells: int = 1 << 22,
    seed: int = 0,
    max_work: float = 4e10,
    mode: str = "auto",
) -> StarBounds:
    """Exact when affordable (``mode="auto"``), otherwise certified bounds.

    The lower bound is the best box found by threshold accepting (Gnewuch,
    Wahlström, Winzen 2012), cost ``restarts · iterations · n · d``; the upper
    bound brackets every box by the cells of a dyadic grid of at most
    ``max_cells`` corners (gap ≤ d/m for m cells per axis).
    ``mode="bounds"`` skips the exact value.
    """
    lo, hi, exact = _core.star_discrepancy(
        as_points(x),
        mode,
        float(max_work),
        as_int("iterations", iterations, 1, 2**32 - 1),
        as_int("restarts", restarts, 1, 2**32 - 1),
        as_int("max_cells", max_cells, 1),
        as_int("seed", seed, 0, 2**64 - 1),
    )
    return StarBounds(lo, hi, exact)


@dataclass(frozen=True)
class StarBracket:
    """Certified bounds ``lower ≤ D* ≤ upper`` and how they were reached.

    ``lower`` is the local discrepancy of the box ``[0, corner)`` (open side)
    or ``[0, corner]`` (``closed``), found by threshold accepting
    (``lower_method`` says which search; ``corner`` is empty for the basic
    grid search);
    ``upper`` is the largest bracket of an adaptive cover after ``splits``
    box splits; ``stopped`` says why the refinement ended (``"closed"``: the
    gap is 0; ``"splits"``: the split budget; ``"memory"``: the cap on kept
    points).
    """

    lower: float
    upper: float
    corner: Tuple[float, ...]
    closed: bool
    splits: int
    stopped: str
    lower_method: str
    upper_method: str = "adaptive bracketing (Thiémard 2001)"

    @property
    def gap(self) -> float:
        """``upper − lower``."""
        return self.upper - self.lower

    @property
    def ratio(self) -> float:
        """``upper / lower`` (∞ when ``lower`` is 0)."""
        return self.upper / self.lower if self.lower > 0 else float("inf")


#: Largest ``max_kept`` of :func:`star_bracket` (4-byte words: 512 MiB).
MAX_KEPT = 1 << 27

#: Largest ``max_splits`` of :func:`star_bracket` (2^24): the depth-first
#: refinement holds no cover in memory, so the budget alone bounds its time.
MAX_SPLITS = 1 << 24


def star_bracket(
    x: Any,
    *,
    iterations: int = 20000,
    restarts: int = 8,
    max_splits: Optional[int] = None,
    max_kept: int = 1 << 25,
    seed: int = 0,
) -> StarBracket:
    """Lower and upper bounds on the star discrepancy, with the gap stated.

    The lower bound is the improved threshold accepting of Gnewuch,
    Wahlström and Winzen (2012): moves in the volume scale ``y^d`` over the
    grid of point coordinates, each box snapped to a critical box before it
    is valued, half the ``restarts`` on each side (open ``vol − count``,
    closed ``count − vol``), cost ``restarts · iterations · n · d``, kept
    against the basic grid search of :func:`star_bounds` run alike. The
    upper bound brackets every corner ``y ∈ [a, b]`` by
    ``max(vol(b) − #[0, a)/n, #[0, b]/n − vol(a))`` (Thiémard 2001) over a
    cover of boxes, each halved along the axis that shrinks
    ``vol(b) − vol(a)`` most, dropping boxes under the lower bound (within
    1e-12 of it: a closed bracket's upper bound is ``lower + 1e-12``).
    The ``max_splits`` budget (at most ``MAX_SPLITS`` = 2^24) is spent in
    two phases: best first (the box of the largest bracket is split)
    until the live boxes hold ``max_kept`` 4-byte words (one per point
    reference plus a byte of counts, ``4d + 8`` per box; ``max_kept`` ≤
    ``MAX_KEPT`` = 2^27, 512 MiB), then depth first against a threshold
    ``u`` lowered pass by pass: each pass that finishes certifies
    ``D* ≤ u`` and holds only its stack (each stack, one per thread, is
    held to ``max_kept`` words too), so the cover's memory no longer ends
    the refinement; the pass that would overrun the budget ends it.
    ``stopped`` says why: ``"closed"`` (upper = lower + 1e-12),
    ``"splits"`` (budget spent), ``"memory"`` (the allocator refused, or
    a depth-first stack would hold more than ``max_kept`` words), or
    ``"resolution"`` (the boxes left can no longer be halved in floating
    point; their brackets are the bound). The default budget is 2^22
    splits, fewer where a split costs more: ``2^35 / (512 d + n)``, at
    least 2^12. At d = 6, n = 4,096 the upper bound reaches about 0.19 at
    2^16 splits, 0.10 at 2^22 (the default, about 4 s of CPU) and 0.08 at
    2^24.
    Same ``seed``, same result on any thread count.
    """
    lo, hi, corner, closed, splits, stopped, by = _core.star_bracket(
        as_points(x),
        as_int("iterations", iterations, 1, 2**32 - 1),
        as_int("restarts", restarts, 1, 2**32 - 1),
        None if max_splits is None else as_int("max_splits", max_splits, 0, MAX_SPLITS),
        as_int("max_kept", max_kept, 0, MAX_KEPT),
        as_int("seed", seed, 0, 2**64 - 1),
    )
    how = {
        "snapping": "improved threshold accepting with snapping (Gnewuch, Wahlström, Winzen 2012)",
        "grid": "threshold accepting on the coordinate grid (Winker, Fang 1997)",
    }[by]
    return StarBracket(lo, hi, tuple(corner), closed, splits, stopped, how)


ALL: Dict[str, Callable[..., float]] = {
    "l2_star": l2_star,
    "generalized": generalized,
    "centered": centered,
    "wrap_around": wrap_around,
    "mixture": mixture,
    "symmetric": symmetric,
    "unanchored": unanchored,
    "diaphony": diaphony,
    "star": star,
}
