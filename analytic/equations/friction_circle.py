"""The friction circle (Eqs. 13-14): friction torque mu_k r |R| about the journal centre,
R being the resultant of the gravity and inertia forces on the pendulum (Eq. 13):

    (m L^2 + J) q'' + m g L sin q
        + mu_k r m [(L q'' + g sin q)^2 + (L q'^2 + g cos q)^2]^(1/2) sgn q' = 0    (14)

Eq. 14 is implicit in q''.  f(a) = (m L^2 + J) a + m g L sin q + k |R|(a), k = mu_k r sgn q',
is strictly increasing when mu_k r m L < m L^2 + J (then it has exactly one root, found by
Newton's method to round-off); otherwise some states have no solution (a Painleve-type
paradox), and such a case is refused.  Stuck state: at q' = 0 the pendulum stays at rest if the
friction can hold it, m g L |sin q| <= mu_k r m g (|R| = m g at rest), and then for
ever, since nothing else acts.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..case import Case
from ..errors import CaseError
from .pendulum import pin_load, reversals_only


def params(case: Case) -> np.ndarray:
    """[m L^2 + J, m, L, g, mu_k, r, sign of q']."""
    return np.array([case.pivot_inertia, case.mass, case.arm_length, case.gravity, case.mu_kinetic,
                     case.journal_radius, 0.0])


@njit(cache=True, inline="always")
def accel(q, qd, p):
    """q'' solving Eq. 14 with sgn q' = p[6] (Newton on the monotone residual)."""
    I, m, L, g, mu, r, s = p[0], p[1], p[2], p[3], p[4], p[5], p[6]
    k = mu * r * m * s
    gs = g * np.sin(q)
    y = L * qd * qd + g * np.cos(q)
    a = -(m * L * gs + k * np.sqrt(gs * gs + y * y)) / I
    for _ in range(20):  # quadratic convergence from this start: 2-4 iterations
        x = L * a + gs
        rr = np.sqrt(x * x + y * y)
        f = I * a + m * L * gs + k * rr
        step = f / (I + (k * L * x / rr if rr > 0 else 0.0))
        a -= step
        if abs(step) <= 1e-14 * max(abs(a), 1e-3):
            break
    return a


@njit(cache=True, inline="always")
def rhs(t, y, p, dy):
    a = accel(y[0], y[1], p)
    dy[0] = y[1]
    dy[1] = a
    dy[2] = -pin_load(y[0], y[1], a, p[1], p[2], p[3]) * p[4] * p[5] * abs(y[1])


events = reversals_only


@njit(cache=True)
def outputs(y, p):
    """(bearing load |R| of Eq. 13, friction torque on the pendulum) per sample."""
    load = np.empty(y.shape[0])
    torque = np.empty(y.shape[0])
    pp = p.copy()
    for i in range(y.shape[0]):
        pp[6] = np.sign(y[i, 1])
        load[i] = pin_load(y[i, 0], y[i, 1], accel(y[i, 0], y[i, 1], pp), p[1], p[2], p[3])
        torque[i] = -p[4] * p[5] * load[i] * pp[6]
    return load, torque


def stays_stuck(y, p) -> bool:
    """At rest, the friction circle holds the pendulum: m g L |sin q| <= mu_k r m g."""
    return p[2] * abs(np.sin(y[0])) <= p[4] * p[5]



def check_case(case: Case) -> None:
    """Eq. 14 has a unique q'' only while mu_k r m L < m L^2 + J; a `CaseError` otherwise."""
    if case.mu_kinetic * case.journal_radius * case.mass * case.arm_length >= case.pivot_inertia:
        raise CaseError("mu_kinetic", "the friction circle (Eq. 14) has no unique q'' when mu_k r m L >= m L^2 + J; "
                        "lower mu_kinetic or journal_radius")
