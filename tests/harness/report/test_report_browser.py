"""The report in a real browser: headless Debian Chromium driven by Playwright.

Playwright's Python package drives the system browser through `executable_path` (no browser
download: `playwright install` is never run). Skipped, with the reason, when /usr/bin/chromium
(.ci/install-browser.sh installs it) or the playwright package is absent.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from harness.report.html import fmt
from harness.report.runs_table import SHOWN_DIGITS, shown_number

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


def open_report(page, url: str) -> None:
    """Load the report and wait for its script to have built the runs table and drawn the map
    from the page's payloads (decompressed asynchronously: harness.report.payload)."""
    page.goto(url, wait_until="load")
    page.wait_for_function("() => document.body.dataset.ready !== undefined")
    assert page.evaluate("() => document.body.dataset.ready") == "1"


def test_report_loads_offline_without_errors_and_plots_render(browser_page, night, tmp_path):
    page = browser_page.new_page()
    problems, requests = [], []
    page.on("console", lambda m: problems.append(f"console {m.type}: {m.text}") if m.type in ("error", "warning") else None)
    page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
    page.on("requestfailed", lambda r: problems.append(f"request failed: {r.url}"))
    page.on("request", lambda r: requests.append(r.url))
    open_report(page, night.report.resolve().as_uri())

    assert page.title().startswith("mvff nightly")
    figures = page.evaluate("""() => Array.from(document.querySelectorAll('svg.figure')).map(s => {
        const r = s.getBoundingClientRect();
        const broken = Array.from(s.querySelectorAll('use')).filter(
            u => !document.getElementById((u.getAttribute('href') || '').slice(1))).length;
        return {name: s.dataset.figure, w: r.width, h: r.height, paths: s.querySelectorAll('path').length,
                drawn: s.getBBox().width * s.getBBox().height, broken: broken};
    })""")
    html = night.report.read_text()
    # matplotlib figures are drawn open; the failed runs' cards (svg.track, svg.diagnostics) are
    # closed <details>, drawn when opened (the last test).
    assert len(figures) == len(re.findall(r'<svg class="figure"', html)) >= 4
    assert len(re.findall(r"<svg ", html)) == len(figures) + len(re.findall(r'<svg class="(?:track|diagnostics)"', html))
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
    open_report(page, night.report.resolve().as_uri() + "#provenance")
    top, scrolled, height = page.evaluate("""() => [document.getElementById('provenance').getBoundingClientRect().top,
                                                  window.scrollY, window.innerHeight]""")
    assert scrolled > 0 and 0 <= top < height
    page.close()


def _visible_rows(page) -> list[dict]:
    return page.evaluate("""() => Array.from(document.querySelectorAll('#runs-table tbody tr'))
        .filter(tr => !tr.hidden).map(tr => Object.assign({}, tr.dataset))""")


def test_filter_sort_drill_down_and_open_a_card_without_any_request(browser_page, night):
    page = browser_page.new_page()
    problems, requests = [], []
    page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
    page.on("console", lambda m: problems.append(m.text) if m.type in ("error", "warning") else None)
    page.on("request", lambda r: requests.append(r.url))
    url = night.report.resolve().as_uri()
    open_report(page, url)
    runs = night.stored.runs
    total = len(runs)
    assert len(_visible_rows(page)) == total

    # Filter: failed runs only; then sort by worst margin (ascending, then descending).
    page.select_option("#runs-filters select[name=verdict]", "fail")
    shown = _visible_rows(page)
    assert len(shown) == int((~runs["passed"]).sum()) > 1
    assert {r["verdict"] for r in shown} == {"fail"}
    assert page.inner_text("#runs-count") == f"{len(shown)} of {total} runs shown"
    page.click("#runs-table th[data-key=margin]")
    margins = [float(r["margin"]) for r in _visible_rows(page) if r["margin"]]
    assert margins == sorted(margins) and len(margins) == len(shown)
    page.click("#runs-table th[data-key=margin]")
    margins_desc = [float(r["margin"]) for r in _visible_rows(page) if r["margin"]]
    assert margins_desc == sorted(margins, reverse=True)
    # The rows are the stored failed runs with their stored worst margins, at the table's stated
    # precision (harness.report.runs_table.SHOWN_DIGITS significant digits), shown as fmt writes them.
    stored = runs[~runs["passed"]].set_index("run_id")["worst_margin"]
    assert sorted((r["run"], float(r["margin"])) for r in _visible_rows(page)) == sorted(
        (run, shown_number(m)) for run, m in stored.items())
    texts = page.evaluate("""() => Array.from(document.querySelectorAll('#runs-table tbody tr:not([hidden])'))
        .map(tr => [tr.dataset.run, tr.cells[6].textContent])""")
    assert sorted(map(tuple, texts)) == sorted((run, fmt(float(m), SHOWN_DIGITS)) for run, m in stored.items())

    # Drill down from a matrix cell (an oracle's cell of one kind): its filters are set and the
    # rows shown are the runs the cell counts.
    cell = page.locator("#matrix a.drill[data-drill*='applied:']").first
    drill = json.loads(cell.get_attribute("data-drill"))
    counted = int(re.match(r"(\d+)/(\d+)", cell.inner_text()).group(2))
    cell.click()
    shown = _visible_rows(page)
    assert len(shown) == counted
    assert page.input_value("#runs-filters select[name=verdict]") == ""
    oracle = drill["oracle"].split(":", 1)[1]
    for r in shown:
        assert r["navigator"] == drill["navigator"] and oracle in r["applied"].split()
        assert "kind" not in drill or r["kind"] == drill["kind"]
    assert page.evaluate("() => document.getElementById('runs').getBoundingClientRect().top") < 200

    # Open a failed run's card from its row: its track and diagnostics are drawn.
    page.click("#runs-reset")
    page.select_option("#runs-filters select[name=verdict]", "fail")
    link = page.locator("#runs-table tbody tr:not([hidden]) a[data-open]").first
    card_id = link.get_attribute("data-open")
    assert page.evaluate(f"() => document.getElementById('{card_id}').open") is False
    link.click()
    assert page.evaluate(f"() => document.getElementById('{card_id}').open") is True
    sizes = page.evaluate(f"""() => Array.from(document.getElementById('{card_id}')
        .querySelectorAll('svg.track, svg.diagnostics')).map(s => s.getBoundingClientRect().width)""")
    assert sizes and min(sizes) > 100

    # No network: the page itself is the only request.
    assert requests == [url], requests
    assert problems == []
    page.close()
