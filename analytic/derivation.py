"""Independent symbolic derivation of the equations the reference implements.

Long on purpose: every model is derived from first principles here, in one place, so that the
tests set each printed equation beside its derivation (and import-linter keeps it test-only).

Test-only: nothing in the package imports this module at run time, and sympy is
imported here alone.  Everything is derived from first principles with
``sympy.physics.mechanics`` (Kane's method) and never copied from the paper,
whose printed equations contain errors (see ``analytic/EQUATIONS.md``).

Geometry (Banerjee & Kane, Fig. 1).  ``n1`` points down (gravity ``+g n1``), ``n2``
is horizontal and ``n3 = n1 x n2``; positive angles rotate ``n1`` towards ``n2``.
The bearing centre O is fixed.  The contact point C is at ``R a1`` from O, where
``a1 = cos q1 n1 + sin q1 n2`` and ``a2 = n3 x a1`` is the tangent at C in the
direction of increasing q1.  The journal centre O' is at ``(R - r) a1``, and the mass
centre B* at ``L b1`` from O', ``b1 = cos q2 n1 + sin q2 n2``, ``b2 = n3 x b1``; B
rotates at ``q2' n3``.  On B at C act the friction force ``F a2`` and the normal force
``-N a1`` (N > 0 while the journal presses on the bearing); gravity ``m g n1`` acts at B*.

* Sliding (Eqs. 2-4): Kane's equations for the generalized speeds ``q1', q2'``, plus the
  a1 component of ``m a_B* = m g n1 + F a2 - N a1``.  With ``F = s mu_k N`` the three are
  linear in ``(q1'', q2'', N)`` and are solved together.
* Rolling (Eqs. 6-8): the same body with the velocity constraint
  ``(R - r) q1' + r q2' = 0`` (dependent speed ``q1'``), one Kane equation, and both
  components of the momentum balance for ``N`` and the friction force ``F`` that
  rolling requires.
* One angle (Eqs. 11, 13, 16): B turning about a fixed journal centre under a retarding
  torque ``tau n3``, and the resultant ``R_bar = m g n1 - m a_B*`` of the gravity and
  inertia forces (the load the journal puts on the bearing).

The numeric functions take ``params``, a mapping with the keys of
:func:`params_from_case` (SI), and return floats; ``dps=`` evaluates the same
expressions in mpmath at that many digits instead (the exact reference of the tests).

>>> p = params_from_case_values(m=2.0, J=0.1, r=0.01, R=0.0101, L=0.5, g=9.81, mu_k=0.1, mu_s=0.2)
>>> [round(v, 12) + 0.0 for v in sliding(0.0, 0.0, 0.0, 0.0, 0.0, p)]   # hanging at rest: N = m g
[0.0, 0.0, 19.62]
>>> q2dd, N, F = rolling(0.0, 0.3, 0.0, p)       # released at rest, rolling: friction needed
>>> abs(F) <= 0.2 * N                             # Eq. 8 with mu_s = 0.2 fails: no rolling start
False
"""

from __future__ import annotations

import functools
import math
from typing import Any, Mapping

import mpmath
import sympy as sp
import sympy.physics.mechanics as me

# ---------------------------------------------------------------------------------
# Symbols.  Plain symbols for states, so the expressions lambdify directly.
# ---------------------------------------------------------------------------------
m, J, r, R, L, g = sp.symbols("m J r R L g", positive=True)
#: Radial clearance R - r, kept as one symbol so that no expression ever forms R - r from
#: expanded products (R**2 - 2 R r + r**2 would lose six digits at R/r = 1.002).
delta = sp.Symbol("delta", positive=True)
mu_k, mu_s = sp.symbols("mu_k mu_s", nonnegative=True)
q1, q2, q1d, q2d, q1dd, q2dd = sp.symbols("q1 q2 q1d q2d q1dd q2dd", real=True)
q, qd, qdd, tau = sp.symbols("q qd qdd tau", real=True)
Nc, F, s = sp.symbols("N F s", real=True)  # normal force, friction force on B along a2, F/(mu_k N)
#: Viscous model (Eq. 15): dynamic viscosity, bearing width, journal diameter, exponent.
eta, w, d, k = sp.symbols("eta w d k", positive=True)
#: Dahl model (Eq. 12): stiffness and saturation torque.
gamma, tau_s = sp.symbols("gamma tau_s", positive=True)
#: Radius of the friction circle (Eq. 14): mu_k r in the paper.
rho = sp.symbols("rho", positive=True)

_t = me.dynamicsymbols._t


def _plain(expr: Any, *pairs: tuple[Any, Any]) -> Any:
    """Replace dynamic symbols (and their derivatives, highest first) by plain symbols."""
    for old, new in pairs:
        expr = expr.subs(old, new)
    return expr


# ---------------------------------------------------------------------------------
# Two-angle model (Coulomb friction): Eqs. 2-10.
# ---------------------------------------------------------------------------------
@functools.lru_cache(maxsize=None)
def _two_angle() -> dict[str, Any]:
    Q1, Q2, U1, U2 = me.dynamicsymbols("q1 q2 u1 u2")
    NF = me.ReferenceFrame("N")  # n1 = NF.x (down), n2 = NF.y, n3 = NF.z
    A = NF.orientnew("A", "Axis", (Q1, NF.z))  # a1 along OC, a2 tangent at C
    BF = NF.orientnew("B", "Axis", (Q2, NF.z))  # b1 along O'B*
    A.set_ang_vel(NF, U1 * NF.z)
    BF.set_ang_vel(NF, U2 * NF.z)
    O = me.Point("O")
    O.set_vel(NF, 0)
    Op = O.locatenew("O'", delta * A.x)
    Op.v2pt_theory(O, NF, A)
    Bs = Op.locatenew("B*", L * BF.x)
    Bs.v2pt_theory(Op, NF, BF)
    C = Op.locatenew("C", r * A.x)  # the point of B in contact with the bearing
    C.v2pt_theory(Op, NF, BF)
    body = me.RigidBody("B", Bs, BF, m, (me.inertia(BF, 0, 0, J), Bs))
    loads = [(Bs, m * g * NF.x), (C, F * A.y - Nc * A.x)]
    kd = [Q1.diff(_t) - U1, Q2.diff(_t) - U2]

    U1d, U2d = U1.diff(_t), U2.diff(_t)
    subs = [(U1d, q1dd), (U2d, q2dd), (U1, q1d), (U2, q2d), (Q1, q1), (Q2, q2)]

    # Sliding: two independent speeds.
    kane = me.KanesMethod(NF, q_ind=[Q1, Q2], u_ind=[U1, U2], kd_eqs=kd)
    fr, frstar = kane.kanes_equations([body], loads)
    kane_eqs = [sp.trigsimp(_plain(e, *subs)) for e in (fr + frstar)]  # = 0
    # The q1 equation carries the factor R - r of its partial velocities; dividing it out
    # gives the tangential force balance in the form of Eq. 2 (and keeps it at R = r).
    kane_eqs[0] = sp.expand(kane_eqs[0] / delta)
    a_Bs = Bs.acc(NF)
    # Momentum balance of B at its mass centre, m a_B* = m g n1 + F a2 - N a1.
    balance = m * a_Bs - (m * g * NF.x + F * A.y - Nc * A.x)
    radial = sp.trigsimp(_plain(balance.dot(A.x), *subs))  # = 0
    tangential = sp.trigsimp(_plain(balance.dot(A.y), *subs))  # = 0

    # Rolling: (R - r) u1 + r u2 = 0, u1 dependent.
    kane_r = me.KanesMethod(
        NF,
        q_ind=[Q1, Q2],
        u_ind=[U2],
        kd_eqs=kd,
        u_dependent=[U1],
        velocity_constraints=[delta * U1 + r * U2],
    )
    fr_r, frstar_r = kane_r.kanes_equations([body], loads)
    u1_roll = -r * U2 / delta
    roll_subs = [(U1d, u1_roll.diff(_t)), (U1, u1_roll)]
    rolling_eq = sp.trigsimp(_plain(_plain((fr_r + frstar_r)[0], *roll_subs), *subs))
    radial_r = sp.trigsimp(_plain(_plain(balance.dot(A.x), *roll_subs), *subs))
    tangential_r = sp.trigsimp(_plain(_plain(balance.dot(A.y), *roll_subs), *subs))

    # Energy: kinetic (body B) and gravitational (height of B* above O is -x . n1).
    T = _plain(body.kinetic_energy(NF), *subs)
    V = -m * g * _plain(Bs.pos_from(O).dot(NF.x), *subs)
    slip = _plain(C.vel(NF).dot(A.y), *subs)
    return {
        "kane_eqs": kane_eqs,
        "radial": radial,
        "tangential": tangential,
        "rolling_eq": rolling_eq,
        "radial_r": radial_r,
        "tangential_r": tangential_r,
        "mass_matrix": _plain(kane.mass_matrix, *subs),
        "T": sp.trigsimp(T),
        "V": V,
        "slip": sp.expand(slip),
        "contact_velocity": C.vel(NF),
        "frames": (NF, A, BF),
    }


def sliding_equations() -> list[sp.Expr]:
    """The three sliding equations (each ``= 0``) in q1'', q2'', N, with F = s mu_k N.

    Kane's equations for q1' and q2' (Eqs. 2-3) and the radial momentum balance (Eq. 4).
    """
    d = _two_angle()
    return [e.subs(F, s * mu_k * Nc) for e in (*d["kane_eqs"], d["radial"])]


SLIDING_UNKNOWNS = (q1dd, q2dd, Nc)
ROLLING_UNKNOWNS = (q2dd, Nc, F)


def rolling_equations() -> list[sp.Expr]:
    """Rolling (each ``= 0``): the one Kane equation (Eq. 6) and both momentum components."""
    d = _two_angle()
    return [d["rolling_eq"], d["radial_r"], d["tangential_r"]]


@functools.lru_cache(maxsize=None)
def linear_system(name: str) -> tuple[sp.Matrix, sp.Matrix, tuple[sp.Symbol, ...]]:
    """``(A, b, x)`` with the named system written as ``A x = b`` (x: its unknowns)."""
    eqs, xs = {
        "sliding": (sliding_equations, SLIDING_UNKNOWNS),
        "rolling": (rolling_equations, ROLLING_UNKNOWNS),
        "one_angle": (lambda: [one_angle_equation()], (qdd,)),
    }[name]
    A, b = sp.linear_eq_to_matrix([sp.expand(e) for e in eqs()], list(xs))
    return A, b, xs


@functools.lru_cache(maxsize=None)
def solved(name: str) -> tuple[sp.Expr, ...]:
    """The closed-form solution of :func:`linear_system` ``name`` (unsimplified: it is only evaluated)."""
    A, b, xs = linear_system(name)
    return tuple(A.LUsolve(b))


def kinetic_energy() -> sp.Expr:
    """T(q1, q2, q1', q2') of B."""
    return _two_angle()["T"]


def potential_energy() -> sp.Expr:
    """V(q1, q2) = -m g (position of B* from O) . n1."""
    return _two_angle()["V"]


def slip_expression() -> sp.Expr:
    """Velocity of the point C of B along a2, (R - r) q1' + r q2' (Eq. 5)."""
    return _two_angle()["slip"]


# ---------------------------------------------------------------------------------
# One-angle models: Eqs. 11-17.
# ---------------------------------------------------------------------------------
@functools.lru_cache(maxsize=None)
def _one_angle() -> dict[str, Any]:
    Q, U = me.dynamicsymbols("q u")
    NF = me.ReferenceFrame("N")
    BF = NF.orientnew("B", "Axis", (Q, NF.z))
    BF.set_ang_vel(NF, U * NF.z)
    Op = me.Point("O'")
    Op.set_vel(NF, 0)
    Bs = Op.locatenew("B*", L * BF.x)
    Bs.v2pt_theory(Op, NF, BF)
    body = me.RigidBody("B", Bs, BF, m, (me.inertia(BF, 0, 0, J), Bs))
    loads = [(Bs, m * g * NF.x), (BF, -tau * NF.z)]  # tau retards positive rotation
    kane = me.KanesMethod(NF, q_ind=[Q], u_ind=[U], kd_eqs=[Q.diff(_t) - U])
    fr, frstar = kane.kanes_equations([body], loads)
    subs = [(U.diff(_t), qdd), (U, qd), (Q, q)]
    eq11 = sp.trigsimp(_plain((fr + frstar)[0], *subs))
    # Resultant of gravity and inertia forces, R_bar = m g n1 - m a_B* (= minus the pin force on B).
    R_bar = m * g * NF.x - m * Bs.acc(NF)
    R_b1 = sp.trigsimp(_plain(R_bar.dot(BF.x), *subs))
    R_b2 = sp.trigsimp(_plain(R_bar.dot(BF.y), *subs))
    return {"eq11": eq11, "R_b1": R_b1, "R_b2": R_b2}


def one_angle_equation() -> sp.Expr:
    """Eq. 11 (``= 0``): pendulum about a fixed journal centre, retarding torque tau."""
    return _one_angle()["eq11"]


def pin_reaction_expressions() -> tuple[sp.Expr, sp.Expr]:
    """Eq. 13: the b1 and b2 components of R_bar = m g n1 - m a_B*."""
    d = _one_angle()
    return d["R_b1"], d["R_b2"]


def normal_force_one_angle_expression() -> sp.Expr:
    """Eq. 16: N = R_bar . b1 (the component of the load along the arm)."""
    return _one_angle()["R_b1"]


def friction_circle_residual() -> sp.Expr:
    """Eq. 14 (``= 0``): Eq. 11 with tau = rho |R_bar| sign(q'); rho = mu_k r in the paper."""
    Rb1, Rb2 = pin_reaction_expressions()
    torque = rho * sp.sqrt(Rb1**2 + Rb2**2) * sp.sign(qd)
    return one_angle_equation().subs(tau, torque)


def viscous_torque_expression() -> sp.Expr:
    """Eq. 15: tau = (R/(R-r))**(2k-1) (eta w d |q'| / N)**k N r sign(q'), N from Eq. 16."""
    N16 = normal_force_one_angle_expression()
    return (R / (R - r)) ** (2 * k - 1) * (eta * w * d * sp.Abs(qd) / N16) ** k * N16 * r * sp.sign(qd)


def dahl_rate_expression(exponent: int = 2) -> sp.Expr:
    """Eq. 12 in Dahl's sign-preserving form, d tau/dt = gamma q' |1 - sigma|^i sign(1 - sigma).

    sigma = (tau/tau_s) sign(q').  For i = 2 and |tau| <= tau_s it equals the printed Eq. 12.
    """
    sigma = tau / tau_s * sp.sign(qd)
    return gamma * qd * sp.Abs(1 - sigma) ** exponent * sp.sign(1 - sigma)


# ---------------------------------------------------------------------------------
# The paper's printed equations (OCR text, transcribed as printed) for comparison.
# ---------------------------------------------------------------------------------
def paper_printed() -> dict[str, Any]:
    """The printed equations as ``lhs - rhs`` (``= 0``) or as expressions; see EQUATIONS.md.

    Transcribed as printed (Eq. 3 keeps its ``g L sin q2``); R is then written r + delta.
    """
    S = sp.sign((R - r) * q1d + r * q2d)
    c21 = sp.cos(q2 - q1)
    s21 = sp.sin(q2 - q1)
    eq2 = m * ((R - r) * q1dd + L * q2dd * c21 - L * q2d**2 * s21 + g * sp.sin(q1)) + mu_k * Nc * S
    eq3 = (
        m * L * ((R - r) * q1dd * c21 + L * q2dd + (R - r) * q1d**2 * s21 + g * L * sp.sin(q2))
        + J * q2dd
        + mu_k * r * Nc * S
    )
    eq4 = m * ((R - r) * q1d**2 + L * q2dd * s21 + L * q2d**2 * c21 + g * sp.cos(q1))  # = N
    eq6 = (m * (r**2 - 2 * r * L * c21 + L**2) + J) * q2dd - (
        -R / (R - r) * m * r * L * q2d**2 * s21 + m * g * (r * sp.sin(q1) - L * sp.sin(q2))
    )
    eq8_lhs = (-r + L * c21) * q2dd - L * q2d**2 * s21 + g * sp.sin(q1)  # = F/m
    eq8_rhs = r**2 * q2d**2 / (R - r) + L * q2dd * s21 + L * q2d**2 * c21 + g * sp.cos(q1)  # = N/m
    eq11 = (m * L**2 + J) * qdd + m * g * L * sp.sin(q) + tau
    eq13 = (m * (L * qd**2 + g * sp.cos(q)), -m * (L * qdd + g * sp.sin(q)))
    # Eq. 14 with the OCR's stray bracket removed: mu_k r m [(..)^2 + (..)^2]^0.5 sign(q').
    eq14 = (
        (m * L**2 + J) * qdd
        + m * g * L * sp.sin(q)
        + mu_k * r * m * sp.sqrt((L * qdd + g * sp.sin(q)) ** 2 + (L * qd**2 + g * sp.cos(q)) ** 2) * sp.sign(qd)
    )
    eq16 = m * (L * qd**2 + g * sp.cos(q))
    out = {"2": eq2, "3": eq3, "4": eq4, "6": eq6, "8_lhs": eq8_lhs, "8_rhs": eq8_rhs, "11": eq11,
           "13": eq13, "14": eq14, "16": eq16}
    return {key: (tuple(e.subs(R, r + delta) for e in v) if isinstance(v, tuple) else v.subs(R, r + delta))
            for key, v in out.items()}


# ---------------------------------------------------------------------------------
# Dimensional analysis (used to show which printed terms are inconsistent).
# ---------------------------------------------------------------------------------
_M, _L, _T = sp.symbols("M_ L_ T_", positive=True)  # base dimensions: mass, length, time
_FORCE = _M * _L / _T**2
DIMENSIONS = {m: _M, J: _M * _L**2, r: _L, R: _L, L: _L, g: _L / _T**2, q1: 1, q2: 1, q: 1, q1d: 1 / _T,
              q2d: 1 / _T, qd: 1 / _T, q1dd: 1 / _T**2, q2dd: 1 / _T**2, qdd: 1 / _T**2, Nc: _FORCE, F: _FORCE,
              tau: _FORCE * _L, mu_k: 1, mu_s: 1, s: 1, w: _L, d: _L, eta: _FORCE * _T / _L**2, k: 1,
              gamma: _FORCE * _L, tau_s: _FORCE * _L, rho: _L, delta: _L}


def term_dimensions(expr: sp.Expr, extra: Mapping[sp.Symbol, Any] | None = None) -> set[sp.Expr]:
    """The set of dimensions (monomials in M_, L_, T_) of the additive terms of ``expr``.

    A dimensionally consistent expression gives one element.  Arguments of sin, cos and
    sign must be (and here are) dimensionless and count as 1.
    """
    dims = {**DIMENSIONS, **(extra or {})}
    out = set()
    for term in sp.Add.make_args(sp.expand(expr)):
        term = term.replace(lambda e: isinstance(e, (sp.sin, sp.cos, sp.sign)), lambda e: sp.Integer(1))
        monomial = sp.powsimp(term.subs(dims))
        out.add(monomial.as_coeff_Mul()[1] if monomial.free_symbols else sp.Integer(1))
    return out


# ---------------------------------------------------------------------------------
# Numbers.
# ---------------------------------------------------------------------------------
PARAM_KEYS = ("m", "J", "r", "R", "L", "g", "mu_k", "mu_s", "gamma", "tau_s", "c", "k", "w", "d", "eta")


def params_from_case(case: Any) -> dict[str, float]:
    """The derivation's parameters (SI) from a `Case`; the journal diameter d is 2 r."""
    return params_from_case_values(
        m=case.mass, J=case.centroidal_inertia, r=case.journal_radius, R=case.bearing_radius, L=case.arm_length,
        g=case.gravity, mu_k=case.mu_kinetic, mu_s=case.mu_static, gamma=case.dahl_stiffness,
        tau_s=case.dahl_saturation_torque, c=case.viscous_coefficient, k=case.viscous_exponent,
        w=case.bearing_width, eta=case.lubricant_viscosity,
    )


def params_from_case_values(**values: float) -> dict[str, float]:
    """A parameter mapping from keyword values; missing model constants default to 0 (1 for k)."""
    p = {"mu_k": 0.0, "mu_s": 0.0, "gamma": 0.0, "tau_s": 1.0, "c": 0.0, "k": 1.0, "w": 1.0, "eta": 1.0}
    p.update(values)
    p.setdefault("d", 2.0 * p["r"])
    unknown = set(p) - set(PARAM_KEYS)
    if unknown:
        raise KeyError(f"unknown parameter(s) {sorted(unknown)}")
    return p


_STATE = {"sliding": (q1, q2, q1d, q2d, s), "rolling": (q1, q2, q2d), "one_angle": (q, qd, tau)}
_PARAMS = (m, J, r, R, L, g, mu_k, mu_s, gamma, tau_s, k, w, d, eta, delta)


@functools.lru_cache(maxsize=None)
def _compiled(key: str, modules: str):
    exprs, args = {
        "sliding": lambda: (solved("sliding"), _STATE["sliding"]),
        "rolling": lambda: (solved("rolling"), _STATE["rolling"]),
        "one_angle": lambda: (solved("one_angle"), _STATE["one_angle"]),
        "pin": lambda: (pin_reaction_expressions(), (q, qd, qdd)),
        "N16": lambda: ((normal_force_one_angle_expression(),), (q, qd)),
        "fc_residual": lambda: ((friction_circle_residual(),), (q, qd, qdd, rho)),
        "viscous_torque": lambda: ((viscous_torque_expression(),), (q, qd)),
        "dahl": lambda: ((dahl_rate_expression(),), (qd, tau)),
        "energy": lambda: ((kinetic_energy(), potential_energy()), (q1, q2, q1d, q2d)),
        "mass_matrix": lambda: (tuple(_two_angle()["mass_matrix"]), (q1, q2)),
    }[key]()
    return sp.lambdify((*args, *_PARAMS), list(exprs), modules=modules)


def _param_values(params: Mapping[str, float]) -> list[float]:
    """Values of `_PARAMS`; delta = R - r is formed here, once (exactly, for r < R < 2 r)."""
    return [params["R"] - params["r"] if sym is delta else params[str(sym)] for sym in _PARAMS]


def _call(key: str, state: tuple, params: Mapping[str, float], dps: int | None) -> tuple:
    pv = _param_values(params)
    if dps is None:
        return tuple(float(v) for v in _compiled(key, "math")(*map(float, state), *map(float, pv)))
    with mpmath.workdps(dps):
        return tuple(_compiled(key, "mpmath")(*map(mpmath.mpf, state), *map(mpmath.mpf, pv)))


def sliding(q1: float, q2: float, q1d: float, q2d: float, F_over_N_dir: float, params: Mapping[str, float],
            dps: int | None = None) -> tuple:
    """Eqs. 2-4 solved together: ``(q1'', q2'', N)`` with friction F = F_over_N_dir mu_k N on B along a2.

    Sliding: F_over_N_dir = -sign(slip) (Eq. 1); transition: +sign(F_required) (Eq. 9, corrected).
    """
    return _call("sliding", (q1, q2, q1d, q2d, F_over_N_dir), params, dps)


def rolling(q1: float, q2: float, q2d: float, params: Mapping[str, float], dps: int | None = None) -> tuple:
    """Eq. 6 and Eqs. 7-8: ``(q2'', N, F_required)``; q1' = -r q2'/(R - r) is implied."""
    return _call("rolling", (q1, q2, q2d), params, dps)


def one_angle(q: float, qd: float, tau: float, params: Mapping[str, float], dps: int | None = None) -> float:
    """Eq. 11: q'' of the pendulum about the fixed journal centre under a retarding torque tau."""
    return _call("one_angle", (q, qd, tau), params, dps)[0]


def pin_reaction(q: float, qd: float, qdd: float, params: Mapping[str, float], dps: int | None = None) -> tuple:
    """Eq. 13: ``(R_b1, R_b2)``, the resultant of gravity and inertia forces in b1, b2 components."""
    return _call("pin", (q, qd, qdd), params, dps)


def normal_force_one_angle(q: float, qd: float, params: Mapping[str, float], dps: int | None = None) -> float:
    """Eq. 16: N = m (L q'^2 + g cos q)."""
    return _call("N16", (q, qd), params, dps)[0]


def dahl_rate(qd: float, tau: float, params: Mapping[str, float], dps: int | None = None) -> float:
    """Eq. 12 (Dahl, exponent 2, sign-preserving): d tau / dt."""
    return _call("dahl", (qd, tau), params, dps)[0]


def viscous_torque(q: float, qd: float, params: Mapping[str, float], dps: int | None = None) -> float:
    """Eq. 15's friction torque with N from Eq. 16 (needs N > 0 unless k = 1)."""
    return _call("viscous_torque", (q, qd), params, dps)[0]


def viscous_coefficient(params: Mapping[str, float]) -> float:
    """Eq. 17: the k = 1 limit of Eq. 15, c = eta w d r R / (R - r)."""
    p = params
    return p["eta"] * p["w"] * p["d"] * p["r"] * p["R"] / (p["R"] - p["r"])


def friction_circle_radius(params: Mapping[str, float], kind: str = "paper") -> float:
    """Eq. 14's radius: ``"paper"`` mu_k r; ``"point_contact"`` r sin(atan mu_k) = mu_k r / sqrt(1 + mu_k^2)."""
    mu, rr = params["mu_k"], params["r"]
    return {"paper": mu * rr, "point_contact": rr * mu / math.sqrt(1.0 + mu * mu)}[kind]


def friction_circle(q: float, qd: float, params: Mapping[str, float], radius: float | None = None,
                    dps: int = 50):
    """Eq. 14 solved for q'' in mpmath at ``dps`` digits; ``radius`` defaults to the paper's mu_k r.

    With I = m L^2 + J, G = m g L sin q, k = rho m, P = L q'^2 + g cos q, Eq. 14 reads
    I a + G = -sign(q') k sqrt((L a + g sin q)^2 + P^2).  Its residual increases strictly in a
    (slope >= I - k L), so the root is unique while k L < I, i.e. rho m L < m L^2 + J; it is the
    root of the squared (quadratic) equation on which I a + G has the sign of -q'.  Otherwise
    (the mass centre inside the friction circle, rho > L + J/(m L)) Eq. 14 has no root or two
    at some states, a Painleve-type paradox of the model: ValueError.
    """
    rad = friction_circle_radius(params) if radius is None else radius
    with mpmath.workdps(dps):
        mp = {key: mpmath.mpf(params[key]) for key in ("m", "J", "L", "g")}
        qm, qdm, kk = mpmath.mpf(q), mpmath.mpf(qd), mpmath.mpf(rad) * mp["m"]
        I = mp["m"] * mp["L"] ** 2 + mp["J"]
        if not kk * mp["L"] < I:
            raise ValueError(f"Eq. 14 is not uniquely solvable: rho m L = {float(kk * mp['L']):.6g} >= "
                             f"m L^2 + J = {float(I):.6g}")
        G = mp["m"] * mp["g"] * mp["L"] * mpmath.sin(qm)
        gs = mp["g"] * mpmath.sin(qm)
        P = mp["L"] * qdm**2 + mp["g"] * mpmath.cos(qm)
        sgn = mpmath.sign(qdm)
        if sgn == 0:
            return -G / I
        a2 = I**2 - kk**2 * mp["L"] ** 2
        a1 = 2 * I * G - 2 * kk**2 * mp["L"] * gs
        a0 = G**2 - kk**2 * (gs**2 + P**2)
        disc = mpmath.sqrt(a1**2 - 4 * a2 * a0)
        roots = [(-a1 + disc) / (2 * a2), (-a1 - disc) / (2 * a2)]
        residual = lambda a: I * a + G + sgn * kk * mpmath.sqrt((mp["L"] * a + gs) ** 2 + P**2)  # noqa: E731
        return min(roots, key=lambda a: abs(residual(a)))


def energy(q1: float, q2: float, q1d: float, q2d: float, params: Mapping[str, float], dps: int | None = None) -> tuple:
    """``(T, V)`` of the two-angle model."""
    return _call("energy", (q1, q2, q1d, q2d), params, dps)


def rolling_entry(q1: float, q2: float, q1d: float, q2d: float, params: Mapping[str, float],
                  dps: int = 50) -> tuple:
    """Remove a leftover slip by a tangential impulse P a2 at C (the reference's choice on entering rolling).

    The impulse changes the generalized momenta by P w, w = (R - r, r) (the partial velocities of C
    along a2), so u+ = u + P M^-1 w with P = -(w . u) / (w M^-1 w): the M-orthogonal projection onto
    (R - r) q1' + r q2' = 0, the smallest kinetic-energy change that satisfies it.  Returns
    ``(q1'+, q2'+, P, energy_lost)`` in mpmath, energy_lost = (w . u)^2 / (2 w M^-1 w) >= 0.
    """
    pv = _param_values(params)
    with mpmath.workdps(dps):
        M = mpmath.matrix(2, 2)
        vals = _compiled("mass_matrix", "mpmath")(mpmath.mpf(q1), mpmath.mpf(q2), *map(mpmath.mpf, pv))
        for i, v in enumerate(vals):
            M[i // 2, i % 2] = v
        wv = mpmath.matrix([mpmath.mpf(params["R"]) - mpmath.mpf(params["r"]), mpmath.mpf(params["r"])])
        Mi_w = mpmath.lu_solve(M, wv)
        wMw = wv[0] * Mi_w[0] + wv[1] * Mi_w[1]
        slip = wv[0] * mpmath.mpf(q1d) + wv[1] * mpmath.mpf(q2d)
        P = -slip / wMw
        return q1d + P * Mi_w[0], q2d + P * Mi_w[1], P, slip**2 / (2 * wMw)


# ---------------------------------------------------------------------------------
# Round-off scale for comparing an implementation with the derivation.
# ---------------------------------------------------------------------------------
def _abs_bound(expr: sp.Expr) -> sp.Expr:
    """Running-error majorant of an expression: every sum becomes a sum of magnitudes.

    sin and cos are bounded by 1 (this also covers the round-off of their arguments), a
    divisor keeps its value (here it is a single well-conditioned quantity, e.g. R - r), and
    the clearance delta = R - r is one quantity (floating point forms R - r exactly when
    r < R < 2r, Sterbenz's lemma).
    """
    def walk(e):
        if e.is_Add:
            return sp.Add(*[walk(a) for a in e.args])
        if e.is_Mul:
            return sp.Mul(*[walk(a) for a in e.args])
        if e.is_Pow:
            if e.exp.is_number and e.exp < 0:
                return sp.Abs(e.base) ** e.exp
            return walk(e.base) ** e.exp
        if isinstance(e, (sp.sin, sp.cos)):
            return sp.Integer(1)
        if isinstance(e, sp.sign):
            return sp.Integer(1)
        return sp.Abs(e)

    return walk(sp.expand(expr))


@functools.lru_cache(maxsize=None)
def _bound_system(name: str):
    A, b, xs = linear_system(name)
    absA = A.applyfunc(_abs_bound)
    absb = b.applyfunc(_abs_bound)
    args = (*_STATE[name], *_PARAMS)
    return (sp.lambdify(args, A, modules="mpmath"), sp.lambdify(args, absA, modules="mpmath"),
            sp.lambdify(args, absb, modules="mpmath"))


def roundoff_scale(name: str, state: tuple, params: Mapping[str, float], dps: int = 50) -> list:
    """Skeel's componentwise bound S = |A^-1| (|A| |x| + |b|) of the system ``A x = b``.

    A computation of x whose every operation is correctly rounded to unit round-off u
    (and that sums the same terms) is in error by at most ~ (number of operations) u S_i in
    component i, however much cancellation the component suffers.  ``|A|`` and ``|b|`` are
    the running-error majorants of :func:`_abs_bound`.
    """
    fA, fabsA, fabsb = _bound_system(name)
    pv = _param_values(params)
    with mpmath.workdps(dps):
        args = [mpmath.mpf(v) for v in (*state, *pv)]
        A = mpmath.matrix(fA(*args).tolist())
        absA = mpmath.matrix(fabsA(*args).tolist())
        absb = mpmath.matrix(fabsb(*args).tolist())
        x = mpmath.lu_solve(A, mpmath.matrix([[v] for v in _solve_b(name, args)]))
        Ainv = A**-1
        n = A.rows
        absx = mpmath.matrix([[abs(x[i])] for i in range(n)])
        rhs = absA * absx + absb
        return [sum(abs(Ainv[i, j]) * rhs[j] for j in range(n)) for i in range(n)]


@functools.lru_cache(maxsize=None)
def _b_function(name: str):
    A, b, xs = linear_system(name)
    return sp.lambdify((*_STATE[name], *_PARAMS), b, modules="mpmath")


def _solve_b(name: str, args: list) -> list:
    return [v for v in _b_function(name)(*args)]
