"""The same command twice gives byte-identical trajectories (the report's metrics.json is
checked the same way in tests/comparisons/test_report.py, the sweep table across executors
in tests/comparisons/test_sweeps.py)."""

import pytest

from comparisons.run import registry
from comparisons.cli import main


@pytest.mark.parametrize("model", ["coulomb", "dahl", "exudyn", "pymunk-tangent", "mujoco", "mujoco-stiction"])
def test_simulate_twice_is_byte_identical(tmp_path, model):
    if registry.unavailable_reason(model):
        pytest.skip(registry.unavailable_reason(model))
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    assert main(["simulate", model, "--t-end", "0.5", "-o", str(a)]) == 0
    assert main(["simulate", model, "--t-end", "0.5", "-o", str(b)]) == 0
    assert a.read_bytes() == b.read_bytes()
    meta_line = a.read_text().splitlines()[0]
    # and the file records what is needed to reproduce it
    needed = ('"versions"', '"case"', '"solver"' if registry.kind(model) == "model" else '"settings"')
    assert all(key in meta_line for key in needed)
