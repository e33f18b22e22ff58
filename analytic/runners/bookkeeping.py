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


class SampleRows:
    """A run's samples on its grid, in time order: the grid's, which `dop853.integrate` writes into
    `out` (grid sample k is row k + `offset`), and between them the states at its breaks (either
    side of a mode switch, a reversal) in the order they occur, `offset` counting them.  Each
    column named in `columns` (name -> dtype) holds one value per row, set per segment and break."""

    def __init__(self, grid: np.ndarray, width: int, columns: dict[str, Any]):
        self.grid, self.offset = grid, 0
        rows = grid.size + 1024
        self.t, self.y = np.empty(rows), np.empty((rows, width))
        self.columns = {name: np.zeros(rows, dtype) for name, dtype in columns.items()}

    @property
    def out(self) -> np.ndarray:
        """The rows from grid sample 0 on, for `dop853.integrate`'s `out_y`."""
        return self.y[self.offset:]

    def segment(self, g0: int, g1: int, **values: Any) -> None:
        """Grid samples g0..g1-1, just written to `out`, get their times and these column values."""
        a, b = g0 + self.offset, g1 + self.offset
        self.t[a:b] = self.grid[g0:g1]
        for name, value in values.items():
            self.columns[name][a:b] = value

    def add(self, gi: int, t: float, y: np.ndarray, **values: Any) -> None:
        """A break before grid sample `gi`: the state y at t, with these column values."""
        k = gi + self.offset
        self.t[k], self.y[k] = t, y
        for name, value in values.items():
            self.columns[name][k] = value
        self.offset += 1
        if self.t.size < self.grid.size + self.offset:  # room for every grid sample after the break
            grow = self.t.size - self.grid.size
            self.t, self.y = np.concatenate([self.t, np.empty(grow)]), np.concatenate([self.y, np.empty((grow, self.y.shape[1]))])
            self.columns = {name: np.concatenate([col, np.zeros(grow, col.dtype)]) for name, col in self.columns.items()}

    def rows(self, gi: int) -> tuple[np.ndarray, ...]:
        """(t, y, *columns) of the rows before grid sample `gi`, those with a NaN state left out (views
        where none is)."""
        n = gi + self.offset
        mask = ~np.isnan(self.y[:n, 0])
        filled = int(np.count_nonzero(mask))
        keep = slice(0, n) if filled == n else mask
        return self.t[keep], self.y[keep], *(col[keep] for col in self.columns.values())
