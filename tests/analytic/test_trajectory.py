"""Trajectory: validation, segments, resampling across switches, CSV round trip."""

import numpy as np
import pytest

from analytic.trajectory import Trajectory, TrajectoryFormatError, uniform_grid


def make(t, q2, phase, q2dot=None):
    n = len(t)
    z = np.zeros(n)
    return Trajectory(np.asarray(t, float), z, np.asarray(q2, float), z, z if q2dot is None else np.asarray(q2dot, float),
                      z + 1, z, np.asarray(phase), {"model": "demo", "events": [{"t": 1.0, "kind": "rolling_start"}]})


def test_resample_never_interpolates_across_a_switch():
    tr = make([0, 1, 1, 2], [0, 1, 5, 5], ["sliding", "sliding", "rolling", "rolling"])
    out = tr.resample(np.array([0.5, 0.999, 1.0, 1.5]))
    assert out.q2[1] < 1.0 + 1e-9  # still the first segment's line
    assert out.q2[2] == 5.0 and out.q2[3] == 5.0  # at the break: the state after it
    assert list(out.phase) == ["sliding", "sliding", "rolling", "rolling"]


def test_resample_hermite_is_exact_for_cubics():
    t = np.linspace(0, 1, 11)
    q, qd = t**3 - t, 3 * t**2 - 1
    tr = make(t, q, ["sliding"] * 11, qd)
    tq = np.linspace(0, 1, 97)
    np.testing.assert_allclose(tr.resample(tq).q2, tq**3 - tq, atol=1e-14)


def test_resample_outside_range_is_an_error():
    with pytest.raises(ValueError, match="within"):
        make([0, 1], [0, 1], ["sliding"] * 2).resample(np.array([1.5]))


def test_csv_round_trip_is_exact(tmp_path):
    rng = np.random.default_rng(0)
    t = np.sort(rng.uniform(0, 1, 50))
    tr = make(t, rng.normal(size=50), rng.choice(["sliding", "rolling", "transition"], 50))
    path = tmp_path / "t.csv"
    tr.with_meta(n_samples=50).to_csv(path)
    back = Trajectory.from_csv(path)
    for name in ("t", "q1", "q2", "q1dot", "q2dot", "normal_force", "slip"):
        assert np.array_equal(getattr(back, name), getattr(tr, name))
    assert np.isnan(back.friction_work).all()
    assert (back.phase == tr.phase).all() and back.meta["model"] == "demo"
    assert back.events["rolling_start"].tolist() == [1.0]


def test_truncated_csv_is_rejected(tmp_path):
    path = tmp_path / "t.csv"
    make(np.arange(10.0), np.zeros(10), ["sliding"] * 10).with_meta(n_samples=10).to_csv(path)
    text = path.read_text().splitlines()
    path.write_text("\n".join(text[:-3]) + "\n")
    with pytest.raises(TrajectoryFormatError, match="truncated"):
        Trajectory.from_csv(path)
    path.write_text("\n".join(text[:6]) + "\n0.1,0.2\n")
    with pytest.raises(TrajectoryFormatError, match="truncated or damaged"):
        Trajectory.from_csv(path)
    with pytest.raises(TrajectoryFormatError, match="cannot read"):
        Trajectory.from_csv(tmp_path / "missing.csv")


def test_bad_shapes_and_labels():
    with pytest.raises(ValueError, match="shape"):
        Trajectory(np.zeros(3), *[np.zeros(2)] * 6, np.array(["sliding"] * 3))
    with pytest.raises(ValueError, match="unknown labels"):
        make([0, 1], [0, 0], ["sliding", "stuck"])


def test_phase_intervals_and_segments():
    tr = make([0, 1, 1, 2, 3], [0] * 5, ["sliding", "sliding", "rolling", "rolling", "sliding"])
    assert tr.phase_intervals() == [("sliding", 0.0, 1.0), ("rolling", 1.0, 3.0), ("sliding", 3.0, 3.0)]
    assert tr.segment_starts.tolist() == [0, 2, 4]


def test_uniform_grid():
    g = uniform_grid(1.0, 1e-4)
    assert g.size == 10_001 and g[-1] == pytest.approx(1.0)
