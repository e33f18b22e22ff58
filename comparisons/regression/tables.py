"""The check's drift table for the terminal, and its Markdown and JSON report."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from analytic.trajectory import atomic_write, json_ready

from ..formatting import md_table, num
from .check import CheckResult
from .drift import DriftRow


def _row_cells(r: DriftRow) -> list[str]:
    unit = "" if r.unit in ("", "count") else f" {r.unit}"
    verdict = {True: "DRIFT", False: "ok", None: "-"}[r.drifted]
    return [r.engine, r.quantity, num(r.baseline, 6), num(r.new, 6), num(r.change) + (unit if r.change is not None else ""),
            num(r.tolerance) + (unit if r.tolerance is not None else ""), verdict]


_HEAD = ["engine", "quantity", "baseline", "new", "change", "tolerance", "verdict"]


def drift_table(result: CheckResult, all_rows: bool = False) -> str:
    """The text table the CLI prints: per engine a line with the versions compared, then the rows
    beyond tolerance (all rows with `all_rows`)."""
    lines = [f"check against {result.baseline} (case {result.case!r}, t_end = {result.t_end:g} s)"]
    table: list[list[str]] = []
    for e in result.engines:
        lines.append(f"  {e.engine}: {e.status.upper() if e.status != 'ok' else 'ok'}: {e.message} [{e.versions}]")
        for note in e.notes:
            lines.append(f"      note: {note}")
        for r in e.rows:
            if all_rows or r.drifted:
                table.append(_row_cells(r) + [e.versions])
    if table:
        head = _HEAD + ["versions"]
        widths = [max(len(h), *(len(row[i]) for row in table)) for i, h in enumerate(head)]
        lines.append("")
        lines.append("  ".join(h.ljust(w) for h, w in zip(head, widths)).rstrip())
        lines.extend("  ".join(c.ljust(w) for c, w in zip(row, widths)).rstrip() for row in table)
    drifted = [e.engine for e in result.engines if e.status != "ok"]
    lines.append("")
    lines.append(f"drift in {', '.join(drifted)}" if drifted else "no drift")
    return "\n".join(lines)



def check_markdown(result: CheckResult) -> str:
    parts = [f"# Regression check: case `{result.case}`", "",
             f"Baseline `{result.baseline}`, t_end = {result.t_end:g} s; every engine re-run and compared with the baseline "
             f"(not with the reference).  Tolerances: `comparisons/regression/drift.py` (3 x the change from dt to dt/2, "
             f"between 1 % of and the acceptance tolerance).  Wall time {result.wall_time:.1f} s.", "",
             md_table(["engine", "status", "versions", "summary"],
                      [[e.engine, e.status, e.versions, e.message] for e in result.engines]), ""]
    for e in result.engines:
        parts += [f"## {e.engine}", ""]
        parts += [f"* {n}" for n in e.notes] + ([""] if e.notes else [])
        parts += [md_table(_HEAD + ["note"], [_row_cells(r) + [r.note] for r in e.rows]), ""]
        if e.obtained:
            parts += ["Obtained files: " + ", ".join(f"`{f}`" for f in e.obtained), ""]
    return "\n".join(parts)


def process_timing(timing: dict[str, Any]) -> dict[str, Any]:
    """`CheckResult.timing` with the process's wall time so far and the overhead: that minus the sum of the
    `simulate()` calls' wall times over the workers (the bound of the performance issue)."""
    from ..run.provenance import process_age

    out = dict(timing)
    age = process_age()
    if age is not None and "simulate_wall_time_sum_s" in out:
        out["process_wall_time_s"] = age
        out["overhead_s"] = age - out["simulate_wall_time_sum_s"] / max(1, out.get("jobs", 1))
    return out


def write_check_report(result: CheckResult, folder: str | Path) -> list[Path]:
    """``check-<case>.md`` and ``check-<case>.json`` in `folder`."""
    folder = Path(folder)
    md, js = folder / f"check-{result.case}.md", folder / f"check-{result.case}.json"
    atomic_write(md, check_markdown(result) + "\n")
    doc = {"baseline": str(result.baseline), "case": result.case, "t_end": result.t_end, "exit_code": result.exit_code,
           "engines": [{"engine": e.engine, "status": e.status, "message": e.message, "versions": e.versions,
                        "notes": e.notes, "obtained": e.obtained, "rows": [r.to_dict() for r in e.rows]} for e in result.engines],
           "timing": process_timing(result.timing)}
    atomic_write(js, json.dumps(json_ready(doc), indent=1, sort_keys=True, allow_nan=False) + "\n")
    return [md, js]

