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
* implicit generalized-alpha with the step ``dt``; native sensors store the body state and the
  contact force after every step, and the run is resampled onto the output grid (exact where a
  step ends on it; Exudyn shortens steps where Newton fails at a stick-slip switch, after which
  its step ends can lie off the grid).

Outputs: q1 = atan2(x_O', -y_O') (like q2, from the downward vertical), q1' = v_O' . a2 / |OO'|
with a2 = (cos q1, sin q1), slip = v_O' . a2 + r q2' (the velocity of the journal's material point
at C, Eq. 5), N = -F . a1 with F the contact force on the journal and a1 = (sin q1, -cos q1).
``phase`` is ``rolling`` where |slip| < v_reg: there the regularized friction mu N |slip| / v_reg
stays below its sliding value mu N, i.e. the contact holds the tangential force the motion needs;
with the default v_reg = eps_roll this is the reference's rolling test (Eq. 5, eps1).

Two engines:

* ``exudyn`` (:class:`ExudynHollowSphere`): one friction coefficient, the case aligned to mu_s = mu_k.
* ``exudyn-stiction`` (:class:`ExudynStiction`): mu_s and mu_k.  Chosen by measurement
  (tests/benchmarks/README.md): after every step a Python post-step function sets the native
  contact's ``dynamicFriction`` to mu_s if the step ended with |slip| < v_reg, else to mu_k
  (``friction_model = "switch"``, the default; |F|/N reaches mu_s while sticking, mu_k while
  sliding).  ``friction_model = "bristle"`` is its check: a stick spring on the integrated slip
  (see `_bristle`), in a Python user function; 8x slower (12 s against 1.6 s for 10 s).
  Exudyn calls the post-step function once per accepted step and at t = 0, as its sensors record.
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

from .base import Capabilities, Progress, Requires, engine_meta, merge_settings, prepare_run

_STEPS_PER_PERIOD = 40  # of the contact-angle oscillation (see default_settings)
_DT_UNIT = 1e-4  # the default dt divides the default sampling step, 1e-4 s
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


def _initial_normal_force(case: Case, mu: float) -> tuple[float, float]:
    """(N, slip) of the rigid contact at the initial state, from Newton-Euler for B (not the paper's Eq. 4).

    Unknowns a_B* (2), q2'' and N: m a_B* = -N a1 + F a2 + m g, J q2'' = (B*C x (-N a1 + F a2)).z,
    and O' stays on the circle |OO'| = R - r.  F = -mu N sign(slip); at zero slip the sign is that
    of the slip acceleration without friction (the friction opposes the impending slip, Eq. 9).
    """
    q1, q2, q1d, q2d = case.q1_initial, case.q2_initial, case.q1dot_initial, case.q2dot_initial
    r, c = case.journal_radius, case.clearance
    a1 = np.array([math.sin(q1), -math.cos(q1)])
    a2 = np.array([math.cos(q1), math.sin(q1)])
    arm = case.arm_length * np.array([-math.sin(q2), math.cos(q2)])  # B* -> O'
    perp = np.array([-arm[1], arm[0]])  # z x arm
    lever = arm + r * a1  # B* -> C
    slip = c * q1d + r * q2d

    def solve(friction: float) -> np.ndarray:
        f = -a1 + friction * a2  # contact force on the journal per unit N
        A = np.array([
            [case.mass, 0.0, 0.0, -f[0]],
            [0.0, case.mass, 0.0, -f[1]],
            [0.0, 0.0, case.centroidal_inertia, -(lever[0] * f[1] - lever[1] * f[0])],
            [a1[0], a1[1], perp @ a1, 0.0],
        ])
        return np.linalg.solve(A, [0.0, -case.weight, 0.0, q2d**2 * (arm @ a1) - c * q1d**2])

    if slip == 0.0:
        x = solve(0.0)
        direction = np.sign((x[:2] + x[2] * perp - q2d**2 * arm) @ a2 + r * x[2])
    else:
        direction = np.sign(slip)
    return float(solve(-mu * direction)[3]), slip


class _ExudynEngine:
    """The shared model and solve; subclasses choose the friction law."""

    name = ""
    description = ""
    capabilities: Capabilities
    requires = Requires("exudyn")

    def versions(self) -> dict[str, str]:
        return {"exudyn": _exudyn()[0].config.Version(), "numpy": np.__version__, "python": platform.python_version()}

    def default_settings(self, case: Case) -> dict[str, Any]:
        """Numerical settings derived from the case (SI).

        * ``contact_stiffness`` k = 100 m g / (R - r): the static penetration m g / k is 1/100 of
          the clearance (1/1000 changes the swing ends by < 0.001 deg), and the normal vibration,
          sqrt(k / m) / (2 pi) = 700 Hz for the paper case, is resolved by the step;
        * ``contact_damping`` = critical, 2 sqrt(k m), with the journal's effective mass along the
          normal, m with the arm along the normal (mid swing; 0.73 m at the 45 deg release);
          it decides how the start-up transient rings (the journal starts at the reference's
          N(0) = 8.0 N, not exactly the engine's): within 4 ms of the release N dips to 7.4 N at
          critical damping, 6.3 N at 0.5 and touches zero at 0.1 of critical; from 20 ms on the
          least N is 29.9-30.1 N at all three (the stick-slip switches do not excite it);
        * ``friction_zone`` v_reg = eps_roll, the paper's eps1 (Eq. 5), the slip speed that counts
          as zero; it is also the rolling threshold of ``phase``;
        * ``dt``: the sliding journal's contact angle oscillates at
          f1 = sqrt(g / ((R - r) (1 - m L^2 / (m L^2 + J)))) / (2 pi) (q1 as a pendulum of length
          R - r with q2 free; 236 Hz for the paper case, 200-290 Hz measured over a swing); dt is
          the largest 1e-4 s / n not above 1 / (40 f1), 1e-4 s for the paper case.  Every step
          of the study (2.5e-5 ... 4e-4 s) meets the 0.1 deg amplitude target (0.0012 deg at
          most), so the sampling sets the step: the sensors record per step and must sample at
          10 kHz or faster (the q1 oscillation aliases otherwise): 1e-4 s is the fastest that does, and
          keeps the q1 frequency within 1 % of the reference's (1.3 % at 2e-4 s, 3.6 % at
          4e-4 s; tests/benchmarks/README.md);
        * ``spectral_radius`` of generalized-alpha: 0.9, Exudyn's default (light numerical damping;
          0.6 and 1.0 change the swing ends by < 0.0001 deg).
        """
        m, c = case.mass, case.clearance
        f1 = math.sqrt(case.gravity / (c * (1.0 - m * case.arm_length**2 / case.pivot_inertia))) / (2.0 * math.pi)
        k = 100.0 * case.weight / c
        return {
            "dt": _DT_UNIT / math.ceil(_DT_UNIT * _STEPS_PER_PERIOD * f1 - 1e-9),
            "contact_stiffness": k,
            "contact_damping": 2.0 * math.sqrt(k * m),
            "friction_zone": case.eps_roll,
            "spectral_radius": 0.9,
        }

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
        s = merge_settings(self.name, self.default_settings(case), case, {}) if settings is None else settings
        mu_s, mu_k = self._friction_coefficients(case)
        n0, slip0 = _initial_normal_force(case, mu_k)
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
            "dynamicFriction": mu_s if abs(slip0) < zone else mu_k,  # at t = 0
            "contactStiffness": k,
            "contactDamping": float(s["contact_damping"]),
            "frictionProportionalZone": zone,
            "initial_normal_force": n0,
            "initial_penetration": n0 / k,  # pre-load: O' starts at R - r + N0 / k from O
            "initial_slip": slip0,
            "static_penetration_over_clearance": case.weight / k / case.clearance,
            "dt": float(s["dt"]),
        }

    def _friction_law(self, mbs: Any, ids: dict[str, Any], case: Case, p: Mapping[str, float], settings: Mapping[str, Any]) -> tuple[AfterStep | None, Record | None]:
        """A function run after every step, and what it records (None: the native friction, sticking where |slip| < v_reg)."""
        return None, None

    def simulate(self, case: Case, t_end: float = 15.0, sample_dt: float = 1e-4, progress: Progress | None = None, **overrides: Any) -> Trajectory:
        """Run Exudyn from the case's initial state and sample every `sample_dt` (a whole multiple of dt)."""
        settings, grid, dt, per_sample = prepare_run(self, case, t_end, sample_dt, overrides)
        if not settings["spectral_radius"] <= 1.0:
            raise CaseError(f"engines.{self.name}.spectral_radius", f"must lie in (0, 1], got {settings['spectral_radius']!r}")
        p = self.aligned_parameters(case, settings)
        if p["static_penetration_over_clearance"] > 0.1:
            raise CaseError(f"engines.{self.name}.contact_stiffness", f"{p['contactStiffness']:g} N/m lets the journal sink {p['static_penetration_over_clearance']:.2g} clearances under its weight; use at least {10 * case.weight / case.clearance:g} N/m")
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
    data = mbs.AddNode(ei.NodeGenericData(initialCoordinates=[-p["initial_penetration"], abs(p["initial_slip"]), 0.0, 0.0], numberOfDataCoordinates=4))
    ids["contact"] = mbs.AddObject(ei.ObjectContactSphereSphere(
        markerNumbers=[ids["m_journal"], ids["m_bearing"]], nodeNumber=data,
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
    capabilities = Capabilities(static_and_kinetic_friction=False, exact_bore_geometry=True, contact="penalty")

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
    capabilities = Capabilities(static_and_kinetic_friction=True, exact_bore_geometry=True, contact="penalty")

    def default_settings(self, case: Case) -> dict[str, Any]:
        """The native contact's settings (`_ExudynEngine.default_settings`), plus:

        * ``friction_model``: ``"switch"`` (default) or ``"bristle"`` (the check);
        * ``bristle_stiffness`` k_t = the contact stiffness: the stick deflection mu_s N / k_t is
          at most 0.15 of the static penetration;
        * ``bristle_damping`` = critical, 2 sqrt(k_t m_t), with the effective mass along the tangent
          at C, m_t = m / (1 + m (L + r)^2 / J) (arm hanging).
        """
        s = super().default_settings(case)
        m = case.mass
        m_t = m / (1.0 + m * (case.arm_length + case.journal_radius) ** 2 / case.centroidal_inertia)
        return {**s, "friction_model": "switch", "bristle_stiffness": s["contact_stiffness"],
                "bristle_damping": 2.0 * math.sqrt(s["contact_stiffness"] * m_t)}

    def _friction_coefficients(self, case: Case) -> tuple[float, float]:
        return case.mu_static, case.mu_kinetic

    def aligned_parameters(self, case: Case, settings: Mapping[str, Any] | None = None) -> dict[str, float]:
        s = merge_settings(self.name, self.default_settings(case), case, {}) if settings is None else settings
        p = super().aligned_parameters(case, s)
        if s["friction_model"] == "bristle":  # the native contact gives N only
            p.update(dynamicFriction=0.0, bristle_stiffness=float(s["bristle_stiffness"]), bristle_damping=float(s["bristle_damping"]))
        return p

    def alignment_notes(self, case: Case, **overrides: Any) -> list[str]:
        if merge_settings(self.name, self.default_settings(case), case, overrides)["friction_model"] == "bristle":
            return [
                "bristle check: a stick spring on the integrated slip (Eq. 5) holds the contact up to mu_s N, then it "
                "slides at mu_k N until the slip reverses; no regularization zone, no transition phase"
            ]
        return super().alignment_notes(case) + [
            "mu_s / mu_k switch: dynamicFriction is set after each step from that step's slip, so mu_s acts from one "
            "step after |slip| falls below friction_zone and mu_k from one step after it rises above"
        ]

    def _friction_law(self, mbs: Any, ids: dict[str, Any], case: Case, p: Mapping[str, float], settings: Mapping[str, Any]) -> tuple[AfterStep | None, Record | None]:
        model = settings["friction_model"]
        if model == "bristle":
            return _bristle(mbs, ids, case, p)
        if model != "switch":
            raise CaseError(f"engines.{self.name}.friction_model", f"expected 'switch' or 'bristle', got {model!r}")
        contact, zone, state = ids["contact"], p["frictionProportionalZone"], {"mu": p["dynamicFriction"]}

        def switch(mbs: Any, t: float) -> None:
            # data[1] of the contact: |tangential velocity| at C at the end of the step
            mu = p["mu_static"] if mbs.systemData.GetDataCoordinates()[1] < zone else p["mu_kinetic"]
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
    state = {"stick": True, "anchor": c * case.q1_initial + r * case.q2_initial, "sigma": 0.0}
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
