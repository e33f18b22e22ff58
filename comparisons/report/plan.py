"""What a comparison runs (for a `comparisons.report.spec.Comparison`).

For each model or engine the reference is re-run on that engine's *aligned* case (its
``aligned_case(case)``, e.g. ``mu_static = mu_kinetic`` for a one-coefficient engine), so
each pair compares like with like; the pair records which case values changed and the
engine's alignment notes.  Besides the pairs, a comparison runs

* a work-precision study per engine: the engine at its default step ``dt`` times each of
  `WorkPrecision.factors` over a short `WorkPrecision.t_end`, error against the aligned
  reference's first seconds, and wall time;
* the reference at several bearing radii (`ClearanceStudy`), for the paper's claim that
  rolling lasts longer as R/r grows;
* the paper's one-angle models on the case itself, for the claims (`comparisons.report.claims`).

`plan_runs` turns a `Comparison` into the jobs (`comparisons.run.runner.Job`) and the pairs
waiting for them; every job is independent.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Sequence

from analytic.case import Case
from analytic.errors import BearingError, EngineUnavailable
from engines.base import resolve_settings

from ..run import registry
from ..run.runner import Job, simulation
from .results import PairResult, case_key
from .spec import PAPER_MODELS, Comparison

@dataclass
class Plan:
    """The jobs of a comparison and what each result is for."""

    jobs: dict[str, Job] = field(default_factory=dict)
    pairs: list[PairResult] = field(default_factory=list)
    pair_references: dict[str, str] = field(default_factory=dict)  # model -> key of its reference run
    work_precision: list[tuple[str, float, dict[str, Any], str, Case]] = field(default_factory=list)
    clearance: list[tuple[float, str | None, str]] = field(default_factory=list)  # (ratio, job key, error)


def _weight(per_15_s: float, t_end: float) -> float:
    """A run's weight for the runner, which starts the heaviest first: its expected cost, `per_15_s` for 15 s
    simulated (an engine 10, the reference 1, a one-angle model 0.5), in proportion to its simulated time,
    so that a suite's 60-s runs start before its 5-s ones and no long run is left for the end."""
    return per_15_s * t_end / 15.0


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0] if text else ''}".rstrip(": ")


def engine_settings(name: str, case: Case) -> dict[str, Any] | None:
    """The engine's effective settings on `case` (defaults, its preset, the case's engines table and the
    defaults derived from them: `engines.base.resolve_settings`), None for models."""
    if registry.kind(name) != "engine":
        return None
    return resolve_settings(registry.get(name), case)


def plan_runs(comp: Comparison, case: Case, models: Sequence[str], explicit: bool) -> Plan:
    """Every run of `comp` on `case`: the reference on the case and on each aligned case, each model
    and engine, the work-precision runs, the one-angle models for the claims and the clearance study.

    Bad input (a bad setting in the case's engines table) raises a one-line `BearingError`; an
    engine that cannot run becomes its pair's status.
    """
    plan = Plan()
    _add_reference(plan, comp, case, f"{comp.reference} (reference)", comp.t_end)
    for name in models:
        _add_pair(plan, comp, case, name, explicit)
    if comp.claims:
        for name in PAPER_MODELS:
            if name != comp.reference and name not in plan.jobs:
                plan.jobs[f"claims:{name}"] = simulation(f"claims:{name}", name, case, comp.t_end, label=f"{name} (claims)",
                                                         weight=_weight(0.5, comp.t_end), sample_dt=comp.sample_dt)
    if comp.clearance is not None:
        _add_clearance(plan, comp, case)
    return plan


def _add_reference(plan: Plan, comp: Comparison, c: Case, label: str, t_end: float) -> str:
    key = case_key(c) + (f"@{t_end:g}" if t_end != comp.t_end else "")
    if key not in plan.jobs:
        plan.jobs[key] = simulation(key, comp.reference, c, t_end, label=label, weight=_weight(1.0, t_end), sample_dt=comp.sample_dt,
                                    **comp.reference_options)
    return key


def _add_pair(plan: Plan, comp: Comparison, case: Case, name: str, explicit: bool) -> None:
    """The pair of `name`: its run on its aligned case, that case's reference run and its work-precision runs."""
    kind = registry.kind(name)
    reason = registry.unavailable_reason(name)
    if reason:
        plan.pairs.append(PairResult(name, kind, "unavailable", reason, requested=explicit))
        return
    try:
        sim = registry.get(name)
    except EngineUnavailable as exc:  # the package is there but does not import
        plan.pairs.append(PairResult(name, kind, "unavailable", str(exc), requested=explicit))
        return
    try:
        if kind == "engine" and hasattr(sim, "aligned_parameters"):
            sim.aligned_parameters(case)  # the case's settings for this engine, checked before anything runs
        aligned = sim.aligned_case(case)
        notes = list(sim.alignment_notes(case))
    except BearingError:
        raise
    except Exception as exc:
        plan.pairs.append(PairResult(name, kind, "failed", f"aligning the case: {_one_line(exc)}", requested=explicit))
        return
    changes = case.changes_to(aligned)
    ref_label = f"{comp.reference} on {name}'s aligned case" if changes else f"{comp.reference} (reference)"
    plan.pairs.append(PairResult(name, kind, "pending", "", getattr(sim, "description", ""), aligned_case=aligned,
                                 case_changes=changes, alignment_notes=notes, requested=explicit,
                                 versions=dict(sim.versions()) if hasattr(sim, "versions") else {}))
    plan.pair_references[name] = _add_reference(plan, comp, aligned, ref_label, comp.t_end)
    plan.jobs[name] = simulation(name, name, aligned, comp.t_end, label=name, weight=_weight(10.0 if kind == "engine" else 0.5, comp.t_end),
                                 sample_dt=comp.sample_dt)
    if kind == "engine" and comp.work_precision is not None:
        _add_work_precision(plan, comp, name, aligned)


def _add_work_precision(plan: Plan, comp: Comparison, name: str, aligned: Case) -> None:
    """The engine at its default step times each factor, all sampled at the coarsest step."""
    try:
        settings = engine_settings(name, aligned)
    except BearingError:
        raise
    except Exception:  # the main run reports what is wrong with this engine
        settings = None
    if not settings or "dt" not in settings:
        return
    base = float(settings["dt"])
    wp_dt = base * max(comp.work_precision.factors)
    for f in comp.work_precision.factors:
        key = f"wp:{name}:{f:g}"
        plan.jobs[key] = simulation(key, name, aligned, comp.work_precision.t_end,
                                    label=f"{name} dt x{f:g} ({comp.work_precision.t_end:g} s, work-precision)",
                                    weight=5.0, sample_dt=wp_dt, dt=base * f)
        plan.work_precision.append((name, f, {"dt": base * f}, key, aligned))


def _add_clearance(plan: Plan, comp: Comparison, case: Case) -> None:
    t_end = min(comp.clearance.t_end, comp.t_end)
    for ratio in comp.clearance.ratios:
        try:
            c = case.with_values(bearing_radius=ratio * case.journal_radius)
        except BearingError as exc:
            plan.clearance.append((ratio, None, str(exc)))
            continue
        key = f"clearance:{ratio:g}"
        plan.jobs[key] = simulation(key, comp.reference, c, t_end, label=f"{comp.reference} at R/r = {ratio:g} ({t_end:g} s)",
                                    weight=_weight(0.8, t_end), sample_dt=comp.sample_dt, **comp.reference_options)
        plan.clearance.append((ratio, key, ""))
