"""Engine faults stay in their row: exceptions, crashes and hangs in a child process."""

import dataclasses
import os

import numpy as np
import pytest

from analytic.trajectory import Trajectory
from comparisons import load_case
from comparisons.run import registry
from comparisons.run.runner import RunFailure, incomplete, run_here, run_isolated
from tests.fake_engines import MISSING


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


def test_in_process_runs_contain_their_failures_too(register_engines):
    case = load_case("paper")
    out = run_here("viscous", case, -1.0)
    assert isinstance(out, RunFailure) and out.kind == "bad-input" and "t_end" in out.message
    out = run_here("coulomb", case, 3.0, max_events=3)
    assert out.kind == "exception" and "max_events" in out.message
    register_engines(MISSING)
    out = run_here("fake-missing", case, 1.0)
    assert out.kind == "unavailable" and "pip install bc-no-such-package" in out.message


def test_in_process_timeout_is_checked_at_each_progress_report():
    # the reference reports progress at the end of every mode (about 9 per simulated second in
    # the first 15 s, hundreds later): a 60 s run takes ~2 s, ten times the 0.2 s limit
    seen = []
    out = run_here("coulomb", load_case("paper"), 60.0, progress=lambda t, te: seen.append(t), timeout=0.2, sample_dt=None)
    assert isinstance(out, RunFailure) and out.kind == "timeout" and out.wall_time < 5
    assert seen and all(0 < t < 60.0 for t in seen)


def test_progress_comes_through_the_pipe():
    seen = []
    tr = run_isolated("coulomb", load_case("paper"), 2.0, progress=lambda t, te: seen.append((t, te)))
    assert isinstance(tr, Trajectory) and seen and seen == sorted(seen) and all(te == 2.0 for _, te in seen)


def test_incomplete_names_nan_and_early_stops():
    tr = run_here("viscous", load_case("paper"), 0.2)
    assert incomplete(tr, 0.2) is None
    assert incomplete(tr, 0.3)[0] == "stopped"
    bad = dataclasses.replace(tr, q2=np.where(tr.t < tr.t[5], tr.q2, np.nan))
    assert incomplete(bad, 0.2) == ("nan", f"non-finite q2 from t = {tr.t[5]:.6g} s")
