"""Exudyn adapters (engines/exudyn_adapter.py) on the paper case against the Coulomb reference.

Every tolerance comes from the studies of the former tests/benchmarks/bench_exudyn.py and of
bench_sensitivity.py (numbers in tests/benchmarks/README.md, section "Exudyn"); the derivation is
written next to it.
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
from comparisons.cli import main  # noqa: E402
from comparisons.units import load_case  # noqa: E402
from comparisons.metrics import compare_pair  # noqa: E402
import engines  # noqa: E402
from engines import exudyn_adapter  # noqa: E402
from engines.base import resolve_settings, sample_grid  # noqa: E402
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
    # 0.1 deg: the requirement.  The studies find at most 0.0022 deg over all 12 swing
    # ends for every step from 2.5e-5 to 4e-4 s, contact stiffness 30-10 000 m g / (R - r),
    # damping 0.1-2 of critical and friction zone 0.1-10 eps_roll (0.0004 / 0.0003 deg at the
    # defaults of that study; the default is now 0.01 eps_roll, the study's base row): the penalty contact and the regularization cost nothing visible in the
    # amplitude, so 0.1 deg holds with a factor of 45 and would flag a modelling error.
    tr, ref = runs[name]
    err = amplitude_errors(tr, ref)
    assert err.size >= 12  # 10 s = 12 full half swings of the 1.5 s pendulum
    assert np.max(np.abs(err)) < 0.1, np.round(err, 4)


@pytest.mark.slow
@pytest.mark.parametrize("name", ADAPTERS)
def test_journal_stays_in_contact(runs, name):
    # N > 0 at every step: the smallest N is 7.2-7.3 N within 4 ms of the release (the
    # reference's smallest, 8.0 N, is at the release), 29.1-29.3 N after 20 ms; at 0.1 of
    # critical damping that start-up transient makes N touch 0.
    # Depth N_max / k: N_max = 110 N (the chatter's peaks on the 68 N load at the bottom of the
    # first swing) gives 0.0016 clearances at k = 1000 N_peak / (R - r); 0.003 is twice that.
    tr, _ = runs[name]
    assert np.min(tr.normal_force) > 0.0 and np.all(tr.contact_fraction == 1.0)
    assert "contact_lost" not in tr.events
    depth = np.max(tr.normal_force) / tr.meta["aligned_parameters"]["contactStiffness"]
    assert depth < 0.003 * CASE.clearance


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
    # Few hundred Hz: the mean q1 frequency per sliding stretch is 241-244 Hz (reference 242-244).
    # The extremes over the stretches are at most 0.34 % from the reference's at the defaults
    # (0.8 % at the soft 100 m g / (R - r): the contact depth lengthens the q1 pendulum; 3.4 % at
    # 4e-4 s); 0.7 % is about twice the defaults' deviation.
    tr, ref = runs[name]
    f, f_ref = sliding_q1_frequencies(tr), sliding_q1_frequencies(ref)
    assert 100.0 < f.min() and f.max() < 1000.0
    assert abs(f.min() / f_ref.min() - 1) < 0.007 and abs(f.max() / f_ref.max() - 1) < 0.007, (f, f_ref)


@pytest.mark.slow
@pytest.mark.parametrize("name", ADAPTERS)
def test_sticking_ends_with_the_reference(runs, name):
    # The break-away (|F| reaching mu_s N) is where the models meet: the last rolling sample
    # near each swing end is at most 0.36 ms (exudyn) / 0.96 ms (stiction) from the reference's
    # at the defaults; 2 ms is about twice that.  The first one is not compared: where sticking
    # starts depends on the phase of the q1 oscillation as the slip creeps to zero, and differs
    # by up to 9 ms over the study.
    tr, ref = runs[name]
    ends, ref_ends = stick_bounds(tr)[:, 1], stick_bounds(ref)[:, 1]
    n = min(ends.size, ref_ends.size)
    assert n >= 12 and np.max(np.abs(ends[:n] - ref_ends[:n])) < 2e-3, np.round(1e3 * (ends[:n] - ref_ends[:n]), 2)


@pytest.mark.slow
@pytest.mark.parametrize("name", ADAPTERS)
def test_every_metric_passes(runs, name):
    # The expert setup against the reference on the aligned case over 10 s: every metric of
    # compare_pair within its tolerance (the contact metrics among them: no step without contact,
    # N above 4 f1 like the reference's).
    tr, ref = runs[name]
    found = compare_pair(ADAPTERS[name]().aligned_case(CASE), ref, tr).metrics
    assert not [m.name for m in found if m.passed is False]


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
    # E(0) - E(t) = -W + the normal damping's and the integrator's losses; measured 0.0002 %
    # of the 3.06 J lost in 10 s.  E from the paper's kinematics (|OO'| = R - r; the depth,
    # < 1e-7 m, moves m g delta < 5e-6 J); 1 % leaves a wide margin.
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
    # first and last rolling sample near each.  The bristle starts to stick 0.9-1.2 ms later
    # (it waits for the slip to change sign, the switch only for |slip| < v_reg; 0.2-0.9 ms
    # over 10 s with the earlier, soft contact) and breaks away 0.1-0.2 ms later (0.7 ms over
    # 10 s); 2 ms and 1.5 ms.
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
    # k = 1000 N_peak / (R - r): the weight sinks the journal (m g / N_peak) / 1000 clearances
    peak = CASE.weight * (1 + 2 * CASE.mass * CASE.arm_length**2 / CASE.pivot_inertia * (1 - math.cos(CASE.q2_initial)))
    assert peak == pytest.approx(68.25, abs=0.01)
    assert p["static_penetration_over_clearance"] == pytest.approx(1e-3 * CASE.weight / peak)


def test_settings_from_the_case_table_and_keywords():
    defaults = ExudynHollowSphere().default_settings(CASE)
    # v_reg: q2 creeps at ~v_reg / r, at most 0.1 deg over long-run's 19 s hold -> 0.018 eps_roll, a decade down
    assert defaults["dt"] == pytest.approx(1e-4) and defaults["friction_zone"] == pytest.approx(0.01 * CASE.eps_roll)
    assert 0.1 * math.radians(0.1) * CASE.journal_radius / 19 < defaults["friction_zone"] <= math.radians(0.1) * CASE.journal_radius / 19
    assert defaults["preset"] == "expert" and defaults["damping_ratio"] == 1.0
    case = CASE.with_values(engines={"exudyn": {"dt": 5e-5, "spectral_radius": 0.8}})
    tr = ExudynHollowSphere().simulate(case, 0.01, spectral_radius=0.7)
    assert tr.meta["settings"]["dt"] == 5e-5 and tr.meta["settings"]["spectral_radius"] == 0.7
    assert tr.meta["exudyn_steps"] >= 200


def test_damping_stays_critical_whatever_the_stiffness():
    engine = ExudynHollowSphere()
    for k, zeta in ((8.76e7, 1.0), (1e9, 0.5)):
        p = engine.aligned_parameters(CASE, resolve_settings(engine, CASE, {"contact_stiffness": k, "damping_ratio": zeta}))
        assert p["contactStiffness"] == k and p["contactDamping"] == pytest.approx(zeta * 2 * math.sqrt(k * CASE.mass))
    # the bristle check keeps its own spring, not the contact's
    stiction = ExudynStiction().default_settings(CASE)
    assert stiction["bristle_stiffness"] == pytest.approx(100 * CASE.weight / CASE.clearance)


def test_stock_preset_runs_and_is_recorded():
    # Exudyn's defaults where it has one; explicit settings override the preset
    engine = ExudynStiction()
    tr = engine.simulate(CASE, 0.05, preset="stock", spectral_radius=0.8)
    settings = tr.meta["settings"]
    assert settings["preset"] == "stock" and settings["friction_zone"] == 1e-3 and settings["damping_ratio"] == 0.0
    assert settings["discontinuous_ignore_max_iterations"] is True and settings["spectral_radius"] == 0.8
    assert settings["contact_stiffness"] == engine.default_settings(CASE)["contact_stiffness"]
    assert tr.meta["aligned_parameters"]["contactDamping"] == 0.0 and tr.meta["aligned_parameters"]["frictionProportionalZone"] == 1e-3


def test_unconverged_contact_iterations_are_not_accepted():
    # The paper case built from PAPER_SI, one coefficient, at the default stiffness: at the stick
    # entry near t = 3.097 s the friction state alternates from one contact iteration to the next
    # (error 37 and 4.3 N against the goal of 1 N); accepted after Exudyn's five iterations (its
    # default), the step kicks the journal off the wall (N = -5.6 N); refused, the step is taken
    # again shorter.  (A rare event that depends on the last bits: the case file's paper case,
    # 1 ulp apart in the weight, meets none in 15 s; found at friction_zone = eps_roll, the default
    # before it was derived from the hold tolerance, and pinned there.)
    case, engine = CASE.with_values(mu_static=CASE.mu_kinetic), ExudynHollowSphere()
    accepted = engine.simulate(case, 3.1, discontinuous_ignore_max_iterations=True, friction_zone=case.eps_roll)
    refused = engine.simulate(case, 3.1, friction_zone=case.eps_roll)
    assert [e for e in accepted.meta["events"] if e["kind"] == "contact_lost"][0]["t"] == pytest.approx(3.0973, abs=2e-4)
    assert np.min(refused.normal_force[refused.t > 0.02]) > 25.0


def test_stiction_switch_reads_its_own_data_node(monkeypatch):
    # The switch reads |v_t| from the contact's data node, not from an index of the system's data
    # coordinates: with one more NodeGenericData added before the contact's (as a second contact
    # would), the run is the same to the last bit (the system-wide index would read the gap).
    engine = ExudynStiction()
    alone = engine.simulate(CASE, 1.0)
    exu = exudyn_adapter._exudyn()[0]
    plain, data_node = exu.SystemContainer, exudyn_adapter._exudyn()[1].NodeGenericData

    class WithAnotherDataNode(plain):
        def AddSystem(self):
            mbs = super().AddSystem()
            mbs.AddNode(data_node(initialCoordinates=[-1.0], numberOfDataCoordinates=1))
            return mbs

    monkeypatch.setattr(exu, "SystemContainer", WithAnotherDataNode)
    other = engine.simulate(CASE, 1.0)
    assert np.any(alone.phase == "rolling")  # the first swing end (0.78 s) sticks
    assert np.array_equal(alone.q1, other.q1) and np.array_equal(alone.phase, other.phase)


def test_contact_fraction_counts_the_steps_ending_in_each_sample():
    grid = np.array([0.0, 1.0, 2.0, 3.0])
    # steps end at 0 (the initial record), 0.5, 1 (sample 1), 1.7, 2 (sample 2); 3 ends past the
    # sample at 3 so that nothing ends in (2, 3]: it takes the step spanning it
    t_steps = np.array([0.0, 0.5, 1.0, 1.7, 2.0, 3.5])
    contact = np.array([True, False, True, True, True, False])
    assert exudyn_adapter._contact_fraction(t_steps, contact, grid).tolist() == [1.0, 0.5, 1.0, 0.0]


def test_meta_grid_and_coarser_sampling():
    fine = ExudynStiction().simulate(CASE, 0.2)
    coarse = ExudynStiction().simulate(CASE, 0.2, sample_dt=1e-3)
    assert np.array_equal(fine.t, sample_grid(0.2, 1e-4)) and np.array_equal(coarse.t, sample_grid(0.2, 1e-3))
    assert np.allclose(coarse.q1, fine.q1[::10], rtol=0, atol=1e-12)  # the same steps, every 10th
    assert fine.meta["versions"]["exudyn"] == importlib.metadata.version("exudyn")
    assert fine.meta["versions"]["numpy"] == np.__version__
    assert fine.meta["stick_threshold"] == pytest.approx(0.01 * CASE.eps_roll) and fine.meta["alignment"] == ExudynStiction().alignment_notes(CASE)
    assert "stick spring" in ExudynStiction().simulate(CASE, 0.01, friction_model="bristle").meta["alignment"][0]


@pytest.mark.parametrize("engine, settings, field", [
    (ExudynHollowSphere(), {"dt": -1e-4}, "engines.exudyn.dt"),
    (ExudynHollowSphere(), {"dt": 3e-5}, "engines.exudyn.dt"),  # 1e-4 s is not a multiple
    (ExudynHollowSphere(), {"stiffness": 1e8}, "engines.exudyn.stiffness"),
    (ExudynHollowSphere(), {"spectral_radius": 1.5}, "engines.exudyn.spectral_radius"),
    (ExudynHollowSphere(), {"contact_stiffness": 1e5}, "engines.exudyn.contact_stiffness"),
    (ExudynHollowSphere(), {"contact_damping": 1e4}, "engines.exudyn.contact_damping"),
    (ExudynHollowSphere(), {"damping_ratio": -0.5}, "engines.exudyn.damping_ratio"),
    (ExudynHollowSphere(), {"discontinuous_ignore_max_iterations": "maybe"}, "engines.exudyn.discontinuous_ignore_max_iterations"),
    (ExudynStiction(), {"friction_model": "lugre"}, "engines.exudyn-stiction.friction_model"),
    (ExudynStiction(), {"preset": "tuned"}, "engines.exudyn-stiction.preset"),
])
def test_bad_settings_are_one_line_case_errors(engine, settings, field):
    with pytest.raises(CaseError) as info:
        engine.simulate(CASE, 0.01, **settings)
    assert info.value.field == field and "\n" not in str(info.value)


@pytest.mark.parametrize("setting, field", [
    ("exudyn.preset=foo", "engines.exudyn.preset"),
    ("exudyn-stiction.contact_stiffness=1e5 N/m", "engines.exudyn-stiction.contact_stiffness"),
    ("exudyn.damping_ratio=-1", "engines.exudyn.damping_ratio"),
])
def test_bad_settings_exit_2_with_one_line(setting, field, capsys):
    assert main(["simulate", setting.split(".", 1)[0], "--t-end", "0.01", "--set", setting]) == 2
    err = capsys.readouterr().err.strip()
    assert field in err and len(err.splitlines()) == 1 and "Traceback" not in err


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


def test_a_stuck_start_is_solved_as_rolling_and_the_bristle_holds_the_load():
    # static-hold needs |F|/N = tan q1 = 0.14: within mu_s = 0.15 the start is rolling, N(0) = m g cos q1
    # (the contact force vertical through B*); with one coefficient (0.13) it slides, N(0) = 43.49 N
    hold = load_case("static-hold")
    held = hold.weight * math.cos(hold.q1_initial)
    p = ExudynStiction().aligned_parameters(hold)
    assert p["initial_stuck"] == 1.0 and p["initial_normal_force"] == pytest.approx(held, rel=1e-12)
    assert p["initial_friction"] == pytest.approx(held * math.tan(hold.q1_initial), rel=1e-9)
    one = ExudynHollowSphere()
    q = one.aligned_parameters(one.aligned_case(hold))
    assert q["initial_stuck"] == 0.0 and q["initial_normal_force"] == pytest.approx(43.494, abs=1e-3)
    assert ExudynStiction().aligned_parameters(CASE)["initial_stuck"] == 0.0  # the paper case starts sliding
    # the bristle starts deflected by F0 / k_t: nothing moves (before: N 40.7-46.7 N in the first 5 ms)
    tr = ExudynStiction().simulate(hold, 0.2, friction_model="bristle")
    assert np.ptp(tr.normal_force) < 1e-6 * held and np.max(np.abs(tr.q2 - tr.q2[0])) < 1e-12
    assert not tr.meta["capabilities"]["regularized_friction"]


def test_the_switch_is_regularized_and_creeps_under_a_held_load():
    # the switch only steepens the regularized law: a load within mu_s N creeps (static-hold, 5 s: 0.06 deg
    # at the default v_reg; 0.38 deg at v_reg = eps_roll); the capabilities say so
    hold = load_case("static-hold")
    tr = ExudynStiction().simulate(hold, 1.0)
    assert tr.meta["capabilities"]["regularized_friction"] and tr.meta["capabilities"]["static_and_kinetic_friction"]
    assert math.degrees(np.max(np.abs(tr.q2 - tr.q2[0]))) > 0.01
