"""pymunk adapters (engines/pymunk_adapter.py) on the paper case against the Coulomb reference.

Every tolerance comes from the studies of the former tests/benchmarks/bench_pymunk.py and of
bench_sensitivity.py (numbers in tests/benchmarks/README.md, section "pymunk"); the derivation
is written next to it.  The 10 s runs are made once per module: the ring at its defaults, the
tangent engine at its defaults and pymunk-stiction (the tangent with Chipmunk's static/kinetic switch).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("pymunk")

from analytic.runners import coulomb as coulomb_run  # noqa: E402
from analytic.case import PAPER_SI, Case  # noqa: E402
from analytic.errors import CaseError, SimulationError  # noqa: E402
from comparisons.cli import main  # noqa: E402
from comparisons.metrics import compare_pair  # noqa: E402
from comparisons.units import load_case  # noqa: E402
import engines  # noqa: E402
from engines.base import resolve_settings  # noqa: E402
from engines.pymunk_adapter import PymunkRing, PymunkStiction, PymunkTangent  # noqa: E402

from tests.engines.swing_metrics import amplitude_errors, runs_against_reference, slow_q1_error, sliding_q1_frequencies, sticking_at_swing_ends  # noqa: E402

CASE = Case(**PAPER_SI, name="paper")
T_END = 10.0
RUNS = {
    "ring": (PymunkRing, {}),
    "tangent": (PymunkTangent, {}),
    "tangent-switch": (PymunkStiction, {}),  # pymunk-stiction: the tangent with the switch on
}


@pytest.fixture(scope="module")
def runs():
    """(engine trajectory, reference on the engine's aligned case) per run, 10 s."""
    return runs_against_reference({key: (cls(), overrides) for key, (cls, overrides) in RUNS.items()}, CASE, T_END)


def metrics(engine, tr, ref, **overrides):
    """{name: Metric} of `tr` against `ref`, the reference on the engine's aligned case."""
    return {m.name: m for m in compare_pair(engine.aligned_case(CASE, **overrides), ref, tr).metrics}


def reference(t_end, **overrides):
    return coulomb_run.simulate(PymunkTangent().aligned_case(CASE, **overrides), t_end)


@pytest.mark.parametrize("key", RUNS)
def test_swing_end_amplitudes_match_the_reference(runs, key):
    # 0.1 deg: the requirement.  The ring's contact (elasticity 0) removes each step the
    # approach velocity of the turning normal, a loss first order in dt that grows linearly in
    # time: 0.052 deg at the 12th swing end at dt = 1e-4 s (the same for 64 <= N <= 1024), 0.114
    # deg at 2e-4 s.  The tangent's elasticity 1 - dt / T1 keeps (1 - e) / (1 + e) = dt / (2 T1)
    # of that loss: 0.0003 deg (0.0007 with the switch).  So 0.1 deg holds with a factor 1.9
    # for the ring and 150 for the tangent engine.
    tr, ref = runs[key]
    err = amplitude_errors(tr, ref)
    assert err.size >= 12  # 10 s = 12 full half swings of the 1.5 s pendulum
    assert np.max(np.abs(err)) < 0.1, np.round(err, 4)


@pytest.mark.parametrize("key", RUNS)
def test_journal_stays_in_contact(runs, key):
    # Depth |OO'| - (R - r) at elasticity 0 (the ring): the slop (1e-3 of the clearance) plus
    # the drift of a step, L w^2 dt^2 / 2 (O' moves on an arc about B* while the contact holds
    # its velocity along the tangent), of which collision_bias removes 5 % per step: at most
    # slop + L w_max^2 dt^2 / (2 * 0.05) = (0.001 + 0.011) clearance for w_max = 3.3 rad/s
    # (measured 0.0120).  The tangent's elastic contact acts on the mean of the velocities
    # before and after the step, so there is no drift: 0.0009-0.0018 measured.  Allowed: 2.5 %
    # of the clearance.  The least depth is >= 0 while the journal touches the wall (a ring
    # side's middle is at R - r), and every step has contact.
    tr, _ = runs[key]
    contact = tr.meta["contact"]
    assert 0 < contact["min_penetration"] and contact["max_penetration"] < 0.025 * CASE.clearance
    assert contact["samples_without_contact"] == 0 and np.all(tr.contact_fraction == 1)
    assert np.all(tr.normal_force > 0)


@pytest.mark.parametrize("key", RUNS)
def test_sticks_at_every_swing_end(runs, key):
    # A stick spell of at least 2 ms within 5 ms of each of the 12 swing ends (the window and
    # the spell length derived in swing_metrics.sticking_at_swing_ends).  Measured: spells of
    # 8.9-10.3 ms starting within 0.2 ms of the swing end (tangent, with or without switch),
    # 4.3-5.0 ms starting 0-0.8 ms after it (ring: it sticks, but half as long).
    tr, _ = runs[key]
    sticking = sticking_at_swing_ends(tr)
    assert sticking.size >= 12 and sticking.all(), sticking


def test_tangent_q1_chatters_at_a_few_hundred_hz(runs):
    # "A few hundred Hz": within a factor 2 of the small oscillation of q1 under the weight,
    # f1 = sqrt(g (m L^2 + J) / ((R - r) J)) / 2 pi = 235 Hz (the reference: 242-244 Hz; the
    # tangent engine 242-245 Hz, with or without the switch).
    f1 = math.sqrt(CASE.gravity * CASE.pivot_inertia / (CASE.clearance * CASE.centroidal_inertia)) / (2 * math.pi)
    for key in ("tangent", "tangent-switch"):
        freq = sliding_q1_frequencies(runs[key][0])
        assert freq.size >= 12 and np.all((freq > f1 / 2) & (freq < 2 * f1)), (key, np.round(freq))


@pytest.mark.xfail(strict=True, reason="the ring damps the q1 chatter: the journal overlaps every side within "
                   "+-sqrt(2 depth / (R - r)) of the contact and the solver stops its motion into the sides ahead")
def test_ring_q1_chatters_at_a_few_hundred_hz(runs):
    f1 = math.sqrt(CASE.gravity * CASE.pivot_inertia / (CASE.clearance * CASE.centroidal_inertia)) / (2 * math.pi)
    freq = sliding_q1_frequencies(runs["ring"][0])
    assert np.all((freq > f1 / 2) & (freq < 2 * f1)), np.round(freq)


@pytest.mark.parametrize("key, tol", [("tangent", 0.13), ("ring", 3.0)])
def test_q1_follows_the_reference(runs, key, tol):
    # q1 averaged over 20 ms (the chatter removed), RMS against the reference: 0.042 deg for
    # the tangent engine, 1.5 deg for the ring (its sides drag the journal, see above);
    # allowed 3x and 2x.  Also checks the sign convention of q1.
    tr, ref = runs[key]
    assert slow_q1_error(tr, ref) < tol


@pytest.mark.parametrize("key", ["tangent", "tangent-switch"])
def test_tangent_passes_every_metric_and_keeps_the_chatter(runs, key):
    # The expert contact (elasticity 1 - dt / T1) over 10 s against the reference on the aligned
    # case: every metric within its tolerance (compare_pair's), the chatter among them, measured
    # -3.0 % (+1.4 % with the switch) against the 50 % tolerance.  At elasticity 0, pymunk's
    # default and this engine's before, it is -55 % over 15 s (-53 % over the first second).
    tr, ref = runs[key]
    engine, overrides = PymunkTangent(), RUNS[key][1]
    found = metrics(engine, tr, ref, **overrides)
    assert found["q1_fast_amplitude_error"].passed, found["q1_fast_amplitude_error"]
    assert not [m.name for m in found.values() if m.passed is False]


@pytest.mark.parametrize("elasticity, fails", [(0.0, "q1_fast_amplitude_error"), (1.0, "normal_force_hf_rms_error")])
def test_elasticity_decides_the_chatter_and_the_impulse_ripple(elasticity, fails):
    # Over 1 s, where the default (1 - dt / T1 = 0.976) passes both: elasticity 0 removes the
    # turning normal's approach velocity every step (chatter -53 %, tolerance 50 %); at 1 the
    # period-2 mode of the normal impulse is undamped and grows (N above 4 f1: +0.25 N RMS over
    # the reference's after 1 s, 5.7 N by 15 s; tolerance 0.1 N, measured -0.003 N at the default).
    engine, ref = PymunkTangent(), reference(1.0)
    default = metrics(engine, engine.simulate(CASE, 1.0), ref)
    changed = metrics(engine, engine.simulate(CASE, 1.0, elasticity=elasticity), ref)
    assert default["q1_fast_amplitude_error"].passed and default["normal_force_hf_rms_error"].passed
    assert changed[fails].passed is False, changed[fails]


def test_normal_force_is_read_over_the_sample():
    # dt = 5e-5 s, two steps per sample, at elasticity 1, where the normal impulse alternates
    # from step to step (at the derived elasticity the alternation decays and both read-outs
    # agree).  The impulse over the sample gives the slow N's range 0.019 N from the reference's;
    # the last step alone 0.150 N, beyond the 0.1 N tolerance (1 s; 15 s: 0.033 / 0.175 N).
    engine, ref = PymunkTangent(), reference(1.0)
    found = {readout: metrics(engine, engine.simulate(CASE, 1.0, dt=5e-5, elasticity=1.0, normal_readout=readout), ref)
             for readout in ("sample", "last")}
    assert found["sample"]["normal_force_range_error"].passed
    assert found["last"]["normal_force_range_error"].passed is False


def test_contact_fraction_shows_a_bounce_within_a_sample():
    # With no slop the elastic contact is found only in some steps (Chipmunk needs a resting
    # overlap to find it every step): at dt = 5e-5 s, two steps per sample, the fraction takes
    # 0, 0.5 and 1, a bounce inside a sample included; the meta counts the samples below 1.
    tr = PymunkTangent().simulate(CASE, 0.5, dt=5e-5, collision_slop=0.0)
    fraction = tr.contact_fraction
    assert set(np.unique(fraction)) == {0.0, 0.5, 1.0}
    assert tr.meta["contact"]["samples_without_contact"] == np.count_nonzero(fraction < 1)
    assert PymunkTangent().simulate(CASE, 0.1, dt=5e-5).contact_fraction.min() == 1.0


def test_derived_defaults_follow_the_step_unless_given():
    tangent, ring = PymunkTangent(), PymunkRing()
    period = 2 * math.pi * math.sqrt(CASE.clearance * CASE.centroidal_inertia / (CASE.pivot_inertia * CASE.gravity))
    default = resolve_settings(tangent, CASE)
    assert default["elasticity"] == pytest.approx(1 - 1e-4 / period) == pytest.approx(0.9764, abs=1e-4)
    fine = resolve_settings(tangent, CASE, {"dt": 5e-5})
    assert fine["elasticity"] == pytest.approx(1 - 5e-5 / period) and fine["stick_speed"] == pytest.approx(1e-3 * CASE.gravity * 5e-5)
    assert resolve_settings(tangent, CASE, {"dt": 5e-5, "elasticity": 0.9})["elasticity"] == 0.9
    from_table = CASE.with_values(engines={"pymunk-tangent": {"elasticity": 0.5}})
    assert resolve_settings(tangent, from_table, {"dt": 5e-5})["elasticity"] == 0.5
    assert resolve_settings(tangent, CASE, {"dt": 5e-5, "preset": "stock"})["elasticity"] == 0.0  # Chipmunk's, fixed
    assert resolve_settings(ring, CASE, {"dt": 5e-5})["elasticity"] == 0.0


def test_collision_bias_time():
    # tau reproduces the former default, 5 % per step at 1e-4 s, bit for bit; 0 is all of the
    # overlap every step; stock is Chipmunk's pow(1 - 0.1, 60)
    tangent = PymunkTangent()
    assert tangent.aligned_parameters(CASE)["collision_bias"] == math.exp(math.log1p(-0.05) / 1e-4)
    assert tangent.aligned_parameters(CASE, resolve_settings(tangent, CASE, {"collision_bias_time": 0.0}))["collision_bias"] == 0.0
    assert tangent.aligned_parameters(CASE, resolve_settings(tangent, CASE, {"preset": "stock"}))["collision_bias"] == pytest.approx(0.9**60)


def test_stock_preset_runs_and_is_recorded():
    # Chipmunk's defaults in SI metres: a slop of 0.1 m (1970 clearances, a pixel-scale default) lets
    # the journal sink through the bore, which the contact-loss guard reports (at 0.388 s) and names
    # as the unit-scale effect it is; explicit settings override the preset, and the run records it
    # with every setting
    with pytest.raises(SimulationError, match="through the bore.*t = 0.38.*1.97e\\+03 clearances.*pixel scale"):
        PymunkTangent().simulate(CASE, 0.5, preset="stock")
    tr = PymunkRing().simulate(CASE, 0.01, preset="stock", collision_slop=1e-3 * CASE.clearance)
    settings = tr.meta["settings"]
    assert settings["preset"] == "stock" and settings["collision_slop"] == 1e-3 * CASE.clearance
    assert settings["elasticity"] == 0.0 and settings["collision_bias_time"] == pytest.approx(0.158, abs=1e-3)
    assert any("elasticity 0" in note for note in tr.meta["alignment"])


def test_static_kinetic_switch_holds_what_mu_kinetic_cannot():
    # At rest with the centre of gravity vertically below the contact point C (L sin q2 =
    # r sin q1), the contact force is the weight and |F| / N = tan q1.  At tan q1 = 0.14,
    # between mu_k = 0.13 and mu_s = 0.15, the reference sticks (Eq. 8) and stays put; so must
    # the engine with the switch, and without it (mu_k also while stuck) the journal slides.
    # Held: a stuck rigid contact keeps |slip| below 1e-8 m/s, which moves q1 by at most
    # 1e-8 m/s x 0.5 s / (R - r) = 1e-4 rad = 0.006 deg; allowed 0.01 deg.  Sliding: the
    # journal must leave by 10x that (measured: held 7e-6 deg, slid 1.07 deg in 0.5 s).
    q1 = math.atan(0.14)
    at_rest = CASE.with_values(q1_initial=q1, q2_initial=math.asin(CASE.journal_radius * math.sin(q1) / CASE.arm_length))
    ref = coulomb_run.simulate(at_rest, 0.5)
    assert set(ref.phase) == {"rolling"} and np.ptp(ref.q1) < 1e-9
    held = PymunkTangent().simulate(at_rest, 0.5, static_kinetic_switch=True)
    assert np.all(held.phase == "rolling") and np.degrees(np.max(np.abs(held.q1 - q1))) < 0.01
    slid = PymunkTangent().simulate(at_rest, 0.5)
    assert np.mean(slid.phase == "sliding") > 0.5 and np.degrees(np.max(np.abs(slid.q1 - q1))) > 0.1


def test_mirror_image():
    # Mirroring x -> -x maps every floating-point operation of the tangent engine onto its
    # mirror; measured |q + q_mirror| <= 5e-11 rad over 2 s.
    engine = PymunkTangent()
    a = engine.simulate(CASE, 2.0)
    b = engine.simulate(CASE.with_values(q2_initial=-CASE.q2_initial), 2.0)
    assert a.q2[0] > 0 and np.max(np.abs(a.q2 + b.q2)) < 1e-8 and np.max(np.abs(a.q1 + b.q1)) < 1e-8
    assert np.allclose(a.normal_force, b.normal_force, rtol=1e-6)
    assert np.array_equal(a.phase, b.phase)


def test_initial_state_and_conventions():
    tr = PymunkTangent().simulate(CASE, 0.05)
    assert tr.q2[0] == pytest.approx(CASE.q2_initial) and abs(tr.q1[0]) < 1e-12
    assert tr.q2[-1] < tr.q2[0]  # released at +45 deg, the pendulum swings back towards 0
    # At rest the contact carries the pendulum: N(0) is the first step's (Eq. 4 gives 8.01 N).
    assert tr.normal_force[0] == pytest.approx(8.0085, rel=1e-3)
    # Initial rates, rolling (slip = 0): read back as given.
    q2dot = 0.5
    rolling = CASE.with_values(q2dot_initial=q2dot, q1dot_initial=-CASE.journal_radius * q2dot / CASE.clearance)
    tr = PymunkTangent().simulate(rolling, 1e-4, sample_dt=1e-4)
    assert tr.q2dot[0] == pytest.approx(q2dot) and tr.q1dot[0] == pytest.approx(rolling.q1dot_initial, rel=2e-3)
    assert abs(tr.slip[0]) < 1e-9 and tr.phase[0] == "rolling"


def test_alignment():
    ring, tangent = PymunkRing(), PymunkTangent()
    assert ring.aligned_case(CASE).mu_static == CASE.mu_kinetic
    assert tangent.aligned_case(CASE).mu_static == CASE.mu_kinetic
    assert tangent.aligned_case(CASE, static_kinetic_switch=True) is CASE
    switched = CASE.with_values(engines={"pymunk-tangent": {"static_kinetic_switch": True}})
    assert tangent.aligned_case(switched) is switched
    assert any("mu_static" in note for note in ring.alignment_notes(CASE))
    assert any("71 straight sides" in note for note in ring.alignment_notes(CASE))
    assert any("switch" in note for note in tangent.alignment_notes(switched))
    assert not tangent.capabilities.static_and_kinetic_friction and tangent.capabilities.exact_bore_geometry
    assert not ring.capabilities.exact_bore_geometry


def test_settings_and_meta():
    for key, cls in (("pymunk-ring", PymunkRing), ("pymunk-tangent", PymunkTangent)):
        assert engines.entry_points()[key].value == f"engines.pymunk_adapter:{cls.__name__}" and cls.name == key
        defaults = cls().default_settings(CASE)
        assert defaults["dt"] == pytest.approx(1e-4)
    assert PymunkRing().default_settings(CASE)["segments"] == 71
    # a wide clearance: the sagitta rule asks for 7 sides (R = 1.3 r), the ring takes its least, 8
    assert PymunkRing().default_settings(CASE.with_values(bearing_radius=1.3 * CASE.journal_radius))["segments"] == 8
    tr = PymunkRing().simulate(CASE, 0.01, segments=32, iterations=5)
    assert tr.meta["settings"]["segments"] == 32 and tr.meta["versions"].keys() == {"bearing-crosscheck", "pymunk", "chipmunk", "numpy", "python"}
    assert tr.meta["aligned_parameters"]["collision_slop"] == pytest.approx(1e-3 * CASE.clearance)
    assert tr.meta["stick_threshold"] == tr.meta["settings"]["stick_speed"] == pytest.approx(1e-3 * CASE.gravity * 1e-4)
    assert tr.meta["settings"]["preset"] == "expert" and tr.meta["settings"]["normal_readout"] == "sample"
    assert "32-gon" in tr.meta["alignment"][-1]  # the notes follow the settings of the run
    # the capabilities recorded are those of the run: both coefficients with the switch on
    off, on = (PymunkTangent().simulate(CASE, 0.01, static_kinetic_switch=s).meta for s in (False, True))
    assert not off["capabilities"]["static_and_kinetic_friction"] and on["capabilities"]["static_and_kinetic_friction"]
    assert any("mu_static = 0.15 is not represented" in n for n in off["alignment"])
    assert any("switch" in n for n in on["alignment"]) and not any("not represented" in n for n in on["alignment"])
    assert "elasticity 0.976" in off["alignment"][-1] and "0.21 ms" in off["alignment"][-1]
    assert off["aligned_parameters"]["journal_elasticity"] == off["settings"]["elasticity"]


@pytest.mark.parametrize(
    "cls, overrides, field",
    [
        (PymunkTangent, {"elasticity": 1.5}, "engines.pymunk-tangent.elasticity"),
        (PymunkRing, {"elasticity": -0.1}, "engines.pymunk-ring.elasticity"),
        (PymunkTangent, {"collision_bias_time": 1e-3}, "engines.pymunk-tangent.collision_bias_time"),
        (PymunkTangent, {"collision_bias": 0.5}, "engines.pymunk-tangent.collision_bias"),
        (PymunkTangent, {"collision_slop": -1e-8}, "engines.pymunk-tangent.collision_slop"),
        (PymunkTangent, {"normal_readout": "foo"}, "engines.pymunk-tangent.normal_readout"),
        (PymunkRing, {"preset": "foo"}, "engines.pymunk-ring.preset"),
        (PymunkTangent, {"dt": "fast"}, "engines.pymunk-tangent.dt"),
        (PymunkTangent, {"dt": 0.0}, "engines.pymunk-tangent.dt"),
        (PymunkTangent, {"iterations": 0}, "engines.pymunk-tangent.iterations"),
        (PymunkTangent, {"static_kinetic_switch": "maybe"}, "engines.pymunk-tangent.static_kinetic_switch"),
        (PymunkRing, {"segments": 4}, "engines.pymunk-ring.segments"),
        (PymunkRing, {"segments": 8.5}, "engines.pymunk-ring.segments"),
        (PymunkTangent, {"iterations": 1e12}, "engines.pymunk-tangent.iterations"),
        (PymunkRing, {"segment": 100}, "engines.pymunk-ring.segment"),
    ],
)
def test_bad_settings_are_one_line_case_errors(cls, overrides, field):
    with pytest.raises(CaseError) as info:
        cls().simulate(CASE, 0.01, **overrides)
    assert info.value.field == field and "\n" not in str(info.value)


@pytest.mark.parametrize("setting, field", [
    ("pymunk-tangent.elasticity=1.5", "engines.pymunk-tangent.elasticity"),
    ("pymunk-tangent.collision_bias_time=1 ms", "engines.pymunk-tangent.collision_bias_time"),
    ("pymunk-ring.normal_readout=foo", "engines.pymunk-ring.normal_readout"),
    ("pymunk-tangent.preset=foo", "engines.pymunk-tangent.preset"),
])
def test_bad_settings_exit_2_with_one_line(setting, field, capsys):
    engine = setting.split(".", 1)[0]
    assert main(["simulate", engine, "--t-end", "0.01", "--set", setting]) == 2
    err = capsys.readouterr().err.strip()
    assert field in err and len(err.splitlines()) == 1 and "Traceback" not in err


def test_blow_up_is_a_one_line_simulation_error():
    # At 1e-3 s (elasticity 1 - dt / T1 = 0.76) the journal bounces through the bore.
    with pytest.raises(SimulationError) as info:
        PymunkTangent().simulate(CASE, 2.0, sample_dt=1e-3, dt=1e-3)
    assert str(info.value).startswith("pymunk-tangent: ") and "\n" not in str(info.value)


def test_pymunk_stiction_is_the_tangent_with_the_switch_and_holds_a_load_exactly():
    # registered, two coefficients, everything else pymunk-tangent's
    stiction, tangent = engines.entry_points()["pymunk-stiction"].load()(), PymunkTangent()
    assert isinstance(stiction, PymunkStiction) and stiction.capabilities.static_and_kinetic_friction
    assert stiction.aligned_case(CASE) is CASE and stiction.aligned_case(CASE, static_kinetic_switch=False).mu_static == CASE.mu_kinetic
    s, t = resolve_settings(stiction, CASE), resolve_settings(tangent, CASE)
    assert s.pop("static_kinetic_switch") and not t.pop("static_kinetic_switch") and s == t
    a = stiction.simulate(CASE, 0.05)
    b = tangent.simulate(CASE, 0.05, static_kinetic_switch=True)
    assert np.array_equal(a.q1, b.q1) and np.array_equal(a.normal_force, b.normal_force)
    # static-hold (|F|/N = 0.14 < mu_s = 0.15): Chipmunk's rigid contact clamps the accumulated friction
    # impulse, so the stuck journal does not creep at all (measured over 5 s: q2 1.6e-8 deg, slip 6e-17
    # m/s median); allowed: 1e-6 deg, far below the 0.1 deg requirement, far above the round-off
    hold = load_case("static-hold")
    tr = stiction.simulate(hold, 1.0)
    assert np.all(tr.phase == "rolling") and math.degrees(np.max(np.abs(tr.q2 - tr.q2[0]))) < 1e-6
    assert not tr.meta["capabilities"]["regularized_friction"]
