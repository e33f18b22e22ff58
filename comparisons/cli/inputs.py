"""The command line's inputs, checked before anything runs: ``--set`` pairs, output files and
folders, counts and times; each problem is one `BearingError` line (the CLI exits 2)."""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path
from typing import Sequence

from analytic.errors import BearingError


def overrides(pairs: Sequence[str]) -> dict[str, str]:
    out = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key.strip():
            raise BearingError(f"--set {pair!r}: expected KEY=VALUE, e.g. --set \"bearing_radius=1.01 in\"")
        value = value.strip()
        try:
            out[key.strip()] = float(value)
        except ValueError:
            out[key.strip()] = value
    return out


def progress_bar(label: str):
    from tqdm import tqdm

    bar = tqdm(total=100, desc=label, unit="%", file=sys.stderr, disable=None, leave=False,
               bar_format="{desc}: {percentage:3.0f}%|{bar}|")

    def update(t: float, t_end: float) -> None:
        bar.n = int(100 * t / t_end)
        bar.set_description_str(f"{label} t={t:.2f}/{t_end:g} s", refresh=True)

    return bar, update


#: Figure formats matplotlib writes without extra packages.
FIGURE_SUFFIXES = (".png", ".pdf", ".svg", ".jpg", ".jpeg", ".eps", ".ps", ".tif", ".tiff", ".webp")


def _writable_parent(path: Path, flag: str) -> None:
    parent = next((a for a in path.absolute().parents if a.exists()), None)
    if parent is not None and not parent.is_dir():
        raise BearingError(f"{flag} {path}: {parent} is a file, not a directory")
    if parent is None:
        return
    try:  # a file made and dropped there: os.access says yes to root everywhere, even in /proc
        tempfile.TemporaryFile(dir=parent).close()
    except OSError as exc:
        raise BearingError(f"{flag} {path}: {parent} is not writable ({exc.strerror})") from None


def output_file(path: str | None, flag: str, suffixes: Sequence[str] = ()) -> Path | None:
    """A file the command will write, checked before anything runs."""
    if path is None:
        return None
    p = Path(path)
    if p.is_dir() or path.endswith(("/", "\\")):
        raise BearingError(f"{flag} {path}: is a directory; give a file name")
    if suffixes and not p.name.lower().endswith(tuple(suffixes)):
        raise BearingError(f"{flag} {path}: expected a file ending in {', '.join(suffixes)}")
    _writable_parent(p, flag)
    return p


def output_dir(path: str | Path, flag: str) -> Path:
    """A directory the command will write into, checked before anything runs."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise BearingError(f"{flag} {path}: is a file; give a directory")
    _writable_parent(p, flag)
    return p


def count(value: int | None, flag: str) -> int | None:
    if value is not None and value < 1:
        raise BearingError(f"{flag}: must be at least 1, got {value}")
    return value



def names(text: str | None) -> list[str] | None:
    return None if text is None else [n.strip() for n in text.split(",") if n.strip()] or None


def positive(value: float, flag: str) -> float:
    if not (value > 0 and value < float("inf")):
        raise BearingError(f"{flag}: must be a positive number of seconds, got {value:g}")
    return value



#: The simulated time of a case whose file gives none (the paper's Figs. 2 and 3 show 15 s).
DEFAULT_T_END = 15.0


def case_t_end(given: float | None, spec) -> float:
    """``--t-end`` if given (checked), else the case file's ``[run] t_end``, else `DEFAULT_T_END`."""
    if given is not None:
        return positive(given, "--t-end")
    return spec.t_end if spec.t_end is not None else DEFAULT_T_END
