"""Coulomb friction: the two-degree-of-freedom hybrid model (paper Eqs. 1-10).

Three sets of equations, one per contact mode (see EQUATIONS.md for the derivation
and the corrections to the printed equations):

* ``sliding`` (Eqs. 2-4): q1 and q2 free; friction F = -mu_k N sign(slip) along the
  tangent a2 at C; N (Eq. 4) contains q2'' and is solved together with the
  accelerations as one linear system.
* ``rolling`` (Eqs. 5-8): slip = (R-r) q1' + r q2' = 0, one degree of freedom (Eq. 6),
  valid while the friction it needs satisfies |F| <= mu_s N (Eqs. 7-8).
* ``transition`` (Eqs. 9-10): the stick-to-slip transition; Eqs. 2-3 with the friction
  kept in the direction it had at the end of rolling, magnitude mu_k N, until
  |slip| = eps2.

Switches are located as events on the dense output of a compiled DOP853
(`analytic.integrator`):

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
* Painlevé's paradox (sliding and transition): where friction drives the coefficient of
  q2'' (`sliding_denominator`) to within `PAINLEVE_MARGIN` of zero, Coulomb's law has no
  consistent rigid-body solution; the run stops with status 2 and says so (an initial
  state already there is a `SimulationError`).  Not reached by the paper's case (the
  coefficient stays above 0.79 of its frictionless value for any q2 - q1).

The run starts in the mode its initial state implies: |slip| > eps1 starts sliding;
otherwise (the paper's case: at rest) the stick test decides between rolling and
the transition, since an at-rest contact is a rolling contact whose friction
demand is either within mu_s N or not.

The state carries the friction work W (W' = F slip), so that the energy balance
E(t) - E(0) = W(t) - projection losses can be checked to integration accuracy.
"""

from __future__ import annotations

import math
import time
from typing import Callable

import numpy as np
from numba import njit

from .case import Case
from .errors import SimulationError
from . import integrator, kernels
from .model_run import model_meta, sampling_grid, solver_tolerances
from .trajectory import Trajectory

DESCRIPTION = "Coulomb friction, 2 DOF hybrid: sliding / rolling / transition with exact event location (Eqs. 1-10)"

SLIDING, ROLLING, TRANSITION = 0, 1, 2
_PHASE_NAMES = ("sliding", "rolling", "transition")

# parameter vector layout
_M, _J, _R_J, _R_B, _L, _G, _MUK, _MUS, _EPS1, _EPS2, _MODE, _FDIR = range(12)


def params(case: Case) -> np.ndarray:
    """[m, J, r, R, L, g, mu_k, mu_s] in SI (the layout of the right-hand sides)."""
    return np.array(
        [case.mass, case.centroidal_inertia, case.journal_radius, case.bearing_radius,
         case.arm_length, case.gravity, case.mu_kinetic, case.mu_static]
    )


#: The run stops (status 2) where the sliding equations come within this fraction of their
#: Painlevé singularity (`sliding_denominator`).
PAINLEVE_MARGIN = 1e-3


@njit(cache=True)
def sliding_denominator(sd, cd, k, p):
    """m L^2 sin^2 d + k m L sin d (L cos d - r) + J (d = q2 - q1, k = friction_dir mu_k): the
    coefficient of q2'' in Eqs. 2-4 once N is eliminated, J + m L^2 sin^2 d without friction.

    Where friction drives it to zero the sliding equations have no consistent solution (N
    unbounded or of the wrong sign: Painlevé's paradox), which a large mu_k, a light J and a
    wide clearance allow (mu_k above 0.3 for a 14 in arm with J = 0.125 lbf in s^2).
    """
    m, J, r, L = p[0], p[1], p[2], p[4]
    return m * L * L * sd * sd + k * m * L * sd * (L * cd - r) + J


@njit(cache=True)
def sliding_accel(q1, q2, q1d, q2d, friction_dir, p):
    """(q1'', q2'', N) of Eqs. 2-4, with friction F = friction_dir * mu_k * N along a2.

    Sliding: friction_dir = -sign(slip); transition (Eq. 9, corrected): the sign of the
    friction force at the end of rolling.  Eq. 4 holds q2'', so N is eliminated first;
    dividing by R - r is avoided until the last step.
    """
    m, r, R, L, g, muk = p[0], p[2], p[3], p[4], p[5], p[6]
    c = R - r
    d = q2 - q1
    cd = math.cos(d)
    sd = math.sin(d)
    k = friction_dir * muk
    b1 = m * L * q2d * q2d * sd - m * g * math.sin(q1)  # Eq. 2 without the inertia terms
    b2 = -m * L * c * q1d * q1d * sd - m * g * L * math.sin(q2)  # Eq. 3, corrected g sin q2
    b3 = m * (c * q1d * q1d + L * q2d * q2d * cd + g * math.cos(q1))  # Eq. 4 without q2''
    den = sliding_denominator(sd, cd, k, p)
    q2dd = (b2 + k * r * b3 - L * cd * (b1 + k * b3)) / den
    q1dd = (b1 + k * b3 - m * L * (cd - k * sd) * q2dd) / (m * c)
    N = b3 + m * L * sd * q2dd
    return q1dd, q2dd, N


@njit(cache=True)
def rolling_accel(q1, q2, q2d, p):
    """(q2'', N, F) while rolling: Eq. 6, Eq. 4 with q1' = -r q2'/(R-r), and the friction
    force along a2 that rolling needs (the left side of Eqs. 7-8, times m)."""
    m, J, r, R, L, g = p[0], p[1], p[2], p[3], p[4], p[5]
    c = R - r
    d = q2 - q1
    cd = math.cos(d)
    sd = math.sin(d)
    M = m * (r * r - 2.0 * r * L * cd + L * L) + J
    q2dd = (-(R / c) * m * r * L * q2d * q2d * sd + m * g * (r * math.sin(q1) - L * math.sin(q2))) / M
    N = m * (r * r * q2d * q2d / c + L * q2dd * sd + L * q2d * q2d * cd + g * math.cos(q1))
    F = m * ((L * cd - r) * q2dd - L * q2d * q2d * sd + g * math.sin(q1))
    return q2dd, N, F


@njit(cache=True)
def rhs(t, y, p, dy):
    q1, q2, q1d, q2d = y[0], y[1], y[2], y[3]
    c = p[_R_B] - p[_R_J]
    dy[0] = q1d
    dy[1] = q2d
    if p[_MODE] == ROLLING:
        q2dd, N, F = rolling_accel(q1, q2, q2d, p)
        dy[2] = -p[_R_J] / c * q2dd
        dy[3] = q2dd
    else:
        q1dd, q2dd, N = sliding_accel(q1, q2, q1d, q2d, p[_FDIR], p)
        F = p[_FDIR] * p[_MUK] * N
        dy[2] = q1dd
        dy[3] = q2dd
    dy[4] = F * (c * q1d + p[_R_J] * q2d)  # friction power


@njit(cache=True)
def events(t, y, p, g):
    """g[0]: mode exit; g[1]: normal force (contact lost at 0); g[2]: slip reversed in transition;
    g[3]: the sliding equations' distance from their Painlevé singularity, relative, less the margin."""
    q1, q2, q1d, q2d = y[0], y[1], y[2], y[3]
    slip = (p[_R_B] - p[_R_J]) * q1d + p[_R_J] * q2d
    if p[_MODE] == ROLLING:
        q2dd, N, F = rolling_accel(q1, q2, q2d, p)
        g[0] = p[_MUS] * N - abs(F)  # stick_limit_reached (falling)
        g[2] = 1.0
        g[3] = 1.0
    else:
        q1dd, q2dd, N = sliding_accel(q1, q2, q1d, q2d, p[_FDIR], p)
        s = -p[_FDIR]  # slip direction that this friction opposes
        if p[_MODE] == SLIDING:
            g[0] = s * slip - p[_EPS1]  # slip_below_eps_roll (falling)
            g[2] = 1.0
        else:
            g[0] = s * slip - p[_EPS2]  # slip_reached_eps_slip (rising)
            g[2] = s * slip + p[_EPS1]  # slip went the other way (falling)
        g[3] = painleve_ratio(q1, q2, p[_FDIR], p) - PAINLEVE_MARGIN  # falling
    g[1] = N


@njit(cache=True)
def painleve_ratio(q1, q2, friction_dir, p):
    """`sliding_denominator` over its frictionless value: 1 without friction, 0 at the singularity."""
    d = q2 - q1
    sd, cd = math.sin(d), math.cos(d)
    return sliding_denominator(sd, cd, friction_dir * p[_MUK], p) / (p[_J] + p[_M] * p[_L] * p[_L] * sd * sd)


_DIRECTIONS = {
    SLIDING: np.array([-1.0, -1.0, 0.0, -1.0]),
    ROLLING: np.array([-1.0, -1.0, 0.0, 0.0]),
    TRANSITION: np.array([1.0, -1.0, -1.0, -1.0]),
}


@njit(cache=True)
def _outputs(y, modes, fdirs, p, N_out, slip_out, torque_out):
    """Normal force, slip speed and friction torque r F about O' of every sample, in its own mode."""
    c = p[_R_B] - p[_R_J]
    for i in range(y.shape[0]):
        q1, q2, q1d, q2d = y[i, 0], y[i, 1], y[i, 2], y[i, 3]
        if modes[i] == ROLLING:
            _, N, F = rolling_accel(q1, q2, q2d, p)
        else:
            N = sliding_accel(q1, q2, q1d, q2d, fdirs[i], p)[2]
            F = fdirs[i] * p[_MUK] * N
        N_out[i] = N
        torque_out[i] = p[_R_J] * F
        slip_out[i] = c * q1d + p[_R_J] * q2d


def _painleve_text(case: Case, y: np.ndarray, fdir: float, p: np.ndarray) -> str:
    ratio = painleve_ratio(y[0], y[1], fdir, p)
    return (f"the sliding equations are singular (Painleve's paradox: friction leaves {ratio:.2g} of the inertia "
            f"J + m L^2 sin^2(q2 - q1) at q2 - q1 = {math.degrees(y[1] - y[0]):.3g} deg; mu_kinetic = {case.mu_kinetic:g} "
            "is too large for this pendulum's m, L, J and r)")


def mechanical_energy(case: Case, q1, q2, q1d, q2d):
    """T + V of the 2-DOF pendulum (V = 0 with O' and B* at the level of O), J."""
    m, c, L = case.mass, case.clearance, case.arm_length
    T = 0.5 * m * ((c * q1d) ** 2 + (L * q2d) ** 2 + 2 * c * L * q1d * q2d * np.cos(q2 - q1))
    T = T + 0.5 * case.centroidal_inertia * q2d**2
    V = -m * case.gravity * (c * np.cos(q1) + L * np.cos(q2))
    return T + V


def _project_to_rolling(case: Case, y: np.ndarray) -> float:
    """Remove the slip by a tangential impulse at C; returns the kinetic energy removed.

    With v = (q1', q2'), G = (R-r, r) and mass matrix M, the impulse gives
    v+ = v - M^-1 G^T (G v) / (G M^-1 G^T), and removes (G v)^2 / (2 G M^-1 G^T).
    Closed forms below avoid the 1/(R-r)^2 conditioning of M^-1.
    """
    m, J, r, L, c = case.mass, case.centroidal_inertia, case.journal_radius, case.arm_length, case.clearance
    d = y[1] - y[0]
    cd, sd = math.cos(d), math.sin(d)
    base = m * L * L * sd * sd + J
    minv_g = np.array([(m * L * L + J - m * L * r * cd) / (m * c * base), (r - L * cd) / base])
    gmg = (m * (L * L - 2 * L * r * cd + r * r) + J) / (m * base)
    slip = c * y[2] + r * y[3]
    y[2:4] -= minv_g * slip / gmg
    return 0.5 * slip * slip / gmg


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
    p = np.concatenate([params(case), [eps1, eps2, 0.0, 0.0]])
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
        projection_loss += _project_to_rolling(case, y) if slip0 else 0.0
        mode, fdir = enter_contact(0.0, y)
    g_entry = np.empty(4)

    def entry_problem(t: float, y: np.ndarray, mode: int, fdir: float) -> tuple[int, str] | None:
        """(status, why) if the mode entered at (t, y) cannot run, else None.  An event function
        that starts beyond its zero never fires, so N > 0 and the distance from Painleve's
        singularity are checked as each mode starts (the release, and after every switch)."""
        p[_MODE], p[_FDIR] = mode, fdir
        events(t, y, p, g_entry)
        if g_entry[3] <= 0:
            return 2, _painleve_text(case, y, fdir, p)
        if g_entry[1] <= 0:
            return 1, f"N = {g_entry[1]:.4g} N <= 0 on entering {_PHASE_NAMES[mode]}"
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
        p[_MODE], p[_FDIR] = mode, fdir
        if new_segment:
            if si == sol_t.size:
                sol_t, sol_y = np.concatenate([sol_t, sol_t]), np.concatenate([sol_y, sol_y])
            sol_t[si], sol_y[si] = t, y
            si += 1
            seg_bounds.append((si - 1, si - 1, mode, fdir))
        g0 = gi
        code, t_new, y_new, which, gi, si, h, ns, nr = integrator.integrate(
            kernels.COULOMB, _DIRECTIONS[mode], t, y, t_end, p, rtol, atol, h,
            grid if grid is not None else empty, gi, out_y, sol_t, sol_y, si, 10_000_000, event_resolution)
        n_steps += ns
        n_rhs += nr
        if progress is not None:
            progress(t_new, t_end)
        out_mode[g0:gi], out_fdir[g0:gi] = mode, fdir
        seg_bounds[-1] = (seg_bounds[-1][0], si, mode, fdir)
        t, y = t_new, y_new.copy()
        new_segment = False
        if code == integrator.BUFFER_FULL:  # the step was accepted but not stored: store it, go on
            sol_t, sol_y = np.concatenate([sol_t, sol_t]), np.concatenate([sol_y, sol_y])
            sol_t[si], sol_y[si] = t, y
            si += 1
            continue
        if code == integrator.REACHED_END:
            break
        if code != integrator.EVENT:
            raise SimulationError(f"coulomb: integration failed at t = {t:.9g} s in {_PHASE_NAMES[mode]}: {integrator.failure_text(code)}")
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
            removed = _project_to_rolling(case, y) if eps1 > 0 else 0.0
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
    _outputs(y_s, modes, fdirs, p, N, slip, torque)
    phase = np.array(_PHASE_NAMES)[modes]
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
