"""Exudyn adapters: the pendulum as one planar rigid body on Exudyn's native sphere-in-hollow-sphere contact.

(One module for both Exudyn engines, and so a long one: they share the case-to-Exudyn mapping, the
model and the solve, which are written once.)

Model (written against Exudyn 1.13.6; names changed in 1.12: ``mass``/``inertia`` replace
``physicsMass``/``physicsInertia``, ``simulationSettings.solution`` replaces ``solutionSettings``;
`_legacy_names` maps them back for older versions, e.g. 1.11.0 in ``bearing-crosscheck engine-matrix``):

* ``NodeRigidBody2D`` at the mass centre B*, coordinates (x, y, theta) in the bearing frame
  (origin O, y up) with zero reference coordinates, so the coordinates are the positions;
  theta = q2 because the journal centre O' is the body-fixed point (0, L) (Fig. 1);
* ``ObjectRigidBody2D`` with ``mass`` m = weight / g and centroidal ``inertia`` J;
* gravity as ``LoadMassProportional`` (0, -g);
* ``ObjectContactSphereSphere`` between the journal (sphere 0, radius r, centre O') and the
  bearing (hollow sphere 1, radius R, centre O): an exact circle-in-circle contact while both
  centres stay in one plane.  Normal force k delta + d delta' (delta = penetration), friction
  mu N along -v/|v|, regularized to mu N v / v_reg for |v| < v_reg (``frictionProportionalZone``);
  its data node holds (gap, |v_t|, impact velocity, plastic overlap);
* implicit generalized-alpha with the step ``dt``; native sensors store the body state and the
  contact force after every step, and the run is resampled onto the output grid (exact where a
  step ends on it; Exudyn shortens steps where Newton fails at a stick-slip switch, after which
  its step ends can lie off the grid).  The contact fraction of a sample is the share of the steps
  ending in it with N > 0 (`_contact_fraction`).

Outputs: q1 = atan2(x_O', -y_O') (like q2, from the downward vertical), q1' = v_O' . a2 / |OO'|
with a2 = (cos q1, sin q1), slip = v_O' . a2 + r q2' (the velocity of the journal's material point
at C, Eq. 5), N = -F . a1 with F the contact force on the journal and a1 = (sin q1, -cos q1).
``phase`` is ``rolling`` where |slip| < v_reg: there the regularized friction mu N |slip| / v_reg
stays below its sliding value mu N, i.e. the contact holds the tangential force the motion needs.
v_reg is a regularization width, not the reference's eps1 (Eq. 5, a detection band inside which
the exact model holds up to mu_s N with zero slip): inside v_reg a held load needing |F| < mu N
has to creep at (|F| / (mu N)) v_reg, so the default v_reg is derived from how far a held load
may creep (``friction_zone`` in `_ExudynEngine.default_settings`), 0.01 eps_roll.

Two engines:

* ``exudyn`` (:class:`ExudynHollowSphere`): one friction coefficient, the case aligned to mu_s = mu_k.
* ``exudyn-stiction`` (:class:`ExudynStiction`): mu_s and mu_k.  Chosen by measurement
  (tests/benchmarks/README.md): after every step a Python post-step function sets the native
  contact's ``dynamicFriction`` to mu_s if the step ended with |v_t| < v_reg (read from the
  contact's own data node), else to mu_k (``friction_model = "switch"``, the default; |F|/N
  reaches mu_s while sticking, mu_k while sliding).  The switch is no stiction: it only makes the
  regularized law steeper below v_reg (F = mu_s N v / v_reg), so a load within mu_s N still
  creeps, at (|F| / (mu_s N)) v_reg (`regularized_friction` in its capabilities).  Exudyn's
  rigid-body contacts (SphereSphere, SphereTorus, SphereTriangle, CurveCircles) have only
  ``dynamicFriction`` and ``frictionProportionalZone``.  ``friction_model = "bristle"`` holds a
  load: a stick spring on the integrated slip (see `_bristle`), in a Python user function; about
  8x slower (paper case, 15 s: 21 s against 2.7 s), and not the default because it does not pass
  the paper case (`ExudynStiction.default_settings`).  Exudyn calls the post-step function once per accepted step and at t = 0,
  as its sensors record.
"""

from __future__ import annotations

import math
import platform
import time
from dataclasses import replace
from functools import lru_cache
from typing import Any, Callable, Mapping

import numpy as np

from analytic.case import Case
from analytic.errors import CaseError, SimulationError
from analytic.trajectory import Trajectory

from .base import Capabilities, Progress, Requires, engine_meta, prepare_run, resolve_settings

_STEPS_PER_PERIOD = 40  # of the contact-angle oscillation (see default_settings)
_DT_UNIT = 1e-4  # the default dt divides the default sampling step, 1e-4 s
#: Exudyn's own defaults where it has one: ObjectContactSphereSphere's frictionProportionalZone
#: 1e-3 m/s and contactDamping 0, timeIntegration.discontinuous.ignoreMaxIterations true.
#: contactStiffness has none (0: no contact), so a stock run keeps the adapter's.
_STOCK = {"friction_zone": 1e-3, "damping_ratio": 0.0, "discontinuous_ignore_max_iterations": True}
AfterStep = Callable[[Any, float], None]  # (mbs, t) after every step
Record = dict[str, list]  # per step, from a Python friction law: "stick" flags, "friction" force (N)


@lru_cache(maxsize=1)
def _exudyn():
    """(exudyn, exudyn.itemInterface), imported on first use: loading this adapter does not need Exudyn."""
    import exudyn
    from exudyn import itemInterface

    return exudyn, itemInterface


@lru_cache(maxsize=1)
def _legacy_names() -> bool:
    """Exudyn before 1.12 (e.g. 1.11.0) has the older names: ``physicsMass``/``physicsInertia`` on
    ObjectRigidBody2D, ``SimulationSettings.solutionSettings`` with ``writeSolutionToFile`` and
    ``sensorsWritePeriod``, ``displayGlobalTimers`` for ``show.globalTimers`` (found by feature, not by
    version string)."""
    return "mass" not in vars(_exudyn()[1].ObjectRigidBody2D())


def _initial_normal_force(case: Case, mu_s: float, mu_k: float) -> tuple[float, float, bool, float]:
    """(N, slip, stuck, F) of the rigid contact at the initial state, from Newton-Euler for B (not the paper's Eq. 4).

    Unknowns a_B* (2), q2'' and N: m a_B* = -N a1 + F a2 + m g, J q2'' = (B*C x (-N a1 + F a2)).z,
    and O' stays on the circle |OO'| = R - r.  At zero slip the contact starts stuck if the friction
    that rolling needs (F a fifth unknown, the slip acceleration (a_O' . a2 + r q2'') zero, Eq. 8) is
    at most mu_s N, as the exact model starts (static-hold: N = m g cos q1 = 44.05 N); otherwise it
    slides, F = -mu_k N sign(slip), the sign at zero slip that of the slip acceleration without
    friction (the friction opposes the impending slip, Eq. 9).  F is the friction force on the journal
    along a2.
    """
    q1, q2, q1d, q2d = case.q1_initial, case.q2_initial, case.q1dot_initial, case.q2dot_initial
    r, c = case.journal_radius, case.clearance
    a1 = np.array([math.sin(q1), -math.cos(q1)])
    a2 = np.array([math.cos(q1), math.sin(q1)])
    arm = case.arm_length * np.array([-math.sin(q2), math.cos(q2)])  # B* -> O'
    perp = np.array([-arm[1], arm[0]])  # z x arm
    lever = arm + r * a1  # B* -> C
    slip = c * q1d + r * q2d
    dynamics = np.array([
        [case.mass, 0.0, 0.0],
        [0.0, case.mass, 0.0],
        [0.0, 0.0, case.centroidal_inertia],
    ])
    load = np.array([0.0, -case.weight, 0.0])

    def per_unit(f: np.ndarray) -> np.ndarray:
        """The generalized force of the contact force f on the journal (per unit of its magnitude)."""
        return np.array([f[0], f[1], lever[0] * f[1] - lever[1] * f[0]])

    normal_row = [a1[0], a1[1], perp @ a1]
    normal_rhs = q2d**2 * (arm @ a1) - c * q1d**2

    def solve(friction: float) -> np.ndarray:
        A = np.zeros((4, 4))
        A[:3, :3], A[:3, 3], A[3, :3] = dynamics, -per_unit(-a1 + friction * a2), normal_row
        return np.linalg.solve(A, [*load, normal_rhs])

    if slip == 0.0:
        A = np.zeros((5, 5))  # rolling: unknowns a_B* (2), q2'', N, F
        A[:3, :3], A[:3, 3], A[:3, 4] = dynamics, -per_unit(-a1), -per_unit(a2)
        A[3, :3] = normal_row
        A[4, :3] = [a2[0], a2[1], perp @ a2 + r]  # slip acceleration zero
        x = np.linalg.solve(A, [*load, normal_rhs, q2d**2 * (arm @ a2)])
        if abs(x[4]) <= mu_s * x[3]:
            return float(x[3]), slip, True, float(x[4])
        x = solve(0.0)
        direction = np.sign((x[:2] + x[2] * perp - q2d**2 * arm) @ a2 + r * x[2])
    else:
        direction = np.sign(slip)
    n = float(solve(-mu_k * direction)[3])
    return n, slip, False, -mu_k * n * float(direction)


#: What a held load may creep (`_friction_zone`): the swing-end requirement on a held angle (0.1 deg)
#: over the longest hold the suite asks for (long-run: at rest from 41 s to its end at 60 s).
_HOLD_DRIFT, _HOLD_TIME = math.radians(0.1), 19.0


def _friction_zone(case: Case) -> float:
    """The regularization width v_reg whose creep keeps a held load within _HOLD_DRIFT over _HOLD_TIME:
    q2 drifts at about v_reg / r (`_ExudynEngine.default_settings`), so v_reg <= dA r / T, rounded down
    to a power of ten times eps_roll (0.01 eps_roll = 1.27e-6 m/s in the paper case)."""
    bound = _HOLD_DRIFT * case.journal_radius / _HOLD_TIME
    return case.eps_roll * 10.0 ** math.floor(math.log10(bound / case.eps_roll) + 1e-9)


def _peak_load(case: Case) -> float:
    """The load at the bottom of the first swing, m g (1 + 2 (m L^2 / (m L^2 + J)) (1 - cos A0)) (N;
    68.2 N in the paper case), as the metrics' N tolerance writes it."""
    share = case.mass * case.arm_length**2 / case.pivot_inertia
    return case.weight * (1.0 + 2.0 * share * (1.0 - math.cos(case.q2_initial)))


class _ExudynEngine:
    """The shared model and solve; subclasses choose the friction law."""

    name = ""
    description = ""
    capabilities: Capabilities
    requires = Requires("exudyn")
    setting_units = {"contact_stiffness": "N/m", "damping_ratio": "", "friction_zone": "m/s", "spectral_radius": "",
                     "bristle_stiffness": "N/m", "bristle_damping": "N*s/m"}
    zero_means = {"damping_ratio": "an undamped contact"}

    def versions(self) -> dict[str, str]:
        return {"exudyn": _exudyn()[0].config.Version(), "numpy": np.__version__, "python": platform.python_version()}

    def default_settings(self, case: Case) -> dict[str, Any]:
        """The expert settings, derived from the case (SI; study: tests/benchmarks/README.md, "Exudyn").

        * ``preset``: ``"expert"`` (these), or ``"stock"`` (`presets`).
        * ``contact_stiffness`` k = 1000 N_peak / (R - r), N_peak the load at the bottom of the first
          swing (`_peak_load`; 1.34e9 N/m = 1534 m g / (R - r) in the paper case): the depth under
          N_peak is 1e-3 of the clearance, so q1's pendulum length R - r + N / k grows by at most
          0.1 % and f1 falls by at most 0.05 %, a tenth of the 0.5 % the q1-frequency tolerance
          allots to contact compliance.  Implicit generalized-alpha does not have to resolve the
          normal vibration (sqrt(k / m) / (2 pi) = 2.7 kHz, omega dt = 1.7): from 10 to 10 000
          m g / (R - r) a run costs the same.  Softer contacts damp the chatter within each sliding
          stretch and lower f1 (100 m g / (R - r): -0.8 %; 30: -2.2 %, outside the tolerance).  At
          least 10 m g / (R - r) (static depth 1/10 of the clearance), else a one-line error;
        * ``damping_ratio``: the contact damping as a fraction of critical, d = zeta 2 sqrt(k m),
          with the journal's effective mass along the normal, m with the arm along the normal (mid
          swing; 0.73 m at the 45 deg release); a ratio, so that it stays what it says whatever k.
          Critical, 1: the start-up transient (the journal starts at the reference's N(0) = 8.0 N,
          not exactly the engine's) rings least; 0.3 to 2 give the same verdicts, at 0.1 the
          contact is lost in it, and undamped (0, Exudyn's default) the normal vibration rings on
          (N above 4 f1: 0.8-1.0 N RMS over the reference's in 15 s);
        * ``friction_zone`` v_reg (`_friction_zone`): a regularization width, not the paper's eps1
          (eps1 is the reference's detection band for rolling, inside which the exact model holds up
          to mu_s N with zero slip).  Below v_reg friction is mu N v / v_reg, so a load that needs
          |F| < mu N is held only by creeping at (|F| / (mu N)) v_reg <= v_reg.  A held pendulum
          creeps quasi-statically along its equilibria (r sin q1 = L sin q2), slip = (R - r) q1' +
          r q2' = (R - r + r^2 / L) q1' and q2' = (r / L) q1', so q2 drifts at
          slip / (r + (R - r) L / r) ~ v_reg / r.  The project's tolerance on a held angle is the
          swing-end requirement dA = 0.1 deg; the longest hold the suite asks for is long-run's,
          19 s (rest from 41 s to 60 s).  So v_reg <= dA r / 19 s = 0.018 eps_roll = 2.3e-6 m/s,
          rounded down to a power of ten times eps_roll: 0.01 eps_roll = 1.27e-6 m/s (drift at most
          0.054 deg in 19 s).  It is also the smallest decade that converges at the default step:
          at 0.001 eps_roll Newton fails within 7 ms of the paper case.  Measured (static-hold, 5 s,
          against the aligned reference): exudyn passes every metric (final angle error -0.011 deg,
          q2_max_error 0.012 deg), where at v_reg = eps_roll it failed 13 (final angle -0.33 deg, the
          journal creeping to the bottom); on the paper case (15 s) every metric still passes, the
          rolling creep (median) 8.7e-7 m/s against 8.4e-5 m/s, at the same cost (best of 3:
          exudyn 1.87 s against 1.78 s, 2 % more steps).  It is also the rolling threshold of
          ``phase`` (where the regularized friction is below mu N, the contact holds the force the
          motion needs);
        * ``dt``: the sliding journal's contact angle oscillates at
          f1 = sqrt(g / ((R - r) (1 - m L^2 / (m L^2 + J)))) / (2 pi) (q1 as a pendulum of length
          R - r with q2 free; 236 Hz for the paper case); dt is the largest 1e-4 s / n not above
          1 / (40 f1), 1e-4 s for the paper case.  What limits the step is generalized-alpha's
          period error, not the sampling (the sensors record every step; a 236 Hz signal does not
          alias at 2.5 kHz or more): at omega1 dt its frequency error is about -(omega1 dt)^2 / 12,
          -0.18 / -0.73 / -2.8 % at 1e-4 / 2e-4 / 4e-4 s (spectral radius 0.9, from its
          amplification matrix), measured on q1's sliding frequency -0.23 / -0.87 / -3.26 % (the
          rest, ~-0.04 %, is the contact compliance above): 1e-4 s keeps f1 within 0.3 % of the
          reference's (5e-5 s: 0.09 % for twice the cost, 4e-4 s: outside the 2 % tolerance);
        * ``spectral_radius`` of generalized-alpha: 0.9, Exudyn's default (light numerical damping;
          0.5 to 1.0 move no verdict);
        * ``discontinuous_ignore_max_iterations`` (Exudyn's timeIntegration.discontinuous.
          ignoreMaxIterations): false, a step whose contact-state iteration has not converged
          within its 5 iterations is not accepted but taken again shorter (adaptive step), as one
          where Newton fails.  Exudyn's default, true, accepts it: at the stiff contact the friction
          state of a stick entry can alternate from iteration to iteration, rarely and depending on
          the last bits (exudyn on the paper case as `analytic.case.PAPER_SI` builds it, t = 3.097 s:
          error 37 and 4.3 N in turn against the goal of 1 N; the case file's, 1 ulp apart, meets
          none in 15 s), and the step accepted after the fifth kicks the journal off the wall
          (N = -5.6 N: the contact lost for a sample).
        """
        m, c = case.mass, case.clearance
        f1 = math.sqrt(case.gravity / (c * (1.0 - m * case.arm_length**2 / case.pivot_inertia))) / (2.0 * math.pi)
        return {
            "preset": "expert",
            "dt": _DT_UNIT / math.ceil(_DT_UNIT * _STEPS_PER_PERIOD * f1 - 1e-9),
            "contact_stiffness": 1000.0 * _peak_load(case) / c,
            "damping_ratio": 1.0,
            "friction_zone": _friction_zone(case),
            "spectral_radius": 0.9,
            "discontinuous_ignore_max_iterations": False,
        }

    def presets(self, case: Case) -> dict[str, dict[str, Any]]:
        """``expert`` (the defaults) and ``stock``: Exudyn's own defaults where it has one
        (`_STOCK`: frictionProportionalZone 1e-3 m/s, contactDamping 0, unconverged contact
        iterations accepted), the adapter's stiffness (Exudyn has none) and step.  Generalized-alpha's
        spectral radius 0.9, modified Newton and the contact iteration's tolerance (1) and count (5)
        are Exudyn's defaults in both; the minimum step stays 1e-3 dt (Exudyn's 1e-8 s only decides
        how long a failing run crawls on)."""
        return {"expert": {}, "stock": dict(_STOCK)}

    def check_settings(self, case: Case, settings: Mapping[str, Any]) -> None:
        if not settings["spectral_radius"] <= 1.0:
            raise CaseError(f"engines.{self.name}.spectral_radius", f"must lie in (0, 1], got {settings['spectral_radius']!r}")
        least = 10 * case.weight / case.clearance  # the weight sinks the journal 1/10 of the clearance
        if settings["contact_stiffness"] < least * (1 - 1e-9):  # 10 m g / (R - r) itself passes, however rounded
            sink = case.weight / settings["contact_stiffness"] / case.clearance
            raise CaseError(f"engines.{self.name}.contact_stiffness", f"{settings['contact_stiffness']:g} N/m lets the journal sink {sink:.2g} clearances "
                            f"under its weight; use at least 10 m g / (R - r) = {least:.9g} N/m")

    def aligned_case(self, case: Case) -> Case:
        return case

    def alignment_notes(self, case: Case, **overrides: Any) -> list[str]:
        return [
            "penalty contact with regularized Coulomb friction: below the slip speed friction_zone friction is "
            "proportional to the slip, so a rolling contact creeps (|slip| < friction_zone), and eps_slip and the "
            "transition phase have no counterpart; samples are rolling or sliding"
        ]

    def _friction_coefficients(self, case: Case) -> tuple[float, float]:
        """(mu_s, mu_k) as the engine represents them."""
        return case.mu_kinetic, case.mu_kinetic

    def aligned_parameters(self, case: Case, settings: Mapping[str, Any] | None = None) -> dict[str, float]:
        """The case as Exudyn sees it: every case -> engine conversion is written here, once."""
        s = resolve_settings(self, case) if settings is None else settings
        mu_s, mu_k = self._friction_coefficients(case)
        n0, slip0, stuck0, f0 = _initial_normal_force(case, mu_s, mu_k)
        k, zone = float(s["contact_stiffness"]), float(s["friction_zone"])
        return {
            "mass": case.mass,  # ObjectRigidBody2D.mass = weight / g, kg
            "inertia": case.centroidal_inertia,  # ObjectRigidBody2D.inertia about B*, kg m^2
            "journal_local_y": case.arm_length,  # MarkerBodyRigid at the body point (0, L): O'
            "gravity_y": -case.gravity,  # LoadMassProportional.loadVector[1], m/s^2
            "sphere0_radius": case.journal_radius,  # spheresRadii[0], m
            "sphere1_radius": case.bearing_radius,  # spheresRadii[1] (isHollowSphere1=True), m
            "mu_static": mu_s,
            "mu_kinetic": mu_k,
            "dynamicFriction": mu_s if stuck0 or 0.0 < abs(slip0) < zone else mu_k,  # at t = 0 (the switch's rule)
            "contactStiffness": k,
            "contactDamping": float(s["damping_ratio"]) * 2.0 * math.sqrt(k * case.mass),
            "frictionProportionalZone": zone,
            "initial_normal_force": n0,
            "initial_penetration": n0 / k,  # pre-load: O' starts at R - r + N0 / k from O
            "initial_slip": slip0,
            "initial_stuck": float(stuck0),
            "initial_friction": f0,  # N, along a2 (the bristle's initial deflection carries it where stuck)  # 1: the start solved rolling (the friction it needs within mu_s N)
            "static_penetration_over_clearance": case.weight / k / case.clearance,
            "dt": float(s["dt"]),
        }

    def _friction_law(self, mbs: Any, ids: dict[str, Any], case: Case, p: Mapping[str, float], settings: Mapping[str, Any]) -> tuple[AfterStep | None, Record | None]:
        """A function run after every step, and what it records (None: the native friction, sticking where |slip| < v_reg)."""
        return None, None

    def simulate(self, case: Case, t_end: float = 15.0, sample_dt: float = 1e-4, progress: Progress | None = None, **overrides: Any) -> Trajectory:
        """Run Exudyn from the case's initial state and sample every `sample_dt` (a whole multiple of dt)."""
        settings, grid, dt, per_sample = prepare_run(self, case, t_end, sample_dt, overrides)
        p = self.aligned_parameters(case, settings)
        wall0 = time.perf_counter()
        mbs, ids = _build(case, p)
        after_step, record = self._friction_law(mbs, ids, case, p, settings)
        _set_post_step(mbs, [h for h in (after_step, _progress_hook(progress, t_end)) if h is not None])
        mbs.Assemble()
        _solve(self.name, mbs, settings, float(grid[-1]), per_sample * (grid.size - 1))
        out = _sampled(self.name, case, mbs, ids, record, grid, dt, p["frictionProportionalZone"])
        it = mbs.sys["dynamicSolver"].it
        meta = engine_meta(self, case, settings, time.perf_counter() - wall0, t_end, sample_dt, out.phase, grid)
        meta.update(stick_threshold=p["frictionProportionalZone"], exudyn_steps=int(it.currentStepIndex),
                    exudyn_newton_iterations=int(it.newtonStepsCount))
        lost = np.flatnonzero(out.normal_force <= 0.0)
        if lost.size:
            meta["events"] = sorted(meta["events"] + [{"t": float(grid[lost[0]]), "kind": "contact_lost"}], key=lambda e: e["t"])
            meta["message"] = f"reached t_end; contact lost (N = 0) first at t = {grid[lost[0]]:.6g} s"
        return out.with_meta(**meta)


def _sampled(name: str, case: Case, mbs: Any, ids: dict[str, Any], record: Record | None, grid: np.ndarray, dt: float, zone: float) -> Trajectory:
    """The sensors' per-step record on the output grid, with the phase (|slip| < zone, or the recorded mode)."""
    q, v, f = (mbs.GetSensorStoredData(ids[k]) for k in ("s_q", "s_v", "s_f"))
    finite = np.isfinite(q).all(1) & np.isfinite(v).all(1) & np.isfinite(f).all(1)
    if not finite.all():
        raise SimulationError(f"{name}: non-finite state at t = {q[np.argmin(finite), 0]:.6g} s (step {dt:g} s too large?)")
    t_steps = q[:, 0].copy()
    t_steps[-1] = grid[-1]  # the last step ends at endTime; the sensor time carries round-off
    *channels, friction = _outputs(case, q[:, 1:], v[:, 1:], f[:, 1:3])
    if record is not None:
        friction = friction + np.array(record["friction"])
    power = friction * channels[-1]  # W' = F slip
    work = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(t_steps))])
    out = Trajectory(t_steps, *channels, np.full(t_steps.size, "sliding"),  # one segment: interpolate throughout
                     friction_torque=case.journal_radius * friction, friction_work=work).resample(grid)
    out = replace(out, contact_fraction=_contact_fraction(t_steps, channels[4] > 0.0, grid))
    if record is None:
        stick = np.abs(out.slip) < zone
    else:  # the mode of the nearest step end
        stick = np.array(record["stick"], dtype=bool)[np.clip(np.searchsorted(t_steps, grid - 0.5 * dt), 0, t_steps.size - 1)]
    return replace(out, phase=np.where(stick, "rolling", "sliding"))


def _contact_fraction(t_steps: np.ndarray, contact: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """Per sample, the share of the steps that ended in it (after the previous sample) with the contact
    closed (N > 0); a sample no step ended in takes the step that spans it."""
    ends = np.searchsorted(t_steps, grid + 1e-9 * (grid[1] - grid[0] if grid.size > 1 else 1.0), side="right")
    starts = np.concatenate([[0], ends[:-1]])
    counts = np.concatenate([[0], np.cumsum(contact.astype(float))])
    spans = np.maximum(ends - starts, 0)
    fraction = np.divide(counts[ends] - counts[starts], spans, out=np.zeros(grid.size), where=spans > 0)
    inside = np.clip(ends, 0, contact.size - 1)
    return np.where(spans > 0, fraction, contact[inside].astype(float))


def _solve(name: str, mbs: Any, settings: Mapping[str, Any], t_end: float, steps: int) -> None:
    """Generalized-alpha with modified Newton, quiet, no files; a failure is one SimulationError line."""
    exu = _exudyn()[0]
    sim = exu.SimulationSettings()
    ti = sim.timeIntegration
    ti.endTime, ti.numberOfSteps, ti.verboseMode = t_end, steps, 0
    ti.newton.useModifiedNewton = True
    ti.minimumStepSize = 1e-3 * settings["dt"]  # give up instead of creeping on where Newton cannot converge
    ti.generalizedAlpha.spectralRadius = float(settings["spectral_radius"])
    ti.discontinuous.ignoreMaxIterations = bool(settings["discontinuous_ignore_max_iterations"])
    if _legacy_names():
        sim.solutionSettings.writeSolutionToFile = False
        sim.solutionSettings.sensorsWritePeriod = 0.0
        sim.displayGlobalTimers = False
    else:
        sim.solution.file.write = False
        sim.solution.sensors.writePeriod = 0.0  # every step
        sim.show.globalTimers = False
    console, exu.config.printToConsole = exu.config.printToConsole, False
    try:
        exu.SolveDynamic(mbs, sim)  # returns True or raises (exudyn.SolverError when Newton fails)
    except (RuntimeError, ValueError, ArithmeticError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        at = mbs.sys["dynamicSolver"].it.currentTime
        raise SimulationError(f"{name}: Exudyn stopped at t = {at:.6g} s: {first} (settings too stiff for the step {settings['dt']:g} s?)") from None
    finally:
        exu.config.printToConsole = console


def _build(case: Case, p: Mapping[str, float]) -> tuple[Any, dict[str, Any]]:
    """The Exudyn system at the initial state, the journal pre-loaded at its penetration N0 / k."""
    q1, q2, q1d, q2d = case.q1_initial, case.q2_initial, case.q1dot_initial, case.q2dot_initial
    L = case.arm_length
    journal = (case.clearance + p["initial_penetration"]) * np.array([math.sin(q1), -math.cos(q1)])
    v_journal = case.clearance * q1d * np.array([math.cos(q1), math.sin(q1)])
    centre = journal + L * np.array([math.sin(q2), -math.cos(q2)])
    v_centre = v_journal + L * q2d * np.array([math.cos(q2), math.sin(q2)])
    exu, ei = _exudyn()
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    ids: dict[str, Any] = {"system_container": sc}
    ground = mbs.AddObject(ei.ObjectGround())
    node = mbs.AddNode(ei.NodeRigidBody2D(
        referenceCoordinates=[0.0, 0.0, 0.0],
        initialCoordinates=[centre[0], centre[1], q2],
        initialVelocities=[v_centre[0], v_centre[1], q2d],
    ))
    inertia = {"physicsMass": p["mass"], "physicsInertia": p["inertia"]} if _legacy_names() else {"mass": p["mass"], "inertia": p["inertia"]}
    body = mbs.AddObject(ei.ObjectRigidBody2D(nodeNumber=node, **inertia))
    ids["m_journal"] = mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=body, localPosition=[0.0, p["journal_local_y"], 0.0]))
    ids["m_bearing"] = mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=ground, localPosition=[0.0, 0.0, 0.0]))
    mass_marker = mbs.AddMarker(ei.MarkerBodyMass(bodyNumber=body))
    mbs.AddLoad(ei.LoadMassProportional(markerNumber=mass_marker, loadVector=[0.0, p["gravity_y"], 0.0]))
    # data: gap, |tangential velocity|, impact velocity, plastic overlap (ObjectContactSphereSphere)
    ids["data"] = mbs.AddNode(ei.NodeGenericData(initialCoordinates=[-p["initial_penetration"], abs(p["initial_slip"]), 0.0, 0.0], numberOfDataCoordinates=4))
    ids["contact"] = mbs.AddObject(ei.ObjectContactSphereSphere(
        markerNumbers=[ids["m_journal"], ids["m_bearing"]], nodeNumber=ids["data"],
        spheresRadii=[p["sphere0_radius"], p["sphere1_radius"]], isHollowSphere1=True,
        dynamicFriction=p["dynamicFriction"], frictionProportionalZone=p["frictionProportionalZone"],
        contactStiffness=p["contactStiffness"], contactDamping=p["contactDamping"],
    ))
    sensor = dict(storeInternal=True, writeToFile=False)
    ids["s_q"] = mbs.AddSensor(ei.SensorNode(nodeNumber=node, outputVariableType=exu.OutputVariableType.Coordinates, **sensor))
    ids["s_v"] = mbs.AddSensor(ei.SensorNode(nodeNumber=node, outputVariableType=exu.OutputVariableType.Coordinates_t, **sensor))
    ids["s_f"] = mbs.AddSensor(ei.SensorObject(objectNumber=ids["contact"], outputVariableType=exu.OutputVariableType.Force, **sensor))
    return mbs, ids


def _journal(case: Case, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, ...]:
    """O' and its velocity, (x, y, x', y'), from the node coordinates (x, y, theta) and their rates."""
    L, theta, omega = case.arm_length, q[..., 2], v[..., 2]
    return (q[..., 0] - L * np.sin(theta), q[..., 1] + L * np.cos(theta),
            v[..., 0] - L * omega * np.cos(theta), v[..., 1] - L * omega * np.sin(theta))


def _outputs(case: Case, q: np.ndarray, v: np.ndarray, force: np.ndarray) -> tuple[np.ndarray, ...]:
    """(q1, q2, q1', q2', N, slip, F) from the node state and the contact force on the journal (F: along a2)."""
    px, py, vx, vy = _journal(case, q, v)
    q1 = np.arctan2(px, -py)
    c1, s1 = np.cos(q1), np.sin(q1)
    tangential = vx * c1 + vy * s1  # v_O' . a2
    normal = force[:, 1] * c1 - force[:, 0] * s1  # -F . a1
    friction = force[:, 0] * c1 + force[:, 1] * s1  # F . a2
    return q1, q[:, 2], tangential / np.hypot(px, py), v[:, 2], normal, tangential + case.journal_radius * v[:, 2], friction


def _set_post_step(mbs: Any, hooks: list[AfterStep]) -> None:
    """Run `hooks` after every step (none: no Python in the solve loop)."""
    def post_step(mbs: Any, t: float) -> bool:
        for hook in hooks:
            hook(mbs, t)
        return True

    if hooks:
        mbs.SetPostStepUserFunction(post_step)


def _progress_hook(progress: Progress | None, t_end: float) -> AfterStep | None:
    """Call `progress` about 100 times per run."""
    if progress is None:
        return None
    state = {"next": 0.0}

    def hook(mbs: Any, t: float) -> None:
        if t >= state["next"]:
            state["next"] += t_end / 100.0
            progress(float(t), float(t_end))

    return hook


class ExudynHollowSphere(_ExudynEngine):
    """Native contact with one friction coefficient (mu_k)."""

    name = "exudyn"
    description = "Exudyn 2D rigid body in ObjectContactSphereSphere (hollow), penalty normal force, regularized Coulomb friction, mu_k only"
    capabilities = Capabilities(static_and_kinetic_friction=False, exact_bore_geometry=True, contact="penalty",
                                regularized_friction=True)

    def aligned_case(self, case: Case) -> Case:
        """One friction coefficient: the reference runs with mu_s = mu_k too."""
        return case.with_values(mu_static=case.mu_kinetic)

    def alignment_notes(self, case: Case, **overrides: Any) -> list[str]:
        if case.mu_static == case.mu_kinetic:
            return super().alignment_notes(case)
        return super().alignment_notes(case) + [
            f"ObjectContactSphereSphere has one friction coefficient (dynamicFriction): mu_s = mu_k = {case.mu_kinetic:g} "
            f"(case: mu_s = {case.mu_static:g})"
        ]


class ExudynStiction(_ExudynEngine):
    """Native contact with mu_s while sticking and mu_k while sliding (see the module docstring)."""

    name = "exudyn-stiction"
    description = "Exudyn 2D rigid body in ObjectContactSphereSphere (hollow), dynamicFriction set to mu_s or mu_k after every step by the slip state"
    #: two coefficients, but the switch's friction is still the regularized law (it creeps); the bristle holds
    capabilities = Capabilities(static_and_kinetic_friction=True, exact_bore_geometry=True, contact="penalty",
                                regularized_friction=True)

    def run_capabilities(self, settings: Mapping[str, Any]) -> Capabilities:
        """With ``friction_model = "bristle"`` the friction is a stick spring, not regularized: it holds a load."""
        return replace(self.capabilities, regularized_friction=settings["friction_model"] != "bristle")

    def default_settings(self, case: Case) -> dict[str, Any]:
        """The native contact's settings (`_ExudynEngine.default_settings`), plus:

        * ``friction_model``: ``"switch"`` (default) or ``"bristle"``.  The bristle is the one that
          holds a load (static-hold, 5 s: every metric passes, q2 moves 3e-14 deg, N constant at the
          held 44.05 N; the switch fails 3 metrics, q2 creeping 0.06 deg), but on the paper case it
          fails q1_rms_difference (2.320 deg against 2.317) at 8x the cost (21 s for 15 s), where
          the switch passes every metric; so the switch stays the default and the capabilities say
          its friction is regularized (`run_capabilities`);
        * ``bristle_stiffness`` k_t = 100 m g / (R - r): the stick deflection mu_s N / k_t is
          0.15 N / (100 m g) of the clearance, 0.2 % at the peak load.  Not the contact's
          stiffness: the check's spring, a Python user function, rings at the stiff contact's
          value (study, 3000 m g / (R - r): contact lost in 0.024 % of the steps, N down to -19 N);
        * ``bristle_damping`` = critical, 2 sqrt(k_t m_t), with the effective mass along the tangent
          at C, m_t = m / (1 + m (L + r)^2 / J) (arm hanging).
        """
        m = case.mass
        m_t = m / (1.0 + m * (case.arm_length + case.journal_radius) ** 2 / case.centroidal_inertia)
        k_t = 100.0 * case.weight / case.clearance
        return {**super().default_settings(case), "friction_model": "switch", "bristle_stiffness": k_t,
                "bristle_damping": 2.0 * math.sqrt(k_t * m_t)}

    def check_settings(self, case: Case, settings: Mapping[str, Any]) -> None:
        super().check_settings(case, settings)
        if settings["friction_model"] not in ("switch", "bristle"):
            raise CaseError(f"engines.{self.name}.friction_model", f"expected 'switch' or 'bristle', got {settings['friction_model']!r}")

    def _friction_coefficients(self, case: Case) -> tuple[float, float]:
        return case.mu_static, case.mu_kinetic

    def aligned_parameters(self, case: Case, settings: Mapping[str, Any] | None = None) -> dict[str, float]:
        s = resolve_settings(self, case) if settings is None else settings
        p = super().aligned_parameters(case, s)
        if s["friction_model"] == "bristle":  # the native contact gives N only
            p.update(dynamicFriction=0.0, bristle_stiffness=float(s["bristle_stiffness"]), bristle_damping=float(s["bristle_damping"]))
        return p

    def alignment_notes(self, case: Case, **overrides: Any) -> list[str]:
        if resolve_settings(self, case, overrides)["friction_model"] == "bristle":
            return [
                "bristle check: a stick spring on the integrated slip (Eq. 5) holds the contact up to mu_s N, then it "
                "slides at mu_k N until the slip reverses; no regularization zone, no transition phase"
            ]
        return super().alignment_notes(case) + [
            "mu_s / mu_k switch: dynamicFriction is set after each step from that step's slip, so mu_s acts from one "
            "step after |slip| falls below friction_zone and mu_k from one step after it rises above; it only steepens "
            "the regularized law (F = mu_s N slip / friction_zone below friction_zone), so a load that needs less than "
            "mu_s N still creeps, at (|F| / (mu_s N)) friction_zone (friction_model = bristle holds it)"
        ]

    def _friction_law(self, mbs: Any, ids: dict[str, Any], case: Case, p: Mapping[str, float], settings: Mapping[str, Any]) -> tuple[AfterStep | None, Record | None]:
        if settings["friction_model"] == "bristle":
            return _bristle(mbs, ids, case, p)
        contact, zone, state = ids["contact"], p["frictionProportionalZone"], {"mu": p["dynamicFriction"]}
        data, coordinates = ids["data"], _exudyn()[0].OutputVariableType.Coordinates

        def switch(mbs: Any, t: float) -> None:
            # the contact's data node: (gap, |v_t| at C, impact velocity, plastic overlap) at the end of the step
            mu = p["mu_static"] if mbs.GetNodeOutput(data, coordinates)[1] < zone else p["mu_kinetic"]
            if mu != state["mu"]:
                mbs.SetObjectParameter(contact, "dynamicFriction", mu)
                state["mu"] = mu

        return switch, None


def _bristle(mbs: Any, ids: dict[str, Any], case: Case, p: Mapping[str, float]) -> tuple[AfterStep, Record]:
    """Stick spring on the integrated slip s = (R - r) q1 + r q2 (Eq. 5); the native contact gives N.

    Sticking: F = -k_t (s - s_anchor) - d_t s'.  It breaks away when |k_t (s - s_anchor)| > mu_s N
    and slides with F = -sigma mu_k N (sigma: the sign of the deflection) until s' changes sign;
    then it sticks again, the anchor placed so that F is continuous.  The mode is decided after
    every step; within a step F acts implicitly, at O' as the force F a2 and the torque r F, from
    a Python user function on an ``ObjectConnectorRigidBodySpringDamper`` from O to O'.
    """
    c, r = case.clearance, case.journal_radius
    k, d, k_t, d_t = p["contactStiffness"], p["contactDamping"], p["bristle_stiffness"], p["bristle_damping"]
    # a stuck start (`_initial_normal_force`): the spring already carries the friction the start needs,
    # F0 = -k_t (s0 - anchor); at zero deflection the journal would first slide until it does (static-hold:
    # N 40.5-46.6 N over the first 5 ms)
    s0 = c * case.q1_initial + r * case.q2_initial
    state = {"stick": True, "anchor": s0 + (p["initial_friction"] / k_t if p["initial_stuck"] else 0.0), "sigma": 0.0}
    record: Record = {"stick": [], "friction": []}  # one per sensor row: Exudyn calls the post-step function at t = 0 too

    def kinematics(px: float, py: float, vx: float, vy: float, theta: float, omega: float) -> tuple[float, ...]:
        """(cos q1, sin q1, N, s, s')."""
        q1 = math.atan2(px, -py)
        c1, s1, rho = math.cos(q1), math.sin(q1), math.hypot(px, py)
        normal = max(k * (rho - c) + d * (vx * s1 - vy * c1), 0.0)
        return c1, s1, normal, c * q1 + r * theta, c * (vx * c1 + vy * s1) / rho + r * omega

    def friction(normal: float, s: float, sdot: float) -> float:
        return -k_t * (s - state["anchor"]) - d_t * sdot if state["stick"] else -state["sigma"] * p["mu_kinetic"] * normal

    def spring(mbs, t, item, displacement, rotation, velocity, angularVelocity, *unused) -> list[float]:
        c1, s1, *nss = kinematics(displacement[0], displacement[1], velocity[0], velocity[1], rotation[2], angularVelocity[2])
        f = friction(*nss)
        return [-f * c1, -f * s1, 0.0, 0.0, 0.0, -r * f]  # a spring-damper returns the negated load on marker 1

    def decide(mbs: Any, t: float) -> None:
        q, v = mbs.systemData.GetODE2Coordinates(), mbs.systemData.GetODE2Coordinates_t()
        _, _, normal, s, sdot = kinematics(*_journal(case, q, v), q[2], v[2])
        record["friction"].append(friction(normal, s, sdot))
        if state["stick"] and abs(k_t * (s - state["anchor"])) > p["mu_static"] * normal:
            state.update(stick=False, sigma=math.copysign(1.0, s - state["anchor"]))
        elif not state["stick"] and state["sigma"] * sdot <= 0.0:
            state.update(stick=True, anchor=s - state["sigma"] * p["mu_kinetic"] * normal / k_t)
        record["stick"].append(state["stick"])

    zeros = np.zeros((6, 6))
    mbs.AddObject(_exudyn()[1].ObjectConnectorRigidBodySpringDamper(
        markerNumbers=[ids["m_bearing"], ids["m_journal"]], stiffness=zeros, damping=zeros, springForceTorqueUserFunction=spring))
    return decide, record
