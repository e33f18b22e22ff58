"""Convergence and speed study of the pymunk adapters (results: README.md, section "pymunk").

Paper case, 10 s, each run against the Coulomb reference on the engine's aligned case:

* amplitude error: the largest |(|q2| at a swing end) - the reference's| over the 12 half swings;
* slow q1 error: RMS of q1 - q1_ref, both averaged over 20 ms (the chatter removed);
* chatter: RMS of q1 minus its 20 ms average, and its frequency in the sliding stretches;
* rolling: total time labelled rolling; sticking half swings: those with a rolling
  sample within 5 ms of their swing end;
* depth: |OO'| - (R - r) over the clearance (max and min over the samples), and the
  samples without contact (N = 0).

    /work/venv/bin/python tests/benchmarks/bench_pymunk.py --jobs 2 --out results.json
    /work/venv/bin/python tests/benchmarks/bench_pymunk.py --markdown results.json

The accuracy runs go to `--jobs` processes; the speed runs follow one at a time (best of 3,
wall and CPU time), with the base class's per-sample bookkeeping timed on a null engine.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from analytic.runners import coulomb as coulomb_run  # noqa: E402
from analytic.case import PAPER_SI, Case  # noqa: E402
from engines.base import Capabilities, StepEngine  # noqa: E402
from engines.pymunk_adapter import PymunkRing, PymunkTangent  # noqa: E402
from tests.engines.swing_metrics import (  # noqa: E402
    amplitude_errors, chatter_rms, slow_q1_error, sliding_q1_frequencies, sticking_at_swing_ends,
)

T_END = 10.0
CASE = Case(**PAPER_SI, name="paper")
ENGINES = {"ring": PymunkRing, "tangent": PymunkTangent}
#: Sampling: every step up to the harness's 1e-4 s (swing-end peaks are flat: a sample
#: 2e-4 s off the peak changes |q2| by < 1e-4 deg).
SAMPLE_DT = 1e-4


def _bias(per_step: float, dt: float = 1e-4) -> float:
    """collision_bias removing `per_step` of the overlap per step of `dt`."""
    return math.exp(math.log1p(-per_step) / dt)


def studies() -> list[tuple[str, str, dict]]:
    """(study, engine, overrides) of every accuracy run."""
    c = CASE.clearance
    runs = [("tangent dt", "tangent", {"dt": dt}) for dt in (4e-4, 2e-4, 1e-4, 5e-5, 2.5e-5)]
    runs += [("tangent iterations", "tangent", {"iterations": n}) for n in (3, 10, 30)]
    runs += [("tangent bias", "tangent", {"collision_bias": _bias(b)}) for b in (0.005, 0.02, 0.05)]
    runs += [("tangent slop", "tangent", {"collision_slop": f * c}) for f in (1e-4, 1e-3, 1e-2)]
    runs += [("tangent switch dt", "tangent", {"static_kinetic_switch": True, "dt": dt}) for dt in (2e-4, 1e-4, 5e-5)]
    runs += [("ring segments", "ring", {"segments": n}) for n in (16, 32, 64, 71, 128, 256, 497, 1024)]
    runs += [("ring dt", "ring", {"dt": dt}) for dt in (2e-4, 1e-4, 5e-5)]
    runs += [("ring iterations", "ring", {"iterations": n}) for n in (10, 30)]
    return runs


def accuracy(job: tuple[str, str, dict]) -> dict:
    study, key, overrides = job
    engine = ENGINES[key]()
    sample_dt = max(SAMPLE_DT, overrides.get("dt", SAMPLE_DT))
    ref = coulomb_run.simulate(engine.aligned_case(CASE, **overrides), T_END, sample_dt=sample_dt)
    tr = engine.simulate(CASE, T_END, sample_dt=sample_dt, **overrides)
    err = amplitude_errors(tr, ref)
    contact = tr.meta["contact"]
    freq = sliding_q1_frequencies(tr)
    return {
        "study": study, "engine": engine.name, "overrides": overrides, "settings": tr.meta["settings"],
        "max_amplitude_error_deg": float(np.max(np.abs(err))), "last_amplitude_error_deg": float(err[-1]),
        "half_swings": int(err.size), "sticking_half_swings": int(sticking_at_swing_ends(tr).sum()),
        "slow_q1_error_deg": slow_q1_error(tr, ref),
        "chatter_rms_deg": chatter_rms(tr), "reference_chatter_rms_deg": chatter_rms(ref.resample(tr.t)),
        "rolling_ms": 1e3 * sample_dt * int(np.sum(tr.phase == "rolling")),
        "reference_rolling_ms": sum(1e3 * (b - a) for p, a, b in ref.phase_intervals() if p == "rolling"),
        "max_depth_over_clearance": contact["max_penetration"] / CASE.clearance,
        "min_depth_over_clearance": contact["min_penetration"] / CASE.clearance,
        "samples_without_contact": contact["samples_without_contact"],
        "q1_hz_min": float(freq.min()) if freq.size else math.nan, "q1_hz_max": float(freq.max()) if freq.size else math.nan,
        "wall_s": tr.meta["wall_time"],
    }


class _Null(StepEngine):
    """Does nothing: the cost of the base's bookkeeping (chunks, checks, the trajectory)."""

    name, description = "null", "no engine"
    capabilities = Capabilities(False, False, "rigid")

    def versions(self) -> dict[str, str]:
        return {}

    def default_settings(self, case: Case) -> dict:
        return {"dt": 1e-4}

    def _build(self, case, settings) -> tuple[float, ...]:
        return (0.0,)

    def _advance(self, samples: int, per_sample: int, dt: float, out) -> None:
        for _ in range(samples):
            for _ in range(per_sample):
                pass
            out.append(0.0)

    def _outputs(self, records, t):
        zero = np.zeros(len(t))
        return zero, zero, zero, zero, zero + 1.0, zero, zero.astype(bool)


def _ignore(t: float, t_end: float) -> None:
    pass


def speed() -> list[dict]:
    """Best of 3, one run at a time: the defaults at both samplings (and with a progress callback,
    as the CLI runs them), the ring's cost in N, the switch."""
    runs = [(e, {}, sdt, None) for e in (PymunkTangent(), PymunkRing(), _Null()) for sdt in (1e-4, 1e-3)]
    runs += [(e, {}, 1e-4, _ignore) for e in (PymunkTangent(), PymunkRing())]
    runs += [(PymunkRing(), {"segments": n}, 1e-3, None) for n in (497, 1024)]
    runs.append((PymunkTangent(), {"static_kinetic_switch": True}, 1e-4, None))
    out = []
    for engine, overrides, sample_dt, progress in runs:
        best_wall = best_cpu = math.inf
        for _ in range(3):
            w0, c0 = time.perf_counter(), time.process_time()
            engine.simulate(CASE, T_END, sample_dt=sample_dt, progress=progress, **overrides)
            best_wall = min(best_wall, time.perf_counter() - w0)
            best_cpu = min(best_cpu, time.process_time() - c0)
        out.append({"engine": engine.name, "overrides": overrides, "sample_dt": sample_dt, "progress": progress is not None,
                    "wall_s": best_wall, "cpu_s": best_cpu})
        print(json.dumps(out[-1]), flush=True)
    return out


def _fmt(v, spec: str) -> str:
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec)


def _label(overrides: dict, settings: dict) -> str:
    """Overrides as text; collision_bias as the fraction it removes per step, slop in clearances."""
    parts = []
    for k, v in overrides.items():
        if k == "collision_bias":
            parts.append(f"bias {1 - v ** settings['dt']:.3g}/step")
        elif k == "collision_slop":
            parts.append(f"slop {v / CASE.clearance:g} clearance")
        else:
            parts.append(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}")
    return ", ".join(parts) or "defaults"


def markdown(results: dict) -> str:
    """The README tables of a results file."""
    lines = []
    head = ("| study | overrides | amplitude error (deg) | slow q1 error (deg) | chatter rms (deg) | q1 chatter (Hz) "
            "| rolling (ms) | sticking half swings | max / min depth (clearances) | samples without contact |")
    lines += [head, "|" + "---|" * (head.count("|") - 1)]
    for r in results.get("accuracy", []):
        ov = _label(r["overrides"], r["settings"])
        lines.append(
            f"| {r['study']} | {ov} | {r['max_amplitude_error_deg']:.4f} | {r['slow_q1_error_deg']:.2f} "
            f"| {r['chatter_rms_deg']:.2f} (ref {r['reference_chatter_rms_deg']:.2f}) "
            f"| {_fmt(r['q1_hz_min'], '.0f')}-{_fmt(r['q1_hz_max'], '.0f')} "
            f"| {r['rolling_ms']:.0f} (ref {r['reference_rolling_ms']:.0f}) | {r['sticking_half_swings']}/{r['half_swings']} "
            f"| {r['max_depth_over_clearance']:.4f} / {r['min_depth_over_clearance']:.1e} | {r['samples_without_contact']} |"
        )
    if results.get("speed"):
        lines += ["", "| engine | overrides | sample_dt (s) | progress callback | wall (s) | CPU (s) |", "|---|---|---|---|---|---|"]
        for r in results["speed"]:
            ov = ", ".join(f"{k}={v}" for k, v in r["overrides"].items()) or "defaults"
            lines.append(f"| {r['engine']} | {ov} | {r['sample_dt']:g} | {'yes' if r.get('progress') else 'no'} "
                         f"| {r['wall_s']:.2f} | {r['cpu_s']:.2f} |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--only", choices=("accuracy", "speed"))
    ap.add_argument("--out", type=Path, help="write the results as JSON")
    ap.add_argument("--markdown", type=Path, metavar="RESULTS", help="print the README tables of a results file and stop")
    args = ap.parse_args()
    if args.markdown:
        print(markdown(json.loads(args.markdown.read_text())))
        return
    results: dict = {"versions": PymunkTangent().versions(), "t_end": T_END}
    if args.only != "speed":
        with ProcessPoolExecutor(args.jobs) as pool:
            results["accuracy"] = []
            for row in pool.map(accuracy, studies()):
                results["accuracy"].append(row)
                print(json.dumps({k: v for k, v in row.items() if k != "settings"}), flush=True)
    if args.only != "accuracy":
        results["speed"] = speed()
    if args.out:
        args.out.write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
