"""Real engines misconfigured on purpose: the report keeps every other row.

(Fake engines that raise, return NaN, hang or crash are in test_report.py; these use the
real adapters.)"""

import pytest

from comparisons.report import Comparison, run_comparison
from comparisons.run import registry

pytestmark = pytest.mark.skipif(registry.unavailable_reason("exudyn") is not None, reason="exudyn not installed")


def test_a_blown_up_engine_and_a_timed_out_engine_are_rows():
    # an undamped penalty contact at this stiffness rings until Exudyn's Newton iteration fails
    comp = Comparison(models=["exudyn", "dahl"], t_end=1.0, work_precision=None, clearance=None, claims=False,
                      overrides={"exudyn.damping_ratio": 0.0, "exudyn.contact_stiffness": 8.76e7})
    rows = {p.model: p for p in run_comparison(comp, jobs=2, timeout=60.0).pairs}
    assert rows["exudyn"].status == "failed" and "SolveDynamic terminated" in rows["exudyn"].message
    assert rows["dahl"].status == "ok"
    # a time limit stops the engine, not the comparison: at a 1e-5 s step Exudyn needs ~3 s for
    # 3 s simulated, the reference ~0.1 s and Dahl ~0.02 s, so 1.5 s leaves 2x margin both ways
    comp = Comparison(models=["exudyn", "dahl"], t_end=3.0, work_precision=None, clearance=None, claims=False,
                      overrides={"exudyn.dt": 1e-5})
    rows = {p.model: p for p in run_comparison(comp, jobs=2, timeout=1.5).pairs}
    assert rows["exudyn"].status == "timeout"
    assert rows["dahl"].status == "ok"
