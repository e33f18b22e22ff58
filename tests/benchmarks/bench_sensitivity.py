"""What decides each verdict: the engine settings one at a time (results: README.md, "pymunk", "Exudyn" and "MuJoCo").

For each engine, on a case (the paper case by default): the expert setup (the engine's defaults) and each of its other
presets (e.g. ``stock``, what a user who does not tune runs) as base rows; then each setting of
`SWEEPS` over its meaningful range, one at a time from the expert setup (every other setting at its
default, plus the sweep's fixed companions, e.g. dt = 5e-5 s for the N read-out).  A companion ``case``
runs the sweep on another built-in case (e.g. ``{"case": "static-hold"}``: whether a load is held), for
that case's ``[run] t_end`` against its own reference; its values then include the default.  Every run is on
the engine's aligned case (the overrides put in the case's ``[engines.<name>]`` table, as a case file
would), for ``t_end`` seconds, and compared with the Coulomb reference re-run on that aligned case by
`comparisons.metrics.compare_pair`: every metric of its catalogue with its tolerance.  The runs last
the case file's ``[run] t_end`` (15 s, the paper case's: a 3 s study misses what happens later, e.g.
an Exudyn step accepted unconverged at 3.1 s), and the reference takes its ``[run.reference]``
options.  One simulation at a time (shared machine: run it under ``nice``); a run that fails is a
row too.

    nice -n 10 .venv/bin/python tests/benchmarks/bench_sensitivity.py                   # every engine, 15 s (~5 min here)
    nice -n 10 .venv/bin/python tests/benchmarks/bench_sensitivity.py --engines exudyn --t-end 3 --out /tmp/s3
    nice -n 10 .venv/bin/python tests/benchmarks/bench_sensitivity.py --presets-only --case long-run --out /tmp/long
    .venv/bin/python tests/benchmarks/bench_sensitivity.py --markdown reports/sensitivity/*.json

An engine takes part through a `SWEEPS` entry (MuJoCo's: `_mujoco`); engines without one get their
base rows only.

Output: ``<out>/<engine>.json`` (default out: reports/sensitivity, where the report reads it), one document per
engine, schema 1:

    {"schema": 1,
     "study": "one at a time",
     "engine": "pymunk-tangent", "case": "paper", "t_end": 15.0, "sample_dt": 1e-4,
     "created": "2026-12-17T21:03:00Z",                         # UTC
     "commit": {"head": "<git rev-parse HEAD>",
                "adapter_modified": false},                     # uncommitted changes to the adapter file
                                                                # (null: not in this repository)
     "adapter": {"module": "engines.pymunk_adapter", "path": "engines/pymunk_adapter.py",
                 "sha256": "<hex of the module's source file>"},
     "versions": {"bearing-crosscheck": ..., "pymunk": ..., ...},   # the engine's versions()
     "moved_threshold": 0.1,
     "rows": [{"setting": "preset" | a setting, "value": ..., "preset": "expert",
               "with": {companion: value},                      # fixed for the whole sweep ("case": another case)
               "overrides": {setting: value, **with},           # {} for the expert row (without "case")
               "status": "ok" | "failed", "message": "" | the failure (one line),
               "metrics": {name: {"value": v | null, "tolerance": t | null, "passed": true | false | null}},
               "failed": [metric names] (["run"] for a failed run),
               "wall_time": s},                                  # the simulation's (to the failure)
              ...]}

Reading it ("what decides each verdict", `comparisons.report.sensitivity.Study.sweeps`): the rows of one sweep share ``setting`` and
``with``; the base is the row with ``setting = "preset"`` and ``value = "expert"``, the value at the
default of every sweep without companions (a sweep with companions lists each of its values).  A
setting flips a verdict when a metric fails at some of its values and passes at others (the base
among them); it moves a metric when the metric's range over the values exceeds ``moved_threshold``
times its tolerance (of its largest magnitude for an informational one).  The
study is older than the adapter it describes when ``adapter.sha256`` differs from the sha256 of the
adapter's source now, ``inspect.getsourcefile(comparisons.run.registry.adapter_class(engine))``.
"""

from __future__ import annotations

import argparse
import hashlib
import inspect
import json
import math
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Callable

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from analytic.case import Case  # noqa: E402
from analytic.errors import BearingError  # noqa: E402
from comparisons.metrics import compare_pair  # noqa: E402
from comparisons.report.sensitivity import MOVED, Study, value_label as _label  # noqa: E402
from comparisons.run import registry  # noqa: E402
from comparisons.units import load_case, load_run  # noqa: E402
from engines.base import own_version, resolve_settings  # noqa: E402

SCHEMA = 1
REFERENCE = "coulomb"
SAMPLE_DT = 1e-4
RESULTS = ROOT / "reports" / "sensitivity"

#: (setting, values, fixed companions) from the case
Sweep = tuple[str, list, dict]


#: The case that asks whether a load is held (a sweep's companion ``case``).
HOLD = {"case": "static-hold"}


def _pymunk(case: Case, ring: bool, stiction: bool = False) -> list[Sweep]:
    c, per_step_dt = case.clearance, 1e-3 * case.gravity * 1e-4
    sweeps = [
        ("dt", [2e-5, 5e-5, 2e-4, 4e-4], {}),
        ("elasticity", [0.0, 0.5, 0.9, 0.99, 1.0] if not ring else [0.5, 0.9, 1.0], {}),
        ("iterations", [3, 30, 100], {}),
        ("collision_slop", [0.0, 1e-4 * c, 1e-2 * c, 5e-2 * c], {}),
        # 0 (all of the overlap every step), then 2 %, 0.5 % and 0.1 % per step at 1e-4 s
        ("collision_bias_time", [0.0] + [-1e-4 / math.log1p(-f) for f in (0.02, 0.005, 0.001)], {}),
        ("stick_speed", [0.1 * per_step_dt, 10 * per_step_dt], {}),
        ("normal_readout", ["sample", "last"], {"dt": 5e-5}),
        # Chipmunk's stock defaults with only their one length, the pixel-scale slop, scaled to the expert's
        ("collision_slop", [1e-3 * c], {"preset": "stock"}),
    ]
    if ring:
        return sweeps + [("segments", [32, 128, 256], {})]
    # where the impulse alternates from step to step (elasticity 1), the read-out decides N
    sweeps += [("normal_readout", ["sample", "last"], {"dt": 5e-5, "elasticity": 1.0}),
               ("static_kinetic_switch", [not stiction], {}),
               ("static_kinetic_switch", [False, True], HOLD)]
    return sweeps


def _exudyn(case: Case, stiction: bool) -> list[Sweep]:
    mgc, eps = case.weight / case.clearance, case.eps_roll
    sweeps = [
        ("dt", [2.5e-5, 5e-5, 2e-4, 4e-4], {}),
        ("contact_stiffness", [f * mgc for f in (10, 30, 100, 300, 1000, 3000, 10000)], {}),
        ("damping_ratio", [0.0, 0.1, 0.3, 0.5, 2.0], {}),
        # the default is 0.01 eps_roll (`engines.exudyn_adapter._friction_zone`); 1e-3 m/s is Exudyn's own
        ("friction_zone", [1e-3 * eps, 0.1 * eps, 0.3 * eps, eps, 3 * eps, 10 * eps, 1e-3], {}),
        ("friction_zone", [1e-3 * eps, 1e-2 * eps, 0.1 * eps, eps], HOLD),
        ("spectral_radius", [0.5, 0.7, 1.0], {}),
        ("discontinuous_ignore_max_iterations", [True], {}),
    ]
    return sweeps + ([("friction_model", ["bristle"], {}), ("friction_model", ["switch", "bristle"], HOLD)] if stiction else [])


def _mujoco(case: Case, stiction: bool) -> list[Sweep]:
    # ranges from the prototype's study (tests/benchmarks/README.md, "MuJoCo"); every derived default
    # follows (a dt re-derives the references tied to it, solimp_dmin follows solimp_dmax, the friction
    # rows' damping b = 1 / dt is held)
    dt = 1e-4
    sweeps = [
        ("dt", [2e-4, 5e-5, 2.5e-5, 1e-5] if not stiction else [5e-5, 2.5e-5, 1e-5], {}),
        ("integrator", ["implicitfast", "implicit", "RK4", "discrete"] if not stiction else ["implicitfast", "RK4"], {}),
        ("cone", ["pyramidal"], {}),
        ("impratio", [1.0, 1e2, 1e4, 1e5, 1e6, 1e8, 1e10] if not stiction else [1.0, 1e4, 1e10], {}),
        ("noslip_iterations", [1, 3, 10] if not stiction else [3], {}),
        ("solref_timeconst", [4e-4, 1e-3, 2e-3, 2e-2] if not stiction else [1e-3], {}),
        ("solref_dampratio", [0.25, 0.35, 0.7, 1.0, 2.0] if not stiction else [1.0], {}),
        # the normal's impedance d (solimp_dmin follows), b = 1 / dt held; then with the friction rows'
        # time constant held at the default's 0.2 s, so that b = 2 / (d 0.2 s) changes with d
        ("solimp_dmax", [1e-4, 1e-2, 0.1, 0.5, 0.9, 0.99] if not stiction else [1e-4, 1e-2, 0.1], {}),
        ("solreffriction_timeconst", [0.0, 0.1, 0.4, 1.0, 4.0] if not stiction else [0.0, 0.4], {}),
        ("diagonal", ["adapter", "qpos0"], {}),
        ("solver", ["CG", "PGS"] if not stiction else ["PGS"], {}),
    ]
    if stiction:
        return sweeps + [
            ("friction_model", ["frictionloss"], {}),
            ("normal_force_estimate", ["previous", "extrapolated"], {"friction_model": "frictionloss"}),
            ("tendon_solimpfriction_dmin", [0.9, 0.99], {"friction_model": "frictionloss"}),
            ("dt", [5e-5, 1e-5], {"friction_model": "frictionloss"}),
            ("noslip_iterations", [0, 3], HOLD),
        ]
    return sweeps + [
        ("solimp_dmax", [1e-4, 1e-2, 0.1, 0.9], {"solreffriction_timeconst": 2 * dt / 1e-3}),
        ("solimp_dmin", [1e-4, 0.9], {}),
        ("solimp_width", [1e-6, 1e-5, 1e-4], {"solimp_dmin": 1e-4}),  # d rises over width from 1e-4 to 1e-3
        ("solimp_width", [1e-6], {}), ("solimp_midpoint", [0.9], {}), ("solimp_power", [6.0], {}),  # flat d: nothing
        ("iterations", [1, 3, 10], {}),
        ("tolerance", [1e-6, 1e-8, 0.0], {}),
        ("ls_iterations", [5], {}),
        ("bore_lead", [0.5, 1.0], {}),
    ]


#: The settings to sweep per engine (the table an added engine extends).
SWEEPS: dict[str, Callable[[Case], list[Sweep]]] = {
    "pymunk-tangent": lambda case: _pymunk(case, ring=False),
    "pymunk-ring": lambda case: _pymunk(case, ring=True),
    "pymunk-stiction": lambda case: _pymunk(case, ring=False, stiction=True),
    "exudyn": lambda case: _exudyn(case, stiction=False),
    "exudyn-stiction": lambda case: _exudyn(case, stiction=True),
    "mujoco": lambda case: _mujoco(case, stiction=False),
    "mujoco-stiction": lambda case: _mujoco(case, stiction=True),
}


def plan(engine: Any, case: Case, presets_only: bool) -> list[tuple[str, Any, dict, dict]]:
    """(setting, value, with, overrides) of every row: the presets, then the sweeps."""
    names = ["expert"] + [p for p in (engine.presets(case) if hasattr(engine, "presets") else {}) if p != "expert"]
    rows = [("preset", p, {}, {} if p == "expert" else {"preset": p}) for p in names]
    if not presets_only:
        for setting, values, companions in SWEEPS.get(engine.name, lambda case: [])(case):
            rows += [(setting, v, companions, {setting: v, **{k: x for k, x in companions.items() if k != "case"}})
                     for v in values]
    return rows


# --------------------------------------------------------------------------- one run
_REFERENCES: dict[tuple, Any] = {}


def reference(aligned: Case, t_end: float, options: dict):
    """The Coulomb reference on `aligned` with the case file's ``[run.reference]`` options, one at a
    time in memory (a 15 s run is ~100 MB)."""
    key = (tuple(sorted(aligned.physical().items())), t_end)
    if key not in _REFERENCES:
        _REFERENCES.clear()
        _REFERENCES[key] = registry.get(REFERENCE).simulate(aligned, t_end=t_end, sample_dt=SAMPLE_DT, **options)
    return _REFERENCES[key]


def _number(x: Any) -> Any:
    """JSON-safe: numpy scalars as Python's, non-finite as null."""
    if hasattr(x, "item"):
        x = x.item()
    return None if isinstance(x, float) and not math.isfinite(x) else x


def run_row(name: str, case: Case, t_end: float, options: dict, setting: str, value: Any, companions: dict, overrides: dict) -> dict:
    engine = registry.get(name)
    row = {"setting": setting, "value": value, "preset": overrides.get("preset", "expert"), "with": companions,
           "overrides": overrides}
    t0 = time.perf_counter()
    if "case" in companions:  # the sweep runs on another case, for its own t_end, against its own reference
        other = companions["case"]
        case, t_end, options = load_case(other), load_run(other).t_end or t_end, load_run(other).reference
    try:
        table = case.with_values(engines={**case.engines, name: {**case.engines.get(name, {}), **overrides}})
        aligned = engine.aligned_case(table)
        dt = float(resolve_settings(engine, aligned)["dt"])
        tr = engine.simulate(aligned, t_end, sample_dt=max(SAMPLE_DT, dt))
        metrics = compare_pair(aligned, reference(aligned, t_end, options), tr).metrics
        row.update(status="ok", message="", wall_time=float(tr.meta["wall_time"]),
                   metrics={m.name: {"value": _number(m.value), "tolerance": _number(m.tolerance), "passed": m.passed}
                            for m in metrics})
        row["failed"] = [m for m, v in row["metrics"].items() if v["passed"] is False]
    except BearingError as exc:  # a run that fails (e.g. the contact-loss guard) is a result
        row.update(status="failed", message=str(exc).splitlines()[0], wall_time=time.perf_counter() - t0,
                   metrics={}, failed=["run"])
    return row


# --------------------------------------------------------------------------- provenance
def adapter_source(name: str) -> Path:
    return Path(inspect.getsourcefile(registry.adapter_class(name)))


def provenance(name: str) -> dict:
    """The commit, whether the adapter file differs from it, and the adapter source's hash."""
    path = adapter_source(name)
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True).stdout.strip()
    try:
        rel = path.resolve().relative_to(ROOT)
        status = subprocess.run(["git", "status", "--porcelain", "--", str(rel)], cwd=ROOT, capture_output=True, text=True)
        modified = bool(status.stdout.strip())
    except ValueError:  # an adapter installed from another package
        rel, modified = path, None
    return {"commit": {"head": head or None, "adapter_modified": modified},
            "adapter": {"module": registry.adapter_class(name).__module__, "path": str(rel),
                        "sha256": hashlib.sha256(path.read_bytes()).hexdigest()}}


def study(name: str, case: Case, t_end: float, options: dict, presets_only: bool) -> dict:
    engine = registry.get(name)
    doc = {"schema": SCHEMA, "study": "one at a time", "engine": name, "case": case.name, "t_end": t_end,
           "sample_dt": SAMPLE_DT, "created": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
           **provenance(name), "versions": {"bearing-crosscheck": own_version(), **engine.versions()},
           "moved_threshold": MOVED, "rows": []}
    for setting, value, companions, overrides in plan(engine, case, presets_only):
        row = run_row(name, case, t_end, options, setting, value, companions, overrides)
        doc["rows"].append(row)
        print(f"{name:16s} {setting:20s} {_label(value):>10s} {_label(companions):>24s}  {row['status']:6s} "
              f"failed: {', '.join(row['failed']) or '-'}  ({row['wall_time']:.2f} s)", flush=True)
    return doc


# --------------------------------------------------------------------------- reading it
def markdown(docs: list[dict]) -> str:
    """The README tables of studies (read the way the report reads them: `comparisons.report.sensitivity`)."""
    lines = []
    for doc in docs:
        st = Study(doc["engine"], "", doc, False, {})
        lines += [f"#### {doc['engine']} ({st.made})", ""]
        lines += [f"* `preset={p}`: {st.preset_verdict(p)}" for p in st.presets]
        lines += ["", "| setting | values | verdicts that flip (failing at) | metrics it moves most (range over the values) | wall s |",
                  "|---|---|---|---|---|"]
        for sw in st.sweeps():
            flips = "; ".join(f"{m} ({', '.join(v)})" for m, v in sorted(sw.flips.items())) or "none"
            moved = sorted(sw.moved.items(), key=lambda kv: -kv[1][2])[:4]
            moves = "; ".join(f"{m} {lo:.3g}..{hi:.3g}" for m, (lo, hi, _) in moved) or "nothing beyond 10 % of a tolerance"
            lines.append(f"| {sw.label} | {', '.join(sw.values)} | {flips} | {moves} | {sw.wall[0]:.2f}-{sw.wall[1]:.2f} |")
        lines.append("")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--engines", default=",".join(SWEEPS), help="comma-separated engine names")
    ap.add_argument("--case", default="paper")
    ap.add_argument("--t-end", type=float, help="s (default: the case file's [run] t_end, 15 s for the paper case)")
    ap.add_argument("--presets-only", action="store_true", help="the base rows only (e.g. at 15 s)")
    ap.add_argument("--out", type=Path, default=RESULTS)
    ap.add_argument("--markdown", nargs="+", type=Path, metavar="FILE.json", help="print the tables of result files and exit")
    args = ap.parse_args()
    if args.markdown:
        print(markdown([json.loads(p.read_text()) for p in args.markdown]))
        return
    case, run = load_case(args.case), load_run(args.case)
    t_end = args.t_end or run.t_end or 15.0
    args.out.mkdir(parents=True, exist_ok=True)
    for name in args.engines.split(","):
        doc = study(name, case, t_end, run.reference, args.presets_only)
        (args.out / f"{name}.json").write_text(json.dumps(doc, indent=1) + "\n")


if __name__ == "__main__":
    main()
