"""Bad input, tried systematically: exit code 2, one line naming the field, no traceback,
and nothing already written in the output folder touched."""

import subprocess
import sys
from pathlib import Path

import pytest

from comparisons.cli import main
from comparisons.units import CASES_DIR

PAPER = (CASES_DIR / "paper.toml").read_text()


def case_file(tmp: Path, old: str, new: str) -> str:
    assert old in PAPER, old
    path = tmp / "bad.toml"
    path.write_text(PAPER.replace(old, new, 1))
    return str(path)


# (argv builder, text expected in the one-line message)
CASE_FILE_EDITS = [
    ('bearing_radius = "1.002 in"', 'bearing_radius = "1.002 s"', "bearing_radius:"),          # wrong dimension
    ('bearing_radius = "1.002 in"', 'bearing_radius = "0.9 in"', "must exceed journal_radius"),  # R <= r
    ('bearing_radius = "1.002 in"', 'bearing_radius = "1 in"', "must exceed journal_radius"),    # R == r
    ('journal_radius = "1 in"', 'journal_radius = "-1 in"', "journal_radius:"),                  # negative size
    ('arm_length = "20 in"', 'arm_length = "-1 in"', "arm_length:"),                             # negative size (0: a balanced rotor)
    ('weight = "10 lbf"', 'weight = "-10 lbf"', "weight:"),                                      # negative weight
    ('weight = "10 lbf"', 'weight = "10 kg"', "weight:"),                                        # mass for a force
    ('centroidal_inertia = "1 lbf*in*s**2"', 'centroidal_inertia = "0 lbf*in*s**2"', "centroidal_inertia:"),
    ('mu_static = 0.15', 'mu_static = 0.1', "mu_static:"),                                       # mu_s < mu_k
    ('mu_kinetic = 0.13', 'mu_kinetic = -0.1', "mu_kinetic:"),
    ('eps_slip = "0.025 in/s"', 'eps_slip = "0.001 in/s"', "eps_slip:"),                         # eps2 <= eps1
    ('eps_roll = "0.005 in/s"', 'eps_roll = "0.005 in"', "eps_roll:"),                           # wrong dimension
    ('journal_radius = "1 in"', 'journal_radius = "nan in"', "journal_radius:"),                 # NaN
    ('journal_radius = "1 in"', 'journal_radius = "inf in"', "journal_radius:"),                 # inf
    ('mu_kinetic = 0.13', 'mu_kinetic = "abc"', "mu_kinetic:"),                                  # non-numeric
    ('journal_radius = "1 in"', 'journal_radius = 1', "needs a unit"),                           # missing unit
    ('journal_radius = "1 in"', 'journal_radius = "1 furlongs_per_fortnight"', "journal_radius:"),  # unknown unit
    ('arm_length = "20 in"', 'arm_lenght = "20 in"', "did you mean 'arm_length'"),               # unknown key
    ('arm_length = "20 in"\n', '', "arm_length: missing"),                                       # missing key
    ('[geometry]', '[geometry', "not valid TOML"),                                               # malformed TOML
    ('q2_initial = "45 deg"', 'q2_initial = "45 m"', "q2_initial:"),
    ('viscous_exponent = 0.85', 'viscous_exponent = 1.5', "viscous_exponent:"),
    ('mu_kinetic = 0.13', 'mu_kinetic = true', "mu_kinetic:"),
]

CLI = [
    (["simulate", "coulmb"], "did you mean 'coulomb'"),                              # unknown model
    (["simulate", "coulomb", "--t-end", "0"], "--t-end:"),                             # t_end <= 0
    (["simulate", "coulomb", "--t-end", "-5"], "--t-end:"),
    (["simulate", "coulomb", "--t-end", "nan"], "--t-end:"),
    (["simulate", "coulomb", "--sample-dt", "0"], "sample_dt:"),                     # absurd sampling
    (["simulate", "coulomb", "--sample-dt", "1e-12"], "sample_dt:"),
    (["simulate", "coulomb", "--sample-dt", "100"], "sample_dt:"),
    (["simulate", "coulomb", "--case", "nonexistent.toml"], "no case file"),         # nonexistent file
    (["simulate", "coulomb", "--case", "papr"], "did you mean 'paper'"),
    (["simulate", "coulomb", "--set", "bearing_radius"], "expected KEY=VALUE"),
    (["simulate", "coulomb", "--set", "bearing_raduis=1 in"], "did you mean 'bearing_radius'"),
    (["simulate", "coulomb", "--set", "bearing_radius=1.002 in*s"], "bearing_radius:"),
    (["simulate", "exudyn", "--set", "exudyn.bogus=1"], "engines.exudyn.bogus"),       # unknown engine setting
    (["simulate", "exudyn", "--set", "exudyn.dt=-1e-4"], "engines.exudyn.dt"),
    (["simulate", "pymunk-tangent", "--set", "pymunk-tangent.dt=3e-5"], "whole multiple"),
    (["simulate", "pymunk-tangent", "--set", "pymunk-tangent.dt=0.1 mm"], "engines.pymunk-tangent.dt: '0.1 mm' has dimension"),
    (["simulate", "pymunk-ring", "--set", "pymunk-ring.segments=8.7"], "must be a whole number"),
    (["simulate", "pymunk-ring", "--set", "pymunk-ring.segments=1e8"], "engines.pymunk-ring.segments"),
    (["simulate", "pymunk-tangent", "--set", "pymunk-tangent.iterations=1e12"], "engines.pymunk-tangent.iterations"),
    (["simulate", "pymunk-tangent", "--set", "pymunk-tangent.static_kinetic_switch=yes"], "expected true or false"),
    (["simulate", "exudyn-stiction", "--set", "exudyn-stiction.friction_model=stribeck"], "engines.exudyn-stiction.friction_model"),
    (["report", "--models", "coulomb,nosuch", "-o", "{out}"], "unknown model 'nosuch'"),
    (["report", "--t-end", "0", "-o", "{out}"], "t-end"),
    (["sweep", "--models", "coulomb", "--param", "bearing_radius", "-o", "{out}"], "--param"),
    (["sweep", "--models", "nosuch", "--param", "mu_kinetic=0.1", "-o", "{out}"], "unknown model"),
    (["sweep", "--models", "coulomb", "--param", "bearing_radius=0.5 in", "-o", "{out}"], "bearing_radius"),
    (["compare", "{truncated}", "{truncated}"], "truncated"),                         # truncated trajectory CSV
    (["simulate", "viscous", "-o", "{dir}"], "is a directory"),                      # output paths, before the run
    (["simulate", "viscous", "-o", "{file}/x.csv"], "is a file, not a directory"),
    (["simulate", "viscous", "--plot", "{out}.xyz"], "expected a file ending in .png"),
    (["report", "-o", "{file}"], "is a file; give a directory"),
    (["report", "--jobs", "0", "-o", "{out}"], "--jobs"),
    (["report", "--wp-t-end", "-1", "-o", "{out}"], "--wp-t-end"),
    (["report", "--set", "exudyn.dt=0", "-o", "{out}"], "engines.exudyn.dt"),     # engine settings, before the run
    (["sweep", "--models", "viscous", "--param", "mu_kinetic=0.1", "-o", "{file}"], "is a file"),
    (["sweep", "--models", "viscous", "--param", "mu_kinetic=0.1", "--t-end", "-1", "-o", "{out}"], "--t-end"),
    (["check", "--report", "{file}"], "is a file; give a directory"),
    (["baseline", "-o", "{file}/b.json"], "is a file, not a directory"),
    (["simulate", "viscous", "--set", "q2_initial=45"], "q2_initial: 45.0 needs a unit"),  # bare angle
    (["simulate", "exudyn", "--set", "exudynn.dt=1e-4"], "did you mean 'exudyn'"),   # misspelt engine
    (["compare", "{missing}", "{missing}"], "cannot read"),
]


def run(argv, capsys):
    code = main(argv)
    err = capsys.readouterr().err.strip()
    return code, err


@pytest.mark.parametrize(("old", "new", "text"), CASE_FILE_EDITS, ids=[e[1][:40] for e in CASE_FILE_EDITS])
def test_bad_case_files(tmp_path, capsys, old, new, text):
    code, err = run(["simulate", "coulomb", "--t-end", "0.01", "--case", case_file(tmp_path, old, new)], capsys)
    assert code == 2, err
    assert text in err and len(err.splitlines()) == 1 and "Traceback" not in err


@pytest.fixture()
def files(tmp_path):
    full = tmp_path / "traj.csv"
    main(["simulate", "viscous", "--t-end", "0.05", "-o", str(full)])
    lines = full.read_text().splitlines()
    truncated = tmp_path / "truncated.csv"
    truncated.write_text("\n".join(lines[: len(lines) // 2]) + "\n")
    (tmp_path / "a_file").write_text("not a directory")
    (tmp_path / "a_dir").mkdir()
    return {"truncated": str(truncated), "missing": str(tmp_path / "missing.csv"), "out": str(tmp_path / "out"),
            "file": str(tmp_path / "a_file"), "dir": str(tmp_path / "a_dir")}


@pytest.mark.parametrize(("argv", "text"), CLI, ids=[" ".join(a[:4]) for a, _ in CLI])
def test_bad_cli_options(files, capsys, argv, text):
    capsys.readouterr()
    code, err = run([a.format(**files) for a in argv], capsys)
    assert code == 2, err
    assert text in err and len(err.splitlines()) == 1 and "Traceback" not in err


@pytest.mark.parametrize("argv", [["simulate"], ["simulate", "coulomb", "--t-end", "abc"], ["nosuchcommand"],
                                  ["sweep", "--param", "mu_kinetic=0.1"], ["check", "--engines"]])
def test_usage_errors_are_one_line_too(argv, capsys):
    with pytest.raises(SystemExit) as info:
        main(argv)
    err = capsys.readouterr().err.strip()
    assert info.value.code == 2 and len(err.splitlines()) == 1 and err.startswith("error: ")


def test_at_least_30_bad_inputs():
    assert len(CASE_FILE_EDITS) + len(CLI) >= 30


def test_existing_outputs_survive_bad_input(tmp_path, capsys):
    out = tmp_path / "keep.csv"
    out.write_text("precious")
    assert main(["simulate", "coulomb", "--t-end", "-1", "-o", str(out)]) == 2
    assert out.read_text() == "precious"
    report_dir = tmp_path / "report"
    report_dir.mkdir()
    (report_dir / "index.html").write_text("old report")
    assert main(["report", "--models", "nosuch", "-o", str(report_dir)]) == 2
    assert (report_dir / "index.html").read_text() == "old report"


def test_no_traceback_from_the_installed_command(tmp_path):
    bad = case_file(tmp_path, 'bearing_radius = "1.002 in"', 'bearing_radius = "1.002 s"')
    proc = subprocess.run([sys.executable, "-m", "comparisons.cli", "simulate", "exudyn", "--case", bad],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
