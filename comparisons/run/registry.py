"""Every model and engine by name, resolved lazily.

The reference models come from `analytic.MODELS`; the engines from the entry-point group
``bearing_crosscheck.engines`` (`engines.entry_points`), whatever package registered them.
Nothing heavy is imported until a name is used: an engine's adapter class is loaded to read
its ``requires`` (the distribution and the install hint), and its engine package only when
it runs, so a missing engine breaks that engine only, with a one-line `EngineUnavailable`.
"""

from __future__ import annotations

import difflib
import importlib
import importlib.util
import inspect
from dataclasses import dataclass
from functools import lru_cache
from typing import Any, Callable

import engines
from analytic import MODELS
from analytic.case import Case
from analytic.errors import CaseError, EngineUnavailable, UnknownModel
from analytic.runners.bookkeeping import library_versions
from analytic.trajectory import Trajectory
from engines.base import Capabilities

#: The reference models represent the paper's contact exactly (rigid, both coefficients
#: for Coulomb); the one-angle models have no contact point (q1 is NaN).
TWO_ANGLE = Capabilities(static_and_kinetic_friction=True, exact_bore_geometry=True, contact="rigid")
ONE_ANGLE = Capabilities(static_and_kinetic_friction=False, exact_bore_geometry=False, contact="none", two_angles=False)


@dataclass(frozen=True)
class AnalyticModel:
    """A reference model seen through the same interface as an engine adapter."""

    name: str
    description: str
    run: Callable[..., Trajectory]
    capabilities: Capabilities

    def versions(self) -> dict[str, str]:
        return library_versions("numpy", "scipy", "numba")

    def aligned_case(self, case: Case) -> Case:
        return case

    def alignment_notes(self, case: Case) -> list[str]:
        return []

    def simulate(self, case: Case, t_end: float = 15.0, **options: Any) -> Trajectory:
        return self.run(case, t_end=t_end, **options)


def engine_names() -> list[str]:
    """The registered engines, sorted by name."""
    return engines.names()


def names() -> list[str]:
    """All model and engine names, models first."""
    return list(MODELS) + engine_names()


def kind(name: str) -> str:
    """``"model"`` or ``"engine"``."""
    _check_name(name)
    return "model" if name in MODELS else "engine"


def _check_name(name: str) -> None:
    if name not in MODELS and name not in engines.entry_points():
        hint = difflib.get_close_matches(name, names(), n=1)
        raise UnknownModel(f"unknown model {name!r}" + (f"; did you mean {hint[0]!r}?" if hint else "")
                           + f"; known: {', '.join(names())}")


@lru_cache(maxsize=None)
def adapter_class(name: str) -> type:
    """The adapter class an engine name is registered with (its module imported, not its engine)."""
    _check_name(name)
    ep = engines.entry_points()[name]
    try:
        cls = ep.load()
    except Exception as exc:  # a broken third-party registration must cost that engine only
        raise EngineUnavailable(f"{name}: its adapter {ep.value} does not load ({type(exc).__name__}: {exc})") from None
    if getattr(cls, "name", None) != name:  # settings and results are keyed by the class's name
        raise EngineUnavailable(f"{name}: registered as {name!r} but its adapter {ep.value} is named "
                                f"{getattr(cls, 'name', None)!r}; register it under its own name")
    return cls


def unavailable_reason(name: str) -> str | None:
    """None if `name` can run here, else why not (one line)."""
    _check_name(name)
    if name in MODELS:
        return None
    try:
        requires = adapter_class(name).requires
    except EngineUnavailable as exc:
        return str(exc)
    if importlib.util.find_spec(requires.import_name) is None:
        return (f"{name}: engine package {requires.import_name!r} (distribution {requires.distribution!r}) is not installed; "
                f"{requires.install_hint}")
    return None


@lru_cache(maxsize=None)
def get(name: str):
    """The simulator object for `name` (raises UnknownModel or EngineUnavailable)."""
    reason = unavailable_reason(name)
    if reason:
        raise EngineUnavailable(reason)
    if name in MODELS:
        target, description = MODELS[name]
        module_name, func = target.split(":")
        module = importlib.import_module(module_name)
        caps = TWO_ANGLE if name == "coulomb" else ONE_ANGLE
        return AnalyticModel(name, description, getattr(module, func), caps)
    cls = adapter_class(name)
    try:  # installed, but does it import?  (a broken build: that engine's failure, with the hint)
        importlib.import_module(cls.requires.import_name)
    except ImportError as exc:
        raise EngineUnavailable(f"{name}: cannot import its engine ({exc}); {cls.requires.install_hint}") from None
    return cls()


def distribution(name: str) -> str | None:
    """The distribution an engine's results depend on (None for a reference model)."""
    return None if kind(name) == "model" else adapter_class(name).requires.distribution


def available() -> list[str]:
    """Names that can run on this machine."""
    return [n for n in names() if unavailable_reason(n) is None]


def describe() -> list[dict[str, str]]:
    """One row per model and engine: name, kind, description, status."""
    rows = []
    for name in names():
        reason = unavailable_reason(name)
        if name in MODELS:
            description = MODELS[name][1]
        else:
            try:
                description = adapter_class(name).description
            except EngineUnavailable:
                description = ""
        rows.append({"name": name, "kind": kind(name), "description": description,
                     "available": "yes" if reason is None else f"no: {reason.split('; ', 1)[-1]}"})
    return rows


def check_options(sim, options: dict[str, Any]) -> None:
    """Unknown keyword options name themselves in a one-line error."""
    run = sim.run if isinstance(sim, AnalyticModel) else sim.simulate
    params = inspect.signature(run).parameters
    if any(p.kind is p.VAR_KEYWORD for p in params.values()) and not isinstance(sim, AnalyticModel):
        return  # engines take their settings as keywords and check them themselves
    allowed = [p for p in params if p not in ("case", "self")]
    for key in options:
        if key not in params:
            raise CaseError(key, f"not an option of {sim.name}; options: {', '.join(allowed)}")
