"""The validation suite: six regimes instead of one case, and an engine x case verdict matrix.

``spec`` (which cases and models; each case a `comparisons.report.Comparison` with the case file's
simulated time, reference options and one-angle models), ``runs`` (every case's jobs in one go,
through the one child-process runner or on a Dask cluster; finished runs kept in ``DIR/runs/`` so
that a suite resumed into the same folder runs nothing twice), ``verdicts`` (the cells of the two
matrices, and what each regime's physics says in words), ``write`` (``suite.json``, ``suite.md``,
``index.html`` and each case's report).

    from comparisons.suite import SuiteSpec, run_suite, write_suite
    result = run_suite(SuiteSpec(cases=("paper", "spin-down"), models=("exudyn",)), "reports/suite")
    write_suite(result, "reports/suite")

May import: `comparisons.report`, `comparisons.run`, `comparisons.metrics`, `comparisons.units`,
`comparisons.plotting`, `comparisons.formatting`; never `comparisons.regression`, the sweeps or the CLI.
"""

from .runs import SuiteResult, run_suite
from .spec import SUITE_CASES, SuiteSpec
from .verdicts import AlignmentCost, Cell
from .write import suite_document, suite_markdown, summary_matrix, write_suite

__all__ = ["AlignmentCost", "Cell", "SUITE_CASES", "SuiteResult", "SuiteSpec", "run_suite", "suite_document",
           "suite_markdown", "summary_matrix", "write_suite"]
