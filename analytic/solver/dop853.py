"""A compiled DOP853 integrator with dense output and exact event location.

The Coulomb reference switches mode hundreds of times in 15 s while its contact
angle oscillates at a few hundred Hz, so a Python-callback `solve_ivp` spends tens
of seconds in interpreter overhead.  This module runs Dormand-Prince 8(5,3)
(the method of `scipy.integrate.DOP853`, with scipy's own coefficient tables and
the same error estimate and step-size control) inside numba, together with:

* its 7th-order dense output, used to fill a uniform sampling grid and to locate
  events;
* event location by bracketing a sign change over an accepted step and solving
  ``g(u(t)) = 0`` on the dense output with Brent's method to the round-off limit
  of t, so a mode switch is found where it happens, not at the end of a step.

Models are selected by an integer ``kind`` (`analytic.solver.dispatch`), whose jitted
``rhs(kind, t, y, p, dy)`` writes ``dy`` and ``events(kind, t, y, p, g)`` writes one value
per event into ``g``.  (Passing the functions themselves would defeat numba's on-disk
cache, whose index keys a function argument by its address: every process would
recompile.)  An event fires
when ``g[i]`` crosses zero in the direction ``direction[i]`` (+1 rising, -1
falling, 0 either); a start exactly on ``g = 0`` does not fire.  Every event is
terminal: the caller decides what happens next (a new mode, a stop).
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
from numba import njit

from . import dispatch


def _coefficient_tables():
    """scipy's DOP853 coefficient module (``scipy/integrate/_ivp/dop853_coefficients.py``, which imports
    only numpy), loaded from its file: the usual import runs ``scipy.integrate``'s ``__init__`` first, about
    0.6 s of imports (solve_ivp, quadrature, BVP, scipy.special, scipy.linalg) the reference never uses."""
    scipy = importlib.util.find_spec("scipy")  # finds the package without importing it
    path = Path(scipy.submodule_search_locations[0], "integrate", "_ivp", "dop853_coefficients.py") if scipy else None
    if path is None or not path.is_file():
        from scipy.integrate._ivp import dop853_coefficients

        return dop853_coefficients
    spec = importlib.util.spec_from_file_location("analytic.solver._dop853_coefficients", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


_dop = _coefficient_tables()

N_STAGES = _dop.N_STAGES
A = np.ascontiguousarray(_dop.A, dtype=np.float64)
B = np.ascontiguousarray(_dop.B, dtype=np.float64)
C = np.ascontiguousarray(_dop.C, dtype=np.float64)
E3 = np.ascontiguousarray(_dop.E3, dtype=np.float64)
E5 = np.ascontiguousarray(_dop.E5, dtype=np.float64)
D = np.ascontiguousarray(_dop.D, dtype=np.float64)
N_EXT = _dop.N_STAGES_EXTENDED
POWER = _dop.INTERPOLATOR_POWER

# Status codes of `integrate`.
REACHED_END = 0
EVENT = 1
BUFFER_FULL = 2
STEP_TOO_SMALL = -1
NON_FINITE = -2
TOO_MANY_STEPS = -3
_FAILURES = {STEP_TOO_SMALL: "step size fell below round-off", NON_FINITE: "non-finite state",
             TOO_MANY_STEPS: "step limit reached"}


def failure_text(code: int) -> str:
    """Why `integrate` stopped with the (negative) status `code`, in words."""
    return _FAILURES.get(code, f"status {code}")

SAFETY, MIN_FACTOR, MAX_FACTOR, ERR_EXP = 0.9, 0.2, 10.0, -1.0 / 8.0

#: The integrator's own vectors have this many components (the state padded with zeros, which stay zero):
#: the sums over the stages then run on five named accumulators that the compiler keeps in (SIMD)
#: registers.  Each component's sum keeps its order of terms, so the results are those of a
#: component-by-component loop, bit for bit.
WIDTH = 5
B2 = np.ascontiguousarray(B.reshape(1, -1))
E5_2 = np.ascontiguousarray(E5.reshape(1, -1))
E3_2 = np.ascontiguousarray(E3.reshape(1, -1))


def _nonzero_columns(coef):
    """Per row of `coef`, its columns with a nonzero coefficient, in order (padded), and their number."""
    cols = np.zeros(coef.shape, dtype=np.intp)
    count = np.zeros(coef.shape[0], dtype=np.intp)
    for r in range(coef.shape[0]):
        nz = np.flatnonzero(coef[r] != 0.0)
        cols[r, :nz.size] = nz
        count[r] = nz.size
    return cols, count


# A term 0 * K[k, j] leaves a sum that starts from +0.0 unchanged while K[k, j] is finite, so the sums
# skip the tableau's zeros.  (An attempt whose K[1..4], the stages without weight in B, holds a
# non-finite value is rejected as one with a non-finite y_new, which the full sum would have given.)
A_COLS, A_COUNT = _nonzero_columns(A)
B_COLS, B_COUNT = _nonzero_columns(B2)
E5_COLS, E5_COUNT = _nonzero_columns(E5_2)
E3_COLS, E3_COUNT = _nonzero_columns(E3_2)
D_COLS, D_COUNT = _nonzero_columns(D)
#: The stages whose value enters no weighted sum of the step (B's zeros), so no sum shows a non-finite one.
UNWEIGHTED = np.flatnonzero(B == 0.0)


@njit(cache=True, inline="always")
def _sum(coef, cols, count, row, K):
    """(sum over the nonzero coef[row, k] of coef[row, k] K[k, j], j = 0..4), each from 0.0 in the
    order of k."""
    a0 = a1 = a2 = a3 = a4 = 0.0
    for q in range(count[row]):
        k = cols[row, q]
        c = coef[row, k]
        a0 += c * K[k, 0]
        a1 += c * K[k, 1]
        a2 += c * K[k, 2]
        a3 += c * K[k, 3]
        a4 += c * K[k, 4]
    return a0, a1, a2, a3, a4


@njit(cache=True, inline="always")
def _stage(kind, t, y, h, p, K, s, ytmp):
    """Stage s of the tableau: K[s] = f(t + c_s h, y + h sum_k a_sk K[k])."""
    a0, a1, a2, a3, a4 = _sum(A, A_COLS, A_COUNT, s, K)
    ytmp[0] = y[0] + h * a0
    ytmp[1] = y[1] + h * a1
    ytmp[2] = y[2] + h * a2
    ytmp[3] = y[3] + h * a3
    ytmp[4] = y[4] + h * a4
    dispatch.rhs(kind, t + C[s] * h, ytmp, p, K[s])


@njit(cache=True, inline="always")
def _rk_step(kind, t, y, h, p, K, ytmp, y_new, g_new):
    """One DOP853 step from K[0] = f(t, y): fills K[1..12] and y_new (K[12] = f(t+h, y_new)) and
    g_new (the event functions at y_new); returns `dispatch.rhs_events`' values at y_new."""
    for s in range(1, N_STAGES):
        _stage(kind, t, y, h, p, K, s, ytmp)
    a0, a1, a2, a3, a4 = _sum(B2, B_COLS, B_COUNT, 0, K)
    y_new[0] = y[0] + h * a0
    y_new[1] = y[1] + h * a1
    y_new[2] = y[2] + h * a2
    y_new[3] = y[3] + h * a3
    y_new[4] = y[4] + h * a4
    return dispatch.rhs_events(kind, t + h, y_new, p, K[N_STAGES], g_new)


@njit(cache=True, inline="always")
def _error_norm(K, h, scale, n):
    """scipy's DOP853 error norm over the n state components."""
    a5 = _sum(E5_2, E5_COLS, E5_COUNT, 0, K)
    a3 = _sum(E3_2, E3_COLS, E3_COUNT, 0, K)
    e5 = 0.0
    e3 = 0.0
    for j in range(n):
        if not np.isfinite(K[N_STAGES, j]):  # the full sums' 0 * K[12, j]: not a number
            return np.nan
    for j in range(n):
        e5 += (a5[j] / scale[j]) ** 2
        e3 += (a3[j] / scale[j]) ** 2
    den = (e5 + 0.01 * e3) * n
    if den == 0.0:  # both zero, or e5 = 0 and 0.01 e3 below the smallest double
        return 0.0
    return abs(h) * e5 / np.sqrt(den)


@njit(cache=True, inline="always")
def _dense_coefficients(kind, t, y, y_new, h, p, K, F, ytmp):
    """Extra stages 13-15 and the interpolant coefficients F (scipy's Dop853DenseOutput);
    K[0] = f(t, y), K[12] = f(t + h, y_new)."""
    for s in range(N_STAGES + 1, N_EXT):
        _stage(kind, t, y, h, p, K, s, ytmp)
    for j in range(WIDTH):
        dy = y_new[j] - y[j]
        F[0, j] = dy
        F[1, j] = h * K[0, j] - dy
        F[2, j] = 2.0 * dy - h * (K[N_STAGES, j] + K[0, j])
    for i in range(POWER - 3):
        a0, a1, a2, a3, a4 = _sum(D, D_COLS, D_COUNT, i, K)
        F[3 + i, 0] = h * a0
        F[3 + i, 1] = h * a1
        F[3 + i, 2] = h * a2
        F[3 + i, 3] = h * a3
        F[3 + i, 4] = h * a4


@njit(cache=True, inline="always")
def _interp(F, y_old, x, out, m):
    """Dense output at fraction x of the step, components 0..m-1."""
    _interp_range(F, y_old, x, out, 0, m)


@njit(cache=True, inline="always")
def _interp_range(F, y_old, x, out, j0, j1):
    """Dense output at fraction x of the step, components j0..j1-1: the nested form of the 7th-order
    interpolant, multiplied by x and 1 - x in turn."""
    for j in range(j0, j1):
        v = 0.0
        for i in range(POWER):
            v += F[POWER - 1 - i, j]
            if i % 2 == 0:
                v *= x
            else:
                v *= 1.0 - x
        out[j] = v + y_old[j]


@njit(cache=True, inline="always")
def _dense_radius(F, y_old, m, rad):
    """rad[j] >= |u_j(x) - y_old[j]| for every dense output value u_j(x), 0 <= x <= 1, as `_interp`
    computes it, j < m: its nested form multiplies by x and 1 - x, neither above 1, so
    |u_j(x) - y_old[j]| <= sum_i |F[i, j]|, widened here for the round-off."""
    for j in range(m):
        acc = 0.0
        for i in range(POWER):
            acc += abs(F[i, j])
        rad[j] = acc * (1.0 + 1e-13) + 1e-15 * (abs(y_old[j]) + acc)


@njit(cache=True, inline="always")
def _event_value(kind, t, y, p, g, i):
    dispatch.events(kind, t, y, p, g)
    return g[i]


@njit(cache=True)
def _locate(kind, p, F, t0, h, y_old, i, xa, xb, ga, gb, g, ybuf, m):
    """Brent's method for g_i(t) = 0 on the dense output, t in [t0 + xa h, t0 + xb h]
    (the event functions read the state's components 0..m-1)."""
    a, b = xa, xb
    fa, fb = ga, gb
    c, fc = a, fa
    d = e = b - a
    for _ in range(200):
        if fb * fc > 0.0:
            c, fc = a, fa
            d = e = b - a
        if abs(fc) < abs(fb):
            a, b, c = b, c, b
            fa, fb, fc = fb, fc, fb
        tol = 2.0 * 2.220446049250313e-16 * max(1.0, abs(t0 / h) + 1.0)
        m_half = 0.5 * (c - b)
        if abs(m_half) <= tol or fb == 0.0:
            break
        if abs(e) >= tol and abs(fa) > abs(fb):
            s = fb / fa
            if a == c:
                pp = 2.0 * m_half * s
                q = 1.0 - s
            else:
                q = fa / fc
                r = fb / fc
                pp = s * (2.0 * m_half * q * (q - r) - (b - a) * (r - 1.0))
                q = (q - 1.0) * (r - 1.0) * (s - 1.0)
            if pp > 0.0:
                q = -q
            else:
                pp = -pp
            if 2.0 * pp < min(3.0 * m_half * q - abs(tol * q), abs(e * q)):
                e = d
                d = pp / q
            else:
                d = m_half
                e = m_half
        else:
            d = m_half
            e = m_half
        a, fa = b, fb
        if abs(d) > tol:
            b += d
        else:
            b += tol if m_half > 0 else -tol
        _interp(F, y_old, b, ybuf, m)
        fb = _event_value(kind, t0 + b * h, ybuf, p, g, i)
    # return the bracket end on the far side of the root, so the event has fired there
    return b if fb * ga <= 0.0 else c


@njit(cache=True, inline="always")
def _crossed(g_old, g_new, direction):
    if g_old == 0.0:
        return False
    up = g_old < 0.0 and g_new >= 0.0
    down = g_old > 0.0 and g_new <= 0.0
    if direction > 0:
        return up
    if direction < 0:
        return down
    return up or down


@njit(cache=True)
def integrate(kind, direction, t0, y0, t_end, p, rtol, atol, h0, grid, gi, out_y, sol_t, sol_y, si, max_steps,
              event_resolution):
    """Integrate from (t0, y0) until t_end or the first event.

    An event function that crosses zero and returns within less than
    ``event_resolution`` seconds may be missed; longer excursions are always found.

    Fills ``out_y[k]`` for the grid times ``t0 <= grid[k] < t_stop`` starting at index
    ``gi`` (``grid[k] == t_end`` is filled at the end), and appends every accepted step to
    ``sol_t``/``sol_y`` from index ``si`` (none to empty ones: a run sampled on a grid keeps no
    solver points).
    Returns ``(status, t, y, event_index, gi, si, h, n_steps, n_rhs)``.

    The work of a step is only what its results need: the dense output (three more stages) is
    formed only for a step with a grid time, a sub-step check or an event in it, and the
    sub-step checks interpolate only the state components the event functions read
    (`dispatch.event_inputs`).
    """
    n = y0.size
    if n > WIDTH:
        raise ValueError("integrate: the state has more components than dop853.WIDTH")
    n_ev = direction.size
    m_ev = min(n, dispatch.event_inputs(kind))
    # the integrator's vectors have WIDTH components, those beyond n zero throughout
    K = np.zeros((N_EXT, WIDTH))
    F = np.zeros((POWER, WIDTH))
    ytmp = np.zeros(WIDTH)
    ybuf = np.zeros(WIDTH)
    scale = np.zeros(WIDTH)
    rad = np.zeros(WIDTH)
    j0, j1 = dispatch.PARTIAL_INPUTS
    g_old = np.empty(n_ev)
    g_new = np.empty(n_ev)
    gtmp = np.empty(n_ev)
    g_a = np.empty(n_ev)
    g_b = np.empty(n_ev)
    t = t0
    y = np.zeros(WIDTH)
    y[:n] = y0
    y_new = np.zeros(WIDTH)
    trig = dispatch.rhs_events(kind, t, y, p, K[0], g_old)  # K[0] = f(t, y) throughout a step's attempts
    n_rhs = 1
    h_abs = h0
    if h_abs <= 0.0:  # Hairer & Wanner's starting step, as in scipy
        d0 = 0.0
        d1 = 0.0
        for j in range(n):
            sc = atol + abs(y[j]) * rtol
            d0 += (y[j] / sc) ** 2
            d1 += (K[0, j] / sc) ** 2
        d0 = np.sqrt(d0 / n)
        d1 = np.sqrt(d1 / n)
        h_abs = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
        h_abs = min(h_abs, t_end - t0)
    n_steps = 0
    while True:
        if t >= t_end:
            if gi < grid.size and grid[gi] <= t_end:
                for j in range(n):
                    out_y[gi, j] = y[j]
                gi += 1
            return REACHED_END, t, y[:n].copy(), -1, gi, si, h_abs, n_steps, n_rhs
        if n_steps >= max_steps:
            return TOO_MANY_STEPS, t, y[:n].copy(), -1, gi, si, h_abs, n_steps, n_rhs
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        rejected = False
        while True:
            if not h_abs >= min_step:  # also a NaN step (from a NaN error estimate)
                return STEP_TOO_SMALL, t, y[:n].copy(), -1, gi, si, h_abs, n_steps, n_rhs
            t_new = min(t + h_abs, t_end)
            h = t_new - t
            trig_new = _rk_step(kind, t, y, h, p, K, ytmp, y_new, g_new)
            n_rhs += N_STAGES
            finite = True
            for j in range(n):
                if not np.isfinite(y_new[j]):
                    finite = False
                for k in UNWEIGHTED:
                    if not np.isfinite(K[k, j]):
                        finite = False
            if not finite:
                h_abs *= MIN_FACTOR
                rejected = True
                continue
            for j in range(n):
                scale[j] = atol + max(abs(y[j]), abs(y_new[j])) * rtol
            err = _error_norm(K, h, scale, n)
            if err < 1.0:
                factor = MAX_FACTOR if err == 0.0 else min(MAX_FACTOR, SAFETY * err**ERR_EXP)
                if rejected:
                    factor = min(1.0, factor)
                h_next = h_abs * factor
                break
            h_abs *= max(MIN_FACTOR, SAFETY * err**ERR_EXP)
            rejected = True
        n_steps += 1
        # earliest event in this step: the step is cut into pieces no longer than
        # event_resolution and the event functions checked at each cut on the dense
        # output, so an excursion through zero and back within one long step is found
        hit = -1
        x_hit = 2.0
        dense_ready = False
        n_sub = max(1, int(np.ceil(h / event_resolution)))
        certain = 0
        if n_sub > 1:
            _dense_coefficients(kind, t, y, y_new, h, p, K, F, ytmp)
            n_rhs += N_EXT - N_STAGES - 1
            dense_ready = True
            # the event functions that provably keep their sign over this step need not be checked
            _dense_radius(F, y, m_ev, rad)
            certain = dispatch.certain_events(kind, y, rad, p, trig)
            if certain == 2:  # no check can fire (and none does at the step's end either)
                for i in range(n_ev):
                    if _crossed(g_old[i], g_new[i], direction[i]):
                        certain = 0
        g_a[:] = g_old
        for k in range(1, n_sub + 1 if certain < 2 else 1):
            xb = k / n_sub
            if k < n_sub:
                if certain == 1:
                    _interp_range(F, y, xb, ybuf, j0, j1)
                    dispatch.partial_events(kind, t + xb * h, ybuf, p, g_b)
                else:
                    _interp(F, y, xb, ybuf, m_ev)
                    dispatch.events(kind, t + xb * h, ybuf, p, g_b)
            else:
                g_b[:] = g_new
            for i in range(n_ev):
                if _crossed(g_a[i], g_b[i], direction[i]):
                    if not dense_ready:
                        _dense_coefficients(kind, t, y, y_new, h, p, K, F, ytmp)
                        n_rhs += N_EXT - N_STAGES - 1
                        dense_ready = True
                    x = _locate(kind, p, F, t, h, y, i, (k - 1) / n_sub, xb, g_a[i], g_b[i], gtmp, ybuf, m_ev)
                    if x < x_hit:
                        x_hit = x
                        hit = i
            if hit >= 0:
                break
            g_a[:] = g_b
        t_stop = t_new if hit < 0 else t + x_hit * h
        if gi < grid.size and grid[gi] < t_stop:
            if not dense_ready:
                _dense_coefficients(kind, t, y, y_new, h, p, K, F, ytmp)
                n_rhs += N_EXT - N_STAGES - 1
                dense_ready = True
            while gi < grid.size and grid[gi] < t_stop:
                _interp(F, y, (grid[gi] - t) / h, ybuf, n)
                for j in range(n):
                    out_y[gi, j] = ybuf[j]
                gi += 1
        if hit >= 0:
            y_ev = np.empty(n)
            _interp(F, y, x_hit, y_ev, n)
            if si < sol_t.size:
                sol_t[si] = t_stop
                for j in range(n):
                    sol_y[si, j] = y_ev[j]
                si += 1
            return EVENT, t_stop, y_ev, hit, gi, si, h_next, n_steps, n_rhs
        t = t_new
        y, y_new = y_new, y
        for j in range(WIDTH):
            K[0, j] = K[N_STAGES, j]
        g_old[:] = g_new
        trig = trig_new
        h_abs = h_next
        if si < sol_t.size:
            sol_t[si] = t
            for j in range(n):
                sol_y[si, j] = y[j]
            si += 1
        elif sol_t.size > 0:
            return BUFFER_FULL, t, y[:n].copy(), -1, gi, si, h_abs, n_steps, n_rhs
