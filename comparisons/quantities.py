"""Quantity strings in a unit, remembered across runs: the case files' few conversions without pint's start-up.

pint takes about 0.4 s to import and to set up its registry, more than a check spends before its first
run, while a case file's quantity strings (``"1.002 in"``, ``"10 lbf"``) are the same at every run.
`recall` gives back the magnitude that `remember` stored for the same text and unit: the file
``$XDG_CACHE_HOME/bearing-crosscheck/quantities-pint-<version>.json`` (``~/.cache`` by default) holds
them, one file per pint version, so an update of pint starts afresh, with a checksum of its entries, so
that a file edited or damaged by hand is not trusted.  Only successful, finite conversions are stored: a
bad string goes to pint every time, and pint's reading names the problem.  A missing, damaged or
read-only file (or no home folder) only costs the conversion through pint.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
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
    try:
        cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    except (RuntimeError, KeyError):  # no HOME and no entry in the password database
        return None
    return cache / "bearing-crosscheck" / f"quantities-pint-{version}.json"


def _checksum(entries: dict[str, float]) -> str:
    return hashlib.sha256(json.dumps(entries, sort_keys=True).encode()).hexdigest()


@lru_cache(maxsize=1)
def _memory() -> dict[str, float]:
    path = _path()
    try:
        data = json.loads(path.read_text()) if path is not None else {}
    except (OSError, ValueError):  # none yet, or damaged: rebuilt as conversions are made
        return {}
    entries = data.get("entries") if isinstance(data, dict) else None
    if not isinstance(entries, dict) or data.get("checksum") != _checksum(entries):
        return {}
    return {k: float(v) for k, v in entries.items()
            if isinstance(k, str) and isinstance(v, (int, float)) and math.isfinite(v)}


def _key(text: str, unit: str) -> str:
    return f"{text.strip()} -> {unit}"


def recall(text: str, unit: str) -> float | None:
    """The magnitude of quantity `text` in `unit` (`BASE_UNITS` for base units) from an earlier run, or None."""
    return _memory().get(_key(text, unit))


def remember(text: str, unit: str, magnitude: float) -> None:
    """Store a successful conversion for later runs (written at once, atomically; a failure to write is ignored)."""
    memory, key = _memory(), _key(text, unit)
    if memory.get(key) == magnitude or not math.isfinite(magnitude):
        return
    memory[key] = magnitude
    path = _path()
    if path is None:
        return
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")  # one per process: runs in parallel do not clash
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp.write_text(json.dumps({"entries": memory, "checksum": _checksum(memory)}, indent=0, sort_keys=True) + "\n")
        tmp.replace(path)
    except OSError:
        with contextlib.suppress(OSError):  # a read-only folder refuses the unlink too
            tmp.unlink(missing_ok=True)
