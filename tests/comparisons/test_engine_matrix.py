"""The version matrix (issue 5): real pymunk versions in isolated layers, the same adapter in each,
and the adapters' small version switches.

`test_two_real_pymunk_versions` downloads the pymunk 6.11.1 and 7.4.0 wheels from PyPI once (a few
MB) into ~/.cache/bearing-crosscheck/layers/ and reuses them afterwards; 1 s of the paper case
per version keeps it at ~10 s.
"""

import subprocess
import sys
import warnings
from pathlib import Path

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


# --------------------------------------------------------------------------- split releases (mujoco >= 4.0)
needs_mujoco = pytest.mark.skipif(registry.unavailable_reason("mujoco") is not None, reason="mujoco not installed")


@pytest.mark.parametrize("package, version, expected", [
    ("mujoco", "2.3.7", ["mujoco==2.3.7"]),
    ("mujoco", "3.17.0", ["mujoco==3.17.0"]),
    ("mujoco", "4.0.0", ["mujoco==4.0.0", "mujoco-core==4.0.0"]),
    ("mujoco", "4.1.0", ["mujoco==4.1.0", "mujoco-core==4.1.0"]),
    ("pymunk", "7.4.0", ["pymunk==7.4.0"]),
])
def test_a_split_release_installs_its_core_package_with_it(package, version, expected):
    assert layers.install_requirements(package, version) == expected


def test_a_split_release_is_one_pip_call_into_a_fresh_directory(tmp_path, monkeypatch):
    # mujoco 4.x: `mujoco` alone would import the environment's mujoco-core, and a second call into the
    # same target is skipped by pip; so the builder gives both in its first call, into an empty directory
    calls = []

    def pip(args, timeout=900.0):
        target = Path(args[args.index("--target") + 1])
        calls.append((list(args), sorted(p.name for p in target.iterdir())))
        info = target / "mujoco-4.1.0.dist-info"
        info.mkdir()
        (info / "METADATA").write_text("Metadata-Version: 2.1\nName: mujoco\nVersion: 4.1.0\n")
        return subprocess.CompletedProcess(args, 0, "", "")

    monkeypatch.setattr(layers, "_pip", pip)
    layer = layers.build_layer("mujoco", "4.1.0", root=tmp_path)
    assert layer.status == "built" and len(calls) == 1
    args, before = calls[0]
    assert args[-2:] == ["mujoco==4.1.0", "mujoco-core==4.1.0"] and "--no-deps" in args and before == []


@needs_mujoco
def test_check_isolation_finds_the_layers_own_bindings(tmp_path):
    import mujoco._functions

    site = Path(mujoco._functions.__file__).resolve().parents[1]  # the environment's site-packages as a "layer"
    found = layers.check_isolation("mujoco", site)
    assert found["mujoco._functions"] == str(Path(mujoco._functions.__file__).resolve())
    assert layers.check_isolation("pymunk", tmp_path) == {}  # nothing to check for an unsplit package
    with pytest.raises(layers.LayerError) as info:
        layers.check_isolation("mujoco", tmp_path)
    assert "outside the layer" in str(info.value) and "\n" not in str(info.value)


@needs_mujoco
def test_a_child_whose_layer_lacks_the_core_package_fails_with_one_line(tmp_path):
    # A layer with only the meta-package (as `pip install --target L --no-deps mujoco==4.1.0` leaves it):
    # its mujoco/__init__.py extends __path__, so `import mujoco` runs the environment's bindings.  The
    # child run of `engine-matrix` refuses it, one line, before simulating.
    layer = tmp_path / "mujoco-4.1.0"
    (layer / "mujoco").mkdir(parents=True)
    (layer / "mujoco" / "__init__.py").write_text(
        "from pkgutil import extend_path\n__path__ = extend_path(__path__, __name__)\n"
        "import importlib.util, sys\n"
        "_real = [p for p in __path__ if not p.startswith(%r)][0]\n"
        "_spec = importlib.util.spec_from_file_location('mujoco', _real + '/__init__.py', submodule_search_locations=__path__)\n"
        "_spec.loader.exec_module(sys.modules['mujoco'])\n" % str(layer))
    code = ("from comparisons import load_case\nfrom comparisons.regression import matrix\n"
            "import mujoco, sys\nassert mujoco.__file__.startswith(sys.argv[1]), mujoco.__file__\n"
            "try:\n    matrix.layer_run('mujoco', load_case('paper'), 0.01)\nexcept Exception as exc:\n"
            "    print(type(exc).__name__ + ': ' + str(exc))\n")
    env = layers.child_env(layer)
    proc = subprocess.run([sys.executable, "-c", code, str(layer)], capture_output=True, text=True, env=env, timeout=300)
    out = proc.stdout.strip().splitlines()
    assert proc.returncode == 0 and len(out) == 1, proc.stdout + proc.stderr
    assert out[0].startswith("LayerError: engine-matrix: mujoco._functions was imported from ") and "outside the layer" in out[0]
