"""The harness: cases with units, every model and engine by name, metrics, reports.

>>> from comparisons import load_case, simulate
>>> tr = simulate("coulomb", load_case("paper"), t_end=0.05)
>>> tr.source, tr.meta["status"]
('coulomb', 0)
"""

from analytic.case import Case
from analytic.trajectory import Trajectory

from .harness import simulate
from .units import load_case

__all__ = ["Case", "Trajectory", "load_case", "simulate"]
