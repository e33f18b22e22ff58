"""Case files with units: the paper case and one-line errors naming the field."""

import json
import math

import pytest

from analytic.case import PAPER_SI, Case
from analytic.errors import CaseError
from comparisons import load_case
from comparisons.units import CASES_DIR


def test_paper_case_matches_the_paper():
    case = load_case("paper")
    for key, value in PAPER_SI.items():
        assert getattr(case, key) == pytest.approx(value, rel=1e-12), key
    assert case.clearance == pytest.approx(0.002 * 0.0254)
    assert case.mass * case.gravity == pytest.approx(10 * 4.4482216152605)
    assert case.q2_initial == pytest.approx(math.radians(45))
    assert case.to_dict()["unit_system"].startswith("SI")


def test_overrides_with_units_and_engine_settings():
    case = load_case("paper", bearing_radius="1.01 in", mu_static=0.2, **{"pymunk-ring.dt": "0.5 ms"})
    assert case.bearing_radius == pytest.approx(1.01 * 0.0254)
    assert case.mu_static == 0.2
    assert case.engines["pymunk-ring"]["dt"] == pytest.approx(5e-4)


def test_engine_settings_that_are_not_numbers(tmp_path):
    # words and booleans pass through to the engine, which checks them against its default's type
    text = (CASES_DIR / "paper.toml").read_text()
    path = tmp_path / "settings.toml"
    path.write_text(text + '\n[engines.exudyn-stiction]\nfriction_model = "bristle"\n'
                    '\n[engines.pymunk-tangent]\nstatic_kinetic_switch = true\ndt = "0.05 ms"\niterations = 20\n')
    case = load_case(path, **{"pymunk-ring.segments": 128})
    assert dict(case.engines["exudyn-stiction"]) == {"friction_model": "bristle"}
    assert dict(case.engines["pymunk-tangent"]) == {"static_kinetic_switch": True, "dt": pytest.approx(5e-5), "iterations": 20}
    assert case.engines["pymunk-ring"]["segments"] == 128
    # --set gives strings: "true" is read by the engine (engines.base.merge_settings)
    case = load_case("paper", **{"pymunk-tangent.static_kinetic_switch": "true"})
    assert case.engines["pymunk-tangent"]["static_kinetic_switch"] == "true"


def test_case_round_trips_through_dict():
    case = load_case("paper")
    assert Case.from_dict(case.to_dict()) == case


BAD = [
    ({"bearing_radius": "0.9 in"}, "bearing_radius", "must exceed journal_radius"),
    ({"bearing_radius": "1 in"}, "bearing_radius", "must exceed"),
    ({"weight": "-10 lbf"}, "weight", "positive"),
    ({"centroidal_inertia": "0 lbf*in*s**2"}, "centroidal_inertia", "positive"),
    ({"arm_length": "-1 in"}, "arm_length", "must not be negative"),  # 0 is a balanced rotor (spin-down)
    ({"mu_static": 0.1}, "mu_static", "mu_kinetic"),
    ({"eps_slip": "0.001 in/s"}, "eps_slip", "eps_roll"),
    ({"bearing_radius": "1.002 s"}, "bearing_radius", "dimension"),
    ({"weight": "10 kg"}, "weight", "dimension"),
    ({"q2_initial": "45 m"}, "q2_initial", "dimension"),
    ({"journal_radius": 1.0}, "journal_radius", "needs a unit"),
    ({"journal_radius": "nan in"}, "journal_radius", "finite"),
    ({"journal_radius": "inf in"}, "journal_radius", "finite"),
    ({"journal_radius": "one inch"}, "journal_radius", "cannot read"),
    ({"mu_kinetic": "abc"}, "mu_kinetic", "cannot read"),
    ({"bearing_raduis": "1 in"}, "bearing_raduis", "did you mean 'bearing_radius'"),
    ({"viscous_exponent": 1.5}, "viscous_exponent", "(0, 1]"),
]


@pytest.mark.parametrize(("override", "field", "text"), BAD, ids=[b[1] + ":" + b[2] for b in BAD])
def test_bad_values_name_the_field(override, field, text):
    with pytest.raises(CaseError) as info:
        load_case("paper", **override)
    message = str(info.value)
    assert message.startswith(field + ":") and text in message and "\n" not in message


def test_missing_key_and_bad_files(tmp_path):
    src = (load_case.__globals__["CASES_DIR"] / "paper.toml").read_text()
    missing = tmp_path / "missing.toml"
    missing.write_text(src.replace('arm_length = "20 in"\n', ""))
    with pytest.raises(CaseError, match="^arm_length: missing"):
        load_case(missing)
    broken = tmp_path / "broken.toml"
    broken.write_text("journal_radius = \n")
    with pytest.raises(CaseError, match="^case: broken.toml is not valid TOML"):
        load_case(broken)
    with pytest.raises(CaseError, match="^case: no case file"):
        load_case(tmp_path / "nope.toml")
    with pytest.raises(CaseError, match="^case: unknown case 'papr'; did you mean 'paper'"):
        load_case("papr")


_LOAD = ("import json, sys; from comparisons.units import load_case, load_tolerances; from comparisons import metrics; "
         "c = load_case('paper', bearing_radius='1.01 in'); t = load_tolerances('high-friction', metrics.UNITS); "
         "print(json.dumps({'case': c.to_dict(), 'tolerances': t, 'pint': 'pint' in sys.modules}))")


def _load_in_a_fresh_process(cache) -> dict:
    import json
    import os
    import subprocess
    import sys

    env = {**os.environ, "XDG_CACHE_HOME": str(cache), "NUMBA_CACHE_DIR": os.environ.get("NUMBA_CACHE_DIR", str(cache / "numba"))}
    out = subprocess.run([sys.executable, "-c", _LOAD], env=env, capture_output=True, text=True, check=True).stdout
    return json.loads(out)


def test_quantities_are_remembered_across_runs_without_pint(tmp_path):
    """A case's quantity strings go through pint once; a later process reads the same floats back without
    importing pint; a damaged memory file costs only pint's start-up; bad strings are never remembered."""
    first = _load_in_a_fresh_process(tmp_path)
    assert first["pint"]
    memo = next((tmp_path / "bearing-crosscheck").glob("quantities-pint-*.json"))
    assert "1.01 in -> m" in memo.read_text()
    second = _load_in_a_fresh_process(tmp_path)
    assert not second["pint"]
    assert second["case"] == first["case"] and second["tolerances"] == first["tolerances"]  # the same bits (JSON repr)
    memo.write_text("{ damaged")
    third = _load_in_a_fresh_process(tmp_path)
    assert third["pint"] and third["case"] == first["case"]
    assert "1.01 in -> m" in memo.read_text()  # rebuilt
    for edit in ("0.03", "NaN"):  # an entry changed by hand (the checksum no longer matches) is not trusted
        doc = json.loads(memo.read_text())
        doc["entries"]["1.01 in -> m"] = float(edit)
        memo.write_text(json.dumps(doc))
        again = _load_in_a_fresh_process(tmp_path)
        assert again["pint"] and again["case"] == first["case"]


def test_a_read_only_memory_folder_costs_only_pint(tmp_path):
    """A cache folder that cannot be written (a read-only mount; here a folder without write permission,
    or a file where the folder should be) leaves the run as it was: the same case, through pint."""
    import os

    if os.geteuid() == 0:  # root writes anywhere: a file in the folder's place stands for the read-only mount
        (tmp_path / "bearing-crosscheck").write_text("not a folder")
    else:
        (tmp_path / "bearing-crosscheck").mkdir()
        (tmp_path / "bearing-crosscheck").chmod(0o500)
    try:
        out = _load_in_a_fresh_process(tmp_path)
        assert out["pint"] and out["case"] == _load_in_a_fresh_process(tmp_path / "elsewhere")["case"]
    finally:
        if (tmp_path / "bearing-crosscheck").is_dir():
            (tmp_path / "bearing-crosscheck").chmod(0o700)


def test_a_remembered_quantity_does_not_hide_a_bad_one(monkeypatch, tmp_path):
    from comparisons import quantities

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    quantities._path.cache_clear()
    quantities._memory.cache_clear()
    try:
        assert load_case("paper", bearing_radius="1.01 in").bearing_radius == pytest.approx(1.01 * 0.0254)
        with pytest.raises(CaseError, match="bearing_radius"):
            load_case("paper", bearing_radius="1.01 lbf")
        with pytest.raises(CaseError, match="bearing_radius"):
            load_case("paper", bearing_radius="1.01 lbf")
        assert "1.01 lbf" not in next((tmp_path / "bearing-crosscheck").glob("quantities-pint-*.json")).read_text()
    finally:
        quantities._path.cache_clear()
        quantities._memory.cache_clear()
