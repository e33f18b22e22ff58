"""Regression checks: what each engine computed on a case (a baseline), a re-run checked against it
(``check``), and the engine-version matrix.

A baseline is pytest-regressions' idea (STYLE.md section 5) for whole engine runs.  For one case it
is one JSON file, ``comparisons/baselines/<case>.json``, and beside it one CSV per engine,
``comparisons/baselines/<case>/<engine>.csv.gz``.  Per engine the JSON holds

* the engine's ``versions()``, the library versions, where the engine package was imported from;
* the settings the run used, the aligned case and the alignment notes;
* every metric of `comparisons.metrics.CATALOGUE` against the reference on the aligned case;
* the swing ends (times, amplitudes) and the contact events at full resolution (rolling
  starts and ends as event lists, and the merged rolling phases the metrics use);
* the drift tolerances with their derivation (below);
* the file name and sha256 of the CSV: the curves ``q1, q2, q2', N`` and the slow part of
  ``N`` every `CURVE_DT` = 1 ms, enough to draw them and to lay a tolerance tube over them.

``schema_version`` and a ``checksum`` (sha256 over the canonical JSON of everything else, which
includes the CSVs' own checksums) make a damaged or hand-edited baseline a one-line
`BaselineError` instead of a wrong verdict.

**What counts as drift.**  A re-run is compared with the baseline, not with the reference: the
q2 curve and the slow part of N inside tolerance tubes (`metrics.tube`, csv-compare's box swept
along the baseline curve), the swing-end amplitudes and times one by one, the rolling starts
and ends as events (`metrics.match_events`), and every metric's value.  Each quantity q gets

    tolerance = clip(DRIFT_FACTOR x |q(dt/2) - q(dt)|, floor, cap)

recorded with the baseline from a second run of the engine at half its step.  The reasoning:
a change of the engine (a new version, a changed default) that moves a result by less than
halving the step does is numerics, not physics: for a first-order integrator (Chipmunk's
symplectic Euler; Exudyn's generalized-alpha is second order only between contact switches)
the discretization error at dt is about 2 |q(dt/2) - q(dt)| (Richardson), so 3x that is "a
few times the engine's own numerical error".  The **cap** is the quantity's acceptance
tolerance against the reference (`metrics.derive_tolerances`: 0.1 deg for the swing-end
amplitudes, the requirement, and what follows from it): a drift larger than the error an
engine is allowed in total is never numerics.  The **floor** is 1 % of that acceptance
tolerance (and at least the sampling step for times): a change below it is invisible in any
verdict, and a step study that happens to change a quantity by nothing must not make the
tolerance zero.  Counts (swing ends, unmatched events) have floor 0: a lost swing end is
drift unless halving the step loses one too.  Consequences for the smooth quantities of a
first-order engine (swing-end amplitudes and times, the q2 curve): doubling the step moves them
by about 2 |q(dt/2) - q(dt)|, within the tolerance, four times the step by about 6x, beyond it.
Quantities of the fast contact mode (q1's chatter frequency and RMS, N) converge irregularly
and may flag a doubled step as well.

Measured on the paper case (comparisons/baselines/paper.json): the swing-end amplitude tolerance
is the floor, 0.001 deg, for both Exudyn and both MuJoCo engines and for pymunk-tangent (halving
the step changes them by less than 3e-4 deg), 0.0016 deg for pymunk-stiction and 0.096 deg for
pymunk-ring (3 x 0.032 deg: the polygon's error depends on the step).  pymunk-tangent at four
times its step moves them by 0.014 deg and loses contact in half its samples: drift, named
(tests/comparisons/test_baselines.py).

Modules: ``curves`` (the stored curves), ``baseline`` (the files, checksums and their checks),
``record`` (the runs of a baseline and its document), ``drift`` (the drift rule and the
comparison of two records), ``check`` (``bearing-crosscheck check``), ``tables`` and ``figures``
(its report), ``layers`` and ``matrix`` (``bearing-crosscheck engine-matrix``), ``errors``.

May import: `comparisons.run`, `comparisons.metrics`, `comparisons.units`, `comparisons.plotting`,
`comparisons.formatting`; never `comparisons.report`, `comparisons.sweeps` or the CLI.
"""

from .baseline import Baseline, check_mergeable, curves_dir, default_path, load_baseline, merge_into, write_baseline
from .check import CheckResult, EngineCheck, run_check
from .curves import CURVE_DT, Curves
from .drift import DRIFT_FACTOR, FLOOR_SHARE, DriftRow, compare_records, derive_drift_tolerances, envelope, envelope_excess, versions_text
from .errors import BaselineError, MatrixError
from .record import engine_record, record_baseline
from .tables import check_markdown, drift_table, write_check_report

__all__ = ["Baseline", "BaselineError", "CURVE_DT", "CheckResult", "Curves", "DRIFT_FACTOR", "DriftRow", "EngineCheck",
           "FLOOR_SHARE", "MatrixError", "check_markdown", "check_mergeable", "compare_records", "curves_dir",
           "default_path", "derive_drift_tolerances", "drift_table", "engine_record", "envelope", "envelope_excess",
           "load_baseline", "merge_into", "record_baseline", "run_check", "versions_text", "write_baseline",
           "write_check_report"]
