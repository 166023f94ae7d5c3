"""The HTML report: offline, complete, every listed run reproducible from the files beside it."""

from __future__ import annotations

import contextlib
import io
import os
import re
import shutil
from html.parser import HTMLParser
from urllib.parse import unquote

import pytest

from harness.cli import main
from harness.pipeline import HarnessContext, evaluate_batch
from harness.report import ReportConfig, build_report
from harness.report.explore import EXPLORE_JS
from harness.report.payload import expanded_html
from mvff.scenario_io import load_scenario

SECTIONS = ("headline", "regressions", "matrix", "runs", "distributions", "worst", "failed", "history",
            "provenance")


class _Collect(HTMLParser):
    def __init__(self):
        super().__init__()
        self.ids: list[str] = []
        self.links: list[str] = []
        self.tags: set[str] = set()
        self.svg_count = 0
        self.attrs: list[tuple[str, str]] = []

    def handle_starttag(self, tag, attrs):
        self.tags.add(tag)
        d = dict(attrs)
        self.attrs += [(k, v or "") for k, v in attrs]
        if "id" in d:
            self.ids.append(d["id"])
        if tag == "a" and "href" in d:
            self.links.append(d["href"])
        if tag == "svg":
            self.svg_count += 1

    handle_startendtag = handle_starttag


def parse(html: str) -> _Collect:
    p = _Collect()
    p.feed(html)
    return p


@pytest.fixture(scope="module")
def html(night) -> str:
    # As the browser's DOM holds it: the failed runs' card bodies put back from their payload.
    return expanded_html(night.report.read_text(encoding="utf-8"))


@pytest.mark.slow
def test_report_has_no_url_and_no_external_resource(html):
    assert not re.search(r"https?://", html, flags=re.I)
    assert "xmlns" not in html and "<!DOCTYPE svg" not in html
    doc = parse(html)
    assert not doc.tags & {"link", "img", "iframe", "object", "embed"}
    assert not [v for k, v in doc.attrs if k == "src"]
    # One script: the report's own inline one (filter, sort, drill-down), which requests nothing.
    [script] = re.findall(r"<script>(.*?)</script>", html, flags=re.S)
    assert html.count("<script") == 1 and script == EXPLORE_JS
    assert not re.search(r"fetch|XMLHttpRequest|import\(|\.src\b|WebSocket|sendBeacon", script)


def test_report_has_every_section_and_figure(night, html):
    doc = parse(html)
    for section in SECTIONS:
        assert section in doc.ids
    assert 'data-figure="dist-min"' in html and 'data-figure="dist-dcpa"' in html
    assert 'data-figure="dist-course"' in html
    worst = re.findall(r'data-figure="worst\d+-\d+"', html)
    assert len(worst) == min(6, night.stored.n_runs)
    assert "<title>minimum distance per run</title>" in html   # every figure has a title


def test_element_ids_are_unique_and_every_reference_resolves(html):
    doc = parse(html)
    assert len(doc.ids) == len(set(doc.ids))
    ids = set(doc.ids)
    refs = set(re.findall(r'href="#([^"]+)"', html)) | set(re.findall(r"url\(#([^)]+)\)", html))
    assert refs and refs <= ids


def test_recording_links_resolve_to_the_mcap_files(night, html):
    links = [unquote(h) for h in parse(html).links if h.endswith(".mcap")]
    assert links
    for link in links:
        target = (night.report.parent / link).resolve()
        assert target.is_file() and target.parent.parent.name == "mcap"


def test_every_rerun_command_reproduces_its_run(night, html):
    # Absolute paths (the commands work from any directory), under the report's scenarios/.
    root = str(night.report.parent.resolve()) + "/"
    commands = [c[len(root):] for c in re.findall(r"mvff run (/\S+\.toml)", html) if c.startswith(root)]
    assert commands and len(commands) == len(re.findall(r"mvff run (/\S+\.toml)", html)) - html.count(
        "mvff run " + str(night.night_dir.resolve()) + "/witness/")
    runs = night.stored.runs.set_index("scenario_id")
    files = sorted(set(commands))
    for rel in files:
        scenario = load_scenario(night.report.parent / rel)
        assert scenario.canonical_json() == runs.loc[scenario.id, "scenario_json"]
    # Simulating the written files gives the stored run ids (run id = scenario content + rule base).
    suite = [f for f in files if f.startswith("scenarios/suite-")][:1]
    generated = [f for f in files if not f.startswith("scenarios/suite-")][:1]
    assert suite and generated
    scenarios = [load_scenario(night.report.parent / f) for f in suite + generated]
    result = evaluate_batch(scenarios, HarnessContext.default())
    for k, s in enumerate(scenarios):
        assert result.run_ids[k] == runs.loc[s.id, "run_id"]
    assert result.passed[0] == bool(runs.loc[scenarios[0].id, "passed"])
    assert result.metrics.per_run["min_dist_nm"][0] == pytest.approx(runs.loc[scenarios[0].id, "min_dist_nm"], abs=1e-12)
    assert "mvff campaign --profile ci --seed 0 --count 7 --navigator mvff" in html


def test_headline_and_provenance(night, html):
    h = night.manifest.headline
    assert f"<div class=\"v\">{h.runs}</div>" in html
    assert night.manifest.rule_base_hash in html
    assert "mvff nightly --profile ci (test)" in html
    assert "no baseline" in html


def _cli(*argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(argv))
    return code, out.getvalue(), err.getvalue()


@pytest.mark.slow
def test_mvff_report_writes_elsewhere_with_relative_links(night, tmp_path):
    out = tmp_path / "elsewhere"
    code, stdout, _ = _cli("report", str(night.night_dir), "--out", str(out))
    assert code == 0 and str(out / "index.html") in stdout
    html = (out / "index.html").read_text()
    for link in (unquote(h) for h in parse(html).links if h.endswith(".mcap")):
        assert not os.path.isabs(link)
        assert (out / link).resolve().is_file()


def test_report_of_a_run_directory_without_manifest(night, tmp_path):
    # The layout of `mvff run --out DIR`: a dataset and recordings, no night.json.
    for sub in ("dataset", "mcap"):
        shutil.copytree(night.night_dir / sub, tmp_path / "runs" / sub)
    path = build_report(tmp_path / "runs", config=ReportConfig(worst_n=1))
    html = path.read_text()
    doc = parse(html)
    assert "history" not in doc.ids and "provenance" in doc.ids
    # Titled by what ran (campaigns, not a night) and judged by its runs alone: no exit code.
    assert re.search(r"<title>mvff campaign [^<]*suite-simc", html)
    assert "CAMPAIGN: FAILED RUNS" in html and "(exit " not in html and "no baseline" not in html
    assert not re.search(r"https?://", html)


def test_report_of_a_directory_without_runs_is_bad_input(tmp_path):
    code, _, err = _cli("report", str(tmp_path))
    assert code == 2 and str(tmp_path) in err and "dataset" in err
