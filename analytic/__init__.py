"""The reference: the paper's friction models (Banerjee & Kane, Eqs. 2-17) and the problem's types.

Layers, each importing only those below it (import-linter holds them, ``pyproject.toml``):

* the problem's types, shared with the engines and the harness: `Case` (``case``),
  `Trajectory` (``trajectory``) and the error types (``errors``);
* ``equations``: one module per model, compiled right-hand sides and event functions;
* ``solver``: the compiled DOP853 with dense output and event location, and its dispatch
  to the equations by model kind;
* ``runners``: each model's run, equations and solver joined into a `Trajectory`.

``derivation`` (sympy, test-only) derives the equations again; ``EQUATIONS.md`` lists the
corrections to the printed ones.  `MODELS` lists the runnable models by name, each as
``("module:function", description)``, resolved lazily by ``comparisons.run.registry``.
"""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

from .case import Case
from .errors import BearingError, CaseError, ContactLost, EngineUnavailable, SimulationError, UnknownModel
from .trajectory import Trajectory


def _numba_cache_dir(root: Path | None = None) -> str:
    """A cache directory keyed by the source of this package.

    numba invalidates a cached function only when its own file changes, not when a
    function it calls (in another module) does; keying the directory by the hash of
    every module below `root` (this package) that holds compiled code, wherever it sits,
    makes a stale kernel impossible.
    """
    root = Path(__file__).parent if root is None else Path(root)
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        source = path.read_bytes()
        if b"@njit" in source:
            digest.update(path.relative_to(root).as_posix().encode() + source)
    cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")  # home looked up only when needed
    return str(cache / "bearing-crosscheck" / f"numba-{digest.hexdigest()[:16]}")


if "NUMBA_CACHE_DIR" not in os.environ:
    if "numba" in sys.modules:  # numba read its configuration already
        sys.modules["numba"].config.CACHE_DIR = _numba_cache_dir()
    else:  # read when numba is imported; child processes inherit it
        os.environ["NUMBA_CACHE_DIR"] = _numba_cache_dir()

#: The reference models: name -> ("module:function", one-line description).
MODELS = {
    "coulomb": ("analytic.runners.coulomb:simulate",
                "Coulomb friction, 2 DOF hybrid: sliding / rolling / transition with exact event location (Eqs. 1-10)"),
    "dahl": ("analytic.runners.one_angle:simulate_dahl", "Dahl friction torque (Eqs. 11-12), one angle"),
    "friction-circle": ("analytic.runners.one_angle:simulate_friction_circle",
                        "Friction circle, radius mu_k r (Eqs. 13-14), implicit in q'', one angle"),
    "viscous": ("analytic.runners.one_angle:simulate_viscous", "Linear viscous friction c q' (Eq. 17), one angle"),
    "viscous-power": ("analytic.runners.one_angle:simulate_viscous_power",
                      "Power-law viscous friction (Eqs. 15-16), one angle"),
}

__all__ = ["BearingError", "Case", "CaseError", "ContactLost", "EngineUnavailable", "MODELS", "SimulationError",
           "Trajectory", "UnknownModel"]
