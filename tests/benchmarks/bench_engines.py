"""Speed of every engine (results: README.md, "Speed"): each available engine at its defaults, the paper case,
10 s simulated, sampled every 1e-4 s with the recording, in this process, best of 3 after a warm-up; wall and
CPU time.  Plus the variants worth knowing the cost of (`VARIANTS`: MuJoCo's friction-loss check and a halved
step, issue 14's tendon setup) and the base's own bookkeeping (a null engine that steps nothing).

    nice -n 10 .venv/bin/python tests/benchmarks/bench_engines.py                         # ~2 min here
    nice -n 10 .venv/bin/python tests/benchmarks/bench_engines.py --engines mujoco,mujoco-stiction --out /tmp/speed.json
    .venv/bin/python tests/benchmarks/bench_engines.py --markdown /tmp/speed.json

One simulation at a time; the machine is shared, so the load average (before and after) is printed with
the table: differences below ~10 % are noise at a load of 2 on 2 CPUs.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from array import array
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from analytic.case import Case  # noqa: E402
from comparisons.run import registry  # noqa: E402
from comparisons.units import load_case  # noqa: E402
from engines.base import Capabilities, StepEngine  # noqa: E402

T_END = 10.0
SAMPLE_DT = 1e-4
#: Targets per 10 s simulated (issue 14 for MuJoCo).
TARGETS = {"mujoco": 1.5, "mujoco-stiction": 15.0}
#: (engine, label, overrides) run besides every engine's defaults.
VARIANTS = [
    ("mujoco-stiction", "friction_model = frictionloss (N solved)", {"friction_model": "frictionloss"}),
    ("mujoco", "dt = 5e-5 s (derived settings follow)", {"dt": 5e-5}),
    ("mujoco-stiction", "dt = 5e-5 s (derived settings follow)", {"dt": 5e-5}),
    ("mujoco-stiction", "issue 14's tendon setup (frictionloss, N of the step before, dt 1e-5, solref (2 dt, 1), "
     "solimp 0.9 0.95, tendon d 0.9)",
     {"friction_model": "frictionloss", "normal_force_estimate": "previous", "dt": 1e-5, "solref_timeconst": 2e-5,
      "solref_dampratio": 1.0, "solimp_dmin": 0.9, "solimp_dmax": 0.95, "tendon_solimpfriction_dmin": 0.9}),
]


class Null(StepEngine):
    """Steps nothing: the cost of the base's bookkeeping (chunks, checks, the trajectory)."""

    name, description = "null", "no engine"
    capabilities = Capabilities(False, False, "rigid")

    def versions(self) -> dict[str, str]:
        return {}

    def default_settings(self, case: Case) -> dict:
        return {"dt": 1e-4}

    def _build(self, case: Case, settings) -> tuple[float, ...]:
        return (0.0,)

    def _advance(self, samples: int, per_sample: int, dt: float, out: array) -> None:
        for _ in range(samples):
            for _ in range(per_sample):
                pass
            out.append(0.0)

    def _outputs(self, records: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, ...]:
        zero = np.zeros(len(t))
        return zero, zero, zero, zero, zero + 1.0, zero, zero.astype(bool), zero + 1.0  # engines.base.OUTPUTS


def timed(engine: Any, case: Case, t_end: float, runs: int, **overrides: Any) -> dict:
    """Best of `runs` after a warm-up of 0.1 s: wall and CPU seconds of ``simulate``."""
    engine.simulate(case, 0.1, sample_dt=SAMPLE_DT, **overrides)
    walls, cpus = [], []
    for _ in range(runs):
        w0, c0 = time.perf_counter(), time.process_time()
        engine.simulate(case, t_end, sample_dt=SAMPLE_DT, **overrides)
        walls.append(time.perf_counter() - w0)
        cpus.append(time.process_time() - c0)
    return {"wall": min(walls), "cpu": min(cpus), "walls": walls, "cpus": cpus}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--engines", help="comma-separated (default: every available engine)")
    ap.add_argument("--t-end", type=float, default=T_END)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--no-variants", action="store_true")
    ap.add_argument("--out", type=Path, help="write the results as JSON")
    ap.add_argument("--markdown", type=Path, metavar="FILE.json", help="print the table of a result file and exit")
    args = ap.parse_args()
    if args.markdown:
        print(markdown(json.loads(args.markdown.read_text())))
        return
    case = load_case("paper")
    names = args.engines.split(",") if args.engines else [n for n in registry.engine_names() if registry.unavailable_reason(n) is None]
    jobs = [(n, "defaults", {}) for n in names]
    if not args.no_variants:
        jobs += [v for v in VARIANTS if v[0] in names]
    doc = {"t_end": args.t_end, "sample_dt": SAMPLE_DT, "runs": args.runs, "load_before": os.getloadavg(),
           "created": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), "rows": []}
    null = timed(Null(), case, args.t_end, args.runs)
    doc["rows"].append({"engine": "null (the base's bookkeeping)", "setting": "", "versions": {}, **null})
    for name, label, overrides in jobs:
        engine = registry.get(name)
        row = {"engine": name, "setting": label, "overrides": overrides, "versions": engine.versions(),
               **timed(engine, case, args.t_end, args.runs, **overrides)}
        doc["rows"].append(row)
        print(f"{name:16s} {label[:60]:60s} wall {row['wall']:.3f} s  cpu {row['cpu']:.3f} s  "
              f"({', '.join(f'{w:.2f}' for w in row['walls'])})", flush=True)
    doc["load_after"] = os.getloadavg()
    print()
    print(markdown(doc))
    if args.out:
        args.out.write_text(json.dumps(doc, indent=1) + "\n")


def markdown(doc: dict) -> str:
    load = "/".join(f"{x:.1f}" for x in doc["load_before"]) + " -> " + "/".join(f"{x:.1f}" for x in doc["load_after"])
    lines = [f"{doc['t_end']:g} s simulated, sample_dt {doc['sample_dt']:g} s with the recording, best of {doc['runs']} "
             f"after a warm-up, in-process; load average (1/5/15 min) {load}; {doc['created']}", "",
             "| engine | setting | wall (s) | CPU (s) | target | runs, wall (s) |", "|---|---|---|---|---|---|"]
    for r in doc["rows"]:
        target = TARGETS.get(r["engine"]) if r.get("setting") == "defaults" else None
        mark = "" if target is None else f"<= {target:g} s " + ("✓" if r["wall"] * T_END / doc["t_end"] <= target else "✗")
        lines.append(f"| {r['engine']} | {r['setting']} | **{r['wall']:.2f}** | {r['cpu']:.2f} | {mark} | "
                     f"{', '.join(f'{w:.2f}' for w in r['walls'])} |")
    return "\n".join(lines)


if __name__ == "__main__":
    main()
