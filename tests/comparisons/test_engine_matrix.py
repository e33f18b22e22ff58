"""The version matrix (issue 5): real pymunk versions in isolated layers, the same adapter in each,
and the adapters' small version switches.

`test_two_real_pymunk_versions` downloads the pymunk 6.11.1 and 7.4.0 wheels from PyPI once (a few
MB) into ~/.cache/bearing-crosscheck/layers/ and reuses them afterwards; 1 s of the paper case
per version keeps it at ~10 s.
"""

import warnings

import numpy as np
import pytest

from comparisons import load_case, simulate
from comparisons.regression import layers, matrix
from comparisons.run import registry
from comparisons.cli import main

needs_pymunk = pytest.mark.skipif(registry.unavailable_reason("pymunk-tangent") is not None, reason="pymunk not installed")
needs_exudyn = pytest.mark.skipif(registry.unavailable_reason("exudyn") is not None, reason="exudyn not installed")


def _one_line_error(capsys, text):
    err = capsys.readouterr().err.strip().splitlines()
    last = err[-1] if err else ""
    assert text in last, err
    assert last.startswith("error: ") and not any("Traceback" in ln for ln in err), err


@needs_pymunk
def test_two_real_pymunk_versions(tmp_path, capsys):
    out = tmp_path / "matrix.md"
    rc = main(["engine-matrix", "--engine", "pymunk", "--versions", "6.11.1,7.4.0", "--engines", "pymunk-tangent",
               "--t-end", "1", "-o", str(out)])
    text = out.read_text()
    printed = capsys.readouterr()
    assert rc == 0, printed.out + printed.err
    for version in ("6.11.1", "7.4.0"):
        layer = layers.layer_dir("pymunk", version)
        assert (layer / layers.MARKER).exists() and (layer / "pymunk" / "__init__.py").exists()
        assert layers.build_layer("pymunk", version).status == "cached"  # reused from now on
        assert f"| pymunk {version} | " in text and f"pymunk {version} |" in text
    # each child reported its own layer's version (asserted by the matrix; here: it is in the table)
    assert "chipmunk 7.0.3" in text and "chipmunk 2.4.1" in text
    assert "| pymunk 6.11.1 -> 7.4.0 | pymunk-tangent | no drift |" in text
    # pymunk 6 (Chipmunk 7.0.3) and pymunk 7 (Munk2D) give this motion to the last bit, N(0) included
    # since the adapter's version switch (`_space_copy_keeps_contacts`)
    rows = [ln for ln in text.splitlines() if ln.startswith("| pymunk-tangent | ") and ln.endswith("| ok |")]
    assert any("| normal_force_curve |" in r and "| 0 |" in r for r in rows), rows


@needs_pymunk
def test_a_child_that_imports_the_wrong_version_fails_loudly(tmp_path, monkeypatch, capsys):
    empty = tmp_path / "empty-layer"
    empty.mkdir()
    # a "layer" without pymunk: the child falls back to the installed pymunk, which must be noticed
    monkeypatch.setattr(matrix, "build_layer",
                        lambda package, version, root=None, log=None: layers.Layer(package, version, empty, "built"))
    rc = main(["engine-matrix", "--engine", "pymunk", "--versions", "6.11.1,7.4.0", "--engines", "pymunk-tangent",
               "--t-end", "0.05", "-o", str(tmp_path / "m.md")])
    assert rc == 2
    _one_line_error(capsys, "the run for pymunk==6.11.1 imported pymunk 7")
    assert not (tmp_path / "m.md").exists()


def test_a_version_that_does_not_install_is_a_row(tmp_path):
    layer = layers.build_layer("pymunk", "0.0.0", root=tmp_path)
    assert layer.status == "failed" and layer.message.startswith("does not install")
    assert "\n" not in layer.message
    assert not layers.layer_dir("pymunk", "0.0.0", tmp_path).exists()  # no half-built layer left


def test_missing_requirements_are_the_unsatisfied_ones(tmp_path):
    info = tmp_path / "fakepkg-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("\n".join([
        "Metadata-Version: 2.1", "Name: fakepkg", "Version: 1.0",
        "Requires-Dist: numpy>=1",  # satisfied by the environment
        "Requires-Dist: numpy>=999",  # not satisfied
        "Requires-Dist: surely-not-an-installed-package>=1",  # missing
        "Requires-Dist: pytest; extra == \"dev\"",  # an extra: left out
        "Requires-Dist: cffi>=1; python_version < \"3\"",  # another Python
    ]) + "\n")
    assert layers.missing_requirements(tmp_path, "fakepkg") == ["numpy>=999", "surely-not-an-installed-package>=1"]


@pytest.mark.parametrize("argv, text", [
    (["--engine", "nosuchengine", "--versions", "1,2"], "no adapter needs that package"),
    (["--engine", "pymunk", "--versions", "7.4.0"], "at least two versions"),
    (["--engine", "pymunk", "--versions", "7.4.0,7.4.0"], "given twice"),
    (["--engine", "pymunk", "--versions", "6.11.1,7.4.0", "--engines", "exudyn"], "does not run on pymunk"),
    (["--engine", "pymunk", "--versions", "6.11.1,7.4.0", "--engines", "pymunk-rng"], "did you mean 'pymunk-ring'"),
    (["--engine", "pymunk", "--versions", "6.11.1,7.4.0", "--t-end", "-1"], "--t-end"),
    (["--engine", "pymunk", "--versions", "6.11.1,7.4.0", "--case", "nosuchcase"], "unknown case"),
])
def test_bad_input_exits_2_with_one_line(argv, text, tmp_path, capsys):
    assert main(["engine-matrix", *argv, "-o", str(tmp_path / "m.md"), "--cache", str(tmp_path)]) == 2
    _one_line_error(capsys, text)
    assert not (tmp_path / "layers").exists()  # nothing built before the input is checked


# --------------------------------------------------------------------------- the adapters' version switches
@needs_pymunk
@pytest.mark.parametrize("name, settings", [("pymunk-ring", {}), ("pymunk-tangent", {"static_kinetic_switch": True})])
def test_pymunk_6_probe_path_matches_the_copy(name, settings, monkeypatch):
    """pymunk 6's path for N(0) (a second build instead of Space.copy) gives what pymunk 7's copy gives."""
    import engines.pymunk_adapter as adapter

    case = load_case("paper")
    copy = simulate(name, case, t_end=0.05, **settings)
    monkeypatch.setattr(adapter, "_space_copy_keeps_contacts", lambda: False)
    rebuilt = simulate(name, case, t_end=0.05, **settings)
    assert rebuilt.normal_force[0] > 0.1 * case.weight  # N(0), not the 0 of free fall
    for channel in ("q1", "q2", "q2dot", "normal_force", "slip"):
        assert np.array_equal(getattr(copy, channel), getattr(rebuilt, channel)), channel


@needs_exudyn
def test_exudyn_before_1_12_names_give_the_same_run(monkeypatch):
    """The names Exudyn < 1.12 has (physicsMass, solutionSettings, displayGlobalTimers) are still accepted,
    deprecated, by 1.13: the legacy path runs here and must give the same trajectory."""
    import engines.exudyn_adapter as adapter

    case = load_case("paper")
    current = simulate("exudyn", case, t_end=0.05)
    monkeypatch.setattr(adapter, "_legacy_names", lambda: True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        legacy = simulate("exudyn", case, t_end=0.05)
    for channel in ("q1", "q2", "q2dot", "normal_force", "slip"):
        assert np.array_equal(getattr(current, channel), getattr(legacy, channel)), channel
