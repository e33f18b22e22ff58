"""One compiled entry point to every model's equations, selected by an integer kind.

`analytic.solver.dop853` calls ``rhs(kind, t, y, p, dy)`` and ``events(kind, t, y, p, g)``.
The kinds are this module's: the equation modules know nothing of each other or of the
solver.  (Passing the model functions themselves to the integrator would defeat numba's
on-disk cache, whose index keys a function argument by its address: every process would
recompile.)
"""

from __future__ import annotations

from numba import njit

from ..equations import coulomb, dahl, friction_circle, viscous

COULOMB, DAHL, FRICTION_CIRCLE, VISCOUS_LINEAR, VISCOUS_POWER = range(5)


@njit(cache=True)
def rhs(kind, t, y, p, dy):
    """dy = f(t, y) of model `kind`."""
    if kind == COULOMB:
        coulomb.rhs(t, y, p, dy)
    elif kind == DAHL:
        dahl.rhs(t, y, p, dy)
    elif kind == FRICTION_CIRCLE:
        friction_circle.rhs(t, y, p, dy)
    elif kind == VISCOUS_LINEAR:
        viscous.rhs_linear(t, y, p, dy)
    else:
        viscous.rhs_power(t, y, p, dy)


@njit(cache=True)
def events(kind, t, y, p, g):
    """Event functions g(t, y) of model `kind`."""
    if kind == COULOMB:
        coulomb.events(t, y, p, g)
    elif kind == DAHL:
        dahl.events(t, y, p, g)
    elif kind == FRICTION_CIRCLE:
        friction_circle.events(t, y, p, g)
    else:
        viscous.events(t, y, p, g)
