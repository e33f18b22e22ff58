"""``report.md`` and the README snippet (the headline figure and the discrepancy table)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Sequence

from .. import metrics
from ..formatting import fmt, md_table
from .document import versions
from .figures import HEADLINE, FigureInfo
from .results import ComparisonResult
from .sensitivity import DECIDES_HEADER, decides_rows
from .tables import (CLEARANCE_HEADER, alignment_rows, claim_rows, clearance_rows, clearance_table, discrepancy_table,
                     equation_corrections, tolerance_rows, verdict_lines, work_precision_rows)


def intro(result: ComparisonResult) -> list[str]:
    comp = result.comparison
    t = result.timing
    models = ", ".join(p.model for p in result.pairs)
    changed = ", ".join(f"{k} = {v}" for k, v in dict(comp.overrides).items())
    return [
        f"Case **{result.case.name}** ({result.case.source or 'no source given'})"
        + (f", **modified: {changed}**" if changed else "") + f", reference **{comp.reference}**, "
        f"t_end = {comp.t_end:g} s, sampled every {comp.sample_dt:g} s; models and engines: {models}.",
        f"Each model or engine is compared with the reference run on that engine's aligned case (the simplifications "
        f"it imposes, listed under *Alignment*), on a common uniform grid of {comp.sample_dt:g} s that resolves the "
        f"{metrics.contact_mode_frequency(result.case):.0f} Hz contact-angle mode.",
        f"Verdict: **{'every checked metric passes' if result.passed else 'some metrics or runs fail'}** "
        f"(exit code {result.exit_code}).  Run time {t['total_wall_time_s']:.1f} s on {t['machine']['cpu_count']} CPUs "
        f"({t['jobs']} worker processes), {t['started_utc']}.",
    ]


def report_markdown(result: ComparisonResult, figures: Sequence[FigureInfo]) -> str:
    comp = result.comparison
    figs = {Path(f.file).name: f for f in figures if f.file}
    out = [f"# bearing-crosscheck report: case {result.case.name}{' (modified)' if comp.overrides else ''}", ""]
    out += intro(result) + [""]
    if HEADLINE in figs:
        out += [f"![{figs[HEADLINE].title}]({figs[HEADLINE].file})", "", f"*{figs[HEADLINE].caption}*", ""]
    if result.regime:
        out += ["## The exact model in this regime", "", *[f"* {f.text}." for f in result.regime], ""]
    h, rows, _ = discrepancy_table(result)
    out += ["## Discrepancy table", "",
            "One row per metric (definitions and the derivation of each tolerance below), one column per model or "
            "engine: ✓ within tolerance, ✗ outside, no mark: informational (no tolerance; the paper's other friction "
            "laws are judged in *Claims*).", "", md_table(h, rows), "", *[f"* {v}." for v in verdict_lines(result)], ""]
    out += [f"* **{p.model}**: {p.status}: {p.message}" for p in result.pairs if p.status != "ok"]
    out += [""] if any(p.status != "ok" for p in result.pairs) else []
    out += ["## Alignment", "", "What each pair's reference run changes in the case, and what the engine cannot represent.", "",
            md_table(["model", "kind", "case values changed (case -> aligned)", "notes"], alignment_rows(result)), ""]
    if result.sensitivity:
        out += ["## What decides each verdict", "",
                "From each engine's committed one-at-a-time sensitivity study (`tests/benchmarks/bench_sensitivity.py`, "
                "read here, not re-run): every setting over its meaningful range from the expert setup this report uses.", "",
                md_table(DECIDES_HEADER, decides_rows(result.sensitivity)), ""]
    out += ["## The paper's claims", "", md_table(["claim", "paper", "criterion", "verdict", "numbers"], claim_rows(result)), ""]
    eq_rows, note = equation_corrections()
    if clearance_rows(result):
        out += ["## Clearance sweep", "", "The reference at R/r = 1.002 ... 1.2 (the paper's closing claim; the same "
                "summary as `bearing-crosscheck sweep --models coulomb --param \"bearing_radius=1.002 in,1.01 in,1.05 in,1.2 in\"`).",
                "", md_table(CLEARANCE_HEADER, clearance_table(result)), ""]
    out += ["## Equation corrections", "", f"*{note}.*", ""]
    if eq_rows:
        out += [md_table(["Eq.", "Paper prints", "Correct", "Effect"],
                          [[r["eq"], r["paper_prints"], r["correct"], r["effect"]] for r in eq_rows]), ""]
    out += ["## Figures", ""]
    for f in figures:
        if f.file and Path(f.file).name != HEADLINE:
            out += [f"### {f.title}", "", f"![{f.title}]({f.file})", "", f"*{f.caption}*", ""]
        elif not f.file:
            out += [f"### {f.title}", "", f"*{f.caption}*", ""]
    if result.work_precision:
        wp = comp.work_precision
        out += ["## Work-precision", "", f"Each engine at its default step times {', '.join(f'{x:g}' for x in wp.factors)}, "
                f"over the first {wp.t_end:g} s only (a cost study), errors against the aligned reference.", "",
                md_table(["engine", "dt factor", "dt (s)", "status", "wall time (s)", "swing amplitude error (deg)",
                           "q2 RMS error (deg)"], work_precision_rows(result)), ""]
    out += ["## Metrics and tolerances", "",
            "Tolerances shown are those of the first engine pair (each pair's own, derived from its aligned reference, "
            "are in metrics.json).  The one given number is the 0.1 deg swing-end amplitude requirement (dA); dt is the "
            "swing-time tolerance, dt_e the event-time tolerance.  A case file's `[tolerances]` table (and "
            "`[tolerances.<model>]`) overrides any of them.", "",
            md_table(["metric", "unit", "definition", "tolerance", "derivation"], tolerance_rows(result)), ""]
    out += ["## Run", "", md_table(["run", "status", "wall time (s)"],
                                    [[k, v["status"], fmt(v["wall_time_s"])] for k, v in result.timing["runs"].items()]), "",
            "Versions: " + ", ".join(f"{k} {v}" for k, v in versions(result).items()) + ".", "",
            "Machine: " + ", ".join(f"{k} {v}" for k, v in result.timing["machine"].items()) + ".", "",
            "Source: " + source_text(result) + ".", ""]
    return "\n".join(out)


def source_text(result: ComparisonResult) -> str:
    src = result.timing.get("source", {})
    changed = src.get("uncommitted") or []
    return f"commit {src.get('commit', 'unknown')}" + (f", with uncommitted changes to {', '.join(changed)}" if changed else "")



def readme_snippet(result: ComparisonResult, outdir: Path, root: Path) -> str:
    """Markdown for the README: the headline figure and the discrepancy table, links relative to `root`."""
    rel = Path(os.path.relpath(outdir.resolve(), root.resolve())).as_posix()
    h, rows, _ = discrepancy_table(result)
    t = result.timing
    return "\n".join([
        f"<!-- generated by `bearing-crosscheck report` ({result.case.name}); do not edit by hand -->",
        f"![Engines against the {result.comparison.reference} reference]({rel}/figures/{HEADLINE})", "",
        f"Discrepancy table of the committed example ([full report]({rel}/report.md), "
        f"[metrics.json]({rel}/metrics.json)): case `{result.case.name}`, t_end = {result.comparison.t_end:g} s, "
        f"every engine against the reference re-run on its aligned case; ✓ within tolerance, ✗ outside, "
        f"no mark: informational.  Run time {t['total_wall_time_s']:.0f} s.", "",
        md_table(h, rows), "", *[f"* {v}." for v in verdict_lines(result)], ""])

