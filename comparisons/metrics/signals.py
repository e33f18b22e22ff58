"""What the metrics need from one trajectory on the common grid (`Signals`): its swing ends,
rolling phases, q1's fast part and frequency, the slow and the high part of N, the share of its
steps without contact and the energy dissipated."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

from analytic.case import Case
from analytic.equations.coulomb import mechanical_energy
from analytic.trajectory import Trajectory

from .events import SwingEnds, phase_runs, swing_ends
from .rest import rest_state
from .spin_down import spin_down
from .oscillation import (SLOW_CUTOFF_DIVISOR, contact_mode_frequency, fast_part, has_swing, high_part, mean_frequency,
                          pendulum_frequency, rolling_rock_bound, slow_part, swing_merge_window)


@dataclass(frozen=True)
class Signals:
    """What the metrics need from one trajectory on the common grid."""

    tr: Trajectory
    dt: float
    ends: SwingEnds
    rolling: np.ndarray  # raw rolling runs (start, end)
    rolling_merged: np.ndarray
    q1_fast: np.ndarray | None
    q1_frequency: float | None
    n_slow: np.ndarray  # slow part of N where the averaging window fits inside the run
    dissipated: np.ndarray
    touch_window: np.ndarray  # per swing end after the release: fast slip amplitude / slow slip rate, s
    q1_fast_rms: float | None = None  # RMS of q1's fast part while sliding, rad
    n_high_rms: float | None = None  # RMS of N's high part (above 4 f1), the filter's edge transients excluded, N
    contact_lost_share: float | None = None  # share of the steps without contact, 0..1 (None: not recorded)
    end: Mapping[str, Any] = field(default_factory=dict)  # `rest_state` (swinging) or `spin_down` (a balanced rotor)

    @property
    def has_q1(self) -> bool:
        return self.q1_fast is not None

    @property
    def motion_end(self) -> float:
        """Where the motion that the motion metrics compare ends, s: the rest of a swinging pendulum that comes
        to rest (from there its contact angle is wherever the stick held it, anywhere within the friction
        angle), the start of a spin-down's end game, else never (inf)."""
        if "at_rest" in self.end:
            return float(self.end["rest_time_s"]) if self.end["at_rest"] else math.inf
        stop = self.end.get("stop_time_s")
        return (float(self.tr.t[-1]) if stop is None else stop) - float(self.end["end_game_s"])

    @property
    def rest_time(self) -> float:
        """When a swinging pendulum comes to rest, s (inf if it does not, or for a spin-down)."""
        return float(self.end["rest_time_s"]) if self.end.get("at_rest") else math.inf


#: Rolling runs of fewer samples are below the grid's resolution (a label flicker, or an
#: engine's at-rest initial sample counted as sticking) and are not counted as phases.
MIN_PHASE_SAMPLES = 3


def pendulum_swing_ends(case: Case, t: np.ndarray, q2: np.ndarray, q2dot: np.ndarray, window_share: float = 1.0) -> SwingEnds:
    """The swing ends of a pendulum on `case`: q2' crossings within `window_share` x `swing_merge_window`
    merged, the rolling rocks of a held contact dropped (`rolling_rock_bound`); none for a balanced rotor
    (L = 0), whose q2' crosses zero only once it has stopped and rocks."""
    if not has_swing(case):
        return SwingEnds(np.zeros(0), np.zeros(0))
    return swing_ends(t, q2, q2dot, min_separation=window_share * swing_merge_window(case),
                      min_amplitude=rolling_rock_bound(case))


def touch_windows(case: Case, t: np.ndarray, slip: np.ndarray, phase: np.ndarray, ends: SwingEnds, dt: float) -> np.ndarray:
    """How long before the slow slip's zero the fast oscillation can first touch zero slip, per swing end, s.

    Near a swing end the slip is a slow ramp (rate s', from a line fit to the slow part
    over the sliding samples between T0/8 and T0/50 before the swing end) plus the fast
    mode (peak amplitude a of the fast part there); zero slip, the start of rolling, can
    first be reached anywhere up to a / |s'| before the ramp's own zero.
    """
    if len(ends) < 2 or not has_swing(case):
        return np.zeros(0)
    f1 = contact_mode_frequency(case)
    T0 = 2 * math.pi / pendulum_frequency(case)
    fast, slow = fast_part(slip, dt, f1), slow_part(slip, dt, f1)
    out = []
    for te in ends.t[1:]:
        a, b = np.searchsorted(t, [te - T0 / 8, te - T0 / 50])
        w = phase[a:b] == "sliding"
        if w.sum() < 10:
            continue
        rate = abs(np.polyfit(t[a:b][w] - te, slow[a:b][w], 1)[0])
        if rate > 0:
            out.append(float(np.max(np.abs(fast[a:b][w]))) / rate)
    return np.asarray(out)


def _trimmed(mask: np.ndarray, trim: int) -> np.ndarray:
    """`mask` with `trim` samples dropped at both ends of each run of True."""
    out = np.zeros(mask.size, dtype=bool)
    d = np.diff(np.concatenate([[0], mask.astype(int), [0]]))
    for a, b in zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)):
        if b - a > 2 * trim:
            out[a + trim : b - trim] = True
    return out


def inner_samples(t: np.ndarray, f1: float) -> np.ndarray:
    """Samples farther than two periods of the slow cut-off from either end (the filter's edge transients)."""
    edge = 2.0 * SLOW_CUTOFF_DIVISOR / f1
    inner = (t >= t[0] + edge) & (t <= t[-1] - edge)
    return inner if inner.any() else np.ones(t.size, dtype=bool)


def signals(case: Case, tr: Trajectory, event_tol: float) -> Signals:
    """Swing ends, rolling phases, q1's fast part and frequency, slow N and dissipated energy of `tr`
    (already on a uniform grid)."""
    dt = float(tr.t[1] - tr.t[0]) if len(tr) > 1 else 1.0
    f1 = contact_mode_frequency(case)
    ends = pendulum_swing_ends(case, tr.t, tr.q2, tr.q2dot)
    has_q1 = bool(np.all(np.isfinite(tr.q1)))
    q1_fast = fast_part(tr.q1, dt, f1) if has_q1 else None
    period = max(1, int(round(1 / (f1 * dt))))
    freq = q1_fast_rms = None
    sliding = tr.phase == "sliding"
    if has_q1:
        # away from the sliding intervals' ends by two periods of the slow cut-off: the low-pass rings
        # after q1's jump during each rolling phase (15 deg in 10 ms in the paper case)
        trim = int(math.ceil(2 * SLOW_CUTOFF_DIVISOR / (f1 * dt)))
        freq = mean_frequency(q1_fast, dt, sliding, min_length=20 * period, trim=trim)
        inner = _trimmed(sliding, trim)
        q1_fast_rms = float(np.sqrt(np.mean(q1_fast[inner] ** 2))) if inner.any() else None
    inner_t = inner_samples(tr.t, f1)
    n_slow = slow_part(tr.normal_force, dt, f1)[inner_t]
    n_high = high_part(tr.normal_force, dt, f1)[inner_t]
    contact = tr.contact_fraction
    lost = float(1.0 - np.mean(contact)) if contact.size and np.all(np.isfinite(contact)) else None
    touch = touch_windows(case, tr.t, tr.slip, tr.phase, ends, dt) if has_q1 else np.zeros(0)
    end = rest_state(case, tr) if has_swing(case) else spin_down(case, tr)
    return Signals(tr, dt, ends, phase_runs(tr.t, tr.phase, "rolling", min_samples=MIN_PHASE_SAMPLES),
                   phase_runs(tr.t, tr.phase, "rolling", merge_gap=event_tol, min_samples=MIN_PHASE_SAMPLES),
                   q1_fast, freq, n_slow, dissipated_energy(case, tr), touch, q1_fast_rms,
                   float(np.sqrt(np.mean(n_high**2))) if n_high.size else None, lost, end)



def dissipated_energy(case: Case, tr: Trajectory) -> np.ndarray:
    """D(t) = E(0) - E(t), J, with `analytic.equations.coulomb.mechanical_energy` (q1 = 0 where NaN)."""
    q1 = np.where(np.isnan(tr.q1), 0.0, tr.q1)
    q1d = np.where(np.isnan(tr.q1dot), 0.0, tr.q1dot)
    e = mechanical_energy(case, q1, tr.q2, q1d, tr.q2dot)
    return e[0] - e

