"""Star-discrepancy bounds: improved threshold accepting and adaptive bracketing."""

import numpy as np
import pytest
from conftest import outputs_on_thread_counts
from pointillist import ParameterError
from pointillist.metrics import discrepancy


def local(x: np.ndarray, y: np.ndarray, closed: bool) -> float:
    vol = float(np.prod(y))
    if closed:
        return float(np.all(x <= y, axis=1).mean()) - vol
    return vol - float(np.all(x < y, axis=1).mean())


@pytest.mark.parametrize("d", [2, 3, 4])
def test_bracket_holds_the_exact_value(d: int) -> None:
    rng = np.random.default_rng(10 + d)
    for seed in range(4):
        x = rng.random((48, d))
        exact = discrepancy.star(x)
        b = discrepancy.star_bracket(x, iterations=3000, restarts=4, seed=seed, max_splits=20000)
        assert b.lower <= exact + 1e-15 <= b.upper + 2e-15
        assert b.gap == pytest.approx(b.upper - b.lower)
        # The lower bound is the local discrepancy of its own box.
        if b.corner:
            assert local(x, np.array(b.corner), b.closed) == pytest.approx(b.lower, abs=1e-14)


def test_lower_bound_reaches_the_exact_value_in_most_seeds() -> None:
    rng = np.random.default_rng(5)
    hits = 0
    trials = 0
    for d in (3, 4):
        for seed in range(6):
            x = rng.random((40, d))
            exact = discrepancy.star(x)
            b = discrepancy.star_bracket(x, iterations=4000, restarts=4, seed=seed, max_splits=0)
            trials += 1
            hits += abs(b.lower - exact) <= 1e-12
    assert hits >= 0.75 * trials, (hits, trials)  # 10 of 12 when measured


def test_upper_bound_closes_on_small_sets_and_beats_the_grid() -> None:
    x = np.random.default_rng(1).random((64, 3))
    exact = discrepancy.star(x)
    b = discrepancy.star_bracket(x, iterations=4000, restarts=4, max_splits=100000)
    assert b.upper - exact <= 1e-3
    # 5-D, n = 256: the adaptive cover is tighter than the uniform grid of max_cells corners.
    y = np.random.default_rng(2).random((256, 5))
    grid = discrepancy.star_bounds(y, mode="bounds", iterations=2000, restarts=2)
    br = discrepancy.star_bracket(y, iterations=2000, restarts=2, max_splits=50000)
    assert br.upper < 0.8 * grid.upper
    assert br.lower >= grid.lower - 1e-12 or br.lower > 0.9 * grid.lower


def test_degenerate_sets_and_bad_options() -> None:
    for x in (np.zeros((5, 4)), np.ones((3, 6)), np.full((1, 3), 0.5)):
        exact = discrepancy.star(x)
        b = discrepancy.star_bracket(x, iterations=500, restarts=2, max_splits=2000)
        assert b.lower <= exact + 1e-15 <= b.upper + 1e-15
    with pytest.raises(ParameterError, match="iterations"):
        discrepancy.star_bracket(np.zeros((2, 2)), iterations=0)
    with pytest.raises(ParameterError):
        discrepancy.star_bracket(np.full((2, 2), 1.5))


def test_bracket_same_result_on_any_thread_count() -> None:
    code = (
        "import numpy as np\nfrom pointillist.metrics import discrepancy\n"
        "x = np.random.default_rng(3).random((300, 6))\n"
        "b = discrepancy.star_bracket(x, iterations=1000, restarts=6, max_splits=3000, seed=4)\n"
        "print(b.lower.hex(), b.upper.hex(), b.splits)"
    )
    out = outputs_on_thread_counts(code)
    assert out[0] == out[1]


def test_snapping_search_wins_in_6d_and_its_box_is_real() -> None:
    import pointillist

    x = pointillist.Sobol(6, rng=1).sample(1024)
    b = discrepancy.star_bracket(x, iterations=1000, restarts=4, max_splits=0)
    assert b.lower_method.startswith("improved threshold accepting")
    assert local(x, np.array(b.corner), b.closed) == pytest.approx(b.lower, abs=1e-14)
    # The basic grid search with the same budget stays lower (0.0206 against 0.0122 measured).
    basic = discrepancy.star_bounds(x, mode="bounds", iterations=1000, restarts=4, max_cells=729)
    assert b.lower > 1.1 * basic.lower


def test_a_converging_bracket_closes_instead_of_splitting_forever():
    # Found by the fuzz harness: one 1-D point with an unbounded split budget ran on
    # (the brackets near the maximum approach it from above and never reach it).
    b = discrepancy.star_bracket(np.array([[0.63696169]]), iterations=87, restarts=1, max_splits=2**24)
    assert b.stopped == "closed" and b.splits < 200
    assert b.lower == pytest.approx(0.63696169, abs=1e-15) and 0 <= b.upper - b.lower <= 1.1e-12
    x = np.random.default_rng(1).random((24, 4))
    b = discrepancy.star_bracket(x, max_splits=2**24)
    exact = discrepancy.star(x)
    assert b.stopped == "closed" and b.lower <= exact + 1e-15 and exact <= b.upper <= exact + 1.1e-12


def test_the_bracket_memory_is_capped_not_aborted():
    # Found by the fuzz harness: max_kept = 2**31 - 1 grew the box heap until the allocator aborted.
    x = np.array([[0.63696169, 0.26978671]])
    with pytest.raises(ParameterError, match="max_kept"):
        discrepancy.star_bracket(x, max_kept=2**31 - 1)
    # A poor lower bound (one iteration) cannot close the cover: every box where
    # the local discrepancy exceeds it stays (the heap grew without end before the
    # cap). The depth-first passes then spend the budget, the bound on the maximum.
    b = discrepancy.star_bracket(x, iterations=1, restarts=1, max_splits=100000, seed=1, max_kept=1 << 20)
    exact = discrepancy.star(x)
    assert b.lower < exact - 0.1
    assert b.stopped == "splits" and b.splits == 100000 and exact <= b.upper <= exact + 1e-12


def test_the_split_budget_is_capped():
    x = np.random.default_rng(0).random((8, 2))
    with pytest.raises(ParameterError, match="max_splits"):
        discrepancy.star_bracket(x, max_splits=2**24 + 1)
    assert discrepancy.MAX_SPLITS == 2**24


@pytest.mark.parametrize("d", [3, 4])
def test_depth_first_passes_hold_the_exact_value_and_close(d: int) -> None:
    # max_kept too small for the best-first cover: the depth-first passes do the work.
    rng = np.random.default_rng(20 + d)
    for seed in range(3):
        x = rng.random((40, d))
        exact = discrepancy.star(x)
        full = discrepancy.star_bracket(x, iterations=3000, restarts=4, seed=seed, max_splits=2**20)
        small = discrepancy.star_bracket(x, iterations=3000, restarts=4, seed=seed, max_splits=2**20, max_kept=2000)
        assert small.lower == full.lower
        assert small.lower <= exact + 1e-15 <= small.upper + 2e-15
        if full.stopped == "closed":
            # Both covers close on the same floor.
            assert small.stopped == "closed" and small.upper == full.upper
        # A budget that runs out mid-way still leaves a certified bound.
        part = discrepancy.star_bracket(x, iterations=3000, restarts=4, seed=seed, max_splits=3000, max_kept=500)
        assert part.stopped in ("splits", "closed") and part.splits <= 3000
        assert exact <= part.upper + 2e-15 and part.upper >= small.upper - 1e-15


def test_depth_first_passes_tighten_the_6d_bound_and_match_on_any_thread_count() -> None:
    import pointillist

    x = pointillist.Sobol(6, rng=1).sample(1024)
    kw = dict(iterations=500, restarts=2, seed=3)
    # A 4 MiB cover (full near 20,000 splits), then depth-first passes: the bound
    # keeps tightening with the budget (0.2246 and 0.1406 when measured).
    best_first = discrepancy.star_bracket(x, max_splits=20000, max_kept=1 << 20, **kw)
    deep = discrepancy.star_bracket(x, max_splits=400000, max_kept=1 << 20, **kw)
    assert deep.upper < 0.7 * best_first.upper
    assert deep.lower <= deep.upper
    code = (
        "import numpy as np, pointillist\nfrom pointillist.metrics import discrepancy\n"
        "x = pointillist.Sobol(6, rng=1).sample(1024)\n"
        "b = discrepancy.star_bracket(x, iterations=200, restarts=2, max_splits=100000, max_kept=4096, seed=4)\n"
        "print(b.lower.hex(), b.upper.hex(), b.splits, b.stopped)"
    )
    out = outputs_on_thread_counts(code)
    assert out[0] == out[1]
