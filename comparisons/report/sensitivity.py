"""What decides each verdict: the committed one-at-a-time sensitivity studies of the engines
(``reports/sensitivity/<engine>.json``, written by ``tests/benchmarks/bench_sensitivity.py``, whose
docstring gives the schema), read, not re-run: per engine, the verdicts of its expert setup and of
its other presets (e.g. ``stock``), the settings that flip a verdict and the metrics each moves, and
whether the study is older than the adapter it describes (the adapter's source has changed since:
its sha256) or was made with other engine versions than the ones installed."""

from __future__ import annotations

import hashlib
import inspect
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..metrics import CATALOGUE
from ..run import registry

#: Where the committed studies are (one JSON file per engine).
STUDIES = Path(__file__).resolve().parents[2] / "reports" / "sensitivity"
#: A metric is "moved" by a setting when its range over the setting's values exceeds this share of its tolerance.
MOVED = 0.1


def value_label(v: Any) -> str:
    if isinstance(v, dict):
        return ", ".join(f"{k}={value_label(x)}" for k, x in v.items())
    return f"{v:.3g}" if isinstance(v, float) else str(v)


@dataclass(frozen=True)
class Sweep:
    """One setting over its values (with fixed companions `with_`): the verdicts it flips (metric ->
    the values where it fails, ``run`` for a failed run) and the metrics it moves (metric -> (min, max,
    range over tolerance))."""

    setting: str
    with_: dict[str, Any]
    values: list[str]
    flips: dict[str, list[str]]
    moved: dict[str, tuple[float, float, float]]
    wall: tuple[float, float]

    @property
    def label(self) -> str:
        return self.setting + (f" ({value_label(self.with_)})" if self.with_ else "")

    def to_dict(self) -> dict[str, Any]:
        return {"setting": self.setting, "with": self.with_, "values": self.values, "flips": self.flips,
                "moved": {k: list(v) for k, v in self.moved.items()}, "study_run_seconds": list(self.wall)}


@dataclass(frozen=True)
class Study:
    """One engine's committed study and how it stands against the adapter and engine installed here."""

    engine: str
    file: str
    doc: dict[str, Any] = field(repr=False)
    stale: bool  # the adapter's source changed since the study
    version_changes: dict[str, tuple[str, str]]  # package -> (the study's, installed)

    @property
    def presets(self) -> dict[str, dict[str, Any]]:
        """Each preset's base row (``expert``: the defaults)."""
        return {r["value"]: r for r in self.doc["rows"] if r["setting"] == "preset"}

    def preset_verdict(self, name: str) -> str:
        r = self.presets.get(name)
        if r is None:
            return ""
        if r["status"] != "ok":
            return f"run failed ({r['message']})"
        return f"{len(r['failed'])} failed ({', '.join(r['failed'])})" if r["failed"] else "pass"

    def sweeps(self) -> list[Sweep]:
        """Per swept setting, what it flips and moves, against the expert row at its default value
        (a sweep with fixed companions: only its own values)."""
        base = self.presets["expert"]
        groups: dict[tuple[str, str], list[dict]] = {}
        for r in self.doc["rows"]:
            if r["setting"] != "preset":
                groups.setdefault((r["setting"], json.dumps(r["with"], sort_keys=True)), []).append(r)
        out = []
        for (setting, _), rows in groups.items():
            rows = ([] if rows[0]["with"] else [base]) + rows
            flips = {}
            for m in sorted({m for r in rows for m in r["failed"]}):
                failing = [value_label("default" if r is base else r["value"]) for r in rows if m in r["failed"]]
                if len(failing) < len(rows):
                    flips[m] = failing
            moved = {}
            for m in CATALOGUE:
                values = [r["metrics"][m]["value"] for r in rows if r["metrics"].get(m, {}).get("value") is not None]
                if len(values) < 2:
                    continue
                tol = next((r["metrics"][m]["tolerance"] for r in rows if r["metrics"].get(m, {}).get("tolerance")), None)
                scale = tol or max(abs(v) for v in values)
                spread = max(values) - min(values)
                if scale and math.isfinite(spread) and spread > self.doc.get("moved_threshold", MOVED) * scale:
                    moved[m] = (min(values), max(values), spread / scale)
            walls = [r["wall_time"] for r in rows]
            out.append(Sweep(setting, dict(rows[-1]["with"]), [value_label(r["value"]) for r in rows if r is not base],
                             flips, moved, (min(walls), max(walls))))
        return out

    @property
    def made(self) -> str:
        """When, at which commit, of which case and with which engine versions the study was made."""
        d = self.doc
        head = (d.get("commit", {}).get("head") or "unknown")[:7]
        versions = ", ".join(f"{k} {v}" for k, v in d.get("versions", {}).items() if k not in ("numpy", "python"))
        return f"{d['case']} case, {d['t_end']:g} s, {d['created'][:10]}, commit {head}, {versions}"

    @property
    def standing(self) -> str:
        """'' when the study describes the adapter and engine installed here, else why it may not."""
        notes = []
        if self.stale:
            notes.append("older than the adapter (its source changed since: re-run the study)")
        if self.version_changes:
            notes.append("made with " + ", ".join(f"{k} {a} (installed: {b})" for k, (a, b) in self.version_changes.items()))
        return "; ".join(notes)

    def to_dict(self) -> dict[str, Any]:
        return {"file": self.file, "made": self.made, "stale": self.stale,
                "version_changes": {k: list(v) for k, v in self.version_changes.items()},
                "presets": {p: self.preset_verdict(p) for p in self.presets},
                "sweeps": [s.to_dict() for s in self.sweeps()]}


def _adapter_hash(engine: str) -> str | None:
    try:
        return hashlib.sha256(Path(inspect.getsourcefile(registry.adapter_class(engine))).read_bytes()).hexdigest()
    except Exception:  # an adapter that does not load, or has no source file: nothing to compare
        return None


def load_study(engine: str, folder: Path | None = None) -> Study | None:
    """`engine`'s committed study, or None where there is none (or it cannot be read)."""
    path = (folder or STUDIES) / f"{engine}.json"
    try:
        doc = json.loads(path.read_text())
        doc["rows"]  # noqa: B018  (a study without rows is no study)
    except (OSError, ValueError, KeyError, TypeError):
        return None
    now = _adapter_hash(engine)
    stale = now is not None and doc.get("adapter", {}).get("sha256") != now
    installed: dict[str, str] = {}
    if registry.unavailable_reason(engine) is None:
        try:
            installed = registry.get(engine).versions()
        except Exception:
            installed = {}
    changes = {k: (str(v), str(installed[k])) for k, v in doc.get("versions", {}).items()
               if k in installed and k not in ("numpy", "python", "bearing-crosscheck") and str(installed[k]) != str(v)}
    try:
        shown = path.resolve().relative_to(STUDIES.parents[1]).as_posix()
    except ValueError:
        shown = str(path)
    return Study(engine, shown, doc, stale, changes)


def load_studies(engines: list[str], folder: Path | None = None) -> dict[str, Study]:
    """The committed studies of `engines` that exist."""
    return {e: s for e in engines if (s := load_study(e, folder)) is not None}


def decides_rows(studies: dict[str, Study], top: int = 3) -> list[list[str]]:
    """The report's table: per engine, the expert and stock verdicts, the settings that flip a verdict
    (with the values where a metric fails), the settings that only move metrics, and the study's standing."""
    rows = []
    for engine, st in studies.items():
        sweeps = st.sweeps()
        flips = "; ".join(f"{s.label}: " + ", ".join(f"{m} at {'/'.join(v)}" for m, v in list(s.flips.items())[:top])
                          + (" ..." if len(s.flips) > top else "") for s in sweeps if s.flips) or "none"
        quiet = ", ".join(s.label for s in sweeps if not s.flips and not s.moved)
        others = ", ".join(f"{p}: {st.preset_verdict(p)}" for p in st.presets if p != "expert") or "-"
        rows.append([engine, st.preset_verdict("expert"), others, flips, quiet or "-",
                     st.made + (f" (**{st.standing}**)" if st.standing else "")])
    return rows


DECIDES_HEADER = ["engine", "expert setup (the report's)", "other presets", "settings that flip a verdict (metric at values)",
                  "settings that move nothing", "study"]
