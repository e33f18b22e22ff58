"""The compiled integrator: DOP853 with dense output and located events (``dop853``), and
its dispatch to every model's equations by an integer kind (``dispatch``).

May import: numpy, numba, scipy's DOP853 coefficient tables and `analytic.equations`
(the dispatch only); never the runners.
"""
