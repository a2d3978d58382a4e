"""``pointillist``: sample point sets from the command line.

A thin layer over the public API: every subcommand builds a sampler from
the registry and calls it, so this file doubles as example code.
Exit codes: 0 on success, 1 on an invalid parameter (one line on stderr),
2 on a usage error (argparse).
"""

from __future__ import annotations

import argparse
import inspect
import sys
from typing import Any, Dict, List, Optional

import numpy as np

from pointillist import io
from pointillist.errors import ParameterError
from pointillist.registry import ALL_SAMPLERS

__all__ = ["main"]


def _option_help(cls: Any) -> str:
    params = inspect.signature(cls.__init__).parameters
    opts = []
    for name, p in params.items():
        if name in ("self", "rng") or p.kind == p.VAR_KEYWORD:
            continue
        default = "" if p.default is inspect.Parameter.empty else f"={p.default!r}"
        opts.append(f"{name}{default}")
    return ", ".join(opts)


def _cmd_list(args: argparse.Namespace) -> int:
    from pointillist.sampler import Sequence

    rows = []
    for name, cls in ALL_SAMPLERS.items():
        kind = "sequence" if issubclass(cls, Sequence) else "point set"
        rand = "/".join(cls.randomizations)
        max_dim = getattr(cls, "max_dim", "")
        rows.append((name, kind, str(max_dim), rand, _option_help(cls)))
    head = ("name", "kind", "max dim", "randomisations", "options")
    widths = [max(len(r[i]) for r in rows + [head]) for i in range(4)]
    print("  ".join(h.ljust(w) for h, w in zip(head[:4], widths)) + "  " + head[4])
    for r in rows:
        print("  ".join(c.ljust(w) for c, w in zip(r[:4], widths)) + "  " + r[4])
    return 0


def _load_matrices(path: str) -> np.ndarray:
    if path.endswith(".npy"):
        return np.load(path, allow_pickle=False)
    sets = io.read(path)
    return np.stack(sets) if len(sets) > 1 else sets[0]


def _build(args: argparse.Namespace) -> Any:
    cls = ALL_SAMPLERS[args.name]
    params = inspect.signature(cls.__init__).parameters
    kwargs: Dict[str, Any] = {}
    positional: List[Any] = []
    given = {
        "dim": args.dim,
        "scramble": args.scramble,
        "randomize": args.scramble,
        "order": args.order,
        "shuffle": args.shuffle or None,
        "base": args.base,
        "bases": args.bases,
        "korobov": args.korobov,
        "generating_vector": args.generating_vector,
        "alpha": args.alpha,
        "centered": args.centered or None,
        "matrices": _load_matrices(args.matrices) if args.matrices else None,
    }
    for pname, p in params.items():
        if pname in ("self", "rng"):
            continue
        value = given.get(pname)
        if p.default is inspect.Parameter.empty:
            if value is None:
                raise ParameterError(f"invalid {pname}: {args.name} needs --{pname.replace('_', '-')}")
            positional.append(value)
        elif value is not None:
            kwargs[pname] = value
    unused = [
        k
        for k in ("scramble", "order", "base", "bases", "korobov", "generating_vector", "alpha", "matrices")
        if getattr(args, k) is not None and k not in params and not (k == "scramble" and "randomize" in params)
    ]
    if unused:
        raise ParameterError(
            f"invalid option: {args.name} takes no --{unused[0].replace('_', '-')} (see `pointillist list`)"
        )
    if "rng" in params:
        kwargs["rng"] = args.seed
    return cls(*positional, **kwargs)


def _cmd_sample(args: argparse.Namespace) -> int:
    from pointillist.sampler import Sequence

    if args.n < 0:
        raise ParameterError(f"invalid n: {args.n} is negative; n must be ≥ 0")
    if args.sets < 1:
        raise ParameterError(f"invalid sets: {args.sets}; --sets must be ≥ 1")
    sampler = _build(args)
    if args.sets > 1:
        if not sampler.randomized:
            raise ParameterError(f"invalid sets: {args.name} is deterministic here; choose --scramble to get {args.sets} different sets")
        samplers = sampler.replicate(args.sets)
    else:
        samplers = [sampler]
    if isinstance(sampler, Sequence):
        sets = [s.sample(args.n, start=args.start) for s in samplers]
    else:
        if args.start:
            raise ParameterError(f"invalid start: {args.name} is a point set without random access")
        sets = [s.sample(args.n) for s in samplers]
    io.write(args.output, sets if len(sets) > 1 else sets[0])
    print(f"pointillist: {sampler!r}: {len(sets)} set(s) of {args.n} points -> {args.output}", file=sys.stderr)
    return 0


def _ints(text: str) -> List[int]:
    return [int(t) for t in text.split(",") if t]


def _floats(text: str) -> List[float]:
    return [float(t) for t in text.split(",") if t]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="pointillist",
        description="Point sampling for Monte Carlo and quasi-Monte Carlo integration.",
        epilog="Examples:\n  pointillist list\n  pointillist sample sobol -n 1024 --dim 2 --scramble owen --seed 7 -o pts.npy\n"
        "  pointillist sample halton -n 100 --dim 3 --sets 8 -o sets.dat",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = parser.add_subparsers(dest="command", required=True)
    p_list = sub.add_parser("list", help="every sampler and its options")
    p_list.set_defaults(func=_cmd_list)

    p = sub.add_parser(
        "sample",
        help="write a point set to a file",
        description="Write n points of a sampler to FILE (.npy, .csv, .txt or UTK .dat; '-' for text on stdout).",
    )
    p.add_argument("name", choices=sorted(ALL_SAMPLERS), metavar="NAME", help="sampler (see `pointillist list`)")
    p.add_argument("-n", type=int, required=True, help="number of points")
    p.add_argument("--dim", type=int, default=2, help="coordinates per point (default 2)")
    p.add_argument("--scramble", default=None, help="randomisation token (sampler default if omitted)")
    p.add_argument("--seed", type=int, default=None, help="seed of the randomisation (fresh entropy if omitted)")
    p.add_argument("--sets", type=int, default=1, help="independent randomised replicates (default 1)")
    p.add_argument("--start", type=int, default=0, help="first index of a sequence (default 0)")
    p.add_argument("--order", choices=["natural", "gray"], default=None, help="index order of base-2 nets")
    p.add_argument("--shuffle", action="store_true", help="Burley's nested uniform index shuffle (base-2 nets)")
    p.add_argument("--base", type=int, default=None, help="prime base (van_der_corput, digital_net)")
    p.add_argument("--bases", type=_ints, default=None, help="comma-separated bases (hammersley)")
    p.add_argument("--korobov", type=int, default=None, help="Korobov multiplier (rank1_lattice)")
    p.add_argument("--generating-vector", type=_ints, default=None, help="comma-separated vector (rank1_lattice)")
    p.add_argument("--alpha", type=_floats, default=None, help="comma-separated α (kronecker)")
    p.add_argument("--centered", action="store_true", help="centred strata (latin_hypercube)")
    p.add_argument("--matrices", default=None, help="generator matrices file (.npy of shape (dim, rows, cols), or .dat)")
    p.add_argument("-o", "--output", required=True, help="output file; the extension picks the format")
    p.set_defaults(func=_cmd_sample)
    return parser


def main(argv: Optional[List[str]] = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except (ParameterError, ValueError, TypeError, OSError) as e:
        print(f"pointillist: error: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    raise SystemExit(main())
