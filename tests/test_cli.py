"""The pointillist command line, run as a subprocess (as users run it)."""

import subprocess
import sys

import numpy as np
import pytest

import pointillist as pt


def run(*args):
    return subprocess.run([sys.executable, "-m", "pointillist.cli", *args], capture_output=True, text=True)


def test_list_names_every_sampler():
    r = run("list")
    assert r.returncode == 0
    for name in pt.ALL_SAMPLERS:
        assert name in r.stdout


def test_help():
    r = run("sample", "--help")
    assert r.returncode == 0 and "--scramble" in r.stdout and "--sets" in r.stdout


@pytest.mark.parametrize("ext", [".npy", ".csv", ".txt", ".dat"])
def test_sample_matches_api(tmp_path, ext):
    out = tmp_path / f"p{ext}"
    r = run("sample", "sobol", "-n", "256", "--dim", "3", "--scramble", "owen", "--seed", "7", "-o", str(out))
    assert r.returncode == 0, r.stderr
    (x,) = pt.io.read(out)
    np.testing.assert_array_equal(x, pt.Sobol(3, scramble="owen", rng=7).sample(256))


def test_sets_are_replicates(tmp_path):
    out = tmp_path / "r.npy"
    assert run("sample", "halton", "-n", "10", "--dim", "2", "--seed", "3", "--sets", "4", "-o", str(out)).returncode == 0
    x = np.load(out)
    assert x.shape == (4, 10, 2)
    for k, rep in enumerate(pt.Halton(2, rng=3).replicate(4)):
        np.testing.assert_array_equal(x[k], rep.sample(10))


def test_stdout_holds_only_data():
    r = run("sample", "sobol", "-n", "4", "--scramble", "none", "-o", "-")
    assert r.returncode == 0
    assert r.stdout.split("\n")[:4] == ["0 0", "0.5 0.5", "0.25 0.75", "0.75 0.25"]


def test_defaults_do_something(tmp_path):
    # Each default once: the CLI default scramble is the sampler's default (Owen for Sobol').
    out = tmp_path / "d.npy"
    assert run("sample", "sobol", "-n", "8", "--seed", "1", "-o", str(out)).returncode == 0
    np.testing.assert_array_equal(np.load(out), pt.Sobol(2, rng=1).sample(8))
    assert run("sample", "van_der_corput", "-n", "4", "--dim", "1", "-o", str(out)).returncode == 0
    np.testing.assert_array_equal(np.load(out)[:, 0], [0, 0.5, 0.25, 0.75])


@pytest.mark.parametrize(
    "args, match",
    [
        (["sample", "sobol", "-n", "4", "--dim", "0", "-o", "x.npy"], "dim 0 is outside"),
        (["sample", "sobol", "-n", "-4", "-o", "x.npy"], "negative"),
        (["sample", "van_der_corput", "-n", "4", "--dim", "1", "--base", "4", "-o", "x.npy"], "not a prime"),
        (["sample", "sobol", "-n", "4", "--scramble", "fancy", "-o", "x.npy"], "not one of"),
        (["sample", "grid", "-n", "10", "-o", "x.npy"], "nearest are 9 and 16"),
        (["sample", "sobol", "-n", "4", "-o", "x.json"], "unknown extension"),
        (["sample", "sobol", "-n", "4", "--korobov", "3", "-o", "x.npy"], "takes no --korobov"),
        (["sample", "digital_net_b2", "-n", "4", "-o", "x.npy"], "needs --matrices"),
    ],
)
def test_bad_parameters_exit_1_with_one_line(tmp_path, args, match):
    r = subprocess.run([sys.executable, "-m", "pointillist.cli", *args], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 1
    lines = [line for line in r.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and match in lines[0], r.stderr


def test_usage_errors_exit_2():
    assert run("sample", "nosuch", "-n", "4", "-o", "x.npy").returncode == 2
    assert run("sample", "sobol", "-o", "x.npy").returncode == 2


def test_matrices_file(tmp_path):
    m = np.stack([np.eye(4, dtype=np.uint8), np.eye(4, dtype=np.uint8)[::-1]])
    np.save(tmp_path / "m.npy", m)
    out = tmp_path / "o.npy"
    r = run("sample", "digital_net_b2", "-n", "16", "--matrices", str(tmp_path / "m.npy"), "--scramble", "none", "-o", str(out))
    assert r.returncode == 0, r.stderr
    np.testing.assert_array_equal(np.load(out), pt.DigitalNetB2(m, scramble="none").sample(16))
