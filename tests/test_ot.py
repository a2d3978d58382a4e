"""Optimal-transport sampling and sliced Wasserstein metrics, end to end."""

from __future__ import annotations

import numpy as np
import pytest

import pointillist as pt
from pointillist import ParameterError
from pointillist.ot import sliced_wasserstein


def test_sot_beats_white_noise_twentyfold() -> None:
    x, rep = pt.SlicedOT(2, iterations=1000, rng=1).run(1024)
    assert x.shape == (1024, 2) and ((0 <= x) & (x < 1)).all() and rep["iterations"] == 1000
    white = pt.WhiteNoise(2, rng=1).sample(1024)
    assert sliced_wasserstein(white) / sliced_wasserstein(x) >= 20
    # Checkpoints: SW² falls from 10 to 100 to 1000 iterations (same trajectory).
    sw = [sliced_wasserstein(pt.SlicedOT(2, iterations=it, rng=1).sample(1024)) for it in (10, 100)]
    assert sw[0] > sw[1] > sliced_wasserstein(x)


def test_sot_ball_and_higher_dimensions() -> None:
    b = pt.SlicedOT(3, iterations=100, slices=32, output="ball", target="centroid", rng=2).sample(1000)
    assert np.linalg.norm(b, axis=1).max() < 1.02
    w = pt.SlicedOT(3, iterations=0, output="ball", rng=2).sample(1000)
    assert sliced_wasserstein(b, "ball") < sliced_wasserstein(w, "ball") / 5
    c = pt.SlicedOT(5, iterations=50, slices=16, rng=3).sample(500)
    assert c.shape == (500, 5) and ((0 <= c) & (c < 1)).all()
    assert np.array_equal(c, pt.SlicedOT(5, iterations=50, slices=16, rng=3).sample(500))


def test_sliced_wasserstein_closed_forms() -> None:
    centre = np.full((2000, 2), 0.5)
    assert abs(sliced_wasserstein(centre, directions=64) - 1 / 12) < 2e-4
    origin = np.zeros((4000, 3))
    assert abs(sliced_wasserstein(origin, "ball", directions=16) - 0.2) < 2e-4
    assert abs(sliced_wasserstein(origin, "sphere", directions=16) - 1 / 3) < 2e-4
    s = pt.warp.sphere_equal_area(pt.Sobol(2, rng=1).sample(1024))
    assert sliced_wasserstein(s, "sphere") < 1e-4


def test_ot_errors() -> None:
    with pytest.raises(ParameterError, match="dim"):
        pt.SlicedOT(0, rng=1).sample(10)
    with pytest.raises(ParameterError, match="slices"):
        pt.SlicedOT(2, slices=0, rng=1).sample(10)
    with pytest.raises(ParameterError, match="target"):
        pt.SlicedOT(2, target="mean")
    with pytest.raises(ParameterError, match="finite"):
        sliced_wasserstein(np.array([[np.nan, 0.0]]))
    with pytest.raises(ParameterError, match="target"):
        sliced_wasserstein(np.zeros((4, 2)), "torus")
    with pytest.raises(ParameterError, match="dim"):
        sliced_wasserstein(np.zeros((4, 11)))
