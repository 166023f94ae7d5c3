"""The files a night leaves: JUnit XML, manifest, stored runs restored for the report."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from harness.inputs import load_inputs
from harness.nightly import discover_suites, load_manifest, load_stored_runs, restore_trajectories
from harness.nightly.config import NightlyConfig
from harness.nightly.runner import prepare_night_dir
from harness.pipeline import HarnessContext, evaluate_batch, judge
from mvff.errors import InputError


def test_junit_has_a_testcase_per_scenario_and_oracle(nights):
    stored = load_stored_runs(nights.a)
    root = ET.parse(nights.a / "junit.xml").getroot()
    suites = root.findall("testsuite")
    assert [s.get("name") for s in suites] == ["suite-simc"]      # no baseline -> no baseline suite
    cases = suites[0].findall("testcase")
    expected = sum(len({r["name"] for r in results}) for results in stored.runs["oracle_results"])
    assert len(cases) == expected == int(suites[0].get("tests"))
    assert {c.get("classname") for c in cases} == {"suite-simc.paper-c-fig24", "suite-simc.paper-c-fig26"}
    failed = [c for c in cases if c.find("failure") is not None]
    assert len(failed) == int(suites[0].get("failures")) > 0
    for case in failed:
        message = case.find("failure").get("message")
        # rule (where the oracle has one), target, time, actual, expected, margin
        assert "target " in message or "own ship" in message
        assert " at t = " in message and "margin " in message and "expected " in message
        assert case.get("name") in message
    assert any(m.find("failure").get("message").startswith("Rule ") for m in failed)


def test_known_failures_are_marked_in_junit_against_a_baseline(nights):
    root = ET.parse(nights.b / "junit.xml").getroot()
    texts = [c.find("failure").text for s in root.findall("testsuite") if s.get("name") == "suite-simc"
             for c in s.findall("testcase") if c.find("failure") is not None]
    assert texts and all("known failure" in t for t in texts)


def test_manifest_records_provenance(nights):
    m = load_manifest(nights.b / "night.json")
    assert m.night_id == nights.b.name
    assert m.command_line.startswith("mvff nightly --out ")
    assert m.campaigns[0].campaign == "suite-simc" and m.campaigns[0].n_scenarios == 2
    assert m.headline.runs == 2 and m.exit_code == 0
    assert len(m.rule_base_hash) >= 8 and m.versions["numpy"] == np.__version__


def test_restored_trajectories_give_the_simulated_verdicts(nights):
    stored = load_stored_runs(nights.a)
    ctx = HarnessContext.default()
    [batch] = list(restore_trajectories(nights.a / "dataset", stored.runs))
    fresh = evaluate_batch(list(batch.trajectory.scenarios), ctx)
    # The counterfactual is not stored: a restored run is judged against a fresh one.
    restored = judge(batch.trajectory, ctx, fresh.counterfactual)
    assert restored.run_ids == fresh.run_ids
    assert restored.passed == fresh.passed
    for name in ("min_dist_nm", "colregs_score", "final_time_min"):
        np.testing.assert_allclose(restored.metrics.per_run[name], fresh.metrics.per_run[name], atol=1e-4)
    for name in ("dcpa_at_first_action_nm", "max_heading_change_deg", "t_first_action_min"):
        np.testing.assert_allclose(restored.metrics.per_target[name], fresh.metrics.per_target[name], atol=1e-3)
    # load_stored_runs' run aggregates come from the same per-target metrics
    by_id = dict(zip(stored.runs["run_id"], stored.runs["min_dcpa_at_action_nm"]))
    for k, run_id in enumerate(fresh.run_ids):
        assert by_id[run_id] == pytest.approx(np.nanmin(fresh.metrics.per_target["dcpa_at_first_action_nm"][k]),
                                              abs=1e-4)


def test_suites_are_the_folders_with_toml_files(nights, tmp_path):
    suites = discover_suites(nights.scenarios)
    assert [s.campaign for s in suites] == ["suite-simc"]
    assert [f.name for f in suites[0].files] == ["paper-c-fig24.toml", "paper-c-fig26.toml"]
    assert load_inputs([str(f) for f in suites[0].files])
    (tmp_path / "bad name").mkdir()
    (tmp_path / "bad name" / "x.toml").write_text("")
    with pytest.raises(InputError, match="bad name"):
        discover_suites(tmp_path)
    with pytest.raises(InputError, match="no such directory"):
        discover_suites(tmp_path / "absent")


def test_night_directories_are_fresh(tmp_path):
    config = NightlyConfig(out_root=tmp_path, night_id="20240101T000000Z")
    first, second = prepare_night_dir(config), prepare_night_dir(config)
    assert first.name == "20240101T000000Z" and second.name == "20240101T000000Z-1"
    with pytest.raises(InputError):
        NightlyConfig(night_id="../escape")
    with pytest.raises(InputError):
        NightlyConfig(campaign_count=-1)


def test_nothing_to_run_is_bad_input(tmp_path):
    from harness.nightly import run_night

    (tmp_path / "scenarios").mkdir()
    with pytest.raises(InputError, match="nothing to run"):
        run_night(NightlyConfig(out_root=tmp_path / "n", scenarios_root=tmp_path / "scenarios",
                                baseline=None, campaign_count=0, progress=False))
    assert not (tmp_path / "n").exists()


def test_the_generated_campaign_records_its_most_severe_runs_alone_by_default(tmp_path):
    """`mvff campaign` records every collision by default; a night keeps the bounded set of its
    20 MB (issue 23) unless told otherwise, and says so in the command it reports."""
    from harness.campaign import CampaignConfig
    from harness.nightly.runner import _campaign_config, campaign_command
    from harness.storage.store import McapSelection

    assert CampaignConfig().mcap is McapSelection.COLLISIONS_AND_WORST
    night = NightlyConfig(out_root=tmp_path, campaign_count=20)
    assert night.mcap is McapSelection.MOST_SEVERE
    assert _campaign_config(tmp_path, night).mcap is McapSelection.MOST_SEVERE
    assert "--mcap most-severe" in campaign_command(night, "mvff")
    every = NightlyConfig(out_root=tmp_path, campaign_count=20, mcap="collisions+worst")
    assert _campaign_config(tmp_path, every).mcap is McapSelection.COLLISIONS_AND_WORST
    with pytest.raises(InputError, match="'mcap'.*most-severe.*got 'bogus'"):
        NightlyConfig(mcap="bogus")


def test_nightly_mcap_option_reaches_the_night_and_its_provenance(tmp_path, capsys):
    from harness.cli import build_parser, main
    from harness.commands.nightly import command_line

    args = build_parser().parse_args(["nightly", "--out", str(tmp_path), "--campaign-count", "0"])
    assert args.mcap == "most-severe" and "--mcap most-severe" in command_line(args, tmp_path)
    args = build_parser().parse_args(["nightly", "--mcap", "collisions+worst"])
    assert "--mcap collisions+worst" in command_line(args, tmp_path)
    assert main(["nightly", "--out", str(tmp_path / "n"), "--campaign-count", "0", "--mcap", "bogus",
                 "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "'mcap'" in err and "bogus" in err and not (tmp_path / "n").exists()
