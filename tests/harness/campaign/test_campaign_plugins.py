"""Plugin navigators in campaigns: resolved from their spec in every worker process (local spawn
pool and Dask), stored under their own name and run ids, a crash named without losing the
other units' runs, and existing runs reported as skipped."""

from pathlib import Path
from textwrap import dedent

import pytest

from harness.campaign import CampaignConfig, run_campaign
from harness.campaign.runner import UnitsFailed
from harness.storage import query

pytestmark = pytest.mark.slow  # slow tier: plugin campaigns in spawned workers and on Dask

ROOT = Path(__file__).resolve().parents[3]
STARBOARD = f"{ROOT / 'examples' / 'navigators' / 'starboard_rule.py'}:StarboardRule"
COUNT, BATCH = 4, 2          # two work units per navigator, so two workers really share them


def verdicts(result):
    return [(s.navigator, s.scenario_id, s.passed, s.collision) for s in result.summaries]


def stored(out: Path):
    return query(out / "dataset", "SELECT navigator, navigator_spec, navigator_version, run_id, min_dist_nm "
                                  "FROM runs ORDER BY navigator, scenario_id")


@pytest.fixture(scope="module")
def in_process(tmp_path_factory):
    return run_campaign(CampaignConfig(count=COUNT, batch_size=BATCH, workers=1, navigators=(STARBOARD, "mvff"),
                                       out=tmp_path_factory.mktemp("one") / "c"))


def test_a_file_plugin_runs_in_spawned_workers_and_is_stored_under_its_name(in_process, tmp_path):
    result = run_campaign(CampaignConfig(count=COUNT, batch_size=BATCH, workers=2, navigators=(STARBOARD, "mvff"),
                                         out=tmp_path / "c"))
    assert result.units_run == 4
    assert verdicts(result) == verdicts(in_process)
    rows = stored(tmp_path / "c")
    plugin = rows[rows.navigator == "starboard-rule"]
    assert len(plugin) == COUNT and set(plugin.navigator_spec) == {STARBOARD} and set(plugin.navigator_version) == {"1"}
    mvff = rows[rows.navigator == "mvff"]
    assert not set(plugin.run_id) & set(mvff.run_id)
    # the plugin really steered: its passing distances are not mvff's on the same encounters
    assert list(plugin.min_dist_nm) != list(mvff.min_dist_nm)


def test_a_plugin_runs_on_a_dask_cluster(in_process):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        result = run_campaign(CampaignConfig(count=COUNT, batch_size=BATCH, navigators=(STARBOARD, "mvff"),
                                             scheduler=cluster.scheduler_address))
    assert verdicts(result) == verdicts(in_process)


def test_a_crashing_plugin_is_named_and_the_other_units_are_stored(tmp_path):
    plugin = tmp_path / "crash.py"
    plugin.write_text(dedent("""
        from mvff.navigators.api import Navigator
        class Crash(Navigator):
            name = "crash"
            def step(self, obs, state):
                raise ValueError("bad input")
        """))
    out = tmp_path / "c"
    with pytest.raises(UnitsFailed) as info:
        run_campaign(CampaignConfig(count=COUNT, batch_size=BATCH, workers=2, navigators=("mvff", f"{plugin}:Crash"),
                                    out=out))
    text = str(info.value)
    assert "2 of 4 work unit(s) failed" in text and "navigator crash" in text and "ValueError: bad input" in text
    assert "gen-" in text                          # names the runs of the failed unit
    rows = stored(out)
    assert list(rows.navigator) == ["mvff"] * COUNT     # every mvff run stored


def test_existing_runs_are_reported_as_skipped(tmp_path, capsys):
    from harness.cli import main

    args = ["campaign", "--count", "2", "--navigator", STARBOARD, "--workers", "1", "--out", str(tmp_path / "c")]
    main(args)
    assert "skipped" not in capsys.readouterr().err
    main(args)
    err = capsys.readouterr().err
    assert "stored 0 new run(s)" in err and "skipped 2 run(s) already stored" in err and "navigator name, version" in err
    scenario = ROOT / "scenarios" / "paper" / "paper-c-fig23.toml"
    run = ["run", str(scenario), "--navigator", STARBOARD, "--mcap", "none", "--out", str(tmp_path / "r")]
    main(run)
    capsys.readouterr()
    main(run)
    assert "skipped 1 run(s) already stored: the same run id" in capsys.readouterr().err
    # another navigator into the same directory is a new run, not a skip
    main(["run", str(scenario), "--mcap", "none", "--out", str(tmp_path / "r")])
    err = capsys.readouterr().err
    assert "stored 1 new run(s)" in err and "skipped" not in err
