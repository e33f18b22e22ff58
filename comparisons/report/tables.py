"""The report's tables as rows of text: the discrepancy table (one row per metric, one column per
model or engine), alignment, claims, work-precision, tolerances with their derivations, the
clearance sweep, the equation corrections read from analytic/EQUATIONS.md, and the terminal summary."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from .. import metrics
from ..formatting import fmt
from ..metrics import CATALOGUE
from .results import ComparisonResult, PairResult

EQUATIONS_COLUMNS = ("eq.", "paper prints", "correct", "effect")
_MARK = {True: "✓", False: "✗", None: ""}


def equation_corrections(path: str | Path | None = None) -> tuple[list[dict[str, str]], str]:
    """Rows of the ``Eq. | Paper prints | Correct | Effect`` table of analytic/EQUATIONS.md, and a note.

    A missing file or table gives no rows and a note saying so (the report is still written).
    """
    if path is None:
        import analytic

        path = Path(analytic.__file__).parent / "EQUATIONS.md"
    path = Path(path)
    if not path.exists():
        return [], f"{path.parent.name}/{path.name} does not exist yet: no equation corrections to list"
    lines = path.read_text(encoding="utf-8").splitlines()
    for i, line in enumerate(lines):
        cells = _cells(line)
        if cells and tuple(c.lower() for c in cells[:4]) == EQUATIONS_COLUMNS:
            rows = []
            for row in lines[i + 2:]:
                if not row.strip().startswith("|"):
                    break
                c = _cells(row)
                if len(c) >= 4:
                    rows.append(dict(zip(("eq", "paper_prints", "correct", "effect"), c[:4])))
            return rows, f"from {path.parent.name}/{path.name} ({len(rows)} rows)"
    return [], f"{path.parent.name}/{path.name} has no table with columns {' | '.join(EQUATIONS_COLUMNS)}"


def _cells(line: str) -> list[str]:
    s = line.strip()
    if not s.startswith("|"):
        return []
    s = s.strip("|")
    return [c.strip() for c in re.split(r"(?<!\\)\|", s)]


def clearance_rows(result: ComparisonResult) -> list[dict[str, Any]]:
    """The clearance sweep's rows (the rolling claim's numbers), successful runs only."""
    claim = next((c for c in result.claims if c.id == "rolling-grows-with-clearance"), None)
    return [r for r in (claim.numbers.get("runs", []) if claim else []) if r.get("status") == "ok"]


def clearance_table(result: ComparisonResult) -> list[list[str]]:
    return [[f"{r['ratio']:g}", f"{r['swing_ends']}", fmt(r["mean_rolling_per_swing_end_ms"]), fmt(r["total_rolling_s"]),
             "n/a" if r["q1_frequency_hz"] is None else fmt(r["q1_frequency_hz"])] for r in clearance_rows(result)]


CLEARANCE_HEADER = ["R/r", "swing ends", "mean rolling per swing end (ms)", "total rolling (s)", "q1 frequency while sliding (Hz)"]



def _row_status(p: PairResult) -> str:
    if p.status == "ok":
        s = metrics.summary(p.metrics)
        return f"{s['failed']} failed" if s["failed"] else ("pass" if s["passed"] else "informational")
    return p.status


def discrepancy_table(result: ComparisonResult) -> tuple[list[str], list[list[str]], list[list[bool | None]]]:
    """Header, rows (one per metric) and verdicts: metric | unit | tolerance | one column per model."""
    pairs = result.pairs
    header = ["metric", "unit", "tolerance"] + [p.model for p in pairs]
    rows, verdicts = [], []
    status_row = ["**status**", "", ""] + [_row_status(p) for p in pairs]
    rows.append(status_row)
    verdicts.append([None, None, None] + [p.passed if p.passed is False or any(m.passed for m in p.metrics) else None
                                          for p in pairs])
    for name, spec in CATALOGUE.items():
        tols = {fmt(p.metric(name).tolerance) if p.metric(name).tolerance is not None else "none"
                for p in pairs if p.metric(name) is not None and p.kind == "engine"}
        tol = tols.pop() if len(tols) == 1 else ("per pair" if tols else "none")
        row = [name, spec.unit, tol]
        ver: list[bool | None] = [None, None, None]
        for p in pairs:
            m = p.metric(name)
            if p.status != "ok" or m is None:
                row.append("")
                ver.append(None)
                continue
            row.append(f"{fmt(m.value)} {_MARK[m.passed]}".strip())
            ver.append(m.passed)
        rows.append(row)
        verdicts.append(ver)
    wall = ["wall time (s)", "s", "none"] + [fmt(p.wall_time) if p.wall_time is not None else "" for p in pairs]
    rows.append(wall)
    verdicts.append([None] * len(wall))
    return header, rows, verdicts



def alignment_rows(result: ComparisonResult) -> list[list[str]]:
    rows = []
    for p in result.pairs:
        changes = "; ".join(f"{k}: {fmt(a, 4)} -> {fmt(b, 4)}" for k, (a, b) in p.case_changes.items()) or "none"
        notes = " / ".join(p.alignment_notes) or ("-" if p.status == "ok" else p.message)
        rows.append([p.model, p.kind, changes, notes])
    return rows


def claim_rows(result: ComparisonResult) -> list[list[str]]:
    return [[c.id, f"“{c.quote}” ({c.where})", c.criterion, c.verdict, c.finding] for c in result.claims]


def work_precision_rows(result: ComparisonResult) -> list[list[str]]:
    return [[w.engine, f"x{w.factor:g}", fmt(w.settings.get("dt")), w.status if w.status == "ok" else f"{w.status}: {w.message}",
             fmt(w.wall_time), fmt(w.swing_amplitude_error), fmt(w.q2_rms_error)] for w in result.work_precision]


def tolerance_rows(result: ComparisonResult) -> list[list[str]]:
    """Metric definitions with the tolerances of the first engine pair (or model pair) and their derivations."""
    p = next(iter(result.ok_pairs("engine")), None) or next(iter(result.ok_pairs()), None)
    rows = []
    for name, spec in CATALOGUE.items():
        t = p.tolerances.get(name) if p else None
        rows.append([name, spec.unit, spec.definition, fmt(t.value) if t else "", (t.derivation + (f" [{t.source}]" if t and t.source != "default" else "")) if t else ""])
    return rows



def verdict_lines(result: ComparisonResult) -> list[str]:
    """One sentence per engine: it passes every metric, or which fail, by how much against which tolerance."""
    out = []
    for p in result.pairs:
        if p.kind != "engine":
            continue
        if p.status != "ok":
            out.append(f"**{p.model}**: {p.status} ({p.message})")
            continue
        failed = [m for m in p.metrics if m.passed is False]
        if not failed:
            out.append(f"**{p.model}**: every metric within its tolerance")
            continue
        parts = [f"{m.name} {fmt(m.value)} {m.unit} (tolerance {fmt(m.tolerance)})".replace(" count (", " (") for m in failed]
        out.append(f"**{p.model}**: {len(failed)} of {sum(m.passed is not None for m in p.metrics)} metrics fail: "
                   + ", ".join(parts))
    return out


def summary_text(result: ComparisonResult, outdir: Path | None = None) -> str:
    rows = []
    for p in result.pairs:
        if p.status == "ok":
            s = metrics.summary(p.metrics)
            verdict = "FAIL" if s["failed"] else ("PASS" if s["passed"] else "INFO")
            detail = f"{s['passed']} passed, {s['failed']} failed" + (f": {', '.join(s['failed_metrics'])}" if s["failed"] else "")
        else:
            verdict = "SKIP" if p.passed is None else "FAIL"
            detail = f"{p.status}: {p.message}"
        amp = p.metric("swing_amplitude_error")
        rows.append((p.model, p.kind, verdict, fmt(amp.value) if amp else "", fmt(p.wall_time) if p.wall_time else "", detail))
    head = ("model", "kind", "verdict", "amp. err (deg)", "wall (s)", "metrics")
    widths = [max(len(str(r[i])) for r in rows + [head]) for i in range(5)]
    lines = ["  ".join(str(c).ljust(w) for c, w in zip(head[:5], widths)) + "  " + head[5]]
    lines.append("  ".join("-" * w for w in widths) + "  " + "-" * 7)
    for r in rows:
        lines.append("  ".join(str(c).ljust(w) for c, w in zip(r[:5], widths)) + "  " + r[5])
    if result.claims:
        lines.append("")
        lines.append("paper's claims:")
        for c in result.claims:
            lines.append(f"  {c.verdict:<14} {c.id}")
    lines.append("")
    where = f" written to {outdir}" if outdir else ""
    lines.append(f"report{where} in {result.timing['total_wall_time_s']:.1f} s: "
                 f"{'every checked metric passes' if result.passed else 'some metrics or runs fail'} (exit code {result.exit_code})")
    return "\n".join(lines)

