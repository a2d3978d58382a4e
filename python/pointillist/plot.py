"""Plots of point sets and their measures (matplotlib, imported lazily).

Every function takes data and an optional ``ax``, returns the ``Axes``,
never calls ``plt.show()`` and never changes global rcParams.
"""

from __future__ import annotations

from typing import Any, Mapping, Optional

import numpy as np

__all__ = ["convergence", "pcf", "points", "radial", "spectrum"]


def _ax(ax: Any, figsize: "tuple[float, float]" = (4, 4)) -> Any:
    if ax is not None:
        return ax
    from matplotlib.figure import Figure

    return Figure(figsize=figsize).subplots()


def points(x: Any, ax: Any = None, *, title: Optional[str] = None, size: float = 2.0) -> Any:
    """Scatter of the first two coordinates on the unit square."""
    ax = _ax(ax)
    x = np.asarray(x)
    ax.scatter(x[:, 0], x[:, 1], s=size, c="k", linewidths=0)
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        ax.set_title(title, fontsize=9)
    return ax


def spectrum(s: Any, ax: Any = None, *, title: Optional[str] = None, vmax: float = 2.0) -> Any:
    """The 2D periodogram as an image (DC at the centre; 1 = white noise)."""
    ax = _ax(ax)
    k = s.power.shape[0]
    ext = (-k / 2 - 0.5, k / 2 - 0.5, -k / 2 - 0.5, k / 2 - 0.5)
    ax.imshow(s.power.T, origin="lower", cmap="gray", vmin=0, vmax=vmax, extent=ext, interpolation="nearest")
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        ax.set_title(title, fontsize=9)
    return ax


def radial(profiles: Mapping[str, Any], ax: Any = None, *, n: Optional[int] = None) -> Any:
    """Radial power profiles; the x-axis is in units of sqrt(n) when ``n`` is given."""
    ax = _ax(ax, (6, 3.5))
    scale = np.sqrt(n) if n else 1.0
    for name, p in profiles.items():
        ax.plot(p.radii / scale, p.mean, label=name, lw=1.2)
    ax.axhline(1.0, color="0.6", lw=0.8, ls="--")
    ax.set_xlabel("frequency / sqrt(n)" if n else "frequency (cycles per unit)")
    ax.set_ylabel("radial power")
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=7)
    return ax


def pcf(curves: Mapping[str, Any], ax: Any = None, *, unit: float = 1.0, unit_name: str = "") -> Any:
    """Pair correlation functions; radii are divided by ``unit``."""
    ax = _ax(ax, (6, 3.5))
    for name, g in curves.items():
        ax.plot(g.radii / unit, g.values, label=name, lw=1.2)
    ax.axhline(1.0, color="0.6", lw=0.8, ls="--")
    ax.set_xlabel(f"r / {unit_name}" if unit_name else "r")
    ax.set_ylabel("g(r)")
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=7)
    return ax


def convergence(study: Any, family: str, ax: Any = None) -> Any:
    """MSE against n (log–log) for every sampler of a study, slopes in the legend."""
    ax = _ax(ax, (5, 4))
    for (sampler, fam), slope in study.slopes.items():
        if fam != family:
            continue
        n, mse = study.curve(sampler, fam)
        ax.loglog(n, mse, "o-", ms=3, lw=1.2, label=f"{sampler} ({slope.slope:+.2f})")
    ax.set_xscale("log", base=2)
    ax.set_xlabel("n")
    ax.set_ylabel("MSE")
    ax.set_title(family, fontsize=9)
    ax.legend(fontsize=7)
    return ax
