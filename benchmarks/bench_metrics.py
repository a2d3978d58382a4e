"""Metrics: pointillist vs scipy.stats.qmc.discrepancy side by side, and time-vs-n curves.

Run: python benchmarks/bench_metrics.py [--curves] [--plot curves.png] [--l2]
``--l2``: the L2 discrepancies in 3D-6D, divide and conquer (``method="dac"``)
against the direct O(n²·d) sum, with the speed-up (issue 19: ≥ 20× at
n = 65,536; run it under ``taskset -c 0`` with RAYON_NUM_THREADS=1 for
one-core figures). The curves print the fitted log–log exponent per path.
Prints best-of-k wall times and the ratio scipy / pointillist (scipy with
workers=2). Targets (issue 3, 2 cores): 65,536 2D points L2-star ≥ 1000×,
centred / wrap-around / mixture ≥ 300×; d = 10, n = 16,384 ≥ 5×; PCF of 4,096
points ≤ 20 ms and of 10^6 ≤ 1 s; spectrum of 4,096 points on 256×256 at
1e-10 ≤ 50 ms.
"""

from __future__ import annotations

import argparse
import os
import warnings

import numpy as np
import pointillist as pt
from _timing import best, row
from pointillist.metrics import discrepancy, neighbors, net, pair_correlation, spectrum


def versus_scipy() -> None:
    from scipy.stats import qmc

    x = np.random.default_rng(0).random((65536, 2))
    for ours, method, target in (
        (discrepancy.l2_star, "L2-star", ">= 1000x"),
        (discrepancy.centered_squared, "CD", ">= 300x"),
        (discrepancy.wrap_around_squared, "WD", ">= 300x"),
        (discrepancy.mixture_squared, "MD", ">= 300x"),
    ):
        theirs = best(lambda: qmc.discrepancy(x, method=method, workers=2), repeat=1)
        row(f"{method} 65,536 x 2", best(lambda: ours(x)), theirs, target)
    x = np.random.default_rng(0).random((16384, 10))
    for ours, method in (
        (discrepancy.l2_star, "L2-star"),
        (discrepancy.centered_squared, "CD"),
        (discrepancy.wrap_around_squared, "WD"),
        (discrepancy.mixture_squared, "MD"),
    ):
        theirs = best(lambda: qmc.discrepancy(x, method=method, workers=2), repeat=1)
        row(f"{method} 16,384 x 10", best(lambda: ours(x), repeat=2), theirs, ">= 5x")


def absolute() -> None:
    x4 = pt.WhiteNoise(2, rng=1).sample(4096)
    x6 = pt.WhiteNoise(2, rng=1).sample(10**6)
    row("PCF 4,096 x 2 (100 bins, toroidal)", best(lambda: pair_correlation.pair_correlation(x4)), target="<= 20 ms")
    row(
        "PCF 10^6 x 2 (100 bins, toroidal)",
        best(lambda: pair_correlation.pair_correlation(x6), repeat=2),
        target="<= 1 s",
    )
    row(
        "spectrum 4,096 x 2, 256x256, tol 1e-10",
        best(lambda: spectrum.power_spectrum(x4, resolution=256)),
        target="<= 50 ms",
    )
    row("star discrepancy exact 4,096 x 2", best(lambda: discrepancy.star(x4), repeat=2))
    row("nearest neighbours 10^6 x 2", best(lambda: neighbors.nearest_neighbors(x6), repeat=2))
    s = pt.Sobol(2, rng=1).sample(2**16)
    row("t-value by counting 2^16 x 2", best(lambda: net.t_value_points(s), repeat=2))


def highdim(n: int = 10**5, dims: "tuple[int, ...]" = (4, 5, 6, 7, 8)) -> None:
    """Issue 19: PCF and nearest neighbours of 10^5 points in 4D-8D (k-d tree; target 6D <= 1 s)."""
    print(f"\nPCF / nearest neighbours, n = {n}, white noise (s)")
    for d in dims:
        x = pt.WhiteNoise(d, rng=1).sample(n)
        # The default reach 2.75 n^(-1/d) passes 1/2 from d = 7 at this n: no torus PCF there.
        torus_ok = 2.75 * n ** (-1.0 / d) <= 0.5
        for toroidal in (True, False):
            nn = best(lambda: neighbors.nearest_neighbors(x, toroidal=toroidal), repeat=1)
            if toroidal and not torus_ok:
                pcf_text = "    n/a (r_max + 5 sigma > 1/2)"
            else:
                pcf = best(lambda: pair_correlation.pair_correlation(x, toroidal=toroidal), repeat=1)
                pcf_text = f"{pcf:7.3f}"
            print(
                f"  d={d} toroidal={toroidal!s:<5}  nearest neighbours {nn:7.3f}   PCF (defaults) {pcf_text}",
                flush=True,
            )


def l2_paths(ns: "list[int]" = [16384, 65536]) -> None:  # noqa: B006
    print("\nL2 discrepancies beyond 2D: dac vs direct (s)")
    for d in (3, 4, 5, 6):
        for kind in ("l2_star", "generalized", "centered"):
            for n in ns:
                if kind == "centered" and (d > 3 or n > 16384):
                    continue  # rank 2: the divide and conquer loses here (2^d factor)
                if d >= 5 and n > 16384 and kind != "l2_star":
                    continue  # the target (n = 65,536) is measured on l2_star
                x = pt.WhiteNoise(d, rng=1).sample(n)
                fast = best(lambda: discrepancy.l2(x, kind, method="dac"), repeat=1)
                slow = best(lambda: discrepancy.l2(x, kind, method="direct"), repeat=1)
                a = discrepancy.l2(x, kind, method="dac")[1]
                b = discrepancy.l2(x, kind, method="direct")[1]
                print(
                    f"  d={d} n={n:>6} {kind:<12} dac {fast:8.3f}  direct {slow:8.3f}"
                    f"  x{slow / fast:6.1f}  rel.diff {abs(a - b) / b:.1e}",
                    flush=True,
                )


def fitted_exponent(ns: "list[int]", ts: "list[float]") -> float:
    """Slope of log t against log n over the finite points of the upper half (the asymptote)."""
    pts = [(np.log(n), np.log(t)) for n, t in zip(ns, ts) if np.isfinite(t) and t > 0]
    pts = pts[len(pts) // 2 - 1 :] if len(pts) >= 4 else pts
    if len(pts) < 2:
        return float("nan")
    xs, ys = zip(*pts)
    return float(np.polyfit(xs, ys, 1)[0])


def curves(plot: str | None) -> None:
    ns = [2**k for k in range(10, 18)]
    metrics = {
        "l2_star (2D)": lambda x: discrepancy.l2_star(x),
        "l2_star 3D dac": lambda x: discrepancy.l2_star(_lift(x), method="dac"),
        "l2_star 3D direct": lambda x: discrepancy.l2_star(_lift(x), method="direct") if len(x) <= 2**15 else None,
        "centered (2D)": lambda x: discrepancy.centered(x),
        "star exact (2D)": lambda x: discrepancy.star(x) if len(x) <= 2**15 else None,
        "pcf": lambda x: pair_correlation.pair_correlation(x),
        "spectrum 256^2": lambda x: spectrum.power_spectrum(x, resolution=256),
        "nearest neighbours": lambda x: neighbors.nearest_neighbors(x),
    }
    table = {name: [] for name in metrics}
    print("\ntime vs n (ms):", "".join(f"{n:>10}" for n in ns))
    for name, f in metrics.items():
        for n in ns:
            x = pt.WhiteNoise(2, rng=1).sample(n)
            if f(x) is None:
                table[name].append(np.nan)
                continue
            table[name].append(best(lambda: f(x), repeat=2) * 1e3)
        slope = fitted_exponent(ns, table[name])
        print(f"{name:<24}" + "".join(f"{v:10.2f}" for v in table[name]) + f"   n^{slope:.2f}", flush=True)
    if plot:
        plot_curves(ns, table, plot, "metrics, 2-D white noise")


def plot_curves(ns: "list[int]", table: "dict[str, list[float]]", plot: str, what: str) -> None:
    """Log-log time-vs-n curves, fitted exponent in the legend, load in the title (Agg, no display)."""
    from matplotlib.figure import Figure

    os.makedirs(os.path.dirname(os.path.abspath(plot)), exist_ok=True)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    threads = os.environ.get("RAYON_NUM_THREADS", "all")
    fig = Figure(figsize=(6.5, 4.5))
    ax = fig.subplots()
    for name, ts in table.items():
        ax.loglog(ns, ts, "o-", ms=3, label=f"{name} (n^{fitted_exponent(ns, ts):.2f})")
    ax.set_xscale("log", base=2)
    ax.set_xlabel("n")
    ax.set_ylabel("ms (best of 2)")
    ax.set_title(f"{what}: {os.cpu_count()} cores, RAYON_NUM_THREADS={threads}, load {load:.1f}", fontsize=8)
    ax.legend(fontsize=7)
    fig.savefig(plot, dpi=110, bbox_inches="tight")
    print(f"-> {plot}")


def _lift(x: np.ndarray) -> np.ndarray:
    """The 2D set with a third coordinate (a fixed permutation of the first), for 3D curves."""
    return np.column_stack([x, np.random.default_rng(2).permutation(x[:, 0])])


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--curves", action="store_true", help="also print time-vs-n curves")
    p.add_argument("--plot", default=None, help="write the curves to this PNG")
    p.add_argument("--l2", action="store_true", help="L2 discrepancies in 3D-6D: dac vs direct")
    p.add_argument("--curves-only", action="store_true", help="only the curves (no table)")
    p.add_argument("--highdim", action="store_true", help="PCF and neighbours in 4D-8D (k-d tree)")
    p.add_argument("--dims", default="4,5,6,7,8", help="dimensions of --highdim, comma separated")
    args = p.parse_args()
    warnings.simplefilter("ignore")
    print(f"cores: {os.cpu_count()}  RAYON_NUM_THREADS={os.environ.get('RAYON_NUM_THREADS', 'all')}")
    if args.l2:
        l2_paths()
        return
    if args.highdim:
        highdim(dims=tuple(int(d) for d in args.dims.split(",")))
        return
    if args.curves_only:
        curves(args.plot)
        return
    versus_scipy()
    absolute()
    if args.curves or args.plot:
        curves(args.plot)


if __name__ == "__main__":
    main()
