"""Trajectories on one uniform time grid, so that two of them can be compared sample by sample."""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Sequence

import numpy as np

from analytic.trajectory import Trajectory


def sampling_step(tr: Trajectory) -> float:
    """Median spacing of the distinct sample times, s."""
    d = np.diff(np.unique(tr.t))
    return float(np.median(d)) if d.size else math.inf


def common_grid(trajs: Sequence[Trajectory], dt: float | None = None, f_max: float | None = None) -> np.ndarray:
    """One uniform grid over the time span all `trajs` share.

    `dt` defaults to the finest sampling step among them, so no trajectory is decimated.
    With `f_max` (the fastest mode that matters, Hz) a grid coarser than 1/(8 f_max) is
    refused: 8 samples per period keep a resampled oscillation from aliasing or losing
    more than a few % of its amplitude to linear interpolation.

    >>> z = np.zeros(11)
    >>> tr = Trajectory(t=np.linspace(0, 1, 11), q1=z, q2=z, q1dot=z, q2dot=z, normal_force=z, slip=z,
    ...                 phase=np.full(11, "sliding"))
    >>> common_grid([tr]).size
    11
    """
    if not trajs:
        raise ValueError("common_grid: no trajectories")
    t0 = max(float(tr.t[0]) for tr in trajs)
    t1 = min(float(tr.t[-1]) for tr in trajs)
    step = min(sampling_step(tr) for tr in trajs) if dt is None else float(dt)
    if not (math.isfinite(step) and step > 0 and t1 > t0):
        raise ValueError(f"common_grid: no common time span (from {t0:g} s to {t1:g} s, step {step:g} s)")
    if f_max is not None and step > 1.0 / (8.0 * f_max):
        raise ValueError(f"common_grid: step {step:g} s aliases the {f_max:.4g} Hz mode; use at most {1 / (8 * f_max):.3g} s")
    n = int(math.floor((t1 - t0) / step + 1e-9))
    return t0 + np.arange(n + 1) * step


def on_grid(trajs: Sequence[Trajectory], grid: np.ndarray) -> list[Trajectory]:
    """Every trajectory resampled on `grid`, within its own phase segments (`Trajectory.resample`).

    One already sampled on that grid, to the round-off of the grid's construction (within 1e-6 of a
    step), keeps its samples (put on the grid's times): resampling it would move every sample next to
    a phase change into the neighbouring segment, extrapolating it by a whole sample.
    """
    step = float(grid[1] - grid[0]) if grid.size > 1 else 0.0
    out = []
    for tr in trajs:
        if len(tr) == grid.size and np.max(np.abs(tr.t - grid)) <= 1e-6 * step:
            out.append(tr if np.array_equal(tr.t, grid) else replace(tr, t=grid.copy()))
        else:
            out.append(tr.resample(grid))
    return out

