"""One function per ``bearing-crosscheck`` command: each checks its inputs, runs, prints and
returns its exit code (0 success, 1 a run failed or a check did not pass)."""

from __future__ import annotations

import sys
from pathlib import Path

from analytic.errors import BearingError

from .inputs import (FIGURE_SUFFIXES, case_t_end, count, names, output_dir, output_file, overrides, positive,
                     progress_bar)


def cmd_models(args) -> int:
    from ..run import registry

    rows = registry.describe()
    width = max(len(r["name"]) for r in rows)
    for r in rows:
        print(f"{r['name']:<{width}}  {r['kind']:<6}  {r['available']:<4}  {r['description']}")
    return 0


def cmd_simulate(args) -> int:
    from .. import plotting
    from ..run import registry
    from ..units import load_case, load_run

    case = load_case(args.case, **overrides(args.set))
    t_end = case_t_end(args.t_end, load_run(args.case))
    sim = registry.get(args.model)
    output_file(args.output, "-o", (".csv", ".csv.gz"))
    output_file(args.plot, "--plot", FIGURE_SUFFIXES)
    options = {"sample_dt": args.sample_dt}
    if registry.kind(args.model) == "engine":
        bar, options["progress"] = progress_bar(args.model)
    else:
        bar = None
    registry.check_options(sim, options)
    try:
        tr = sim.simulate(case, t_end=t_end, **options)
    finally:
        if bar is not None:
            bar.close()
    n_phases = len(tr.phase_intervals())
    counts = {p: sum(1 for q, *_ in tr.phase_intervals() if q == p) for p in ("sliding", "rolling", "transition")}
    import numpy as np

    q1 = "n/a" if np.isnan(tr.q1[-1]) else f"{np.degrees(tr.q1[-1]):.4f} deg"
    print(f"{tr.source} on case {case.name!r}, t_end = {t_end:g} s: {tr.meta.get('message', '')}")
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
    from .. import report
    from ..report import ClearanceStudy, Comparison, WorkPrecision, run_comparison
    from ..run.progress import ProgressPrinter

    from ..units import load_case, load_run

    models = None if args.models is None else [m.strip() for m in args.models.split(",") if m.strip()]
    t_end = case_t_end(args.t_end, load_run(args.case))
    positive(args.timeout, "--timeout")
    positive(args.wp_t_end, "--wp-t-end")
    count(args.jobs, "--jobs")
    output_file(args.readme_snippet, "--readme-snippet", (".md",))
    comp = Comparison(
        case=args.case, models=models, reference=args.reference, t_end=t_end, overrides=overrides(args.set),
        work_precision=None if args.no_work_precision else WorkPrecision(t_end=min(args.wp_t_end, t_end)),
        clearance=None if args.no_clearance else ClearanceStudy(t_end=t_end),
    )

    case = load_case(comp.case, **dict(comp.overrides))  # bad input fails here, before anything runs
    default = Path("reports") / (case.name + ("-modified" if comp.overrides else ""))  # never the committed example
    outdir = output_dir(args.output if args.output else default, "-o")
    printer = ProgressPrinter()
    try:
        result = run_comparison(comp, jobs=args.jobs, timeout=args.timeout, progress=printer, figures=True)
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

    from .. import metrics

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
    from .. import sweeps

    models = [m.strip() for m in args.models.split(",") if m.strip()]
    params = dict(sweeps.parse_param(p) for p in args.param)
    if not models or not params:
        raise BearingError("sweep: give --models LIST and at least one --param NAME=V1,V2,...")
    positive(args.t_end, "--t-end")
    positive(args.timeout, "--timeout")
    count(args.workers, "--workers")
    if args.scheduler and args.executor != "dask":
        raise BearingError("--scheduler: needs --executor dask")
    tasks = sweeps.design(models, params, product=not args.zip, case=args.case, t_end=args.t_end, timeout=args.timeout)
    out = output_dir(args.output if args.output else Path("reports") / "sweeps" / "_".join(params), "-o")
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



def cmd_baseline(args) -> int:
    """Record a regression baseline; 0 written, 1 a run failed (nothing written), 2 bad input."""
    import shlex

    from .. import regression
    from ..units import load_case

    positive(args.t_end, "--t-end")
    positive(args.timeout, "--timeout")
    given = overrides(args.set)
    case = load_case(args.case, **given)
    path = output_file(args.output, "-o") if args.output else regression.default_path(case.name)
    if path.suffix != ".json":
        raise BearingError(f"-o {str(path)!r}: a baseline is a .json file (its curves go to {regression.curves_dir(path)}/)")
    command = "bearing-crosscheck baseline " + " ".join(shlex.quote(a) for a in (
        ["--case", str(args.case)] + [x for kv in args.set for x in ("--set", kv)]
        + (["--engines", args.engines] if args.engines else []) + ["--t-end", f"{args.t_end:g}"]
        + (["-o", str(args.output)] if args.output else [])))
    if args.engines:
        regression.check_mergeable(path, case.name, args.t_end)  # before anything runs
    doc, curves = regression.record_baseline(args.case, names(args.engines), t_end=args.t_end, timeout=args.timeout,
                                            overrides=given, command=command)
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
    from .. import regression

    positive(args.timeout, "--timeout")
    if args.report:
        output_dir(args.report, "--report")
    result = regression.run_check(args.baseline, args.case, names(args.engines), overrides(args.set), timeout=args.timeout,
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

    from ..regression import matrix as engine_matrix

    versions = engine_matrix.parse_versions(args.versions)
    positive(args.t_end, "--t-end")
    positive(args.timeout, "--timeout")
    out = output_file(args.output, "-o", (".md",)) if args.output else Path("reports") / f"engine-matrix-{args.engine}.md"
    command = "bearing-crosscheck engine-matrix " + " ".join(shlex.quote(a) for a in (
        ["--engine", args.engine, "--versions", ",".join(versions)] + (["--engines", args.engines] if args.engines else [])
        + (["--case", str(args.case)] if args.case != "paper" else []) + ["--t-end", f"{args.t_end:g}"]
        + (["-o", str(args.output)] if args.output else [])))
    result = engine_matrix.run_matrix(args.engine, versions, names(args.engines), case=args.case, t_end=args.t_end,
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


def cmd_suite(args) -> int:
    """Run the validation suite; 0 every engine passes every regime, 1 some fail (the suite is still written), 2 bad input."""
    from ..run.progress import ProgressPrinter
    from ..suite import SuiteSpec, run_suite, summary_matrix, write_suite
    from ..suite.write import exit_code

    for flag, text in (("--cases", args.cases), ("--models", args.models)):
        if text is not None and not names(text):
            raise BearingError(f"{flag}: give at least one name (comma-separated)")
    cases = tuple(names(args.cases)) if args.cases else None
    models = tuple(names(args.models)) if args.models else None
    if args.t_end is not None:
        positive(args.t_end, "--t-end")
    positive(args.timeout, "--timeout")
    count(args.workers, "--workers")
    if args.scheduler and args.executor != "dask":
        raise BearingError("--scheduler: needs --executor dask")
    output_file(args.readme_snippet, "--readme-snippet", (".md",))
    out = output_dir(args.output, "-o")
    spec = SuiteSpec(**({"cases": cases} if cases else {}), models=models, t_end=args.t_end)
    spec.comparisons()  # bad input fails here, before a cluster starts or anything runs
    from .. import sweeps

    executor, close = sweeps.make_executor(args.executor, args.scheduler, args.workers)
    printer = ProgressPrinter()
    try:
        result = run_suite(spec, out, workers=args.workers, timeout=args.timeout, events=printer, executor=executor)
    finally:
        printer.close()
        close()
    print("writing the reports, matrices and figures ...", file=sys.stderr)
    write_suite(result, out, snippet=args.readme_snippet, jobs=args.workers or 2)
    print(summary_matrix(result))
    print(f"suite written to {out}: {out / 'index.html'}, {out / 'suite.md'}, {out / 'suite.json'}")
    return exit_code(result)
