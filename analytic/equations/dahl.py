"""Dahl friction (Eqs. 11-12): a retarding torque tau with its own first-order law.

    (m L^2 + J) q'' + m g L sin q = -tau                         (11)
    tau' = gamma q' (1 - (tau / tau_s) sgn q')^2                  (12)

Eq. 12 is read as printed (Dahl's exponent-2 law, without the extra sign factor of
Dahl's general form: for |tau| <= tau_s both agree).  Stiffness: d(tau')/d(tau) =
-2 gamma |q'| (1 - tau sgn q' / tau_s) / tau_s reaches ~1e5 1/s in the paper case only
for a few milliseconds after each reversal, and the bristle mode
sqrt(gamma / (m L^2 + J)) is ~94 rad/s; the benchmark (tests/benchmarks/README.md)
measures DOP853 against scipy's implicit Radau and BDF on it and shows the
explicit method needs fewer right-hand-side calls at rtol 1e-10, so the compiled DOP853
is used, with a segment boundary at every reversal of q' (where Eq. 12 is not smooth).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..case import Case
from .pendulum import pin_load, reversals_only


def params(case: Case) -> np.ndarray:
    """[m L^2 + J, m g L, gamma, tau_s, m, L, g, sign of q']."""
    m, L = case.mass, case.arm_length
    return np.array([case.pivot_inertia, case.weight * L, case.dahl_stiffness, case.dahl_saturation_torque,
                     m, L, case.gravity, 0.0])


@njit(cache=True, inline="always")
def rhs_values(q, qd, tau, p):
    """(q'', tau') of Eqs. 11-12 with sgn q' = p[7] (the segment's direction)."""
    qdd = (-p[1] * np.sin(q) - tau) / p[0]
    u = 1.0 - tau / p[3] * p[7]
    return qdd, p[2] * qd * u * u


@njit(cache=True, inline="always")
def rhs(t, y, p, dy):
    qdd, taud = rhs_values(y[0], y[1], y[2], p)
    dy[0] = y[1]
    dy[1] = qdd
    dy[2] = taud
    dy[3] = -y[2] * y[1]


events = reversals_only


@njit(cache=True)
def outputs(y, p):
    """(bearing load |R| of Eq. 13, friction torque on the pendulum) per sample."""
    load = np.empty(y.shape[0])
    torque = np.empty(y.shape[0])
    for i in range(y.shape[0]):
        q, qd, tau = y[i, 0], y[i, 1], y[i, 2]
        load[i] = pin_load(q, qd, rhs_values(q, qd, tau, p)[0], p[4], p[5], p[6])
        torque[i] = -tau
    return load, torque
