"""A model or engine against its reference: both on one grid, every metric of the catalogue
with its derived tolerance and verdict (`compare_pair`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, Mapping, Sequence

import numpy as np

from analytic.case import Case
from analytic.trajectory import Trajectory, json_ready

from .catalogue import CATALOGUE, DEG, SWING_AMPLITUDE_TOLERANCE_DEG, Metric, Tolerance
from .events import match_events, match_in_order, phase_runs, rolling_time_near, tube
from .grids import common_grid, on_grid
from .oscillation import contact_mode_frequency, has_swing, swing_merge_window
from .signals import MIN_PHASE_SAMPLES, Signals, inner_samples, signals
from .tolerances import derive_tolerances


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


#: The swing-time metric compares swing ends of at least this many amplitude tolerances (10 x 0.1 deg).
SWING_TIME_MIN_AMPLITUDE_FACTOR = 10.0


def pair_metrics(case: Case, sr: Signals, sx: Signals, tol: Mapping[str, Tolerance], event_tol: float) -> list[Metric]:
    """The metrics of `CATALOGUE` from the two trajectories' signals (`sr` the reference's), in catalogue order."""
    return [*_q2_metrics(sr, sx, tol), *_swing_end_metrics(case, sr, sx, tol), *_q1_metrics(sr, sx, tol),
            *_contact_metrics(sr, sx, tol, event_tol), *_contact_state_metrics(case, sr, sx, tol),
            *_force_and_energy_metrics(case, sr, sx, tol), *_end_of_motion_metrics(case, sr, sx, tol)]


def _q2_metrics(sr: Signals, sx: Signals, tol: Mapping[str, Tolerance]) -> list[Metric]:
    """The pendulum angle point by point: RMS and largest error, and the tolerance tube."""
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
    return out


def _swing_end_metrics(case: Case, sr: Signals, sx: Signals, tol: Mapping[str, Tolerance]) -> list[Metric]:
    """The swing ends matched in order: their count, amplitudes, times and the amplitude lost per half swing."""
    out: list[Metric] = []
    n = match_in_order(sr.ends, sx.ends, swing_merge_window(case))
    ar, ax = np.abs(sr.ends.q2[:n]), np.abs(sx.ends.q2[:n])
    tr_, tx_ = sr.ends.t[:n], sx.ends.t[:n]
    per_swing = [{"k": k, "t_ref": float(tr_[k]), "t": float(tx_[k]), "amplitude_ref_deg": float(ar[k] * DEG),
                  "amplitude_deg": float(ax[k] * DEG)} for k in range(n)]
    out.append(_metric("swing_end_count_difference", float(len(sx.ends) - len(sr.ends)), tol,
                       {"reference": len(sr.ends), "model": len(sx.ends), "matched": n}))
    amp_err = (ax - ar) * DEG
    out.append(_metric("swing_amplitude_error", _worst(amp_err), tol,
                       {"per_swing_deg": amp_err.tolist(), "swing_ends": per_swing}))
    # the period's amplitude dependence sets the swing time (its tolerance's derivation); within 10 dA of rest the
    # first touch of zero slip does (the slip ramp flattens with the amplitude), which rest_time_error measures
    swinging = ar * DEG >= SWING_TIME_MIN_AMPLITUDE_FACTOR * (tol["swing_amplitude_error"].value or SWING_AMPLITUDE_TOLERANCE_DEG)
    out.append(_metric("swing_time_error", _worst((tx_ - tr_)[swinging]), tol,
                       {"per_swing_s": (tx_ - tr_).tolist(), "swing_ends_compared": int(swinging.sum())}))
    lr, lx = -np.diff(ar), -np.diff(ax)
    out.append(_metric("amplitude_loss_error", _worst((lx - lr) * DEG), tol,
                       {"loss_ref_deg": (lr * DEG).tolist(), "loss_deg": (lx * DEG).tolist()}))
    mean_err = 100 * (np.mean(lx) / np.mean(lr) - 1) if lr.size and np.mean(lr) != 0 else None
    out.append(_metric("amplitude_loss_mean_error", mean_err, tol,
                       {"mean_loss_ref_deg": float(np.mean(lr) * DEG) if lr.size else None,
                        "mean_loss_deg": float(np.mean(lx) * DEG) if lx.size else None}))
    return out


def _q1_metrics(sr: Signals, sx: Signals, tol: Mapping[str, Tolerance]) -> list[Metric]:
    """The contact angle (two-angle models only): difference, chatter frequency and amplitude, range."""
    R, X = sr.tr, sx.tr
    out: list[Metric] = []
    moving = R.t < sr.motion_end  # at rest the contact angle is wherever the stick held it
    if sx.has_q1 and sr.has_q1 and moving.any():
        e1 = (X.q1[moving] - R.q1[moving]) * DEG
        out.append(_metric("q1_rms_difference", float(np.sqrt(np.mean(e1**2))), tol,
                           {"until_t": None if not math.isfinite(sr.motion_end) else sr.motion_end}))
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
        x1, r1_ = X.q1[moving], R.q1[moving]
        r1, r0 = float(np.ptp(x1)) * DEG, float(np.ptp(r1_)) * DEG
        out.append(_metric("q1_range_error", r1 - r0, tol, {"range_deg": r1, "range_ref_deg": r0,
                                                              "min_deg": float(x1.min() * DEG), "max_deg": float(x1.max() * DEG)}))
    else:
        why = ("model has no contact angle q1 (one-angle model)" if not sx.has_q1 else "reference has no q1" if not sr.has_q1
               else "the reference rests throughout (its contact angle is wherever the stick holds it)")
        for name in ("q1_rms_difference", "q1_sliding_frequency_error", "q1_fast_amplitude_error", "q1_range_error"):
            out.append(_metric(name, None, tol, note=why))
    return out


def _before(runs: np.ndarray, t_cut: float) -> np.ndarray:
    """The (start, end) runs that start before `t_cut`, ended there at the latest."""
    runs = np.asarray(runs, dtype=float).reshape(-1, 2)
    kept = runs[runs[:, 0] < t_cut].copy()
    kept[:, 1] = np.minimum(kept[:, 1], t_cut)
    return kept


def _contact_metrics(sr: Signals, sx: Signals, tol: Mapping[str, Tolerance], event_tol: float) -> list[Metric]:
    """The rolling (sticking) phases: count, time in all and per swing end, start times matched one to one; of a
    pendulum that comes to rest, those of its motion: starting an event-time tolerance before the reference
    rests or earlier (the phase in which the stick takes hold for good starts within that of the rest, and
    the rest metrics measure it; afterwards the contact only slips within the rock)."""
    out: list[Metric] = []
    cut = sr.rest_time - event_tol
    rr, rx = _before(sr.rolling, cut), _before(sx.rolling, cut)
    mr, mx = _before(sr.rolling_merged, cut), _before(sx.rolling_merged, cut)
    out.append(_metric("rolling_phase_count_difference", float(len(mx) - len(mr)), tol,
                       {"reference": len(mr), "model": len(mx), "reference_raw": len(rr), "model_raw": len(rx),
                        "merge_gap_s": event_tol, "until_t": None if not math.isfinite(cut) else cut}))
    tot_r = float(np.sum(np.diff(rr, axis=1))) if len(rr) else 0.0
    tot_x = float(np.sum(np.diff(rx, axis=1))) if len(rx) else 0.0
    out.append(_metric("rolling_time_total_error", tot_x - tot_r, tol, {"total_s": tot_x, "total_ref_s": tot_r}))
    per_r, per_x = rolling_time_near(sr.ends.t, rr), rolling_time_near(sr.ends.t, rx)
    out.append(_metric("rolling_time_per_swing_end_error", _worst(per_x - per_r), tol,
                       {"per_swing_end_s": per_x.tolist(), "per_swing_end_ref_s": per_r.tolist()}))
    match = match_events(mr[:, 0] if len(mr) else [], mx[:, 0] if len(mx) else [], event_tol)
    out.append(_metric("rolling_start_unmatched", float(match.unmatched), tol,
                       {"unmatched_reference_t": match.unmatched_reference[:50], "unmatched_model_t": match.unmatched_test[:50],
                        "matched": len(match.pairs), "tolerance_s": event_tol}))
    out.append(_metric("rolling_start_time_error", match.worst_shift, tol, {"matched": len(match.pairs)},
                       note="" if match.pairs else "no matched rolling starts"))
    return out


def _contact_state_metrics(case: Case, sr: Signals, sx: Signals, tol: Mapping[str, Tolerance]) -> list[Metric]:
    """What q2 hides: steps without contact, and the creep where the reference sticks."""
    R, X = sr.tr, sx.tr
    out: list[Metric] = []
    if sx.contact_lost_share is None:
        out.append(_metric("contact_lost_share", None, tol, note="the run records no contact fraction"))
    else:
        frac = X.contact_fraction
        free = np.flatnonzero(frac < 1)
        out.append(_metric("contact_lost_share", 100 * sx.contact_lost_share, tol, {
            "samples_with_a_free_step": int(free.size), "samples_free": int(np.sum(frac == 0)),
            "first_free_t": float(X.t[free[0]]) if free.size else None}))
    rolling = R.phase == "rolling"
    if rolling.any():
        s = np.abs(X.slip[rolling])
        out.append(_metric("creep_median", float(np.median(s)), tol, {"samples": int(rolling.sum())}))
        out.append(_metric("creep_max", float(np.max(s)), tol, {
            "at_t": float(R.t[rolling][int(np.argmax(s))]), "share_above_eps_roll_percent": 100 * float(np.mean(s > case.eps_roll))}))
    else:
        for name in ("creep_median", "creep_max"):
            out.append(_metric(name, None, tol, note="the reference never rolls"))
    return out


def _force_and_energy_metrics(case: Case, sr: Signals, sx: Signals, tol: Mapping[str, Tolerance]) -> list[Metric]:
    """N's slow extremes, its high part and its 1 ms averages, and the mechanical energy dissipated."""
    R, X = sr.tr, sx.tr
    out: list[Metric] = []
    nmax, nmin = float(np.max(sx.n_slow)), float(np.min(sx.n_slow))
    rmax, rmin = float(np.max(sr.n_slow)), float(np.min(sr.n_slow))
    worst_n = nmax - rmax if abs(nmax - rmax) >= abs(nmin - rmin) else nmin - rmin
    out.append(_metric("normal_force_range_error", worst_n, tol, {
        "slow_range_N": [nmin, nmax], "slow_range_ref_N": [rmin, rmax],
        "raw_range_N": [float(np.min(X.normal_force)), float(np.max(X.normal_force))],
        "raw_range_ref_N": [float(np.min(R.normal_force)), float(np.max(R.normal_force))]}))
    if sx.n_high_rms is None or sr.n_high_rms is None:
        out.append(_metric("normal_force_hf_rms_error", None, tol, note="too short for the filter"))
    else:
        out.append(_metric("normal_force_hf_rms_error", sx.n_high_rms - sr.n_high_rms, tol,
                           {"rms_N": sx.n_high_rms, "rms_ref_N": sr.n_high_rms}))
    out.append(_one_ms_range(case, sr, sx, tol))
    de = sx.dissipated - sr.dissipated
    k = int(np.argmax(np.abs(de)))
    out.append(_metric("energy_dissipated_error", float(de[k]), tol, {
        "at_t": float(R.t[k]), "final_J": float(sx.dissipated[-1]), "final_ref_J": float(sr.dissipated[-1])}))
    return out


def _end_of_motion_metrics(case: Case, sr: Signals, sx: Signals, tol: Mapping[str, Tolerance]) -> list[Metric]:
    """When and where the motion ends: the rest time and angle of a swinging pendulum, the stop of a spin-down."""
    if not has_swing(case):
        none = "not a swinging pendulum: a balanced rotor stops (stop_time_error)"
        out = [_metric("rest_time_error", None, tol, note=none), _metric("final_angle_error", None, tol, note=none)]
        stop, stop_ref = sx.end.get("stop_time_s"), sr.end.get("stop_time_s")
        if stop_ref is None:
            out.append(_metric("stop_time_error", None, tol, note="the reference does not stop within the run"))
        else:
            out.append(_metric("stop_time_error", math.inf if stop is None else stop - stop_ref, tol,
                               {"stop_s": stop, "stop_ref_s": stop_ref, "closed_form_stop_s": sr.end.get("closed_form_stop_time_s")},
                               note="" if stop is not None else f"the reference stops at {stop_ref:.4g} s; this run does not"))
        return out
    rest, ref = sx.end, sr.end
    stop = _metric("stop_time_error", None, tol, note="a swinging pendulum (the rest time and angle measure its end)")
    if not ref.get("at_rest"):
        why = "the reference does not come to rest within the run"
        return [_metric("rest_time_error", None, tol, note=why), _metric("final_angle_error", None, tol, note=why), stop]
    detail = {"rest_time_s": rest.get("rest_time_s"), "rest_time_ref_s": ref["rest_time_s"],
              "final_angle_deg": rest["final_angle_rad"] * DEG, "final_angle_ref_deg": ref["final_angle_rad"] * DEG,
              "creep_deg": None if rest.get("creep_rad") is None else rest["creep_rad"] * DEG,
              "creep_ref_deg": None if ref.get("creep_rad") is None else ref["creep_rad"] * DEG}
    if not rest.get("at_rest"):
        why = f"the reference rests from {ref['rest_time_s']:.4g} s at {ref['final_angle_rad'] * DEG:.4g} deg; this run does not"
        return [_metric("rest_time_error", math.inf, tol, detail, note=why), _metric("final_angle_error", math.inf, tol, detail, note=why), stop]
    return [_metric("rest_time_error", rest["rest_time_s"] - ref["rest_time_s"], tol, detail),
            _metric("final_angle_error", (rest["final_angle_rad"] - ref["final_angle_rad"]) * DEG, tol, detail), stop]


def _one_ms_range(case: Case, sr: Signals, sx: Signals, tol: Mapping[str, Tolerance]) -> Metric:
    """The extremes of N averaged over 1 ms against the reference's (filter-edge samples excluded)."""
    R, X = sr.tr, sx.tr
    k = max(1, int(round(1e-3 / sr.dt)))
    kernel = np.ones(k) / k
    inner = inner_samples(R.t, contact_mode_frequency(case))
    ax = np.convolve(X.normal_force, kernel, mode="same")[inner]
    ar = np.convolve(R.normal_force, kernel, mode="same")[inner]
    dmax, dmin = float(ax.max() - ar.max()), float(ax.min() - ar.min())
    return _metric("normal_force_1ms_range_error", dmax if abs(dmax) >= abs(dmin) else dmin, tol,
                   {"range_N": [float(ax.min()), float(ax.max())], "range_ref_N": [float(ar.min()), float(ar.max())]})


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

