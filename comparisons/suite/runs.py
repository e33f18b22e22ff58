"""Every run of a suite in one go: each case prepared as a report would be (`prepare_comparison`), the
jobs of all cases run together through the one runner (or on a Dask cluster), and each case's
`ComparisonResult` assembled from its outcomes (`assemble`).

A finished run is kept in ``DIR/runs/<key>.npz`` (its trajectory, exactly) with ``<key>.json`` (its
status and wall time), the key a hash of what the run depends on: model, case values and engine
settings, simulated time, options and the installed versions of the software it runs on (as a sweep's
task id).  A suite resumed into the same folder takes those and runs only the rest; a run that failed is
run again (its cause may be gone: a timeout, a missing engine since installed).
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from concurrent.futures import Executor, as_completed
from dataclasses import dataclass, replace
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import numpy as np

from analytic.trajectory import Trajectory, TrajectoryFormatError, atomic_write, json_ready

from ..report import ComparisonResult, Prepared, assemble, prepare_comparison
from ..run.provenance import software
from ..run.runner import Events, Job, Outcome, outcome, run_here, run_jobs
from .spec import SuiteSpec
from .verdicts import AlignmentCost, Cell, alignment_costs, cells


@dataclass
class SuiteResult:
    """Every case's comparison result and its two matrices' cells, by case name, with what the suite
    took from earlier runs."""

    spec: SuiteSpec
    results: dict[str, ComparisonResult]
    cells: dict[str, list[Cell]]
    costs: dict[str, list[AlignmentCost]]
    reused: int
    ran: int
    timing: dict[str, Any]


def run_key(job: Job) -> str:
    """The hash of everything a run's result depends on (not where or when it runs)."""
    model, case, t_end = job.args
    blob = json.dumps([model, json_ready(case.to_dict()), t_end, json_ready(dict(job.kwargs)), software(model)],
                      sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:20]


class RunCache:
    """The finished runs of a suite folder (``DIR/runs/``)."""

    def __init__(self, folder: Path):
        self.folder = folder

    def load(self, job: Job) -> Outcome | None:
        key = run_key(job)
        record, data = self.folder / f"{key}.json", self.folder / f"{key}.npz"
        if not (record.exists() and data.exists()):
            return None
        try:
            info = json.loads(record.read_text())
            return Outcome(job.key, info["status"], info["message"], Trajectory.from_npz(data), float(info["wall_time"]))
        except (OSError, ValueError, KeyError, TrajectoryFormatError):
            return None  # a damaged record is run again, not trusted

    def store(self, job: Job, o: Outcome) -> None:
        if not o.ok or o.trajectory is None:
            return
        key = run_key(job)
        o.trajectory.to_npz(self.folder / f"{key}.npz")
        atomic_write(self.folder / f"{key}.json", json.dumps({"status": o.status, "message": o.message,
                                                            "wall_time": o.wall_time, "label": job.name}) + "\n")


def _on(executor: Executor, jobs: list[Job], timeout: float | None, hook: Events) -> dict[str, Outcome]:
    """Each job submitted to `executor` (a Dask client's), which runs it in its workers (`run_here`)."""
    started = {}
    futures = {}
    for job in jobs:
        started[job.key] = time.perf_counter()
        futures[executor.submit(run_here, *job.args, timeout=timeout, **job.kwargs)] = job
        hook("start", job, {})
    out = {}
    for fut in as_completed(futures):
        job = futures[fut]
        try:
            result = fut.result()
        except Exception as exc:  # the worker itself died (e.g. a Dask KilledWorker)
            from ..run.runner import failure

            result = failure(job.model or job.name, exc, time.perf_counter() - started[job.key])
        out[job.key] = o = outcome(job, result, time.perf_counter() - started[job.key])
        hook("done", job, {"outcome": o})
    return out


def assemble_cases(prepared: dict[str, Prepared], outcomes: dict[str, Outcome], started: datetime, wall0: float,
                   t_runs: float, workers: int) -> dict[str, tuple[ComparisonResult, list[Cell], list[AlignmentCost]]]:
    """Each case's result (`assemble`: every pair's metrics, the claims), its verdict cells and its alignment
    costs, from the suite's outcomes (keyed ``case|job``).  The cases are independent: they are measured in
    forked children, `workers` at a time, the largest first, each sending its result back with the runs'
    trajectories and their channels by reference (the jobs' ``shared``: a pair's samples on a grid its runs
    already had share them; the arrays it made come through the runner's spill file) and without the
    claims' signal cache.  A case whose child failed is measured here, where its error shows."""
    shared = {}  # the runs' trajectories and their channels: a pair's samples on its common grid share them
    for key, o in outcomes.items():
        if o.trajectory is not None:
            shared[key] = o.trajectory
            shared.update({f"{key}.{name}": a for name, a in vars(o.trajectory).items() if isinstance(a, np.ndarray)})
    mine = {name: {key.split("|", 1)[1]: o for key, o in outcomes.items() if key.split("|", 1)[0] == name}
            for name in prepared}

    def measure(name: str) -> tuple[ComparisonResult, list[Cell], list[AlignmentCost]]:
        r = assemble(prepared[name], mine[name], started, wall0, t_runs, workers)
        return r, cells(r), alignment_costs(r)

    def in_child(name: str) -> tuple[ComparisonResult, list[Cell], list[AlignmentCost]]:
        r, grid, costs = measure(name)
        r.signal_cache = {}  # the claims' cache (they are checked); a figure computes what it needs again
        return r, grid, costs

    jobs = [Job(name, in_child, (name,), label=f"{name}: metrics and verdicts", shared=shared,
                weight=sum(j.weight for j in prep.plan.jobs.values())) for name, prep in prepared.items()]
    done = run_jobs(jobs, workers=workers, timeout=None)
    return {name: done[name].value if done[name].ok else measure(name) for name in prepared}


def run_suite(spec: SuiteSpec, out_dir: str | Path, workers: int | None = None, timeout: float | None = 600.0,
              events: Events | None = None, executor: Executor | None = None) -> SuiteResult:
    """Run every case of `spec` (bad input: a one-line `BearingError` before anything runs), taking the
    runs finished in `out_dir` from earlier suites, and assemble each case's result."""
    wall0 = time.perf_counter()
    started = datetime.now(timezone.utc)
    workers = workers or max(1, min(2, os.cpu_count() or 1))
    prepared: dict[str, Prepared] = {}
    for comp in spec.comparisons():
        prep = prepare_comparison(comp)
        prepared[prep.case.name] = prep
    jobs = {f"{name}|{key}": replace(job, key=f"{name}|{key}")
            for name, prep in prepared.items() for key, job in prep.plan.jobs.items()}
    cache = RunCache(Path(out_dir) / "runs")
    outcomes = {key: o for key, job in jobs.items() if (o := cache.load(job)) is not None}
    todo = [job for key, job in jobs.items() if key not in outcomes]
    hook = events or (lambda *a: None)
    if executor is None:
        new = run_jobs(todo, workers=workers, timeout=timeout, events=events)
    else:
        hook("plan", None, {"total": len(todo)})
        new = _on(executor, todo, timeout, hook)
    for key, o in new.items():
        cache.store(jobs[key], o)
    outcomes.update(new)
    t_runs = time.perf_counter() - wall0
    assembled = assemble_cases(prepared, outcomes, started, wall0, t_runs, workers)
    results = {name: r for name, (r, _, _) in assembled.items()}
    grid = {name: g for name, (_, g, _) in assembled.items()}
    costs = {name: c for name, (_, _, c) in assembled.items()}
    timing = {"started_utc": started.isoformat(timespec="seconds"), "simulation_wall_time_s": t_runs,
              "metrics_and_verdicts_wall_time_s": time.perf_counter() - wall0 - t_runs,
              "total_wall_time_s": time.perf_counter() - wall0, "workers": workers,
              "executor": "local" if executor is None else type(executor).__name__,
              "runs": {"reused": len(jobs) - len(todo), "ran": len(todo)}}
    return SuiteResult(spec, results, grid, costs, len(jobs) - len(todo), len(todo), timing)
