"""Property-based checks over physically valid random cases (hypothesis)."""

import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from analytic.equations import coulomb
from analytic.runners import coulomb as coulomb_run, one_angle
from analytic.case import PAPER_SI, Case
from analytic.errors import SimulationError

IN, LBF = 0.0254, 4.4482216152605


@st.composite
def cases(draw):
    r = draw(st.floats(0.5, 2.0)) * IN
    mu_k = draw(st.floats(0.0, 0.4))
    eps1 = draw(st.floats(0.001, 0.01)) * IN
    return Case(**{
        **PAPER_SI,
        "journal_radius": r,
        "bearing_radius": r * draw(st.floats(1.0005, 1.3)),
        "arm_length": draw(st.floats(5.0, 40.0)) * IN,
        "weight": draw(st.floats(1.0, 50.0)) * LBF,
        "centroidal_inertia": draw(st.floats(0.1, 5.0)) * LBF * IN,
        "mu_kinetic": mu_k,
        "mu_static": mu_k + draw(st.floats(0.0, 0.1)),
        "eps_roll": eps1,
        "eps_slip": eps1 * draw(st.floats(1.5, 10.0)),
        "q2_initial": math.radians(draw(st.floats(-80.0, 80.0))),
        "q2dot_initial": draw(st.floats(-2.0, 2.0)),
    }, name="random")


SETTINGS = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(cases())
def test_coulomb_is_finite_balanced_and_consistent(case):
    # A large mu_k with a light J can make the sliding equations singular (Painleve's paradox,
    # coulomb.sliding_denominator): the run must say so, at the start or when it gets there.
    try:
        tr = coulomb_run.simulate(case, t_end=1.0)
    except SimulationError as exc:
        assert "Painleve" in str(exc) and "initial state" in str(exc), exc
        ratio = initial_sliding_ratio(case)
        assert ratio is None or ratio <= coulomb.PAINLEVE_MARGIN
        return
    for name in ("q1", "q2", "q1dot", "q2dot", "normal_force", "slip", "friction_work"):
        assert np.all(np.isfinite(getattr(tr, name))), name
    E = coulomb.mechanical_energy(case, tr.q1, tr.q2, tr.q1dot, tr.q2dot)
    removed = sum(e.get("energy_removed", 0.0) for e in tr.meta["events"])
    # relative 1e-6 of the energy lost, plus a floor for nearly frictionless cases: local
    # errors of rtol = 1e-10 on states of size |E| accumulating over N ~ 1e4 steps as a
    # random walk give ~ sqrt(N) rtol |E| = 1e-8 |E|
    bound = 1e-6 * abs(E[0] - E[-1]) + 1e-8 * np.max(np.abs(E))
    assert abs((E[-1] - E[0]) - tr.friction_work[-1] + removed) < bound
    # rolling only where the slip speed is zero (within eps by construction, zero here)
    assert np.all(np.abs(tr.slip[tr.phase == "rolling"]) <= case.eps_roll)
    # contact never silently lost: N > 0 throughout, or the run says it stopped at N = 0
    if tr.meta["status"] == 0:
        assert np.all(tr.normal_force > 0)
    elif tr.meta["status"] == 1:
        # located where N crosses 0, or N <= 0 at once on entering a mode (after a switch)
        assert "contact lost" in tr.meta["message"] and tr.normal_force[-1] < 1e-6 * case.weight
        assert np.all(tr.normal_force[:-1] > -1e-6 * case.weight)
    else:
        assert tr.meta["status"] == 2 and "Painleve" in tr.meta["message"] and tr.phase[-1] != "rolling"
        y = [tr.q1[-1], tr.q2[-1]]
        fdir = -np.sign(tr.slip[-1]) if tr.phase[-1] == "sliding" else None
        if fdir is not None:
            p = np.concatenate([coulomb.params(case), [0.0] * 4])
            assert coulomb.painleve_ratio(*y, fdir, p) < coulomb.PAINLEVE_MARGIN + 1e-6


def initial_sliding_ratio(case):
    """The initial state's Painleve ratio if it starts sliding, else None (the model picks the mode)."""
    slip = case.clearance * case.q1dot_initial + case.journal_radius * case.q2dot_initial
    if abs(slip) <= case.eps_roll:
        return None
    p = np.concatenate([coulomb.params(case), [0.0] * 4])
    return coulomb.painleve_ratio(case.q1_initial, case.q2_initial, -np.sign(slip), p)


@SETTINGS
@given(cases(), st.sampled_from(["dahl", "friction-circle", "viscous", "viscous-power"]))
def test_one_angle_models_are_finite_and_balanced(case, name):
    run = {"dahl": one_angle.simulate_dahl, "friction-circle": one_angle.simulate_friction_circle,
           "viscous": one_angle.simulate_viscous, "viscous-power": one_angle.simulate_viscous_power}[name]
    try:
        tr = run(case, t_end=1.0)
    except SimulationError as exc:
        # sub-linear damping at a vanishing swing (hypothesis finds q2 ~ 1e-181 rad): the damping
        # outweighs the restoring torque and q' reverses ever faster; the guard stops it
        assert name == "viscous-power" and "reversals" in str(exc) and abs(case.q2_initial) < 1e-6, exc
        return
    assert np.all(np.isfinite(tr.q2)) and np.all(np.isfinite(tr.friction_work))
    E = 0.5 * case.pivot_inertia * tr.q2dot**2 - case.weight * case.arm_length * np.cos(tr.q2)
    bound = 1e-6 * abs(E[0] - E[-1]) + 1e-8 * np.max(np.abs(E))  # as above
    assert np.max(np.abs((E - E[0]) - tr.friction_work)) < bound
