"""The report's figures: the paper's Figs. 2 and 3 reproduced, the engines overlaid on the
reference with their error (the headline), one overlay per model or engine, a zoom on one swing
end, swing-end amplitudes, dissipated energy, work-precision and rolling time vs R/r.

`write_figures` draws them in forked children (matplotlib's Agg is single-threaded), each PNG
written atomically: `start_figures` forks ``jobs`` children, each taking the next figure from a shared
counter until none is left and sending back the PNGs' bytes, so that the parent goes on with the
claims and the regime facts meanwhile (`comparisons.report.comparison.run_comparison`).  matplotlib
is imported on first use (`warm`), not with this module: a report's runs do not wait for it.
"""

from __future__ import annotations

import io
import multiprocessing as mp
import os
import re
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from analytic.trajectory import Trajectory

from .. import metrics
from ..run.runner import Job, fork_job
from .results import ComparisonResult, PairResult
from .tables import clearance_rows

HEADLINE = "engines_q2.png"
#: Figures drawn from the claims' numbers: by the parent, once the claims are checked (`PendingFigures.collect`).
AFTER_CLAIMS = {"rolling_vs_clearance.png"}
#: The resolution of the report's figures (`comparisons.plotting.DPI`, without importing matplotlib).
DPI = 110


class _Plotting:
    """`comparisons.plotting` (and so matplotlib, ~1 s), imported when a figure is first drawn."""

    def __getattr__(self, name: str) -> Any:
        from .. import plotting as module

        return getattr(module, name)


plotting = _Plotting()


class _Pyplot:
    def __getattr__(self, name: str) -> Any:
        return getattr(plotting.plt, name)


plt = _Pyplot()


def warm() -> None:
    """Import matplotlib and draw one small figure with text (fonts loaded, caches filled), so that the
    children forked to draw the report's figures start from there; the runner's idle parent does it."""
    with plotting.matplotlib.rc_context({"figure.dpi": DPI}):
        fig, ax = plt.subplots(figsize=(2, 1.5))
    ax.plot([0.0, 1.0], [0.0, 1.0], label="warm-up")
    ax.set_title("warm-up")
    ax.legend(fontsize=8)
    fig.tight_layout()
    _png(fig, DPI)
    plt.close(fig)


def _line(t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A line's samples thinned to the figure's pixel columns (`comparisons.plotting.envelope`: each column's
    first, lowest, highest and last sample; non-finite signals every k-th sample, at most ~20 000)."""
    if not np.all(np.isfinite(y)):
        k = max(1, y.size // 20000)
        return t[::k], y[::k]
    return plotting.envelope(t, y)


def _plot_band(ax, t: np.ndarray, y: np.ndarray, n: int = 4000, **style) -> None:
    """A signal with a fast oscillation: a line if short, else its min/max band over n bins (no aliasing)."""
    if t.size <= 4 * n:
        ax.plot(t, y, **style)
        return
    edges = np.linspace(0, t.size, n + 1).astype(int)
    tb = 0.5 * (t[edges[:-1]] + t[edges[1:] - 1])
    lo = np.minimum.reduceat(y, edges[:-1])
    hi = np.maximum.reduceat(y, edges[:-1])
    label = style.pop("label", None)
    colour = style.pop("color", None)
    alpha = style.pop("alpha", 0.6)
    ax.fill_between(tb, lo, hi, color=colour, alpha=alpha, lw=0, label=label)


def _on_common(pair: PairResult) -> tuple[Trajectory, Trajectory]:
    """The pair's reference and trajectory on their common grid (as the metrics saw them)."""
    if pair.on_grid is not None:
        return pair.on_grid
    grid = metrics.common_grid([pair.reference, pair.trajectory])
    a, b = metrics.on_grid([pair.reference, pair.trajectory], grid)
    return a, b


def figure_paper_2(result: ComparisonResult):
    return plotting.paper_figure_2(result.reference) if result.reference is not None else None


def figure_paper_3(result: ComparisonResult):
    trajs = list(result.paper_models.values())
    extra = [p.trajectory for p in result.ok_pairs("model") if p.model not in result.paper_models]
    trajs = trajs + extra  # each line thinned to the pixel columns (`plotting.envelope`)
    return plotting.paper_figure_3(trajs) if trajs else None


def figure_engines(result: ComparisonResult):
    """Headline: the engines' q2 overlaid on the reference, and each engine's q2 error vs time."""
    pairs = result.ok_pairs("engine")
    if not pairs or result.reference is None:
        return None
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(10, 6.4), sharex=True, gridspec_kw={"height_ratios": [1.3, 1]})
    ref = result.reference
    a1.plot(*_line(ref.t, np.degrees(ref.q2)), color="k", lw=1.6, label=f"{ref.source} (reference)")
    for i, p in enumerate(pairs):
        tr = p.trajectory
        a1.plot(*_line(tr.t, np.degrees(tr.q2)), lw=0.8, ls=(0, (4, 2)), color=f"C{i}", label=p.model)
        r, x = _on_common(p)
        a2.plot(*_line(x.t, np.degrees(x.q2 - r.q2)), lw=0.8, color=f"C{i}", label=p.model + (" (aligned ref.)" if p.case_changes else ""))
    tol = next((p.metric("q2_max_error").tolerance for p in pairs if p.metric("q2_max_error")), None)
    if tol:
        a2.axhspan(-tol, tol, color="0.85", zorder=0, label=f"q2_max_error tolerance ±{tol:.2g} deg")
    a1.set_ylabel("q2, pendulum angle (deg)")
    a1.set_title(f"Engines against the {result.comparison.reference} reference, case {result.case.name!r}")
    a1.legend(loc="upper right", fontsize=8, ncol=3)
    a2.set_ylabel("q2 - q2_ref (deg)")
    a2.set_xlabel("t (s)")
    a2.legend(loc="upper left", fontsize=8, ncol=3)
    for a in (a1, a2):
        a.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def figure_pair(pair: PairResult):
    """One model or engine on its (aligned) reference: q2, q2 error and q1."""
    r, x = _on_common(pair)
    has_q1 = bool(np.all(np.isfinite(x.q1)))
    n = 3 if has_q1 else 2
    fig, axes = plt.subplots(n, 1, figsize=(10, 2.3 * n + 0.6), sharex=True)
    ref_label = f"{r.source} (aligned reference)" if pair.case_changes else f"{r.source} (reference)"
    axes[0].plot(*_line(r.t, np.degrees(r.q2)), "k", lw=1.4, label=ref_label)
    axes[0].plot(*_line(x.t, np.degrees(x.q2)), "C1", lw=0.8, ls="--", label=pair.model)
    axes[0].set_ylabel("q2 (deg)")
    axes[0].legend(loc="upper right", fontsize=8)
    axes[1].plot(*_line(x.t, np.degrees(x.q2 - r.q2)), "C3", lw=0.8)
    m = pair.metric("q2_max_error")
    if m is not None and m.tolerance:
        axes[1].axhspan(-m.tolerance, m.tolerance, color="0.88", zorder=0, label=f"tolerance ±{m.tolerance:.2g} deg")
        axes[1].legend(loc="upper left", fontsize=8)
    axes[1].set_ylabel("q2 - q2_ref (deg)")
    if has_q1:
        _plot_band(axes[2], r.t, np.degrees(r.q1), color="k", alpha=0.45, lw=0.4, label=ref_label)
        _plot_band(axes[2], x.t, np.degrees(x.q1), color="C1", alpha=0.8, lw=0.4, label=pair.model)
        axes[2].set_ylabel("q1 (deg)" + (", min/max band" if x.t.size > 16000 else ""))
        axes[2].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("t (s)")
    axes[0].set_title(f"{pair.model} against {r.source}" + (" on the aligned case" if pair.case_changes else ""))
    for a in axes:
        a.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def zoom_window(result: ComparisonResult) -> tuple[float, float] | None:
    """A window around the reference's second swing end after the release (its rolling and transition)."""
    ref = result.reference
    if ref is None:
        return None
    from .claims import on_own_grid

    g, sig = on_own_grid(result, result.case, ref)
    if len(sig.ends) < 2:
        return None
    te = float(sig.ends.t[min(2, len(sig.ends) - 1)])
    return te - 0.04, te + 0.035


def figure_swing_zoom(result: ComparisonResult):
    """One swing end: q1 and slip speed of the reference (phases shaded) and of every two-angle model,
    and a strip with each one's phases."""
    win = zoom_window(result)
    if win is None:
        return None
    pairs = [p for p in result.ok_pairs() if np.all(np.isfinite(p.trajectory.q1))]
    trajs, labels, styles = [result.reference], [f"{result.reference.source} (reference)"], [dict(color="k", lw=1.6)]
    aligned = {}
    for p in pairs:
        if p.case_changes and p.reference is not None:
            aligned.setdefault(tuple(sorted((k, b) for k, (a, b) in p.case_changes.items())), p.reference)
    for changes, ref in aligned.items():
        trajs.append(ref)
        labels.append(f"{ref.source} aligned (" + ", ".join(f"{k} = {v:g}" for k, v in changes) + ")")
        styles.append(dict(color="0.35", lw=1.2, ls=":"))
    for i, p in enumerate(pairs):
        trajs.append(p.trajectory)
        labels.append(p.model)
        styles.append(dict(color=f"C{i}", lw=0.9, ls="--"))
    fig, axes = plt.subplots(3, 1, figsize=(10, 7.6), sharex=True,
                             gridspec_kw={"height_ratios": [1.2, 1.2, 0.15 * len(trajs) + 0.3]})
    phase_colours = {"sliding": "#c6dbef", "rolling": plotting.PHASE_COLOURS["rolling"],
                     "transition": plotting.PHASE_COLOURS["transition"]}
    for i, (tr, label, style) in enumerate(zip(trajs, labels, styles)):
        w = tr.window(*win)
        axes[0].plot(w.t, np.degrees(w.q1), label=label, **style)
        axes[1].plot(w.t, 1e3 * w.slip, **style)
        strip = w.phase_intervals()  # one collection of bars per trajectory (not one per phase: each autoscales)
        if strip:
            axes[2].broken_barh([(t0, t1 - t0) for _, t0, t1 in strip], (len(trajs) - 1 - i - 0.4, 0.8),
                                color=[phase_colours[phase] for phase, _, _ in strip])
    for a in axes[:2]:
        plotting.shade_phases(a, result.reference.window(*win))
        a.grid(alpha=0.3)
    eps = result.case.eps_roll * 1e3
    axes[1].axhspan(-eps, eps, color="0.8", zorder=0, label=f"|slip| < eps_roll = {eps:.3g} mm/s")
    axes[0].set_ylabel("q1 (deg)")
    axes[0].legend(loc="upper left", fontsize=7, ncol=2)
    axes[1].set_ylabel("slip speed (mm/s)")
    axes[1].legend(loc="upper right", fontsize=8)
    axes[2].set_yticks(range(len(trajs)))
    axes[2].set_yticklabels(list(reversed(labels)), fontsize=7)
    axes[2].set_xlabel("t (s)")
    axes[2].set_title("phases: sliding (blue), rolling (green), transition (orange)", fontsize=9)
    axes[0].set_title(f"One swing end, t = {win[0]:.3f} to {win[1]:.3f} s (reference phases shaded)")
    fig.tight_layout()
    return fig


def figure_amplitudes(result: ComparisonResult):
    """Swing-end amplitude envelopes, and each engine's amplitude error per swing end."""
    pairs = result.ok_pairs()
    if not pairs:
        return None
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(10, 6.4), sharex=True)
    ref_drawn = set()
    for i, p in enumerate(pairs):
        m = p.metric("swing_amplitude_error")
        if m is None:
            continue
        se = m.detail.get("swing_ends", [])
        if not se:
            continue
        t_ref = [s["t_ref"] for s in se]
        key = tuple(sorted(p.case_changes))
        if key not in ref_drawn:
            ref_drawn.add(key)
            a1.plot(t_ref, [s["amplitude_ref_deg"] for s in se], "k-o" if not key else "k:s", ms=3, lw=1.2,
                    label=f"{result.comparison.reference}" + (" aligned (" + ", ".join(key) + ")" if key else ""))
        a1.plot([s["t"] for s in se], [s["amplitude_deg"] for s in se], marker=".", lw=0.8, color=f"C{i}", label=p.model)
        if p.kind == "engine":
            a2.plot(t_ref, m.detail["per_swing_deg"], marker="o", ms=3, lw=0.8, color=f"C{i}", label=p.model)
    return _finish_with_error_panel(fig, a1, a2, result, "swing_amplitude_error", "{tol:g} deg",
                                    "|q2| at swing ends (deg)", "Swing-end amplitudes (q2' = 0)", "engine - aligned ref (deg)")


def _finish_with_error_panel(fig, a1, a2, result: ComparisonResult, metric: str, tol_text: str, top_label: str,
                             title: str, bottom_label: str):
    """Labels, legends and grids of a two-panel figure (values above, engine errors below), with
    the first engine pair's tolerance of `metric` shaded in the error panel."""
    tol = next((p.metric(metric).tolerance for p in result.ok_pairs("engine") if p.metric(metric) is not None), None)
    if tol:
        a2.axhspan(-tol, tol, color="0.88", zorder=0, label="tolerance ±" + tol_text.format(tol=tol))
    a1.set_ylabel(top_label)
    a1.set_title(title)
    a2.set_ylabel(bottom_label)
    a2.set_xlabel("t (s)")
    for a in (a1, a2):
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=8, ncol=3)
    for a in (a1, a2):
        a.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def figure_energy(result: ComparisonResult):
    """Energy dissipated vs time for every trajectory, and the engines' difference to their aligned reference."""
    pairs = result.ok_pairs()
    if not pairs or result.reference is None:
        return None
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(10, 6.0), sharex=True)
    ref = result.reference
    a1.plot(*_line(ref.t, metrics.dissipated_energy(result.case, ref)), "k", lw=1.6, label=f"{ref.source} (reference)")
    for i, p in enumerate(pairs):
        tr = p.trajectory
        a1.plot(*_line(tr.t, metrics.dissipated_energy(p.aligned_case, tr)), lw=0.9, color=f"C{i}", label=p.model)
        if p.kind == "engine":
            r, x = _on_common(p)
            d = metrics.dissipated_energy(p.aligned_case, x) - metrics.dissipated_energy(p.aligned_case, r)
            a2.plot(*_line(x.t, d), lw=0.9, color=f"C{i}", label=p.model)
    return _finish_with_error_panel(fig, a1, a2, result, "energy_dissipated_error", "{tol:.2g} J",
                                    "E(0) - E(t) (J)", "Mechanical energy dissipated", "engine - aligned ref (J)")


def figure_work_precision(result: ComparisonResult):
    """Worst swing-end amplitude error vs wall time, one line per engine, one point per step size."""
    points = [w for w in result.work_precision if w.status == "ok" and w.swing_amplitude_error is not None]
    if not points:
        return None
    fig, ax = plt.subplots(figsize=(8, 5))
    for i, engine in enumerate(dict.fromkeys(w.engine for w in points)):
        ws = sorted((w for w in points if w.engine == engine), key=lambda w: w.wall_time)
        err = [max(abs(w.swing_amplitude_error), 1e-6) for w in ws]
        ax.loglog([w.wall_time for w in ws], err, "o-", color=f"C{i}", label=engine)
        for w, e in zip(ws, err):
            ax.annotate(f"dt={w.settings['dt'] * 1e6:.3g} µs", (w.wall_time, e), fontsize=7, xytext=(4, 3), textcoords="offset points")
    ax.axhline(metrics.SWING_AMPLITUDE_TOLERANCE_DEG, color="0.5", ls="--", lw=1, label="0.1 deg requirement")
    wp = result.comparison.work_precision
    ax.set_xlabel("wall time (s)")
    ax.set_ylabel("worst |swing-end amplitude error| (deg)")
    ax.set_title(f"Work-precision: default dt x {', '.join(f'{f:g}' for f in wp.factors)}, first {wp.t_end:g} s")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def figure_clearance(result: ComparisonResult):
    rows = clearance_rows(result)
    if not rows:
        return None
    x = [r["ratio"] - 1 for r in rows]
    fig, axes = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
    for ax, key, label in zip(axes, ("mean_rolling_per_swing_end_ms", "total_rolling_s", "q1_frequency_hz"),
                              ("mean rolling per\nswing end (ms)", "total rolling (s)", "q1 frequency (Hz)")):
        ax.semilogx(x, [np.nan if r[key] is None else r[key] for r in rows], "o-k")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3, which="both")
    for r in rows:
        axes[0].annotate(f"R/r = {r['ratio']:g}", (r["ratio"] - 1, r["mean_rolling_per_swing_end_ms"]), fontsize=8,
                         xytext=(4, -10), textcoords="offset points")
    axes[-1].set_xlabel("(R - r) / r")
    axes[0].set_title(f"{result.comparison.reference}: clearance sweep ({rows[0]['t_end']:g} s each)")
    fig.tight_layout()
    return fig


@dataclass
class FigureInfo:
    file: str
    title: str
    caption: str


def _specs(result: ComparisonResult) -> list[tuple]:
    """(file name, title, figure function, caption) of every figure the report may draw."""
    specs = [
        (HEADLINE, "Engines against the reference", figure_engines,
         "Top: pendulum angle q2 of every engine over the reference; bottom: each engine's q2 error against the "
         "reference run on that engine's aligned case."),
        ("fig2_coulomb.png", "Paper Fig. 2 reproduced", figure_paper_2,
         "Contact angle q1 (solid) and pendulum angle q2 (dashed) of the Coulomb model."),
        ("fig3_models.png", "Paper Fig. 3 reproduced", figure_paper_3, "Pendulum angle of every friction model."),
        ("swing_end_zoom.png", "One swing end", figure_swing_zoom,
         "q1 and slip speed around one swing end, with the reference's rolling and transition phases shaded and each "
         "trajectory's phases as a strip."),
        ("amplitudes.png", "Swing-end amplitudes", figure_amplitudes,
         "Amplitude envelopes (|q2| at q2' = 0) and each engine's error per swing end."),
        ("energy.png", "Energy", figure_energy, "Mechanical energy dissipated, and each engine's difference to its aligned reference."),
        ("work_precision.png", "Work-precision", figure_work_precision,
         "Worst swing-end amplitude error against wall time over a few step sizes (short run)."),
        ("rolling_vs_clearance.png", "Rolling vs clearance", figure_clearance,
         "The clearance sweep: mean rolling time per swing end, total rolling time and q1's frequency of the "
         "reference at several R/r."),
    ]
    for p in result.ok_pairs():
        specs.append((f"pair_{_slug(p.model)}.png", f"{p.model} vs reference", lambda r, p=p: figure_pair(p),
                      f"{p.model} on the {'aligned ' if p.case_changes else ''}reference: q2, q2 error and q1."))
    return specs


#: zlib level of the PNGs: 3 encodes in half the time of 6 (PIL's default); without the (opaque) alpha
#: channel the files are still smaller than RGBA at 6.
PNG_COMPRESS_LEVEL = 3


def _render(result: ComparisonResult, spec: tuple, dpi: int) -> tuple[str, bytes]:
    """('', the PNG's bytes) when drawn, ('none', b'') when there is nothing to draw, else (the error, b'').

    The figure is made at `dpi` (not matplotlib's 100, then redrawn at `dpi` by savefig): its layout
    (`tight_layout`) and its drawing measure the same texts at one resolution, from one cache."""
    try:
        with plotting.matplotlib.rc_context({"figure.dpi": dpi}):
            fig = spec[2](result)
    except Exception as exc:  # a figure that cannot be drawn is noted, not fatal
        return f"{type(exc).__name__}: {exc}", b""
    if fig is None:
        return "none", b""
    try:
        return "", _png(fig, dpi)
    except Exception as exc:
        return f"{type(exc).__name__}: {exc}", b""
    finally:
        plt.close(fig)


def _png(fig, dpi: int) -> bytes:
    """The figure drawn once by Agg at `dpi` and encoded as PNG (what ``savefig(format="png")`` writes, with
    its Software and dpi tags), RGB when every pixel is opaque."""
    from PIL import Image, PngImagePlugin

    fig.set_dpi(dpi)
    fig.canvas.draw()
    rgba = np.asarray(fig.canvas.buffer_rgba())
    image = Image.fromarray(rgba[..., :3].copy() if np.all(rgba[..., 3] == 255) else rgba)
    info = PngImagePlugin.PngInfo()
    info.add_text("Software", f"Matplotlib version{plotting.matplotlib.__version__}, https://matplotlib.org/")
    buf = io.BytesIO()
    image.save(buf, format="png", pnginfo=info, dpi=(dpi, dpi), compress_level=PNG_COMPRESS_LEVEL)
    return buf.getvalue()


def _draw_share(result: ComparisonResult, specs: list[tuple], order: list[int], dpi: int, counter,
                lock) -> dict[int, tuple[str, bytes]]:
    """A child's share: the next figure of `order` not yet taken (the shared counter), until none is left;
    under the key ``"cpu_s"`` the child's CPU time (user + system) for them."""
    out: dict = {}
    start = os.times()
    while True:
        with lock:
            k = counter.value
            counter.value = k + 1
        if k >= len(order):
            end = os.times()
            out["cpu_s"] = end.user - start.user + end.system - start.system
            return out
        out[order[k]] = _render(result, specs[order[k]], dpi)


@dataclass
class PendingFigures:
    """Figures being drawn in forked children (`start_figures`); `collect` waits for them."""

    result: ComparisonResult
    dpi: int
    specs: list[tuple]
    children: list = field(default_factory=list)
    started: float = field(default_factory=time.perf_counter)
    cpu: list = field(default_factory=list)  # CPU seconds: each child's for its figures, then this process's

    def cancel(self) -> None:
        for child in self.children:
            child.kill()
        self.children = []

    def collect(self) -> list[tuple[str, bytes]]:
        """(status, PNG bytes) per spec: the figures left to this process (those of `AFTER_CLAIMS`, all of
        them without children) drawn first, then the children's; one a child could not return is drawn here."""
        start = time.process_time()
        drawn = {i: _render(self.result, spec, self.dpi) for i, spec in enumerate(self.specs)
                 if not self.children or spec[0] in AFTER_CLAIMS}
        here = time.process_time() - start
        for child in self.children:
            try:
                value = child.wait()
            finally:
                child.kill()
            if isinstance(value, dict):
                self.cpu.append(value.pop("cpu_s", None))
                drawn.update(value)
        self.children = []
        start = time.process_time()
        out = [drawn[i] if i in drawn else _render(self.result, spec, self.dpi) for i, spec in enumerate(self.specs)]
        self.cpu.append(here + time.process_time() - start)
        return out


def start_figures(result: ComparisonResult, jobs: int = 2, dpi: int = DPI) -> PendingFigures:
    """Start drawing every figure of `result` in `jobs` forked children (here, at `collect`, without fork
    or with ``jobs <= 1``); the result must not change meanwhile (the children see it as it is now)."""
    specs = _specs(result)
    pending = PendingFigures(result, dpi, specs)
    if jobs <= 1 or "fork" not in mp.get_all_start_methods():
        return pending
    warm()  # once here: every child inherits the loaded fonts and caches
    ctx = mp.get_context("fork")
    counter, lock = ctx.RawValue("i", 0), ctx.Lock()
    # the costliest first (about 0.4, 0.3 and 0.15 CPU-s), so that the children finish together
    heavy = {"swing_end_zoom.png": 0, "energy.png": 0, HEADLINE: 1, "amplitudes.png": 1, "work_precision.png": 1}
    engines = {f"pair_{_slug(p.model)}.png" for p in result.ok_pairs("engine")}
    order = sorted((i for i, spec in enumerate(specs) if spec[0] not in AFTER_CLAIMS),
                   key=lambda i: heavy.get(specs[i][0], 1 if specs[i][0] in engines else 2))
    for k in range(min(jobs, len(order))):
        pending.children.append(fork_job(Job(f"figures-{k}", _draw_share, (result, specs, order, dpi, counter, lock),
                                             label="figures")))
    return pending


def write_figures(result: ComparisonResult, figdir: Path, jobs: int = 2, dpi: int = DPI,
                  pending: PendingFigures | None = None) -> list[FigureInfo]:
    """Every figure as a PNG in `figdir`, drawn by `jobs` processes (or taken from `pending`, started
    earlier with `start_figures`); PNGs there that this report does not draw are removed afterwards
    (each PNG is replaced atomically, so an interrupted run never leaves a half-written or missing figure)."""
    figdir.mkdir(parents=True, exist_ok=True)
    if pending is not None and pending.dpi != dpi:
        pending.cancel()
        pending = None
    if pending is None:
        pending = start_figures(result, jobs=jobs, dpi=dpi)
    specs = pending.specs
    drawn = pending.collect()
    # volatile.timing: the CPU seconds spent drawing, per child and (last) in this process
    result.timing["figures_cpu_s"] = [None if c is None else round(c, 3) for c in pending.cpu]
    status = []
    for (name, *_), (st, png) in zip(specs, drawn):
        if st == "":
            _atomic_write_bytes(figdir / name, png)
        status.append(st)
    names = {name for (name, *_), st in zip(specs, status) if st == ""}
    for stale in figdir.glob("*.png"):
        if stale.name not in names:
            stale.unlink()
    out = []
    for (name, title, _, caption), st in zip(specs, status):
        if st == "none":
            continue
        out.append(FigureInfo(f"figures/{name}", title, caption) if st == "" else FigureInfo("", title, f"not drawn: {st}"))
    return out


def _atomic_write_bytes(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def _slug(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name)

