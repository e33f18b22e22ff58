"""Sweeps: identical tables on either executor, resumable, failures recorded."""

import json

import pytest

from analytic.errors import CaseError, UnknownModel
from comparisons import sweeps

pytest.importorskip("distributed")

PARAMS = {"mu_kinetic": ["0.1", "0.13"], "q2_initial": ["30 deg", "45 deg"]}


def small(t_end=1.0):
    return sweeps.design(["coulomb", "viscous"], PARAMS, t_end=t_end)


def test_design_product_and_zip():
    assert len(small()) == 2 * 2 * 2
    zipped = sweeps.design(["coulomb"], PARAMS, product=False)
    assert [dict(t.overrides) for t in zipped] == [{"mu_kinetic": "0.1", "q2_initial": "30 deg"},
                                                   {"mu_kinetic": "0.13", "q2_initial": "45 deg"}]
    assert len({t.task_id for t in small()}) == 8
    with pytest.raises(CaseError, match="equally many"):
        sweeps.design(["coulomb"], {"mu_kinetic": ["0.1"], "q2_initial": ["1 deg", "2 deg"]}, product=False)
    assert sweeps.parse_param("bearing_radius=1.002 in, 1.05 in") == ("bearing_radius", ["1.002 in", "1.05 in"])


def test_local_and_dask_give_identical_tables(tmp_path):
    local_dir, dask_dir = tmp_path / "local", tmp_path / "dask"
    rows = sweeps.run_sweep(small(), local_dir, progress=False)
    ex, close = sweeps.make_executor("dask", workers=2)
    try:
        sweeps.run_sweep(small(), dask_dir, executor=ex, progress=False)
    finally:
        close()
    assert (local_dir / "sweep.csv").read_bytes() == (dask_dir / "sweep.csv").read_bytes()
    assert all(r["status"] == "ok" for r in rows)
    coulomb = [r for r in rows if r["model"] == "coulomb"]
    assert all(r["q1_frequency_hz"] and 150 < r["q1_frequency_hz"] < 400 for r in coulomb)
    assert (local_dir / "figures" / "mu_kinetic.png").stat().st_size > 5000
    assert len(list((local_dir / "trajectories").glob("*.csv.gz"))) == 8


class CountingExecutor:
    """A synchronous executor that counts submissions."""

    def __init__(self):
        self.submitted = 0

    def submit(self, fn, *args):
        from concurrent.futures import Future

        self.submitted += 1
        fut = Future()
        fut.set_result(fn(*args))
        return fut


def test_rerun_skips_finished_tasks_and_records_failures(tmp_path):
    tasks = sweeps.design(["coulomb"], {"q2_initial": ["10 deg", "170 deg"], "q1_initial": ["0 deg", "170 deg"]},
                          product=False, t_end=0.2)
    ex = CountingExecutor()
    rows = sweeps.run_sweep(tasks, tmp_path, executor=ex, progress=False)
    assert ex.submitted == 2
    failed = [r for r in rows if r["status"] == "failed"]
    assert len(failed) == 1 and "no contact" in failed[0]["error"]
    again = CountingExecutor()
    assert sweeps.run_sweep(tasks, tmp_path, executor=again, progress=False) == rows
    assert again.submitted == 0
    # a damaged record is run again, not trusted
    record = tmp_path / "tasks" / f"{tasks[0].task_id}.json"
    record.write_text("{trunc")
    third = CountingExecutor()
    sweeps.run_sweep(tasks, tmp_path, executor=third, progress=False)
    assert third.submitted == 1 and json.loads(record.read_text())["status"] == "ok"


def test_bad_input_fails_before_any_run(tmp_path):
    with pytest.raises(UnknownModel):
        sweeps.run_sweep(sweeps.design(["coulmb"], {"mu_kinetic": ["0.1"]}), tmp_path, executor=CountingExecutor())
    with pytest.raises(CaseError, match="^bearing_radius"):
        sweeps.run_sweep(sweeps.design(["coulomb"], {"bearing_radius": ["0.5 in"]}), tmp_path, executor=CountingExecutor())


def test_engine_settings_words_and_versions(tmp_path, monkeypatch, capsys):
    pytest.importorskip("exudyn")
    tasks = sweeps.design(["exudyn-stiction"], {"exudyn-stiction.friction_model": ["switch", "bristle"]}, t_end=0.2)
    rows = sweeps.run_sweep(tasks, tmp_path, progress=True)  # stderr is not a terminal here: a line per task
    assert [r["status"] for r in rows] == ["ok", "ok"] and all(r["error"] == "" for r in rows)
    assert all("exudyn 1." in r["versions"] and "bearing-crosscheck" in r["versions"] for r in rows)
    assert "versions" in (tmp_path / "sweep.csv").read_text().splitlines()[0]
    assert (tmp_path / "figures" / "exudyn-stiction.friction_model.png").stat().st_size > 0
    assert capsys.readouterr().err.count("exudyn-stiction.friction_model=") == 2
    # an engine update is a new task, not a reused result
    before = tasks[0].task_id
    monkeypatch.setattr(sweeps, "software", lambda model: {"exudyn": "99"})
    assert tasks[0].task_id != before
