"""A one-line summary of a trajectory's motion, without a reference: its decay, swing ends,
rolling and chatter frequency (the sweep's table and the paper's closing claim)."""

from __future__ import annotations

from typing import Any

import numpy as np

from analytic.case import Case
from analytic.trajectory import Trajectory

from .events import phase_runs, rolling_per_swing_end
from .grids import sampling_step
from .oscillation import contact_mode_frequency, fast_part, mean_frequency
from .signals import pendulum_swing_ends


def motion_summary(case: Case, tr: Trajectory) -> dict[str, Any]:
    """Final amplitude, mean loss per half swing, swing ends, rolling phases and time (total and
    per swing end, the release excluded) and q1's mean frequency while sliding."""
    ends = pendulum_swing_ends(case, tr.t, tr.q2, tr.q2dot, window_share=0.5)
    amp = np.abs(ends.q2)
    runs = phase_runs(tr.t, tr.phase, "rolling")
    per_end = rolling_per_swing_end(ends.t, runs, float(tr.t[0]))
    freq = None
    if np.all(np.isfinite(tr.q1)):
        dt = sampling_step(tr)
        f1 = contact_mode_frequency(case)
        if f1 < 0.5 / dt:
            grid = np.arange(int(tr.t[-1] / dt) + 1) * dt
            even = tr.resample(grid)
            freq = mean_frequency(fast_part(even.q1, dt, f1), dt, mask=even.phase == "sliding", trim=int(2 / (f1 * dt)) + 1)
    return {
        "final_amplitude_deg": float(np.degrees(amp[-1])) if amp.size else None,
        "mean_loss_per_half_swing_deg": float(np.degrees(np.mean(-np.diff(amp)))) if amp.size > 1 else None,
        "swing_ends": int(len(ends)),
        "rolling_phases": int(len(runs)),
        "total_rolling_s": float(np.sum(runs[:, 1] - runs[:, 0])) if len(runs) else 0.0,
        "mean_rolling_per_swing_end_ms": float(1e3 * np.mean(per_end)) if per_end.size else None,
        "q1_frequency_hz": freq,
    }
