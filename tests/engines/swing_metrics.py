"""Measures of a pendulum trajectory shared by the engine tests and benchmarks.

A *half swing* runs between two successive zero crossings of q2; its swing end is the
sample of largest |q2|.  The stretch before the first crossing (the release) and the
one after the last (cut by t_end) are not half swings.

>>> import numpy as np
>>> from analytic.trajectory import Trajectory
>>> t = np.linspace(0, 3, 3001)
>>> q2 = np.cos(np.pi * t) * (1 - 0.1 * t)
>>> z = np.zeros_like(t)
>>> tr = Trajectory(t, z, q2, z, z, z + 1, z, np.full(t.size, "sliding"), {})
>>> np.round(swing_ends(tr)[1], 2)
array([-51.6 ,  45.87])
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from analytic.case import Case
from analytic.trajectory import Trajectory


def runs_against_reference(runs: Mapping[str, tuple[Any, Mapping[str, Any]]], case: Case,
                           t_end: float) -> dict[str, tuple[Trajectory, Trajectory]]:
    """{key: (engine trajectory, Coulomb reference on the engine's aligned case)} for
    ``runs = {key: (engine, overrides)}``; runs with the same aligned case share one reference."""
    from analytic.runners import coulomb as coulomb_run

    refs: dict[tuple, Trajectory] = {}
    out = {}
    for key, (engine, overrides) in runs.items():
        aligned = engine.aligned_case(case, **overrides)
        physics = tuple(sorted(aligned.physical().items()))
        if physics not in refs:
            refs[physics] = coulomb_run.simulate(aligned, t_end)
        out[key] = engine.simulate(case, t_end, **overrides), refs[physics]
    return out


def half_swings(tr: Trajectory) -> list[tuple[int, int]]:
    """Sample index ranges [a, b) of the half swings."""
    s = np.signbit(tr.q2)
    cross = np.flatnonzero(s[1:] != s[:-1]) + 1
    return list(zip(cross[:-1], cross[1:]))


def swing_ends(tr: Trajectory) -> tuple[np.ndarray, np.ndarray]:
    """Times (s) and values of q2 (deg) at the swing ends."""
    idx = np.array([a + np.argmax(np.abs(tr.q2[a:b])) for a, b in half_swings(tr)], dtype=int)
    return tr.t[idx], np.degrees(tr.q2[idx])


def amplitude_errors(tr: Trajectory, ref: Trajectory) -> np.ndarray:
    """|q2| at each swing end minus the reference's (deg), over the half swings both have."""
    a, b = np.abs(swing_ends(tr)[1]), np.abs(swing_ends(ref)[1])
    n = min(a.size, b.size)
    return a[:n] - b[:n]


def stick_spells(tr: Trajectory) -> list[tuple[float, float]]:
    """(first, last) sample time of every run of ``rolling`` samples."""
    rolling = tr.phase == "rolling"
    bounds = np.concatenate([[0], np.flatnonzero(rolling[1:] != rolling[:-1]) + 1, [len(tr)]])
    return [(tr.t[a], tr.t[b - 1]) for a, b in zip(bounds[:-1], bounds[1:]) if rolling[a]]


def sticking_at_swing_ends(tr: Trajectory, window: float = 0.005, min_spell: float = 0.002) -> np.ndarray:
    """Per half swing: whether a stick spell, ``rolling`` for at least `min_spell` s, overlaps
    [t_k - window, t_k + window] around its swing end t_k.

    `window`: the reference's stick spells start from 4.5 ms before to 1.1 ms after the swing
    end (paper case, 10 s) and last 7.7-14.7 ms.  `min_spell` tells a stick from a sliding
    contact passing through zero slip: near a swing end the slip changes at r q2'' = 0.2-0.35
    m/s^2 or faster (the q1 chatter adds to it), so it stays within the widest rolling band
    of the engines, |slip| < 1.27e-4 m/s (Exudyn's), for at most 2 x 1.27e-4 / 0.2 s = 1.3 ms.
    """
    spells = [(a, b) for a, b in stick_spells(tr) if b - a >= min_spell]
    return np.array([any(b >= te - window and a <= te + window for a, b in spells) for te in swing_ends(tr)[0]], dtype=bool)


def sliding_q1_frequencies(tr: Trajectory, min_duration: float = 0.1) -> np.ndarray:
    """Oscillation frequency of q1 (Hz) in each sliding stretch of at least `min_duration` s.

    The slow part (q1 follows the swing) is removed by a degree-5 polynomial fit; the
    rest is counted by its zero crossings (two per period).
    """
    sliding = tr.phase == "sliding"
    edges = np.flatnonzero(sliding[1:] != sliding[:-1]) + 1
    bounds = np.concatenate([[0], edges, [len(tr)]])
    out = []
    for a, b in zip(bounds[:-1], bounds[1:]):
        t, q = tr.t[a:b], tr.q1[a:b]
        if not sliding[a] or t[-1] - t[0] < min_duration:
            continue
        fast = q - np.polyval(np.polyfit(t - t[0], q, 5), t - t[0])
        crossings = np.count_nonzero(np.signbit(fast[1:]) != np.signbit(fast[:-1]))
        out.append(crossings / 2 / (t[-1] - t[0]))
    return np.array(out)


def _moving_average(tr: Trajectory, q: np.ndarray, window: float) -> np.ndarray:
    """`q` averaged over `window` s of uniform samples ("valid" part: window/2 shorter at each end)."""
    n = max(1, int(round(window / (tr.t[1] - tr.t[0]))))
    return np.convolve(q, np.ones(n) / n, mode="valid")


def slow_q1_error(tr: Trajectory, ref: Trajectory, window: float = 0.02) -> float:
    """RMS difference (deg) of q1 averaged over `window` s (the chatter removed), on tr's samples."""
    a = _moving_average(tr, tr.q1, window)
    b = _moving_average(tr, ref.resample(tr.t).q1, window)
    return float(np.degrees(np.sqrt(np.mean((a - b) ** 2))))


def chatter_rms(tr: Trajectory, window: float = 0.02) -> float:
    """RMS (deg) of q1 minus its `window` s average: the size of the contact-angle chatter.
    `tr` must be uniformly sampled (``tr.resample`` a reference first)."""
    slow = _moving_average(tr, tr.q1, window)
    k = (tr.q1.size - slow.size) // 2
    return float(np.degrees(np.sqrt(np.mean((tr.q1[k:k + slow.size] - slow) ** 2))))
