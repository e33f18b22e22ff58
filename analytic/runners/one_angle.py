"""The runner of the one-angle models (Eqs. 11-17, `analytic.equations.pendulum`): Dahl, the
friction circle, linear and power-law viscous friction.

State ``y = [q, q', *internal, W]``: the friction work W (W' = -tau_f q') is integrated
with the motion so that the energy balance closes to integration accuracy.  Every
model stops a segment where q' changes sign (``rate_zero``), because its friction
law switches there (sign of q'); it then either continues in the other direction or,
if the model says so (``stays_stuck``), stays stuck for the rest of the run.
"""

from __future__ import annotations

import time
from typing import Callable

import numpy as np

from ..case import Case
from ..equations import dahl, friction_circle, viscous
from ..equations.pendulum import EVENT_DIRECTIONS
from ..errors import SimulationError
from ..solver import dispatch, dop853
from ..trajectory import Trajectory
from .bookkeeping import SampleRows, model_meta, sampling_grid, solver_tolerances


_PHASE_LABELS = np.array(["sliding", "rolling"], dtype="<U10")  # stuck: rolling; the dtype `Trajectory` keeps

#: A guard against Zeno-like chattering: the paper's 15 s runs have 19 reversals, a 60 s run 80.
MAX_REVERSALS = 10_000


def run(
    model: str,
    case: Case,
    kind: int,
    p: np.ndarray,
    internal0: list[float],
    outputs: Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]],
    stays_stuck: Callable[[np.ndarray], bool],
    *,
    t_end: float,
    sample_dt: float | None,
    rtol: float,
    atol: float | None,
    solver_name: str = "DOP853 (numba)",
    options: dict | None = None,
    event_resolution: float = 1e-4,
    progress: Callable[[float, float], None] | None = None,
) -> Trajectory:
    """Integrate one model; `outputs(y, p) -> (normal_force, friction_torque)` per sample,
    the torque being that of friction on the pendulum (opposing q').

    ``p[-1]`` is reserved for the sign of q' in the current segment; ``progress(t, t_end)`` is
    called at the end of every segment (a reversal of q').
    """
    wall0 = time.perf_counter()
    grid = sampling_grid(t_end, sample_dt)
    atol = solver_tolerances(rtol, atol, event_resolution)
    seg = _Segments(model, kind, p, np.array([case.q2_initial, case.q2dot_initial, *internal0, 0.0]), grid)
    status, message = seg.integrate(t_end, rtol, atol, event_resolution, stays_stuck, progress)
    t_s, y_s, st = seg.samples()
    normal, torque = outputs(y_s, p)
    nan = np.full(t_s.size, np.nan)
    phase = _PHASE_LABELS.take(st)
    meta = model_meta(
        model, case, wall0,
        solver={"method": solver_name, "rtol": rtol, "atol": atol, "n_steps": seg.n_steps, "n_rhs": seg.n_rhs},
        options={"t_end": t_end, "sample_dt": sample_dt, **(options or {})},
        events=seg.log, status=status, message=message, extra={"n_samples": int(t_s.size)},
    )
    return Trajectory(t_s, nan, y_s[:, 0], nan, y_s[:, 1], normal, case.journal_radius * y_s[:, 1], phase, meta,
                      friction_torque=torque, friction_work=y_s[:, -1], contact_fraction=np.ones(t_s.size))


class _Segments:
    """One run's state: a segment per direction of q', the samples (on the grid, with the state at every
    reversal; or the solver's points) and the event log."""

    def __init__(self, model: str, kind: int, p: np.ndarray, y0: np.ndarray, grid: np.ndarray | None):
        self.model, self.kind, self.p, self.y, self.grid = model, kind, p, y0, grid
        n = y0.size
        self.rows = SampleRows(grid, n, {"stuck": bool}) if grid is not None else None
        self.gi = 0
        self.sol_t = np.empty(20_000 if grid is None else 0)  # the solver's points, kept without a grid
        self.sol_y = np.empty((self.sol_t.size, n))
        self.si = 0
        self.sol_stuck: list[tuple[int, int]] = []
        self.log: list[dict] = []
        self.n_steps = self.n_rhs = 0
        g0 = np.empty(EVENT_DIRECTIONS.size)
        dispatch.events(kind, 0.0, y0, p, g0)
        if g0[1] <= 0:
            raise SimulationError(f"{model}: no bearing load at the initial state (N = {g0[1]:.4g} N); the journal is not in contact")

    def integrate(self, t_end: float, rtol: float, atol: float, event_resolution: float, stays_stuck,
                  progress: Callable[[float, float], None] | None) -> tuple[int, str]:
        """Segment after segment until t_end, a stuck rest or contact loss: (status, message)."""
        kind, p, y, rows = self.kind, self.p, self.y, self.rows
        grid, no_rows = (self.grid if rows is not None else np.empty(0)), np.empty((0, y.size))
        t, gi, h = 0.0, self.gi, 0.0
        sign = np.sign(y[1]) if y[1] != 0 else 0.0
        while True:
            if sign == 0.0:  # at rest: moves the way the model's acceleration points, or stays
                sign = 0.0 if stays_stuck(y, p) else _start_direction(kind, y, p)
                if sign == 0.0:
                    self._stay(t, y, t_end)
                    return 0, "reached t_end"
            p[-1] = sign
            if rows is None:
                if self.si == self.sol_t.size:
                    self.sol_t, self.sol_y = np.concatenate([self.sol_t, self.sol_t]), np.concatenate([self.sol_y, self.sol_y])
                self.sol_t[self.si], self.sol_y[self.si] = t, y
                self.si += 1
            g0 = gi
            code, t, y_new, which, gi, self.si, h, ns, nr = dop853.integrate(
                kind, EVENT_DIRECTIONS, t, y, t_end, p, rtol, atol, h, grid, gi,
                no_rows if rows is None else rows.out, self.sol_t, self.sol_y, self.si, 10_000_000, event_resolution)
            self.gi = gi
            if rows is not None:
                rows.segment(g0, gi)
            y = y_new.copy()
            self.n_steps += ns
            self.n_rhs += nr
            if progress is not None:
                progress(t, t_end)
            if code == dop853.BUFFER_FULL:  # the step was accepted but not stored: it is the restart point
                self.sol_t, self.sol_y = np.concatenate([self.sol_t, self.sol_t]), np.concatenate([self.sol_y, self.sol_y])
                continue
            if code == dop853.REACHED_END:
                return 0, "reached t_end"
            if code != dop853.EVENT:
                raise SimulationError(f"{self.model}: integration failed at t = {t:.9g} s: {dop853.failure_text(code)}")
            if which == 1:
                self.log.append({"t": t, "kind": "contact_lost"})
                return 1, f"bearing load reached zero at t = {t:.9g} s"
            self.log.append({"t": t, "kind": "rate_zero"})
            if len(self.log) > MAX_REVERSALS:
                raise SimulationError(
                    f"{self.model}: more than {MAX_REVERSALS} reversals of q' by t = {t:.6g} s (Zeno-like: the swing dies "
                    "out through ever faster reversals, as sub-linear damping does near rest)")
            if rows is not None:
                rows.add(gi, t, y)
            y[1] = 0.0
            sign = 0.0
            h = 0.0

    def _stay(self, t: float, y: np.ndarray, t_end: float) -> None:
        """The pendulum stays at rest from `t` on: held there in every output."""
        self.log.append({"t": t, "kind": "stuck"})
        if self.si < self.sol_t.size:
            self.sol_t[self.si], self.sol_y[self.si] = t, y
            self.si += 1
        self.sol_stuck.append((self.si - 1, self.si))
        if self.rows is not None:  # the grid's samples from t on (all those not yet written)
            self.rows.out[self.gi:self.grid.size] = y
            self.rows.segment(self.gi, self.grid.size, stuck=True)
            self.gi = self.grid.size
        if self.si < self.sol_t.size and t < t_end:
            self.sol_t[self.si], self.sol_y[self.si] = t_end, y
            self.si += 1
            self.sol_stuck[-1] = (self.sol_stuck[-1][0], self.si)

    def samples(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(t, y, stuck) of every sample: the grid's (or the solver's points) and the reversals."""
        if self.rows is None:
            si = self.si
            t_s, y_s = self.sol_t[:si].copy(), self.sol_y[:si].copy()
            st = np.zeros(si, dtype=bool)
            for a, b in self.sol_stuck:
                st[a:b] = True
            return t_s, y_s, st
        return self.rows.rows(self.gi)


def _start_direction(kind: int, y: np.ndarray, p: np.ndarray) -> float:
    """Direction of motion from rest: the sign of q'' with friction resisting it, or 0 at an
    equilibrium (q'' = 0 either way), where the pendulum stays for good."""
    dy = np.empty(y.size)
    accel = []
    for trial in (1.0, -1.0):
        p[-1] = trial
        dispatch.rhs(kind, 0.0, y, p, dy)
        if np.sign(dy[1]) == trial:
            return trial
        accel.append(dy[1])
    if accel == [0.0, 0.0]:
        return 0.0
    raise SimulationError(f"one-angle model: no consistent direction of motion from rest at q = {y[0]:.6g} rad")


def simulate_dahl(case: Case, t_end: float = 15.0, sample_dt: float | None = 1e-4, rtol: float = 1e-10,
                  atol: float | None = None, tau_initial: float = 0.0, progress=None) -> Trajectory:
    """Run Eqs. 11-12 from the case's q2 initial state with tau(0) = `tau_initial` (N m)."""
    return run("dahl", case, dispatch.DAHL, dahl.params(case), [tau_initial], dahl.outputs,
               lambda y, p: False, t_end=t_end, sample_dt=sample_dt, rtol=rtol, atol=atol,
               options={"tau_initial": tau_initial}, progress=progress)


def simulate_friction_circle(case: Case, t_end: float = 15.0, sample_dt: float | None = 1e-4, rtol: float = 1e-10,
                             atol: float | None = None, progress=None) -> Trajectory:
    """Run Eq. 14 from the case's q2 initial state."""
    friction_circle.check_case(case)
    return run("friction-circle", case, dispatch.FRICTION_CIRCLE, friction_circle.params(case), [],
               friction_circle.outputs, friction_circle.stays_stuck, t_end=t_end, sample_dt=sample_dt, rtol=rtol,
               atol=atol, progress=progress)


def _never_stuck(y, p) -> bool:
    return False


def simulate_viscous(case: Case, t_end: float = 15.0, sample_dt: float | None = 1e-4, rtol: float = 1e-10,
                     atol: float | None = None, progress=None) -> Trajectory:
    """Run Eq. 17 with c = case.viscous_coefficient."""
    return run("viscous", case, dispatch.VISCOUS_LINEAR, viscous.params(case), [], viscous.outputs_linear, _never_stuck,
               t_end=t_end, sample_dt=sample_dt, rtol=rtol, atol=atol, progress=progress)


def simulate_viscous_power(case: Case, t_end: float = 15.0, sample_dt: float | None = 1e-4, rtol: float = 1e-10,
                           atol: float | None = None, exponent: float | None = None, progress=None) -> Trajectory:
    """Run Eqs. 15-16 with k = `exponent` (default case.viscous_exponent)."""
    p = viscous.params(case, exponent)
    return run("viscous-power", case, dispatch.VISCOUS_POWER, p, [], viscous.outputs_power, _never_stuck,
               t_end=t_end, sample_dt=sample_dt, rtol=rtol, atol=atol, options={"exponent": float(p[6])},
               progress=progress)
