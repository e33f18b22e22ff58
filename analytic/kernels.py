"""One entry point to every model's compiled equations, selected by an integer kind.

`analytic.integrator` calls ``rhs(kind, t, y, p, dy)`` and ``events(kind, t, y, p, g)``.
The model modules are imported as modules and their functions looked up when numba
compiles, so the import order of the model modules does not matter.
"""

from __future__ import annotations

from numba import njit

from . import coulomb, dahl, friction_circle, viscous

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
