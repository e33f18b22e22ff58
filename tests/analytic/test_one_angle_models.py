"""Dahl, friction circle and viscous models (Eqs. 11-17): energy, symmetry, states."""

import numpy as np
import pytest

from analytic.equations import friction_circle
from analytic.runners import one_angle
from analytic.errors import CaseError, SimulationError

MODELS = {
    "dahl": one_angle.simulate_dahl,
    "friction-circle": one_angle.simulate_friction_circle,
    "viscous": one_angle.simulate_viscous,
    "viscous-power": one_angle.simulate_viscous_power,
}


def pendulum_energy(case, tr):
    return 0.5 * case.pivot_inertia * tr.q2dot**2 - case.weight * case.arm_length * np.cos(tr.q2)


@pytest.fixture(scope="module", params=list(MODELS))
def run(request, paper):
    return request.param, MODELS[request.param](paper, t_end=15.0)


def test_energy_lost_equals_friction_work(paper, run):
    name, tr = run
    E = pendulum_energy(paper, tr)
    residual = (E - E[0]) - tr.friction_work
    assert np.max(np.abs(residual)) < 1e-6 * abs(E[0] - E[-1])
    assert tr.friction_work[-1] < 0


def test_one_angle_layout(run):
    name, tr = run
    assert tr.source == name
    assert np.isnan(tr.q1).all() and np.isnan(tr.q1dot).all()
    assert np.all(np.isfinite(tr.q2)) and np.all(tr.normal_force > 0)
    assert set(np.unique(tr.phase)) <= {"sliding", "rolling"}


@pytest.mark.parametrize("name", list(MODELS))
def test_mirror_symmetry(paper, name):
    right = MODELS[name](paper, t_end=3.0)
    left = MODELS[name](paper.with_values(q2_initial=-paper.q2_initial), t_end=3.0)
    np.testing.assert_allclose(left.q2, -right.q2, atol=1e-10)


@pytest.mark.parametrize("name", list(MODELS))
def test_converges_as_rtol_tightens(paper, name):
    runs = [MODELS[name](paper, t_end=3.0, rtol=r) for r in (1e-8, 1e-10, 1e-12)]
    grid = runs[2].t[::37]
    err = [np.max(np.abs(r.resample(grid).q2 - runs[2].resample(grid).q2)) for r in runs[:2]]
    assert err[1] < err[0] or err[0] < 1e-12
    assert err[1] < 1e-8


def test_dahl_torque_follows_the_closed_form_of_eq_12(paper):
    """For a fixed sign s of q', Eq. 12 gives d tau / dq = gamma (1 - s tau/tau_s)^2, so
    1/(1 - s tau/tau_s) - gamma s q / tau_s is constant over each segment between reversals."""
    tr = one_angle.simulate_dahl(paper, t_end=2.0, sample_dt=None, rtol=1e-12)
    tau = -tr.friction_torque
    tau_s, gamma = paper.dahl_saturation_torque, paper.dahl_stiffness
    starts = np.flatnonzero(np.diff(tr.t) == 0)
    bounds = np.concatenate([[0], starts + 1, [len(tr)]])
    checked = 0
    for a, b in zip(bounds[:-1], bounds[1:]):
        s = np.sign(tr.q2dot[a + 1])
        inv = 1 / (1 - s * tau[a:b] / tau_s) - gamma * s * tr.q2[a:b] / tau_s
        # the invariant grows to gamma |q| / tau_s ~ 1e5: compare relative to that size
        assert np.ptp(inv) < 1e-8 * np.max(np.abs(gamma * tr.q2[a:b] / tau_s))
        checked += 1
    assert checked >= 3
    assert np.all(np.abs(tau) <= tau_s * (1 + 1e-12))


def test_friction_circle_solves_implicit_eq_14(paper):
    p = friction_circle.params(paper)
    rng = np.random.default_rng(1)
    m, L, g, mu, r, I = paper.mass, paper.arm_length, paper.gravity, paper.mu_kinetic, paper.journal_radius, paper.pivot_inertia
    for _ in range(200):
        q, qd = rng.uniform(-3, 3), rng.uniform(-10, 10)
        p[6] = np.sign(qd)
        a = friction_circle.accel(q, qd, p)
        residual = I * a + m * g * L * np.sin(q) + mu * r * m * np.hypot(L * a + g * np.sin(q), L * qd**2 + g * np.cos(q)) * np.sign(qd)
        assert abs(residual) < 1e-12 * (m * g * L)


def test_friction_circle_sticks_for_good_within_the_friction_limit(paper):
    limit = np.arcsin(paper.mu_kinetic * paper.journal_radius / paper.arm_length)
    held = one_angle.simulate_friction_circle(paper.with_values(q2_initial=0.9 * limit), t_end=1.0)
    assert (held.phase == "rolling").all() and np.all(held.q2 == 0.9 * limit)
    tr = one_angle.simulate_friction_circle(paper, t_end=15.0)
    assert tr.phase[0] == "sliding"
    free = one_angle.simulate_friction_circle(paper.with_values(q2_initial=1.1 * limit), t_end=3.0)
    assert free.phase[0] == "sliding" and free.phase[-1] == "rolling"
    assert abs(free.q2[-1]) <= limit


def test_viscous_power_law_contact_loss_reported(paper):
    # swung up past the horizontal with little speed left, Eq. 16's N = m (L q'^2 + g cos q)
    # reaches zero: the run stops there and says so
    tr = one_angle.simulate_viscous_power(paper.with_values(q2_initial=0.0, q2dot_initial=6.4), t_end=2.0)
    assert tr.meta["status"] == 1 and "load" in tr.meta["message"]
    with pytest.raises(SimulationError, match="no bearing load"):
        one_angle.simulate_viscous_power(paper.with_values(q2_initial=np.radians(179.0)), t_end=1.0)


def test_friction_circle_refuses_a_case_without_a_unique_solution(paper):
    # mu_k r m L >= m L^2 + J: Eq. 14 has states with no q'' at all
    from analytic.errors import CaseError

    heavy = paper.with_values(mu_kinetic=0.9, mu_static=0.9, journal_radius=0.5, bearing_radius=0.5001,
                              centroidal_inertia=1e-4, arm_length=0.3)
    with pytest.raises(CaseError, match="^mu_kinetic: the friction circle"):
        one_angle.simulate_friction_circle(heavy, t_end=0.1)


def test_solver_points_output_past_buffer_growth(paper):
    # 300 s of Dahl: ~34,000 steps outgrow the first output buffer (20,000 points)
    tr = one_angle.simulate_dahl(paper, t_end=300.0, sample_dt=None)
    assert np.all(np.diff(tr.t) >= 0) and tr.t[-1] == 300.0
    assert len(tr) == tr.meta["solver"]["n_steps"] + len(tr.meta["events"]) + 1


@pytest.mark.parametrize("name", list(MODELS))
@pytest.mark.parametrize("kw, field", [({"atol": float("nan")}, "atol"), ({"atol": 0.0}, "atol"), ({"atol": -1e-6}, "atol"),
                                       ({"rtol": 0.0}, "rtol")])
def test_bad_solver_options_are_one_line_case_errors(paper, name, kw, field):
    # a NaN atol used to make the step-size loop run for ever, 0 to divide by zero inside numba
    with pytest.raises(CaseError) as info:
        MODELS[name](paper, t_end=0.5, **kw)
    assert info.value.field == field


@pytest.mark.parametrize("name", list(MODELS))
def test_a_vanishing_swing_and_progress(paper, name):
    # q2(0) = 4e-162 rad: every error estimate underflows (it was a ZeroDivisionError in numba);
    # the power law chatters to rest from there (test_zeno_like_reversals_are_stopped)
    if name != "viscous-power":
        assert np.all(np.isfinite(MODELS[name](paper.with_values(q2_initial=3.9e-162), t_end=0.2).q2))
    seen = []
    MODELS[name](paper, t_end=2.0, progress=lambda t, t_end: seen.append(t))
    assert seen and seen == sorted(seen) and seen[-1] == 2.0


def test_zeno_like_reversals_are_stopped(paper):
    # sub-linear damping (Eq. 15, k = 0.85) brings a swing of 1e-300 rad to rest through ever
    # faster reversals of q': a clear stop instead of a million samples
    with pytest.raises(SimulationError, match="reversals"):
        one_angle.simulate_viscous_power(paper.with_values(q2_initial=1e-300), t_end=1.0)
