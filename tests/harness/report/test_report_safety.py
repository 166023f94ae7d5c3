"""Report safety: user strings (scenario titles and descriptions, obstacle ids, situation target
names) with script, attribute-injection, mathtext and NUL payloads are shown escaped; none
crashes the report."""

from __future__ import annotations

import json
import re
import tomllib
from pathlib import Path

import pytest
import tomli_w

from harness.cli import main
from harness.report.payload import expanded_html

pytestmark = pytest.mark.slow  # slow tier: a campaign of hostile payloads, reported

REPO = Path(__file__).resolve().parents[3]
FIG23 = REPO / "scenarios" / "paper" / "paper-c-fig23.toml"
SITUATION = REPO / "tests" / "data" / "trafficgen" / "tg_head_on.json"

PAYLOADS = [
    "<script>alert(1)</script>",
    '" onmouseover="alert(1)" x="',
    "' autofocus onfocus='alert(1)",
    "$\\frac{$",
    "$x$",
    "nul\x00char",
    "</title><img src=x onerror=alert(1)>",
    "--><script>alert(2)</script><!--",
]


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    work = tmp_path_factory.mktemp("unsafe")
    data = tomllib.loads(FIG23.read_text())
    data["title"] = " | ".join(PAYLOADS)
    data["description"] = "\n".join(PAYLOADS)
    target = data["obstacles"][0]
    data["obstacles"] = [dict(target, id=p[:64], north_nm=target["north_nm"] + 0.5 * k)
                         for k, p in enumerate(PAYLOADS)]
    scenario = work / "unsafe.toml"
    scenario.write_text(tomli_w.dumps(data))
    situation = json.loads(SITUATION.read_text())
    situation["title"] = PAYLOADS[0]
    situation["targetShips"][0]["static"]["name"] = PAYLOADS[1]
    situation["targetShips"][0]["static"]["id"] = PAYLOADS[3]
    sit_path = work / "unsafe.json"
    sit_path.write_text(json.dumps(situation))
    out = work / "out"
    code = main(["run", str(scenario), str(sit_path), "--navigator", "track-keeping", "--out", str(out), "--mcap", "all"])
    assert code == 1
    assert main(["report", str(out)]) == 0
    # As the browser's DOM holds it: the failed runs' card bodies put back from their payload.
    return expanded_html((out / "report" / "index.html").read_text(encoding="utf-8"))


def _without_own_script(report: str) -> str:
    """The page less its one inline script, which must be exactly the report's own."""
    from harness.report.explore import EXPLORE_JS

    own = f"<script>{EXPLORE_JS}</script>"
    assert report.count(own) == 1
    return report.replace(own, "")


def test_no_payload_reaches_the_page_raw(report):
    assert "<script" not in _without_own_script(report).lower()
    assert "<img" not in report.lower()
    assert "onmouseover=\"alert" not in report and "onfocus='alert" not in report
    assert "\x00" not in report


def test_payloads_are_shown_escaped(report):
    # The ids the report lists (the deciding target of each failed oracle) are shown, escaped.
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in report


def test_every_tag_is_one_the_report_writes(report):
    tags = {t.lower() for t in re.findall(r"<\s*([a-zA-Z][a-zA-Z0-9]*)", _without_own_script(report))}
    assert tags <= {"html", "head", "meta", "title", "style", "body", "header", "h1", "h2", "h3", "p", "nav",
                    "a", "section", "div", "table", "thead", "tbody", "tr", "th", "td", "pre", "code", "span",
                    "svg", "g", "path", "defs", "use", "clippath", "rect", "ul", "li", "details", "summary",
                    "small", "b", "em", "strong", "br", "figure", "figcaption", "main", "footer", "dl", "dt",
                    "dd", "polyline", "line", "circle", "text", "ellipse", "polygon", "style", "symbol", "image",
                    "metadata", "desc", "i", "hr", "caption", "colgroup", "col", "label", "sup", "sub", "select",
                    "option", "button"}, tags
