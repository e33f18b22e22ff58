"""Speed of the analytic reference (targets: Coulomb 15 s at rtol 1e-10 <= 0.15 s; one-angle models <= 0.03 s each).

Run:  python tests/benchmarks/bench_analytic.py [--skip-scipy] [--where]

Prints a markdown table for tests/benchmarks/README.md.  Compares the compiled
DOP853 + event location of `analytic.integrator` with a straightforward
`scipy.integrate.solve_ivp` hybrid loop (same compiled right-hand sides, Python
callbacks), and, for Dahl, implicit solvers (the model's stiffness question).
"""

from __future__ import annotations

import argparse
import math
import platform
import time

import numpy as np
from scipy.integrate import solve_ivp

from analytic.equations import coulomb, dahl
from analytic.runners import coulomb as coulomb_run, one_angle
from analytic.case import PAPER_SI, Case
from analytic.runners.bookkeeping import library_versions

CASE = Case(**PAPER_SI, name="paper")
MODELS = [("coulomb", coulomb_run.simulate), ("dahl", one_angle.simulate_dahl),
          ("friction-circle", one_angle.simulate_friction_circle), ("viscous", one_angle.simulate_viscous),
          ("viscous-power", one_angle.simulate_viscous_power)]


def best_of(fn, repeat=3):
    fn()  # warm-up: loads (or compiles) the numba kernels
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def where_the_time_goes(repeat: int = 9) -> None:
    """CPU time (ms) of one 15 s run per model, split into the compiled integration (`dop853.integrate`),
    the per-sample outputs, `Trajectory` and the rest (Python per segment, grid, samples, labels)."""
    from analytic.equations import friction_circle, viscous
    from analytic.solver import dop853

    spent: dict[str, float] = {}

    def timed(owner, name, part):
        fn = getattr(owner, name)

        def wrapper(*args, **kwargs):
            t0 = time.process_time()
            try:
                return fn(*args, **kwargs)
            finally:
                spent[part] = spent.get(part, 0.0) + time.process_time() - t0
        setattr(owner, name, wrapper)

    timed(dop853, "integrate", "integrate")
    for owner, name in [(coulomb_run, "outputs"), (dahl, "outputs"), (friction_circle, "outputs"),
                        (viscous, "outputs_linear"), (viscous, "outputs_power")]:
        timed(owner, name, "outputs")
    timed(coulomb_run, "Trajectory", "Trajectory")
    timed(one_angle, "Trajectory", "Trajectory")
    print("| model | integrate | outputs | Trajectory | rest | total |\n|---|---|---|---|---|---|")
    for name, fn in MODELS:
        fn(CASE, t_end=15.0)
        best = None
        for _ in range(repeat):
            spent.clear()
            t0 = time.process_time()
            fn(CASE, t_end=15.0)
            parts = {**spent, "total": time.process_time() - t0}
            best = parts if best is None or parts["total"] < best["total"] else best
        best["rest"] = best["total"] - sum(v for k, v in best.items() if k != "total")
        print(f"| {name} | " + " | ".join(f"{best[k] * 1e3:.1f}" for k in ("integrate", "outputs", "Trajectory", "rest", "total")) + " |")


def scipy_coulomb(case: Case, t_end: float, rtol: float):
    """The hybrid loop with solve_ivp(DOP853) and Python event callbacks (a baseline)."""
    p = np.concatenate([coulomb.params(case), [case.eps_roll, case.eps_slip, 0.0, 0.0]])
    y = np.array([case.q1_initial, case.q2_initial, case.q1dot_initial, case.q2dot_initial, 0.0])
    _, _, F = coulomb.rolling_accel(y[0], y[1], y[3], p)
    mode, fdir = coulomb.TRANSITION, math.copysign(1.0, F)
    t, n_events, n_rhs = 0.0, 0, 0
    g = np.empty(4)
    while t < t_end:
        p[10], p[11] = mode, fdir
        dy = np.empty(5)

        def f(t_, y_):
            coulomb.rhs(t_, y_, p, dy)
            return dy.copy()

        def make(i, direction):
            def ev(t_, y_):
                coulomb.events(t_, y_, p, g)
                return g[i]
            ev.terminal, ev.direction = True, direction
            return ev

        dirs = coulomb.EVENT_DIRECTIONS[mode]
        sol = solve_ivp(f, (t, t_end), y, method="DOP853", rtol=rtol, atol=rtol * 1e-2,
                        events=[make(i, d) for i, d in enumerate(dirs)])
        n_rhs += sol.nfev
        if sol.status != 1:
            break
        which = next(i for i, te in enumerate(sol.t_events) if te.size)
        t, y = sol.t_events[which][0], sol.y_events[which][0].copy()
        n_events += 1
        if mode == coulomb.SLIDING or (mode == coulomb.TRANSITION and which == 2):
            coulomb.project_to_rolling(case, y)
            _, N, F = coulomb.rolling_accel(y[0], y[1], y[3], p)
            mode, fdir = (coulomb.ROLLING, 0.0) if abs(F) <= case.mu_static * N else (coulomb.TRANSITION, math.copysign(1.0, F))
        elif mode == coulomb.ROLLING:
            _, _, F = coulomb.rolling_accel(y[0], y[1], y[3], p)
            mode, fdir = coulomb.TRANSITION, math.copysign(1.0, F)
        else:
            mode = coulomb.SLIDING
    return sol.y[:, -1], n_events, n_rhs


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--skip-scipy", action="store_true")
    ap.add_argument("--where", action="store_true", help="only where the time goes, per model (CPU time)")
    args = ap.parse_args()
    if args.where:
        where_the_time_goes()
        return
    v = library_versions("numpy", "scipy", "numba")
    print(f"Machine: {platform.processor() or platform.machine()}, Python {v['python']}, numpy {v['numpy']}, "
          f"scipy {v['scipy']}, numba {v['numba']}\n")
    print("| model | simulated | settings | wall time (best of 3) | target | steps | rhs calls | events |")
    print("|---|---|---|---|---|---|---|---|")
    wall, tr = best_of(lambda: coulomb_run.simulate(CASE, t_end=15.0, rtol=1e-10))
    s = tr.meta["solver"]
    print(f"| coulomb | 15 s | rtol 1e-10, 0.1 ms sampling | {wall:.3f} s | <= 0.15 s | {s['n_steps']} | {s['n_rhs']} | {len(tr.meta['events'])} |")
    for name, fn in MODELS[1:]:
        wall, tr = best_of(lambda: fn(CASE, t_end=15.0, rtol=1e-10))
        s = tr.meta["solver"]
        print(f"| {name} | 15 s | rtol 1e-10, 0.1 ms sampling | {wall:.3f} s | <= 0.03 s | {s['n_steps']} | {s['n_rhs']} | {len(tr.meta['events'])} |")
    if not args.skip_scipy:
        t0 = time.perf_counter()
        y_end, n_ev, n_rhs = scipy_coulomb(CASE, 15.0, 1e-10)
        wall = time.perf_counter() - t0
        ref = coulomb_run.simulate(CASE, t_end=15.0, rtol=1e-10, sample_dt=None)
        print(f"| coulomb via solve_ivp(DOP853) + Python events | 15 s | rtol 1e-10 | {wall:.1f} s | (baseline) | - | {n_rhs} | {n_ev} |")
        print(f"\nFinal q2 of the two Coulomb implementations differ by {abs(y_end[1] - ref.q2[-1]):.2e} rad.")
    print("\nDahl (Eq. 12) stiffness check: right-hand-side calls for 15 s at rtol 1e-10, scipy solvers (Python callbacks):")
    p = dahl.params(CASE)
    for method in ("DOP853", "Radau", "BDF", "LSODA"):
        calls = [0]

        def f(t, y):
            calls[0] += 1
            p[7] = 1.0 if y[1] >= 0 else -1.0
            qdd, taud = dahl.rhs_values(y[0], y[1], y[2], p)
            return [y[1], qdd, taud]

        t0 = time.perf_counter()
        sol = solve_ivp(f, (0, 15.0), [CASE.q2_initial, 0.0, 0.0], method=method, rtol=1e-10, atol=1e-12)
        print(f"- {method}: {calls[0]} calls, {sol.t.size} steps, {time.perf_counter() - t0:.2f} s, final q {sol.y[0, -1]:.8f} rad")
    tr = one_angle.simulate_dahl(CASE, t_end=15.0, rtol=1e-10, sample_dt=None)
    print(f"- ours (DOP853 compiled, segments at q' = 0): {tr.meta['solver']['n_rhs']} calls, final q {tr.q2[-1]:.8f} rad")


if __name__ == "__main__":
    main()
