"""Star discrepancy: exact DEM in 3-D/4-D and the bounds bracket in 6-D (issue 19).

Run single-core for comparable figures:
    taskset -c 0 python benchmarks/bench_star.py
Targets: d = 3, n = 4,096 exact in <= 5 s; d = 4, n = 1,024 exact in <= 10 s;
d = 6, n = 4,096: the bracket [lower, upper] (was [0.0059, 0.55]).
"""

import argparse
import time
from typing import Any, Callable, Tuple

import numpy as np
import pointillist
from pointillist.metrics import discrepancy


def timed(f: Callable[[], Any]) -> Tuple[Any, float]:
    t = time.perf_counter()
    v = f()
    return v, time.perf_counter() - t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--splits", type=int, default=1 << 24, help="bracketing splits at d = 6 (at most 2^24)")
    ap.add_argument("--iterations", type=int, default=2000, help="threshold-accepting iterations at d = 6")
    ap.add_argument("--skip-enumeration", action="store_true", help="skip the slow old exact path")
    a = ap.parse_args()
    rng = np.random.default_rng(1)
    for d, n in ((3, 4096), (4, 1024)):
        for name, x in (("uniform", rng.random((n, d))), ("sobol", pointillist.Sobol(d, rng=1).sample(n))):
            v, t = timed(lambda: discrepancy.star(x, method="dem", max_work=1e300))
            print(f"exact DEM   d={d} n={n:5d} {name:8s} D*={v:.6f}  {t:7.3f} s", flush=True)
    if not a.skip_enumeration:
        x = rng.random((1024, 3))
        v, t = timed(lambda: discrepancy.star(x, method="enumeration", max_work=1e300))
        v2, t2 = timed(lambda: discrepancy.star(x, method="dem", max_work=1e300))
        print(f"d=3 n=1024: enumeration {t:.3f} s, DEM {t2:.3f} s, |diff| = {abs(v - v2):.1e}", flush=True)
    x = pointillist.Sobol(6, rng=1).sample(4096)
    old, t = timed(lambda: discrepancy.star_bounds(x, mode="bounds"))
    print(f"d=6 n=4096 old star_bounds: [{old.lower:.4f}, {old.upper:.4f}]  {t:.2f} s", flush=True)
    b, t = timed(lambda: discrepancy.star_bracket(x, iterations=a.iterations, restarts=8, max_splits=a.splits))
    print(
        f"d=6 n=4096 star_bracket: [{b.lower:.4f}, {b.upper:.4f}] gap {b.gap:.4f} ratio {b.ratio:.1f}"
        f" splits {b.splits} stopped {b.stopped}; lower by {b.lower_method}  {t:.2f} s",
        flush=True,
    )


if __name__ == "__main__":
    main()
