"""The report of a campaign of several navigators (one a plugin) with realism: its compliance
matrix is the campaign's, its page is neutral about the navigator, and every failed run can be
looked at (a recording or a `mvff record` command that writes it; a re-run command that works
from any directory)."""

from __future__ import annotations

import contextlib
import html as html_lib
import io
import json
import re
import shlex
from pathlib import Path
from urllib.parse import unquote

import pytest

from harness.campaign import CampaignConfig, run_campaign
from harness.campaign.generation_profile import load_generation_profile
from harness.campaign.matrix import compliance_matrix
from harness.campaign.summary import is_target_view, summary_from_row
from harness.cli import main
from harness.report import ReportConfig, build_report
from harness.report.build import stored_matrix
from harness.storage import load_stored_runs
from harness.storage.runs import navigator_of
from harness.report.payload import expanded_html

ROOT = Path(__file__).resolve().parents[3]
PLUGIN = f"{ROOT / 'examples' / 'navigators' / 'starboard_rule.py'}:StarboardRule"
NAVIGATORS = ("mvff", "track-keeping", PLUGIN)
REALISM = ROOT / "harness" / "data" / "generation_realism.toml"


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    out = tmp_path_factory.mktemp("campaign-realism")
    profile = load_generation_profile(REALISM)
    # One encounter per kind with currents, drift, sensor noise, ship sizes and navigating targets.
    result = run_campaign(CampaignConfig(count=7, navigators=NAVIGATORS, workers=1, out=out,
                                         realism=profile.realism))
    report = build_report(out, config=ReportConfig(worst_n=1))
    return out, result, report


def _section(text: str, anchor: str) -> str:
    start = text.index(f'<section id="{anchor}">')
    return text[start:text.index("</section>", start)]


def _cli(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(argv))
    return code, out.getvalue(), err.getvalue()


def test_the_reports_matrix_is_the_campaigns(campaign):
    out, result, report = campaign
    stored = load_stored_runs(out)
    ours, theirs = stored_matrix(stored), result.matrix()
    key = ["navigator", "kind", "oracle"]
    assert ours.cells.sort_values(key).reset_index(drop=True).equals(theirs.cells.sort_values(key).reset_index(drop=True))
    assert ours.collisions.sort_values(["navigator", "kind"]).reset_index(drop=True).equals(
        theirs.collisions.sort_values(["navigator", "kind"]).reset_index(drop=True))
    assert ours.render() == theirs.render()
    # The page prints those numbers: each navigator's runs row is the campaign's, kind by kind.
    page = expanded_html(report.read_text(encoding="utf-8"))
    for nav in theirs.navigators:
        columns, rows = theirs.grid(nav)
        part = page[page.index(f'id="matrix-{nav}"'):]
        runs_row = re.search(r"<tr><th>runs</th>(.*?)</tr>", part).group(1)
        assert re.findall(r">(\d+)</a></td>", runs_row) == [str(v) for v in rows[0][1]]
    # The test can fail: grouping every stored row by its stored encounter type (what the report
    # did) regroups this campaign, since navigating targets' runs are stored too and realism
    # moves the classifier's verdicts.
    rows = stored.runs.to_dict("records")
    assert any(is_target_view(r["scenario_json"]) for r in rows)
    regrouped = compliance_matrix([summary_from_row(r, index=k, kind=r["encounter"], encounter=r["encounter"],
                                                    navigator=navigator_of(r), scenario_id=r["scenario_id"])
                                   for k, r in enumerate(rows)])
    assert regrouped.render() != theirs.render()


def test_titles_banner_and_overlays_follow_what_ran(campaign):
    out, result, report = campaign
    page = expanded_html(report.read_text(encoding="utf-8"))
    assert "Lee, Kwon &amp; Joh" not in page and "MVFF collision avoidance" not in page
    assert f"<title>mvff campaign {result.config.name}</title>" in page
    assert "no baseline" not in page and "exit 1" not in page
    assert re.search(r'<div class="verdict bad">CAMPAIGN: FAILED RUNS: \d+ of \d+ run\(s\) failed', page)
    assert "navigator(s): mvff, starboard-rule, track-keeping" in page
    # The CA circle only on cards of navigators that declare it (mvff does, the others do not),
    # on every card that draws a track.
    cards = _section(page, "failed").split('<details class="run-card"')[1:]
    by_nav = {}
    for card in cards:
        nav = re.search(r"</b> ([^,]+),", card).group(1)
        if '<svg class="track"' in card:
            by_nav.setdefault(nav, []).append('class="overlay"' in card)
    assert by_nav["mvff"] and all(by_nav["mvff"])
    assert not any(by_nav.get("starboard-rule", [])) and not any(by_nav.get("track-keeping", []))
    # Provenance names each navigator's spec, version, package and params hash.
    prov = _section(page, "provenance")
    stored = load_stored_runs(out).runs
    for nav in ("mvff", "track-keeping", "starboard-rule"):
        sub = stored[stored["navigator"] == nav]
        row = re.search(rf"<tr><td>{re.escape(nav)}</td>(.*?)</tr>", prov).group(1)
        cells = re.findall(r"<td>(.*?)</td>", row)
        assert html_lib.unescape(cells[0]) == sub["navigator_spec"].iloc[0]
        assert cells[1] == ", ".join(sorted(set(sub["navigator_version"])))
        assert cells[3] == ", ".join(sorted(set(sub["navigator_params_hash"])))
        assert ("file " if nav == "starboard-rule" else "entry point (") in html_lib.unescape(cells[2])


def _cards(page: str) -> dict[str, str]:
    return {m.group(1): m.group(0) for m in re.finditer(
        r'<details class="run-card" id="([^"]+)">.*?</details>', _section(page, "failed"), flags=re.S)}


def test_every_failed_run_has_a_recording_or_a_record_command_that_writes_it(campaign, tmp_path, monkeypatch):
    out, _, report = campaign
    page = expanded_html(report.read_text(encoding="utf-8"))
    stored = load_stored_runs(out).runs
    failed = stored[~stored["passed"]]
    cards = _cards(page)
    assert len(failed) > 10 and len(cards) == len(failed)
    linked, commands = 0, []      # every failed run: a link to an existing file, or a command
    for row in failed.to_dict("records"):
        card = cards[re.sub(r"[^A-Za-z0-9_.-]", "_", f"card-{row['campaign']}-{row['run_id']}")]
        link = re.search(r'<a class="mcap" href="([^"]+)"', card)
        if link:
            assert (report.parent / unquote(link.group(1))).resolve().is_file()
            linked += 1
        else:
            command = re.search(r'<pre class="record">([^<]+)</pre>', card).group(1)
            commands.append(shlex.split(html_lib.unescape(command)))
        # Its tracks: from its stored steps, else from a re-simulation checked against its digest
        # (own ship's runs reproduce; a navigating target's view alone may not, and says why).
        if row["steps_kept"] or not is_target_view(row["scenario_json"]):
            assert '<svg class="track"' in card and '<svg class="diagnostics"' in card
        else:
            assert '<svg class="track"' in card or ("steps not stored for this run" in card
                                                    and "is not drawn" in card)
        assert "re-run (from any directory)" in card
    assert linked + len(commands) == len(failed)
    # A run without its recording (removed here, as `--mcap none` leaves it) gets the command,
    # which works from another directory and writes the recording the card then links.
    own = next(r for r in failed.to_dict("records") if not is_target_view(r["scenario_json"]))
    path = out / "mcap" / own["campaign"] / f"{own['run_id']}.mcap"
    path.unlink()
    again = build_report(out, tmp_path / "again", config=ReportConfig(worst_n=1))
    card = _cards(expanded_html(again.read_text(encoding="utf-8")))[
        re.sub(r"[^A-Za-z0-9_.-]", "_", f"card-{own['campaign']}-{own['run_id']}")]
    argv = shlex.split(html_lib.unescape(re.search(r'<pre class="record">([^<]+)</pre>', card).group(1)))
    monkeypatch.chdir(tmp_path)
    code, stdout, _ = _cli(*argv[1:])
    assert code == 0 and Path(stdout.strip()) == path.resolve() and path.is_file()


def test_a_rerun_command_works_from_any_directory(campaign, tmp_path, monkeypatch):
    out, _, report = campaign
    page = expanded_html(report.read_text(encoding="utf-8"))
    stored = load_stored_runs(out).runs.set_index("run_id")
    plugin_runs = stored[stored["navigator"] == "starboard-rule"]
    commands = [html_lib.unescape(c) for c in re.findall(r"<pre>(mvff run [^<\n]+)", page)]
    argv = shlex.split(next(c for c in commands if "starboard_rule.py" in c))
    assert Path(argv[2]).is_absolute()
    monkeypatch.chdir(tmp_path)
    code, stdout, _ = _cli(*argv[1:], "--json")
    assert code in (0, 1)
    replay = json.loads(stdout.splitlines()[0])
    assert replay["run_id"] in plugin_runs.index
    assert replay["min_distance_nm"] == plugin_runs.loc[replay["run_id"], "min_dist_nm"]
