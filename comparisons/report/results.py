"""What a comparison found: one `PairResult` per model or engine, the work-precision points and
the `ComparisonResult` a report is written from."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from analytic.case import Case
from analytic.trajectory import Trajectory

from .. import metrics
from ..run.runner import Outcome
from .spec import Comparison


@dataclass
class PairResult:
    """A model or engine against the reference on its aligned case."""

    model: str
    kind: str  # "engine" or "model"
    status: str
    message: str
    description: str = ""
    trajectory: Trajectory | None = None
    reference: Trajectory | None = None
    aligned_case: Case | None = None
    case_changes: dict[str, tuple[float, float]] = field(default_factory=dict)
    alignment_notes: list[str] = field(default_factory=list)
    metrics: list[metrics.Metric] = field(default_factory=list)
    tolerances: dict[str, metrics.Tolerance] = field(default_factory=dict)
    wall_time: float | None = None
    versions: dict[str, str] = field(default_factory=dict)
    requested: bool = False
    on_grid: tuple[Trajectory, Trajectory] | None = None  # (reference, trajectory) on the pair's common grid

    @property
    def passed(self) -> bool | None:
        """True: every checked metric passed; False: a metric failed or the run failed; None: skipped."""
        if self.status == "unavailable" and not self.requested:
            return None
        if self.status != "ok":
            return False
        return not any(m.passed is False for m in self.metrics)

    def metric(self, name: str) -> metrics.Metric | None:
        return next((m for m in self.metrics if m.name == name), None)


@dataclass
class WorkPrecisionPoint:
    engine: str
    factor: float
    settings: dict[str, Any]
    status: str
    message: str
    wall_time: float | None
    swing_amplitude_error: float | None  # deg, worst
    q2_rms_error: float | None  # deg


def case_key(case: Case) -> str:
    """The key of the reference run on `case` (one run per distinct physical case)."""
    return "ref:" + repr(sorted(case.physical().items()))


@dataclass
class ComparisonResult:
    """Everything a report needs."""

    comparison: Comparison
    case: Case
    tolerance_overrides: dict[str, dict[str, float]]
    pairs: list[PairResult]
    reference_runs: dict[str, Outcome]
    paper_models: dict[str, Trajectory]
    work_precision: list[WorkPrecisionPoint]
    clearance: list[dict[str, Any]]
    timing: dict[str, Any]
    claims: list[Any] = field(default_factory=list)
    regime: list[Any] = field(default_factory=list)  # `regime.RegimeFact`s of the reference on the case
    sensitivity: dict[str, Any] = field(default_factory=dict)  # `sensitivity.Study` per engine with a committed study
    pending_figures: Any = field(default=None, repr=False, compare=False)  # `figures.PendingFigures`, drawing
    assembled_at: float | None = field(default=None, repr=False, compare=False)  # perf_counter() when assembled
    #: `metrics.compare_pair`'s cache of the references on their pairs' grids (`(R, Signals)`), for the claims
    signal_cache: dict = field(default_factory=dict, repr=False, compare=False)

    def __getstate__(self) -> dict[str, Any]:
        return {**self.__dict__, "pending_figures": None, "signal_cache": {}}  # its children's handles stay in this process

    @property
    def reference(self) -> Trajectory | None:
        """The reference on the case itself (not aligned)."""
        o = self.reference_runs.get(case_key(self.case))
        return o.trajectory if o is not None and o.ok else None

    @property
    def passed(self) -> bool:
        return all(p.passed is not False for p in self.pairs)

    @property
    def exit_code(self) -> int:
        """0: every checked metric passed and every requested run succeeded; 1 otherwise."""
        return 0 if self.passed else 1

    def ok_pairs(self, kind: str | None = None) -> list[PairResult]:
        """The pairs whose run succeeded (of one kind, "engine" or "model", if given)."""
        return [p for p in self.pairs if p.status == "ok" and p.trajectory is not None and (kind is None or p.kind == kind)]
