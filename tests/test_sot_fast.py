"""Issue 19: the sped-up sliced-OT paths give the same bits as before, and the CLI default run works.

The hashes were taken from `main` at 5d53cac (before the speed-up) at sizes the golden
cases (n = 64) do not reach: n >= 256 takes the radix/bucket sorts, and the uniform cube
target with projections takes the exact projected quantiles.

``proj4`` and ``cube5`` (uniform cube target) were retaken at branch ``sot`` after the
piecewise-polynomial cube quantiles (an output change: the points moved by at most 4.6e-13
and 6.7e-11 from the arrays of the former pins, 70ff824106b120b3 and edfb221201dd921c).
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys

import numpy as np
import pointillist as pt
import pytest
from pointillist.cli.main import main
from pointillist.metrics.transport import sliced_wasserstein

CASES = {
    "sot2": ("pt.SlicedOT(2, iterations=64, slices=64, rng=1).sample(1024)", "143fc8e364aab7e3"),
    "sot2c": ("pt.SlicedOT(2, iterations=32, slices=16, target='centroid', rng=3).sample(777)", "13233d54a6de5f12"),
    "sot3": ("pt.SlicedOT(3, iterations=32, slices=16, rng=2).sample(1500)", "8875d68d60ccbbbe"),
    "proj4": (
        "pt.SlicedOT(4, iterations=16, slices=16, projections=[((0,1),16),((2,3),16,0.5),((1,),3)], rng=1).sample(1024)",
        "379693796099a76c",
    ),
    "cube5": ("pt.CubeSOT(5, iterations=8, slices=16, rng=4).sample(600)", "6bf84b9913882763"),
    "cubet": (
        "pt.CubeSOT(2, iterations=8, slices=16, target=np.random.default_rng(0).random((300,2)), rng=4).sample(600)",
        "1eb338d82379cea1",
    ),
    "nes": ("pt.ot.sphere_sot(4096, iterations=10, slices=32, rng=1)[0]", "ce35ee4b2a67de2d"),
    "rot": ("pt.ot.rotation_sot(500, iterations=10, slices=8, rng=1)", "e821ac00db23aab6"),
}


def _hash(x: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(x).tobytes()).hexdigest()[:16]


@pytest.mark.parametrize("name", list(CASES))
def test_bit_identical_to_before(name):
    code, want = CASES[name]
    assert _hash(np.asarray(eval(code))) == want  # noqa: S307 - our own literal cases


@pytest.mark.parametrize("name", ["proj4", "nes"])
def test_same_bits_on_one_and_three_threads(name):
    code, want = CASES[name]
    prog = f"import hashlib, numpy as np, pointillist as pt\nx = np.ascontiguousarray({code})\n"
    prog += "print(hashlib.sha256(x.tobytes()).hexdigest()[:16])"
    for threads in ("1", "3"):
        env = dict(os.environ, RAYON_NUM_THREADS=threads)
        out = subprocess.run([sys.executable, "-c", prog], env=env, capture_output=True, text=True, check=True)
        assert out.stdout.strip() == want, threads


def test_cube_sliced_wasserstein_unchanged():
    # The fused cube CDF/PDF is shared with the metric: same bits as before.
    want = ["0x1.6cb347c0e07bep-13", "0x1.d66964688735bp-13", "0x1.130de04830486p-12", "0x1.67c19ed985ddfp-12"]
    got = [
        float(sliced_wasserstein(np.random.default_rng(1).random((500, d)), target="cube", directions=64, seed=1)).hex()
        for d in (2, 3, 4, 6)
    ]
    assert got == want


def test_cli_sample_sot_writes_the_file(tmp_path, capsys):
    # `-o FILE` used to land in SlicedOT's own `output` option ("not one of cube, ball").
    out = tmp_path / "p.npy"
    assert main(["sample", "sot", "-n", "300", "--iterations", "8", "-o", str(out), "--seed", "1"]) == 0
    pts = np.load(out)
    assert pts.shape == (300, 2) and 0.0 <= pts.min() and pts.max() < 1.0
    ref = pt.SlicedOT(2, iterations=8, rng=1).sample(300)
    np.testing.assert_array_equal(pts, ref)
    ball = tmp_path / "b.npy"
    args = [
        "sample",
        "sot",
        "-n",
        "300",
        "--iterations",
        "8",
        "--sampler-output",
        "ball",
        "-o",
        str(ball),
        "--seed",
        "1",
    ]
    assert main(args) == 0
    b = np.load(ball)
    assert (b < 0).any() and np.abs(b).max() < 1.1  # ball coordinates (SOT may overshoot the sphere slightly)
