"""Run one model or engine in a child process with a time limit.

An engine that segfaults, hangs or blows up must cost only its own row of a report,
sweep or check.  `run_isolated` forks a child that runs the simulation and sends back
the `Trajectory` (or the error) through a pipe, with progress messages on the way; the
parent waits at most `timeout` seconds and kills the child after that.
"""

from __future__ import annotations

import multiprocessing as mp
import time
import traceback
from dataclasses import dataclass
from typing import Any, Callable

from analytic.case import Case
from analytic.errors import BearingError
from analytic.trajectory import Trajectory

Progress = Callable[[float, float], None]


@dataclass(frozen=True)
class RunFailure:
    """Why a run produced no trajectory: ``kind`` is exception, bad-input, crash or timeout."""

    name: str
    kind: str
    message: str
    wall_time: float

    def __str__(self) -> str:
        return f"{self.name}: {self.kind}: {self.message}"


def _child(conn, name: str, case: Case, t_end: float, options: dict[str, Any]) -> None:
    from . import registry

    def progress(t: float, t_total: float) -> None:
        conn.send(("progress", t, t_total))

    try:
        sim = registry.get(name)
        opts = dict(options)
        if registry.kind(name) == "engine":
            opts["progress"] = progress
        registry.check_options(sim, opts)
        conn.send(("ok", sim.simulate(case, t_end=t_end, **opts)))
    except BearingError as exc:
        conn.send(("bad-input" if not _is_simulation_error(exc) else "exception", f"{exc}"))
    except Exception as exc:  # an engine's own error: keep one line, the type and the innermost frame
        frame = traceback.extract_tb(exc.__traceback__)[-1]
        conn.send(("exception", f"{type(exc).__name__}: {exc} (at {frame.filename.rsplit('/', 1)[-1]}:{frame.lineno})"))
    finally:
        conn.close()


def _is_simulation_error(exc: BaseException) -> bool:
    from analytic.errors import SimulationError

    return isinstance(exc, SimulationError)


def run_isolated(name: str, case: Case, t_end: float, timeout: float | None = None,
                 progress: Progress | None = None, **options: Any) -> Trajectory | RunFailure:
    """`registry.get(name).simulate(case, t_end, **options)` in a child process.

    Returns the trajectory, or a `RunFailure` saying what happened: an exception (one
    line), bad input, a crash (the child died, e.g. a segfault, with its exit code) or a
    timeout (the child was killed after `timeout` seconds).
    """
    ctx = mp.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child, args=(child, name, case, t_end, options), daemon=True)
    wall0 = time.perf_counter()
    proc.start()
    child.close()
    deadline = None if timeout is None else wall0 + timeout
    try:
        while True:
            remaining = None if deadline is None else deadline - time.perf_counter()
            if remaining is not None and remaining <= 0:
                proc.kill()
                return RunFailure(name, "timeout", f"no result within {timeout:g} s; killed", time.perf_counter() - wall0)
            if not parent.poll(remaining if remaining is not None else 1.0):
                if not proc.is_alive() and not parent.poll(0):
                    proc.join()
                    return RunFailure(name, "crash", f"the process died (exit code {proc.exitcode})", time.perf_counter() - wall0)
                continue
            try:
                msg = parent.recv()
            except EOFError:
                proc.join()
                return RunFailure(name, "crash", f"the process died (exit code {proc.exitcode})", time.perf_counter() - wall0)
            if msg[0] == "progress":
                if progress is not None:
                    progress(msg[1], msg[2])
                continue
            if msg[0] == "ok":
                return msg[1]
            return RunFailure(name, msg[0], msg[1], time.perf_counter() - wall0)
    finally:
        parent.close()
        if proc.is_alive():
            proc.kill()
        proc.join()
