"""The contract every model and engine must meet (cf. scikit-learn's estimator checks).

`checks_for(simulator)` yields the ``check_*`` functions that apply to a simulator,
chosen by its `capabilities`; each takes ``(simulator, settings)`` where settings are
the short, coarse run options of `CONTRACT_SETTINGS`-style tables, and raises
AssertionError with a message on failure.  They live in library code so that an
engine outside this repository can run them::

    for check in checks_for(sim):
        check(sim, {"t_end": 0.3})
"""

from __future__ import annotations

import copy
import math
from typing import Any, Callable, Iterator

import numpy as np

from analytic.case import Case
from analytic.errors import BearingError
from analytic.trajectory import CHANNELS, PHASES, Trajectory

from ..units import load_case

Check = Callable[[Any, dict], None]

#: Angle tolerance of the engine checks: the accuracy target of the engines against the
#: reference (0.1 deg on swing-end amplitudes), in rad.
ENGINE_ANGLE_TOL = math.radians(0.1)
#: The reference's own: DOP853 at rtol 1e-10 over a short run, with round-off headroom.
REFERENCE_ANGLE_TOL = 1e-8


def _run(sim, case: Case, settings: dict) -> Trajectory:
    opts = {k: v for k, v in settings.items() if k != "t_end"}
    return sim.simulate(case, t_end=settings["t_end"], **opts)


def _tol(sim) -> float:
    from analytic import MODELS

    return REFERENCE_ANGLE_TOL if sim.name in MODELS else ENGINE_ANGLE_TOL


def check_grid_and_channels(sim, settings: dict) -> None:
    """Time starts at 0, never decreases, ends at t_end; channels are finite arrays of one length."""
    tr = _run(sim, load_case("paper"), settings)
    assert isinstance(tr, Trajectory), f"{sim.name}: simulate must return a Trajectory, got {type(tr).__name__}"
    assert tr.t[0] == 0.0 and np.all(np.diff(tr.t) >= 0), f"{sim.name}: time must start at 0 and never decrease"
    assert abs(tr.t[-1] - settings["t_end"]) < 1e-9, f"{sim.name}: ends at {tr.t[-1]} s, not t_end"
    steps = np.diff(tr.t)
    assert np.max(steps) <= settings.get("sample_dt", 1e-4) * (1 + 1e-6), f"{sim.name}: samples further apart than sample_dt"
    for name in ("q2", "q2dot", "normal_force", "slip"):
        assert np.all(np.isfinite(getattr(tr, name))), f"{sim.name}: non-finite {name}"
    two_angles = sim.capabilities.two_angles
    assert np.all(np.isfinite(tr.q1)) if two_angles else np.all(np.isnan(tr.q1)), f"{sim.name}: q1 must be finite (two angles) or NaN (one)"
    assert set(np.unique(tr.phase)) <= set(PHASES)
    assert np.all(tr.normal_force > 0), f"{sim.name}: the journal lost contact in the paper case"
    # units: radians (45 deg start), SI force (weight ~44.5 N)
    assert abs(tr.q2[0] - math.radians(45)) < 1e-6, f"{sim.name}: q2(0) must be the case's 45 deg in rad"
    assert 5 < np.median(tr.normal_force) < 200, f"{sim.name}: normal force not in N?"


def check_meta_fields(sim, settings: dict) -> None:
    """meta names the model, the case, versions, wall time, events and status."""
    tr = _run(sim, load_case("paper"), settings)
    for key in ("model", "case", "versions", "wall_time", "events", "status"):
        assert key in tr.meta, f"{sim.name}: meta lacks {key!r}"
    assert tr.meta["model"] == sim.name
    assert tr.meta["versions"] and all(isinstance(v, str) for v in tr.meta["versions"].values())
    assert all({"t", "kind"} <= set(e) for e in tr.meta["events"])
    assert Case.from_dict(tr.meta["case"]) == load_case("paper")


def check_csv_round_trip(sim, settings: dict) -> None:
    """to_csv / from_csv keep every sample and the meta."""
    tr = _run(sim, load_case("paper"), settings)
    back = Trajectory.from_csv(tr.to_csv())
    for name in ("t", *CHANNELS):
        a, b = getattr(tr, name), getattr(back, name)
        assert np.array_equal(a, b, equal_nan=True), f"{sim.name}: {name} changed in the CSV round trip"
    assert back.meta["model"] == sim.name


def check_bad_case_one_line_error(sim, settings: dict) -> None:
    """A bad run option is a one-line BearingError, not an engine traceback."""
    try:
        _run(sim, load_case("paper"), {**settings, "t_end": -1.0})
    except BearingError as exc:
        assert "\n" not in str(exc) and "t_end" in str(exc), f"{sim.name}: unclear error {exc!s}"
    else:
        raise AssertionError(f"{sim.name}: t_end = -1 was accepted")


def check_rest_stays_at_rest(sim, settings: dict) -> None:
    """Hanging straight down at rest, nothing moves (within the angle tolerance)."""
    tr = _run(sim, load_case("paper", q2_initial="0 deg"), settings)
    assert np.max(np.abs(tr.q2)) < _tol(sim), f"{sim.name}: drifted {np.degrees(np.max(np.abs(tr.q2))):.3g} deg from rest"


def check_mirror_symmetry(sim, settings: dict) -> None:
    """Released at -45 deg, the motion is the mirror image of the +45 deg release."""
    right = _run(sim, load_case("paper"), settings)
    left = _run(sim, load_case("paper", q2_initial="-45 deg"), settings)
    err = np.max(np.abs(left.resample(right.t).q2 + right.q2))
    assert err < _tol(sim), f"{sim.name}: mirror image differs by {np.degrees(err):.3g} deg"


def check_case_not_mutated(sim, settings: dict) -> None:
    """The case passed in is left as it was."""
    case = load_case("paper")
    before = copy.deepcopy(case.to_dict())
    _run(sim, case, settings)
    assert case.to_dict() == before, f"{sim.name}: changed its case"


def check_deterministic(sim, settings: dict) -> None:
    """The same run twice gives identical samples."""
    a = _run(sim, load_case("paper"), settings)
    b = _run(sim, load_case("paper"), settings)
    for name in ("t", *CHANNELS):
        assert np.array_equal(getattr(a, name), getattr(b, name), equal_nan=True), f"{sim.name}: {name} differs between runs"


ALL_CHECKS: tuple[Check, ...] = (
    check_grid_and_channels, check_meta_fields, check_csv_round_trip, check_bad_case_one_line_error,
    check_rest_stays_at_rest, check_mirror_symmetry, check_case_not_mutated, check_deterministic,
)


def checks_for(sim) -> Iterator[Check]:
    """The checks that apply to `sim` (all of them, today; capabilities select in future)."""
    yield from ALL_CHECKS
