"""The report's, the check's and the CLI's start-up wall time, and the overhead the performance issue bounds.

Run:  .venv/bin/python tests/benchmarks/bench_report.py [--runs 3] [--models LIST] [--engines LIST] [--out FILE.json]

Each command runs as a process (best of ``--runs``, after one warm-up of the check so that the numba
kernels are in their on-disk cache):

* ``bearing-crosscheck report --models LIST -o TMP`` (default: the paper's models and engines of the issue):
  the process's wall time, and from ``TMP/metrics.json`` (``volatile.timing``) the comparison's own total,
  the runs' phase, the figures' phase (from their start, beside the claims) and their CPU seconds per process,
  the parent's and its children's CPU seconds, the sum of the ``simulate()``
  calls' wall times (each timed in its worker around that call alone) and the **overhead** = process wall
  time - that sum / jobs (target <= 2 s), as the report wrote it (``overhead_s``, up to writing
  metrics.json) and as measured here from outside (the whole process);
* ``bearing-crosscheck check --engines LIST --report TMP`` (the four engines of the issue by default):
  the same figures from ``TMP/check-paper.json`` (``timing``);
* ``bearing-crosscheck --help``.

The machine is shared: the load average (1 min) is printed before and after each command.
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
MODELS = "dahl,friction-circle,viscous,viscous-power,exudyn,exudyn-stiction,pymunk-ring,pymunk-tangent"
ENGINES = "exudyn,exudyn-stiction,pymunk-ring,pymunk-tangent"


def timed(cmd: list[str]) -> tuple[float, int]:
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode not in (0, 1):
        raise SystemExit(f"{' '.join(cmd[2:])} failed (exit {proc.returncode}): {proc.stderr.strip().splitlines()[-1:]}")
    return wall, proc.returncode


def one_report(models: str) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        load = os.getloadavg()[0]
        wall, _ = timed([*CLI, "report", "--models", models, "-o", tmp])
        t = json.loads((Path(tmp) / "metrics.json").read_text())["volatile"]["timing"]
    sims = t["simulate_wall_time_sum_s"]
    return {"process_wall_s": wall, "load_before": load, "load_after": os.getloadavg()[0],
            "inside_total_s": t["total_wall_time_s"], "runs_phase_s": t["simulation_wall_time_s"],
            "figures_phase_s": t["figures_wall_time_s"], "simulate_sum_s": sims, "jobs": t["jobs"],
            "overhead_written_s": t.get("overhead_s"), "overhead_s": wall - sims / t["jobs"],
            "figures_cpu_s": t.get("figures_cpu_s"), "process_cpu_s": t.get("process_cpu_s"),
            "claims_s": t.get("claims_wall_time_s")}


def one_check(engines: str) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        load = os.getloadavg()[0]
        wall, _ = timed([*CLI, "check", "--engines", engines, "--report", tmp, "--no-obtained"])
        t = json.loads((Path(tmp) / "check-paper.json").read_text())["timing"]
    sims = t["simulate_wall_time_sum_s"]
    return {"process_wall_s": wall, "load_before": load, "load_after": os.getloadavg()[0],
            "inside_total_s": t["total_wall_time_s"], "simulate_sum_s": sims, "jobs": t["jobs"],
            "overhead_written_s": t.get("overhead_s"), "overhead_s": wall - sims / t["jobs"]}


def show(name: str, runs: list[dict], target: float) -> None:
    best = min(runs, key=lambda r: r["process_wall_s"])
    print(f"{name}: best of {len(runs)} {best['process_wall_s']:.2f} s as a process (target <= {target:g} s; all: "
          + ", ".join(f"{r['process_wall_s']:.2f}" for r in runs) + ")")
    extra = "".join(f", {k.replace('_s', '').replace('_', ' ')} {best[k]:.2f} s" for k in ("runs_phase_s", "figures_phase_s") if k in best)
    print(f"  inside {best['inside_total_s']:.2f} s{extra}; simulate() calls sum to {best['simulate_sum_s']:.2f} s on "
          f"{best['jobs']} workers; overhead {best['overhead_s']:.2f} s (target <= 2 s; as written by the command "
          f"{best['overhead_written_s']:.2f} s); load {best['load_before']:.2f} -> {best['load_after']:.2f}")
    print("  overhead of every run (s): " + ", ".join(f"{r['overhead_s']:.2f}" for r in runs))
    if best.get("process_cpu_s"):
        cpu = best["process_cpu_s"]
        figs = best.get("figures_cpu_s") or []
        print(f"  CPU: parent {cpu['parent']:.2f} s, its finished children {cpu['children']:.2f} s (figures "
              + " + ".join(f"{c:.2f}" for c in figs if c is not None) + " s, the last in the parent); claims and "
              f"regime {best['claims_s']:.2f} s")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--models", default=MODELS)
    ap.add_argument("--engines", default=ENGINES)
    ap.add_argument("--skip", default="", help="comma-separated: report, check, help")
    ap.add_argument("--out", type=Path, help="write every run's figures as JSON")
    args = ap.parse_args()
    skip = set(args.skip.split(","))
    result = {"load_average_before": os.getloadavg()}
    if "check" not in skip:
        one_check(args.engines)  # warm-up: the numba cache, the file cache
        result["check"] = [one_check(args.engines) for _ in range(args.runs)]
        show("check --engines " + args.engines, result["check"], 5.0)
    if "report" not in skip:
        result["report"] = [one_report(args.models) for _ in range(args.runs)]
        show("report --models " + args.models, result["report"], 6.0)
    if "help" not in skip:
        walls = [timed([str(Path(sys.executable).parent / "bearing-crosscheck"), "--help"])[0] for _ in range(max(3, args.runs))]
        result["help"] = walls
        print(f"bearing-crosscheck --help: best {min(walls):.3f} s (target < 0.5 s; all: {', '.join(f'{w:.3f}' for w in walls)})")
    result["load_average_after"] = os.getloadavg()
    if args.out:
        args.out.write_text(json.dumps(result, indent=1) + "\n")


if __name__ == "__main__":
    main()
