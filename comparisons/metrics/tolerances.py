"""The default tolerance of every metric, derived from the one given number (0.1 deg on the
swing-end amplitudes) and from the case, each with its derivation written next to it."""

from __future__ import annotations

import math
from typing import Mapping

import numpy as np

from analytic.case import Case

from .catalogue import (CATALOGUE, DEG, FAST_AMPLITUDE_TOLERANCE_PERCENT, FREQUENCY_TOLERANCE_PERCENT,
                        SWING_AMPLITUDE_TOLERANCE_DEG, Tolerance)
from .oscillation import contact_mode_frequency, has_swing, pendulum_frequency
from .signals import Signals
from .spin_down import spin_down_closed_form


def derive_tolerances(case: Case, ref: Signals, kind: str = "engine",
                      overrides: Mapping[str, float] | None = None) -> dict[str, Tolerance]:
    """Default tolerances of every metric for a pair whose reference is `ref`, then `overrides`.

    ``kind="engine"``: an engine against the reference run on the engine's aligned case.
    Every default follows from dA = 0.1 deg, the swing-end amplitude requirement (or the
    case file's ``swing_amplitude_error``); the derivation is part of each `Tolerance`.
    ``kind="model"``: one of the paper's other friction laws against Coulomb: different
    physics, so no default tolerance (informational; the paper's claims table judges
    them), unless the case file declares ``[tolerances.<model>]``.
    """
    overrides = dict(overrides or {})
    src = {k: "case file" for k in overrides}
    if kind != "engine":
        out = {name: Tolerance(None, "different friction law: informational (see the claims table); "
                                     "declare [tolerances.<model>] in the case file to check it") for name in CATALOGUE}
        out.update({k: Tolerance(v, "from the case file", "case file") for k, v in overrides.items()})
        return out
    if not has_swing(case):
        return _spin_down_tolerances(case, ref, overrides)
    dA = overrides.get("swing_amplitude_error", SWING_AMPLITUDE_TOLERANCE_DEG) / DEG  # rad
    w0 = pendulum_frequency(case)
    T0 = 2 * math.pi / w0
    f1 = contact_mode_frequency(case)
    A = np.abs(ref.ends.q2)
    A0 = float(A[0]) if A.size else abs(case.q2_initial)
    sum_a = float(np.sum(A[:-1])) if A.size > 1 else A0
    dt_swing = max(ref.dt, T0 * dA * sum_a / 16.0)
    if "swing_time_error" in overrides:
        dt_swing = overrides["swing_time_error"]
    touch = float(np.max(ref.touch_window)) if ref.touch_window.size else 1.0 / f1
    dt_event = dt_swing + touch
    if "rolling_start_time_error" in overrides:
        dt_event = overrides["rolling_start_time_error"]
    q2_max = dA + w0 * A0 * dt_swing
    if "q2_max_error" in overrides:
        q2_max = overrides["q2_max_error"] / DEG
    total_loss = float(A[0] - A[-1]) if A.size > 1 else 0.0
    n_ends = max(len(ref.ends), 1)
    m, g, L = case.mass, case.gravity, case.arm_length
    share = m * L**2 / case.pivot_inertia
    dN_swing = 2 * m * g * share * math.sin(A0) * dA
    dN_contact = m * g * float(np.max(np.abs(np.sin(ref.tr.q1)))) * dA if ref.has_q1 else 0.0
    dN = max(dN_swing, dN_contact)
    q1_fast_rms = float(np.sqrt(np.mean(ref.q1_fast**2))) if ref.has_q1 else 0.0
    q1_fast_peak = float(np.max(np.abs(ref.q1_fast))) if ref.has_q1 else 0.0
    d = {
        "swing_amplitude_error": (dA * DEG, "the requirement: engines match the aligned reference's swing-end amplitudes within 0.1 deg"),
        "swing_time_error": (dt_swing, (
            f"the swing-end time shift an amplitude error dA causes: the period grows with amplitude, T(A) = T0 (1 + A^2/16), "
            f"so each half swing lasts T0 A dA / 16 longer; summed over the reference's half swings, "
            f"T0 dA sum|A_k| / 16 = {1e3 * T0 * dA * sum_a / 16:.3g} ms (T0 = {T0:.4g} s), at least one sample ({ref.dt:g} s)")),
        "q2_max_error": (q2_max * DEG, (
            f"dA plus the q2 error a swing-time shift dt makes where q2 moves fastest: dA + w0 A0 dt "
            f"(w0 = {w0:.4g} rad/s, A0 = {A0 * DEG:.4g} deg)")),
        "q2_rms_error": (q2_max * DEG / math.sqrt(2), "q2_max_error / sqrt(2): the RMS of an oscillating error of that amplitude"),
        "q2_tube_outside": (0.0, "no point outside the tube (csv-compare's criterion); tube half-widths dt (swing_time_error) and dA"),
        "swing_end_count_difference": (0.0, "every swing end present in both"),
        "amplitude_loss_error": (2 * dA * DEG, "2 dA: the largest loss difference two swing ends within dA each can show"),
        "amplitude_loss_mean_error": ((100 * dA / total_loss) if total_loss > 0 else None, (
            f"dA over the reference's total loss {total_loss * DEG:.4g} deg: a mean loss error that, accumulated over the "
            f"run, shifts the last swing end by dA")),
        "q1_rms_difference": ((math.sqrt(2) * q1_fast_rms + dA) * DEG, (
            f"sqrt(2) x RMS of the reference's fast part ({q1_fast_rms * DEG:.3g} deg) + dA: the fast mode ({f1:.4g} Hz, a "
            f"{1e3 / f1:.3g} ms period, shorter than the swing-time tolerance) cannot keep its phase between two integrators, "
            f"and two equal oscillations of unrelated phase differ by sqrt(2) x their RMS; the slow part may differ by dA")),
        "q1_sliding_frequency_error": (FREQUENCY_TOLERANCE_PERCENT, (
            f"f1 ~ sqrt(N / (R - r)): the engines' contact geometry is held to 1 % of the clearance (contact "
            f"compliance, polygon sagitta), 0.5 % of f1 each; the load N within its tolerance adds ~0.1 %, counting "
            f"whole cycles over the sliding time less than that; 1.2 % in all, rounded up to {FREQUENCY_TOLERANCE_PERCENT:g} %")),
        "q1_fast_amplitude_error": (FAST_AMPLITUDE_TOLERANCE_PERCENT, (
            f"a qualitative check that the chatter the paper highlights survives (reference RMS "
            f"{(ref.q1_fast_rms or 0) * DEG:.3g} deg): present at between half and 1.5 x the reference's RMS.  The "
            f"amplitude requirement does not constrain it (the fast mode holds ~1e-5 J), while an engine's contact or "
            f"integrator damping removes it entirely; 50 % separates those")),
        "q1_range_error": (None, (
            f"none (informational): the range's ends are fast-mode peaks (the largest is {q1_fast_peak * DEG:.3g} deg above "
            f"the slow part, in the overshoot after release), set by each contact model's fast dynamics, which the amplitude "
            f"requirement does not constrain; declare q1_range_error in [tolerances] to check it")),
        "rolling_phase_count_difference": (0.0, "the same number of rolling phases (after merging those closer than the event-time tolerance)"),
        "rolling_start_unmatched": (0.0, "every rolling start matched within the event-time tolerance"),
        "rolling_start_time_error": (dt_event, (
            f"event-time tolerance dt_e = dt + max a/|s'| = {1e3 * dt_event:.3g} ms: near a swing end the slip is a slow "
            f"ramp (rate s') plus the fast mode (amplitude a), whose phase there is not reproducible, so zero slip is first "
            f"touched up to a/|s'| before the ramp's zero (largest over the reference's swing ends: {1e3 * touch:.3g} ms), "
            f"plus the swing-time tolerance")),
        "rolling_time_per_swing_end_error": (dt_event + dt_swing, (
            "dt_e + dt: the start of a swing end's rolling may move by dt_e (first touch); its end, the break-away of "
            "Eq. 8, is set by the slow motion and moves with the swing time, dt")),
        "rolling_time_total_error": ((dt_event + dt_swing) * math.sqrt(n_ends), (
            f"(dt_e + dt) sqrt(n) over the reference's n = {n_ends} swing ends: independent per-swing-end errors within "
            "dt_e + dt; a systematic bias of more than (dt_e + dt) / sqrt(n) per swing end fails")),
        "normal_force_range_error": (dN, (
            "the larger of two load changes an error dA causes: at the bottom of the first swing, where the load is "
            "m g (1 + 2 (m L^2 / (m L^2 + J)) (1 - cos A0)), 2 m g (m L^2 / (m L^2 + J)) sin(A0) dA "
            f"({dN_swing:.3g} N; a reference released dA higher or lower differs by 0.98 x this in the paper case), and "
            f"where the contact sits, N = m g cos q1 at rest, m g max|sin q1| dA ({dN_contact:.3g} N), which remains "
            "when the swing vanishes (a load held at rest)")),
        "energy_dissipated_error": (m * g * L * math.sin(A0) * dA, (
            "the potential energy of dA at the release angle, m g L sin(A0) dA: the energy an amplitude error at "
            "the tolerance amounts to at the largest swing")),
        **_contact_tolerances(case, ref, dN),
        **_end_tolerances(ref, A, dA, T0),
    }
    out = {name: Tolerance(v, why) for name, (v, why) in d.items()}
    for k, v in overrides.items():
        out[k] = Tolerance(v, "from the case file", src[k])
    return out



def _spin_down_tolerances(case: Case, ref: Signals, overrides: Mapping[str, float]) -> dict[str, Tolerance]:
    """A balanced rotor (L = 0): no swing, so the swing-end tolerances do not apply (None); the
    others follow from the stop-time tolerance dt_stop of `spin_down_closed_form` (the end game)."""
    sd = spin_down_closed_form(case)
    dt_stop = sd["end_game_s"]
    rel = dt_stop / sd["stop_time_s"] if sd["stop_time_s"] else 0.0
    m, g, J, w0 = case.mass, case.gravity, case.centroidal_inertia, abs(case.q2dot_initial)
    none = "balanced rotor (L = 0): no swing, no swing ends; see the spin-down metrics"
    d: dict[str, tuple[float | None, str]] = {name: (None, none) for name in CATALOGUE}
    q1_fast_rms = float(np.sqrt(np.mean(ref.q1_fast**2))) if ref.has_q1 else 0.0
    d.update({
        "q1_rms_difference": (math.sqrt(2) * q1_fast_rms * DEG, "sqrt(2) x RMS of the reference's fast part: two equal "
                              "oscillations of unrelated phase (the chatter about the friction angle)"),
        "q1_sliding_frequency_error": (FREQUENCY_TOLERANCE_PERCENT, "as for a swinging pendulum (contact geometry within 1 % of the clearance)"),
        "rolling_start_time_error": (dt_stop, (
            f"the end game dt_stop = ((R-r) max|q1'| + eps1) / (r alpha_c) = {1e3 * dt_stop:.3g} ms: the rolling phases all "
            "fall between the first touch of zero slip and the stop, at times set by the chatter's phase")),
        "rolling_phase_count_difference": (0.0, "one rolling spell: the end game's phases, closer than dt_stop, merge into one"),
        "rolling_start_unmatched": (0.0, "the merged rolling spell matched within dt_stop"),
        "rolling_time_total_error": (dt_stop, "dt_stop: the contact rolls from the stop to the end, so a stop moved within the "
                                     "end game moves the total by as much"),
        "q1_fast_amplitude_error": (FAST_AMPLITUDE_TOLERANCE_PERCENT, "as for a swinging pendulum (the chatter survives)"),
        "normal_force_range_error": (m * g * rel, (
            f"m g dt_stop / t_stop: the mean load sets the deceleration, and a mean-load error of that share moves the stop "
            f"by the end game dt_stop = {1e3 * dt_stop:.3g} ms")),
        "energy_dissipated_error": (J * w0 * w0 * rel / 4.0, (
            "J w0^2 dt_stop / (4 t_stop): a deceleration error of dt_stop / t_stop changes D(t) = J (w0^2 - w(t)^2) / 2 "
            "by at most J w0 alpha dt_stop / 4 (at t_stop / 2)")),
        **_contact_tolerances(case, ref, m * g * rel),
        "stop_time_error": (dt_stop, (
            f"the end game dt_stop = {1e3 * dt_stop:.3g} ms: the slip first touches zero up to dt_stop before the stop, at a "
            "time set by the chatter's phase, and the stick-slip that follows decides the first zero of q2'")),
    })
    out = {name: Tolerance(v, why) for name, (v, why) in d.items()}
    for k, v in overrides.items():
        out[k] = Tolerance(v, "from the case file", "case file")
    return out


def _contact_tolerances(case: Case, ref: Signals, dN: float) -> dict[str, tuple[float | None, str]]:
    """The tolerances of the metrics that q2 hides (contact loss, creep, N's continuity), given the
    N tolerance `dN` of the regime."""
    n_min = float(np.min(ref.n_slow)) if ref.n_slow.size else float("nan")
    return {
        "contact_lost_share": (0.0, (
            f"none: the reference's contact never opens (its slow N stays above {n_min:.3g} N); a step of an engine "
            "without contact has no counterpart (friction vanishes there, the journal leaves the bore's surface), so "
            "a bounce fails")),
        "creep_median": (case.eps_roll, (
            f"eps_roll = {case.eps_roll:.3g} m/s, the paper's eps1 (Eq. 5): the slip speed the exact model itself counts "
            "as zero (rolling); a contact that creeps faster slides where the reference sticks")),
        "creep_max": (None, (
            "none (informational): the engine's rolling phases may start and end up to the event-time tolerance "
            "earlier or later, so the largest |slip| over the reference's phases is a sliding sample at a phase edge")),
        "normal_force_hf_rms_error": (dN, (
            f"the N tolerance ({dN:.3g} N, as normal_force_range_error): N's physical content lies at the pendulum's "
            f"frequency and at the chatter f1 and its first harmonics; above 4 f1 the reference holds "
            f"{ref.n_high_rms or 0.0:.3g} N RMS, and what an engine adds there (impulses, a ringing contact mode) is an "
            "error on N like any other")),
        "normal_force_1ms_range_error": (None, (
            "none (informational): an average over 1 ms keeps the chatter's own modulation of N, whose amplitude the "
            "fast-amplitude tolerance allows to differ by 50 %")),
    }


def _end_tolerances(ref: Signals, A: np.ndarray, dA: float, T0: float) -> dict[str, tuple[float | None, str]]:
    """When and where a swinging pendulum comes to rest, from the amplitude requirement dA."""
    if not ref.end.get("at_rest"):
        why = "none: the reference does not come to rest within the run"
        return {"rest_time_error": (None, why), "final_angle_error": (None, why),
                "stop_time_error": (None, "none: a swinging pendulum (rest_time_error and final_angle_error measure its end)")}
    loss = -np.diff(A)
    last = float(np.mean(loss[-3:])) if loss.size else 0.0
    rest_tol = (dA / last) * T0 / 2 if last > 0 else None
    return {
        "rest_time_error": (rest_tol, (
            f"dA / loss x T0 / 2 = {rest_tol if rest_tol is not None else float('nan'):.3g} s: near rest the amplitude falls "
            f"by loss = {last * DEG:.3g} deg per half swing (the reference's last three), so an amplitude error dA moves "
            "the swing end at which the contact holds for good by dA / loss of a half swing (T0 / 2)")),
        "final_angle_error": (dA * DEG, (
            "dA, the amplitude requirement: the pendulum rests where the last swing end's stick holds, and that swing end "
            "may be off by dA")),
        "stop_time_error": (None, "none: a swinging pendulum (rest_time_error and final_angle_error measure its end)"),
    }
