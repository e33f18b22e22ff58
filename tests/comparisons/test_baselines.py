"""Regression baselines (issue 5): the committed baseline passes, perturbations are drift and are
named, a broken baseline is a one-line exit 2.

Runtime: the pass test re-runs two engines over the committed 15 s baseline (~10 s); the other
tests use a 2 s baseline recorded once per module (~5 s) and re-run at 2 s.
"""

import gzip
import json
import os
import re
import shutil

import numpy as np
import pytest

from comparisons import regression as baselines
from comparisons.regression.curves import Curves, read_curves_text
from comparisons.regression.baseline import document_checksum, sha256
from comparisons.regression.drift import _clip
from comparisons.cli import main
from comparisons.run import registry
from comparisons.units import CASES_DIR

PAPER = baselines.default_path("paper")
PASS_ENGINES = ("exudyn", "pymunk-tangent")
SHORT_ENGINES = ("exudyn", "pymunk-tangent")
needs_engines = pytest.mark.skipif(any(registry.unavailable_reason(e) for e in SHORT_ENGINES),
                                   reason="exudyn and pymunk are needed")


def _one_line_error(capsys, text):
    err = capsys.readouterr().err.strip()
    assert text in err, err
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err


# --------------------------------------------------------------------------- the committed baseline
def test_committed_baselines_are_small_verified_and_documented():
    base = baselines.load_baseline(PAPER)  # schema and checksum
    assert base.case_name == "paper" and base.doc["t_end"] == 15.0
    assert sorted(base.engines) == sorted(e for e in registry.names() if registry.kind(e) == "engine")
    assert PAPER.stat().st_size < 200_000
    for engine in base.engines:
        sec = base.section(engine)
        size = (baselines.curves_dir(PAPER) / sec["curves"]["file"]).stat().st_size
        assert size < 600_000, f"{engine}: {size} bytes"  # "well under 1 MB per engine"
        curves = base.curves(engine)
        assert curves.t.size == 15001 and np.isclose(curves.t[1] - curves.t[0], baselines.CURVE_DT)
        assert sec["events"]["rolling_start"] and len(sec["swing_ends"]["t"]) > 15
        for key, tol in sec["drift_tolerances"].items():
            assert tol["derivation"], key
            assert tol["value"] is None or tol["value"] >= 0, key
        assert sec["engine_package"]["version"] == sec["versions"][sec["engine_package"]["name"]]


def _same_versions(engine: str) -> bool:
    import importlib.metadata

    sec = baselines.load_baseline(PAPER).section(engine)
    pkg = sec["engine_package"]["name"]
    return importlib.metadata.version(pkg) == sec["engine_package"]["version"]


@needs_engines
def test_check_against_the_committed_baseline_passes(tmp_path, capsys):
    if not all(_same_versions(e) for e in PASS_ENGINES):
        pytest.skip("an engine version differs from the committed baseline's: `bearing-crosscheck check` reports it")
    rc = main(["check", "--engines", ",".join(PASS_ENGINES), "--report", str(tmp_path), "--no-obtained"])
    out = capsys.readouterr().out
    assert rc == 0, out
    assert "no drift" in out and "exudyn 1." in out and " -> " in out
    doc = json.loads((tmp_path / "check-paper.json").read_text())
    assert doc["exit_code"] == 0 and [e["status"] for e in doc["engines"]] == ["ok", "ok"]
    assert (tmp_path / "check-paper.md").read_text().startswith("# Regression check")


# --------------------------------------------------------------------------- a short baseline
@pytest.fixture(scope="module")
def short(tmp_path_factory):
    if any(registry.unavailable_reason(e) for e in SHORT_ENGINES):
        pytest.skip("exudyn and pymunk are needed")
    path = tmp_path_factory.mktemp("baseline") / "short.json"
    assert main(["baseline", "--engines", ",".join(SHORT_ENGINES), "--t-end", "2", "-o", str(path)]) == 0
    return path


@pytest.fixture
def copy(short, tmp_path):
    """A private copy of the short baseline (obtained files land beside it)."""
    dst = tmp_path / "short.json"
    shutil.copy(short, dst)
    shutil.copytree(baselines.curves_dir(short), baselines.curves_dir(dst))
    return dst


def test_rerun_without_change_is_no_drift(copy, tmp_path, capsys):
    assert main(["check", "--baseline", str(copy), "--report", str(tmp_path / "r")]) == 0
    out = capsys.readouterr().out
    assert out.count("no drift") >= 2
    assert not list(baselines.curves_dir(copy).glob("*.obtained.*"))


def _drift_rows(report_dir):
    doc = json.loads((report_dir / "check-paper.json").read_text())
    return doc, {e["engine"]: {r["quantity"] for r in e["rows"] if r["drifted"]} for e in doc["engines"]}


def test_changed_friction_coefficient_is_drift_and_named(copy, tmp_path, capsys):
    rc = main(["check", "--baseline", str(copy), "--set", "mu_kinetic=0.14", "--report", str(tmp_path)])
    out = capsys.readouterr().out
    assert rc == 1
    doc, drifted = _drift_rows(tmp_path)
    for engine in SHORT_ENGINES:
        assert {"q2_curve", "swing_end_amplitudes"} <= drifted[engine], drifted
        assert f"{engine}  " in out  # a table row names the engine ...
    assert "swing_end_amplitudes" in out and "DRIFT" in out  # ... the quantity and the verdict
    assert re.search(r"exudyn \d\S* -> \d\S*", out) and re.search(r"pymunk \d\S* -> \d\S*", out)  # versions compared
    assert "case mu_kinetic: 0.13 -> 0.14" in out
    folder = baselines.curves_dir(copy)
    for engine in SHORT_ENGINES:  # pytest-regressions style: obtained data and an overlay beside the baseline
        for suffix in ("obtained.csv.gz", "obtained.json", "obtained.png"):
            assert (folder / f"{engine}.{suffix}").stat().st_size > 1000
    # the obtained curves read back; a re-run without the change removes them again
    path = folder / "exudyn.obtained.csv.gz"
    obtained = Curves.from_text(read_curves_text(path), str(path))
    assert obtained.t.size == 2001
    assert main(["check", "--baseline", str(copy), "--report", ""]) == 0
    assert not list(folder.glob("*.obtained.*"))


def test_four_times_the_step_is_drift_and_named(copy, tmp_path, capsys):
    # 4 x dt: the swing-end amplitudes move by 0.014 deg, 14 x their tolerance (3 x the dt -> dt/2 change), and the
    # journal is out of contact in half the samples (elasticity 1 - dt/T1 no longer keeps it on the wall); q2 as a
    # whole stays inside its tube (+-0.019 deg, +-0.25 ms), so the curve alone would not have caught it
    rc = main(["check", "--baseline", str(copy), "--engines", "pymunk-tangent", "--set", "pymunk-tangent.dt=4e-4",
               "--report", str(tmp_path), "--no-obtained"])
    out = capsys.readouterr().out
    assert rc == 1
    _, drifted = _drift_rows(tmp_path)
    assert {"swing_end_amplitudes", "metric:swing_amplitude_error", "metric:contact_lost_share"} <= drifted["pymunk-tangent"], drifted
    assert "setting dt: 0.0001 -> 0.0004" in out and "pymunk 7" in out


def test_a_crash_is_a_row(copy, monkeypatch, capsys):
    sim = registry.get("pymunk-tangent")
    monkeypatch.setattr(type(sim), "simulate", lambda self, case, t_end=1.0, **kw: os._exit(9))
    rc = main(["check", "--baseline", str(copy), "--report", ""])
    captured = capsys.readouterr()
    assert rc == 1 and "Traceback" not in captured.err
    assert "pymunk-tangent: FAILED: crash" in captured.out and "exit code 9" in captured.out
    assert "exudyn: ok" in captured.out  # the other engine still checked


# --------------------------------------------------------------------------- broken baselines: exit 2, one line
def _rewrite(path, edit, fix_checksum=False):
    doc = json.loads(path.read_text())
    edit(doc)
    if fix_checksum:
        doc["checksum"] = document_checksum(doc)
    path.write_text(json.dumps(doc))


def _malform_csv_and_resign(path):
    """A row of exudyn's curves made unreadable, and both checksums made to match it (edited on purpose)."""
    csv = baselines.curves_dir(path) / "exudyn.csv.gz"
    lines = gzip.decompress(csv.read_bytes()).decode().splitlines()
    lines[500] = lines[500].replace(",", ";", 1)
    text = "\n".join(lines) + "\n"
    csv.write_bytes(gzip.compress(text.encode()))
    _rewrite(path, lambda d: d["engines"]["exudyn"]["curves"].update(sha256=sha256(text)), fix_checksum=True)


def _edit_csv(path):
    text = gzip.decompress(path.read_bytes()).decode()
    lines = text.splitlines()
    cells = lines[500].split(",")
    cells[2] = repr(float(cells[2]) + 1e-6)  # q2 at t = 0.498 s, by hand
    lines[500] = ",".join(cells)
    path.write_bytes(gzip.compress(("\n".join(lines) + "\n").encode()))


@pytest.fixture
def committed_copy(tmp_path):
    """The committed baseline copied (so it can be damaged)."""
    dst = tmp_path / "paper.json"
    shutil.copy(PAPER, dst)
    shutil.copytree(baselines.curves_dir(PAPER), baselines.curves_dir(dst))
    return dst


@pytest.mark.parametrize("damage, text", [
    (lambda p: _rewrite(p, lambda d: d["engines"]["exudyn"]["metrics"]["swing_amplitude_error"].update(value=0.0)),
     "checksum mismatch: the baseline was damaged or edited by hand"),
    (lambda p: p.write_text(p.read_text()[: len(p.read_text()) // 2]), "damaged: not valid JSON"),
    (lambda p: p.write_text("[1, 2, 3]"), "not a bearing-crosscheck baseline"),
    (lambda p: _rewrite(p, lambda d: d.update(schema_version=99), fix_checksum=True), "schema_version 99 is not supported"),
    (lambda p: _rewrite(p, lambda d: d["engines"]["exudyn"].pop("curves"), fix_checksum=True), "damaged: missing"),
    (lambda p: _edit_csv(baselines.curves_dir(p) / "exudyn.csv.gz"), "exudyn.csv.gz: checksum mismatch"),
    (lambda p: (baselines.curves_dir(p) / "exudyn.csv.gz").write_bytes(b"\x1f\x8b\x08\x00garbage"), "exudyn.csv.gz: damaged"),
    (lambda p: (baselines.curves_dir(p) / "exudyn.csv.gz").unlink(), "exudyn.csv.gz: missing"),
    (lambda p: p.unlink(), "no such baseline"),
    # edited and re-signed: every entry the check reads is type-checked, not only present
    (lambda p: _rewrite(p, lambda d: d.update(t_end="15 s"), fix_checksum=True), "invalid entry 't_end'"),
    (lambda p: _rewrite(p, lambda d: d.update(engines=[]), fix_checksum=True), "invalid entry 'engines'"),
    (lambda p: _rewrite(p, lambda d: d["engines"]["exudyn"].update(versions=None), fix_checksum=True), "engines.exudyn.versions"),
    (lambda p: _rewrite(p, lambda d: d["engines"]["exudyn"].update(swing_ends=None), fix_checksum=True), "engines.exudyn.swing_ends"),
    (lambda p: _rewrite(p, lambda d: d["engines"]["exudyn"].update(metrics=[]), fix_checksum=True), "engines.exudyn.metrics"),
    (lambda p: _rewrite(p, lambda d: d["engines"]["exudyn"]["drift_tolerances"]["curve_time"].update(value="x"), fix_checksum=True),
     "engines.exudyn.drift_tolerances.curve_time"),
    (lambda p: _rewrite(p, lambda d: d["engines"]["exudyn"]["curves"].update(file="../../etc/passwd"), fix_checksum=True),
     "engines.exudyn.curves"),
])
def test_a_broken_baseline_is_rejected(committed_copy, damage, text, capsys):
    damage(committed_copy)
    assert main(["check", "--baseline", str(committed_copy), "--engines", "exudyn", "--report", ""]) == 2
    _one_line_error(capsys, text)


def test_curves_that_match_their_checksum_but_cannot_be_read_are_a_broken_baseline_not_drift(committed_copy, capsys):
    """Found when the engine is compared (the curves are parsed then): exit 2 with the file named, not drift."""
    _malform_csv_and_resign(committed_copy)
    assert main(["check", "--baseline", str(committed_copy), "--engines", "exudyn", "--report", ""]) == 2
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err and "drift" not in captured.out
    assert "exudyn.csv.gz: damaged (a row with a wrong number of columns)" in captured.err.strip().splitlines()[-1]


def test_a_baseline_for_another_case_is_rejected(committed_copy, tmp_path, capsys):
    other = tmp_path / "other.toml"
    other.write_text((CASES_DIR / "paper.toml").read_text().replace('name = "paper"', 'name = "other"'))
    assert main(["check", "--case", str(other), "--baseline", str(committed_copy), "--report", ""]) == 2
    _one_line_error(capsys, "a baseline for case 'paper', not 'other'")
    assert main(["check", "--case", str(other), "--report", ""]) == 2  # no committed baseline for it
    _one_line_error(capsys, "other.json: no such baseline")


@pytest.mark.parametrize("argv, text", [
    (["check", "--engines", "pymunk-rng"], "did you mean 'pymunk-ring'"),
    (["check", "--engines", "coulomb"], "a reference model, not an engine"),
    (["check", "--set", "bearing_radius=0.9 in"], "bearing_radius:"),
    (["check", "--timeout", "0"], "--timeout"),
    (["baseline", "--t-end", "-1"], "--t-end"),
    (["baseline", "-o", "x.txt"], "a baseline is a .json file"),
])
def test_bad_input_exits_2_with_one_line(argv, text, capsys):
    assert main(argv + (["--report", ""] if argv[0] == "check" else [])) == 2
    _one_line_error(capsys, text)


def test_an_engine_missing_from_the_baseline(copy, capsys):
    assert main(["check", "--baseline", str(copy), "--engines", "pymunk-ring", "--report", ""]) == 2
    _one_line_error(capsys, "no baseline for engine 'pymunk-ring'")


def test_baseline_with_engines_keeps_the_others(copy, capsys):
    before = baselines.load_baseline(copy)
    curves_before = before.curves("pymunk-tangent")
    assert main(["baseline", "--engines", "exudyn", "--t-end", "2", "-o", str(copy)]) == 0
    after = baselines.load_baseline(copy)
    assert after.engines == ["exudyn", "pymunk-tangent"]
    assert after.section("pymunk-tangent") == before.section("pymunk-tangent")
    assert np.array_equal(after.curves("pymunk-tangent").q2, curves_before.q2)
    capsys.readouterr()
    assert main(["baseline", "--engines", "exudyn", "--t-end", "1", "-o", str(copy)]) == 2
    _one_line_error(capsys, "not 'paper' at 1 s")


# --------------------------------------------------------------------------- the pieces
def test_envelope_counts_half_widths_below_one_sample():
    t = np.arange(0.0, 1.0001, 0.01)
    y = np.sin(2 * np.pi * t)
    shifted = np.sin(2 * np.pi * (t - 0.003))  # a 0.3-sample shift
    assert baselines.envelope_excess(t, y, shifted, 0.0).max() > 0.01
    # linear between samples: within the interpolation error dt^2 max|y''| / 8 = 5e-4 (t = 0 aside,
    # where the shifted curve starts below the baseline's first value)
    assert baselines.envelope_excess(t, y, shifted, 0.003)[1:].max() < 6e-4
    assert baselines.envelope_excess(t, y, shifted, 0.0031)[1:].max() < 6e-4
    assert baselines.envelope_excess(t, y, shifted, 0.001)[1:].max() > 0.01
    assert np.isinf(baselines.envelope_excess(t, y, np.where(t > 0.5, np.nan, y), 0.01).max())


def test_tolerance_rule():
    base = {"acceptance": {"swing_amplitude": 0.1, "swing_time": 0.002, "event_time": 0.008, "normal_force": 0.1},
            "sample_dt": 1e-4, "metrics": {"q2_rms_error": {"tolerance": 0.3}, "q1_range_error": {"tolerance": None}}}
    clip = _clip
    assert clip("swing_end_amplitudes", 0.01, base, 1e-4, 5e-5)["value"] == pytest.approx(0.03)  # 3 x the change
    assert clip("swing_end_amplitudes", 0.05, base, 1e-4, 5e-5)["value"] == pytest.approx(0.1)  # capped
    assert clip("swing_end_amplitudes", 1e-6, base, 1e-4, 5e-5)["value"] == pytest.approx(0.001)  # floor: 1 %
    assert clip("swing_end_times", 0.0, base, 1e-4, 5e-5)["value"] == pytest.approx(1e-4)  # floor: one sample
    assert clip("swing_end_count", 0.0, base, 1e-4, 5e-5)["value"] == 0.0  # counts: exact
    assert clip("metric:q1_range_error", 2.0, base, 1e-4, 5e-5)["value"] == pytest.approx(6.0)  # no cap if informational
    assert "capped" in clip("metric:q2_rms_error", 1.0, base, 1e-4, 5e-5)["derivation"]


def test_versions_text_names_what_changed():
    base = {"engine_package": {"name": "pymunk"}, "versions": {"pymunk": "7.3.1", "chipmunk": "2.4"},
            "library_versions": {"numpy": "2.4.6"}}
    new = {"versions": {"pymunk": "7.4.0", "chipmunk": "2.4"}, "library_versions": {"numpy": "2.5.0"}}
    assert baselines.versions_text(base, new) == "pymunk 7.3.1 -> 7.4.0, numpy 2.4.6 -> 2.5.0"
    assert baselines.versions_text(base, None) == "pymunk 7.3.1 -> not run"


def test_checksum_is_canonical(committed_copy):
    doc = json.loads(committed_copy.read_text())
    committed_copy.write_text(json.dumps(doc, indent=4))  # formatting is not content
    assert baselines.load_baseline(committed_copy).doc["checksum"] == doc["checksum"]
