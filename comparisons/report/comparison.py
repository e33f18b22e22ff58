"""Run a comparison (`plan_runs`, then every job through the one child-process runner, each with a
timeout, so one engine failing costs only its own row) and measure every pair: `run_comparison`."""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, replace
from datetime import datetime, timezone
from typing import Any, Mapping

from analytic.case import Case
from analytic.errors import BearingError
from analytic.trajectory import Trajectory

from .. import metrics
from ..run import registry
from ..run.provenance import machine_info, source_state
from ..run.runner import Events, Outcome, run_jobs
from ..units import load_case, load_run, load_tolerances
from .plan import Plan, _one_line, plan_runs
from .regime import regime_facts
from .sensitivity import load_studies
from .spec import PAPER_MODELS, Comparison
from .results import ComparisonResult, PairResult, WorkPrecisionPoint, case_key


@dataclass
class Prepared:
    """A comparison checked and planned: its case, tolerance overrides and jobs (`plan.jobs`), before any run."""

    comparison: Comparison
    case: Case
    tolerance_overrides: dict[str, dict[str, float]]
    plan: Plan


def prepare_comparison(comp: Comparison) -> Prepared:
    """Check every input (one-line `BearingError`s) and plan the runs; the case file's ``[run.reference]``
    options join the comparison's own."""
    case, tol_overrides, models, explicit = _inputs(comp)
    comp = replace(comp, reference_options={**load_run(comp.case).reference, **comp.reference_options})
    return Prepared(comp, case, tol_overrides, plan_runs(comp, case, models, explicit))


def run_comparison(comp: Comparison, jobs: int | None = None, timeout: float | None = 120.0,
                   progress: Events | None = None, figures: bool = False) -> ComparisonResult:
    """Run every simulation of `comp` and compute every pair's metrics.

    Bad input (unknown model, bad case or tolerance) raises a one-line `BearingError`
    before anything runs; a failing model or engine becomes its row's status.  `progress`
    receives the runner's events (`comparisons.run.progress.ProgressPrinter` prints them).

    While the runs go on, the parent (otherwise idle) measures each pair as soon as both of its runs
    are done and loads matplotlib; with ``figures=True`` the figures start drawing in forked children
    as soon as the metrics are in (`figures.start_figures`), beside the claims, and `write_report`
    collects them (the same PNGs as drawn there).
    """
    wall0 = time.perf_counter()
    started = datetime.now(timezone.utc)
    jobs = jobs if jobs is not None else max(1, min(2, os.cpu_count() or 1))
    prep = prepare_comparison(comp)
    done: dict[str, Outcome] = {}
    cache: dict = {}
    warmed = [not figures]

    def events(event: str, job: Any, info: Mapping[str, Any]) -> None:
        if progress is not None:
            progress(event, job, info)
        if event != "done":
            return
        done[job.key] = info["outcome"]
        _measure_pairs(prep.plan, done, prep.tolerance_overrides, cache)
        if not warmed[0]:  # the first result: every worker is busy, the parent has time for matplotlib
            warmed[0] = True
            from .figures import warm

            warm()

    outcomes = run_jobs(list(prep.plan.jobs.values()), workers=jobs, timeout=timeout, events=events)
    return assemble(prep, outcomes, started, wall0, time.perf_counter() - wall0, jobs, cache=cache,
                    figures=figures)


def assemble(prep: Prepared, outcomes: Mapping[str, Outcome], started: datetime, wall0: float, t_runs: float,
             jobs: int, cache: dict | None = None, figures: bool = False) -> ComparisonResult:
    """The `ComparisonResult` of a prepared comparison from the outcomes of its jobs (by the plan's keys):
    every pair measured, the work-precision points, the paper's models, the clearance study and the claims
    (with ``figures=True`` the figures start drawing, `figures.start_figures`, before the claims)."""
    comp, case, plan = prep.comparison, prep.case, prep.plan
    _measure_pairs(plan, outcomes, prep.tolerance_overrides, {} if cache is None else cache)
    simulate_walls = [o.simulate_wall for o in outcomes.values() if o.simulate_wall is not None]
    timing = {
        "started_utc": started.isoformat(timespec="seconds"),
        "finished_utc": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "total_wall_time_s": time.perf_counter() - wall0,
        "simulation_wall_time_s": t_runs,
        "jobs": jobs,
        "runs": {j.label or k: {"status": outcomes[k].status, "wall_time_s": outcomes[k].wall_time,
                                "simulate_wall_time_s": outcomes[k].simulate_wall} for k, j in plan.jobs.items()},
        "simulate_wall_time_sum_s": sum(simulate_walls),
        "machine": machine_info(),
        "source": source_state(),
    }
    result = ComparisonResult(comp, case, prep.tolerance_overrides, plan.pairs,
                              {k: outcomes[k] for k in plan.jobs if k.startswith("ref:")},
                              _paper_models(comp, case, outcomes), _work_precision(comp, plan, outcomes),
                              _clearance(plan, outcomes), timing, signal_cache={} if cache is None else cache)
    if figures:
        from .figures import start_figures

        result.pending_figures = start_figures(result, jobs=jobs)
    t_claims = time.perf_counter()
    if comp.claims:
        from .claims import check_claims

        result.claims = check_claims(result)
    result.regime = regime_facts(result)
    result.timing["claims_wall_time_s"] = time.perf_counter() - t_claims
    result.sensitivity = load_studies([p.model for p in plan.pairs if p.kind == "engine"])
    result.timing["total_wall_time_s"] = result.timing["comparison_wall_time_s"] = time.perf_counter() - wall0
    result.assembled_at = time.perf_counter()
    return result


def _inputs(comp: Comparison) -> tuple[Case, dict[str, dict[str, float]], list[str], bool]:
    """The case, the tolerance overrides and the models, every one checked (one-line errors)."""
    case = load_case(comp.case, **dict(comp.overrides))
    tol_overrides = load_tolerances(comp.case, metrics.UNITS)
    models, explicit = comp.resolved_models()
    for key in tol_overrides:
        if key != "*" and key not in registry.names():
            raise BearingError(f"tolerances.{key}: no model or engine of that name; known: {', '.join(registry.names())}")
    registry.get(comp.reference)  # a reference that cannot run is a one-line error now, not a failed row per pair
    return case, tol_overrides, models, explicit


def _measure_pairs(plan: Plan, outcomes: Mapping[str, Outcome], tol_overrides: dict[str, dict[str, float]],
                   ref_cache: dict) -> None:
    """Each pending pair's status, trajectories and metrics against its aligned reference, for every pair
    whose two outcomes are in `outcomes` (the others stay pending)."""
    for pair in plan.pairs:
        if pair.status != "pending" or pair.model not in outcomes or plan.pair_references[pair.model] not in outcomes:
            continue
        o, ref_o = outcomes[pair.model], outcomes[plan.pair_references[pair.model]]
        pair.status, pair.message, pair.wall_time = o.status, o.message, o.wall_time
        pair.trajectory = o.trajectory if o.ok else None
        if not ref_o.ok:
            pair.status, pair.message = "failed", f"reference failed: {ref_o.status}: {ref_o.message}"
            continue
        pair.reference = ref_o.trajectory
        if not o.ok:
            continue
        _measure(pair, ref_o.trajectory, o.trajectory, {**tol_overrides.get("*", {}), **tol_overrides.get(pair.model, {})},
                 ref_cache)


def _measure(pair: PairResult, ref: Trajectory, tr: Trajectory, overrides: dict[str, float], cache: dict) -> None:
    try:
        pc = metrics.compare_pair(pair.aligned_case, ref, tr, kind=pair.kind, overrides=overrides, cache=cache)
        pair.metrics, pair.tolerances, pair.on_grid = pc.metrics, pc.tolerances, (pc.reference, pc.test)
    except Exception as exc:  # a trajectory the metrics cannot digest is that row's failure
        pair.status, pair.message = "failed", f"metrics: {_one_line(exc)}"
    if pair.trajectory is not None:
        pair.versions = {**pair.versions, **{str(k): str(v) for k, v in pair.trajectory.meta.get("versions", {}).items()}}


def _work_precision(comp: Comparison, plan: Plan, outcomes: Mapping[str, Outcome]) -> list[WorkPrecisionPoint]:
    """Each work-precision run's swing-end and q2 errors against the first seconds of its aligned reference."""
    wp: list[WorkPrecisionPoint] = []
    windows: dict[str, Trajectory] = {}  # each reference's first seconds, cut once: compare_pair's cache holds
    cache: dict = {}  # it on the common grid with its signals for every step size of every engine against it
    for name, f, settings, key, aligned in plan.work_precision:
        o, ref_o = outcomes[key], outcomes[plan.pair_references[name]]
        amp = rms = None
        status, message = o.status, o.message
        if o.ok and ref_o.ok:
            try:
                ref_key = plan.pair_references[name]
                if ref_key not in windows:
                    windows[ref_key] = ref_o.trajectory.window(0.0, comp.work_precision.t_end)
                ref = windows[ref_key]
                ms, _ = metrics.compare_pair(aligned, ref, o.trajectory, kind="engine", cache=cache)
                amp = next(m.value for m in ms if m.name == "swing_amplitude_error")
                rms = next(m.value for m in ms if m.name == "q2_rms_error")
            except Exception as exc:
                status, message = "failed", f"metrics: {_one_line(exc)}"
        wp.append(WorkPrecisionPoint(name, f, settings, status, message, o.wall_time if o.status in ("ok", "failed") else None,
                                     amp, rms))
    return wp


def _paper_models(comp: Comparison, case: Case, outcomes: Mapping[str, Outcome]) -> dict[str, Trajectory]:
    """The paper's models on the case itself (for the claims): the reference and the one-angle models."""
    out: dict[str, Trajectory] = {}
    ref_case = outcomes[case_key(case)]
    if ref_case.ok:
        out[comp.reference] = ref_case.trajectory
    for name in PAPER_MODELS:
        o = outcomes.get(f"claims:{name}") or outcomes.get(name)
        if o is not None and o.ok and name not in out:
            out[name] = o.trajectory
    return out


def _clearance(plan: Plan, outcomes: Mapping[str, Outcome]) -> list[dict[str, Any]]:
    out = []
    for ratio, key, err in plan.clearance:
        o = outcomes.get(key) if key else None
        out.append({"ratio": ratio, "status": o.status if o else "failed", "message": o.message if o else err,
                    "trajectory": o.trajectory if o is not None and o.ok else None})
    return out
