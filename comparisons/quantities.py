"""Quantity strings in a unit, remembered across runs: the case files' few conversions without pint's start-up.

pint takes about 0.4 s to import and to set up its registry, more than a check spends before its first
run, while a case file's quantity strings (``"1.002 in"``, ``"10 lbf"``) are the same at every run.
`recall` gives back the magnitude that `remember` stored for the same text and unit: the file
``$XDG_CACHE_HOME/bearing-crosscheck/quantities-pint-<version>.json`` (``~/.cache`` by default) holds
them, one file per pint version, so an update of pint starts afresh.  Only successful conversions are
stored: a bad string goes to pint every time, and pint's reading names the problem.  A missing, damaged
or read-only file only costs the conversion through pint.
"""

from __future__ import annotations

import json
import os
from functools import lru_cache
from importlib import metadata
from pathlib import Path

#: The key of a conversion to base units (a value whose dimension is free).
BASE_UNITS = "<base units>"


@lru_cache(maxsize=1)
def _path() -> Path | None:
    try:
        version = metadata.version("pint")
    except metadata.PackageNotFoundError:
        return None
    cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return cache / "bearing-crosscheck" / f"quantities-pint-{version}.json"


@lru_cache(maxsize=1)
def _memory() -> dict[str, float]:
    path = _path()
    try:
        data = json.loads(path.read_text()) if path is not None else {}
    except (OSError, ValueError):  # none yet, or damaged: rebuilt as conversions are made
        return {}
    if not isinstance(data, dict):
        return {}
    return {k: float(v) for k, v in data.items() if isinstance(k, str) and isinstance(v, (int, float))}


def _key(text: str, unit: str) -> str:
    return f"{text.strip()} -> {unit}"


def recall(text: str, unit: str) -> float | None:
    """The magnitude of quantity `text` in `unit` (`BASE_UNITS` for base units) from an earlier run, or None."""
    return _memory().get(_key(text, unit))


def remember(text: str, unit: str, magnitude: float) -> None:
    """Store a successful conversion for later runs (written at once, atomically; a failure to write is ignored)."""
    memory, key = _memory(), _key(text, unit)
    if memory.get(key) == magnitude:
        return
    memory[key] = magnitude
    path = _path()
    if path is None:
        return
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")  # one per process: runs in parallel do not clash
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp.write_text(json.dumps(memory, indent=0, sort_keys=True) + "\n")
        tmp.replace(path)
    except OSError:
        tmp.unlink(missing_ok=True)
