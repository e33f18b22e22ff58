"""MuJoCo adapters (engines/mujoco_adapter.py) on the paper case against the Coulomb reference.

Every tolerance comes from the one-at-a-time study (tests/benchmarks/bench_sensitivity.py, results in
reports/sensitivity/mujoco*.json, numbers in tests/benchmarks/README.md, section "MuJoCo"); the
derivation is written next to it.  The 10 s runs are made once per module, both engines at their
defaults; the rest are runs of 0.05-2 s.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("mujoco")

from analytic.case import PAPER_SI, Case  # noqa: E402
from analytic.errors import CaseError, SimulationError  # noqa: E402
from analytic.runners import coulomb as coulomb_run  # noqa: E402
from comparisons.cli import main  # noqa: E402
from comparisons.metrics import compare_pair  # noqa: E402
from comparisons.run import registry  # noqa: E402
import engines  # noqa: E402
from engines import mujoco_adapter as adapter  # noqa: E402
from engines.base import resolve_settings  # noqa: E402
from engines.mujoco_adapter import MujocoNative, MujocoStiction  # noqa: E402

from tests.engines.swing_metrics import amplitude_errors, runs_against_reference, sticking_at_swing_ends  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
CASE = Case(**PAPER_SI, name="paper")
T_END = 10.0
RUNS = {"mujoco": (MujocoNative, {}), "mujoco-stiction": (MujocoStiction, {})}


@pytest.fixture(scope="module")
def runs():
    """(engine trajectory, reference on the engine's aligned case) per engine, 10 s at the defaults."""
    return runs_against_reference({key: (cls(), overrides) for key, (cls, overrides) in RUNS.items()}, CASE, T_END)


def metrics(engine, tr, ref, **overrides):
    """{name: Metric} of `tr` against `ref`, the reference on the engine's aligned case."""
    return {m.name: m for m in compare_pair(engine.aligned_case(CASE, **overrides), ref, tr).metrics}


def run_metrics(engine, t_end, case=CASE, **overrides):
    """The engine's run of `t_end` s and its metrics against the reference on its aligned case."""
    aligned = engine.aligned_case(case, **overrides)
    tr = engine.simulate(case, t_end, **overrides)
    return tr, {m.name: m for m in compare_pair(aligned, coulomb_run.simulate(aligned, t_end), tr).metrics}


# --------------------------------------------------------------------------- the paper case, 10 s
@pytest.mark.parametrize("key", RUNS)
def test_passes_every_metric_at_the_defaults(runs, key):
    # Every metric of compare_pair against the reference on the aligned case (mu_s = mu_k for
    # `mujoco`, the case itself for `mujoco-stiction`), over 10 s.  Measured over 15 s: swing-end
    # amplitudes 0.0002 deg off (the requirement: 0.1 deg), f1 -0.05 / -0.07 % (tolerance 2 %), the
    # chatter -2.7 / +0.9 % (tolerance 50 %), N's slow range 0.018 / 0.049 N (0.1 N).
    tr, ref = runs[key]
    engine, overrides = RUNS[key][0](), RUNS[key][1]
    found = metrics(engine, tr, ref, **overrides)
    assert not [m.name for m in found.values() if m.passed is False], {m.name: m.value for m in found.values() if m.passed is False}
    assert abs(found["swing_amplitude_error"].value) < 0.1
    assert abs(found["q1_sliding_frequency_error"].value) < 2.0 and abs(found["q1_fast_amplitude_error"].value) < 50.0


@pytest.mark.parametrize("key", RUNS)
def test_swing_end_amplitudes_and_sticking(runs, key):
    # 0.1 deg at every swing end (the requirement); measured at most 0.00015 deg over 10 s: the
    # deadbeat normal keeps the contact 0.4 % of the clearance deep and the hard friction rows
    # hold the stick.  A stick spell of at least 2 ms within 5 ms of each of the 12 swing ends
    # (swing_metrics.sticking_at_swing_ends); measured spells up to 11.8 / 14.8 ms, as the reference's.
    tr, ref = runs[key]
    err = amplitude_errors(tr, ref)
    assert err.size >= 12 and np.max(np.abs(err)) < 0.1, np.round(err, 4)
    sticking = sticking_at_swing_ends(tr)
    assert sticking.size >= 12 and sticking.all(), sticking


@pytest.mark.parametrize("key", RUNS)
def test_native_contact_does_not_bounce_at_the_defaults(runs, key):
    # Every step has contact (contact_lost_share 0: the reference never loses it) and the journal
    # stays within 1 % of the clearance of the bore (measured 0.43 %: MuJoCo's soft normal at the
    # deadbeat references, 2 dt and dampratio 0.5); the stuck contact creeps at ~1e-8 m/s
    # (creep_median, tolerance eps_roll = 1.27e-4 m/s: four orders of magnitude below it).
    tr, ref = runs[key]
    found = metrics(RUNS[key][0](), tr, ref)
    assert found["contact_lost_share"].value == 0 and np.all(tr.contact_fraction == 1)
    contact = tr.meta["contact"]
    assert contact["steps_without_contact"] == 0 and contact["steps"] == (len(tr) - 1)
    assert 0 < contact["min_penetration"] and contact["max_penetration"] < 0.01 * CASE.clearance
    assert found["creep_median"].value < 1e-3 * CASE.eps_roll
    assert not any(e["kind"] == "contact_lost" for e in tr.meta["events"])


def test_friction_torque_is_the_contact_friction(runs):
    # r f_t from qfrc_constraint, the impulse over the sample: while sliding |f_t| = mu N (the
    # force lies on the cone's edge; 1e-9 relative margin), while rolling below it.
    tr, _ = runs["mujoco"]
    ratio = np.abs(tr.friction_torque) / CASE.journal_radius / tr.normal_force
    sliding = (tr.phase == "sliding") & (np.abs(tr.slip) > 1e-2)
    assert np.median(ratio[sliding]) == pytest.approx(CASE.mu_kinetic, rel=1e-6)
    assert np.all(ratio[tr.phase == "rolling"] < CASE.mu_kinetic * (1 + 1e-6))


# --------------------------------------------------------------------------- what MuJoCo's settings decide
@pytest.mark.parametrize("preset", ["stiff", "stock"])
def test_the_stiff_setup_and_mujocos_stock_contact_bounce(preset):
    # Issue 14's stiff native setup (solref (2 dt, 1), solreffriction 2 dt, solimp 0.9 0.95, impratio
    # 1) and MuJoCo's own stock contact (solref 0.02, pyramidal cone, impratio 1): the cone pays the
    # friction rows' unmet demand in normal force, which MuJoCo's stock impedance cannot absorb, and
    # the journal leaves the wall.  Measured over 1 s: 84 % (stiff) and 2.7 % (stock) of the steps
    # without contact; the tolerance is 0.  Stock also sinks up to 18 clearances and creeps at 2e-3 m/s.
    tr, found = run_metrics(MujocoNative(), 1.0, preset=preset)
    assert found["contact_lost_share"].passed is False and found["contact_lost_share"].value > 1.0
    assert tr.meta["contact"]["steps_without_contact"] > 0 and any(e["kind"] == "contact_lost" for e in tr.meta["events"])
    if preset == "stock":
        assert found["creep_median"].passed is False and tr.meta["contact"]["max_penetration"] > CASE.clearance
    assert tr.meta["settings"]["preset"] == preset


def test_creep_scales_as_one_over_impratio():
    # A stuck contact creeps at ~R_t f_t / b with R_t = R_n / impratio: the median |slip| over the
    # reference's rolling samples falls tenfold per decade of impratio (measured over 1 s, 6.18e-6,
    # 6.20e-7, 6.59e-8 m/s at 1e4, 1e5, 1e6) until the solver tolerance's floor (~1e-8 m/s at the
    # default 1e7).  Allowed: a factor 7 to 14 per decade.
    creep = {}
    for impratio in (1e4, 1e5, 1e6):
        _, found = run_metrics(MujocoNative(), 1.0, impratio=impratio)
        creep[impratio] = found["creep_median"].value
    for lo, hi in ((1e4, 1e5), (1e5, 1e6)):
        assert 7 < creep[lo] / creep[hi] < 14, creep


def test_initial_normal_force_is_the_references():
    # The journal starts where MuJoCo's contact holds it (the radial acceleration of O' zero: secant
    # steps on probe solves), so N(0) is the soft contact's own value: the reference's 8.0085 N to
    # 1e-6 relative (measured 2e-8), for both engines and both friction models.
    ref = coulomb_run.simulate(CASE, 0.001)
    for engine, overrides in ((MujocoNative(), {}), (MujocoStiction(), {}), (MujocoStiction(), {"friction_model": "frictionloss"})):
        tr = engine.simulate(CASE, 0.001, **overrides)
        assert tr.normal_force[0] == pytest.approx(ref.normal_force[0], rel=1e-6) == pytest.approx(8.0085, rel=1e-4)
        assert tr.q2[0] == pytest.approx(CASE.q2_initial) and abs(tr.q1[0]) < 1e-12 and tr.contact_fraction[0] == 1


def test_frictionloss_check_needs_the_normal_force_of_the_same_step():
    # The friction-loss tendon (MuJoCo's other friction mechanism) passes every metric with N from a
    # probe solve of the same step; with N of the step before, the friction lags N by a step and
    # pumps the chatter (measured over 2 s: +459 %, tolerance 50 %; over 15 s +565 %).
    engine = MujocoStiction()
    _, solved = run_metrics(engine, 2.0, friction_model="frictionloss")
    _, previous = run_metrics(engine, 2.0, friction_model="frictionloss", normal_force_estimate="previous")
    assert not [m.name for m in solved.values() if m.passed is False]
    assert previous["q1_fast_amplitude_error"].passed is False and previous["q1_fast_amplitude_error"].value > 100


def test_stiction_switch_holds_what_mu_kinetic_cannot():
    # At rest with the centre of gravity below the contact point (L sin q2 = r sin q1) the contact
    # force is the weight and |F| / N = tan q1 = 0.14, between mu_k = 0.13 and mu_s = 0.15: the
    # reference sticks and stays put, so must mujoco-stiction (every sample rolling, q1 moves
    # 0.001 deg in 0.5 s, the soft contact settling; allowed 0.01 deg); `mujoco` (mu_k) slides off
    # (1.07 deg, 91 % of the samples sliding; required: 0.1 deg and half).
    q1 = math.atan(0.14)
    at_rest = CASE.with_values(q1_initial=q1, q2_initial=math.asin(CASE.journal_radius * math.sin(q1) / CASE.arm_length))
    held = MujocoStiction().simulate(at_rest, 0.5)
    assert np.mean(held.phase == "rolling") > 0.99 and np.degrees(np.max(np.abs(held.q1 - q1))) < 0.01
    slid = MujocoNative().simulate(at_rest, 0.5)
    assert np.mean(slid.phase == "sliding") > 0.5 and np.degrees(np.max(np.abs(slid.q1 - q1))) > 0.1


def test_mirror_image():
    # x -> -x maps every floating-point operation of the model onto its mirror: measured exactly
    # 0 difference over 1 s (q1, q2 and N); allowed 1e-12 rad, 1e-9 N.
    a = MujocoNative().simulate(CASE, 1.0)
    b = MujocoNative().simulate(CASE.with_values(q2_initial=-CASE.q2_initial), 1.0)
    assert a.q2[0] > 0 and np.max(np.abs(a.q2 + b.q2)) < 1e-12 and np.max(np.abs(a.q1 + b.q1)) < 1e-12
    assert np.max(np.abs(a.normal_force - b.normal_force)) < 1e-9 and np.array_equal(a.phase, b.phase)


# --------------------------------------------------------------------------- settings
def test_derived_defaults_follow_the_step_unless_given():
    # MuJoCo's references are tied to the step (refsafe: timeconst >= 2 dt); a dt given alone re-derives
    # them there, a value given keeps its own; the stock preset is MuJoCo's, fixed.
    default = resolve_settings(MujocoNative(), CASE)
    assert default["dt"] == pytest.approx(1e-4) and default["preset"] == "expert"
    assert default["solref_timeconst"] == pytest.approx(2e-4) and default["solref_dampratio"] == 0.5
    assert default["solimp_dmin"] == default["solimp_dmax"] == pytest.approx(1e-3)
    assert default["impratio"] == 1e7 and default["solreffriction_timeconst"] == pytest.approx(0.2)
    assert default["cone"] == "elliptic" and default["integrator"] == "Euler" and default["solver"] == "Newton"
    fine = resolve_settings(MujocoNative(), CASE, {"dt": 1e-5})
    assert fine["solref_timeconst"] == pytest.approx(2e-5) and fine["solimp_dmax"] == fine["solimp_dmin"] == pytest.approx(1e-2)
    assert fine["solreffriction_timeconst"] == pytest.approx(2e-5 / 1e-2) and fine["impratio"] == 1e6
    soft = resolve_settings(MujocoNative(), CASE, {"solimp_dmax": 0.1})
    assert soft["solimp_dmin"] == 0.1 and soft["solreffriction_timeconst"] == pytest.approx(2e-3)  # b = 1 / dt held
    held = resolve_settings(MujocoNative(), CASE, {"dt": 5e-5, "solref_timeconst": 2e-4})
    assert held["solref_timeconst"] == 2e-4
    stock = resolve_settings(MujocoNative(), CASE, {"preset": "stock", "dt": 5e-5})
    assert stock["solref_timeconst"] == 0.02 and stock["solimp_dmin"] == 0.9 and stock["cone"] == "pyramidal"
    assert stock["impratio"] == 1.0 and stock["diagonal"] == "qpos0" and stock["solreffriction_timeconst"] == 0.0
    tendon = resolve_settings(MujocoStiction(), CASE, {"dt": 5e-5})
    assert tendon["tendon_solreffriction_timeconst"] == pytest.approx(1e-4 / adapter.MAXIMP)


def test_alignment_notes_and_capabilities():
    native, stiction = MujocoNative(), MujocoStiction()
    assert native.aligned_case(CASE).mu_static == CASE.mu_kinetic and stiction.aligned_case(CASE) is CASE
    assert not native.capabilities.static_and_kinetic_friction and stiction.capabilities.static_and_kinetic_friction
    notes = " ".join(native.alignment_notes(CASE))
    for text in ("soft contact", "creeps", "efc_state is not used", "concave bore is emulated", "mocap",
                 "mu_static = 0.15 is not represented"):
        assert text in notes, text
    assert "RK4 is not valid" in " ".join(native.alignment_notes(CASE, integrator="RK4"))
    stock = " ".join(native.alignment_notes(CASE, preset="stock"))
    assert "pyramidal" in stock and "qpos0" in stock
    assert "switch" in " ".join(stiction.alignment_notes(CASE)) and "not represented" not in " ".join(stiction.alignment_notes(CASE))
    assert "probe solve" in " ".join(stiction.alignment_notes(CASE, friction_model="frictionloss"))
    # the contact label describes the settings in force: the expert's small impedance d = 1e-3 makes the normal
    # a penalty spring (R_n = 1000 A_nn); MuJoCo's stock d ~ 0.9 leaves it mostly a constraint.  The friction is
    # regularized either way (NoSlip leaves the creep as it is here), and the notes say NoSlip was considered
    expert, stock = (native.run_capabilities(resolve_settings(native, CASE, o)) for o in ({}, {"preset": "stock"}))
    assert (expert.contact, stock.contact) == ("penalty", "soft-constraint") and expert.regularized_friction
    assert "no true stick" not in notes and "NoSlip" in notes and "penalty-like" in notes
    assert "a soft constraint" in " ".join(native.alignment_notes(CASE, preset="stock"))


def test_settings_and_meta():
    for key, cls in (("mujoco", MujocoNative), ("mujoco-stiction", MujocoStiction)):
        assert engines.entry_points()[key].value == f"engines.mujoco_adapter:{cls.__name__}" and cls.name == key
        assert registry.distribution(key) == "mujoco"
    tr = MujocoStiction().simulate(CASE, 0.01, iterations=10)
    meta = tr.meta
    assert meta["settings"]["iterations"] == 10 and meta["settings"]["friction_model"] == "switch"
    assert {"bearing-crosscheck", "mujoco", "numpy", "python"} <= meta["versions"].keys()
    assert meta["aligned_parameters"]["friction_damping_b"] == pytest.approx(1e4)  # 1 / dt
    assert meta["capabilities"]["static_and_kinetic_friction"] and meta["stick_threshold"] == 1e-9
    assert np.all(np.isfinite(tr.friction_torque))


@pytest.mark.parametrize(
    "overrides, field",
    [
        ({"integrator": "RK5"}, "integrator"),
        ({"cone": "round"}, "cone"),
        ({"solver": "LU"}, "solver"),
        ({"diagonal": "guess"}, "diagonal"),
        ({"solref_timeconst": 1e-4}, "solref_timeconst"),  # below 2 dt: refsafe would replace it
        ({"solreffriction_timeconst": 1e-4}, "solreffriction_timeconst"),
        ({"solimp_dmax": 1.5}, "solimp_dmax"),
        ({"solimp_midpoint": 1.0}, "solimp_midpoint"),
        ({"solimp_power": 0.5}, "solimp_power"),
        ({"impratio": 0.0}, "impratio"),
        ({"iterations": 2.5}, "iterations"),
        ({"noslip_iterations": -1}, "noslip_iterations"),
        ({"preset": "tuned"}, "preset"),
        ({"solref": 0.02}, "solref"),
    ],
)
def test_bad_settings_are_one_line_case_errors(overrides, field):
    with pytest.raises(CaseError) as info:
        MujocoNative().simulate(CASE, 0.01, **overrides)
    assert info.value.field == f"engines.mujoco.{field}" and "\n" not in str(info.value)


@pytest.mark.parametrize("setting, field", [
    ("mujoco.integrator=RK5", "engines.mujoco.integrator"),
    ("mujoco.cone=round", "engines.mujoco.cone"),
    ("mujoco.solref_timeconst=0.1 ms", "engines.mujoco.solref_timeconst"),
    ("mujoco.solref_timeconst=2 m", "engines.mujoco.solref_timeconst"),
    ("mujoco-stiction.friction_model=bristle", "engines.mujoco-stiction.friction_model"),
    ("mujoco-stiction.normal_force_estimate=guess", "engines.mujoco-stiction.normal_force_estimate"),
    ("mujoco-stiction.tendon_solimpfriction_dmin=1", "engines.mujoco-stiction.tendon_solimpfriction_dmin"),
])
def test_bad_settings_exit_2_with_one_line(setting, field, capsys):
    engine = setting.split(".", 1)[0]
    assert main(["simulate", engine, "--t-end", "0.01", "--set", setting]) == 2
    err = capsys.readouterr().err.strip()
    assert field in err and len(err.splitlines()) == 1 and "Traceback" not in err


def test_a_diverging_step_is_a_one_line_simulation_error():
    # MuJoCo's stock diagonal (frozen at qpos0, 1/9 of A_nn at 45 deg) with the small impedance: the
    # normal's gain per step is 9x too large, MuJoCo resets the data (bad qacc) within 12 ms.
    with pytest.raises(SimulationError) as info:
        MujocoNative().simulate(CASE, 0.05, diagonal="qpos0")
    assert str(info.value).startswith("mujoco: MuJoCo reset the simulation") and "\n" not in str(info.value)


# --------------------------------------------------------------------------- version switches
def test_diagonal_adapter_equals_exact():
    # The adapter's own diagonal (body_invweight0 written every step with A_nn at the pose), the path of
    # MuJoCo < 3.9, against diagexact: the same trajectory to round-off (measured over 1 s: 6e-15 rad in
    # q2, 2e-11 rad in q1, 3e-8 N; the prototype's 15 s: 1e-12 deg).
    if not adapter._features()["diagexact"]:
        pytest.skip("this MuJoCo has no diagexact")
    exact = MujocoNative().simulate(CASE, 1.0, diagonal="exact")
    own = MujocoNative().simulate(CASE, 1.0, diagonal="adapter")
    assert np.max(np.abs(exact.q2 - own.q2)) < 1e-10 and np.max(np.abs(exact.q1 - own.q1)) < 1e-8
    assert np.max(np.abs(exact.normal_force - own.normal_force)) < 1e-6


def test_version_switches_follow_the_features(monkeypatch):
    # An older MuJoCo (no diagexact: < 3.9; no ls_iterations: < 3.0; no discrete integrator: < 3.13),
    # feature-detected: the defaults and the checks follow, and the model is built without the option.
    real = adapter._features()
    old = {"integrators": tuple(i for i in real["integrators"] if i != "discrete"), "diagexact": False, "ls_iterations": False}
    monkeypatch.setattr(adapter, "_features", lambda: old)
    settings = resolve_settings(MujocoNative(), CASE)
    assert settings["diagonal"] == "adapter"
    assert "ls_iterations" not in MujocoNative()._mjcf(CASE, settings) and "diagexact" not in MujocoNative()._mjcf(CASE, settings)
    for overrides, text in (({"diagonal": "exact"}, "no diagexact flag"), ({"ls_iterations": 10}, "no ls_iterations"),
                            ({"integrator": "discrete"}, "expected one of")):
        with pytest.raises(CaseError, match=text):
            resolve_settings(MujocoNative(), CASE, overrides)
    tr = MujocoNative().simulate(CASE, 0.05)  # the old path runs on this MuJoCo too
    assert tr.meta["settings"]["diagonal"] == "adapter" and np.all(tr.contact_fraction == 1)


# --------------------------------------------------------------------------- MuJoCo missing
def test_loading_the_adapter_does_not_import_mujoco():
    code = ("import sys; from comparisons.run import registry; "
            "[registry.adapter_class(n) for n in ('mujoco', 'mujoco-stiction')]; print('mujoco' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO, timeout=120)
    assert out.returncode == 0 and out.stdout.strip() == "False", out.stderr


def test_without_mujoco_only_its_two_engines_are_unavailable(monkeypatch):
    import importlib.util

    find = importlib.util.find_spec
    monkeypatch.setattr(registry.importlib.util, "find_spec", lambda name, *a: None if name == "mujoco" else find(name, *a))
    unavailable = {n for n in registry.names() if registry.unavailable_reason(n)}
    assert unavailable == {"mujoco", "mujoco-stiction"}
    for name in unavailable:
        assert registry.unavailable_reason(name).endswith("is not installed; pip install mujoco")


def test_without_mujoco_the_cli_says_how_to_install_it(tmp_path):
    # A child process whose `mujoco` cannot be imported (a stand-in package that raises ImportError,
    # as tests/test_notebooks.py hides engines): `simulate mujoco` and `simulate mujoco-stiction` exit
    # 2 with one line and the install hint, and another engine still runs (an engine, not the
    # reference, so that the child never waits for numba to compile the reference's kernels).
    other = next((n for n in ("pymunk-tangent", "exudyn") if registry.unavailable_reason(n) is None), None)
    stub = tmp_path / "mujoco"
    stub.mkdir()
    (stub / "__init__.py").write_text("raise ImportError('mujoco hidden by tests/engines/test_mujoco.py')\n")
    code = """if True:
        import contextlib, io, json, sys
        from comparisons.cli import main
        out = {}
        for name in sys.argv[1:]:
            err = io.StringIO()
            with contextlib.redirect_stderr(err):
                rc = main(["simulate", name, "--t-end", "0.01", "-o", name + ".csv"])
            out[name] = [rc, err.getvalue()]
        print(json.dumps(out))
    """
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path), str(REPO)])}
    names = ["mujoco", "mujoco-stiction"] + ([other] if other else [])
    proc = subprocess.run([sys.executable, "-c", code, *names], capture_output=True, text=True, env=env, cwd=tmp_path, timeout=300)
    assert proc.returncode == 0, proc.stderr
    import json

    found = json.loads(proc.stdout.strip().splitlines()[-1])
    for name in ("mujoco", "mujoco-stiction"):
        rc, err = found[name]
        lines = err.strip().splitlines()
        assert rc == 2 and len(lines) == 1 and "pip install mujoco" in lines[0] and "Traceback" not in err, (name, rc, err)
    if other:
        assert found[other][0] == 0, found[other]
