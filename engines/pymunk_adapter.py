"""pymunk (Chipmunk2D) adapters: the journal as a rigid circle inside a rigid bore.

(One module for both pymunk engines, and so a long one: they share the world, the stepping and the
read-out, written once; each adds its bore.)

Two ways to build the bore:

* `PymunkRing` (``pymunk-ring``): what most users would build, the bore as a ring of
  static segments (a polygon circumscribing the bore);
* `PymunkTangent` (``pymunk-tangent``): one segment on a kinematic body, turned before
  every step to be the bore's tangent at the predicted contact point: exact geometry and
  one warm-started contact.

The mapping of the case onto pymunk, written down once:

* Units: SI straight through (m, kg, s, N, rad); Chipmunk computes in doubles and has no
  hidden absolute tolerance in the circle-segment contact, so no scaling is needed.  Its
  two contact tolerances, collision_slop and collision_bias, are set for a 0.002 in
  clearance and the step (`_JournalInBore.default_settings`).
* Axes: O, the bearing centre, is the origin; pymunk's y points up and gravity is
  (0, -g).  A direction (x, y) has the angle atan2(x, -y) from the downward vertical,
  counter-clockwise positive: q1 is that of the journal centre O'.  The journal body's
  origin is O' and its centre of gravity sits at (0, -L) in body coordinates, so the
  body's angle is q2 (Chipmunk rotates a body about its centre of gravity: the angle is
  set before the position, which places O').
* Mass: mass m, moment J about the centre of gravity (pymunk's convention).
* Friction: Chipmunk multiplies the two shapes' coefficients; the bore gets 1.0 and the
  journal mu, so mu is the contact's coefficient.  There is one coefficient per contact.
* Outputs: q1' and slip are the velocities of O' and of the journal's material point at C
  along the tangent (slip = rho q1' + r q2', rho = |OO'|); the normal force is the
  contact impulse of the last step over dt; a sample is ``rolling`` when
  |slip| < ``stick_speed``, else ``sliding``.
"""

from __future__ import annotations

import dataclasses
import math
import platform
from array import array
from functools import lru_cache
from typing import Any, Mapping

import numpy as np

from analytic.case import Case
from analytic.errors import CaseError, SimulationError
from analytic.trajectory import Trajectory

from .base import Capabilities, Progress, Requires, StepEngine, merge_settings

#: The harness's default sampling step (s); default steps divide it.
_SAMPLE_DT = 1e-4


@lru_cache(maxsize=1)
def _pymunk():
    """The pymunk module, imported on first use: loading this adapter does not need pymunk."""
    import pymunk

    return pymunk


def _space_copy_keeps_contacts() -> bool:
    """Version switch (found with ``bearing-crosscheck engine-matrix``): from pymunk 7 a ``Space.copy()``
    steps like the original; pymunk 6's finds no contact in its first step, so N(0) is taken from a
    second build there (`_JournalInBore._probe_first_step`).  Nothing else in this adapter differs."""
    return int(_pymunk().version.split(".")[0]) >= 7


#: Upper bounds of the counts: Chipmunk keeps `iterations` in a C int, and 3 to 30 give the same
#: amplitudes; a step costs in proportion to `segments` (~5 s per simulated 10 s at 1024).
_MAX_ITERATIONS, _MAX_SEGMENTS = 1000, 10_000


class _JournalInBore(StepEngine):
    """The space, the journal and the read-out; subclasses add the bore (`_add_bore`)."""

    requires = Requires("pymunk")

    def versions(self) -> dict[str, str]:
        pymunk = _pymunk()
        return {"pymunk": pymunk.version, "chipmunk": pymunk.chipmunk_version, "numpy": np.__version__,
                "python": platform.python_version()}

    def default_settings(self, case: Case) -> dict[str, Any]:
        """Numerical settings derived from the case (study: tests/benchmarks/README.md, "pymunk").

        * ``dt``: T1 / 40, rounded down to a divisor of the 1e-4 s sampling, where
          T1 = 2 pi sqrt((R-r) J / ((m L^2 + J) g)) is the period of the contact-angle
          chatter (4.3 ms in the paper case; omega1 dt = 0.15).  Chipmunk's symplectic Euler
          is first order: the swing-end amplitudes are off by 0.037 deg (tangent) and
          0.052 deg (ring) after 10 s at 1e-4 s, by 0.077 / 0.114 deg at 2e-4 s.
        * ``iterations``: Chipmunk's 10; 3 to 30 give the same amplitudes to 1e-6 deg.
        * ``collision_slop``: the overlap Chipmunk leaves alone, 1e-3 of the clearance (its
          default, 0.1 m here, is 2000 clearances); 1e-4 to 1e-2 give the same amplitudes.
        * ``collision_bias``: the fraction of the overlap (beyond the slop) left after 1 s;
          Chipmunk removes 1 - collision_bias**dt of it per step, through separate bias
          velocities that add no energy.  Set to remove 5 % per step at the default step:
          (1 - 0.05)**(1/dt) = exp(log1p(-0.05) / dt) = 1.7e-223, the same per unit time at
          any other step.  O' moves on an arc about B* during a step while the contact
          keeps its velocity tangent, which pushes it L w^2 dt^2 / 2 into the wall per step:
          the overlap settles at that over the fraction removed, 1.1 % of the clearance
          here (Chipmunk's default, 10 % per 1/60 s, removes 6e-4 per step: 90 %).
        * ``stick_speed``: the ``rolling`` threshold on |slip|, 1e-3 g dt.  The solver holds
          a stuck contact to its residual (< 1e-8 m/s measured), a sliding one changes its
          slip by r q2'' dt ~ 0.03 g dt per step near a swing end.
        """
        period = 2 * math.pi * math.sqrt(case.clearance * case.centroidal_inertia / (case.pivot_inertia * case.gravity))
        dt = _SAMPLE_DT / math.ceil(_SAMPLE_DT / (period / 40) - 1e-9)
        return {
            "dt": dt,
            "iterations": 10,
            "collision_slop": 1e-3 * case.clearance,
            "collision_bias": math.exp(math.log1p(-0.05) / dt),
            "stick_speed": 1e-3 * case.gravity * dt,
        }

    def settings(self, case: Case, **overrides: Any) -> dict[str, Any]:
        """Defaults, then the case's ``engines`` table, then `overrides`, checked."""
        settings = merge_settings(self.name, self.default_settings(case), case, overrides)
        if not settings["collision_bias"] < 1:
            raise CaseError(f"engines.{self.name}.collision_bias", f"the overlap left after 1 s must lie in (0, 1), got {settings['collision_bias']:g}")
        if not settings["collision_slop"] < 0.1 * case.clearance:
            raise CaseError(f"engines.{self.name}.collision_slop", f"{settings['collision_slop']:g} m must be well below the clearance {case.clearance:g} m")
        if settings["iterations"] > _MAX_ITERATIONS:
            raise CaseError(f"engines.{self.name}.iterations", f"at most {_MAX_ITERATIONS} (3 to 30 give the same amplitudes), got {settings['iterations']}")
        return settings

    def aligned_parameters(self, case: Case, settings: Mapping[str, Any] | None = None) -> dict[str, float]:
        """The values pymunk is given, SI."""
        settings = self.settings(case) if settings is None else settings
        return {
            "gravity_y": -case.gravity,
            "mass": case.mass,
            "moment": case.centroidal_inertia,
            "center_of_gravity_y": -case.arm_length,
            "journal_radius": case.journal_radius,
            "journal_friction": case.mu_kinetic,
            "bore_friction": 1.0,
            "collision_slop": settings["collision_slop"],
            "collision_bias": settings["collision_bias"],
            "iterations": float(settings["iterations"]),
            "dt": settings["dt"],
        }

    def aligned_case(self, case: Case, **overrides: Any) -> Case:
        """The case with mu_static = mu_kinetic: one friction coefficient per contact."""
        return case.with_values(mu_static=case.mu_kinetic)

    def alignment_notes(self, case: Case, **overrides: Any) -> list[str]:
        notes = [
            "rigid velocity-level contact: the contact sticks when the slip reaches zero, so eps_roll, "
            "eps_slip and the transition phase have no counterpart; samples are rolling or sliding"
        ]
        if case.mu_static != case.mu_kinetic:
            notes.append(
                f"one friction coefficient per contact: mu = mu_kinetic = {case.mu_kinetic:g} also while sticking; "
                f"mu_static = {case.mu_static:g} is not represented (reference run with mu_static = mu_kinetic)"
            )
        return notes

    def simulate(self, case: Case, t_end: float = 15.0, sample_dt: float = 1e-4, progress: Progress | None = None, **overrides: Any) -> Trajectory:
        """`StepEngine.simulate`, plus ``meta["contact"]``: the extremes of |OO'| - (R - r)
        over the samples (m) and the number of samples without contact, and ``meta["stick_threshold"]``
        (m/s), the rolling threshold on |slip|."""
        self.settings(case, **overrides)  # one-line errors before anything is built
        try:
            tr = super().simulate(case, t_end, sample_dt, progress, **overrides)
        finally:
            # drop the world now: a Space left to the interpreter's exit is freed after pymunk's
            # own module and prints "Exception ignored ... spacefree"
            self._space = self._body = self._journal = self._bore = None
        contact = {
            "max_penetration": self._depth[1],
            "min_penetration": self._depth[0],
            "clearance": case.clearance,
            "samples_without_contact": self._no_contact,
        }
        return tr.with_meta(contact=contact, stick_threshold=tr.meta["settings"]["stick_speed"])

    # Stepping --------------------------------------------------------------------------
    # A record, read once per step: O' = (x, y), the velocity of B*, the angular velocity and
    # the angle, and the change of B*'s velocity over the step that ended at the sample.
    def _build(self, case: Case, settings: Mapping[str, Any]) -> tuple[float, ...]:
        self._build_world(case, settings)
        # N(0): no step has been solved yet, so the first step is taken on a copy of the world.
        after = self._probe_first_step(case, settings)
        return (*self._now, after[2] - self._now[2], after[3] - self._now[3])

    def _probe_first_step(self, case: Case, settings: Mapping[str, Any]) -> tuple[float, ...]:
        """The body values after one step of a copy of the world (the world itself stays at t = 0)."""
        if _space_copy_keeps_contacts():
            probe = self._space.copy()
            probe.step(self._dt)
            return _body_values(next(b for b in probe.bodies if b.body_type == _pymunk().Body.DYNAMIC))
        # pymunk 6 (Chipmunk 7.0.3): a copied space finds no contact in its first step (free fall,
        # N(0) = 0); step a second, identical build instead, then restore this one.
        saved = dict(vars(self))
        try:
            self._build_world(case, settings)
            self._space.step(self._dt)
            return _body_values(self._body)
        finally:
            vars(self).clear()
            vars(self).update(saved)

    def _build_world(self, case: Case, settings: Mapping[str, Any]) -> None:
        self._case, self._dt, self._stick_speed = case, settings["dt"], settings["stick_speed"]
        pymunk = _pymunk()
        space = self._space = pymunk.Space()
        space.gravity = (0.0, -case.gravity)
        space.iterations = settings["iterations"]
        space.collision_slop = settings["collision_slop"]
        space.collision_bias = settings["collision_bias"]

        q1, q2, c, L = case.q1_initial, case.q2_initial, case.clearance, case.arm_length
        body = self._body = pymunk.Body(case.mass, case.centroidal_inertia)
        body.center_of_gravity = (0.0, -L)
        body.angle = q2
        rho = c + settings["collision_slop"]  # resting depth: in contact from the first step
        body.position = (rho * math.sin(q1), -rho * math.cos(q1))
        v1, w = c * case.q1dot_initial, case.q2dot_initial
        body.velocity = (v1 * math.cos(q1) + w * L * math.cos(q2), v1 * math.sin(q1) + w * L * math.sin(q2))
        body.angular_velocity = w
        self._journal = pymunk.Circle(body, case.journal_radius)
        self._journal.friction = case.mu_kinetic
        self._now = _body_values(body)
        space.add(body, self._journal, *self._add_bore(case, settings))
        self._depth, self._no_contact = [math.inf, -math.inf], 0

    def _add_bore(self, case: Case, settings: Mapping[str, Any]) -> list:  # pragma: no cover - abstract
        raise NotImplementedError

    #: Called before every step with the body values and the step (`PymunkTangent` turns its
    #: bore); None for a bore that stays put.
    _before_step = None

    def _advance(self, samples: int, per_sample: int, dt: float, out: array) -> None:
        """The hot loop: step, read the body (pymunk's public properties, once each)."""
        space, body, before_step = self._space, self._body, self._before_step
        x, y, vx, vy, w, a = self._now
        for _ in range(samples):
            for _ in range(per_sample):
                if before_step is not None:
                    before_step(x, y, vx, vy, w, a, dt)
                vx0, vy0 = vx, vy
                space.step(dt)
                x, y = body.position
                vx, vy = body.velocity
                w, a = body.angular_velocity, body.angle
            out.extend((x, y, vx, vy, w, a, vx - vx0, vy - vy0))
        self._now = x, y, vx, vy, w, a

    def _outputs(self, records: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, ...]:
        """The outputs of the records; also tracks |OO'| - (R - r) and the samples without contact.

        N: the contact is the only force on the journal besides gravity, so its impulse over
        the step is m dv - m g dt; N is its inward radial component over dt."""
        case, dt = self._case, self._dt
        x, y, vx, vy, w, a, dvx, dvy = records.T
        rho, q1dot, slip = _contact_kinematics(np, case, x, y, *_centre_velocity(np, case, vx, vy, w, a), w)
        normal = -case.mass * (dvx * x + (dvy + case.gravity * dt) * y) / (rho * dt)
        c = case.clearance
        depth = rho - c
        lost = np.flatnonzero(np.abs(depth) > c)
        if lost.size:
            i = lost[0]
            where = "through the bore" if depth[i] > 0 else "into the clearance"
            raise SimulationError(
                f"{self.name}: the journal left its contact ({where}, |OO'| = {rho[i] / c:.3g} clearances) "
                f"at t = {t[i]:.6g} s; step {dt:g} s too large?"
            )
        if depth.size:
            self._depth[0], self._depth[1] = min(self._depth[0], depth.min()), max(self._depth[1], depth.max())
        self._no_contact += int(np.sum(normal < 1e-9 * case.weight))  # the round-off of m dv / dt
        contact = (normal >= 1e-9 * case.weight).astype(float)
        return np.arctan2(x, -y), a, q1dot, w, normal, slip, np.abs(slip) < self._stick_speed, contact


def _body_values(body) -> tuple[float, float, float, float, float, float]:
    """(x, y) of the body's origin O', the velocity of B*, the angular velocity, the angle."""
    x, y = body.position
    vx, vy = body.velocity
    return x, y, vx, vy, body.angular_velocity, body.angle


def _centre_velocity(xp: Any, case: Case, vx, vy, w, a):
    """The velocity of O', that of B* plus w x (O' - B*), with `xp` = math (numbers) or numpy (arrays)."""
    wL = w * case.arm_length
    return vx - wL * xp.cos(a), vy - wL * xp.sin(a)


def _contact_kinematics(xp: Any, case: Case, x, y, ux, uy, w):
    """|OO'|, q1' and slip from O' = (x, y), its velocity u and the angular velocity w: the
    velocities of O' and of the journal's material point at C along the tangent
    a2 = (-y, x) / |OO'| (slip = rho q1' + r q2', rho = |OO'|)."""
    rho = xp.hypot(x, y)
    along = (uy * x - ux * y) / rho
    return rho, along / rho, along + w * case.journal_radius


class PymunkRing(_JournalInBore):
    """The bore as a ring of static segments, the polygon's sides tangent to the bore."""

    name = "pymunk-ring"
    description = "pymunk/Chipmunk2D, rigid circle in a ring of static segments (polygon circumscribing the bore)"
    capabilities = Capabilities(static_and_kinetic_friction=False, exact_bore_geometry=False, contact="rigid")

    def default_settings(self, case: Case) -> dict[str, Any]:
        """The common settings, plus ``segments``: the fewest sides whose sagitta
        R (1 - cos(pi/N)) is at most half the clearance (71 in the paper case), and at least 8.

        With the sides tangent to the bore, the journal centre runs on an N-gon only
        (R-r)(1/cos(pi/N) - 1) off its circle (0.1 % of the clearance at N = 64): the
        amplitudes are off by 0.19, 0.076 and 0.052 deg at N = 16, 32 and 64..1024 (the
        last the dt error).  Every side is a broad-phase candidate (the journal's box
        spans the bore), so a step costs in proportion to N.
        """
        n = max(8, math.ceil(math.pi / math.acos(1 - 0.5 * case.clearance / case.bearing_radius)))
        return {**super().default_settings(case), "segments": n}

    def settings(self, case: Case, **overrides: Any) -> dict[str, Any]:
        settings = super().settings(case, **overrides)
        if not 8 <= settings["segments"] <= _MAX_SEGMENTS:
            raise CaseError(f"engines.{self.name}.segments", f"a bore needs 8 to {_MAX_SEGMENTS} segments, got {settings['segments']}")
        return settings

    def aligned_parameters(self, case: Case, settings: Mapping[str, Any] | None = None) -> dict[str, float]:
        settings = self.settings(case) if settings is None else settings
        n = settings["segments"]
        return {**super().aligned_parameters(case, settings), "segments": float(n),
                "vertex_radius": case.bearing_radius / math.cos(math.pi / n)}

    def alignment_notes(self, case: Case, **overrides: Any) -> list[str]:
        n = self.settings(case, **overrides)["segments"]
        return super().alignment_notes(case) + [
            f"the bore is {n} straight sides tangent to it: the journal centre runs on an {n}-gon, within "
            f"{100 * (1 / math.cos(math.pi / n) - 1):.2g} % of the clearance of its circle, and the sides damp out "
            "the contact-angle chatter (tests/benchmarks/README.md, pymunk)"
        ]

    def _add_bore(self, case: Case, settings: Mapping[str, Any]) -> list:
        """Vertices at R / cos(pi/N), the side midpoints on the bore, one at q1(0)."""
        n = settings["segments"]
        rv = case.bearing_radius / math.cos(math.pi / n)
        angles = [case.q1_initial + (k + 0.5) * 2 * math.pi / n for k in range(n + 1)]
        pts = [(rv * math.sin(q), -rv * math.cos(q)) for q in angles]
        sides = [_pymunk().Segment(self._space.static_body, a, b, 0.0) for a, b in zip(pts, pts[1:])]
        for side in sides:
            side.friction = 1.0
        return sides


class PymunkTangent(_JournalInBore):
    """One bore segment on a kinematic body, turned every step to the bore's tangent
    at the journal's predicted contact point.

    Chipmunk moves the bodies first and then detects contacts, so the contact of a step
    is found where O' has moved to, x + u dt (u its velocity; the bias velocity and the
    arc O' makes about B* add a radial part): the segment is turned to that direction,
    which makes the contact the circular bore's.

    Option ``static_kinetic_switch`` (default false; `capabilities` describe the
    default): set the journal's friction before every step to mu_static if the contact
    stuck at the end of the previous step (|slip| < ``stick_speed``), else mu_kinetic.
    Then the case needs no simplification; the difference to the paper's transition
    (Eq. 9, mu_k from the instant of break-away) is the one step at mu_static it takes
    the slip to pass ``stick_speed``.
    """

    name = "pymunk-tangent"
    description = "pymunk/Chipmunk2D, rigid circle on one kinematic segment turned to the bore's tangent every step"
    capabilities = Capabilities(static_and_kinetic_friction=False, exact_bore_geometry=True, contact="rigid")

    def default_settings(self, case: Case) -> dict[str, Any]:
        """The common settings, plus ``static_kinetic_switch`` (false: Chipmunk as it is)."""
        return {**super().default_settings(case), "static_kinetic_switch": False}

    def aligned_case(self, case: Case, **overrides: Any) -> Case:
        """The case itself with the switch on, else mu_static = mu_kinetic."""
        return case if self.settings(case, **overrides)["static_kinetic_switch"] else super().aligned_case(case)

    def run_capabilities(self, settings: Mapping[str, Any]) -> Capabilities:
        """With the switch on, both coefficients are represented."""
        return dataclasses.replace(self.capabilities, static_and_kinetic_friction=bool(settings["static_kinetic_switch"]))

    def aligned_parameters(self, case: Case, settings: Mapping[str, Any] | None = None) -> dict[str, float]:
        settings = self.settings(case) if settings is None else settings
        stuck = case.mu_static if settings["static_kinetic_switch"] else case.mu_kinetic
        return {**super().aligned_parameters(case, settings), "journal_friction_after_a_stuck_step": stuck}

    def alignment_notes(self, case: Case, **overrides: Any) -> list[str]:
        notes = super().alignment_notes(case)
        if self.settings(case, **overrides)["static_kinetic_switch"]:
            notes[1:] = [
                f"static/kinetic switch: the journal's friction is set before each step, mu_static = {case.mu_static:g} "
                f"after a stuck step, else mu_kinetic = {case.mu_kinetic:g}"
            ]
        return notes

    def _add_bore(self, case: Case, settings: Mapping[str, Any]) -> list:
        """A segment of length r along the tangent at angle 0, on a kinematic body at O."""
        pymunk = _pymunk()
        self._bore = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        half, R = 0.5 * case.journal_radius, case.bearing_radius
        segment = pymunk.Segment(self._bore, (-half, -R), (half, -R), 0.0)
        segment.friction = 1.0
        self._switch, self._mu = settings["static_kinetic_switch"], case.mu_kinetic
        self._before_step(*self._now, settings["dt"])
        return [self._bore, segment]

    def _before_step(self, x: float, y: float, vx: float, vy: float, w: float, a: float, dt: float) -> None:
        """Turn the bore to the journal centre's direction at x + u dt; switch the friction."""
        ux, uy = _centre_velocity(math, self._case, vx, vy, w, a)
        self._bore.angle = math.atan2(x + ux * dt, -(y + uy * dt))
        if self._switch:
            stuck = abs(_contact_kinematics(math, self._case, x, y, ux, uy, w)[2]) < self._stick_speed
            mu = self._case.mu_static if stuck else self._case.mu_kinetic
            if mu != self._mu:
                self._journal.friction = self._mu = mu
