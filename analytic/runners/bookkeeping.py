"""Bookkeeping shared by the reference runners: output grid, solver options, versions and `meta`."""

from __future__ import annotations

import math
import platform
import time
from functools import lru_cache
from importlib import metadata
from typing import Any

import numpy as np

from ..case import Case
from ..errors import CaseError
from ..trajectory import uniform_grid


def sampling_grid(t_end: float, sample_dt: float | None) -> np.ndarray | None:
    """The uniform output grid, or None for the solver's own points (t_end still checked)."""
    if sample_dt is None:
        uniform_grid(t_end, t_end)
        return None
    return uniform_grid(t_end, sample_dt)


def solver_tolerances(rtol: float, atol: float | None, event_resolution: float) -> float:
    """Check the solver options (one-line `CaseError`s); returns atol (default rtol / 100)."""
    if not (0 < rtol < 1):
        raise CaseError("rtol", f"must lie in (0, 1), got {rtol!r}")
    atol = rtol * 1e-2 if atol is None else atol
    if not (0 < atol < math.inf):
        raise CaseError("atol", f"must be a positive finite number, got {atol!r}")
    if not (0 < event_resolution < math.inf):
        raise CaseError("event_resolution", f"must be a positive number of seconds, got {event_resolution!r}")
    return float(atol)


@lru_cache(maxsize=None)
def _version(name: str) -> str:
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return "not installed"


def library_versions(*names: str) -> dict[str, str]:
    """Installed versions of the named distributions, plus Python's."""
    return {"python": platform.python_version(), **{name: _version(name) for name in names}}


def model_meta(model: str, case: Case, wall0: float, *, solver: dict, options: dict, events: list,
               status: int = 0, message: str = "reached t_end", extra: dict | None = None) -> dict[str, Any]:
    """The `meta` of a reference-model trajectory (wall time measured from `wall0`)."""
    own = _version("bearing-crosscheck")
    return {
        "model": model,
        "kind": "analytic",
        "case": case.to_dict(),
        "solver": solver,
        "options": options,
        "versions": {"bearing-crosscheck": own, **library_versions("numpy", "scipy", "numba")},
        "wall_time": time.perf_counter() - wall0,
        "events": events,
        "status": status,
        "message": message,
        **(extra or {}),
    }
