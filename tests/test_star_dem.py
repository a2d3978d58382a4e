"""Exact star discrepancy by Dobkin–Eppstein–Mitchell against the enumeration."""

import numpy as np
import pytest
from conftest import outputs_on_thread_counts
from pointillist import ParameterError
from pointillist.metrics import discrepancy


@pytest.mark.parametrize("d", [3, 4])
def test_dem_equals_enumeration_on_random_sets(d: int) -> None:
    rng = np.random.default_rng(d)
    for n in (1, 2, 7, 16, 33, 64):
        x = rng.random((n, d))
        a = discrepancy.star(x, method="dem")
        b = discrepancy.star(x, method="enumeration")
        assert abs(a - b) <= 1e-12, (n, a, b)


def test_dem_equals_enumeration_on_grids_with_ties() -> None:
    rng = np.random.default_rng(7)
    for d in (3, 4, 5):
        x = np.floor(rng.random((20, d)) * 5) / 4  # values 0, 1/4, …, 1
        assert discrepancy.star(x, method="dem") == pytest.approx(discrepancy.star(x, method="enumeration"), abs=1e-12)


def test_dem_known_values() -> None:
    # One point c = (1/2, 1/2, 1/2): the smallest closed box holding it is
    # [0, c], so D* = 1 − 1/8 (open boxes missing it reach only volume 1/2).
    c = np.array([[0.5, 0.5, 0.5]])
    assert discrepancy.star(c, method="dem") == pytest.approx(7 / 8, abs=1e-15)
    # The centred grid {1/(2m), 3/(2m), …}^d: the closed box [0, 1 − 1/(2m)]^d
    # holds every point, D* = 1 − (1 − 1/(2m))^d.
    for m, d in ((2, 3), (3, 3), (2, 4), (4, 3)):
        axes = [(np.arange(m) + 0.5) / m] * d
        g = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, d)
        assert discrepancy.star(g, method="dem") == pytest.approx(1 - (1 - 0.5 / m) ** d, abs=1e-15)


def test_auto_uses_dem_past_the_enumeration() -> None:
    # 3-D, n = 1,500: the enumeration estimate (~1.1e9) is over this limit, DEM's is not.
    x = np.random.default_rng(1).random((1500, 3))
    with pytest.raises(ParameterError, match="exact star discrepancy of 1500 points in 3D"):
        discrepancy.star(x, method="enumeration", max_work=3e8)
    v = discrepancy.star(x, max_work=3e8)
    assert discrepancy.star_bounds(x, max_work=3e8).exact
    b = discrepancy.star_bounds(x, mode="bounds", iterations=2000, restarts=2)
    assert b.lower <= v <= b.upper


def test_dem_refuses_other_dimensions_and_huge_sizes() -> None:
    with pytest.raises(ParameterError, match="3 to 12 dimensions, not 2"):
        discrepancy.star(np.random.default_rng(0).random((10, 2)), method="dem")
    with pytest.raises(ParameterError, match="exact star discrepancy of 4096 points in 6D"):
        discrepancy.star(np.random.default_rng(0).random((4096, 6)), method="dem")
    with pytest.raises(ParameterError, match="method"):
        discrepancy.star(np.random.default_rng(0).random((10, 3)), method="fast")


def test_dem_same_value_on_any_thread_count() -> None:
    code = (
        "import numpy as np\nfrom pointillist.metrics import discrepancy\n"
        "x = np.random.default_rng(3).random((700, 4))\n"
        "print(discrepancy.star(x, method='dem').hex())"
    )
    out = outputs_on_thread_counts(code)
    assert out[0] == out[1]
