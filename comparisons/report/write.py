"""Write a whole report: figures, ``metrics.json``, ``report.md`` and ``index.html`` (and the README
snippet), each file replaced atomically."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from analytic.trajectory import atomic_write

from .. import plotting
from .document import dumps, metrics_document
from .figures import FigureInfo, write_figures
from .html import report_html
from .markdown import readme_snippet, report_markdown
from .results import ComparisonResult

@dataclass
class ReportFiles:
    outdir: Path
    index: Path
    markdown: Path
    metrics: Path
    figures: list[FigureInfo]


def write_report(result: ComparisonResult, outdir: str | Path, snippet: str | Path | None = None,
                 snippet_root: str | Path | None = None, jobs: int | None = None, dpi: int = plotting.DPI) -> ReportFiles:
    """Write figures (at `dpi`), metrics.json, report.md and index.html into `outdir` (and the README snippet if asked)."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    figures = write_figures(result, outdir / "figures", jobs=result.timing.get("jobs", 2) if jobs is None else jobs, dpi=dpi)
    result.timing["figures_wall_time_s"] = time.perf_counter() - t0
    result.timing["total_wall_time_s"] = result.timing.get("comparison_wall_time_s", result.timing["total_wall_time_s"]) + result.timing["figures_wall_time_s"]
    doc = metrics_document(result, figures)
    atomic_write(outdir / "metrics.json", dumps(doc))
    atomic_write(outdir / "report.md", report_markdown(result, figures))
    atomic_write(outdir / "index.html", report_html(result, figures))
    if snippet is not None:
        snippet = Path(snippet)
        snippet.parent.mkdir(parents=True, exist_ok=True)
        atomic_write(snippet, readme_snippet(result, outdir, Path(snippet_root) if snippet_root else Path.cwd()))
    return ReportFiles(outdir, outdir / "index.html", outdir / "report.md", outdir / "metrics.json", figures)

