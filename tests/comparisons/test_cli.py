"""The command line: exit codes, one-line errors, outputs."""

import subprocess
import sys

import pytest

from analytic.trajectory import Trajectory
from comparisons.cli import main


def test_models_lists_everything(capsys):
    assert main(["models"]) == 0
    out = capsys.readouterr().out
    for name in ("coulomb", "dahl", "friction-circle", "viscous", "viscous-power", "exudyn", "pymunk-ring"):
        assert name in out


def test_simulate_writes_csv_and_figure(tmp_path, capsys):
    csv, png = tmp_path / "c.csv", tmp_path / "c.png"
    assert main(["simulate", "coulomb", "--t-end", "0.5", "-o", str(csv), "--plot", str(png)]) == 0
    out = capsys.readouterr().out
    assert "phases:" in out and "wall time" in out
    tr = Trajectory.from_csv(csv)
    assert tr.source == "coulomb" and tr.t[-1] == pytest.approx(0.5)
    assert png.stat().st_size > 10_000
    assert main(["simulate", "dahl", "--t-end", "0.2", "--set", "q2_initial=10 deg", "--plot", str(png)]) == 0


@pytest.mark.parametrize("argv, text", [
    (["simulate", "coulmb"], "did you mean 'coulomb'"),
    (["simulate", "coulomb", "--set", "bearing_radius=0.9 in"], "bearing_radius:"),
    (["simulate", "coulomb", "--set", "nonsense"], "expected KEY=VALUE"),
    (["simulate", "coulomb", "--t-end", "-1"], "--t-end: must be a positive number of seconds"),
    (["simulate", "coulomb", "--case", "missing.toml"], "no case file"),
    # a folder that refuses files although os.access says yes (to root, /proc): found before the run
    (["simulate", "viscous", "--t-end", "0.1", "-o", "/proc/bearing-crosscheck/a.csv"], "/proc is not writable"),
    (["report", "--models", "viscous", "-o", "/proc/bearing-crosscheck"], "/proc is not writable"),
])
def test_bad_input_exits_2_with_one_line(argv, text, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert text in err and len(err.splitlines()) == 1 and "Traceback" not in err


def test_console_script_entry_point():
    out = subprocess.run([sys.executable, "-m", "comparisons.cli", "simulate", "viscous", "--t-end", "-3"],
                         capture_output=True, text=True)
    assert out.returncode == 2 and "Traceback" not in out.stderr
    # the quick exit (no interpreter teardown) comes after every output is flushed, into a pipe too
    out = subprocess.run([sys.executable, "-m", "comparisons.cli", "simulate", "viscous", "--t-end", "1"],
                         capture_output=True, text=True)
    assert out.returncode == 0 and "final q1 = n/a" in out.stdout
    assert "samples; wall time" in out.stdout.splitlines()[-1] and out.stdout.endswith(" s\n")  # the last line, whole


def test_an_output_that_cannot_be_written_is_one_line_and_exit_2():
    """stdout on a full disk (/dev/full): one line on stderr, exit 2, no traceback (--version too, which
    goes to stdout; argparse itself ignores a --help it could not write)."""
    for argv in (["models"], ["--version"]):
        with open("/dev/full", "w") as full:
            out = subprocess.run([sys.executable, "-m", "comparisons.cli", *argv], stdout=full, stderr=subprocess.PIPE,
                                 text=True)
        assert out.returncode == 2 and "Traceback" not in out.stderr, argv
        assert len(out.stderr.strip().splitlines()) == 1
        assert out.stderr.startswith("error: could not write the output: No space left on device")
    out = subprocess.run([sys.executable, "-m", "comparisons.cli", "--version"], capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout.startswith("bearing-crosscheck ") and not out.stderr


def test_compare_names_versions_and_a_case_mismatch(tmp_path, capsys):
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    assert main(["simulate", "viscous", "--t-end", "1", "-o", str(a)]) == 0
    assert main(["simulate", "viscous", "--t-end", "0.8", "--set", "bearing_radius=1.05 in", "-o", str(b)]) == 0
    capsys.readouterr()
    main(["compare", str(a), str(a)])
    same = capsys.readouterr().out
    assert "numpy" in same and "warning" not in same and "common span" not in same
    main(["compare", str(a), str(b)])
    out = capsys.readouterr().out
    assert "warning: the two runs are not of the same case (bearing_radius" in out and "0 to 0.8 s" in out
