"""The report's structure (comparisons/report/, the `report` command),
on a short run of one engine and one model, and the HTML in a real headless browser."""

import json
import textwrap
from html.parser import HTMLParser
from pathlib import Path

import pytest

from comparisons import cli
from comparisons import report as R
from comparisons.formatting import md_table
from comparisons.metrics import CATALOGUE
from comparisons.report import ClearanceStudy, Comparison, WorkPrecision, check_claims, run_comparison
from comparisons.run import registry
from tests.browser import console_problems, headless_chromium
from tests.fake_engines import FAILING, MISSING

ENGINE = next((e for e in ("exudyn", "pymunk-tangent", "pymunk-ring") if e in registry.available()), None)
needs_engine = pytest.mark.skipif(ENGINE is None, reason="no engine installed (pip install exudyn pymunk)")
CLAIM_IDS = {"q1-high-frequency", "sticking-each-swing-end", "rolling-brief", "q2-dissipative", "dahl-same",
             "friction-circle-damped", "viscous-reproduces", "gross-motion-equal", "rolling-grows-with-clearance"}


@pytest.fixture(scope="module")
def short(tmp_path_factory):
    """One engine and one model over 1 s, a small work-precision study and clearance study."""
    models = [m for m in (ENGINE, "dahl") if m]
    comp = Comparison(models=models, t_end=1.0, work_precision=WorkPrecision(t_end=0.5, factors=(2.0, 1.0)),
                      clearance=ClearanceStudy(ratios=(1.002, 1.05), t_end=1.0))
    result = run_comparison(comp, jobs=2, timeout=120)
    out = tmp_path_factory.mktemp("report") / "short"
    files = R.write_report(result, out, snippet=out.parent / "README_SNIPPET.md", snippet_root=out.parent)
    return result, files


# --------------------------------------------------------------------------- files and JSON
def test_report_writes_every_file(short):
    result, files = short
    for f in (files.index, files.markdown, files.metrics):
        assert f.is_file() and f.stat().st_size > 1000
    pngs = {p.name for p in (files.outdir / "figures").glob("*.png")}
    expected = {"fig2_coulomb.png", "fig3_models.png", "swing_end_zoom.png", "amplitudes.png", "energy.png",
                "rolling_vs_clearance.png", "pair_dahl.png"}
    if ENGINE:
        expected |= {R.HEADLINE, "work_precision.png", f"pair_{ENGINE}.png"}
    assert expected <= pngs
    assert all(f.file for f in files.figures), [f.caption for f in files.figures if not f.file]


def test_metrics_json_has_every_metric_with_tolerance_and_verdict(short):
    result, files = short
    text = files.metrics.read_text()
    doc = json.loads(text)
    assert text == R.dumps(doc)  # sorted keys, stable format
    assert {"case", "comparison", "pairs", "claims", "work_precision", "versions", "summary", "volatile",
            "equation_corrections", "figures"} <= set(doc)
    assert doc["case"]["name"] == "paper" and doc["comparison"]["reference"] == "coulomb"
    for name, pair in doc["pairs"].items():
        assert pair["status"] == "ok", pair
        assert set(pair["metrics"]) == set(CATALOGUE)
        for m in pair["metrics"].values():
            assert {"unit", "value", "tolerance", "passed", "definition", "detail", "note"} == set(m)
            assert m["passed"] in (True, False, None)
            assert m["definition"]
        assert set(pair["tolerances"]) == set(CATALOGUE)
        assert all(t["derivation"] for t in pair["tolerances"].values())
    if ENGINE:
        eng = doc["pairs"][ENGINE]
        assert eng["kind"] == "engine" and eng["metrics"]["swing_amplitude_error"]["tolerance"] == 0.1
        assert eng["versions"] and eng["case_changes"].get("mu_static", {}).get("aligned") == pytest.approx(0.13)
        assert {w["dt_factor"] for w in doc["work_precision"]} == {2.0, 1.0}
        assert all(w["swing_amplitude_error_deg"] is not None for w in doc["work_precision"])
    assert all(m["tolerance"] is None for m in doc["pairs"]["dahl"]["metrics"].values())
    assert {c["id"] for c in doc["claims"]} == CLAIM_IDS
    assert all(c["verdict"] in ("holds", "does not hold", "not checked") for c in doc["claims"])
    assert doc["versions"]["numpy"] and "machine" in doc["volatile"]["timing"]
    assert doc["summary"]["exit_code"] == result.exit_code == (0 if result.passed else 1)
    assert "wall_time" not in json.dumps(R.reproducible_part(doc))


class _Page(HTMLParser):
    def __init__(self):
        super().__init__()
        self.imgs, self.ids, self.links, self.tables = [], set(), [], 0

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "img":
            self.imgs.append(a.get("src"))
        if tag == "a" and a.get("href"):
            self.links.append(a["href"])
        if "id" in a:
            self.ids.add(a["id"])
        self.tables += tag == "table"


def test_html_is_self_contained_and_complete(short):
    result, files = short
    page = _Page()
    page.feed(files.index.read_text())
    assert {"discrepancy", "alignment", "claims", "equations", "figures", "metrics", "run"} <= page.ids
    assert page.tables >= 6
    assert page.imgs and all((files.outdir / src).is_file() for src in page.imgs)
    assert not any(src.startswith(("http:", "https:", "/")) for src in page.imgs)
    for href in page.links:
        if not href.startswith("#"):
            assert (files.outdir / href).is_file(), href
    html = files.index.read_text()
    for p in result.pairs:
        assert f"<th>{p.model}</th>" in html


def test_markdown_and_readme_snippet_show_the_same_discrepancy_table(short):
    result, files = short
    md = files.markdown.read_text()
    header, rows, _ = R.discrepancy_table(result)
    table = md_table(header, rows)
    assert "## Discrepancy table" in md and table in md
    snippet = (files.outdir.parent / "README_SNIPPET.md").read_text()
    assert table in snippet
    if ENGINE:
        assert f"](short/figures/{R.HEADLINE})" in snippet
        assert f"![Engines against the reference](figures/{R.HEADLINE})" in md


def test_claims_have_numbers(short):
    result, _ = short
    claims = {c.id: c for c in check_claims(result)}
    assert set(claims) == CLAIM_IDS
    assert claims["q1-high-frequency"].numbers["ratio"] > 100
    assert claims["rolling-grows-with-clearance"].numbers["runs"][1]["ratio"] == 1.05
    assert all(c.finding for c in claims.values() if c.verdict != "not checked")


def test_terminal_summary(short):
    result, files = short
    text = R.summary_text(result, files.outdir)
    for p in result.pairs:
        assert p.model in text
    assert "paper's claims" in text and f"exit code {result.exit_code}" in text


# --------------------------------------------------------------------------- reproducibility
def test_metrics_json_is_reproducible(tmp_path):
    models = [m for m in (ENGINE, "dahl") if m]
    docs = []
    for i in range(2):
        comp = Comparison(models=models, t_end=0.3, work_precision=None, clearance=None)
        result = run_comparison(comp, jobs=2)
        files = R.write_report(result, tmp_path / str(i), jobs=1)
        docs.append(json.loads(files.metrics.read_text()))
    assert R.dumps(R.reproducible_part(docs[0])) == R.dumps(R.reproducible_part(docs[1]))


# --------------------------------------------------------------------------- failures
@pytest.fixture
def fakes(register_engines):
    register_engines(FAILING)
    return list(FAILING)


@pytest.mark.parametrize("jobs", [2, 1])
def test_failing_engines_do_not_lose_the_report(fakes, tmp_path, jobs):
    models = [m for m in fakes if jobs > 1 or m != "fake-crash"] + ["dahl"]
    comp = Comparison(models=models, t_end=0.2, work_precision=None, clearance=None, claims=False)
    result = run_comparison(comp, jobs=jobs, timeout=2.0)
    rows = {p.model: p for p in result.pairs}
    assert rows["fake-exploding"].status == "failed" and "RuntimeError: boom at t = 0.1 s" in rows["fake-exploding"].message
    assert rows["fake-nan"].status == "nan" and "non-finite" in rows["fake-nan"].message
    assert rows["fake-sleeper"].status == "timeout"
    if jobs > 1:
        assert rows["fake-crash"].status == "failed" and "exit code 3" in rows["fake-crash"].message
    assert rows["dahl"].status == "ok" and rows["dahl"].metrics
    assert not result.passed and result.exit_code == 1
    files = R.write_report(result, tmp_path / "out", jobs=1)
    doc = json.loads(files.metrics.read_text())
    assert doc["pairs"]["fake-exploding"]["message"].startswith("RuntimeError")
    assert set(doc["summary"]["failed"]) >= {"fake-exploding", "fake-nan", "fake-sleeper"}
    assert "timeout" in files.index.read_text() and "timeout" in R.summary_text(result)


def test_unavailable_engine_is_a_row_not_a_crash(register_engines):
    register_engines(MISSING)
    result = run_comparison(Comparison(models=["fake-missing", "dahl"], t_end=0.1, work_precision=None,
                                       clearance=None, claims=False), jobs=1)
    row = result.pairs[0]
    assert row.status == "unavailable" and "pip install bc-no-such-package" in row.message
    assert row.passed is False  # it was asked for by name


# --------------------------------------------------------------------------- the command
def test_report_command_exit_codes(tmp_path, capsys):
    assert cli.main(["report", "--models", "no-such-engine"]) == 2
    assert "unknown model 'no-such-engine'" in capsys.readouterr().err
    assert cli.main(["report", "--case", "no-such-case"]) == 2
    assert cli.main(["report", "--t-end", "-1"]) == 2
    out = tmp_path / "dahl"
    code = cli.main(["report", "--models", "dahl", "--t-end", "0.3", "-o", str(out), "--no-work-precision",
                     "--no-clearance", "--jobs", "1"])
    captured = capsys.readouterr()
    assert code == 0, captured  # dahl is informational: nothing checked can fail
    assert (out / "index.html").is_file() and (out / "metrics.json").is_file()
    assert "runs to do" in captured.err and "dahl" in captured.out and "exit code 0" in captured.out


# --------------------------------------------------------------------------- equations table
def test_equation_corrections_table(tmp_path):
    rows, note = R.equation_corrections(tmp_path / "EQUATIONS.md")
    assert rows == [] and "does not exist yet" in note
    (tmp_path / "EQUATIONS.md").write_text("# Equations\n\nNo table here.\n")
    rows, note = R.equation_corrections(tmp_path / "EQUATIONS.md")
    assert rows == [] and "no table" in note
    (tmp_path / "EQUATIONS.md").write_text(textwrap.dedent("""\
        # Equations

        | Eq. | Paper prints | Correct | Effect |
        |---|---|---|---|
        | 3 | `g L sin q2` inside the bracket | `g sin q2` | wrong units otherwise |
        | 9 | `-mu_k N sign(...)` | `+mu_k N sign(...)` | friction direction at break-away |

        Text after.
        """))
    rows, note = R.equation_corrections(tmp_path / "EQUATIONS.md")
    assert [r["eq"] for r in rows] == ["3", "9"] and rows[0]["correct"] == "`g sin q2`" and "2 rows" in note


# --------------------------------------------------------------------------- in a real browser
def test_html_report_in_a_headless_browser(short):
    _, files = short
    with headless_chromium() as browser:
        browser.get(files.index.resolve().as_uri())
        assert browser.execute_script("return document.readyState") == "complete"
        assert "bearing-crosscheck report" in browser.title
        images = browser.execute_script(
            "return Array.from(document.images).map(i => [i.getAttribute('src'), i.complete, i.naturalWidth])")
        assert images and all(ok and width > 100 for _, ok, width in images), images
        assert not console_problems(browser)
        assert browser.execute_script("return document.querySelectorAll('#discrepancy ~ div table').length") > 0


# --------------------------------------------------------------------------- the committed example
ROOT = Path(__file__).resolve().parents[2]


def _table(text: str) -> list[str]:
    """The first Markdown table that starts with the discrepancy table's header."""
    lines = text.splitlines()
    start = next((i for i, line in enumerate(lines) if line.startswith("| metric | unit | tolerance |")), None)
    if start is None:
        return []
    end = start
    while end < len(lines) and lines[end].startswith("|"):
        end += 1
    return lines[start:end]


def test_committed_example_matches_its_snippet_and_the_readme():
    """reports/paper/ is regenerated by `bearing-crosscheck report --readme-snippet reports/README_SNIPPET.md`;
    the snippet (and the README, once it shows the table) must show the committed report's table."""
    snippet_file, report_md = ROOT / "reports" / "README_SNIPPET.md", ROOT / "reports" / "paper" / "report.md"
    if not snippet_file.exists():
        pytest.skip("no committed example yet")
    snippet = snippet_file.read_text()
    table = _table(snippet)
    assert table and table == _table(report_md.read_text())
    assert (ROOT / "reports" / "paper" / "figures" / R.HEADLINE).is_file()
    assert f"(reports/paper/figures/{R.HEADLINE})" in snippet
    doc = json.loads((ROOT / "reports" / "paper" / "metrics.json").read_text())
    assert doc["comparison"]["t_end_s"] == 15 and doc["case"]["name"] == "paper"
    readme = (ROOT / "README.md").read_text() if (ROOT / "README.md").exists() else ""
    if _table(readme):
        assert _table(readme) == table, "README.md shows another discrepancy table than reports/README_SNIPPET.md"
