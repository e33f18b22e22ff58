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

import numpy as np
from numba import njit
from scipy.integrate._ivp import dop853_coefficients as _dop

from . import dispatch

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


@njit(cache=True)
def _stage(kind, t, y, h, p, K, s, ytmp):
    """Stage s of the tableau: K[s] = f(t + c_s h, y + h sum_k a_sk K[k])."""
    for j in range(y.size):
        acc = 0.0
        for k in range(s):
            acc += A[s, k] * K[k, j]
        ytmp[j] = y[j] + h * acc
    dispatch.rhs(kind, t + C[s] * h, ytmp, p, K[s])


@njit(cache=True)
def _rk_step(kind, t, y, f, h, p, K, ytmp):
    """One DOP853 step: fills K[0..12], returns y_new (K[12] = f(t+h, y_new))."""
    n = y.size
    K[0, :] = f
    for s in range(1, N_STAGES):
        _stage(kind, t, y, h, p, K, s, ytmp)
    y_new = np.empty(n)
    for j in range(n):
        acc = 0.0
        for k in range(N_STAGES):
            acc += B[k] * K[k, j]
        y_new[j] = y[j] + h * acc
    dispatch.rhs(kind, t + h, y_new, p, K[N_STAGES])
    return y_new


@njit(cache=True)
def _error_norm(K, h, scale):
    n = scale.size
    e5 = 0.0
    e3 = 0.0
    for j in range(n):
        a5 = 0.0
        a3 = 0.0
        for k in range(N_STAGES + 1):
            a5 += E5[k] * K[k, j]
            a3 += E3[k] * K[k, j]
        e5 += (a5 / scale[j]) ** 2
        e3 += (a3 / scale[j]) ** 2
    den = (e5 + 0.01 * e3) * n
    if den == 0.0:  # both zero, or e5 = 0 and 0.01 e3 below the smallest double
        return 0.0
    return abs(h) * e5 / np.sqrt(den)


@njit(cache=True)
def _dense_coefficients(kind, t, y, y_new, f_new, h, p, K, F, ytmp):
    """Extra stages 13-15 and the interpolant coefficients F (scipy's Dop853DenseOutput)."""
    n = y.size
    for s in range(N_STAGES + 1, N_EXT):
        _stage(kind, t, y, h, p, K, s, ytmp)
    for j in range(n):
        dy = y_new[j] - y[j]
        F[0, j] = dy
        F[1, j] = h * K[0, j] - dy
        F[2, j] = 2.0 * dy - h * (f_new[j] + K[0, j])
        for i in range(POWER - 3):
            acc = 0.0
            for k in range(N_EXT):
                acc += D[i, k] * K[k, j]
            F[3 + i, j] = h * acc


@njit(cache=True)
def _interp(F, y_old, x, out):
    """Dense output at fraction x of the step."""
    n = y_old.size
    for j in range(n):
        v = 0.0
        for i in range(POWER):
            v += F[POWER - 1 - i, j]
            if i % 2 == 0:
                v *= x
            else:
                v *= 1.0 - x
        out[j] = v + y_old[j]


@njit(cache=True)
def _event_value(kind, t, y, p, g, i):
    dispatch.events(kind, t, y, p, g)
    return g[i]


@njit(cache=True)
def _locate(kind, p, F, t0, h, y_old, i, xa, xb, ga, gb, g, ybuf):
    """Brent's method for g_i(t) = 0 on the dense output, t in [t0 + xa h, t0 + xb h]."""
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
        m = 0.5 * (c - b)
        if abs(m) <= tol or fb == 0.0:
            break
        if abs(e) >= tol and abs(fa) > abs(fb):
            s = fb / fa
            if a == c:
                pp = 2.0 * m * s
                q = 1.0 - s
            else:
                q = fa / fc
                r = fb / fc
                pp = s * (2.0 * m * q * (q - r) - (b - a) * (r - 1.0))
                q = (q - 1.0) * (r - 1.0) * (s - 1.0)
            if pp > 0.0:
                q = -q
            else:
                pp = -pp
            if 2.0 * pp < min(3.0 * m * q - abs(tol * q), abs(e * q)):
                e = d
                d = pp / q
            else:
                d = m
                e = m
        else:
            d = m
            e = m
        a, fa = b, fb
        if abs(d) > tol:
            b += d
        else:
            b += tol if m > 0 else -tol
        _interp(F, y_old, b, ybuf)
        fb = _event_value(kind, t0 + b * h, ybuf, p, g, i)
    # return the bracket end on the far side of the root, so the event has fired there
    return b if fb * ga <= 0.0 else c


@njit(cache=True)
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
    ``sol_t``/``sol_y`` from index ``si``.
    Returns ``(status, t, y, event_index, gi, si, h, n_steps, n_rhs)``.
    """
    n = y0.size
    n_ev = direction.size
    K = np.empty((N_EXT, n))
    F = np.empty((POWER, n))
    ytmp = np.empty(n)
    ybuf = np.empty(n)
    g_old = np.empty(n_ev)
    g_new = np.empty(n_ev)
    gtmp = np.empty(n_ev)
    g_a = np.empty(n_ev)
    g_b = np.empty(n_ev)
    t = t0
    y = y0.copy()
    f = np.empty(n)
    dispatch.rhs(kind, t, y, p, f)
    n_rhs = 1
    dispatch.events(kind, t, y, p, g_old)
    h_abs = h0
    if h_abs <= 0.0:  # Hairer & Wanner's starting step, as in scipy
        d0 = 0.0
        d1 = 0.0
        for j in range(n):
            sc = atol + abs(y[j]) * rtol
            d0 += (y[j] / sc) ** 2
            d1 += (f[j] / sc) ** 2
        d0 = np.sqrt(d0 / n)
        d1 = np.sqrt(d1 / n)
        h_abs = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
        h_abs = min(h_abs, t_end - t0)
    n_steps = 0
    while True:
        if t >= t_end:
            if gi < grid.size and grid[gi] <= t_end:
                out_y[gi, :] = y
                gi += 1
            return REACHED_END, t, y, -1, gi, si, h_abs, n_steps, n_rhs
        if n_steps >= max_steps:
            return TOO_MANY_STEPS, t, y, -1, gi, si, h_abs, n_steps, n_rhs
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        rejected = False
        while True:
            if not h_abs >= min_step:  # also a NaN step (from a NaN error estimate)
                return STEP_TOO_SMALL, t, y, -1, gi, si, h_abs, n_steps, n_rhs
            t_new = min(t + h_abs, t_end)
            h = t_new - t
            y_new = _rk_step(kind, t, y, f, h, p, K, ytmp)
            n_rhs += N_STAGES
            finite = True
            for j in range(n):
                if not np.isfinite(y_new[j]):
                    finite = False
            if not finite:
                h_abs *= MIN_FACTOR
                rejected = True
                continue
            scale = np.empty(n)
            for j in range(n):
                scale[j] = atol + max(abs(y[j]), abs(y_new[j])) * rtol
            err = _error_norm(K, h, scale)
            if err < 1.0:
                factor = MAX_FACTOR if err == 0.0 else min(MAX_FACTOR, SAFETY * err**ERR_EXP)
                if rejected:
                    factor = min(1.0, factor)
                h_next = h_abs * factor
                break
            h_abs *= max(MIN_FACTOR, SAFETY * err**ERR_EXP)
            rejected = True
        n_steps += 1
        f_new = K[N_STAGES].copy()
        dispatch.events(kind, t_new, y_new, p, g_new)
        # earliest event in this step: the step is cut into pieces no longer than
        # event_resolution and the event functions checked at each cut on the dense
        # output, so an excursion through zero and back within one long step is found
        hit = -1
        x_hit = 2.0
        dense_ready = False
        n_sub = max(1, int(np.ceil(h / event_resolution)))
        if n_sub > 1:
            _dense_coefficients(kind, t, y, y_new, f_new, h, p, K, F, ytmp)
            n_rhs += N_EXT - N_STAGES - 1
            dense_ready = True
        g_a[:] = g_old
        for k in range(1, n_sub + 1):
            xb = k / n_sub
            if k < n_sub:
                _interp(F, y, xb, ybuf)
                dispatch.events(kind, t + xb * h, ybuf, p, g_b)
            else:
                g_b[:] = g_new
            for i in range(n_ev):
                if _crossed(g_a[i], g_b[i], direction[i]):
                    if not dense_ready:
                        _dense_coefficients(kind, t, y, y_new, f_new, h, p, K, F, ytmp)
                        n_rhs += N_EXT - N_STAGES - 1
                        dense_ready = True
                    x = _locate(kind, p, F, t, h, y, i, (k - 1) / n_sub, xb, g_a[i], g_b[i], gtmp, ybuf)
                    if x < x_hit:
                        x_hit = x
                        hit = i
            if hit >= 0:
                break
            g_a[:] = g_b
        t_stop = t_new if hit < 0 else t + x_hit * h
        if gi < grid.size and grid[gi] < t_stop:
            if not dense_ready:
                _dense_coefficients(kind, t, y, y_new, f_new, h, p, K, F, ytmp)
                n_rhs += N_EXT - N_STAGES - 1
                dense_ready = True
            while gi < grid.size and grid[gi] < t_stop:
                _interp(F, y, (grid[gi] - t) / h, ybuf)
                out_y[gi, :] = ybuf
                gi += 1
        if hit >= 0:
            _interp(F, y, x_hit, ybuf)
            y_ev = ybuf.copy()
            if si < sol_t.size:
                sol_t[si] = t_stop
                sol_y[si, :] = y_ev
                si += 1
            return EVENT, t_stop, y_ev, hit, gi, si, h_next, n_steps, n_rhs
        t = t_new
        y = y_new
        f[:] = f_new
        g_old[:] = g_new
        h_abs = h_next
        if si < sol_t.size:
            sol_t[si] = t
            sol_y[si, :] = y
            si += 1
        else:
            return BUFFER_FULL, t, y, -1, gi, si, h_abs, n_steps, n_rhs
