"""MuJoCo adapters: the journal as a sphere touching one plane that is turned before every step to be
the bore's tangent at the journal centre's direction.

(One module for both MuJoCo engines, and so a long one: they share the model, the stepping and the
read-out, written once; each adds its friction.)

Two engines:

* `MujocoNative` (``mujoco``): MuJoCo's own contact friction (condim 3, elliptic cone, one
  coefficient mu = mu_k); the case is aligned to mu_s = mu_k;
* `MujocoStiction` (``mujoco-stiction``): mu_s and mu_k.  ``friction_model = "switch"``
  (default): the same native contact, its coefficient set before every step to mu_s after a
  step that stuck and mu_k after one that slid; ``"frictionloss"``: a frictionless contact
  (condim 1) for N plus a fixed tendon whose rate is the slip speed, with MuJoCo's friction
  loss ``frictionloss = mu N`` set before every step (N from a probe solve of that step,
  ``normal_force_estimate``).

The mapping of the case onto MuJoCo, written down once:

* Units: SI throughout (m, kg, s, N, rad); MuJoCo computes in doubles.
* Axes: O, the bearing centre, is the world origin; x to the right, z up, gravity (0, 0, -g);
  the motion is in the x-z plane.  A direction (x, z) has the angle atan2(x, -z) from the
  downward vertical, counter-clockwise positive: q1 is that of the journal centre O'.
* Bodies and joints: one body, the pendulum, its frame origin at O', with three joints:
  slide x and slide z (the position of O') and a hinge about -y at O' (the angle q2,
  counter-clockwise positive).  ``<inertial>``: mass m = weight / g at (0, 0, -L), inertia J
  about the hinge axis (``diaginertia`` J J J; only the y entry acts in the plane).  The
  journal is a massless sphere geom of radius r at O'.  (Polar coordinates, a hinge at O, would
  make the slip's Jacobian constant but the mass matrix near-singular: m c^2 against m L^2 + J.)
* Bore: an infinite plane geom at distance R from O, on a mocap body at O.  Before every step
  the mocap body is turned about -y to the journal centre's current direction q1, so that the
  plane is the bore's tangent there: the sphere-plane distance is R - |OO'| - r, the gap of a
  circle in a circle, and the contact normal is radial, exactly, with one contact (MuJoCo
  collides convex shapes only; a bore is concave).  The collision of a step is computed at the
  state the step starts from, where the plane was just placed.  MuJoCo treats a mocap body as
  fixed during a step (no velocity in the contact Jacobian), as the bore is.
* Contact: an explicit ``<pair>`` journal-bore (neither geom collides with anything else, so
  no geom parameters are mixed), margin 0, MuJoCo's soft constraint with the solref/solimp of
  the settings (each of MuJoCo's vector attributes a named scalar setting).
* Outputs: q1 = atan2(x, -z), q2 = the hinge angle, q1' = (a2 . v_O') / |OO'| and slip =
  a2 . v_O' + r q2' with a2 = (cos q1, sin q1) (the velocity of the journal's material point
  at the contact along the tangent, Eq. 5).  Forces come from ``qfrc_constraint``: the slide
  joints' entries are the constraint force F on the body (the contact's, and the friction-loss
  tendon's, which acts along a2), so N = -F . a1 and the friction f_t = F . a2, exactly, for
  any cone.  ``normal_force`` and ``friction_torque`` (r f_t) are the impulses over the sample
  interval divided by it (MuJoCo holds a step's constraint force over the step); the contact
  fraction is, per sample, the share of its steps with N > 0.  A sample is ``rolling`` when its
  last step stuck: |f_t| strictly below its bound (mu N for the contact, ``frictionloss`` for
  the tendon; 1e-9 relative), the adapter's own force test (``mjData.efc_state`` reads CONE for
  the stuck elliptic contact, so it is not used), else ``sliding``.
* Start: the journal at rest at q1(0), q2(0), its centre pushed into the wall by the depth at
  which MuJoCo's contact holds it (radial acceleration of O' zero: probe solves and a secant
  step), with mu_s unless the probe's friction saturates: N(0) is the soft contact's own value
  (8.0085 N in the paper case, the reference's 8.0085 N).

Version switches (feature-detected in `_features`, never on version strings; the only ones the
version matrix 2.3.7 ... 4.1.0 needs): ``diagonal`` defaults to ``"exact"`` (MuJoCo's
``diagexact`` flag, 3.9 and later) and to ``"adapter"`` where the flag is missing (the adapter
writes the same diagonal for the normal row itself; the trajectories agree to round-off);
the ``ls_iterations`` option attribute (3.0 and later) is written only where MuJoCo knows it (2.3.7
rejects it); the integrators offered are the installed MuJoCo's (``discrete`` from 3.13).

The engine is imported on first use (`_mujoco`): loading this module does not need MuJoCo.  This
module imports only `Case`, `Trajectory` and the error types from `analytic`.
"""

from __future__ import annotations

import dataclasses
import importlib.metadata
import math
import platform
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
_RELATIVE = 1e-9  # "strictly below the bound"
_MAX_DEPTH = 100.0  # clearances: deeper is a divergence (MuJoCo's stock contact sinks up to ~12)
MINIMP, MAXIMP = 0.0001, 0.9999  # mjMINIMP, mjMAXIMP: MuJoCo clamps impedances to this range
MINVAL = 1e-15  # mjMINVAL: MuJoCo's stiffness is k = 1 / max(mjMINVAL, (dmax timeconst dampratio)^2)
DEADBEAT_DAMPRATIO = 0.5
DIAGONALS = ("exact", "adapter", "qpos0")
SOLVERS = ("PGS", "CG", "Newton")
CONES = ("pyramidal", "elliptic")
FRICTION_MODELS = ("switch", "frictionloss")
NORMAL_FORCE_ESTIMATES = ("solved", "previous", "extrapolated")
_INTEGRATORS = ("Euler", "RK4", "implicit", "implicitfast", "discrete")
_MAX_COUNT = 100_000  # iterations, ls_iterations, noslip_iterations
#: MuJoCo's own defaults (the XML reference: option and geom/pair attributes) for what a user who
#: does not tune runs; the adapter's step (MuJoCo's 2 ms timestep does not divide the 0.1 ms sampling).
_STOCK = {"solref_timeconst": 0.02, "solref_dampratio": 1.0, "solimp_dmin": 0.9, "solimp_dmax": 0.95,
          "solimp_width": 0.001, "solimp_midpoint": 0.5, "solimp_power": 2.0, "impratio": 1.0, "cone": "pyramidal",
          "diagonal": "qpos0", "solreffriction_timeconst": 0.0, "tolerance": 1e-8, "iterations": 100,
          "ls_iterations": 50, "noslip_iterations": 0, "integrator": "Euler", "solver": "Newton"}


@lru_cache(maxsize=1)
def _mujoco():
    """The mujoco module, imported on first use: loading this adapter does not need MuJoCo."""
    import mujoco

    return mujoco


@lru_cache(maxsize=1)
def _features() -> dict[str, Any]:
    """What the installed MuJoCo offers; the version switches are on these, never on version strings.

    * ``diagexact``: ``mjtEnableBit.mjENBL_DIAGEXACT`` (3.9 and later): the exact constraint
      diagonal at the current pose; else the adapter writes it (``diagonal = "adapter"``);
    * ``ls_iterations``: the ``MjOption`` attribute (3.0 and later; 2.3.7's MJCF parser rejects it);
    * ``integrators``: the names of the installed ``mjtIntegrator`` (``discrete`` from 3.13).
    """
    mujoco = _mujoco()
    return {
        "integrators": tuple(n for n in _INTEGRATORS if hasattr(mujoco.mjtIntegrator, "mjINT_" + n.upper())),
        "diagexact": hasattr(mujoco.mjtEnableBit, "mjENBL_DIAGEXACT"),
        "ls_iterations": hasattr(mujoco.MjOption(), "ls_iterations"),
    }


def mujoco_versions() -> dict[str, str]:
    """The ``mujoco`` module's version, and ``mujoco-core``'s where the release is split (4.0 on) and the
    bindings in use are that distribution's (an older ``mujoco`` carries its own, whatever else is installed)."""
    from pathlib import Path

    out = {"mujoco": _mujoco().__version__}
    try:
        core = importlib.metadata.distribution("mujoco-core")
    except importlib.metadata.PackageNotFoundError:
        return out
    import mujoco._functions as bindings

    site = Path(str(core.locate_file(""))).resolve()
    if site in Path(bindings.__file__).resolve().parents:
        out["mujoco-core"] = core.version
    return out


def _f(x: float) -> str:
    """A float as MJCF text, round-trip exact."""
    return repr(float(x))


def mobilities(case: Case) -> dict[str, float]:
    """Extremes of the journal's inverse inertia at the contact point, along the normal (A_nn) and the
    tangent (A_tt): the diagonal of J M^-1 J^T that MuJoCo's ``diagexact`` computes.

    With theta = q2 - q1 and the lever C - B* = (r - L cos theta) a1 - L sin theta a2 of the
    rigid body (m, J about B*): A_nn = 1/m + L^2 sin^2(theta) / J, A_tt = 1/m + (r - L cos theta)^2 / J,
    over |theta| <= 90 deg.  Rigid-body kinematics of the model, not the reference's equations.
    """
    m, J, L, r = case.mass, case.centroidal_inertia, case.arm_length, case.journal_radius
    theta = np.linspace(0.0, 0.5 * math.pi, 901)
    a_nn = 1 / m + (L * np.sin(theta)) ** 2 / J
    a_tt = 1 / m + (r - L * np.cos(theta)) ** 2 / J
    return {"a_nn_min": float(a_nn.min()), "a_nn_max": float(a_nn.max()), "a_tt_min": float(a_tt.min()),
            "a_tt_max": float(a_tt.max()), "ratio_max": float(np.max(a_nn / a_tt))}


def contact_frequency(case: Case) -> float:
    """f1 (Hz): the contact-angle chatter, q1 as a pendulum of length R - r with q2 free (this
    adapter's own small-oscillation estimate, used only to choose the step)."""
    return math.sqrt(case.gravity * case.pivot_inertia / (case.clearance * case.centroidal_inertia)) / (2 * math.pi)


def step_for(case: Case, per_period: int) -> float:
    """The largest 1e-4 s / n not above 1 / (per_period f1) (a divisor of the 1e-4 s sampling)."""
    return _SAMPLE_DT / math.ceil(_SAMPLE_DT * per_period * contact_frequency(case) - 1e-9)


def contact_impedance(dt: float, dampratio: float = DEADBEAT_DAMPRATIO) -> float:
    """The normal's impedance d (solimp dmin = dmax): the smallest power of 10 at which MuJoCo's stiffness
    k = 1 / max(mjMINVAL, (dmax timeconst dampratio)^2) at timeconst = 2 dt is not clamped by mjMINVAL (below
    that the stiffness stops following solref and dampratio stops acting): d >= sqrt(mjMINVAL) / (2 dt dampratio),
    at least mjMINIMP, at most mjMAXIMP."""
    d = 10.0 ** math.ceil(math.log10(math.sqrt(MINVAL) / (2 * dt * dampratio)) - 1e-9)
    return min(max(d, MINIMP), MAXIMP)


def friction_impratio(case: Case, d: float) -> float:
    """impratio: the friction rows' R_t = R_n / impratio at most 1 % of A_tt over the pendulum's reach,
    (1 - d)/d max(A_nn / A_tt) / 1e-2, rounded up to a power of 10 (at least 1)."""
    need = (1 - d) / d * mobilities(case)["ratio_max"] / 1e-2
    return max(1.0, 10.0 ** math.ceil(math.log10(need) - 1e-9))


class _MujocoJournal(StepEngine):
    """The model, the stepping and the read-out shared by both engines."""

    requires = Requires("mujoco")
    setting_units = {
        "solref_timeconst": "s", "solref_dampratio": "", "solimp_dmin": "", "solimp_dmax": "", "solimp_width": "m",
        "solimp_midpoint": "", "solimp_power": "", "solreffriction_timeconst": "s", "impratio": "", "iterations": "",
        "ls_iterations": "", "tolerance": "", "noslip_iterations": "", "noslip_tolerance": "", "bore_lead": "",
    }
    zero_means = {
        "noslip_iterations": "no NoSlip pass (MuJoCo's default)",
        "tolerance": "no early termination of the solver",
        "noslip_tolerance": "no early termination of NoSlip",
        "solreffriction_timeconst": "MuJoCo's default: the friction rows take solref",
        "bore_lead": "the bore at the journal centre's current direction",
    }

    def versions(self) -> dict[str, str]:
        return {**mujoco_versions(), "numpy": np.__version__, "python": platform.python_version()}

    # ------------------------------------------------------------------ settings
    def default_settings(self, case: Case) -> dict[str, Any]:
        """The expert settings, derived from the case (study: tests/benchmarks/README.md, "MuJoCo").

        MuJoCo's constraint in one line (Computation chapter, "Parameters"): the force is
        f = (A + R)^-1 (a_ref - a_u), A = J M^-1 J^T, R = (1 - d)/d diag(A) with d the impedance
        (solimp), a_ref = -b v - k d r (solref: b = 2 / (dmax timeconst), k = 1 / (dmax timeconst
        dampratio)^2; friction rows -b v only), and the friction rows of an elliptic cone have R
        divided by impratio.  A sliding contact's force lies on the cone, f_t = -mu f_n, and the
        cone turns the friction rows' unmet demand b |v_t| into normal force (f_n grows by
        ~mu b |v_t| / (A_nn + R_n)).  With MuJoCo's stock impedance (d ~ 0.9) and a friction
        reference tied to the step (b ~ 1/dt) that is tens of newtons at this slip speed
        (0.1 m/s): the journal is pushed off the wall, N arrives in spikes (82 % of the steps
        without contact).  So R_n is made large (a penalty-like normal) and R_t small (hard
        friction rows), each row's reference the deadbeat gain of the explicit step:

        * ``preset``: ``"expert"`` (these), ``"stock"`` or ``"stiff"`` (`presets`);
        * ``dt``: the largest 1e-4 s / n not above T1 / 40, T1 = 1 / f1 the period of the
          contact-angle chatter (4.2 ms here): 1e-4 s (as pymunk and Exudyn);
        * ``solref_timeconst`` = 2 dt (`derived_settings`: the smallest MuJoCo's refsafe keeps; it
          silently replaces anything smaller, the adapter refuses it) and ``solref_dampratio`` =
          0.5: with d small the penetration e obeys e'' = -(2 / timeconst) e' - e / (timeconst
          dampratio)^2 (Modeling chapter, solref), and semi-implicit Euler with dt (2/timeconst) = 1
          and (dt / (timeconst dampratio))^2 = 1 is deadbeat: an error is gone after one step, the
          nearest a soft constraint comes to a rigid one.  dampratio 1 (critical) keeps a 5000
          rad/s spring-damper that damps the chatter by 26 % at this step; 0.25 diverges;
        * ``solimp_dmax`` = d (`derived_settings`, `contact_impedance`: the smallest power of 10 at
          which MuJoCo's stiffness is not clamped by mjMINVAL = 1e-15; 1e-3 here) and
          ``solimp_dmin`` = ``solimp_dmax`` (flat, so ``solimp_width``, ``solimp_midpoint`` and
          ``solimp_power``, MuJoCo's 0.001, 0.5, 2, do nothing): R_n = (1 - d)/d A_nn is 1000 A_nn,
          and the cone's extra normal force ~1e-3 of the friction demand (no step without contact);
        * ``diagonal`` ``"exact"`` (MuJoCo >= 3.9: the ``diagexact`` flag, diag(A) at the current
          pose) or ``"adapter"`` where that flag is missing (the adapter writes the pendulum's
          ``body_invweight0`` before every step with A_nn at the current pose, what diagexact gives
          the normal row).  MuJoCo's stock approximation (``"qpos0"``: diag(A) frozen at qpos0,
          the pendulum hanging from O) is 1/9 of the true A_nn at 45 deg; with d this small the
          normal's gain per step is 9x too large and the explicit step diverges (bad qacc in 12 ms);
        * ``impratio`` (`derived_settings`, `friction_impratio`: R_t at most 1 % of A_tt; 1e7
          here): hard friction rows; a stuck contact creeps at ~R_t f_t / b, ~1/impratio;
        * ``solreffriction_timeconst`` = 2 dt / ``solimp_dmax`` (`derived_settings`; 0.2 s here):
          the friction rows' damping b = 2 / (dmax timeconst) = 1 / dt, deadbeat (a stuck slip is
          removed in one step; friction saturates above a slip of ~mu N A_tt dt, ~2 mm/s).  0 is
          MuJoCo's default (solref's: b = 1e7 / s here, and the journal bounces);
        * ``cone`` elliptic (a planar contact's friction is one direction; the pyramidal cone
          mixes normal and friction in every row and diverges with these rows);
        * ``integrator`` Euler, MuJoCo's semi-implicit Euler (implicitfast is identical here: it
          only adds derivatives of joint damping and actuators, none in this model; RK4 holds the
          bore and the friction set from Python through its four stages and fails 13 metrics);
          ``solver`` Newton, ``tolerance`` 1e-10 (Modeling chapter, "Solver settings": aggressive
          tolerances for accurate friction), MuJoCo's 100 ``iterations`` and 50 ``ls_iterations``
          (Newton takes 1-3 here; 1 iteration or 5 line-search iterations fail metrics);
          ``noslip_iterations`` 0 (the friction rows are already hard, the creep ~R_t f_t / b tiny:
          1.3e-8 m/s in the paper case; NoSlip, meant to remove slip, changes no metric at 1-10
          iterations and leaves static-hold's 1.6e-8 m/s creep as it is, study),
          ``noslip_tolerance`` MuJoCo's 1e-6; ``bore_lead`` 0 (the bore placed at the current
          direction, where the step's collision is computed; a lead of half a step or more tilts
          the normal by lead q1' dt, a tangential force that damps the chatter away).
        """
        dt = step_for(case, 40)
        settings = {
            "preset": "expert",
            "dt": dt,
            "integrator": "Euler",
            "solver": "Newton",
            "iterations": 100,
            "ls_iterations": 50,
            "tolerance": 1e-10,
            "noslip_iterations": 0,
            "noslip_tolerance": 1e-6,
            "solref_dampratio": DEADBEAT_DAMPRATIO,
            "solimp_width": 0.001,
            "solimp_midpoint": 0.5,
            "solimp_power": 2.0,
            "diagonal": "exact" if _features()["diagexact"] else "adapter",
            "cone": "elliptic",
            "bore_lead": 0.0,
            **self._model_defaults(case, dt),
        }
        for _ in range(3):  # the derived defaults, each from the others (as resolve_settings does)
            settings.update(self.derived_settings(case, settings))
        return settings

    def _model_defaults(self, case: Case, dt: float) -> dict[str, Any]:
        """The friction model's own defaults (none for the native contact)."""
        return {}

    def presets(self, case: Case) -> dict[str, dict[str, Any]]:
        """``expert`` (the defaults), ``stock``: MuJoCo's own contact settings, what a user who does not
        tune runs (`_STOCK`: solref (0.02, 1), solimp (0.9, 0.95, 0.001, 0.5, 2), pyramidal cone,
        impratio 1, the friction rows on solref, the stock diagonal at qpos0, Newton with
        tolerance 1e-8, 100 and 50 iterations, no NoSlip, Euler), with the adapter's step (MuJoCo's
        2 ms does not divide the 0.1 ms sampling), model and read-out; and ``stiff``: issue 14's
        native setup, a stiff contact tied to the step on MuJoCo's stock impedance (solref (2 dt, 1),
        solreffriction 2 dt, solimp 0.9 0.95, elliptic, impratio 1, the qpos0 diagonal), which bounces."""
        dt = self.default_settings(case)["dt"]
        stiff = {"solref_timeconst": 2 * dt, "solref_dampratio": 1.0, "solimp_dmin": 0.9, "solimp_dmax": 0.95,
                 "impratio": 1.0, "cone": "elliptic", "diagonal": "qpos0", "solreffriction_timeconst": 2 * dt}
        return {"expert": {}, "stock": dict(_STOCK), "stiff": stiff}

    def derived_settings(self, case: Case, settings: Mapping[str, Any]) -> dict[str, Any]:
        """The defaults that follow the step (MuJoCo's references are tied to it: a finer step with the
        coarser step's references is a different, softer contact): ``solref_timeconst`` = 2 dt,
        ``solimp_dmax`` = `contact_impedance` (dt, dampratio), ``solimp_dmin`` = ``solimp_dmax``,
        ``impratio`` = `friction_impratio` at the step's impedance, ``solreffriction_timeconst`` =
        2 dt / ``solimp_dmax`` (b = 1 / dt)."""
        dt = settings["dt"]
        d = contact_impedance(dt, settings.get("solref_dampratio", DEADBEAT_DAMPRATIO))
        dmax = settings.get("solimp_dmax", d)
        return {"solref_timeconst": 2 * dt, "solimp_dmax": d, "solimp_dmin": dmax, "impratio": friction_impratio(case, d),
                "solreffriction_timeconst": 2 * dt / dmax}

    def check_settings(self, case: Case, settings: Mapping[str, Any]) -> None:
        """MuJoCo's words and ranges, one-line `CaseError`s before anything is built."""
        s, features = settings, _features()
        version = _mujoco().__version__

        def bad(key: str, why: str) -> CaseError:
            return CaseError(f"engines.{self.name}.{key}", why)

        for key, allowed in (("integrator", features["integrators"]), ("solver", SOLVERS), ("cone", CONES),
                             ("diagonal", DIAGONALS)):
            if s[key] not in allowed:
                raise bad(key, f"expected one of {', '.join(allowed)} (MuJoCo {version}), got {s[key]!r}")
        for key in ("solimp_dmax", "solimp_dmin", "tendon_solimpfriction_dmin"):
            if key in s and not MINIMP <= s[key] <= MAXIMP:
                raise bad(key, f"an impedance in [{MINIMP}, {MAXIMP}] (MuJoCo clamps to that range), got {s[key]:g}")
        if not 0 < s["solimp_midpoint"] < 1:
            raise bad("solimp_midpoint", f"must lie in (0, 1), got {s['solimp_midpoint']:g}")
        if s["solimp_power"] < 1:
            raise bad("solimp_power", f"must be at least 1, got {s['solimp_power']:g}")
        timeconsts = ["solref_timeconst", "solreffriction_timeconst"]
        if s.get("friction_model") == "frictionloss":
            timeconsts.append("tendon_solreffriction_timeconst")
        for key in timeconsts:
            if s[key] != 0 and s[key] < 2 * s["dt"] * (1 - 1e-12):
                raise bad(key, f"{s[key]:g} s is below 2 dt = {2 * s['dt']:g} s, which MuJoCo's refsafe replaces by 2 dt "
                               "without a word; use at least 2 dt")
        if s["diagonal"] == "exact" and not features["diagexact"]:
            raise bad("diagonal", f"MuJoCo {version} has no diagexact flag (3.9 and later); use 'adapter'")
        if s["ls_iterations"] != 50 and not features["ls_iterations"]:
            raise bad("ls_iterations", f"MuJoCo {version} has no ls_iterations option (3.0 and later); leave it at 50")
        for key in ("iterations", "ls_iterations", "noslip_iterations"):
            if s[key] > _MAX_COUNT:
                raise bad(key, f"at most {_MAX_COUNT}, got {s[key]}")
        if s["bore_lead"] > 10:
            raise bad("bore_lead", f"the bore's lead in steps, at most 10 (0: the current direction), got {s['bore_lead']:g}")

    def aligned_parameters(self, case: Case, settings: Mapping[str, Any] | None = None) -> dict[str, float]:
        """The values MuJoCo is given (SI), and the derived quantities the defaults rest on."""
        s = resolve_settings(self, case) if settings is None else settings
        friction_tc = s["solreffriction_timeconst"] or s["solref_timeconst"]
        return {
            "gravity_z": -case.gravity, "mass": case.mass, "inertia_y": case.centroidal_inertia,
            "inertial_pos_z": -case.arm_length, "sphere_radius": case.journal_radius, "plane_distance": case.bearing_radius,
            "friction": self._contact_mu(case), "contact_frequency_hz": contact_frequency(case),
            "friction_damping_b": 2 / (s["solimp_dmax"] * max(friction_tc, 2 * s["dt"])),
            "normal_mode_rad_s": 1 / (max(s["solref_timeconst"], 2 * s["dt"]) * s["solref_dampratio"]),
            **mobilities(case), "dt": s["dt"],
        }

    def alignment_notes(self, case: Case, **overrides: Any) -> list[str]:
        s = resolve_settings(self, case, overrides)
        notes = [
            "MuJoCo's soft contact (no rigid contact): the normal force is "
            + ("a stiff spring-damper on the penetration (the small impedance solimp_dmax makes it penalty-like)"
               if self.run_capabilities(s).contact == "penalty" else "a soft constraint (solref, solimp)")
            + "; friction regularized as configured: a stuck contact creeps (about R_t f_t / b, scaling as "
            "1/impratio; 1.6e-8 m/s in static-hold at impratio 1e7, a held load; MuJoCo's NoSlip post-solver, "
            "noslip_iterations, is meant to remove slip, and 1-10 iterations leave this creep unchanged here)"
            ", and friction saturates only above a slip of ~mu N A_tt dt; eps_roll, eps_slip and "
            "the transition phase have no counterpart; samples are rolling (the last step's friction strictly inside "
            "its bound, the adapter's force test; mjData.efc_state is not used) or sliding",
            "the concave bore is emulated: MuJoCo collides convex geoms only, so the journal (a sphere) touches a "
            "plane on a mocap body turned before every step to the journal centre's direction, the bore's tangent "
            "there (exact gap and radial normal where the step's collision is evaluated, at its start)",
        ]
        if s.get("friction_model") != "frictionloss":
            notes.append("while sliding, MuJoCo's cone adds the friction rows' unmet demand to N (with a small impedance "
                         "d and hard friction rows a small share; at MuJoCo's stock d ~ 0.9 it makes the journal bounce)")
        if s["integrator"] == "RK4":
            notes.append("RK4 is not valid here: the bore, the friction coefficient and the tendon are set from Python "
                         "once per step and held through RK4's four stages (MuJoCo runs no user code before a stage's "
                         "kinematics and collision), and the deadbeat references are for a one-stage step")
        if s["cone"] == "pyramidal":
            notes.append("pyramidal cone: every row mixes normal and friction (MuJoCo's stock cone; with impratio > 1 "
                         "or a small impedance it diverges here)")
        if s["diagonal"] == "qpos0":
            notes.append("MuJoCo's stock constraint diagonal, frozen at qpos0 (the pendulum hanging from O): 1/9 of the "
                         "true A_nn at 45 deg")
        return notes + self._friction_notes(case, s)

    def run_capabilities(self, settings: Mapping[str, Any]) -> Capabilities:
        """What these settings make of MuJoCo's soft contact: ``contact`` "penalty" where the normal's
        impedance d (solimp_dmin, solimp_dmax) is at most 0.5, i.e. its regularizer R_n = (1 - d)/d A_nn
        is at least A_nn and the normal row acts as a spring-damper on the penetration (the expert's
        d = 1e-3: R_n = 1000 A_nn), else "soft-constraint" (MuJoCo's stock d ~ 0.9: R_n = 0.11 A_nn,
        mostly a constraint).  ``regularized_friction`` stays true: MuJoCo's friction rows are soft
        constraints, and the NoSlip post-solver, which its docs say prevents slip, leaves the creep
        unchanged here (static-hold, mujoco-stiction: 1.60e-8 m/s at 0 and at 3 iterations; study)."""
        penalty = max(settings["solimp_dmin"], settings["solimp_dmax"]) <= 0.5
        return dataclasses.replace(self.capabilities, contact="penalty" if penalty else "soft-constraint")

    def _friction_notes(self, case: Case, s: Mapping[str, Any]) -> list[str]:
        if case.mu_static == case.mu_kinetic:
            return []
        return [f"one friction coefficient per contact: mu = mu_kinetic = {case.mu_kinetic:g} also while sticking; "
                f"mu_static = {case.mu_static:g} is not represented (reference run with mu_static = mu_kinetic)"]

    # ------------------------------------------------------------------ the model
    def _contact_mu(self, case: Case) -> float:
        return case.mu_kinetic

    def _condim(self, s: Mapping[str, Any]) -> int:
        return 3

    def _mjcf(self, case: Case, s: Mapping[str, Any]) -> str:
        """The MJCF text of the model (see the module docstring)."""
        R, r, L = case.bearing_radius, case.journal_radius, case.arm_length
        m, J, g = case.mass, case.centroidal_inertia, case.gravity
        mu, condim = self._contact_mu(case), self._condim(s)
        solref = f"{_f(s['solref_timeconst'])} {_f(s['solref_dampratio'])}"
        solimp = " ".join(_f(s[k]) for k in ("solimp_dmin", "solimp_dmax", "solimp_width", "solimp_midpoint", "solimp_power"))
        friction_ref = (f' solreffriction="{_f(s["solreffriction_timeconst"])} 1"'
                        if condim > 1 and s["solreffriction_timeconst"] > 0 else "")
        flag = '<flag diagexact="enable"/>' if s["diagonal"] == "exact" else ""
        ls = f'ls_iterations="{s["ls_iterations"]}" ' if _features()["ls_iterations"] else ""
        tendon = ""
        if s.get("friction_model") == "frictionloss":
            d = _f(s["tendon_solimpfriction_dmin"])
            q1 = case.q1_initial
            tendon = f"""
  <tendon>
    <fixed name="slip" frictionloss="1" solreffriction="{_f(s['tendon_solreffriction_timeconst'])} 1" solimpfriction="{d} {d} 0.001 0.5 2">
      <joint joint="x" coef="{_f(math.cos(q1))}"/>
      <joint joint="z" coef="{_f(math.sin(q1))}"/>
      <joint joint="q2" coef="{_f(r)}"/>
    </fixed>
  </tendon>"""
        return f"""<mujoco model="journal-bearing pendulum">
  <compiler angle="radian"/>
  <option timestep="{_f(s['dt'])}" gravity="0 0 {_f(-g)}" integrator="{s['integrator']}" cone="{s['cone']}"
          impratio="{_f(s['impratio'])}" solver="{s['solver']}" iterations="{s['iterations']}"
          {ls}tolerance="{_f(s['tolerance'])}"
          noslip_iterations="{s['noslip_iterations']}" noslip_tolerance="{_f(s['noslip_tolerance'])}">{flag}</option>
  <worldbody>
    <body name="bore" mocap="true">
      <geom name="bore" type="plane" pos="0 0 {_f(-R)}" size="0 0 {_f(R)}" contype="0" conaffinity="0"/>
    </body>
    <body name="pendulum">
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="z" type="slide" axis="0 0 1"/>
      <joint name="q2" type="hinge" axis="0 -1 0"/>
      <inertial pos="0 0 {_f(-L)}" mass="{_f(m)}" diaginertia="{_f(J)} {_f(J)} {_f(J)}"/>
      <geom name="journal" type="sphere" size="{_f(r)}" mass="0" contype="0" conaffinity="0"/>
    </body>
  </worldbody>
  <contact>
    <pair geom1="journal" geom2="bore" condim="{condim}" friction="{_f(mu)} {_f(mu)} 0 0 0" margin="0" gap="0"
          solref="{solref}"{friction_ref} solimp="{solimp}"/>
  </contact>{tendon}
</mujoco>"""

    # ------------------------------------------------------------------ running
    def simulate(self, case: Case, t_end: float = 15.0, sample_dt: float = 1e-4, progress: Progress | None = None,
                 **overrides: Any) -> Trajectory:
        """`StepEngine.simulate`, plus the ``friction_torque`` channel (r f_t, the impulse over the sample),
        and in ``meta``: ``contact`` (extremes of |OO'| - (R - r), steps without contact), ``stick_threshold``
        (the relative margin of the stuck test) and, if any step had no contact, a ``contact_lost`` event at
        the first such sample."""
        self._torques: list[np.ndarray] = []
        self._warnings: list[str] = []
        mujoco = _mujoco()
        handler = hasattr(mujoco, "set_mju_user_warning")  # MuJoCo's warnings to the error, not to ./MUJOCO_LOG.TXT
        if handler:
            previous = mujoco.get_mju_user_warning()
            mujoco.set_mju_user_warning(self._warnings.append)
        try:
            tr = super().simulate(case, t_end, sample_dt, progress, **overrides)
        finally:
            self._model = self._data = self._views = self._invweight = None
            if handler:
                mujoco.set_mju_user_warning(previous)
        per_sample = int(round(sample_dt / tr.meta["settings"]["dt"]))
        fraction = tr.contact_fraction
        contact = {"max_penetration": self._depth[1], "min_penetration": self._depth[0], "clearance": case.clearance,
                   "steps_without_contact": int(round(float(np.sum(1.0 - fraction[1:])) * per_sample)),
                   "steps": int((len(tr) - 1) * per_sample)}
        meta: dict[str, Any] = {"contact": contact, "stick_threshold": _RELATIVE}
        lost = np.flatnonzero(fraction < 1.0)
        if lost.size:
            meta["events"] = sorted(tr.meta["events"] + [{"t": float(tr.t[lost[0]]), "kind": "contact_lost"}], key=lambda e: e["t"])
            meta["message"] = f"reached t_end; steps without contact (N = 0) from the sample at t = {tr.t[lost[0]]:.6g} s on"
        torque = case.journal_radius * np.concatenate(self._torques)
        return dataclasses.replace(tr, friction_torque=torque).with_meta(**meta)

    def _build(self, case: Case, s: Mapping[str, Any]) -> tuple[float, ...]:
        mujoco = _mujoco()
        self._case, self._s = case, s
        try:
            model = mujoco.MjModel.from_xml_string(self._mjcf(case, s))
        except ValueError as exc:  # an MJCF attribute this MuJoCo does not know: one line
            raise SimulationError(f"{self.name}: MuJoCo {mujoco.__version__} rejected the model: "
                                  f"{str(exc).strip().splitlines()[0]}") from None
        data = mujoco.MjData(model)
        self._model, self._data = model, data
        self._views = (memoryview(data.qpos), memoryview(data.qvel), memoryview(data.qfrc_constraint),
                       memoryview(data.mocap_quat.reshape(-1)), memoryview(model.pair_friction.reshape(-1)),
                       memoryview(model.wrap_prm) if model.nwrap else None,
                       memoryview(model.tendon_frictionloss) if model.ntendon else None)
        self._body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "pendulum")
        self._invweight = memoryview(model.body_invweight0.reshape(-1)) if s["diagonal"] == "adapter" else None
        model_kind = s.get("friction_model")
        self._switch, self._frictionloss = model_kind == "switch", model_kind == "frictionloss"
        self._extrapolate = s.get("normal_force_estimate") == "extrapolated"
        self._solved = s.get("normal_force_estimate") == "solved"
        self._mu_s, self._mu_k = (case.mu_static, case.mu_kinetic) if model_kind else (case.mu_kinetic,) * 2
        self._depth = [math.inf, -math.inf]
        n, ft = self._start(case, s)
        self._badqacc = data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number
        self._time = 0.0
        stuck = abs(ft) < self._bound * (1 - _RELATIVE) if n > 0 else False
        self._stuck, self._n_prev, self._n_prev2 = stuck, n, n
        return (*data.qpos.tolist(), *data.qvel.tolist(), n, 1.0 if n > 0 else 0.0, 1.0 if stuck else 0.0, ft)

    def _set_state(self, case: Case, depth: float) -> None:
        data = self._data
        q1 = case.q1_initial
        rho = case.clearance + depth
        data.qpos[:] = (rho * math.sin(q1), -rho * math.cos(q1), case.q2_initial)
        v1 = case.clearance * case.q1dot_initial
        data.qvel[:] = (v1 * math.cos(q1), v1 * math.sin(q1), case.q2dot_initial)

    def _forces(self) -> tuple[float, float, float]:
        """(N, f_t, radial acceleration of O') of the last solve, from the state's direction."""
        data = self._data
        x, z = data.qpos[0], data.qpos[1]
        rho = math.hypot(x, z)
        sq, cq = x / rho, -z / rho
        fx, fz = data.qfrc_constraint[0], data.qfrc_constraint[1]
        return fz * cq - fx * sq, fx * cq + fz * sq, data.qacc[0] * sq - data.qacc[1] * cq

    def _prepare_step(self, n_est: float, stuck: bool) -> None:
        """Place the bore and set the friction for the step from the current state (not the hot loop's path)."""
        model, data = self._model, self._data
        x, z = data.qpos[0], data.qpos[1]
        q1 = math.atan2(x, -z)
        data.mocap_quat[0] = (math.cos(0.5 * q1), 0.0, -math.sin(0.5 * q1), 0.0)
        mu = self._mu_s if stuck else self._mu_k
        if self._invweight is not None:
            self._invweight[2 * self._body] = self._normal_mobility(q1, data.qpos[2])
        if self._frictionloss:
            adr = model.tendon_adr[0]
            model.wrap_prm[adr], model.wrap_prm[adr + 1] = math.cos(q1), math.sin(q1)
            model.tendon_frictionloss[0] = mu * n_est if n_est > 0 else 0.0
            self._bound = model.tendon_frictionloss[0]
        else:
            model.pair_friction[0, 0] = model.pair_friction[0, 1] = mu
            self._bound = math.inf  # set from N after the solve
        self._mu = mu

    def _normal_mobility(self, q1: float, q2: float) -> float:
        """A_nn at the current pose (`mobilities`), what ``diagexact`` gives the normal row."""
        case = self._case
        return 1 / case.mass + (case.arm_length * math.sin(q2 - q1)) ** 2 / case.centroidal_inertia

    def _start(self, case: Case, s: Mapping[str, Any]) -> tuple[float, float]:
        """Place the journal where the soft contact holds it at rest and return (N, f_t) of the first step.

        The depth: MuJoCo's rest depth under g, (1 - dmin) g (timeconst dampratio)^2 (Modeling chapter,
        solref), then corrected by one secant step on the radial acceleration of O' (zero for a journal
        that stays on the bore); the friction of the first step: mu_s (the journal starts at rest) if the
        probe's friction stays strictly inside its bound, else mu_k (it slides from the start), with the
        friction loss's bound mu N from the probe."""
        model, data, forward = self._model, self._data, _mujoco().mj_forward
        tc = max(s["solref_timeconst"], 2 * s["dt"])
        depth0 = (1 - s["solimp_dmin"]) * case.gravity * (tc * s["solref_dampratio"]) ** 2

        def probe(depth: float, stuck: bool, n_est: float) -> tuple[float, float, float]:
            for _ in range(3 if self._frictionloss else 1):  # N and the friction loss's bound, to a fixed point
                self._set_state(case, depth)
                self._prepare_step(n_est, stuck)
                forward(model, data)
                n_est = self._forces()[0]
            n, ft, radial = self._forces()
            if not self._frictionloss:
                self._bound = self._mu * n
            return n, ft, radial

        n, ft, a1 = probe(depth0, True, 0.0)
        stuck = abs(ft) < self._bound * (1 - _RELATIVE)  # at rest: mu_s, unless its friction saturates
        if not stuck:
            n, ft, a1 = probe(depth0, False, n)
        # secant steps on the radial acceleration (a nonlinear impedance, solimp width, needs a few)
        (d_a, a_a), (d_b, a_b) = (depth0, a1), (2 * depth0, probe(2 * depth0, stuck, n)[2])
        for _ in range(20):
            if a_b == a_a or abs(a_b) <= 1e-12 * case.gravity:
                break
            depth = d_b - a_b * (d_b - d_a) / (a_b - a_a)
            if not 0 < depth < _MAX_DEPTH * case.clearance:
                break
            (d_a, a_a), (d_b, a_b) = (d_b, a_b), (depth, probe(depth, stuck, n)[2])
        depth = d_b if 0 < d_b < _MAX_DEPTH * case.clearance else depth0
        n, ft, _ = probe(depth, stuck, n)
        return n, ft

    def _advance(self, samples: int, per_sample: int, dt: float, out: array) -> None:
        """`_advance_loop`, and MuJoCo's own instability guard: a bad qacc makes MuJoCo reset the data to
        qpos0 (O' at O) with a warning; that is reported as a `SimulationError`."""
        data, mujoco = self._data, _mujoco()
        start = self._time
        self._time += samples * per_sample * dt
        try:
            self._advance_loop(samples, per_sample, dt, out)
            failed = False
        except ZeroDivisionError:  # |OO'| = 0: the reset state
            failed = True
        if failed or data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number > self._badqacc:
            warning = self._warnings[0] if self._warnings else ""  # "Nan, Inf or huge value in QACC at DOF 1. ... Time = 0.0064."
            said, _, when = warning.partition(". The simulation is unstable. Time = ")
            where = f"at t = {when.rstrip('.')} s" if when else f"between t = {start:.6g} and {self._time:.6g} s"
            raise SimulationError(f"{self.name}: MuJoCo reset the simulation (bad qacc) {where}" + (f" ({said})" if said else "")
                                  + f"; step {dt:g} s too large for the contact settings?")

    def _advance_loop(self, samples: int, per_sample: int, dt: float, out: array) -> None:
        """The hot loop: place the bore (and set the friction), step, read N and f_t, all through memoryviews
        (``mjData.efc_force`` costs ~1.3 us a read from Python, a view of changing size; ``qfrc_constraint``
        through a memoryview ~0.1 us)."""
        mujoco = _mujoco()
        model, data = self._model, self._data
        qpos, qvel, qfrc, quat, pair, wrap, loss = self._views
        step, hypot, sqrt, cos, sin, atan2 = mujoco.mj_step, math.hypot, math.sqrt, math.cos, math.sin, math.atan2
        lead = self._s["bore_lead"] * dt
        invweight, iw = self._invweight, 2 * self._body
        inv_m, l2_j = 1.0 / self._case.mass, self._case.arm_length ** 2 / self._case.centroidal_inertia
        mu_s, mu_k, switch, frictionloss, extrapolate = self._mu_s, self._mu_k, self._switch, self._frictionloss, self._extrapolate
        solved, forward = self._solved, mujoco.mj_forward
        keep = 1.0 - _RELATIVE
        ix = int(model.tendon_adr[0]) if frictionloss else 0
        stuck, n_prev, n_prev2, mu, bound = self._stuck, self._n_prev, self._n_prev2, self._mu, self._bound
        for _ in range(samples):
            nsum = tsum = 0.0
            ncount = 0
            for _ in range(per_sample):
                x = qpos[0]
                z = qpos[1]
                rho = hypot(x, z)
                sq, cq = x / rho, -z / rho  # sin q1, cos q1
                if lead:  # the direction predicted lead seconds ahead, q1 + q1' lead
                    half = 0.5 * (atan2(x, -z) + lead * (qvel[0] * cq + qvel[1] * sq) / rho)
                    quat[0] = cos(half)
                    quat[2] = -sin(half)
                else:  # the mocap quaternion (cos q1/2, 0, -sin q1/2, 0), from the half-angle formulas
                    norm = sqrt(2.0 + 2.0 * cq)
                    quat[0] = (1.0 + cq) / norm
                    quat[2] = -sq / norm
                if invweight is not None:  # diag(A) of the normal row at this pose (as diagexact)
                    a = qpos[2]
                    sin_theta = sin(a) * cq - cos(a) * sq  # sin(q2 - q1)
                    invweight[iw] = inv_m + l2_j * sin_theta * sin_theta
                if frictionloss:
                    wrap[ix] = cq
                    wrap[ix + 1] = sq
                    n_est = 2.0 * n_prev - n_prev2 if extrapolate else n_prev
                    bound = (mu_s if stuck else mu_k) * n_est if n_est > 0.0 else 0.0
                    loss[0] = bound
                    if solved:  # a probe solve of this step with that bound, then its N
                        forward(model, data)
                        n_est = qfrc[1] * cq - qfrc[0] * sq
                        bound = (mu_s if stuck else mu_k) * n_est if n_est > 0.0 else 0.0
                        loss[0] = bound
                elif switch:
                    want = mu_s if stuck else mu_k
                    if want != mu:
                        pair[0] = pair[1] = mu = want
                step(model, data)
                fx = qfrc[0]
                fz = qfrc[1]
                n = fz * cq - fx * sq
                ft = fx * cq + fz * sq
                if n > 0.0:
                    nsum += n
                    ncount += 1
                    if not frictionloss:
                        bound = mu * n
                    stuck = abs(ft) < bound * keep
                else:
                    n = 0.0
                    stuck = False
                tsum += ft
                n_prev2, n_prev = n_prev, n
            out.extend((*qpos.tolist(), *qvel.tolist(), nsum / per_sample, ncount / per_sample, 1.0 if stuck else 0.0,
                        tsum / per_sample))
        self._stuck, self._n_prev, self._n_prev2, self._mu, self._bound = stuck, n_prev, n_prev2, mu, bound

    def _outputs(self, records: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, ...]:
        case = self._case
        x, z, a, vx, vz, w, normal, fraction, stuck, ft = records.T
        rho = np.hypot(x, z)
        q1 = np.arctan2(x, -z)
        along = vx * np.cos(q1) + vz * np.sin(q1)
        depth = rho - case.clearance
        lost = np.flatnonzero(depth > _MAX_DEPTH * case.clearance)
        if lost.size:  # a soft contact may sink several clearances (MuJoCo's stock solref: up to ~12); this is a divergence
            i = lost[0]
            raise SimulationError(f"{self.name}: the journal went through the bore (|OO'| = {rho[i] / case.clearance:.3g} "
                                  f"clearances) at t = {t[i]:.6g} s; step {self._s['dt']:g} s too large or contact too soft?")
        if depth.size:
            self._depth[0], self._depth[1] = min(self._depth[0], float(depth.min())), max(self._depth[1], float(depth.max()))
        self._torques.append(ft.copy())
        return q1, a, along / rho, w, normal, along + case.journal_radius * w, stuck > 0.5, fraction


class MujocoNative(_MujocoJournal):
    """MuJoCo's contact friction: condim 3, elliptic cone, one coefficient (mu_k)."""

    name = "mujoco"
    description = ("MuJoCo, sphere on a mocap plane turned to the bore's tangent every step, native elliptic contact "
                   "friction (penalty-like normal, hard friction rows), mu_k only")
    #: the expert settings' (`run_capabilities` derives them from the settings in force)
    capabilities = Capabilities(static_and_kinetic_friction=False, exact_bore_geometry=True, contact="penalty",
                                regularized_friction=True)


class MujocoStiction(_MujocoJournal):
    """mu_s and mu_k (``friction_model``, see the module docstring)."""

    name = "mujoco-stiction"
    description = ("MuJoCo, sphere on a mocap plane turned to the bore's tangent every step, native elliptic contact "
                   "friction with its coefficient set to mu_s after a stuck step and mu_k after a sliding one")
    #: the expert settings' (`run_capabilities` derives them from the settings in force)
    capabilities = Capabilities(static_and_kinetic_friction=True, exact_bore_geometry=True, contact="penalty",
                                regularized_friction=True)
    setting_units = {**_MujocoJournal.setting_units, "tendon_solimpfriction_dmin": "", "tendon_solreffriction_timeconst": "s"}

    def _model_defaults(self, case: Case, dt: float) -> dict[str, Any]:
        """`MujocoNative`'s settings (`_MujocoJournal.default_settings`), plus the friction model's.

        * ``friction_model`` ``"switch"``: the native contact, its coefficient set before every
          step to mu_s if the step before stuck (friction strictly inside the cone), else mu_k: N
          and friction from the same solve.  ``"frictionloss"``: the tendon (module docstring), the
          check (every metric within 0.3 % of its tolerance of the switch's value);
        * ``normal_force_estimate`` (frictionloss only): ``"solved"``: the bound mu N comes from a
          probe solve of the step itself (``mj_forward`` with the bound from the step before, then
          its N; twice the cost).  The friction loss's bound is an input of MuJoCo's solve, so N of
          the same step is not otherwise available: with N of the step before (``"previous"``) the
          friction lags N by a step and pumps the chatter (+565 % at 1e-4 s, +102 % at 1e-5 s);
          extrapolated from the two steps before (``"extrapolated"``, 2 N_k - N_(k-1)) turns the
          deadbeat normal's step-to-step variation into a bounce;
        * ``tendon_solimpfriction_dmin`` (frictionloss only) 0.9999, mjMAXIMP: nothing couples
          the friction loss to N, so it can be as hard as MuJoCo allows;
          ``tendon_solreffriction_timeconst`` = 2 dt / ``tendon_solimpfriction_dmin`` (follows the
          step): b = 1 / dt, deadbeat.
        """
        return {"friction_model": "switch", "normal_force_estimate": "solved", "tendon_solimpfriction_dmin": MAXIMP,
                "tendon_solreffriction_timeconst": 2 * dt / MAXIMP}

    def derived_settings(self, case: Case, settings: Mapping[str, Any]) -> dict[str, Any]:
        """`_MujocoJournal.derived_settings`, and ``tendon_solreffriction_timeconst`` = 2 dt / tendon d."""
        return {**super().derived_settings(case, settings),
                "tendon_solreffriction_timeconst": 2 * settings["dt"] / settings.get("tendon_solimpfriction_dmin", MAXIMP)}

    def check_settings(self, case: Case, settings: Mapping[str, Any]) -> None:
        for key, allowed in (("friction_model", FRICTION_MODELS), ("normal_force_estimate", NORMAL_FORCE_ESTIMATES)):
            if settings[key] not in allowed:
                raise CaseError(f"engines.{self.name}.{key}", f"expected one of {', '.join(allowed)}, got {settings[key]!r}")
        super().check_settings(case, settings)

    def _contact_mu(self, case: Case) -> float:
        return case.mu_static

    def _condim(self, s: Mapping[str, Any]) -> int:
        return 1 if s["friction_model"] == "frictionloss" else 3

    def aligned_parameters(self, case: Case, settings: Mapping[str, Any] | None = None) -> dict[str, float]:
        s = resolve_settings(self, case) if settings is None else settings
        return {**super().aligned_parameters(case, s), "mu_static": case.mu_static, "mu_kinetic": case.mu_kinetic}

    def _friction_notes(self, case: Case, s: Mapping[str, Any]) -> list[str]:
        notes = []
        if s["friction_model"] == "frictionloss":
            estimate = {"solved": "from a probe solve of the same step (twice the cost)",
                        "extrapolated": "extrapolated from the two steps before",
                        "previous": "of the step before (the friction lags N by a step)"}[s["normal_force_estimate"]]
            notes.append("friction-loss tendon: a frictionless contact gives N, a tendon on the slip speed the friction, "
                         f"regularized (a stuck contact creeps); frictionloss = mu N with N {estimate}")
        return notes + [f"mu_s / mu_k switch: mu_s = {case.mu_static:g} from the step after one that stuck (friction strictly "
                        f"below its bound), mu_k = {case.mu_kinetic:g} from the step after one that slid"]
