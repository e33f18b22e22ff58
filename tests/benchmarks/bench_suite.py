"""The validation suite's wall time and where it goes (issue: the full suite, every engine, <= 5 min on
this 2-core machine).

Run:  nice -n 10 .venv/bin/python tests/benchmarks/bench_suite.py [--workers 2] [--cases LIST] [--out suite-bench.json]

Runs `bearing-crosscheck suite` as a process into a fresh folder (nothing reused), then again into the
same folder (every run reused: the cost of the metrics, verdicts and reports alone), and prints: the
process wall times, the suite's own phases (simulations, metrics and verdicts, writing), the sum of the
simulations' own wall times by model and case, and the overhead = process wall time - sum of the
simulations' wall times / workers (the figure the performance issue bounds for a report, each simulation's
``simulate()`` call timed in its worker around that call alone, ``simulate_wall_time_s`` in metrics.json).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CLI = [sys.executable, "-m", "comparisons.cli"]


def run(out: Path, workers: int, cases: str | None = None) -> tuple[float, dict]:
    t0 = time.perf_counter()
    proc = subprocess.run([*CLI, "suite", "-o", str(out), "--workers", str(workers), *(["--cases", cases] if cases else [])], cwd=ROOT,
                          capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode not in (0, 1):
        raise SystemExit(f"suite failed (exit {proc.returncode}): {proc.stderr.strip().splitlines()[-1:]}")
    return wall, json.loads((out / "suite.json").read_text())


def breakdown(doc: dict, wall: float, workers: int) -> dict:
    timing = doc["volatile"]["timing"]
    per_case = {}
    for case in doc["cases"]:
        report = json.loads((Path(doc["_out"]) / case["name"] / "metrics.json").read_text())
        runs = report["volatile"]["timing"]["runs"]
        # each simulate() call's own wall time, timed in its worker (the run's recorded wall time where not recorded)
        per_case[case["name"]] = {k: v["simulate_wall_time_s"] if v.get("simulate_wall_time_s") is not None else v["wall_time_s"]
                                  for k, v in runs.items() if v.get("wall_time_s") is not None}
    total_sim = sum(sum(v.values()) for v in per_case.values())
    return {"process_wall_s": wall, "simulation_phase_s": timing["simulation_wall_time_s"],
            "metrics_and_verdicts_s": timing.get("metrics_and_verdicts_wall_time_s"),
            "suite_total_s": timing["total_wall_time_s"], "writing_s": wall - timing["total_wall_time_s"],
            "runs": timing["runs"], "sum_of_simulations_s": total_sim,
            "overhead_s": wall - total_sim / workers, "per_case_simulations_s": {k: sum(v.values()) for k, v in per_case.items()},
            "per_run_s": per_case}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--cases", help="comma-separated cases (default: the suite's six)")
    ap.add_argument("--out", type=Path, help="write the breakdown as JSON")
    args = ap.parse_args()
    load = os.getloadavg()
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "suite"
        wall, doc = run(out, args.workers, args.cases)
        doc["_out"] = str(out)
        fresh = breakdown(doc, wall, args.workers)
        wall2, doc2 = run(out, args.workers, args.cases)
        doc2["_out"] = str(out)
        resumed = {"process_wall_s": wall2, "runs": doc2["volatile"]["timing"]["runs"]}
    result = {"load_average_before": load, "load_average_after": os.getloadavg(), "workers": args.workers,
              "fresh": fresh, "resumed": resumed, "versions": doc["versions"]}
    f = fresh
    print(f"full suite, fresh folder: {f['process_wall_s']:.0f} s as a process ({f['runs']['ran']} runs); "
          f"simulations {f['simulation_phase_s']:.0f} s (their own wall times sum to {f['sum_of_simulations_s']:.0f} s "
          f"on {args.workers} workers), metrics and verdicts {f['metrics_and_verdicts_s']:.1f} s, "
          f"reports and figures {f['writing_s']:.0f} s; overhead {f['overhead_s']:.1f} s (process wall - sum of the "
          f"simulate() calls / workers; the report's bound is 2 s)")
    print("simulations per case (s): " + ", ".join(f"{k} {v:.0f}" for k, v in f["per_case_simulations_s"].items()))
    slow = sorted(((s, c, r) for c, runs in f["per_run_s"].items() for r, s in runs.items()), reverse=True)[:8]
    print("slowest runs: " + "; ".join(f"{c}/{r} {s:.1f} s" for s, c, r in slow))
    print(f"resumed into the same folder: {resumed['process_wall_s']:.0f} s ({resumed['runs']['reused']} runs reused, "
          f"{resumed['runs']['ran']} run)")
    print(f"load average before {load[0]:.2f}, after {result['load_average_after'][0]:.2f}")
    if args.out:
        args.out.write_text(json.dumps(result, indent=1) + "\n")


if __name__ == "__main__":
    main()
