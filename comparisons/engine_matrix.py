"""Real engine versions side by side: one isolated layer per version, the same adapter in each.

``bearing-crosscheck engine-matrix --engine pymunk --versions 6.11.1,7.4.0``:

1. **A layer per version**, cached in ``~/.cache/bearing-crosscheck/layers/<package>-<version>/``
   (``$BEARING_CROSSCHECK_CACHE`` moves the cache): ``pip install --target <dir> --no-deps
   <package>==<version>``, then those of the package's own requirements that the main
   environment does not satisfy (same command, per requirement).  A layer is complete once
   its marker file is written; an interrupted build is started again.
2. **The run**: a child ``sys.executable -m comparisons.cli baseline ...`` with
   ``PYTHONPATH=<layer>:<repo>``, so the layer's engine package shadows the installed one
   (PYTHONPATH comes before site-packages) while numpy, scipy, numba, matplotlib and the
   project itself are the main environment's.  This isolates exactly the engine under test
   (nothing else changes between two versions' rows, so a drift is the engine's) and costs a
   ``pip install`` of one wheel, cheap enough for CI; a full virtual environment per version
   would re-resolve, and possibly change, every other dependency.
   The child records a baseline (the same record as ``bearing-crosscheck baseline``: metrics
   against the reference, curves, events, the drift tolerances from its own step study) and
   the engine's ``versions()``; the parent asserts that the version the adapter reports and
   the file the package was imported from are the layer's, and fails loudly otherwise.
3. **The table**: consecutive versions compared with `comparisons.baselines.compare_records`,
   the machinery of ``bearing-crosscheck check`` (the older version's record is the
   baseline, its drift tolerances apply), written as Markdown.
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
from datetime import datetime, timezone
from pathlib import Path
from typing import Sequence

from analytic.errors import BearingError

from . import baselines

REPO = Path(__file__).resolve().parent.parent
CACHE_ENV = "BEARING_CROSSCHECK_CACHE"
MARKER = ".bearing-crosscheck-layer.json"


class MatrixError(BearingError):
    """The machinery failed (a child imported the wrong engine version, bad arguments): exit 2."""


def cache_root() -> Path:
    return Path(os.environ.get(CACHE_ENV) or Path.home() / ".cache" / "bearing-crosscheck")


def layer_dir(package: str, version: str, root: Path | None = None) -> Path:
    return (root or cache_root()) / "layers" / f"{package}-{version}"


def adapters_for(package: str) -> list[str]:
    """The registered engines that need `package` (``pymunk`` -> pymunk-ring, pymunk-tangent)."""
    from engines import REQUIRES

    return [name for name, (pkg, _) in REQUIRES.items() if pkg == package]


def parse_versions(text: str) -> list[str]:
    out = [v.strip() for v in text.split(",") if v.strip()]
    if len(out) < 2:
        raise MatrixError(f"--versions {text!r}: give at least two versions, comma-separated, e.g. 6.11.1,7.4.0")
    if len(set(out)) != len(out):
        raise MatrixError(f"--versions {text!r}: a version is given twice")
    return out


# --------------------------------------------------------------------------- layers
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


# --------------------------------------------------------------------------- runs
@dataclass
class VersionRun:
    version: str
    layer: Layer
    status: str  # "ok", "failed" (did not install or run)
    message: str = ""
    baseline: baselines.Baseline | None = None
    seconds: float = 0.0

    def reported(self) -> dict[str, dict[str, str]]:
        if self.baseline is None:
            return {}
        return {e: s["versions"] for e, s in self.baseline.doc["engines"].items()}


def child_env(layer: Path) -> dict[str, str]:
    """The environment of a child run: the layer first, then the repo, then whatever PYTHONPATH held."""
    env = os.environ.copy()
    parts = [str(layer), str(REPO)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else [])
    env["PYTHONPATH"] = os.pathsep.join(parts)
    return env


def run_version(package: str, layer: Layer, engines: Sequence[str], case: str, t_end: float, timeout: float,
                workdir: Path, stream=None) -> VersionRun:
    """Record a baseline of `engines` in a child process that imports the layer's `package`."""
    stream = stream or sys.stderr
    out = workdir / f"{package}-{layer.version}.json"
    cmd = [sys.executable, "-m", "comparisons.cli", "baseline", "--case", str(case), "--engines", ",".join(engines),
           "--t-end", repr(float(t_end)), "--timeout", repr(float(timeout)), "-o", str(out)]
    t0 = time.perf_counter()
    prefix = f"  [{package} {layer.version}] "
    proc = subprocess.Popen(cmd, env=child_env(layer.path), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            cwd=os.getcwd())
    tail: list[str] = []
    assert proc.stdout is not None
    for line in proc.stdout:  # the child's progress, prefixed
        line = line.rstrip("\n").split("\r")[-1]
        if line.strip():
            tail = (tail + [line])[-5:]
            stream.write(prefix + line + "\n")
            stream.flush()
    proc.wait()
    seconds = time.perf_counter() - t0
    if proc.returncode != 0:
        why = next((ln for ln in reversed(tail) if ln.startswith("error:")), tail[-1] if tail else f"exit code {proc.returncode}")
        return VersionRun(layer.version, layer, "failed", f"does not run: {why.removeprefix('error: ')}", None, seconds)
    base = baselines.load_baseline(out)
    _assert_layer_version(package, layer, base)
    return VersionRun(layer.version, layer, "ok", "", base, seconds)


def _assert_layer_version(package: str, layer: Layer, base: baselines.Baseline) -> None:
    """The child must have run the layer's version: the adapter's ``versions()`` and the package file say so."""
    for engine, sec in base.doc["engines"].items():
        pkg = sec["engine_package"]
        reported = sec["versions"].get(package, pkg.get("version"))
        where = Path(pkg.get("file", ""))
        inside = str(where).startswith(str(layer.path.resolve()) + os.sep)
        if reported != layer.version or pkg.get("version") != layer.version or not inside:
            raise MatrixError(f"engine-matrix: the run for {package}=={layer.version} imported {package} {reported} from "
                              f"{where} (not the layer {layer.path}); the layer does not shadow the installed package")


# --------------------------------------------------------------------------- the matrix
@dataclass
class MatrixResult:
    package: str
    versions: list[str]
    engines: list[str]
    case: str
    t_end: float
    runs: list[VersionRun]
    pairs: list[tuple[str, str, dict[str, list[baselines.DriftRow]]]]  # (v1, v2, {engine: rows})
    command: str
    wall_time: float
    isolation: str = ""

    @property
    def exit_code(self) -> int:
        failed = any(r.status != "ok" for r in self.runs)
        drift = any(any(row.drifted for row in rows) for _, _, per in self.pairs for rows in per.values())
        return 1 if failed or drift else 0


def run_matrix(package: str, versions: Sequence[str], engines: Sequence[str] | None = None, case: str = "paper",
               t_end: float = 15.0, timeout: float = 600.0, root: Path | None = None, command: str = "",
               stream=None) -> MatrixResult:
    """Build (or reuse) a layer per version, record each version's baseline in it, compare consecutive versions."""
    from . import registry
    from .units import load_case

    stream = stream or sys.stderr
    wall0 = time.perf_counter()
    known = adapters_for(package)
    if not known:
        from engines import REQUIRES

        raise MatrixError(f"--engine {package!r}: no adapter needs that package; engine packages: "
                          f"{', '.join(sorted({p for p, _ in REQUIRES.values()}))}")
    names = list(engines) if engines else known
    for name in names:
        registry.kind(name)  # unknown names: one line with a hint
        if name not in known:
            raise MatrixError(f"--engines: {name} does not run on {package} (its adapters: {', '.join(known)})")
    if not (t_end > 0 and t_end < float("inf")):
        raise MatrixError(f"--t-end: must be a positive number of seconds, got {t_end!r}")
    load_case(case)  # bad case: one line before anything is built
    log = lambda s: (stream.write(s + "\n"), stream.flush())  # noqa: E731
    runs: list[VersionRun] = []
    with tempfile.TemporaryDirectory(prefix="bearing-crosscheck-matrix-") as work:
        for v in versions:
            layer = build_layer(package, v, root, log)
            log(f"{package} {v}: layer {layer.status}" + (f" ({layer.seconds:.1f} s)" if layer.status == "built" else "")
                + (f": {layer.message}" if layer.message else "") + (f"; extra: {', '.join(layer.extra)}" if layer.extra else ""))
            if layer.status == "failed":
                runs.append(VersionRun(v, layer, "failed", layer.message))
                continue
            run = run_version(package, layer, names, case, t_end, timeout, Path(work), stream)
            log(f"{package} {v}: {run.status}" + (f": {run.message}" if run.message else "") + f" ({run.seconds:.1f} s)")
            if run.baseline is not None:  # keep the curves in memory: the work dir goes away
                for e in run.baseline.engines:
                    run.baseline.curves(e)
            runs.append(run)
    pairs = []
    ok = [r for r in runs if r.status == "ok"]
    for a, b in zip(ok, ok[1:]):
        per = {}
        for e in names:
            sa, sb = a.baseline.section(e), b.baseline.section(e)
            per[e] = baselines.compare_records(sa, a.baseline.curves(e), sb, b.baseline.curves(e))
        pairs.append((a.version, b.version, per))
    where = str(layer_dir(package, "<version>", root))
    home = str(Path.home())
    where = "~" + where[len(home):] if where.startswith(home + os.sep) else where
    isolation = (f"one layer per version in {where} (`pip install --target <layer> --no-deps "
                 f"{package}==<version>` plus the package's requirements the environment lacks); each run in a child "
                 f"`{Path(sys.executable).name} -m comparisons.cli baseline` with PYTHONPATH=<layer>:<repo>, so only {package} "
                 "differs between the rows; the version each child imported is asserted from its adapter's versions() "
                 "and the package's file")
    return MatrixResult(package, list(versions), names, case, float(t_end), runs, pairs, command,
                        time.perf_counter() - wall0, isolation)


# --------------------------------------------------------------------------- the table
_KEY_METRICS = ("swing_amplitude_error", "q2_rms_error", "swing_time_error", "q1_sliding_frequency_error",
                "rolling_time_total_error", "normal_force_range_error")


def matrix_markdown(result: MatrixResult) -> str:
    md, num = baselines.md_table, baselines._num
    pkg = result.package
    lines = [f"# Engine matrix: {pkg} {', '.join(result.versions)}", "",
             "<!-- generated by `bearing-crosscheck engine-matrix`; do not edit by hand -->", "",
             f"Command: `{result.command}`", "",
             f"Case `{result.case}`, t_end = {result.t_end:g} s, adapters {', '.join(f'`{e}`' for e in result.engines)}; "
             f"Python {platform.python_version()} on {platform.machine()}; generated "
             f"{datetime.now(timezone.utc).strftime('%Y-%m-%d')} in {result.wall_time:.0f} s.", "",
             f"Isolation: {result.isolation}.", "",
             "Drift between consecutive versions uses the machinery of `bearing-crosscheck check`: the older version's "
             "record is the baseline and its drift tolerances apply (3 x the change from dt to dt/2 in that version, "
             "between 1 % of and the acceptance tolerance against the reference; `comparisons/baselines.py`).", "",
             "## Versions", ""]
    rows = []
    for r in result.runs:
        rep = r.reported()
        shown = "; ".join(f"{e}: " + ", ".join(f"{k} {v}" for k, v in vs.items() if k not in ("python", "numpy"))
                          for e, vs in list(rep.items())[:1]) if rep else ""
        layer = f"{r.layer.status}" + (f" (+ {', '.join(r.layer.extra)})" if r.layer.extra else "")
        rows.append([f"{pkg} {r.version}", layer, r.status if r.status == "ok" else f"failed: {r.message}", shown or "-",
                     f"{r.seconds:.0f} s" if r.seconds else "-"])
    lines += [md(["version", "layer", "run", "versions reported by the adapter", "wall time (child)"], rows), ""]
    # the key metrics against the reference, per version
    ok = [r for r in result.runs if r.status == "ok"]
    if ok:
        lines += ["## Against the reference, per version", "",
                  "Each version's metrics against the Coulomb reference on the adapter's aligned case (acceptance tolerance "
                  "in brackets).", ""]
        mrows = []
        for e in result.engines:
            for m in _KEY_METRICS:
                first = ok[0].baseline.section(e)["metrics"].get(m, {})
                unit, tol = first.get("unit", ""), first.get("tolerance")
                mrows.append([e, f"{m} ({unit})" + (f" [{num(tol, 3)}]" if tol is not None else ""),
                              *[num(r.baseline.section(e)["metrics"].get(m, {}).get("value")) for r in ok]])
        lines += [md(["engine", "metric", *[f"{pkg} {r.version}" for r in ok]], mrows), ""]
    lines += ["## Drift between consecutive versions", ""]
    if not result.pairs:
        lines += ["No two versions ran, so nothing is compared.", ""]
    summary = []
    for v1, v2, per in result.pairs:
        for e, rows_ in per.items():
            drifted = [r for r in rows_ if r.drifted]
            within = sum(r.drifted is False for r in rows_)
            identical = all(r.change == 0 for r in rows_ if r.change is not None)
            summary.append([f"{pkg} {v1} -> {v2}", e, "DRIFT" if drifted else "no drift",
                            (", ".join(f"{r.quantity} ({num(r.change, 3)} {r.unit}, tol {num(r.tolerance, 3)})" for r in drifted)
                             if drifted else f"{within} quantities within tolerance"
                             + (": every change exactly 0 (the same results to the last bit)" if identical else ""))])
    if summary:
        lines += [md(["versions", "engine", "verdict", "beyond tolerance"], summary), ""]
    for v1, v2, per in result.pairs:
        lines += [f"### {pkg} {v1} -> {v2}", ""]
        drows = []
        for e, rows_ in per.items():
            for r in rows_:
                drows.append([e, r.quantity, r.unit, num(r.baseline, 6), num(r.new, 6), num(r.change),
                              num(r.tolerance), {True: "DRIFT", False: "ok", None: "-"}[r.drifted]])
        lines += [md(["engine", "quantity", "unit", v1, v2, "change", "tolerance", "verdict"], drows), ""]
    return "\n".join(lines)


def write_matrix(result: MatrixResult, path: str | Path) -> Path:
    from analytic.trajectory import atomic_write

    path = Path(path)
    atomic_write(path, matrix_markdown(result) + "\n")
    return path
