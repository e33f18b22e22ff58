"""The runner shared by the one-angle models (Eqs. 11-17): the journal centre is fixed
and the pendulum angle q is the only coordinate.

State ``y = [q, q', *internal, W]``: the friction work W (W' = -tau_f q') is integrated
with the motion so that the energy balance closes to integration accuracy.  Every
model stops a segment where q' changes sign (``rate_zero``), because its friction
law switches there (sign of q'); it then either continues in the other direction or,
if the model says so (``stays_stuck``), stays stuck for the rest of the run.
"""

from __future__ import annotations

import time
from typing import Callable

import numpy as np
from numba import njit

from .case import Case
from .errors import SimulationError
from . import integrator, kernels
from .model_run import model_meta, sampling_grid, solver_tolerances
from .trajectory import Trajectory

DIRECTIONS = np.array([0.0, -1.0])  # g[0] = q' (either way), g[1] = bearing load (falling to 0)


@njit(cache=True)
def pin_load(q, qd, qdd, m, L, g):
    """|R| of Eq. 13: the resultant of gravity and inertia forces on the journal, N."""
    x = L * qdd + g * np.sin(q)
    y = L * qd * qd + g * np.cos(q)
    return m * np.sqrt(x * x + y * y)


#: A guard against Zeno-like chattering: the paper's 15 s runs have 19 reversals, a 60 s run 80.
MAX_REVERSALS = 10_000


def run(
    model: str,
    case: Case,
    kind: int,
    p: np.ndarray,
    internal0: list[float],
    outputs: Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]],
    stays_stuck: Callable[[np.ndarray], bool],
    *,
    t_end: float,
    sample_dt: float | None,
    rtol: float,
    atol: float | None,
    solver_name: str = "DOP853 (numba)",
    options: dict | None = None,
    event_resolution: float = 1e-4,
    progress: Callable[[float, float], None] | None = None,
) -> Trajectory:
    """Integrate one model; `outputs(y, p) -> (normal_force, friction_torque)` per sample,
    the torque being that of friction on the pendulum (opposing q').

    ``p[-1]`` is reserved for the sign of q' in the current segment; ``progress(t, t_end)`` is
    called at the end of every segment (a reversal of q').
    """
    wall0 = time.perf_counter()
    grid = sampling_grid(t_end, sample_dt)
    atol = solver_tolerances(rtol, atol, event_resolution)
    y = np.array([case.q2_initial, case.q2dot_initial, *internal0, 0.0])
    n = y.size
    empty = np.empty(0)
    out_y = np.full((grid.size if grid is not None else 0, n), np.nan)
    stuck = np.zeros(out_y.shape[0], dtype=bool)
    sol_t = np.empty(20_000)
    sol_y = np.empty((20_000, n))
    sol_stuck: list[tuple[int, int]] = []
    breaks: list[tuple[float, np.ndarray, bool]] = []
    events_log: list[dict] = []
    t, gi, si, h = 0.0, 0, 0, 0.0
    n_steps = n_rhs = 0
    status, message = 0, "reached t_end"
    g0 = np.empty(DIRECTIONS.size)
    kernels.events(kind, 0.0, y, p, g0)
    if g0[1] <= 0:
        raise SimulationError(f"{model}: no bearing load at the initial state (N = {g0[1]:.4g} N); the journal is not in contact")
    sign = np.sign(y[1]) if y[1] != 0 else 0.0
    while True:
        if sign == 0.0:  # at rest: moves the way the model's acceleration points, or stays
            sign = 0.0 if stays_stuck(y, p) else _start_direction(kind, y, p)
            if sign == 0.0:
                events_log.append({"t": t, "kind": "stuck"})
                if si < sol_t.size:
                    sol_t[si], sol_y[si] = t, y
                    si += 1
                sol_stuck.append((si - 1, si))
                if grid is not None:
                    rest = grid >= t
                    out_y[rest] = y
                    stuck[rest] = True
                if si < sol_t.size and t < t_end:
                    sol_t[si], sol_y[si] = t_end, y
                    si += 1
                    sol_stuck[-1] = (sol_stuck[-1][0], si)
                break
        p[-1] = sign
        if si == sol_t.size:
            sol_t, sol_y = np.concatenate([sol_t, sol_t]), np.concatenate([sol_y, sol_y])
        sol_t[si], sol_y[si] = t, y
        si += 1
        code, t, y_new, which, gi, si, h, ns, nr = integrator.integrate(
            kind, DIRECTIONS, t, y, t_end, p, rtol, atol, h,
            grid if grid is not None else empty, gi, out_y, sol_t, sol_y, si, 10_000_000, event_resolution)
        y = y_new.copy()
        n_steps += ns
        n_rhs += nr
        if progress is not None:
            progress(t, t_end)
        if code == integrator.BUFFER_FULL:  # the step was accepted but not stored: it is the restart point
            sol_t, sol_y = np.concatenate([sol_t, sol_t]), np.concatenate([sol_y, sol_y])
            continue
        if code == integrator.REACHED_END:
            break
        if code != integrator.EVENT:
            raise SimulationError(f"{model}: integration failed at t = {t:.9g} s: {integrator.failure_text(code)}")
        if which == 1:
            events_log.append({"t": t, "kind": "contact_lost"})
            status, message = 1, f"bearing load reached zero at t = {t:.9g} s"
            break
        events_log.append({"t": t, "kind": "rate_zero"})
        if len(events_log) > MAX_REVERSALS:
            raise SimulationError(
                f"{model}: more than {MAX_REVERSALS} reversals of q' by t = {t:.6g} s (Zeno-like: the swing dies out "
                "through ever faster reversals, as sub-linear damping does near rest)")
        breaks.append((t, y.copy(), False))
        y[1] = 0.0
        sign = 0.0
        h = 0.0
    if grid is None:
        t_s, y_s = sol_t[:si].copy(), sol_y[:si].copy()
        st = np.zeros(si, dtype=bool)
        for a, b in sol_stuck:
            st[a:b] = True
    else:
        keep = ~np.isnan(out_y[:, 0])
        t_s, y_s, st = grid[keep], out_y[keep], stuck[keep]
        if breaks:
            t_all = np.concatenate([t_s, [b[0] for b in breaks]])
            order = np.argsort(t_all, kind="stable")
            t_s = t_all[order]
            y_s = np.concatenate([y_s, np.array([b[1] for b in breaks])])[order]
            st = np.concatenate([st, [b[2] for b in breaks]])[order]
    normal, torque = outputs(y_s, p)
    nan = np.full(t_s.size, np.nan)
    phase = np.array(["sliding", "rolling"])[st.astype(np.intp)]
    meta = model_meta(
        model, case, wall0,
        solver={"method": solver_name, "rtol": rtol, "atol": atol, "n_steps": n_steps, "n_rhs": n_rhs},
        options={"t_end": t_end, "sample_dt": sample_dt, **(options or {})},
        events=events_log, status=status, message=message, extra={"n_samples": int(t_s.size)},
    )
    return Trajectory(t_s, nan, y_s[:, 0], nan, y_s[:, 1], normal, case.journal_radius * y_s[:, 1], phase, meta,
                      friction_torque=torque, friction_work=y_s[:, -1])


def _start_direction(kind: int, y: np.ndarray, p: np.ndarray) -> float:
    """Direction of motion from rest: the sign of q'' with friction resisting it, or 0 at an
    equilibrium (q'' = 0 either way), where the pendulum stays for good."""
    dy = np.empty(y.size)
    accel = []
    for trial in (1.0, -1.0):
        p[-1] = trial
        kernels.rhs(kind, 0.0, y, p, dy)
        if np.sign(dy[1]) == trial:
            return trial
        accel.append(dy[1])
    if accel == [0.0, 0.0]:
        return 0.0
    raise SimulationError(f"one-angle model: no consistent direction of motion from rest at q = {y[0]:.6g} rad")
