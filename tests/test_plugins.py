"""Engines are found through the entry-point group ``bearing_crosscheck.engines``: a package that is
not this one registers an adapter in its own metadata, and the command line, the registry and the
report see it without any edit here (STYLE.md section 6)."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import engines
from comparisons.run import registry

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture
def toy_distribution(tmp_path):
    """A distribution ``toy-engines`` on a path of its own, whose metadata registers tests/plugins/toy_engine.py;
    only processes started with the returned environment see it."""
    info = tmp_path / "site" / "toy_engines-0.1.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: toy-engines\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(f"[{engines.GROUP}]\ntoy-pin = tests.plugins.toy_engine:ToyPin\n")
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(tmp_path / "site"), str(REPO)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    return env


def _cli(env, *args, cwd=None):
    return subprocess.run([sys.executable, "-m", "comparisons.cli", *args], capture_output=True, text=True, env=env,
                          cwd=cwd, timeout=600)


def test_the_built_in_engines_are_registered_through_the_group():
    assert {"exudyn", "exudyn-stiction", "pymunk-ring", "pymunk-tangent"} <= set(engines.names())
    assert engines.entry_points()["exudyn"].value == "engines.exudyn_adapter:ExudynHollowSphere"
    assert "toy-pin" not in engines.names()  # the test's distribution is not part of a normal install


def test_a_third_party_adapter_is_seen_by_models_and_by_a_report(toy_distribution, tmp_path):
    out = _cli(toy_distribution, "models")
    assert out.returncode == 0, out.stderr
    row = next(line for line in out.stdout.splitlines() if line.startswith("toy-pin"))
    assert "engine" in row and "yes" in row and "a toy: the pendulum on a fixed pin" in row
    report = tmp_path / "report"
    out = _cli(toy_distribution, "report", "--models", "toy-pin,dahl", "--t-end", "0.5", "--no-work-precision",
               "--no-clearance", "-o", str(report), cwd=tmp_path)
    assert out.returncode in (0, 1), out.stderr  # the toy's verdicts do not matter, only that it is a column
    doc = json.loads((report / "metrics.json").read_text())
    toy = doc["pairs"]["toy-pin"]
    assert toy["kind"] == "engine" and toy["status"] == "ok" and toy["metrics"]["swing_amplitude_error"]["value"] is not None
    assert "toy-pin" in (report / "report.md").read_text()


def test_an_engine_whose_package_is_missing_says_how_to_install_it_without_importing_it(register_engines):
    register_engines({"fake-missing": "tests.fake_engines:Missing"})
    assert registry.unavailable_reason("fake-missing") == ("fake-missing: engine package 'bc_no_such_package' (distribution "
                                                           "'bc-no-such-package') is not installed; pip install bc-no-such-package")
    row = next(r for r in registry.describe() if r["name"] == "fake-missing")
    assert row["available"] == "no: pip install bc-no-such-package"


def test_loading_an_adapter_does_not_import_its_engine():
    code = ("import sys; from comparisons.run import registry; "
            "[registry.adapter_class(n) for n in registry.engine_names()]; "
            "print(sorted(m for m in ('exudyn', 'pymunk') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO, timeout=120)
    assert out.returncode == 0 and out.stdout.strip() == "[]", out.stderr


def test_a_broken_registration_costs_that_engine_only(register_engines):
    register_engines({"fake-broken": "tests.no_such_module:Adapter", "fake-alias": "tests.fake_engines:Exploding"})
    assert "does not load" in registry.unavailable_reason("fake-broken")
    assert "is named 'fake-exploding'; register it under its own name" in registry.unavailable_reason("fake-alias")
    assert registry.unavailable_reason("dahl") is None
