"""Property-based fuzzing of the readers and writers, every registered
sampler and every metric (issue 12).

Property: each call returns, or raises ``ValueError`` (``ParameterError``
included) or ``MemoryError``, within ``LIMIT`` seconds. Never another
exception type, never a ``PanicException``, never an abort or a hang.
``TypeError`` is accepted only where the case put non-numeric junk
(a string, ``None``, a list) where a number belongs; such cases are drawn
with ``junk=True``.

Cases run in one long-lived worker process (``tests/_fuzz_worker.py``,
4 GiB address space), so an abort or a hang is reported with its case
instead of killing pytest; the worker is restarted after one.

Sizes are bounded so every example is fast: at most 64 points, dims up to
8 (plus a few huge dims with one point), and options that set the amount of
work (``iterations``, ``slices``, ...) take small or past-the-limit values,
never a valid huge one.

Profiles: ``ci`` (the default; fixed examples, derandomised, about a
minute for the file) and ``fuzz`` (``make fuzz``: random examples until
``FUZZ_SECONDS``, 600 by default, are spent across the tests).
"""

from __future__ import annotations

import functools
import math
import os
import pathlib
import pickle
import select
import struct
import subprocess
import sys
import time

import numpy as np
import pointillist as pt
import pointillist.metrics
import pointillist.ot
import pytest
from conftest import FACTORIES
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pointillist.schema import schema

HERE = pathlib.Path(__file__).resolve().parent
#: Seconds one case may take (the lesser of its wall and CPU time, so a loaded
#: machine does not count); the worker is killed as hung LIMIT + 20 s of wall time in.
LIMIT = 10.0
PROFILE = os.environ.get("HYPOTHESIS_PROFILE", "ci")
FUZZ_SECONDS = float(os.environ.get("FUZZ_SECONDS", "600"))

_COMMON = dict(deadline=None, suppress_health_check=list(HealthCheck), database=None)
settings.register_profile("ci", max_examples=40, derandomize=True, **_COMMON)
settings.register_profile("fuzz", max_examples=200, derandomize=False, **_COMMON)
SETTINGS = settings.get_profile(PROFILE)

# ---------------------------------------------------------------- the worker


class Worker:
    """The worker process: ``run(kind, payload)`` gives its outcome, or
    ``("died", rc, stderr)`` / ``("hang", ...)``."""

    def __init__(self) -> None:
        self.proc: subprocess.Popen | None = None

    def _start(self) -> None:
        env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(HERE), os.environ.get("PYTHONPATH", "")])}
        self.proc = subprocess.Popen(
            [sys.executable, str(HERE / "_fuzz_worker.py")],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            env=env,
        )

    def _read(self, size: int, end: float) -> bytes:
        assert self.proc is not None and self.proc.stdout is not None
        fd = self.proc.stdout.fileno()
        buf = b""
        while len(buf) < size:
            left = end - time.monotonic()
            if left <= 0 or not select.select([fd], [], [], left)[0]:
                raise TimeoutError
            chunk = os.read(fd, size - len(buf))
            if not chunk:
                raise EOFError
            buf += chunk
        return buf

    def _kill(self) -> str:
        assert self.proc is not None
        self.proc.kill()
        _, err = self.proc.communicate()
        self.proc = None
        return err.decode(errors="replace")[-1500:]

    def run(self, kind: str, payload: object) -> tuple:
        if self.proc is None:
            self._start()
        assert self.proc is not None and self.proc.stdin is not None
        data = pickle.dumps((kind, payload))
        self.proc.stdin.write(struct.pack("<Q", len(data)) + data)
        self.proc.stdin.flush()
        end = time.monotonic() + LIMIT + 20  # the first case also imports pointillist
        try:
            (size,) = struct.unpack("<Q", self._read(8, end))
            return pickle.loads(self._read(size, end))
        except TimeoutError:
            return ("hang", "", (), self._kill(), LIMIT, None)
        except EOFError:
            rc = self.proc.wait()
            return ("died", str(rc), (), self._kill(), 0.0, None)

    def close(self) -> None:
        if self.proc is not None:
            self.proc.stdin.close()  # type: ignore[union-attr]
            self.proc.wait(timeout=30)
            self.proc = None


WORKER = Worker()


@pytest.fixture(scope="module", autouse=True)
def _worker():
    yield
    WORKER.close()


def check(kind: str, payload: object, junk: bool = False, describe: str = "") -> tuple:
    """Runs one case and asserts the property; returns the outcome."""
    out = WORKER.run(kind, payload)
    status, cls, mro, msg, seconds, _ = out
    case = describe or f"{kind} {payload!r}"[:600]
    assert status not in ("died", "hang"), f"{status} ({cls}) on {case}:\n{msg}"
    assert seconds <= LIMIT, f"took {seconds:.1f} s: {case}"
    if status == "error":
        assert cls != "PanicException", f"panic on {case}: {msg}"
        ok = "ValueError" in mro or cls == "MemoryError" or (junk and cls == "TypeError")
        assert ok, f"{cls} on {case}: {msg}"
    return out


def drive(test):
    """The test once (``ci``), or repeated until its share of ``FUZZ_SECONDS`` is spent (``fuzz``)."""

    def run(*args, **kwargs):
        if PROFILE != "fuzz":
            return test(*args, **kwargs)
        end = time.monotonic() + FUZZ_SECONDS / N_TESTS
        while time.monotonic() < end:
            test(*args, **kwargs)

    return functools.wraps(test)(run)


# ------------------------------------------------------------- strategies

JUNK = st.sampled_from(["", "3", "x", None, [1], b"1", object.__name__])
HUGE_INTS = [2**31 - 1, 2**31, 2**32, 2**53 + 1, 2**63 - 1, 2**63, 2**64, 2**70, 10**30]
INTS = st.one_of(
    st.integers(-3, 70),
    st.integers(-(2**70), 2**70),
    st.sampled_from([-1, 0, 1, -(2**63) - 1, -(2**63), *HUGE_INTS]),
)
#: Options that set the amount of work: small values, or past any limit.
WORK_INTS = st.one_of(st.integers(-(2**70), 40), st.sampled_from([-1, 0, 1, 2**63, 2**64, 2**70, 10**30]))
WORK = {"iterations", "sweeps", "capacity", "neighbors", "slices", "candidates", "max_failures", "probes_per_point"}
FLOATS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(-2, 2),
    st.sampled_from([math.nan, math.inf, -math.inf, 0.0, -0.0, 5e-324, 1e-300, 1e300, -1.0, 1.0]),
)


def option_value(opt, name: str):
    if opt.kind == "int":
        return WORK_INTS if name in WORK or opt.name in WORK else INTS
    if opt.kind == "float":
        return FLOATS
    if opt.kind == "bool":
        return st.booleans()
    if opt.kind == "choice":
        return st.one_of(st.sampled_from(opt.choices), st.sampled_from(["", "OWEN", "none ", "bogus"]))
    if opt.kind == "ints":
        return st.lists(INTS, max_size=6)
    if opt.kind == "floats":
        return st.lists(FLOATS, max_size=6)
    return None  # arrays and free-form options keep the factory's value


@st.composite
def points(draw, min_n: int = 0, max_n: int = 48, max_dim: int = 6):
    """Point arrays: mostly in [0, 1), with NaN, inf, out-of-range values,
    empty sets, one point, odd shapes and a few huge dims."""
    shape_kind = draw(st.sampled_from(["2d"] * 8 + ["1d", "3d", "huge dim", "scalar"]))
    if shape_kind == "scalar":
        return np.float64(draw(FLOATS))
    if shape_kind == "huge dim":
        shape = (draw(st.integers(0, 2)), draw(st.sampled_from([64, 1000, 40000])))
    elif shape_kind == "1d":
        shape = (draw(st.integers(min_n, max_n)),)
    elif shape_kind == "3d":
        shape = (draw(st.integers(0, 3)), draw(st.integers(0, 8)), draw(st.integers(0, 3)))
    else:
        shape = (draw(st.integers(min_n, max_n)), draw(st.integers(0, max_dim)))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    x = rng.random(shape)
    if x.size and draw(st.booleans()):
        specials = [math.nan, math.inf, -math.inf, -0.5, 1.0, 1.5, 1e300, -0.0, np.nextafter(1.0, 0.0)]
        k = draw(st.integers(1, min(4, x.size)))
        flat = x.reshape(-1)
        for _ in range(k):
            flat[draw(st.integers(0, x.size - 1))] = draw(st.sampled_from(specials))
    if draw(st.integers(0, 9)) == 0:
        x = x.astype(draw(st.sampled_from([np.float32, np.int64, np.uint8, np.complex128, np.bool_])))
    if draw(st.integers(0, 19)) == 0:
        x = np.asfortranarray(x) if x.ndim > 1 else x[::-1]
    return x


# ----------------------------------------------------------------- samplers


@pytest.mark.parametrize("name", sorted(FACTORIES))
@drive
@SETTINGS
@given(data=st.data())
def test_sampler_options(name, data):
    sch = schema(name)
    _, n0 = FACTORIES[name]
    overrides = {}
    junk = False
    for opt in sch.options:
        strat = option_value(opt, name)
        if strat is None or opt.name == "progress" or not data.draw(st.booleans(), label=f"set {opt.name}"):
            continue
        if opt.kind in ("int", "float") and data.draw(st.integers(0, 14)) == 0:
            overrides[opt.name] = data.draw(JUNK)
            junk = True
        else:
            overrides[opt.name] = data.draw(strat, label=opt.name)
    n = data.draw(st.one_of(st.integers(-3, 64), st.just(n0), st.sampled_from(HUGE_INTS)), label="n")
    start = index = None
    if sch.kind == "sequence":
        how = data.draw(st.sampled_from(["sample", "start", "point"]))
        if how == "start":
            start = data.draw(INTS, label="start")
        elif how == "point":
            index = data.draw(INTS, label="index")
    check("sampler", (name, overrides, n, start, index), junk, f"{name}({overrides}).sample({n}, {start=}, {index=})")


# ------------------------------------------------------------------ metrics

_D = "pointillist.metrics.discrepancy."
_STAR = ("StarBounds", "StarBracket", "star", "star_bounds", "star_bracket")
L2 = [_D + k for k in pt.metrics.discrepancy.__all__ if k not in ("ALL", "l2", *_STAR)]


def metric_cases():
    """(target, args strategy, kwargs strategy) for every public metric."""
    x = points()
    small = points(max_n=24, max_dim=4)
    b = st.booleans()
    seed = st.one_of(st.integers(-5, 100), st.sampled_from(HUGE_INTS))
    yield from (
        (
            t,
            st.tuples(x),
            st.fixed_dictionaries(
                {},
                optional={
                    "weights": st.lists(FLOATS, max_size=7),
                    "method": st.sampled_from(["auto", "direct", "fast2d", "x"]),
                },
            ),
        )
        for t in L2
    )
    yield _D + "l2", st.tuples(x, st.sampled_from([*pt.metrics.discrepancy.KINDS, "bogus"])), st.just({})
    yield (
        _D + "star",
        st.tuples(small),
        st.fixed_dictionaries(
            {"method": st.sampled_from(["auto", "enumeration", "dem", "bogus"])},
            optional={"max_work": st.one_of(FLOATS, st.just(1e6))},
        ),
    )
    yield (
        _D + "star_bracket",
        st.tuples(small),
        st.fixed_dictionaries(
            {"iterations": st.integers(-2, 200), "restarts": st.integers(-1, 3)},
            optional={
                "max_splits": st.one_of(st.integers(-2, 5000), st.sampled_from(HUGE_INTS)),
                "max_kept": st.one_of(st.integers(-2, 5000), st.sampled_from(HUGE_INTS)),
                "seed": seed,
            },
        ),
    )
    yield (
        _D + "star_bounds",
        st.tuples(small),
        st.fixed_dictionaries(
            {"iterations": st.integers(-2, 200), "restarts": st.integers(-1, 3)},
            optional={
                "max_cells": st.one_of(st.integers(-2, 5000), st.sampled_from(HUGE_INTS)),
                "seed": seed,
                "max_work": FLOATS,
                "mode": st.sampled_from(["auto", "bounds", "exact", "bogus"]),
            },
        ),
    )
    nb = "pointillist.metrics.neighbors."
    for f in ("nearest_neighbors", "min_distance", "relative_radius"):
        yield nb + f, st.tuples(x), st.fixed_dictionaries({}, optional={"toroidal": b})
    yield nb + "packing_radius", st.tuples(INTS, INTS), st.just({})
    net = "pointillist.metrics.net."
    mats = st.builds(
        lambda s, shape, base, dt: np.random.default_rng(s).integers(-1, base + 1, size=shape).astype(dt),
        st.integers(0, 2**32 - 1),
        st.tuples(st.integers(0, 4), st.integers(0, 12), st.integers(0, 12)),
        st.integers(1, 5),
        st.sampled_from([np.uint8, np.int64, np.float64, np.uint32]),
    )
    base = st.one_of(st.integers(-1, 7), st.sampled_from(HUGE_INTS))
    opt_m = st.one_of(st.none(), st.integers(-1, 70))
    for f in ("t_value", "t_value_pairs"):
        yield net + f, st.tuples(mats), st.fixed_dictionaries({}, optional={"base": base, "m": opt_m})
    yield net + "t_value_points", st.tuples(small), st.fixed_dictionaries({}, optional={"base": base})
    yield (
        net + "generator_matrices",
        st.tuples(
            st.sampled_from(["sobol", "niederreiter", "halton", ""]),
            st.one_of(st.integers(-2, 40), st.sampled_from(HUGE_INTS)),
        ),
        st.fixed_dictionaries({}, optional={"m": st.integers(-2, 70)}),
    )
    yield (
        "pointillist.metrics.pair_correlation.pair_correlation",
        st.tuples(st.one_of(x, st.lists(small, max_size=3))),
        st.fixed_dictionaries(
            {},
            optional={
                "r_min": FLOATS,
                "r_max": st.one_of(st.none(), FLOATS),
                "bins": st.one_of(st.none(), st.integers(-2, 300), st.sampled_from(HUGE_INTS)),
                "sigma": st.one_of(st.none(), FLOATS),
                "toroidal": b,
            },
        ),
    )
    sp = "pointillist.metrics.spectrum."
    yield (
        sp + "power_spectrum",
        st.tuples(st.one_of(points(max_n=32, max_dim=3), st.lists(points(max_n=16, max_dim=2), max_size=3))),
        st.fixed_dictionaries(
            {},
            optional={
                "resolution": st.one_of(st.integers(-2, 40), st.sampled_from([2**20, 2**21, *HUGE_INTS])),
                "tolerance": FLOATS,
                "method": st.sampled_from(["nufft", "direct", "fft", ""]),
            },
        ),
    )
    yield (
        sp + "radial_profile",
        st.tuples(
            st.builds(lambda p: pt.metrics.spectrum.Spectrum(p, np.arange(2.0), 1, 1), points(max_n=16, max_dim=3))
        ),
        st.just({}),
    )
    yield (
        sp + "variance_prediction",
        st.tuples(
            st.builds(lambda p: pt.metrics.spectrum.Spectrum(p, np.arange(2.0), 1, 1), points(max_n=16, max_dim=3)),
            INTS,
        ),
        st.fixed_dictionaries({}, optional={"integrand": st.sampled_from(["gaussian", "disk", "box"]), "size": FLOATS}),
    )
    yield (
        "pointillist.metrics.integration.family",
        st.tuples(st.sampled_from([*pt.metrics.integration.FAMILIES, "bogus"])),
        st.fixed_dictionaries({}, optional={"dim": st.integers(-2, 12), "count": st.integers(-2, 40), "seed": seed}),
    )
    ot = "pointillist.ot."
    yield (
        ot + "sliced_wasserstein",
        st.tuples(x, st.sampled_from(["cube", "ball", "sphere", "x"])),
        st.fixed_dictionaries(
            {}, optional={"directions": st.one_of(st.integers(-2, 64), st.sampled_from(HUGE_INTS)), "seed": seed}
        ),
    )
    yield (
        ot + "bsp_matching",
        st.one_of(st.tuples(x, x), st.builds(lambda p: (p, p[::-1].copy() if np.ndim(p) >= 1 else p), x)),
        st.fixed_dictionaries(
            {},
            optional={
                "trees": st.one_of(st.integers(-2, 8), st.sampled_from(HUGE_INTS)),
                "gaussian": st.sampled_from([True, False, "auto"]),
                "seed": seed,
            },
        ),
    )
    for f in ("riesz_energy", "nearest_angles", "cap_discrepancy", "lorentz_to_poincare"):
        extra = {"riesz_energy": {"s": FLOATS}, "cap_discrepancy": {"centers": st.integers(-2, 64), "seed": seed}}.get(
            f, {}
        )
        yield ot + f, st.tuples(x), st.fixed_dictionaries({}, optional=extra)
    yield (
        ot + "spherical_fibonacci",
        st.tuples(st.one_of(st.integers(-3, 100), st.sampled_from(HUGE_INTS))),
        st.just({}),
    )
    yield (
        ot + "density_samples",
        st.tuples(points(max_n=8, max_dim=8), st.one_of(st.integers(-3, 100), st.sampled_from(HUGE_INTS))),
        st.fixed_dictionaries({}, optional={"rng": st.integers(0, 9)}),
    )
    yield (
        ot + "color_transfer",
        st.tuples(points(max_n=16, max_dim=4), points(max_n=16, max_dim=4)),
        st.fixed_dictionaries({}, optional={"trees": st.integers(-1, 4), "seed": seed}),
    )


METRICS = {t.rpartition(".")[2]: (t, a, k) for t, a, k in metric_cases()}


@pytest.mark.parametrize("metric", sorted(METRICS))
@drive
@SETTINGS
@given(data=st.data())
def test_metric(metric, data):
    target, args, kwargs = METRICS[metric]
    a = data.draw(args, label="args")
    k = data.draw(kwargs, label="kwargs")
    check("call", (target, a, k), describe=f"{metric}(*{a!r}, **{k!r})"[:1500])


# ----------------------------------------------------------- readers/writers

FORMATS = [".npy", ".csv", ".txt", ".dat"]


@st.composite
def file_bytes(draw):
    """Random bytes, or text that looks almost like a point file."""
    how = draw(st.sampled_from(["bytes", "text", "npy"]))
    if how == "bytes":
        return draw(st.binary(max_size=300))
    if how == "npy":
        import io

        buf = io.BytesIO()
        np.save(buf, draw(points(max_n=8, max_dim=4)), allow_pickle=False)
        raw = bytearray(buf.getvalue())
        for _ in range(draw(st.integers(0, 4))):
            if raw:
                raw[draw(st.integers(0, len(raw) - 1))] = draw(st.integers(0, 255))
        cut = draw(st.integers(0, len(raw)))
        return bytes(raw[:cut]) if draw(st.booleans()) else bytes(raw)
    tokens = st.sampled_from(
        ["0", "1", "0.5", "-1", "nan", "inf", "1e400", "2", "#", "x", "", " ", "\t", ";", "1e12", "9" * 30]
    )
    seps = st.sampled_from([",", " ", "\t", ", "])
    lines = st.lists(st.builds(lambda ts, s: s.join(ts), st.lists(tokens, max_size=4), seps), max_size=8)
    text = "\n".join(draw(lines)) + draw(st.sampled_from(["", "\n", "\r\n"]))
    return text.encode(draw(st.sampled_from(["utf-8", "utf-16", "latin-1"])), errors="replace")


@pytest.mark.parametrize("ext", FORMATS)
@drive
@SETTINGS
@given(data=file_bytes())
def test_read_random_bytes(ext, data):
    check("read_bytes", (data, ext), describe=f"read({ext}) of {data!r}"[:1500])


@pytest.mark.parametrize("ext", FORMATS)
@drive
@SETTINGS
@given(value=st.one_of(points(max_n=12, max_dim=4), st.lists(points(max_n=6, max_dim=3), max_size=4)))
def test_write_then_read(ext, value):
    out = check("round_trip", (value, ext), describe=f"write+read({ext}) of {value!r}"[:1500])
    if out[0] == "ok":
        # Whatever write accepted must read back exactly (as the sets write saw).
        sets, _ = pt.io._as_sets(value)
        back = out[5]
        assert len(back) == len(sets)
        for got, want in zip(back, sets):
            np.testing.assert_array_equal(got, np.asarray(want, dtype=np.float64))


N_TESTS = len(FACTORIES) + len(METRICS) + 2 * len(FORMATS)


# -------------------------------------------------------------- regressions

#: Every finding of this harness, as (kind, payload, expected): "error" is a
#: ParameterError, "ok" a return within 2 s.
REGRESSIONS = {
    # OverflowError from the binding's unsigned conversion.
    "packing_radius negative dim": ("call", ("pointillist.metrics.neighbors.packing_radius", (0, -1), {}), "error"),
    "sliced_wasserstein negative seed": (
        "call",
        ("pointillist.ot.sliced_wasserstein", (np.zeros((4, 2)), "cube"), {"seed": -1}),
        "error",
    ),
    "bsp_matching huge seed": (
        "call",
        ("pointillist.ot.bsp_matching", (np.zeros((4, 2)), np.zeros((4, 2))), {"seed": 2**64}),
        "error",
    ),
    "cap_discrepancy negative seed": (
        "call",
        ("pointillist.ot.cap_discrepancy", (np.eye(3),), {"seed": -1}),
        "error",
    ),
    "sliced_wasserstein directions 2**63": (
        "call",
        ("pointillist.ot.sliced_wasserstein", (np.zeros((4, 2)), "cube"), {"directions": 2**63}),
        "error",
    ),
    # ZeroDivisionError: a target without pixels.
    "color_transfer empty target": (
        "call",
        ("pointillist.ot.color_transfer", (np.zeros((4, 3)), np.zeros((0, 3))), {}),
        "error",
    ),
    # TypeError: a float32 spectrum reached the core.
    "radial_profile float32": (
        "call",
        (
            "pointillist.metrics.spectrum.radial_profile",
            (pt.metrics.spectrum.Spectrum(np.ones((4, 4), np.float32), np.arange(4.0), 1, 1),),
            {},
        ),
        "ok",
    ),
    # IndexError from a 1-D array.
    "lorentz_to_poincare 1-D": ("call", ("pointillist.ot.lorentz_to_poincare", (np.zeros(3),), {}), "error"),
    # PanicException (capacity overflow), then an abort on the allocation.
    "spherical_fibonacci 2**63-1": ("call", ("pointillist.ot.spherical_fibonacci", (2**63 - 1,), {}), "error"),
    "spherical_fibonacci 2**31-1": ("call", ("pointillist.ot.spherical_fibonacci", (2**31 - 1,), {}), "error"),
    "density_samples m = 2**31-1": (
        "call",
        ("pointillist.ot.density_samples", (np.ones((1, 1)), 2**31 - 1), {}),
        "error",
    ),
    # Aborts: the transport state of 2^31 - 1 points was allocated unchecked.
    **{
        f"{name} n = 2**31-1": ("sampler", (name, {}, 2**31 - 1, None, None), "error")
        for name in ("sot", "cube_sot", "sphere_sot", "projective_sot", "hyperbolic_sot")
    },
    # Aborts (make fuzz, 2026-12-24): 2^31 - 1 trees or directions allocated unchecked.
    **{
        f"{fn} trees 2**31-1": ("call", (f"pointillist.ot.{fn}", args, {"trees": 2**31 - 1}), "error")
        for fn, args in (
            ("bsp_matching", (np.full((1, 1), 0.6), np.full((1, 1), 0.6))),
            ("bsp_partial_matching", (np.full((1, 1), 0.6), np.full((2, 1), 0.6))),
            ("bsp_transport_plan", (np.full((1, 1), 0.6), np.full((2, 1), 0.6))),
        )
    },
    "sliced_wasserstein directions 2**31-1": (
        "call",
        ("pointillist.ot.sliced_wasserstein", (np.full((1, 1), 0.6), "cube"), {"directions": 2**31 - 1}),
        "error",
    ),
    # IndexError: a 3-D array with no set in it.
    "pair_correlation empty stack": (
        "call",
        ("pointillist.metrics.pair_correlation.pair_correlation", (np.zeros((0, 0, 0)),), {}),
        "error",
    ),
    # Segmentation fault: the enumeration's recursion (one frame a
    # coordinate) overflowed a worker thread's stack.
    "star one point in 40000-D": (
        "call",
        ("pointillist.metrics.discrepancy.star", (np.full((1, 40000), 0.5),), {"method": "enumeration"}),
        "ok",
    ),
    # 20 s: choosing the split axis cost O(d²) per split.
    "star_bracket two points in 1000-D": (
        "call",
        (
            "pointillist.metrics.discrepancy.star_bracket",
            (np.random.default_rng(0).random((2, 1000)),),
            {"iterations": 1, "restarts": 1},
        ),
        "ok",
    ),
    # 23 s and a 2 GiB grid: the default resolution 256 in 3-D.
    "power_spectrum 3-D default resolution": (
        "call",
        ("pointillist.metrics.spectrum.power_spectrum", (np.random.default_rng(0).random((60, 3)),), {}),
        "ok",
    ),
    # 23 s for 100 points: a tiny sigma built 8192² grid cells per step.
    "gaussian_blue_noise tiny sigma": (
        "sampler",
        ("gaussian_blue_noise", {"sigma": 2.7820445328460724e-294}, 100, None, None),
        "ok",
    ),
}


@pytest.mark.parametrize("case", sorted(REGRESSIONS))
def test_regression(case):
    kind, payload, expected = REGRESSIONS[case]
    status, cls, mro, msg, seconds, _ = check(kind, payload, describe=case)
    if expected == "error":
        assert status == "error" and "ParameterError" in mro, (status, cls, msg)
        assert "invalid" in msg, msg
    else:
        assert status == "ok", (cls, msg)
        assert seconds < 2.0, f"{case} took {seconds:.1f} s"
