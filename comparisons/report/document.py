"""``metrics.json``: every metric of every pair with its tolerance, derivation and verdict, the
claims, the case and the versions; sorted keys, floats to 9 significant digits.  Everything that
changes from run to run (wall times, timestamps, machine) sits under ``"volatile"``:
`reproducible_part` drops it, and the rest is byte-for-byte the same for the same inputs on the
same machine and library versions."""

from __future__ import annotations

import json
from typing import Any, Sequence

from analytic.trajectory import Trajectory, json_ready

from .. import metrics
from ..run.provenance import report_versions
from .figures import FigureInfo
from .results import ComparisonResult
from .tables import equation_corrections


def metrics_document(result: ComparisonResult, figures: Sequence[FigureInfo] = ()) -> dict[str, Any]:
    """The content of metrics.json (the volatile parts under ``"volatile"``)."""
    comp = result.comparison
    eq_rows, eq_note = equation_corrections()
    pairs = {}
    for p in result.pairs:
        pairs[p.model] = {
            "kind": p.kind, "status": p.status, "message": p.message if p.status != "ok" else "", "passed": p.passed,
            "requested": p.requested, "description": p.description,
            "case_changes": {k: {"case": a, "aligned": b} for k, (a, b) in p.case_changes.items()},
            "alignment_notes": list(p.alignment_notes),
            "metrics": {m.name: m.to_dict() for m in p.metrics},
            "tolerances": {k: t.to_dict() for k, t in p.tolerances.items()},
            "summary": metrics.summary(p.metrics) if p.metrics else None,
            "versions": dict(sorted(p.versions.items())),
            "settings": _settings(p.trajectory),
        }
    doc = {
        "schema": 1,
        "case": result.case.to_dict(),
        "comparison": {
            "case_spec": str(comp.case), "overrides": {k: str(v) for k, v in dict(comp.overrides).items()},
            "reference": comp.reference, "reference_options": dict(comp.reference_options),
            "models": [p.model for p in result.pairs], "t_end_s": comp.t_end,
            "sample_dt_s": comp.sample_dt,
            "work_precision": {"t_end_s": comp.work_precision.t_end, "dt_factors": list(comp.work_precision.factors)} if comp.work_precision else None,
            "clearance_study": {"ratios": list(comp.clearance.ratios), "t_end_s": comp.clearance.t_end} if comp.clearance else None,
        },
        "tolerance_overrides": result.tolerance_overrides,
        "pairs": pairs,
        "claims": [c.to_dict() for c in result.claims],
        "regime": [f.to_dict() for f in result.regime],
        "sensitivity": {e: st.to_dict() for e, st in result.sensitivity.items()},
        "work_precision": [{"engine": w.engine, "dt_factor": w.factor, "settings": w.settings, "status": w.status,
                            "message": w.message if w.status != "ok" else "",
                            "swing_amplitude_error_deg": w.swing_amplitude_error, "q2_rms_error_deg": w.q2_rms_error}
                           for w in result.work_precision],
        "equation_corrections": {"note": eq_note, "rows": eq_rows},
        "figures": [{"file": f.file, "title": f.title} for f in figures if f.file],
        "versions": versions(result),
        "summary": {"passed": result.passed, "exit_code": result.exit_code,
                    "failed": {p.model: (metrics.summary(p.metrics)["failed_metrics"] if p.status == "ok" else [p.status])
                               for p in result.pairs if p.passed is False}},
        "volatile": {
            "note": "differs from run to run; excluded when reports are compared",
            "timing": result.timing,
            "wall_time_s": {p.model: p.wall_time for p in result.pairs},
            "work_precision_wall_time_s": {f"{w.engine} x{w.factor:g}": w.wall_time for w in result.work_precision},
        },
    }
    return json_ready(doc, digits=9)


def _settings(tr: Trajectory | None) -> dict[str, Any]:
    if tr is None:
        return {}
    s = tr.meta.get("settings") or tr.meta.get("solver") or {}
    s = {k: v for k, v in dict(s).items() if k not in ("n_steps", "n_rhs")}
    return {k: v for k, v in s.items() if isinstance(v, (int, float, str, bool))}


def versions(result: ComparisonResult) -> dict[str, str]:
    """The libraries and engines a report lists, with the reference's own record and Python's."""
    out = report_versions([p.model for p in result.pairs if p.kind == "engine"])
    ref = result.reference
    if ref is not None:
        out.update({f"reference:{k}": str(v) for k, v in ref.meta.get("versions", {}).items()})
    out["python"] = result.timing.get("machine", {}).get("python", "")
    return dict(sorted(out.items()))


def reproducible_part(doc: dict[str, Any]) -> dict[str, Any]:
    """metrics.json without its volatile section."""
    return {k: v for k, v in doc.items() if k != "volatile"}


def dumps(doc: dict[str, Any]) -> str:
    return json.dumps(doc, sort_keys=True, indent=1, ensure_ascii=False, allow_nan=True) + "\n"

