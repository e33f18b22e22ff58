"""Metrics on synthetic signals with known answers (comparisons/metrics/), and tolerances."""

import math

import numpy as np
import pytest

from analytic.trajectory import Trajectory
from comparisons import metrics as M
from comparisons.metrics.pair import _metric
from comparisons.units import CASES_DIR, load_case, load_tolerances

CASE = load_case("paper")
W0 = M.pendulum_frequency(CASE)  # rad/s
DT = 1e-4


def traj(t, q2, q2dot, q1=None, q1dot=None, phase=None, normal=None, slip=None, model="synthetic"):
    n = t.size
    nan = np.full(n, np.nan)
    return Trajectory(t=t, q1=nan if q1 is None else q1, q2=q2, q1dot=nan if q1dot is None else q1dot, q2dot=q2dot,
                      normal_force=np.full(n, CASE.weight) if normal is None else normal,
                      slip=np.zeros(n) if slip is None else slip,
                      phase=np.full(n, "sliding") if phase is None else phase, meta={"model": model})


def cosine(A=math.radians(30), w=W0, shift=0.0, t_end=6.0, decay=0.0):
    """q2 = A e^(-decay t) cos(w (t - shift)), sampled every DT."""
    t = np.arange(int(round(t_end / DT)) + 1) * DT
    env = A * np.exp(-decay * t)
    q2 = env * np.cos(w * (t - shift))
    q2dot = -decay * q2 - env * w * np.sin(w * (t - shift))
    return t, q2, q2dot


def half_swings(amplitudes, w=W0, dt=DT):
    """The Coulomb pendulum's exact shape: half swing k goes from (-1)^k A_k to (-1)^(k+1) A_k+1 as
    m + h cos(w (t - t_k)) about the shifted centre m (friction moves the equilibrium), so the swing ends
    are exactly at t_k = k pi / w with amplitudes A_k, and q2' is continuous."""
    A = np.asarray(amplitudes, dtype=float)
    n = A.size - 1
    A = np.concatenate([A, [A[-1]]])  # a quarter swing past the last swing end, so it is a crossing of q2'
    t = np.arange(int(round((n + 0.25) * math.pi / w / dt)) + 1) * dt
    k = np.minimum((t * w / math.pi).astype(int), n)
    s = (-1.0) ** k
    m, h = s * (A[k] - A[k + 1]) / 2, s * (A[k] + A[k + 1]) / 2
    u = w * (t - k * math.pi / w)
    return t, m + h * np.cos(u), -h * w * np.sin(u)


# --------------------------------------------------------------------------- swing ends
def test_swing_ends_of_a_cosine_are_its_extrema():
    t, q2, q2d = cosine()
    ends = M.swing_ends(t, q2, q2d, min_separation=0.3)
    k = np.arange(len(ends))
    np.testing.assert_allclose(ends.t, k * math.pi / W0, atol=1e-9)
    np.testing.assert_allclose(ends.q2, math.radians(30) * (-1.0) ** k, rtol=1e-9)


def test_swing_end_chatter_is_merged_into_one():
    t, q2, q2d = cosine()
    i = np.argmin(np.abs(t - math.pi / W0))  # wiggle q2' around the first reversal
    q2d = q2d.copy()
    q2d[i - 30 : i + 30] += 0.02 * np.sin(np.linspace(0, 6 * np.pi, 60))
    raw = M.swing_ends(t, q2, q2d)
    merged = M.swing_ends(t, q2, q2d, min_separation=0.25 * 2 * math.pi / W0)
    assert len(raw) > len(merged) == len(M.swing_ends(*cosine(), min_separation=0.3))


def test_shifted_cosine_has_a_known_phase_error():
    shift = 2e-3
    ref = M.swing_ends(*cosine(), min_separation=0.3)
    test = M.swing_ends(*cosine(shift=shift), min_separation=0.3)
    n = M.match_in_order(ref, test, max_shift=0.3)
    assert n == min(len(ref), len(test)) >= 8
    np.testing.assert_allclose(test.t[:n] - ref.t[:n], shift, atol=1e-9)
    np.testing.assert_allclose(np.abs(test.q2[:n]), math.radians(30), rtol=1e-9)


def test_half_swings_have_their_swing_ends_where_built():
    A = np.radians([45.0, 44.0, 43.0, 42.0])
    ends = M.swing_ends(*half_swings(A), min_separation=0.3)
    np.testing.assert_allclose(ends.t, np.arange(4) * math.pi / W0, atol=1e-6)  # linear interpolation of q2'
    np.testing.assert_allclose(ends.q2, A * [1, -1, 1, -1], atol=1e-12)


# --------------------------------------------------------------------------- pair metrics
def pair(ref_kw, test_kw, **kw):
    r = traj(*cosine(**ref_kw), model="ref")
    x = traj(*cosine(**test_kw), model="test")
    pc = M.compare_pair(CASE, r, x, **kw)
    return {m.name: m for m in pc.metrics}, pc


def test_pair_with_itself_is_all_zero_and_passes():
    ms, pc = pair({}, {})
    checked = [m for m in ms.values() if m.value is not None]
    assert all(m.value == 0 for m in checked), [m for m in checked if m.value != 0]
    assert all(m.passed is not False for m in ms.values())
    assert ms["q1_rms_difference"].value is None and "one-angle" in ms["q1_rms_difference"].note


def test_shifted_sine_errors_are_known():
    """q2_ref = A cos(w t), q2 = A cos(w (t - d)): max error 2 A sin(w d / 2), RMS that / sqrt 2,
    every swing end d late, amplitudes unchanged."""
    A, d = math.radians(30), 5e-3
    ms, _ = pair({"A": A}, {"A": A, "shift": d})
    expected_max = math.degrees(2 * A * math.sin(W0 * d / 2))
    assert ms["q2_max_error"].value == pytest.approx(expected_max, rel=1e-4)
    assert ms["q2_rms_error"].value == pytest.approx(expected_max / math.sqrt(2), rel=2e-3)
    np.testing.assert_allclose(ms["swing_time_error"].detail["per_swing_s"], d, atol=1e-9)
    assert ms["swing_time_error"].value == pytest.approx(d)
    assert ms["swing_amplitude_error"].value == pytest.approx(0.0, abs=1e-9)
    assert ms["swing_time_error"].passed is False  # 5 ms is more than the ~1 ms a 0.1 deg amplitude error explains
    assert ms["q2_tube_outside"].value > 0


def test_shifted_sine_swing_time_error_from_rest():
    """Both start at rest: a slower pendulum (w (1 - e)) reaches swing end k later by k pi e / w."""
    e = 1e-4
    ms, _ = pair({}, {"w": W0 * (1 - e)})
    per = np.array(ms["swing_time_error"].detail["per_swing_s"])
    k = np.arange(per.size)
    np.testing.assert_allclose(per, k * math.pi / (W0 * (1 - e)) - k * math.pi / W0, atol=1e-8)
    assert ms["swing_time_error"].value == pytest.approx(per[-1])
    assert ms["swing_amplitude_error"].value == pytest.approx(0.0, abs=1e-9)


def test_scaled_amplitude_gives_the_amplitude_error_and_fails_past_0_1_deg():
    A = math.radians(30)
    for extra_deg, passes in ((0.05, True), (0.15, False)):
        ms, _ = pair({"A": A}, {"A": A + math.radians(extra_deg)})
        m = ms["swing_amplitude_error"]
        assert m.value == pytest.approx(extra_deg, rel=1e-6)
        assert m.tolerance == pytest.approx(0.1)
        assert m.passed is passes
        np.testing.assert_allclose(m.detail["per_swing_deg"], extra_deg, rtol=1e-6)


def half_swing_pair(d_ref_deg, d_deg, n=8, A0=45.0):
    ref = traj(*half_swings(np.radians(A0 - d_ref_deg * np.arange(n + 1))), model="ref")
    test = traj(*half_swings(np.radians(A0 - d_deg * np.arange(n + 1))), model="test")
    return {m.name: m for m in M.compare_pair(CASE, ref, test).metrics}


def test_linear_amplitude_decay_losses():
    """Amplitudes A0 - k d (Coulomb's linear decay): the loss per half swing is d, so a model losing d'
    has loss error d' - d, mean loss error d'/d - 1, and amplitude error k (d - d') at swing end k."""
    ms = half_swing_pair(1.0, 1.01)
    np.testing.assert_allclose(ms["amplitude_loss_error"].detail["loss_ref_deg"], 1.0, rtol=1e-7)
    np.testing.assert_allclose(ms["amplitude_loss_error"].detail["loss_deg"], 1.01, rtol=1e-7)
    assert ms["amplitude_loss_error"].value == pytest.approx(0.01, rel=1e-6)
    assert ms["amplitude_loss_mean_error"].value == pytest.approx(1.0, rel=1e-6)  # %
    np.testing.assert_allclose(ms["swing_amplitude_error"].detail["per_swing_deg"], -0.01 * np.arange(9), atol=1e-9)
    assert ms["swing_amplitude_error"].value == pytest.approx(-0.08, rel=1e-6)
    assert ms["swing_time_error"].value == pytest.approx(0.0, abs=1e-7)  # interpolation at the joins
    # the mean-loss tolerance is dA over the run's total loss (0.1 / 8 deg = 1.25 %): consistent with the
    # amplitude tolerance, both pass at d' = 1.01 d and both fail at 1.02 d
    assert ms["amplitude_loss_mean_error"].tolerance == pytest.approx(1.25)
    assert ms["swing_amplitude_error"].passed and ms["amplitude_loss_mean_error"].passed
    ms = half_swing_pair(1.0, 1.02)
    assert not ms["swing_amplitude_error"].passed and not ms["amplitude_loss_mean_error"].passed


def test_dissipated_energy_at_the_swing_ends():
    """At rest at swing end k, E = -m g (R - r) - m g L cos A_k (q1 = 0 for one-angle models), so
    D = m g L (cos A_k - cos A_0) exactly."""
    A = np.radians(45.0 - np.arange(5))
    tr = traj(*half_swings(A))
    D = M.dissipated_energy(CASE, tr)
    idx = [int(round(k * math.pi / W0 / DT)) for k in range(5)]
    mgL = CASE.weight * CASE.arm_length
    # the sample nearest each swing end is within dt of it, where q2' ~ w A (w dt): tiny kinetic energy
    np.testing.assert_allclose(D[idx], mgL * (np.cos(A) - np.cos(A[0])), atol=1e-5)


# --------------------------------------------------------------------------- tube
def test_tube_accepts_a_small_time_shift_and_rejects_an_offset():
    t = np.linspace(0.0, 1.0, 10001)
    ref = np.tanh((t - 0.5) / 0.01)  # a sharp step: pointwise error of a shift is large
    shifted = np.tanh((t - 0.503) / 0.01)
    assert np.max(np.abs(shifted - ref)) > 0.2
    assert M.tube(t, ref, shifted, dt_rel=0.005, dy_rel=0.001).outside == 0
    res = M.tube(t, ref, ref + 0.01, dt_rel=0.005, dy_rel=0.001)  # 0.01 > dy = 0.001 * range 2
    assert res.outside > 0.9 * t.size and res.first_exit_t == 0.0  # inside only where the step widens the tube
    late = M.tube(t, ref, shifted, dt_rel=0.001, dy_rel=0.001)
    assert late.outside > 0 and 0.45 < late.first_exit_t < 0.51


def test_tube_counts_nan_as_outside():
    t = np.linspace(0, 1, 101)
    y = np.sin(t)
    test = y.copy()
    test[50] = np.nan
    assert M.tube(t, y, test, 0.01, 0.01).outside == 1


def test_tube_around_a_constant_reference_has_the_given_height():
    """A load held at rest: the reference is constant, the tube's half-height is dy_rel itself."""
    t = np.linspace(0, 1, 101)
    ref = np.full(t.size, 0.3)
    assert M.tube(t, ref, ref + 0.009, 0.01, 0.01).outside == 0
    assert M.tube(t, ref, ref + 0.011, 0.01, 0.01).outside == t.size


# --------------------------------------------------------------------------- events and phases
def test_phase_runs_merge_and_minimum_length():
    t = np.arange(20) * 0.1
    ph = np.array(["sliding"] * 20, dtype="<U10")
    ph[2:6] = "rolling"
    ph[7:9] = "rolling"  # 2 samples, 0.1 s after the first run
    ph[12:16] = "rolling"
    np.testing.assert_allclose(M.phase_runs(t, ph), [[0.2, 0.6], [0.7, 0.9], [1.2, 1.6]])
    np.testing.assert_allclose(M.phase_runs(t, ph, merge_gap=0.15), [[0.2, 0.9], [1.2, 1.6]])
    np.testing.assert_allclose(M.phase_runs(t, ph, min_samples=3), [[0.2, 0.6], [1.2, 1.6]])
    assert M.phase_runs(t, np.full(20, "sliding")).shape == (0, 2)


def test_match_events_is_one_to_one_closest_first():
    m = M.match_events([1.0, 2.0, 3.0], [1.04, 1.01, 3.3], tol=0.05)
    assert m.pairs == [(1.0, 1.01)]  # 1.04 is left: 1.0 is taken by the closer 1.01
    assert m.unmatched_reference == [2.0, 3.0] and m.unmatched_test == [1.04, 3.3]
    assert m.unmatched == 4 and m.worst_shift == pytest.approx(0.01)
    assert M.match_events([], [], 0.1).worst_shift is None


def test_rolling_time_near_swing_ends():
    ends = np.array([0.0, 1.0, 2.0])
    runs = np.array([[0.9, 1.05], [1.45, 1.55], [1.98, 2.0]])
    np.testing.assert_allclose(M.rolling_time_near(ends, runs), [0.0, 0.15 + 0.05, 0.05 + 0.02])


# --------------------------------------------------------------------------- frequencies
def test_mean_frequency_of_a_sine_a_noisy_sine_and_a_chirp():
    t = np.arange(0, 2, DT)
    assert M.mean_frequency(np.sin(2 * np.pi * 230 * t), DT) == pytest.approx(230, rel=1e-3)
    noisy = np.sin(2 * np.pi * 230 * t) + 0.05 * np.random.default_rng(1).standard_normal(t.size)
    assert M.mean_frequency(noisy, DT) == pytest.approx(230, rel=2e-3)
    chirp = np.sin(2 * np.pi * (200 * t + 0.5 * 40 * t**2))  # 200 -> 280 Hz over 2 s, mean 240
    assert M.mean_frequency(chirp, DT) == pytest.approx(240, rel=2e-3)
    mask = t > 1.0
    assert M.mean_frequency(chirp, DT, mask=mask) == pytest.approx(260, rel=2e-3)
    assert M.mean_frequency(np.zeros(100), DT) is None


def test_dominant_frequency_peak():
    t = np.arange(0, 0.5, DT)
    y = np.sin(2 * np.pi * 187.0 * t) + 0.3 * np.sin(2 * np.pi * 40 * t)
    assert M.dominant_frequency(y, DT) == pytest.approx(187.0, abs=0.3)
    assert M.dominant_frequency(y, DT, f_min=300) != pytest.approx(187.0, abs=1)


def test_slow_and_fast_parts_separate_a_ramp_from_the_contact_mode():
    t = np.arange(0, 1, DT)
    f1 = M.contact_mode_frequency(CASE)
    fast = 0.02 * np.sin(2 * np.pi * 0.8 * f1 * t)  # the mode at its low-load frequency
    slow = 0.3 * np.sin(2 * np.pi * 1.3 * t)
    inner = slice(2000, -2000)
    np.testing.assert_allclose(M.slow_part(slow + fast, DT, f1)[inner], slow[inner], atol=2e-4)
    np.testing.assert_allclose(M.fast_part(slow + fast, DT, f1)[inner], fast[inner], atol=2e-4)


def test_contact_mode_frequency_formula():
    """f1 = sqrt(g (m L^2 + J) / ((R - r) J)) / 2 pi: 236 Hz for the paper's case."""
    assert M.contact_mode_frequency(CASE) == pytest.approx(235.7, abs=0.2)
    assert M.pendulum_frequency(CASE) / (2 * math.pi) == pytest.approx(0.668, abs=1e-3)


# --------------------------------------------------------------------------- grid
def test_common_grid_spans_the_overlap_and_refuses_aliasing():
    a = traj(*cosine(t_end=2.0))
    t, q2, q2d = cosine(t_end=3.0)
    b = traj(t[5000:] - 0.5, q2[5000:], q2d[5000:])  # 0 ... 2.5 s
    g = M.common_grid([a, b])
    assert g[0] == 0.0 and g[-1] == pytest.approx(2.0) and np.diff(g).max() == pytest.approx(DT)
    with pytest.raises(ValueError, match="aliases"):
        M.common_grid([a], dt=1e-3, f_max=236.0)
    with pytest.raises(ValueError, match="no common time span"):
        M.common_grid([a, traj(t[-100:] + 10, q2[-100:], q2d[-100:])])


def test_resampling_respects_phase_switches():
    """A step at a mode switch (duplicate sample time) is not smeared by the common grid."""
    t = np.array([0.0, 0.5, 1.0, 1.0, 1.5, 2.0])
    v = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])
    q2 = np.array([0.0, 0.5, 1.0, 1.0, 1.0, 1.0])
    ph = np.array(["sliding"] * 3 + ["rolling"] * 3)
    tr = traj(t, q2, v, phase=ph)
    (g,) = M.on_grid([tr], np.linspace(0, 2, 9))
    np.testing.assert_allclose(g.q2dot, [1, 1, 1, 1, 0, 0, 0, 0, 0])
    assert list(g.phase[:4]) == ["sliding"] * 4 and list(g.phase[4:]) == ["rolling"] * 5


# --------------------------------------------------------------------------- tolerances
def _ref_signals():
    r = traj(*cosine(), model="ref")
    (g,) = M.on_grid([r], M.common_grid([r]))
    return M.signals(CASE, g, 0.0)


def test_default_tolerances_follow_from_the_amplitude_requirement():
    sig = _ref_signals()
    tol = M.derive_tolerances(CASE, sig)
    assert set(tol) == set(M.CATALOGUE)
    assert tol["swing_amplitude_error"].value == pytest.approx(0.1)
    assert all(t.derivation for t in tol.values())
    assert tol["amplitude_loss_error"].value == pytest.approx(0.2)
    dA = math.radians(0.1)
    T0 = 2 * math.pi / W0
    A = np.abs(sig.ends.q2)
    assert tol["swing_time_error"].value == pytest.approx(max(DT, T0 * dA * A[:-1].sum() / 16))
    A0 = A[0]
    assert tol["q2_max_error"].value == pytest.approx(0.1 + math.degrees(W0 * A0 * tol["swing_time_error"].value))
    # doubling the requirement doubles what is derived from it
    tol2 = M.derive_tolerances(CASE, sig, overrides={"swing_amplitude_error": 0.2})
    assert tol2["swing_time_error"].value == pytest.approx(2 * tol["swing_time_error"].value)
    assert tol2["energy_dissipated_error"].value == pytest.approx(2 * tol["energy_dissipated_error"].value)
    assert tol2["swing_amplitude_error"].source == "case file"


def test_model_pairs_are_informational_unless_the_case_file_says_otherwise():
    tol = M.derive_tolerances(CASE, _ref_signals(), kind="model")
    assert all(t.value is None for t in tol.values())
    tol = M.derive_tolerances(CASE, _ref_signals(), kind="model", overrides={"swing_amplitude_error": 2.0})
    assert tol["swing_amplitude_error"].value == 2.0 and tol["q2_rms_error"].value is None


def test_metric_verdicts():
    tol = {"q2_rms_error": M.Tolerance(0.5, "")}
    assert _metric("q2_rms_error", -0.5, tol).passed is True
    assert _metric("q2_rms_error", 0.51, tol).passed is False
    assert _metric("q2_rms_error", float("nan"), tol).passed is False
    assert _metric("q2_rms_error", None, tol).passed is None
    assert _metric("q2_max_error", 3.0, tol).passed is None  # informational
    d = _metric("q2_rms_error", 0.1, tol).to_dict()
    assert set(d) == {"unit", "value", "tolerance", "passed", "definition", "detail", "note"} and d["unit"] == "deg"


def test_summary_counts():
    tol = {"q2_rms_error": M.Tolerance(0.5, ""), "q2_max_error": M.Tolerance(0.1, "")}
    ms = [_metric("q2_rms_error", 0.1, tol), _metric("q2_max_error", 0.2, tol), _metric("swing_time_error", 1.0, tol),
          _metric("q1_range_error", None, tol)]
    assert M.summary(ms) == {"passed": 1, "failed": 1, "informational": 1, "not_applicable": 1, "failed_metrics": ["q2_max_error"]}


def test_case_file_tolerance_table(tmp_path):
    text = CASES_DIR / "paper.toml"
    case_file = tmp_path / "tol.toml"
    case_file.write_text(open(text).read() + '\n[tolerances]\nswing_amplitude_error = "0.2 deg"\n'
                         'q1_sliding_frequency_error = "3 %"\n[tolerances.pymunk-ring]\nswing_time_error = "2 ms"\n')
    assert load_case(case_file).name == "paper"  # the table does not disturb the case
    assert load_tolerances(case_file, M.UNITS) == {"*": {"swing_amplitude_error": 0.2, "q1_sliding_frequency_error": 3.0},
                                                   "pymunk-ring": {"swing_time_error": 0.002}}
    bad = tmp_path / "bad.toml"
    bad.write_text(open(text).read() + '\n[tolerances]\nswing_amplitude_eror = "0.2 deg"\n')
    with pytest.raises(Exception, match="swing_amplitude_eror: unknown metric; did you mean 'swing_amplitude_error'"):
        load_tolerances(bad, M.UNITS)
    bad.write_text(open(text).read() + '\n[tolerances]\nswing_amplitude_error = "0.2 s"\n')
    with pytest.raises(Exception, match="tolerances.swing_amplitude_error"):
        load_tolerances(bad, M.UNITS)


# --------------------------------------------------------------------------- the tolerance chain on real physics
@pytest.fixture(scope="module")
def coulomb_runs():
    from comparisons.run import registry

    case = CASE.with_values(mu_static=CASE.mu_kinetic)
    sim = registry.get("coulomb")
    runs = {dq: sim.simulate(case.with_values(q2_initial=case.q2_initial + math.radians(dq)), t_end=6.0)
            for dq in (0.0, 0.05, 0.2)}
    return case, runs


def test_reference_released_half_a_tolerance_higher_passes_every_metric(coulomb_runs):
    """The derived tolerances are consistent: a release dA/2 higher is a discrepancy of dA/2 at every
    swing end, and every other metric stays within what dA allows."""
    case, runs = coulomb_runs
    pc = M.compare_pair(case, runs[0.0], runs[0.05])
    failed = [(m.name, m.value, m.tolerance) for m in pc.metrics if m.passed is False]
    assert not failed
    assert pc.metric("swing_amplitude_error").value == pytest.approx(0.05, abs=2e-3)


def test_reference_released_two_tolerances_higher_fails_the_amplitude(coulomb_runs):
    case, runs = coulomb_runs
    pc = M.compare_pair(case, runs[0.0], runs[0.2])
    assert pc.metric("swing_amplitude_error").passed is False
    assert pc.metric("swing_amplitude_error").value == pytest.approx(0.2, abs=5e-3)
    assert pc.metric("q1_sliding_frequency_error").passed  # the contact mode is still right


def test_event_time_tolerance_covers_the_first_touch(coulomb_runs):
    """dt_e = dt + max a/|s'|: the fast slip oscillation (a) over the slow slip rate (s') at the swing ends."""
    case, runs = coulomb_runs
    (g,) = M.on_grid([runs[0.0]], M.common_grid([runs[0.0]]))
    sig = M.signals(case, g, 0.0)
    assert sig.touch_window.size == len(sig.ends) - 1
    assert np.all((sig.touch_window > 1e-3) & (sig.touch_window < 0.05))
    tol = M.derive_tolerances(case, sig)
    assert tol["rolling_start_time_error"].value == pytest.approx(tol["swing_time_error"].value + sig.touch_window.max())


# --------------------------------------------------------------------------- what q2 hides
def _with(tr, **channels):
    import dataclasses

    return dataclasses.replace(tr, **channels)


def test_a_bounce_fails_the_contact_loss_share_and_nothing_else_needs_to(coulomb_runs):
    """The same motion with 2 % of its steps in the air: q2 cannot see it, contact_lost_share does."""
    case, runs = coulomb_runs
    ref = runs[0.0]
    (x,) = M.on_grid([ref], M.common_grid([ref]))
    fraction = np.ones(len(x))
    fraction[::5] = 0.9  # a tenth of every fifth sample's steps without contact: 2 % of the run
    pc = M.compare_pair(case, ref, _with(x, contact_fraction=fraction))
    m = pc.metric("contact_lost_share")
    assert m.value == pytest.approx(100 * 0.1 * fraction[::5].size / fraction.size, rel=1e-9)  # 2 %
    assert m.passed is False and m.tolerance == 0.0
    assert pc.metric("swing_amplitude_error").passed and pc.metric("q2_max_error").passed
    unknown = M.compare_pair(case, ref, _with(x, contact_fraction=np.full(len(x), np.nan)))
    assert unknown.metric("contact_lost_share").value is None and "no contact fraction" in unknown.metric("contact_lost_share").note


def test_creep_is_the_engine_s_slip_where_the_reference_rolls(coulomb_runs):
    case, runs = coulomb_runs
    ref = runs[0.0]
    (x,) = M.on_grid([ref], M.common_grid([ref]))
    rolling = x.phase == "rolling"
    assert M.compare_pair(case, ref, x).metric("creep_median").value < 1e-15  # the reference's own slip there: 0
    creeping = _with(x, slip=np.where(rolling, 2 * case.eps_roll, x.slip))  # creeps at twice eps1 where it sticks
    m = M.compare_pair(case, ref, creeping).metric("creep_median")
    assert m.value == pytest.approx(2 * case.eps_roll) and m.tolerance == case.eps_roll and m.passed is False
    slow = _with(x, slip=np.where(rolling, 0.5 * case.eps_roll, x.slip))
    assert M.compare_pair(case, ref, slow).metric("creep_median").passed


def test_a_normal_force_that_arrives_in_impulses_fails_the_high_part(coulomb_runs):
    """N delivered in every other sample at twice its value (the same impulse per 0.2 ms): its slow part
    is unchanged, its high part is N itself."""
    case, runs = coulomb_runs
    ref = runs[0.0]
    (x,) = M.on_grid([ref], M.common_grid([ref]))
    spiky = x.normal_force * np.where(np.arange(len(x)) % 2 == 0, 2.0, 0.0)
    pc = M.compare_pair(case, ref, _with(x, normal_force=spiky))
    assert pc.metric("normal_force_hf_rms_error").passed is False
    assert pc.metric("normal_force_hf_rms_error").value > 10  # ~ N's own RMS (tens of N)
    assert abs(pc.metric("normal_force_range_error").value) < 0.5  # the slow part hardly moves: hence the new metric
    same = M.compare_pair(case, ref, x).metric("normal_force_hf_rms_error")
    assert same.value == 0.0 and same.tolerance == pc.metric("normal_force_range_error").tolerance


def test_a_trajectory_on_the_grid_to_round_off_keeps_its_samples():
    t, q2, q2dot = cosine(t_end=1.0)
    tr = traj(t, q2, q2dot, phase=np.where(np.arange(t.size) % 100 < 50, "sliding", "rolling"))
    grid = t[0] + np.arange(t.size) * (t[1] - t[0]) * (1 + 1e-12)  # another construction of the same grid
    (g,) = M.on_grid([tr], grid)
    assert np.array_equal(g.q2, tr.q2) and np.array_equal(g.t, grid) and np.array_equal(g.phase, tr.phase)
