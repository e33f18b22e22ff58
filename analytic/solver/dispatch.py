"""One compiled entry point to every model's equations, selected by an integer kind.

`analytic.solver.dop853` calls ``rhs(kind, t, y, p, dy)`` and ``events(kind, t, y, p, g)``.
The kinds are this module's: the equation modules know nothing of each other or of the
solver.  (Passing the model functions themselves to the integrator would defeat numba's
on-disk cache, whose index keys a function argument by its address: every process would
recompile.)
"""

from __future__ import annotations

from numba import njit

from ..equations import coulomb, dahl, friction_circle, pendulum, viscous

COULOMB, DAHL, FRICTION_CIRCLE, VISCOUS_LINEAR, VISCOUS_POWER = range(5)


@njit(cache=True, inline="always")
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


@njit(cache=True, inline="always")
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


@njit(cache=True)
def event_inputs(kind):
    """How many leading state components the event functions of model `kind` read (the rest,
    internal variables and the friction work, need not be interpolated to check them)."""
    if kind == COULOMB:
        return 4  # q1, q2, q1', q2'
    return 2  # q, q'


@njit(cache=True, inline="always")
def rhs_events(kind, t, y, p, dy, g):
    """`rhs` and `events` at one state; returns what `certain_events` needs of it (trigonometric
    values the Coulomb model computes anyway; zeros for the others)."""
    if kind == COULOMB:
        return coulomb.rhs_events(t, y, p, dy, g)
    rhs(kind, t, y, p, dy)
    events(kind, t, y, p, g)
    return (0.0, 0.0, 0.0, 0.0, 0.0)


#: The state components (first, last + 1) that `partial_events` reads.
PARTIAL_INPUTS = (2, 4)


@njit(cache=True, inline="always")
def certain_events(kind, y, rad, p, trig):
    """What a step whose states all lie within rad[j] of y[j] (its dense output) needs checked:
    0 every event function (`events`); 1 only those `partial_events` computes, the others provably
    keeping their sign; 2 none, no event function can fire in the step.  The Coulomb model while
    sliding or in the transition (its N and Painleve margin, and the slip while sliding; 0 while
    rolling); the one-angle models 2 where q' and the bearing load keep their sign, else 0.  `trig`
    is `rhs_events`' value at y."""
    if kind == COULOMB:
        if p[coulomb.MODE_SLOT] != coulomb.ROLLING:
            return coulomb.sliding_events_certain(y, rad, p, trig)
        return 0
    if not pendulum.rate_keeps_sign(y[1], rad[1]):
        return 0
    if kind == VISCOUS_LINEAR or kind == VISCOUS_POWER:  # the others' g[1] is the constant 1
        return 2 if viscous.load_stays_positive(y[0], rad[0], y[1], rad[1], p) else 0
    return 2


@njit(cache=True, inline="always")
def partial_events(kind, t, y, p, g):
    """`events` where `certain_events` is 1: the event functions that can fire computed as
    `events` computes them, a positive placeholder for the others (from y[PARTIAL_INPUTS] only)."""
    coulomb.slip_events(t, y, p, g)
