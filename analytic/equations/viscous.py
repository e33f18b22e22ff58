"""Viscous bearing friction: the power law of Eqs. 15-16 and its k = 1 limit, Eq. 17.

    (m L^2 + J) q'' + (R/(R-r))^(2k-1) (eta w d |q'| / N)^k N r sgn q' + m g L sin q = 0   (15)
    N = m (L q'^2 + g cos q)                                                             (16)
    (m L^2 + J) q'' + c q' + m g L sin q = 0                                              (17)

Eq. 15 leaves quantities undefined; the choices (EQUATIONS.md) are: eta is the
lubricant's dynamic viscosity (the paper's "kinematic viscosity" nu would leave the
group eta w d q'/N with units), w the bearing width, d = 2 r the journal diameter,
and |q'|^k (a power of a negative rate is not real).  At k = 1 Eq. 15 is Eq. 17 with
c = eta w d r R/(R-r); the paper case's lubricant is chosen so that this c is the
paper's c = 0.5 lbf in s.  A bearing load N <= 0 (Eq. 16) ends the run.

A balanced rotor (L = 0) has no arm: Eq. 16's N = R . b1 would be the load along a body-fixed
direction that turns with the rotor (m g cos q, negative half of every turn), so there N is the
whole load |R| = m g (Eq. 13 with L = 0), the same for any q.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..case import Case


def params(case: Case, exponent: float | None = None) -> np.ndarray:
    """[m L^2 + J, m g L, m, L, g, A, k, c, sign of q'], torque = A |q'|^k N^(1-k) sgn q'."""
    k = case.viscous_exponent if exponent is None else exponent
    r, R = case.journal_radius, case.bearing_radius
    A = (R / (R - r)) ** (2 * k - 1) * r * (case.lubricant_viscosity * case.bearing_width * 2 * r) ** k
    return np.array([case.pivot_inertia, case.weight * case.arm_length, case.mass, case.arm_length, case.gravity,
                     A, k, case.viscous_coefficient, 0.0])


def equivalent_linear_coefficient(case: Case) -> float:
    """c of Eq. 17 that Eq. 15 reduces to at k = 1: eta w d r R/(R-r), N m s/rad."""
    r, R = case.journal_radius, case.bearing_radius
    return case.lubricant_viscosity * case.bearing_width * 2 * r * r * R / (R - r)


@njit(cache=True, inline="always")
def bearing_load(q, qd, p):
    """N of Eq. 16, m (L q'^2 + g cos q); m g (= |R|) for a balanced rotor (L = 0), N."""
    if p[3] == 0.0:
        return p[2] * p[4]
    return p[2] * (p[3] * qd * qd + p[4] * np.cos(q))


@njit(cache=True, inline="always")
def load_stays_positive(q, q_rad, qd, qd_rad, p):
    """Whether `bearing_load` (g[1]) stays positive, as computed, at every state within q_rad of q and
    qd_rad of qd: a lower bound of L q'^2 + g cos q (L >= 0, g > 0; |cos'| <= 1), with room for the
    round-off of the direct evaluation."""
    if p[3] == 0.0:
        return p[2] * p[4] > 0.0
    low = max(abs(qd) - qd_rad, 0.0)
    high = abs(qd) + qd_rad
    return p[3] * low * low + p[4] * (np.cos(q) - q_rad) > 1e-13 * (p[3] * high * high + p[4])


@njit(cache=True, inline="always")
def power_law_torque(q, qd, p):
    """Friction torque of Eq. 15 (with N of Eq. 16), N m."""
    N = bearing_load(q, qd, p)
    if qd == 0.0 or N <= 0.0:  # N <= 0 only inside a trial step past the contact-loss event
        return 0.0
    return p[5] * abs(qd) ** p[6] * N ** (1.0 - p[6]) * np.sign(qd)


@njit(cache=True, inline="always")
def rhs_power(t, y, p, dy):
    tau = power_law_torque(y[0], y[1], p)
    dy[0] = y[1]
    dy[1] = (-p[1] * np.sin(y[0]) - tau) / p[0]
    dy[2] = -tau * y[1]


@njit(cache=True, inline="always")
def rhs_linear(t, y, p, dy):
    tau = p[7] * y[1]
    dy[0] = y[1]
    dy[1] = (-p[1] * np.sin(y[0]) - tau) / p[0]
    dy[2] = -tau * y[1]


@njit(cache=True, inline="always")
def events(t, y, p, g):
    g[0] = y[1]
    g[1] = bearing_load(y[0], y[1], p)


@njit(cache=True)
def _outputs(y, p, power):
    """(bearing load of Eq. 16, friction torque on the pendulum: Eq. 15's if `power`, else Eq. 17's) per sample."""
    load = np.empty(y.shape[0])
    torque = np.empty(y.shape[0])
    for i in range(y.shape[0]):
        q, qd = y[i, 0], y[i, 1]
        load[i] = p[2] * p[4] if p[3] == 0.0 else p[2] * (p[3] * (qd * qd) + p[4] * np.cos(q))
        torque[i] = -power_law_torque(q, qd, p) if power else -p[7] * qd
    return load, torque


def outputs_linear(y, p):
    """(bearing load of Eq. 16, friction torque of Eq. 17 on the pendulum) per sample."""
    return _outputs(y, p, False)


def outputs_power(y, p):
    """(bearing load of Eq. 16, friction torque of Eq. 15 on the pendulum) per sample."""
    return _outputs(y, p, True)
