"""The equations: one module per friction model, compiled (numba) right-hand sides and event
functions, their parameter layout and the outputs derived from a state.

``coulomb`` (Eqs. 1-10, two angles), ``dahl`` (Eqs. 11-12), ``friction_circle`` (Eqs. 13-14)
and ``viscous`` (Eqs. 15-17); ``pendulum`` holds what the one-angle models share.

May import: numpy, numba and the problem's types (`analytic.case`, `analytic.errors`).
A model module imports no other model module (only ``pendulum``), and nothing here knows the
solver or the runners (import-linter holds both).
"""
