"""What a comparison is of: one case (name or path, plus overrides), a reference model and a list
of models and engines, with the work-precision and clearance studies it adds (`Comparison`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

from ..run import registry

PAPER_MODELS = ("coulomb", "dahl", "friction-circle", "viscous")


@dataclass(frozen=True)
class WorkPrecision:
    """Each engine at ``dt * factor`` for every factor, over `t_end` seconds (kept short: it is a cost study)."""

    t_end: float = 3.0
    factors: tuple[float, ...] = (4.0, 2.0, 1.0)


@dataclass(frozen=True)
class ClearanceStudy:
    """The reference at these bearing radii (in units of the journal radius), `t_end` seconds each."""

    ratios: tuple[float, ...] = (1.002, 1.01, 1.05, 1.2)
    t_end: float = 15.0


@dataclass(frozen=True)
class Comparison:
    """What to compare: a case (name or path, plus overrides), a reference and models."""

    case: str | Path = "paper"
    models: Sequence[str] | None = None  # None: every registered model and engine but the reference
    reference: str = "coulomb"
    t_end: float = 15.0
    sample_dt: float = 1e-4
    overrides: Mapping[str, Any] = field(default_factory=dict)
    reference_options: Mapping[str, Any] = field(default_factory=dict)  # beside the case file's [run.reference] table
    work_precision: WorkPrecision | None = WorkPrecision()
    clearance: ClearanceStudy | None = ClearanceStudy()
    claims: bool = True

    def resolved_models(self) -> tuple[list[str], bool]:
        """The model list (names checked, reference removed) and whether it was given explicitly."""
        registry.kind(self.reference)  # one-line error for an unknown name
        if self.models is None:
            return [n for n in registry.names() if n != self.reference], False
        out = []
        for name in self.models:
            registry.kind(name)
            if name != self.reference and name not in out:
                out.append(name)
        return out, True
