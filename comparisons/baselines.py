"""Regression baselines: what each engine computed on a case, and a re-run checked against it.

A baseline is pytest-regressions' idea (STYLE.md section 5) for whole engine runs.  For one case it
is one JSON file, ``comparisons/baselines/<case>.json``, and beside it one CSV per engine,
``comparisons/baselines/<case>/<engine>.csv.gz``.  Per engine the JSON holds

* the engine's ``versions()``, the library versions, where the engine package was imported from;
* the settings the run used, the aligned case and the alignment notes;
* every metric of `comparisons.metrics.CATALOGUE` against the reference on the aligned case;
* the swing ends (times, amplitudes) and the contact events at full resolution (rolling
  starts and ends as event lists, and the merged rolling phases the metrics use);
* the drift tolerances with their derivation (below);
* the file name and sha256 of the CSV: the curves ``q1, q2, q2', N`` and the slow part of
  ``N`` every `CURVE_DT` = 1 ms, enough to draw them and to lay a tolerance tube over them.

``schema_version`` and a ``checksum`` (sha256 over the canonical JSON of everything else, which
includes the CSVs' own checksums) make a damaged or hand-edited baseline a one-line
`BaselineError` instead of a wrong verdict.

**What counts as drift.**  A re-run is compared with the baseline, not with the reference: the
q2 curve and the slow part of N inside tolerance tubes (`metrics.tube`, csv-compare's box swept
along the baseline curve), the swing-end amplitudes and times one by one, the rolling starts
and ends as events (`metrics.match_events`), and every metric's value.  Each quantity q gets

    tolerance = clip(DRIFT_FACTOR x |q(dt/2) - q(dt)|, floor, cap)

recorded with the baseline from a second run of the engine at half its step.  The reasoning:
a change of the engine (a new version, a changed default) that moves a result by less than
halving the step does is numerics, not physics: for a first-order integrator (Chipmunk's
symplectic Euler; Exudyn's generalized-alpha is second order only between contact switches)
the discretization error at dt is about 2 |q(dt/2) - q(dt)| (Richardson), so 3x that is "a
few times the engine's own numerical error".  The **cap** is the quantity's acceptance
tolerance against the reference (`metrics.derive_tolerances`: 0.1 deg for the swing-end
amplitudes, the requirement, and what follows from it): a drift larger than the error an
engine is allowed in total is never numerics.  The **floor** is 1 % of that acceptance
tolerance (and at least the sampling step for times): a change below it is invisible in any
verdict, and a step study that happens to change a quantity by nothing must not make the
tolerance zero.  Counts (swing ends, unmatched events) have floor 0: a lost swing end is
drift unless halving the step loses one too.  Consequences for the smooth quantities of a
first-order engine (swing-end amplitudes and times, the q2 curve): doubling the step moves them
by about 2 |q(dt/2) - q(dt)|, within the tolerance, four times the step by about 6x, beyond it.
Quantities of the fast contact mode (q1's chatter frequency and RMS, N) converge irregularly
and may flag a doubled step as well (pymunk-tangent and exudyn over 2 s do).

Measured on the paper case (comparisons/baselines/paper.json): the swing-end amplitude tolerance
is 0.001 deg for both Exudyn engines (the floor: halving the step changes them by 1e-4 deg),
0.072 deg for pymunk-tangent and 0.096 deg for pymunk-ring (3 x 0.024 and 0.032 deg).
"""

from __future__ import annotations

import gzip
import hashlib
import io
import json
import math
import sys
import time
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, Sequence

import numpy as np

from analytic.case import Case
from analytic.errors import BearingError, SimulationError
from analytic.trajectory import Trajectory, atomic_write, json_ready

from . import metrics, registry

SCHEMA_VERSION = 1
KIND = "bearing-crosscheck baseline"
#: Where the committed baselines live: <case>.json and <case>/<engine>.csv.gz.
DEFAULT_DIR = Path(__file__).resolve().parent / "baselines"
#: Sampling step of the stored curves, s.
CURVE_DT = 1e-3
CURVE_COLUMNS = ("t", "q1", "q2", "q2dot", "normal_force", "normal_force_slow", "phase")
_CURVE_DIGITS = 8  # 1e-8 relative: far below every floor (1e-3 deg, 1e-3 N)
#: tolerance = clip(DRIFT_FACTOR x change from dt to dt/2, floor, cap) (module docstring).
DRIFT_FACTOR = 3.0
#: floor = FLOOR_SHARE x the acceptance tolerance against the reference.
FLOOR_SHARE = 0.01
DEG = metrics.DEG
REFERENCE = "coulomb"
DEFAULT_SAMPLE_DT = 1e-4

Progress = Callable[[str, float, float], None]  # (label, t, t_end)


class BaselineError(BearingError):
    """A missing, damaged, hand-edited or mismatched baseline (one line; the CLI exits 2)."""


# --------------------------------------------------------------------------- small helpers
def default_path(case_name: str) -> Path:
    """The committed baseline of a case: ``comparisons/baselines/<case>.json``."""
    return DEFAULT_DIR / f"{case_name}.json"


def curves_dir(path: str | Path) -> Path:
    """The directory of a baseline's CSVs (and obtained files): the JSON path without ``.json``."""
    path = Path(path)
    return path.with_suffix("") if path.suffix == ".json" else path.with_name(path.name + ".d")


def canonical(obj: Any) -> str:
    """The canonical JSON text that checksums are taken over (sorted keys, no spaces, no NaN)."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), ensure_ascii=True, allow_nan=False)


def sha256(text: str) -> str:
    return "sha256:" + hashlib.sha256(text.encode()).hexdigest()


def document_checksum(doc: Mapping[str, Any]) -> str:
    """sha256 over the canonical JSON of `doc` without its ``checksum`` entry."""
    return sha256(canonical({k: v for k, v in doc.items() if k != "checksum"}))


def _num(x: Any, digits: int = 4) -> str:
    if x is None:
        return "n/a"
    if isinstance(x, str):
        return x
    x = float(x)
    if x == 0:
        return "0"
    return f"{x:.{digits}g}"


def _sample_dt_for(dt: float, wanted: float) -> float:
    """`wanted` if it is a whole multiple of the step `dt`, else the next multiple of dt above it
    (an engine is sampled at whole steps)."""
    k = wanted / dt
    if abs(k - round(k)) <= 1e-9 * k and round(k) >= 1:
        return wanted
    return math.ceil(k - 1e-9) * dt


# --------------------------------------------------------------------------- curves
@dataclass(frozen=True)
class Curves:
    """The compact trajectory of a baseline: every `CURVE_DT` on [0, t_end]."""

    t: np.ndarray
    q1: np.ndarray
    q2: np.ndarray
    q2dot: np.ndarray
    normal_force: np.ndarray
    normal_force_slow: np.ndarray
    phase: np.ndarray

    @classmethod
    def from_trajectory(cls, tr: Trajectory, case: Case, dt: float = CURVE_DT) -> "Curves":
        """Decimate `tr` (within its segments, `Trajectory.resample`); the slow part of N is taken at
        full resolution first (`metrics.slow_part`), so the fast contact mode cannot alias."""
        n = int(math.floor((tr.t[-1] - tr.t[0]) / dt + 1e-9))
        grid = tr.t[0] + np.arange(n + 1) * dt
        step = metrics.sampling_step(tr)
        slow = metrics.slow_part(tr.normal_force, step, metrics.contact_mode_frequency(case))
        r = tr.resample(grid)
        t_unique, idx = np.unique(tr.t, return_index=True)
        return cls(grid, r.q1, r.q2, r.q2dot, r.normal_force, np.interp(grid, t_unique, slow[idx]), r.phase)

    def to_text(self, meta: Mapping[str, Any]) -> str:
        buf = io.StringIO()
        buf.write("# bearing-crosscheck baseline curves: " + canonical(json_ready(meta)) + "\n")
        buf.write(",".join(CURVE_COLUMNS) + "\n")
        f = f"%.{_CURVE_DIGITS}g"
        cols = [[f"{x:.6f}".rstrip("0").rstrip(".") or "0" for x in self.t.tolist()]]
        cols += [[f % x for x in getattr(self, c).tolist()] for c in CURVE_COLUMNS[1:-1]]
        buf.writelines(",".join(row) + "\n" for row in zip(*cols, self.phase.tolist()))
        return buf.getvalue()

    @classmethod
    def from_text(cls, text: str, where: str) -> "Curves":
        lines = text.splitlines()
        if len(lines) < 3 or not lines[0].startswith("# bearing-crosscheck baseline curves: ") or lines[1] != ",".join(CURVE_COLUMNS):
            raise BaselineError(f"{where}: not a baseline curves file (header expected); re-record the baseline")
        try:
            rows = [ln.split(",") for ln in lines[2:] if ln]
            if any(len(r) != len(CURVE_COLUMNS) for r in rows):
                raise ValueError("a row with a wrong number of columns")
            num = np.array([[float(x) for x in r[:-1]] for r in rows])
        except ValueError as exc:
            raise BaselineError(f"{where}: damaged ({exc}); re-record the baseline") from None
        return cls(*num.T, np.array([r[-1] for r in rows]))

    def to_trajectory(self, source: str) -> Trajectory:
        """For plotting with `comparisons.plotting` (q1', slip unknown: NaN)."""
        nan = np.full(self.t.size, np.nan)
        return Trajectory(self.t, self.q1, self.q2, nan, self.q2dot, self.normal_force, nan, self.phase, {"model": source})


def read_curves(path: Path) -> tuple[str, Curves]:
    """(text, curves) of a ``.csv.gz`` curves file; a missing or unreadable file is a BaselineError."""
    try:
        raw = path.read_bytes()
        text = gzip.decompress(raw).decode() if path.suffix == ".gz" else raw.decode()
    except FileNotFoundError:
        raise BaselineError(f"{path}: missing (the baseline names it); re-record the baseline") from None
    except (OSError, EOFError, zlib.error, UnicodeDecodeError) as exc:
        raise BaselineError(f"{path}: damaged, cannot be read ({type(exc).__name__}); re-record the baseline") from None
    return text, Curves.from_text(text, str(path))


def write_gz(path: Path, text: str) -> None:
    """`text` gzip-compressed at the highest level, deterministically (no timestamp, no name), written
    atomically (a temporary file beside `path`, then renamed)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    buf = io.BytesIO()
    with gzip.GzipFile(filename="", mode="wb", fileobj=buf, compresslevel=9, mtime=0) as gz:
        gz.write(text.encode())
    tmp.write_bytes(buf.getvalue())
    tmp.replace(path)


# --------------------------------------------------------------------------- one run -> record
def _events(tr: Trajectory) -> dict[str, list[float]]:
    return {kind: [float(t) for t in times] for kind, times in sorted(tr.events.items())}


def engine_package(name: str) -> dict[str, str]:
    """The engine's Python package: name, installed version and the file it is imported from
    (so a run in an isolated layer can prove it used the layer's version)."""
    import importlib.util

    from analytic.runners.bookkeeping import library_versions
    from engines import REQUIRES

    package = REQUIRES.get(name, (name, ""))[0]
    version = library_versions(package)[package]
    spec = importlib.util.find_spec(package)
    return {"name": package, "version": version, "file": str(Path(spec.origin).resolve()) if spec and spec.origin else ""}


def library_versions() -> dict[str, str]:
    """The versions of the libraries the reference and the metrics use."""
    from analytic.runners.bookkeeping import library_versions as lv

    return lv("numpy", "scipy", "numba", "bearing-crosscheck")


def engine_record(name: str, case: Case, aligned: Case, tr: Trajectory, ref: Trajectory) -> tuple[dict[str, Any], Curves]:
    """What a baseline keeps of one engine run `tr` (on `aligned`), with `ref` the reference on `aligned`.

    Everything is at full resolution except the curves; the drift tolerances are added by
    `derive_drift_tolerances`.
    """
    pc = metrics.compare_pair(aligned, ref, tr, kind="engine")
    tol = pc.tolerances
    event_tol = float(tol["rolling_start_time_error"].value)
    quarter = 0.5 * math.pi / metrics.pendulum_frequency(aligned)
    ends = metrics.swing_ends(tr.t, tr.q2, tr.q2dot, min_separation=quarter)
    merged = metrics.phase_runs(tr.t, tr.phase, "rolling", merge_gap=event_tol, min_samples=metrics.MIN_PHASE_SAMPLES)
    curves = Curves.from_trajectory(tr, aligned)
    changes = {k: [a, b] for k, (a, b) in _case_changes(case, aligned).items()}
    record = {
        "engine": name,
        "description": str(tr.meta.get("description", "")),
        "versions": {str(k): str(v) for k, v in tr.meta.get("versions", {}).items()},
        "library_versions": library_versions(),
        "engine_package": engine_package(name),
        "settings": json_ready(tr.meta.get("settings", {})),
        "aligned_case": json_ready(aligned.to_dict()),
        "case_changes": json_ready(changes),
        "alignment_notes": list(tr.meta.get("alignment", [])),
        "t_end": float(tr.t[-1]),
        "sample_dt": metrics.sampling_step(tr),
        "message": str(tr.meta.get("message", "")),
        "metrics": {m.name: json_ready({"value": m.value, "unit": m.unit, "tolerance": m.tolerance, "passed": m.passed,
                                    "note": m.note}) for m in pc.metrics},
        "acceptance": {"swing_amplitude": float(tol["swing_amplitude_error"].value),
                       "swing_time": float(tol["swing_time_error"].value),
                       "event_time": event_tol,
                       "normal_force": float(tol["normal_force_range_error"].value)},
        "swing_ends": {"t": json_ready(ends.t), "q2": json_ready(ends.q2)},
        "events": _events(tr),
        "rolling_phases": json_ready(merged),
    }
    return record, curves


def _case_changes(case: Case, aligned: Case) -> dict[str, tuple[float, float]]:
    a, b = case.physical(), aligned.physical()
    return {k: (a[k], b[k]) for k in a if a[k] != b[k]}


# --------------------------------------------------------------------------- comparing two records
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
    edge = 2.0 * metrics.SLOW_CUTOFF_DIVISOR / metrics.contact_mode_frequency(case)
    inner = (t >= t[0] + edge) & (t <= t[-1] - edge)
    return inner if inner.any() else np.ones(t.size, dtype=bool)


def _curve_row(engine: str, quantity: str, unit: str, scale: float, t: np.ndarray, base: np.ndarray, new: np.ndarray,
               half_t: float, tol: float | None) -> DriftRow:
    """The tube check of one curve: the largest excess over the baseline's envelope against the tube's height."""
    ex = envelope_excess(t, base, new, half_t) * scale
    k = int(np.argmax(ex)) if ex.size else 0
    worst = float(ex[k]) if ex.size else 0.0
    note = f"tube +-{_num(tol)} {unit}, +-{1e3 * half_t:.3g} ms"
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
    quarter = 0.5 * math.pi / metrics.pendulum_frequency(case)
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
        why = (f"no step-study value (n/a at dt or dt/2): {why_cap}, {_num(cap)} {unit}" if cap is not None
               else "no step-study value and no acceptance tolerance: not checked")
        return json_ready({"value": value, "unit": unit, "change_dt_half": None, "floor": floor, "cap": cap, "derivation": why})
    change = abs(float(change))
    raw = DRIFT_FACTOR * change
    value = raw if cap is None else min(raw, cap)
    value = max(value, floor)
    why = f"{DRIFT_FACTOR:g} x {_num(change)} {unit} (the change from dt = {dt:g} s to {dt_half:g} s)"
    if cap is not None and raw > cap:
        why += f", capped at {why_cap} ({_num(cap)} {unit})"
    if raw < floor:
        why += f", raised to the floor: {why_floor} ({_num(floor)} {unit})"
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
    quarter = 0.5 * math.pi / metrics.pendulum_frequency(case)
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
    quarter = 0.5 * math.pi / metrics.pendulum_frequency(case)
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


# --------------------------------------------------------------------------- files
@dataclass
class Baseline:
    """A loaded, verified baseline: its document, its path and its curves (read on demand)."""

    doc: dict[str, Any]
    path: Path
    _curves: dict[str, Curves] = field(default_factory=dict)

    @property
    def case_name(self) -> str:
        return str(self.doc["case"]["name"])

    @property
    def engines(self) -> list[str]:
        return list(self.doc["engines"])

    def section(self, engine: str) -> dict[str, Any]:
        if engine not in self.doc["engines"]:
            raise BaselineError(f"{self.path}: no baseline for engine {engine!r}; it has: {', '.join(self.engines) or 'none'}")
        return self.doc["engines"][engine]

    def curves(self, engine: str) -> Curves:
        """The engine's curves, checked against the checksum the JSON holds."""
        if engine not in self._curves:
            sec = self.section(engine)
            path = curves_dir(self.path) / sec["curves"]["file"]
            text, curves = read_curves(path)
            if sha256(text) != sec["curves"]["sha256"]:
                raise BaselineError(f"{path}: checksum mismatch: damaged or edited by hand; re-record it with "
                                    f"`bearing-crosscheck baseline --case {self.case_name} --engines {engine}`")
            self._curves[engine] = curves
        return self._curves[engine]


def load_baseline(path: str | Path) -> Baseline:
    """Read and verify a baseline (schema version, checksum, structure); every problem is one line."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise BaselineError(f"{path}: no such baseline; record one with `bearing-crosscheck baseline -o {path}`") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise BaselineError(f"{path}: cannot read the baseline ({getattr(exc, 'strerror', None) or type(exc).__name__})") from None
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise BaselineError(f"{path}: damaged: not valid JSON ({exc.msg} at line {exc.lineno}); re-record the baseline") from None
    if not isinstance(doc, dict) or doc.get("kind") != KIND:
        raise BaselineError(f"{path}: not a bearing-crosscheck baseline (no kind = {KIND!r})")
    if doc.get("schema_version") != SCHEMA_VERSION:
        raise BaselineError(f"{path}: schema_version {doc.get('schema_version')!r} is not supported (this version reads "
                            f"{SCHEMA_VERSION}); re-record the baseline")
    try:
        actual = document_checksum(doc)
    except ValueError as exc:
        raise BaselineError(f"{path}: damaged ({exc}); re-record the baseline") from None
    if doc.get("checksum") != actual:
        raise BaselineError(f"{path}: checksum mismatch: the baseline was damaged or edited by hand; re-record it with "
                            f"`bearing-crosscheck baseline`")
    try:
        _check_structure(doc)
    except (KeyError, TypeError, BearingError) as exc:
        raise BaselineError(f"{path}: damaged: missing or invalid entry {exc}; re-record the baseline") from None
    return Baseline(doc, path)


def _number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _check_structure(doc: Mapping[str, Any]) -> None:
    """Every entry the check reads, with its type (a checksum alone does not stop a re-signed edit)."""
    def expect(ok: bool, where: str) -> None:
        if not ok:
            raise TypeError(f"{where!r}")

    expect(isinstance(doc["case"], dict) and isinstance(doc["case"]["name"], str), "case.name")
    expect(_number(doc["t_end"]) and doc["t_end"] > 0, "t_end")
    expect(isinstance(doc["engines"], dict), "engines")
    for name, sec in doc["engines"].items():
        where = f"engines.{name}"
        expect(isinstance(sec, dict), where)
        for key in ("versions", "settings", "aligned_case", "metrics", "swing_ends", "curves", "drift_tolerances", "acceptance"):
            expect(isinstance(sec[key], dict), f"{where}.{key}")
        expect(all(isinstance(v, str) for v in sec["versions"].values()), f"{where}.versions")
        expect(_number(sec["settings"].get("dt")) and sec["settings"]["dt"] > 0, f"{where}.settings.dt")
        Case.from_dict(sec["aligned_case"])
        for key in ("sample_dt", "t_end"):
            expect(_number(sec[key]) and sec[key] > 0, f"{where}.{key}")
        for metric, m in sec["metrics"].items():
            expect(isinstance(m, dict) and all(m.get(k) is None or _number(m[k]) for k in ("value", "tolerance"))
                   and m.get("passed") in (True, False, None), f"{where}.metrics.{metric}")
        ends = sec["swing_ends"]
        expect(isinstance(ends.get("t"), list) and isinstance(ends.get("q2"), list) and len(ends["t"]) == len(ends["q2"])
               and all(map(_number, ends["t"] + ends["q2"])), f"{where}.swing_ends")
        expect(isinstance(sec["rolling_phases"], list) and all(
            isinstance(p, list) and len(p) == 2 and all(map(_number, p)) for p in sec["rolling_phases"]), f"{where}.rolling_phases")
        file = sec["curves"].get("file")
        expect(isinstance(file, str) and file == Path(file).name and file.endswith(".csv.gz")
               and isinstance(sec["curves"].get("sha256"), str), f"{where}.curves")
        for key, tol in sec["drift_tolerances"].items():
            expect(isinstance(tol, dict) and (tol.get("value") is None or _number(tol["value"])), f"{where}.drift_tolerances.{key}")
        expect(all(_number(v) for v in sec["acceptance"].values()), f"{where}.acceptance")


def write_baseline(doc: dict[str, Any], curves: Mapping[str, Curves], path: str | Path) -> Path:
    """Write the curves (``<path without .json>/<engine>.csv.gz``), then the JSON with its checksum."""
    path = Path(path)
    folder = curves_dir(path)
    for engine, c in curves.items():
        sec = doc["engines"][engine]
        text = c.to_text({"engine": engine, "case": doc["case"]["name"], "dt": CURVE_DT, "units": "s, rad, rad/s, N"})
        name = f"{engine}.csv.gz"
        write_gz(folder / name, text)
        sec["curves"] = {"file": name, "sha256": sha256(text), "dt": CURVE_DT, "rows": int(c.t.size), "columns": list(CURVE_COLUMNS)}
    doc["checksum"] = document_checksum(doc)
    atomic_write(path, json.dumps(doc, indent=1, sort_keys=True, allow_nan=False) + "\n")
    return path


# --------------------------------------------------------------------------- runs
class LineProgress:
    """Progress of the runs on stderr: which engine, how far.  One refreshed line on a terminal,
    else a line at every quarter (CI logs stay short)."""

    def __init__(self, stream=None, prefix: str = ""):
        self.stream = stream or sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.prefix = prefix
        self._quarter: dict[str, int] = {}

    def __call__(self, label: str, t: float, t_end: float) -> None:
        if self.tty:
            self.stream.write(f"\r{self.prefix}{label}: {100 * t / t_end:3.0f}% (t = {t:.2f}/{t_end:g} s)\033[K")
            self.stream.flush()
            return
        q = int(4 * t / t_end) if t_end > 0 else 0
        if 0 < q < 4 and q > self._quarter.get(label, 0):
            self._quarter[label] = q
            self.stream.write(f"{self.prefix}{label}: {25 * q}% (t = {t:.2f} of {t_end:g} s)\n")
            self.stream.flush()

    def line(self, text: str) -> None:
        if self.tty:
            self.stream.write("\r\033[K")
        self.stream.write(f"{self.prefix}{text}\n")
        self.stream.flush()


def _quiet(label: str, t: float, t_end: float) -> None:
    pass


def _run(name: str, case: Case, t_end: float, sample_dt: float, timeout: float | None, progress: Progress, label: str,
         **options: Any):
    from .isolation import run_isolated

    return run_isolated(name, case, t_end, timeout=timeout, progress=lambda t, te: progress(label, t, te),
                        sample_dt=sample_dt, **options)


def _failure_text(out: Any, t_end: float) -> str | None:
    """None if `out` is a complete trajectory to `t_end`, else why not (one line)."""
    from .isolation import RunFailure, incomplete

    if isinstance(out, RunFailure):
        return f"{out.kind}: {out.message}"
    problem = incomplete(out, t_end)
    return None if problem is None else problem[1]


@dataclass
class _Plan:
    name: str
    sim: Any
    aligned: Case
    settings: dict[str, Any]
    sample_dt: float


def resolve_engines(names: Sequence[str] | None, default: Sequence[str]) -> list[str]:
    """Engine names checked: known, an engine (not a model), installed; one-line errors otherwise."""
    out = list(default) if not names else list(dict.fromkeys(names))
    if not out:
        raise BearingError("no engines to run")
    for name in out:
        if registry.kind(name) != "engine":
            raise BearingError(f"{name}: a reference model, not an engine; baselines are for engines: "
                               f"{', '.join(n for n in registry.names() if registry.kind(n) == 'engine')}")
        reason = registry.unavailable_reason(name)
        if reason:
            raise BearingError(f"{reason} (or leave it out with --engines)")
    return out


def _plan(names: Sequence[str], case: Case, sample_dt: float) -> list[_Plan]:
    from engines.base import merge_settings

    plans = []
    for name in names:
        sim = registry.get(name)
        aligned = sim.aligned_case(case)
        settings = merge_settings(name, sim.default_settings(aligned), aligned, {})
        plans.append(_Plan(name, sim, aligned, settings, _sample_dt_for(float(settings["dt"]), sample_dt)))
    return plans


class _References:
    """The reference on each aligned case, run once (isolated) and kept."""

    def __init__(self, t_end: float, timeout: float | None, progress: Progress):
        self.t_end, self.timeout, self.progress = t_end, timeout, progress
        self._runs: dict[tuple, Any] = {}
        self._warm = False

    def get(self, case: Case, sample_dt: float) -> Trajectory | str:
        key = (tuple(sorted(case.physical().items())), sample_dt)
        if key not in self._runs:
            if not self._warm:  # the compiled kernels loaded once here, shared by the forked runs
                self._warm = True
                try:
                    registry.get(REFERENCE).simulate(case, t_end=min(0.01, self.t_end), sample_dt=None)
                except Exception:
                    pass
            out = _run(REFERENCE, case, self.t_end, sample_dt, self.timeout, self.progress, f"{REFERENCE} (reference)")
            why = _failure_text(out, self.t_end)
            self._runs[key] = out if why is None else f"reference {REFERENCE}: {why}"
        return self._runs[key]


def record_baseline(case_arg: str | Path = "paper", engines: Sequence[str] | None = None, t_end: float = 15.0,
                    sample_dt: float = DEFAULT_SAMPLE_DT, timeout: float | None = 600.0, overrides: Mapping[str, Any] | None = None,
                    progress: LineProgress | None = None, command: str = "") -> tuple[dict[str, Any], dict[str, Curves]]:
    """Run every engine at its step and at half of it, and the reference; build the baseline document.

    Bad input raises a one-line `BearingError` before anything runs; a failed run raises
    `SimulationError` (no baseline is recorded from a failed run).
    """
    from engines import ENGINES

    from .comparison import machine_info, source_state
    from .units import load_case

    if not (isinstance(t_end, (int, float)) and math.isfinite(t_end) and t_end > 0):
        raise BearingError(f"--t-end: must be a positive number of seconds, got {t_end!r}")
    case = load_case(case_arg, **dict(overrides or {}))
    names = resolve_engines(engines, list(ENGINES))
    plans = _plan(names, case, sample_dt)
    progress = progress or LineProgress()
    refs = _References(t_end, timeout, progress)
    sections: dict[str, Any] = {}
    curves: dict[str, Curves] = {}
    for i, p in enumerate(plans, 1):
        dt = float(p.settings["dt"])
        progress.line(f"[{i}/{len(plans)}] {p.name}: step study at dt = {dt:g} s and {dt / 2:g} s, t_end = {t_end:g} s")
        runs = {}
        for label, opts in (("dt", {}), ("dt/2", {"dt": dt / 2})):
            out = _run(p.name, p.aligned, t_end, p.sample_dt, timeout, progress, f"{p.name} ({label})", **opts)
            why = _failure_text(out, t_end)
            if why:
                raise SimulationError(f"{p.name} at {label}: {why}")
            runs[label] = out
        ref = refs.get(p.aligned, p.sample_dt)
        if isinstance(ref, str):
            raise SimulationError(ref)
        wall0 = time.perf_counter()
        try:
            sec, cur = engine_record(p.name, case, p.aligned, runs["dt"], ref)
            half, half_cur = engine_record(p.name, case, p.aligned, runs["dt/2"], ref)
            sec["drift_tolerances"] = derive_drift_tolerances(sec, cur, half, half_cur)
        except BearingError:
            raise
        except Exception as exc:
            raise SimulationError(f"{p.name}: metrics: {type(exc).__name__}: {exc}".splitlines()[0]) from None
        sec["step_study"] = {"dt": dt, "dt_half": dt / 2, "factor": DRIFT_FACTOR, "floor_share": FLOOR_SHARE}
        sections[p.name], curves[p.name] = sec, cur
        progress.line(f"[{i}/{len(plans)}] {p.name}: recorded (metrics and tolerances in {time.perf_counter() - wall0:.1f} s)")
    doc = {
        "kind": KIND,
        "schema_version": SCHEMA_VERSION,
        "case": {"name": case.name, "source": case.source, "values": json_ready(case.to_dict())},
        "t_end": float(t_end),
        "sample_dt": float(sample_dt),
        "curve_dt": CURVE_DT,
        "reference": REFERENCE,
        "command": command,
        "machine": machine_info(),
        "source": source_state(),
        "drift_rule": {"factor": DRIFT_FACTOR, "floor_share": FLOOR_SHARE,
                       "rule": "tolerance = clip(factor x |q(dt/2) - q(dt)|, floor, cap); cap = acceptance tolerance, "
                               "floor = floor_share x acceptance tolerance (module comparisons.baselines)"},
        "engines": sections,
    }
    return doc, curves


def check_mergeable(path: Path, case_name: str, t_end: float) -> None:
    """An existing baseline at `path` must be for the same case and t_end to take more engines."""
    if not path.exists():
        return
    old = load_baseline(path)
    if old.case_name != case_name or float(old.doc["t_end"]) != float(t_end):
        raise BaselineError(f"{path}: holds case {old.case_name!r} at t_end = {old.doc['t_end']:g} s, not "
                            f"{case_name!r} at {t_end:g} s; write to another file with -o or re-record all engines")


def merge_into(path: Path, doc: dict[str, Any], curves: dict[str, Curves]) -> tuple[dict[str, Any], dict[str, Curves]]:
    """`doc` with the engines of an existing baseline at `path` that `doc` does not re-record
    (same case and t_end required); the existing curves are carried over unchanged."""
    if not path.exists():
        return doc, curves
    check_mergeable(path, doc["case"]["name"], doc["t_end"])
    old = load_baseline(path)
    keep = {e: s for e, s in old.doc["engines"].items() if e not in doc["engines"]}
    merged_curves = {**{e: old.curves(e) for e in keep}, **curves}
    doc = {**doc, "engines": {**keep, **doc["engines"]}}
    doc["engines"] = dict(sorted(doc["engines"].items()))
    return doc, merged_curves


# --------------------------------------------------------------------------- check
@dataclass
class EngineCheck:
    """One engine's check: status ``ok`` (no drift), ``drift`` or ``failed`` (the run did not complete)."""

    engine: str
    status: str
    message: str
    versions: str
    rows: list[DriftRow] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    wall_time: float = 0.0
    obtained: list[str] = field(default_factory=list)

    @property
    def drifted(self) -> list[DriftRow]:
        return [r for r in self.rows if r.drifted]


@dataclass
class CheckResult:
    baseline: Path
    case: str
    t_end: float
    engines: list[EngineCheck]
    wall_time: float = 0.0

    @property
    def exit_code(self) -> int:
        return 0 if all(e.status == "ok" for e in self.engines) else 1


def run_check(baseline_path: str | Path | None = None, case_arg: str | Path = "paper", engines: Sequence[str] | None = None,
              overrides: Mapping[str, Any] | None = None, timeout: float | None = 600.0, progress: LineProgress | None = None,
              write_obtained: bool = True) -> CheckResult:
    """Re-run the baseline's engines on the case and compare every quantity with the baseline.

    Bad input, a missing or broken baseline or one for another case raise a one-line
    `BearingError` (exit 2) before anything runs.  A run that fails (exception, crash,
    timeout) is that engine's row.
    """
    from .units import load_case

    wall0 = time.perf_counter()
    case = load_case(case_arg, **dict(overrides or {}))
    path = Path(baseline_path) if baseline_path is not None else default_path(case.name)
    base = load_baseline(path)
    if base.case_name != case.name:
        raise BaselineError(f"{path}: a baseline for case {base.case_name!r}, not {case.name!r}")
    names = resolve_engines([n for n in engines] if engines else None, base.engines)
    for name in names:
        base.section(name)
        base.curves(name)  # a damaged CSV fails here, before anything runs
    t_end = float(base.doc["t_end"])
    plans = _plan(names, case, float(base.doc["sample_dt"]))
    progress = progress or LineProgress()
    refs = _References(t_end, timeout, progress)
    results = []
    for i, p in enumerate(plans, 1):
        sec = base.section(p.name)
        t0 = time.perf_counter()
        progress.line(f"[{i}/{len(plans)}] {p.name}: running {t_end:g} s (dt = {p.settings['dt']:g} s)")
        notes = _differences(sec, p)
        out = _run(p.name, p.aligned, t_end, p.sample_dt, timeout, progress, p.name)
        why = _failure_text(out, t_end)
        ref = refs.get(p.aligned, p.sample_dt) if why is None else None
        if why is None and isinstance(ref, str):
            why = ref
        if why is not None:
            results.append(EngineCheck(p.name, "failed", why, versions_text(sec, None), [
                DriftRow(p.name, "run", "", "completed", "failed", None, None, True, why)], notes, time.perf_counter() - t0))
            progress.line(f"[{i}/{len(plans)}] {p.name}: FAILED: {why}")
            continue
        try:
            new, new_curves = engine_record(p.name, case, p.aligned, out, ref)
            rows = compare_records(sec, base.curves(p.name), new, new_curves)
        except Exception as exc:  # a trajectory the metrics cannot digest is that engine's row
            why = f"metrics: {type(exc).__name__}: {exc}".splitlines()[0]
            results.append(EngineCheck(p.name, "failed", why, versions_text(sec, None), [
                DriftRow(p.name, "run", "", "completed", "failed", None, None, True, why)], notes, time.perf_counter() - t0))
            progress.line(f"[{i}/{len(plans)}] {p.name}: FAILED: {why}")
            continue
        ec = EngineCheck(p.name, "drift" if any(r.drifted for r in rows) else "ok", "", versions_text(sec, new), rows, notes,
                         time.perf_counter() - t0)
        ec.message = (f"{len(ec.drifted)} of {len(rows)} quantities beyond tolerance" if ec.drifted
                      else f"no drift: {sum(r.drifted is False for r in rows)} quantities within tolerance")
        if write_obtained:
            ec.obtained = _obtained(base, p.name, new, new_curves, ec)
        results.append(ec)
        progress.line(f"[{i}/{len(plans)}] {p.name}: {ec.message} ({ec.versions}; {ec.wall_time:.1f} s)")
    return CheckResult(path, case.name, t_end, results, time.perf_counter() - wall0)


def _differences(sec: Mapping[str, Any], p: _Plan) -> list[str]:
    """Notes on what differs from the baseline's run besides the software: settings, case values, sampling."""
    notes = []
    old_s = sec["settings"]
    for k in sorted(set(old_s) | set(p.settings)):
        a, b = old_s.get(k), json_ready(p.settings.get(k))
        if a != b:
            notes.append(f"setting {k}: {a!r} -> {b!r}")
    old_c = Case.from_dict(sec["aligned_case"]).physical()
    for k, v in p.aligned.physical().items():
        if old_c.get(k) != v:
            notes.append(f"case {k}: {old_c.get(k)!r} -> {v!r}")
    if abs(p.sample_dt - float(sec["sample_dt"])) > 1e-12:
        notes.append(f"sampled every {p.sample_dt:g} s (the baseline: {float(sec['sample_dt']):g} s): the step does not divide it")
    return notes


def _obtained(base: Baseline, engine: str, new: dict[str, Any], new_curves: Curves, ec: EngineCheck) -> list[str]:
    """On drift, the obtained data beside the baseline (``<engine>.obtained.*``, gitignored) and an
    overlay figure; without drift, stale obtained files of the engine are removed."""
    folder = curves_dir(base.path)
    files = [folder / f"{engine}.obtained.csv.gz", folder / f"{engine}.obtained.json", folder / f"{engine}.obtained.png"]
    if not ec.drifted:
        for f in files:
            f.unlink(missing_ok=True)
        return []
    try:
        write_gz(files[0], new_curves.to_text({"engine": engine, "case": base.case_name, "dt": CURVE_DT, "obtained": True}))
        doc = {"engine": engine, "obtained": json_ready(new), "drift": [r.to_dict() for r in ec.rows], "notes": ec.notes}
        atomic_write(files[1], json.dumps(doc, indent=1, sort_keys=True, allow_nan=False) + "\n")
        overlay_figure(base, engine, new_curves, ec, files[2])
    except OSError as exc:  # a read-only baseline directory must not hide the verdict
        ec.notes.append(f"obtained files not written: {exc}")
        return []
    return [str(f) for f in files]


def overlay_figure(base: Baseline, engine: str, new: Curves, ec: EngineCheck, path: Path) -> None:
    """q2, its difference to the baseline with the tube's height, and the slow part of N; baseline vs obtained."""
    from . import plotting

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


# --------------------------------------------------------------------------- tables
def _row_cells(r: DriftRow) -> list[str]:
    unit = "" if r.unit in ("", "count") else f" {r.unit}"
    verdict = {True: "DRIFT", False: "ok", None: "-"}[r.drifted]
    return [r.engine, r.quantity, _num(r.baseline, 6), _num(r.new, 6), _num(r.change) + (unit if r.change is not None else ""),
            _num(r.tolerance) + (unit if r.tolerance is not None else ""), verdict]


_HEAD = ["engine", "quantity", "baseline", "new", "change", "tolerance", "verdict"]


def drift_table(result: CheckResult, all_rows: bool = False) -> str:
    """The text table the CLI prints: per engine a line with the versions compared, then the rows
    beyond tolerance (all rows with `all_rows`)."""
    lines = [f"check against {result.baseline} (case {result.case!r}, t_end = {result.t_end:g} s)"]
    table: list[list[str]] = []
    for e in result.engines:
        lines.append(f"  {e.engine}: {e.status.upper() if e.status != 'ok' else 'ok'}: {e.message} [{e.versions}]")
        for note in e.notes:
            lines.append(f"      note: {note}")
        for r in e.rows:
            if all_rows or r.drifted:
                table.append(_row_cells(r) + [e.versions])
    if table:
        head = _HEAD + ["versions"]
        widths = [max(len(h), *(len(row[i]) for row in table)) for i, h in enumerate(head)]
        lines.append("")
        lines.append("  ".join(h.ljust(w) for h, w in zip(head, widths)).rstrip())
        lines.extend("  ".join(c.ljust(w) for c, w in zip(row, widths)).rstrip() for row in table)
    drifted = [e.engine for e in result.engines if e.status != "ok"]
    lines.append("")
    lines.append(f"drift in {', '.join(drifted)}" if drifted else "no drift")
    return "\n".join(lines)


def md_table(header: Sequence[str], rows: Iterable[Sequence[str]]) -> str:
    esc = lambda s: str(s).replace("|", "\\|")  # noqa: E731
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(esc(c) for c in row) + " |" for row in rows]
    return "\n".join(out)


def check_markdown(result: CheckResult) -> str:
    parts = [f"# Regression check: case `{result.case}`", "",
             f"Baseline `{result.baseline}`, t_end = {result.t_end:g} s; every engine re-run and compared with the baseline "
             f"(not with the reference).  Tolerances: `comparisons/baselines.py` (3 x the change from dt to dt/2, "
             f"between 1 % of and the acceptance tolerance).  Wall time {result.wall_time:.1f} s.", "",
             md_table(["engine", "status", "versions", "summary"],
                      [[e.engine, e.status, e.versions, e.message] for e in result.engines]), ""]
    for e in result.engines:
        parts += [f"## {e.engine}", ""]
        parts += [f"* {n}" for n in e.notes] + ([""] if e.notes else [])
        parts += [md_table(_HEAD + ["note"], [_row_cells(r) + [r.note] for r in e.rows]), ""]
        if e.obtained:
            parts += ["Obtained files: " + ", ".join(f"`{f}`" for f in e.obtained), ""]
    return "\n".join(parts)


def write_check_report(result: CheckResult, folder: str | Path) -> list[Path]:
    """``check-<case>.md`` and ``check-<case>.json`` in `folder`."""
    folder = Path(folder)
    md, js = folder / f"check-{result.case}.md", folder / f"check-{result.case}.json"
    atomic_write(md, check_markdown(result) + "\n")
    doc = {"baseline": str(result.baseline), "case": result.case, "t_end": result.t_end, "exit_code": result.exit_code,
           "engines": [{"engine": e.engine, "status": e.status, "message": e.message, "versions": e.versions,
                        "notes": e.notes, "obtained": e.obtained, "rows": [r.to_dict() for r in e.rows]} for e in result.engines]}
    atomic_write(js, json.dumps(json_ready(doc), indent=1, sort_keys=True, allow_nan=False) + "\n")
    return [md, js]


__all__ = ["Baseline", "BaselineError", "CheckResult", "Curves", "DriftRow", "EngineCheck", "compare_records",
           "derive_drift_tolerances", "drift_table", "engine_record", "envelope_excess", "load_baseline",
           "record_baseline", "run_check", "versions_text", "write_baseline", "write_check_report"]
