"""The balanced rotor (L = 0) spinning down: the closed form and what a run's stop, deceleration and
mean contact angle are (the regime of the paper's title: a rotor in a bearing with clearance)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from analytic.case import Case
from analytic.trajectory import Trajectory

from .oscillation import rolling_period


def spin_down_closed_form(case: Case) -> dict[str, float]:
    """The balanced rotor's spin-down (L = 0), released sliding (slip > 0) with q1' = 0.

    With L = 0, Eqs. 2-4 sliding with F = -mu_k N are, exactly,
    J q2'' = -mu_k r N,  N = m ((R-r) q1'^2 + g cos q1),  (R-r) q1'' = -g sin q1 - mu_k ((R-r) q1'^2 + g cos q1):
    q1 does not see q2.  Steady sliding is q1 = -phi, phi = atan(mu_k), N = m g cos phi, and the closed form
    alpha = m g r sin(phi) / J, t_stop = w0 / alpha, with no clearance terms.  Released at q1(0) != -phi, q1
    oscillates about -phi on a closed orbit (u = q1'^2 solves du/dq1 + 2 mu_k u = -2 g (sin q1 + mu_k cos q1)/(R-r),
    the same equation in both directions, so the orbit neither grows nor decays), and the mean load is larger:
    the orbit's time means give alpha_c = mu_k r <N> / J and t_c = w0 / alpha_c, independent of R - r.
    The stop, the first zero of q2', comes within the end game: the slip (R-r) q1' + r q2' first touches eps1
    when r q2' = (R-r) max|q1'| + eps1, dt_stop = ((R-r) max|q1'| + eps1) / (r alpha_c) before t_c, and stick-slip
    follows until the journal rolls for good (afterwards it rocks in rolling about q1 = 0 for ever).
    """
    from scipy.integrate import solve_ivp

    m, g, r, c, J, mu = case.mass, case.gravity, case.journal_radius, case.clearance, case.centroidal_inertia, case.mu_kinetic
    w0 = case.q2dot_initial
    phi = math.atan(mu)
    alpha = m * g * r * math.sin(phi) / J if mu > 0 else 0.0
    out = {"friction_angle_rad": phi, "deceleration": alpha, "stop_time_s": abs(w0) / alpha if alpha else math.inf}
    s = 1.0 if w0 >= 0 else -1.0  # the journal climbs against the spin: q1 -> -s phi

    def f(t, y):
        return [y[1], (-g * math.sin(y[0]) - s * mu * (c * y[1] * y[1] + g * math.cos(y[0]))) / c]

    def turn(t, y):
        return y[1]

    turn.direction = 0
    T1 = 2 * math.pi * math.sqrt(c / g)
    sol = solve_ivp(f, (0.0, 3 * T1), [case.q1_initial, case.q1dot_initial], method="DOP853", rtol=1e-12, atol=1e-15,
                    events=turn, dense_output=True)
    turns = [tt for tt in sol.t_events[0] if tt > 1e-9 * T1]
    # released from a turning point the orbit's period is the second turn; otherwise one small-oscillation period
    period = turns[1] if case.q1dot_initial == 0 and len(turns) >= 2 else T1
    tt = np.linspace(0.0, period, 20001)
    y = sol.sol(tt)
    N_mean = float(np.trapezoid(m * (c * y[1] ** 2 + g * np.cos(y[0])), tt) / period)
    q1_mean = float(np.trapezoid(y[0], tt) / period)
    alpha_c = mu * r * N_mean / J
    t_c = abs(w0) / alpha_c if alpha_c else math.inf
    dq1 = float(np.max(np.abs(y[1])))
    end_game = (c * dq1 + case.eps_roll) / (r * alpha_c) if alpha_c else math.inf
    out.update({"orbit_period_s": period, "orbit_q1_min_rad": float(y[0].min()), "orbit_q1_max_rad": float(y[0].max()),
                "mean_contact_angle_rad": q1_mean, "mean_normal_force": N_mean, "deceleration_chatter": alpha_c,
                "stop_time_chatter_s": t_c, "max_q1dot": dq1, "end_game_s": end_game,
                "rock_period_s": rolling_period(case)})
    return out


def first_stop(t: np.ndarray, q2dot: np.ndarray) -> float | None:
    """The first zero of q2' from the initial spin's sign (linear interpolation), s; None if it never stops."""
    v = np.asarray(q2dot, dtype=float) * (1.0 if q2dot[0] >= 0 else -1.0)
    i = np.flatnonzero((v[:-1] > 0) & (v[1:] <= 0))
    if not i.size:
        return None
    k = int(i[0])
    return float(t[k] + v[k] / (v[k] - v[k + 1]) * (t[k + 1] - t[k]))


def spin_down(case: Case, tr: Trajectory, closed_form: dict[str, float] | None = None) -> dict[str, Any]:
    """A spin-down run's numbers: the stop, the deceleration and the mean contact angle while sliding.

    The deceleration is the slope of a line fitted to q2' from 5 orbit periods after the release to
    the end game's start (t_stop - 2 dt_stop); the mean contact angle is q1's mean over a whole number of
    orbit periods of that interval (None for a one-angle model).
    """
    sd = closed_form or spin_down_closed_form(case)
    t = tr.t
    stop = first_stop(t, tr.q2dot)
    t_hi = (stop if stop is not None else float(t[-1])) - 2 * sd["end_game_s"]
    t_lo = float(t[0]) + 5 * sd["orbit_period_s"]
    out: dict[str, Any] = {"stop_time_s": stop, "closed_form_stop_time_s": sd["stop_time_s"],
                           "chatter_stop_time_s": sd["stop_time_chatter_s"], "end_game_s": sd["end_game_s"],
                           "deceleration": None, "mean_contact_angle_rad": None}
    if t_hi > t_lo:
        n = int((t_hi - t_lo) / sd["orbit_period_s"])
        w = (t >= t_lo) & (t <= t_lo + max(n, 1) * sd["orbit_period_s"])
        out["deceleration"] = -float(np.polyfit(t[w], tr.q2dot[w], 1)[0]) * (1.0 if case.q2dot_initial >= 0 else -1.0)
        if np.all(np.isfinite(tr.q1[w])):
            out["mean_contact_angle_rad"] = float(np.mean(tr.q1[w]))
    return out
