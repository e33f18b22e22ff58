"""The suite's two matrices, cell by cell, and what each regime's physics says in words.

* A `Cell` per (engine or model, case): the verdict against the reference on the engine's aligned
  case (pass, or how many metrics failed, or the run's failure), the swing-end amplitude error (for a
  balanced rotor: its stop against the closed form and against the reference), the creep and contact
  loss, the wall time, and a sentence where the regime asks a question the metrics alone do not answer:
  is a load held (the reference rests throughout), where does the motion end (the reference comes to
  rest), when does the rotor stop.
* An `AlignmentCost` per (engine, case): the reference on the engine's aligned case against the
  reference on the case itself, i.e. what the engine's simplifications cost before any numerics.  A
  one-coefficient engine can pass against its aligned reference and still not hold a load that the exact
  model holds; the words say so beside the verdict.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from analytic.case import Case
from analytic.trajectory import Trajectory

from .. import metrics
from ..formatting import fmt
from ..report import ComparisonResult, PairResult

DEG = metrics.DEG


@dataclass
class Cell:
    """One engine or model on one case."""

    model: str
    kind: str
    case: str
    verdict: str  # "pass", "n failed", "informational" or the run's status
    passed: bool | None
    failed_metrics: list[str] = field(default_factory=list)
    numbers: dict[str, float | None] = field(default_factory=dict)
    words: str = ""
    wall_time: float | None = None

    def to_dict(self) -> dict[str, Any]:
        return {"model": self.model, "kind": self.kind, "verdict": self.verdict, "passed": self.passed,
                "failed_metrics": self.failed_metrics, "numbers": self.numbers, "words": self.words}


@dataclass
class AlignmentCost:
    """The reference on an engine's aligned case against the reference on the case itself."""

    model: str
    case: str
    changes: dict[str, tuple[float, float]]
    failed_metrics: list[str] = field(default_factory=list)
    numbers: dict[str, float | None] = field(default_factory=dict)
    words: str = ""

    @property
    def verdict(self) -> str:
        if not self.changes:
            return "not aligned"
        return f"{len(self.failed_metrics)} metrics beyond tolerance" if self.failed_metrics else "within tolerance"

    @property
    def costs(self) -> bool:
        """The aligned case differs from the case itself beyond a tolerance: a pass on it does not carry over."""
        return bool(self.changes and self.failed_metrics)

    def to_dict(self) -> dict[str, Any]:
        return {"model": self.model, "verdict": self.verdict, "changes": {k: list(v) for k, v in self.changes.items()},
                "failed_metrics": self.failed_metrics, "numbers": self.numbers, "words": self.words}


def _value(pair: PairResult, name: str) -> float | None:
    m = pair.metric(name)
    return None if m is None else m.value


def _verdict(pair: PairResult) -> tuple[str, bool | None, list[str]]:
    if pair.status != "ok":
        return pair.status, pair.passed, []
    failed = [m.name for m in pair.metrics if m.passed is False]
    if failed:
        return f"{len(failed)} failed", False, failed
    checked = any(m.passed for m in pair.metrics)
    return ("pass" if checked else "informational"), (True if checked else None), []


def cells(result: ComparisonResult) -> list[Cell]:
    """A cell per model and engine of one case's comparison."""
    out = []
    for pair in result.pairs:
        verdict, passed, failed = _verdict(pair)
        numbers = {"swing_amplitude_error_deg": _value(pair, "swing_amplitude_error"),
                   "creep_median_m_s": _value(pair, "creep_median"),
                   "contact_lost_share_percent": _value(pair, "contact_lost_share")}
        words = ""
        if pair.status == "ok" and pair.trajectory is not None and result.reference is not None:
            spin = _spin_down_numbers(result, pair.trajectory)
            numbers.update(spin)
            words = regime_words(result, pair)
        out.append(Cell(pair.model, pair.kind, result.case.name, verdict, passed, failed, numbers, words, pair.wall_time))
    return out


def _spin_down_numbers(result: ComparisonResult, tr: Trajectory) -> dict[str, float | None]:
    """A balanced rotor's stop against the closed form and against the reference on the case itself."""
    case = result.case
    if metrics.has_swing(case):
        return {}
    closed = metrics.spin_down_closed_form(case)
    stop = metrics.first_stop(tr.t, tr.q2dot)
    ref_stop = metrics.first_stop(result.reference.t, result.reference.q2dot)
    return {"stop_time_s": stop,
            "stop_minus_closed_form_s": None if stop is None else stop - closed["stop_time_s"],
            "stop_minus_reference_s": None if stop is None or ref_stop is None else stop - ref_stop}


def regime_words(result: ComparisonResult, pair: PairResult) -> str:
    """What the regime asks beside the metrics, answered for this run (empty where nothing is asked)."""
    case, ref = result.case, result.reference
    tr = pair.trajectory
    if not metrics.has_swing(case):
        stop = metrics.first_stop(tr.t, tr.q2dot)
        closed = metrics.spin_down_closed_form(case)["stop_time_s"]
        ref_stop = metrics.first_stop(ref.t, ref.q2dot)
        ref_text = "the reference does not stop either" if ref_stop is None else f"the reference stops at {ref_stop:.4g} s"
        if stop is None:
            return f"does not stop within {tr.t[-1]:g} s ({ref_text}; the closed form w0 J / (m g r sin phi) at {closed:.4g} s)"
        return (f"stops at {stop:.4g} s: {1e3 * (stop - closed):+.3g} ms from the closed form w0 J / (m g r sin phi) "
                f"({closed:.4g} s)" + ("" if ref_stop is None else f", {1e3 * (stop - ref_stop):+.3g} ms from the reference"))
    ref_rest = metrics.rest_state(case, ref)
    if ref_rest["at_rest"] and ref_rest["rest_time_s"] <= ref.t[0] + metrics.rolling_period(case):
        return _hold_words(case, pair)
    if ref_rest["at_rest"]:
        rest = metrics.rest_state(case, tr)
        where = f"rests from {ref_rest['rest_time_s']:.4g} s at {ref_rest['final_angle_rad'] * DEG:.3g} deg"
        if not rest["at_rest"]:
            return f"does not come to rest within {tr.t[-1]:g} s (the exact model {where})"
        creep = rest["creep_rad"] * DEG
        held = abs(creep) <= rest["band_rad"] * DEG / 2
        return (f"rests from {rest['rest_time_s']:.4g} s at {rest['final_angle_rad'] * DEG:.3g} deg and "
                + (f"is held (drift {creep:+.2g} deg)" if held else f"creeps {creep:+.3g} deg while the exact model is held")
                + f"; the exact model {where}")
    return ""


def _hold_words(case: Case, pair: PairResult) -> str:
    """Released where the exact model holds the load (it rests throughout): does this run hold it too?
    A held contact only rocks within the rolling-rock band 2 mu_s / G; one that slides moves further."""
    tr = pair.trajectory
    moved = float(np.max(np.abs(tr.q2 - tr.q2[0])))
    band = metrics.rolling_rock_bound(case)
    q1 = float(np.max(np.abs(tr.q1 - tr.q1[0]))) if np.all(np.isfinite(tr.q1)) else math.nan
    how = f"q2 moves {moved * DEG:.3g} deg" + (f", q1 {q1 * DEG:.3g} deg" if math.isfinite(q1) else "")
    if moved <= band:
        return f"holds the load ({how}; a held contact rocks within {band * DEG:.3g} deg)"
    words = f"cannot hold the load: {how} (a held contact rocks within {band * DEG:.3g} deg)"
    if pair.kind != "engine":
        return words
    mus = (pair.aligned_case or case).mu_static
    needs = abs(math.tan(case.q1_initial))
    if needs <= mus and tr.meta.get("capabilities", {}).get("regularized_friction"):
        return (words + f"; the load needs |F|/N = {needs:.3g}, within mu = {mus:.3g}, but the engine's friction is "
                "regularized (proportional to the slip below a slip speed), so a held load creeps")
    return (words + f"; the load needs |F|/N = {needs:.3g}, the engine's contact holds up to "
            f"mu = {mus:.3g}" + (" (one friction coefficient)" if pair.case_changes else ""))


def alignment_costs(result: ComparisonResult) -> list[AlignmentCost]:
    """Per engine, its aligned reference against the reference on the case itself (engines that change
    nothing of the case cost nothing)."""
    out = []
    ref = result.reference
    seen: dict[tuple, AlignmentCost] = {}
    for pair in result.pairs:
        if pair.kind != "engine" or pair.status == "unavailable":
            continue
        key = tuple(sorted(pair.case_changes.items()))
        if not pair.case_changes or pair.reference is None or ref is None:
            out.append(AlignmentCost(pair.model, result.case.name, dict(pair.case_changes)))
            continue
        if key not in seen:
            seen[key] = _cost(result, pair)
        c = seen[key]
        out.append(AlignmentCost(pair.model, result.case.name, dict(pair.case_changes), c.failed_metrics, c.numbers, c.words))
    return out


def _cost(result: ComparisonResult, pair: PairResult) -> AlignmentCost:
    case = result.case
    try:
        pc = metrics.compare_pair(case, result.reference, pair.reference, kind="engine")
    except Exception as exc:  # a reference the metrics cannot digest
        return AlignmentCost(pair.model, case.name, dict(pair.case_changes), ["metrics"], {}, f"not compared: {exc}")
    failed = [m.name for m in pc.metrics if m.passed is False]
    numbers = {name: pc.metric(name).value for name in ("swing_amplitude_error", "q2_max_error", "rest_time_error",
                                                         "final_angle_error", "stop_time_error")}
    changes = ", ".join(f"{k} {fmt(a, 4)} -> {fmt(b, 4)}" for k, (a, b) in pair.case_changes.items())
    words = f"the exact model with {changes}: " + (f"{len(failed)} metrics beyond tolerance ({', '.join(failed[:4])}"
                                                   + (", ..." if len(failed) > 4 else "") + ")" if failed else "within every tolerance")
    ref_rest = metrics.rest_state(case, result.reference)
    if ref_rest["at_rest"] and ref_rest["rest_time_s"] <= result.reference.t[0] + metrics.rolling_period(case):
        moved = float(np.max(np.abs(pair.reference.q2 - pair.reference.q2[0])))
        if moved > metrics.rolling_rock_bound(case):
            words += f"; it does not hold the load (q2 moves {moved * DEG:.3g} deg), which the exact model holds"
    return AlignmentCost(pair.model, case.name, dict(pair.case_changes), failed, numbers, words)
