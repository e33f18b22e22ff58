"""Parameter sweeps: every run a pure (case, model, overrides) task, local or on Dask.

A sweep is the cartesian product (or, with ``product=False``, the zip) of parameter
values over a list of models.  Each task is a pure function of its inputs (`run_task`): the
same task gives the same row wherever it runs, so a local sweep (the one child-process runner,
`comparisons.run.runner`, a forked child per task with its timeout) and one on a Dask
cluster (``Client.get_executor()``, or any `concurrent.futures.Executor`, which runs the task in
its own worker) give identical tables.  Results go to ``DIR/tasks/<id>.json`` as they finish and a
re-run skips finished tasks (resumable); a failed task is recorded with its error and
does not stop the sweep.  ``DIR/sweep.csv`` gathers one row per task (wall times apart,
in ``DIR/timings.csv``), trajectories are in ``DIR/trajectories/``, and one summary
figure per swept parameter in ``DIR/figures/``.
"""

from __future__ import annotations

import csv
import hashlib
import io
import itertools
import json
import os
import sys
import time
from concurrent.futures import Executor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from analytic.errors import BearingError, CaseError
from analytic.trajectory import atomic_write

from .metrics import motion_summary
from .run import registry
from .run.provenance import software
from .run.runner import Job, RunFailure, run_here, run_jobs, simulation, warm_up
from .units import load_case

#: Columns of the sweep table, after the task's own (task id, model, parameters).
METRIC_COLUMNS = (
    "status", "error", "final_amplitude_deg", "mean_loss_per_half_swing_deg", "swing_ends",
    "rolling_phases", "total_rolling_s", "mean_rolling_per_swing_end_ms", "q1_frequency_hz",
)


@dataclass(frozen=True)
class SweepTask:
    """One run of a sweep: a model on a case with overrides (values as given, with units)."""

    model: str
    overrides: tuple[tuple[str, str], ...]
    case: str = "paper"
    t_end: float = 15.0
    timeout: float | None = 300.0
    options: tuple[tuple[str, Any], ...] = field(default_factory=tuple)

    @property
    def task_id(self) -> str:
        """Stable id from the task's content and the software that runs it (not from where or
        when it runs): an engine or library update runs the task again instead of reusing it."""
        blob = json.dumps([self.model, self.overrides, self.case, self.t_end, self.options, software(self.model)], sort_keys=True)
        return hashlib.sha256(blob.encode()).hexdigest()[:16]


def parse_param(spec: str) -> tuple[str, list[str]]:
    """``"bearing_radius=1.002 in,1.05 in"`` -> (``bearing_radius``, [``"1.002 in"``, ``"1.05 in"``])."""
    name, sep, values = spec.partition("=")
    items = [v.strip() for v in values.split(",") if v.strip()]
    if not sep or not name.strip() or not items:
        raise CaseError("--param", f"{spec!r}: expected NAME=V1,V2,... e.g. \"bearing_radius=1.002 in,1.05 in\"")
    return name.strip(), items


def design(models: Sequence[str], params: Mapping[str, Sequence[str]], *, product: bool = True, case: str = "paper",
           t_end: float = 15.0, timeout: float | None = 300.0) -> list[SweepTask]:
    """The tasks of a sweep: models x (product or zip of the parameter values)."""
    names = list(params)
    if product:
        combos = list(itertools.product(*(params[n] for n in names)))
    else:
        lengths = {len(v) for v in params.values()}
        if len(lengths) > 1:
            raise CaseError("--param", f"a zipped design needs equally many values per parameter, got {sorted(lengths)}")
        combos = list(zip(*(params[n] for n in names)))
    return [SweepTask(m, tuple(zip(names, combo)), case, t_end, timeout) for m in models for combo in combos]


def _check_inputs(tasks: Sequence[SweepTask]) -> None:
    """Bad input fails before any run: unknown models, bad values (a one-line CaseError)."""
    for task in tasks:
        registry.kind(task.model)
        load_case(task.case, **dict(task.overrides))


def _round(value: Any) -> Any:
    return float(f"{value:.12g}") if isinstance(value, float) else value


def run_task(task: SweepTask, out_dir: str | None = None) -> dict[str, Any]:
    """Run one task in this process (`run_here`, its timeout checked as the run reports progress)
    and return its row, never raising for a failed run: the row says why.  Locally each task is a
    forked child of the runner, on Dask a worker's call; the row and its files are the same."""
    wall0 = time.perf_counter()
    row: dict[str, Any] = {"task_id": task.task_id, "model": task.model, **dict(task.overrides)}
    try:
        case = load_case(task.case, **dict(task.overrides))
        out = run_here(task.model, case, task.t_end, timeout=task.timeout, **dict(task.options))
    except BearingError as exc:  # the task's case
        out = RunFailure(task.model, "bad-input", str(exc).splitlines()[0], time.perf_counter() - wall0)
    if isinstance(out, RunFailure):
        row.update({k: None for k in METRIC_COLUMNS}, status="failed", error=f"{out.kind}: {out.message}")
    else:
        stopped = out.meta.get("status", 0) != 0
        row.update({"status": "stopped" if stopped else "ok", "error": out.meta.get("message", "") if stopped else ""},
                   **{k: _round(v) for k, v in motion_summary(case, out).items()})
        row["versions"] = "; ".join(f"{k} {v}" for k, v in sorted(out.meta.get("versions", {}).items()))
        if out_dir is not None:
            out.to_csv(Path(out_dir) / "trajectories" / f"{task.task_id}.csv.gz")
    row["wall_time_s"] = time.perf_counter() - wall0
    if out_dir is not None:
        atomic_write(Path(out_dir) / "tasks" / f"{task.task_id}.json", json.dumps(row, sort_keys=True))
    return row


def make_executor(kind: str = "local", scheduler: str | None = None, workers: int | None = None):
    """(executor, closer): ``local`` is no executor (`run_sweep` uses the child-process runner over
    `workers` processes, default all cores); ``dask`` a distributed client on `scheduler`
    (``tcp://host:8786``) or on a new `LocalCluster`."""
    if kind == "local":
        return None, lambda: None
    if kind == "dask":
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise CaseError("--executor", "dask needs dask.distributed: pip install \"bearing-crosscheck[cluster]\"") from None
        if scheduler:
            try:
                client = Client(scheduler, timeout="10s")
            except OSError as exc:
                raise CaseError("--scheduler", f"cannot reach {scheduler}: {exc}") from None
            return client.get_executor(), client.close
        cluster = LocalCluster(n_workers=workers or os.cpu_count(), threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)

        def close() -> None:
            client.close()
            cluster.close()

        return client.get_executor(), close
    raise CaseError("--executor", f"unknown executor {kind!r}; expected local or dask")


def run_sweep(tasks: Sequence[SweepTask], out_dir: str | Path, executor: Executor | None = None,
              progress: bool = True, workers: int | None = None) -> list[dict[str, Any]]:
    """Run the tasks not already finished in `out_dir`; return all rows in task order.

    Without an `executor`, each task runs in a forked child of the one runner, `workers` at a
    time (default: all cores), with the task's timeout; with one (Dask's), in its workers.
    """
    _check_inputs(tasks)
    out = Path(out_dir)
    for sub in ("tasks", "trajectories", "figures"):
        (out / sub).mkdir(parents=True, exist_ok=True)
    rows: dict[str, dict[str, Any]] = {}
    for task in tasks:
        done = out / "tasks" / f"{task.task_id}.json"
        if done.exists():
            try:
                rows[task.task_id] = json.loads(done.read_text())
            except json.JSONDecodeError:
                done.unlink()  # a damaged record is run again
    todo = [t for t in tasks if t.task_id not in rows]
    if todo:
        from tqdm import tqdm

        bar = tqdm(total=len(tasks), initial=len(tasks) - len(todo), desc="sweep", unit="task", disable=not progress or None)
        tally = {"failed": 0, "finished": len(tasks) - len(todo)}

        def finished(task: SweepTask, row: dict[str, Any]) -> None:
            rows[task.task_id] = row
            tally["failed"] += row["status"] == "failed"
            tally["finished"] += 1
            bar.update(1)
            bar.set_postfix(failed=tally["failed"])
            if progress and bar.disable:  # not a terminal (a CI log): one line per task instead of the bar
                given = ", ".join(f"{k}={v}" for k, v in task.overrides)
                print(f"[{tally['finished']}/{len(tasks)}] {task.model} {given}: {row['status']}"
                      + (f" ({row['error']})" if row.get("error") else ""), file=sys.stderr, flush=True)

        try:
            if executor is None:
                _run_local(todo, out, workers, finished)
            else:
                _run_on(executor, todo, out, finished)
        finally:
            bar.close()
    ordered = [rows[t.task_id] for t in tasks]
    write_table(ordered, out)
    for name in dict(tasks[0].overrides) if tasks else []:
        summary_figure(ordered, name, out / "figures" / f"{name}.png")
    return ordered


def _failed_row(task: SweepTask, out: Path, why: str) -> dict[str, Any]:
    """The row of a task whose worker gave no row (it died, or outlived its timeout), recorded."""
    row = {"task_id": task.task_id, "model": task.model, **dict(task.overrides), **{k: None for k in METRIC_COLUMNS},
           "status": "failed", "error": why}
    atomic_write(out / "tasks" / f"{task.task_id}.json", json.dumps(row, sort_keys=True))
    return row


def _run_local(todo: Sequence[SweepTask], out: Path, workers: int | None, finished) -> None:
    """Every task in a forked child of the runner, the compiled kernels of each model loaded once here first."""
    first = {t.model: t for t in reversed(todo)}
    warm_up([simulation(t.model, t.model, load_case(t.case, **dict(t.overrides)), t.t_end) for t in first.values()])
    by_id = {t.task_id: t for t in todo}

    def done(event: str, job: Job, info: dict[str, Any]) -> None:
        if event != "done":
            return
        o, task = info["outcome"], by_id[job.key]
        finished(task, o.value if o.ok else _failed_row(task, out, f"{o.status}: {o.message}"))

    timeout = max((t.timeout for t in todo if t.timeout is not None), default=None)
    run_jobs([Job(t.task_id, run_task, (t, str(out)), label=t.task_id) for t in todo], workers=workers or os.cpu_count() or 1,
             timeout=None if timeout is None else timeout + 30.0, events=done)


def _run_on(executor: Executor, todo: Sequence[SweepTask], out: Path, finished) -> None:
    """Every task submitted to `executor` (a Dask client's), which runs `run_task` in its workers."""
    futures = {executor.submit(run_task, t, str(out)): t for t in todo}
    for fut in as_completed(futures):
        task = futures[fut]
        try:
            row = fut.result()
        except Exception as exc:  # the worker itself died (e.g. a Dask KilledWorker)
            row = _failed_row(task, out, f"worker: {type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}")
        finished(task, row)


def table_columns(rows: Iterable[Mapping[str, Any]]) -> list[str]:
    params = sorted({k for r in rows for k in r} - set(METRIC_COLUMNS) - {"task_id", "model", "wall_time_s", "versions"})
    return ["task_id", "model", *params, *METRIC_COLUMNS, "versions"]


def write_table(rows: Sequence[Mapping[str, Any]], out: Path) -> None:
    """``sweep.csv`` (deterministic: no wall times) and ``timings.csv``."""
    cols = table_columns(rows)
    buf = io.StringIO()
    writer = csv.DictWriter(buf, cols, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    atomic_write(out / "sweep.csv", buf.getvalue())
    timing = "task_id,model,wall_time_s\n" + "".join(f"{r['task_id']},{r['model']},{r.get('wall_time_s', '')}\n" for r in rows)
    atomic_write(out / "timings.csv", timing)


def summary_figure(rows: Sequence[Mapping[str, Any]], param: str, path: Path) -> None:
    """Each metric against one swept parameter, a line per model (other parameters: first value)."""
    from analytic.case import DIMENSIONS
    import engines

    from . import plotting
    from .units import engine_setting, to_si

    setting = "." in param
    unit = engines.setting_unit(*param.split(".", 1)) if setting else DIMENSIONS.get(param, (None, None))[1]

    def value_of(v: Any) -> Any:
        """The SI value of a case key; an engine setting as the engine gets it (a number, or a word);
        anything else (the case's name) as text."""
        if setting:
            return engine_setting(f"engines.{param}", v)
        return to_si(param, v, *DIMENSIONS[param]) if param in DIMENSIONS else str(v)

    labels = sorted({str(r[param]) for r in rows})
    numeric = all(isinstance(value_of(v), float) for v in labels)
    metrics_shown = ("mean_rolling_per_swing_end_ms", "total_rolling_s", "q1_frequency_hz", "final_amplitude_deg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(metrics_shown), 1, figsize=(7, 2.2 * len(metrics_shown)), sharex=True)
    for model in sorted({r["model"] for r in rows}):
        pts = [r for r in rows if r["model"] == model and r["status"] != "failed"]
        if not pts:
            continue
        # numbers on their axis (SI), words (an engine's friction_model, ...) as categories
        xs = [value_of(r[param]) if numeric else labels.index(str(r[param])) for r in pts]
        order = np.argsort(xs)
        for ax, m in zip(axes, metrics_shown):
            ys = [pts[i][m] for i in order]
            if any(v is not None for v in ys):
                ax.plot(np.asarray(xs)[order], [np.nan if v is None else v for v in ys], "o-", label=model)
    for ax, m in zip(axes, metrics_shown):
        ax.set_ylabel(m.replace("_", " "), fontsize=8)
        ax.grid(alpha=0.3)
    if axes[0].get_legend_handles_labels()[0]:
        axes[0].legend(fontsize=8)
    if not numeric:
        axes[-1].set_xticks(range(len(labels)), labels)
    axes[-1].set_xlabel(param + (f" ({unit})" if numeric and unit not in (None, "", "1") else ""))
    fig.suptitle(f"sweep over {param}")
    fig.tight_layout()
    plotting.save(fig, path)
