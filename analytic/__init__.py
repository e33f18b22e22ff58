"""The reference: the paper's friction models (Banerjee & Kane, Eqs. 2-17) and the problem's types.

`Case`, `Trajectory` and the error types are the problem definition that engines and the
harness share; the model modules hold the equations.  `MODELS` lists the models by
name as ``"module:function"`` strings, resolved lazily by ``comparisons.registry``.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

from .case import Case
from .errors import BearingError, CaseError, ContactLost, EngineUnavailable, SimulationError, UnknownModel
from .trajectory import Trajectory


def _numba_cache_dir() -> str:
    """A cache directory keyed by the source of this package.

    numba invalidates a cached function only when its own file changes, not when a
    function it calls (in another module) does; keying the directory by the hash of
    every source here that holds compiled code makes a stale kernel impossible.
    """
    digest = hashlib.sha256()
    for path in sorted(Path(__file__).parent.glob("*.py")):
        source = path.read_bytes()
        if b"@njit" in source:
            digest.update(path.name.encode() + source)
    root = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
    return str(root / "bearing-crosscheck" / f"numba-{digest.hexdigest()[:16]}")


if "NUMBA_CACHE_DIR" not in os.environ:
    import numba

    numba.config.CACHE_DIR = _numba_cache_dir()

MODELS = {
    "coulomb": ("analytic.coulomb:simulate", "DESCRIPTION"),
    "dahl": ("analytic.dahl:simulate", "DESCRIPTION"),
    "friction-circle": ("analytic.friction_circle:simulate", "DESCRIPTION"),
    "viscous": ("analytic.viscous:simulate_linear", "DESCRIPTION_LINEAR"),
    "viscous-power": ("analytic.viscous:simulate_power_law", "DESCRIPTION_POWER"),
}

__all__ = ["BearingError", "Case", "CaseError", "ContactLost", "EngineUnavailable", "MODELS", "SimulationError",
           "Trajectory", "UnknownModel"]
