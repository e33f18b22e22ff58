"""A comparison: one case, a reference model and a list of models and engines.

For each model or engine the reference is re-run on that engine's *aligned* case (its
``aligned_case(case)``, e.g. ``mu_static = mu_kinetic`` for a one-coefficient engine),
so each pair compares like with like; the pair records which case values changed and the
engine's alignment notes.  The runs are independent and go to worker processes
(`execute`, forked, ``jobs`` at a time), each with a timeout, so one engine failing
(exception, NaN, timeout, crash) costs only its own row.

Besides the pairs, a comparison runs

* a work-precision study per engine: the engine at its default step ``dt`` times each of
  `WorkPrecision.factors` over a short `WorkPrecision.t_end`, error against the aligned
  reference's first seconds, and wall time;
* the reference at several bearing radii (`ClearanceStudy`), for the paper's claim that
  rolling lasts longer as R/r grows;
* the paper's one-angle models on the case itself, for the claims (`comparisons.claims`).
"""

from __future__ import annotations

import multiprocessing as mp
import multiprocessing.connection  # noqa: F401  (mp.connection.wait)
import os
import platform
import sys
import time
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence


from analytic.case import Case
from analytic.errors import BearingError, EngineUnavailable
from analytic.trajectory import Trajectory

from . import metrics, registry
from .isolation import IsolatedRun, RunFailure, incomplete, run_here
from .units import load_case, load_tolerances

PAPER_MODELS = ("coulomb", "dahl", "friction-circle", "viscous")


# --------------------------------------------------------------------------- plan
@dataclass(frozen=True)
class WorkPrecision:
    """Each engine at ``dt * factor`` for every factor, over `t_end` seconds (kept short: it is a cost study)."""

    t_end: float = 3.0
    factors: tuple[float, ...] = (4.0, 2.0, 1.0)


@dataclass(frozen=True)
class ClearanceStudy:
    """The reference at these bearing radii (in units of the journal radius), `t_end` seconds each."""

    ratios: tuple[float, ...] = (1.002, 1.01, 1.05, 1.2)
    t_end: float = 15.0


@dataclass(frozen=True)
class Comparison:
    """What to compare: a case (name or path, plus overrides), a reference and models."""

    case: str | Path = "paper"
    models: Sequence[str] | None = None  # None: every registered model and engine but the reference
    reference: str = "coulomb"
    t_end: float = 15.0
    sample_dt: float = 1e-4
    overrides: Mapping[str, Any] = field(default_factory=dict)
    work_precision: WorkPrecision | None = WorkPrecision()
    clearance: ClearanceStudy | None = ClearanceStudy()
    claims: bool = True

    def resolved_models(self) -> tuple[list[str], bool]:
        """The model list (names checked, reference removed) and whether it was given explicitly."""
        registry.kind(self.reference)  # one-line error for an unknown name
        if self.models is None:
            return [n for n in registry.names() if n != self.reference], False
        out = []
        for name in self.models:
            registry.kind(name)
            if name != self.reference and name not in out:
                out.append(name)
        return out, True


# --------------------------------------------------------------------------- runs
@dataclass(frozen=True)
class Run:
    """One simulation to do."""

    key: str
    model: str
    case: Case
    t_end: float
    sample_dt: float
    settings: Mapping[str, Any] = field(default_factory=dict)
    label: str = ""
    weight: float = 1.0  # expected cost, for scheduling (largest first)


@dataclass
class Outcome:
    """What became of a `Run`: ``status`` is ok, failed, nan, timeout or unavailable."""

    key: str
    status: str
    message: str
    trajectory: Trajectory | None
    wall_time: float

    @property
    def ok(self) -> bool:
        return self.status == "ok"


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0] if text else ''}".rstrip(": ")


def _outcome(run: Run, result: Trajectory | RunFailure) -> Outcome:
    """A run's result as its row: a failure's kind, a NaN or an early stop (trajectory kept)."""
    if isinstance(result, RunFailure):
        status = result.kind if result.kind in ("timeout", "unavailable") else "failed"
        return Outcome(run.key, status, result.message, None, result.wall_time)
    wall = float(result.meta.get("wall_time", 0.0))
    problem = incomplete(result, run.t_end)
    if problem is None:
        return Outcome(run.key, "ok", str(result.meta.get("message", "reached t_end")), result, wall)
    status, message = problem
    return Outcome(run.key, "nan", message, None, wall) if status == "nan" else Outcome(run.key, "failed", message, result, wall)


def _warm_up(runs: Sequence[Run]) -> None:
    """Run each reference model once, briefly, before forking: the compiled (numba) kernels are then
    loaded once here and shared, instead of loaded from the cache in every worker (~1 s each)."""
    seen = set()
    for run in runs:
        if run.model in seen or registry.kind(run.model) != "model":
            continue
        seen.add(run.model)
        try:
            registry.get(run.model).simulate(run.case, t_end=min(0.01, run.t_end), sample_dt=None)
        except Exception:
            pass  # the real run reports it


ProgressHook = Callable[[str, Run, Mapping[str, Any]], None]  # (event: plan/start/progress/done, run, info)


def execute(runs: Sequence[Run], jobs: int = 2, timeout: float | None = 120.0, progress: ProgressHook | None = None) -> dict[str, Outcome]:
    """Do every run, `jobs` at a time, each in a forked child (`IsolatedRun`; in this process,
    `run_here`, if ``jobs == 1`` or fork is unavailable); a run over `timeout` seconds is stopped."""
    order = sorted(runs, key=lambda r: -r.weight)
    out: dict[str, Outcome] = {}
    hook = progress or (lambda *a: None)

    def reporter(run: Run) -> Callable[[float, float], None]:
        return lambda t, t_end: hook("progress", run, {"t": t, "t_end": t_end})

    def done(run: Run, result: Trajectory | RunFailure) -> None:
        out[run.key] = outcome = _outcome(run, result)
        hook("done", run, {"outcome": outcome})

    if jobs <= 1 or "fork" not in mp.get_all_start_methods():
        for run in order:
            hook("start", run, {})
            done(run, run_here(run.model, run.case, run.t_end, reporter(run), timeout, sample_dt=run.sample_dt, **run.settings))
        return out
    _warm_up(order)
    pending, running = list(order), {}
    try:
        while pending or running:
            while pending and len(running) < jobs:
                run = pending.pop(0)
                running[run.key] = run, IsolatedRun(run.model, run.case, run.t_end, timeout, reporter(run),
                                                    sample_dt=run.sample_dt, **run.settings)
                hook("start", run, {})
            mp.connection.wait([h for _, child in running.values() for h in child.handles], timeout=0.2)
            for key, (run, child) in list(running.items()):
                result = child.poll()
                if result is not None:
                    del running[key]
                    done(run, result)
    finally:
        for _, child in running.values():
            child.kill()
    return out


# --------------------------------------------------------------------------- results
@dataclass
class PairResult:
    """A model or engine against the reference on its aligned case."""

    model: str
    kind: str  # "engine" or "model"
    status: str
    message: str
    description: str = ""
    trajectory: Trajectory | None = None
    reference: Trajectory | None = None
    aligned_case: Case | None = None
    case_changes: dict[str, tuple[float, float]] = field(default_factory=dict)
    alignment_notes: list[str] = field(default_factory=list)
    metrics: list[metrics.Metric] = field(default_factory=list)
    tolerances: dict[str, metrics.Tolerance] = field(default_factory=dict)
    wall_time: float | None = None
    versions: dict[str, str] = field(default_factory=dict)
    requested: bool = False
    on_grid: tuple[Trajectory, Trajectory] | None = None  # (reference, trajectory) on the pair's common grid

    @property
    def passed(self) -> bool | None:
        """True: every checked metric passed; False: a metric failed or the run failed; None: skipped."""
        if self.status == "unavailable" and not self.requested:
            return None
        if self.status != "ok":
            return False
        return not any(m.passed is False for m in self.metrics)

    def metric(self, name: str) -> metrics.Metric | None:
        return next((m for m in self.metrics if m.name == name), None)


@dataclass
class WorkPrecisionPoint:
    engine: str
    factor: float
    settings: dict[str, Any]
    status: str
    message: str
    wall_time: float | None
    swing_amplitude_error: float | None  # deg, worst
    q2_rms_error: float | None  # deg


@dataclass
class ComparisonResult:
    """Everything a report needs."""

    comparison: Comparison
    case: Case
    tolerance_overrides: dict[str, dict[str, float]]
    pairs: list[PairResult]
    reference_runs: dict[str, Outcome]
    paper_models: dict[str, Trajectory]
    work_precision: list[WorkPrecisionPoint]
    clearance: list[dict[str, Any]]
    timing: dict[str, Any]
    claims: list[Any] = field(default_factory=list)

    @property
    def reference(self) -> Trajectory | None:
        """The reference on the case itself (not aligned)."""
        o = self.reference_runs.get(_case_key(self.case))
        return o.trajectory if o is not None and o.ok else None

    @property
    def passed(self) -> bool:
        return all(p.passed is not False for p in self.pairs)


def _case_key(case: Case) -> str:
    return "ref:" + repr(sorted(case.physical().items()))


def case_changes(case: Case, aligned: Case) -> dict[str, tuple[float, float]]:
    """The case values an alignment changed: {key: (case value, aligned value)}."""
    a, b = case.physical(), aligned.physical()
    return {k: (a[k], b[k]) for k in a if a[k] != b[k]}


def machine_info() -> dict[str, Any]:
    return {"platform": platform.platform(), "machine": platform.machine(), "processor": platform.processor() or "unknown",
            "cpu_count": os.cpu_count(), "python": sys.version.split()[0], "implementation": platform.python_implementation()}


def source_state() -> dict[str, Any]:
    """The git commit of the source tree and its uncommitted changes under analytic/, engines/, comparisons/."""
    import subprocess

    root = Path(__file__).resolve().parent.parent
    try:
        commit = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5)
        status = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--", "analytic", "engines", "comparisons"],
                                capture_output=True, text=True, timeout=5)
    except (OSError, subprocess.SubprocessError):
        return {"commit": "unknown (no git)"}
    if commit.returncode != 0:
        return {"commit": "unknown (not a git checkout)"}
    return {"commit": commit.stdout.strip(), "uncommitted": sorted(line[3:] for line in status.stdout.splitlines() if line.strip())}


def _model_settings(name: str, case: Case) -> dict[str, Any] | None:
    """The engine's effective settings on `case` (defaults, then the case's engines table), None for models."""
    if registry.kind(name) != "engine":
        return None
    from engines.base import merge_settings

    sim = registry.get(name)
    return merge_settings(name, sim.default_settings(case), case, {})


def run_comparison(comp: Comparison, jobs: int | None = None, timeout: float | None = 120.0,
                   progress: ProgressHook | None = None) -> ComparisonResult:
    """Run every simulation of `comp` and compute every pair's metrics.

    Bad input (unknown model, bad case or tolerance) raises a one-line `BearingError`
    before anything runs; a failing model or engine becomes its row's status.
    """
    wall0 = time.perf_counter()
    started = datetime.now(timezone.utc)
    jobs = jobs if jobs is not None else max(1, min(2, os.cpu_count() or 1))
    case = load_case(comp.case, **dict(comp.overrides))
    tol_overrides = load_tolerances(comp.case, metrics.UNITS)
    models, explicit = comp.resolved_models()
    for key in tol_overrides:
        if key != "*" and key not in registry.names():
            raise BearingError(f"tolerances.{key}: no model or engine of that name; known: {', '.join(registry.names())}")
    registry.get(comp.reference)  # a reference that cannot run is a one-line error now, not a failed row per pair

    runs: dict[str, Run] = {}
    pairs: list[PairResult] = []
    pair_keys: dict[str, str] = {}
    wp_plan: list[tuple[str, float, dict[str, Any], str, Case]] = []

    def add_reference(c: Case, label: str, t_end: float, key: str | None = None) -> str:
        key = key or _case_key(c) + (f"@{t_end:g}" if t_end != comp.t_end else "")
        if key not in runs:
            runs[key] = Run(key, comp.reference, c, t_end, comp.sample_dt, {}, label, weight=1.0)
        return key

    add_reference(case, f"{comp.reference} (reference)", comp.t_end)
    for name in models:
        kind = registry.kind(name)
        reason = registry.unavailable_reason(name)
        if reason:
            pairs.append(PairResult(name, kind, "unavailable", reason, requested=explicit))
            continue
        try:
            sim = registry.get(name)
        except EngineUnavailable as exc:  # the package is there but does not import
            pairs.append(PairResult(name, kind, "unavailable", str(exc), requested=explicit))
            continue
        try:
            if kind == "engine" and hasattr(sim, "aligned_parameters"):
                sim.aligned_parameters(case)  # the case's settings for this engine, checked before anything runs
            aligned = sim.aligned_case(case)
            notes = list(sim.alignment_notes(case))
        except BearingError:
            raise
        except Exception as exc:
            pairs.append(PairResult(name, kind, "failed", f"aligning the case: {_one_line(exc)}", requested=explicit))
            continue
        changes = case_changes(case, aligned)
        ref_label = f"{comp.reference} on {name}'s aligned case" if changes else f"{comp.reference} (reference)"
        pair = PairResult(name, kind, "pending", "", getattr(sim, "description", ""), aligned_case=aligned,
                          case_changes=changes, alignment_notes=notes, requested=explicit,
                          versions=dict(sim.versions()) if hasattr(sim, "versions") else {})
        pairs.append(pair)
        pair_keys[name] = add_reference(aligned, ref_label, comp.t_end)
        runs[name] = Run(name, name, aligned, comp.t_end, comp.sample_dt, {}, name, weight=10.0 if kind == "engine" else 0.5)
        if kind == "engine" and comp.work_precision is not None:
            try:
                settings = _model_settings(name, aligned)
            except BearingError:
                raise
            except Exception:  # the main run reports what is wrong with this engine
                settings = None
            if settings and "dt" in settings:
                base = float(settings["dt"])
                coarsest = max(comp.work_precision.factors)
                wp_dt = base * coarsest
                for f in comp.work_precision.factors:
                    key = f"wp:{name}:{f:g}"
                    runs[key] = Run(key, name, aligned, comp.work_precision.t_end, wp_dt, {"dt": base * f},
                                    f"{name} dt x{f:g} ({comp.work_precision.t_end:g} s, work-precision)", weight=5.0)
                    wp_plan.append((name, f, {"dt": base * f}, key, aligned))
    if comp.claims:
        for name in PAPER_MODELS:
            if name == comp.reference:
                continue
            if name not in runs:
                runs[f"claims:{name}"] = Run(f"claims:{name}", name, case, comp.t_end, comp.sample_dt, {}, f"{name} (claims)", 0.5)
    clearance_keys = []
    if comp.clearance is not None:
        for ratio in comp.clearance.ratios:
            try:
                c = case.with_values(bearing_radius=ratio * case.journal_radius)
            except BearingError as exc:
                clearance_keys.append((ratio, None, str(exc)))
                continue
            key = f"clearance:{ratio:g}"
            runs[key] = Run(key, comp.reference, c, min(comp.clearance.t_end, comp.t_end), comp.sample_dt, {},
                            f"{comp.reference} at R/r = {ratio:g} ({min(comp.clearance.t_end, comp.t_end):g} s)", 0.8)
            clearance_keys.append((ratio, key, ""))

    if progress is not None:
        progress("plan", None, {"total": len(runs)})
    outcomes = execute(list(runs.values()), jobs=jobs, timeout=timeout, progress=progress)
    t_runs = time.perf_counter() - wall0

    # pairs
    ref_cache: dict = {}
    for pair in pairs:
        if pair.status != "pending":
            continue
        o = outcomes[pair.model]
        ref_o = outcomes[pair_keys[pair.model]]
        pair.status, pair.message, pair.wall_time = o.status, o.message, o.wall_time
        pair.trajectory = o.trajectory if o.ok else None
        if not ref_o.ok:
            pair.status, pair.message = "failed", f"reference failed: {ref_o.status}: {ref_o.message}"
            continue
        pair.reference = ref_o.trajectory
        if not o.ok:
            continue
        overrides = {**tol_overrides.get("*", {}), **tol_overrides.get(pair.model, {})}
        try:
            pc = metrics.compare_pair(pair.aligned_case, ref_o.trajectory, o.trajectory, kind=pair.kind, overrides=overrides,
                                      cache=ref_cache)
            pair.metrics, pair.tolerances, pair.on_grid = pc.metrics, pc.tolerances, (pc.reference, pc.test)
        except Exception as exc:  # a trajectory the metrics cannot digest is that row's failure
            pair.status, pair.message = "failed", f"metrics: {_one_line(exc)}"
        if pair.trajectory is not None:
            pair.versions = {**pair.versions, **{str(k): str(v) for k, v in pair.trajectory.meta.get("versions", {}).items()}}

    # work-precision
    wp: list[WorkPrecisionPoint] = []
    for name, f, settings, key, aligned in wp_plan:
        o = outcomes[key]
        ref_o = outcomes[pair_keys[name]]
        amp = rms = None
        status, message = o.status, o.message
        if o.ok and ref_o.ok:
            try:
                ref = ref_o.trajectory.window(0.0, comp.work_precision.t_end)
                ms, _ = metrics.compare_pair(aligned, ref, o.trajectory, kind="engine")
                amp = next(m.value for m in ms if m.name == "swing_amplitude_error")
                rms = next(m.value for m in ms if m.name == "q2_rms_error")
            except Exception as exc:
                status, message = "failed", f"metrics: {_one_line(exc)}"
        wp.append(WorkPrecisionPoint(name, f, settings, status, message, o.wall_time if o.status in ("ok", "failed") else None,
                                     amp, rms))

    paper_models: dict[str, Trajectory] = {}
    ref_case = outcomes[_case_key(case)]
    if ref_case.ok:
        paper_models[comp.reference] = ref_case.trajectory
    for name in PAPER_MODELS:
        o = outcomes.get(f"claims:{name}") or outcomes.get(name)
        if o is not None and o.ok and name not in paper_models:
            paper_models[name] = o.trajectory
    clearance = []
    for ratio, key, err in clearance_keys:
        o = outcomes.get(key) if key else None
        clearance.append({"ratio": ratio, "status": o.status if o else "failed", "message": o.message if o else err,
                          "trajectory": o.trajectory if o is not None and o.ok else None})

    timing = {
        "started_utc": started.isoformat(timespec="seconds"),
        "finished_utc": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "total_wall_time_s": time.perf_counter() - wall0,
        "simulation_wall_time_s": t_runs,
        "jobs": jobs,
        "runs": {r.label or k: {"status": outcomes[k].status, "wall_time_s": outcomes[k].wall_time} for k, r in runs.items()},
        "machine": machine_info(),
        "source": source_state(),
    }
    result = ComparisonResult(comp, case, tol_overrides, pairs, {k: outcomes[k] for k in runs if k.startswith("ref:")},
                              paper_models, wp, clearance, timing)
    if comp.claims:
        from .claims import check_claims

        result.claims = check_claims(result)
    result.timing["total_wall_time_s"] = result.timing["comparison_wall_time_s"] = time.perf_counter() - wall0
    return result
