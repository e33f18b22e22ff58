"""The coded right-hand sides against an independent symbolic derivation (analytic/derivation.py).

Error measure.  The derivation is evaluated in mpmath at 50 digits: the exact value ``e``
of the derived expression at the same double-precision inputs.  A coded output ``c`` is
accepted when ``|c - e| <= TOL * S``, where ``S`` is Skeel's componentwise round-off scale
``|A^-1| (|A| |x| + |b|)`` of the derived linear system ``A x = b`` (|A|, |b| are sums of
the magnitudes of their terms, sin and cos bounded by 1).  A double-precision evaluation
whose operations each round to u = 1.1e-16 is in error by at most ~(operation count) u S,
i.e. ~1e-14 S for these ~50-100-flop formulas, so TOL = 1e-12 leaves a factor ~100 for
the operation count and for the rounding of large angles inside sin/cos; any modelling
difference (a term, a sign, a factor) gives an error of the order of that term / S, which
for random states is >= 1e-6.  S is not |e|: it also covers outputs that are sums of
large cancelling terms (N at high q1', q2'' near a turning point), where a plain relative
error says nothing about the code.  The plain relative error |c - e| / |e| is reported too.

States: >= 200 per model (seeded), angles up to +-50 rad, contact-angle rates up to
10 r / (R - r) times the pendulum's, both friction directions, and random non-paper
parameters with R/r log-uniform in [1.0001, 1.5].
"""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
import sympy as sp

from analytic.equations import coulomb, dahl, friction_circle, pendulum, viscous
from analytic import derivation as D
from analytic.case import PAPER_SI, Case

TOL = 1e-12
N_STATES = 240
SEED = 20240917
REPORT: dict[str, dict[str, float]] = {}


def _record(name: str, scaled: float, relative: float) -> None:
    entry = REPORT.setdefault(name, {"scaled": 0.0, "relative": 0.0})
    entry["scaled"] = max(entry["scaled"], scaled)
    entry["relative"] = max(entry["relative"], relative)


# --------------------------------------------------------------------------------------
# Random cases and states
# --------------------------------------------------------------------------------------
def _random_case(rng: np.random.Generator, i: int) -> Case:
    r = 10 ** rng.uniform(-2.5, -1.0)
    ratio = 1.0 + 10 ** rng.uniform(math.log10(1e-4), math.log10(0.5))  # R/r in [1.0001, 1.5]
    L = r * 10 ** rng.uniform(-0.7, 1.7)
    m = 10 ** rng.uniform(-1, 2)
    g = rng.choice([9.80665, rng.uniform(1.0, 25.0)])
    mu_k = rng.uniform(0.0, 0.6)
    return Case(**{
        **PAPER_SI, "name": f"random-{i}", "journal_radius": r, "bearing_radius": ratio * r, "arm_length": L,
        "weight": m * g, "gravity": g, "centroidal_inertia": m * L * L * 10 ** rng.uniform(-2, 0.5),
        "mu_kinetic": mu_k, "mu_static": mu_k * rng.uniform(1.0, 1.5),
        "dahl_stiffness": 10 ** rng.uniform(0, 5), "dahl_saturation_torque": 10 ** rng.uniform(-2, 1),
        "viscous_coefficient": 10 ** rng.uniform(-2, 1), "viscous_exponent": rng.uniform(0.7, 1.0),
        "bearing_width": 10 ** rng.uniform(-2.5, -0.5), "lubricant_viscosity": 10 ** rng.uniform(-3, 1),
    })


def _cases_and_states(n: int = N_STATES):
    """Half the states on the paper case, half on random cases; (case, q1, q2, q1d, q2d, dir)."""
    rng = np.random.default_rng(SEED)
    paper = Case(**PAPER_SI, name="paper")
    out = []
    for i in range(n):
        case = paper if i % 2 == 0 else _random_case(rng, i)
        span = 50.0 if i % 5 == 0 else 2 * math.pi  # large angles too
        q1, q2 = rng.uniform(-span, span, 2)
        q2d = rng.choice([-1, 1]) * 10 ** rng.uniform(-3, 1.3)
        fast = case.journal_radius / case.clearance  # rolling: |q1'| = r |q2'| / (R - r)
        q1d = rng.choice([-1, 1]) * 10 ** rng.uniform(-2, 1) * fast * abs(q2d) if i % 3 else rng.uniform(-5, 5)
        out.append((case, q1, q2, q1d, q2d, float(rng.choice([-1.0, 1.0]))))
    return out


STATES = _cases_and_states()


def _scaled(c: float, e, S) -> float:
    return float(abs(mpmath.mpf(c) - e) / S)


def _relative(c: float, e) -> float:
    return float(abs(mpmath.mpf(c) - e) / abs(e)) if e != 0 else float(abs(c))


# --------------------------------------------------------------------------------------
# Coulomb (Eqs. 2-10): coded right-hand sides against the derivation
# --------------------------------------------------------------------------------------
def test_sliding_accel_matches_derivation():
    worst = 0.0
    for case, q1, q2, q1d, q2d, fdir in STATES:
        p, dp = coulomb.params(case), D.params_from_case(case)
        coded = coulomb.sliding_accel(q1, q2, q1d, q2d, fdir, p)
        exact = D.sliding(q1, q2, q1d, q2d, fdir, dp, dps=50)
        scale = D.roundoff_scale("sliding", (q1, q2, q1d, q2d, fdir), dp)
        for name, c, e, S in zip(("q1dd", "q2dd", "N"), coded, exact, scale):
            err = _scaled(c, e, S)
            _record(f"sliding.{name}", err, _relative(c, e))
            worst = max(worst, err)
            assert err <= TOL, (name, case.name, (q1, q2, q1d, q2d, fdir), c, e, err)
    assert worst > 0  # the comparison did run on non-trivial numbers


def test_rolling_accel_matches_derivation():
    for case, q1, q2, _, q2d, _ in STATES:
        p, dp = coulomb.params(case), D.params_from_case(case)
        coded = coulomb.rolling_accel(q1, q2, q2d, p)
        exact = D.rolling(q1, q2, q2d, dp, dps=50)
        scale = D.roundoff_scale("rolling", (q1, q2, q2d), dp)
        for name, c, e, S in zip(("q2dd", "N", "F_required"), coded, exact, scale):
            err = _scaled(c, e, S)
            _record(f"rolling.{name}", err, _relative(c, e))
            assert err <= TOL, (name, case.name, (q1, q2, q2d), c, e, err)


def test_projection_onto_rolling_matches_derivation():
    """The tangential impulse at C on entering rolling: post-impact rates and energy removed."""
    for case, q1, q2, q1d, q2d, _ in STATES[:200]:
        dp = D.params_from_case(case)
        # a leftover slip of the size eps1 leaves: a small fraction of r |q2'|
        q1d_small = -case.journal_radius * q2d / case.clearance * (1 + 1e-3 * math.copysign(1, q1d))
        y = np.array([q1, q2, q1d_small, q2d, 0.0])
        removed = coulomb.project_to_rolling(case, y)
        e1, e2, _, e_lost = D.rolling_entry(q1, q2, q1d_small, q2d, dp)
        # scale: the rates' own size (the projection is a well-conditioned correction of them)
        for name, c, e, S in (("q1d", y[2], e1, abs(e1) + abs(q1d_small)), ("q2d", y[3], e2, abs(e2) + abs(q2d))):
            err = _scaled(c, e, S)
            _record(f"projection.{name}", err, _relative(c, e))
            assert err <= TOL, (name, c, e)
        # the energy removed is (slip)^2 / (2 w M^-1 w): the slip is a difference of two rates
        # ~1e3 times larger, so its relative error is ~1e3 u
        err = _relative(removed, e_lost)
        _record("projection.energy", err, err)
        assert err <= 1e3 * TOL, (removed, e_lost)


def test_mechanical_energy_matches_derivation():
    for case, q1, q2, q1d, q2d, _ in STATES:
        dp = D.params_from_case(case)
        T, V = D.energy(q1, q2, q1d, q2d, dp, dps=50)
        c = coulomb.mechanical_energy(case, q1, q2, q1d, q2d)
        m, dl, L = case.mass, case.clearance, case.arm_length
        S = (0.5 * m * ((dl * q1d) ** 2 + (L * q2d) ** 2 + 2 * abs(dl * L * q1d * q2d))
             + 0.5 * case.centroidal_inertia * q2d**2 + m * case.gravity * (dl + L))
        err = _scaled(c, T + V, S)
        _record("energy", err, _relative(c, T + V))
        assert err <= TOL


# --------------------------------------------------------------------------------------
# One-angle models (Eqs. 11-17)
# --------------------------------------------------------------------------------------
def _one_angle_states(n: int = N_STATES):
    rng = np.random.default_rng(SEED + 1)
    paper = Case(**PAPER_SI, name="paper")
    for i in range(n):
        case = paper if i % 2 == 0 else _random_case(rng, i)
        span = 50.0 if i % 5 == 0 else math.pi
        q = rng.uniform(-span, span)
        qd = rng.choice([-1, 1]) * 10 ** rng.uniform(-3, 1.5)
        yield case, q, qd, rng


def _eq11_scale(case, q, tau):
    return (case.weight * case.arm_length * abs(math.sin(q)) + abs(tau)) / case.pivot_inertia


def test_dahl_matches_derivation():
    for case, q, qd, rng in _one_angle_states():
        dp = D.params_from_case(case)
        p = dahl.params(case)
        p[7] = math.copysign(1.0, qd)
        tau = rng.uniform(-1, 1) * case.dahl_saturation_torque  # the invariant |tau| <= tau_s of Eq. 12
        qdd_c, taud_c = dahl.rhs_values(q, qd, tau, p)
        qdd_e = D.one_angle(q, qd, tau, dp, dps=50)
        taud_e = D.dahl_rate(qd, tau, dp, dps=50)
        S = (case.weight * case.arm_length + abs(tau)) / case.pivot_inertia
        err = _scaled(qdd_c, qdd_e, S)
        _record("dahl.qdd", err, _relative(qdd_c, qdd_e))
        assert err <= TOL
        S = case.dahl_stiffness * abs(qd) * (1 + abs(tau) / case.dahl_saturation_torque) ** 2
        err = _scaled(taud_c, taud_e, S)
        _record("dahl.tau_dot", err, _relative(taud_c, taud_e))
        assert err <= TOL


def test_dahl_printed_square_loses_the_sign_outside_saturation():
    """|tau| > tau_s cannot arise from tau(0) = 0; there the printed square keeps pushing tau out."""
    dp = D.params_from_case_values(m=1.0, J=0.0, r=0.01, R=0.011, L=1.0, g=9.81, gamma=100.0, tau_s=1.0)
    assert D.dahl_rate(1.0, 1.5, dp) == pytest.approx(-100.0 * 0.25)  # Dahl: back towards tau_s
    p = dahl.params(Case(**{**PAPER_SI, "dahl_stiffness": 100.0, "dahl_saturation_torque": 1.0}))
    p[7] = 1.0
    assert dahl.rhs_values(0.0, 1.0, 1.5, p)[1] == pytest.approx(+100.0 * 0.25)  # printed: away from it


def _friction_circle_solvable(case) -> bool:
    """Eq. 14 has one root for every state iff mu_k r m L < m L^2 + J (see D.friction_circle)."""
    return case.mu_kinetic * case.journal_radius * case.mass * case.arm_length < case.pivot_inertia


def test_friction_circle_matches_derivation():
    n = 0
    for case, q, qd, _ in _one_angle_states(N_STATES + 60):
        if not _friction_circle_solvable(case):
            continue
        n += 1
        dp = D.params_from_case(case)
        p = friction_circle.params(case)
        p[6] = math.copysign(1.0, qd)
        c = friction_circle.accel(q, qd, p)
        e = D.friction_circle(q, qd, dp)  # radius mu_k r, as the paper states it
        m, L, g, I = case.mass, case.arm_length, case.gravity, case.pivot_inertia
        k = case.mu_kinetic * case.journal_radius * m
        # residual terms' magnitudes over the residual's slope (>= I - k L)
        S = (m * g * L * abs(math.sin(q)) + I * abs(float(e))
             + k * (L * abs(float(e)) + g + L * qd * qd)) / (I - k * L)
        err = _scaled(c, e, S)
        _record("friction_circle.qdd", err, _relative(c, e))
        assert err <= TOL, (case.name, q, qd, c, e)
    assert n >= 200


def test_friction_circle_paradox_when_the_mass_centre_is_inside_the_circle():
    """mu_k r m L > m L^2 + J: at some states Eq. 14 has no real q'' at all."""
    dp = D.params_from_case_values(m=7.6, J=7.0e-5, r=0.0283, R=0.03, L=0.00696, g=9.80665, mu_k=0.455)
    with pytest.raises(ValueError, match="not uniquely solvable"):
        D.friction_circle(-0.78, -0.052, dp)
    with mpmath.workdps(30):  # the residual stays positive for every q'': no root
        res = sp.lambdify((D.qdd,), D.friction_circle_residual().subs(
            {D.q: -0.78, D.qd: -0.052, D.rho: dp["mu_k"] * dp["r"], **{D.m: dp["m"], D.J: dp["J"], D.L: dp["L"],
                                                                     D.g: dp["g"]}}), "mpmath")
        values = [res(mpmath.mpf(a)) for a in np.linspace(-1e5, 1e5, 20001)]
        assert max(values) < 0 or min(values) > 0


def test_pin_load_matches_derivation():
    for case, q, qd, rng in _one_angle_states():
        dp = D.params_from_case(case)
        qdd = rng.uniform(-1, 1) * case.gravity / case.arm_length * 3
        Rb1, Rb2 = D.pin_reaction(q, qd, qdd, dp, dps=50)
        e = mpmath.sqrt(Rb1**2 + Rb2**2)
        c = pendulum.pin_load(q, qd, qdd, case.mass, case.arm_length, case.gravity)
        m, L, g = case.mass, case.arm_length, case.gravity
        S = m * (L * abs(qdd) + L * qd * qd + 2 * g)
        err = _scaled(c, e, S)
        _record("pin_load", err, _relative(c, e))
        assert err <= TOL


def test_viscous_power_law_matches_derivation():
    n = 0
    for case, q, qd, _ in _one_angle_states(4 * N_STATES):
        dp = D.params_from_case(case)
        N16 = D.normal_force_one_angle(q, qd, dp)
        if N16 <= 0:  # Eq. 15 needs a bearing load (the run stops where it vanishes)
            continue
        if n == N_STATES:
            break
        n += 1
        p = viscous.params(case)
        c = viscous.power_law_torque(q, qd, p)
        e = D.viscous_torque(q, qd, dp, dps=50)
        L, g, kk = case.arm_length, case.gravity, case.viscous_exponent
        cond_N = (L * qd * qd + g * abs(math.cos(q))) / (L * qd * qd + g * math.cos(q))  # N's own cancellation
        S = abs(float(e)) * (1 + (1 - kk) * cond_N) + 1e-300
        err = _scaled(c, e, S)
        _record("viscous.torque", err, _relative(c, e))
        assert err <= TOL, (case.name, q, qd, c, e)
        dy = np.empty(3)
        viscous.rhs_power(0.0, np.array([q, qd, 0.0]), p, dy)
        qdd_e = D.one_angle(q, qd, float(e), dp, dps=50)
        err = _scaled(dy[1], qdd_e, _eq11_scale(case, q, float(e)))
        _record("viscous.qdd", err, _relative(dy[1], qdd_e))
        assert err <= TOL
        viscous.rhs_linear(0.0, np.array([q, qd, 0.0]), p, dy)
        tau_lin = case.viscous_coefficient * qd
        qdd_e = D.one_angle(q, qd, tau_lin, dp, dps=50)
        err = _scaled(dy[1], qdd_e, _eq11_scale(case, q, tau_lin))
        _record("viscous_linear.qdd", err, _relative(dy[1], qdd_e))
        assert err <= TOL
    assert n == N_STATES


def test_viscous_k1_coefficient_matches_derivation(paper):
    rng = np.random.default_rng(SEED + 2)
    for case in [paper] + [_random_case(rng, i) for i in range(50)]:
        dp = D.params_from_case(case)
        assert viscous.equivalent_linear_coefficient(case) == pytest.approx(D.viscous_coefficient(dp), rel=1e-14)
    # the paper case's lubricant is chosen so that Eq. 17's c is the paper's 0.5 lbf in s
    assert D.viscous_coefficient(D.params_from_case(paper)) == pytest.approx(0.5 * 4.4482216152605 * 0.0254, rel=1e-12)


# --------------------------------------------------------------------------------------
# The derivation against the printed equations (symbolic)
# --------------------------------------------------------------------------------------
def _zero(expr) -> bool:
    return sp.simplify(sp.expand_trig(sp.expand(expr))) == 0


@pytest.fixture(scope="module")
def printed():
    return D.paper_printed()


def _sliding_with_coulomb(i: int) -> sp.Expr:
    """Derived sliding equation i (= 0) with F = -mu_k N sign(slip) (Eq. 1)."""
    S = sp.sign(D.delta * D.q1d + D.r * D.q2d)
    return D._two_angle()["kane_eqs"][i].subs(D.F, -D.mu_k * D.Nc * S)


def test_eq2_as_printed_is_derived(printed):
    assert _zero(_sliding_with_coulomb(0) + printed["2"])


def test_eq3_as_printed_has_g_L_in_place_of_g(printed):
    derived = _sliding_with_coulomb(1)
    assert not _zero(derived + printed["3"])
    assert _zero(derived + printed["3"] - D.m * D.L * (D.g * D.L - D.g) * sp.sin(D.q2))
    # printed Eq. 3 mixes m L^2 g terms with torques; the derived equation has one dimension
    assert len(D.term_dimensions(printed["3"])) == 2
    assert len(D.term_dimensions(derived)) == 1


def test_eq4_is_the_radial_momentum_balance(printed):
    radial = D._two_angle()["radial"]  # = 0, linear in N
    N = sp.solve(radial, D.Nc)[0]
    assert _zero(N - printed["4"])


def test_eq6_is_the_rolling_equation(printed):
    eq = D._two_angle()["rolling_eq"]
    assert D.F not in eq.free_symbols or _zero(sp.diff(eq, D.F))  # friction does no work in rolling
    ratio = sp.simplify(sp.expand_trig(eq / printed["6"]))
    assert ratio.is_number and ratio != 0


def test_eq8_is_F_required_and_N_while_rolling(printed):
    d = D._two_angle()
    F_req = sp.solve(d["tangential_r"], D.F)[0]
    N = sp.solve(d["radial_r"], D.Nc)[0]
    assert _zero(F_req / D.m - printed["8_lhs"])
    assert _zero(N / D.m - printed["8_rhs"])
    # Eq. 7: F = m (a_B* - g n1) . a2 is the tangential momentum balance itself (checked above), and
    # Eq. 8's r^2 q2'^2/(R-r) is Eq. 4's (R-r) q1'^2 with q1' = -r q2'/(R-r)
    assert _zero(printed["4"].subs(D.q1d, -D.r * D.q2d / D.delta) / D.m
                 - printed["8_rhs"])


def test_eqs_11_13_16_are_derived(printed):
    assert _zero(D.one_angle_equation() + printed["11"])
    Rb1, Rb2 = D.pin_reaction_expressions()
    assert _zero(Rb1 - printed["13"][0]) and _zero(Rb2 - printed["13"][1])
    assert _zero(D.normal_force_one_angle_expression() - printed["16"])


def test_eq14_with_its_brackets_mended_is_derived(printed):
    derived = D.friction_circle_residual().subs(D.rho, D.mu_k * D.r)
    assert _zero(derived + printed["14"])


def test_eq15_group_is_dimensionless_only_with_dynamic_viscosity():
    N16 = D.normal_force_one_angle_expression()
    group = D.eta * D.w * D.d * D.qd / N16
    assert D.term_dimensions(sp.expand(1 / group)) == {1}  # eta in Pa s
    kinematic = {D.eta: D._L**2 / D._T}
    assert 1 not in D.term_dimensions(sp.expand(1 / group), kinematic)  # nu in m^2/s


def test_eq17_is_the_k1_limit_of_eq15():
    torque = D.viscous_torque_expression().subs(D.k, 1)
    c = D.eta * D.w * D.d * D.r * D.R / (D.R - D.r)
    qd_pos = sp.Symbol("qd_pos", positive=True)
    assert sp.simplify(torque.subs(D.qd, qd_pos) - c * qd_pos) == 0
    assert sp.simplify(torque.subs(D.qd, -qd_pos) + c * qd_pos) == 0


def test_eq9_printed_sign_drives_the_slip():
    """At the end of rolling (slip 0, Eq. 8 just violated) the slip that develops opposes the
    friction only with F = +mu_k N sign(F_required); the printed minus sign makes them agree."""
    checked = 0
    for case, q1, q2, _, q2d, _ in STATES:
        dp = D.params_from_case(case)
        if dp["mu_k"] == 0:
            continue
        q1d = -case.journal_radius * q2d / case.clearance  # rolling
        q2dd_r, N, F_req = D.rolling(q1, q2, q2d, dp)
        if N <= 0:
            continue
        for sign, role in ((math.copysign(1.0, F_req), "corrected"), (-math.copysign(1.0, F_req), "printed")):
            q1dd, q2dd, Ns = D.sliding(q1, q2, q1d, q2d, sign, dp)
            if Ns <= 0:
                continue
            slip_acc = case.clearance * q1dd + case.journal_radius * q2dd
            if role == "corrected" and abs(F_req) > dp["mu_k"] * N:
                assert slip_acc * sign < 0  # friction opposes the slip it lets develop
                checked += 1
            if role == "printed":
                assert slip_acc * sign > 0  # friction pushes the slip: energy would be gained
    assert checked >= 50


# --------------------------------------------------------------------------------------
# The derivation on known limits
# --------------------------------------------------------------------------------------
def test_pinned_journal_reduces_to_the_one_angle_model():
    """With O' held at O (R = r and the contact point's rate irrelevant), Eq. 3 is Eq. 11 with
    tau = -r F, and the contact force -N a1 + F a2 is minus the resultant R_bar of Eq. 13."""
    d = D._two_angle()
    pin = {D.delta: 0, D.q2: D.q, D.q2d: D.qd, D.q2dd: D.qdd}
    eq3 = d["kane_eqs"][1].subs(pin)
    assert _zero(eq3 - D.one_angle_equation().subs(D.tau, -D.r * D.F))
    Rb1, Rb2 = D.pin_reaction_expressions()
    a1_b1, a1_b2 = sp.cos(D.q - D.q1), -sp.sin(D.q - D.q1)  # a1 = cos(q - q1) b1 - sin(q - q1) b2
    a2_b1, a2_b2 = sp.sin(D.q - D.q1), sp.cos(D.q - D.q1)
    N = sp.solve(d["radial"].subs(pin), D.Nc)[0]
    F = sp.solve(d["tangential"].subs(pin), D.F)[0]
    assert _zero(N - (Rb1 * a1_b1 + Rb2 * a1_b2))  # N = R_bar . a1
    assert _zero(F + (Rb1 * a2_b1 + Rb2 * a2_b2))  # F = -R_bar . a2
    # so |F| = mu N makes the friction torque r mu N = r sin(atan mu) |R_bar| (point contact)


def test_small_clearance_does_not_pin_a_free_journal():
    """R -> r alone is not the rigid pendulum: a frictionless journal at rest slides so that
    q2'' = -m g L (sin q2 - cos(q2 - q1) sin q1) / (J + m L^2 sin^2(q2 - q1)), e.g. 0 for q1 = q2."""
    rng = np.random.default_rng(SEED + 3)
    for _ in range(20):
        m, J, L, r = rng.uniform(0.5, 5), rng.uniform(0.01, 1), rng.uniform(0.2, 1), 0.01
        q1, q2 = rng.uniform(-1.5, 1.5, 2)
        for ratio in (1.01, 1.0001, 1.000001):
            dp = D.params_from_case_values(m=m, J=J, r=r, R=ratio * r, L=L, g=9.81)
            q2dd = D.sliding(q1, q2, 0.0, 0.0, 0.0, dp, dps=40)[1]
            free = -m * 9.81 * L * (math.sin(q2) - math.cos(q2 - q1) * math.sin(q1)) / (J + m * L**2 * math.sin(q2 - q1) ** 2)
            assert float(q2dd) == pytest.approx(free, rel=1e-12, abs=1e-12)
        rigid = -m * 9.81 * L * math.sin(q2) / (J + m * L * L)
        assert abs(free - rigid) > 1e-6 * abs(rigid)


@pytest.mark.parametrize("which", ["paper", "disk"])
def test_rolling_small_oscillation_frequency(paper, which):
    """Linearized Eq. 6 about the bottom, against the energy method: V = (m g/2)(L + r^2/(R-r)) q2^2
    (B* height with q1 = -r q2/(R-r)) and T = (1/2)(J + m (L-r)^2) q2'^2 (rotation about C)."""
    dp = D.params_from_case(paper)
    if which == "disk":  # a uniform disk rolling inside a cylinder: omega^2 = 2 g / (3 (R - r))
        dp = {**dp, "L": 0.0, "J": 0.5 * dp["m"] * dp["r"] ** 2}
    m, J, r, L, g = (dp[k] for k in ("m", "J", "r", "L", "g"))
    dl = dp["R"] - r
    eps = 1e-15  # q1 = -r q2/(R - r) is ~500 q2: its cubic term must stay below 1e-12 relative
    with mpmath.workdps(50):
        q2 = mpmath.mpf(eps)
        q2dd = D.rolling(-r * q2 / dl, q2, 0.0, dp, dps=50)[0]
        omega2 = float(-q2dd / q2)
    expected = m * g * (L + r * r / dl) / (J + m * (L - r) ** 2)
    assert omega2 == pytest.approx(expected, rel=1e-12)
    if which == "disk":
        assert expected == pytest.approx(2 * g / (3 * dl), rel=1e-12)


def test_energy_rate_is_friction_power():
    """dE/dt = F slip in sliding (F = s mu_k N), and 0 in rolling, at random states (mpmath)."""
    T, V = D.kinetic_energy(), D.potential_energy()
    E = T + V
    xs = (D.q1, D.q2, D.q1d, D.q2d)
    terms = [sp.diff(E, a) * b for a, b in zip(xs, (D.q1d, D.q2d, D.q1dd, D.q2dd))]
    terms = [t for term in terms for t in sp.Add.make_args(sp.expand(term))]
    f_terms = sp.lambdify((*xs, D.q1dd, D.q2dd, *D._PARAMS), terms, "mpmath")

    def dE(*args):
        values = f_terms(*map(mpmath.mpf, args))
        return sum(values), sum(abs(v) for v in values)
    for case, q1, q2, q1d, q2d, fdir in STATES[:120]:
        dp = D.params_from_case(case)
        pv = D._param_values(dp)
        with mpmath.workdps(50):
            q1dd, q2dd, N = D.sliding(q1, q2, q1d, q2d, fdir, dp, dps=50)
            power = fdir * dp["mu_k"] * N * (mpmath.mpf(dp["R"] - dp["r"]) * q1d + mpmath.mpf(dp["r"]) * q2d)
            rate, scale = dE(q1, q2, q1d, q2d, q1dd, q2dd, *pv)
            assert abs(rate - power) <= 1e-40 * (scale + abs(power))  # 50 digits
            q1d_r = -dp["r"] * mpmath.mpf(q2d) / (dp["R"] - dp["r"])
            q2dd_r = D.rolling(q1, q2, q2d, dp, dps=50)[0]
            rate_r, scale_r = dE(q1, q2, q1d_r, q2d, -dp["r"] * q2dd_r / (dp["R"] - dp["r"]), q2dd_r, *pv)
            assert abs(rate_r) <= 1e-40 * scale_r


def test_rolling_is_sliding_with_the_required_friction():
    """Eqs. 2-4 with F = F_required and q1' = -r q2'/(R-r) give Eq. 6's q2'' and zero slip acceleration."""
    for case, q1, q2, _, q2d, _ in STATES[:120]:
        dp = D.params_from_case(case)
        with mpmath.workdps(50):
            q2dd, N, F_req = D.rolling(q1, q2, q2d, dp, dps=50)
            if N == 0:
                continue
            ratio = F_req / N
            p2 = {**dp, "mu_k": abs(ratio)}
            q1d = -mpmath.mpf(dp["r"]) * q2d / (mpmath.mpf(dp["R"]) - dp["r"])
            s1, s2, Ns = D.sliding(q1, q2, q1d, q2d, mpmath.sign(ratio), p2, dps=50)
            assert abs(s2 - q2dd) <= 1e-35 * (abs(q2dd) + abs(s1) * (dp["R"] - dp["r"]) + dp["g"] / dp["L"])
            assert abs((dp["R"] - dp["r"]) * s1 + dp["r"] * s2) <= 1e-35 * (abs(s2) * dp["r"])
            assert abs(Ns - N) <= 1e-35 * (abs(N) + dp["m"] * dp["g"])


def test_hanging_at_rest():
    dp = D.params_from_case(Case(**PAPER_SI))
    q1dd, q2dd, N = D.sliding(0.0, 0.0, 0.0, 0.0, 0.0, dp)
    assert (q1dd, q2dd) == (0.0, 0.0) and N == pytest.approx(dp["m"] * dp["g"], rel=1e-15)
    q2dd, N, F = D.rolling(0.0, 0.0, 0.0, dp)
    assert (q2dd, F) == (0.0, 0.0) and N == pytest.approx(dp["m"] * dp["g"], rel=1e-15)


def test_paper_start_fails_the_stick_test():
    """At the paper's initial state (rest, q2 = 45 deg) Eq. 8 fails: |F|/N ~ 0.88 > mu_s = 0.15, so
    the run starts in the transition with friction along sign(F_required) = -a2."""
    case = Case(**PAPER_SI)
    q2dd, N, F = D.rolling(case.q1_initial, case.q2_initial, 0.0, D.params_from_case(case))
    assert abs(F) / N == pytest.approx(0.8795, abs=1e-3) and F < 0


def test_report_measured_errors(capsys):
    """Print the worst errors the comparisons measured (run with -s to see them)."""
    if not REPORT:
        pytest.skip("run with the comparison tests")
    with capsys.disabled():
        print("\nworst error per output: scaled |c - e| / S   (plain |c - e| / |e|)")
        for name, entry in sorted(REPORT.items()):
            print(f"  {name:24s} {entry['scaled']:.2e}   ({entry['relative']:.2e})")
    assert max(e["scaled"] for e in REPORT.values()) <= TOL
