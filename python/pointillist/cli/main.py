"""``pointillist``: sample, measure and compare point sets from the command line.

A thin layer over the public API: every subcommand builds a sampler from
the registry and calls it, so this file doubles as example code.
Exit codes: 0 on success, 1 on an invalid parameter or a missing file (one
line on stderr), 2 on a usage error (argparse), 130 on Ctrl-C (one line, no
traceback). Warnings are printed as one line, ``pointillist: warning: ...``.
"""

from __future__ import annotations

import argparse
import importlib
import inspect
import os
import sys
import warnings
from typing import Any, Dict, List, Optional, TextIO, Tuple, Type, Union

import numpy as np

from pointillist import io
from pointillist.errors import ParameterError
from pointillist.registry import ALL_SAMPLERS

__all__ = ["main"]


def _option_help(sch: Any) -> str:
    return ", ".join(o.name if o.required else f"{o.name}={o.default!r}" for o in sch.options)


def _cmd_list(args: argparse.Namespace) -> int:
    from pointillist.schema import all_schemas

    rows = []
    for sch in all_schemas():
        max_dim = getattr(sch.cls, "max_dim", "")
        rows.append((sch.name, sch.kind, sch.domain, str(max_dim), "/".join(sch.randomizations), _option_help(sch)))
    head = ("name", "kind", "domain", "max dim", "randomisations", "options")
    widths = [max(len(r[i]) for r in rows + [head]) for i in range(5)]
    print("  ".join(h.ljust(w) for h, w in zip(head[:5], widths)) + "  " + head[5])
    for r in rows:
        print("  ".join(c.ljust(w) for c, w in zip(r[:5], widths)) + "  " + r[5])
    print("\n`pointillist sample NAME --help` explains a sampler's options.")
    return 0


def _load_array(path: str) -> np.ndarray:
    sets = io.read(path)
    return np.stack(sets) if len(sets) > 1 else sets[0]


def _literal(text: str) -> Any:
    import ast

    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        raise argparse.ArgumentTypeError(f"{text!r} is not a Python literal") from None


def _int(text: str) -> int:
    try:
        return int(text.replace("_", ""), 0)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None


_RESERVED = ("output", "seed", "sets", "start", "n", "help")


def _dest(o: Any) -> str:
    """The argparse destination of a sampler option: prefixed like its flag when its
    name is a flag of `sample` itself (else `-o FILE` became SOT's ``output``)."""
    return "sampler_" + o.name if o.name in _RESERVED else o.name


def _add_option(sp: argparse.ArgumentParser, o: Any) -> None:
    """One CLI flag from an option's schema entry."""
    bits = [o.help] if o.help else []
    if o.range:
        bits.append(f"range {o.range}")
    if not o.required:
        bits.append(f"default {o.default!r}")
    text = "; ".join(bits).replace("%", "%%")
    # A sampler option named like a flag of `sample` itself gets a prefix.
    flags = ["--sampler-" + o.name.replace("_", "-")] if o.name in _RESERVED else [o.flag]
    if o.name == "randomize":
        flags.append("--scramble")
    kw: Dict[str, Any] = {"dest": _dest(o), "default": None, "help": text}
    if o.kind == "bool":
        sp.add_argument(*flags, action=argparse.BooleanOptionalAction, **kw)
        return
    if o.kind == "int":
        kw.update(type=_int, metavar="INT")
    elif o.kind == "float":
        kw.update(type=float, metavar="FLOAT")
    elif o.kind == "choice":
        kw.update(choices=list(o.choices), metavar="{" + ",".join(o.choices) + "}")
    elif o.kind == "ints":
        kw.update(type=_ints, metavar="INT,INT,...")
    elif o.kind == "floats":
        kw.update(type=_floats, metavar="X,X,...")
    elif o.kind == "path":
        kw.update(type=str, metavar="FILE")
    elif o.kind == "array":
        kw.update(type=str, metavar="FILE")
        kw["help"] = (text + "; read from a point file (.npy, .csv, .txt, .dat)").lstrip("; ")
    else:
        kw.update(type=_literal, metavar="LITERAL")
        kw["help"] = (text + "; a Python literal").lstrip("; ")
    if o.required and o.name != "dim":
        kw["required"] = True
    sp.add_argument(*flags, **kw)


def _add_sample(sub: Any) -> None:
    from pointillist.schema import all_schemas

    p = sub.add_parser(
        "sample",
        help="write a point set to a file",
        description="Write n points of a sampler to FILE (.npy, .csv, .txt or UTK .dat; '-' for text on stdout). "
        "`pointillist sample NAME --help` lists NAME's options; names are case-insensitive.",
    )
    names = p.add_subparsers(dest="name", metavar="NAME", required=True)
    for sch in all_schemas():
        sp = names.add_parser(
            sch.name,
            help=sch.summary,
            description=f"{sch.summary}.\n\nkind: {sch.kind}; domain: {sch.domain}; "
            f"randomisations: {', '.join(sch.randomizations)}.",
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
        sp.add_argument("-n", type=_int, required=True, metavar="INT", help="number of points")
        sp.add_argument(
            "-o", "--output", required=True, help="output file; the extension picks the format ('-': stdout)"
        )
        sp.add_argument(
            "--seed",
            type=_int,
            default=None,
            metavar="INT",
            help="seed of the randomisation (fresh entropy if omitted)",
        )
        sp.add_argument(
            "--sets", type=_int, default=1, metavar="INT", help="independent randomised replicates (default 1)"
        )
        if sch.kind == "sequence":
            sp.add_argument(
                "--start", type=_int, default=0, metavar="INT", help="first index of the sequence (default 0)"
            )
        for o in sch.options:
            if o.name == "dim" and o.required:
                sp.add_argument("--dim", type=_int, default=2, metavar="INT", help="coordinates per point (default 2)")
            else:
                _add_option(sp, o)
        sp.set_defaults(func=_cmd_sample, schema=sch)


def _build(args: argparse.Namespace) -> Any:
    sch = args.schema
    positional: List[Any] = []
    kwargs: Dict[str, Any] = {}
    for o in sch.options:
        value = getattr(args, _dest(o), None)
        if value is not None and o.kind == "array":
            if o.name == "matrices" and not value.endswith(".csv"):
                from pointillist.build.matrix_io import load_matrices

                value = load_matrices(value)  # MatBuilder's format (or .npy)
            else:
                value = _load_array(value)
        if o.required:
            positional.append(value)
        elif value is not None:
            kwargs[o.name] = value
    if "rng" in inspect.signature(sch.cls.__init__).parameters:
        kwargs["rng"] = args.seed
    return sch.cls(*positional, **kwargs)


def _cmd_sample(args: argparse.Namespace) -> int:
    from pointillist.sampler import Sequence

    if args.sets < 1:
        raise ParameterError(f"invalid sets: sets must be >= 1, got {args.sets}")
    sampler = _build(args)
    start = getattr(args, "start", 0)
    if args.sets > 1:
        if not sampler.randomized:
            raise ParameterError(
                f"invalid sets: {args.name} is deterministic here; choose --scramble to get {args.sets} different sets"
            )
        samplers = sampler.replicate(args.sets)
    else:
        samplers = [sampler]
    if str(args.output).lower().endswith(".ply"):
        from pointillist.mesh import cli_write_ply  # issue 15: point clouds with normals

        return cli_write_ply(args.output, sampler, samplers, args.n)
    if isinstance(sampler, Sequence):
        sets = [s.sample(args.n, start=start) for s in samplers]
    else:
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
        "transport.semi_discrete_w2",
        "transport.wasserstein",
        "transport.wasserstein_to_uniform",
    ]


_ALIASES = {
    "pcf": "pair_correlation.pair_correlation",
    "spectrum": "spectrum.power_spectrum",
    "radial": "spectrum.radial_profile",
}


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
    name = _resolve_metric(args.name)
    files = [(path, io.read(path)) for path in args.files]  # every file is read before any output
    if len(files) > 1 and args.output:
        raise ParameterError(f"invalid output: -o takes the result of one FILE, got {len(files)} files")
    for k, (path, sets) in enumerate(files):
        if len(files) > 1:
            print(("\n" if k else "") + f"==> {path} <==")
        _metric(name, sets, args)
        sys.stdout.flush()
    return 0


def _metric(name: str, sets: List[np.ndarray], args: argparse.Namespace) -> int:
    """One result block: ``name`` of the point set(s) of one file."""
    from pointillist.metrics import discrepancy, neighbors, net, pair_correlation, spectrum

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
    if family == "transport":
        from pointillist.metrics import transport

        if fn == "semi_discrete_w2":
            print("w2 w2_squared newton_steps max_area_error")
            for x in sets:
                sd = transport.semi_discrete_w2(x, toroidal=args.toroidal)
                print(f"{sd.w2!r} {sd.w2_squared!r} {sd.newton_steps} {sd.max_error!r}")
            return 0
        if fn == "wasserstein" and len(sets) < 2:
            raise ParameterError("invalid files: transport.wasserstein compares set 0 to the others; give 2+ sets")
        print(f"w{args.p} method reg")
        for x in sets[1:] if fn == "wasserstein" else sets:
            if fn == "wasserstein":
                t = transport.wasserstein(sets[0], x, p=args.p, toroidal=args.toroidal)
            else:
                t = transport.wasserstein_to_uniform(x, p=args.p, resolution=args.grid, toroidal=args.toroidal)
            print(f"{t.distance!r} {t.method} {t.reg}")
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
            print(
                f"pointillist: {spec.power.shape} periodogram of {len(sets)} set(s) -> {args.output}", file=sys.stderr
            )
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
    import dataclasses

    from pointillist import report

    if args.from_dir is not None:  # the page of a finished sweep (pointillist.sweep.report)
        from pointillist.sweep import report as sweep_report

        sweep_report.build(args.from_dir, args.output)
        print(f"pointillist: sweep report -> {args.output}", file=sys.stderr)
        return 0
    cfg = report.ReportConfig.quick(args.seed) if args.quick else report.ReportConfig(seed=args.seed)
    if args.n is not None:
        if args.n < 16:
            raise ParameterError(f"invalid n: {args.n}; the report needs n >= 16")
        cfg = dataclasses.replace(cfg, n=args.n)
    chosen = report.samplers(args.samplers, seed=args.seed)
    out = report.build(args.output, config=cfg, samplers=chosen, progress=not args.no_progress)
    print(f"pointillist: report -> {args.output} ({out['timings']['total']:.1f} s wall)", file=sys.stderr)
    return 0


#: What ``color-transfer -o`` writes (matplotlib's ``imsave`` through Pillow).
_IMAGE_OUTPUTS = (".png", ".jpg", ".jpeg", ".bmp")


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

    ext = os.path.splitext(args.output)[1].lower()
    if ext not in _IMAGE_OUTPUTS:
        what = f"extension {ext!r}" if ext else "no extension"
        raise ParameterError(
            f"invalid output: {args.output} has {what}; images are written as {', '.join(_IMAGE_OUTPUTS)}"
        )
    src, tgt = load(args.source), load(args.target)
    out = ot.color_transfer(src, tgt, trees=args.trees, seed=args.seed, method=args.method)
    mpimg.imsave(args.output, np.clip(out, 0.0, 1.0))
    print(
        f"pointillist: colours of {args.target} -> {args.output} ({src.shape[1]}x{src.shape[0]}, "
        f"{args.trees} BSP trees, {args.method})",
        file=sys.stderr,
    )
    return 0


def _study_sampler(name: str, dim: int, seed: int) -> Any:
    """Registry sampler ``name`` in ``dim`` dimensions with its default options, built through its schema
    (as ``_build`` does for ``sample``): ``dim`` goes only to a sampler with a ``dim`` option."""
    from pointillist.schema import schema

    sch: Any = schema(name)
    positional: List[Any] = []
    kwargs: Dict[str, Any] = {}
    for o in sch.options:
        if o.name == "dim":
            if o.required:
                positional.append(dim)
            else:
                kwargs["dim"] = dim
        elif o.required:
            raise ParameterError(
                f"invalid sampler: {name} needs option {o.name!r}, which the study command cannot set; "
                "build it in Python and call pointillist.studies.convergence"
            )
    if "rng" in inspect.signature(sch.cls.__init__).parameters:
        kwargs["rng"] = seed
    sampler = sch.cls(*positional, **kwargs)
    if sampler.dim != dim:
        raise ParameterError(f"invalid dim: {name} is a {sampler.dim}-D sampler here; use --dim {sampler.dim}")
    return sampler


def _cmd_study(args: argparse.Namespace) -> int:
    from pointillist.studies import convergence

    samplers = {}
    for name in args.samplers:
        if name not in ALL_SAMPLERS:
            raise ParameterError(f"invalid sampler: {name!r} is not one of {', '.join(sorted(ALL_SAMPLERS))}")
        samplers[name] = _study_sampler(name, args.dim, args.seed)
    ns = [2**k for k in range(args.min_log2, args.max_log2 + 1)]
    st = convergence(
        samplers, families=args.family, ns=ns, replicates=args.replicates, integrands=args.integrands, seed=args.seed
    )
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

    _add_sample(sub)

    p = sub.add_parser(
        "metric",
        help="measure a point file",
        description="Compute a metric of the point set(s) in FILE; scalar metrics print one line per set, "
        "spectra and PCFs average the sets.",
        epilog="Metrics: "
        + ", ".join(_metric_names())
        + ".\nThe family prefix may be dropped (l2_star); aliases: pcf, spectrum, radial.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("name", metavar="NAME", help="metric, e.g. discrepancy.l2_star or star")
    p.add_argument(
        "files",
        nargs="+",
        metavar="FILE",
        help="points (.npy, .csv, .txt or UTK .dat); several files give one block each, headed '==> FILE <=='",
    )
    p.add_argument("--weights", type=_floats, default=None, help="product weights γ_k, comma-separated (L2 kinds)")
    p.add_argument(
        "--method", choices=["auto", "direct", "fast2d", "dac"], default="auto", help="L2 algorithm (default auto)"
    )
    p.add_argument(
        "--toroidal",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="distances on the torus (default) or in the cube",
    )
    p.add_argument("--base", type=int, default=2, help="base of the t-value (default 2)")
    p.add_argument(
        "--resolution",
        type=int,
        default=None,
        help="spectrum frequencies per axis (default 256 in 1-D and 2-D, 2**(18 // d) beyond: 64 in 3-D)",
    )
    p.add_argument("--tolerance", type=float, default=1e-10, help="spectrum NUFFT accuracy (default 1e-10)")
    p.add_argument("--r-max", type=float, default=None, help="PCF largest radius (default 2.5 n^(-1/d))")
    p.add_argument("--bins", type=int, default=None, help="PCF bins (default 100)")
    p.add_argument("--sigma", type=float, default=None, help="PCF kernel width (default 0.05 n^(-1/d))")
    p.add_argument(
        "--seed",
        type=int,
        default=None,
        help="seed of randomised bounds (star_bounds) or directions (sliced_wasserstein)",
    )
    p.add_argument(
        "--target",
        choices=["cube", "ball", "sphere"],
        default="cube",
        help="uniform reference measure (sliced_wasserstein, default cube)",
    )
    p.add_argument("--directions", type=int, default=512, help="directions (sliced_wasserstein, default 512)")
    p.add_argument("--p", type=int, choices=[1, 2], default=2, help="order of W_p (transport.wasserstein*, default 2)")
    p.add_argument("--grid", type=int, default=64, help="grid cells per axis (wasserstein_to_uniform, default 64)")
    p.add_argument("-o", "--output", default=None, help="write array results here (.npy or text)")
    p.set_defaults(func=_cmd_metric)

    p = sub.add_parser(
        "report",
        help="write the HTML comparison report (the main job)",
        description="Compare samplers on one HTML page: points, periodograms, radial power, PCFs, "
        "discrepancies, integration convergence and the wall time of each. The default set is random "
        "(white noise, jittered, Latin hypercube), low-discrepancy (Owen-scrambled Halton and Sobol', "
        "rotated Kronecker, correlated multi-jittered, pmj02) and blue noise (Poisson disk, CCVT, SOT, pmj02bn).",
        epilog="Examples:\n  pointillist report -o report.html\n"
        "  pointillist report --quick --samplers sobol poisson_disk lloyd -o quick.html",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("-o", "--output", default="report.html", help="HTML file (default report.html)")
    p.add_argument("--quick", action="store_true", help="small sizes for a smoke run (seconds)")
    p.add_argument("-n", type=int, default=None, help="points per set for plots and tables (default 1024)")
    p.add_argument(
        "--samplers",
        nargs="+",
        metavar="NAME",
        default=None,
        help="registry names to compare, case-insensitive (see `pointillist list`; default: "
        "white_noise stratified latin_hypercube halton sobol kronecker correlated_multi_jittered pmj02 "
        "poisson_disk ccvt sot pmj02bn)",
    )
    p.add_argument("--seed", type=int, default=0, help="seed of every randomisation (default 0)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--from", dest="from_dir", default=None, metavar="DIR", help="report of a sweep's results DIR")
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
    p.add_argument(
        "--method",
        choices=("bijection", "plan"),
        default="bijection",
        help="bijection (TARGET resampled to SOURCE's size; default) or plan (a sparse BSP-OT transport plan "
        "between the two colour measures, no resampling; each pixel takes the mean of its coupled colours)",
    )
    p.set_defaults(func=_cmd_color_transfer)
    for module in _COMMAND_MODULES:
        importlib.import_module(module).add_parser(sub)
    return parser


#: Commands that live in their own module (``pointillist.cli.<name>``): each exposes
#: ``add_parser(sub)``, which adds its sub-parser and sets ``func`` (returning an exit code).
_COMMAND_MODULES: Tuple[str, ...] = (
    "pointillist.cli.build",
    "pointillist.cli.design",
    "pointillist.cli.sweep",
    "pointillist.cli.mesh",
    "pointillist.cli.render",
    "pointillist.cli.optimize",
)


def _normalise(argv: List[str]) -> List[str]:
    """Sampler names are case-insensitive; a misspelt one gets a "did you mean"."""
    from pointillist.schema import find, suggest

    if len(argv) >= 2 and argv[0] == "sample" and not argv[1].startswith("-"):
        name = find(argv[1])
        if name is None:
            hint = suggest(argv[1])
            more = f"; did you mean {' or '.join(hint)}?" if hint else "; see `pointillist list`"
            print(f"pointillist: error: unknown sampler {argv[1]!r}{more}", file=sys.stderr)
            raise SystemExit(2)
        argv = [argv[0], name] + argv[2:]
    return argv


def _showwarning(
    message: Union[Warning, str],
    category: Type[Warning],
    filename: str,
    lineno: int,
    file: Optional[TextIO] = None,
    line: Optional[str] = None,
) -> None:
    """A warning as one line on stderr, without the source path (the CLI's only)."""
    print(f"pointillist: warning: {' '.join(str(message).split())}", file=sys.stderr if file is None else file)


def _error(e: BaseException) -> str:
    if isinstance(e, OSError) and e.strerror and e.filename is not None:
        return f"{e.filename}: {e.strerror.lower()}"
    return " ".join(str(e).split())


def main(argv: Optional[List[str]] = None) -> int:
    shown = warnings.showwarning
    warnings.showwarning = _showwarning
    try:
        parser = build_parser()
        args = parser.parse_args(_normalise(list(sys.argv[1:] if argv is None else argv)))
        code = int(args.func(args))
        sys.stdout.flush()  # a closed pipe shows here, inside the handler below
        return code
    except BrokenPipeError:
        # The reader went away (`pointillist list | head`). As the Python docs
        # advise (signal module, "Note on SIGPIPE"): point stdout at devnull so
        # that the interpreter's last flush does not fail again, and exit quietly.
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        except (OSError, ValueError):  # stdout without a file descriptor
            pass
        return 1
    except (ParameterError, ValueError, TypeError, OSError) as e:
        print(f"pointillist: error: {_error(e)}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("pointillist: interrupted", file=sys.stderr)
        return 130
    finally:
        warnings.showwarning = shown


if __name__ == "__main__":
    raise SystemExit(main())
