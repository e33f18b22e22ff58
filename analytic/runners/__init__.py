"""The reference runs: each joins a model's equations to the integrator and returns a
`Trajectory`.

``coulomb`` runs the hybrid two-angle model (its mode switches, the projection onto rolling,
contact loss and Painlevé's paradox); ``one_angle`` runs the one-angle models (Dahl, friction
circle, viscous); ``bookkeeping`` is the grid, option checks and ``meta`` they share.  These
are the functions `analytic.MODELS` names.

May import: everything below it in `analytic` (types, equations, solver).
"""
