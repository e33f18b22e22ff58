"""A suite's files: each case's report in ``DIR/<case>/`` (compact figures), ``suite.json`` (everything
that changes from run to run under ``"volatile"``), ``suite.md`` and ``index.html`` with the two matrices
and the regime notes, the README snippet, and the matrix for the terminal."""

from __future__ import annotations

import html
import json
import os
from pathlib import Path
from typing import Any

from analytic.trajectory import atomic_write, json_ready

from ..formatting import fmt, md_table
from ..report import write_report
from ..run.provenance import machine_info, report_versions, source_state
from ..run.runner import Job, run_jobs
from .runs import SuiteResult
from .verdicts import AlignmentCost, Cell

#: The suite's figures are drawn smaller than a report's (six reports: the committed example stays small).
SUITE_DPI = 55


def _tables(result: SuiteResult) -> tuple[list[str], dict[str, list[Cell]], dict[str, list[AlignmentCost]]]:
    return list(result.results), result.cells, result.costs


def passed(result: SuiteResult, grid: dict[str, list[Cell]] | None = None) -> bool:
    """Every engine's cell passes (the reference models' are informational unless a case file checks them)."""
    grid = grid or _tables(result)[1]
    return all(c.passed is not False for row in grid.values() for c in row)


def exit_code(result: SuiteResult) -> int:
    return 0 if passed(result) else 1


#: The mark of a verdict reached on an aligned case that differs from the case itself beyond a tolerance.
SIMPLIFIED = "\u2020"
SIMPLIFIED_NOTE = (f"{SIMPLIFIED}: against the reference on the engine's aligned case (e.g. mu_s = mu_k), which differs "
                   "from the case itself beyond a tolerance (second matrix): the verdict does not carry over to the "
                   "case as it is.")


def _verdict_text(result: SuiteResult, name: str, cell: Cell) -> str:
    """The cell's verdict, marked where its aligned case costs metrics (`SIMPLIFIED`)."""
    cost = next((a for a in result.costs[name] if a.model == cell.model), None)
    return cell.verdict + (SIMPLIFIED if cost is not None and cost.costs else "")


def _cell_text(result: SuiteResult, name: str, cell: Cell | None) -> str:
    if cell is None:
        return ""
    n = cell.numbers
    parts = [_verdict_text(result, name, cell)]
    if "stop_minus_reference_s" in n:
        ref, closed = n.get("stop_minus_reference_s"), n.get("stop_minus_closed_form_s")
        parts.append("stop " + ("never" if ref is None else f"{1e3 * ref:+.3g} ms vs ref, {1e3 * closed:+.3g} ms vs closed form"))
    elif n.get("swing_amplitude_error_deg") is not None:
        parts.append(f"amp {fmt(n['swing_amplitude_error_deg'])} deg")
    if n.get("creep_median_m_s") is not None:
        parts.append(f"creep {fmt(n['creep_median_m_s'])} m/s")
    if n.get("contact_lost_share_percent") is not None:
        parts.append(f"lost {fmt(n['contact_lost_share_percent'])} %")
    if cell.wall_time is not None:
        parts.append(f"{cell.wall_time:.1f} s")
    return " · ".join(parts)


def _models(grid: dict[str, list[Cell]]) -> list[str]:
    return list(dict.fromkeys(c.model for row in grid.values() for c in row))


def verdict_matrix(result: SuiteResult, link: str = "{case}/report.md") -> tuple[list[str], list[list[str]]]:
    """Header and rows of the engine x case matrix (Markdown, each cell linking to its case's report)."""
    names, grid, _ = _tables(result)
    rows = []
    for model in _models(grid):
        row = [model]
        for name in names:
            cell = next((c for c in grid[name] if c.model == model), None)
            text = _cell_text(result, name, cell)
            row.append(f"[{text}]({link.format(case=name)})" if text else "")
        rows.append(row)
    return ["model \\ case", *names], rows


def alignment_matrix(result: SuiteResult) -> tuple[list[str], list[list[str]]]:
    names, _, costs = _tables(result)
    engines = list(dict.fromkeys(c.model for row in costs.values() for c in row))
    rows = []
    for model in engines:
        row = [model]
        for name in names:
            c = next((c for c in costs[name] if c.model == model), None)
            row.append("" if c is None else c.verdict)
        rows.append(row)
    return ["engine \\ case", *names], rows


def _notes(result: SuiteResult) -> list[str]:
    """The regime notes: every cell's words and every alignment's, by case."""
    names, grid, costs = _tables(result)
    out = []
    for name in names:
        for c in grid[name]:
            if c.words:
                out.append(f"**{name}**, {c.model} ({c.verdict}): {c.words}")
        for a in costs[name]:
            if a.words:
                out.append(f"**{name}**, alignment of {a.model}: {a.words}")
    return out


def suite_document(result: SuiteResult) -> dict[str, Any]:
    """The content of suite.json."""
    names, grid, costs = _tables(result)
    cases = []
    for name in names:
        r = result.results[name]
        comp = r.comparison
        cases.append({"name": name, "file": str(comp.case), "source": r.case.source, "t_end_s": comp.t_end,
                      "reference": comp.reference, "reference_options": dict(comp.reference_options),
                      "models": [p.model for p in r.pairs], "report": f"{name}/index.html",
                      "cells": [c.to_dict() for c in grid[name]], "alignment": [a.to_dict() for a in costs[name]]})
    engines = [m for m in _models(grid) if any(c.kind == "engine" for row in grid.values() for c in row if c.model == m)]
    return json_ready({
        "schema": 1, "cases": cases,
        "summary": {"passed": passed(result, grid), "exit_code": 0 if passed(result, grid) else 1,
                    "failed": {n: [c.model for c in grid[n] if c.passed is False] for n in names}},
        "versions": report_versions(engines),
        "volatile": {"note": "differs from run to run; excluded when suites are compared", "timing": result.timing,
                     "wall_time_s": {n: {c.model: c.wall_time for c in grid[n]} for n in names},
                     "machine": machine_info(), "source": source_state()},
    }, digits=9)


def suite_markdown(result: SuiteResult, link: str = "{case}/report.md") -> str:
    h, rows = verdict_matrix(result, link)
    ah, arows = alignment_matrix(result)
    t = result.timing
    out = ["# bearing-crosscheck validation suite", "",
           f"{len(result.results)} regimes, each against the exact reference re-run on each engine's aligned case; "
           f"{t['runs']['ran']} runs made, {t['runs']['reused']} taken from earlier runs in this folder, in "
           f"{t['total_wall_time_s']:.0f} s on {t['workers']} workers.  Each cell: the verdict (pass, or how many metrics "
           "failed), the swing-end amplitude error (a spin-down: its stop against the reference and the closed form), "
           "the creep where the reference sticks, the share of steps without contact, the wall time; it links to the "
           "case's report.", "", "## Can I trust it here?", "", md_table(h, rows), "", SIMPLIFIED_NOTE, "",
           "## What each engine's alignment costs", "",
           "The reference on the engine's aligned case (the simplifications it imposes, e.g. mu_s = mu_k) against the "
           "reference on the case itself: not aligned where the engine represents the case as it is (a stiction "
           "variant); the rows of the one-coefficient engines repeat, since the cost depends on the case only.", "",
           md_table(ah, arows), ""]
    notes = _notes(result)
    if notes:
        out += ["## Regime notes", "", *[f"* {n}" for n in notes], ""]
    out += ["## Cases", ""]
    for name, r in result.results.items():
        out.append(f"* [{name}]({link.format(case=name)}): {r.case.source or 'no source given'}; t_end = {r.comparison.t_end:g} s"
                   + (f"; reference options {dict(r.comparison.reference_options)}" if r.comparison.reference_options else ""))
    return "\n".join(out) + "\n"


def suite_html(result: SuiteResult) -> str:
    """index.html: the matrices with each cell coloured by its verdict and linked to its case's report."""
    names, grid, costs = _tables(result)
    style = ("body{font-family:system-ui,sans-serif;max-width:1400px;margin:2em auto;padding:0 1em;color:#222}"
             "table{border-collapse:collapse;font-size:0.85em}th,td{border:1px solid #ccc;padding:4px 6px;vertical-align:top}"
             "th{background:#f3f3f3}td.pass{background:#e6f4e6}td.fail{background:#fbe3e3}td.info{background:#f6f6f6}"
             "a{color:inherit}")
    parts = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8"><link rel="icon" href="data:,">',
             "<title>bearing-crosscheck validation suite</title>", f"<style>{style}</style></head><body>",
             "<h1>bearing-crosscheck validation suite</h1>", f"<p>{html.escape(suite_markdown(result).splitlines()[2])}</p>",
             '<h2 id="matrix">Can I trust it here?</h2><table><thead><tr><th>model \\ case</th>'
             + "".join(f'<th><a href="{html.escape(n)}/index.html">{html.escape(n)}</a></th>' for n in names) + "</tr></thead><tbody>"]
    for model in _models(grid):
        row = [f"<th>{html.escape(model)}</th>"]
        for name in names:
            c = next((c for c in grid[name] if c.model == model), None)
            if c is None:
                row.append("<td></td>")
                continue
            klass = {True: "pass", False: "fail", None: "info"}[c.passed]
            row.append(f'<td class="{klass}"><a href="{html.escape(name)}/index.html">{html.escape(_cell_text(result, name, c))}</a></td>')
        parts.append("<tr>" + "".join(row) + "</tr>")
    parts.append(f"</tbody></table><p>{html.escape(SIMPLIFIED_NOTE)}</p>")
    ah, arows = alignment_matrix(result)
    parts.append('<h2 id="alignment">What each engine\'s alignment costs</h2><table><thead><tr>'
                 + "".join(f"<th>{html.escape(h)}</th>" for h in ah) + "</tr></thead><tbody>")
    parts += ["<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>" for row in arows]
    parts.append("</tbody></table>")
    notes = _notes(result)
    if notes:
        parts.append('<h2 id="notes">Regime notes</h2><ul>' + "".join(
            f"<li>{html.escape(n).replace('**', '')}</li>" for n in notes) + "</ul>")
    parts.append('<p>Machine-readable: <a href="suite.json">suite.json</a>; Markdown: <a href="suite.md">suite.md</a>.</p></body></html>')
    return "\n".join(parts) + "\n"


def summary_matrix(result: SuiteResult) -> str:
    """The verdicts as a text matrix for the terminal."""
    names, grid, _ = _tables(result)
    rows = [["", *names]] + [[m, *[next((_verdict_text(result, n, c) for c in grid[n] if c.model == m), "") for n in names]]
                             for m in _models(grid)]
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows]
    return "\n".join(lines + ["", f"suite: {'every engine passes every regime' if passed(result, grid) else 'some engines fail'} "
                              f"(exit code {exit_code(result)}); {result.timing['total_wall_time_s']:.0f} s"])


def readme_snippet(result: SuiteResult, rel: str) -> str:
    """The README's two matrices, compact: one verdict per cell (linked to the case's report under `rel`),
    and what each engine's alignment costs."""
    names, grid, _ = _tables(result)
    rows = [[m, *[next((f"[{_verdict_text(result, n, c)}]({rel}/{n}/report.md)" for c in grid[n] if c.model == m), "")
                  for n in names]] for m in _models(grid)]
    ah, arows = alignment_matrix(result)
    return "\n".join(["<!-- generated by `bearing-crosscheck suite`; do not edit by hand -->",
                      f"Can I trust it here? Each engine against the exact reference on its aligned case (the numbers "
                      f"behind each verdict: [suite.md]({rel}/suite.md), [suite.json]({rel}/suite.json)):", "",
                      md_table(["model \\ case", *names], rows), "", SIMPLIFIED_NOTE, "",
                      "What each engine's alignment costs (the reference on its aligned case against the reference on "
                      "the case itself):", "", md_table(ah, arows), ""])


def write_reports(result: SuiteResult, out: Path, jobs: int = 2) -> None:
    """Each case's report in ``out/<case>/``: the cases in forked children, `jobs` at a time, the largest
    first, each drawing its own figures (the reports are independent); a case whose child failed is written
    here, where its error shows."""
    def write(name: str) -> None:
        write_report(result.results[name], out / name, jobs=1, dpi=SUITE_DPI)

    tasks = [Job(name, write, (name,), label=f"{name}: report", weight=sum(len(p.trajectory or ()) for p in r.pairs))
             for name, r in result.results.items()]
    done = run_jobs(tasks, workers=jobs, timeout=None)
    for name, r in result.results.items():
        if not done[name].ok:
            write_report(r, out / name, jobs=jobs, dpi=SUITE_DPI)


def write_suite(result: SuiteResult, out_dir: str | Path, snippet: str | Path | None = None, jobs: int = 2,
                snippet_root: str | Path | None = None) -> list[Path]:
    """Every case's report, suite.json, suite.md and index.html (and the README snippet if asked)."""
    out = Path(out_dir)
    write_reports(result, out, jobs)
    files = [out / "suite.json", out / "suite.md", out / "index.html"]
    atomic_write(files[0], json.dumps(suite_document(result), sort_keys=True, indent=1, ensure_ascii=False) + "\n")
    atomic_write(files[1], suite_markdown(result))
    atomic_write(files[2], suite_html(result))
    if snippet is not None:
        rel = Path(os.path.relpath(out.resolve(), Path(snippet_root or Path.cwd()).resolve())).as_posix()
        atomic_write(Path(snippet), readme_snippet(result, rel))
        files.append(Path(snippet))
    return files


def reproducible_part(doc: dict[str, Any]) -> dict[str, Any]:
    """suite.json without its volatile section."""
    return {k: v for k, v in doc.items() if k != "volatile"}

