"""Recording what each engine computes on a case: the engine runs and their references through the
one runner (`plan_engines`, `step_study_jobs`, `reference_jobs`), one engine run as a baseline record
(`engine_record`), and a whole baseline document (`record_baseline`, `baseline_document`)."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

from analytic.case import Case
from analytic.errors import BearingError, SimulationError
from analytic.trajectory import Trajectory, json_ready
from engines.base import resolve_settings

from .. import metrics
from ..run import registry
from ..run.progress import ProgressPrinter
from ..run.provenance import core_versions, engine_package, machine_info, source_state
from ..run.runner import Job, Outcome, RunFailure, run_jobs, simulation
from ..units import load_case
from .baseline import KIND, SCHEMA_VERSION
from .curves import CURVE_DT, Curves
from .drift import DRIFT_FACTOR, FLOOR_SHARE, derive_drift_tolerances

REFERENCE = "coulomb"
DEFAULT_SAMPLE_DT = 1e-4


# --------------------------------------------------------------------------- one run -> record
def _events(tr: Trajectory) -> dict[str, list[float]]:
    return {kind: [float(t) for t in times] for kind, times in sorted(tr.events.items())}


def engine_record(name: str, case: Case, aligned: Case, tr: Trajectory, ref: Trajectory) -> tuple[dict[str, Any], Curves]:
    """What a baseline keeps of one engine run `tr` (on `aligned`), with `ref` the reference on `aligned`.

    Everything is at full resolution except the curves; the drift tolerances are added by
    `derive_drift_tolerances`.  The engine package is the one the run imported (``meta["engine_package"]``
    of a run in another version's layer), else this process's.
    """
    pc = metrics.compare_pair(aligned, ref, tr, kind="engine")
    tol = pc.tolerances
    event_tol = float(tol["rolling_start_time_error"].value)
    ends = metrics.pendulum_swing_ends(aligned, tr.t, tr.q2, tr.q2dot)
    merged = metrics.phase_runs(tr.t, tr.phase, "rolling", merge_gap=event_tol, min_samples=metrics.MIN_PHASE_SAMPLES)
    curves = Curves.from_trajectory(tr, aligned)
    changes = {k: [a, b] for k, (a, b) in case.changes_to(aligned).items()}
    record = {
        "engine": name,
        "description": str(tr.meta.get("description", "")),
        "versions": {str(k): str(v) for k, v in tr.meta.get("versions", {}).items()},
        "library_versions": core_versions(),
        "engine_package": dict(tr.meta.get("engine_package") or engine_package(name)),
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


# --------------------------------------------------------------------------- runs
@dataclass
class EnginePlan:
    """One engine's run on its aligned case: its settings and the sampling step it can give."""

    name: str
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
                               f"{', '.join(registry.engine_names())}")
        reason = registry.unavailable_reason(name)
        if reason:
            raise BearingError(f"{reason} (or leave it out with --engines)")
    return out


def _sample_dt_for(dt: float, wanted: float) -> float:
    """`wanted` if it is a whole multiple of the step `dt`, else the next multiple of dt above it
    (an engine is sampled at whole steps)."""
    k = wanted / dt
    if abs(k - round(k)) <= 1e-9 * k and round(k) >= 1:
        return wanted
    return math.ceil(k - 1e-9) * dt


def plan_engines(names: Sequence[str], case: Case, sample_dt: float) -> list[EnginePlan]:
    """Each engine's aligned case and effective settings (`engines.base.resolve_settings`);
    only the adapters are needed, not their engines (the matrix runs them in other versions' layers)."""
    plans = []
    for name in names:
        sim = registry.adapter_class(name)()
        aligned = sim.aligned_case(case)
        settings = resolve_settings(sim, aligned)
        plans.append(EnginePlan(name, aligned, settings, _sample_dt_for(float(settings["dt"]), sample_dt)))
    return plans


def reference_key(case: Case, sample_dt: float) -> str:
    return f"ref:{sorted(case.physical().items())!r}@{sample_dt!r}"


def reference_jobs(plans: Sequence[EnginePlan], t_end: float) -> dict[str, Job]:
    """The reference on each distinct aligned case (and sampling) of `plans`, once."""
    jobs: dict[str, Job] = {}
    for p in plans:
        key = reference_key(p.aligned, p.sample_dt)
        jobs.setdefault(key, simulation(key, REFERENCE, p.aligned, t_end, label=f"{REFERENCE} on {p.name}'s aligned case",
                                        weight=1.0, sample_dt=p.sample_dt))
    return jobs


def failure_text(o: Outcome) -> str | None:
    """None if `o` is a complete trajectory, else why not (one line)."""
    if o.ok:
        return None
    return f"{o.value.kind}: {o.message}" if isinstance(o.value, RunFailure) else o.message


def record_baseline(case_arg: str | Path = "paper", engines: Sequence[str] | None = None, t_end: float = 15.0,
                    sample_dt: float = DEFAULT_SAMPLE_DT, timeout: float | None = 600.0, overrides: Mapping[str, Any] | None = None,
                    progress: ProgressPrinter | None = None, command: str = "",
                    workers: int = 2) -> tuple[dict[str, Any], dict[str, Curves]]:
    """Run every engine at its step and at half of it, and the reference; build the baseline document.

    Bad input raises a one-line `BearingError` before anything runs; a failed run raises
    `SimulationError` (no baseline is recorded from a failed run).
    """
    if not (isinstance(t_end, (int, float)) and math.isfinite(t_end) and t_end > 0):
        raise BearingError(f"--t-end: must be a positive number of seconds, got {t_end!r}")
    case = load_case(case_arg, **dict(overrides or {}))
    plans = plan_engines(resolve_engines(engines, registry.engine_names()), case, sample_dt)
    progress = progress or ProgressPrinter()
    jobs = {**step_study_jobs(plans, t_end), **reference_jobs(plans, t_end)}
    outcomes = run_jobs(list(jobs.values()), workers=workers, timeout=timeout, events=progress)
    runs = {}
    for p in plans:
        for label in ("dt", "dt/2"):
            why = failure_text(outcomes[f"{p.name}@{label}"])
            if why:
                raise SimulationError(f"{p.name} at {label}: {why}")
        ref = outcomes[reference_key(p.aligned, p.sample_dt)]
        if failure_text(ref):
            raise SimulationError(f"reference {REFERENCE}: {failure_text(ref)}")
        runs[p.name] = (outcomes[f"{p.name}@dt"].trajectory, outcomes[f"{p.name}@dt/2"].trajectory, ref.trajectory)
    return baseline_document(case, plans, runs, t_end, sample_dt, command, progress)


def step_study_jobs(plans: Sequence[EnginePlan], t_end: float, target=None) -> dict[str, Job]:
    """Each engine at its step and at half of it (the drift tolerances' step study); `target`
    replaces the run (``target(name, case, t_end, **options)``, e.g. a run in another version's layer)."""
    jobs = {}
    for p in plans:
        dt = float(p.settings["dt"])
        for label, opts in (("dt", {}), ("dt/2", {"dt": dt / 2})):
            key = f"{p.name}@{label}"
            job = simulation(key, p.name, p.aligned, t_end, label=f"{p.name} ({label})", weight=10.0, sample_dt=p.sample_dt, **opts)
            jobs[key] = job if target is None else Job(key, target, job.args, job.kwargs, job.label, job.weight, None, t_end)
    return jobs


def baseline_document(case: Case, plans: Sequence[EnginePlan], runs: Mapping[str, tuple[Trajectory, Trajectory, Trajectory]],
                      t_end: float, sample_dt: float, command: str,
                      progress: ProgressPrinter | None = None) -> tuple[dict[str, Any], dict[str, Curves]]:
    """The baseline document and curves from each engine's runs (at dt, at dt/2, and its reference)."""
    sections: dict[str, Any] = {}
    curves: dict[str, Curves] = {}
    for i, p in enumerate(plans, 1):
        tr, tr_half, ref = runs[p.name]
        wall0 = time.perf_counter()
        try:
            sec, cur = engine_record(p.name, case, p.aligned, tr, ref)
            half, half_cur = engine_record(p.name, case, p.aligned, tr_half, ref)
            sec["drift_tolerances"] = derive_drift_tolerances(sec, cur, half, half_cur)
        except BearingError:
            raise
        except Exception as exc:
            raise SimulationError(f"{p.name}: metrics: {type(exc).__name__}: {exc}".splitlines()[0]) from None
        dt = float(p.settings["dt"])
        sec["step_study"] = {"dt": dt, "dt_half": dt / 2, "factor": DRIFT_FACTOR, "floor_share": FLOOR_SHARE}
        sections[p.name], curves[p.name] = sec, cur
        if progress is not None:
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
                               "floor = floor_share x acceptance tolerance (package comparisons.regression)"},
        "engines": sections,
    }
    return doc, curves
