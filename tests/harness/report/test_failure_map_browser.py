"""The report's failure map (harness.report.failure_maps) in headless Chromium: present, drawn
with its panels and legend, no broken references. Skipped like test_report_browser.py when
/usr/bin/chromium or playwright is absent."""

from __future__ import annotations

from pathlib import Path

import pytest

CHROMIUM = Path("/usr/bin/chromium")
FLAGS = ["--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync"]

pytestmark = pytest.mark.browser


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    if not CHROMIUM.exists():
        pytest.skip(f"{CHROMIUM} is not installed (run .ci/install-browser.sh)")
    sync_api = pytest.importorskip("playwright.sync_api", reason="the playwright package is not installed")
    with sync_api.sync_playwright() as p:
        context = p.chromium.launch_persistent_context(
            str(tmp_path_factory.mktemp("chromium-profile")), executable_path=str(CHROMIUM), headless=True,
            args=FLAGS, viewport={"width": 1400, "height": 1000})
        try:
            yield context
        finally:
            context.close()


def test_failure_map_is_drawn_in_the_report(browser, night, tmp_path):
    page = browser.new_page()
    problems = []
    page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
    page.on("console", lambda m: problems.append(m.text) if m.type in ("error", "warning") else None)
    page.goto(night.report.resolve().as_uri() + "#failure-map", wait_until="load")
    # The dots are drawn by the page's script from its payload (harness.report.failure_maps).
    page.wait_for_function("() => document.body.dataset.ready !== undefined")
    assert page.evaluate("() => document.body.dataset.ready") == "1"
    assert page.evaluate("() => document.querySelectorAll('#failure-map svg.figure path.map-dots').length") > 0
    info = page.evaluate("""() => {
        const s = document.querySelector('#failure-map svg.figure');
        if (!s) return null;
        const r = s.getBoundingClientRect();
        const broken = Array.from(s.querySelectorAll('use')).filter(
            u => !document.getElementById((u.getAttribute('href') || '').slice(1))).length;
        // Its text is SVG text (harness.report.svg): paths and texts together draw the panels.
        return {w: r.width, h: r.height, paths: s.querySelectorAll('path, text').length, broken: broken,
                title: (s.querySelector('title') || {}).textContent};
    }""")
    assert info is not None, "no failure map in the report"
    assert info["w"] > 300 and info["h"] > 150, info
    assert info["paths"] > 50 and info["broken"] == 0, info
    assert info["title"] == "failure map"
    shot = tmp_path / "failure_map.png"
    page.locator("#failure-map").screenshot(path=str(shot))
    assert shot.stat().st_size > 5_000
    assert problems == []
    page.close()
