"""One isolated layer per engine version, cached in ``~/.cache/bearing-crosscheck/layers/<package>-<version>/``
(``$BEARING_CROSSCHECK_CACHE`` moves the cache): ``pip install --target <dir> --no-deps
<package>==<version>``, then those of the package's own requirements that the main environment does
not satisfy (same command, per requirement); a package whose release is split into a meta-package and a
core package (`SPLIT_RELEASES`: mujoco from 4.0) is installed with its core package in the first call.  A layer is complete once its marker file is written;
an interrupted build is started again.  A run in a layer (`child_env`) puts it first on
``PYTHONPATH``, so the layer's engine package shadows the installed one while numpy, scipy, numba,
matplotlib and the project itself are the main environment's: exactly the engine under test
changes between two versions' rows, and it costs a ``pip install`` of one wheel, cheap enough for CI
(a full virtual environment per version would re-resolve, and possibly change, every other dependency).
"""

from __future__ import annotations

import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

from analytic.errors import BearingError

REPO = Path(__file__).resolve().parents[2]
CACHE_ENV = "BEARING_CROSSCHECK_CACHE"
MARKER = ".bearing-crosscheck-layer.json"


LAYER_ENV = "BEARING_CROSSCHECK_LAYER"  # set by `child_env`: the layer a child run must import its engine from


@dataclass(frozen=True)
class SplitRelease:
    """A package whose release is split from a version on: the package becomes a meta-package over a
    companion core package that carries the binaries, and requires it at the same version."""

    companion: str  # the core package's distribution
    since: str  # the first split release
    modules: tuple[str, ...]  # the modules that carry the binaries: a child must import them from its layer
    why: str = ""


#: Packages whose release includes a companion core package from a version on (the layer-builder switch).
#: ``mujoco`` 4.0 split into ``mujoco`` (pure Python, ``mujoco/__init__.py`` extends ``__path__``),
#: ``mujoco-core`` (the bindings) and ``mujoco-studio``: ``pip install --target L --no-deps mujoco==V`` alone
#: leaves a layer whose ``import mujoco`` takes the main environment's ``mujoco-core`` (with 4.1.0
#: installed, a "4.0.0" layer refuses to import, a "4.1.0" layer silently runs the environment's
#: binaries), and installing ``mujoco-core`` afterwards into the same target is skipped by pip ("Target
#: directory ... already exists").  So both go in one pip call into a fresh directory, and the child
#: checks that ``mujoco._functions`` (the bindings, in every release) comes from the layer.
SPLIT_RELEASES: dict[str, SplitRelease] = {
    "mujoco": SplitRelease("mujoco-core", "4.0.0", ("mujoco._functions",),
                           "mujoco >= 4.0 is a meta-package over mujoco-core"),
}


class LayerError(BearingError):
    """A child run that imported its engine's binaries from outside its layer (one line)."""


def _canonical(name: str) -> str:
    return name.lower().replace("_", "-").replace(".", "-")


def install_requirements(package: str, version: str) -> list[str]:
    """What one ``pip install --target <layer> --no-deps`` call installs for `package`==`version`: the
    package, and its companion core package at the same version where its release is split
    (`SPLIT_RELEASES`), in the same call."""
    from packaging.version import InvalidVersion, Version

    out = [f"{package}=={version}"]
    split = SPLIT_RELEASES.get(_canonical(package))
    if split is not None:
        try:
            if Version(version) >= Version(split.since):
                out.append(f"{split.companion}=={version}")
        except InvalidVersion:
            pass  # pip reports it
    return out


def check_isolation(package: str, layer: str | Path | None = None) -> dict[str, str]:
    """In a child run: the file of each module of `package` that must come from the layer
    (`SPLIT_RELEASES` modules), imported now; `LayerError` (one line) if one lies outside the layer.
    `layer`: by default the child's ``$BEARING_CROSSCHECK_LAYER`` (none: not in a layer, nothing checked)."""
    import importlib

    where = layer if layer is not None else os.environ.get(LAYER_ENV)
    split = SPLIT_RELEASES.get(_canonical(package))
    if not where or split is None:
        return {}
    root = Path(where).resolve()
    found = {}
    for name in split.modules:
        try:
            module = importlib.import_module(name)
        except ImportError as exc:
            raise LayerError(f"engine-matrix: {name} does not import in the layer {root}: {str(exc).splitlines()[0]}") from None
        path = Path(getattr(module, "__file__", "") or "").resolve()
        if root not in path.parents:
            raise LayerError(f"engine-matrix: {name} was imported from {path}, outside the layer {root} "
                             f"({split.why}: the layer must hold {split.companion} too)")
        found[name] = str(path)
    return found


def cache_root() -> Path:
    return Path(os.environ.get(CACHE_ENV) or Path.home() / ".cache" / "bearing-crosscheck")


def layer_dir(package: str, version: str, root: Path | None = None) -> Path:
    return (root or cache_root()) / "layers" / f"{package}-{version}"



@dataclass
class Layer:
    package: str
    version: str
    path: Path
    status: str  # "built", "cached" or "failed"
    message: str = ""
    extra: list[str] = field(default_factory=list)  # requirements installed into the layer besides the package
    seconds: float = 0.0


def _pip(args: Sequence[str], timeout: float = 900.0) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-m", "pip", "--disable-pip-version-check", "--no-input", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)


def _pip_error(proc: subprocess.CompletedProcess) -> str:
    lines = [ln.strip() for ln in (proc.stderr + "\n" + proc.stdout).splitlines()
             if ln.strip() and not ln.startswith("WARNING: Location")]
    errs = [ln for ln in lines if ln.startswith("ERROR")]
    return (errs[0] if errs else lines[-1] if lines else f"pip exited with {proc.returncode}")[:300]


def missing_requirements(folder: Path, package: str) -> list[str]:
    """The requirements of the distribution `package` installed in `folder` that neither the main
    environment nor `folder` satisfies (markers evaluated here; extras left out)."""
    import importlib.metadata as md

    from packaging.requirements import Requirement
    from packaging.utils import canonicalize_name

    def installed(name: str, paths: list[str] | None) -> str | None:
        for dist in (md.distributions(path=paths) if paths is not None else md.distributions()):
            if canonicalize_name(dist.metadata["Name"] or "") == canonicalize_name(name):
                return dist.version
        return None

    dist = next((d for d in md.distributions(path=[str(folder)])
                 if canonicalize_name(d.metadata["Name"] or "") == canonicalize_name(package)), None)
    if dist is None:
        return []
    out = []
    for text in dist.requires or []:
        req = Requirement(text)
        if req.marker is not None and not req.marker.evaluate({"extra": ""}):
            continue
        have = installed(req.name, [str(folder)]) or installed(req.name, None)
        if have is None or not req.specifier.contains(have, prereleases=True):
            out.append(str(req).split(";")[0].strip())
    return out


def build_layer(package: str, version: str, root: Path | None = None, log=None) -> Layer:
    """The layer of `package`==`version`, built if it is not cached; a failure is the Layer's status."""
    log = log or (lambda s: None)
    path = layer_dir(package, version, root)
    marker = path / MARKER
    if marker.exists():
        try:
            info = json.loads(marker.read_text())
            if info.get("python") == _python_tag():
                return Layer(package, version, path, "cached", "", info.get("extra", []))
        except (OSError, json.JSONDecodeError):
            pass
    t0 = time.perf_counter()
    log(f"building layer {package}=={version} in {path} ...")
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.", dir=path.parent))
    try:
        # one call into the fresh directory: a split release's core package with it (`install_requirements`)
        proc = _pip(["install", "--quiet", "--no-compile", "--target", str(tmp), "--no-deps", *install_requirements(package, version)])
        if proc.returncode != 0:
            return Layer(package, version, path, "failed", f"does not install: {_pip_error(proc)}", seconds=time.perf_counter() - t0)
        extra: list[str] = []
        for _ in range(20):  # the package's own requirements the main environment lacks (and theirs)
            todo = [r for r in missing_requirements(tmp, package) if r not in extra]
            for dist in list(extra):
                name = dist.split("=")[0].split("<")[0].split(">")[0].split("!")[0].split("~")[0].strip()
                todo += [r for r in missing_requirements(tmp, name) if r not in extra and r not in todo]
            if not todo:
                break
            for req in todo:
                proc = _pip(["install", "--quiet", "--no-compile", "--target", str(tmp), "--no-deps", req])
                if proc.returncode != 0:
                    return Layer(package, version, path, "failed", f"requirement {req} does not install: {_pip_error(proc)}",
                                 seconds=time.perf_counter() - t0)
                extra.append(req)
        (tmp / MARKER).write_text(json.dumps({"package": package, "version": version, "python": _python_tag(),
                                              "extra": extra}, indent=1) + "\n")
        if path.exists():
            shutil.rmtree(path)
        tmp.rename(path)
        return Layer(package, version, path, "built", "", extra, time.perf_counter() - t0)
    except subprocess.TimeoutExpired:
        return Layer(package, version, path, "failed", "pip did not finish within 15 min", seconds=time.perf_counter() - t0)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)


def _python_tag() -> str:
    return f"{platform.python_implementation()} {platform.python_version()} {platform.machine()}"



def child_env(layer: Path) -> dict[str, str]:
    """The environment of a child run: the layer first, then the repo, then whatever PYTHONPATH held."""
    env = os.environ.copy()
    parts = [str(layer), str(REPO)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else [])
    env["PYTHONPATH"] = os.pathsep.join(parts)
    env[LAYER_ENV] = str(layer)
    return env

