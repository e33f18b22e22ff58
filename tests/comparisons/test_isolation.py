"""Engine faults stay in their row: exceptions, crashes and hangs in a child process."""

import os

import pytest

from analytic.trajectory import Trajectory
from comparisons import load_case, registry
from comparisons.isolation import RunFailure, run_isolated


def test_result_comes_back_whole():
    tr = run_isolated("viscous", load_case("paper"), 0.2)
    assert isinstance(tr, Trajectory) and tr.t[-1] == pytest.approx(0.2)


def test_bad_input_and_exceptions_are_reported():
    out = run_isolated("viscous", load_case("paper"), -1.0)
    assert isinstance(out, RunFailure) and out.kind == "bad-input" and "t_end" in out.message
    out = run_isolated("coulomb", load_case("paper"), 3.0, max_events=3)
    assert out.kind == "exception" and "max_events" in out.message and "\n" not in out.message


def test_timeout_kills_the_run():
    out = run_isolated("coulomb", load_case("paper"), 60.0, timeout=0.3, sample_dt=1e-5)
    assert out.kind == "timeout" and out.wall_time < 5


def test_a_crash_is_reported(monkeypatch):
    sim = registry.get("viscous")
    monkeypatch.setattr(type(sim), "simulate", lambda self, case, t_end=1.0, **kw: os._exit(11))
    out = run_isolated("viscous", load_case("paper"), 0.1)
    assert out.kind == "crash" and "exit code 11" in out.message


@pytest.mark.skipif(registry.unavailable_reason("pymunk-tangent") is not None, reason="pymunk not installed")
def test_engine_blow_up_is_one_row():
    # a 10 ms step is ~100x too large for a 0.05 mm clearance: the journal goes through
    # the bore, the adapter says so in one line, and the parent carries on
    out = run_isolated("pymunk-tangent", load_case("paper"), 0.5, timeout=60, dt=0.01, sample_dt=0.01)
    assert isinstance(out, RunFailure) and out.kind == "exception"
    assert "step" in out.message and "\n" not in out.message
