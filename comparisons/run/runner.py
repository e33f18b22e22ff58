"""The one way work runs in child processes: jobs, each with its timeout, its failure and its progress.

(One idea, and a long module: the three modes share the jobs, the outcomes, the failure kinds and
the child's protocol.)

An engine that raises, segfaults, hangs or blows up must cost only its own row of a report,
sweep, check or suite.  A `Job` is a function with its arguments (a simulation, `simulation`,
or any other work, such as drawing a figure or a sweep task); `run_jobs` does a list of them,
``workers`` at a time, and returns an `Outcome` per job:

* ``mode="fork"`` (the default): each job in a forked child that sends its result (or its
  failure) back through a pipe, with progress messages on the way, and the result's large arrays
  (a trajectory's channels) through a spill file (`comparisons.run.sharing`).  The child inherits the
  function and its arguments, so closures work; the compiled reference kernels are loaded once
  in the parent before the first fork (`warm_up`) and shared.
* ``mode="fresh"``: each job in a new interpreter, ``python -m comparisons.run.child``, started
  with a given environment: `comparisons.regression.matrix` runs an engine against another
  version of its package that way (its layer first on ``PYTHONPATH``, which a fork cannot do).
  The job is sent pickled: a module-level function with picklable arguments.
* ``mode="here"``: in this process, one after the other (``workers=1``, or where fork is not
  available): a crash takes the caller down, and a time limit is checked only where a
  simulation reports progress.

Every failure is a `RunFailure`: ``exception`` (one line: type, message and innermost frame),
``bad-input``, ``unavailable`` (an engine that is not installed), ``crash`` (the child died,
e.g. a segfault, with its exit code) or ``timeout`` (the child was killed after ``timeout``
seconds).  Events go to ``events(event, job, info)``: ``plan`` (``info["total"]``), ``start``,
``progress`` (``info["t"]``, ``info["t_end"]``) and ``done`` (``info["outcome"]``).

The Dask executor of `comparisons.sweeps` keeps its own path: the cluster runs the work there.
"""

from __future__ import annotations

import inspect
import multiprocessing as mp
import multiprocessing.connection  # noqa: F401  (mp.connection.wait)
import os
import pickle
import subprocess
import sys
import time
import traceback
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from analytic.case import Case
from analytic.errors import BearingError, EngineUnavailable, SimulationError
from analytic.trajectory import Trajectory

from . import sharing

Progress = Callable[[float, float], None]  # (t_done, t_end)
Events = Callable[[str, Any, Mapping[str, Any]], None]  # (event, job, info)

#: A child sends progress at most every this fraction of the simulated time.
PROGRESS_STEP = 0.02
MODES = ("fork", "fresh", "here")


# --------------------------------------------------------------------------- failures
@dataclass(frozen=True)
class RunFailure:
    """Why a run produced no result: ``kind`` is exception, bad-input, unavailable, crash or timeout."""

    name: str
    kind: str
    message: str
    wall_time: float

    def __str__(self) -> str:
        return f"{self.name}: {self.kind}: {self.message}"


class _Timeout(Exception):
    pass


def _timeout_failure(name: str, timeout: float, wall: float) -> RunFailure:
    return RunFailure(name, "timeout", f"no result within the {timeout:g} s timeout; stopped", wall)


def failure(name: str, exc: BaseException, wall: float, timeout: float | None = None) -> RunFailure:
    """An exception as a one-line `RunFailure`: the project's own errors by their kind, anything
    else (an engine's own error) with its type and innermost frame."""
    if isinstance(exc, EngineUnavailable):
        return RunFailure(name, "unavailable", str(exc), wall)
    if isinstance(exc, BearingError):
        kind = "exception" if isinstance(exc, SimulationError) else "bad-input"
        return RunFailure(name, kind, str(exc).strip().splitlines()[0], wall)
    if timeout is not None and wall > timeout:  # e.g. an engine that re-raises the timeout as its own error
        return _timeout_failure(name, timeout, wall)
    frames = traceback.extract_tb(exc.__traceback__)
    where = f" (at {frames[-1].filename.rsplit('/', 1)[-1]}:{frames[-1].lineno})" if frames else ""
    text = (str(exc).strip().splitlines() or [""])[0]
    return RunFailure(name, "exception", f"{type(exc).__name__}: {text}{where}", wall)


# --------------------------------------------------------------------------- one simulation, here
#: The wall time of the last `simulate()` call of `run_here` in this process, around that call alone (no
#: registry look-up, no transfer): what a report's overhead is measured against (`Outcome.simulate_wall`).
_last_simulate_wall: list[float | None] = [None]


def run_here(name: str, case: Case, t_end: float, progress: Progress | None = None, timeout: float | None = None,
             **options: Any) -> Trajectory | RunFailure:
    """`registry.get(name).simulate(case, t_end, **options)` in this process, never raising."""
    from . import registry

    wall0 = time.perf_counter()

    def report(t: float, t_total: float) -> None:
        if timeout is not None and time.perf_counter() - wall0 > timeout:
            raise _Timeout
        if progress is not None:
            progress(t, t_total)

    try:
        sim = registry.get(name)
        opts = dict(options)
        if _accepts_progress(getattr(sim, "run", None) or sim.simulate):
            opts["progress"] = report
        registry.check_options(sim, opts)
        t0 = time.perf_counter()
        try:
            return sim.simulate(case, t_end=t_end, **opts)
        finally:
            _last_simulate_wall[0] = time.perf_counter() - t0
    except _Timeout:
        return _timeout_failure(name, timeout, time.perf_counter() - wall0)
    except Exception as exc:
        return failure(name, exc, time.perf_counter() - wall0, timeout)


def _accepts_progress(fn: Callable) -> bool:
    params = inspect.signature(fn).parameters
    return "progress" in params or any(p.kind is p.VAR_KEYWORD for p in params.values())


def incomplete(tr: Trajectory, t_end: float) -> tuple[str, str] | None:
    """None for a complete, finite run to `t_end`; else ``("nan" or "stopped", why)`` in one line."""
    bad = ~(np.isfinite(tr.q2) & np.isfinite(tr.q2dot))
    if bad.any():
        return "nan", f"non-finite q2 from t = {tr.t[np.flatnonzero(bad)[0]]:.6g} s"
    if tr.meta.get("status", 0) != 0 or tr.t[-1] < t_end - 1e-6:
        return "stopped", f"stopped at t = {tr.t[-1]:.6g} s: {tr.meta.get('message', 'no message')}"
    return None


# --------------------------------------------------------------------------- jobs and outcomes
@dataclass(frozen=True)
class Job:
    """One piece of work: ``target(*args, **kwargs)``, given ``progress=`` if it takes one.

    ``weight`` is the expected cost (the heaviest start first).  A simulation (`simulation`)
    also carries its ``model`` (whose compiled kernels `warm_up` loads before forking) and its
    ``t_end`` (a trajectory that stops earlier is a failed outcome).  ``shared`` (key -> object)
    names the parent's objects that a forked job's result refers to: they come back as references
    to the parent's own (`comparisons.run.sharing`), not as copies.
    """

    key: str
    target: Callable[..., Any]
    args: tuple = ()
    kwargs: Mapping[str, Any] = field(default_factory=dict)
    label: str = ""
    weight: float = 1.0
    model: str | None = None
    t_end: float | None = None
    shared: Mapping[str, Any] = field(default_factory=dict)

    @property
    def name(self) -> str:
        return self.label or self.key

    def __call__(self, progress: Progress | None = None) -> Any:
        """Run the job here; every exception becomes a `RunFailure`."""
        wall0 = time.perf_counter()
        kwargs = dict(self.kwargs)
        if progress is not None and _accepts_progress(self.target):
            kwargs["progress"] = progress
        try:
            return self.target(*self.args, **kwargs)
        except Exception as exc:
            return failure(self.model or self.name, exc, time.perf_counter() - wall0)


def simulation(key: str, model: str, case: Case, t_end: float, *, label: str = "", weight: float = 1.0,
               **options: Any) -> Job:
    """A job that runs model or engine `model` on `case` (`run_here`), with its options."""
    return Job(key, run_here, (model, case, t_end), dict(options), label or key, weight, model, t_end)


@dataclass
class Outcome:
    """What became of a `Job`: ``status`` is ok, failed, nan, timeout or unavailable; ``value`` its
    result (the trajectory, also kept for a simulation that stopped early; the `RunFailure` of a
    run that gave none; None for a NaN trajectory)."""

    key: str
    status: str
    message: str
    value: Any
    wall_time: float
    simulate_wall: float | None = None  # a simulation's simulate() call alone, timed in the worker

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def trajectory(self) -> Trajectory | None:
        return self.value if isinstance(self.value, Trajectory) else None


def outcome(job: Job, result: Any, wall: float, simulate_wall: float | None = None) -> Outcome:
    """A job's result as its outcome: a failure's kind, a NaN or an early stop (trajectory kept)."""
    o = _outcome(job, result, wall)
    o.simulate_wall = simulate_wall
    return o


def _outcome(job: Job, result: Any, wall: float) -> Outcome:
    if isinstance(result, RunFailure):
        status = result.kind if result.kind in ("timeout", "unavailable") else "failed"
        return Outcome(job.key, status, result.message, result, result.wall_time)
    if not isinstance(result, Trajectory):
        return Outcome(job.key, "ok", "", result, wall)
    own = float(result.meta.get("wall_time", wall))
    problem = incomplete(result, job.t_end) if job.t_end is not None else None
    if problem is None:
        return Outcome(job.key, "ok", str(result.meta.get("message", "reached t_end")), result, own)
    status, message = problem
    return Outcome(job.key, "nan", message, None, own) if status == "nan" else Outcome(job.key, "failed", message, result, own)


# --------------------------------------------------------------------------- children
def _throttled(send: Callable[[tuple], None]) -> Progress:
    last = [-np.inf]

    def progress(t: float, t_total: float) -> None:
        if t - last[0] >= PROGRESS_STEP * t_total:
            last[0] = t
            send(("progress", t, t_total))

    return progress


def serve(job: Job, conn, spill: sharing.Spill | None = None) -> None:
    """The child's side: run `job`, send progress and then ``("done", result, simulate_wall)`` on `conn`,
    with `spill` (a forked child's) the result's large arrays written there (`comparisons.run.sharing`)."""
    def packed(value: Any) -> Any:
        return value if spill is None else sharing.dumps(value, job.shared, spill)

    _last_simulate_wall[0] = None
    try:
        result = job(_throttled(conn.send))
        try:
            conn.send(("done", packed(result), _last_simulate_wall[0]))
        except Exception as exc:  # e.g. an unpicklable result
            failed = RunFailure(job.name, "exception", f"result not transferable: {type(exc).__name__}: {exc}", 0.0)
            conn.send(("done", packed(failed)))
    except KeyboardInterrupt:  # Ctrl-C reaches the whole process group: the parent says "interrupted", once
        os._exit(130)
    finally:
        conn.close()


#: What `_Child.poll` gives while the job runs (a job's own result may be None).
RUNNING = object()


class _Child:
    """One job in a child process: `poll` is `RUNNING` while it runs (passing its progress on) and its
    result once there is one (a `RunFailure` also for a child that died or outlived `timeout`)."""

    def __init__(self, job: Job, timeout: float | None, progress: Progress | None):
        self.job, self.timeout, self._progress = job, timeout, progress
        self._wall0 = time.perf_counter()
        self.simulate_wall: float | None = None

    @property
    def wall(self) -> float:
        return time.perf_counter() - self._wall0

    @property
    def handles(self) -> list:
        """What `multiprocessing.connection.wait` watches: the result pipe (and the process, where it has a sentinel)."""
        return [h for h in (self._conn, self._sentinel) if h is not None]

    def poll(self) -> Any | None:
        alive = self._alive()  # first: whatever a dead child sent is in the pipe by now
        while self._conn.poll():
            try:
                msg = self._conn.recv()
            except (EOFError, OSError):  # the child closed the pipe without a result
                break
            if msg[0] == "progress":
                if self._progress is not None:
                    self._progress(msg[1], msg[2])
                continue
            result = self._received(msg[1])
            self.kill()
            self.simulate_wall = msg[2] if len(msg) > 2 else None
            return result
        if not alive:
            code = self._reap()
            self.kill()
            return RunFailure(self.job.name, "crash", f"the process died (exit code {code})", self.wall)
        if self.timeout is not None and self.wall > self.timeout:
            self.kill()
            return _timeout_failure(self.job.name, self.timeout, self.wall)
        return RUNNING

    def _received(self, value: Any) -> Any:
        """The job's result from what the child sent."""
        return value

    def wait(self) -> Any:
        """Block until `poll` has a result."""
        while (result := self.poll()) is RUNNING:
            remaining = None if self.timeout is None else self.timeout - self.wall
            mp.connection.wait(self.handles, timeout=1.0 if remaining is None else max(0.0, min(remaining, 1.0)))
        return result


class _Fork(_Child):
    """A forked child; its result's large arrays (a trajectory's channels) come back through a spill file,
    not the pipe, and the parent's objects it refers to (``job.shared``) as references."""

    def __init__(self, job: Job, timeout: float | None, progress: Progress | None):
        super().__init__(job, timeout, progress)
        ctx = mp.get_context("fork")
        self._conn, child = ctx.Pipe(duplex=False)
        self._spill = sharing.Spill()
        self._proc = ctx.Process(target=serve, args=(job, child, self._spill), daemon=True)
        self._proc.start()
        self._sentinel = self._proc.sentinel
        child.close()

    def _alive(self) -> bool:
        return self._proc.is_alive()

    def _reap(self) -> int | None:
        self._proc.join()
        return self._proc.exitcode

    def _received(self, value: Any) -> Any:
        return sharing.loads(value, self.job.shared, self._spill)

    def kill(self) -> None:
        if self._proc.is_alive():
            self._proc.kill()
        self._proc.join()
        self._conn.close()
        self._spill.close()


class _Fresh(_Child):
    """A new interpreter, ``python -m comparisons.run.child JOB_FD RESULT_FD``, with `env`."""

    def __init__(self, job: Job, timeout: float | None, progress: Progress | None, env: Mapping[str, str] | None):
        super().__init__(job, timeout, progress)
        job_r, job_w = os.pipe()
        res_r, res_w = os.pipe()
        self._proc = subprocess.Popen([sys.executable, "-m", "comparisons.run.child", str(job_r), str(res_w)],
                                      env=dict(env) if env is not None else None, pass_fds=(job_r, res_w))
        os.close(job_r)
        os.close(res_w)
        with os.fdopen(job_w, "wb") as f:
            pickle.dump(job, f)
        self._conn = mp.connection.Connection(res_r, writable=False)
        self._sentinel = None  # the pipe reaches end-of-file when the child dies

    def _alive(self) -> bool:
        return self._proc.poll() is None

    def _reap(self) -> int | None:
        return self._proc.wait()

    def kill(self) -> None:
        if self._proc.poll() is None:
            self._proc.kill()
        self._proc.wait()
        self._conn.close()


def warm_up(jobs: Sequence[Job], seen: set | None = None) -> None:
    """Run each reference model of `jobs` once, briefly, before forking: the compiled (numba) kernels
    are then loaded once here and shared, instead of loaded from the cache in every child (~1 s each).
    `run_jobs` calls it once the first jobs (the heaviest, engines) are started, so that the loading
    overlaps their runs instead of delaying them; `seen` holds the models done."""
    from . import registry

    seen = set() if seen is None else seen
    for job in jobs:
        if job.model is None or job.model in seen or registry.kind(job.model) != "model":
            continue
        seen.add(job.model)
        try:
            registry.get(job.model).simulate(job.args[1], t_end=min(0.01, job.t_end), sample_dt=None)
        except Exception:
            pass  # the real run reports it


def run_jobs(jobs: Sequence[Job], workers: int = 2, timeout: float | None = 120.0, events: Events | None = None,
             mode: str = "fork", env: Mapping[str, str] | None = None) -> dict[str, Outcome]:
    """Do every job, `workers` at a time, the heaviest first, each in a child process (`mode`, module
    docstring); a job over `timeout` seconds is stopped.  Returns the outcome of every job by key."""
    if mode not in MODES:
        raise ValueError(f"run_jobs: mode must be one of {MODES}, got {mode!r}")
    order = sorted(jobs, key=lambda j: -j.weight)
    hook = events or (lambda *a: None)
    out: dict[str, Outcome] = {}
    hook("plan", None, {"total": len(order)})

    def reporter(job: Job) -> Progress:
        return lambda t, t_end: hook("progress", job, {"t": t, "t_end": t_end})

    def done(job: Job, result: Any, wall: float, simulate_wall: float | None = None) -> None:
        out[job.key] = o = outcome(job, result, wall, simulate_wall)
        hook("done", job, {"outcome": o})

    if mode == "here" or (mode == "fork" and (workers <= 1 or "fork" not in mp.get_all_start_methods())):
        for job in order:
            hook("start", job, {})
            wall0 = time.perf_counter()
            _last_simulate_wall[0] = None
            if job.target is run_here:
                result = run_here(*job.args, progress=reporter(job), timeout=timeout, **job.kwargs)
            else:
                result = job(reporter(job))
            done(job, result, time.perf_counter() - wall0, _last_simulate_wall[0])
        return out
    pending, running, warmed = list(order), {}, set()

    def fill() -> None:
        while pending and len(running) < max(1, workers):
            job = pending.pop(0)
            if mode == "fork":
                warm_up([job], warmed)
            child = _Fork(job, timeout, reporter(job)) if mode == "fork" else _Fresh(job, timeout, reporter(job), env)
            running[job.key] = child
            hook("start", job, {})

    try:
        fill()
        if mode == "fork":  # the heaviest (engines) run meanwhile: the kernels are loaded before a model's turn
            warm_up(pending, warmed)
        while running:
            mp.connection.wait([h for child in running.values() for h in child.handles], timeout=0.2)
            finished = []
            for key, child in list(running.items()):
                result = child.poll()
                if result is not RUNNING:
                    del running[key]
                    finished.append((child, result))
            fill()  # the free workers first: the ``done`` hooks (a report measures its pairs there) run beside them
            for child, result in finished:
                done(child.job, result, child.wall, child.simulate_wall)
    finally:
        for child in running.values():
            child.kill()
    return out


def fork_job(job: Job, timeout: float | None = None, progress: Progress | None = None) -> _Child:
    """Start `job` in a forked child now and return its handle: ``wait()`` blocks for the result (a
    `RunFailure` if the child failed), ``kill()`` ends and reaps it; the caller goes on meanwhile."""
    return _Fork(job, timeout, progress)


def run_isolated(name: str, case: Case, t_end: float, timeout: float | None = None, progress: Progress | None = None,
                 **options: Any) -> Trajectory | RunFailure:
    """`registry.get(name).simulate(case, t_end, **options)` in a forked child process: the trajectory, or a
    `RunFailure` saying what happened (an exception, bad input, an engine that is not installed, a crash
    with its exit code, or a timeout after `timeout` seconds)."""
    child = _Fork(simulation(name, name, case, t_end, **options), timeout, progress)
    try:
        return child.wait()
    finally:
        child.kill()
