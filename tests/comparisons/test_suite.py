"""The validation suite (comparisons/suite/, the `suite` command) on a small case and model set: its files
and matrices, resume, a failing engine, the one-coefficient engine in static-hold, Dask, the index page in
a headless browser, exit codes and the committed example."""

import json
from html.parser import HTMLParser
from pathlib import Path

import pytest

from comparisons import cli
from comparisons.run import registry
from comparisons.suite import SUITE_CASES, SuiteSpec, run_suite, write_suite
from comparisons.suite.write import readme_snippet, reproducible_part
from tests.browser import console_problems, headless_chromium
from tests.conftest import _clear_caches
from tests.fake_engines import FAILING, ONE_COEFFICIENT

ENGINE = next((e for e in ("exudyn", "pymunk-tangent") if e in registry.available()), None)
CASES = ("paper", "static-hold", "spin-down")
ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def fakes():
    """The one-coefficient and the exploding fake engines, registered for this module."""
    import engines
    from importlib import metadata

    mp = pytest.MonkeyPatch()
    found = dict(engines.entry_points())
    found.update({n: metadata.EntryPoint(n, v, engines.GROUP) for n, v in {**ONE_COEFFICIENT, **FAILING}.items()
                  if n in ("fake-one-coefficient", "fake-exploding")})
    mp.setattr(engines, "entry_points", lambda: dict(sorted(found.items())))
    _clear_caches()
    yield
    mp.undo()
    _clear_caches()


@pytest.fixture(scope="module")
def small(fakes, tmp_path_factory):
    """Three regimes over 1 s with one real engine, the one-coefficient fake, an engine that fails and dahl."""
    models = tuple(m for m in (ENGINE, "fake-one-coefficient", "fake-exploding", "dahl") if m)
    out = tmp_path_factory.mktemp("suite") / "suite"
    spec = SuiteSpec(cases=CASES, models=models, t_end=1.0)
    result = run_suite(spec, out, workers=2)
    files = write_suite(result, out, snippet=out.parent / "SUITE_SNIPPET.md", snippet_root=out.parent, jobs=2)
    return spec, result, out, files


def _cells(doc, case):
    return {c["model"]: c for c in next(c for c in doc["cases"] if c["name"] == case)["cells"]}


def test_suite_writes_every_file_and_every_case_report(small):
    _, result, out, files = small
    assert [f.name for f in files] == ["suite.json", "suite.md", "index.html", "SUITE_SNIPPET.md"]
    for case in CASES:
        assert (out / case / "index.html").is_file() and (out / case / "metrics.json").is_file()
        assert (out / case / "report.md").read_text().startswith(f"# bearing-crosscheck report: case {case}")
    doc = json.loads((out / "suite.json").read_text())
    assert [c["name"] for c in doc["cases"]] == list(CASES)
    assert doc["cases"][0]["t_end_s"] == 1.0 and doc["cases"][1]["reference_options"] == {"eps_limit": True}
    assert set(doc["volatile"]) >= {"timing", "wall_time_s", "machine", "source"}
    if ENGINE:
        assert ENGINE in doc["versions"] or any(ENGINE.split("-")[0] in k for k in doc["versions"])


def test_matrix_cells_carry_the_verdict_numbers_and_a_link(small):
    _, result, out, _ = small
    md = (out / "suite.md").read_text()
    matrix = md.split("## Can I trust it here?")[1].split("##")[0]
    header = next(line for line in matrix.splitlines() if line.startswith("| model"))
    assert [h.strip() for h in header.strip("|").split("|")] == ["model \\ case", *CASES]
    for case in CASES:
        assert f"]({case}/report.md)" in matrix
    dahl_row = next(line for line in matrix.splitlines() if line.startswith("| dahl"))
    assert "informational" in dahl_row and " s](" in dahl_row  # the wall time
    doc = json.loads((out / "suite.json").read_text())
    spin = _cells(doc, "spin-down")
    if ENGINE:
        cell = spin[ENGINE]
        assert set(cell["numbers"]) >= {"stop_time_s", "stop_minus_closed_form_s", "stop_minus_reference_s",
                                        "creep_median_m_s", "contact_lost_share_percent"}
        assert "does not stop within 1 s" in cell["words"]  # the closed form stops it at 7.76 s
        paper = _cells(doc, "paper")[ENGINE]
        assert paper["numbers"]["swing_amplitude_error_deg"] is not None and paper["verdict"]
    assert "## What each engine's alignment costs" in md


def test_a_failing_engine_costs_only_its_cells(small):
    _, result, out, _ = small
    doc = json.loads((out / "suite.json").read_text())
    for case in CASES:
        cells = _cells(doc, case)
        assert cells["fake-exploding"]["verdict"] == "failed" and cells["fake-exploding"]["passed"] is False
        assert cells["dahl"]["verdict"] == "informational"
        if ENGINE:
            assert cells[ENGINE]["verdict"] not in ("failed", "timeout", "nan", "unavailable")
    assert doc["summary"]["exit_code"] == 1 and all("fake-exploding" in v for v in doc["summary"]["failed"].values())


def test_static_hold_says_that_a_one_coefficient_engine_cannot_hold_the_load(small):
    """The fake is the exact model with mu_s = mu_k: it passes against its aligned reference, and the suite
    says beside the pass that it slides where the exact model holds the load, and what the alignment costs."""
    _, result, out, _ = small
    doc = json.loads((out / "suite.json").read_text())
    cell = _cells(doc, "static-hold")["fake-one-coefficient"]
    assert cell["verdict"] == "pass", cell
    assert cell["words"].startswith("cannot hold the load") and "mu = 0.13 (one friction coefficient)" in cell["words"]
    case = next(c for c in doc["cases"] if c["name"] == "static-hold")
    cost = next(a for a in case["alignment"] if a["model"] == "fake-one-coefficient")
    assert cost["changes"] == {"mu_static": [0.15, 0.13]} and cost["verdict"].endswith("metrics beyond tolerance")
    assert "does not hold the load" in cost["words"]
    assert "holds the load from the release" in (out / "static-hold" / "report.md").read_text()
    assert "cannot hold the load" in (out / "suite.md").read_text()


def test_resume_runs_nothing_new_and_matches_the_cases_made_in_children(small, tmp_path):
    """A second suite into the same folder takes every finished run; only the failed one is run again.  The
    first measured its cases (metrics, verdicts) in forked children two at a time, the trajectories passed
    back by reference; this one measures them here one after the other (one worker): the same reports."""
    from comparisons.report.document import reproducible_part as report_part

    spec, first, out, _ = small
    again = run_suite(spec, out, workers=1)
    failed_jobs = sum(1 for r in first.results.values() for p in r.pairs if p.model == "fake-exploding")
    assert again.ran == failed_jobs and again.reused == first.reused + first.ran - failed_jobs
    write_suite(again, tmp_path / "again", jobs=2)
    a = reproducible_part(json.loads((out / "suite.json").read_text()))
    b = reproducible_part(json.loads((tmp_path / "again" / "suite.json").read_text()))
    assert a == b
    for case in CASES:
        ours, here = out / case, tmp_path / "again" / case
        assert report_part(json.loads((ours / "metrics.json").read_text())) == report_part(
            json.loads((here / "metrics.json").read_text()))
        assert sorted(p.name for p in (ours / "figures").glob("*.png")) == sorted(p.name for p in (here / "figures").glob("*.png"))


def test_readme_snippet_shows_both_matrices(small):
    _, result, out, files = small
    text = files[-1].read_text()
    assert "suite/paper/report.md" in text and "suite/suite.json" in text
    assert text.count("| model \\ case |") == 1 and text.count("| engine \\ case |") == 1
    assert text == readme_snippet(result, "suite")


class _Links(HTMLParser):
    def __init__(self):
        super().__init__()
        self.links: list[str] = []

    def handle_starttag(self, tag, attrs):
        if tag == "a" and dict(attrs).get("href"):
            self.links.append(dict(attrs)["href"])


def test_index_page_in_a_headless_browser(small):
    _, result, out, _ = small
    parser = _Links()
    parser.feed((out / "index.html").read_text())
    assert parser.links and all((out / link).is_file() for link in parser.links), parser.links
    with headless_chromium() as browser:
        browser.get((out / "index.html").resolve().as_uri())
        assert browser.title == "bearing-crosscheck validation suite"
        assert not console_problems(browser)
        rows = browser.execute_script("return document.querySelectorAll('#matrix + table tbody tr').length")
        assert rows == len(result.spec.models)
        classes = browser.execute_script(
            "return Array.from(document.querySelectorAll('#matrix + table td')).map(td => td.className)")
        assert "fail" in classes and "info" in classes
        browser.find_element("css selector", '#matrix + table td a[href="static-hold/index.html"]').click()
        assert browser.title == "bearing-crosscheck report: static-hold"
        assert not console_problems(browser)


def test_dask_local_cluster_and_scheduler_address_give_the_local_suite(tmp_path):
    """The same suite.json (stable part) on local processes, a new LocalCluster and a scheduler's address."""
    pytest.importorskip("distributed")
    from distributed import LocalCluster

    args = ["suite", "--cases", "paper,spin-down", "--models", "dahl", "--t-end", "0.5", "--workers", "2"]
    assert cli.main(args + ["-o", str(tmp_path / "local")]) == 0
    assert cli.main(args + ["--executor", "dask", "-o", str(tmp_path / "dask")]) == 0
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        assert cli.main(args + ["--executor", "dask", "--scheduler", cluster.scheduler_address,
                                "-o", str(tmp_path / "address")]) == 0
    docs = [reproducible_part(json.loads((tmp_path / d / "suite.json").read_text())) for d in ("local", "dask", "address")]
    assert docs[0] == docs[1] == docs[2]
    timing = [json.loads((tmp_path / d / "suite.json").read_text())["volatile"]["timing"]["executor"]
              for d in ("local", "dask", "address")]
    assert timing[0] == "local" and timing[1] == timing[2] != "local"


@pytest.mark.parametrize("args, message", [
    (["--cases", "no-such-case"], "no-such-case"),
    (["--models", "no-such-engine"], "unknown model 'no-such-engine'"),
    (["--t-end", "-1"], "--t-end"),
    (["--cases", ""], "--cases"),
    (["--scheduler", "tcp://localhost:1"], "--scheduler: needs --executor dask"),
])
def test_bad_input_is_one_line_and_exit_2(args, message, capsys, tmp_path):
    assert cli.main(["suite", *args, "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1 and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_broken_case_file_and_a_file_in_the_way(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "bad"\n[geometry]\njournal_radius = "-1 in"\n')
    assert cli.main(["suite", "--cases", str(bad), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert "journal_radius" in err and len(err.splitlines()) == 1
    (tmp_path / "a_file").write_text("not a folder")
    assert cli.main(["suite", "--models", "dahl", "-o", str(tmp_path / "a_file" / "suite")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: -o") and "is a file, not a directory" in err and len(err.splitlines()) == 1


def test_committed_suite_matches_the_readme():
    """reports/suite/ is regenerated by `bearing-crosscheck suite --readme-snippet reports/SUITE_SNIPPET.md`;
    the README shows that snippet's matrices, and the example covers every regime and stays under 15 MB."""
    snippet = ROOT / "reports" / "SUITE_SNIPPET.md"
    if not snippet.exists():
        pytest.skip("no committed suite yet")
    doc = json.loads((ROOT / "reports" / "suite" / "suite.json").read_text())
    assert [c["name"] for c in doc["cases"]] == list(SUITE_CASES)
    text = snippet.read_text()
    readme = (ROOT / "README.md").read_text()
    body = text.split("-->", 1)[1].strip()
    assert body in readme, "README.md does not show reports/SUITE_SNIPPET.md"
    size = sum(f.stat().st_size for f in (ROOT / "reports" / "suite").rglob("*") if f.is_file() and "runs" not in f.parts)
    assert size < 15e6


def test_painleve_ratios_equal_the_per_sample_ratio_to_the_bit():
    """The regime facts' vectorized Painlevé ratio is `coulomb.painleve_ratio` at every sample, bit for bit."""
    import numpy as np

    from analytic.equations import coulomb
    from comparisons import load_case, simulate
    from comparisons.report.regime import painleve_ratios

    case = load_case("paper")
    tr = simulate("coulomb", case, t_end=0.3)
    sel = np.flatnonzero((tr.phase != "rolling") & (tr.friction_torque != 0))
    fdir = np.sign(tr.friction_torque[sel])
    p = coulomb.params(case)
    one = np.array([coulomb.painleve_ratio(tr.q1[i], tr.q2[i], f, p) for i, f in zip(sel, fdir)])
    assert sel.size > 100
    assert np.array_equal(painleve_ratios(case, tr.q1[sel], tr.q2[sel], fdir), one)
