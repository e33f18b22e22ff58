"""``bearing-crosscheck check``: re-run the baseline's engines (and their references) through the one
runner and compare every quantity with the baseline, not with the reference (`run_check`)."""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

from analytic.case import Case
from analytic.trajectory import atomic_write, json_ready

from ..run.progress import ProgressPrinter
from ..run.runner import run_jobs, simulation
from ..units import load_case
from .baseline import Baseline, curves_dir, default_path, load_baseline
from .curves import CURVE_DT, Curves, write_gz
from .drift import DriftRow, compare_records, versions_text
from .errors import BaselineError
from .figures import overlay_figure
from .record import REFERENCE, EnginePlan, engine_record, failure_text, plan_engines, reference_jobs, reference_key, resolve_engines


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
    timing: dict[str, Any] = field(default_factory=dict)  # jobs, the simulate() calls' walls, overhead (volatile)

    @property
    def exit_code(self) -> int:
        return 0 if all(e.status == "ok" for e in self.engines) else 1


def run_check(baseline_path: str | Path | None = None, case_arg: str | Path = "paper", engines: Sequence[str] | None = None,
              overrides: Mapping[str, Any] | None = None, timeout: float | None = 600.0,
              progress: ProgressPrinter | None = None, write_obtained: bool = True, workers: int = 2) -> CheckResult:
    """Re-run the baseline's engines on the case and compare every quantity with the baseline.

    Bad input, a missing or broken baseline or one for another case raise a one-line
    `BearingError` (exit 2) before anything runs.  A run that fails (exception, crash,
    timeout) is that engine's row.
    """
    wall0 = time.perf_counter()
    case = load_case(case_arg, **dict(overrides or {}))
    path = Path(baseline_path) if baseline_path is not None else default_path(case.name)
    base = load_baseline(path)
    if base.case_name != case.name:
        raise BaselineError(f"{path}: a baseline for case {base.case_name!r}, not {case.name!r}")
    names = resolve_engines([n for n in engines] if engines else None, base.engines)
    for name in names:
        base.section(name)
        base.verified_text(name)  # a damaged or edited CSV fails here, before anything runs (parsed later)
    t_end = float(base.doc["t_end"])
    plans = plan_engines(names, case, float(base.doc["sample_dt"]))
    progress = progress or ProgressPrinter()
    # the first round of engines, then the references (weight 1, short), then the other engines: each engine that
    # finishes is compared while the others still run, instead of every comparison waiting for the last run
    jobs = {p.name: simulation(p.name, p.name, p.aligned, t_end, label=p.name, weight=10.0 if i < workers else 0.5,
                               sample_dt=p.sample_dt) for i, p in enumerate(plans)}
    checked: dict[str, EngineCheck] = {}
    done: dict[str, Any] = {}

    def check_ready(outcomes: Mapping[str, Any]) -> None:
        """Compare every engine whose run and reference run are both done (while the others still run)."""
        for i, p in enumerate(plans, 1):
            ref_key = reference_key(p.aligned, p.sample_dt)
            if p.name in checked or p.name not in outcomes or ref_key not in outcomes:
                continue
            o, ref = outcomes[p.name], outcomes[ref_key]
            why = failure_text(o) or (f"reference {REFERENCE}: {failure_text(ref)}" if failure_text(ref) else None)
            checked[p.name] = ec = _engine_check(base, case, p, o.trajectory, ref.trajectory, why, o.wall_time, write_obtained)
            progress.line(f"[{i}/{len(plans)}] {p.name}: " + (f"FAILED: {ec.message}" if ec.status == "failed"
                                                             else f"{ec.message} ({ec.versions}; {ec.wall_time:.1f} s)"))

    def events(event: str, job: Any, info: Mapping[str, Any]) -> None:
        progress(event, job, info)
        if event == "done":
            done[job.key] = info["outcome"]
            check_ready(done)

    outcomes = run_jobs(list({**jobs, **reference_jobs(plans, t_end)}.values()), workers=workers, timeout=timeout,
                        events=events)
    check_ready(outcomes)
    results = [checked[p.name] for p in plans]
    wall = time.perf_counter() - wall0
    sims = sum(o.simulate_wall for o in outcomes.values() if o.simulate_wall is not None)
    timing = {"jobs": workers, "runs": len(outcomes), "simulate_wall_time_sum_s": sims, "total_wall_time_s": wall,
              "overhead_inside_s": wall - sims / max(1, workers)}
    return CheckResult(path, case.name, t_end, results, wall, timing)


def _engine_check(base: Baseline, case: Case, p: EnginePlan, tr, ref, why: str | None, wall: float,
                  write_obtained: bool) -> EngineCheck:
    """One engine's rows: every quantity against its baseline section, or the failure as its one row."""
    sec = base.section(p.name)
    notes = _differences(sec, p)
    if why is None:
        curves = base.curves(p.name)  # a curves file that is not what it claims: a BaselineError (exit 2), not drift
        try:
            new, new_curves = engine_record(p.name, case, p.aligned, tr, ref)
            rows = compare_records(sec, curves, new, new_curves)
        except Exception as exc:  # a trajectory the metrics cannot digest is that engine's row
            why = f"metrics: {type(exc).__name__}: {exc}".splitlines()[0]
    if why is not None:
        return EngineCheck(p.name, "failed", why, versions_text(sec, None), [
            DriftRow(p.name, "run", "", "completed", "failed", None, None, True, why)], notes, wall)
    ec = EngineCheck(p.name, "drift" if any(r.drifted for r in rows) else "ok", "", versions_text(sec, new), rows, notes, wall)
    ec.message = (f"{len(ec.drifted)} of {len(rows)} quantities beyond tolerance" if ec.drifted
                  else f"no drift: {sum(r.drifted is False for r in rows)} quantities within tolerance")
    if write_obtained:
        ec.obtained = _obtained(base, p.name, new, new_curves, ec)
    return ec


def _differences(sec: Mapping[str, Any], p: EnginePlan) -> list[str]:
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
