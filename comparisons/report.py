"""The cross-check report: figures, tables, ``index.html``, ``report.md`` and ``metrics.json``.

`write_report(result, outdir)` takes a `comparisons.comparison.ComparisonResult` and writes

* ``figures/*.png``: the paper's Fig. 2 and Fig. 3 reproduced, the engines overlaid on the
  reference with their error (the headline figure), one overlay per model or engine, a zoom
  on one swing end with the phases shaded and the slip speed, swing-end amplitudes,
  dissipated energy, the work-precision plot and rolling time vs R/r;
* ``metrics.json``: every metric of every pair with its tolerance, derivation and verdict,
  the claims, the case, versions; sorted keys, floats to 9 significant digits.  Everything
  that changes from run to run (wall times, timestamps, machine) sits under ``"volatile"``:
  `reproducible_part` drops it, and the rest is byte-for-byte the same for the same inputs
  on the same machine and library versions;
* ``report.md`` and ``index.html`` (self-contained: inline style, figures beside it by
  relative links).

`summary_text(result)` is the terminal summary; `exit_code(result)` is 0 when every checked
metric passed and every requested run succeeded, else 1.
"""

from __future__ import annotations

import html
import json
import math
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Sequence

import numpy as np

from analytic.trajectory import Trajectory, atomic_write, json_ready

from . import metrics, plotting
from .comparison import ComparisonResult, PairResult
from .metrics import CATALOGUE

plt = plotting.plt
HEADLINE = "engines_q2.png"
EQUATIONS_COLUMNS = ("eq.", "paper prints", "correct", "effect")
_MARK = {True: "✓", False: "✗", None: ""}


# --------------------------------------------------------------------------- small helpers
def fmt(x: Any, digits: int = 3) -> str:
    """A number for a table: 3 significant digits, exponent outside [1e-3, 1e5)."""
    if x is None:
        return "n/a"
    if isinstance(x, bool):
        return str(x).lower()
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    x = float(x)
    if not math.isfinite(x):
        return str(x)
    if x == 0:
        return "0"
    if abs(x) >= 1e5 or abs(x) < 1e-3:
        return f"{x:.{digits - 1}e}"
    if float(x).is_integer() and abs(x) < 1e5:
        return str(int(x))
    return f"{x:.{digits}g}"


def _ok_pairs(result: ComparisonResult, kind: str | None = None) -> list[PairResult]:
    return [p for p in result.pairs if p.status == "ok" and p.trajectory is not None and (kind is None or p.kind == kind)]


def _decimate(tr: Trajectory, n: int = 20000) -> Trajectory:
    """At most ~n samples for plotting (every k-th; the figures' resolution is far coarser)."""
    k = max(1, len(tr) // n)
    if k == 1:
        return tr
    idx = np.arange(0, len(tr), k)
    from dataclasses import replace

    from analytic.trajectory import CHANNELS

    return replace(tr, t=tr.t[idx], phase=tr.phase[idx], **{c: getattr(tr, c)[idx] for c in CHANNELS})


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


# --------------------------------------------------------------------------- equations
def equation_corrections(path: str | Path | None = None) -> tuple[list[dict[str, str]], str]:
    """Rows of the ``Eq. | Paper prints | Correct | Effect`` table of analytic/EQUATIONS.md, and a note.

    A missing file or table gives no rows and a note saying so (the report is still written).
    """
    if path is None:
        import analytic

        path = Path(analytic.__file__).parent / "EQUATIONS.md"
    path = Path(path)
    if not path.exists():
        return [], f"{path.parent.name}/{path.name} does not exist yet: no equation corrections to list"
    lines = path.read_text(encoding="utf-8").splitlines()
    for i, line in enumerate(lines):
        cells = _cells(line)
        if cells and tuple(c.lower() for c in cells[:4]) == EQUATIONS_COLUMNS:
            rows = []
            for row in lines[i + 2:]:
                if not row.strip().startswith("|"):
                    break
                c = _cells(row)
                if len(c) >= 4:
                    rows.append(dict(zip(("eq", "paper_prints", "correct", "effect"), c[:4])))
            return rows, f"from {path.parent.name}/{path.name} ({len(rows)} rows)"
    return [], f"{path.parent.name}/{path.name} has no table with columns {' | '.join(EQUATIONS_COLUMNS)}"


def _cells(line: str) -> list[str]:
    s = line.strip()
    if not s.startswith("|"):
        return []
    s = s.strip("|")
    return [c.strip() for c in re.split(r"(?<!\\)\|", s)]


# --------------------------------------------------------------------------- figures
def figure_paper_2(result: ComparisonResult):
    return plotting.paper_figure_2(_decimate(result.reference, 200000)) if result.reference is not None else None


def figure_paper_3(result: ComparisonResult):
    trajs = list(result.paper_models.values())
    extra = [p.trajectory for p in _ok_pairs(result, "model") if p.model not in result.paper_models]
    trajs = [_decimate(t) for t in trajs + extra]
    return plotting.paper_figure_3(trajs) if trajs else None


def figure_engines(result: ComparisonResult):
    """Headline: the engines' q2 overlaid on the reference, and each engine's q2 error vs time."""
    pairs = _ok_pairs(result, "engine")
    if not pairs or result.reference is None:
        return None
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(10, 6.4), sharex=True, gridspec_kw={"height_ratios": [1.3, 1]})
    ref = _decimate(result.reference)
    a1.plot(ref.t, np.degrees(ref.q2), color="k", lw=1.6, label=f"{ref.source} (reference)")
    for i, p in enumerate(pairs):
        tr = _decimate(p.trajectory)
        a1.plot(tr.t, np.degrees(tr.q2), lw=0.8, ls=(0, (4, 2)), color=f"C{i}", label=p.model)
        r, x = _on_common(p)
        err = np.degrees(x.q2 - r.q2)
        k = max(1, err.size // 20000)
        a2.plot(x.t[::k], err[::k], lw=0.8, color=f"C{i}", label=p.model + (" (aligned ref.)" if p.case_changes else ""))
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
    rd, xd = _decimate(r), _decimate(x)
    ref_label = f"{r.source} (aligned reference)" if pair.case_changes else f"{r.source} (reference)"
    axes[0].plot(rd.t, np.degrees(rd.q2), "k", lw=1.4, label=ref_label)
    axes[0].plot(xd.t, np.degrees(xd.q2), "C1", lw=0.8, ls="--", label=pair.model)
    axes[0].set_ylabel("q2 (deg)")
    axes[0].legend(loc="upper right", fontsize=8)
    err = np.degrees(x.q2 - r.q2)
    k = max(1, err.size // 20000)
    axes[1].plot(x.t[::k], err[::k], "C3", lw=0.8)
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
    grid = metrics.common_grid([ref])
    (g,) = metrics.on_grid([ref], grid)
    sig = metrics.signals(result.case, g, 0.0)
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
    pairs = [p for p in _ok_pairs(result) if np.all(np.isfinite(p.trajectory.q1))]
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
    for i, (tr, label, style) in enumerate(zip(trajs, labels, styles)):
        w = tr.window(*win)
        axes[0].plot(w.t, np.degrees(w.q1), label=label, **style)
        axes[1].plot(w.t, 1e3 * w.slip, **style)
        for phase, t0, t1 in w.phase_intervals():
            axes[2].broken_barh([(t0, t1 - t0)], (len(trajs) - 1 - i - 0.4, 0.8),
                                color={"sliding": "#c6dbef", "rolling": plotting.PHASE_COLOURS["rolling"],
                                       "transition": plotting.PHASE_COLOURS["transition"]}[phase])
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
    pairs = _ok_pairs(result)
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
    tol = next((p.metric(metric).tolerance for p in _ok_pairs(result, "engine") if p.metric(metric) is not None), None)
    if tol:
        a2.axhspan(-tol, tol, color="0.88", zorder=0, label="tolerance ±" + tol_text.format(tol=tol))
    a1.set_ylabel(top_label)
    a1.set_title(title)
    a1.legend(fontsize=8, ncol=3)
    a2.set_ylabel(bottom_label)
    a2.set_xlabel("t (s)")
    if a2.get_legend_handles_labels()[0]:
        a2.legend(fontsize=8, ncol=3)
    for a in (a1, a2):
        a.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def figure_energy(result: ComparisonResult):
    """Energy dissipated vs time for every trajectory, and the engines' difference to their aligned reference."""
    pairs = _ok_pairs(result)
    if not pairs or result.reference is None:
        return None
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(10, 6.0), sharex=True)
    ref = _decimate(result.reference)
    a1.plot(ref.t, metrics.dissipated_energy(result.case, ref), "k", lw=1.6, label=f"{ref.source} (reference)")
    for i, p in enumerate(pairs):
        tr = _decimate(p.trajectory)
        a1.plot(tr.t, metrics.dissipated_energy(p.aligned_case, tr), lw=0.9, color=f"C{i}", label=p.model)
        if p.kind == "engine":
            r, x = _on_common(p)
            d = metrics.dissipated_energy(p.aligned_case, x) - metrics.dissipated_energy(p.aligned_case, r)
            k = max(1, d.size // 20000)
            a2.plot(x.t[::k], d[::k], lw=0.9, color=f"C{i}", label=p.model)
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


def clearance_rows(result: ComparisonResult) -> list[dict[str, Any]]:
    """The clearance sweep's rows (the rolling claim's numbers), successful runs only."""
    claim = next((c for c in result.claims if c.id == "rolling-grows-with-clearance"), None)
    return [r for r in (claim.numbers.get("runs", []) if claim else []) if r.get("status") == "ok"]


def clearance_table(result: ComparisonResult) -> list[list[str]]:
    return [[f"{r['ratio']:g}", f"{r['swing_ends']}", fmt(r["mean_rolling_per_swing_end_ms"]), fmt(r["total_rolling_s"]),
             "n/a" if r["q1_frequency_hz"] is None else fmt(r["q1_frequency_hz"])] for r in clearance_rows(result)]


CLEARANCE_HEADER = ["R/r", "swing ends", "mean rolling per swing end (ms)", "total rolling (s)", "q1 frequency while sliding (Hz)"]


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


def write_figures(result: ComparisonResult, figdir: Path, jobs: int = 2) -> list[FigureInfo]:
    """Every figure as a PNG in `figdir`, drawn by `jobs` processes; PNGs there that this report does
    not draw are removed afterwards (each PNG is replaced atomically, so an interrupted run never
    leaves a half-written or missing figure)."""
    figdir.mkdir(parents=True, exist_ok=True)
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
    for p in _ok_pairs(result):
        specs.append((f"pair_{_slug(p.model)}.png", f"{p.model} vs reference", lambda r, p=p: figure_pair(p),
                      f"{p.model} on the {'aligned ' if p.case_changes else ''}reference: q2, q2 error and q1."))
    def render(index: int) -> str:
        """'' when drawn, 'none' when there is nothing to draw, else the error."""
        name, _, make, _ = specs[index]
        try:
            fig = make(result)
        except Exception as exc:  # a figure that cannot be drawn is noted, not fatal
            return f"{type(exc).__name__}: {exc}"
        if fig is None:
            return "none"
        plotting.save(fig, figdir / name)
        return ""

    status = _render_all(render, len(specs), jobs)
    drawn = {name for (name, *_), st in zip(specs, status) if st == ""}
    for stale in figdir.glob("*.png"):
        if stale.name not in drawn:
            stale.unlink()
    out = []
    for (name, title, _, caption), st in zip(specs, status):
        if st == "none":
            continue
        out.append(FigureInfo(f"figures/{name}", title, caption) if st == "" else FigureInfo("", title, f"not drawn: {st}"))
    return out


def _render_all(render, n: int, jobs: int) -> list[str]:
    """render(i) for i < n, split over `jobs` forked processes (matplotlib's Agg is single-threaded)."""
    import multiprocessing as mp

    if jobs <= 1 or n < 2 or "fork" not in mp.get_all_start_methods():
        return [render(i) for i in range(n)]
    ctx = mp.get_context("fork")
    procs = []
    for j in range(jobs):
        recv, send = ctx.Pipe(duplex=False)

        def work(indices=list(range(j, n, jobs)), send=send) -> None:
            send.send({i: render(i) for i in indices})
            send.close()

        proc = ctx.Process(target=work, daemon=True)
        proc.start()
        send.close()
        procs.append((proc, recv, list(range(j, n, jobs))))
    status: dict[int, str] = {}
    for proc, recv, indices in procs:
        try:
            status.update(recv.recv())
        except EOFError:
            status.update({i: f"figure worker died (exit code {proc.exitcode})" for i in indices})
        proc.join(10)
    return [status.get(i, "not drawn") for i in range(n)]


def _slug(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name)


# --------------------------------------------------------------------------- tables
def exit_code(result: ComparisonResult) -> int:
    """0: every checked metric passed and every requested run succeeded; 1 otherwise."""
    return 0 if result.passed else 1


def _row_status(p: PairResult) -> str:
    if p.status == "ok":
        s = metrics.summary(p.metrics)
        return f"{s['failed']} failed" if s["failed"] else ("pass" if s["passed"] else "informational")
    return p.status


def discrepancy_table(result: ComparisonResult) -> tuple[list[str], list[list[str]], list[list[bool | None]]]:
    """Header, rows (one per metric) and verdicts: metric | unit | tolerance | one column per model."""
    pairs = result.pairs
    header = ["metric", "unit", "tolerance"] + [p.model for p in pairs]
    rows, verdicts = [], []
    status_row = ["**status**", "", ""] + [_row_status(p) for p in pairs]
    rows.append(status_row)
    verdicts.append([None, None, None] + [p.passed if p.passed is False or any(m.passed for m in p.metrics) else None
                                          for p in pairs])
    for name, spec in CATALOGUE.items():
        tols = {fmt(p.metric(name).tolerance) if p.metric(name).tolerance is not None else "none"
                for p in pairs if p.metric(name) is not None and p.kind == "engine"}
        tol = tols.pop() if len(tols) == 1 else ("per pair" if tols else "none")
        row = [name, spec.unit, tol]
        ver: list[bool | None] = [None, None, None]
        for p in pairs:
            m = p.metric(name)
            if p.status != "ok" or m is None:
                row.append("")
                ver.append(None)
                continue
            row.append(f"{fmt(m.value)} {_MARK[m.passed]}".strip())
            ver.append(m.passed)
        rows.append(row)
        verdicts.append(ver)
    wall = ["wall time (s)", "s", "none"] + [fmt(p.wall_time) if p.wall_time is not None else "" for p in pairs]
    rows.append(wall)
    verdicts.append([None] * len(wall))
    return header, rows, verdicts


def _md_table(header: Sequence[str], rows: Iterable[Sequence[str]]) -> str:
    def cell(s: Any) -> str:
        return str(s).replace("|", "\\|").replace("\n", " ")

    lines = ["| " + " | ".join(cell(h) for h in header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(cell(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def alignment_rows(result: ComparisonResult) -> list[list[str]]:
    rows = []
    for p in result.pairs:
        changes = "; ".join(f"{k}: {fmt(a, 4)} -> {fmt(b, 4)}" for k, (a, b) in p.case_changes.items()) or "none"
        notes = " / ".join(p.alignment_notes) or ("-" if p.status == "ok" else p.message)
        rows.append([p.model, p.kind, changes, notes])
    return rows


def claim_rows(result: ComparisonResult) -> list[list[str]]:
    return [[c.id, f"“{c.quote}” ({c.where})", c.criterion, c.verdict, c.finding] for c in result.claims]


def work_precision_rows(result: ComparisonResult) -> list[list[str]]:
    return [[w.engine, f"x{w.factor:g}", fmt(w.settings.get("dt")), w.status if w.status == "ok" else f"{w.status}: {w.message}",
             fmt(w.wall_time), fmt(w.swing_amplitude_error), fmt(w.q2_rms_error)] for w in result.work_precision]


def tolerance_rows(result: ComparisonResult) -> list[list[str]]:
    """Metric definitions with the tolerances of the first engine pair (or model pair) and their derivations."""
    p = next(iter(_ok_pairs(result, "engine")), None) or next(iter(_ok_pairs(result)), None)
    rows = []
    for name, spec in CATALOGUE.items():
        t = p.tolerances.get(name) if p else None
        rows.append([name, spec.unit, spec.definition, fmt(t.value) if t else "", (t.derivation + (f" [{t.source}]" if t and t.source != "default" else "")) if t else ""])
    return rows


# --------------------------------------------------------------------------- JSON
def metrics_document(result: ComparisonResult, figures: Sequence[FigureInfo] = ()) -> dict[str, Any]:
    """The content of metrics.json (the volatile parts under ``"volatile"``)."""
    comp = result.comparison
    eq_rows, eq_note = equation_corrections()
    pairs = {}
    for p in result.pairs:
        pairs[p.model] = {
            "kind": p.kind, "status": p.status, "message": p.message if p.status != "ok" else "", "passed": p.passed,
            "requested": p.requested, "description": p.description,
            "case_changes": {k: {"case": a, "aligned": b} for k, (a, b) in p.case_changes.items()},
            "alignment_notes": list(p.alignment_notes),
            "metrics": {m.name: m.to_dict() for m in p.metrics},
            "tolerances": {k: t.to_dict() for k, t in p.tolerances.items()},
            "summary": metrics.summary(p.metrics) if p.metrics else None,
            "versions": dict(sorted(p.versions.items())),
            "settings": _settings(p.trajectory),
        }
    doc = {
        "schema": 1,
        "case": result.case.to_dict(),
        "comparison": {
            "case_spec": str(comp.case), "overrides": {k: str(v) for k, v in dict(comp.overrides).items()},
            "reference": comp.reference, "models": [p.model for p in result.pairs], "t_end_s": comp.t_end,
            "sample_dt_s": comp.sample_dt,
            "work_precision": {"t_end_s": comp.work_precision.t_end, "dt_factors": list(comp.work_precision.factors)} if comp.work_precision else None,
            "clearance_study": {"ratios": list(comp.clearance.ratios), "t_end_s": comp.clearance.t_end} if comp.clearance else None,
        },
        "tolerance_overrides": result.tolerance_overrides,
        "pairs": pairs,
        "claims": [c.to_dict() for c in result.claims],
        "work_precision": [{"engine": w.engine, "dt_factor": w.factor, "settings": w.settings, "status": w.status,
                            "message": w.message if w.status != "ok" else "",
                            "swing_amplitude_error_deg": w.swing_amplitude_error, "q2_rms_error_deg": w.q2_rms_error}
                           for w in result.work_precision],
        "equation_corrections": {"note": eq_note, "rows": eq_rows},
        "figures": [{"file": f.file, "title": f.title} for f in figures if f.file],
        "versions": _versions(result),
        "summary": {"passed": result.passed, "exit_code": exit_code(result),
                    "failed": {p.model: (metrics.summary(p.metrics)["failed_metrics"] if p.status == "ok" else [p.status])
                               for p in result.pairs if p.passed is False}},
        "volatile": {
            "note": "differs from run to run; excluded when reports are compared",
            "timing": result.timing,
            "wall_time_s": {p.model: p.wall_time for p in result.pairs},
            "work_precision_wall_time_s": {f"{w.engine} x{w.factor:g}": w.wall_time for w in result.work_precision},
        },
    }
    return json_ready(doc, digits=9)


def _settings(tr: Trajectory | None) -> dict[str, Any]:
    if tr is None:
        return {}
    s = tr.meta.get("settings") or tr.meta.get("solver") or {}
    s = {k: v for k, v in dict(s).items() if k not in ("n_steps", "n_rhs")}
    return {k: v for k, v in s.items() if isinstance(v, (int, float, str, bool))}


def _versions(result: ComparisonResult) -> dict[str, str]:
    from importlib import metadata

    out = {}
    for name in ("bearing-crosscheck", "numpy", "scipy", "numba", "matplotlib", "pint", "exudyn", "pymunk"):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    ref = result.reference
    if ref is not None:
        out.update({f"reference:{k}": str(v) for k, v in ref.meta.get("versions", {}).items()})
    out["python"] = result.timing.get("machine", {}).get("python", "")
    return dict(sorted(out.items()))


def reproducible_part(doc: dict[str, Any]) -> dict[str, Any]:
    """metrics.json without its volatile section."""
    return {k: v for k, v in doc.items() if k != "volatile"}


def dumps(doc: dict[str, Any]) -> str:
    return json.dumps(doc, sort_keys=True, indent=1, ensure_ascii=False, allow_nan=True) + "\n"


# --------------------------------------------------------------------------- markdown and HTML
def _intro(result: ComparisonResult) -> list[str]:
    comp = result.comparison
    t = result.timing
    models = ", ".join(p.model for p in result.pairs)
    changed = ", ".join(f"{k} = {v}" for k, v in dict(comp.overrides).items())
    return [
        f"Case **{result.case.name}** ({result.case.source or 'no source given'})"
        + (f", **modified: {changed}**" if changed else "") + f", reference **{comp.reference}**, "
        f"t_end = {comp.t_end:g} s, sampled every {comp.sample_dt:g} s; models and engines: {models}.",
        f"Each model or engine is compared with the reference run on that engine's aligned case (the simplifications "
        f"it imposes, listed under *Alignment*), on a common uniform grid of {comp.sample_dt:g} s that resolves the "
        f"{metrics.contact_mode_frequency(result.case):.0f} Hz contact-angle mode.",
        f"Verdict: **{'every checked metric passes' if result.passed else 'some metrics or runs fail'}** "
        f"(exit code {exit_code(result)}).  Run time {t['total_wall_time_s']:.1f} s on {t['machine']['cpu_count']} CPUs "
        f"({t['jobs']} worker processes), {t['started_utc']}.",
    ]


def report_markdown(result: ComparisonResult, figures: Sequence[FigureInfo]) -> str:
    comp = result.comparison
    figs = {Path(f.file).name: f for f in figures if f.file}
    out = [f"# bearing-crosscheck report: case {result.case.name}{' (modified)' if comp.overrides else ''}", ""]
    out += _intro(result) + [""]
    if HEADLINE in figs:
        out += [f"![{figs[HEADLINE].title}]({figs[HEADLINE].file})", "", f"*{figs[HEADLINE].caption}*", ""]
    h, rows, _ = discrepancy_table(result)
    out += ["## Discrepancy table", "",
            "One row per metric (definitions and the derivation of each tolerance below), one column per model or "
            "engine: ✓ within tolerance, ✗ outside, no mark: informational (no tolerance; the paper's other friction "
            "laws are judged in *Claims*).", "", _md_table(h, rows), ""]
    out += [f"* **{p.model}**: {p.status}: {p.message}" for p in result.pairs if p.status != "ok"]
    out += [""] if any(p.status != "ok" for p in result.pairs) else []
    out += ["## Alignment", "", "What each pair's reference run changes in the case, and what the engine cannot represent.", "",
            _md_table(["model", "kind", "case values changed (case -> aligned)", "notes"], alignment_rows(result)), ""]
    out += ["## The paper's claims", "", _md_table(["claim", "paper", "criterion", "verdict", "numbers"], claim_rows(result)), ""]
    eq_rows, note = equation_corrections()
    if clearance_rows(result):
        out += ["## Clearance sweep", "", "The reference at R/r = 1.002 ... 1.2 (the paper's closing claim; the same "
                "summary as `bearing-crosscheck sweep --models coulomb --param \"bearing_radius=1.002 in,1.01 in,1.05 in,1.2 in\"`).",
                "", _md_table(CLEARANCE_HEADER, clearance_table(result)), ""]
    out += ["## Equation corrections", "", f"*{note}.*", ""]
    if eq_rows:
        out += [_md_table(["Eq.", "Paper prints", "Correct", "Effect"],
                          [[r["eq"], r["paper_prints"], r["correct"], r["effect"]] for r in eq_rows]), ""]
    out += ["## Figures", ""]
    for f in figures:
        if f.file and Path(f.file).name != HEADLINE:
            out += [f"### {f.title}", "", f"![{f.title}]({f.file})", "", f"*{f.caption}*", ""]
        elif not f.file:
            out += [f"### {f.title}", "", f"*{f.caption}*", ""]
    if result.work_precision:
        wp = comp.work_precision
        out += ["## Work-precision", "", f"Each engine at its default step times {', '.join(f'{x:g}' for x in wp.factors)}, "
                f"over the first {wp.t_end:g} s only (a cost study), errors against the aligned reference.", "",
                _md_table(["engine", "dt factor", "dt (s)", "status", "wall time (s)", "swing amplitude error (deg)",
                           "q2 RMS error (deg)"], work_precision_rows(result)), ""]
    out += ["## Metrics and tolerances", "",
            "Tolerances shown are those of the first engine pair (each pair's own, derived from its aligned reference, "
            "are in metrics.json).  The one given number is the 0.1 deg swing-end amplitude requirement (dA); dt is the "
            "swing-time tolerance, dt_e the event-time tolerance.  A case file's `[tolerances]` table (and "
            "`[tolerances.<model>]`) overrides any of them.", "",
            _md_table(["metric", "unit", "definition", "tolerance", "derivation"], tolerance_rows(result)), ""]
    out += ["## Run", "", _md_table(["run", "status", "wall time (s)"],
                                    [[k, v["status"], fmt(v["wall_time_s"])] for k, v in result.timing["runs"].items()]), "",
            "Versions: " + ", ".join(f"{k} {v}" for k, v in _versions(result).items()) + ".", "",
            "Machine: " + ", ".join(f"{k} {v}" for k, v in result.timing["machine"].items()) + ".", "",
            "Source: " + _source_text(result) + ".", ""]
    return "\n".join(out)


def _source_text(result: ComparisonResult) -> str:
    src = result.timing.get("source", {})
    changed = src.get("uncommitted") or []
    return f"commit {src.get('commit', 'unknown')}" + (f", with uncommitted changes to {', '.join(changed)}" if changed else "")


_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;max-width:1250px;margin:2em auto;padding:0 1em;color:#222}
h1{font-size:1.6em}h2{margin-top:1.8em;border-bottom:1px solid #ddd}
table{border-collapse:collapse;font-size:0.85em;margin:0.6em 0}th,td{border:1px solid #ccc;padding:3px 6px;vertical-align:top}
th{background:#f3f3f3;position:sticky;top:0}td.pass{background:#e6f4e6}td.fail{background:#fbe3e3;font-weight:600}
td.pass,td.fail{white-space:nowrap}img{max-width:100%;border:1px solid #eee}figure{margin:1.2em 0}
figcaption{font-size:0.85em;color:#555}.scroll{overflow-x:auto}.verdict-holds{color:#176317;font-weight:600}
.verdict-does-not-hold{color:#a01010;font-weight:600}code{background:#f6f6f6;padding:0 3px}
"""


def _html_table(header: Sequence[str], rows: Sequence[Sequence[str]], verdicts: Sequence[Sequence[bool | None]] | None = None,
                cls: Sequence[str] | None = None) -> str:
    out = ['<div class="scroll"><table>', "<thead><tr>" + "".join(f"<th>{html.escape(str(h))}</th>" for h in header) + "</tr></thead><tbody>"]
    for i, row in enumerate(rows):
        cells = []
        for j, c in enumerate(row):
            klass = []
            if verdicts is not None and j < len(verdicts[i]) and verdicts[i][j] is not None:
                klass.append("pass" if verdicts[i][j] else "fail")
            if cls is not None and j < len(cls) and cls[j]:
                klass.append(cls[j].replace("{value}", re.sub(r"[^a-z]+", "-", str(c).lower())))
            text = html.escape(str(c)).replace("**", "")
            cells.append(f"<td class=\"{' '.join(klass)}\">{text}</td>" if klass else f"<td>{text}</td>")
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("</tbody></table></div>")
    return "\n".join(out)


def report_html(result: ComparisonResult, figures: Sequence[FigureInfo]) -> str:
    comp = result.comparison
    figs = {Path(f.file).name: f for f in figures if f.file}
    parts = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
             '<meta name="viewport" content="width=device-width, initial-scale=1">',
             '<link rel="icon" href="data:,">',
             f"<title>bearing-crosscheck report: {html.escape(result.case.name)}</title>", f"<style>{_CSS}</style></head><body>",
             f"<h1>bearing-crosscheck report: case {html.escape(result.case.name)}"
             f"{' (modified)' if result.comparison.overrides else ''}</h1>"]
    parts += [f"<p>{html.escape(p).replace('**', '').replace('*', '')}</p>" for p in _intro(result)]

    def figure(f: FigureInfo) -> str:
        return (f'<figure><img src="{html.escape(f.file)}" alt="{html.escape(f.title)}" loading="eager">'
                f"<figcaption>{html.escape(f.caption)}</figcaption></figure>")

    if HEADLINE in figs:
        parts.append(figure(figs[HEADLINE]))
    h, rows, ver = discrepancy_table(result)
    parts += ['<h2 id="discrepancy">Discrepancy table</h2>',
              "<p>One row per metric, one column per model or engine: ✓ (green) within tolerance, ✗ (red) outside, "
              "no mark: informational.  Definitions and tolerance derivations are under <a href=\"#metrics\">Metrics</a>.</p>",
              _html_table(h, rows, ver)]
    failed = [p for p in result.pairs if p.status != "ok"]
    if failed:
        parts.append("<ul>" + "".join(f"<li><b>{html.escape(p.model)}</b>: {html.escape(p.status)}: {html.escape(p.message)}</li>"
                                      for p in failed) + "</ul>")
    parts += ['<h2 id="alignment">Alignment</h2>',
              _html_table(["model", "kind", "case values changed (case → aligned)", "notes"], alignment_rows(result))]
    parts += ['<h2 id="claims">The paper\'s claims</h2>',
              _html_table(["claim", "paper", "criterion", "verdict", "numbers"], claim_rows(result), cls=["", "", "", "verdict-{value}", ""])]
    if clearance_rows(result):
        parts += ['<h2 id="clearance">Clearance sweep</h2>', "<p>The reference at R/r = 1.002 ... 1.2 (the paper's "
                  "closing claim; the same summary as <code>bearing-crosscheck sweep</code>).</p>",
                  _html_table(CLEARANCE_HEADER, clearance_table(result))]
    eq_rows, note = equation_corrections()
    parts += ['<h2 id="equations">Equation corrections</h2>', f"<p><em>{html.escape(note)}.</em></p>"]
    if eq_rows:
        parts.append(_html_table(["Eq.", "Paper prints", "Correct", "Effect"],
                                 [[r["eq"], r["paper_prints"], r["correct"], r["effect"]] for r in eq_rows]))
    parts.append('<h2 id="figures">Figures</h2>')
    for f in figures:
        if f.file and Path(f.file).name != HEADLINE:
            parts += [f"<h3>{html.escape(f.title)}</h3>", figure(f)]
        elif not f.file:
            parts += [f"<h3>{html.escape(f.title)}</h3>", f"<p><em>{html.escape(f.caption)}</em></p>"]
    if result.work_precision:
        wp = comp.work_precision
        parts += ['<h2 id="work-precision">Work-precision</h2>',
                  f"<p>Each engine at its default step times {', '.join(f'{x:g}' for x in wp.factors)}, over the first "
                  f"{wp.t_end:g} s only (a cost study).</p>",
                  _html_table(["engine", "dt factor", "dt (s)", "status", "wall time (s)", "swing amplitude error (deg)",
                               "q2 RMS error (deg)"], work_precision_rows(result))]
    parts += ['<h2 id="metrics">Metrics and tolerances</h2>',
              "<p>Tolerances of the first engine pair (each pair's own are in metrics.json).  dA = 0.1 deg is the one "
              "given number; dt is the swing-time tolerance, dt_e the event-time tolerance.  A case file's "
              "<code>[tolerances]</code> table overrides any of them.</p>",
              _html_table(["metric", "unit", "definition", "tolerance", "derivation"], tolerance_rows(result))]
    parts += ['<h2 id="run">Run</h2>',
              _html_table(["run", "status", "wall time (s)"], [[k, v["status"], fmt(v["wall_time_s"])] for k, v in result.timing["runs"].items()]),
              "<p>Versions: " + html.escape(", ".join(f"{k} {v}" for k, v in _versions(result).items())) + ".</p>",
              "<p>Machine: " + html.escape(", ".join(f"{k} {v}" for k, v in result.timing["machine"].items())) + ".</p>",
              "<p>Source: " + html.escape(_source_text(result)) + ".</p>",
              '<p>Machine-readable: <a href="metrics.json">metrics.json</a>; Markdown: <a href="report.md">report.md</a>.</p>',
              "</body></html>"]
    return "\n".join(parts) + "\n"


def readme_snippet(result: ComparisonResult, outdir: Path, root: Path) -> str:
    """Markdown for the README: the headline figure and the discrepancy table, links relative to `root`."""
    rel = Path(os.path.relpath(outdir.resolve(), root.resolve())).as_posix()
    h, rows, _ = discrepancy_table(result)
    t = result.timing
    return "\n".join([
        f"<!-- generated by `bearing-crosscheck report` ({result.case.name}); do not edit by hand -->",
        f"![Engines against the {result.comparison.reference} reference]({rel}/figures/{HEADLINE})", "",
        f"Discrepancy table of the committed example ([full report]({rel}/report.md), "
        f"[metrics.json]({rel}/metrics.json)): case `{result.case.name}`, t_end = {result.comparison.t_end:g} s, "
        f"every engine against the reference re-run on its aligned case; ✓ within tolerance, ✗ outside, "
        f"no mark: informational.  Run time {t['total_wall_time_s']:.0f} s.", "",
        _md_table(h, rows), ""])


# --------------------------------------------------------------------------- terminal
def summary_text(result: ComparisonResult, outdir: Path | None = None) -> str:
    rows = []
    for p in result.pairs:
        if p.status == "ok":
            s = metrics.summary(p.metrics)
            verdict = "FAIL" if s["failed"] else ("PASS" if s["passed"] else "INFO")
            detail = f"{s['passed']} passed, {s['failed']} failed" + (f": {', '.join(s['failed_metrics'])}" if s["failed"] else "")
        else:
            verdict = "SKIP" if p.passed is None else "FAIL"
            detail = f"{p.status}: {p.message}"
        amp = p.metric("swing_amplitude_error")
        rows.append((p.model, p.kind, verdict, fmt(amp.value) if amp else "", fmt(p.wall_time) if p.wall_time else "", detail))
    head = ("model", "kind", "verdict", "amp. err (deg)", "wall (s)", "metrics")
    widths = [max(len(str(r[i])) for r in rows + [head]) for i in range(5)]
    lines = ["  ".join(str(c).ljust(w) for c, w in zip(head[:5], widths)) + "  " + head[5]]
    lines.append("  ".join("-" * w for w in widths) + "  " + "-" * 7)
    for r in rows:
        lines.append("  ".join(str(c).ljust(w) for c, w in zip(r[:5], widths)) + "  " + r[5])
    if result.claims:
        lines.append("")
        lines.append("paper's claims:")
        for c in result.claims:
            lines.append(f"  {c.verdict:<14} {c.id}")
    lines.append("")
    where = f" written to {outdir}" if outdir else ""
    lines.append(f"report{where} in {result.timing['total_wall_time_s']:.1f} s: "
                 f"{'every checked metric passes' if result.passed else 'some metrics or runs fail'} (exit code {exit_code(result)})")
    return "\n".join(lines)


# --------------------------------------------------------------------------- all of it
@dataclass
class ReportFiles:
    outdir: Path
    index: Path
    markdown: Path
    metrics: Path
    figures: list[FigureInfo]


def write_report(result: ComparisonResult, outdir: str | Path, snippet: str | Path | None = None,
                 snippet_root: str | Path | None = None, jobs: int | None = None) -> ReportFiles:
    """Write figures, metrics.json, report.md and index.html into `outdir` (and the README snippet if asked)."""
    import time

    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    figures = write_figures(result, outdir / "figures", jobs=result.timing.get("jobs", 2) if jobs is None else jobs)
    result.timing["figures_wall_time_s"] = time.perf_counter() - t0
    result.timing["total_wall_time_s"] = result.timing.get("comparison_wall_time_s", result.timing["total_wall_time_s"]) + result.timing["figures_wall_time_s"]
    doc = metrics_document(result, figures)
    atomic_write(outdir / "metrics.json", dumps(doc))
    atomic_write(outdir / "report.md", report_markdown(result, figures))
    atomic_write(outdir / "index.html", report_html(result, figures))
    if snippet is not None:
        snippet = Path(snippet)
        snippet.parent.mkdir(parents=True, exist_ok=True)
        atomic_write(snippet, readme_snippet(result, outdir, Path(snippet_root) if snippet_root else Path.cwd()))
    return ReportFiles(outdir, outdir / "index.html", outdir / "report.md", outdir / "metrics.json", figures)


class ProgressPrinter:
    """Progress of the runs on a stream: one refreshed status line on a terminal, else a line per start/finish.

    Use as the ``progress`` hook of `comparisons.comparison.run_comparison`.
    """

    def __init__(self, total: int | None = None, stream=None):
        import sys

        self.stream = stream or sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.total = total
        self.done = 0
        self.running: dict[str, str] = {}
        self.quarters: dict[str, int] = {}
        self.numbers: dict[str, int] = {}  # a run keeps the number it started with
        self.started = 0

    def __call__(self, event: str, run, info) -> None:
        if event == "plan":
            self.total = info["total"]
            self._line(f"{self.total} runs to do")
            return
        if event == "start":
            self.started += 1
            self.numbers[run.key] = self.started
            self.running[run.key] = "starting"
            if not self.tty:
                self._line(f"[{self.started:>2}/{self.total or '?'}] {run.label or run.key}: started")
        elif event == "progress":
            t, t_end = info["t"], info["t_end"]
            self.running[run.key] = f"{run.label or run.key} {100 * t / t_end:3.0f}% (t = {t:.2f}/{t_end:g} s)"
            quarter = int(4 * t / t_end) if t_end > 0 else 0
            if not self.tty and 0 < quarter < 4 and quarter > self.quarters.get(run.key, 0):
                self.quarters[run.key] = quarter
                self._line(f"        {run.label or run.key}: {25 * quarter}% (t = {t:.2f} of {t_end:g} s)")
        elif event == "done":
            self.done += 1
            self.running.pop(run.key, None)
            o = info["outcome"]
            extra = "" if o.status == "ok" else f" {o.status.upper()}: {o.message}"
            number = self.numbers.get(run.key, self.done)
            self._line(f"[{number:>2}/{self.total or '?'}] {run.label or run.key}: {o.status} in {o.wall_time:.1f} s{extra} "
                       f"({self.done} of {self.total or '?'} done)")
        if self.tty:
            status = " | ".join(v for v in self.running.values() if v != "starting")
            self.stream.write("\r\033[K" + f"running: {status}"[: 200])
            self.stream.flush()

    def _line(self, text: str) -> None:
        if self.tty:
            self.stream.write("\r\033[K")
        self.stream.write(text + "\n")
        self.stream.flush()

    def close(self) -> None:
        if self.tty:
            self.stream.write("\r\033[K")
            self.stream.flush()
