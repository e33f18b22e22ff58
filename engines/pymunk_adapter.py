"""pymunk (Chipmunk2D) adapters: the journal as a rigid circle inside a rigid bore.

(One module for both pymunk engines, and so a long one: they share the world, the stepping and the
read-out, written once; each adds its bore.)

Two ways to build the bore, three engines:

* `PymunkRing` (``pymunk-ring``): what most users would build, the bore as a ring of
  static segments (a polygon circumscribing the bore);
* `PymunkTangent` (``pymunk-tangent``): one segment on a kinematic body, turned before
  every step to be the bore's tangent at the predicted contact point: exact geometry and
  one warm-started contact; Chipmunk's one friction coefficient (mu_k);
* `PymunkStiction` (``pymunk-stiction``): the tangent construction with mu_s while stuck and
  mu_k while sliding (the journal's friction switched before every step, like mujoco-stiction
  and exudyn-stiction).  Chipmunk's contact is rigid at the velocity level: it clamps the
  accumulated friction impulse to mu N dt, so a stuck contact holds exactly (no creep) up to
  mu_s N.

The mapping of the case onto pymunk, written down once:

* Units: SI straight through (m, kg, s, N, rad); Chipmunk computes in doubles and has no
  hidden absolute tolerance in the circle-segment contact, so no scaling is needed.  Its
  contact settings (elasticity, collision_slop, collision_bias) are set for a 0.002 in
  clearance and the step (`_JournalInBore.default_settings`); ``preset = "stock"`` runs
  Chipmunk's own defaults instead, in SI metres (`_JournalInBore.presets`): their one length,
  collision_slop 0.1, is a pixel-scale value (Chipmunk's docs: as large as possible without
  visible overlap), 0.1 m here = 1970 clearances, so what the stock preset shows is a unit-scale
  effect, not Chipmunk's contact.
* Axes: O, the bearing centre, is the origin; pymunk's y points up and gravity is
  (0, -g).  A direction (x, y) has the angle atan2(x, -y) from the downward vertical,
  counter-clockwise positive: q1 is that of the journal centre O'.  The journal body's
  origin is O' and its centre of gravity sits at (0, -L) in body coordinates, so the
  body's angle is q2 (Chipmunk rotates a body about its centre of gravity: the angle is
  set before the position, which places O').
* Mass: mass m, moment J about the centre of gravity (pymunk's convention).
* Friction and elasticity: Chipmunk multiplies the two shapes' coefficients; the bore gets
  1.0 and the journal mu (and the ``elasticity`` setting), so these are the contact's.  There
  is one friction coefficient per contact.
* Outputs: q1' and slip are the velocities of O' and of the journal's material point at C
  along the tangent (slip = rho q1' + r q2', rho = |OO'|); the normal force is the contact's
  normal impulse summed over the sample's steps over the sample interval (``normal_readout =
  "sample"``; ``"last"``: the last step's over dt), the contact fraction the share of the
  sample's steps with a normal impulse; a sample is ``rolling`` when |slip| < ``stick_speed``,
  else ``sliding``.
"""

from __future__ import annotations

import dataclasses
import math
import platform
import sys
from array import array
from functools import lru_cache
from typing import Any, Mapping

import numpy as np

from analytic.case import Case
from analytic.errors import CaseError, SimulationError
from analytic.trajectory import Trajectory

from .base import Capabilities, Progress, Requires, StepEngine, resolve_settings

#: The harness's default sampling step (s); default steps divide it.
_SAMPLE_DT = 1e-4
#: The shortest ``collision_bias_time`` Chipmunk can be given: below it exp(-1/tau) is no longer a
#: normal double (subnormal or 0), 1 / 708.4 s = 1.41 ms, at every step.
_TAU_MIN = -1.0 / math.log(sys.float_info.min)
#: Chipmunk's own defaults (cpSpaceNew): collision_bias = pow(1 - 0.1, 60), i.e. tau =
#: -1 / (60 ln 0.9) = 0.158 s; collision_slop 0.1 (metres here); elasticity 0; 10 iterations.
_STOCK = {"elasticity": 0.0, "iterations": 10, "collision_slop": 0.1, "collision_bias_time": -1.0 / (60.0 * math.log1p(-0.1))}
_READOUTS = ("sample", "last")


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


#: Upper bounds of the counts: Chipmunk keeps `iterations` in a C int, and 10 to 300 give the same
#: results; a step costs in proportion to `segments` (~5 s per simulated 10 s at 1024).
_MAX_ITERATIONS, _MAX_SEGMENTS = 1000, 10_000


def _chatter_period(case: Case) -> float:
    """T1 = 2 pi sqrt((R-r) J / ((m L^2 + J) g)), the period of the contact-angle chatter (4.24 ms
    in the paper case), the fastest physical time of the problem."""
    return 2 * math.pi * math.sqrt(case.clearance * case.centroidal_inertia / (case.pivot_inertia * case.gravity))


def _collision_bias(tau: float) -> float:
    """Chipmunk's collision_bias (the share of the overlap left after 1 s) for the time constant tau."""
    return math.exp(-1.0 / tau) if tau > 0 else 0.0


class _JournalInBore(StepEngine):
    """The space, the journal and the read-out; subclasses add the bore (`_add_bore`)."""

    requires = Requires("pymunk")
    setting_units = {"iterations": "", "collision_slop": "m", "collision_bias_time": "s", "stick_speed": "m/s",
                     "elasticity": "", "segments": ""}
    zero_means = {"elasticity": "a perfectly inelastic contact",
                  "collision_bias_time": "all of the overlap beyond the slop removed every step",
                  "collision_slop": "no overlap left alone"}

    def versions(self) -> dict[str, str]:
        pymunk = _pymunk()
        return {"pymunk": pymunk.version, "chipmunk": pymunk.chipmunk_version, "numpy": np.__version__,
                "python": platform.python_version()}

    def default_settings(self, case: Case) -> dict[str, Any]:
        """The expert settings, derived from the case (study: tests/benchmarks/README.md, "pymunk").

        * ``preset``: ``"expert"`` (these), or ``"stock"`` (`presets`).
        * ``dt``: T1 / 40, rounded down to a divisor of the 1e-4 s sampling, where T1 is the
          period of the contact-angle chatter (`_chatter_period`; omega1 dt = 0.15).  Chipmunk
          integrates with symplectic Euler, first order: that shows in q2's phase (0.01 deg at
          1e-4 s over 15 s); the swing-end amplitudes are set by the contact (``elasticity``).
          The tangent's elastic contact holds up to 2e-4 s and bounces at 4e-4 s.
        * ``elasticity`` (`derived_settings`, follows ``dt``): pymunk-tangent 1 - dt / T1, the ring 0
          (`PymunkTangent._elasticity`, `PymunkRing._elasticity`).
        * ``iterations``: Chipmunk's 10; at 3 the elastic contact loses rolling starts, 10 to 300
          give the same results.
        * ``collision_slop``: the overlap Chipmunk leaves alone, 1e-3 of the clearance (its
          default, 0.1 m here, is 1970 clearances: a pixel-scale value).  A resting overlap keeps the contact found
          every step: at elasticity ~1 a slop of 1e-4 clearance or less makes the journal bounce,
          so 1e-3 has a margin of 10; 1e-2 lowers the chatter frequency by 0.4 %.
        * ``collision_bias_time`` tau (s): the overlap beyond the slop decays as exp(-t / tau)
          (Chipmunk's collision_bias, the share left after 1 s, is exp(-1 / tau); it removes
          1 - exp(-dt / tau) per step through bias velocities that add no energy).  5 % per step
          at the default step, tau = -dt / ln(0.95) = 1.95 ms.  At elasticity 0 (the ring) O'
          moves on an arc about B* during a step while the contact holds the velocity, which
          pushes it L w^2 dt^2 / 2 into the wall per step: the overlap settles at 1.1 % of the
          clearance (10 % at tau = 20 ms, which lowers the chatter frequency; at 0.1 s the ring
          loses the contact).  At elasticity ~1 the contact acts on the mean velocity, there is
          no such drift (the overlap stays near the slop) and tau from 0 to 0.1 s changes no
          verdict.  0 removes all of the overlap every step; 0 < tau < 1.41 ms cannot be given to
          Chipmunk (`_TAU_MIN`).
        * ``normal_readout``: ``"sample"``, N from the normal impulse summed over the sample's
          steps over the sample interval, the average the reference's N is compared with;
          ``"last"``, the last step's impulse over dt.  With several steps per sample the last
          step misses the step-to-step alternation of the impulse (dt = 5e-5 s at elasticity 1,
          15 s: N's slow range 0.150 N off the reference's, against 0.019 N over the sample).
        * ``stick_speed`` (`derived_settings`, follows ``dt``): the ``rolling`` threshold on
          |slip|, 1e-3 g dt.  The solver holds a stuck contact to its residual (< 1e-8 m/s
          measured), a sliding one changes its slip by r q2'' dt ~ 0.03 g dt per step near a
          swing end.
        """
        dt = _SAMPLE_DT / math.ceil(_SAMPLE_DT / (_chatter_period(case) / 40) - 1e-9)
        return {
            "preset": "expert",
            "dt": dt,
            "iterations": 10,
            "collision_slop": 1e-3 * case.clearance,
            "collision_bias_time": -dt / math.log1p(-0.05),
            "normal_readout": "sample",
            **self.derived_settings(case, {"dt": dt}),
        }

    def presets(self, case: Case) -> dict[str, dict[str, Any]]:
        """``expert`` (the defaults) and ``stock``: what a user who does not tune Chipmunk runs, its
        own defaults (`_STOCK`: elasticity 0, 10 iterations, collision_slop 0.1, collision_bias
        (1 - 0.1)^60), with the adapter's step (Chipmunk has none) and read-out, in SI metres.
        Chipmunk's one default with a length, collision_slop 0.1, is pixel scale (its docs: as large
        as possible without visible overlap): 0.1 m is 1970 clearances, and in the paper case the
        journal sinks through the bore (0.39 s), a unit-scale effect.  With only the slop scaled to
        the expert's 1e-3 clearance (study row ``collision_slop (preset=stock)``) pymunk-tangent
        runs and fails 2 metrics (q1_sliding_frequency_error, q1_fast_amplitude_error: elasticity 0,
        see ``elasticity``); the ring still sinks through the bore."""
        return {"expert": {}, "stock": dict(_STOCK)}

    def derived_settings(self, case: Case, settings: Mapping[str, Any]) -> dict[str, Any]:
        """``stick_speed`` = 1e-3 g dt and ``elasticity`` (`_elasticity`), from the step in force."""
        return {"stick_speed": 1e-3 * case.gravity * settings["dt"], "elasticity": self._elasticity(case, settings["dt"])}

    def _elasticity(self, case: Case, dt: float) -> float:  # pragma: no cover - abstract
        raise NotImplementedError

    def check_settings(self, case: Case, settings: Mapping[str, Any]) -> None:
        name = self.name
        if not settings["elasticity"] <= 1:
            raise CaseError(f"engines.{name}.elasticity", f"must lie in [0, 1] (above 1 a contact adds energy), got {settings['elasticity']:g}")
        if 0 < settings["collision_bias_time"] < _TAU_MIN:
            raise CaseError(f"engines.{name}.collision_bias_time",
                            f"Chipmunk's collision_bias exp(-1/tau) underflows for 0 < tau < {1e3 * _TAU_MIN:.3g} ms; give 0 "
                            f"(all of the overlap every step) or at least {1e3 * _TAU_MIN:.3g} ms, got {settings['collision_bias_time']:g} s")
        if settings["normal_readout"] not in _READOUTS:
            raise CaseError(f"engines.{name}.normal_readout", f"expected 'sample' or 'last', got {settings['normal_readout']!r}")
        if settings["iterations"] > _MAX_ITERATIONS:
            raise CaseError(f"engines.{name}.iterations", f"at most {_MAX_ITERATIONS} (10 to 300 give the same results), got {settings['iterations']}")

    def aligned_parameters(self, case: Case, settings: Mapping[str, Any] | None = None) -> dict[str, float]:
        """The values pymunk is given, SI."""
        settings = resolve_settings(self, case) if settings is None else settings
        return {
            "gravity_y": -case.gravity,
            "mass": case.mass,
            "moment": case.centroidal_inertia,
            "center_of_gravity_y": -case.arm_length,
            "journal_radius": case.journal_radius,
            "journal_friction": case.mu_kinetic,
            "bore_friction": 1.0,
            "journal_elasticity": settings["elasticity"],
            "bore_elasticity": 1.0,
            "collision_slop": settings["collision_slop"],
            "collision_bias": _collision_bias(settings["collision_bias_time"]),
            "iterations": float(settings["iterations"]),
            "dt": settings["dt"],
        }

    def alignment_notes(self, case: Case, **overrides: Any) -> list[str]:
        settings = resolve_settings(self, case, overrides)
        notes = [
            "rigid velocity-level contact: the contact sticks when the slip reaches zero, so eps_roll, "
            "eps_slip and the transition phase have no counterpart; samples are rolling or sliding"
        ]
        notes += self._friction_notes(case, settings)
        e, dt, bound = settings["elasticity"], settings["dt"], _chatter_period(case) / 20
        if e == 0:
            notes.append("contact elasticity 0 (Chipmunk's default): each step the contact removes the approach velocity "
                         "that the turning bore normal gives the sliding journal, a loss first order in dt that damps the "
                         "contact-angle chatter")
        else:
            notes.append(f"contact elasticity {e:.3g}: the contact keeps the approach velocity of the turning bore normal "
                         f"that elasticity 0 removes each step; it stays in contact for dt <= T1 / 20 = {1e3 * bound:.2g} ms "
                         f"(paper case: 0.2 ms holds, 0.4 ms bounces)" + (f", which dt = {1e3 * dt:g} ms exceeds" if dt > bound else ""))
        return notes

    def _friction_notes(self, case: Case, settings: Mapping[str, Any]) -> list[str]:
        if case.mu_static == case.mu_kinetic:
            return []
        return [f"one friction coefficient per contact: mu = mu_kinetic = {case.mu_kinetic:g} also while sticking; "
                f"mu_static = {case.mu_static:g} is not represented (reference run with mu_static = mu_kinetic)"]

    def simulate(self, case: Case, t_end: float = 15.0, sample_dt: float = 1e-4, progress: Progress | None = None, **overrides: Any) -> Trajectory:
        """`StepEngine.simulate`, plus ``meta["contact"]``: the extremes of |OO'| - (R - r)
        over the samples (m) and the number of samples with a step without contact, and
        ``meta["stick_threshold"]`` (m/s), the rolling threshold on |slip|."""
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
    # A record, read once per sample: O' = (x, y), the velocity of B*, the angular velocity and
    # the angle; the contact's normal impulse per unit mass (m/s) of the last step and its mean
    # over the sample's steps; the share of those steps with contact.  The contact is the only
    # force on the journal besides gravity, so its impulse over a step is m dv - m g dt; its
    # normal part is the inward radial component, (-(x, y) / |OO'|) . (dv - g dt).
    def _build(self, case: Case, settings: Mapping[str, Any]) -> tuple[float, ...]:
        self._build_world(case, settings)
        # N(0): no step has been solved yet, so the first step is taken on a copy of the world.
        after = self._probe_first_step(case, settings)
        x, y, vx, vy = after[:4]
        j = -((vx - self._now[2]) * x + (vy - self._now[3] + case.gravity * self._dt) * y) / math.hypot(x, y)
        return (*self._now, j, j, float(j > self._touching))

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
        self._readout, self._slop = settings["normal_readout"], settings["collision_slop"]
        # a step has contact when its normal impulse exceeds 1e-9 of gravity's, far above the
        # round-off of m dv (1e-16 m/s) and far below any load the journal carries
        self._touching = 1e-9 * case.gravity * settings["dt"]
        pymunk = _pymunk()
        space = self._space = pymunk.Space()
        space.gravity = (0.0, -case.gravity)
        space.iterations = settings["iterations"]
        space.collision_slop = settings["collision_slop"]
        space.collision_bias = _collision_bias(settings["collision_bias_time"])

        q1, q2, c, L = case.q1_initial, case.q2_initial, case.clearance, case.arm_length
        body = self._body = pymunk.Body(case.mass, case.centroidal_inertia)
        body.center_of_gravity = (0.0, -L)
        body.angle = q2
        # resting depth, an overlap Chipmunk leaves alone, so in contact from the first step; at
        # most the default slop's 1e-3 clearance, so that Chipmunk's 0.1 m starts it at the bore too
        rho = c + min(settings["collision_slop"], 1e-3 * c)
        body.position = (rho * math.sin(q1), -rho * math.cos(q1))
        v1, w = c * case.q1dot_initial, case.q2dot_initial
        body.velocity = (v1 * math.cos(q1) + w * L * math.cos(q2), v1 * math.sin(q1) + w * L * math.sin(q2))
        body.angular_velocity = w
        self._journal = pymunk.Circle(body, case.journal_radius)
        self._journal.friction = case.mu_kinetic
        self._journal.elasticity = settings["elasticity"]
        self._now = _body_values(body)
        space.add(body, self._journal, *self._add_bore(case, settings))
        self._depth, self._no_contact = [math.inf, -math.inf], 0

    def _add_bore(self, case: Case, settings: Mapping[str, Any]) -> list:  # pragma: no cover - abstract
        raise NotImplementedError

    #: Called before every step with the body values and the step (`PymunkTangent` turns its
    #: bore); None for a bore that stays put.
    _before_step = None

    def _advance(self, samples: int, per_sample: int, dt: float, out: array) -> None:
        """The hot loop: step, read the body (pymunk's public properties, once each), add up the
        normal impulse and count the steps with contact."""
        space, body, before_step = self._space, self._body, self._before_step
        gdt, touching, hypot = self._case.gravity * dt, self._touching, math.hypot
        x, y, vx, vy, w, a = self._now
        for _ in range(samples):
            total, touched = 0.0, 0
            for _ in range(per_sample):
                if before_step is not None:
                    before_step(x, y, vx, vy, w, a, dt)
                vx0, vy0 = vx, vy
                space.step(dt)
                x, y = body.position
                vx, vy = body.velocity
                w, a = body.angular_velocity, body.angle
                j = -((vx - vx0) * x + (vy - vy0 + gdt) * y) / hypot(x, y)
                total += j
                if j > touching:
                    touched += 1
            out.extend((x, y, vx, vy, w, a, j, total / per_sample, touched / per_sample))
        self._now = x, y, vx, vy, w, a

    def _outputs(self, records: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, ...]:
        """The outputs of the records (N: m times the impulse per unit mass of the read-out, over
        dt); also tracks |OO'| - (R - r) and the samples with a step without contact."""
        case, dt = self._case, self._dt
        x, y, vx, vy, w, a, last, mean, contact = records.T
        rho, q1dot, slip = _contact_kinematics(np, case, x, y, *_centre_velocity(np, case, vx, vy, w, a), w)
        normal = case.mass * (mean if self._readout == "sample" else last) / dt
        c = case.clearance
        depth = rho - c
        lost = np.flatnonzero(np.abs(depth) > c)
        if lost.size:
            i = lost[0]
            where = "through the bore" if depth[i] > 0 else "into the clearance"
            cause = (f"collision_slop {self._slop:g} m is {self._slop / c:.3g} clearances (Chipmunk's default 0.1 is "
                     "pixel scale: a unit-scale effect)" if self._slop > 0.1 * c else f"step {dt:g} s too large?")
            raise SimulationError(
                f"{self.name}: the journal left its contact ({where}, |OO'| = {rho[i] / c:.3g} clearances) "
                f"at t = {t[i]:.6g} s; {cause}"
            )
        if depth.size:
            self._depth[0], self._depth[1] = min(self._depth[0], depth.min()), max(self._depth[1], depth.max())
        self._no_contact += int(np.sum(contact < 1))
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
        amplitudes are off by 0.19, 0.076 and 0.052 deg at N = 16, 32 and 64..1024 after 10 s
        (the last the inelastic contact's loss per step, first order in dt).  Every side is a
        broad-phase candidate (the journal's box spans the bore), so a step costs in proportion
        to N.
        """
        n = max(8, math.ceil(math.pi / math.acos(1 - 0.5 * case.clearance / case.bearing_radius)))
        return {**super().default_settings(case), "segments": n}

    def _elasticity(self, case: Case, dt: float) -> float:
        """0: at any elasticity above it the journal bounces off the polygon's corners (study: contact
        lost for 0.5 to 0.99, and at 1 it leaves the bore at 0.62 s)."""
        return 0.0

    def check_settings(self, case: Case, settings: Mapping[str, Any]) -> None:
        super().check_settings(case, settings)
        if not 8 <= settings["segments"] <= _MAX_SEGMENTS:
            raise CaseError(f"engines.{self.name}.segments", f"a bore needs 8 to {_MAX_SEGMENTS} segments, got {settings['segments']}")

    def aligned_parameters(self, case: Case, settings: Mapping[str, Any] | None = None) -> dict[str, float]:
        settings = resolve_settings(self, case) if settings is None else settings
        n = settings["segments"]
        return {**super().aligned_parameters(case, settings), "segments": float(n),
                "vertex_radius": case.bearing_radius / math.cos(math.pi / n)}

    def alignment_notes(self, case: Case, **overrides: Any) -> list[str]:
        n = resolve_settings(self, case, overrides)["segments"]
        return super().alignment_notes(case, **overrides) + [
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
            side.friction = side.elasticity = 1.0
        return sides


class PymunkTangent(_JournalInBore):
    """One bore segment on a kinematic body, turned every step to the bore's tangent
    at the journal's predicted contact point.

    Chipmunk moves the bodies first and then detects contacts, so the contact of a step
    is found where O' has moved to, x + u dt (u its velocity; the bias velocity and the
    arc O' makes about B* add a radial part): the segment is turned to that direction,
    which makes the contact the circular bore's.

    Option ``static_kinetic_switch`` (default false here, Chipmunk's one coefficient as it is;
    `capabilities` describe the default; on by default in `PymunkStiction`, ``pymunk-stiction``):
    set the journal's friction before every step to mu_static if the contact stuck at the end
    of the previous step (|slip| < ``stick_speed``), else mu_kinetic.  Then the case needs no
    simplification; the difference to the paper's transition (Eq. 9, mu_k from the instant of
    break-away) is the one step at mu_static it takes the slip to pass ``stick_speed``.
    """

    name = "pymunk-tangent"
    description = "pymunk/Chipmunk2D, rigid circle on one kinematic segment turned to the bore's tangent every step"
    capabilities = Capabilities(static_and_kinetic_friction=False, exact_bore_geometry=True, contact="rigid")

    def default_settings(self, case: Case) -> dict[str, Any]:
        """The common settings, plus ``static_kinetic_switch`` (false: Chipmunk's one-coefficient
        contact as it is; with the switch every metric passes too)."""
        return {**super().default_settings(case), "static_kinetic_switch": False}

    def _elasticity(self, case: Case, dt: float) -> float:
        """1 - dt / T1 (0.976 at 1e-4 s in the paper case; T1 the chatter period, `_chatter_period`).

        Chipmunk sets each contact's target normal velocity to -e times the approach velocity before
        the step's gravity (cpArbiterPreStep runs before the velocities are integrated).  On the
        bore the normal turns every step, which gives the sliding journal an approach velocity
        a = v_t^2 dt / rho along the new normal.  e = 0 removes it, an energy loss m a^2 / 2 per
        step, first order in dt, that takes 55 % of the chatter over 15 s and 0.045 deg of the
        swing-end amplitudes.  With e the normal velocity follows u' = -e (u + a): its fixed
        point leaves (1 - e) / (1 + e) of that loss, and the deviation from it has the multiplier
        -e per step.  At e = 1 this period-2 mode of the impulse is undamped and grows (N's
        step-to-step ripple 0.4 -> 5.7 N RMS over 15 s, 30 N by 60 s; N above 4 f1 2.4 N RMS
        over the reference's after 15 s).  e = 1 - dt / T1 damps it by one e-fold
        per chatter period, the fastest physical time, and leaves dt / (2 T1) of the loss: the
        contact's energy error is second order in dt (swing ends 0.0017 / 0.0004 / 0.0001 deg off
        at 2e-4 / 1e-4 / 5e-5 s over 15 s).  It holds contact up to dt = 2e-4 s; at 4e-4 s the
        journal bounces.  Below 0 for dt > T1, where it is 0.
        """
        return max(0.0, 1.0 - dt / _chatter_period(case))

    def run_capabilities(self, settings: Mapping[str, Any]) -> Capabilities:
        """With the switch on, both coefficients are represented."""
        return dataclasses.replace(self.capabilities, static_and_kinetic_friction=bool(settings["static_kinetic_switch"]))

    def aligned_parameters(self, case: Case, settings: Mapping[str, Any] | None = None) -> dict[str, float]:
        settings = resolve_settings(self, case) if settings is None else settings
        stuck = case.mu_static if settings["static_kinetic_switch"] else case.mu_kinetic
        return {**super().aligned_parameters(case, settings), "journal_friction_after_a_stuck_step": stuck}

    def _friction_notes(self, case: Case, settings: Mapping[str, Any]) -> list[str]:
        if not settings["static_kinetic_switch"]:
            return super()._friction_notes(case, settings)
        return [f"static/kinetic switch: the journal's friction is set before each step, mu_static = {case.mu_static:g} "
                f"after a stuck step, else mu_kinetic = {case.mu_kinetic:g}"]

    def _add_bore(self, case: Case, settings: Mapping[str, Any]) -> list:
        """A segment of length r along the tangent at angle 0, on a kinematic body at O."""
        pymunk = _pymunk()
        self._bore = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        half, R = 0.5 * case.journal_radius, case.bearing_radius
        segment = pymunk.Segment(self._bore, (-half, -R), (half, -R), 0.0)
        segment.friction = segment.elasticity = 1.0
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


class PymunkStiction(PymunkTangent):
    """`PymunkTangent` with the static/kinetic switch on: mu_s while stuck, mu_k while sliding.

    Chipmunk's contact is rigid at the velocity level: each step it solves for the impulse that
    makes the contact's relative velocity zero and clamps the accumulated friction impulse to
    mu N dt.  With mu = mu_s after a stuck step, a load that needs |F| <= mu_s N is held exactly
    (static-hold: q2 drift 1.6e-8 deg, creep 6e-17 m/s, every metric passes against the reference
    on the case itself, tests/engines/test_pymunk.py); on breaking away the first sliding step is
    still at mu_s, mu_k from the next (the switch reads the slip of the step before, as
    mujoco-stiction and exudyn-stiction do).  Every other setting is pymunk-tangent's.
    """

    name = "pymunk-stiction"
    description = ("pymunk/Chipmunk2D, rigid circle on one kinematic segment turned to the bore's tangent every step, "
                   "friction mu_s after a stuck step and mu_k after a sliding one")
    capabilities = Capabilities(static_and_kinetic_friction=True, exact_bore_geometry=True, contact="rigid")

    def default_settings(self, case: Case) -> dict[str, Any]:
        """pymunk-tangent's settings (`PymunkTangent.default_settings`) with ``static_kinetic_switch``
        true (false gives pymunk-tangent's one-coefficient contact)."""
        return {**super().default_settings(case), "static_kinetic_switch": True}
