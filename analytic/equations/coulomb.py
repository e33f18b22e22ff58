"""Coulomb friction: the equations of the two-degree-of-freedom hybrid model (paper Eqs. 1-10).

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

Compiled (numba) right-hand sides and event functions of each mode, selected by the mode
and friction direction held in the parameter vector (`run_params`); the hybrid runner,
`analytic.runners.coulomb`, switches between them.  The event functions (`events`):

* g[0], the mode's exit: |slip| falling to eps1 (sliding -> rolling), mu_s N - |F| falling
  to zero (rolling -> transition), |slip| rising to eps2 (transition -> sliding);
* g[1] = N: contact lost when it falls to zero;
* g[2]: in the transition, the slip turning the other way (back to rolling);
* g[3]: Painlevé's paradox (sliding and transition): where friction drives the coefficient
  of q2'' (`sliding_denominator`) to within `PAINLEVE_MARGIN` of zero, Coulomb's law has no
  consistent rigid-body solution.  Not reached by the paper's case (the coefficient stays
  above 0.79 of its frictionless value for any q2 - q1).

The state is (q1, q2, q1', q2', W), W the friction work (W' = F slip), so that the energy
balance E(t) - E(0) = W(t) - projection losses can be checked to integration accuracy.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..case import Case

SLIDING, ROLLING, TRANSITION = 0, 1, 2
PHASE_NAMES = ("sliding", "rolling", "transition")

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


#: Where the runner keeps the current mode and friction direction in the parameter vector.
MODE_SLOT, FDIR_SLOT = _MODE, _FDIR


def run_params(case: Case, eps_roll: float, eps_slip: float) -> np.ndarray:
    """`params` followed by [eps1, eps2, mode, friction direction]: the vector the compiled
    functions read (mode and direction are set by the runner before each mode starts)."""
    return np.concatenate([params(case), [eps_roll, eps_slip, 0.0, 0.0]])


@njit(cache=True, inline="always")
def sliding_denominator(sd, cd, k, p):
    """m L^2 sin^2 d + k m L sin d (L cos d - r) + J (d = q2 - q1, k = friction_dir mu_k): the
    coefficient of q2'' in Eqs. 2-4 once N is eliminated, J + m L^2 sin^2 d without friction.

    Where friction drives it to zero the sliding equations have no consistent solution (N
    unbounded or of the wrong sign: Painlevé's paradox), which a large mu_k, a light J and a
    wide clearance allow (mu_k above 0.3 for a 14 in arm with J = 0.125 lbf in s^2).
    """
    m, J, r, L = p[0], p[1], p[2], p[4]
    return m * L * L * sd * sd + k * m * L * sd * (L * cd - r) + J


@njit(cache=True, inline="always")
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


@njit(cache=True, inline="always")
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


@njit(cache=True, inline="always")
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


@njit(cache=True, inline="always")
def slip_exits(slip, p, g):
    """g[0] and g[2] of the sliding and transition modes from the slip (R - r) q1' + r q2' (Eq. 5):
    sliding ends when the slip falls below eps_roll (g[0] falling); a transition ends when it reaches
    eps_slip (g[0] rising) or goes the other way (g[2] falling).  s is the slip direction this
    friction opposes."""
    s = -p[_FDIR]
    if p[_MODE] == SLIDING:
        g[0] = s * slip - p[_EPS1]
        g[2] = 1.0
    else:
        g[0] = s * slip - p[_EPS2]
        g[2] = s * slip + p[_EPS1]


@njit(cache=True, inline="always")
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
        slip_exits(slip, p, g)
        g[3] = painleve_ratio(q1, q2, p[_FDIR], p) - PAINLEVE_MARGIN  # falling
    g[1] = N


@njit(cache=True, inline="always")
def painleve_ratio(q1, q2, friction_dir, p):
    """`sliding_denominator` over its frictionless value: 1 without friction, 0 at the singularity."""
    d = q2 - q1
    sd, cd = math.sin(d), math.cos(d)
    return sliding_denominator(sd, cd, friction_dir * p[_MUK], p) / (p[_J] + p[_M] * p[_L] * p[_L] * sd * sd)


@njit(cache=True, inline="always")
def rhs_events(t, y, p, dy, g):
    """`rhs` and `events` at one state together (their values exactly; the trigonometric functions
    evaluated once), returning (sin d, cos d, sin q1, cos q1, sin q2) for `sliding_contact_certain`."""
    q1, q2, q1d, q2d = y[0], y[1], y[2], y[3]
    d = q2 - q1
    trig = (math.sin(d), math.cos(d), math.sin(q1), math.cos(q1), math.sin(q2))
    c = p[_R_B] - p[_R_J]
    slip = (p[_R_B] - p[_R_J]) * q1d + p[_R_J] * q2d
    dy[0] = q1d
    dy[1] = q2d
    if p[_MODE] == ROLLING:
        q2dd, N, F = rolling_accel(q1, q2, q2d, p)
        dy[2] = -p[_R_J] / c * q2dd
        dy[3] = q2dd
        g[0] = p[_MUS] * N - abs(F)
        g[2] = 1.0
        g[3] = 1.0
    else:
        q1dd, q2dd, N = sliding_accel(q1, q2, q1d, q2d, p[_FDIR], p)
        F = p[_FDIR] * p[_MUK] * N
        dy[2] = q1dd
        dy[3] = q2dd
        slip_exits(slip, p, g)
        g[3] = painleve_ratio(q1, q2, p[_FDIR], p) - PAINLEVE_MARGIN
    g[1] = N
    dy[4] = F * (c * q1d + p[_R_J] * q2d)
    return trig


# Steps without an event ------------------------------------------------------------------------------
#
# While sliding, only g[0] (the slip, linear in q1' and q2') moves towards zero in a normal step;
# N (g[1]) and the Painleve margin (g[3]) need the whole of Eqs. 2-4 at every check.  Where an
# enclosure of an event function over all the states a step can pass through (a box around its
# start, `analytic.solver`) keeps one sign, every value a check would compute there has that sign,
# so the function cannot fire in the step: `slip_events` gives g[0] (and g[2]) exactly as `events`
# does and a placeholder 1 for the other two, and a check sees the same crossings either way; where
# g[0] is enclosed above zero too, no check is needed at all.  The enclosure is midpoint-radius
# interval arithmetic on the same expressions, each operation's radius widened by `_IV_ROUNDING`
# of its value, far more than the round-off of the interval arithmetic and of the direct
# evaluation together.

_IV_ROUNDING = 1e-14


@njit(cache=True, inline="always")
def _iv(c, r):
    return c, (r + _IV_ROUNDING * abs(c)) * (1.0 + _IV_ROUNDING)


@njit(cache=True, inline="always")
def _iv_add(a, ar, b, br):
    return _iv(a + b, ar + br)


@njit(cache=True, inline="always")
def _iv_sub(a, ar, b, br):
    return _iv(a - b, ar + br)


@njit(cache=True, inline="always")
def _iv_mul(a, ar, b, br):
    return _iv(a * b, abs(a) * br + ar * (abs(b) + br))


@njit(cache=True, inline="always")
def _iv_inv(b, br):
    """1 / [b - br, b + br] for an interval that excludes 0 (the caller checks it)."""
    q = b * b - br * br
    return _iv(b / q, br / q)


@njit(cache=True, inline="always")
def sliding_events_certain(y, rad, p, trig):
    """Which event functions of the sliding and transition modes (friction direction p[FDIR]) provably
    keep their sign at every state within rad[j] of y[j], j = 0..3, with room for round-off:
    2 if all of them (sliding only: N > 0, the Painleve margin g[3] > 0 and the slip's g[0] > 0, so
    that nothing can fire), 1 if N and g[3] (`slip_events` may stand in for `events`), else 0.
    `trig` is `rhs_events`' at y."""
    m, J, r, R, L, g = p[_M], p[_J], p[_R_J], p[_R_B], p[_L], p[_G]
    q1, q1r = y[0], rad[0]
    q2, q2r = y[1], rad[1]
    q1d, q1dr = y[2], rad[2]
    q2d, q2dr = y[3], rad[3]
    sin_d, cos_d, sin_q1, cos_q1, sin_q2 = trig
    c, cr = _iv(R - r, 0.0)
    d, dr = _iv_sub(q2, q2r, q1, q1r)
    cd, cdr = _iv(cos_d, dr + _IV_ROUNDING)  # |sin'|, |cos'| <= 1; the trig values within 1 ulp
    sd, sdr = _iv(sin_d, dr + _IV_ROUNDING)
    s1, s1r = _iv(sin_q1, q1r + _IV_ROUNDING)
    c1, c1r = _iv(cos_q1, q1r + _IV_ROUNDING)
    s2, s2r = _iv(sin_q2, q2r + _IV_ROUNDING)
    k = p[_FDIR] * p[_MUK]
    mL, mLr = _iv(m * L, 0.0)
    mg, mgr = _iv(m * g, 0.0)
    q1d2, q1d2r = _iv_mul(q1d, q1dr, q1d, q1dr)
    q2d2, q2d2r = _iv_mul(q2d, q2dr, q2d, q2dr)
    # b1 = m L q2'^2 sd - m g sin q1
    x, xr = _iv_mul(mL, mLr, q2d2, q2d2r)
    x, xr = _iv_mul(x, xr, sd, sdr)
    z, zr = _iv_mul(mg, mgr, s1, s1r)
    b1, b1r = _iv_sub(x, xr, z, zr)
    # b2 = -m L c q1'^2 sd - m g L sin q2
    x, xr = _iv_mul(mL, mLr, c, cr)
    x, xr = _iv_mul(x, xr, q1d2, q1d2r)
    x, xr = _iv_mul(x, xr, sd, sdr)
    z, zr = _iv_mul(mg, mgr, L, 0.0)
    z, zr = _iv_mul(z, zr, s2, s2r)
    b2, b2r = _iv_sub(-x, xr, z, zr)
    # b3 = m (c q1'^2 + L q2'^2 cd + g cos q1)
    x, xr = _iv_mul(c, cr, q1d2, q1d2r)
    z, zr = _iv_mul(L, 0.0, q2d2, q2d2r)
    z, zr = _iv_mul(z, zr, cd, cdr)
    x, xr = _iv_add(x, xr, z, zr)
    z, zr = _iv_mul(g, 0.0, c1, c1r)
    x, xr = _iv_add(x, xr, z, zr)
    b3, b3r = _iv_mul(m, 0.0, x, xr)
    # den = m L^2 sd^2 + k m L sd (L cd - r) + J, and its frictionless value J + m L^2 sd^2
    x, xr = _iv_mul(mL, mLr, L, 0.0)
    z, zr = _iv_mul(sd, sdr, sd, sdr)
    mL2sd2, mL2sd2r = _iv_mul(x, xr, z, zr)
    x, xr = _iv_mul(L, 0.0, cd, cdr)
    x, xr = _iv_sub(x, xr, r, 0.0)
    z, zr = _iv(k * m, 0.0)
    z, zr = _iv_mul(z, zr, L, 0.0)
    z, zr = _iv_mul(z, zr, sd, sdr)
    z, zr = _iv_mul(z, zr, x, xr)
    den, denr = _iv_add(mL2sd2, mL2sd2r, z, zr)
    den, denr = _iv_add(den, denr, J, 0.0)
    base, baser = _iv_add(mL2sd2, mL2sd2r, J, 0.0)
    if not (den - denr > 0.0 and base - baser > 0.0):
        return 0
    # q2'' = (b2 + k r b3 - L cd (b1 + k b3)) / den; N = b3 + m L sd q2''
    x, xr = _iv(k * r, 0.0)
    x, xr = _iv_mul(x, xr, b3, b3r)
    num, numr = _iv_add(b2, b2r, x, xr)
    x, xr = _iv_mul(k, 0.0, b3, b3r)
    x, xr = _iv_add(b1, b1r, x, xr)
    z, zr = _iv_mul(L, 0.0, cd, cdr)
    z, zr = _iv_mul(z, zr, x, xr)
    num, numr = _iv_sub(num, numr, z, zr)
    x, xr = _iv_inv(den, denr)
    q2dd, q2ddr = _iv_mul(num, numr, x, xr)
    x, xr = _iv_mul(mL, mLr, sd, sdr)
    x, xr = _iv_mul(x, xr, q2dd, q2ddr)
    N, Nr = _iv_add(b3, b3r, x, xr)
    x, xr = _iv_inv(base, baser)
    ratio, ratior = _iv_mul(den, denr, x, xr)
    if not (N - Nr > 0.0 and ratio - ratior - PAINLEVE_MARGIN > _IV_ROUNDING):
        return 0
    if p[_MODE] != SLIDING:
        return 1
    # g[0] = -friction_dir slip - eps1, slip = (R - r) q1' + r q2'
    x, xr = _iv_mul(R - r, 0.0, q1d, q1dr)
    z, zr = _iv_mul(r, 0.0, q2d, q2dr)
    x, xr = _iv_add(x, xr, z, zr)
    x, xr = _iv_sub(-p[_FDIR] * x, xr, p[_EPS1], 0.0)
    return 2 if x - xr > 0.0 else 1


@njit(cache=True, inline="always")
def slip_events(t, y, p, g):
    """`events` of the sliding and transition modes where `sliding_events_certain` is 1: g[0] and
    g[2] from q1', q2' (y[2], y[3]) exactly as `events` computes them, 1 for g[1] and g[3]."""
    q1d, q2d = y[2], y[3]
    slip = (p[_R_B] - p[_R_J]) * q1d + p[_R_J] * q2d
    slip_exits(slip, p, g)
    g[1] = 1.0
    g[3] = 1.0


#: The crossing direction of each event function (`events`) per mode: -1 falling, +1 rising, 0 either.
EVENT_DIRECTIONS = {
    SLIDING: np.array([-1.0, -1.0, 0.0, -1.0]),
    ROLLING: np.array([-1.0, -1.0, 0.0, 0.0]),
    TRANSITION: np.array([1.0, -1.0, -1.0, -1.0]),
}


@njit(cache=True)
def outputs(y, modes, fdirs, p, N_out, slip_out, torque_out):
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



def mechanical_energy(case: Case, q1, q2, q1d, q2d):
    """T + V of the 2-DOF pendulum (V = 0 with O' and B* at the level of O), J."""
    m, c, L = case.mass, case.clearance, case.arm_length
    T = 0.5 * m * ((c * q1d) ** 2 + (L * q2d) ** 2 + 2 * c * L * q1d * q2d * np.cos(q2 - q1))
    T = T + 0.5 * case.centroidal_inertia * q2d**2
    V = -m * case.gravity * (c * np.cos(q1) + L * np.cos(q2))
    return T + V



def project_to_rolling(case: Case, y: np.ndarray) -> float:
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

