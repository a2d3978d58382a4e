"""PoissonDisk(method="parallel"): exact n, ρ, the distance bound, determinism (issue 19)."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pointillist as pt
import pytest
from pointillist.errors import ParameterError
from pointillist.metrics import neighbors
from scipy.spatial import cKDTree


def min_distance(x: np.ndarray, toroidal: bool) -> float:
    tree = cKDTree(x, boxsize=1.0 if toroidal else None)
    d, _ = tree.query(x, k=2)
    return float(d[:, 1].min())


def rho_of(x: np.ndarray, toroidal: bool) -> float:
    n, d = x.shape
    return min_distance(x, toroidal) / (2 * neighbors.packing_radius(n, d))


@pytest.mark.parametrize("toroidal", [True, False])
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_exact_n_over_seeds(dim: int, toroidal: bool) -> None:
    for seed in range(6):
        for n in (1, 2, 7, 100, 1000, 2345):
            x = pt.PoissonDisk(dim, method="parallel", toroidal=toroidal, rng=seed).sample(n)
            assert x.shape == (n, dim)
            assert np.all((x >= 0) & (x < 1))
            if n >= 100:
                # The default radius starts at ρ = 0.75 (3D 0.76) and is lowered only when short.
                assert rho_of(x, toroidal) >= (0.70 if dim > 1 else 0.6), (dim, toroidal, seed, n)


def test_rho_at_1e5_2d() -> None:
    x = pt.PoissonDisk(2, method="parallel", rng=3).sample(10**5)
    assert x.shape == (10**5, 2)
    rho = rho_of(x, True)
    assert 0.74 <= rho < 0.80, rho


@pytest.mark.parametrize("toroidal", [True, False])
@pytest.mark.parametrize("dim", [2, 3, 4])
def test_no_pair_closer_than_radius_and_nearly_maximal(dim: int, toroidal: bool) -> None:
    n = {2: 20000, 3: 5000, 4: 400}[dim]
    r = 2 * 0.7 * neighbors.packing_radius(n, dim)
    x = pt.PoissonDisk(dim, radius=r, method="parallel", toroidal=toroidal, rng=11).fill()
    assert min_distance(x, toroidal) >= r
    # Nearly maximal: the saturated count gives ρ well above Bridson's 0.73 in 2D.
    rho_sat = 0.7 * (len(x) / n) ** (1 / dim)
    assert rho_sat > {2: 0.755, 3: 0.76, 4: 0.74}[dim] - (0.02 if not toroidal else 0.0), rho_sat
    # Coverage of the torus/square: no probe farther than 1.05 r from the set in 2D.
    if dim == 2:
        g = np.random.default_rng(0).random((20000, 2))
        far, _ = cKDTree(x, boxsize=1.0 if toroidal else None).query(g)
        assert far.max() < 1.05 * r


@pytest.mark.parametrize("toroidal", [True, False])
def test_default_radius_stops_inside_the_saturated_run(toroidal: bool) -> None:
    # sample(n) stops the run after the round that reaches n: its points are
    # points of the saturated run at the same radius and seed (the same first
    # rounds), which holds more.
    n = 20000
    for dim in (2, 3):
        rho = {2: 0.75, 3: 0.76}[dim]
        x = pt.PoissonDisk(dim, method="parallel", toroidal=toroidal, rng=7).sample(n)
        r = 2 * rho * neighbors.packing_radius(n, dim)
        full = pt.PoissonDisk(dim, radius=r, method="parallel", toroidal=toroidal, rng=7).fill()
        assert len(full) > n
        saturated = {row.tobytes() for row in full}
        assert all(row.tobytes() in saturated for row in x), dim
        assert min_distance(x, toroidal) >= r


def test_same_output_on_any_thread_count() -> None:
    code = (
        "import hashlib, pointillist as pt;"
        "a = pt.PoissonDisk(2, method='parallel', rng=5).sample(30000);"
        "b = pt.PoissonDisk(3, method='parallel', toroidal=False, rng=6).sample(5000);"
        "print(hashlib.sha256(a.tobytes() + b.tobytes()).hexdigest())"
    )
    out = set()
    for threads in ("1", "3"):
        env = {**os.environ, "RAYON_NUM_THREADS": threads}
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
        out.add(r.stdout.strip())
    assert len(out) == 1
    # And in-process: the same seed twice, a different seed differs.
    s = pt.PoissonDisk(2, method="parallel", rng=5)
    assert np.array_equal(s.sample(3000), s.sample(3000))
    assert not np.array_equal(s.sample(3000), pt.PoissonDisk(2, method="parallel", rng=4).sample(3000))


def test_uniform_marginals() -> None:
    # Grid and halo bookkeeping must not bias the density: counts per 8x8 bin.
    x = pt.PoissonDisk(2, method="parallel", toroidal=False, rng=2).sample(64000)
    h, _, _ = np.histogram2d(x[:, 0], x[:, 1], bins=8, range=[[0, 1], [0, 1]])
    assert np.abs(h - 1000).max() < 60


def test_errors() -> None:
    with pytest.raises(ParameterError, match="parallel method covers dims 1 to 4"):
        pt.PoissonDisk(5, method="parallel")
    with pytest.raises(ParameterError, match="not one of"):
        pt.PoissonDisk(2, method="paralel")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="only .* points fit"):
        pt.PoissonDisk(2, rho=0.9, method="parallel", rng=1).sample(1000)
    with pytest.raises(ParameterError, match="grid cells"):
        pt.PoissonDisk(2, radius=1e-5, method="parallel").fill()


def test_default_method_unchanged() -> None:
    # The default is still Bridson (its output is pinned by the golden test).
    assert pt.PoissonDisk(2).method == "bridson"
