"""Baseline files: ``<case>.json`` (checksummed, schema-versioned) and ``<case>/<engine>.csv.gz``;
loading verifies everything the check reads, so a damaged or hand-edited baseline is one line."""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from analytic.case import Case
from analytic.errors import BearingError
from analytic.trajectory import atomic_write

from .curves import CURVE_COLUMNS, CURVE_DT, Curves, canonical, read_curves_text, write_gz
from .errors import BaselineError

SCHEMA_VERSION = 1
KIND = "bearing-crosscheck baseline"
#: Where the committed baselines live: <case>.json and <case>/<engine>.csv.gz.
DEFAULT_DIR = Path(__file__).resolve().parent.parent / "baselines"


def default_path(case_name: str) -> Path:
    """The committed baseline of a case: ``comparisons/baselines/<case>.json``."""
    return DEFAULT_DIR / f"{case_name}.json"


def curves_dir(path: str | Path) -> Path:
    """The directory of a baseline's CSVs (and obtained files): the JSON path without ``.json``."""
    path = Path(path)
    return path.with_suffix("") if path.suffix == ".json" else path.with_name(path.name + ".d")


def sha256(text: str) -> str:
    return "sha256:" + hashlib.sha256(text.encode()).hexdigest()


def document_checksum(doc: Mapping[str, Any]) -> str:
    """sha256 over the canonical JSON of `doc` without its ``checksum`` entry."""
    return sha256(canonical({k: v for k, v in doc.items() if k != "checksum"}))



@dataclass
class Baseline:
    """A loaded, verified baseline: its document, its path and its curves (read on demand)."""

    doc: dict[str, Any]
    path: Path
    _curves: dict[str, Curves] = field(default_factory=dict)
    _texts: dict[str, str] = field(default_factory=dict)

    @property
    def case_name(self) -> str:
        return str(self.doc["case"]["name"])

    @property
    def engines(self) -> list[str]:
        return list(self.doc["engines"])

    def section(self, engine: str) -> dict[str, Any]:
        if engine not in self.doc["engines"]:
            raise BaselineError(f"{self.path}: no baseline for engine {engine!r}; it has: {', '.join(self.engines) or 'none'}")
        return self.doc["engines"][engine]

    def verified_text(self, engine: str) -> str:
        """The text of the engine's curves file, checked against the checksum the JSON holds (cheap: a
        check verifies every file this way before anything runs, and parses each one when it needs it)."""
        if engine not in self._texts:
            sec = self.section(engine)
            path = curves_dir(self.path) / sec["curves"]["file"]
            text = read_curves_text(path)
            if sha256(text) != sec["curves"]["sha256"]:
                raise BaselineError(f"{path}: checksum mismatch: damaged or edited by hand; re-record it with "
                                    f"`bearing-crosscheck baseline --case {self.case_name} --engines {engine}`")
            self._texts[engine] = text
        return self._texts[engine]

    def curves(self, engine: str) -> Curves:
        """The engine's curves (`verified_text`, parsed once)."""
        if engine not in self._curves:
            text = self.verified_text(engine)
            self._curves[engine] = Curves.from_text(text, str(curves_dir(self.path) / self.section(engine)["curves"]["file"]))
        return self._curves[engine]


def load_baseline(path: str | Path) -> Baseline:
    """Read and verify a baseline (schema version, checksum, structure); every problem is one line."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise BaselineError(f"{path}: no such baseline; record one with `bearing-crosscheck baseline -o {path}`") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise BaselineError(f"{path}: cannot read the baseline ({getattr(exc, 'strerror', None) or type(exc).__name__})") from None
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise BaselineError(f"{path}: damaged: not valid JSON ({exc.msg} at line {exc.lineno}); re-record the baseline") from None
    if not isinstance(doc, dict) or doc.get("kind") != KIND:
        raise BaselineError(f"{path}: not a bearing-crosscheck baseline (no kind = {KIND!r})")
    if doc.get("schema_version") != SCHEMA_VERSION:
        raise BaselineError(f"{path}: schema_version {doc.get('schema_version')!r} is not supported (this version reads "
                            f"{SCHEMA_VERSION}); re-record the baseline")
    try:
        actual = document_checksum(doc)
    except ValueError as exc:
        raise BaselineError(f"{path}: damaged ({exc}); re-record the baseline") from None
    if doc.get("checksum") != actual:
        raise BaselineError(f"{path}: checksum mismatch: the baseline was damaged or edited by hand; re-record it with "
                            f"`bearing-crosscheck baseline`")
    try:
        _check_structure(doc)
    except (KeyError, TypeError, BearingError) as exc:
        raise BaselineError(f"{path}: damaged: missing or invalid entry {exc}; re-record the baseline") from None
    return Baseline(doc, path)


def _number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _check_structure(doc: Mapping[str, Any]) -> None:
    """Every entry the check reads, with its type (a checksum alone does not stop a re-signed edit)."""
    def expect(ok: bool, where: str) -> None:
        if not ok:
            raise TypeError(f"{where!r}")

    expect(isinstance(doc["case"], dict) and isinstance(doc["case"]["name"], str), "case.name")
    expect(_number(doc["t_end"]) and doc["t_end"] > 0, "t_end")
    expect(isinstance(doc["engines"], dict), "engines")
    for name, sec in doc["engines"].items():
        where = f"engines.{name}"
        expect(isinstance(sec, dict), where)
        for key in ("versions", "settings", "aligned_case", "metrics", "swing_ends", "curves", "drift_tolerances", "acceptance"):
            expect(isinstance(sec[key], dict), f"{where}.{key}")
        expect(all(isinstance(v, str) for v in sec["versions"].values()), f"{where}.versions")
        expect(_number(sec["settings"].get("dt")) and sec["settings"]["dt"] > 0, f"{where}.settings.dt")
        Case.from_dict(sec["aligned_case"])
        for key in ("sample_dt", "t_end"):
            expect(_number(sec[key]) and sec[key] > 0, f"{where}.{key}")
        for metric, m in sec["metrics"].items():
            expect(isinstance(m, dict) and all(m.get(k) is None or _number(m[k]) for k in ("value", "tolerance"))
                   and m.get("passed") in (True, False, None), f"{where}.metrics.{metric}")
        ends = sec["swing_ends"]
        expect(isinstance(ends.get("t"), list) and isinstance(ends.get("q2"), list) and len(ends["t"]) == len(ends["q2"])
               and all(map(_number, ends["t"] + ends["q2"])), f"{where}.swing_ends")
        expect(isinstance(sec["rolling_phases"], list) and all(
            isinstance(p, list) and len(p) == 2 and all(map(_number, p)) for p in sec["rolling_phases"]), f"{where}.rolling_phases")
        file = sec["curves"].get("file")
        expect(isinstance(file, str) and file == Path(file).name and file.endswith(".csv.gz")
               and isinstance(sec["curves"].get("sha256"), str), f"{where}.curves")
        for key, tol in sec["drift_tolerances"].items():
            expect(isinstance(tol, dict) and (tol.get("value") is None or _number(tol["value"])), f"{where}.drift_tolerances.{key}")
        expect(all(_number(v) for v in sec["acceptance"].values()), f"{where}.acceptance")


def write_baseline(doc: dict[str, Any], curves: Mapping[str, Curves], path: str | Path) -> Path:
    """Write the curves (``<path without .json>/<engine>.csv.gz``), then the JSON with its checksum."""
    path = Path(path)
    folder = curves_dir(path)
    for engine, c in curves.items():
        sec = doc["engines"][engine]
        text = c.to_text({"engine": engine, "case": doc["case"]["name"], "dt": CURVE_DT, "units": "s, rad, rad/s, N"})
        name = f"{engine}.csv.gz"
        write_gz(folder / name, text)
        sec["curves"] = {"file": name, "sha256": sha256(text), "dt": CURVE_DT, "rows": int(c.t.size), "columns": list(CURVE_COLUMNS)}
    doc["checksum"] = document_checksum(doc)
    atomic_write(path, json.dumps(doc, indent=1, sort_keys=True, allow_nan=False) + "\n")
    return path



def check_mergeable(path: Path, case_name: str, t_end: float) -> None:
    """An existing baseline at `path` must be for the same case and t_end to take more engines."""
    if not path.exists():
        return
    old = load_baseline(path)
    if old.case_name != case_name or float(old.doc["t_end"]) != float(t_end):
        raise BaselineError(f"{path}: holds case {old.case_name!r} at t_end = {old.doc['t_end']:g} s, not "
                            f"{case_name!r} at {t_end:g} s; write to another file with -o or re-record all engines")


def merge_into(path: Path, doc: dict[str, Any], curves: dict[str, Curves]) -> tuple[dict[str, Any], dict[str, Curves]]:
    """`doc` with the engines of an existing baseline at `path` that `doc` does not re-record
    (same case and t_end required); the existing curves are carried over unchanged."""
    if not path.exists():
        return doc, curves
    check_mergeable(path, doc["case"]["name"], doc["t_end"])
    old = load_baseline(path)
    keep = {e: s for e, s in old.doc["engines"].items() if e not in doc["engines"]}
    merged_curves = {**{e: old.curves(e) for e in keep}, **curves}
    doc = {**doc, "engines": {**keep, **doc["engines"]}}
    doc["engines"] = dict(sorted(doc["engines"].items()))
    return doc, merged_curves

