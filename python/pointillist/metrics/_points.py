"""Input conversion shared by the metrics: NumPy in, borrowed by the core."""

from __future__ import annotations

from typing import Any, List, Sequence, Union

import numpy as np

from pointillist.errors import ParameterError

__all__ = ["as_int", "as_points", "as_sets"]


def as_points(x: Any, name: str = "points") -> np.ndarray:
    """A C-contiguous float64 ``(n, dim)`` array; 1-D input is one column."""
    arr = np.ascontiguousarray(x, dtype=np.float64)
    if arr.ndim == 1:
        arr = arr.reshape(-1, 1)
    if arr.ndim != 2:
        raise ParameterError(f"invalid {name}: expected an (n, dim) array, got shape {arr.shape}")
    if arr.shape[1] == 0:
        raise ParameterError(f"invalid {name}: the array has no columns (shape {arr.shape})")
    return arr


def as_sets(x: Union[Any, Sequence[Any]]) -> List[np.ndarray]:
    """One point set, or a list of them (a 3-D array counts as a list)."""
    if isinstance(x, (list, tuple)):
        if not x:
            raise ParameterError("invalid points: need at least one point set")
        return [as_points(s) for s in x]
    arr = np.asarray(x)
    if arr.ndim == 3:
        if arr.shape[0] == 0:
            raise ParameterError(f"invalid points: a stack of shape {arr.shape} holds no point set; need at least one")
        return [as_points(s) for s in arr]
    return [as_points(arr)]


def as_int(name: str, value: Any, low: int, high: int = 2**63 - 1) -> int:
    """An integer option in ``low..=high`` (a ParameterError otherwise, never an OverflowError)."""
    import operator

    try:
        v = operator.index(value)
    except TypeError:
        raise ParameterError(f"invalid {name}: {value!r} is not an integer") from None
    if not low <= v <= high:
        raise ParameterError(f"invalid {name}: {v} is outside {low}..={high}")
    return v
