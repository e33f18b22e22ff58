"""The report reads the committed sensitivity studies (comparisons/report/sensitivity.py): what a
setting flips and moves, and when a study no longer describes the adapter or engine installed."""

import hashlib
import inspect
import json
from pathlib import Path

import pytest

from comparisons.report import sensitivity as S
from comparisons.run import registry

ENGINE = "pymunk-tangent"


def _row(setting, value, failed=(), amp=0.0, with_=None, status="ok"):
    metrics = {"swing_amplitude_error": {"value": amp, "tolerance": 0.1, "passed": abs(amp) <= 0.1},
               "q1_range_error": {"value": 1.0, "tolerance": None, "passed": None}}
    return {"setting": setting, "value": value, "with": with_ or {}, "status": status, "message": "boom" if status != "ok" else "",
            "metrics": metrics if status == "ok" else {}, "failed": list(failed), "wall_time": 1.0}


def _study(tmp_path, sha=None, versions=None):
    source = Path(inspect.getsourcefile(registry.adapter_class(ENGINE)))
    doc = {"schema": 1, "engine": ENGINE, "case": "paper", "t_end": 15.0, "created": "2026-12-17T00:00:00Z",
           "commit": {"head": "0123456789abcdef", "adapter_modified": False},
           "adapter": {"sha256": sha or hashlib.sha256(source.read_bytes()).hexdigest()},
           "versions": versions or {}, "moved_threshold": 0.1,
           "rows": [_row("preset", "expert"), _row("preset", "stock", status="failed", failed=["run"]),
                    _row("elasticity", 0.0, failed=["swing_amplitude_error"], amp=0.3), _row("elasticity", 1.0, amp=0.001),
                    _row("iterations", 30, amp=0.0)]}
    (tmp_path / f"{ENGINE}.json").write_text(json.dumps(doc))
    return S.load_study(ENGINE, tmp_path)


def test_flips_and_moves_against_the_expert_row(tmp_path):
    st = _study(tmp_path)
    assert st.preset_verdict("expert") == "pass" and st.preset_verdict("stock") == "run failed (boom)"
    elasticity, iterations = st.sweeps()
    assert elasticity.values == ["0", "1"] and elasticity.flips == {"swing_amplitude_error": ["0"]}
    assert elasticity.moved["swing_amplitude_error"] == pytest.approx((0.0, 0.3, 3.0))
    assert iterations.flips == {} and iterations.moved == {}
    row = S.decides_rows({ENGINE: st})[0]
    assert row[3] == "elasticity: swing_amplitude_error at 0" and row[4] == "iterations"


def test_a_study_older_than_the_adapter_or_its_engine_says_so(tmp_path):
    if registry.unavailable_reason(ENGINE):
        pytest.skip(registry.unavailable_reason(ENGINE))
    assert _study(tmp_path).standing == ""
    assert "older than the adapter" in _study(tmp_path, sha="0" * 64).standing
    old = _study(tmp_path, versions={"pymunk": "0.0.1"})
    assert old.version_changes["pymunk"][0] == "0.0.1" and "made with pymunk 0.0.1 (installed:" in old.standing


def test_no_study_is_no_row(tmp_path):
    assert S.load_study(ENGINE, tmp_path) is None
    (tmp_path / f"{ENGINE}.json").write_text("{not json")
    assert S.load_studies([ENGINE], tmp_path) == {}


def test_every_committed_study_is_readable():
    for path in sorted(S.STUDIES.glob("*.json")):
        st = S.load_study(path.stem)
        assert st is not None and st.preset_verdict("expert") and st.sweeps(), path
