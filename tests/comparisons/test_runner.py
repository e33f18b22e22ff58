"""The one child-process runner (comparisons.run.runner): engine faults stay in their row (exceptions,
crashes and hangs in a child process), in every mode, for simulations and for any other job."""

import dataclasses
import os

import numpy as np
import pytest

from analytic.trajectory import Trajectory
from comparisons import load_case
from comparisons.run import registry
from comparisons.run.runner import Job, RunFailure, incomplete, run_here, run_isolated, run_jobs, simulation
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


def _environment_value(name, progress=None):
    if progress is not None:
        progress(0.5, 1.0)
    return os.environ.get(name)


def _exit(code):
    os._exit(code)


def _sleep_forever():
    import time

    while True:
        time.sleep(0.05)


def test_fresh_mode_runs_in_a_new_interpreter_with_the_given_environment():
    env = {**os.environ, "BC_RUNNER_TEST": "from the parent's env argument"}
    seen = []
    out = run_jobs([Job("env", _environment_value, ("BC_RUNNER_TEST",)), Job("crash", _exit, (5,)),
                    Job("hang", _sleep_forever)], workers=3, timeout=20.0, mode="fresh", env=env,
                   events=lambda event, job, info: seen.append((event, job.key if job else None)))
    assert out["env"].ok and out["env"].value == "from the parent's env argument"
    assert out["crash"].status == "failed" and "exit code 5" in out["crash"].message
    assert out["hang"].status == "timeout"
    assert ("progress", "env") in seen and seen[0] == ("plan", None) and sum(e == "done" for e, _ in seen) == 3


def test_a_simulation_in_a_fresh_interpreter_is_the_one_here():
    case = load_case("paper")
    job = simulation("viscous", "viscous", case, 0.3)
    fresh = run_jobs([job], mode="fresh")["viscous"]
    here = run_jobs([job], mode="here")["viscous"]
    assert fresh.ok and here.ok and np.array_equal(fresh.trajectory.q2, here.trajectory.q2)


def test_any_job_fails_as_one_line_and_the_heaviest_starts_first():
    def boom():
        raise ValueError("no good\nsecond line")

    starts = []
    out = run_jobs([Job("light", lambda: 1, weight=1.0), Job("heavy", boom, weight=9.0)], workers=1, mode="fork",
                   events=lambda e, j, i: starts.append(j.key) if e == "start" else None)
    assert starts == ["heavy", "light"] and out["light"].value == 1
    assert out["heavy"].status == "failed" and out["heavy"].message.startswith("ValueError: no good")
    assert "\n" not in out["heavy"].message


def test_a_job_that_returns_none_is_done_and_the_parents_objects_come_back_by_reference():
    """A forked job whose result is None is finished, not still running; a job's ``shared`` objects (the
    parent's, inherited by the child) come back as the parent's own objects, not copies; and
    `comparisons.run.sharing` writes them as their keys only: a few bytes."""
    from comparisons.run import sharing

    tr = run_here("viscous", load_case("paper"), 1.0)
    shared = {"viscous": tr, "viscous.t": tr.t}
    out = run_jobs([Job("none", lambda: None), Job("sent", lambda: {"run": tr, "t": tr.t, "n": 3}, shared=shared)],
                   workers=2, mode="fork", timeout=30)
    assert out["none"].ok and out["none"].value is None
    back = out["sent"].value
    assert back["run"] is tr and back["t"] is tr.t and back["n"] == 3
    sent = sharing.dumps({"run": tr, "n": 3}, shared)
    assert len(sent.data) < 200 < tr.t.nbytes and not sent.spans
    assert sharing.loads(sent, shared)["run"] is tr


def test_a_childs_large_arrays_come_back_through_the_spill_file_not_the_pipe(monkeypatch, tmp_path):
    """Arrays the child made (at least `SPILL_MIN_BYTES`) are written to the parent's spill file and
    come back equal to the bit, in their order, dtype and layout, writable, with no file descriptor
    kept once the spill is closed; small ones stay in the pickle; a spill that cannot be written (a full
    folder) sends everything through the pipe instead."""
    import os

    import numpy as np

    from comparisons.run import sharing

    def made():
        big = np.sin(np.arange(400_000, dtype=np.float64))
        return {"big": big, "fortran": np.asfortranarray(big[:300_000].reshape(1000, 300)),
                "phase": np.array(["sliding"] * 50_000, dtype="<U10"), "small": np.arange(10)}

    def sent_back() -> tuple[sharing.Sent, dict]:
        spill = sharing.Spill()
        try:
            out = run_jobs([Job("made", lambda: sharing.dumps(made(), {}, spill))], workers=1, mode="fork", timeout=30)
            return out["made"].value, sharing.loads(out["made"].value, {}, spill)
        finally:
            spill.close()

    fds = len(os.listdir("/proc/self/fd"))
    sent, back = sent_back()
    assert len(sent.spans) == 3 and len(sent.data) < 2000
    assert len(os.listdir("/proc/self/fd")) == fds
    want = made()
    for key, a in want.items():
        assert back[key].dtype == a.dtype and back[key].shape == a.shape and back[key].tobytes("A") == a.tobytes("A")
    assert back["fortran"].flags.f_contiguous
    back["big"][0] = 7.0
    assert back["big"][0] == 7.0

    def full(self, data):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(sharing.Spill, "write", full)
    sent, back = sent_back()
    assert not sent.spans and len(sent.data) > want["big"].nbytes
    assert all(back[key].tobytes("A") == a.tobytes("A") for key, a in want.items())

def test_a_spill_folder_that_refuses_files_falls_back_to_the_temporary_folder(monkeypatch):
    """/dev/shm mounted read-only (os.access says yes to root): the spill goes to the temporary folder."""
    import tempfile

    import numpy as np

    from comparisons.run import sharing

    real = tempfile.TemporaryFile

    def refusing(*args, dir=None, **kwargs):
        if dir == "/dev/shm":
            raise OSError(30, "Read-only file system")
        return real(*args, dir=dir, **kwargs)

    monkeypatch.setattr(tempfile, "TemporaryFile", refusing)
    spill = sharing.Spill()
    try:
        big = np.arange(300_000, dtype=np.float64)
        sent = sharing.dumps(big, {}, spill)
        assert sent.spans and np.array_equal(sharing.loads(sent, {}, spill), big)
    finally:
        spill.close()
