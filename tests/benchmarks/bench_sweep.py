"""Sweep scaling: speed-up from 1 to 2 local workers, and the Dask executor's per-task overhead.

Run:  python tests/benchmarks/bench_sweep.py
"""

from __future__ import annotations

import tempfile
import time

from comparisons import sweeps


def timed(tasks, executor_kind, workers):
    ex, close = sweeps.make_executor(executor_kind, workers=workers)
    try:
        with tempfile.TemporaryDirectory() as out:
            t0 = time.perf_counter()
            sweeps.run_sweep(tasks, out, executor=ex, progress=False, workers=workers)
            return time.perf_counter() - t0
    finally:
        close()


def main() -> None:
    radii = ["1.002 in", "1.005 in", "1.01 in", "1.02 in", "1.05 in", "1.1 in", "1.15 in", "1.2 in"]
    tasks = sweeps.design(["coulomb"], {"bearing_radius": radii}, t_end=15.0)
    t1 = timed(tasks, "local", 1)
    t2 = timed(tasks, "local", 2)
    print(f"8 Coulomb runs of 15 s: 1 worker {t1:.1f} s, 2 workers {t2:.1f} s, speed-up {t1 / t2:.2f}x")
    tiny = sweeps.design(["viscous"], {"q2_initial": [f"{a} deg" for a in range(1, 41)]}, t_end=0.01)
    tl = timed(tiny, "local", 2)
    td = timed(tiny, "dask", 2)
    print(f"40 tiny tasks (0.01 s viscous): local {tl:.2f} s ({1e3 * tl / 40:.0f} ms/task), "
          f"dask LocalCluster {td:.2f} s ({1e3 * td / 40:.0f} ms/task, cluster start included)")


if __name__ == "__main__":
    main()
