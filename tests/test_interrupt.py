"""Ctrl-C stops every call that can run long (issue 12).

Each case starts in its own subprocess with a size that takes well over
5 s, gets SIGINT one second after the call began, and the call must raise
``KeyboardInterrupt`` (no ``PanicException``) within ``LATENCY`` = 0.5 s of
the signal, as the issue asks. The child stamps the moment the exception
reaches Python with ``time.monotonic()`` (one clock for every process on
the machine); freeing the call's buffers and the interpreter's shutdown
come after that and are allowed ``EXIT`` seconds more. Cases run one
after another (each uses every core), about 2 s apiece (5 s for the known
slow one below, marked xfail): the module takes about 40 s (80 s while six
more were xfails that ran to the 10 s cut-off). A case that
finishes before the signal is a failure too (its size no longer tests
anything). ``void_and_cluster`` is not listed: its largest size (128)
finishes in under a second.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from typing import Dict

import pytest

pytestmark = pytest.mark.interrupt

#: Seconds from SIGINT to the KeyboardInterrupt in the caller (the issue's 0.5 s).
LATENCY = 0.5
#: Seconds from SIGINT to the process's exit (buffers freed, interpreter shut down).
EXIT = 5.0
#: Seconds the call runs before SIGINT.
DELAY = 1.0
#: Cases signalled at another time than DELAY.
DELAYS = {
    # Later: the damped-Newton steps of BNOT (CG solves) after the first diagrams.
    "bnot_newton": 4.0,
    # Sooner: 3^15 rows of 4 factors now take under a second on a quiet machine.
    "orthogonal_array": 0.4,
}

_BIG = "10**6"  # an iteration budget that is never reached
CASES = {
    "lloyd": f"pt.Lloyd(iterations={_BIG}, tolerance=0.0, rng=1).sample(200_000)",
    "ccvt": f"pt.Ccvt(iterations={_BIG}, rng=1).sample(100_000)",
    "fpo": f"pt.Fpo(iterations={_BIG}, tolerance=0.0, rng=1).sample(100_000)",
    "step_blue_noise": f"pt.StepBlueNoise(iterations={_BIG}, rng=1).sample(100_000)",
    "fattal": f"pt.Fattal(sweeps={_BIG}, rng=1).sample(100_000)",
    "gaussian_blue_noise": f"pt.GaussianBlueNoise(iterations={_BIG}, rng=1).sample(100_000)",
    "sot": f"pt.SlicedOT(2, iterations={_BIG}, rng=1).sample(100_000)",
    "sphere_sot": f"pt.SphereSOT(3, iterations={_BIG}, rng=1).sample(100_000)",
    "sphere_lloyd": f"pt.SphereLloyd(iterations={_BIG}, tolerance=0.0, rng=1).sample(200_000)",
    "hyperbolic_sot": f"pt.HyperbolicSOT(2, iterations={_BIG}, rng=1).sample(100_000)",
    "sample_lloyd": f"pt.SampleLloyd(3, iterations={_BIG}, rng=1).sample(100_000)",
    "pmj02bn": "pt.Pmj02bn(rng=1).sample(2**24)",
    "poisson_disk": "pt.PoissonDisk(2, rng=1).sample(3 * 10**6)",
    "poisson_disk_parallel": "pt.PoissonDisk(3, method='parallel', rng=1).sample(10**6)",
    "sample_elimination": "pt.SampleElimination(2, rng=1).sample(2 * 10**6)",
    "discrepancy.star": "discrepancy.star(rng.random((4000, 3)), max_work=1e14, method='enumeration')",
    "discrepancy.star_bracket": "discrepancy.star_bracket(rng.random((4096, 6)), max_splits=2**24)",
    "discrepancy.star_dem": "discrepancy.star(rng.random((3000, 6)), max_work=1e14, method='dem')",
    "spectrum": "spectrum.power_spectrum(rng.random((200_000, 2)), resolution=512, method='direct')",
    "pair_correlation": "pair_correlation.pair_correlation(rng.random((2 * 10**6, 5)), toroidal=False)",
    "bsp_matching": "pt.ot.bsp_matching(rng.random((2 * 10**6, 3)), rng.random((2 * 10**6, 3)))",
    "riesz_energy": "pt.ot.riesz_energy(unit(rng.normal(size=(10**5, 3))))",
    "bnot": f"pt.Bnot(iterations={_BIG}, rng=1).sample(300_000)",
    "bnot_newton": f"pt.Bnot(iterations={_BIG}, rng=1).sample(300_000)",
    "semi_discrete_w2": "pt.metrics.transport.semi_discrete_w2(rng.random((10**6, 2)))",
    "orthogonal_array": "pt.OrthogonalArray(4, construction='bush', strength=15, rng=1).sample(3**15)",
    "design.orthogonal_array": "pt.design.orthogonal_array(construction='bush', strength=16, levels=3, factors=4, rng=1)",
}

#: Known not to stop in time: the core loop does not poll its Cancel often
#: enough, or at all. Strict, so a fix shows up. None now: bnot was one (its
#: conjugate-gradient solve polled every 64 iterations, 0.3-1 s at n = 300,000;
#: it now polls every iteration).
SLOW_TO_STOP: Dict[str, str] = {}

#: Slow cases whose latency sits at the limit, so they pass on some runs; not
#: strict, or CI would fail at random. Lloyd's triangulation runs on a helper
#: thread while the step polls (it was 0.9 to 2.1 s).
_BORDERLINE: set = set()

_SCRIPT = """
import sys, time, warnings
import numpy as np
import pointillist as pt
import pointillist.ot
from pointillist.metrics import discrepancy, pair_correlation, spectrum
warnings.simplefilter("ignore")
rng = np.random.default_rng(0)
unit = lambda v: v / np.linalg.norm(v, axis=1, keepdims=True)
args = None
print("ready", flush=True)
try:
    {call}
except KeyboardInterrupt:
    print("interrupted at", repr(time.monotonic()), file=sys.stderr, flush=True)
    raise
print("finished", flush=True)
"""


@pytest.mark.parametrize(
    "name",
    [
        pytest.param(k, marks=pytest.mark.xfail(strict=k not in _BORDERLINE, reason=SLOW_TO_STOP[k]))
        if k in SLOW_TO_STOP
        else k
        for k in sorted(CASES)
    ],
)
def test_ctrl_c_stops_promptly(name):
    p = subprocess.Popen(
        [sys.executable, "-c", _SCRIPT.format(call=CASES[name])],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONFAULTHANDLER": "1"},
    )
    try:
        assert p.stdout is not None
        assert p.stdout.readline().strip() == "ready", p.stderr.read() if p.stderr else ""
        delay = DELAYS.get(name, DELAY)
        time.sleep(delay)
        assert p.poll() is None, f"{name} finished within {delay} s: raise its size"
        p.send_signal(signal.SIGINT)
        sent = time.monotonic()
        try:
            out, err = p.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            p.kill()
            out, err = p.communicate()
            pytest.fail(f"{name} still ran 10 s after SIGINT")
        took = time.monotonic() - sent
    finally:
        if p.poll() is None:
            p.kill()
            p.communicate()
    assert "finished" not in out, f"{name} ignored SIGINT and ran to the end"
    assert "PanicException" not in err, err[-2000:]
    assert p.returncode != 0 and "KeyboardInterrupt" in err, (p.returncode, err[-2000:])
    stamp = [line for line in err.splitlines() if line.startswith("interrupted at ")]
    assert stamp, err[-2000:]
    stopped = float(stamp[0].split()[-1]) - sent
    print(f"{name}: the call stopped {stopped:.3f} s after SIGINT, the process exited after {took:.3f} s")
    assert stopped <= LATENCY, f"{name} took {stopped:.2f} s to stop after SIGINT"
    assert took <= EXIT, f"{name} took {took:.2f} s to exit after SIGINT"
