"""Discrepancy metrics: small pure functions on `Trajectory` objects and arrays.

A comparison puts a model's trajectory and its reference on one uniform grid
(`common_grid`, `on_grid`) and computes the metrics of `CATALOGUE`, each a `Metric`
with a name, unit, value, tolerance, verdict and definition.  Tolerances come from
`derive_tolerances`: the swing-end amplitude tolerance (0.1 deg, the project's
requirement for engines) is the one given number, and every other default follows from
it and from the case, with the derivation written next to it (and in the report).  A
case file's ``[tolerances]`` table overrides any of them (``comparisons.units.load_tolerances``).

Conventions (all documented per metric in `CATALOGUE`):

* angles in deg, times in s, forces in N, energies in J, relative errors in %;
* *swing ends* are the zero crossings of q2' (located by linear interpolation of q2',
  q2 there by cubic Hermite interpolation), chatter within a quarter of the small-oscillation
  period merged into one; the release from rest counts as swing end 0;
* the *slow part* of a signal is the signal low-passed well below the contact-angle mode
  (`contact_mode_frequency` f1, cut-off f1/5, `slow_part`); the *fast part* is the rest;
* discrete modes are compared by event times, not point by point: rolling phases closer
  than the event-time tolerance are merged, and their start times are matched one to one.

>>> t = np.linspace(0.0, 10.0, 10001)
>>> ends = swing_ends(t, np.cos(np.pi * t), -np.pi * np.sin(np.pi * t), min_separation=0.25)
>>> np.round(ends.t, 6).tolist()[:4], np.round(ends.q2, 6).tolist()[:4]
([0.0, 1.0, 2.0, 3.0], [1.0, -1.0, 1.0, -1.0])
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from analytic.case import Case
from analytic.equations.coulomb import mechanical_energy
from analytic.trajectory import Trajectory, json_ready

DEG = 180.0 / math.pi
#: The one given tolerance: engines must match the aligned reference's swing-end amplitudes
#: within 0.1 deg (issue 4).  Every other default tolerance is derived from it.
SWING_AMPLITUDE_TOLERANCE_DEG = 0.1
#: q1's dominant sliding frequency: 2 % (derivation in `derive_tolerances`).
FREQUENCY_TOLERANCE_PERCENT = 2.0
#: q1's fast-part RMS: 50 % (derivation in `derive_tolerances`).
FAST_AMPLITUDE_TOLERANCE_PERCENT = 50.0


# --------------------------------------------------------------------------- types
@dataclass(frozen=True)
class Metric:
    """One discrepancy between a model and its reference.

    ``value`` is None when the metric does not apply (``note`` says why); ``tolerance``
    None means informational (``passed`` is then None).  ``passed`` is
    ``abs(value) <= tolerance``.  ``detail`` holds the numbers behind the value (per-swing
    lists, both sides of a difference).
    """

    name: str
    unit: str
    value: float | None
    tolerance: float | None
    passed: bool | None
    definition: str
    detail: Mapping[str, Any] = field(default_factory=dict)
    note: str = ""

    def to_dict(self) -> dict[str, Any]:
        return {"unit": self.unit, "value": self.value, "tolerance": self.tolerance, "passed": self.passed,
                "definition": self.definition, "detail": dict(self.detail), "note": self.note}


@dataclass(frozen=True)
class MetricSpec:
    """A metric's name, unit, group (report section) and definition."""

    name: str
    unit: str
    group: str
    definition: str


@dataclass(frozen=True)
class Tolerance:
    """A tolerance with where it comes from (``default`` or ``case file``) and why."""

    value: float | None
    derivation: str
    source: str = "default"

    def to_dict(self) -> dict[str, Any]:
        return {"value": self.value, "derivation": self.derivation, "source": self.source}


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


_S = MetricSpec
#: Every metric, in report order.  Definitions are the documentation (also in the report).
CATALOGUE: dict[str, MetricSpec] = {s.name: s for s in (
    _S("q2_rms_error", "deg", "q2", "RMS over the common grid of q2 - q2_ref"),
    _S("q2_max_error", "deg", "q2", "largest |q2 - q2_ref| over the common grid"),
    _S("q2_tube_outside", "%", "q2",
       "share of grid points where q2 leaves the tolerance tube around q2_ref (csv-compare style: a box of "
       "half-width swing_time tolerance in t and swing_amplitude tolerance in q2 swept along q2_ref)"),
    _S("swing_end_count_difference", "count", "q2",
       "number of swing ends (q2' = 0, release included) minus the reference's; swing ends are matched in order "
       "and a pair more than a quarter period apart ends the matching"),
    _S("swing_amplitude_error", "deg", "q2",
       "worst over matched swing ends k of |q2(t_k)| - |q2_ref(t_ref,k)| (per swing in detail)"),
    _S("swing_time_error", "s", "q2", "worst over matched swing ends of t_k - t_ref,k (phase drift)"),
    _S("amplitude_loss_error", "deg", "q2",
       "worst over half swings of loss_k - loss_ref,k, loss_k = |q2(t_k)| - |q2(t_k+1)| (amplitude lost per half swing)"),
    _S("amplitude_loss_mean_error", "%", "q2", "mean loss per half swing relative to the reference's mean loss, minus 100 %"),
    _S("q1_rms_difference", "deg", "q1", "RMS over the common grid of q1 - q1_ref (two-angle models only)"),
    _S("q1_sliding_frequency_error", "%", "q1",
       "dominant frequency of q1's fast part while sliding (its mean frequency: upward zero crossings per second over "
       "the sliding intervals, 10/f1 trimmed at each end; the mode's frequency follows the load, a chirp), relative to "
       "the reference's, minus 100 %"),
    _S("q1_fast_amplitude_error", "%", "q1",
       "RMS of q1's fast part while sliding (the high-frequency chatter of Fig. 2; sliding intervals trimmed as above), "
       "relative to the reference's, minus 100 %"),
    _S("q1_range_error", "deg", "q1", "(max q1 - min q1) minus the reference's"),
    _S("rolling_phase_count_difference", "count", "contact",
       "number of rolling (sticking) phases minus the reference's, phases less than the event-time tolerance apart merged"),
    _S("rolling_time_total_error", "s", "contact", "total time spent rolling minus the reference's"),
    _S("rolling_time_per_swing_end_error", "s", "contact",
       "worst over the reference's swing ends of the rolling time near that swing end (between the midpoints to the "
       "neighbouring swing ends) minus the reference's"),
    _S("rolling_start_unmatched", "count", "contact",
       "rolling-phase start times (merged phases) without a partner within the event-time tolerance, in either "
       "trajectory (one-to-one matching, closest pairs first)"),
    _S("rolling_start_time_error", "s", "contact", "worst |t - t_ref| over matched rolling-phase starts"),
    _S("normal_force_range_error", "N", "normal force",
       "largest difference of the extremes (max and min) of N's slow part to the reference's, the filter's edge "
       "transients excluded; the raw ranges, dominated by the fast mode and the release transient, in detail"),
    _S("energy_dissipated_error", "J", "energy",
       "largest |D(t) - D_ref(t)|, D(t) = E(0) - E(t) the mechanical energy dissipated so far (T + V of the "
       "2-DOF pendulum; q1 = 0 for one-angle models)"),
)}
UNITS = {name: spec.unit for name, spec in CATALOGUE.items()}


# --------------------------------------------------------------------------- case constants
def pendulum_frequency(case: Case) -> float:
    """Small-oscillation angular frequency of the pendulum, sqrt(m g L / (m L^2 + J)), rad/s."""
    return math.sqrt(case.mass * case.gravity * case.arm_length / case.pivot_inertia)


def contact_mode_frequency(case: Case) -> float:
    """Frequency of the contact-angle (q1) oscillation while sliding, Hz.

    q1 is a pendulum of length R - r whose bob is the journal centre, with q2 free:
    f1 = sqrt(g (m L^2 + J) / ((R - r) J)) / 2 pi (236 Hz in the paper case).
    """
    return math.sqrt(case.gravity * case.pivot_inertia / (case.clearance * case.centroidal_inertia)) / (2 * math.pi)


# --------------------------------------------------------------------------- grids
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
    """Every trajectory resampled on `grid`, within its own phase segments (`Trajectory.resample`);
    one already sampled on exactly that grid is returned as it is."""
    return [tr if len(tr) == grid.size and np.array_equal(tr.t, grid) else tr.resample(grid) for tr in trajs]


# --------------------------------------------------------------------------- signals
#: The slow part keeps frequencies below f1 / SLOW_CUTOFF_DIVISOR.  The contact mode's
#: frequency follows the load (f ~ sqrt(N), N swinging by a factor 2 per half swing: 200 to
#: 290 Hz in the paper case), so a fixed one-period average leaves a residue; the response
#: of a 4th-order Butterworth run forwards and backwards, |H|^2 = 1 / (1 + (f/fc)^8) at
#: fc = f1/5, damps 200 Hz by 1e-5 and passes the pendulum's few Hz unchanged.
SLOW_CUTOFF_DIVISOR = 5.0


def slow_part(y: np.ndarray, dt: float, frequency: float) -> np.ndarray:
    """`y` low-passed well below `frequency`: zero-phase, |H|^2 = 1 / (1 + (f / fc)^8), fc = frequency / 5.

    Applied in the frequency domain (numpy's FFT: filtfilt's steady-state response of a
    4th-order Butterworth) after odd reflection of three cut-off periods at each end.

    >>> t = np.arange(0, 1, 1e-4)
    >>> y = t + 0.1 * np.sin(2 * np.pi * 230 * t)
    >>> float(np.max(np.abs(slow_part(y, 1e-4, 230.0) - t)[1000:-1000])) < 1e-4
    True
    """
    y = np.asarray(y, dtype=float)
    fc = frequency / SLOW_CUTOFF_DIVISOR
    if y.size < 16 or fc >= 0.5 / dt or not np.all(np.isfinite(y)):
        return y.copy()
    pad = min(y.size - 1, int(math.ceil(3.0 / (fc * dt))))
    ext = np.concatenate([2 * y[0] - y[pad:0:-1], y, 2 * y[-1] - y[-2 : -pad - 2 : -1]])
    n = 1 << int(math.ceil(math.log2(ext.size)))
    f = np.fft.rfftfreq(n, dt)
    out = np.fft.irfft(np.fft.rfft(ext, n) / (1.0 + (f / fc) ** 8), n)
    return out[pad : pad + y.size]


def fast_part(y: np.ndarray, dt: float, frequency: float) -> np.ndarray:
    """`y` minus its `slow_part`."""
    return np.asarray(y, dtype=float) - slow_part(y, dt, frequency)


def mean_frequency(y: np.ndarray, dt: float, mask: np.ndarray | None = None, min_length: int = 64, trim: int = 0,
                   hysteresis: float = 0.2) -> float | None:
    """Mean frequency (Hz) of an oscillation `y` about zero: upward crossings per second, over the runs of `mask`.

    A crossing counts when `y` rises from below -h to above +h, h = `hysteresis` x the
    RMS of `y` over the runs (noise cannot add crossings).  Runs shorter than `min_length`
    samples after dropping `trim` at each end are skipped.  Unlike a spectral peak, this
    stays well defined for a chirp (the contact mode's frequency follows the load).

    >>> t = np.arange(0, 1, 1e-4)
    >>> round(mean_frequency(np.sin(2 * np.pi * 230.0 * t), 1e-4), 1)
    230.0
    """
    y = np.asarray(y, dtype=float)
    mask = np.ones(y.size, dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
    d = np.diff(np.concatenate([[0], mask.astype(int), [0]]))
    runs = [(a + trim, b - trim) for a, b in zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)) if b - a - 2 * trim >= min_length]
    runs = [(a, b) for a, b in runs if np.all(np.isfinite(y[a:b]))]
    if not runs:
        return None
    rms = math.sqrt(sum(float(np.sum(y[a:b] ** 2)) for a, b in runs) / sum(b - a for a, b in runs))
    h = hysteresis * rms
    if h <= 0:
        return None
    cycles, time_ = 0.0, 0.0
    for a, b in runs:
        seg = y[a:b]
        state = np.where(seg > h, 1, np.where(seg < -h, -1, 0))
        nz = state[state != 0]
        ups = np.flatnonzero((nz[1:] == 1) & (nz[:-1] == -1))
        if ups.size >= 2:  # whole cycles between the first and the last upward crossing
            idx = np.flatnonzero(state != 0)[ups + 1]
            cycles += ups.size - 1
            time_ += (idx[-1] - idx[0]) * dt
    return float(cycles / time_) if time_ > 0 else None


def swing_ends(t: np.ndarray, q2: np.ndarray, q2dot: np.ndarray, min_separation: float = 0.0) -> SwingEnds:
    """Zero crossings of q2' located by linear interpolation; q2 there by cubic Hermite.

    A start at rest (q2'(t0) = 0) is swing end 0.  Crossings less than `min_separation`
    after the last kept one are chatter of the same swing end: the one with the largest
    |q2| is kept.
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
    along the reference; the tube is the region it covers: on a uniform grid, the running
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
    dy = dy_rel * float(np.nanmax(ref) - np.nanmin(ref))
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


def dominant_frequency(y: np.ndarray, dt: float, mask: np.ndarray | None = None, min_length: int = 64,
                       f_min: float = 0.0, trim: int = 0) -> float | None:
    """Peak frequency (Hz) of the summed Hann-windowed spectra of the runs of `mask`.

    Each run of consecutive True samples at least `min_length` long (after dropping
    `trim` samples at each end, where events leave transients) is de-meaned, windowed
    and zero-padded to a common length; the peak above `f_min` is refined by a parabola
    through the log power.  None if no run is long enough.

    >>> t = np.arange(0, 1, 1e-4)
    >>> round(dominant_frequency(np.sin(2 * np.pi * 230.0 * t), 1e-4), 2)
    230.0
    """
    y = np.asarray(y, dtype=float)
    mask = np.ones(y.size, dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
    d = np.diff(np.concatenate([[0], mask.astype(int), [0]]))
    runs = [(a + trim, b - trim) for a, b in zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)) if b - a - 2 * trim >= min_length]
    runs = [(a, b) for a, b in runs if np.all(np.isfinite(y[a:b]))]
    if not runs:
        return None
    longest = max(b - a for a, b in runs)
    nfft = 1 << int(math.ceil(math.log2(max(8 * longest, 1024))))
    power = np.zeros(nfft // 2 + 1)
    for a, b in runs:
        seg = y[a:b] - np.mean(y[a:b])
        power += np.abs(np.fft.rfft(seg * np.hanning(seg.size), nfft)) ** 2
    freqs = np.fft.rfftfreq(nfft, dt)
    power[freqs < f_min] = 0.0
    k = int(np.argmax(power))
    if power[k] <= 0:
        return None
    if 0 < k < power.size - 1 and power[k - 1] > 0 and power[k + 1] > 0:
        a, b, c = np.log(power[k - 1 : k + 2])
        shift = 0.5 * (a - c) / (a - 2 * b + c) if (a - 2 * b + c) != 0 else 0.0
        return float(freqs[k] + shift * (freqs[1] - freqs[0]))
    return float(freqs[k])


def dissipated_energy(case: Case, tr: Trajectory) -> np.ndarray:
    """D(t) = E(0) - E(t), J, with `analytic.equations.coulomb.mechanical_energy` (q1 = 0 where NaN)."""
    q1 = np.where(np.isnan(tr.q1), 0.0, tr.q1)
    q1d = np.where(np.isnan(tr.q1dot), 0.0, tr.q1dot)
    e = mechanical_energy(case, q1, tr.q2, q1d, tr.q2dot)
    return e[0] - e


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


# --------------------------------------------------------------------------- per-trajectory signals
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

    @property
    def has_q1(self) -> bool:
        return self.q1_fast is not None


#: Rolling runs of fewer samples are below the grid's resolution (a label flicker, or an
#: engine's at-rest initial sample counted as sticking) and are not counted as phases.
MIN_PHASE_SAMPLES = 3


def touch_windows(case: Case, t: np.ndarray, slip: np.ndarray, phase: np.ndarray, ends: SwingEnds, dt: float) -> np.ndarray:
    """How long before the slow slip's zero the fast oscillation can first touch zero slip, per swing end, s.

    Near a swing end the slip is a slow ramp (rate s', from a line fit to the slow part
    over the sliding samples between T0/8 and T0/50 before the swing end) plus the fast
    mode (peak amplitude a of the fast part there); zero slip, the start of rolling, can
    first be reached anywhere up to a / |s'| before the ramp's own zero.
    """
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


def _inner(t: np.ndarray, f1: float) -> np.ndarray:
    """Samples farther than two periods of the slow cut-off from either end (the filter's edge transients)."""
    edge = 2.0 * SLOW_CUTOFF_DIVISOR / f1
    inner = (t >= t[0] + edge) & (t <= t[-1] - edge)
    return inner if inner.any() else np.ones(t.size, dtype=bool)


def signals(case: Case, tr: Trajectory, event_tol: float) -> Signals:
    """Swing ends, rolling phases, q1's fast part and frequency, slow N and dissipated energy of `tr`
    (already on a uniform grid)."""
    dt = float(tr.t[1] - tr.t[0]) if len(tr) > 1 else 1.0
    f1 = contact_mode_frequency(case)
    quarter = 0.5 * math.pi / pendulum_frequency(case)
    ends = swing_ends(tr.t, tr.q2, tr.q2dot, min_separation=quarter)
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
    n_slow = slow_part(tr.normal_force, dt, f1)[_inner(tr.t, f1)]
    touch = touch_windows(case, tr.t, tr.slip, tr.phase, ends, dt) if has_q1 else np.zeros(0)
    return Signals(tr, dt, ends, phase_runs(tr.t, tr.phase, "rolling", min_samples=MIN_PHASE_SAMPLES),
                   phase_runs(tr.t, tr.phase, "rolling", merge_gap=event_tol, min_samples=MIN_PHASE_SAMPLES),
                   q1_fast, freq, n_slow, dissipated_energy(case, tr), touch, q1_fast_rms)


# --------------------------------------------------------------------------- tolerances
def derive_tolerances(case: Case, ref: Signals, kind: str = "engine",
                      overrides: Mapping[str, float] | None = None) -> dict[str, Tolerance]:
    """Default tolerances of every metric for a pair whose reference is `ref`, then `overrides`.

    ``kind="engine"``: an engine against the reference run on the engine's aligned case.
    Every default follows from dA = 0.1 deg, the swing-end amplitude requirement (or the
    case file's ``swing_amplitude_error``); the derivation is part of each `Tolerance`.
    ``kind="model"``: one of the paper's other friction laws against Coulomb: different
    physics, so no default tolerance (informational; the paper's claims table judges
    them), unless the case file declares ``[tolerances.<model>]``.
    """
    overrides = dict(overrides or {})
    src = {k: "case file" for k in overrides}
    if kind != "engine":
        out = {name: Tolerance(None, "different friction law: informational (see the claims table); "
                                     "declare [tolerances.<model>] in the case file to check it") for name in CATALOGUE}
        out.update({k: Tolerance(v, "from the case file", "case file") for k, v in overrides.items()})
        return out
    dA = overrides.get("swing_amplitude_error", SWING_AMPLITUDE_TOLERANCE_DEG) / DEG  # rad
    w0 = pendulum_frequency(case)
    T0 = 2 * math.pi / w0
    f1 = contact_mode_frequency(case)
    A = np.abs(ref.ends.q2)
    A0 = float(A[0]) if A.size else abs(case.q2_initial)
    sum_a = float(np.sum(A[:-1])) if A.size > 1 else A0
    dt_swing = max(ref.dt, T0 * dA * sum_a / 16.0)
    if "swing_time_error" in overrides:
        dt_swing = overrides["swing_time_error"]
    touch = float(np.max(ref.touch_window)) if ref.touch_window.size else 1.0 / f1
    dt_event = dt_swing + touch
    if "rolling_start_time_error" in overrides:
        dt_event = overrides["rolling_start_time_error"]
    q2_max = dA + w0 * A0 * dt_swing
    if "q2_max_error" in overrides:
        q2_max = overrides["q2_max_error"] / DEG
    total_loss = float(A[0] - A[-1]) if A.size > 1 else 0.0
    n_ends = max(len(ref.ends), 1)
    m, g, L = case.mass, case.gravity, case.arm_length
    share = m * L**2 / case.pivot_inertia
    q1_fast_rms = float(np.sqrt(np.mean(ref.q1_fast**2))) if ref.has_q1 else 0.0
    q1_fast_peak = float(np.max(np.abs(ref.q1_fast))) if ref.has_q1 else 0.0
    d = {
        "swing_amplitude_error": (dA * DEG, "the requirement: engines match the aligned reference's swing-end amplitudes within 0.1 deg"),
        "swing_time_error": (dt_swing, (
            f"the swing-end time shift an amplitude error dA causes: the period grows with amplitude, T(A) = T0 (1 + A^2/16), "
            f"so each half swing lasts T0 A dA / 16 longer; summed over the reference's half swings, "
            f"T0 dA sum|A_k| / 16 = {1e3 * T0 * dA * sum_a / 16:.3g} ms (T0 = {T0:.4g} s), at least one sample ({ref.dt:g} s)")),
        "q2_max_error": (q2_max * DEG, (
            f"dA plus the q2 error a swing-time shift dt makes where q2 moves fastest: dA + w0 A0 dt "
            f"(w0 = {w0:.4g} rad/s, A0 = {A0 * DEG:.4g} deg)")),
        "q2_rms_error": (q2_max * DEG / math.sqrt(2), "q2_max_error / sqrt(2): the RMS of an oscillating error of that amplitude"),
        "q2_tube_outside": (0.0, "no point outside the tube (csv-compare's criterion); tube half-widths dt (swing_time_error) and dA"),
        "swing_end_count_difference": (0.0, "every swing end present in both"),
        "amplitude_loss_error": (2 * dA * DEG, "2 dA: the largest loss difference two swing ends within dA each can show"),
        "amplitude_loss_mean_error": ((100 * dA / total_loss) if total_loss > 0 else None, (
            f"dA over the reference's total loss {total_loss * DEG:.4g} deg: a mean loss error that, accumulated over the "
            f"run, shifts the last swing end by dA")),
        "q1_rms_difference": ((math.sqrt(2) * q1_fast_rms + dA) * DEG, (
            f"sqrt(2) x RMS of the reference's fast part ({q1_fast_rms * DEG:.3g} deg) + dA: the fast mode ({f1:.4g} Hz, a "
            f"{1e3 / f1:.3g} ms period, shorter than the swing-time tolerance) cannot keep its phase between two integrators, "
            f"and two equal oscillations of unrelated phase differ by sqrt(2) x their RMS; the slow part may differ by dA")),
        "q1_sliding_frequency_error": (FREQUENCY_TOLERANCE_PERCENT, (
            f"f1 ~ sqrt(N / (R - r)): the engines' contact geometry is held to 1 % of the clearance (contact "
            f"compliance, polygon sagitta), 0.5 % of f1 each; the load N within its tolerance adds ~0.1 %, counting "
            f"whole cycles over the sliding time less than that; 1.2 % in all, rounded up to {FREQUENCY_TOLERANCE_PERCENT:g} %")),
        "q1_fast_amplitude_error": (FAST_AMPLITUDE_TOLERANCE_PERCENT, (
            f"a qualitative check that the chatter the paper highlights survives (reference RMS "
            f"{(ref.q1_fast_rms or 0) * DEG:.3g} deg): present at between half and 1.5 x the reference's RMS.  The "
            f"amplitude requirement does not constrain it (the fast mode holds ~1e-5 J), while an engine's contact or "
            f"integrator damping removes it entirely; 50 % separates those")),
        "q1_range_error": (None, (
            f"none (informational): the range's ends are fast-mode peaks (the largest is {q1_fast_peak * DEG:.3g} deg above "
            f"the slow part, in the overshoot after release), set by each contact model's fast dynamics, which the amplitude "
            f"requirement does not constrain; declare q1_range_error in [tolerances] to check it")),
        "rolling_phase_count_difference": (0.0, "the same number of rolling phases (after merging those closer than the event-time tolerance)"),
        "rolling_start_unmatched": (0.0, "every rolling start matched within the event-time tolerance"),
        "rolling_start_time_error": (dt_event, (
            f"event-time tolerance dt_e = dt + max a/|s'| = {1e3 * dt_event:.3g} ms: near a swing end the slip is a slow "
            f"ramp (rate s') plus the fast mode (amplitude a), whose phase there is not reproducible, so zero slip is first "
            f"touched up to a/|s'| before the ramp's zero (largest over the reference's swing ends: {1e3 * touch:.3g} ms), "
            f"plus the swing-time tolerance")),
        "rolling_time_per_swing_end_error": (dt_event + dt_swing, (
            "dt_e + dt: the start of a swing end's rolling may move by dt_e (first touch); its end, the break-away of "
            "Eq. 8, is set by the slow motion and moves with the swing time, dt")),
        "rolling_time_total_error": ((dt_event + dt_swing) * math.sqrt(n_ends), (
            f"(dt_e + dt) sqrt(n) over the reference's n = {n_ends} swing ends: independent per-swing-end errors within "
            "dt_e + dt; a systematic bias of more than (dt_e + dt) / sqrt(n) per swing end fails")),
        "normal_force_range_error": (2 * m * g * share * math.sin(A0) * dA, (
            "the change of the load at the bottom of the first swing, m g (1 + 2 (m L^2 / (m L^2 + J)) (1 - cos A0)), "
            "that dA causes: 2 m g (m L^2 / (m L^2 + J)) sin(A0) dA (a reference released dA higher or lower "
            "differs by 0.98 x this in the paper case)")),
        "energy_dissipated_error": (m * g * L * math.sin(A0) * dA, (
            "the potential energy of dA at the release angle, m g L sin(A0) dA: the energy an amplitude error at "
            "the tolerance amounts to at the largest swing")),
    }
    out = {name: Tolerance(v, why) for name, (v, why) in d.items()}
    for k, v in overrides.items():
        out[k] = Tolerance(v, "from the case file", src[k])
    return out


# --------------------------------------------------------------------------- the pair metrics
def _metric(name: str, value: float | None, tol: Mapping[str, Tolerance], detail: Mapping[str, Any] | None = None,
            note: str = "") -> Metric:
    spec = CATALOGUE[name]
    t = tol.get(name, Tolerance(None, "")).value
    if value is not None and not math.isfinite(value):
        return Metric(name, spec.unit, None, t, False if t is not None else None, spec.definition, detail or {},
                      note or "not finite")
    passed = None if value is None or t is None else bool(abs(value) <= t * (1 + 1e-9) + 1e-15)
    return Metric(name, spec.unit, _round(value), _round(t), passed, spec.definition, json_ready(detail or {}, digits=9), note)


@dataclass(frozen=True)
class PairComparison:
    """`compare_pair`'s result: the metrics, the tolerances used and both trajectories on the common grid."""

    metrics: list[Metric]
    tolerances: dict[str, Tolerance]
    reference: Trajectory
    test: Trajectory

    def __iter__(self):  # ``metrics, tolerances = compare_pair(...)``
        return iter((self.metrics, self.tolerances))

    def metric(self, name: str) -> Metric:
        return next(m for m in self.metrics if m.name == name)


def compare_pair(case: Case, ref: Trajectory, test: Trajectory, kind: str = "engine",
                 overrides: Mapping[str, float] | None = None, dt: float | None = None,
                 cache: dict | None = None) -> PairComparison:
    """Every metric of `test` against `ref` (the reference on `case`), and the tolerances used.

    Both are resampled on their common grid (the finer sampling step, or `dt`), which
    must resolve the contact-angle mode.  `cache` (a dict kept by the caller) saves
    resampling one reference for several pairs.
    """
    f1 = contact_mode_frequency(case)
    grid = common_grid([ref, test], dt=dt, f_max=f1)
    key = (id(ref), float(grid[0]), float(grid[-1]), grid.size, tuple(sorted(case.physical().items())))
    if cache is not None and key in cache:
        R, sr = cache[key]
    else:
        (R,) = on_grid([ref], grid)
        sr = signals(case, R, 0.0)
        if cache is not None:
            cache[key] = (R, sr)
    (X,) = on_grid([test], grid)
    # the event tolerance needs dt_swing, which needs the reference's swing ends; only the merged
    # rolling phases depend on it
    tol = derive_tolerances(case, sr, kind, overrides)
    ev = tol["rolling_start_time_error"].value
    ev = ev if ev is not None else derive_tolerances(case, sr)["rolling_start_time_error"].value
    sr = replace(sr, rolling_merged=phase_runs(R.t, R.phase, "rolling", merge_gap=ev, min_samples=MIN_PHASE_SAMPLES))
    sx = signals(case, X, ev)
    return PairComparison(pair_metrics(case, sr, sx, tol, ev), tol, R, X)


def pair_metrics(case: Case, sr: Signals, sx: Signals, tol: Mapping[str, Tolerance], event_tol: float) -> list[Metric]:
    """The metrics of `CATALOGUE` from the two trajectories' signals."""
    R, X = sr.tr, sx.tr
    out: list[Metric] = []
    e2 = (X.q2 - R.q2) * DEG
    out.append(_metric("q2_rms_error", float(np.sqrt(np.mean(e2**2))), tol))
    out.append(_metric("q2_max_error", float(np.max(np.abs(e2))), tol, {"at_t": float(R.t[int(np.argmax(np.abs(e2)))])}))
    dA = (tol["swing_amplitude_error"].value or SWING_AMPLITUDE_TOLERANCE_DEG) / DEG
    dts = tol["swing_time_error"].value or sr.dt
    span = float(R.t[-1] - R.t[0])
    rng = float(np.max(R.q2) - np.min(R.q2)) or 1.0
    tb = tube(R.t, R.q2, X.q2, dts / span, dA / rng)
    out.append(_metric("q2_tube_outside", 100 * tb.fraction, tol, {"first_exit_t": tb.first_exit_t, "outside_points": tb.outside,
                                                                     "half_width_t": dts, "half_width_q2_deg": dA * DEG}))
    # swing ends
    quarter = 0.5 * math.pi / pendulum_frequency(case)
    n = match_in_order(sr.ends, sx.ends, quarter)
    ar, ax = np.abs(sr.ends.q2[:n]), np.abs(sx.ends.q2[:n])
    tr_, tx_ = sr.ends.t[:n], sx.ends.t[:n]
    per_swing = [{"k": k, "t_ref": float(tr_[k]), "t": float(tx_[k]), "amplitude_ref_deg": float(ar[k] * DEG),
                  "amplitude_deg": float(ax[k] * DEG)} for k in range(n)]
    out.append(_metric("swing_end_count_difference", float(len(sx.ends) - len(sr.ends)), tol,
                       {"reference": len(sr.ends), "model": len(sx.ends), "matched": n}))
    amp_err = (ax - ar) * DEG
    out.append(_metric("swing_amplitude_error", _worst(amp_err), tol,
                       {"per_swing_deg": amp_err.tolist(), "swing_ends": per_swing}))
    out.append(_metric("swing_time_error", _worst(tx_ - tr_), tol, {"per_swing_s": (tx_ - tr_).tolist()}))
    lr, lx = -np.diff(ar), -np.diff(ax)
    out.append(_metric("amplitude_loss_error", _worst((lx - lr) * DEG), tol,
                       {"loss_ref_deg": (lr * DEG).tolist(), "loss_deg": (lx * DEG).tolist()}))
    mean_err = 100 * (np.mean(lx) / np.mean(lr) - 1) if lr.size and np.mean(lr) != 0 else None
    out.append(_metric("amplitude_loss_mean_error", mean_err, tol,
                       {"mean_loss_ref_deg": float(np.mean(lr) * DEG) if lr.size else None,
                        "mean_loss_deg": float(np.mean(lx) * DEG) if lx.size else None}))
    # q1
    if sx.has_q1 and sr.has_q1:
        e1 = (X.q1 - R.q1) * DEG
        out.append(_metric("q1_rms_difference", float(np.sqrt(np.mean(e1**2))), tol))
        if sx.q1_frequency is None or sr.q1_frequency is None:
            out.append(_metric("q1_sliding_frequency_error", None, tol, {"f": sx.q1_frequency, "f_ref": sr.q1_frequency},
                               note="no sliding interval of 20 fast periods with an oscillation"))
        else:
            out.append(_metric("q1_sliding_frequency_error", 100 * (sx.q1_frequency / sr.q1_frequency - 1), tol,
                               {"f_hz": sx.q1_frequency, "f_ref_hz": sr.q1_frequency}))
        if sx.q1_fast_rms is None or not sr.q1_fast_rms:
            out.append(_metric("q1_fast_amplitude_error", None, tol, note="no sliding samples"))
        else:
            out.append(_metric("q1_fast_amplitude_error", 100 * (sx.q1_fast_rms / sr.q1_fast_rms - 1), tol,
                               {"rms_deg": sx.q1_fast_rms * DEG, "rms_ref_deg": sr.q1_fast_rms * DEG}))
        r1, r0 = float(np.ptp(X.q1)) * DEG, float(np.ptp(R.q1)) * DEG
        out.append(_metric("q1_range_error", r1 - r0, tol, {"range_deg": r1, "range_ref_deg": r0,
                                                              "min_deg": float(X.q1.min() * DEG), "max_deg": float(X.q1.max() * DEG)}))
    else:
        why = "model has no contact angle q1 (one-angle model)" if not sx.has_q1 else "reference has no q1"
        for name in ("q1_rms_difference", "q1_sliding_frequency_error", "q1_fast_amplitude_error", "q1_range_error"):
            out.append(_metric(name, None, tol, note=why))
    # contact events
    out.append(_metric("rolling_phase_count_difference", float(len(sx.rolling_merged) - len(sr.rolling_merged)), tol,
                       {"reference": len(sr.rolling_merged), "model": len(sx.rolling_merged),
                        "reference_raw": len(sr.rolling), "model_raw": len(sx.rolling), "merge_gap_s": event_tol}))
    tot_r = float(np.sum(np.diff(sr.rolling, axis=1))) if len(sr.rolling) else 0.0
    tot_x = float(np.sum(np.diff(sx.rolling, axis=1))) if len(sx.rolling) else 0.0
    out.append(_metric("rolling_time_total_error", tot_x - tot_r, tol, {"total_s": tot_x, "total_ref_s": tot_r}))
    per_r, per_x = rolling_time_near(sr.ends.t, sr.rolling), rolling_time_near(sr.ends.t, sx.rolling)
    out.append(_metric("rolling_time_per_swing_end_error", _worst(per_x - per_r), tol,
                       {"per_swing_end_s": per_x.tolist(), "per_swing_end_ref_s": per_r.tolist()}))
    match = match_events(sr.rolling_merged[:, 0] if len(sr.rolling_merged) else [],
                         sx.rolling_merged[:, 0] if len(sx.rolling_merged) else [], event_tol)
    out.append(_metric("rolling_start_unmatched", float(match.unmatched), tol,
                       {"unmatched_reference_t": match.unmatched_reference[:50], "unmatched_model_t": match.unmatched_test[:50],
                        "matched": len(match.pairs), "tolerance_s": event_tol}))
    out.append(_metric("rolling_start_time_error", match.worst_shift, tol, {"matched": len(match.pairs)},
                       note="" if match.pairs else "no matched rolling starts"))
    # normal force
    nmax, nmin = float(np.max(sx.n_slow)), float(np.min(sx.n_slow))
    rmax, rmin = float(np.max(sr.n_slow)), float(np.min(sr.n_slow))
    worst_n = nmax - rmax if abs(nmax - rmax) >= abs(nmin - rmin) else nmin - rmin
    out.append(_metric("normal_force_range_error", worst_n, tol, {
        "slow_range_N": [nmin, nmax], "slow_range_ref_N": [rmin, rmax],
        "raw_range_N": [float(np.min(X.normal_force)), float(np.max(X.normal_force))],
        "raw_range_ref_N": [float(np.min(R.normal_force)), float(np.max(R.normal_force))]}))
    de = sx.dissipated - sr.dissipated
    k = int(np.argmax(np.abs(de)))
    out.append(_metric("energy_dissipated_error", float(de[k]), tol, {
        "at_t": float(R.t[k]), "final_J": float(sx.dissipated[-1]), "final_ref_J": float(sr.dissipated[-1])}))
    return out


def _worst(a: np.ndarray) -> float | None:
    """The entry of largest magnitude (signed), None if empty."""
    a = np.asarray(a, dtype=float)
    return float(a[int(np.argmax(np.abs(a)))]) if a.size else None


def _round(x: Any, digits: int = 9) -> Any:
    """Round to `digits` significant digits (reproducible JSON across last-bit noise)."""
    if isinstance(x, (float, np.floating)):
        x = float(x)
        if x == 0 or not math.isfinite(x):
            return x
        return float(f"{x:.{digits}g}")
    if isinstance(x, (int, np.integer)) and not isinstance(x, bool):
        return int(x)
    return x


def summary(metrics: Sequence[Metric]) -> dict[str, Any]:
    """Counts of passed / failed / informational / not applicable metrics."""
    return {"passed": sum(m.passed is True for m in metrics), "failed": sum(m.passed is False for m in metrics),
            "informational": sum(m.passed is None and m.value is not None for m in metrics),
            "not_applicable": sum(m.value is None and m.passed is None for m in metrics),
            "failed_metrics": [m.name for m in metrics if m.passed is False]}


__all__ = ["CATALOGUE", "EventMatch", "Metric", "MetricSpec", "PairComparison", "Signals", "SwingEnds", "Tolerance", "TubeResult",
           "common_grid", "compare_pair", "contact_mode_frequency", "derive_tolerances", "dissipated_energy",
           "dominant_frequency", "fast_part", "mean_frequency", "match_events", "match_in_order", "on_grid", "pair_metrics",
           "pendulum_frequency", "phase_runs", "rolling_time_near", "signals", "slow_part", "summary", "swing_ends",
           "tube"]
