"""Bookkeeping shared by the reference runners: output grid, solver options, versions and `meta`."""

from __future__ import annotations

import math
import platform
import time
from functools import lru_cache
from importlib import metadata
from typing import Any

import numpy as np
from numba import njit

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


def kept_rows(mask: np.ndarray) -> slice | np.ndarray:
    """An index for the rows where `mask` holds: a slice (views, no copy) where they are a leading run,
    as the grid's filled rows are; else the mask itself."""
    n = int(np.count_nonzero(mask))
    return slice(0, n) if mask[:n].all() else mask


def insert_rows(base: np.ndarray, at: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """`np.insert(base, at, rows, axis=0)` for non-decreasing `at` (rows for one place keep their order),
    in one compiled pass (np.insert masks every row)."""
    at = np.ascontiguousarray(at, dtype=np.intp)
    if base.ndim == 1:
        return _insert_1d(base, at, rows)
    return _insert_2d(base, at, rows.reshape(-1, base.shape[1]))


@njit(cache=True)
def _insert_1d(base, at, rows):
    n, m = base.shape[0], at.size
    out = np.empty(n + m, base.dtype)
    src = k = 0
    for i in range(n + m):
        if k < m and at[k] == src:
            out[i] = rows[k]
            k += 1
        else:
            out[i] = base[src]
            src += 1
    return out


@njit(cache=True)
def _insert_2d(base, at, rows):
    n, w = base.shape
    m = at.size
    out = np.empty((n + m, w), base.dtype)
    src = k = 0
    for i in range(n + m):
        if k < m and at[k] == src:
            for j in range(w):
                out[i, j] = rows[k, j]
            k += 1
        else:
            for j in range(w):
                out[i, j] = base[src, j]
            src += 1
    return out
