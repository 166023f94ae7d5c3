"""Campaign runner: identical results on every backend, resume without duplicates, config checks.

Campaign scenarios are simulated for real: 7 encounters (one of each kind) x 2 navigators in
units of 4 encounters (4 units), with short encounters (2 nm, TCPA 6-8 min) to keep it fast;
the serial campaign is the reference every other test compares with.
"""

import json
import shutil
from pathlib import Path

import pandas as pd
import pytest

from harness.campaign import CampaignConfig, generate_encounters, run_campaign
from harness.campaign.generate import ALL_KINDS
from harness.campaign.runner import DATASET_DIR, chunk_groups, longest_first, longest_tcpa_min
from harness.encounters import GenerationConfig
from harness.storage import RunDataset, query
from mvff.errors import InputError

SHORT = GenerationConfig(min_range_nm=2.0, tcpa_min=(6.0, 8.0), max_tcpa_min=30.0)
BASE = dict(count=7, navigators=("mvff", "track-keeping"), batch_size=4, generation=SHORT, mcap="none")
WITH_MCAP = dict(BASE, mcap="failures+worst", mcap_worst_n=1)


def stored_runs(out) -> pd.DataFrame:
    df = RunDataset(out / DATASET_DIR).read("runs").drop(columns=["part_id"])
    df = df.astype({c: str for c in df.columns if isinstance(df[c].dtype, pd.CategoricalDtype)})
    return df.sort_values("run_id", ignore_index=True)


def mcap_names(out) -> list[str]:
    return sorted(p.name for p in (out / "mcap").rglob("*.mcap"))


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    return out, run_campaign(CampaignConfig(**WITH_MCAP, workers=1, out=out))


def test_serial_campaign_covers_every_kind_and_navigator(serial):
    out, result = serial
    assert result.complete and result.units_total == 4 and result.units_run == 4
    assert len(result.summaries) == 14 and len({s.run_id for s in result.summaries}) == 14
    assert [s.index for s in result.summaries] == list(range(7)) * 2
    assert {(s.navigator, s.kind) for s in result.summaries} == {
        (n, k) for n in ("mvff", "track-keeping") for k in ALL_KINDS}
    assert result.runs_written == 14 and len(stored_runs(out)) == 14
    assert result.mcap_files == len(mcap_names(out)) > 0


def test_by_default_every_collision_is_recorded_and_most_severe_keeps_its_bound(tmp_path):
    """Issue 23: a campaign records every collision and its N most severe runs by default; the
    nightly's `most-severe` records the N alone and names what it left unrecorded."""
    from harness.storage.store import McapSelection, unrecorded_collisions_line

    base = {**{k: v for k, v in BASE.items() if k != "mcap"}, "navigators": ("track-keeping",),
            "mcap_worst_n": 1, "workers": 1}
    every = run_campaign(CampaignConfig(**base, out=tmp_path / "every"))
    assert every.config.mcap is McapSelection.COLLISIONS_AND_WORST
    collided = {s.run_id for s in every.summaries if s.collision}
    assert len(collided) > 1, "the campaign must collide more often than its bound for this test to mean anything"
    recorded = {Path(n).stem for n in mcap_names(tmp_path / "every")}
    assert collided <= recorded and every.mcap_files == len(recorded)
    assert unrecorded_collisions_line(every.config, len(collided), tmp_path / "every") is None
    # "+ worst": with a bound above the collisions, the most severe run that did not collide too
    assert len(collided) < len(every.summaries)
    wider = run_campaign(CampaignConfig(**{**base, "mcap_worst_n": len(collided) + 1}, out=tmp_path / "wider"))
    wide = {Path(n).stem for n in mcap_names(tmp_path / "wider")}
    assert collided < wide and len(wide) == len(collided) + 1 == wider.mcap_files

    lean = run_campaign(CampaignConfig(**base, mcap="most-severe", out=tmp_path / "lean"))
    assert [s.run_id for s in lean.summaries] == [s.run_id for s in every.summaries]
    assert len(mcap_names(tmp_path / "lean")) == lean.mcap_files == 1
    line = unrecorded_collisions_line(lean.config, len(collided), tmp_path / "lean")
    assert line is not None and f"not recorded: {len(collided) - 1} collision(s)" in line
    assert 'mvff record' in line and "NOT oracle_no_collision_passed" in line


def test_goal_reached_is_judged_and_can_be_set_aside(serial, tmp_path):
    out, result = serial
    assert all(s.verdict("goal-reached") is not None for s in result.summaries)
    aside = run_campaign(CampaignConfig(**dict(BASE, count=2), workers=1, out=tmp_path,
                                        not_applicable=("goal-reached",)))
    assert all(s.verdict("goal-reached") is None for s in aside.summaries)
    for text in stored_runs(tmp_path)["oracles_json"]:
        goal = [o for o in json.loads(text) if o["name"] == "goal-reached"]
        assert goal == [] or all(not o["applicable"] for o in goal)


@pytest.mark.slow
def test_two_local_workers_give_identical_summaries_and_stored_runs(serial, tmp_path):
    out, reference = serial
    result = run_campaign(CampaignConfig(**WITH_MCAP, workers=2, out=tmp_path))
    assert result.summaries == reference.summaries
    pd.testing.assert_frame_equal(stored_runs(tmp_path), stored_runs(out))
    assert mcap_names(tmp_path) == mcap_names(out)


@pytest.mark.slow
def test_dask_local_cluster_gives_identical_summaries_and_stored_runs(serial, tmp_path):
    distributed = pytest.importorskip("distributed")
    out, reference = serial
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        result = run_campaign(CampaignConfig(**BASE, scheduler=cluster.scheduler_address, out=tmp_path))
    assert result.summaries == reference.summaries
    pd.testing.assert_frame_equal(stored_runs(tmp_path), stored_runs(out))


def test_interrupted_campaign_resumes_without_duplicates(serial, tmp_path):
    out, reference = serial
    config = CampaignConfig(**BASE, workers=1, out=tmp_path)
    first = run_campaign(config, only_units={0, 2})      # as if stopped after two units
    assert not first.complete and first.units_run == 2
    again = run_campaign(config)
    assert again.complete and again.units_from_store == 2 and again.units_run == 2
    assert again.runs_written == 14 - first.runs_written
    assert again.summaries == reference.summaries        # the stored half reads back identically
    stored = query(tmp_path / DATASET_DIR, "SELECT run_id FROM runs_all")["run_id"]
    assert stored.is_unique and len(stored) == 14
    pd.testing.assert_frame_equal(stored_runs(tmp_path), stored_runs(out))


def test_a_partly_committed_unit_is_redone_and_only_its_missing_runs_are_stored(serial, tmp_path):
    out, reference = serial
    shutil.copytree(out, tmp_path, dirs_exist_ok=True)
    config = CampaignConfig(**BASE, workers=1, out=tmp_path)
    ds = RunDataset(tmp_path / DATASET_DIR)
    victim = ds.part_files("runs", config.name)[0]        # one partition of one unit lost
    lost = set(pd.read_parquet(victim)["run_id"])
    victim.unlink()
    again = run_campaign(config)
    assert again.units_run == 1 and again.units_from_store == 3
    assert again.runs_written == len(lost)
    assert again.summaries == reference.summaries
    stored = query(tmp_path / DATASET_DIR, "SELECT run_id FROM runs_all")["run_id"]
    assert stored.is_unique and len(stored) == 14
    pd.testing.assert_frame_equal(stored_runs(tmp_path), stored_runs(out))
    steps = query(tmp_path / DATASET_DIR, "SELECT count(*) AS n FROM steps")["n"][0]
    assert steps == query(out / DATASET_DIR, "SELECT count(*) AS n FROM steps")["n"][0]


def test_without_out_nothing_is_stored_and_summaries_match(serial):
    _, reference = serial
    config = CampaignConfig(**BASE, workers=1)
    result = run_campaign(config, only_units={1})
    assert result.runs_written == 0 and result.mcap_files == 0
    unit = config.units()[1]
    assert result.summaries == tuple(s for s in reference.summaries
                                     if s.navigator == unit.navigator and s.index in unit.indices)


def test_campaign_name_is_a_path_token_that_changes_with_the_encounter_set():
    assert CampaignConfig().name == "ci-s0-n70"
    assert CampaignConfig(profile="nightly", seed=3).name == "nightly-s3-n10000"
    assert CampaignConfig(count=5).name == "ci-s0-n5"
    assert CampaignConfig(**BASE).name.startswith("ci-s0-n7-g")
    variant = CampaignConfig(count=5, kinds=("head-on",)).name
    assert variant.startswith("ci-s0-n5-g") and variant != CampaignConfig(count=5, not_applicable=()).name


def test_units_cover_every_encounter_once_per_navigator_in_duration_order():
    config = CampaignConfig(count=11, batch_size=4)
    units = config.units()
    assert [u.index for u in units] == list(range(9))
    for nav in ("mvff", "track-keeping", "vff"):
        covered = sorted(k for u in units if u.navigator == nav for k in u.indices)
        assert covered == list(range(11))
    assert units[4].part_name == "track-keeping-c0001" and units[4].indices == units[1].indices
    encounters = generate_encounters(11, 0)
    longest = [[max(t.params.tcpa_min for t in encounters[k].targets) for k in u.indices] for u in units[:3]]
    assert max(longest[0]) <= min(longest[1]) and max(longest[1]) <= min(longest[2])
    assert config.units() == units


def test_a_pool_starts_the_dearest_chunk_first_and_without_encounters_the_longest():
    config = CampaignConfig(count=11, batch_size=4)
    encounters = generate_encounters(11, 0)
    groups = chunk_groups(config.units())
    # Hand-made costs: the batch's longest TCPA times its ships.
    cost = [max(longest_tcpa_min(encounters[k]) for k in g[0].indices)
            * sum(1 + len(encounters[k].targets) for k in g[0].indices) for g in groups]
    ordered = longest_first(groups, encounters)
    assert sorted(ordered, key=lambda g: g[0].chunk) == groups
    assert [cost[g[0].chunk] for g in ordered] == sorted(cost, reverse=True)
    # The last chunk holds the longest runs (`units`), but it has 3 encounters to the others' 4.
    assert [g[0].chunk for g in longest_first(groups, None)] == [2, 1, 0]


@pytest.mark.parametrize("kwargs,field", [
    (dict(count=0), "count"), (dict(seed=-2), "seed"), (dict(navigators=("sail",)), "navigator"),
    (dict(navigators=()), "navigator"), (dict(navigators=("vff", "vff")), "navigator"),
    (dict(workers=0), "workers"), (dict(batch_size=0), "batch_size"), (dict(profile="weekly"), "profile"),
    (dict(mcap="some"), "mcap"), (dict(scheduler="localhost:8786"), "scheduler"),
])
def test_bad_config_raises_input_error_naming_the_field(kwargs, field):
    with pytest.raises(InputError) as exc:
        CampaignConfig(**kwargs)
    assert exc.value.field == field


def test_unreachable_scheduler_raises_input_error_with_the_address():
    address = "tcp://127.0.0.1:9"   # discard port: nothing listens
    config = CampaignConfig(count=1, navigators=("mvff",), scheduler=address, scheduler_timeout_s=1.0)
    with pytest.raises(InputError) as exc:
        run_campaign(config)
    assert address in str(exc.value)


def test_the_most_severe_runs_recorded_already_are_not_read_from_the_store(tmp_path, monkeypatch):
    """record_most_severe reads from the store only the most severe runs without a recording:
    with the bound at the collisions (each recorded by its unit), the store is not queried."""
    import harness.storage.record as record
    from harness.campaign.runner import record_most_severe

    base = {**{k: v for k, v in BASE.items() if k != "mcap"}, "navigators": ("track-keeping",),
            "mcap_worst_n": 1, "workers": 1}
    config = CampaignConfig(**base, out=tmp_path)
    result = run_campaign(config)
    assert any(s.collision for s in result.summaries)
    queried: list[list[str]] = []
    real = record.stored_runs
    monkeypatch.setattr(record, "stored_runs", lambda *a, **k: queried.append(k["run_ids"]) or real(*a, **k))
    assert record_most_severe(config, result.summaries) == 0 and queried == []
    # One more than the collisions: that run alone is read, re-simulated and recorded.
    wider = CampaignConfig(**{**base, "mcap_worst_n": sum(s.collision for s in result.summaries) + 1}, out=tmp_path)
    assert record_most_severe(wider, result.summaries) == 1 and [len(ids) for ids in queried] == [1]
