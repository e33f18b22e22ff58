"""The ``bearing-crosscheck`` argument parser: one sub-command per job, errors as one line (exit 2)."""

from __future__ import annotations

import argparse
from pathlib import Path



class _Command:
    """``commands.<name>``, imported when the command runs (not for ``--help``: start-up stays light)."""

    def __init__(self, name: str):
        self.name = name

    def __call__(self, args) -> int:
        from . import commands

        return getattr(commands, self.name)(args)


class _Commands:
    def __getattr__(self, name: str) -> _Command:
        return _Command(name)


commands = _Commands()


class _Version(argparse.Action):
    """``--version``, the installed version read only when asked for."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS, help=None):
        super().__init__(option_strings, dest=dest, default=default, nargs=0, help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        from engines.base import own_version

        print(f"{parser.prog} {own_version()}")  # on stdout, as argparse's own version action
        parser.exit()


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (exit code 2), like every other bad input here."""

    def error(self, message: str):
        self.exit(2, f"error: {self.prog}: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    """The whole command line: the program, its version and one sub-command per job."""
    parser = _Parser(prog="bearing-crosscheck", description="Cross-checks multibody engines against an exact reference for journal-bearing friction (Banerjee & Kane).")
    parser.add_argument("--version", action=_Version, help="show program's version number and exit")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    sub.add_parser("models", help="list every model and engine, and whether it is available").set_defaults(func=commands.cmd_models)

    _add_simulate(sub)
    _add_report(sub)
    _add_compare(sub)
    _add_sweep(sub)
    _add_baseline(sub)
    _add_check(sub)
    _add_engine_matrix(sub)
    _add_suite(sub)
    return parser


def _add_simulate(sub) -> None:
    p = sub.add_parser("simulate", help="run one model or engine and write its trajectory")
    p.add_argument("model", help="model or engine name (see `bearing-crosscheck models`)")
    _case_args(p)
    p.add_argument("--t-end", type=float, default=None, help="simulated time, s (default: the case file's [run] t_end, else 15)")
    p.add_argument("--sample-dt", type=float, default=1e-4, help="output sampling step, s (default 1e-4)")
    p.add_argument("-o", "--output", help="write the trajectory as CSV")
    p.add_argument("--plot", help="write a figure (PNG): paper Fig. 2 for two-angle models, Fig. 3 otherwise")
    p.set_defaults(func=commands.cmd_simulate)


def _add_report(sub) -> None:
    p = sub.add_parser("report", help="compare models and engines with the reference and write the report",
                       description="Writes DIR/index.html, DIR/report.md, DIR/metrics.json and DIR/figures/*.png. "
                                   "Exit code 0: every checked metric passes; 1: some fail (the report is still "
                                   "written); 2: bad input.")
    _case_args(p)
    p.add_argument("--models", help="comma-separated models and engines (default: all registered)")
    p.add_argument("--reference", default="coulomb", help="reference model (default coulomb)")
    p.add_argument("--t-end", type=float, default=None, help="simulated time, s (default: the case file's [run] t_end, else 15)")
    p.add_argument("-o", "--output", metavar="DIR", help="output directory (default reports/<case>/, reports/<case>-modified/ with --set)")
    p.add_argument("--jobs", type=int, default=None, help="worker processes (default: min(2, CPUs)); 1 runs in this process")
    p.add_argument("--timeout", type=float, default=120.0, help="per-run timeout, s (default 120)")
    p.add_argument("--wp-t-end", type=float, default=3.0, help="simulated time of the work-precision runs, s (default 3)")
    p.add_argument("--no-work-precision", action="store_true", help="skip the work-precision study")
    p.add_argument("--no-clearance", action="store_true", help="skip the R/r study of the rolling claim")
    p.add_argument("--readme-snippet", metavar="PATH",
                   help="also write the README snippet (headline figure, discrepancy table), links relative to the current directory")
    p.set_defaults(func=commands.cmd_report)


def _add_compare(sub) -> None:
    p = sub.add_parser("compare", help="metrics of one trajectory CSV against a reference trajectory CSV")
    p.add_argument("reference", help="reference trajectory CSV (written by simulate -o; its meta holds the case)")
    p.add_argument("test", help="trajectory CSV to check (same columns; e.g. exported from another engine)")
    p.set_defaults(func=commands.cmd_compare)


def _add_sweep(sub) -> None:
    p = sub.add_parser("sweep", help="run models over a grid of case values (local processes or Dask)",
                       description="Every run is a (case, model, overrides) task; results in DIR/sweep.csv, trajectories "
                                   "in DIR/trajectories/, a figure per parameter in DIR/figures/. Re-running skips "
                                   "finished tasks.")
    p.add_argument("--case", default="paper", help="built-in case name or path to a case .toml (default paper)")
    p.add_argument("--models", required=True, help="comma-separated models and engines")
    p.add_argument("--param", action="append", default=[], metavar="NAME=V1,V2,...",
                   help="a swept case key with its values and units, e.g. \"bearing_radius=1.002 in,1.05 in\"")
    p.add_argument("--zip", action="store_true", help="pair the values of the parameters in order instead of the product")
    p.add_argument("--t-end", type=float, default=15.0, help="simulated time, s (default 15)")
    p.add_argument("--executor", choices=("local", "dask"), default="local", help="local processes (default) or dask")
    p.add_argument("--scheduler", metavar="ADDRESS", help="an existing Dask scheduler, e.g. tcp://host:8786")
    p.add_argument("--workers", type=int, default=None, help="worker processes (default: all cores)")
    p.add_argument("--timeout", type=float, default=300.0, help="per-task timeout, s (default 300)")
    p.add_argument("-o", "--output", metavar="DIR", help="output directory (default reports/sweeps/<params>/)")
    p.set_defaults(func=commands.cmd_sweep)


def _add_baseline(sub) -> None:
    p = sub.add_parser("baseline", help="record a regression baseline of the engines on a case",
                       description="Runs every engine at its step and at half of it (the drift tolerances), and the "
                                   "reference; writes FILE (default comparisons/baselines/<case>.json) and the curves "
                                   "beside it in FILE-without-.json/<engine>.csv.gz.  With --engines, the other engines "
                                   "of an existing FILE are kept.  Exit 0 written, 1 a run failed, 2 bad input.")
    _case_args(p)
    p.add_argument("--engines", help="comma-separated engines (default: every registered engine)")
    p.add_argument("--t-end", type=float, default=15.0, help="simulated time, s (default 15)")
    p.add_argument("--timeout", type=float, default=600.0, help="per-run timeout, s (default 600)")
    p.add_argument("-o", "--output", metavar="FILE", help="baseline file (default comparisons/baselines/<case>.json)")
    p.set_defaults(func=commands.cmd_baseline)


def _add_check(sub) -> None:
    p = sub.add_parser("check", help="re-run the engines and compare with their baseline (drift table, exit 0/1/2)",
                       description="Each engine re-run in a child process with a timeout and compared with the baseline: "
                                   "tolerance tubes on q2 and N, swing ends, contact event times, every metric.  Exit 0: no "
                                   "drift; 1: drift beyond tolerance or a run failed (obtained files and an overlay PNG are "
                                   "left beside the baseline); 2: bad input or a missing, damaged or mismatched baseline.")
    _case_args(p)
    p.add_argument("--baseline", metavar="FILE", help="baseline file (default comparisons/baselines/<case>.json)")
    p.add_argument("--engines", help="comma-separated engines (default: every engine in the baseline)")
    p.add_argument("--report", metavar="DIR", default=str(Path("reports") / "check"),
                   help="write check-<case>.md and check-<case>.json there (default reports/check; '' for none)")
    p.add_argument("--all", action="store_true", help="print every compared quantity, not only the drifted ones")
    p.add_argument("--no-obtained", action="store_true", help="do not leave *.obtained.* files beside the baseline")
    p.add_argument("--timeout", type=float, default=600.0, help="per-run timeout, s (default 600)")
    p.set_defaults(func=commands.cmd_check)


def _add_engine_matrix(sub) -> None:
    p = sub.add_parser("engine-matrix", help="run the adapters under several real versions of an engine package",
                       description="Builds (or reuses) an isolated layer per version in ~/.cache/bearing-crosscheck/layers/ "
                                   "(pip install --target, $BEARING_CROSSCHECK_CACHE moves it), records a baseline in a "
                                   "child process that imports the layer's package, and tabulates the drift between "
                                   "consecutive versions (Markdown).  Exit 0: no drift; 1: drift or a version that does not "
                                   "install or run (in the table); 2: bad input or a child that imported the wrong version.")
    p.add_argument("--engine", required=True, metavar="PACKAGE", help="the engine package whose versions vary: pymunk, exudyn or mujoco")
    p.add_argument("--versions", required=True, metavar="V1,V2,...", help="versions to compare, in order")
    p.add_argument("--engines", help="comma-separated adapters (default: every adapter of the package)")
    p.add_argument("--case", default="paper", help="built-in case name or path to a case .toml (default paper)")
    p.add_argument("--t-end", type=float, default=15.0, help="simulated time, s (default 15)")
    p.add_argument("--timeout", type=float, default=600.0, help="per-run timeout, s (default 600)")
    p.add_argument("--cache", metavar="DIR", help="cache directory (default ~/.cache/bearing-crosscheck)")
    p.add_argument("-o", "--output", metavar="FILE", help="table (default reports/engine-matrix-<package>.md)")
    p.set_defaults(func=commands.cmd_engine_matrix)


def _case_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--case", default="paper", help="built-in case name or path to a case .toml (default paper)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a case key (\"bearing_radius=1.01 in\") or an engine setting (pymunk-ring.dt=1e-4)")


def _add_suite(sub) -> None:
    p = sub.add_parser("suite", help="run every regime with every engine: the engine x case verdict matrix",
                       description="Runs the built-in regimes (paper, wide-clearance, static-hold, spin-down, high-friction, "
                                   "long-run) with every engine installed and the one-angle models each case file names; "
                                   "writes DIR/index.html, DIR/suite.md, DIR/suite.json and each case's report in DIR/<case>/. "
                                   "Finished runs are kept in DIR/runs/ and not run again when the suite is resumed into "
                                   "the same folder.  Exit 0: every engine passes every regime; 1: some fail (the suite is "
                                   "still written); 2: bad input.")
    p.add_argument("--cases", metavar="LIST", help="comma-separated built-in case names or case files (default: all six)")
    p.add_argument("--models", metavar="LIST", help="comma-separated models and engines (default: every installed engine, "
                                                     "and each case's one-angle models)")
    p.add_argument("--t-end", type=float, default=None, help="simulated time of every case, s (default: each case's [run] t_end)")
    p.add_argument("--executor", choices=("local", "dask"), default="local", help="local processes (default) or dask")
    p.add_argument("--scheduler", metavar="ADDRESS", help="an existing Dask scheduler, e.g. tcp://host:8786")
    p.add_argument("--workers", type=int, default=None, help="worker processes (default: min(2, CPUs))")
    p.add_argument("--timeout", type=float, default=600.0, help="per-run timeout, s (default 600)")
    p.add_argument("-o", "--output", metavar="DIR", default=str(Path("reports") / "suite"),
                   help="output directory (default reports/suite)")
    p.add_argument("--readme-snippet", metavar="PATH", help="also write the README snippet (the verdict matrix)")
    p.set_defaults(func=commands.cmd_suite)
