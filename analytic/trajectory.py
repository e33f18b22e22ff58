"""`Trajectory`: the one result type of every model and every engine.

Channels are sampled arrays over time ``t`` (s); angles in rad, rates in rad/s,
``normal_force`` in N and ``slip`` (the contact-point slip speed
(R - r) q1' + r q2', Eq. 5) in m/s; ``contact_fraction`` is the share (0 to 1) of the engine's
steps within each sample that had contact (1 for the reference, whose contact never opens while it
runs: the run stops when N reaches zero), so that a contact that bounces within a sample stays
visible.  ``phase`` labels each sample ``sliding``,
``rolling`` or ``transition`` (Eqs. 2-3, 6 and 9).  For the one-angle models
(Eqs. 11-17) ``q2`` is the pendulum angle q, ``q1`` is NaN and ``phase`` is
``rolling`` where the journal is stuck and ``sliding`` where it turns.

Time never decreases.  A sample time may repeat once, at a mode switch, where the
state on either side of the switch is kept (e.g. a velocity jump on entering
rolling); the samples between two such breaks, or between two phase changes, form
one *segment*, and :meth:`Trajectory.resample` never interpolates across segments.

>>> import numpy as np
>>> t = np.array([0.0, 1.0, 1.0, 2.0])
>>> z = np.zeros(4)
>>> tr = Trajectory(t, z, np.array([0.0, 1.0, 1.0, 1.0]), z, np.array([1.0, 1.0, 0.0, 0.0]), z, z,
...                 np.array(["sliding", "sliding", "rolling", "rolling"]), {"model": "demo"})
>>> tr.resample(np.array([0.5, 1.5])).q2
array([0.5, 1. ])
"""

from __future__ import annotations

import gzip
import io
import json
import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from .errors import BearingError, CaseError

PHASES = ("sliding", "rolling", "transition")
CHANNELS = ("q1", "q2", "q1dot", "q2dot", "normal_force", "slip", "friction_torque", "friction_work", "contact_fraction")
UNITS = {"t": "s", "q1": "rad", "q2": "rad", "q1dot": "rad/s", "q2dot": "rad/s", "normal_force": "N", "slip": "m/s",
         "friction_torque": "N*m", "friction_work": "J", "contact_fraction": "1"}
#: Channels a result may leave out (NaN: not recorded).
_OPTIONAL = ("friction_torque", "friction_work", "contact_fraction")
#: meta entries that differ between identical runs (kept in memory, not written to files,
#: so that the same run twice gives byte-identical files)
VOLATILE_META = ("wall_time",)
_HEADER = ",".join(("t", *CHANNELS, "phase"))
#: Files written before the contact_fraction channel existed are read with it NaN.
_HEADER_WITHOUT_CONTACT = ",".join(("t", *CHANNELS[:-1], "phase"))
_HERMITE = {"q1": "q1dot", "q2": "q2dot"}  # positions interpolated with their rates


class TrajectoryFormatError(BearingError, ValueError):
    """A trajectory file that cannot be read back (truncated, wrong columns)."""


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Sampled motion of the pendulum, the same for every model and engine."""

    t: np.ndarray
    q1: np.ndarray
    q2: np.ndarray
    q1dot: np.ndarray
    q2dot: np.ndarray
    normal_force: np.ndarray
    slip: np.ndarray
    phase: np.ndarray
    meta: dict[str, Any] = field(default_factory=dict)
    friction_torque: np.ndarray | None = None
    friction_work: np.ndarray | None = None
    contact_fraction: np.ndarray | None = None

    def __post_init__(self) -> None:
        n = np.shape(self.t)[0] if np.ndim(self.t) == 1 else -1
        for name in _OPTIONAL:
            if getattr(self, name) is None:
                object.__setattr__(self, name, np.full(max(n, 0), np.nan))
        for name in ("t", *CHANNELS):
            arr = np.asarray(getattr(self, name), dtype=float)
            if arr.ndim != 1 or arr.shape[0] != n:
                raise ValueError(f"Trajectory.{name}: expected shape ({n},), got {arr.shape}")
            object.__setattr__(self, name, arr)
        phase = np.asarray(self.phase).astype("<U10", copy=False)
        if phase.shape != (n,):
            raise ValueError(f"Trajectory.phase: expected shape ({n},), got {phase.shape}")
        runs = phase[np.concatenate([[True], phase[1:] != phase[:-1]])] if n > 0 else phase
        bad = set(runs.tolist()) - set(PHASES)
        if bad:
            raise ValueError(f"Trajectory.phase: unknown labels {sorted(bad)}; expected {PHASES}")
        object.__setattr__(self, "phase", phase)

    def __len__(self) -> int:
        return self.t.shape[0]

    # Views -------------------------------------------------------------------------
    @property
    def source(self) -> str:
        """Model or engine name that produced the trajectory."""
        return str(self.meta.get("model", "unknown"))

    @property
    def events(self) -> dict[str, np.ndarray]:
        """Event times by kind (``events["rolling_start"]``), from ``meta["events"]``."""
        out: dict[str, list[float]] = {}
        for ev in self.meta.get("events", []):
            out.setdefault(ev["kind"], []).append(float(ev["t"]))
        return {k: np.asarray(v) for k, v in out.items()}

    @property
    def segment_starts(self) -> np.ndarray:
        """Indices where a new segment starts (0 included): a phase change or a repeated time."""
        if len(self) == 0:
            return np.zeros(0, dtype=int)
        brk = (self.phase[1:] != self.phase[:-1]) | (np.diff(self.t) <= 0)
        return np.concatenate([[0], np.flatnonzero(brk) + 1])

    def phase_intervals(self) -> list[tuple[str, float, float]]:
        """Consecutive (phase, t_start, t_end) runs."""
        if len(self) == 0:
            return []
        change = np.flatnonzero(self.phase[1:] != self.phase[:-1]) + 1
        starts = np.concatenate([[0], change])
        ends = np.concatenate([change, [len(self)]])
        return [(str(self.phase[a]), float(self.t[a]), float(self.t[b - 1] if b == len(self) else self.t[b])) for a, b in zip(starts, ends)]

    # Resampling --------------------------------------------------------------------
    def resample(self, t: np.ndarray) -> "Trajectory":
        """Values at times `t`, interpolated within segments only.

        Positions use cubic Hermite interpolation with their rates, the other channels
        are linear.  A time exactly at a break takes the state after the break.  Times
        outside [t[0], t[-1]] are an error.
        """
        t = np.asarray(t, dtype=float)
        if len(self) == 0 or t.size and (t.min() < self.t[0] - 1e-12 or t.max() > self.t[-1] + 1e-12):
            raise ValueError(f"resample: times must lie within [{self.t[0] if len(self) else 'nan'}, {self.t[-1] if len(self) else 'nan'}] s")
        starts = self.segment_starts
        ends = np.concatenate([starts[1:], [len(self)]])
        k = np.clip(np.searchsorted(self.t[starts], t, side="right") - 1, 0, len(starts) - 1)
        a, b = starts[k], ends[k]
        single = b - a == 1
        # the sample at or before each time (t is sorted: the samples of later segments come after it),
        # kept inside its segment so that the interval [i, i + 1] never crosses a break
        i = np.clip(np.searchsorted(self.t, t, side="right") - 1, a, np.maximum(b - 2, a))
        j = np.where(single, i, i + 1)
        h = self.t[j] - self.t[i]
        u = np.where(h > 0, (t - self.t[i]) / np.where(h > 0, h, 1.0), 0.0)
        out = {}
        for name in CHANNELS:
            y = getattr(self, name)
            if name in _HERMITE:
                dy = getattr(self, _HERMITE[name])
                h00 = (1 + 2 * u) * (1 - u) ** 2
                h10 = u * (1 - u) ** 2
                h01 = u**2 * (3 - 2 * u)
                h11 = u**2 * (u - 1)
                out[name] = h00 * y[i] + h10 * h * dy[i] + h01 * y[j] + h11 * h * dy[j]
            else:
                out[name] = y[i] + u * (y[j] - y[i])
        phase = self.phase[a].astype("<U10")
        return replace(self, t=t.copy(), phase=phase, **out)

    def window(self, t0: float, t1: float) -> "Trajectory":
        """The samples with t0 <= t <= t1 (no interpolation)."""
        sel = (self.t >= t0) & (self.t <= t1)
        return replace(self, t=self.t[sel], phase=self.phase[sel], **{c: getattr(self, c)[sel] for c in CHANNELS})

    # Files -------------------------------------------------------------------------
    def to_csv(self, path: str | Path | None = None) -> str:
        """CSV with a ``# meta: {json}`` first line; returns the text, writes it if `path`
        (gzip-compressed if the path ends in ``.gz``).  `VOLATILE_META` entries are left out."""
        buf = io.StringIO()
        stable = {k: v for k, v in self.meta.items() if k not in VOLATILE_META}
        buf.write("# meta: " + json.dumps(json_ready(stable), sort_keys=True) + "\n")
        buf.write(_HEADER + "\n")
        cols = [list(map(repr, getattr(self, c).tolist())) for c in ("t", *CHANNELS)]
        buf.writelines(",".join(row) + "\n" for row in zip(*cols, self.phase.tolist()))
        text = buf.getvalue()
        if path is not None:
            atomic_write(Path(path), text)
        return text


    @classmethod
    def from_csv(cls, path_or_text: str | Path) -> "Trajectory":
        """Read what `to_csv` wrote (a path, or the text itself)."""
        p = Path(path_or_text) if not str(path_or_text).startswith("# meta:") else None
        where = str(p) if p else "trajectory text"
        try:
            text = (gzip.decompress(p.read_bytes()).decode() if p.suffix == ".gz" else p.read_text()) if p else str(path_or_text)
        except (OSError, EOFError) as exc:
            raise TrajectoryFormatError(f"{where}: cannot read ({getattr(exc, 'strerror', None) or exc})") from None
        except UnicodeDecodeError:
            raise TrajectoryFormatError(f"{where}: not a text file, so not a bearing-crosscheck trajectory CSV") from None
        lines = text.splitlines()
        if len(lines) < 2 or not lines[0].startswith("# meta: ") or lines[1] not in (_HEADER, _HEADER_WITHOUT_CONTACT):
            raise TrajectoryFormatError(f"{where}: not a bearing-crosscheck trajectory CSV (meta line and header expected)")
        channels = CHANNELS if lines[1] == _HEADER else CHANNELS[:-1]
        try:
            meta = json.loads(lines[0][len("# meta: "):])
            rows = [ln for ln in lines[2:] if ln]
            width = len(channels) + 2
            if any(ln.count(",") != width - 1 for ln in rows):
                raise ValueError("row with a wrong number of columns")
            num = np.loadtxt(rows, delimiter=",", usecols=range(width - 1), ndmin=2).reshape(-1, width - 1)
        except ValueError as exc:
            raise TrajectoryFormatError(f"{where}: truncated or damaged ({exc})") from None
        expected = meta.get("n_samples")
        if expected is not None and expected != len(rows):
            raise TrajectoryFormatError(f"{where}: truncated: {len(rows)} rows, meta says n_samples={expected}")
        cols = dict(zip(("t", *channels), num.T))
        try:
            return cls(**cols, phase=np.array([r.rsplit(",", 1)[1] for r in rows]), meta=meta)
        except (ValueError, CaseError) as exc:  # the type's own checks: grid, phase labels
            raise TrajectoryFormatError(f"{where}: damaged ({exc})") from None

    def to_npz(self, path: str | Path) -> None:
        """Every channel and the whole `meta` in one numpy file (uncompressed: fast to write and read back
        with `from_npz`, exactly), for caches; `to_csv` is the exchange format."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.name}.tmp.npz")
        np.savez(tmp, t=self.t, phase=self.phase, meta=np.array(json.dumps(json_ready(self.meta))),
                            **{c: getattr(self, c) for c in CHANNELS})
        tmp.replace(path)

    @classmethod
    def from_npz(cls, path: str | Path) -> "Trajectory":
        """Read what `to_npz` wrote; a damaged file is a `TrajectoryFormatError`."""
        try:
            with np.load(Path(path), allow_pickle=False) as data:
                return cls(**{c: data[c] for c in ("t", *CHANNELS)}, phase=data["phase"], meta=json.loads(str(data["meta"])))
        except (OSError, KeyError, ValueError, EOFError) as exc:
            raise TrajectoryFormatError(f"{path}: not a readable trajectory file ({type(exc).__name__})") from None

    def with_meta(self, **items: Any) -> "Trajectory":
        """A copy with entries added to `meta`."""
        return replace(self, meta={**self.meta, **items})


def uniform_grid(t_end: float, dt: float) -> np.ndarray:
    """The uniform sampling grid 0, dt, 2 dt, ... <= t_end (s)."""
    if not (isinstance(t_end, (int, float)) and math.isfinite(t_end) and t_end > 0):
        raise CaseError("t_end", f"must be a positive number of seconds, got {t_end!r}")
    if not (isinstance(dt, (int, float)) and math.isfinite(dt) and 0 < dt <= t_end):
        raise CaseError("sample_dt", f"must be a positive number of seconds not above t_end, got {dt!r}")
    n = int(math.floor(t_end / dt + 1e-9))
    if n > 20_000_000:
        raise CaseError("sample_dt", f"{n} samples is too many for t_end = {t_end:g} s; use a coarser sampling")
    grid = np.arange(n + 1, dtype=float)
    grid *= dt
    return grid


def json_ready(obj: Any, digits: int | None = None) -> Any:
    """`obj` with numpy scalars and arrays as Python values, non-finite floats as None and,
    with `digits`, floats rounded to that many significant digits (reproducible JSON).

    >>> json_ready({"a": np.float64(1.23456789), "b": [np.nan, 2]}, digits=3)
    {'a': 1.23, 'b': [None, 2]}
    """
    if isinstance(obj, dict) or hasattr(obj, "items"):
        return {str(k): json_ready(v, digits) for k, v in obj.items()}
    if isinstance(obj, (list, tuple, np.ndarray)):
        return [json_ready(v, digits) for v in (obj.tolist() if isinstance(obj, np.ndarray) else obj)]
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float):
        if not math.isfinite(obj):
            return None
        if digits is not None and obj != 0:
            return float(f"{obj:.{digits}g}")
    return obj


def atomic_write(path: str | Path, text: str) -> None:
    """Write to a temporary file beside `path`, then rename: no half-written files.
    A ``.gz`` path is written gzip-compressed (deterministically: no timestamp)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    if path.suffix == ".gz":
        tmp.write_bytes(gzip.compress(text.encode(), compresslevel=1, mtime=0))
    else:
        tmp.write_text(text)
    tmp.replace(path)
