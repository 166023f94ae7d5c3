"""What the report's payloads (harness.report.payload) hold: every stored run in the runs table
and every failure on the failure map, decoded from the page itself, in Python and in headless
Chromium (skipped like test_report_browser.py without /usr/bin/chromium or playwright)."""

from __future__ import annotations

from pathlib import Path

import pytest

from harness.report.failure_maps import MAP_PAYLOAD_ID
from harness.report.payload import decode_payload, encode_payload, page_payloads
from harness.report.runs_table import RUNS_PAYLOAD_ID, shown_number
from harness.search.failure_map import stored_points
from harness.severity import PASSED_LABEL

CHROMIUM = Path("/usr/bin/chromium")
FLAGS = ["--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync"]


def test_payload_round_trip_is_inert_markup():
    data = {"a": [1, None, -0.5], "s": "<script>alert('x')</script> & \"q\""}
    text = encode_payload(data)
    assert set(text) <= set("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/=")
    assert decode_payload(text) == data
    assert encode_payload(data) == text          # byte-stable (gzip mtime 0)


def _failures(runs) -> list:
    return [p for p in stored_points(runs) if p.rel_course_deg is not None and p.label != PASSED_LABEL]


def test_the_page_lists_every_run_and_maps_every_failure(night):
    payloads = page_payloads(night.report.read_text(encoding="utf-8"))
    runs = night.stored.runs
    table = payloads[RUNS_PAYLOAD_ID]
    whole = set(table["whole_run"])
    listed = [r if i in whole else s + r for i, (s, r) in enumerate(zip(table["scenario"], table["run"]))]
    assert table["n"] == len(runs) == len(set(listed)) and set(listed) == set(runs["run_id"])
    assert dict(zip(listed, table["margin"])) == {run: shown_number(m)
                                                  for run, m in zip(runs["run_id"], runs["worst_margin"])}
    assert sum(1 - p for p in table["pass"]) == int((~runs["passed"]).sum())
    points = payloads[MAP_PAYLOAD_ID]["points"]
    labels = payloads[MAP_PAYLOAD_ID]["labels"]
    mapped = sorted(labels[k] for k in points["label"] if labels[k] != PASSED_LABEL)
    failures = _failures(runs)
    assert failures and mapped == sorted(p.label for p in failures)


@pytest.mark.browser
def test_the_browser_draws_every_run_and_every_failure(night):
    if not CHROMIUM.exists():
        pytest.skip(f"{CHROMIUM} is not installed (run .ci/install-browser.sh)")
    sync_api = pytest.importorskip("playwright.sync_api", reason="the playwright package is not installed")
    runs = night.stored.runs
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), headless=True, args=FLAGS)
        try:
            page = browser.new_page(viewport={"width": 1400, "height": 1000})
            problems = []
            page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
            page.on("console", lambda m: problems.append(m.text) if m.type in ("error", "warning") else None)
            page.goto(night.report.resolve().as_uri(), wait_until="load")
            page.wait_for_function("() => document.body.dataset.ready !== undefined")
            assert page.evaluate("() => document.body.dataset.ready") == "1"
            rows = page.evaluate("() => Array.from(document.querySelectorAll('#runs-table tbody tr'))"
                                 ".map(tr => tr.dataset.run)")
            assert sorted(rows) == sorted(runs["run_id"])
            # Each drawn dot is one `M...h0` of its label's path: count the failures drawn.
            drawn = page.evaluate("""() => Array.from(document.querySelectorAll('#failure-map svg.figure path.map-dots'))
                .map(p => [p.getAttribute('data-label'), (p.getAttribute('d').match(/M/g) || []).length])""")
            failures = _failures(runs)
            by_label: dict[str, int] = {}
            for p_ in failures:
                by_label[p_.label] = by_label.get(p_.label, 0) + 1
            assert {label: n for label, n in drawn if label != PASSED_LABEL} == by_label
            assert sum(n for _, n in drawn) == len([p_ for p_ in stored_points(runs) if p_.rel_course_deg is not None])
            assert problems == []
        finally:
            browser.close()
