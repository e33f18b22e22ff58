"""Closed-form limits of the reference models (cf. scipy's test_ivp closed-form tests)."""

import numpy as np
import pytest

from analytic.equations import viscous
from analytic.runners import coulomb as coulomb_run, one_angle
from comparisons.metrics import swing_ends


def swing_end_amplitudes(tr):
    """|q2| at the release and at each later reversal of q2' (chatter within 0.2 s merged), rad."""
    return np.abs(swing_ends(tr.t, tr.q2, tr.q2dot, min_separation=0.2).q2)


def test_linear_viscous_small_amplitude_is_the_damped_oscillator(paper):
    q0 = 1e-3  # rad
    case = paper.with_values(q2_initial=q0)
    tr = one_angle.simulate_viscous(case, t_end=15.0, rtol=1e-12)
    I, k, c = case.pivot_inertia, case.weight * case.arm_length, case.viscous_coefficient
    zeta_w = c / (2 * I)
    wd = np.sqrt(k / I - zeta_w**2)
    exact = q0 * np.exp(-zeta_w * tr.t) * (np.cos(wd * tr.t) + zeta_w / wd * np.sin(wd * tr.t))
    # sin q = q (1 - q^2/6): the frequency is lower by ~q0^2/16, a phase error of
    # wd t q0^2/16 = 4e-6 rad after 15 s; the integration error is ~1e-12 relative
    bound = wd * 15.0 * q0**2 / 16 * q0 * 3
    assert np.max(np.abs(tr.q2 - exact)) < bound


@pytest.mark.parametrize("amplitude_deg", [3.0, 10.0])
def test_friction_circle_loses_the_coulomb_damping_amplitude(paper, amplitude_deg):
    """Constant friction torque T on a pendulum: the amplitude falls by 2 T/(m g L) per half swing.

    Here T = mu_k r |R| and |R| = m g at rest, so the loss is 2 mu_k r / L.  Corrections
    are O(A^2): the nonlinearity of sin over a swing (relative (A1^2 + A2^2)/12) and the
    inertia terms of |R| (L q'^2 <= 2 g (1 - cos A) ~ g A^2): bounded by 2 A^2.
    """
    case = paper.with_values(q2_initial=np.radians(amplitude_deg))
    tr = one_angle.simulate_friction_circle(case, t_end=6.0)
    amp = swing_end_amplitudes(tr)
    expected = 2 * case.mu_kinetic * case.journal_radius / case.arm_length
    losses = -np.diff(amp)[:-1]  # the last half swing ends stuck
    assert losses.size >= 3
    assert np.all(np.abs(losses / expected - 1) < 2 * amp[:-2] ** 2)


def test_coulomb_amplitude_decays_linearly(paper):
    """The 2-DOF Coulomb model: the same linear decay, with the true friction circle.

    The friction torque about O' is r F = mu_k N r.  When the swing is slow, the contact
    force (N along OC, F along the tangent) balances the weight, so it is m g at the
    friction angle atan(mu_k) to the normal: N = m g / sqrt(1 + mu_k^2).  The loss per half
    swing is 2 mu_k r / (L sqrt(1 + mu_k^2)) (0.8 % below the paper's friction circle,
    whose radius is mu_k r instead of r sin(atan mu_k)); corrections O(A^2) as above.
    """
    case = paper.with_values(q2_initial=np.radians(10.0))
    tr = coulomb_run.simulate(case, t_end=8.0)
    amp = swing_end_amplitudes(tr)
    mu = case.mu_kinetic
    expected = 2 * mu * case.journal_radius / (case.arm_length * np.sqrt(1 + mu**2))
    losses = -np.diff(amp)
    assert losses.size >= 8
    assert np.all(np.abs(losses / expected - 1) < 2 * amp[:-1] ** 2)


def test_power_law_at_k_one_is_linear_viscous(paper):
    """Eq. 15 at k = 1 is Eq. 17 with c = eta w d r R/(R-r) (the paper case's lubricant gives c)."""
    c = viscous.equivalent_linear_coefficient(paper)
    assert c == pytest.approx(paper.viscous_coefficient, rel=1e-6)
    power = one_angle.simulate_viscous_power(paper, t_end=5.0, exponent=1.0)
    linear = one_angle.simulate_viscous(paper.with_values(viscous_coefficient=c), t_end=5.0)
    assert np.max(np.abs(power.resample(linear.t[::10]).q2 - linear.resample(linear.t[::10]).q2)) < 1e-8
