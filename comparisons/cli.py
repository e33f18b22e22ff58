"""The ``bearing-crosscheck`` command line.

Exit codes: 0 success, 1 a run failed or a check did not pass, 2 bad input (one line
on stderr, no traceback).
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Sequence

from analytic.errors import BearingError, SimulationError
from engines.base import own_version


def _overrides(pairs: Sequence[str]) -> dict[str, str]:
    out = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key.strip():
            raise BearingError(f"--set {pair!r}: expected KEY=VALUE, e.g. --set \"bearing_radius=1.01 in\"")
        value = value.strip()
        try:
            out[key.strip()] = float(value)
        except ValueError:
            out[key.strip()] = value
    return out


def _progress_bar(label: str):
    from tqdm import tqdm

    bar = tqdm(total=100, desc=label, unit="%", file=sys.stderr, disable=None, leave=False,
               bar_format="{desc}: {percentage:3.0f}%|{bar}|")

    def update(t: float, t_end: float) -> None:
        bar.n = int(100 * t / t_end)
        bar.set_description_str(f"{label} t={t:.2f}/{t_end:g} s", refresh=True)

    return bar, update


#: Figure formats matplotlib writes without extra packages.
FIGURE_SUFFIXES = (".png", ".pdf", ".svg", ".jpg", ".jpeg", ".eps", ".ps", ".tif", ".tiff", ".webp")


def _writable_parent(path: Path, flag: str) -> None:
    parent = next((a for a in path.absolute().parents if a.exists()), None)
    if parent is not None and not parent.is_dir():
        raise BearingError(f"{flag} {path}: {parent} is a file, not a directory")
    if parent is not None and not os.access(parent, os.W_OK):
        raise BearingError(f"{flag} {path}: {parent} is not writable")


def _output_file(path: str | None, flag: str, suffixes: Sequence[str] = ()) -> Path | None:
    """A file the command will write, checked before anything runs."""
    if path is None:
        return None
    p = Path(path)
    if p.is_dir() or path.endswith(("/", "\\")):
        raise BearingError(f"{flag} {path}: is a directory; give a file name")
    if suffixes and not p.name.lower().endswith(tuple(suffixes)):
        raise BearingError(f"{flag} {path}: expected a file ending in {', '.join(suffixes)}")
    _writable_parent(p, flag)
    return p


def _output_dir(path: str | Path, flag: str) -> Path:
    """A directory the command will write into, checked before anything runs."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise BearingError(f"{flag} {path}: is a file; give a directory")
    _writable_parent(p, flag)
    return p


def _count(value: int | None, flag: str) -> int | None:
    if value is not None and value < 1:
        raise BearingError(f"{flag}: must be at least 1, got {value}")
    return value


def cmd_models(args) -> int:
    from .run import registry

    rows = registry.describe()
    width = max(len(r["name"]) for r in rows)
    for r in rows:
        print(f"{r['name']:<{width}}  {r['kind']:<6}  {r['available']:<4}  {r['description']}")
    return 0


def cmd_simulate(args) -> int:
    from . import plotting
    from .run import registry
    from .units import load_case

    case = load_case(args.case, **_overrides(args.set))
    sim = registry.get(args.model)
    _output_file(args.output, "-o", (".csv", ".csv.gz"))
    _output_file(args.plot, "--plot", FIGURE_SUFFIXES)
    options = {"sample_dt": args.sample_dt}
    if registry.kind(args.model) == "engine":
        bar, options["progress"] = _progress_bar(args.model)
    else:
        bar = None
    registry.check_options(sim, options)
    try:
        tr = sim.simulate(case, t_end=args.t_end, **options)
    finally:
        if bar is not None:
            bar.close()
    n_phases = len(tr.phase_intervals())
    counts = {p: sum(1 for q, *_ in tr.phase_intervals() if q == p) for p in ("sliding", "rolling", "transition")}
    import numpy as np

    q1 = "n/a" if np.isnan(tr.q1[-1]) else f"{np.degrees(tr.q1[-1]):.4f} deg"
    print(f"{tr.source} on case {case.name!r}, t_end = {args.t_end:g} s: {tr.meta.get('message', '')}")
    print(f"  final q1 = {q1}, q2 = {np.degrees(tr.q2[-1]):.4f} deg, q2' = {np.degrees(tr.q2dot[-1]):.4f} deg/s")
    print(f"  phases: {n_phases} ({', '.join(f'{k} {v}' for k, v in counts.items())}); "
          f"{len(tr.meta.get('events', []))} events; {len(tr)} samples; wall time {tr.meta['wall_time']:.3f} s")
    if args.output:
        tr.to_csv(args.output)
        print(f"  trajectory written to {args.output}")
    if args.plot:
        fig = plotting.paper_figure_2(tr) if tr.meta.get("capabilities", {}).get("two_angles", True) and not np.all(np.isnan(tr.q1)) else plotting.paper_figure_3([tr])
        Path(args.plot).parent.mkdir(parents=True, exist_ok=True)
        plotting.save(fig, args.plot)
        print(f"  figure written to {args.plot}")
    return 0 if tr.meta.get("status", 0) == 0 else 1


def cmd_report(args) -> int:
    """Run the comparison and write the report; 0 all pass, 1 some fail (report still written), 2 bad input."""
    from . import report
    from .report import ClearanceStudy, Comparison, WorkPrecision, run_comparison
    from .run.progress import ProgressPrinter

    models = None if args.models is None else [m.strip() for m in args.models.split(",") if m.strip()]
    _positive(args.t_end, "--t-end")
    _positive(args.timeout, "--timeout")
    _positive(args.wp_t_end, "--wp-t-end")
    _count(args.jobs, "--jobs")
    _output_file(args.readme_snippet, "--readme-snippet", (".md",))
    comp = Comparison(
        case=args.case, models=models, reference=args.reference, t_end=args.t_end, overrides=_overrides(args.set),
        work_precision=None if args.no_work_precision else WorkPrecision(t_end=min(args.wp_t_end, args.t_end)),
        clearance=None if args.no_clearance else ClearanceStudy(t_end=args.t_end),
    )
    from .units import load_case

    case = load_case(comp.case, **dict(comp.overrides))  # bad input fails here, before anything runs
    default = Path("reports") / (case.name + ("-modified" if comp.overrides else ""))  # never the committed example
    outdir = _output_dir(args.output if args.output else default, "-o")
    printer = ProgressPrinter()
    try:
        result = run_comparison(comp, jobs=args.jobs, timeout=args.timeout, progress=printer)
    finally:
        printer.close()
    print("writing figures and tables ...", file=sys.stderr)
    report.write_report(result, outdir, snippet=args.readme_snippet)
    print(report.summary_text(result, outdir))
    return result.exit_code


def cmd_compare(args) -> int:
    """Metrics of one trajectory file against another (e.g. a third engine's export); 0 all pass, 1 some fail."""
    from analytic.case import Case
    from analytic.trajectory import Trajectory

    from . import metrics

    ref, test = Trajectory.from_csv(args.reference), Trajectory.from_csv(args.test)
    try:
        case = Case.from_dict(ref.meta["case"])
    except (KeyError, TypeError, BearingError) as exc:
        raise BearingError(f"{args.reference}: its meta has no valid case ({exc}); write it with bearing-crosscheck simulate -o") from None
    try:
        result = metrics.compare_pair(case, ref, test, kind="engine")
    except ValueError as exc:
        raise BearingError(f"compare: {exc}") from None
    width = max(len(m.name) for m in result.metrics)
    print(f"{test.source} against {ref.source} on case {case.name!r}")
    for tr in (ref, test):
        versions = ", ".join(f"{k} {v}" for k, v in sorted(tr.meta.get("versions", {}).items())) or "not recorded"
        print(f"  {tr.meta.get('model', '?')} ({tr.source}): {versions}")
    try:
        other = Case.from_dict(test.meta["case"]).physical()
    except (KeyError, TypeError, BearingError):
        other = None
    differ = [k for k, v in case.physical().items() if other is not None and other[k] != v]
    if other is None or differ:
        print("  warning: the two runs are not of the same case"
              + (f" ({', '.join(f'{k}: {case.physical()[k]:g} vs {other[k]:g}' for k in differ)})" if differ else
                 f" ({args.test} records none)"))
    if abs(ref.t[-1] - test.t[-1]) > 1e-9:
        print(f"  note: compared over the common span, 0 to {min(ref.t[-1], test.t[-1]):g} s "
              f"(the runs end at {ref.t[-1]:g} s and {test.t[-1]:g} s)")
    for m in result.metrics:
        verdict = {True: "pass", False: "FAIL", None: ""}[m.passed]
        value = "n/a" if m.value is None else f"{m.value:.4g}"
        tol = "" if m.tolerance is None else f"(tol {m.tolerance:.3g})"
        print(f"  {m.name:<{width}}  {value:>10} {m.unit:<5} {tol:<14} {verdict}")
    return 1 if any(m.passed is False for m in result.metrics) else 0


def cmd_sweep(args) -> int:
    """Run a parameter sweep; 0 every task ran, 1 some failed (recorded in the table), 2 bad input."""
    from . import sweeps

    models = [m.strip() for m in args.models.split(",") if m.strip()]
    params = dict(sweeps.parse_param(p) for p in args.param)
    if not models or not params:
        raise BearingError("sweep: give --models LIST and at least one --param NAME=V1,V2,...")
    _positive(args.t_end, "--t-end")
    _positive(args.timeout, "--timeout")
    _count(args.workers, "--workers")
    if args.scheduler and args.executor != "dask":
        raise BearingError("--scheduler: needs --executor dask")
    tasks = sweeps.design(models, params, product=not args.zip, case=args.case, t_end=args.t_end, timeout=args.timeout)
    out = _output_dir(args.output if args.output else Path("reports") / "sweeps" / "_".join(params), "-o")
    executor, close = sweeps.make_executor(args.executor, args.scheduler, args.workers)
    try:
        rows = sweeps.run_sweep(tasks, out, executor=executor, workers=args.workers)
    finally:
        close()
    failed = [r for r in rows if r["status"] == "failed"]
    print(f"{len(rows)} tasks, {len(failed)} failed; table {out / 'sweep.csv'}, figures in {out / 'figures'}")
    for r in failed:
        print(f"  failed: {r['model']} {', '.join(f'{k}={r[k]}' for k in params)}: {r['error']}")
    return 1 if failed else 0


def _names(text: str | None) -> list[str] | None:
    return None if text is None else [n.strip() for n in text.split(",") if n.strip()] or None


def _positive(value: float, flag: str) -> float:
    if not (value > 0 and value < float("inf")):
        raise BearingError(f"{flag}: must be a positive number of seconds, got {value:g}")
    return value


def cmd_baseline(args) -> int:
    """Record a regression baseline; 0 written, 1 a run failed (nothing written), 2 bad input."""
    import shlex

    from . import regression
    from .units import load_case

    _positive(args.t_end, "--t-end")
    _positive(args.timeout, "--timeout")
    overrides = _overrides(args.set)
    case = load_case(args.case, **overrides)
    path = _output_file(args.output, "-o") if args.output else regression.default_path(case.name)
    if path.suffix != ".json":
        raise BearingError(f"-o {str(path)!r}: a baseline is a .json file (its curves go to {regression.curves_dir(path)}/)")
    command = "bearing-crosscheck baseline " + " ".join(shlex.quote(a) for a in (
        ["--case", str(args.case)] + [x for kv in args.set for x in ("--set", kv)]
        + (["--engines", args.engines] if args.engines else []) + ["--t-end", f"{args.t_end:g}"]
        + (["-o", str(args.output)] if args.output else [])))
    if args.engines:
        regression.check_mergeable(path, case.name, args.t_end)  # before anything runs
    doc, curves = regression.record_baseline(args.case, _names(args.engines), t_end=args.t_end, timeout=args.timeout,
                                            overrides=overrides, command=command)
    if args.engines:
        doc, curves = regression.merge_into(path, doc, curves)
    regression.write_baseline(doc, curves, path)
    folder = regression.curves_dir(path)
    sizes = ", ".join(f"{e} {(folder / doc['engines'][e]['curves']['file']).stat().st_size / 1024:.0f} KiB" for e in curves)
    print(f"baseline for case {case.name!r} ({', '.join(doc['engines'])}) written to {path} ({path.stat().st_size / 1024:.0f} KiB); "
          f"curves in {folder}/: {sizes}")
    return 0


def cmd_check(args) -> int:
    """Re-run and compare with a baseline; 0 no drift, 1 drift or a failed run, 2 bad input or a broken baseline."""
    from . import regression

    _positive(args.timeout, "--timeout")
    if args.report:
        _output_dir(args.report, "--report")
    result = regression.run_check(args.baseline, args.case, _names(args.engines), _overrides(args.set), timeout=args.timeout,
                                 write_obtained=not args.no_obtained)
    print(regression.drift_table(result, all_rows=args.all))
    if args.report:
        files = regression.write_check_report(result, args.report)
        print(f"report: {', '.join(str(f) for f in files)}")
    for e in result.engines:
        if e.obtained:
            print(f"obtained ({e.engine}): {', '.join(e.obtained)}")
    return result.exit_code


def cmd_engine_matrix(args) -> int:
    """Run the adapters under several real versions of an engine package; 0 no drift, 1 drift or a version
    that does not install or run, 2 bad input or broken isolation."""
    import shlex

    from .regression import matrix as engine_matrix

    versions = engine_matrix.parse_versions(args.versions)
    _positive(args.t_end, "--t-end")
    _positive(args.timeout, "--timeout")
    out = _output_file(args.output, "-o", (".md",)) if args.output else Path("reports") / f"engine-matrix-{args.engine}.md"
    command = "bearing-crosscheck engine-matrix " + " ".join(shlex.quote(a) for a in (
        ["--engine", args.engine, "--versions", ",".join(versions)] + (["--engines", args.engines] if args.engines else [])
        + (["--case", str(args.case)] if args.case != "paper" else []) + ["--t-end", f"{args.t_end:g}"]
        + (["-o", str(args.output)] if args.output else [])))
    result = engine_matrix.run_matrix(args.engine, versions, _names(args.engines), case=args.case, t_end=args.t_end,
                                      timeout=args.timeout, root=Path(args.cache) if args.cache else None, command=command)
    engine_matrix.write_matrix(result, out)
    for r in result.runs:
        print(f"{args.engine} {r.version}: layer {r.layer.status}, run {r.status}" + (f": {r.message}" if r.message else ""))
    for v1, v2, per in result.pairs:
        for e, rows in per.items():
            drifted = [r for r in rows if r.drifted]
            print(f"{args.engine} {v1} -> {v2}, {e}: " + (f"DRIFT in {', '.join(r.quantity for r in drifted)}" if drifted
                                                         else f"no drift ({sum(r.drifted is False for r in rows)} quantities)"))
    print(f"table written to {out}")
    return result.exit_code


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (exit code 2), like every other bad input here."""

    def error(self, message: str):
        self.exit(2, f"error: {self.prog}: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="bearing-crosscheck", description=__doc__.splitlines()[0].strip("`. "))
    parser.add_argument("--version", action="version", version=f"%(prog)s {own_version()}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    sub.add_parser("models", help="list every model and engine, and whether it is available").set_defaults(func=cmd_models)

    p = sub.add_parser("simulate", help="run one model or engine and write its trajectory")
    p.add_argument("model", help="model or engine name (see `bearing-crosscheck models`)")
    _case_args(p)
    p.add_argument("--t-end", type=float, default=15.0, help="simulated time, s (default 15)")
    p.add_argument("--sample-dt", type=float, default=1e-4, help="output sampling step, s (default 1e-4)")
    p.add_argument("-o", "--output", help="write the trajectory as CSV")
    p.add_argument("--plot", help="write a figure (PNG): paper Fig. 2 for two-angle models, Fig. 3 otherwise")
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("report", help="compare models and engines with the reference and write the report",
                       description="Writes DIR/index.html, DIR/report.md, DIR/metrics.json and DIR/figures/*.png. "
                                   "Exit code 0: every checked metric passes; 1: some fail (the report is still "
                                   "written); 2: bad input.")
    _case_args(p)
    p.add_argument("--models", help="comma-separated models and engines (default: all registered)")
    p.add_argument("--reference", default="coulomb", help="reference model (default coulomb)")
    p.add_argument("--t-end", type=float, default=15.0, help="simulated time, s (default 15)")
    p.add_argument("-o", "--output", metavar="DIR", help="output directory (default reports/<case>/, reports/<case>-modified/ with --set)")
    p.add_argument("--jobs", type=int, default=None, help="worker processes (default: min(2, CPUs)); 1 runs in this process")
    p.add_argument("--timeout", type=float, default=120.0, help="per-run timeout, s (default 120)")
    p.add_argument("--wp-t-end", type=float, default=3.0, help="simulated time of the work-precision runs, s (default 3)")
    p.add_argument("--no-work-precision", action="store_true", help="skip the work-precision study")
    p.add_argument("--no-clearance", action="store_true", help="skip the R/r study of the rolling claim")
    p.add_argument("--readme-snippet", metavar="PATH",
                   help="also write the README snippet (headline figure, discrepancy table), links relative to the current directory")
    p.set_defaults(func=cmd_report)

    p = sub.add_parser("compare", help="metrics of one trajectory CSV against a reference trajectory CSV")
    p.add_argument("reference", help="reference trajectory CSV (written by simulate -o; its meta holds the case)")
    p.add_argument("test", help="trajectory CSV to check (same columns; e.g. exported from another engine)")
    p.set_defaults(func=cmd_compare)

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
    p.set_defaults(func=cmd_sweep)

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
    p.set_defaults(func=cmd_baseline)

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
    p.set_defaults(func=cmd_check)

    p = sub.add_parser("engine-matrix", help="run the adapters under several real versions of an engine package",
                       description="Builds (or reuses) an isolated layer per version in ~/.cache/bearing-crosscheck/layers/ "
                                   "(pip install --target, $BEARING_CROSSCHECK_CACHE moves it), records a baseline in a "
                                   "child process that imports the layer's package, and tabulates the drift between "
                                   "consecutive versions (Markdown).  Exit 0: no drift; 1: drift or a version that does not "
                                   "install or run (in the table); 2: bad input or a child that imported the wrong version.")
    p.add_argument("--engine", required=True, metavar="PACKAGE", help="the engine package: pymunk or exudyn")
    p.add_argument("--versions", required=True, metavar="V1,V2,...", help="versions to compare, in order")
    p.add_argument("--engines", help="comma-separated adapters (default: every adapter of the package)")
    p.add_argument("--case", default="paper", help="built-in case name or path to a case .toml (default paper)")
    p.add_argument("--t-end", type=float, default=15.0, help="simulated time, s (default 15)")
    p.add_argument("--timeout", type=float, default=600.0, help="per-run timeout, s (default 600)")
    p.add_argument("--cache", metavar="DIR", help="cache directory (default ~/.cache/bearing-crosscheck)")
    p.add_argument("-o", "--output", metavar="FILE", help="table (default reports/engine-matrix-<package>.md)")
    p.set_defaults(func=cmd_engine_matrix)
    return parser


def _case_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--case", default="paper", help="built-in case name or path to a case .toml (default paper)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a case key (\"bearing_radius=1.01 in\") or an engine setting (pymunk-ring.dt=1e-4)")


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except SimulationError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    except BearingError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader went away (`| head`): stop quietly, as other command-line tools do
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141


if __name__ == "__main__":
    sys.exit(main())
