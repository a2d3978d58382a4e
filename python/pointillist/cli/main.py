"""``pointillist``: sample, measure and compare point sets from the command line.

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
        "rho": args.rho,
        "radius": args.radius,
        "method": args.method,
        "candidates": args.candidates,
        "toroidal": args.toroidal or None,
        "factor": args.factor,
        "iterations": args.iterations,
        "target": args.target,
        "tile": args.tile,
        "chunk": args.chunk,
        "slices": args.slices,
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
        for k in ("scramble", "order", "base", "bases", "korobov", "generating_vector", "alpha", "matrices",
                  "rho", "radius", "method", "candidates", "factor", "iterations",
                  "target", "tile", "chunk", "slices")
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


def _metric_names() -> List[str]:
    from pointillist.metrics import discrepancy

    return [f"discrepancy.{k}" for k in discrepancy.ALL] + [
        "discrepancy.star_bounds",
        "net.t_value",
        "neighbors.min_distance",
        "neighbors.relative_radius",
        "neighbors.nearest_neighbors",
        "spectrum.power_spectrum",
        "spectrum.radial_profile",
        "pair_correlation.pair_correlation",
        "ot.sliced_wasserstein",
    ]


_ALIASES = {"pcf": "pair_correlation.pair_correlation", "spectrum": "spectrum.power_spectrum", "radial": "spectrum.radial_profile"}


def _resolve_metric(name: str) -> str:
    names = _metric_names()
    name = _ALIASES.get(name, name)
    if name in names:
        return name
    matches = [n for n in names if n.split(".", 1)[1] == name]
    if len(matches) == 1:
        return matches[0]
    raise ParameterError(f"invalid metric: {name!r} is not one of {', '.join(names)}")


def _cmd_metric(args: argparse.Namespace) -> int:
    from pointillist.metrics import discrepancy, neighbors, net, pair_correlation, spectrum

    name = _resolve_metric(args.name)
    sets = io.read(args.file)
    family, fn = name.split(".", 1)
    if family == "discrepancy" and fn in discrepancy.ALL:
        kwargs: Dict[str, Any] = {}
        if fn != "star":
            kwargs = {"weights": args.weights, "method": args.method}
        for x in sets:
            print(repr(float(discrepancy.ALL[fn](x, **kwargs))))
        return 0
    if fn == "star_bounds":
        for x in sets:
            b = discrepancy.star_bounds(x, seed=args.seed or 0)
            print(f"{b.lower!r} {b.upper!r} {'exact' if b.exact else 'bounds'}")
        return 0
    if fn == "sliced_wasserstein":
        from pointillist import ot

        for x in sets:
            print(repr(ot.sliced_wasserstein(x, args.target, directions=args.directions, seed=args.seed or 0)))
        return 0
    if fn == "t_value":
        for x in sets:
            print(net.t_value_points(x, base=args.base))
        return 0
    if fn in ("min_distance", "relative_radius"):
        f = getattr(neighbors, fn)
        for x in sets:
            print(repr(float(f(x, toroidal=args.toroidal))))
        return 0
    if fn == "nearest_neighbors":
        print("min mean std")
        for x in sets:
            r = neighbors.nearest_neighbors(x, toroidal=args.toroidal)
            print(f"{r.min!r} {r.mean!r} {r.std!r}")
        return 0
    if family == "spectrum":
        spec = spectrum.power_spectrum(sets, resolution=args.resolution, tolerance=args.tolerance)
        if fn == "power_spectrum":
            if not args.output:
                raise ParameterError("invalid output: spectrum.power_spectrum writes an array; give -o FILE.npy")
            np.save(args.output, spec.power)
            print(f"pointillist: {spec.power.shape} periodogram of {len(sets)} set(s) -> {args.output}", file=sys.stderr)
            return 0
        prof = spectrum.radial_profile(spec)
        table = np.column_stack([prof.radii, prof.mean, prof.anisotropy, prof.counts])
        _emit(args.output, table, "radius mean anisotropy_db count")
        return 0
    g = pair_correlation.pair_correlation(
        sets, r_max=args.r_max, bins=args.bins, sigma=args.sigma, toroidal=args.toroidal
    )
    _emit(args.output, np.column_stack([g.radii, g.values]), "r g")
    return 0


def _emit(path: Optional[str], table: np.ndarray, header: str) -> None:
    if path:
        if path.endswith(".npy"):
            np.save(path, table)
        else:
            np.savetxt(path, table, header=header, comments="")
        print(f"pointillist: {table.shape[0]} rows -> {path}", file=sys.stderr)
    else:
        print(header)
        for row in table:
            print(" ".join(repr(float(v)) for v in row))


def _cmd_report(args: argparse.Namespace) -> int:
    from pointillist import report

    cfg = report.ReportConfig.quick(args.seed) if args.quick else report.ReportConfig(seed=args.seed)
    if args.n is not None:
        if args.n < 16:
            raise ParameterError(f"invalid n: {args.n}; the report needs n >= 16")
        cfg = report.ReportConfig(**{**cfg.__dict__, "n": args.n})
    out = report.build(args.output, config=cfg, progress=not args.no_progress)
    total = sum(out["timings"].values())
    print(f"pointillist: report -> {args.output} ({total:.1f} s)", file=sys.stderr)
    return 0


def _cmd_color_transfer(args: argparse.Namespace) -> int:
    import matplotlib.image as mpimg

    from pointillist import ot

    def load(path: str) -> np.ndarray:
        img = np.asarray(mpimg.imread(path))
        if img.dtype == np.uint8:
            img = img / 255.0
        if img.ndim != 3 or img.shape[-1] not in (3, 4):
            raise ParameterError(f"invalid image: {path} has shape {img.shape}; expected an RGB or RGBA image")
        return np.ascontiguousarray(img[..., :3], dtype=np.float64)

    src, tgt = load(args.source), load(args.target)
    out = ot.color_transfer(src, tgt, trees=args.trees, seed=args.seed)
    mpimg.imsave(args.output, np.clip(out, 0.0, 1.0))
    print(f"pointillist: colours of {args.target} -> {args.output} ({src.shape[1]}x{src.shape[0]}, "
          f"{args.trees} BSP trees)", file=sys.stderr)
    return 0


def _cmd_study(args: argparse.Namespace) -> int:
    from pointillist.studies import convergence

    samplers = {}
    for name in args.samplers:
        if name not in ALL_SAMPLERS:
            raise ParameterError(f"invalid sampler: {name!r} is not one of {', '.join(sorted(ALL_SAMPLERS))}")
        cls = ALL_SAMPLERS[name]
        kwargs: Dict[str, Any] = {"rng": args.seed}
        samplers[name] = cls(args.dim, **kwargs)
    ns = [2**k for k in range(args.min_log2, args.max_log2 + 1)]
    st = convergence(samplers, families=args.family, ns=ns, replicates=args.replicates,
                     integrands=args.integrands, seed=args.seed)
    if args.output:
        st.to_csv(args.output)
        print(f"pointillist: {len(st.rows)} rows -> {args.output}", file=sys.stderr)
    print(st.table())
    return 0


def _ints(text: str) -> List[int]:
    return [int(t) for t in text.split(",") if t]


def _floats(text: str) -> List[float]:
    return [float(t) for t in text.split(",") if t]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="pointillist",
        description="Point sampling for Monte Carlo and quasi-Monte Carlo integration.",
        epilog="Examples:\n  pointillist report -o report.html\n  pointillist list\n"
        "  pointillist sample sobol -n 1024 --dim 2 --scramble owen --seed 7 -o pts.npy\n"
        "  pointillist metric discrepancy.l2_star pts.npy\n"
        "  pointillist sample halton -n 100 --dim 3 --sets 8 -o sets.dat\n"
        "  pointillist study convergence --samplers white_noise sobol --family gaussian",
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
    p.add_argument("--rho", type=float, default=None, help="relative radius ρ in (0, 1] (poisson_disk, default 0.75)")
    p.add_argument("--radius", type=float, default=None, help="absolute minimum distance (poisson_disk)")
    p.add_argument("--method", default=None, help="bridson, dart_throwing or maximal (poisson_disk)")
    p.add_argument("--candidates", type=int, default=None, help="Bridson candidates per active point (poisson_disk, 30)")
    p.add_argument("--toroidal", action="store_true", help="distances on the torus (poisson_disk, sample_elimination)")
    p.add_argument("--factor", type=float, default=None, help="candidates per point (sample_elimination, 5)")
    p.add_argument("--iterations", type=int, default=None, help="iteration budget (lloyd 200, gaussian_blue_noise 300, step_blue_noise 2000, ccvt 200, fpo 200, sot 4096)")
    p.add_argument("--target", default=None, help="ldbn table target: bnot or step; sot 1D targets: midpoint or centroid")
    p.add_argument("--slices", type=int, default=None, help="directions per iteration (sot, default 64)")
    p.add_argument("--tile", type=int, default=None, help="table side: 64, 128 or 256 (ldbn, default 128)")
    p.add_argument("--chunk", type=int, default=None, help="permutation chunk, a power of two <= tile (ldbn, default 16)")
    p.add_argument("-o", "--output", required=True, help="output file; the extension picks the format")
    p.set_defaults(func=_cmd_sample)

    p = sub.add_parser(
        "metric",
        help="measure a point file",
        description="Compute a metric of the point set(s) in FILE; scalar metrics print one line per set, "
        "spectra and PCFs average the sets.",
        epilog="Metrics: " + ", ".join(_metric_names()) + ".\nThe family prefix may be dropped (l2_star); aliases: pcf, spectrum, radial.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("name", metavar="NAME", help="metric, e.g. discrepancy.l2_star or star")
    p.add_argument("file", metavar="FILE", help="points (.npy, .csv, .txt or UTK .dat)")
    p.add_argument("--weights", type=_floats, default=None, help="product weights γ_k, comma-separated (L2 kinds)")
    p.add_argument("--method", choices=["auto", "direct", "fast2d"], default="auto", help="L2 algorithm (default auto)")
    p.add_argument("--toroidal", action=argparse.BooleanOptionalAction, default=True,
                   help="distances on the torus (default) or in the cube")
    p.add_argument("--base", type=int, default=2, help="base of the t-value (default 2)")
    p.add_argument("--resolution", type=int, default=256, help="spectrum frequencies per axis (default 256)")
    p.add_argument("--tolerance", type=float, default=1e-10, help="spectrum NUFFT accuracy (default 1e-10)")
    p.add_argument("--r-max", type=float, default=None, help="PCF largest radius (default 2.5 n^(-1/d))")
    p.add_argument("--bins", type=int, default=None, help="PCF bins (default 100)")
    p.add_argument("--sigma", type=float, default=None, help="PCF kernel width (default 0.05 n^(-1/d))")
    p.add_argument("--seed", type=int, default=None, help="seed of randomised bounds (star_bounds) or directions (sliced_wasserstein)")
    p.add_argument("--target", choices=["cube", "ball", "sphere"], default="cube",
                   help="uniform reference measure (sliced_wasserstein, default cube)")
    p.add_argument("--directions", type=int, default=512, help="directions (sliced_wasserstein, default 512)")
    p.add_argument("-o", "--output", default=None, help="write array results here (.npy or text)")
    p.set_defaults(func=_cmd_metric)

    p = sub.add_parser(
        "report",
        help="write the HTML comparison report (the main job)",
        description="Compare the default samplers (white noise, jittered, Latin hypercube, Halton and Sobol' "
        "with Owen scrambling, Kronecker) on one HTML page: points, spectra, PCFs, discrepancies, convergence.",
    )
    p.add_argument("-o", "--output", default="report.html", help="HTML file (default report.html)")
    p.add_argument("--quick", action="store_true", help="small sizes for a smoke run (seconds)")
    p.add_argument("-n", type=int, default=None, help="points per set for plots and tables (default 1024)")
    p.add_argument("--seed", type=int, default=0, help="seed of every randomisation (default 0)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_report)

    p = sub.add_parser(
        "study",
        help="integration-error convergence study",
        description="MSE of the integration error on n = 2^k for registry samplers (default randomisation), "
        "with fitted log-log slopes.",
    )
    p.add_argument("kind", choices=["convergence"], help="study kind")
    p.add_argument("--samplers", nargs="+", default=["white_noise", "stratified", "sobol"], help="registry names")
    p.add_argument("--family", nargs="+", default=["gaussian", "heaviside"], help="integrand families")
    p.add_argument("--dim", type=int, default=2, help="dimension (default 2)")
    p.add_argument("--min-log2", type=int, default=4, help="smallest n = 2^k (default 4)")
    p.add_argument("--max-log2", type=int, default=14, help="largest n = 2^k (default 14)")
    p.add_argument("--replicates", type=int, default=32, help="randomised replicates (default 32)")
    p.add_argument("--integrands", type=int, default=16, help="integrands per family (default 16)")
    p.add_argument("--seed", type=int, default=0, help="seed (default 0)")
    p.add_argument("-o", "--output", default=None, help="CSV of the tidy table")
    p.set_defaults(func=_cmd_study)

    p = sub.add_parser(
        "color-transfer",
        help="optimal-transport colour transfer between two images",
        description="Give SOURCE the colour palette of TARGET: every pixel takes the colour of its match in a "
        "BSP-OT bijection between the two images' RGB clouds (TARGET is resampled to SOURCE's pixel count). "
        "PNG in and out (JPEG in, with Pillow).",
    )
    p.add_argument("source", metavar="SOURCE", help="image whose structure is kept")
    p.add_argument("target", metavar="TARGET", help="image whose colours are used")
    p.add_argument("-o", "--output", required=True, help="output image (.png)")
    p.add_argument("--trees", type=int, default=16, help="BSP trees (default 16)")
    p.add_argument("--seed", type=int, default=0, help="seed (default 0)")
    p.set_defaults(func=_cmd_color_transfer)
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
