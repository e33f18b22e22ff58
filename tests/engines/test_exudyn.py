"""Exudyn adapters (engines/exudyn_adapter.py) on the paper case against the Coulomb reference.

Every tolerance comes from the study in tests/benchmarks/bench_exudyn.py (numbers in
tests/benchmarks/README.md, section "Exudyn"); the derivation is written next to it.
The 10 s runs are made once per module: each engine at its defaults, each against the
reference on its aligned case.
"""

from __future__ import annotations

import importlib.metadata
import math

import numpy as np
import pytest

pytest.importorskip("exudyn")

from analytic.case import PAPER_SI, Case  # noqa: E402
from analytic.errors import CaseError, SimulationError  # noqa: E402
import engines  # noqa: E402
from engines.base import sample_grid  # noqa: E402
from engines.exudyn_adapter import ExudynHollowSphere, ExudynStiction  # noqa: E402

from tests.engines.swing_metrics import amplitude_errors, runs_against_reference, sliding_q1_frequencies, sticking_at_swing_ends, swing_ends  # noqa: E402

CASE = Case(**PAPER_SI, name="paper")
T_END = 10.0
ADAPTERS = {"exudyn": ExudynHollowSphere, "exudyn-stiction": ExudynStiction}


def stick_bounds(tr, window: float = 0.02) -> np.ndarray:
    """(first, last) ``rolling`` sample within `window` s of each swing end (NaN where none)."""
    rolling = tr.t[tr.phase == "rolling"]
    out = []
    for te in swing_ends(tr)[0]:
        near = rolling[np.abs(rolling - te) <= window]
        out.append((near[0], near[-1]) if near.size else (math.nan, math.nan))
    return np.array(out).reshape(-1, 2)


@pytest.fixture(scope="module")
def runs():
    """(engine trajectory, reference on the engine's aligned case) per engine, 10 s."""
    return runs_against_reference({name: (cls(), {}) for name, cls in ADAPTERS.items()}, CASE, T_END)


def test_registered_names():
    for name, cls in ADAPTERS.items():
        assert engines.entry_points()[name].value == f"engines.exudyn_adapter:{cls.__name__}" and cls.name == name


@pytest.mark.slow
@pytest.mark.parametrize("name", ADAPTERS)
def test_swing_end_amplitudes_match_the_reference(runs, name):
    # 0.1 deg: the requirement.  The study finds at most 0.0022 deg over all 12 swing
    # ends for every step from 2.5e-5 to 4e-4 s, contact stiffness 30-1000 m g / (R - r),
    # damping 0.1-1 of critical and friction zone 0.3-3 eps_roll (0.0002 / 0.0005 deg at the
    # defaults): the penalty contact and the regularization cost nothing visible in the
    # amplitude, so 0.1 deg holds with a factor of 45 and would flag a modelling error.
    tr, ref = runs[name]
    err = amplitude_errors(tr, ref)
    assert err.size >= 12  # 10 s = 12 full half swings of the 1.5 s pendulum
    assert np.max(np.abs(err)) < 0.1, np.round(err, 4)


@pytest.mark.slow
@pytest.mark.parametrize("name", ADAPTERS)
def test_journal_stays_in_contact(runs, name):
    # N > 0 at every sample: the study's smallest N is 7.3-8.0 N at every step, within 4 ms of
    # the release (the reference's smallest, 8.0 N, is at the release; ~30 N after 20 ms); at
    # 0.1 of critical damping that start-up transient makes N touch 0.
    # Depth N_max / k: N_max = 105 N (2.4 m g; the reference's 109 N) gives 0.024 clearances
    # at k = 100 m g / (R - r), at every step; 0.05 is twice that.
    tr, _ = runs[name]
    assert np.min(tr.normal_force) > 0.0
    assert "contact_lost" not in tr.events
    depth = np.max(tr.normal_force) / tr.meta["aligned_parameters"]["contactStiffness"]
    assert depth < 0.05 * CASE.clearance


@pytest.mark.slow
@pytest.mark.parametrize("name", ADAPTERS)
def test_sticks_at_every_swing_end(runs, name):
    # A stick spell of at least 2 ms within 5 ms of each swing end (the window and the spell
    # length derived in swing_metrics.sticking_at_swing_ends).  Measured: spells of 7.6-13.8 ms
    # starting from 3.5 ms before to 1.5 ms after the swing end.
    tr, _ = runs[name]
    stuck = sticking_at_swing_ends(tr)
    assert stuck.size >= 12 and stuck.all(), stuck


@pytest.mark.slow
@pytest.mark.parametrize("name", ADAPTERS)
def test_q1_oscillates_like_the_reference_while_sliding(runs, name):
    # Few hundred Hz: the mean q1 frequency per sliding stretch is 240-243 Hz (reference 242-244).
    # The study puts the engines 0.8 % low at the default step (0.1 % at 10x the contact
    # stiffness: the contact depth lengthens the q1 pendulum), 1.3 % at 2e-4 s and 3.6 % at
    # 4e-4 s; 1.5 % is about twice the default's deviation.
    tr, ref = runs[name]
    f, f_ref = sliding_q1_frequencies(tr), sliding_q1_frequencies(ref)
    assert 100.0 < f.min() and f.max() < 1000.0
    assert abs(f.min() / f_ref.min() - 1) < 0.015 and abs(f.max() / f_ref.max() - 1) < 0.015, (f, f_ref)


@pytest.mark.slow
@pytest.mark.parametrize("name", ADAPTERS)
def test_sticking_ends_with_the_reference(runs, name):
    # The break-away (|F| reaching mu_s N) is where the models meet: the last rolling sample
    # near each swing end is at most 0.3 ms (exudyn) / 0.7 ms (stiction) from the reference's
    # at the defaults, 0.8 ms over the whole study; 1.5 ms is about twice that.  The first one
    # is not compared: where sticking starts depends on the phase of the q1 oscillation as the
    # slip creeps to zero, and differs by up to 9 ms over the study.
    tr, ref = runs[name]
    ends, ref_ends = stick_bounds(tr)[:, 1], stick_bounds(ref)[:, 1]
    n = min(ends.size, ref_ends.size)
    assert n >= 12 and np.max(np.abs(ends[:n] - ref_ends[:n])) < 1.5e-3, np.round(1e3 * (ends[:n] - ref_ends[:n]), 2)


@pytest.mark.slow
@pytest.mark.parametrize("name, mu_stick", [("exudyn", 0.13), ("exudyn-stiction", 0.15)])
def test_friction_reaches_its_coefficient(runs, name, mu_stick):
    # The regularized law gives |F| = mu N min(1, |slip| / v_reg), so |F| / N <= mu exactly
    # (1e-6 for round-off); with the switch the sticking samples go beyond mu_k (measured
    # 0.148 just before a break-away) and the sliding median is mu_k.
    tr, _ = runs[name]
    ratio = np.abs(tr.friction_torque) / (CASE.journal_radius * tr.normal_force)
    rolling = tr.phase == "rolling"
    assert np.max(ratio) <= mu_stick + 1e-6
    assert np.median(ratio[~rolling]) == pytest.approx(CASE.mu_kinetic, abs=1e-6)
    if mu_stick > CASE.mu_kinetic:
        assert np.max(ratio[rolling]) > 0.14


@pytest.mark.slow
@pytest.mark.parametrize("name", ADAPTERS)
def test_energy_lost_is_the_friction_work(runs, name):
    # E(0) - E(t) = -W + the normal damping's and the integrator's losses; measured 0.02 % of
    # the 3.06 J lost in 10 s.  E from the paper's kinematics (|OO'| = R - r; the depth,
    # < 1.3e-6 m, moves m g delta < 6e-5 J); 1 % leaves a factor of 50.
    tr, _ = runs[name]
    c, L, m = CASE.clearance, CASE.arm_length, CASE.mass
    vx = c * tr.q1dot * np.cos(tr.q1) + L * tr.q2dot * np.cos(tr.q2)
    vy = c * tr.q1dot * np.sin(tr.q1) + L * tr.q2dot * np.sin(tr.q2)
    energy = 0.5 * m * (vx**2 + vy**2) + 0.5 * CASE.centroidal_inertia * tr.q2dot**2 - CASE.weight * (c * np.cos(tr.q1) + L * np.cos(tr.q2))
    lost = energy[0] - energy[-1]
    assert lost > 1.0
    assert abs(lost + tr.friction_work[-1]) < 0.01 * lost


def test_stiction_switch_matches_the_bristle_check():
    # The two stiction models against each other at the first two swing ends (2.4 s): the
    # first and last rolling sample near each.  Over 10 s (12 swing ends) the study measures
    # the bristle 0.2-0.9 ms later in starting to stick (it waits for the slip to change sign,
    # the switch only for |slip| < v_reg) and at most 0.7 ms apart at the break-away;
    # 2 ms and 1.5 ms are about twice that.
    engine = ExudynStiction()
    switch = stick_bounds(engine.simulate(CASE, 2.4))
    bristle = stick_bounds(engine.simulate(CASE, 2.4, friction_model="bristle"))
    assert switch.shape == bristle.shape == (2, 2)  # the swing ends at 0.78 s and 1.55 s
    assert np.all(np.abs(switch[:, 0] - bristle[:, 0]) < 2e-3) and np.all(np.abs(switch[:, 1] - bristle[:, 1]) < 1.5e-3), (switch, bristle)


def test_alignment():
    hollow, stiction = ExudynHollowSphere(), ExudynStiction()
    assert not hollow.capabilities.static_and_kinetic_friction and stiction.capabilities.static_and_kinetic_friction
    assert hollow.aligned_case(CASE).mu_static == CASE.mu_kinetic
    penalty, one_mu = hollow.alignment_notes(CASE)
    assert "regularized" in penalty and "transition phase" in penalty and "dynamicFriction" in one_mu
    assert hollow.alignment_notes(CASE.with_values(mu_static=CASE.mu_kinetic)) == [penalty]
    assert stiction.aligned_case(CASE) == CASE
    assert stiction.alignment_notes(CASE) == [penalty, stiction.alignment_notes(CASE)[1]] and "one step" in stiction.alignment_notes(CASE)[1]
    bristle = stiction.alignment_notes(CASE, friction_model="bristle")
    assert len(bristle) == 1 and "stick spring" in bristle[0]
    p = stiction.aligned_parameters(CASE)
    assert (p["mu_static"], p["mu_kinetic"]) == (0.15, 0.13) and hollow.aligned_parameters(CASE)["mu_static"] == 0.13
    assert p["static_penetration_over_clearance"] == pytest.approx(0.01)


def test_settings_from_the_case_table_and_keywords():
    defaults = ExudynHollowSphere().default_settings(CASE)
    assert defaults["dt"] == pytest.approx(1e-4) and defaults["friction_zone"] == CASE.eps_roll
    case = CASE.with_values(engines={"exudyn": {"dt": 5e-5, "spectral_radius": 0.8}})
    tr = ExudynHollowSphere().simulate(case, 0.01, spectral_radius=0.7)
    assert tr.meta["settings"]["dt"] == 5e-5 and tr.meta["settings"]["spectral_radius"] == 0.7
    assert tr.meta["exudyn_steps"] >= 200


def test_meta_grid_and_coarser_sampling():
    fine = ExudynStiction().simulate(CASE, 0.2)
    coarse = ExudynStiction().simulate(CASE, 0.2, sample_dt=1e-3)
    assert np.array_equal(fine.t, sample_grid(0.2, 1e-4)) and np.array_equal(coarse.t, sample_grid(0.2, 1e-3))
    assert np.allclose(coarse.q1, fine.q1[::10], rtol=0, atol=1e-12)  # the same steps, every 10th
    assert fine.meta["versions"]["exudyn"] == importlib.metadata.version("exudyn")
    assert fine.meta["versions"]["numpy"] == np.__version__
    assert fine.meta["stick_threshold"] == CASE.eps_roll and fine.meta["alignment"] == ExudynStiction().alignment_notes(CASE)
    assert "stick spring" in ExudynStiction().simulate(CASE, 0.01, friction_model="bristle").meta["alignment"][0]


@pytest.mark.parametrize("engine, settings, field", [
    (ExudynHollowSphere(), {"dt": -1e-4}, "engines.exudyn.dt"),
    (ExudynHollowSphere(), {"dt": 3e-5}, "engines.exudyn.dt"),  # 1e-4 s is not a multiple
    (ExudynHollowSphere(), {"stiffness": 1e8}, "engines.exudyn.stiffness"),
    (ExudynHollowSphere(), {"spectral_radius": 1.5}, "engines.exudyn.spectral_radius"),
    (ExudynHollowSphere(), {"contact_stiffness": 1e5}, "engines.exudyn.contact_stiffness"),
    (ExudynStiction(), {"friction_model": "lugre"}, "engines.exudyn-stiction.friction_model"),
])
def test_bad_settings_are_one_line_case_errors(engine, settings, field):
    with pytest.raises(CaseError) as info:
        engine.simulate(CASE, 0.01, **settings)
    assert info.value.field == field and "\n" not in str(info.value)


def test_a_failed_run_is_a_one_line_simulation_error(capfd):
    with pytest.raises(SimulationError) as info:
        ExudynStiction().simulate(CASE, 0.1, friction_model="bristle", bristle_stiffness=1e16)
    assert str(info.value).startswith("exudyn-stiction: ") and "\n" not in str(info.value)
    assert capfd.readouterr() == ("", "")  # Exudyn's solver report is not printed


def test_quiet_no_files_and_progress(tmp_path, monkeypatch, capfd):
    monkeypatch.chdir(tmp_path)
    calls = []
    ExudynStiction().simulate(CASE, 0.05, progress=lambda t, t_end: calls.append((t, t_end)))
    assert list(tmp_path.iterdir()) == []
    assert capfd.readouterr() == ("", "")
    assert len(calls) >= 50 and calls[-1][0] == pytest.approx(0.05, abs=1e-3) and all(b == 0.05 for _, b in calls)
    assert all(math.isfinite(t) for t, _ in calls) and [t for t, _ in calls] == sorted(t for t, _ in calls)
