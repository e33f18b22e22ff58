"""Real engine versions side by side: one isolated layer per version (`comparisons.regression.layers`),
the same adapter run in each.

``bearing-crosscheck engine-matrix --engine pymunk --versions 6.11.1,7.4.0``:

1. **A layer per version** (`build_layer`), cached.
2. **The runs**: every engine of the package at its step and at half of it (the step study of
   ``bearing-crosscheck baseline``), through the one runner in its fresh-interpreter mode
   (``python -m comparisons.run.child`` with ``PYTHONPATH=<layer>:<repo>``, `child_env`), so the
   layer's engine package shadows the installed one; the references run once, here.  Each version's
   runs become a baseline document (`record.baseline_document`, the same record as ``baseline``:
   metrics against the reference, curves, events, the drift tolerances from its own step study),
   and the version the adapter reported and the file the package was imported from must be the
   layer's, or the command stops (`MatrixError`).
3. **The table**: consecutive versions compared with `drift.compare_records`, the machinery of
   ``bearing-crosscheck check`` (the older version's record is the baseline, its drift tolerances
   apply), written as Markdown.
"""

from __future__ import annotations

import os
import platform
import sys
import time
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Sequence

from analytic.case import Case
from analytic.trajectory import Trajectory, atomic_write

from ..formatting import md_table, num
from ..run import registry
from ..run.progress import ProgressPrinter
from ..run.provenance import engine_package
from ..run.runner import run_here, run_jobs
from ..units import load_case
from .baseline import Baseline
from .drift import DriftRow, compare_records
from .errors import MatrixError
from .layers import SPLIT_RELEASES, Layer, build_layer, check_isolation, child_env, layer_dir
from .record import EnginePlan, baseline_document, failure_text, plan_engines, reference_jobs, reference_key, step_study_jobs


def adapters_for(package: str) -> list[str]:
    """The registered engines whose adapters need the distribution `package` (``pymunk`` -> pymunk-ring, pymunk-stiction, pymunk-tangent)."""
    return [name for name in registry.engine_names() if registry.distribution(name) == package]


def parse_versions(text: str) -> list[str]:
    out = [v.strip() for v in text.split(",") if v.strip()]
    if len(out) < 2:
        raise MatrixError(f"--versions {text!r}: give at least two versions, comma-separated, e.g. 6.11.1,7.4.0")
    if len(set(out)) != len(out):
        raise MatrixError(f"--versions {text!r}: a version is given twice")
    return out



@dataclass
class VersionRun:
    version: str
    layer: Layer
    status: str  # "ok", "failed" (did not install or run)
    message: str = ""
    baseline: Baseline | None = None
    seconds: float = 0.0

    def reported(self) -> dict[str, dict[str, str]]:
        if self.baseline is None:
            return {}
        return {e: s["versions"] for e, s in self.baseline.doc["engines"].items()}


def layer_run(name: str, case: Case, t_end: float, progress=None, **options: Any) -> Trajectory | Any:
    """A simulation in a version's layer (run in the fresh child): the trajectory, with the engine
    package it imported in ``meta["engine_package"]``, or the `RunFailure`.  A split release's binaries
    (`layers.SPLIT_RELEASES`) must come from the layer: checked here, in the child, before the run."""
    checked = check_isolation(registry.distribution(name))  # a split release's binaries from the layer, or LayerError
    out = run_here(name, case, t_end, progress, **options)
    package = {**engine_package(name), **({"layer_modules": checked} if checked else {})}
    return out.with_meta(engine_package=package) if isinstance(out, Trajectory) else out


def run_version(package: str, layer: Layer, plans: Sequence[EnginePlan], references: dict[str, Trajectory], case: Case,
                t_end: float, timeout: float, progress: ProgressPrinter) -> VersionRun:
    """Every engine of `plans` at dt and dt/2 in fresh interpreters that import the layer's `package`,
    recorded as one baseline document against the `references` (by `reference_key`)."""
    t0 = time.perf_counter()
    jobs = step_study_jobs(plans, t_end, target=layer_run)
    outcomes = run_jobs(list(jobs.values()), workers=2, timeout=timeout, events=progress, mode="fresh",
                        env=child_env(layer.path))
    seconds = time.perf_counter() - t0
    failed = [(k, failure_text(o)) for k, o in outcomes.items() if failure_text(o)]
    if failed:
        return VersionRun(layer.version, layer, "failed", f"does not run: {failed[0][0]}: {failed[0][1]}", None, seconds)
    runs = {p.name: (outcomes[f"{p.name}@dt"].trajectory, outcomes[f"{p.name}@dt/2"].trajectory,
                     references[reference_key(p.aligned, p.sample_dt)]) for p in plans}
    doc, curves = baseline_document(case, plans, runs, t_end, plans[0].sample_dt if plans else 1e-4, "")
    base = Baseline(doc, Path(f"{package}-{layer.version}"), dict(curves))
    _assert_layer_version(package, layer, base)
    return VersionRun(layer.version, layer, "ok", "", base, seconds)


def _assert_layer_version(package: str, layer: Layer, base: Baseline) -> None:
    """The child must have run the layer's version: the adapter's ``versions()`` and the package file say so."""
    for sec in base.doc["engines"].values():
        pkg = sec["engine_package"]
        reported = sec["versions"].get(package, pkg.get("version"))
        where = Path(pkg.get("file", ""))
        inside = str(where).startswith(str(layer.path.resolve()) + os.sep)
        if reported != layer.version or pkg.get("version") != layer.version or not inside:
            raise MatrixError(f"engine-matrix: the run for {package}=={layer.version} imported {package} {reported} from "
                              f"{where} (not the layer {layer.path}); the layer does not shadow the installed package")


@dataclass
class MatrixResult:
    package: str
    versions: list[str]
    engines: list[str]
    case: str
    t_end: float
    runs: list[VersionRun]
    pairs: list[tuple[str, str, dict[str, list[DriftRow]]]]  # (v1, v2, {engine: rows})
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
    """Build (or reuse) a layer per version, record each version's runs in it, compare consecutive versions."""
    progress = ProgressPrinter(stream=stream or sys.stderr)
    wall0 = time.perf_counter()
    known = adapters_for(package)
    if not known:
        raise MatrixError(f"--engine {package!r}: no adapter needs that package; engine packages: "
                          f"{', '.join(sorted({registry.distribution(n) for n in registry.engine_names()}))}")
    names = list(engines) if engines else known
    for name in names:
        registry.kind(name)  # unknown names: one line with a hint
        if name not in known:
            raise MatrixError(f"--engines: {name} does not run on {package} (its adapters: {', '.join(known)})")
    if not (t_end > 0 and t_end < float("inf")):
        raise MatrixError(f"--t-end: must be a positive number of seconds, got {t_end!r}")
    the_case = load_case(case)  # bad case: one line before anything is built
    plans = plan_engines(names, the_case, 1e-4)
    refs = run_jobs(list(reference_jobs(plans, t_end).values()), workers=2, timeout=timeout, events=progress)
    bad = next((o for o in refs.values() if failure_text(o)), None)
    if bad is not None:
        raise MatrixError(f"engine-matrix: the reference does not run: {failure_text(bad)}")
    references = {k: o.trajectory for k, o in refs.items()}
    runs: list[VersionRun] = []
    for v in versions:
        layer = build_layer(package, v, root, progress.line)
        progress.line(f"{package} {v}: layer {layer.status}" + (f" ({layer.seconds:.1f} s)" if layer.status == "built" else "")
                      + (f": {layer.message}" if layer.message else "") + (f"; extra: {', '.join(layer.extra)}" if layer.extra else ""))
        if layer.status == "failed":
            runs.append(VersionRun(v, layer, "failed", layer.message))
            continue
        run = run_version(package, layer, plans, references, the_case, t_end, timeout, progress)
        progress.line(f"{package} {v}: {run.status}" + (f": {run.message}" if run.message else "") + f" ({run.seconds:.1f} s)")
        runs.append(run)
    pairs = []
    ok = [r for r in runs if r.status == "ok"]
    for a, b in zip(ok, ok[1:]):
        per = {}
        for e in names:
            sa, sb = a.baseline.section(e), b.baseline.section(e)
            per[e] = compare_records(sa, a.baseline.curves(e), sb, b.baseline.curves(e))
        pairs.append((a.version, b.version, per))
    where = str(layer_dir(package, "<version>", root))
    home = str(Path.home())
    where = "~" + where[len(home):] if where.startswith(home + os.sep) else where
    isolation = (f"one layer per version in {where} (`pip install --target <layer> --no-deps "
                 f"{package}==<version>` plus the package's requirements the environment lacks); each engine run in a "
                 f"fresh `{Path(sys.executable).name} -m comparisons.run.child` with PYTHONPATH=<layer>:<repo>, so only "
                 f"{package} differs between the rows; the version each child imported is asserted from its adapter's "
                 "versions() and the package's file")
    split = SPLIT_RELEASES.get(package)
    if split is not None:
        isolation += (f"; from {package} {split.since} on ({split.why}) the layer is `{package}==<version> "
                      f"{split.companion}==<version>` in one pip call into a fresh directory, and each child checks that "
                      f"{', '.join(split.modules)} was imported from its layer")
    return MatrixResult(package, list(versions), names, case, float(t_end), runs, pairs, command,
                        time.perf_counter() - wall0, isolation)


# --------------------------------------------------------------------------- the table
_KEY_METRICS = ("swing_amplitude_error", "q2_rms_error", "swing_time_error", "q1_sliding_frequency_error",
                "rolling_time_total_error", "normal_force_range_error")


def matrix_markdown(result: MatrixResult) -> str:
    md = md_table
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
             "between 1 % of and the acceptance tolerance against the reference; `comparisons/regression/drift.py`).", "",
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
    path = Path(path)
    atomic_write(path, matrix_markdown(result) + "\n")
    return path
