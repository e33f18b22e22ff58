"""Convergence and speed study of the Exudyn adapters (results: README.md, section "Exudyn").

Paper case, 10 s, against the Coulomb reference on each engine's aligned case (the same
sampling).  Per run: the largest |swing-end amplitude of q2 - the reference's| over the half
swings, the smallest normal force, the largest contact depth (N_max / k over the clearance),
the q1 frequency while sliding against the reference's, the largest distance between the
end of sticking (last rolling sample within 20 ms of a swing end) and the reference's, the
half swings that stick at their end (and the farthest rolling sample from a swing end), the
Exudyn steps beyond t_end / dt (steps Exudyn shortened where Newton failed) and the wall time.
Then the stiction switch against the bristle check (start and end of sticking at each swing
end) and the speed of the defaults (best of 3, wall and CPU).

    /work/venv/bin/python tests/benchmarks/bench_exudyn.py [--jobs 2] [--only speed] [--out results.json]

The studies run in `--jobs` processes, the speed runs afterwards one at a time; the tables
for README.md are printed at the end.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from analytic.runners import coulomb as coulomb_run  # noqa: E402
from analytic.case import PAPER_SI, Case  # noqa: E402
from engines.exudyn_adapter import ExudynHollowSphere, ExudynStiction  # noqa: E402
from tests.engines.swing_metrics import amplitude_errors, sliding_q1_frequencies, sticking_at_swing_ends, swing_ends  # noqa: E402
from tests.engines.test_exudyn import stick_bounds  # noqa: E402

T_END = 10.0
CASE = Case(**PAPER_SI, name="paper")
ENGINES = {"exudyn": ExudynHollowSphere, "exudyn-stiction": ExudynStiction}
STICK_WINDOW = 0.02  # s: a rolling sample this close to a swing end counts as sticking there


def studies() -> list[tuple[str, str, dict]]:
    """(study, engine, overrides) of every accuracy run."""
    def critical(k: float) -> float:
        return 2.0 * math.sqrt(k * CASE.mass)

    k0 = ExudynHollowSphere().default_settings(CASE)["contact_stiffness"]  # 100 m g / (R - r)
    runs = [(f"{name} dt", name, {"dt": dt}) for name in ENGINES for dt in (4e-4, 2e-4, 1e-4, 5e-5, 2.5e-5)]
    runs += [("exudyn stiffness", "exudyn", {"contact_stiffness": f * k0, "contact_damping": critical(f * k0)}) for f in (0.3, 3.0, 10.0)]
    runs += [("exudyn damping", "exudyn", {"contact_damping": z * critical(k0)}) for z in (0.1, 0.5)]
    runs += [("exudyn friction zone", "exudyn", {"friction_zone": f * CASE.eps_roll}) for f in (0.3, 3.0)]
    runs += [("exudyn spectral radius", "exudyn", {"spectral_radius": rho}) for rho in (0.6, 1.0)]
    runs += [("exudyn-stiction bristle", "exudyn-stiction", {"friction_model": "bristle"})]
    return runs


def accuracy(job: tuple[str, str, dict]) -> dict:
    study, key, overrides = job
    engine = ENGINES[key]()
    sample_dt = max(1e-4, overrides.get("dt", 1e-4))
    ref = coulomb_run.simulate(engine.aligned_case(CASE), T_END, sample_dt=sample_dt)
    tr = engine.simulate(CASE, T_END, sample_dt=sample_dt, **overrides)
    err = amplitude_errors(tr, ref)
    t_ends = swing_ends(tr)[0]
    rolling = tr.t[tr.phase == "rolling"]
    nearest = [float(np.min(np.abs(rolling - te))) if rolling.size else math.inf for te in t_ends]
    freq, ref_freq = sliding_q1_frequencies(tr), sliding_q1_frequencies(ref)
    bounds, ref_bounds = stick_bounds(tr, STICK_WINDOW), stick_bounds(ref, STICK_WINDOW)
    n = min(len(bounds), len(ref_bounds))
    p = tr.meta["aligned_parameters"]
    return {
        "study": study, "engine": engine.name, "overrides": overrides, "settings": tr.meta["settings"],
        "max_amplitude_error_deg": float(np.max(np.abs(err))), "last_amplitude_error_deg": float(err[-1]),
        "half_swings": int(err.size), "sticking_half_swings": int(sticking_at_swing_ends(tr).sum()),
        "farthest_stick_from_swing_end_ms": 1e3 * max(nearest),
        "max_depth_over_clearance": float(tr.normal_force.max() / p["contactStiffness"] / CASE.clearance),
        "min_normal_force": float(tr.normal_force.min()),
        "q1_hz": [float(freq.min()), float(freq.max())], "ref_q1_hz": [float(ref_freq.min()), float(ref_freq.max())],
        "q1_vs_reference_pct": float(100 * max(abs(freq.min() / ref_freq.min() - 1), abs(freq.max() / ref_freq.max() - 1))),
        "stick_end_vs_reference_ms": float(1e3 * np.max(np.abs(bounds[:n, 1] - ref_bounds[:n, 1]))),
        "exudyn_steps": tr.meta["exudyn_steps"], "nominal_steps": int(round(T_END / tr.meta["settings"]["dt"])),
        "wall_s": tr.meta["wall_time"], "sticks": bounds.tolist(),
    }


def compare_sticks(a: list, b: list) -> dict:
    """Largest differences (ms) of the first and the last rolling sample at the swing ends both have."""
    n = min(len(a), len(b))
    d = 1e3 * np.abs(np.array(a[:n]) - np.array(b[:n]))
    return {"swing_ends": n, "max_start_ms": float(np.max(d[:, 0])), "max_end_ms": float(np.max(d[:, 1]))}


def _ignore(t: float, t_end: float) -> None:
    pass


def speed() -> list[dict]:
    """Best of `repeat`, one run at a time; with a progress callback too, as the CLI runs them."""
    out = []
    runs = [(ExudynHollowSphere(), {}, 3, None), (ExudynHollowSphere(), {}, 3, _ignore),
            (ExudynStiction(), {}, 3, None), (ExudynStiction(), {}, 3, _ignore),
            (ExudynStiction(), {"friction_model": "bristle"}, 1, None)]
    for engine, overrides, repeat, progress in runs:
        best_wall = best_cpu = math.inf
        for _ in range(repeat):
            w0, c0 = time.perf_counter(), time.process_time()
            engine.simulate(CASE, T_END, progress=progress, **overrides)
            best_wall = min(best_wall, time.perf_counter() - w0)
            best_cpu = min(best_cpu, time.process_time() - c0)
        out.append({"engine": engine.name, "overrides": overrides, "progress": progress is not None, "wall_s": best_wall,
                    "cpu_s": best_cpu, "load_avg_1min": os.getloadavg()[0]})
        print(json.dumps(out[-1]), flush=True)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--only", choices=("accuracy", "speed"))
    ap.add_argument("--out", type=Path, help="write the results as JSON")
    args = ap.parse_args()
    results: dict = {"versions": ExudynHollowSphere().versions(), "t_end": T_END, "cpus": os.cpu_count()}
    if args.only != "speed":
        with ProcessPoolExecutor(args.jobs) as pool:
            results["accuracy"] = []
            for row in pool.map(accuracy, studies()):
                results["accuracy"].append(row)
                print(json.dumps({k: v for k, v in row.items() if k not in ("settings", "sticks")}), flush=True)
        rows = {(r["engine"], json.dumps(r["overrides"])): r for r in results["accuracy"]}
        switch, bristle = rows[("exudyn-stiction", json.dumps({"dt": 1e-4}))], rows[("exudyn-stiction", json.dumps({"friction_model": "bristle"}))]
        results["switch_vs_bristle"] = compare_sticks(switch["sticks"], bristle["sticks"])
        print(json.dumps(results["switch_vs_bristle"]), flush=True)
    if args.only != "accuracy":
        results["speed"] = speed()
    if args.out:
        args.out.write_text(json.dumps(results, indent=1))
    print(markdown(results))


def markdown(results: dict) -> str:
    """The tables of README.md."""
    lines = []
    if "accuracy" in results:
        lines += ["| engine | setting | max amplitude error (deg) | min N (N) | max depth / clearance | q1 vs ref (%) "
                  "| stick end vs ref (ms) | half swings sticking | extra steps | wall (s), 2 jobs at once |", "|" + "---|" * 10]
        for r in results["accuracy"]:
            setting = ", ".join(f"{k} = {v:.3g}" if isinstance(v, float) else f"{k} = {v}" for k, v in r["overrides"].items())
            lines.append(f"| {r['engine']} | {setting} | {r['max_amplitude_error_deg']:.5f} | {r['min_normal_force']:.2f} "
                         f"| {r['max_depth_over_clearance']:.4f} | {r['q1_vs_reference_pct']:.2f} | {r['stick_end_vs_reference_ms']:.2f} "
                         f"| {r['sticking_half_swings']}/{r['half_swings']} | {r['exudyn_steps'] - r['nominal_steps']} | {r['wall_s']:.1f} |")
        sb = results["switch_vs_bristle"]
        lines += ["", f"switch vs bristle, {sb['swing_ends']} swing ends: stick start {sb['max_start_ms']:.1f} ms, stick end {sb['max_end_ms']:.1f} ms apart at most"]
    if "speed" in results:
        lines += ["", "| engine | setting | progress callback | wall (s) | CPU (s) | load (1 min) |", "|---|---|---|---|---|---|"]
        for r in results["speed"]:
            lines.append(f"| {r['engine']} | {r['overrides'] or 'defaults'} | {'yes' if r.get('progress') else 'no'} | {r['wall_s']:.2f} "
                         f"| {r['cpu_s']:.2f} | {r['load_avg_1min']:.1f} |")
    return "\n".join(lines)


if __name__ == "__main__":
    main()
