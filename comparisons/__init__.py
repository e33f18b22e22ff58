"""The harness: cases with units, every model and engine by name, metrics, reports.

Subpackages by job, each importing only those below it (import-linter holds the layers,
``pyproject.toml``):

* ``cli``: the ``bearing-crosscheck`` command line;
* ``sweeps``: parameter sweeps, locally or on Dask;
* ``report``: the validation report (the comparison plan, the paper's claims, tables,
  figures, HTML, Markdown and JSON); ``regression``: baselines, drift, ``check`` and the
  engine-version matrix;
* ``run``: how any model or engine is run (registry, harness, the child-process runner,
  provenance, the contract checks); ``metrics``: the discrepancy metrics and their tolerances;
* ``units`` (case files with units -> `Case`), ``plotting`` (figures shared with the notebooks)
  and ``formatting`` (numbers and tables as text).

>>> from comparisons import load_case, simulate
>>> tr = simulate("coulomb", load_case("paper"), t_end=0.05)
>>> tr.source, tr.meta["status"]
('coulomb', 0)
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from analytic.case import Case
    from analytic.trajectory import Trajectory

    from .run.harness import simulate
    from .units import load_case

__all__ = ["Case", "Trajectory", "load_case", "simulate"]

#: Imported on first use, so that ``bearing-crosscheck --help`` and the subpackages do not pay for the
#: registry, numba and pint at start-up.
_LAZY = {"Case": ("analytic.case", "Case"), "Trajectory": ("analytic.trajectory", "Trajectory"),
         "simulate": ("comparisons.run.harness", "simulate"), "load_case": ("comparisons.units", "load_case")}


def __getattr__(name: str) -> Any:
    if name not in _LAZY:
        raise AttributeError(f"module 'comparisons' has no attribute {name!r}")
    import importlib

    module, attr = _LAZY[name]
    value = getattr(importlib.import_module(module), attr)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *__all__])
