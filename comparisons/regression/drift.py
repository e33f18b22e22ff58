"""What counts as drift: every compared quantity of a re-run against the baseline's record, with
a tolerance derived from the engine's own step study (`derive_drift_tolerances`; the rule is in
the `comparisons.regression` docstring)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from analytic.case import Case
from analytic.trajectory import json_ready

from .. import metrics
from ..formatting import num
from .curves import CURVE_COLUMNS, Curves

#: tolerance = clip(DRIFT_FACTOR x change from dt to dt/2, floor, cap) (package docstring).
DRIFT_FACTOR = 3.0
#: floor = FLOOR_SHARE x the acceptance tolerance against the reference.
FLOOR_SHARE = 0.01
DEG = metrics.DEG


@dataclass(frozen=True)
class DriftRow:
    """One compared quantity: baseline and new value, the change, its tolerance and the verdict.

    ``drifted`` is True beyond tolerance, False within, None when not comparable (n/a in both).
    """

    engine: str
    quantity: str
    unit: str
    baseline: float | str | None
    new: float | str | None
    change: float | None
    tolerance: float | None
    drifted: bool | None
    note: str = ""

    def to_dict(self) -> dict[str, Any]:
        return json_ready({"engine": self.engine, "quantity": self.quantity, "unit": self.unit, "baseline": self.baseline,
                       "new": self.new, "change": self.change, "tolerance": self.tolerance, "drifted": self.drifted,
                       "note": self.note})


def envelope(t: np.ndarray, ref: np.ndarray, half_t: float) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper): the min and max of `ref` over [t - half_t, t + half_t] at every grid point, with
    `ref` linear between samples, so a half-width below one sample still counts (`metrics.tube`'s
    box swept along the curve, with zero height; beyond the ends `ref` is held constant).

    >>> t = np.arange(5.0)
    >>> lo, hi = envelope(t, t**2, 0.5)
    >>> lo.tolist(), hi.tolist()
    ([0.0, 0.5, 2.5, 6.5, 12.5], [0.5, 2.5, 6.5, 12.5, 16.0])
    """
    t, ref = np.asarray(t, dtype=float), np.asarray(ref, dtype=float)
    dt = (t[-1] - t[0]) / max(t.size - 1, 1)
    x = half_t / dt if dt > 0 else 0.0
    m = int(math.floor(x + 1e-9))
    r = x - m if x - m > 1e-9 else 0.0
    pad = m + 1
    padded = np.concatenate([np.full(pad, ref[0]), ref, np.full(pad, ref[-1])])
    windows = np.lib.stride_tricks.sliding_window_view(padded, 2 * m + 1)[1 : 1 + ref.size]
    hi, lo = windows.max(axis=1), windows.min(axis=1)
    if r:
        i = np.arange(ref.size) + pad
        left = padded[i - m] + r * (padded[i - m - 1] - padded[i - m])
        right = padded[i + m] + r * (padded[i + m + 1] - padded[i + m])
        hi = np.maximum(hi, np.maximum(left, right))
        lo = np.minimum(lo, np.minimum(left, right))
    return lo, hi


def envelope_excess(t: np.ndarray, ref: np.ndarray, test: np.ndarray, half_t: float) -> np.ndarray:
    """Per grid point, how far `test` lies outside the `envelope` of `ref` over +-`half_t`: 0 inside,
    inf where `test` is not finite.  ``test`` is inside the tube of height dy where this is <= dy.

    >>> t = np.linspace(0.0, 1.0, 11)
    >>> ex = envelope_excess(t, t, t + 0.05, half_t=0.1)  # a line shifted by half the half-width
    >>> float(ex[:-1].max()), round(float(ex[-1]), 6)  # inside, but at the end (ref held at 1 beyond it)
    (0.0, 0.05)
    >>> round(float(envelope_excess(t, t, t + 0.25, half_t=0.1)[:-1].max()), 6)
    0.15
    """
    t, test = np.asarray(t, dtype=float), np.asarray(test, dtype=float)
    lo, hi = envelope(t, ref, half_t)
    out = np.maximum(np.maximum(test - hi, lo - test), 0.0)
    return np.where(np.isfinite(test), out, np.inf)


def _inner(t: np.ndarray, case: Case) -> np.ndarray:
    """Samples away from both ends by two periods of the slow part's cut-off (the filter's edge transients)."""
    return metrics.inner_samples(t, metrics.contact_mode_frequency(case))


def _curve_row(engine: str, quantity: str, unit: str, scale: float, t: np.ndarray, base: np.ndarray, new: np.ndarray,
               half_t: float, tol: float | None) -> DriftRow:
    """The tube check of one curve: the largest excess over the baseline's envelope against the tube's height."""
    ex = envelope_excess(t, base, new, half_t) * scale
    k = int(np.argmax(ex)) if ex.size else 0
    worst = float(ex[k]) if ex.size else 0.0
    note = f"tube +-{num(tol)} {unit}, +-{1e3 * half_t:.3g} ms"
    drifted = None if tol is None else bool(worst > tol * (1 + 1e-9))
    if drifted:
        out = np.flatnonzero(ex > tol * (1 + 1e-9))
        note += f"; {out.size} of {t.size} points outside, first at t = {t[out[0]]:.4g} s"
    return DriftRow(engine, quantity, unit, float(base[k] * scale) if ex.size else None,
                    float(new[k] * scale) if ex.size else None, worst, tol, drifted,
                    note + (f"; values at t = {t[k]:.4g} s, the largest excess" if ex.size else ""))


def _verdict(change: float | None, tol: float | None) -> bool | None:
    if change is None or tol is None:
        return None
    if not math.isfinite(change):
        return True
    return abs(change) > tol * (1 + 1e-9) + 1e-15


def _match_ends(base: Mapping[str, Any], new: Mapping[str, Any], quarter: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    bt, bq = np.asarray(base["swing_ends"]["t"], float), np.asarray(base["swing_ends"]["q2"], float)
    nt, nq = np.asarray(new["swing_ends"]["t"], float), np.asarray(new["swing_ends"]["q2"], float)
    n = metrics.match_in_order(metrics.SwingEnds(bt, bq), metrics.SwingEnds(nt, nq), quarter)
    return bt[:n], bq[:n], nt[:n], nq[:n]


def _phases(rec: Mapping[str, Any]) -> np.ndarray:
    p = np.asarray(rec["rolling_phases"], dtype=float)
    return p.reshape(-1, 2)


def raw_changes(base: Mapping[str, Any], base_curves: Curves, new: Mapping[str, Any], new_curves: Curves,
                half_t: float) -> dict[str, float | None]:
    """The size of every compared quantity's change from `base` to `new` (no tolerances): what
    `derive_drift_tolerances` multiplies, and what `compare_records` checks."""
    case = Case.from_dict(base["aligned_case"])
    quarter = metrics.swing_merge_window(case)
    out: dict[str, float | None] = {}
    t, bq2, nq2 = _common_curves(base_curves, new_curves)
    out["q2_curve"] = float(np.max(envelope_excess(t, bq2.q2, nq2.q2, half_t))) * DEG
    inner = _inner(t, case)
    out["normal_force_curve"] = float(np.max(envelope_excess(t[inner], bq2.normal_force_slow[inner],
                                                             nq2.normal_force_slow[inner], half_t)))
    bt, bq, nt, nq = _match_ends(base, new, quarter)
    out["swing_end_amplitudes"] = float(np.max(np.abs(np.abs(nq) - np.abs(bq)))) * DEG if bt.size else None
    out["swing_end_times"] = float(np.max(np.abs(nt - bt))) if bt.size else None
    out["swing_end_count"] = float(len(new["swing_ends"]["t"]) - len(base["swing_ends"]["t"]))
    ev_tol = base["acceptance"]["event_time"]
    bp, np_ = _phases(base), _phases(new)
    unmatched = 0
    for col, key in ((0, "rolling_starts"), (1, "rolling_ends")):
        m = metrics.match_events(bp[:, col], np_[:, col], ev_tol)
        out[key] = m.worst_shift
        unmatched += m.unmatched
    out["rolling_events_unmatched"] = float(unmatched)
    for name, bm in base["metrics"].items():
        nm = new["metrics"].get(name, {})
        b, n = bm.get("value"), nm.get("value")
        out[f"metric:{name}"] = None if b is None or n is None else float(n) - float(b)
    return out


def _common_curves(a: Curves, b: Curves) -> tuple[np.ndarray, Curves, Curves]:
    """Both curves on a's grid over the span they share (b interpolated where the grids differ)."""
    if a.t.size == b.t.size and np.allclose(a.t, b.t, rtol=0, atol=1e-9):
        return a.t, a, b
    t = a.t[(a.t >= b.t[0] - 1e-9) & (a.t <= b.t[-1] + 1e-9)]
    sel = np.searchsorted(a.t, t)

    def cut(c: Curves, interp: bool) -> Curves:
        cols = {k: (np.interp(t, c.t, getattr(c, k)) if interp else getattr(c, k)[sel]) for k in CURVE_COLUMNS[1:-1]}
        ph = c.phase[np.clip(np.searchsorted(c.t, t), 0, c.t.size - 1)] if interp else c.phase[sel]
        return Curves(t, **cols, phase=ph)

    return t, cut(a, False), cut(b, True)


#: Unit, scale to the stored unit, and how the cap and floor follow from the acceptance tolerances.
_QUANTITIES = {
    "q2_curve": ("deg", "q2 inside a tube around the baseline's q2 (half-widths: curve_time in t, this in q2)"),
    "normal_force_curve": ("N", "the slow part of N (below f1/5) inside a tube around the baseline's"),
    "swing_end_amplitudes": ("deg", "largest | |q2| at swing end k - the baseline's | over the swing ends matched in order"),
    "swing_end_times": ("s", "largest |t_k - t_k,baseline| over the matched swing ends"),
    "swing_end_count": ("count", "number of swing ends minus the baseline's"),
    "rolling_starts": ("s", "largest shift of a rolling start (merged phases) matched one to one within the event-time tolerance"),
    "rolling_ends": ("s", "largest shift of a rolling end (break-away), matched the same way"),
    "rolling_events_unmatched": ("count", "rolling starts and ends without a partner within the event-time tolerance"),
}


def _bounds(key: str, base: Mapping[str, Any]) -> tuple[float, float | None, str, str]:
    """(floor, cap, why floor, why cap) of a quantity, from the baseline's acceptance tolerances."""
    acc = base["acceptance"]
    sample = float(base["sample_dt"])
    a_amp, a_time, a_ev, a_n = acc["swing_amplitude"], acc["swing_time"], acc["event_time"], acc["normal_force"]
    if key in ("q2_curve", "swing_end_amplitudes"):
        return FLOOR_SHARE * a_amp, a_amp, f"1 % of the {a_amp:g} deg amplitude requirement", "the amplitude requirement"
    if key == "normal_force_curve":
        return FLOOR_SHARE * a_n, a_n, f"1 % of the N tolerance {a_n:.3g} N", "the N tolerance (normal_force_range_error)"
    if key in ("swing_end_times", "curve_time"):
        return max(sample, FLOOR_SHARE * a_time), a_time, "one sample", "the swing-time tolerance"
    if key in ("rolling_starts", "rolling_ends"):
        return max(sample, FLOOR_SHARE * a_ev), a_ev, "one sample", "the event-time tolerance"
    if key in ("swing_end_count", "rolling_events_unmatched"):
        return 0.0, None, "0 (a count)", ""
    name = key.split(":", 1)[1]
    spec = metrics.CATALOGUE[name]
    acc_tol = base["metrics"].get(name, {}).get("tolerance")
    if spec.unit == "count":
        return 0.0, acc_tol, "0 (a count)", "the acceptance tolerance"
    if acc_tol is None:
        floor = sample if spec.unit == "s" else 0.0
        return floor, None, ("one sample" if spec.unit == "s" else "none"), ""
    floor = max(FLOOR_SHARE * acc_tol, sample if spec.unit == "s" else 0.0)
    return floor, acc_tol, "1 % of the acceptance tolerance", "the acceptance tolerance"


def _unit(key: str) -> str:
    if key.startswith("metric:"):
        return metrics.CATALOGUE[key.split(":", 1)[1]].unit
    return "s" if key == "curve_time" else _QUANTITIES[key][0]


def _clip(key: str, change: float | None, base: Mapping[str, Any], dt: float, dt_half: float) -> dict[str, Any]:
    floor, cap, why_floor, why_cap = _bounds(key, base)
    unit = _unit(key)
    if change is None:
        value = cap if cap is not None else None
        why = (f"no step-study value (n/a at dt or dt/2): {why_cap}, {num(cap)} {unit}" if cap is not None
               else "no step-study value and no acceptance tolerance: not checked")
        return json_ready({"value": value, "unit": unit, "change_dt_half": None, "floor": floor, "cap": cap, "derivation": why})
    change = abs(float(change))
    raw = DRIFT_FACTOR * change
    value = raw if cap is None else min(raw, cap)
    value = max(value, floor)
    why = f"{DRIFT_FACTOR:g} x {num(change)} {unit} (the change from dt = {dt:g} s to {dt_half:g} s)"
    if cap is not None and raw > cap:
        why += f", capped at {why_cap} ({num(cap)} {unit})"
    if raw < floor:
        why += f", raised to the floor: {why_floor} ({num(floor)} {unit})"
    return json_ready({"value": _sig(value), "unit": unit, "change_dt_half": _sig(change), "floor": _sig(floor), "cap": cap,
                   "derivation": why})


def _sig(x: float | None, digits: int = 6) -> float | None:
    return None if x is None else float(f"{x:.{digits}g}")


def derive_drift_tolerances(base: Mapping[str, Any], base_curves: Curves, half: Mapping[str, Any],
                            half_curves: Curves) -> dict[str, dict[str, Any]]:
    """The drift tolerance of every compared quantity from the engine's own step study:
    `base` at its step dt, `half` the same engine at dt/2 (module docstring)."""
    dt = float(base["settings"].get("dt", float("nan")))
    dt_half = float(half["settings"].get("dt", float("nan")))
    case = Case.from_dict(base["aligned_case"])
    quarter = metrics.swing_merge_window(case)
    bt, _, nt, _ = _match_ends(base, half, quarter)
    time_change = float(np.max(np.abs(nt - bt))) if bt.size else None
    out = {"curve_time": _clip("curve_time", time_change, base, dt, dt_half)}
    for key, change in raw_changes(base, base_curves, half, half_curves, out["curve_time"]["value"]).items():
        out[key] = _clip(key, change, base, dt, dt_half)
    return out


def compare_records(base: Mapping[str, Any], base_curves: Curves, new: Mapping[str, Any], new_curves: Curves,
                    tolerances: Mapping[str, Mapping[str, Any]] | None = None) -> list[DriftRow]:
    """Every compared quantity of `new` against `base`, with `base`'s drift tolerances."""
    tols = tolerances if tolerances is not None else base["drift_tolerances"]
    engine = str(new.get("engine", base.get("engine", "?")))
    half_t = float(tols["curve_time"]["value"])
    case = Case.from_dict(base["aligned_case"])
    quarter = metrics.swing_merge_window(case)
    rows: list[DriftRow] = []

    # times cannot be resolved finer than the coarser of the two samplings (a changed step may sample coarser)
    resolution = max(float(base["sample_dt"]), float(new.get("sample_dt", base["sample_dt"])))

    def tol(key: str) -> float | None:
        v = tols.get(key, {}).get("value")
        if v is None:
            return None
        return max(float(v), resolution) if _unit(key) == "s" else float(v)

    t, b, n = _common_curves(base_curves, new_curves)
    rows.append(_curve_row(engine, "q2_curve", "deg", DEG, t, b.q2, n.q2, half_t, tol("q2_curve")))
    inner = _inner(t, case)
    rows.append(_curve_row(engine, "normal_force_curve", "N", 1.0, t[inner], b.normal_force_slow[inner],
                           n.normal_force_slow[inner], half_t, tol("normal_force_curve")))
    bt, bq, nt, nq = _match_ends(base, new, quarter)
    if bt.size:
        da = (np.abs(nq) - np.abs(bq)) * DEG
        k = int(np.argmax(np.abs(da)))
        rows.append(DriftRow(engine, "swing_end_amplitudes", "deg", abs(bq[k]) * DEG, abs(nq[k]) * DEG, float(da[k]),
                             tol("swing_end_amplitudes"), _verdict(float(da[k]), tol("swing_end_amplitudes")),
                             f"worst of {bt.size} swing ends: k = {k} at t = {bt[k]:.4g} s"))
        dtk = nt - bt
        k = int(np.argmax(np.abs(dtk)))
        rows.append(DriftRow(engine, "swing_end_times", "s", float(bt[k]), float(nt[k]), float(dtk[k]),
                             tol("swing_end_times"), _verdict(float(dtk[k]), tol("swing_end_times")), f"worst: swing end k = {k}"))
    nb, nn = len(base["swing_ends"]["t"]), len(new["swing_ends"]["t"])
    rows.append(DriftRow(engine, "swing_end_count", "count", float(nb), float(nn), float(nn - nb), tol("swing_end_count"),
                         _verdict(float(nn - nb), tol("swing_end_count")), f"{bt.size} matched in order"))
    ev_tol = float(base["acceptance"]["event_time"])
    bp, np_ = _phases(base), _phases(new)
    unmatched: list[str] = []
    for col, key in ((0, "rolling_starts"), (1, "rolling_ends")):
        m = metrics.match_events(bp[:, col], np_[:, col], ev_tol)
        unmatched += [f"baseline {x:.4g} s" for x in m.unmatched_reference[:3]] + [f"new {x:.4g} s" for x in m.unmatched_test[:3]]
        if m.pairs:
            a, c = max(m.pairs, key=lambda p: abs(p[1] - p[0]))
            rows.append(DriftRow(engine, key, "s", a, c, c - a, tol(key), _verdict(c - a, tol(key)),
                                 f"worst of {len(m.pairs)} matched (matched within {1e3 * ev_tol:.3g} ms)"))
        else:
            rows.append(DriftRow(engine, key, "s", None, None, None, tol(key), None, "no matched events"))
    n_un = sum(len(metrics.match_events(bp[:, c], np_[:, c], ev_tol).unmatched_reference)
               + len(metrics.match_events(bp[:, c], np_[:, c], ev_tol).unmatched_test) for c in (0, 1))
    rows.append(DriftRow(engine, "rolling_events_unmatched", "count", float(2 * len(bp)), float(2 * len(np_)), float(n_un),
                         tol("rolling_events_unmatched"), _verdict(float(n_un), tol("rolling_events_unmatched")),
                         ("unmatched: " + ", ".join(unmatched)) if unmatched else "events in baseline / new; all matched"))
    for name, bm in base["metrics"].items():
        nm = new["metrics"].get(name, {})
        b_, n_ = bm.get("value"), nm.get("value")
        key = f"metric:{name}"
        unit = metrics.CATALOGUE[name].unit if name in metrics.CATALOGUE else bm.get("unit", "")
        if b_ is None and n_ is None:
            rows.append(DriftRow(engine, key, unit, None, None, None, tol(key), None, "n/a in both"))
        elif b_ is None or n_ is None:
            rows.append(DriftRow(engine, key, unit, b_, n_, None, tol(key), True,
                                 "now n/a: " + (nm.get("note") or "") if n_ is None else "defined now, n/a in the baseline"))
        else:
            ch = float(n_) - float(b_)
            rows.append(DriftRow(engine, key, unit, float(b_), float(n_), ch, tol(key), _verdict(ch, tol(key))))
    return rows


def versions_text(base: Mapping[str, Any], new: Mapping[str, Any] | None) -> str:
    """"pymunk 7.3.1 -> 7.4.0" for the engine package, plus any other library whose version changed."""
    pkg = base.get("engine_package", {}).get("name", "")
    bv = {**base.get("library_versions", {}), **base.get("versions", {})}
    nv = {**new.get("library_versions", {}), **new.get("versions", {})} if new else {}
    parts = [f"{pkg} {bv.get(pkg, '?')} -> {nv.get(pkg, '?') if new else 'not run'}"]
    if new:
        for k in sorted(set(bv) | set(nv)):
            if k != pkg and bv.get(k) != nv.get(k):
                parts.append(f"{k} {bv.get(k, '-')} -> {nv.get(k, '-')}")
    return ", ".join(parts)

