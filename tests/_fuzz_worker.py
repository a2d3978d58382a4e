"""Runs fuzz cases sent by tests/test_fuzz.py and answers with their outcome.

One long-lived process per test module: it reads length-prefixed pickles
``(kind, payload)`` on stdin and writes ``(status, class, mro, message,
seconds)`` back (seconds: the lesser of wall and CPU time). It runs under
a 4 GiB address space, so an unchecked allocation fails fast; an abort or
a hang kills only this process, which the parent sees and reports with the
case that caused it.
"""

from __future__ import annotations

import importlib
import os
import pickle
import resource
import struct
import sys
import tempfile
import time
import warnings

import numpy as np


def _sampler(payload):
    from conftest import FACTORIES

    name, overrides, n, start, index = payload
    make, _ = FACTORIES[name]
    base = make(1)
    params = base._params()
    pos_names = base._positional()
    pos = [params.pop(k) for k in pos_names]
    for key, value in overrides.items():
        if key in pos_names:
            pos[pos_names.index(key)] = value
        else:
            params[key] = value
    rng = {"rng": 1} if base.randomized else {}
    s = type(base)(*pos, **params, **rng)
    if index is not None:
        return s.point(index)
    if start is not None:
        return s.sample(n, start=start)
    return s.sample(n)


def _call(payload):
    target, args, kwargs = payload
    module, _, attr = target.rpartition(".")
    f = importlib.import_module(module)
    for part in attr.split("/"):
        f = getattr(f, part)
    return f(*args, **kwargs)


def _read_bytes(payload):
    import pointillist as pt

    data, ext = payload
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "points" + ext)
        with open(path, "wb") as f:
            f.write(data)
        return pt.io.read(path)


def _round_trip(payload):
    import pointillist as pt

    value, ext = payload
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "points" + ext)
        pt.io.write(path, value)
        back = pt.io.read(path)
    return back


KINDS = {"sampler": _sampler, "call": _call, "read_bytes": _read_bytes, "round_trip": _round_trip}


def _recv(stream):
    head = stream.read(8)
    if len(head) < 8:
        return None
    (size,) = struct.unpack("<Q", head)
    return pickle.loads(stream.read(size))


def _send(stream, obj):
    data = pickle.dumps(obj)
    stream.write(struct.pack("<Q", len(data)) + data)
    stream.flush()


def main():
    resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))
    warnings.simplefilter("ignore")
    import pointillist  # noqa: F401 - import once, before the first case

    inp, out = sys.stdin.buffer, sys.stdout.buffer
    sys.stdout = sys.stderr  # stray prints must not corrupt the protocol
    while True:
        msg = _recv(inp)
        if msg is None:
            return
        kind, payload = msg
        t, c = time.perf_counter(), time.process_time()
        try:
            result = KINDS[kind](payload)
            extra = None
            if kind == "round_trip":
                extra = [np.asarray(r) for r in result]
            reply = ("ok", "", (), "", extra)
        except BaseException as e:  # noqa: BLE001 - classify everything
            reply = ("error", type(e).__name__, tuple(c.__name__ for c in type(e).__mro__), str(e)[:500], None)
        # The lesser of wall and CPU time (all threads): a loaded machine
        # stretches wall time, not CPU time, and a call that really runs
        # long has both; a call blocked without CPU hits the parent's
        # wall-clock cut-off as a "hang".
        seconds = min(time.perf_counter() - t, time.process_time() - c)
        _send(out, (*reply[:4], seconds, reply[4]))


if __name__ == "__main__":
    main()
