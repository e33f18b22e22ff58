"""A baseline's compact trajectory (`Curves`): q1, q2, q2', N and the slow part of N every
`CURVE_DT`, enough to draw them and to lay a tolerance tube over them, stored as gzipped CSV."""

from __future__ import annotations

import gzip
import io
import json
import math
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from analytic.case import Case
from analytic.trajectory import Trajectory, json_ready

from .. import metrics
from .errors import BaselineError

#: Sampling step of the stored curves, s.
CURVE_DT = 1e-3
CURVE_COLUMNS = ("t", "q1", "q2", "q2dot", "normal_force", "normal_force_slow", "phase")
_CURVE_DIGITS = 8  # 1e-8 relative: far below every floor (1e-3 deg, 1e-3 N)


def canonical(obj: Any) -> str:
    """The canonical JSON text that checksums are taken over (sorted keys, no spaces, no NaN)."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), ensure_ascii=True, allow_nan=False)


@dataclass(frozen=True)
class Curves:
    """The compact trajectory of a baseline: every `CURVE_DT` on [0, t_end]."""

    t: np.ndarray
    q1: np.ndarray
    q2: np.ndarray
    q2dot: np.ndarray
    normal_force: np.ndarray
    normal_force_slow: np.ndarray
    phase: np.ndarray

    @classmethod
    def from_trajectory(cls, tr: Trajectory, case: Case, dt: float = CURVE_DT) -> "Curves":
        """Decimate `tr` (within its segments, `Trajectory.resample`); the slow part of N is taken at
        full resolution first (`metrics.slow_part`), so the fast contact mode cannot alias."""
        n = int(math.floor((tr.t[-1] - tr.t[0]) / dt + 1e-9))
        grid = tr.t[0] + np.arange(n + 1) * dt
        step = metrics.sampling_step(tr)
        slow = metrics.slow_part(tr.normal_force, step, metrics.contact_mode_frequency(case))
        r = tr.resample(grid)
        t_unique, idx = np.unique(tr.t, return_index=True)
        return cls(grid, r.q1, r.q2, r.q2dot, r.normal_force, np.interp(grid, t_unique, slow[idx]), r.phase)

    def to_text(self, meta: Mapping[str, Any]) -> str:
        buf = io.StringIO()
        buf.write("# bearing-crosscheck baseline curves: " + canonical(json_ready(meta)) + "\n")
        buf.write(",".join(CURVE_COLUMNS) + "\n")
        f = f"%.{_CURVE_DIGITS}g"
        cols = [[f"{x:.6f}".rstrip("0").rstrip(".") or "0" for x in self.t.tolist()]]
        cols += [[f % x for x in getattr(self, c).tolist()] for c in CURVE_COLUMNS[1:-1]]
        buf.writelines(",".join(row) + "\n" for row in zip(*cols, self.phase.tolist()))
        return buf.getvalue()

    @classmethod
    def from_text(cls, text: str, where: str) -> "Curves":
        lines = text.splitlines()
        if len(lines) < 3 or not lines[0].startswith("# bearing-crosscheck baseline curves: ") or lines[1] != ",".join(CURVE_COLUMNS):
            raise BaselineError(f"{where}: not a baseline curves file (header expected); re-record the baseline")
        try:
            rows = [ln.split(",") for ln in lines[2:] if ln]
            if any(len(r) != len(CURVE_COLUMNS) for r in rows):
                raise ValueError("a row with a wrong number of columns")
            num = np.array([[float(x) for x in r[:-1]] for r in rows])
        except ValueError as exc:
            raise BaselineError(f"{where}: damaged ({exc}); re-record the baseline") from None
        return cls(*num.T, np.array([r[-1] for r in rows]))

    def to_trajectory(self, source: str) -> Trajectory:
        """For plotting with `comparisons.plotting` (q1', slip unknown: NaN)."""
        nan = np.full(self.t.size, np.nan)
        return Trajectory(self.t, self.q1, self.q2, nan, self.q2dot, self.normal_force, nan, self.phase, {"model": source})


def read_curves_text(path: Path) -> str:
    """The text of a ``.csv.gz`` curves file (`Curves.from_text` parses it); a missing or unreadable file is a
    BaselineError."""
    try:
        raw = path.read_bytes()
        text = gzip.decompress(raw).decode() if path.suffix == ".gz" else raw.decode()
    except FileNotFoundError:
        raise BaselineError(f"{path}: missing (the baseline names it); re-record the baseline") from None
    except (OSError, EOFError, zlib.error, UnicodeDecodeError) as exc:
        raise BaselineError(f"{path}: damaged, cannot be read ({type(exc).__name__}); re-record the baseline") from None
    return text


def write_gz(path: Path, text: str) -> None:
    """`text` gzip-compressed at the highest level, deterministically (no timestamp, no name), written
    atomically (a temporary file beside `path`, then renamed)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    buf = io.BytesIO()
    with gzip.GzipFile(filename="", mode="wb", fileobj=buf, compresslevel=9, mtime=0) as gz:
        gz.write(text.encode())
    tmp.write_bytes(buf.getvalue())
    tmp.replace(path)

