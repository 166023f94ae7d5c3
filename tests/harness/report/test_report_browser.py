"""The report in a real browser: headless Debian Chromium driven by Playwright.

Playwright's Python package drives the system browser through `executable_path` (no browser
download: `playwright install` is never run). Skipped, with the reason, when /usr/bin/chromium
(.ci/install-browser.sh installs it) or the playwright package is absent.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

CHROMIUM = Path("/usr/bin/chromium")
# The project's headless flags (REFERENCE section 6); --headless itself comes from headless=True
# and --user-data-dir from launch_persistent_context (a fresh directory per test).
FLAGS = ["--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync"]

pytestmark = [pytest.mark.browser, pytest.mark.slow]  # slow tier: headless Chromium


@pytest.fixture(scope="module")
def browser_page(tmp_path_factory):
    if not CHROMIUM.exists():
        pytest.skip(f"{CHROMIUM} is not installed (run .ci/install-browser.sh)")
    sync_api = pytest.importorskip("playwright.sync_api", reason="the playwright package is not installed")
    profile = tmp_path_factory.mktemp("chromium-profile")
    with sync_api.sync_playwright() as p:
        context = p.chromium.launch_persistent_context(
            str(profile), executable_path=str(CHROMIUM), headless=True, args=FLAGS,
            viewport={"width": 1400, "height": 1000})
        try:
            yield context
        finally:
            context.close()


def test_report_loads_offline_without_errors_and_plots_render(browser_page, night, tmp_path):
    page = browser_page.new_page()
    problems, requests = [], []
    page.on("console", lambda m: problems.append(f"console {m.type}: {m.text}") if m.type in ("error", "warning") else None)
    page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
    page.on("requestfailed", lambda r: problems.append(f"request failed: {r.url}"))
    page.on("request", lambda r: requests.append(r.url))
    page.goto(night.report.resolve().as_uri(), wait_until="load")

    assert page.title().startswith("mvff nightly")
    figures = page.evaluate("""() => Array.from(document.querySelectorAll('svg.figure')).map(s => {
        const r = s.getBoundingClientRect();
        const broken = Array.from(s.querySelectorAll('use')).filter(
            u => !document.getElementById((u.getAttribute('href') || '').slice(1))).length;
        return {name: s.dataset.figure, w: r.width, h: r.height, paths: s.querySelectorAll('path').length,
                drawn: s.getBBox().width * s.getBBox().height, broken: broken};
    })""")
    html = night.report.read_text()
    assert len(figures) == len(re.findall(r"<svg ", html)) >= 4
    for f in figures:
        assert f["w"] > 100 and f["h"] > 100, f
        assert f["paths"] > 10 and f["drawn"] > 0 and f["broken"] == 0, f
    names = {f["name"] for f in figures}
    assert {"dist-min", "dist-dcpa", "dist-course"} <= names and any(n.startswith("worst") for n in names)
    # Every section is laid out and the page makes no request beyond its own file.
    heights = page.evaluate("() => Array.from(document.querySelectorAll('section')).map(s => s.offsetHeight)")
    assert heights and min(heights) > 0
    assert all(u.startswith("file://") for u in requests), requests
    assert problems == []

    shot = tmp_path / "report.png"
    page.screenshot(path=str(shot), full_page=False)
    assert shot.stat().st_size > 10_000
    page.close()


def test_fragment_links_land_on_their_sections(browser_page, night):
    page = browser_page.new_page()
    page.goto(night.report.resolve().as_uri() + "#provenance")
    top, scrolled, height = page.evaluate("""() => [document.getElementById('provenance').getBoundingClientRect().top,
                                                  window.scrollY, window.innerHeight]""")
    assert scrolled > 0 and 0 <= top < height
    page.close()
