"""What the one-angle models (Eqs. 11-17) share: the journal centre is fixed and the pendulum
angle q is the only coordinate.

Their state is ``y = [q, q', *internal, W]`` (W the friction work, W' = -tau_f q'), and their
event functions (``events`` in each model) have one layout: g[0] = q' (a reversal, either
way), g[1] = the bearing load (contact lost when it falls to zero).
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: The crossing direction of each one-angle event function: g[0] either way, g[1] falling.
EVENT_DIRECTIONS = np.array([0.0, -1.0])


@njit(cache=True, inline="always")
def reversals_only(t, y, p, g):
    """The event functions of a model whose bearing load never vanishes (Dahl, the friction circle):
    g[0] = q', and g[1] = 1 (no loss of contact to look for)."""
    g[0] = y[1]
    g[1] = 1.0


@njit(cache=True, inline="always")
def pin_load(q, qd, qdd, m, L, g):
    """|R| of Eq. 13: the resultant of gravity and inertia forces on the journal, N."""
    x = L * qdd + g * np.sin(q)
    y = L * qd * qd + g * np.cos(q)
    return m * np.sqrt(x * x + y * y)


@njit(cache=True, inline="always")
def rate_keeps_sign(qd, qd_rad):
    """Whether g[0] = q' keeps its sign (and stays nonzero) at every state whose q' lies within
    `qd_rad` of `qd` (a step's dense output, `analytic.solver`): then no reversal can fire."""
    return abs(qd) > qd_rad
