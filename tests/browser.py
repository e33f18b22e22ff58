"""A headless Chromium for the HTML checks (skips the test where selenium, chromium or chromedriver is missing)."""

import shutil
import tempfile
from contextlib import contextmanager

import pytest


@contextmanager
def headless_chromium():
    """A selenium Chrome driver on a fresh profile, quit and removed afterwards."""
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        pytest.skip("selenium is not installed")
    binary = next((shutil.which(b) for b in ("chromium", "chromium-browser", "google-chrome") if shutil.which(b)), None)
    driver = shutil.which("chromedriver")
    if not binary or not driver:
        pytest.skip("chromium or chromedriver not installed (apt-get install -y chromium chromium-driver)")
    opts = webdriver.ChromeOptions()
    for arg in ("--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                "--disable-component-update", "--disable-sync", "--no-first-run"):
        opts.add_argument(arg)
    profile = tempfile.mkdtemp(prefix="bc-chromium-")
    opts.add_argument(f"--user-data-dir={profile}")
    opts.binary_location = binary
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    browser = webdriver.Chrome(options=opts, service=Service(driver))
    try:
        yield browser
    finally:
        browser.quit()
        shutil.rmtree(profile, ignore_errors=True)


def console_problems(browser) -> list[dict]:
    """The page's console errors and warnings."""
    return [e for e in browser.get_log("browser") if e["level"] in ("SEVERE", "WARNING")]
