"""What the CLI prints when something goes wrong (issue 11): one line each, no tracebacks."""

import signal
import subprocess
import sys
import time

import numpy as np
import pointillist as pt
import pytest

CLI = [sys.executable, "-m", "pointillist.cli"]


def run(*args, cwd=None):
    return subprocess.run([*CLI, *args], capture_output=True, text=True, cwd=cwd)


def lines(text):
    return [line for line in text.splitlines() if line.strip()]


def test_warning_is_one_line_without_a_path(tmp_path):
    r = run("sample", "sobol", "-n", "100", "--seed", "1", "-o", "x.npy", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    warned = [line for line in lines(r.stderr) if "warning" in line]
    assert len(warned) == 1 and warned[0].startswith("pointillist: warning: the window start=0, n=100")
    assert ".py" not in r.stderr and "BalanceWarning" not in r.stderr
    assert len(lines(r.stderr)) == 2  # the warning and the summary line


def test_showwarning_is_restored_after_main(tmp_path, monkeypatch):
    import warnings

    from pointillist.cli.main import main

    monkeypatch.chdir(tmp_path)
    before = warnings.showwarning
    assert main(["sample", "sobol", "-n", "3", "--seed", "1", "-o", "x.npy"]) == 0
    assert warnings.showwarning is before


@pytest.mark.parametrize(
    "args",
    [
        ["metric", "pcf", "missing.npy"],
        ["metric", "l2_star", "here.npy", "missing.npy"],
        ["sample", "lloyd", "-n", "16", "--seed", "1", "-o", "here.npy"],  # control: it works
    ],
)
def test_missing_input_file_is_one_line(tmp_path, args):
    pt.io.write(tmp_path / "here.npy", pt.WhiteNoise(2, rng=1).sample(16))
    r = run(*args, cwd=tmp_path)
    if "missing.npy" not in args:
        assert r.returncode == 0, r.stderr
        return
    assert r.returncode == 1
    assert lines(r.stderr) == ["pointillist: error: missing.npy: no such file or directory"]
    assert r.stdout == ""  # every file is read before any result is printed


def test_metric_takes_several_files(tmp_path):
    a, b = pt.Sobol(2, rng=1).sample(64), pt.Halton(2, rng=2).sample(32)
    pt.io.write(tmp_path / "a.npy", a)
    pt.io.write(tmp_path / "b.csv", b)
    r = run("metric", "l2_star", "a.npy", "b.csv", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    blocks = r.stdout.strip().split("\n\n")
    assert [blk.splitlines()[0] for blk in blocks] == ["==> a.npy <==", "==> b.csv <=="]
    for blk, x in zip(blocks, (a, b)):
        assert float(blk.splitlines()[1]) == pt.metrics.discrepancy.l2_star(x)
    one = run("metric", "l2_star", "a.npy", cwd=tmp_path)
    assert one.stdout.strip() == repr(float(pt.metrics.discrepancy.l2_star(a)))  # one file: no label
    r = run("metric", "pcf", "a.npy", "b.csv", "-o", "g.txt", cwd=tmp_path)
    assert r.returncode == 1 and lines(r.stderr) == [
        "pointillist: error: invalid output: -o takes the result of one FILE, got 2 files"
    ]


def test_ctrl_c_is_one_line_and_exit_130(tmp_path):
    # The child must not inherit an ignored SIGINT (background jobs of a non-interactive shell do).
    p = subprocess.Popen(
        [*CLI, "sample", "lloyd", "-n", "200000", "-o", "x.npy"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=tmp_path,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    # 3 s: past the imports even on a loaded machine (a signal during
    # `import numpy` is the interpreter's, not the CLI's; Lloyd on 200,000
    # points runs far longer).
    time.sleep(3.0)
    assert p.poll() is None, "lloyd finished within 3 s: raise n"
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    assert p.returncode == 130, err
    assert lines(err) == ["pointillist: interrupted"]
    assert out == "" and not (tmp_path / "x.npy").exists()


def test_color_transfer_bad_output_extension(tmp_path):
    mpimg = pytest.importorskip("matplotlib.image")
    mpimg.imsave(tmp_path / "s.png", np.random.default_rng(0).random((4, 4, 3)))
    r = run("color-transfer", "s.png", "s.png", "-o", "x.bogus", cwd=tmp_path)
    assert r.returncode == 1
    assert lines(r.stderr) == [
        "pointillist: error: invalid output: x.bogus has extension '.bogus'; images are written as "
        ".png, .jpg, .jpeg, .bmp"
    ]
    assert not (tmp_path / "x.bogus").exists()
    r = run("color-transfer", "s.png", "nothere.png", "-o", "x.png", cwd=tmp_path)
    assert r.returncode == 1 and lines(r.stderr) == ["pointillist: error: nothere.png: no such file or directory"]
