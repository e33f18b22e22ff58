"""The hybrid Coulomb reference (Eqs. 1-10): energy balance, symmetry, convergence,
mode consistency and the paper's qualitative claims."""

import numpy as np
import pytest

from analytic.equations import coulomb
from analytic.runners import coulomb as coulomb_run
from analytic.errors import CaseError, SimulationError


def energy_residual(case, tr):
    """(E(t) - E(0)) - W(t) + projection losses up to t, relative to the energy lost by t_end."""
    E = coulomb.mechanical_energy(case, tr.q1, tr.q2, tr.q1dot, tr.q2dot)
    removed = np.zeros(len(tr))
    for ev in tr.meta["events"]:
        if ev.get("energy_removed"):
            # a switch sample pair has the same t: the loss counts from the post-switch sample on
            idx = np.flatnonzero(tr.t == ev["t"])
            removed[idx[-1]:] += ev["energy_removed"]
    residual = (E - E[0]) - tr.friction_work + removed
    return residual / abs(E[0] - E[-1])


def test_energy_lost_equals_friction_work(paper, coulomb_15s):
    # DOP853 at rtol 1e-10 over ~7e4 steps: a global error of ~1e-8 relative is expected;
    # the bound is 1e-6 at every sample of the 15 s run.
    res = energy_residual(paper, coulomb_15s)
    assert np.max(np.abs(res)) < 1e-6
    # and the projection (leftover slip on entering rolling) is accounted separately and small
    lost = coulomb.mechanical_energy(paper, *[getattr(coulomb_15s, c)[[0, -1]] for c in ("q1", "q2", "q1dot", "q2dot")])
    assert 0 < coulomb_15s.meta["projection_energy_loss"] < 1e-4 * (lost[0] - lost[1])


def test_mirror_symmetry(paper):
    right = coulomb_run.simulate(paper, t_end=3.0)
    left = coulomb_run.simulate(paper.with_values(q2_initial=-paper.q2_initial), t_end=3.0)
    # the equations are odd in (q1, q2); sin is odd and cos even in floating point too,
    # so the mirrored run differs only by round-off amplified through the events
    assert left.t.shape == right.t.shape
    np.testing.assert_allclose(left.q2, -right.q2, atol=1e-9)
    np.testing.assert_allclose(left.q1, -right.q1, atol=1e-7)
    assert (left.phase == right.phase).all()


def test_converges_as_rtol_tightens(paper):
    runs = {rtol: coulomb_run.simulate(paper, t_end=3.0, rtol=rtol) for rtol in (1e-8, 1e-10, 1e-12)}
    best = runs[1e-12]
    err = {rtol: np.max(np.abs(runs[rtol].resample(best.t[::50]).q2 - best.resample(best.t[::50]).q2)) for rtol in (1e-8, 1e-10)}
    assert err[1e-10] < err[1e-8]
    # DOP853 is 8th order: the error should fall by well over 10x per 100x in rtol
    assert err[1e-10] < 1e-7
    ev = {r: np.array([e["t"] for e in runs[r].meta["events"]]) for r in runs}
    assert ev[1e-10].shape == ev[1e-12].shape
    assert np.max(np.abs(ev[1e-10] - ev[1e-12])) < 1e-7


def test_modes_are_consistent(paper, coulomb_15s):
    tr = coulomb_15s
    c, r = paper.clearance, paper.journal_radius
    rolling = tr.phase == "rolling"
    # rolling: slip is a linear invariant of Eq. 6, kept exactly by Runge-Kutta
    assert np.max(np.abs(tr.slip[rolling])) < 1e-12
    assert np.allclose(tr.slip, c * tr.q1dot + r * tr.q2dot)
    # transition: |slip| <= eps2; sliding: |slip| >= eps1 (equal at the switch samples)
    assert np.max(np.abs(tr.slip[tr.phase == "transition"])) <= paper.eps_slip * (1 + 1e-6)
    assert np.min(np.abs(tr.slip[tr.phase == "sliding"])) >= paper.eps_roll * (1 - 1e-6)
    # rolling: the friction needed stays within the static limit (Eq. 8)
    p = coulomb.params(paper)
    for i in np.flatnonzero(rolling)[::7]:
        _, N, F = coulomb.rolling_accel(tr.q1[i], tr.q2[i], tr.q2dot[i], p)
        assert abs(F) <= paper.mu_static * N * (1 + 1e-9)
    # sliding friction opposes the slip: friction power is never positive
    assert np.all(np.diff(tr.friction_work) <= 1e-12)
    assert (tr.normal_force > 0).all()


def test_time_grid_and_switch_samples(coulomb_15s):
    tr = coulomb_15s
    assert np.all(np.diff(tr.t) >= 0)
    dup = np.flatnonzero(np.diff(tr.t) == 0)
    assert len(dup) == sum(1 for e in tr.meta["events"] if e["kind"] in ("rolling_entry", "rolling_end", "sliding_start"))
    uniform = tr.t[np.concatenate([[True], np.diff(tr.t) > 0])]
    assert len(uniform) >= 150_001


def test_paper_claims(paper, coulomb_15s):
    tr = coulomb_15s
    # "the contact angle q1 changes at a high frequency": a few hundred Hz while sliding
    sel = (tr.t > 0.2) & (tr.t < 0.6) & (tr.phase == "sliding")
    crossings = np.count_nonzero(np.diff(np.sign(tr.q1dot[sel])) != 0)
    freq = crossings / 2 / (tr.t[sel][-1] - tr.t[sel][0])
    assert 150 < freq < 500
    # "sticking ... at the end of each swing" and "rolling occurs briefly": a rolling phase near
    # every reversal of q2 (swing end), each shorter than 5 % of a swing
    ends = tr.t[np.flatnonzero(np.diff(np.sign(tr.q2dot)) != 0)]
    ends = ends[np.concatenate([[True], np.diff(ends) > 0.2])][1:]
    rolls = [(a, b) for ph, a, b in tr.phase_intervals() if ph == "rolling"]
    for t_end in ends:
        assert any(a - 0.05 < t_end < b + 0.05 for a, b in rolls), f"no rolling near the swing end at {t_end:.3f} s"
    assert max(b - a for a, b in rolls) < 0.05 * 0.77
    # "characteristic of ... dissipative forces": swing-end amplitudes fall monotonically
    amp = np.abs(tr.q2[np.flatnonzero(np.diff(np.sign(tr.q2dot)) != 0)])
    amp = amp[np.concatenate([[True], np.diff(tr.t[np.flatnonzero(np.diff(np.sign(tr.q2dot)) != 0)]) > 0.2])]
    assert np.all(np.diff(amp) < 0)


def test_eps_limit_runs_and_agrees(paper):
    exact = coulomb_run.simulate(paper, t_end=3.0, eps_limit=True)
    default = coulomb_run.simulate(paper, t_end=3.0)
    assert exact.meta["projection_energy_loss"] == 0.0
    assert "transition" not in set(exact.phase)
    # eps1, eps2 ~ 1e-4 m/s against slip speeds ~0.1 m/s: the gross motion barely changes
    assert np.max(np.abs(exact.resample(default.t[::100]).q2 - default.resample(default.t[::100]).q2)) < np.radians(0.05)


def test_starts_sliding_when_moving(paper):
    tr = coulomb_run.simulate(paper.with_values(q2dot_initial=1.0), t_end=0.01)
    assert tr.phase[0] == "sliding"


def test_starts_rolling_when_friction_holds(paper):
    # at rest near the bottom the friction needed is small: rolling from t = 0
    tr = coulomb_run.simulate(paper.with_values(q2_initial=np.radians(2.0)), t_end=0.01)
    assert tr.phase[0] == "rolling"


def test_contact_loss_is_reported_not_integrated_through(paper):
    # swung up past the horizontal with little speed left, the journal leaves the bearing
    # surface: N = 0 is an event, and the run stops there with status 1
    tr = coulomb_run.simulate(paper.with_values(q2_initial=0.0, q2dot_initial=6.4), t_end=2.0)
    assert tr.meta["status"] == 1 and "contact lost" in tr.meta["message"]
    assert tr.normal_force[-1] == pytest.approx(0.0, abs=1e-6 * paper.weight)
    assert tr.t[-1] < 2.0
    with pytest.raises(SimulationError, match="no contact at the initial state"):
        coulomb_run.simulate(paper.with_values(q2_initial=np.radians(170.0), q1_initial=np.radians(170.0)), t_end=1.0)


@pytest.mark.parametrize("values, t_loss, entered", [
    # the leftover-slip projection on entering rolling turns N = +0.0012 N into -0.0015 N
    (dict(journal_radius=0.0390208, bearing_radius=0.0481647, arm_length=0.7726897, weight=209.96428, centroidal_inertia=0.3026273,
          mu_kinetic=0.0114845, mu_static=0.0916962, eps_roll=0.000252, eps_slip=0.0018336, q2_initial=-1.0277179,
          q2dot_initial=0.0525292, q1_initial=-0.2150798, q1dot_initial=4.7482225), 0.06517, "transition"),
    # rolling ends with N = +4.85 N, but the transition's N is negative for either friction direction
    (dict(journal_radius=0.0260740, bearing_radius=0.0274162, arm_length=0.6726491, weight=12.848813, centroidal_inertia=0.0258559,
          mu_kinetic=0.5896538, mu_static=0.6106534, q2_initial=1.3767213), 0.08777, "transition"),
])
def test_contact_loss_on_entering_a_mode_stops_the_run(paper, values, t_loss, entered):
    # an event function that starts beyond its zero never fires, so each mode's N is checked as
    # it starts; found by a stress test (the runs went on with N < 0 and ended with status 0)
    tr = coulomb_run.simulate(paper.with_values(**values), t_end=1.0)
    assert tr.meta["status"] == 1 and f"on entering {entered}" in tr.meta["message"]
    assert tr.t[-1] == pytest.approx(t_loss, abs=1e-4) and tr.normal_force[-1] <= 0 < tr.normal_force[-3]


def test_painleve_paradox_is_reported_not_integrated_through(paper):
    # mu_k = 0.375 with a light J: the sliding equations are singular where
    # J + m L^2 sin^2 d - mu_k m L |sin d (L cos d - r)| = 0 (EQUATIONS.md, choice 7).  Both
    # cases were found by the property test, which saw "no contact" (N = -1789 N) and a
    # step-size failure before the reference checked for it.
    IN, LBF = 0.0254, 4.4482216152605
    rough = dict(bearing_radius=1.25 * IN, mu_kinetic=0.375, mu_static=0.375)
    light = paper.with_values(arm_length=14 * IN, centroidal_inertia=0.125 * LBF * IN, **rough)
    with pytest.raises(SimulationError, match="Painleve.*initial state"):  # singular at d = 6 deg
        coulomb_run.simulate(light.with_values(q2_initial=np.radians(6.0), q2dot_initial=1.0), t_end=1.0)
    heavy = paper.with_values(arm_length=20 * IN, weight=24 * LBF, centroidal_inertia=0.1 * LBF * IN, **rough)
    tr = coulomb_run.simulate(heavy.with_values(q2_initial=np.radians(49.0), q2dot_initial=2.0), t_end=1.0)
    assert tr.meta["status"] == 2 and "Painleve" in tr.meta["message"] and tr.meta["events"][-1]["kind"] == "painleve"
    assert 0.02 < tr.t[-1] < 0.03 and np.all(np.isfinite(tr.q2)) and np.all(tr.normal_force > 0)
    p = np.concatenate([coulomb.params(heavy), [0.0] * 4])
    ratio = coulomb.painleve_ratio(tr.q1[-1], tr.q2[-1], -np.sign(tr.slip[-1]), p)
    assert tr.phase[-1] == "sliding" and ratio == pytest.approx(coulomb.PAINLEVE_MARGIN, abs=1e-8)
    # the paper's pendulum is far from it at every d, for either friction direction
    d = np.linspace(-np.pi, np.pi, 3601)
    p = np.concatenate([coulomb.params(paper), [0.0] * 4])
    assert min(coulomb.painleve_ratio(0.0, x, s, p) for x in d for s in (-1.0, 1.0)) > 0.78  # 0.790 at its least


@pytest.mark.slow
def test_brief_rolling_entries_are_found_on_a_long_run(paper):
    # after ~30 s the paper's pendulum sticks and slips every chatter cycle; a slip that dips
    # below eps1 and back within one solver step (~1.7e-4 s) is found by the sub-step checks
    # at the default event_resolution (3e-5 s) as at 1e-5 s: the same events, the same end state
    # (at 1e-4 s, 40 of 10 082 events were missed and q2(60 s) was 1.7e-5 rad off)
    default = coulomb_run.simulate(paper, t_end=60.0, sample_dt=None)
    fine = coulomb_run.simulate(paper, t_end=60.0, sample_dt=None, event_resolution=1e-5)
    assert len(default.meta["events"]) == len(fine.meta["events"]) > 10_000
    assert abs(default.q2[-1] - fine.q2[-1]) < 1e-9


def test_zeno_guard(paper):
    with pytest.raises(SimulationError, match="max_events"):
        coulomb_run.simulate(paper, t_end=3.0, max_events=5)


@pytest.mark.parametrize("kw", [{"rtol": 0.0}, {"rtol": 2.0}, {"t_end": -1.0}, {"sample_dt": 0.0}])
def test_bad_options(paper, kw):
    with pytest.raises(CaseError):
        coulomb_run.simulate(paper, **{"t_end": 1.0, **kw})


@pytest.mark.parametrize("t_end", [0.2, 40.0])  # 40 s outgrows the first output buffer (1e5 points) twice
def test_solver_points_output(paper, t_end):
    tr = coulomb_run.simulate(paper, t_end=t_end, sample_dt=None)
    assert np.all(np.diff(tr.t) >= 0) and tr.t[-1] == t_end
    # every accepted step, the start, and the post-switch state of every switch
    switches = sum(e["kind"] in ("rolling_entry", "rolling_end", "sliding_start") for e in tr.meta["events"])
    assert len(tr) == tr.meta["solver"]["n_steps"] + switches + 1
