"""Figures shared by the CLI, the reports and the notebooks (they never call show)."""

from __future__ import annotations

from typing import Sequence

import matplotlib

matplotlib.use("Agg")  # headless by default; notebooks switch back with %matplotlib inline
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from analytic.trajectory import Trajectory  # noqa: E402

PHASE_COLOURS = {"rolling": "#2ca02c", "transition": "#ff7f0e"}
_LABELS = {"q1": "q1, contact angle (deg)", "q2": "q2, pendulum angle (deg)", "q1dot": "q1' (deg/s)",
           "q2dot": "q2' (deg/s)", "normal_force": "N (N)", "slip": "slip speed (mm/s)",
           "friction_work": "friction work (J)"}
_SCALE = {"q1": np.degrees(1.0), "q2": np.degrees(1.0), "q1dot": np.degrees(1.0), "q2dot": np.degrees(1.0),
          "normal_force": 1.0, "slip": 1e3, "friction_work": 1.0}


#: Samples kept per line by `envelope`: 2 per pixel column of a 10-inch figure at `DPI` (the widest here).
COLUMNS = 2200


def envelope(t: np.ndarray, y: np.ndarray, columns: int = COLUMNS) -> tuple[np.ndarray, np.ndarray]:
    """(t, y) thinned to what a line drawn across ``columns / 2`` pixel columns shows: in each of `columns`
    equal runs of samples its first, lowest, highest and last sample, in time order (the "M4" reduction:
    the drawn line covers the same pixels as the full one).  Short or non-finite signals are kept whole."""
    t, y = np.asarray(t), np.asarray(y)
    n = y.size
    k = n // columns
    if k < 4 or not np.all(np.isfinite(y)):
        return t, y
    m = (n // k) * k
    blocks = y[:m].reshape(-1, k)
    base = np.arange(0, m, k)
    idx = np.concatenate([base, base + k - 1, base + np.argmin(blocks, axis=1), base + np.argmax(blocks, axis=1),
                          np.arange(m, n)])
    idx = np.unique(idx)
    return t[idx], y[idx]


def compare(trajs: Sequence[Trajectory], channels: Sequence[str] = ("q2",), labels: Sequence[str] | None = None,
            window: tuple[float, float] | None = None, shade: Trajectory | None = None) -> Figure:
    """One axis per channel, one line per trajectory (labelled by source by default).

    `shade` marks that trajectory's rolling and transition intervals on every axis.
    """
    labels = list(labels) if labels is not None else [t.source for t in trajs]
    fig, axes = plt.subplots(len(channels), 1, figsize=(9, 2.6 * len(channels) + 0.6), sharex=True, squeeze=False)
    for ax, channel in zip(axes[:, 0], channels):
        for tr, label in zip(trajs, labels):
            view = tr.window(*window) if window else tr
            y = getattr(view, channel)
            if np.all(np.isnan(y)):
                continue
            ax.plot(view.t, y * _SCALE[channel], lw=0.9, label=label)
        if shade is not None:
            shade_phases(ax, shade if window is None else shade.window(*window))
        ax.set_ylabel(_LABELS[channel])
        ax.grid(alpha=0.3)
    axes[0, 0].legend(loc="upper right", fontsize=8, ncol=min(4, len(trajs)))
    axes[-1, 0].set_xlabel("t (s)")
    fig.tight_layout()
    return fig


def shade_phases(ax, tr: Trajectory) -> None:
    """Shade the rolling and transition intervals of `tr` on `ax`."""
    seen = set()
    for phase, t0, t1 in tr.phase_intervals():
        if phase in PHASE_COLOURS:
            ax.axvspan(t0, t1, color=PHASE_COLOURS[phase], alpha=0.25, lw=0,
                       label=None if phase in seen else phase)
            seen.add(phase)


def paper_figure_2(tr: Trajectory) -> Figure:
    """The paper's Fig. 2: contact angle q1 (solid) and pendulum angle q2 (dashed) vs t."""
    fig, ax = plt.subplots(figsize=(9, 4))
    ax.plot(*envelope(tr.t, np.degrees(tr.q1)), "-", lw=0.5, color="k", label="q1 (contact angle)")
    ax.plot(*envelope(tr.t, np.degrees(tr.q2)), "--", lw=1.2, color="C0", label="q2 (pendulum angle)")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("angle (deg)")
    ax.set_title(f"{tr.source}: contact angle and pendulum angle (paper Fig. 2)")
    ax.legend(loc="upper right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def paper_figure_3(trajs: Sequence[Trajectory]) -> Figure:
    """The paper's Fig. 3: the pendulum angle of every model."""
    styles = {"coulomb": "-", "dahl": "--", "friction-circle": "-.", "viscous": ":", "viscous-power": (0, (1, 3))}
    fig, ax = plt.subplots(figsize=(9, 4))
    for tr in trajs:
        ax.plot(*envelope(tr.t, np.degrees(tr.q2)), linestyle=styles.get(tr.source, "-"), lw=1.1, label=tr.source)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("pendulum angle q (deg)")
    ax.set_title("Pendulum motion with each friction model (paper Fig. 3)")
    ax.legend(loc="upper right", fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


#: The resolution of saved figures (dots per inch of matplotlib's figure size).
DPI = 110


def save(fig: Figure, path, dpi: int = DPI) -> None:
    """Write a PNG (to a temporary file, then renamed: never half-written) and close the figure."""
    from pathlib import Path

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
    try:
        fig.savefig(tmp, dpi=dpi)
        tmp.replace(path)
    finally:
        plt.close(fig)
