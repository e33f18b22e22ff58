"""Joins cases, models and engines: `simulate` runs one, by name, on one case, in this process."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from analytic.case import Case
from analytic.trajectory import Trajectory

from ..units import load_case
from . import registry


def as_case(case: Case | str | Path) -> Case:
    """A `Case` from a Case, a built-in case name or a case file path."""
    return case if isinstance(case, Case) else load_case(case)


def simulate(model: str, case: Case | str | Path = "paper", t_end: float = 15.0, **options: Any) -> Trajectory:
    """Run model or engine `model` on `case` for `t_end` seconds.

    Options go to the model (``rtol``, ``sample_dt``, ...) or engine (its settings, e.g.
    ``dt``); unknown ones raise a one-line error.

    >>> simulate("viscous", "paper", t_end=0.01).meta["model"]
    'viscous'
    """
    sim = registry.get(model)
    registry.check_options(sim, options)
    return sim.simulate(as_case(case), t_end=t_end, **options)
