"""Reading and writing point sets: ``.npy``, ``.csv``, ``.txt`` and UTK's ``.dat``.

UTK's ``.dat`` text format has one point per line (coordinates separated by
whitespace); several point sets are separated by a line starting with ``#``.
``.txt`` is written the same way. ``.csv`` is comma-separated; with several
sets its first column is the set index. ``.npy`` holds ``(n, dim)`` or, for
several sets, ``(sets, n, dim)``.
"""

from __future__ import annotations


import os
import sys
from typing import List, Sequence, TextIO, Union

import numpy as np

from pointillist.errors import ParameterError

__all__ = ["read", "write", "FORMATS"]

FORMATS = (".npy", ".csv", ".txt", ".dat")
PathLike = Union[str, "os.PathLike[str]"]


def _format(path: PathLike) -> str:
    ext = os.path.splitext(os.fspath(path))[1].lower()
    if ext not in FORMATS:
        raise ParameterError(f"invalid file: unknown extension {ext!r}; use one of {', '.join(FORMATS)}")
    return ext


def _as_sets(points: Union[np.ndarray, Sequence[np.ndarray]]) -> List[np.ndarray]:
    if isinstance(points, np.ndarray) and points.ndim == 2:
        return [points]
    sets = [np.asarray(p, dtype=np.float64) for p in points]
    for s in sets:
        if s.ndim != 2:
            raise ParameterError(f"invalid points: each set must be a 2-D (n, dim) array, got {s.ndim} dimensions")
    return sets


def _write_text(sets: List[np.ndarray], out: TextIO, sep: str, set_column: bool) -> None:
    for k, s in enumerate(sets):
        if not set_column and k > 0:
            out.write("#\n")
        if set_column:
            s = np.column_stack([np.full(len(s), k), s]) if len(s) else s
            fmt = ["%d"] + ["%.17g"] * (s.shape[1] - 1) if len(s) else "%.17g"
        else:
            fmt = "%.17g"
        if len(s):
            np.savetxt(out, s, fmt=fmt, delimiter=sep)


def write(path: PathLike, points: Union[np.ndarray, Sequence[np.ndarray]]) -> None:
    """Write one ``(n, dim)`` array or a list of them; ``path="-"`` writes ``.dat`` text to stdout."""
    sets = _as_sets(points)
    if os.fspath(path) == "-":
        _write_text(sets, sys.stdout, " ", False)
        return
    ext = _format(path)
    if ext == ".npy":
        arr = sets[0] if len(sets) == 1 else np.stack(sets)
        np.save(path, arr)
        return
    with open(path, "w", encoding="utf-8") as f:
        if ext == ".csv":
            _write_text(sets, f, ",", len(sets) > 1)
        else:
            _write_text(sets, f, " ", False)


def _parse_text(text: str, name: str, sep: Union[str, None]) -> List[np.ndarray]:
    sets: List[List[List[float]]] = [[]]
    dim = None
    for lineno, line in enumerate(text.splitlines(), 1):
        stripped = line.strip()
        if stripped.startswith("#"):
            if sets[-1]:
                sets.append([])
            continue
        if not stripped:
            continue
        fields = stripped.split(sep) if sep else stripped.split()
        try:
            row = [float(f) for f in fields]
        except ValueError:
            raise ParameterError(f"invalid file: {name} line {lineno}: {stripped[:60]!r} is not a row of numbers") from None
        if dim is None:
            dim = len(row)
        elif len(row) != dim:
            raise ParameterError(f"invalid file: {name} line {lineno} has {len(row)} values, expected {dim}")
        if not all(np.isfinite(row)):
            raise ParameterError(f"invalid file: {name} line {lineno} holds a non-finite value")
        sets[-1].append(row)
    if not sets[-1] and len(sets) > 1:
        sets.pop()
    if dim is None:
        raise ParameterError(f"invalid file: {name} holds no points")
    return [np.ascontiguousarray(s, dtype=np.float64).reshape(-1, dim) for s in sets]


def read(path: PathLike) -> List[np.ndarray]:
    """Read a point file into a list of ``(n, dim)`` arrays (one per set)."""
    ext = _format(path)
    name = os.fspath(path)
    if ext == ".npy":
        try:
            arr = np.load(path, allow_pickle=False)
        except ValueError as e:
            raise ParameterError(f"invalid file: {name} is not a valid .npy file ({e})") from None
        if arr.ndim == 2:
            return [np.ascontiguousarray(arr, dtype=np.float64)]
        if arr.ndim == 3:
            return [np.ascontiguousarray(a, dtype=np.float64) for a in arr]
        raise ParameterError(f"invalid file: {name} holds an array of {arr.ndim} dimensions, expected 2 or 3")
    with open(path, encoding="utf-8") as f:
        text = f.read()
    if ext == ".csv":
        sets = _parse_text(text, name, ",")
        if len(sets) == 1 and sets[0].shape[1] > 1 and _looks_like_set_column(sets[0]):
            col = sets[0][:, 0].astype(int)
            return [np.ascontiguousarray(sets[0][col == k, 1:]) for k in range(col.max() + 1)]
        return sets
    return _parse_text(text, name, None)


def _looks_like_set_column(arr: np.ndarray) -> bool:
    first = arr[:, 0]
    return bool(np.all(first == np.round(first)) and first.max() >= 1 and np.all(np.diff(first) >= 0) and first[0] == 0)


