"""What an engine adapter provides, and `StepEngine`, the base for engines stepped from Python.

An adapter is a class, registered under the entry-point group ``bearing_crosscheck.engines``
(`engines`), whose instances have (structural typing, nothing to inherit):

* ``name`` and ``description`` (one line);
* ``requires``: a :class:`Requires` naming the engine's distribution and how to install it, a
  class attribute, so that a missing engine is reported without importing it (the adapter's
  module imports its engine on first use, never at import time);
* ``capabilities``: a :class:`Capabilities` saying what the engine can represent;
* ``versions() -> dict[str, str]``: engine and library versions, recorded in every result;
* ``default_settings(case) -> dict``: engine-native numerical settings derived from the case;
* ``setting_units``: the SI unit of each numerical setting but ``dt`` ("" for a pure number), and
  ``zero_means``: the numerical settings for which 0 is meaningful, with what it means (class
  attributes, `setting_units`);
* optionally, for the settings machinery of :func:`resolve_settings`: ``presets(case)`` (named
  sets of settings, the default one named by the ``preset`` setting), ``derived_settings(case,
  settings)`` (defaults that follow other settings, e.g. the step) and ``check_settings(case,
  settings)`` (the engine's own bounds, one-line `CaseError`);
* ``aligned_parameters(case, settings) -> dict[str, float]``: the case as the engine sees it;
* ``aligned_case(case) -> Case``: the case with the simplifications the engine imposes (for
  example ``mu_static = mu_kinetic`` for a single friction coefficient), so the harness runs
  the reference on the same physics;
* ``simulate(case, t_end, sample_dt=1e-4, **settings) -> Trajectory``.

A stepping engine subclasses :class:`StepEngine` and implements, in order:

1. ``name``, ``description``, ``capabilities`` and ``requires`` class attributes and ``versions()``;
2. ``default_settings(case)``: must contain ``dt`` (the step, s) and, with presets, ``preset``
   (the default one's name); every other key is engine-native;
3. ``_build(case, settings) -> tuple[float, ...]``: create the world, the journal at its initial
   state; return the record of t = 0 (below);
4. ``_advance(samples, per_sample, dt, out)``: the hot loop, in the engine's own terms: take
   ``samples * per_sample`` steps of ``dt`` and append, after every ``per_sample`` steps, one
   record (a fixed number of floats, the engine's raw state) to ``out``, an ``array("d")``;
5. ``_outputs(records, t)``: the ``(n, width)`` records at the times ``t`` turned, with numpy,
   into ``(q1, q2, q1dot, q2dot, normal_force, slip, sticking, contact_fraction)`` in SI, q1
   being the direction of the journal centre seen from the bearing centre, measured like q2 from
   the downward vertical; ``normal_force`` the contact's normal impulse over the sample interval
   divided by it (the honest average, not the last step's); ``sticking`` True where the engine's
   own test says the contact holds; ``contact_fraction`` the share of the sample's steps that had
   contact (so that a contact that bounces within a sample stays visible); raise
   `SimulationError` at the first record that is not physical.

Only the stepping runs per step in Python; everything derived from the state is computed a
chunk of samples at a time (1 % of the run), which also sets how often progress is reported
and how far past a failure an engine runs before it is stopped.

The base does the bookkeeping: the settings (:func:`resolve_settings`: presets, derived defaults,
unknown keys, types and bounds), sampling on the uniform grid, a progress callback, non-finite
detection, wall time, versions and the ``meta`` fields common to all engines.  Engines import only the problem's types
(`Case`, `Trajectory`, errors) from `analytic`, never its equations.
"""

from __future__ import annotations

import importlib.metadata
import math
import time
from array import array
from dataclasses import dataclass
from typing import Any, Callable, Mapping

import numpy as np

from analytic.case import Case
from analytic.errors import CaseError, SimulationError
from analytic.trajectory import Trajectory
from analytic.trajectory import uniform_grid as sample_grid

Progress = Callable[[float, float], None]  # (t_done, t_end)

#: The unit of the one setting every engine has, its step.  Each adapter lists the SI unit of its
#: other numerical settings in its ``setting_units`` ("" for a pure number): settings are SI
#: magnitudes, and a case file or ``--set`` may give one in any unit of its dimension ("0.2 ms"),
#: which `comparisons.units` converts and checks with `setting_units`.  An adapter's ``zero_means``
#: names the numerical settings for which 0 is meaningful, with what it means; every other number
#: must be positive.  Upper bounds are the engine's (``check_settings``).
SETTING_UNITS = {"dt": "s"}


def setting_units(engine: Any) -> dict[str, str]:
    """The SI unit of every numerical setting of `engine` (an adapter class or instance)."""
    return {**SETTING_UNITS, **getattr(engine, "setting_units", {})}


@dataclass(frozen=True)
class Requires:
    """The Python distribution an engine comes in: checked before its adapter runs, so a missing
    engine is one line with `install`, and recorded (with its version) in every result."""

    distribution: str
    module: str = ""  # the import name, if it differs from the distribution's
    install: str = ""  # default: pip install <distribution>

    @property
    def import_name(self) -> str:
        return self.module or self.distribution.replace("-", "_")

    @property
    def install_hint(self) -> str:
        return self.install or f"pip install {self.distribution}"


@dataclass(frozen=True)
class Capabilities:
    """What an engine can represent of the paper's contact."""

    static_and_kinetic_friction: bool
    exact_bore_geometry: bool
    contact: str  # "rigid" (velocity-level impulses), "penalty" (stiffness and damping) or "soft-constraint" (MuJoCo's, mostly a constraint)
    two_angles: bool = True  # reports q1 (contact angle)
    #: friction proportional to the slip below a slip speed (a regularized law): a held load creeps, even one
    #: that needs less than mu_s N, so two coefficients (static_and_kinetic_friction) do not make it hold
    regularized_friction: bool = False


def merge_settings(name: str, defaults: Mapping[str, Any], case: Case, overrides: Mapping[str, Any],
                   zero_means: Mapping[str, str] | None = None) -> dict[str, Any]:
    """Defaults, then the case file's ``[engines.<name>]`` table, then keyword overrides.

    Unknown keys, values of another type than the default's, non-finite or negative numbers, zero
    where `zero_means` (the adapter's) does not allow it and fractional counts raise a one-line
    `CaseError`; upper bounds are the engine's.  Presets and derived defaults: :func:`resolve_settings`.
    """
    zero_means = zero_means or {}
    settings = dict(defaults)
    for source in (case.engines.get(name, {}), overrides):
        for key, value in source.items():
            if key not in defaults:
                raise CaseError(f"engines.{name}.{key}", f"unknown setting; expected one of {', '.join(sorted(defaults))}")
            kind = type(defaults[key])
            if kind is bool:
                if isinstance(value, str):
                    value = {"true": True, "false": False}.get(value.lower(), value)
                if not isinstance(value, bool):
                    raise CaseError(f"engines.{name}.{key}", f"expected true or false, got {value!r}")
            elif kind in (int, float):
                try:
                    number = float(value)
                except (TypeError, ValueError):
                    raise CaseError(f"engines.{name}.{key}", f"expected a number, got {value!r}") from None
                if key in zero_means and math.isfinite(number) and number < 0:
                    raise CaseError(f"engines.{name}.{key}", f"must be zero ({zero_means[key]}) or positive, got {value!r}")
                if not math.isfinite(number) or (number <= 0 and key not in zero_means):
                    raise CaseError(f"engines.{name}.{key}", f"must be a positive finite number, got {value!r}")
                if kind is int and not number.is_integer():
                    raise CaseError(f"engines.{name}.{key}", f"must be a whole number, got {value!r}")
                value = int(number) if kind is int else number
            elif kind is str and not isinstance(value, str):
                raise CaseError(f"engines.{name}.{key}", f"expected a word such as {defaults[key]!r}, got {value!r}")
            settings[key] = value
    return settings


def resolve_settings(engine: Any, case: Case, overrides: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The settings a run of `engine` on `case` uses, every one checked (one-line `CaseError`).

    In order: the engine's defaults; the preset its ``preset`` setting names, if it has presets
    (``engine.presets(case)``: name -> the settings that differ from the defaults); the case's
    ``[engines.<name>]`` table; `overrides`.  Then each default that follows another setting
    (``engine.derived_settings(case, settings)``, e.g. a threshold per step) is derived again from
    the settings in force, unless the table, the overrides or the preset give it (repeated until
    nothing changes, so that a derived default may follow another derived one); last the engine's
    own bounds (``engine.check_settings(case, settings)``).  Explicit settings override the preset.
    """
    overrides = dict(overrides or {})
    defaults = engine.default_settings(case)
    given = {**case.engines.get(engine.name, {}), **overrides}
    fixed = set(given)
    presets = engine.presets(case) if hasattr(engine, "presets") else {}
    if presets:
        chosen = given.get("preset", defaults["preset"])
        if not isinstance(chosen, str) or chosen not in presets:
            raise CaseError(f"engines.{engine.name}.preset", f"expected one of {', '.join(presets)}, got {chosen!r}")
        defaults = {**defaults, **presets[chosen]}
        fixed |= set(presets[chosen])
    settings = merge_settings(engine.name, defaults, case, overrides, getattr(engine, "zero_means", None))
    if hasattr(engine, "derived_settings"):
        for _ in range(len(settings) + 1):  # to a fixed point: a derived default may follow another one
            derived = {k: v for k, v in engine.derived_settings(case, settings).items() if k not in fixed}
            if all(k in settings and settings[k] == v for k, v in derived.items()):
                break
            settings.update(derived)
    if hasattr(engine, "check_settings"):
        engine.check_settings(case, settings)
    return settings


def prepare_run(engine: Any, case: Case, t_end: float, sample_dt: float,
                overrides: Mapping[str, Any]) -> tuple[dict[str, Any], np.ndarray, float, int]:
    """(settings, output grid, step dt, steps per sample), every input checked."""
    settings = resolve_settings(engine, case, overrides)
    grid = sample_grid(t_end, sample_dt)
    dt = float(settings["dt"])
    per_sample = max(1, int(round(sample_dt / dt)))
    if abs(per_sample * dt - sample_dt) > 1e-9 * sample_dt:
        raise CaseError(f"engines.{engine.name}.dt", f"sample_dt {sample_dt:g} s must be a whole multiple of the step {dt:g} s")
    return settings, grid, dt, per_sample


#: What `StepEngine._outputs` returns, in order (module docstring, step 5).
OUTPUTS = ("q1", "q2", "q1dot", "q2dot", "normal_force", "slip", "sticking", "contact_fraction")


class StepEngine:
    """Base for adapters that advance an engine one fixed step at a time (see module doc)."""

    name: str = ""
    description: str = ""
    capabilities: Capabilities
    requires: Requires

    def versions(self) -> dict[str, str]:  # pragma: no cover - abstract
        raise NotImplementedError

    def default_settings(self, case: Case) -> dict[str, Any]:  # pragma: no cover - abstract
        raise NotImplementedError

    def presets(self, case: Case) -> dict[str, dict[str, Any]]:
        """Named sets of settings (none by default; see `resolve_settings`)."""
        return {}

    def derived_settings(self, case: Case, settings: Mapping[str, Any]) -> dict[str, Any]:
        """Defaults that follow other settings, from the settings in force (none by default)."""
        return {}

    def check_settings(self, case: Case, settings: Mapping[str, Any]) -> None:
        """The engine's own bounds on its settings: raise a one-line `CaseError` (none by default)."""

    def aligned_parameters(self, case: Case, settings: Mapping[str, Any] | None = None) -> dict[str, float]:
        """Engine-native values; by default the settings themselves."""
        return dict(settings if settings is not None else self.default_settings(case))

    def aligned_case(self, case: Case, **overrides: Any) -> Case:
        """The case with the simplifications this engine imposes with these settings: by default
        mu_static = mu_kinetic where `run_capabilities` has one friction coefficient, else none."""
        if self.run_capabilities(resolve_settings(self, case, overrides)).static_and_kinetic_friction:
            return case
        return case.with_values(mu_static=case.mu_kinetic)

    def alignment_notes(self, case: Case, **overrides: Any) -> list[str]:
        """Human-readable notes on what the engine cannot represent (with these settings)."""
        return []

    def run_capabilities(self, settings: Mapping[str, Any]) -> Capabilities:
        """What the engine represents with these settings (by default its `capabilities`)."""
        return self.capabilities

    def _build(self, case: Case, settings: Mapping[str, Any]) -> tuple[float, ...]:  # pragma: no cover - abstract
        raise NotImplementedError

    def _advance(self, samples: int, per_sample: int, dt: float, out: array) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def _outputs(self, records: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, ...]:  # pragma: no cover - abstract
        raise NotImplementedError

    def simulate(self, case: Case, t_end: float = 15.0, sample_dt: float = 1e-4, progress: Progress | None = None, **overrides: Any) -> Trajectory:
        """Run the engine from the case's initial state and sample every `sample_dt` seconds."""
        settings, grid, dt, per_sample = prepare_run(self, case, t_end, sample_dt, overrides)
        wall0 = time.perf_counter()
        first = self._build(case, settings)
        chunks = [self._checked_outputs(np.array([first], dtype=float), grid[:1], dt)]
        if progress is not None:
            progress(0.0, float(t_end))
        bounds = np.unique(np.linspace(1, grid.size, 101).round().astype(int))
        for start, stop in zip(bounds[:-1], bounds[1:]):
            out = array("d")
            self._advance(int(stop - start), per_sample, dt, out)
            records = np.frombuffer(out).reshape(stop - start, len(first))
            chunks.append(self._checked_outputs(records, grid[start:stop], dt))
            if progress is not None:
                progress(float(grid[stop - 1]), float(t_end))
        wall = time.perf_counter() - wall0
        *columns, sticking, contact = (np.concatenate(c) for c in zip(*chunks))
        phase = np.where(sticking, "rolling", "sliding")
        return Trajectory(
            grid, *columns, phase, contact_fraction=contact,
            meta=engine_meta(self, case, settings, wall, t_end, sample_dt, phase, grid),
        )

    def _checked_outputs(self, records: np.ndarray, t: np.ndarray, dt: float) -> tuple[np.ndarray, ...]:
        """`_outputs` of the records up to the first non-finite one, which is then reported."""
        finite = np.isfinite(records).all(axis=1)
        bad = int(np.argmin(finite)) if not finite.all() else None
        outputs = self._outputs(records[:bad], t[:bad])
        if len(outputs) != len(OUTPUTS):
            raise SimulationError(f"{self.name}: _outputs returned {len(outputs)} arrays; the contract is {len(OUTPUTS)}: "
                                  f"{', '.join(OUTPUTS)}")
        if bad is not None:
            raise SimulationError(f"{self.name}: non-finite state at t = {t[bad]:.6g} s (step {dt:g} s too large?)")
        return outputs


def own_version() -> str:
    """The installed bearing-crosscheck version, recorded with every engine result."""
    try:
        return importlib.metadata.version("bearing-crosscheck")
    except importlib.metadata.PackageNotFoundError:  # a source tree that is not installed
        return "unknown"


def engine_meta(engine: Any, case: Case, settings: Mapping[str, Any], wall: float, t_end: float, sample_dt: float, phase: np.ndarray, grid: np.ndarray) -> dict[str, Any]:
    """The `meta` fields every engine result carries."""
    starts = np.flatnonzero((phase[1:] == "rolling") & (phase[:-1] != "rolling")) + 1
    ends = np.flatnonzero((phase[1:] != "rolling") & (phase[:-1] == "rolling")) + 1
    events = [{"t": float(grid[i]), "kind": "rolling_start"} for i in starts]
    events += [{"t": float(grid[i]), "kind": "rolling_end"} for i in ends]
    events.sort(key=lambda e: e["t"])
    return {
        "model": engine.name,
        "kind": "engine",
        "description": engine.description,
        "case": case.to_dict(),
        "settings": dict(settings),
        "aligned_parameters": engine.aligned_parameters(case, settings),
        "alignment": engine.alignment_notes(case, **settings),
        "capabilities": vars(engine.run_capabilities(settings)) if hasattr(engine, "run_capabilities") else vars(engine.capabilities),
        "versions": {"bearing-crosscheck": own_version(), **engine.versions()},
        "wall_time": wall,
        "t_end": t_end,
        "sample_dt": sample_dt,
        "n_samples": int(grid.size),
        "events": events,
        "status": 0,
        "message": "reached t_end",
    }
