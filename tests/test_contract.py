"""Every registered model and engine through the same contract checks (comparisons.run.contract)."""

import pytest

from analytic.case import PAPER_SI, Case
from comparisons.run import contract, registry
from engines.base import setting_units

#: Short, coarse runs: the contract checks the interface and basic physics, not accuracy.
CONTRACT_SETTINGS = {name: {"t_end": 0.3} for name in registry.names()}

#: Known deviations: check name -> reason; run as xfail(strict=True), so a fix shows up.
EXPECTED_DEVIATIONS: dict[str, dict[str, str]] = {}


def _cases():
    for name in registry.names():
        reason = registry.unavailable_reason(name)
        for check in contract.ALL_CHECKS:
            marks = []
            if reason:
                marks.append(pytest.mark.skip(reason=reason))
            elif check.__name__ in EXPECTED_DEVIATIONS.get(name, {}):
                marks.append(pytest.mark.xfail(strict=True, reason=EXPECTED_DEVIATIONS[name][check.__name__]))
            yield pytest.param(name, check, id=f"{name}-{check.__name__}", marks=marks)


@pytest.mark.parametrize(("name", "check"), list(_cases()))
def test_contract(name, check):
    check(registry.get(name), CONTRACT_SETTINGS[name])


@pytest.mark.parametrize("name", registry.engine_names())
def test_every_numerical_engine_setting_has_a_unit(name):
    # comparisons.units converts "0.2 ms" and checks its dimension with this table
    if registry.unavailable_reason(name):
        pytest.skip(registry.unavailable_reason(name))
    defaults = registry.get(name).default_settings(Case(**PAPER_SI, name="paper"))
    numeric = {k for k, v in defaults.items() if isinstance(v, (int, float)) and not isinstance(v, bool)}
    units = setting_units(registry.adapter_class(name))
    assert numeric <= set(units), numeric - set(units)
