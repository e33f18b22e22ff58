"""The overlay a failed check leaves beside its baseline: baseline and obtained curves, and their difference
against the tube's height."""

from __future__ import annotations

from pathlib import Path

from analytic.case import Case

from .baseline import Baseline
from .curves import Curves
from .drift import DEG, _common_curves, _inner


def overlay_figure(base: Baseline, engine: str, new: Curves, ec, path: Path) -> None:
    """q2, its difference to the baseline with the tube's height, and the slow part of N; baseline vs obtained."""
    from .. import plotting  # matplotlib (~0.4 s) only for a check that drifted

    plt = plotting.plt
    old = base.curves(engine)
    t, b, n = _common_curves(old, new)
    tols = base.section(engine)["drift_tolerances"]
    fig, ax = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    ax[0].plot(t, b.q2 * DEG, lw=1.0, label="baseline")
    ax[0].plot(t, n.q2 * DEG, lw=0.8, ls="--", label="obtained")
    ax[0].set_ylabel("q2 (deg)")
    ax[0].legend(loc="upper right", fontsize=8)
    dy = tols["q2_curve"]["value"]
    ax[1].plot(t, (n.q2 - b.q2) * DEG, lw=0.8, color="C3", label="obtained - baseline")
    ax[1].axhspan(-dy, dy, color="C2", alpha=0.25, lw=0, label=f"tube height +-{dy:.3g} deg")
    ax[1].set_ylabel("q2 difference (deg)")
    ax[1].legend(loc="upper right", fontsize=8)
    dn = tols["normal_force_curve"]["value"]
    inner = _inner(t, Case.from_dict(base.section(engine)["aligned_case"]))
    ax[2].plot(t[inner], (n.normal_force_slow - b.normal_force_slow)[inner], lw=0.8, color="C3", label="obtained - baseline")
    ax[2].axhspan(-dn, dn, color="C2", alpha=0.25, lw=0, label=f"tube height +-{dn:.3g} N")
    ax[2].set_ylabel("N slow part difference (N)")
    ax[2].legend(loc="upper right", fontsize=8)
    ax[3].plot(t, b.normal_force, lw=0.3, color="0.7", label="N baseline (raw)")
    ax[3].plot(t, b.normal_force_slow, lw=1.0, label="N slow part, baseline")
    ax[3].plot(t, n.normal_force_slow, lw=0.8, ls="--", label="N slow part, obtained")
    ax[3].set_ylabel("N (N)")
    ax[3].set_xlabel("t (s)")
    ax[3].legend(loc="upper right", fontsize=8)
    for a in ax:
        a.grid(alpha=0.3)
    names = ", ".join(r.quantity for r in ec.drifted[:6]) + (" ..." if len(ec.drifted) > 6 else "")
    fig.suptitle(f"{engine}, baseline vs obtained ({ec.versions})\ndrift in {names}", fontsize=9)
    fig.tight_layout()
    plotting.save(fig, path)

