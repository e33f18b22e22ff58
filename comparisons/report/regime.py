"""What the exact model does in the case's regime, in numbers: where its motion ends, a balanced rotor's
stop against the closed form (and why they differ), and how close the sliding equations come to Painlevé's
paradox.  Computed from the reference on the case itself, for every report (the suite's regime notes)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from analytic.case import Case
from analytic.equations import coulomb
from analytic.trajectory import Trajectory

from .. import metrics
from .results import ComparisonResult

DEG = metrics.DEG


@dataclass(frozen=True)
class RegimeFact:
    """One statement about the reference in this regime: a short name, the sentence, its numbers (SI)."""

    name: str
    text: str
    numbers: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "text": self.text, "numbers": self.numbers}


def painleve_floor(case: Case) -> float:
    """The smallest q2'' coefficient of the sliding equations over its frictionless value that any state can
    reach: 1 - mu_k / mu*, mu* = min over d of (J + m L^2 sin^2 d) / |m L sin d (L cos d - r)| (d = q2 - q1,
    `coulomb.sliding_denominator`), on a 1e-5 rad grid of d; 1 for a balanced rotor (no coupling)."""
    m, L, r, J = case.mass, case.arm_length, case.journal_radius, case.centroidal_inertia
    d = np.linspace(-math.pi, math.pi, 628319)
    g = np.abs(m * L * np.sin(d) * (L * np.cos(d) - r))
    if not np.any(g > 0):
        return 1.0
    mu_star = float(np.min((J + m * L * L * np.sin(d) ** 2)[g > 0] / g[g > 0]))
    return 1.0 - case.mu_kinetic / mu_star


def painleve_ratios(case: Case, q1: np.ndarray, q2: np.ndarray, friction_dir: np.ndarray) -> np.ndarray:
    """`coulomb.painleve_ratio` at every sample at once: the same operations in the same order (so the same
    values to the last bit; `tests/comparisons` checks it), without a compiled call per sample (~0.5 s on a
    15 s run, and the kernel's load in a fresh process)."""
    p = coulomb.params(case)
    m, J, r, L, mu_k = (p[i] for i in (coulomb._M, coulomb._J, coulomb._R_J, coulomb._L, coulomb._MUK))
    d = q2 - q1
    sd, cd = np.sin(d), np.cos(d)
    k = friction_dir * mu_k
    return (m * L * L * sd * sd + k * m * L * sd * (L * cd - r) + J) / (J + m * L * L * sd * sd)


def smallest_painleve_ratio(case: Case, tr: Trajectory) -> tuple[float, float] | None:
    """(ratio, t): the smallest `coulomb.painleve_ratio` at the reference's sliding and transition samples,
    with the friction direction acting there (None if it never slides)."""
    sel = np.flatnonzero((tr.phase != "rolling") & (tr.friction_torque != 0))
    if not sel.size:
        return None
    ratios = painleve_ratios(case, tr.q1[sel], tr.q2[sel], np.sign(tr.friction_torque[sel]))
    k = int(np.argmin(ratios))
    return float(ratios[k]), float(tr.t[sel[k]])


def regime_facts(result: ComparisonResult) -> list[RegimeFact]:
    """The facts of `result`'s case, from its reference (none if the reference did not run)."""
    case, ref = result.case, result.reference
    if ref is None:
        return []
    if not metrics.has_swing(case):
        return [_spin_down(case, ref)]
    return [_motion_end(case, ref), _painleve(case, ref)]


def _motion_end(case: Case, ref: Trajectory) -> RegimeFact:
    rest = metrics.rest_state(case, ref)
    band = rest["band_rad"]
    if rest["at_rest"] and rest["rest_time_s"] <= ref.t[0] + metrics.rolling_period(case):
        moved = float(np.max(np.abs(ref.q1 - ref.q1[0]))) * case.bearing_radius
        q2 = float(np.max(np.abs(ref.q2 - ref.q2[0])))
        return RegimeFact("hold", f"holds the load from the release: the contact moves {moved:.2g} m, q2 {q2 * DEG:.2g} deg "
                          f"(a held contact rocks within {band * DEG:.3g} deg); the friction it needs is |F|/N = "
                          f"{abs(math.tan(case.q1_initial)):.3g} against mu_s = {case.mu_static:g}",
                          {"contact_moved_m": moved, "q2_moved_rad": q2, "friction_needed": abs(math.tan(case.q1_initial))})
    if rest["at_rest"]:
        return RegimeFact("rest", f"comes to rest at {rest['rest_time_s']:.4g} s at q2 = {rest['final_angle_rad'] * DEG:.4g} deg "
                          f"and is held (drift {rest['creep_rad'] * DEG:+.2g} deg over the hold, rocking within "
                          f"{rest['rock_peak_to_peak_rad'] * DEG:.2g} deg)",
                          {"rest_time_s": rest["rest_time_s"], "final_angle_rad": rest["final_angle_rad"],
                           "creep_rad": rest["creep_rad"]})
    ends = metrics.pendulum_swing_ends(case, ref.t, ref.q2, ref.q2dot)
    last = float(abs(ends.q2[-1])) if len(ends.q2) else math.nan
    return RegimeFact("swinging", f"still swings at t_end = {ref.t[-1]:g} s: {len(ends.q2)} swing ends, the last at "
                      f"|q2| = {last * DEG:.4g} deg", {"swing_ends": len(ends.q2), "last_amplitude_rad": last})


def _painleve(case: Case, ref: Trajectory) -> RegimeFact:
    floor = painleve_floor(case)
    met = smallest_painleve_ratio(case, ref)
    if met is None:
        return RegimeFact("painleve", f"never slides; the sliding equations' Painlevé ratio could fall to {floor:.3f}",
                          {"floor": floor, "smallest": None})
    ratio, t = met
    return RegimeFact("painleve", f"the smallest Painlevé ratio met while sliding is {ratio:.3f} (t = {t:.4g} s; 1 without "
                      f"friction, 0 at the paradox), above the floor 1 - mu_k/mu* = {floor:.3f} that any state could reach",
                      {"smallest": ratio, "t_s": t, "floor": floor})


def _spin_down(case: Case, ref: Trajectory) -> RegimeFact:
    closed = metrics.spin_down_closed_form(case)
    run = metrics.spin_down(case, ref, closed)
    stop = run["stop_time_s"]
    if stop is None:
        return RegimeFact("spin-down", f"does not stop within {ref.t[-1]:g} s (the closed form m g r sin(phi)/J stops it at "
                          f"{closed['stop_time_s']:.4g} s)", {"stop_time_s": None, "closed_form_stop_time_s": closed["stop_time_s"]})
    phi = closed["friction_angle_rad"]
    load = closed["mean_normal_force"] / (case.mass * case.gravity * math.cos(phi)) - 1
    angle = run["mean_contact_angle_rad"]
    text = (f"stops at {stop:.4g} s, {1e3 * (stop - closed['stop_time_s']):+.3g} ms from the closed form w0 J/(m g r sin phi) = "
            f"{closed['stop_time_s']:.4g} s: q1 keeps chattering about the friction angle while sliding (an orbit "
            f"{(closed['orbit_q1_max_rad'] - closed['orbit_q1_min_rad']) * DEG:.3g} deg wide), whose centripetal load raises "
            f"the mean normal force {100 * load:.2g} % above m g cos phi; with that load the rotor stops at "
            f"{closed['stop_time_chatter_s']:.4g} s ({1e3 * (stop - closed['stop_time_chatter_s']):+.3g} ms, within the "
            f"end game {1e3 * closed['end_game_s']:.3g} ms)")
    if angle is not None:
        text += f"; the mean contact angle while sliding is {angle * DEG:.4g} deg against -phi = {-phi * DEG:.4g} deg"
    return RegimeFact("spin-down", text, {"stop_time_s": stop, "closed_form_stop_time_s": closed["stop_time_s"],
                                           "chatter_stop_time_s": closed["stop_time_chatter_s"],
                                           "end_game_s": closed["end_game_s"], "mean_contact_angle_rad": angle,
                                           "friction_angle_rad": phi, "mean_normal_force_excess": load})
