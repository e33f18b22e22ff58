"""Discrete features of a trajectory and how two trajectories' features are matched: swing ends,
phase runs (rolling), event times matched one to one, and a tolerance tube around a curve.

*Swing ends* are the zero crossings of q2' (located by linear interpolation of q2', q2 there by
cubic Hermite interpolation), chatter within a quarter of the small-oscillation period merged
into one; the release from rest counts as swing end 0.  Discrete modes are compared by event
times, not point by point: rolling phases closer than the event-time tolerance are merged, and
their start times are matched one to one.

>>> t = np.linspace(0.0, 10.0, 10001)
>>> ends = swing_ends(t, np.cos(np.pi * t), -np.pi * np.sin(np.pi * t), min_separation=0.25)
>>> np.round(ends.t, 6).tolist()[:4], np.round(ends.q2, 6).tolist()[:4]
([0.0, 1.0, 2.0, 3.0], [1.0, -1.0, 1.0, -1.0])
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable

import numpy as np


@dataclass(frozen=True)
class SwingEnds:
    """Swing ends: times (s) and signed q2 there (rad)."""

    t: np.ndarray
    q2: np.ndarray

    def __len__(self) -> int:
        return self.t.size


@dataclass(frozen=True)
class TubeResult:
    """Outcome of a tolerance-tube check (modelica csv-compare style).

    ``outside``: test points outside the tube; ``fraction``: that over all points;
    ``first_exit_t``: time of the first point outside (None if all inside);
    ``lower``/``upper``: the tube's bounds on the grid.
    """

    outside: int
    fraction: float
    first_exit_t: float | None
    lower: np.ndarray
    upper: np.ndarray


@dataclass(frozen=True)
class EventMatch:
    """One-to-one matching of two lists of event times within a tolerance."""

    pairs: list[tuple[float, float]]
    unmatched_reference: list[float]
    unmatched_test: list[float]

    @property
    def unmatched(self) -> int:
        return len(self.unmatched_reference) + len(self.unmatched_test)

    @property
    def worst_shift(self) -> float | None:
        return max((abs(b - a) for a, b in self.pairs), default=None)



def swing_ends(t: np.ndarray, q2: np.ndarray, q2dot: np.ndarray, min_separation: float = 0.0,
               min_amplitude: float = 0.0) -> SwingEnds:
    """Zero crossings of q2' located by linear interpolation; q2 there by cubic Hermite.

    A start at rest (q2'(t0) = 0) is swing end 0.  Crossings less than `min_separation`
    after the last kept one are chatter of the same swing end: the one with the largest
    |q2| is kept.  Then a swing end whose half swing (the change of q2 from the previous kept
    swing end) is below `min_amplitude` is dropped: once the contact holds, the pendulum rocks
    in rolling (a conservative oscillation that never ends), and those rocks are not swings
    (`comparisons.metrics.oscillation.rolling_rock_bound`).
    """
    t, q2, v = (np.asarray(a, dtype=float) for a in (t, q2, q2dot))
    if t.size < 2:
        return SwingEnds(np.zeros(0), np.zeros(0))
    i = np.flatnonzero((np.sign(v[:-1]) * np.sign(v[1:]) < 0) | ((v[1:] == 0) & (v[:-1] != 0)))
    h = t[i + 1] - t[i]
    u = np.where(v[i] != v[i + 1], v[i] / np.where(v[i] != v[i + 1], v[i] - v[i + 1], 1.0), 0.0)
    u = np.clip(u, 0.0, 1.0)
    h00, h10, h01, h11 = (1 + 2 * u) * (1 - u) ** 2, u * (1 - u) ** 2, u**2 * (3 - 2 * u), u**2 * (u - 1)
    te = t[i] + u * h
    qe = h00 * q2[i] + h10 * h * v[i] + h01 * q2[i + 1] + h11 * h * v[i + 1]
    if v[0] == 0:
        te, qe = np.concatenate([[t[0]], te]), np.concatenate([[q2[0]], qe])
    kt: list[float] = []
    kq: list[float] = []
    for a, b in zip(te, qe):
        if kt and a - kt[-1] < min_separation:
            if abs(b) > abs(kq[-1]):
                kq[-1] = b
                kt[-1] = a
            continue
        kt.append(a)
        kq.append(b)
    if min_amplitude > 0 and kt:
        at, aq = [kt[0]], [kq[0]]
        for a, b in zip(kt[1:], kq[1:]):
            if abs(b - aq[-1]) >= min_amplitude:
                at.append(a)
                aq.append(b)
        kt, kq = at, aq
    return SwingEnds(np.asarray(kt), np.asarray(kq))


def match_in_order(ref: SwingEnds, test: SwingEnds, max_shift: float) -> int:
    """How many swing ends match in order: the k-th of each, until a pair is more than
    `max_shift` apart or of opposite sign."""
    n = min(len(ref), len(test))
    for k in range(n):
        if abs(test.t[k] - ref.t[k]) > max_shift or (k and np.sign(test.q2[k]) != np.sign(ref.q2[k])):
            return k
    return n


def tube(t: np.ndarray, ref: np.ndarray, test: np.ndarray, dt_rel: float, dy_rel: float) -> TubeResult:
    """Tolerance tube around `ref` (modelica csv-compare, ``CurveCompare/TubeSize.cs``).

    A box of half-width dt_rel * (t span) in t and dy_rel * (ref's range) in y is swept
    along the reference (a constant reference has no range: dy_rel is then the height itself); the tube is the region it covers: on a uniform grid, the running
    max/min of `ref` over +-the half-width, widened by the box's height.  A small shift of a
    sharp feature then stays inside, where a pointwise error would not.

    >>> t = np.linspace(0, 1, 1001)
    >>> pulse = lambda t: np.exp(-((t - 0.5) / 0.05) ** 2)
    >>> tube(t, pulse(t), pulse(t - 0.004), dt_rel=0.005, dy_rel=0.001).outside
    0
    >>> tube(t, pulse(t), pulse(t - 0.004), dt_rel=0.001, dy_rel=0.001).first_exit_t  # first on the rising flank
    0.384
    """
    t, ref, test = (np.asarray(a, dtype=float) for a in (t, ref, test))
    dt = (t[-1] - t[0]) / max(t.size - 1, 1)
    half = int(math.ceil(dt_rel * (t[-1] - t[0]) / dt - 1e-9)) if dt > 0 else 0
    dy = dy_rel * (float(np.nanmax(ref) - np.nanmin(ref)) or 1.0)
    padded = np.concatenate([np.full(half, ref[0]), ref, np.full(half, ref[-1])])
    windows = np.lib.stride_tricks.sliding_window_view(padded, 2 * half + 1)
    upper = windows.max(axis=1) + dy
    lower = windows.min(axis=1) - dy
    out = ~((test >= lower) & (test <= upper))  # NaN counts as outside
    idx = np.flatnonzero(out)
    return TubeResult(int(idx.size), float(idx.size / max(t.size, 1)), float(t[idx[0]]) if idx.size else None, lower, upper)


def phase_runs(t: np.ndarray, phase: np.ndarray, which: str = "rolling", merge_gap: float = 0.0,
               min_samples: int = 1) -> np.ndarray:
    """(start, end) times of the runs of `phase == which`, gaps below `merge_gap` closed.

    A run's end is the first sample after it (its duration then counts whole samples).
    Runs of fewer than `min_samples` samples are dropped first (below the grid's resolution).

    >>> t = np.arange(10.0)
    >>> ph = np.array(list("srrsrsssrr"))
    >>> phase_runs(t, np.where(ph == "r", "rolling", "sliding")).tolist()
    [[1.0, 3.0], [4.0, 5.0], [8.0, 9.0]]
    >>> phase_runs(t, np.where(ph == "r", "rolling", "sliding"), merge_gap=1.5).tolist()
    [[1.0, 5.0], [8.0, 9.0]]
    """
    on = np.asarray(phase) == which
    if not on.any():
        return np.zeros((0, 2))
    d = np.diff(np.concatenate([[0], on.astype(int), [0]]))
    starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
    te = np.asarray(t, dtype=float)
    runs = [[te[a], te[min(b, te.size - 1)]] for a, b in zip(starts, ends) if b - a >= min_samples]
    if not runs:
        return np.zeros((0, 2))
    merged = [runs[0]]
    for a, b in runs[1:]:
        if a - merged[-1][1] < merge_gap:
            merged[-1][1] = b
        else:
            merged.append([a, b])
    return np.asarray(merged)


def match_events(ref: Iterable[float], test: Iterable[float], tol: float) -> EventMatch:
    """Pair event times one to one, closest pairs first, each pair within `tol`.

    >>> m = match_events([1.0, 2.0, 3.0], [1.01, 2.5, 3.02], tol=0.05)
    >>> m.pairs, m.unmatched_reference, m.unmatched_test
    ([(1.0, 1.01), (3.0, 3.02)], [2.0], [2.5])
    """
    r, s = np.asarray(list(ref), dtype=float), np.asarray(list(test), dtype=float)
    cand = sorted((abs(b - a), i, j) for i, a in enumerate(r) for j, b in enumerate(s) if abs(b - a) <= tol) if r.size * s.size < 4_000_000 else []
    used_r: set[int] = set()
    used_s: set[int] = set()
    pairs = []
    for _, i, j in cand:
        if i not in used_r and j not in used_s:
            used_r.add(i)
            used_s.add(j)
            pairs.append((float(r[i]), float(s[j])))
    pairs.sort()
    return EventMatch(pairs, [float(a) for i, a in enumerate(r) if i not in used_r],
                      [float(b) for j, b in enumerate(s) if j not in used_s])


def rolling_per_swing_end(ends_t: np.ndarray, runs: np.ndarray, t0: float) -> np.ndarray:
    """Rolling time (s) of each swing end after the release: `rolling_time_near` over every swing end,
    the release's own window left out where the motion starts at rest (swing end 0 at `t0`): a roll at
    the release belongs to the release, not to the first swing.  The report's claims, the sweeps and
    the notebooks all count "rolling per swing end" this way."""
    per = rolling_time_near(ends_t, runs)
    return per[1:] if ends_t.size and ends_t[0] == t0 else per


def rolling_time_near(ref_ends: np.ndarray, runs: np.ndarray) -> np.ndarray:
    """Rolling time (s) of `runs` assigned to each swing end: the overlap of every run with
    the window between the midpoints to the neighbouring swing ends."""
    if ref_ends.size == 0:
        return np.zeros(0)
    edges = np.concatenate([[-np.inf], 0.5 * (ref_ends[1:] + ref_ends[:-1]), [np.inf]])
    out = np.zeros(ref_ends.size)
    for a, b in runs:
        for k in range(ref_ends.size):
            lo, hi = max(a, edges[k]), min(b, edges[k + 1])
            if hi > lo:
                out[k] += hi - lo
    return out

