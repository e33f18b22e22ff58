"""``index.html``: self-contained (inline style, the figures beside it by relative links)."""

from __future__ import annotations

import html
import re
from pathlib import Path
from typing import Sequence

from ..formatting import fmt
from .document import versions
from .figures import HEADLINE, FigureInfo
from .markdown import intro, source_text
from .results import ComparisonResult
from .sensitivity import DECIDES_HEADER, decides_rows
from .tables import (CLEARANCE_HEADER, alignment_rows, claim_rows, clearance_rows, clearance_table, discrepancy_table,
                     equation_corrections, tolerance_rows, work_precision_rows)

_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;max-width:1250px;margin:2em auto;padding:0 1em;color:#222}
h1{font-size:1.6em}h2{margin-top:1.8em;border-bottom:1px solid #ddd}
table{border-collapse:collapse;font-size:0.85em;margin:0.6em 0}th,td{border:1px solid #ccc;padding:3px 6px;vertical-align:top}
th{background:#f3f3f3;position:sticky;top:0}td.pass{background:#e6f4e6}td.fail{background:#fbe3e3;font-weight:600}
td.pass,td.fail{white-space:nowrap}img{max-width:100%;border:1px solid #eee}figure{margin:1.2em 0}
figcaption{font-size:0.85em;color:#555}.scroll{overflow-x:auto}.verdict-holds{color:#176317;font-weight:600}
.verdict-does-not-hold{color:#a01010;font-weight:600}code{background:#f6f6f6;padding:0 3px}
"""


def _html_table(header: Sequence[str], rows: Sequence[Sequence[str]], verdicts: Sequence[Sequence[bool | None]] | None = None,
                cls: Sequence[str] | None = None) -> str:
    out = ['<div class="scroll"><table>', "<thead><tr>" + "".join(f"<th>{html.escape(str(h))}</th>" for h in header) + "</tr></thead><tbody>"]
    for i, row in enumerate(rows):
        cells = []
        for j, c in enumerate(row):
            klass = []
            if verdicts is not None and j < len(verdicts[i]) and verdicts[i][j] is not None:
                klass.append("pass" if verdicts[i][j] else "fail")
            if cls is not None and j < len(cls) and cls[j]:
                klass.append(cls[j].replace("{value}", re.sub(r"[^a-z]+", "-", str(c).lower())))
            text = html.escape(str(c)).replace("**", "")
            cells.append(f"<td class=\"{' '.join(klass)}\">{text}</td>" if klass else f"<td>{text}</td>")
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("</tbody></table></div>")
    return "\n".join(out)


def report_html(result: ComparisonResult, figures: Sequence[FigureInfo]) -> str:
    comp = result.comparison
    figs = {Path(f.file).name: f for f in figures if f.file}
    parts = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
             '<meta name="viewport" content="width=device-width, initial-scale=1">',
             '<link rel="icon" href="data:,">',
             f"<title>bearing-crosscheck report: {html.escape(result.case.name)}</title>", f"<style>{_CSS}</style></head><body>",
             f"<h1>bearing-crosscheck report: case {html.escape(result.case.name)}"
             f"{' (modified)' if result.comparison.overrides else ''}</h1>"]
    parts += [f"<p>{html.escape(p).replace('**', '').replace('*', '')}</p>" for p in intro(result)]

    def figure(f: FigureInfo) -> str:
        return (f'<figure><img src="{html.escape(f.file)}" alt="{html.escape(f.title)}" loading="eager">'
                f"<figcaption>{html.escape(f.caption)}</figcaption></figure>")

    if HEADLINE in figs:
        parts.append(figure(figs[HEADLINE]))
    if result.regime:
        parts += ['<h2 id="regime">The exact model in this regime</h2>',
                  "<ul>" + "".join(f"<li>{html.escape(f.text)}.</li>" for f in result.regime) + "</ul>"]
    h, rows, ver = discrepancy_table(result)
    parts += ['<h2 id="discrepancy">Discrepancy table</h2>',
              "<p>One row per metric, one column per model or engine: ✓ (green) within tolerance, ✗ (red) outside, "
              "no mark: informational.  Definitions and tolerance derivations are under <a href=\"#metrics\">Metrics</a>.</p>",
              _html_table(h, rows, ver)]
    failed = [p for p in result.pairs if p.status != "ok"]
    if failed:
        parts.append("<ul>" + "".join(f"<li><b>{html.escape(p.model)}</b>: {html.escape(p.status)}: {html.escape(p.message)}</li>"
                                      for p in failed) + "</ul>")
    parts += ['<h2 id="alignment">Alignment</h2>',
              _html_table(["model", "kind", "case values changed (case → aligned)", "notes"], alignment_rows(result))]
    if result.sensitivity:
        parts += ['<h2 id="decides">What decides each verdict</h2>',
                  "<p>From each engine's committed one-at-a-time sensitivity study (tests/benchmarks/bench_sensitivity.py, "
                  "read here, not re-run): every setting over its meaningful range from the expert setup this report uses.</p>",
                  _html_table(DECIDES_HEADER, [[c.replace("**", "") for c in row] for row in decides_rows(result.sensitivity)])]
    parts += ['<h2 id="claims">The paper\'s claims</h2>',
              _html_table(["claim", "paper", "criterion", "verdict", "numbers"], claim_rows(result), cls=["", "", "", "verdict-{value}", ""])]
    if clearance_rows(result):
        parts += ['<h2 id="clearance">Clearance sweep</h2>', "<p>The reference at R/r = 1.002 ... 1.2 (the paper's "
                  "closing claim; the same summary as <code>bearing-crosscheck sweep</code>).</p>",
                  _html_table(CLEARANCE_HEADER, clearance_table(result))]
    eq_rows, note = equation_corrections()
    parts += ['<h2 id="equations">Equation corrections</h2>', f"<p><em>{html.escape(note)}.</em></p>"]
    if eq_rows:
        parts.append(_html_table(["Eq.", "Paper prints", "Correct", "Effect"],
                                 [[r["eq"], r["paper_prints"], r["correct"], r["effect"]] for r in eq_rows]))
    parts.append('<h2 id="figures">Figures</h2>')
    for f in figures:
        if f.file and Path(f.file).name != HEADLINE:
            parts += [f"<h3>{html.escape(f.title)}</h3>", figure(f)]
        elif not f.file:
            parts += [f"<h3>{html.escape(f.title)}</h3>", f"<p><em>{html.escape(f.caption)}</em></p>"]
    if result.work_precision:
        wp = comp.work_precision
        parts += ['<h2 id="work-precision">Work-precision</h2>',
                  f"<p>Each engine at its default step times {', '.join(f'{x:g}' for x in wp.factors)}, over the first "
                  f"{wp.t_end:g} s only (a cost study).</p>",
                  _html_table(["engine", "dt factor", "dt (s)", "status", "wall time (s)", "swing amplitude error (deg)",
                               "q2 RMS error (deg)"], work_precision_rows(result))]
    parts += ['<h2 id="metrics">Metrics and tolerances</h2>',
              "<p>Tolerances of the first engine pair (each pair's own are in metrics.json).  dA = 0.1 deg is the one "
              "given number; dt is the swing-time tolerance, dt_e the event-time tolerance.  A case file's "
              "<code>[tolerances]</code> table overrides any of them.</p>",
              _html_table(["metric", "unit", "definition", "tolerance", "derivation"], tolerance_rows(result))]
    parts += ['<h2 id="run">Run</h2>',
              _html_table(["run", "status", "wall time (s)"], [[k, v["status"], fmt(v["wall_time_s"])] for k, v in result.timing["runs"].items()]),
              "<p>Versions: " + html.escape(", ".join(f"{k} {v}" for k, v in versions(result).items())) + ".</p>",
              "<p>Machine: " + html.escape(", ".join(f"{k} {v}" for k, v in result.timing["machine"].items())) + ".</p>",
              "<p>Source: " + html.escape(source_text(result)) + ".</p>",
              '<p>Machine-readable: <a href="metrics.json">metrics.json</a>; Markdown: <a href="report.md">report.md</a>.</p>',
              "</body></html>"]
    return "\n".join(parts) + "\n"

