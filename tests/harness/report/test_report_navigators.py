"""The report by navigator: a headline, a matrix and worst cases per navigator, the navigators
side by side, and re-run commands that reproduce each worst case exactly."""

from __future__ import annotations

import contextlib
import functools
import io
import json
import re
import shlex

import pytest

from harness.campaign import CampaignConfig, run_campaign
from harness.cli import main
from harness.oracles import default_oracle_config
from harness.pipeline import HarnessContext
from harness.report import ReportConfig, build_report
from harness.report.build import stored_matrix
from harness.storage import load_stored_runs
from harness.verdicts import oracle_verdicts

pytestmark = pytest.mark.slow  # slow tier: a campaign of several navigators, reported

NAVIGATORS = ("mvff", "track-keeping", "vff")
COUNT = 2


def _section(html: str, anchor: str) -> str:
    start = html.index(f'<section id="{anchor}">')
    return html[start:html.index("</section>", start)]


def _worst_cases(html: str) -> list[tuple[str, list[str]]]:
    """(run id, re-run argv) of every case in the worst-cases section, in page order."""
    worst = _section(html, "worst")
    cases = []
    for block in worst.split('<div class="case">')[1:]:
        run_id = re.search(r"<tbody><tr><td>[^<]*</td><td>([^<]*)</td>", block).group(1)  # campaign, run id
        command = re.search(r"<pre>(mvff run [^<]*)</pre>", block).group(1).splitlines()[0]
        cases.append((run_id, shlex.split(command.replace("&#x27;", "'").replace("&quot;", '"'))))
    return cases


def _rerun(report_dir, argv, monkeypatch) -> dict:
    assert argv[:2] == ["mvff", "run"]
    out = io.StringIO()
    monkeypatch.chdir(report_dir)
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()):
        code = main([*argv[1:], "--json"])
    assert code in (0, 1)
    [line] = out.getvalue().splitlines()
    return json.loads(line)


def _assert_reproduces(stored_row, replay) -> None:
    assert replay["run_id"] == stored_row["run_id"]
    assert replay["navigator"] == stored_row["navigator"]
    # Exactly: the same scenario, navigator, rule base and profile give the same numbers.
    assert replay["min_distance_nm"] == stored_row["min_dist_nm"]
    assert replay["passed"] == bool(stored_row["passed"])
    assert oracle_verdicts(replay["oracles"]) == oracle_verdicts(stored_row["oracle_results"])


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    out = tmp_path_factory.mktemp("navigators")
    # Two encounters (head-on, crossing give-way) per navigator keep it a few seconds.
    result = run_campaign(CampaignConfig(count=COUNT, navigators=NAVIGATORS, workers=1, out=out))
    report = build_report(out, config=ReportConfig(worst_n=1))
    return out, result, report


def test_one_headline_matrix_and_worst_cases_per_navigator_and_a_comparison(campaign):
    out, result, report = campaign
    html = report.read_text(encoding="utf-8")
    assert not (out / "oracles").exists()        # the default profile needs no copy
    for nav in NAVIGATORS:
        for part in ("headline", "matrix", "worst"):
            assert f'id="{part}-{nav}"' in html
    comparison = _section(html, "comparison")
    assert [re.findall(r"<th>([^<]*)</th>", comparison)[1:4]] == [list(NAVIGATORS)]
    # The stored runs' matrix is the campaign's: per navigator, the same totals per oracle.
    assert stored_matrix(load_stored_runs(out)).comparison() == result.matrix().comparison()
    runs_row = re.search(r"<tr><th>runs</th>(.*?)</tr>", comparison).group(1)
    assert re.findall(r"<td><a [^>]*>(\d+)</a></td>", runs_row) == [str(COUNT)] * len(NAVIGATORS)


def test_every_worst_case_reruns_exactly_under_the_navigator_that_ran_it(campaign, monkeypatch):
    out, _, report = campaign
    runs = load_stored_runs(out).runs.set_index("run_id")
    cases = _worst_cases(report.read_text(encoding="utf-8"))
    assert len(cases) == len(NAVIGATORS)
    assert {runs.loc[run_id, "navigator"] for run_id, _ in cases} == set(NAVIGATORS)
    for run_id, argv in cases:
        row = runs.loc[run_id].to_dict() | {"run_id": run_id}
        assert argv[argv.index("--navigator") + 1] == row["navigator"]
        assert "--rule-base" not in argv and "--oracles" not in argv     # the defaults
        _assert_reproduces(row, _rerun(report.parent, argv, monkeypatch))


def test_rerun_names_a_rule_base_and_an_oracle_profile_that_are_not_the_defaults(tmp_path, monkeypatch):
    profile = default_oracle_config().with_changes(name="wide-berth", min_passing_dist_nm=0.8)
    config = CampaignConfig(count=1, navigators=("vff",), workers=1, out=tmp_path, oracles=profile)
    run_campaign(config, functools.partial(HarnessContext.for_rule_base, "ruspini"))
    # The runs table names the profile; its thresholds are kept beside the runs, so the report
    # (given no profile) finds it.
    assert (tmp_path / "oracles" / f"wide-berth-{profile.hash}.toml").is_file()
    report = build_report(tmp_path, config=ReportConfig(worst_n=1))
    # Its thresholds, not the default's, are the distributions' lines.
    assert f"Threshold lines: oracle profile 'wide-berth' ({profile.hash})" in report.read_text(encoding="utf-8")
    runs = load_stored_runs(tmp_path).runs.set_index("run_id")
    [(run_id, argv)] = _worst_cases(report.read_text(encoding="utf-8"))
    assert argv[argv.index("--navigator") + 1] == "vff"
    assert argv[argv.index("--rule-base") + 1] == "ruspini"
    assert argv[argv.index("--oracles") + 1] == str((report.parent / "oracles" / f"wide-berth-{profile.hash}.toml").resolve())
    _assert_reproduces(runs.loc[run_id].to_dict() | {"run_id": run_id}, _rerun(report.parent, argv, monkeypatch))


def test_reading_runs_back_and_reporting_never_simulates_or_recomputes(campaign, tmp_path):
    import sys

    from harness.encounters.cpa import cpa_from_states
    from harness.metrics import compute_metrics, target_metrics
    from harness.oracles.analysis import analyse
    from mvff.sim import simulate

    out, _, _ = campaign
    forbidden = {f.__code__: f.__qualname__ for f in (simulate, analyse, target_metrics, compute_metrics,
                                                      cpa_from_states)}
    called: set[str] = set()

    def profile(frame, event, arg):
        if event == "call" and frame.f_code in forbidden:
            called.add(forbidden[frame.f_code])

    sys.setprofile(profile)
    try:
        build_report(out, tmp_path / "report", config=ReportConfig(worst_n=1))
    finally:
        sys.setprofile(None)
    assert called == set()
