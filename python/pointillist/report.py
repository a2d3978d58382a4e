"""``pointillist report``: one self-contained HTML page comparing samplers.

The default set puts random samplers (white noise, jittered, Latin
hypercube), low-discrepancy sets (Owen-scrambled Halton and Sobol', Kronecker
with a random rotation, correlated multi-jittered, pmj02) and blue-noise
samplers (Poisson disk, capacity-constrained Voronoi relaxation, sliced
optimal transport, pmj02bn) side by side; ``samplers(names)`` picks another set by registry name. The page
shows point plots, mean periodograms with their radial profiles, pair
correlation functions, a table of discrepancies and spacing, MSE convergence
curves with fitted slopes on Gaussian and Heaviside integrands, and the wall
time of every sampler in every section. Figures are PNGs embedded as data
URIs, so the file can be mailed or archived alone.

>>> from pointillist import report
>>> list(report.default_samplers())[:3]
['white noise', 'jittered', 'latin hypercube']
>>> list(report.samplers(["SOBOL", "sot"]))
['sobol (owen)', 'sot']
"""

from __future__ import annotations

import base64
import datetime
import html
import inspect
import io as _io
import time
import warnings
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence

import numpy as np

import pointillist
from pointillist.errors import ConvergenceWarning, ParameterError
from pointillist.metrics import discrepancy, neighbors, net, pair_correlation, spectrum
from pointillist.sampler import IterativeSampler, Sampler
from pointillist.studies import convergence
from pointillist.studies.convergence import ConvergenceStudy

__all__ = ["DEFAULT_SAMPLERS", "ReportConfig", "build", "default_samplers", "samplers"]


@dataclass(frozen=True)
class _Entry:
    label: str
    group: str
    make: Callable[[int], Sampler]
    # Largest n of the convergence study (None: the whole ladder); "blue" caps
    # it at ReportConfig.blue_max_n with blue_replicates replicates.
    max_n: Optional[int] = None
    blue: bool = False


_RANDOM, _LD, _BLUE, _OTHER = "random", "low discrepancy", "blue noise", "other"

# Budgets of the iterative samplers are chosen for n ≈ 1024: CCVT's and Lloyd's
# rings and SOT's dark disc are fully formed there (SOT 256 × 32 is 0.15 s, its 4096 × 64
# default 3.4 s, for a spectrum that looks the same at this n).
_ENTRIES: Dict[str, _Entry] = {
    "white_noise": _Entry("white noise", _RANDOM, lambda s: pointillist.WhiteNoise(2, rng=s)),
    "stratified": _Entry("jittered", _RANDOM, lambda s: pointillist.Stratified(2, rng=s)),
    "latin_hypercube": _Entry("latin hypercube", _RANDOM, lambda s: pointillist.LatinHypercube(2, rng=s)),
    "halton": _Entry("halton (owen)", _LD, lambda s: pointillist.Halton(2, scramble="owen", rng=s)),
    "sobol": _Entry("sobol (owen)", _LD, lambda s: pointillist.Sobol(2, scramble="owen", rng=s)),
    "kronecker": _Entry("kronecker (rotation)", _LD, lambda s: pointillist.Kronecker(2, randomize="rotation", rng=s)),
    "correlated_multi_jittered": _Entry(
        "correlated multi-jittered", _LD, lambda s: pointillist.CorrelatedMultiJittered(2, rng=s)
    ),
    "pmj02": _Entry("pmj02", _LD, lambda s: pointillist.Pmj02(2, rng=s)),
    "poisson_disk": _Entry("poisson disk", _BLUE, lambda s: pointillist.PoissonDisk(2, rng=s), max_n=2048),
    "lloyd": _Entry("lloyd (20 it.)", _BLUE, lambda s: pointillist.Lloyd(2, iterations=20, rng=s), blue=True),
    "ccvt": _Entry("ccvt (20 it.)", _BLUE, lambda s: pointillist.Ccvt(2, iterations=20, capacity=32, rng=s), blue=True),
    "sot": _Entry("sot", _BLUE, lambda s: pointillist.SlicedOT(2, iterations=256, slices=32, rng=s), blue=True),
    # Not iterative, but it fits an Owen tree per seed (about 0.3 s): the
    # budget of the iterative ones keeps its convergence study to 8 fits.
    "pmj02bn": _Entry("pmj02bn", _BLUE, lambda s: pointillist.Pmj02bn(2, rng=s), blue=True),
}

#: Registry names of the samplers compared by default.
DEFAULT_SAMPLERS = (
    "white_noise",
    "stratified",
    "latin_hypercube",
    "halton",
    "sobol",
    "kronecker",
    "correlated_multi_jittered",
    "pmj02",
    "poisson_disk",
    "ccvt",
    "sot",
    "pmj02bn",
)


def _entry(name: str) -> _Entry:
    from pointillist.registry import ALL_SAMPLERS

    key = name.strip().lower()
    if key in _ENTRIES:
        return _ENTRIES[key]
    if key not in ALL_SAMPLERS:
        raise ParameterError(f"invalid sampler: {name!r} is not one of {', '.join(sorted(ALL_SAMPLERS))}")
    cls = ALL_SAMPLERS[key]
    if cls.domain not in ("unit_cube", "torus"):
        raise ParameterError(
            f"invalid sampler: {key} samples the {cls.domain}; the report compares 2D unit-square sets"
        )
    params = inspect.signature(cls.__init__).parameters
    factory: Any = cls  # a concrete sampler class; Sampler itself has no dim option

    def make(seed: int) -> Sampler:
        kwargs: Dict[str, Any] = {"rng": seed} if "rng" in params else {}
        try:
            return factory(dim=2, **kwargs) if "dim" in params else factory(**kwargs)
        except TypeError:
            raise ParameterError(f"invalid sampler: {key} needs options the report cannot set") from None

    blue = issubclass(cls, IterativeSampler)
    return _Entry(key, _BLUE if blue else _OTHER, make, blue=blue)


def samplers(names: Optional[Sequence[str]] = None, seed: int = 0) -> Dict[str, Sampler]:
    """The samplers the report compares, by registry name (case-insensitive),
    each randomised from ``seed``; ``None`` is :data:`DEFAULT_SAMPLERS`."""
    out: Dict[str, Sampler] = {}
    for name in DEFAULT_SAMPLERS if names is None else names:
        e = _entry(name)
        s = e.make(seed)
        if s.dim != 2:
            raise ParameterError(f"invalid sampler: {name} is {s.dim}-D here; the report compares 2D sets")
        out[e.label] = s
    if not out:
        raise ParameterError("invalid samplers: need at least one sampler")
    return out


def default_samplers(seed: int = 0) -> Dict[str, Sampler]:
    """The default samplers (:data:`DEFAULT_SAMPLERS`), all randomised from ``seed``."""
    return samplers(None, seed)


@dataclass(frozen=True)
class ReportConfig:
    """Sizes and budgets of a report (``quick()`` for a fast smoke run).

    Iterative (relaxation, transport) samplers run the convergence study up to
    ``blue_max_n`` points with ``blue_replicates`` replicates only.
    """

    n: int = 1024
    realizations: int = 16
    resolution: int = 128
    ladder: tuple = tuple(2**k for k in range(4, 15))
    replicates: int = 32
    integrands: int = 16
    blue_max_n: int = 1024
    blue_replicates: int = 8
    seed: int = 0

    @staticmethod
    def quick(seed: int = 0) -> "ReportConfig":
        return ReportConfig(
            n=256,
            realizations=4,
            resolution=64,
            ladder=tuple(2**k for k in range(4, 11)),
            replicates=8,
            integrands=8,
            blue_max_n=256,
            blue_replicates=4,
            seed=seed,
        )


_DPI = 100
_WIDTH = 12.0  # inches: 1200 px, the page's content width


def _margins(fig: Any, *, left: float, right: float, top: float, bottom: float, **space: float) -> None:
    """Fixed margins in inches (a fixed layout: constrained layout doubles the drawing time)."""
    w, h = fig.get_size_inches()
    fig.subplots_adjust(left=left / w, right=1 - right / w, top=1 - top / h, bottom=bottom / h, **space)


def _grid(
    count: int, cols: int = 4, height: float = 3.0, right: float = 0.1, labels: bool = False
) -> "tuple[Any, List[Any]]":
    from matplotlib.figure import Figure

    cols = min(count, cols)
    rows = -(-count // cols)
    fig = Figure(figsize=(_WIDTH, height * rows))
    axes = list(np.atleast_1d(fig.subplots(rows, cols)).ravel())
    # Room for a title above each panel and, with ``labels``, tick labels below and left of it.
    gap = 0.75 if labels else 0.3
    _margins(
        fig,
        left=0.55 if labels else 0.1,
        right=right,
        top=0.3,
        bottom=0.45 if labels else 0.1,
        wspace=0.25 if labels else 0.08,
        hspace=gap / (height - gap),
    )
    for ax in axes[count:]:
        ax.set_axis_off()
    return fig, axes[:count]


def _png(fig: Any) -> str:
    buf = _io.BytesIO()
    fig.savefig(buf, format="png", dpi=_DPI)
    return base64.b64encode(buf.getvalue()).decode("ascii")


def _figure(fig: Any, caption: str) -> str:
    return (
        f'<figure><img class="figure" alt="{html.escape(caption)}" src="data:image/png;base64,{_png(fig)}">'
        f"<figcaption>{html.escape(caption)}</figcaption></figure>"
    )


def _table(head: List[str], rows: List[List[str]], foot: Optional[List[str]] = None) -> str:
    th = "".join(f"<th>{html.escape(h)}</th>" for h in head)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in rows)
    tf = "" if foot is None else "<tfoot><tr>" + "".join(f"<th>{html.escape(c)}</th>" for c in foot) + "</tr></tfoot>"
    return f"<table><thead><tr>{th}</tr></thead><tbody>{body}</tbody>{tf}</table>"


def _panels(groups: Mapping[str, List[str]], height: float = 3.6, bottom: float = 0.5) -> "tuple[Any, List[Any]]":
    from matplotlib.figure import Figure

    fig = Figure(figsize=(_WIDTH, height))
    axes = list(np.atleast_1d(fig.subplots(1, len(groups), sharey=True)).ravel())
    _margins(fig, left=0.8, right=0.1, top=0.3, bottom=bottom, wspace=0.04)
    for ax, g in zip(axes, groups):
        ax.set_title(g, fontsize=10)
    return fig, axes


_CSS = """
body{font-family:system-ui,sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222;line-height:1.45}
h1{font-size:1.6em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
figure{display:block;margin:1em 0;text-align:center}img.figure{width:100%;height:auto}
figcaption{font-size:.85em;color:#555}
table{border-collapse:collapse;font-size:.85em;margin:.6em 0}td,th{border:1px solid #ccc;padding:.25em .6em;text-align:right}
th{background:#f3f3f3}td:first-child,th:first-child{text-align:left}tfoot th{background:#e8e8e8}
.meta{color:#666;font-size:.85em}
"""

# Marks the page once every image has decoded, with each figure's box in page
# pixels and the page height, for headless checks (tests/test_report.py).
_SCRIPT = """
<script>
window.addEventListener('load', function () {
  var imgs = Array.prototype.slice.call(document.querySelectorAll('img.figure'));
  var ok = imgs.filter(function (i) { return i.complete && i.naturalWidth > 0; }).length;
  var boxes = imgs.map(function (i) {
    var r = i.getBoundingClientRect();
    return [r.left + window.scrollX, r.top + window.scrollY, r.width, r.height].map(Math.round).join(',');
  });
  document.body.setAttribute('data-figures-expected', String(imgs.length));
  document.body.setAttribute('data-figures-loaded', String(ok));
  document.body.setAttribute('data-figure-boxes', boxes.join(';'));
  document.body.setAttribute('data-page-height', String(document.documentElement.scrollHeight));
});
</script>
"""

_SECTIONS = ("sampling", "spectrum", "pcf", "uniformity", "convergence")


def build(
    path: str,
    *,
    config: Optional[ReportConfig] = None,
    samplers: Optional[Mapping[str, Sampler]] = None,
    progress: bool = True,
) -> Dict[str, Any]:
    """Writes the report to ``path`` and returns a summary.

    The summary holds ``timings`` (wall seconds per section, ``figures`` for
    drawing the page and ``total`` for the whole call), ``sampler_timings``
    (wall seconds per sampler and section) and the fitted ``slopes``. A
    progress bar (tqdm, on stderr) follows the work unless ``progress=False``.
    """
    with warnings.catch_warnings():
        # The iterative samplers' budgets are deliberately short (see _ENTRIES).
        warnings.simplefilter("ignore", ConvergenceWarning)
        return _build(path, config, samplers, progress)


def _build(
    path: str, config: Optional[ReportConfig], samplers: Optional[Mapping[str, Sampler]], progress: bool
) -> Dict[str, Any]:
    start = time.perf_counter()
    from tqdm import tqdm

    from pointillist import plot

    cfg = config or ReportConfig()
    chosen = dict(samplers or default_samplers(seed=cfg.seed))
    names = list(chosen)
    entries = {name: _group_of(name, s) for name, s in chosen.items()}
    groups: Dict[str, List[str]] = {}
    for name in names:
        groups.setdefault(entries[name][0], []).append(name)
    style = plot.styles(names)
    ladders = {name: _ladder(cfg, entries[name][1], chosen[name]) for name in names}
    steps = 4 * len(names) + sum(len(lad) for lad, _ in ladders.values())
    bar = tqdm(total=steps, desc="pointillist report", unit="step", disable=not progress)
    per: Dict[str, Dict[str, float]] = {name: dict.fromkeys(_SECTIONS, 0.0) for name in names}
    sections: List[str] = []

    def timed(section: str, name: str, fn: Callable[[], Any]) -> Any:
        bar.set_postfix_str(f"{section} {name}"[:30])
        t = time.perf_counter()
        out = fn()
        per[name][section] += time.perf_counter() - t
        bar.update(1)
        return out

    sets: Dict[str, List[np.ndarray]] = {}
    for name in names:
        s = chosen[name]
        copies = s.replicate(cfg.realizations) if s.randomized else [s]
        sets[name] = timed("sampling", name, lambda: [c.sample(cfg.n) for c in copies])
    spectra = {
        name: timed("spectrum", name, lambda: spectrum.power_spectrum(sets[name], resolution=cfg.resolution))
        for name in names
    }
    pcfs = {name: timed("pcf", name, lambda: pair_correlation.pair_correlation(sets[name])) for name in names}
    rows = [timed("uniformity", name, lambda: _uniformity(name, chosen[name], sets[name][0], cfg.n)) for name in names]

    studies: List[ConvergenceStudy] = []

    def step(done: int, total: int) -> None:
        bar.update(1)

    for name in names:
        ladder, reps = ladders[name]
        bar.set_postfix_str(f"convergence {name}"[:30])
        t = time.perf_counter()
        studies.append(
            convergence(
                {name: chosen[name]},
                families=("gaussian", "heaviside"),
                ns=ladder,
                replicates=reps,
                integrands=cfg.integrands,
                seed=cfg.seed,
                progress=step,
            )
        )
        per[name]["convergence"] = time.perf_counter() - t
    st = ConvergenceStudy()
    for one in studies:
        st.rows.extend(one.rows)
        st.slopes.update(one.slopes)
    from pointillist.render.report_section import section as _rendering

    bar.set_postfix_str("rendering")
    rendering, rendering_summary = _rendering(cfg.seed)
    work = time.perf_counter() - start

    bar.set_postfix_str("figures")
    fig, axes = _grid(len(names))
    for ax, name in zip(axes, names):
        plot.points(sets[name][0], ax, title=name, size=3.0 if cfg.n <= 1024 else 1.5)
    sections.append(
        f"<h2>Points (n = {cfg.n})</h2>" + _figure(fig, f"the first realisation of {cfg.n} points of each sampler")
    )

    fig, axes = _grid(len(names), height=3.2, right=1.3, labels=True)
    for ax, name in zip(axes, names):
        plot.spectrum(spectra[name], ax, title=name)
    h = fig.get_size_inches()[1]
    cax = fig.add_axes((1 - 0.95 / _WIDTH, 0.5 - 1.2 / h, 0.15 / _WIDTH, 2.4 / h))
    fig.colorbar(axes[0].images[0], cax=cax, label="power (white noise = 1)", extend="max")
    profiles = {name: spectrum.radial_profile(s) for name, s in spectra.items()}
    fig2, axes2 = _panels(groups)
    for ax, members in zip(axes2, groups.values()):
        plot.radial({m: profiles[m] for m in members}, ax, n=cfg.n, styles=style, ymax=3.0)
    for ax in axes2[1:]:
        ax.set_ylabel("")
    sections.append(
        f"<h2>Power spectra</h2><p>Mean periodogram of {cfg.realizations} realisations on "
        f"{cfg.resolution}×{cfg.resolution} integer frequencies k (NUFFT, relative accuracy 1e-10), "
        "DC at the centre and excluded; white noise is 1 everywhere. Blue noise shows a dark disc "
        "(little power at low frequencies) ringed by a bright annulus; lattices show isolated peaks.</p>"
        + _figure(fig, "periodograms, grey scale 0–2 (brighter than 2 is white)")
        + _figure(
            fig2,
            "radial mean power over annuli of width 1, frequency in units of √n; "
            "values above 3 are drawn at 3 with an open triangle",
        )
    )

    r_max = neighbors.packing_radius(cfg.n, 2)
    fig, axes = _panels(groups)
    for ax, members in zip(axes, groups.values()):
        plot.pcf({m: pcfs[m] for m in members}, ax, unit=r_max, unit_name="r_max", styles=style, ymax=3.0)
    for ax in axes[1:]:
        ax.set_ylabel("")
    sections.append(
        "<h2>Pair correlation</h2><p>Gaussian-kernel estimator on the torus, mean over the realisations; "
        "r in units of the hexagonal packing radius r_max. g = 1 is no correlation; blue noise has "
        "g ≈ 0 below its minimum distance and a peak just above it.</p>"
        + _figure(fig, "pair correlation functions; values above 3 are drawn at 3 with an open triangle")
    )

    sections.append(
        f"<h2>Uniformity (first realisation, n = {cfg.n})</h2>"
        + _table(
            [
                "sampler",
                "L2-star",
                "centred",
                "wrap-around",
                "mixture",
                "symmetric",
                "star D*",
                "ρ (rel. radius)",
                "t (base 2)",
            ],
            rows,
        )
        + "<p class='meta'>Discrepancies are rooted; ρ is half the minimum distance over r_max, on the torus "
        "for torus samplers and in the square otherwise; t = m means the set is not a net in base 2.</p>"
    )

    fig, axes = _panels({"gaussian": [], "heaviside": []}, height=4.8, bottom=1.0)
    for ax, fam in zip(axes, ("gaussian", "heaviside")):
        plot.convergence(st, fam, ax, styles=style)
        ax.get_legend().remove()
        ax.set_title(f"{fam} integrands", fontsize=10)
        ax.grid(True, which="major", color="0.9", lw=0.6)
    axes[1].set_ylabel("")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(
        handles,
        [lab.rsplit(" (", 1)[0] for lab in labels],
        loc="lower center",
        ncols=min(6, len(labels)),
        fontsize=8,
        frameon=False,
    )
    slope_rows = [
        [name, _n_range(ladders[name][0]), str(ladders[name][1])]
        + [str(st.slopes.get((name, f), "–")) for f in ("gaussian", "heaviside")]
        for name in names
    ]
    sections.append(
        f"<h2>Integration convergence</h2><p>MSE over randomised replicates × {cfg.integrands} random "
        f"integrands per family, n = {cfg.ladder[0]}…{cfg.ladder[-1]} ({cfg.replicates} replicates); "
        f"iterative samplers and pmj02bn (an Owen tree fitted per seed) stop at n = "
        f"{min(cfg.blue_max_n, cfg.ladder[-1])} with {cfg.blue_replicates} "
        "replicates to keep the page fast. Slopes are of log2 MSE against log2 n with 95 % intervals "
        "(−1 is Monte Carlo).</p>"
        + _figure(fig, "MSE against n (log–log, base 2)")
        + _table(["sampler", "n", "replicates", "gaussian slope", "heaviside slope"], slope_rows)
    )
    sections.append(rendering)
    bar.close()
    figures = time.perf_counter() - start - work

    totals = {sec: sum(per[name][sec] for name in names) for sec in _SECTIONS}
    total = time.perf_counter() - start
    timings: Dict[str, float] = {
        **totals,
        "rendering": rendering_summary["seconds"],
        "figures": figures,
        "total": total,
    }
    timing_rows = [
        [name] + [f"{per[name][sec]:.2f}" for sec in _SECTIONS] + [f"{sum(per[name].values()):.2f}"] for name in names
    ]
    foot = ["all samplers"] + [f"{totals[sec]:.2f}" for sec in _SECTIONS] + [f"{sum(totals.values()):.2f}"]
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    page = (
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>pointillist report</title>"
        f"<style>{_CSS}</style></head><body><h1>pointillist report</h1>"
        f"<p class='meta'>pointillist {pointillist.__version__} · seed {cfg.seed} · {len(names)} samplers · "
        f"{stamp} · {total:.1f} s</p>"
        + "".join(sections)
        + "<h2>Timings</h2><p>Wall time in seconds of each sampler in each section (sampling is the "
        f"{cfg.realizations} realisations of n = {cfg.n}; convergence includes its own sampling).</p>"
        + _table(["sampler", *_SECTIONS, "total"], timing_rows, foot)
        + _table(
            ["page", "wall time"],
            [["measures (above)", f"{work:.2f} s"], ["figures", f"{figures:.2f} s"]],
            ["total", f"{total:.2f} s"],
        )
        + _SCRIPT
        + "</body></html>"
    )
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(page)
    return {
        "path": path,
        "timings": timings,
        "sampler_timings": per,
        "slopes": {f"{s}/{f}": v.slope for (s, f), v in st.slopes.items()},
    }


def _group_of(label: str, s: Sampler) -> "tuple[str, _Entry]":
    for e in _ENTRIES.values():
        if e.label == label:
            return e.group, e
    blue = isinstance(s, IterativeSampler)
    return (_BLUE if blue else _OTHER), _Entry(label, _OTHER, lambda seed: s, blue=blue)


def _ladder(cfg: ReportConfig, e: _Entry, s: Sampler) -> "tuple[List[int], int]":
    cap = cfg.blue_max_n if e.blue else e.max_n
    ladder = [n for n in cfg.ladder if cap is None or n <= cap] or [cfg.ladder[0]]
    return ladder, cfg.blue_replicates if e.blue else cfg.replicates


def _n_range(ladder: List[int]) -> str:
    return f"{ladder[0]}…{ladder[-1]}"


def _uniformity(name: str, s: Sampler, x: np.ndarray, n: int) -> List[str]:
    m = int(round(np.log2(n)))
    t = net.t_value_points(x) if 2**m == n else None
    return [
        name,
        f"{discrepancy.l2_star(x):.3e}",
        f"{discrepancy.centered(x):.3e}",
        f"{discrepancy.wrap_around(x):.3e}",
        f"{discrepancy.mixture(x):.3e}",
        f"{discrepancy.symmetric(x):.3e}",
        f"{discrepancy.star(x):.3e}",
        f"{neighbors.relative_radius(x, toroidal=s.domain == 'torus'):.3f}",
        "–" if t is None else str(t),
    ]
