"""Write a whole report: figures, ``metrics.json``, ``report.md`` and ``index.html`` (and the README
snippet), each file replaced atomically."""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from pathlib import Path

from analytic.trajectory import atomic_write

from ..run.provenance import process_age
from .document import dumps, metrics_document
from .figures import DPI, FigureInfo, write_figures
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
                 snippet_root: str | Path | None = None, jobs: int | None = None, dpi: int = DPI) -> ReportFiles:
    """Write figures (at `dpi`), metrics.json, report.md and index.html into `outdir` (and the README snippet if asked).

    ``volatile.timing`` gets the figures' wall time (from their start, which `run_comparison(figures=True)`
    moves before the claims), the total, and the overhead: the process's wall time so far (``process_wall_time_s``)
    and the comparison's own (``total_wall_time_s``) minus the sum of the `simulate()` calls' wall times over
    the workers (``overhead_s``, ``overhead_inside_s``)."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    pending, result.pending_figures = result.pending_figures, None
    jobs = result.timing.get("jobs", 2) if jobs is None else jobs
    figures = write_figures(result, outdir / "figures", jobs=jobs, dpi=dpi, pending=pending)
    t1 = time.perf_counter()
    timing = result.timing
    early = pending is not None and pending.dpi == dpi
    timing["figures_wall_time_s"] = t1 - (pending.started if early else t0)
    after = t1 - result.assembled_at if early and result.assembled_at is not None else t1 - t0
    timing["total_wall_time_s"] = timing.get("comparison_wall_time_s", timing["total_wall_time_s"]) + after
    sims = timing.get("simulate_wall_time_sum_s")
    if sims is not None:
        per_worker = sims / max(1, timing.get("jobs", jobs))
        age = process_age()
        timing["process_wall_time_s"] = age
        timing["overhead_s"] = None if age is None else age - per_worker
        timing["overhead_inside_s"] = timing["total_wall_time_s"] - per_worker
    cpu = os.times()  # this process's CPU so far, and its finished children's (the runs' workers, the figures')
    timing["process_cpu_s"] = {"parent": round(cpu.user + cpu.system, 3),
                               "children": round(cpu.children_user + cpu.children_system, 3)}
    doc = metrics_document(result, figures)
    atomic_write(outdir / "metrics.json", dumps(doc))
    atomic_write(outdir / "report.md", report_markdown(result, figures))
    atomic_write(outdir / "index.html", report_html(result, figures))
    if snippet is not None:
        snippet = Path(snippet)
        snippet.parent.mkdir(parents=True, exist_ok=True)
        atomic_write(snippet, readme_snippet(result, outdir, Path(snippet_root) if snippet_root else Path.cwd()))
    return ReportFiles(outdir, outdir / "index.html", outdir / "report.md", outdir / "metrics.json", figures)

