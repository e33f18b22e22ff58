"""Discrepancy metrics: small pure functions on `Trajectory` objects and arrays.

A comparison puts a model's trajectory and its reference on one uniform grid (``grids``) and
computes the metrics of `CATALOGUE` (``catalogue``), each a `Metric` with a name, unit,
value, tolerance, verdict and definition (``pair``: `compare_pair`).  Tolerances come from
`derive_tolerances` (``tolerances``): the swing-end amplitude tolerance (0.1 deg, the
project's requirement for engines) is the one given number, and every other default follows
from it and from the case, with the derivation written next to it (and in the report).  A case
file's ``[tolerances]`` table overrides any of them (``comparisons.units.load_tolerances``).
Underneath: the two oscillations and their filters (``oscillation``), swing ends, phases and
event matching (``events``), what the metrics read of one trajectory (``signals``), and a
reference-free summary of a motion (``motion``), the end of motion (``rest``) and the balanced
rotor's spin-down (``spin_down``).

May import: `analytic` (the types, and the Coulomb model's mechanical energy); nothing else of
`comparisons`.
"""

from .catalogue import (CATALOGUE, DEG, FAST_AMPLITUDE_TOLERANCE_PERCENT, FREQUENCY_TOLERANCE_PERCENT,
                        SWING_AMPLITUDE_TOLERANCE_DEG, UNITS, Metric, MetricSpec, Tolerance)
from .events import (EventMatch, SwingEnds, TubeResult, match_events, match_in_order, phase_runs, rolling_per_swing_end, rolling_time_near,
                     swing_ends, tube)
from .grids import common_grid, on_grid, sampling_step
from .motion import motion_summary
from .oscillation import (HIGH_CUTOFF_FACTOR, SLOW_CUTOFF_DIVISOR, contact_mode_frequency, dominant_frequency,
                          fast_part, has_swing, high_part, low_pass, mean_frequency, pendulum_frequency, rolling_period, rolling_rock_bound, rolling_rock_gain,
                          slow_part, swing_merge_window)
from .pair import PairComparison, compare_pair, pair_metrics, summary
from .rest import rest_state
from .spin_down import first_stop, spin_down, spin_down_closed_form
from .signals import MIN_PHASE_SAMPLES, Signals, dissipated_energy, inner_samples, pendulum_swing_ends, signals, touch_windows
from .tolerances import derive_tolerances

__all__ = ["CATALOGUE", "DEG", "HIGH_CUTOFF_FACTOR", "EventMatch", "FAST_AMPLITUDE_TOLERANCE_PERCENT", "FREQUENCY_TOLERANCE_PERCENT",
           "MIN_PHASE_SAMPLES", "Metric", "MetricSpec", "PairComparison", "SLOW_CUTOFF_DIVISOR",
           "SWING_AMPLITUDE_TOLERANCE_DEG", "Signals", "SwingEnds", "Tolerance", "TubeResult", "UNITS", "common_grid",
           "compare_pair", "contact_mode_frequency", "derive_tolerances", "dissipated_energy", "dominant_frequency",
           "fast_part", "first_stop", "has_swing", "high_part", "inner_samples", "low_pass", "match_events", "match_in_order", "mean_frequency", "motion_summary", "on_grid", "pair_metrics",
           "pendulum_frequency", "pendulum_swing_ends", "phase_runs", "rest_state", "rolling_period", "rolling_rock_bound", "rolling_per_swing_end", "rolling_rock_gain", "rolling_time_near", "sampling_step", "signals",
           "slow_part", "spin_down", "spin_down_closed_form", "summary", "swing_ends", "swing_merge_window", "touch_windows", "tube"]
