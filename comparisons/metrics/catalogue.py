"""The catalogue of metrics: each metric's name, unit, report section and definition, and the
`Metric` and `Tolerance` types a comparison fills in.

Conventions: angles in deg, times in s, forces in N, energies in J, relative errors in %.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping

DEG = 180.0 / math.pi
#: The one given tolerance: engines must match the aligned reference's swing-end amplitudes
#: within 0.1 deg (issue 4).  Every other default tolerance is derived from it.
SWING_AMPLITUDE_TOLERANCE_DEG = 0.1
#: q1's dominant sliding frequency: 2 % (derivation in `derive_tolerances`).
FREQUENCY_TOLERANCE_PERCENT = 2.0
#: q1's fast-part RMS: 50 % (derivation in `derive_tolerances`).
FAST_AMPLITUDE_TOLERANCE_PERCENT = 50.0


# --------------------------------------------------------------------------- types
@dataclass(frozen=True)
class Metric:
    """One discrepancy between a model and its reference.

    ``value`` is None when the metric does not apply (``note`` says why); ``tolerance``
    None means informational (``passed`` is then None).  ``passed`` is
    ``abs(value) <= tolerance``.  ``detail`` holds the numbers behind the value (per-swing
    lists, both sides of a difference).
    """

    name: str
    unit: str
    value: float | None
    tolerance: float | None
    passed: bool | None
    definition: str
    detail: Mapping[str, Any] = field(default_factory=dict)
    note: str = ""

    def to_dict(self) -> dict[str, Any]:
        return {"unit": self.unit, "value": self.value, "tolerance": self.tolerance, "passed": self.passed,
                "definition": self.definition, "detail": dict(self.detail), "note": self.note}


@dataclass(frozen=True)
class MetricSpec:
    """A metric's name, unit, group (report section) and definition."""

    name: str
    unit: str
    group: str
    definition: str


@dataclass(frozen=True)
class Tolerance:
    """A tolerance with where it comes from (``default`` or ``case file``) and why."""

    value: float | None
    derivation: str
    source: str = "default"

    def to_dict(self) -> dict[str, Any]:
        return {"value": self.value, "derivation": self.derivation, "source": self.source}



_S = MetricSpec
#: Every metric, in report order.  Definitions are the documentation (also in the report).
CATALOGUE: dict[str, MetricSpec] = {s.name: s for s in (
    _S("q2_rms_error", "deg", "q2", "RMS over the common grid of q2 - q2_ref"),
    _S("q2_max_error", "deg", "q2", "largest |q2 - q2_ref| over the common grid"),
    _S("q2_tube_outside", "%", "q2",
       "share of grid points where q2 leaves the tolerance tube around q2_ref (csv-compare style: a box of "
       "half-width swing_time tolerance in t and swing_amplitude tolerance in q2 swept along q2_ref)"),
    _S("swing_end_count_difference", "count", "q2",
       "number of swing ends (q2' = 0, release included) minus the reference's; swing ends are matched in order "
       "and a pair more than a quarter period apart ends the matching"),
    _S("swing_amplitude_error", "deg", "q2",
       "worst over matched swing ends k of |q2(t_k)| - |q2_ref(t_ref,k)| (per swing in detail)"),
    _S("swing_time_error", "s", "q2", "worst over matched swing ends of t_k - t_ref,k (phase drift)"),
    _S("amplitude_loss_error", "deg", "q2",
       "worst over half swings of loss_k - loss_ref,k, loss_k = |q2(t_k)| - |q2(t_k+1)| (amplitude lost per half swing)"),
    _S("amplitude_loss_mean_error", "%", "q2", "mean loss per half swing relative to the reference's mean loss, minus 100 %"),
    _S("q1_rms_difference", "deg", "q1", "RMS over the common grid of q1 - q1_ref (two-angle models only)"),
    _S("q1_sliding_frequency_error", "%", "q1",
       "dominant frequency of q1's fast part while sliding (its mean frequency: upward zero crossings per second over "
       "the sliding intervals, 10/f1 trimmed at each end; the mode's frequency follows the load, a chirp), relative to "
       "the reference's, minus 100 %"),
    _S("q1_fast_amplitude_error", "%", "q1",
       "RMS of q1's fast part while sliding (the high-frequency chatter of Fig. 2; sliding intervals trimmed as above), "
       "relative to the reference's, minus 100 %"),
    _S("q1_range_error", "deg", "q1", "(max q1 - min q1) minus the reference's"),
    _S("rolling_phase_count_difference", "count", "contact",
       "number of rolling (sticking) phases minus the reference's, phases less than the event-time tolerance apart merged"),
    _S("rolling_time_total_error", "s", "contact", "total time spent rolling minus the reference's"),
    _S("rolling_time_per_swing_end_error", "s", "contact",
       "worst over the reference's swing ends of the rolling time near that swing end (between the midpoints to the "
       "neighbouring swing ends) minus the reference's"),
    _S("rolling_start_unmatched", "count", "contact",
       "rolling-phase start times (merged phases) without a partner within the event-time tolerance, in either "
       "trajectory (one-to-one matching, closest pairs first)"),
    _S("rolling_start_time_error", "s", "contact", "worst |t - t_ref| over matched rolling-phase starts"),
    _S("contact_lost_share", "%", "contact",
       "share of the run's steps without contact, 100 (1 - mean of the per-sample fraction of steps in contact): "
       "the journal leaving the bore's surface, a bounce (the reference's contact never opens)"),
    _S("creep_median", "m/s", "contact",
       "median |slip| over the samples the reference labels rolling, where its slip is exactly zero: how fast the "
       "engine's contact creeps where the exact model sticks"),
    _S("creep_max", "m/s", "contact", "largest |slip| over the samples the reference labels rolling"),
    _S("normal_force_range_error", "N", "normal force",
       "largest difference of the extremes (max and min) of N's slow part to the reference's, the filter's edge "
       "transients excluded; the raw ranges, dominated by the fast mode and the release transient, in detail"),
    _S("normal_force_hf_rms_error", "N", "normal force",
       "RMS of N above 4 f1 (its high part, beyond the chatter's harmonics) minus the reference's, the filter's edge "
       "transients excluded: a contact force that arrives in impulses (a bounce, polygon corners) or rings at a mode "
       "of its own"),
    _S("normal_force_1ms_range_error", "N", "normal force",
       "largest difference of the extremes of N averaged over 1 ms to the reference's (the filter's edge transients "
       "excluded)"),
    _S("rest_time_error", "s", "end of motion",
       "the time the pendulum comes to rest (after which q2 stays within the rolling-rock band 2 mu_s / G of its "
       "final value, `rest_state`) minus the reference's; n/a when neither comes to rest within the run"),
    _S("final_angle_error", "deg", "end of motion",
       "the angle it rests at (mean q2 over the last rolling period) minus the reference's, when the reference rests"),
    _S("stop_time_error", "s", "end of motion",
       "a balanced rotor's (L = 0) stop, the first zero of q2', minus the reference's; n/a for a swinging pendulum"),
    _S("energy_dissipated_error", "J", "energy",
       "largest |D(t) - D_ref(t)|, D(t) = E(0) - E(t) the mechanical energy dissipated so far (T + V of the "
       "2-DOF pendulum; q1 = 0 for one-angle models)"),
)}
UNITS = {name: spec.unit for name, spec in CATALOGUE.items()}

