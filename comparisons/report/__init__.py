"""The validation report: what to compare (``spec``) and the runs it takes (``plan``), running them and measuring every pair
(``comparison``, ``results``), the paper's claims (``claims``), and the report's tables, figures,
``report.md``, ``index.html`` and ``metrics.json`` (``tables``, ``figures``, ``markdown``,
``html``, ``document``, ``write``).

`run_comparison(Comparison(...))` returns a `ComparisonResult`; `write_report(result, outdir)`
writes ``figures/*.png``, ``metrics.json``, ``report.md`` and ``index.html``;
`summary_text(result)` is the terminal summary; ``result.exit_code`` is 0 when every checked
metric passed and every requested run succeeded, else 1.

May import: `comparisons.run`, `comparisons.metrics`, `comparisons.units`, `comparisons.plotting`,
`comparisons.formatting`; never `comparisons.regression`, `comparisons.sweeps` or the CLI.
"""

from .claims import Claim, check_claims
from .comparison import Prepared, assemble, prepare_comparison, run_comparison
from .document import dumps, metrics_document, reproducible_part
from .figures import HEADLINE, FigureInfo, write_figures
from .spec import PAPER_MODELS, ClearanceStudy, Comparison, WorkPrecision
from .results import ComparisonResult, PairResult, WorkPrecisionPoint
from .tables import discrepancy_table, equation_corrections, summary_text
from .write import ReportFiles, write_report

__all__ = ["Claim", "ClearanceStudy", "Comparison", "ComparisonResult", "FigureInfo", "HEADLINE", "PAPER_MODELS",
           "PairResult", "Prepared", "ReportFiles", "WorkPrecision", "WorkPrecisionPoint", "assemble", "check_claims", "discrepancy_table",
           "dumps", "equation_corrections", "metrics_document", "prepare_comparison", "reproducible_part", "run_comparison", "summary_text",
           "write_figures", "write_report"]
