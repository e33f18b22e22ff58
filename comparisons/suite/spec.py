"""Which regimes a suite runs and with which models: each case a `Comparison` with its own simulated
time, the reference's options and the one-angle models that apply to it (the case file's ``[run]`` table)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from analytic.errors import BearingError

from ..report import Comparison
from ..run import registry
from ..units import load_case, load_run

#: The built-in regimes, in the order of the matrix (comparisons/cases/<name>.toml).
SUITE_CASES = ("paper", "wide-clearance", "static-hold", "spin-down", "high-friction", "long-run")
DEFAULT_T_END = 15.0


@dataclass(frozen=True)
class SuiteSpec:
    """The cases (names or case-file paths), the models (None: every engine installed here, and in each
    case the one-angle models its file names), and a simulated time for all (None: each case's own)."""

    cases: tuple[str | Path, ...] = SUITE_CASES
    models: tuple[str, ...] | None = None
    t_end: float | None = None

    def comparisons(self) -> list[Comparison]:
        """One comparison per case, every input checked (a one-line `BearingError` before anything runs)."""
        if not self.cases:
            raise BearingError("--cases: give at least one case")
        for name in self.models or ():
            registry.kind(name)  # unknown names: one line with a hint
        engines = [n for n in registry.engine_names() if registry.unavailable_reason(n) is None]
        out = []
        for case in self.cases:
            load_case(case)  # an unknown case or a case file that does not load: one line
            run = load_run(case)
            models = list(self.models) if self.models is not None else engines + list(run.models or ())
            t_end = self.t_end if self.t_end is not None else (run.t_end or DEFAULT_T_END)
            out.append(Comparison(case=case, models=models, t_end=t_end, work_precision=None, clearance=None, claims=True))
        names = [load_case(c).name for c in self.cases]
        if len(set(names)) != len(names):
            raise BearingError(f"--cases: two cases are named alike ({', '.join(names)}); each gets its own folder")
        return out
