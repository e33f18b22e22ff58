"""The documentation site builds from this checkout with no warning, its links hold, and its pages render.

One build per session (`site`), into a temporary directory, exactly as ``make -C docs html`` does it:
``sphinx-build -E -W --keep-going -b html docs <tmp>`` in a child process (the generated pages are
written fresh into docs/_generated/, myst-nb executes the four notebooks).  Then

* every relative link and image of every built page points to a file of the site (and an anchor to an
  id in it): the site works without the repository;
* the generated pages hold what the code holds (every case key with its unit and meaning, every
  registered engine, every metric with its tolerance derivation);
* headless Chromium opens the entry page, a notebook page and the equations page from a local HTTP server
  on 127.0.0.1: every image loads and is not empty, no notebook output shows an error, the equations are
  typeset, and the console is clean.

Skipped where the ``docs`` extra (sphinx, myst-nb, the theme) is not installed, like the notebook tests
without theirs.  The build takes 1.5-3 minutes on the 2-core machine (the notebooks most of it).
"""

from __future__ import annotations

import functools
import http.server
import re
import subprocess
import sys
import threading
import time
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest

pytest.importorskip("sphinx", reason="the docs extra is not installed: pip install -e \".[docs]\"")
pytest.importorskip("myst_nb", reason="the docs extra is not installed: pip install -e \".[docs]\"")
pytest.importorskip("pydata_sphinx_theme", reason="the docs extra is not installed: pip install -e \".[docs]\"")
pytest.importorskip("jupytext", reason="the docs extra is not installed: pip install -e \".[docs]\"")

pytestmark = pytest.mark.slow  # about two minutes (still part of CI)

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
BUDGET = 360  # s: twice the 3-minute target, so that a loaded CI machine does not fail it
NOTEBOOK_PAGE = "_generated/notebooks/01_journal_bearing_pendulum.html"
EQUATIONS_PAGE = "_generated/analytic/EQUATIONS.html"


@pytest.fixture(scope="session")
def site(tmp_path_factory) -> tuple[Path, float]:
    """(the built site's folder, the build's wall time in s)."""
    from comparisons import load_case, simulate

    case = load_case("paper")  # the reference's numba kernels compiled (or loaded) once, not in the build's time
    for model in ("coulomb", "dahl", "friction-circle", "viscous", "viscous-power"):
        simulate(model, case, t_end=0.01)
    out = tmp_path_factory.mktemp("docs")
    cmd = [sys.executable, "-m", "sphinx", "-E", "-W", "--keep-going", "-b", "html", "-d", str(out / "doctrees"),
           str(DOCS), str(out / "html")]
    start = time.perf_counter()
    run = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=2 * BUDGET)
    elapsed = time.perf_counter() - start
    log = run.stdout + run.stderr
    warnings = [line for line in log.splitlines() if re.search(r"WARNING|ERROR|CRITICAL", line) and "[IPKernelApp]" not in line]
    assert run.returncode == 0, "the docs build failed:\n" + "\n".join(warnings or log.splitlines()[-40:])
    assert not warnings, warnings
    print(f"docs built in {elapsed:.0f} s")
    return out / "html", elapsed


def test_site_builds_without_warnings_in_time(site, record_property) -> None:
    html, elapsed = site
    record_property("build_s", round(elapsed, 1))
    assert (html / "index.html").exists()
    assert elapsed < BUDGET, f"the docs build took {elapsed:.0f} s; keep it under 3 minutes"


# --------------------------------------------------------------------------- links
class _Links(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.links: list[str] = []
        self.ids: set[str] = set()

    def handle_starttag(self, tag, attrs) -> None:
        a = dict(attrs)
        if a.get("id"):
            self.ids.add(a["id"])
        if tag == "a" and a.get("name"):
            self.ids.add(a["name"])
        for key in ("href", "src"):
            if a.get(key) and not (tag == "link" and a.get("rel") in ("preconnect", "dns-prefetch")):
                self.links.append(a[key])


@functools.lru_cache(maxsize=None)
def _parsed(path: Path) -> _Links:
    p = _Links()
    p.feed(path.read_text(encoding="utf-8", errors="replace"))
    return p


def test_every_internal_link_resolves(site) -> None:
    """Every relative href/src of every page (the theme's, the notebooks', the reports') is a file of the
    site, and every #anchor an id of its page; nothing points into the repository outside the site."""
    html = site[0].resolve()
    pages = sorted(html.rglob("*.html"))
    assert len(pages) > 20
    broken = []
    for page in pages:
        if "_static" in page.relative_to(html).parts:
            continue
        as_is = page.relative_to(html).parts[0] == "reports"  # the committed reports' own HTML, copied as it is
        for link in _parsed(page).links:
            parts = urlsplit(link)
            if parts.scheme or link.startswith(("//", "mailto:", "data:", "javascript:")):
                continue
            target = (page.parent / unquote(parts.path)).resolve() if parts.path else page
            if parts.path and target.is_dir():
                target = target / "index.html"
            if not target.is_relative_to(html) or not target.exists():
                broken.append(f"{page.relative_to(html)}: {link}")
                continue
            if parts.fragment and target.suffix == ".html" and not as_is and parts.fragment not in _parsed(target).ids:
                broken.append(f"{page.relative_to(html)}: {link} (no id {parts.fragment!r})")
    assert not broken, "\n".join(broken[:50])


# --------------------------------------------------------------------------- generated pages
def _text(path: Path) -> str:
    """A page's text, tags removed, entities and Sphinx's smart quotes undone, whitespace collapsed."""
    import html

    text = html.unescape(re.sub(r"<[^>]+>", " ", path.read_text(encoding="utf-8")))
    return re.sub(r"\s+", " ", text.replace("\u2019", "'").replace("\u201c", '"').replace("\u201d", '"'))


def test_generated_pages_hold_the_code(site) -> None:
    html, _ = site
    from analytic.case import DIMENSIONS, MEANINGS
    from comparisons.metrics import CATALOGUE
    import engines

    keys = _text(html / "guides" / "case-files.html")
    for key, (_, unit) in DIMENSIONS.items():
        assert key in keys and MEANINGS[key].split(",")[0] in keys, key
    settings = _text(html / "guides" / "engines.html")
    for name in engines.names():
        assert f"[engines.{name}]" in settings, name
    assert "N/m" in settings and "Why these defaults" in settings
    metrics_page = _text(html / "guides" / "metrics.html")
    for name in CATALOGUE:
        assert name in metrics_page, name
    assert "How it is derived" in metrics_page and "T0 dA sum|A_k| / 16" in metrics_page
    api = _text(html / "api" / "engines.html")
    assert "StepEngine" in api and "default_settings" in api and "resolve_settings" in api
    equations = _text(html / EQUATIONS_PAGE)
    assert "Paper prints" in equations and "Modelling choices" in equations
    assert (html / "reports" / "paper" / "index.html").exists() and (html / "reports" / "paper" / "metrics.json").exists()


# --------------------------------------------------------------------------- in a browser
@pytest.fixture(scope="module")
def served(site):
    """The built site on a local HTTP server (127.0.0.1, a free port), as a reader's browser sees it."""
    html, _ = site
    handler = functools.partial(_QuietHandler, directory=str(html))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{server.server_address[1]}"
    server.shutdown()
    server.server_close()


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args) -> None:
        pass


def _open(browser, url: str) -> None:
    from selenium.webdriver.support.ui import WebDriverWait

    browser.get(url)
    WebDriverWait(browser, 30).until(lambda b: b.execute_script("return document.readyState") == "complete")
    browser.execute_script("document.querySelectorAll('img').forEach(i => { i.loading = 'eager'; });")
    WebDriverWait(browser, 30).until(lambda b: b.execute_script(
        "return Array.from(document.images).every(i => i.complete);"))


def _images(browser) -> list[dict]:
    return browser.execute_script(
        "return Array.from(document.querySelectorAll('article img, main img')).map(i => "
        "({src: i.currentSrc || i.src, w: i.naturalWidth, h: i.naturalHeight, shown: i.getBoundingClientRect().width}));")


def test_pages_render_in_a_browser(served) -> None:
    from selenium.webdriver.support.ui import WebDriverWait

    from tests.browser import console_problems, headless_chromium

    with headless_chromium() as browser:
        browser.set_window_size(1400, 1000)
        _open(browser, f"{served}/index.html")
        images = _images(browser)
        assert images and all(i["w"] > 100 and i["h"] > 100 and i["shown"] > 0 for i in images), images
        assert "Getting started" in browser.find_element("tag name", "body").text
        assert not console_problems(browser), console_problems(browser)

        _open(browser, f"{served}/{NOTEBOOK_PAGE}")
        figures = [i for i in _images(browser) if "/_images/" in i["src"] or i["src"].startswith("data:")]
        assert len(figures) >= 3, figures
        assert all(i["w"] > 100 and i["h"] > 100 and i["shown"] > 0 for i in figures), figures
        outputs = browser.execute_script(
            "return Array.from(document.querySelectorAll('.cell_output')).map(e => e.innerText);")
        assert outputs, "no executed outputs on the notebook page"
        bad = [o[:300] for o in outputs if re.search(r"Traceback|Error:|Exception", o)]
        assert not bad, bad
        assert not browser.find_elements("css selector", ".output.traceback, .output.error, .system-message")
        assert not console_problems(browser), console_problems(browser)

        _open(browser, f"{served}/{EQUATIONS_PAGE}")
        WebDriverWait(browser, 30).until(lambda b: b.find_elements("css selector", "mjx-container"))
        assert not browser.find_elements("css selector", "mjx-merror"), "MathJax could not typeset an equation"
        assert not console_problems(browser), console_problems(browser)
