"""The documentation's generated pages, written fresh into docs/_generated/ at every build.

`conf.py` calls `generate` when Sphinx starts (``builder-inited``); nothing here is committed
(docs/_generated/ is git-ignored).  Every table is made from the code's own data, so the site
cannot drift from it:

* ``case-keys.md``: every case key with its dimension, SI unit, the paper's value as its case file
  writes it and its meaning (`analytic.case.DIMENSIONS`, `analytic.case.MEANINGS`,
  ``comparisons/cases/paper.toml``); ``cases.md``: the built-in case files and their headers;
* ``engines.md``: one section per registered engine (`engines.entry_points`), its settings on the
  paper case with their units (`engines.base.setting_units`), what zero means (``zero_means``), the
  presets, and the docstrings of ``default_settings`` (the reason for each default), ``presets``,
  ``derived_settings`` and ``check_settings`` by autodoc; an engine whose adapter does not load, or
  whose package is missing here, says so;
* ``metrics.md``: the metrics catalogue with each default tolerance and its derivation, the rows of
  the report's own "Metrics and tolerances" table (`comparisons.report.tables.tolerance_rows`);
* ``cli.md``: ``bearing-crosscheck <command> --help`` for every command (`comparisons.cli.parser`);
* ``notebooks/``: the four jupytext notebooks (myst-nb executes them during the build),
  ``analytic/EQUATIONS.md`` (a page that includes the file) and ``reports/`` (the committed
  reports' Markdown and figures as pages; their HTML, figures and JSON under ``extra/``, copied to
  the site's root), laid out as in the repository so the notebooks' and reports' relative links
  resolve inside the site.

Run by hand: ``python docs/generate.py`` (writes docs/_generated/ and prints what it wrote).
"""

from __future__ import annotations

import importlib.metadata
import inspect
import os
import re
import shutil
import sys
import tomllib
from pathlib import Path
from typing import Any, Callable, Iterable

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
OUT = DOCS / "_generated"
#: The committed reports the site shows (folder under reports/ -> its main Markdown file).
REPORTS = {"paper": "report.md", "suite": "suite.md"}


def generate(out: Path = OUT) -> list[Path]:
    """Write every generated page under `out`; returns the files written or changed.

    A file is only rewritten when its content changes, so that Sphinx re-reads only what did."""
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))
    out.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    pages: dict[str, Callable[[], str]] = {
        "fragments/case-keys.md": case_keys_page,
        "fragments/cases.md": cases_page,
        "fragments/engines.md": engines_page,
        "fragments/metrics.md": metrics_page,
        "fragments/cli.md": cli_page,
        "fragments/channels.md": channels_page,
        "analytic/EQUATIONS.md": equations_page,
        "suite.md": suite_page,
    }
    for name, make in pages.items():
        written += _write(out / name, make())
    written += _mirror_notebooks(out)
    written += _mirror_reports(out)
    return written


# --------------------------------------------------------------------------- helpers
def _write(path: Path, text: str) -> list[Path]:
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.exists() and path.read_text(encoding="utf-8") == text:
        return []
    path.write_text(text, encoding="utf-8")
    return [path]


def _copy(src: Path, dst: Path) -> list[Path]:
    dst.parent.mkdir(parents=True, exist_ok=True)
    if dst.exists() and dst.read_bytes() == src.read_bytes():
        return []
    shutil.copyfile(src, dst)
    return [dst]


def _cell(text: Any) -> str:
    """Text for a Markdown table cell: one line, pipes escaped."""
    return re.sub(r"\s+", " ", str(text)).strip().replace("|", "\\|")


def _table(header: Iterable[str], rows: Iterable[Iterable[Any]]) -> str:
    header = list(header)
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(_cell(c) for c in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def _number(value: Any) -> str:
    """A setting's value as text: numbers to 4 significant digits, words and booleans as in a case file."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, str):
        return f'"{value}"'
    return str(value)


def _slug(name: str) -> str:
    return re.sub(r"[^a-z0-9]+", "-", name.lower()).strip("-")


def site_link(label: str, site_path: str, from_doc: str) -> str:
    """An HTML link from the page `from_doc` (a docname) to `site_path`, a file the site serves as it is (under
    ``html_extra_path``), relative, so that the built site works from any folder without a server."""
    up = "../" * from_doc.count("/")
    return f'<a href="{up}{site_path}">{label}</a>'


HEADER = "<!-- generated by docs/generate.py at build time from {what}; do not edit (not committed) -->\n\n"


# --------------------------------------------------------------------------- case files
def _paper_toml() -> tuple[dict[str, str], dict[str, Any]]:
    """(key -> its table in paper.toml, key -> its value as written there)."""
    data = tomllib.loads((ROOT / "comparisons" / "cases" / "paper.toml").read_text(encoding="utf-8"))
    table, value = {}, {}
    for section, content in data.items():
        if isinstance(content, dict):
            for key, v in content.items():
                if not isinstance(v, dict):
                    table[key], value[key] = section, v
    return table, value


def case_keys_page() -> str:
    from analytic.case import DIMENSIONS, MEANINGS, PAPER_SI, UNIT_SYSTEM

    table, written = _paper_toml()
    rows = []
    for key, (dimension, unit) in DIMENSIONS.items():
        paper = written.get(key, "")
        rows.append([f"`{key}`", f"`[{table.get(key, '')}]`", MEANINGS[key], f"`{dimension or 'dimensionless'}`",
                     f"`{unit}`", f"`{paper!r}`" if isinstance(paper, str) else f"`{paper}`", f"{PAPER_SI[key]:.6g}"])
    return (HEADER.format(what="analytic.case.DIMENSIONS, analytic.case.MEANINGS and comparisons/cases/paper.toml")
            + f"Units inside the code: {UNIT_SYSTEM}.  The table is the one the loader checks against: a value of another "
            "dimension, or a missing or unknown key, is a one-line error naming the key.\n\n"
            + _table(["key", "table (paper.toml)", "meaning", "dimension (pint)", "SI unit", "paper case, as written",
                      "paper case, SI"], rows))


def _header_comment(path: Path) -> str:
    lines = []
    for line in path.read_text(encoding="utf-8").splitlines():
        if not line.startswith("#"):
            break
        lines.append(line[1:].removeprefix(" "))
    return "\n".join(lines)


def cases_page() -> str:
    from comparisons.units import CASES_DIR, builtin_cases, load_case, load_run

    parts = [HEADER.format(what="comparisons/cases/*.toml")]
    for name in builtin_cases():
        path = CASES_DIR / f"{name}.toml"
        case, run = load_case(name), load_run(name)
        facts = [f"source: {case.source or '-'}",
                 f"simulated time: {run.t_end:g} s" if run.t_end else "simulated time: the command's default",
                 "one-angle models compared: " + (", ".join(run.models) if run.models else "none") if run.models is not None else "",
                 "reference options: " + ", ".join(f"`{k} = {v!r}`" for k, v in run.reference.items()) if run.reference else ""]
        parts += [f"### `{name}`\n", "\n".join(f"* {f}" for f in facts if f) + "\n",
                  f"The header of `comparisons/cases/{name}.toml`:\n", "```text", _header_comment(path), "```\n"]
    return "\n".join(parts)


# --------------------------------------------------------------------------- engines
def _engine_section(name: str, ep: importlib.metadata.EntryPoint, case, documented: set[str]) -> str:
    from comparisons.run import registry
    from engines.base import resolve_settings, setting_units

    out = [f"({_slug(name)}-engine)=", f"## {name}", ""]
    try:
        cls = registry.adapter_class(name)
    except Exception as exc:  # a registration whose adapter does not load: that engine's section says so
        out += ["```{admonition} Not installed", ":class: warning",
                f"The entry point `{name} = {ep.value}` is registered, but its adapter does not load here: {exc}", "```", ""]
        return "\n".join(out)
    reason = registry.unavailable_reason(name)
    dist = cls.requires.distribution
    try:
        version = importlib.metadata.version(dist)
    except importlib.metadata.PackageNotFoundError:
        version = None
    out += [f"{cls.description}", "",
            f"* adapter: `{ep.value}` (entry point `{name}` of the group `bearing_crosscheck.engines`)",
            f"* engine package: `{dist}`, installed with `{cls.requires.install_hint}`; "
            + (f"version {version} built these pages" if reason is None and version else "**not installed** where these pages were built"),
            "* capabilities: " + ", ".join(f"{k} = `{v}`" for k, v in vars(cls.capabilities).items()), ""]
    if reason is not None:
        out += ["```{admonition} Not installed", ":class: warning", f"{reason}.  The settings below come from the adapter, "
                "which needs no engine to compute them.", "```", ""]
    try:
        adapter = cls()
        settings = resolve_settings(adapter, case)
        presets = adapter.presets(case) if hasattr(adapter, "presets") else {}
    except Exception as exc:
        out += [f"Its settings could not be computed here: `{type(exc).__name__}: {exc}`.", ""]
        return "\n".join(out)
    units = setting_units(cls)
    zero = getattr(cls, "zero_means", {}) or {}
    others = [p for p in presets if presets[p]]
    header = ["setting", "paper case", "SI unit", "0 means"] + [f"preset `{p}`" for p in others]
    rows = []
    for key, value in settings.items():
        numeric = isinstance(value, (int, float)) and not isinstance(value, bool)
        if numeric:
            unit = f"`{units[key]}`" if units.get(key) else ("1 (a number)" if key in units else "?")
        else:
            unit = "a word" if isinstance(value, str) else "true or false"
        row = [f"`{key}`", f"`{_number(value)}`", unit, zero.get(key, "" if not numeric else "not allowed (> 0)")]
        row += [f"`{_number(presets[p][key])}`" if key in presets[p] else "" for p in others]
        rows.append(row)
    out += ["Settings on the paper case (`resolve_settings`: the defaults, the default preset, the derived defaults), in "
            "SI.  Give one in a case file's `[engines." + name + "]` table or with `--set " + name + ".<setting>=<value>`, "
            "a number in the SI unit or a quantity in any unit of its dimension (`\"0.05 ms\"`).  Why each default is "
            "what it is: the adapter's own account, below the table.", "",
            _table(header, rows)]
    try:
        notes = adapter.alignment_notes(case)
        changes = case.changes_to(cls().aligned_case(case))
    except Exception as exc:
        notes, changes = [f"could not be computed here ({type(exc).__name__}: {exc})"], {}
    out += ["The reference this engine is compared with runs on its aligned case: "
            + ("; ".join(f"`{k}` {a:.4g} -> {b:.4g}" for k, (a, b) in changes.items()) or "the case itself") + ".", ""]
    if notes:
        out += ["Its alignment notes on the paper case:", ""] + [f"* {_cell(n)}" for n in notes] + [""]
    out += [f"### Why these defaults ({name})", "", "```{eval-rst}", f".. autoclass:: {cls.__module__}.{cls.__qualname__}",
            "   :no-members:", "   :show-inheritance:", ""]
    for method in ("default_settings", "presets", "derived_settings", "check_settings"):
        for klass in cls.__mro__:
            if method in klass.__dict__ and klass.__module__ != "engines.base" and inspect.getdoc(klass.__dict__[method]):
                target = f"{klass.__module__}.{klass.__qualname__}.{method}"
                out += [f".. automethod:: {target}"] + (["   :no-index:"] if target in documented else []) + [""]
                documented.add(target)  # a base class's method shown again under its second engine
    out += ["```", ""]
    return "\n".join(out)


def engines_page() -> str:
    import engines
    from comparisons import load_case

    case = load_case("paper")
    eps = engines.entry_points()
    parts = [HEADER.format(what="the registered engines' adapters (engines.entry_points())"),
             "Registered engines: " + ", ".join(f"{{ref}}`{n} <{_slug(n)}-engine>`" for n in eps) + ".", ""]
    documented: set[str] = set()
    parts += [_engine_section(name, ep, case, documented) for name, ep in eps.items()]
    return "\n".join(parts)


# --------------------------------------------------------------------------- metrics
def tolerance_table_rows(case_name: str = "paper") -> tuple[list[list[str]], str]:
    """The report's "Metrics and tolerances" rows for `case_name`, made as the report makes them: the
    reference run on the case, `metrics.compare_pair` (which derives the tolerances from it, as for an
    engine), `tables.tolerance_rows`.  Returns the rows and a sentence on how they were made."""
    from comparisons import load_case, metrics, simulate
    from comparisons.report.results import ComparisonResult, PairResult
    from comparisons.report.spec import Comparison
    from comparisons.report.tables import tolerance_rows
    from comparisons.units import load_run

    case = load_case(case_name)
    t_end = load_run(case_name).t_end or 15.0
    ref = simulate("coulomb", case, t_end=t_end)
    pc = metrics.compare_pair(case, ref, ref, kind="engine")
    pair = PairResult(model="coulomb", kind="engine", status="ok", message="", trajectory=ref, tolerances=pc.tolerances)
    result = ComparisonResult(Comparison(case=case_name, t_end=t_end), case, {}, [pair], {}, {}, [], [], {})
    how = (f"the reference (`coulomb`) on the `{case_name}` case, {t_end:g} s, as an engine pair's reference "
           f"(`metrics.derive_tolerances` via `compare_pair`)")
    return tolerance_rows(result), how


def _tol(text: str, unit: str = "") -> str:
    return "none (informational)" if text in ("", "n/a") else (f"{text} {unit}" if unit else text)


def metrics_page() -> str:
    from comparisons.metrics import CATALOGUE, SWING_AMPLITUDE_TOLERANCE_DEG

    rows, how = tolerance_table_rows("paper")
    by_name = {r[0]: r for r in rows}
    parts = [HEADER.format(what="comparisons.metrics.CATALOGUE and comparisons.report.tables.tolerance_rows"),
             f"Each metric's default tolerance is derived from one given number, {SWING_AMPLITUDE_TOLERANCE_DEG:g} deg on "
             f"the swing-end amplitudes, and from the case.  The values below are derived from {how}; a report derives "
             "them for each engine from the reference on that engine's aligned case, so its numbers can differ in the "
             "last digits (the report's own table lists those).  A case file's `[tolerances]` table overrides any of them.",
             "", "Overview:", "",
             _table(["metric", "group", "unit", "tolerance (paper case)"],
                    [[f"{{ref}}`{n} <metric-{_slug(n)}>`", s.group, s.unit, _tol(by_name[n][3])] for n, s in CATALOGUE.items()]),
             ""]
    group = None
    for name, spec in CATALOGUE.items():
        if spec.group != group:
            group = spec.group
            parts += [f"## {group[:1].upper() + group[1:]}", ""]
        _, unit, definition, tol, derivation = by_name[name]
        parts += [f"(metric-{_slug(name)})=", f"### `{name}`", "",
                  f"**Unit** {unit}.  **Definition** {definition}.", "",
                  f"**Tolerance on the paper case** {_tol(tol, unit)}.  "
                  f"**How it is derived** {derivation or '-'}.", ""]
    return "\n".join(parts)


def channels_page() -> str:
    from analytic.trajectory import CHANNELS, PHASES, UNITS

    return (HEADER.format(what="analytic.trajectory.CHANNELS, UNITS and PHASES")
            + _table(["attribute", "SI unit"], [["`t`", f"`{UNITS['t']}`"]] + [[f"`{c}`", f"`{UNITS[c]}`"] for c in CHANNELS])
            + "\n`phase` (one per sample): " + ", ".join(f'`"{p}"`' for p in PHASES) + ".\n")


# --------------------------------------------------------------------------- command line
def cli_page() -> str:
    import argparse

    from comparisons.cli.parser import build_parser

    old = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = "100"
    try:
        parser = build_parser()
        sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
        parts = [HEADER.format(what="the argument parser, comparisons.cli.parser.build_parser()"),
                 "```text", parser.format_help().rstrip(), "```", ""]
        for name, p in sub.choices.items():
            parts += [f"## `{name}`", "", "```text", p.format_help().rstrip(), "```", ""]
    finally:
        if old is None:
            os.environ.pop("COLUMNS", None)
        else:
            os.environ["COLUMNS"] = old
    return "\n".join(parts)


# --------------------------------------------------------------------------- mirrored files
def equations_page() -> str:
    """A page that includes analytic/EQUATIONS.md itself (rendered from the file at every build)."""
    return ("(equations)=\n\n```{include} ../../../analytic/EQUATIONS.md\n```\n")


def _mirror_notebooks(out: Path) -> list[Path]:
    written = []
    for src in sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.py")):
        written += _copy(src, out / "notebooks" / src.name)
    for old in (out / "notebooks").glob("*.py"):
        if not (ROOT / "notebooks" / old.name).exists():
            old.unlink()
    return written


def _mirror_reports(out: Path) -> list[Path]:
    """The committed reports as pages and as files.

    ``reports/<folder>/`` (`REPORTS`): its Markdown and figures under ``reports/<folder>/`` (the pages), and
    all of it (HTML, JSON, figures) under ``extra/reports/<folder>/``, which Sphinx copies to the site's
    root as ``reports/<folder>/``.  ``reports/*.md`` (the engine matrices) become pages under
    ``reports/``; ``reports/README_SNIPPET.md`` (the README's discrepancy table) a fragment that
    the getting-started page includes (``reports/SUITE_SNIPPET.md`` is left out: the suite page has suite.md)."""
    written, keep = [], set()
    for folder, main in REPORTS.items():
        src = ROOT / "reports" / folder
        if not (src / main).exists():
            continue
        for path in sorted(src.rglob("*")):
            rel = path.relative_to(src)
            if not path.is_file() or "runs" in rel.parts:
                continue
            page = Path("_generated/reports") / folder / rel
            if path.suffix == ".md":
                keep.add(out / "reports" / folder / rel)
                written += _write(out / "reports" / folder / rel, _page_markdown(path, page.with_suffix("").as_posix()))
            elif path.suffix.lower() in (".png", ".svg", ".jpg"):
                keep.add(out / "reports" / folder / rel)
                written += _copy(path, out / "reports" / folder / rel)
            keep.add(out / "extra" / "reports" / folder / rel)
            written += _copy(path, out / "extra" / "reports" / folder / rel)
    for path in sorted((ROOT / "reports").glob("*.md")):
        if path.name == "SUITE_SNIPPET.md":  # the README's copy of suite.md's matrices: the suite page shows suite.md
            continue
        if path.name == "README_SNIPPET.md":
            target = out / "fragments" / "snippet.md"
            written += _write(target, _page_markdown(path, "getting-started", base="_generated/", links_from=ROOT))
        else:
            target = out / "reports" / path.name
            written += _write(target, _page_markdown(path, f"_generated/reports/{path.stem}"))
        keep.add(target)
    for tree in (out / "reports", out / "extra" / "reports"):  # reports no longer committed leave the site too
        for path in sorted(tree.rglob("*"), reverse=True) if tree.exists() else ():
            if path.is_file() and path not in keep:
                path.unlink()
            elif path.is_dir() and not any(path.iterdir()):
                path.rmdir()
    return written


def _page_markdown(path: Path, page: str, base: str = "", links_from: Path | None = None) -> str:
    """A committed report's Markdown as the page (or fragment included by the page) `page`, a docname.

    Links to pages and images stay relative (prefixed with `base` for a fragment included from elsewhere);
    links to files that are not pages (metrics.json, a case's index.html) point to the copies the
    site serves as they are; links to files the site does not have become plain text.  Links are relative to
    `links_from` (default: the file's folder)."""
    text = path.read_text(encoding="utf-8")
    reports = ROOT / "reports"

    def fix(m: re.Match) -> str:
        bang, label, target = m.group(1), m.group(2), m.group(3)
        if re.match(r"^[a-z]+:", target) or target.startswith("#"):
            return m.group(0)
        file = ((links_from or path.parent) / target.split("#", 1)[0]).resolve()
        if not file.exists() or not file.is_relative_to(reports):
            return label
        rel = file.relative_to(reports).as_posix()
        if file.suffix == ".md" or bang:
            return f"{bang}[{label}]({base}{target})"
        return site_link(label, f"reports/{rel}", page)

    body = re.sub(r"(!?)\[([^\]]*)\]\(([^)\s]+)\)", fix, text)
    return f"<!-- copied by docs/generate.py from {path.relative_to(ROOT).as_posix()} -->\n\n" + body


def suite_page() -> str:
    folder = ROOT / "reports" / "suite"
    if (folder / REPORTS["suite"]).exists():
        cases = sorted(p.parent.name for p in folder.glob("*/report.md"))
        return (HEADER.format(what="reports/suite/") + "# The validation suite\n\n"
                + "The committed validation suite: every regime (built-in case) with every engine.  "
                + site_link("The suite as HTML", "reports/suite/index.html", "_generated/suite") + " (the matrices coloured by verdict).\n\n"
                "```{toctree}\n:maxdepth: 1\n\nreports/suite/suite\n"
                + "".join(f"reports/suite/{c}/report\n" for c in cases) + "```\n")
    return (HEADER.format(what="reports/suite/") + "# The validation suite\n\n"
            + "```{note}\nNo suite report is committed in this checkout yet (`reports/suite/suite.md` is missing).  "
            "Write one with `bearing-crosscheck suite`; the site shows it from the next build on.\n```\n")


if __name__ == "__main__":
    for p in generate():
        print(p.relative_to(ROOT))
