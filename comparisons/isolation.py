"""Run one model or engine with its failures contained.

An engine that raises, segfaults, hangs or blows up must cost only its own row of a report,
sweep or check.  One run is either

* `run_here`: in this process; every exception becomes a `RunFailure` (a time limit needs
  a simulation that reports progress: it is checked at each report); or
* `IsolatedRun`: in a forked child that sends the `Trajectory` (or the failure) back through
  a pipe, with progress messages on the way; the parent kills it at its time limit, and a
  child that dies (a segfault, ``os._exit``) is a ``crash``.  `run_isolated` waits for one;
  a pool (`comparisons.comparison.execute`) polls several.

`incomplete` says whether a trajectory that did come back is a complete, finite run.
"""

from __future__ import annotations

import inspect
import multiprocessing as mp
import multiprocessing.connection  # noqa: F401  (mp.connection.wait)
import time
import traceback
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from analytic.case import Case
from analytic.errors import BearingError, EngineUnavailable, SimulationError
from analytic.trajectory import Trajectory

Progress = Callable[[float, float], None]

#: A child sends progress at most every this fraction of the simulated time.
PROGRESS_STEP = 0.02


@dataclass(frozen=True)
class RunFailure:
    """Why a run produced no trajectory: ``kind`` is exception, bad-input, unavailable, crash or timeout."""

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
        if _accepts_progress(sim):
            opts["progress"] = report
        registry.check_options(sim, opts)
        return sim.simulate(case, t_end=t_end, **opts)
    except _Timeout:
        return _timeout_failure(name, timeout, time.perf_counter() - wall0)
    except EngineUnavailable as exc:
        return RunFailure(name, "unavailable", str(exc), time.perf_counter() - wall0)
    except BearingError as exc:
        kind = "exception" if isinstance(exc, SimulationError) else "bad-input"
        return RunFailure(name, kind, str(exc).strip().splitlines()[0], time.perf_counter() - wall0)
    except Exception as exc:  # an engine's own error: one line, its type and innermost frame
        wall = time.perf_counter() - wall0
        if timeout is not None and wall > timeout:  # e.g. an engine that re-raises the timeout as its own error
            return _timeout_failure(name, timeout, wall)
        frame = traceback.extract_tb(exc.__traceback__)[-1]
        text = (str(exc).strip().splitlines() or [""])[0]
        return RunFailure(name, "exception", f"{type(exc).__name__}: {text} (at {frame.filename.rsplit('/', 1)[-1]}:{frame.lineno})", wall)


def _accepts_progress(sim: Any) -> bool:
    run = getattr(sim, "run", None) or sim.simulate
    params = inspect.signature(run).parameters
    return "progress" in params or any(p.kind is p.VAR_KEYWORD for p in params.values())


def _child(conn, name: str, case: Case, t_end: float, options: dict[str, Any]) -> None:
    last = [-np.inf]

    def progress(t: float, t_total: float) -> None:
        if t - last[0] >= PROGRESS_STEP * t_total:
            last[0] = t
            conn.send(("progress", t, t_total))

    result = run_here(name, case, t_end, progress, **options)
    try:
        conn.send(("done", result))
    except Exception as exc:  # e.g. an unpicklable trajectory
        conn.send(("done", RunFailure(name, "exception", f"result not transferable: {type(exc).__name__}: {exc}", 0.0)))
    finally:
        conn.close()


class IsolatedRun:
    """`run_here` in a forked child, started at construction.

    `poll` returns None while the child runs (passing its progress on) and its result once
    there is one: the trajectory, or a `RunFailure` (also for a child that died or ran past
    `timeout` seconds, which is then killed).  `handles` are for `multiprocessing.connection.wait`.
    """

    def __init__(self, name: str, case: Case, t_end: float, timeout: float | None = None,
                 progress: Progress | None = None, **options: Any):
        ctx = mp.get_context("fork")
        self.name, self.timeout, self._progress = name, timeout, progress
        self._conn, child = ctx.Pipe(duplex=False)
        self._proc = ctx.Process(target=_child, args=(child, name, case, t_end, options), daemon=True)
        self._wall0 = time.perf_counter()
        self._proc.start()
        child.close()

    @property
    def handles(self) -> list:
        return [self._conn, self._proc.sentinel]

    def poll(self) -> Trajectory | RunFailure | None:
        alive = self._proc.is_alive()  # first: whatever a dead child sent is in the pipe by now
        while self._conn.poll():
            try:
                msg = self._conn.recv()
            except EOFError:  # the child closed the pipe without a result
                break
            if msg[0] == "progress":
                if self._progress is not None:
                    self._progress(msg[1], msg[2])
                continue
            return self._finish(msg[1])
        wall = time.perf_counter() - self._wall0
        if not alive:
            self._proc.join()
            return self._finish(RunFailure(self.name, "crash", f"the process died (exit code {self._proc.exitcode})", wall))
        if self.timeout is not None and wall > self.timeout:
            return self._finish(_timeout_failure(self.name, self.timeout, wall))
        return None

    def wait(self) -> Trajectory | RunFailure:
        """Block until `poll` has a result."""
        while (result := self.poll()) is None:
            remaining = None if self.timeout is None else self.timeout - (time.perf_counter() - self._wall0)
            mp.connection.wait(self.handles, timeout=1.0 if remaining is None else max(0.0, min(remaining, 1.0)))
        return result

    def kill(self) -> None:
        """Stop the child (if it still runs) and release the pipe."""
        if self._proc.is_alive():
            self._proc.kill()
        self._proc.join()
        self._conn.close()

    def _finish(self, result: Trajectory | RunFailure) -> Trajectory | RunFailure:
        self.kill()
        return result


def run_isolated(name: str, case: Case, t_end: float, timeout: float | None = None,
                 progress: Progress | None = None, **options: Any) -> Trajectory | RunFailure:
    """`registry.get(name).simulate(case, t_end, **options)` in a child process.

    Returns the trajectory, or a `RunFailure` saying what happened: an exception (one
    line), bad input, an engine that is not installed, a crash (the child died, e.g. a
    segfault, with its exit code) or a timeout (the child was killed after `timeout` seconds).
    """
    run = IsolatedRun(name, case, t_end, timeout, progress, **options)
    try:
        return run.wait()
    finally:
        run.kill()


def incomplete(tr: Trajectory, t_end: float) -> tuple[str, str] | None:
    """None for a complete, finite run to `t_end`; else ``("nan" or "stopped", why)`` in one line."""
    bad = ~(np.isfinite(tr.q2) & np.isfinite(tr.q2dot))
    if bad.any():
        return "nan", f"non-finite q2 from t = {tr.t[np.flatnonzero(bad)[0]]:.6g} s"
    if tr.meta.get("status", 0) != 0 or tr.t[-1] < t_end - 1e-6:
        return "stopped", f"stopped at t = {tr.t[-1]:.6g} s: {tr.meta.get('message', 'no message')}"
    return None
