"""The problem's two oscillations and the signal processing that separates them: the pendulum
(a few Hz) and the contact angle's chatter (f1, a few hundred Hz); a signal's *slow part* is the
signal low-passed well below f1 (cut-off f1/5, `slow_part`), its *fast part* the rest.
"""

from __future__ import annotations

import math

import numpy as np

from analytic.case import Case


def pendulum_frequency(case: Case) -> float:
    """Small-oscillation angular frequency of the pendulum, sqrt(m g L / (m L^2 + J)), rad/s."""
    return math.sqrt(case.mass * case.gravity * case.arm_length / case.pivot_inertia)


def has_swing(case: Case) -> bool:
    """False for a balanced rotor (L = 0): no restoring torque, so no swing, no swing ends and no
    pendulum period; the spin-down metrics (`comparisons.metrics.spin_down`) take their place."""
    return case.arm_length > 0


def swing_merge_window(case: Case) -> float:
    """A quarter of the small-oscillation period, s: q2' zero crossings closer than this are chatter of
    one swing end.  Infinite for a balanced rotor (L = 0), which has no swing."""
    w0 = pendulum_frequency(case)
    return 0.5 * math.pi / w0 if w0 > 0 else math.inf


def rolling_rock_gain(case: Case) -> float:
    """G = d(F/N)/d(q2) in rolling near rest (per rad): at a turning point (q2' = 0) of a rolling rock
    about an equilibrium, F/N = tan q1e - G (q2 - q2e), with q1 - q1e = -(r / (R - r)) (q2 - q2e), from
    Eqs. 4, 6 and 8 linearized at the bottom:
    G = r / (R - r) + (L - r) m (r^2 / (R - r) + L) / (m (L - r)^2 + J)  (524.7 in the paper case)."""
    m, c, r, L, J = case.mass, case.clearance, case.journal_radius, case.arm_length, case.centroidal_inertia
    return r / c + (L - r) * m * (r * r / c + L) / (m * (L - r) ** 2 + J)


def rolling_rock_bound(case: Case) -> float:
    """The largest peak-to-peak q2 of a pure rolling rock, rad: both turning points keep
    |F|/N <= mu_s, so 2 A G <= mu_s + mu_s: 2 mu_s / G (0.0328 deg in the paper case).  A half swing
    smaller than this may be a rock of a contact that is held; a larger one slid.

    >>> from analytic.case import PAPER_SI
    >>> round(math.degrees(rolling_rock_bound(Case(**PAPER_SI))), 4)
    0.0328
    """
    return 2.0 * case.mu_static / rolling_rock_gain(case)


def rolling_period(case: Case) -> float:
    """Period of the rolling rock about the bottom (Eq. 6 linearized), s:
    2 pi / sqrt(m g (L + r^2/(R-r)) / (J + m (L - r)^2))  (0.280 s in the paper case, 0.090 s at L = 0)."""
    m, c, r, L, J, g = case.mass, case.clearance, case.journal_radius, case.arm_length, case.centroidal_inertia, case.gravity
    return 2 * math.pi / math.sqrt(m * g * (L + r * r / c) / (J + m * (L - r) ** 2))


def contact_mode_frequency(case: Case) -> float:
    """Frequency of the contact-angle (q1) oscillation while sliding, Hz.

    q1 is a pendulum of length R - r whose bob is the journal centre, with q2 free:
    f1 = sqrt(g (m L^2 + J) / ((R - r) J)) / 2 pi (236 Hz in the paper case).
    """
    return math.sqrt(case.gravity * case.pivot_inertia / (case.clearance * case.centroidal_inertia)) / (2 * math.pi)


#: The slow part keeps frequencies below f1 / SLOW_CUTOFF_DIVISOR.  The contact mode's
#: frequency follows the load (f ~ sqrt(N), N swinging by a factor 2 per half swing: 200 to
#: 290 Hz in the paper case), so a fixed one-period average leaves a residue; the response
#: of a 4th-order Butterworth run forwards and backwards, |H|^2 = 1 / (1 + (f/fc)^8) at
#: fc = f1/5, damps 200 Hz by 1e-5 and passes the pendulum's few Hz unchanged.
SLOW_CUTOFF_DIVISOR = 5.0


def low_pass(y: np.ndarray, dt: float, fc: float) -> np.ndarray:
    """`y` low-passed at `fc` (Hz): zero-phase, |H|^2 = 1 / (1 + (f / fc)^8).

    Applied in the frequency domain (numpy's FFT: filtfilt's steady-state response of a
    4th-order Butterworth) after odd reflection of three cut-off periods at each end.  A
    signal too short, a cut-off above Nyquist or a non-finite sample leaves `y` as it is.
    """
    y = np.asarray(y, dtype=float)
    if y.size < 16 or fc >= 0.5 / dt or not np.all(np.isfinite(y)):
        return y.copy()
    pad = min(y.size - 1, int(math.ceil(3.0 / (fc * dt))))
    ext = np.concatenate([2 * y[0] - y[pad:0:-1], y, 2 * y[-1] - y[-2 : -pad - 2 : -1]])
    n = 1 << int(math.ceil(math.log2(ext.size)))
    f = np.fft.rfftfreq(n, dt)
    out = np.fft.irfft(np.fft.rfft(ext, n) / (1.0 + (f / fc) ** 8), n)
    return out[pad : pad + y.size]


def slow_part(y: np.ndarray, dt: float, frequency: float) -> np.ndarray:
    """`y` low-passed well below `frequency` (`low_pass` at fc = frequency / 5).

    >>> t = np.arange(0, 1, 1e-4)
    >>> y = t + 0.1 * np.sin(2 * np.pi * 230 * t)
    >>> float(np.max(np.abs(slow_part(y, 1e-4, 230.0) - t)[1000:-1000])) < 1e-4
    True
    """
    return low_pass(y, dt, frequency / SLOW_CUTOFF_DIVISOR)


def fast_part(y: np.ndarray, dt: float, frequency: float) -> np.ndarray:
    """`y` minus its `slow_part`."""
    return np.asarray(y, dtype=float) - slow_part(y, dt, frequency)


#: N's *high part* lies above HIGH_CUTOFF_FACTOR x f1: beyond the chatter's third harmonic at the
#: largest load (the mode's frequency follows the load, f ~ f1 sqrt(N / m g), up to ~1.25 f1 in the
#: paper case), where the reference's N holds almost nothing.
HIGH_CUTOFF_FACTOR = 4.0


def high_part(y: np.ndarray, dt: float, frequency: float) -> np.ndarray:
    """`y` above HIGH_CUTOFF_FACTOR x `frequency`: `y` minus `low_pass` there."""
    return np.asarray(y, dtype=float) - low_pass(y, dt, HIGH_CUTOFF_FACTOR * frequency)


def _finite_runs(y: np.ndarray, mask: np.ndarray | None, min_length: int, trim: int) -> list[tuple[int, int]]:
    """(start, stop) of the runs of `mask` (all of `y` without one), `trim` samples dropped at each end,
    at least `min_length` long and finite throughout."""
    mask = np.ones(y.size, dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
    d = np.diff(np.concatenate([[0], mask.astype(int), [0]]))
    runs = [(a + trim, b - trim) for a, b in zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)) if b - a - 2 * trim >= min_length]
    return [(a, b) for a, b in runs if np.all(np.isfinite(y[a:b]))]


def mean_frequency(y: np.ndarray, dt: float, mask: np.ndarray | None = None, min_length: int = 64, trim: int = 0,
                   hysteresis: float = 0.2) -> float | None:
    """Mean frequency (Hz) of an oscillation `y` about zero: upward crossings per second, over the runs of `mask`.

    A crossing counts when `y` rises from below -h to above +h, h = `hysteresis` x the
    RMS of `y` over the runs (noise cannot add crossings).  Runs shorter than `min_length`
    samples after dropping `trim` at each end are skipped.  Unlike a spectral peak, this
    stays well defined for a chirp (the contact mode's frequency follows the load).

    >>> t = np.arange(0, 1, 1e-4)
    >>> round(mean_frequency(np.sin(2 * np.pi * 230.0 * t), 1e-4), 1)
    230.0
    """
    y = np.asarray(y, dtype=float)
    runs = _finite_runs(y, mask, min_length, trim)
    if not runs:
        return None
    rms = math.sqrt(sum(float(np.sum(y[a:b] ** 2)) for a, b in runs) / sum(b - a for a, b in runs))
    h = hysteresis * rms
    if h <= 0:
        return None
    cycles, time_ = 0.0, 0.0
    for a, b in runs:
        seg = y[a:b]
        state = np.where(seg > h, 1, np.where(seg < -h, -1, 0))
        nz = state[state != 0]
        ups = np.flatnonzero((nz[1:] == 1) & (nz[:-1] == -1))
        if ups.size >= 2:  # whole cycles between the first and the last upward crossing
            idx = np.flatnonzero(state != 0)[ups + 1]
            cycles += ups.size - 1
            time_ += (idx[-1] - idx[0]) * dt
    return float(cycles / time_) if time_ > 0 else None


def dominant_frequency(y: np.ndarray, dt: float, mask: np.ndarray | None = None, min_length: int = 64,
                       f_min: float = 0.0, trim: int = 0) -> float | None:
    """Peak frequency (Hz) of the summed Hann-windowed spectra of the runs of `mask`.

    Each run of consecutive True samples at least `min_length` long (after dropping
    `trim` samples at each end, where events leave transients) is de-meaned, windowed
    and zero-padded to a common length; the peak above `f_min` is refined by a parabola
    through the log power.  None if no run is long enough.

    >>> t = np.arange(0, 1, 1e-4)
    >>> round(dominant_frequency(np.sin(2 * np.pi * 230.0 * t), 1e-4), 2)
    230.0
    """
    y = np.asarray(y, dtype=float)
    runs = _finite_runs(y, mask, min_length, trim)
    if not runs:
        return None
    longest = max(b - a for a, b in runs)
    nfft = 1 << int(math.ceil(math.log2(max(8 * longest, 1024))))
    power = np.zeros(nfft // 2 + 1)
    for a, b in runs:
        seg = y[a:b] - np.mean(y[a:b])
        power += np.abs(np.fft.rfft(seg * np.hanning(seg.size), nfft)) ** 2
    freqs = np.fft.rfftfreq(nfft, dt)
    power[freqs < f_min] = 0.0
    k = int(np.argmax(power))
    if power[k] <= 0:
        return None
    if 0 < k < power.size - 1 and power[k - 1] > 0 and power[k + 1] > 0:
        a, b, c = np.log(power[k - 1 : k + 2])
        shift = 0.5 * (a - c) / (a - 2 * b + c) if (a - 2 * b + c) != 0 else 0.0
        return float(freqs[k] + shift * (freqs[1] - freqs[0]))
    return float(freqs[k])

