"""The Coulomb reference run: the hybrid model of `analytic.equations.coulomb` (Eqs. 1-10) with
its mode switches located as events on the compiled DOP853's dense output (`analytic.solver`).

* sliding -> rolling when |slip| falls to eps1 (``slip_below_eps_roll``).  The leftover
  slip is removed by a tangential impulse at C (the mass-matrix projection of
  (q1', q2') onto slip = 0: the smallest kinetic-energy change that satisfies the
  rolling constraint).  The energy it removes is reported separately
  (``meta["projection_energy_loss"]``).  If the stick test (Eq. 8) fails on entry, the
  rolling phase has zero length and the run goes straight to the transition.
* rolling -> transition when mu_s N - |F| falls to zero (``stick_limit_reached``).
* transition -> sliding when |slip| reaches eps2 (``slip_reached_eps_slip``).
* contact lost when N falls to zero (``normal_force_zero``): the run stops with
  status 1 and says so, instead of integrating through it.
* Painlevé's paradox (sliding and transition; `PAINLEVE_MARGIN`): the run stops with
  status 2 and says so (an initial state already there is a `SimulationError`).

The run starts in the mode its initial state implies: |slip| > eps1 starts sliding;
otherwise (the paper's case: at rest) the stick test decides between rolling and
the transition, since an at-rest contact is a rolling contact whose friction
demand is either within mu_s N or not.
"""

from __future__ import annotations

import math
import time
from typing import Callable

import numpy as np

from ..case import Case
from ..equations.coulomb import (EVENT_DIRECTIONS, FDIR_SLOT, MODE_SLOT, PHASE_NAMES, ROLLING, SLIDING, TRANSITION,
                                 events, outputs, painleve_ratio, project_to_rolling, rolling_accel, run_params)
from ..errors import SimulationError
from ..solver import dop853
from ..solver.dispatch import COULOMB
from ..trajectory import Trajectory
from .bookkeeping import SampleRows, model_meta, sampling_grid, solver_tolerances


def _painleve_text(case: Case, y: np.ndarray, fdir: float, p: np.ndarray) -> str:
    ratio = painleve_ratio(y[0], y[1], fdir, p)
    return (f"the sliding equations are singular (Painleve's paradox: friction leaves {ratio:.2g} of the inertia "
            f"J + m L^2 sin^2(q2 - q1) at q2 - q1 = {math.degrees(y[1] - y[0]):.3g} deg; mu_kinetic = {case.mu_kinetic:g} "
            "is too large for this pendulum's m, L, J and r)")



def simulate(
    case: Case,
    t_end: float = 15.0,
    sample_dt: float | None = 1e-4,
    rtol: float = 1e-10,
    atol: float | None = None,
    eps_limit: bool = False,
    max_events: int = 100_000,
    event_resolution: float = 3e-5,
    progress: Callable[[float, float], None] | None = None,
) -> Trajectory:
    """Run the hybrid Coulomb model from the case's initial state.

    ``sample_dt`` gives a uniform grid (plus both sides of every mode switch);
    ``None`` returns the solver's own points.  ``eps_limit=True`` takes eps1 = eps2 = 0
    (rolling starts at exactly zero slip; the transition has zero length).
    ``max_events`` guards against Zeno-like chattering.  Event functions are checked at
    least every ``event_resolution`` seconds within a step, so that a stick limit crossed
    and recrossed inside one long rolling step, or a slip that dips below eps1 and back
    within one sliding step, is still found: at 1e-4 s a 60 s paper run misses 40 of its
    10 082 events (the late stick-slip, steps of ~1.7e-4 s); from 3e-5 s down to 3e-6 s
    the events and the final state are the same (to 1e-12 rad); 3e-5 s costs 10 % more
    than 1e-4 s (0.54 against 0.49 s for the 15 s paper run).  ``progress(t, t_end)``, if
    given, is called at the end of every mode (136 times over the 15 s paper case).
    """
    wall0 = time.perf_counter()
    grid = sampling_grid(t_end, sample_dt)
    atol = solver_tolerances(rtol, atol, event_resolution)
    run = _HybridRun(case, grid, 0.0 if eps_limit else case.eps_roll, 0.0 if eps_limit else case.eps_slip)
    status, message = run.integrate(t_end, rtol, atol, max_events, event_resolution, progress)
    t_s, y_s, N, slip, torque, phase = run.samples()
    meta = model_meta(
        "coulomb", case, wall0,
        solver={"method": "DOP853 (numba), events on the dense output (Brent)", "rtol": rtol, "atol": atol,
                "n_steps": run.n_steps, "n_rhs": run.n_rhs},
        options={"t_end": t_end, "sample_dt": sample_dt, "eps_limit": eps_limit, "eps_roll": run.eps1,
                 "eps_slip": run.eps2, "max_events": max_events, "event_resolution": event_resolution},
        events=run.log, status=status, message=message,
        extra={"projection_energy_loss": run.projection_loss, "n_samples": int(t_s.size)},
    )
    return Trajectory(t_s, y_s[:, 0], y_s[:, 1], y_s[:, 2], y_s[:, 3], N, slip, phase, meta,
                      friction_torque=torque, friction_work=y_s[:, 4], contact_fraction=np.ones(t_s.size))


_PHASE_LABELS = np.array(PHASE_NAMES, dtype="<U10")  # the dtype `Trajectory` keeps


class _HybridRun:
    """One run's state: the current mode, the samples (on the grid, with both sides of every switch;
    or the solver's points), the event log and the counters."""

    def __init__(self, case: Case, grid: np.ndarray | None, eps1: float, eps2: float):
        self.case, self.grid, self.eps1, self.eps2 = case, grid, eps1, eps2
        self.p = run_params(case, eps1, eps2)
        self.y = np.array([case.q1_initial, case.q2_initial, case.q1dot_initial, case.q2dot_initial, 0.0])
        self.rows = SampleRows(grid, 5, {"mode": np.int8, "fdir": float}) if grid is not None else None
        self.gi = 0
        self.sol_t = np.empty(100_000 if grid is None else 0)  # the solver's points, kept without a grid
        self.sol_y = np.empty((self.sol_t.size, 5))
        self.si = 0
        self.log: list[dict] = []
        self.seg_bounds: list[tuple[int, int, int, float]] = []  # solver-point index range per mode
        self.projection_loss = 0.0
        self.n_steps = self.n_rhs = 0
        self._g = np.empty(4)
        self.mode, self.fdir = self._initial_mode()
        problem = self._entry_problem(0.0, self.y)
        if problem is not None:
            status, why = problem
            raise SimulationError(f"coulomb: {why} at the initial state" if status == 2 else f"coulomb: no contact at the initial state ({why})")

    def _initial_mode(self) -> tuple[int, float]:
        """Sliding if the initial slip exceeds eps1; otherwise the state is projected onto zero slip and
        the stick test decides (an at-rest contact is a rolling contact)."""
        y, case = self.y, self.case
        slip0 = case.clearance * y[2] + case.journal_radius * y[3]
        if abs(slip0) > self.eps1:
            return SLIDING, -math.copysign(1.0, slip0)
        self.projection_loss += project_to_rolling(case, y) if slip0 else 0.0
        return self._enter_contact(0.0, y)

    def _enter_contact(self, t: float, y: np.ndarray) -> tuple[int, float]:
        """Rolling if Eq. 8 holds at this zero-slip state, else the transition (Eq. 9)."""
        _, N, F = rolling_accel(y[0], y[1], y[3], self.p)
        if abs(F) <= self.case.mu_static * N:
            self.log.append({"t": t, "kind": "rolling_start"})
            return ROLLING, 0.0
        self.log.append({"t": t, "kind": "transition_start"})
        return _break_away(F, self.eps2)

    def _entry_problem(self, t: float, y: np.ndarray) -> tuple[int, str] | None:
        """(status, why) if the current mode, entered at (t, y), cannot run, else None.  An event
        function that starts beyond its zero never fires, so N > 0 and the distance from Painleve's
        singularity are checked as each mode starts (the release, and after every switch)."""
        p, g = self.p, self._g
        p[MODE_SLOT], p[FDIR_SLOT] = self.mode, self.fdir
        events(t, y, p, g)
        if g[3] <= 0:
            return 2, _painleve_text(self.case, y, self.fdir, p)
        if g[1] <= 0:
            return 1, f"N = {g[1]:.4g} N <= 0 on entering {PHASE_NAMES[self.mode]}"
        return None

    def _store(self, t: float, y: np.ndarray) -> None:
        """Append a solver point, doubling the buffers when full."""
        if self.si == self.sol_t.size:
            self.sol_t, self.sol_y = np.concatenate([self.sol_t, self.sol_t]), np.concatenate([self.sol_y, self.sol_y])
        self.sol_t[self.si], self.sol_y[self.si] = t, y
        self.si += 1

    def integrate(self, t_end: float, rtol: float, atol: float, max_events: int, event_resolution: float,
                  progress: Callable[[float, float], None] | None) -> tuple[int, str]:
        """Integrate mode after mode until t_end, contact loss or Painleve's paradox: (status, message)."""
        rows = self.rows
        grid = self.grid if rows is not None else np.empty(0)
        no_rows = np.empty((0, 5))
        t, y, p = 0.0, self.y, self.p
        gi, h = self.gi, 0.0
        new_segment = True
        while True:
            p[MODE_SLOT], p[FDIR_SLOT] = self.mode, self.fdir
            if new_segment and rows is None:
                self._store(t, y)
                self.seg_bounds.append((self.si - 1, self.si - 1, self.mode, self.fdir))
            g0 = gi
            code, t_new, y_new, which, gi, self.si, h, ns, nr = dop853.integrate(
                COULOMB, EVENT_DIRECTIONS[self.mode], t, y, t_end, p, rtol, atol, h,
                grid, gi, no_rows if rows is None else rows.out, self.sol_t, self.sol_y, self.si, 10_000_000, event_resolution)
            self.n_steps += ns
            self.n_rhs += nr
            if progress is not None:
                progress(t_new, t_end)
            self.gi = gi
            if rows is not None:
                rows.segment(g0, gi, mode=self.mode, fdir=self.fdir)
            else:
                self.seg_bounds[-1] = (self.seg_bounds[-1][0], self.si, self.mode, self.fdir)
            t, y = t_new, y_new.copy()
            new_segment = False
            if code == dop853.BUFFER_FULL:  # the step was accepted but not stored: store it, go on
                self._store(t, y)
                continue
            if code == dop853.REACHED_END:
                return 0, "reached t_end"
            if code != dop853.EVENT:
                raise SimulationError(f"coulomb: integration failed at t = {t:.9g} s in {PHASE_NAMES[self.mode]}: "
                                      f"{dop853.failure_text(code)}")
            if len(self.log) >= max_events:
                raise SimulationError(
                    f"coulomb: more than max_events={max_events} mode switches by t = {t:.6g} s (Zeno-like chattering); "
                    "raise max_events or widen eps_slip - eps_roll"
                )
            stop = self._switch(t, y, which)
            if stop is not None:
                return stop
            new_segment = True
            h = 0.0

    def _switch(self, t: float, y: np.ndarray, which: int) -> tuple[int, str] | None:
        """The mode after event `which` at (t, y), both sides recorded; (status, message) if the run stops."""
        self._keep_side(t, y)
        if which == 1:
            self.log.append({"t": t, "kind": "contact_lost"})
            return 1, f"contact lost (N = 0) at t = {t:.9g} s"
        if which == 3:
            self.log.append({"t": t, "kind": "painleve"})
            return 2, f"{_painleve_text(self.case, y, self.fdir, self.p)} at t = {t:.9g} s"
        if self.mode == SLIDING or (self.mode == TRANSITION and which == 2):
            removed = project_to_rolling(self.case, y) if self.eps1 > 0 else 0.0
            self.projection_loss += removed
            self.log.append({"t": t, "kind": "rolling_entry", "energy_removed": removed})
            self.mode, self.fdir = self._enter_contact(t, y)
        elif self.mode == ROLLING:
            self.log.append({"t": t, "kind": "rolling_end"})
            self.mode, self.fdir = _break_away(rolling_accel(y[0], y[1], y[3], self.p)[2], self.eps2)
            self.log.append({"t": t, "kind": "transition_start"})
        else:  # transition reached eps2
            self.log.append({"t": t, "kind": "sliding_start"})
            self.mode = SLIDING
        self._keep_side(t, y)
        problem = self._entry_problem(t, y)
        if problem is not None:
            status, why = problem
            self.log.append({"t": t, "kind": "contact_lost" if status == 1 else "painleve"})
            return status, f"contact lost ({why}) at t = {t:.9g} s" if status == 1 else f"{why} at t = {t:.9g} s"
        return None

    def _keep_side(self, t: float, y: np.ndarray) -> None:
        """One side of a switch at (t, y), in the current mode, as a sample (on a grid)."""
        if self.rows is not None:
            self.rows.add(self.gi, t, y, mode=self.mode, fdir=self.fdir)

    def samples(self) -> tuple[np.ndarray, ...]:
        """(t, y, N, slip, torque, phase) of every sample: the grid's (or the solver's points) and both
        sides of every switch, each with the outputs of its own mode."""
        if self.rows is None:
            si = self.si
            t_s, y_s = self.sol_t[:si].copy(), self.sol_y[:si].copy()
            modes = np.empty(si, dtype=np.int8)
            fdirs = np.empty(si)
            for a, b, mode_k, fdir_k in self.seg_bounds:
                modes[a:b], fdirs[a:b] = mode_k, fdir_k
        else:
            t_s, y_s, modes, fdirs = self.rows.rows(self.gi)
        N = np.empty(t_s.size)
        slip = np.empty(t_s.size)
        torque = np.empty(t_s.size)
        outputs(y_s, modes, fdirs, self.p, N, slip, torque)
        return t_s, y_s, N, slip, torque, _PHASE_LABELS.take(modes)


def _break_away(F_required: float, eps2: float) -> tuple[int, float]:
    """Mode and friction direction once Eq. 8 fails: the transition keeps the direction of the
    friction force that rolling needed (Eq. 9, corrected sign); with eps2 = 0 it is sliding."""
    return (TRANSITION if eps2 > 0 else SLIDING), math.copysign(1.0, F_required)
