"""One isolated layer per engine version, cached in ``~/.cache/bearing-crosscheck/layers/<package>-<version>/``
(``$BEARING_CROSSCHECK_CACHE`` moves the cache): ``pip install --target <dir> --no-deps
<package>==<version>``, then those of the package's own requirements that the main environment does
not satisfy (same command, per requirement).  A layer is complete once its marker file is written;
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

REPO = Path(__file__).resolve().parents[2]
CACHE_ENV = "BEARING_CROSSCHECK_CACHE"
MARKER = ".bearing-crosscheck-layer.json"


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
        proc = _pip(["install", "--quiet", "--no-compile", "--target", str(tmp), "--no-deps", f"{package}=={version}"])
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
    return env

