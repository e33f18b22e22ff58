"""What `engines.base` does for every adapter: the settings' units and zeros, the default alignment
and the output contract (on the toy adapter of tests/plugins/, so that no engine is needed)."""

import pytest

from analytic.case import PAPER_SI, Case
from analytic.errors import CaseError, SimulationError
from comparisons.units import engine_setting
from engines.base import resolve_settings, setting_units
from tests.plugins.toy_engine import ToyPin

CASE = Case(**PAPER_SI, name="paper")


class _Units(ToyPin):
    setting_units = {"gain": ""}
    zero_means = {"gain": "no gain"}

    def default_settings(self, case):
        return {"dt": 1e-4, "gain": 1.0, "mode": "plain"}


def test_units_come_from_the_adapter_and_dt_is_common():
    assert setting_units(_Units) == {"dt": "s", "gain": ""}
    assert setting_units(ToyPin) == {"dt": "s"}


def test_zero_is_allowed_only_where_the_adapter_says_what_it_means():
    assert resolve_settings(_Units(), CASE, {"gain": 0.0})["gain"] == 0.0
    with pytest.raises(CaseError, match=r"gain: must be zero \(no gain\) or positive"):
        resolve_settings(_Units(), CASE, {"gain": -1.0})
    with pytest.raises(CaseError, match="dt: must be a positive finite number"):
        resolve_settings(_Units(), CASE, {"dt": 0.0})


def test_a_quantity_needs_a_setting_with_a_unit():
    assert engine_setting("engines.pymunk-tangent.dt", "0.2 ms") == pytest.approx(2e-4)
    assert engine_setting("engines.pymunk-tangent.normal_readout", "last") == "last"
    with pytest.raises(CaseError, match="not a numerical setting of pymunk-tangent"):
        engine_setting("engines.pymunk-tangent.normal_readout", "2 ms")


def test_one_coefficient_engines_are_aligned_to_mu_s_equal_mu_k_by_default():
    aligned = ToyPin().aligned_case(CASE)
    assert aligned.mu_static == aligned.mu_kinetic == CASE.mu_kinetic != CASE.mu_static


def test_outputs_of_the_wrong_length_are_one_line():
    class Short(ToyPin):
        def _outputs(self, records, t):
            return super()._outputs(records, t)[:7]  # contact_fraction forgotten

    with pytest.raises(SimulationError, match="_outputs returned 7 arrays; the contract is 8: q1, .*contact_fraction"):
        Short().simulate(CASE, t_end=0.01)
