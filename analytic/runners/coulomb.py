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
from .bookkeeping import model_meta, sampling_grid, solver_tolerances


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
    eps1 = 0.0 if eps_limit else case.eps_roll
    eps2 = 0.0 if eps_limit else case.eps_slip
    p = run_params(case, eps1, eps2)
    c, r = case.clearance, case.journal_radius

    y = np.array([case.q1_initial, case.q2_initial, case.q1dot_initial, case.q2dot_initial, 0.0])
    out_y = np.full((grid.size if grid is not None else 0, 5), np.nan)
    out_mode = np.zeros(out_y.shape[0], dtype=np.int8)
    out_fdir = np.zeros(out_y.shape[0])
    empty = np.empty(0)
    sol_t = np.empty(100_000)
    sol_y = np.empty((100_000, 5))
    breaks: list[tuple[float, int, np.ndarray, int, float]] = []  # (t, 0 pre / 1 post, y, mode, fdir)
    log: list[dict] = []
    seg_bounds: list[tuple[int, int, int, float]] = []  # solver-point index range per mode
    projection_loss = 0.0
    n_steps = n_rhs = 0

    def enter_contact(t: float, y: np.ndarray) -> tuple[int, float]:
        """Rolling if Eq. 8 holds at this zero-slip state, else the transition (Eq. 9)."""
        _, N, F = rolling_accel(y[0], y[1], y[3], p)
        if abs(F) <= case.mu_static * N:
            log.append({"t": t, "kind": "rolling_start"})
            return ROLLING, 0.0
        log.append({"t": t, "kind": "transition_start"})
        return _break_away(F, eps2)

    t = 0.0
    slip0 = c * y[2] + r * y[3]
    if abs(slip0) > eps1:
        mode, fdir = SLIDING, -math.copysign(1.0, slip0)
    else:
        projection_loss += project_to_rolling(case, y) if slip0 else 0.0
        mode, fdir = enter_contact(0.0, y)
    g_entry = np.empty(4)

    def entry_problem(t: float, y: np.ndarray, mode: int, fdir: float) -> tuple[int, str] | None:
        """(status, why) if the mode entered at (t, y) cannot run, else None.  An event function
        that starts beyond its zero never fires, so N > 0 and the distance from Painleve's
        singularity are checked as each mode starts (the release, and after every switch)."""
        p[MODE_SLOT], p[FDIR_SLOT] = mode, fdir
        events(t, y, p, g_entry)
        if g_entry[3] <= 0:
            return 2, _painleve_text(case, y, fdir, p)
        if g_entry[1] <= 0:
            return 1, f"N = {g_entry[1]:.4g} N <= 0 on entering {PHASE_NAMES[mode]}"
        return None

    problem = entry_problem(0.0, y, mode, fdir)
    if problem is not None:
        status, why = problem
        raise SimulationError(f"coulomb: {why} at the initial state" if status == 2 else f"coulomb: no contact at the initial state ({why})")
    gi = si = 0
    h = 0.0
    status, message = 0, "reached t_end"
    new_segment = True
    while True:
        p[MODE_SLOT], p[FDIR_SLOT] = mode, fdir
        if new_segment:
            if si == sol_t.size:
                sol_t, sol_y = np.concatenate([sol_t, sol_t]), np.concatenate([sol_y, sol_y])
            sol_t[si], sol_y[si] = t, y
            si += 1
            seg_bounds.append((si - 1, si - 1, mode, fdir))
        g0 = gi
        code, t_new, y_new, which, gi, si, h, ns, nr = dop853.integrate(
            COULOMB, EVENT_DIRECTIONS[mode], t, y, t_end, p, rtol, atol, h,
            grid if grid is not None else empty, gi, out_y, sol_t, sol_y, si, 10_000_000, event_resolution)
        n_steps += ns
        n_rhs += nr
        if progress is not None:
            progress(t_new, t_end)
        out_mode[g0:gi], out_fdir[g0:gi] = mode, fdir
        seg_bounds[-1] = (seg_bounds[-1][0], si, mode, fdir)
        t, y = t_new, y_new.copy()
        new_segment = False
        if code == dop853.BUFFER_FULL:  # the step was accepted but not stored: store it, go on
            sol_t, sol_y = np.concatenate([sol_t, sol_t]), np.concatenate([sol_y, sol_y])
            sol_t[si], sol_y[si] = t, y
            si += 1
            continue
        if code == dop853.REACHED_END:
            break
        if code != dop853.EVENT:
            raise SimulationError(f"coulomb: integration failed at t = {t:.9g} s in {PHASE_NAMES[mode]}: {dop853.failure_text(code)}")
        if len(log) >= max_events:
            raise SimulationError(
                f"coulomb: more than max_events={max_events} mode switches by t = {t:.6g} s (Zeno-like chattering); "
                "raise max_events or widen eps_slip - eps_roll"
            )
        breaks.append((t, 0, y.copy(), mode, fdir))
        if which == 1:
            log.append({"t": t, "kind": "contact_lost"})
            status, message = 1, f"contact lost (N = 0) at t = {t:.9g} s"
            break
        if which == 3:
            log.append({"t": t, "kind": "painleve"})
            status, message = 2, f"{_painleve_text(case, y, fdir, p)} at t = {t:.9g} s"
            break
        if mode == SLIDING or (mode == TRANSITION and which == 2):
            removed = project_to_rolling(case, y) if eps1 > 0 else 0.0
            projection_loss += removed
            log.append({"t": t, "kind": "rolling_entry", "energy_removed": removed})
            mode, fdir = enter_contact(t, y)
        elif mode == ROLLING:
            log.append({"t": t, "kind": "rolling_end"})
            mode, fdir = _break_away(rolling_accel(y[0], y[1], y[3], p)[2], eps2)
            log.append({"t": t, "kind": "transition_start"})
        else:  # transition reached eps2
            log.append({"t": t, "kind": "sliding_start"})
            mode = SLIDING
        breaks.append((t, 1, y.copy(), mode, fdir))
        problem = entry_problem(t, y, mode, fdir)
        if problem is not None:
            status, why = problem
            log.append({"t": t, "kind": "contact_lost" if status == 1 else "painleve"})
            message = f"contact lost ({why}) at t = {t:.9g} s" if status == 1 else f"{why} at t = {t:.9g} s"
            break
        new_segment = True
        h = 0.0

    if grid is None:
        t_s, y_s = sol_t[:si].copy(), sol_y[:si].copy()
        modes = np.empty(si, dtype=np.int8)
        fdirs = np.empty(si)
        for a, b, mode_k, fdir_k in seg_bounds:
            modes[a:b], fdirs[a:b] = mode_k, fdir_k
    else:
        keep = ~np.isnan(out_y[:, 0])
        bt = np.array([b_[0] for b_ in breaks])
        rank = np.concatenate([np.full(int(keep.sum()), 2), [b_[1] for b_ in breaks]])
        t_all = np.concatenate([grid[keep], bt])
        order = np.lexsort((rank, t_all))
        t_s = t_all[order]
        y_s = np.concatenate([out_y[keep], np.array([b_[2] for b_ in breaks]).reshape(-1, 5)])[order]
        modes = np.concatenate([out_mode[keep], np.array([b_[3] for b_ in breaks], dtype=np.int8)])[order]
        fdirs = np.concatenate([out_fdir[keep], np.array([b_[4] for b_ in breaks])])[order]
    N = np.empty(t_s.size)
    slip = np.empty(t_s.size)
    torque = np.empty(t_s.size)
    outputs(y_s, modes, fdirs, p, N, slip, torque)
    phase = np.array(PHASE_NAMES)[modes]
    meta = model_meta(
        "coulomb", case, wall0,
        solver={"method": "DOP853 (numba), events on the dense output (Brent)", "rtol": rtol, "atol": atol,
                "n_steps": n_steps, "n_rhs": n_rhs},
        options={"t_end": t_end, "sample_dt": sample_dt, "eps_limit": eps_limit, "eps_roll": eps1,
                 "eps_slip": eps2, "max_events": max_events, "event_resolution": event_resolution},
        events=log, status=status, message=message,
        extra={"projection_energy_loss": projection_loss, "n_samples": int(t_s.size)},
    )
    return Trajectory(t_s, y_s[:, 0], y_s[:, 1], y_s[:, 2], y_s[:, 3], N, slip, phase, meta,
                      friction_torque=torque, friction_work=y_s[:, 4])


def _break_away(F_required: float, eps2: float) -> tuple[int, float]:
    """Mode and friction direction once Eq. 8 fails: the transition keeps the direction of the
    friction force that rolling needed (Eq. 9, corrected sign); with eps2 = 0 it is sliding."""
    return (TRANSITION if eps2 > 0 else SLIDING), math.copysign(1.0, F_required)
