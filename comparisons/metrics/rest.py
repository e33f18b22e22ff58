"""The end of motion: when a pendulum comes to rest, where, and whether it stays (without phase labels,
which engines set by their own thresholds)."""

from __future__ import annotations

from typing import Any

import numpy as np

from analytic.case import Case
from analytic.trajectory import Trajectory

from .oscillation import rolling_period, rolling_rock_bound


def rest_state(case: Case, tr: Trajectory) -> dict[str, Any]:
    """When the motion ends and where.

    q2_final = mean q2 over the last rolling period T_r (`rolling_period`); the rest time is the first
    time after which |q2 - q2_final| <= A for good, A = `rolling_rock_bound` (a held contact rocks in
    rolling by at most A peak to peak: inside the band with a factor 2); at rest only if at least 2 T_r
    remain.  Creep: the trend of q2 over the hold (a line fitted from t_rest + T_r to the end, times that
    span): zero for a contact that holds (rolling is conservative), the journal's drift for one that creeps.
    """
    band, Tr = rolling_rock_bound(case), rolling_period(case)
    t, q2 = tr.t, tr.q2
    tail = t >= t[-1] - Tr
    qf = float(np.mean(q2[tail]))
    far = np.flatnonzero(np.abs(q2 - qf) > band)
    t_rest = float(t[0]) if not far.size else (float(t[far[-1] + 1]) if far[-1] + 1 < t.size else None)
    out: dict[str, Any] = {"at_rest": False, "rest_time_s": None, "final_angle_rad": qf, "creep_rad": None,
                           "rock_peak_to_peak_rad": float(np.ptp(q2[tail])), "band_rad": band}
    if t_rest is not None and t[-1] - t_rest >= 2 * Tr:
        k = t >= t_rest + Tr
        out.update(at_rest=True, rest_time_s=t_rest,
                   creep_rad=float(np.polyfit(t[k], q2[k], 1)[0]) * float(t[-1] - t_rest - Tr))
    return out
