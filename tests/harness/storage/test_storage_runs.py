"""harness.storage.runs: stored runs read back for the nightly, the baseline and the report."""

from __future__ import annotations

import math

import numpy as np
import pytest

from harness.metrics import STORED_TARGET_METRICS
from harness.storage import RunDataset, load_stored_runs, navigator_of
from harness.storage.runs import NAVIGATOR_COLUMN, mcap_file, navigator_labels
from harness.storage.schema import oracle_token
from harness.verdicts import oracle_verdicts
from mvff.errors import InputError
from mvff.scenario import NavigatorKind

from storage_fakes import fake_encounters, fake_run_rows, fake_target_extra, fake_trajectory


def _targets(traj, k):
    """Stored per-target measurements of run k, numbers that differ by target."""
    out = []
    for m, ob in enumerate(traj.scenarios[k].obstacles):
        row = {name: None for name in STORED_TARGET_METRICS}
        row.update(target_id=ob.id, encounter="head-on", dcpa_at_first_action_nm=1.0 + m + k,
                   max_heading_change_deg=10.0 * (m + 1), first_turn="starboard")
        out.append(row)
    return out


@pytest.fixture
def run_dir(tmp_path):
    traj = fake_trajectory(6)
    # Runs 3..5 are steered by track keeping: two navigators in one directory.
    scenarios = tuple(sc if k < 3 else sc.with_navigator(NavigatorKind.TRACK_KEEPING)
                      for k, sc in enumerate(traj.scenarios))
    import dataclasses

    traj = dataclasses.replace(traj, scenarios=scenarios)
    rows = fake_run_rows(traj)
    for k, row in enumerate(rows):
        row["targets"] = _targets(traj, k)
    per_run, _ = fake_encounters(traj)
    RunDataset(tmp_path / "dataset").write_batch(traj, rows, campaign="c1", encounter_by_run=per_run,
                                                 target_rows_extra=fake_target_extra(traj))
    return tmp_path, traj


def test_runs_come_back_with_parsed_oracles_targets_and_run_aggregates(run_dir):
    root, traj = run_dir
    stored = load_stored_runs(root)
    assert stored.n_runs == traj.n_scenarios
    assert len(stored.targets) == int(traj.target_present.sum())
    for row in stored.runs.to_dict("records"):
        k = int(row["scenario_id"].split("-")[1])
        n = len(traj.scenarios[k].obstacles)
        assert row["min_dcpa_at_action_nm"] == 1.0 + k                  # smallest over targets
        assert row["max_course_change_deg"] == 10.0 * n                  # largest over targets
        assert [r["name"] for r in row["oracle_results"]] == ["min-distance", "rule14_starboard"]


def test_the_stored_verdict_columns_are_the_verdicts_of_the_stored_results(run_dir):
    stored = load_stored_runs(run_dir[0])
    for row in stored.runs.to_dict("records"):
        for v in oracle_verdicts(row["oracle_results"]):
            tok = oracle_token(v.name)
            assert bool(row[f"oracle_{tok}_passed"]) == v.passed
            assert row[f"oracle_{tok}_margin"] == pytest.approx(v.margin)
            t = row[f"oracle_{tok}_t_min"]
            assert (v.t_min is None and (t is None or math.isnan(t))) or t == v.t_min


def test_runs_split_by_navigator_with_their_targets(run_dir):
    stored = load_stored_runs(run_dir[0])
    groups = dict(stored.by_navigator())
    assert sorted(groups) == ["mvff", "track-keeping"]
    assert [g.n_runs for g in groups.values()] == [3, 3]
    for nav, sub in groups.items():
        assert set(navigator_labels(sub.runs)) == {nav}
        assert all(navigator_of(r) == nav == r[NAVIGATOR_COLUMN] for r in sub.runs.to_dict("records"))
        assert set(sub.targets["run_id"]) == set(sub.runs["run_id"])
    assert [key for key, _ in stored.by_campaign_and_navigator()] == [("c1", "mvff"), ("c1", "track-keeping")]
    empty = stored.select(np.zeros(stored.n_runs, dtype=bool))
    assert empty.n_runs == 0 and empty.targets.empty and empty.by_navigator() == []


def test_a_directory_without_a_dataset_is_bad_input(tmp_path):
    with pytest.raises(InputError, match="dataset"):
        load_stored_runs(tmp_path)


def test_a_corrupt_oracle_list_names_the_run(run_dir, monkeypatch):
    import harness.storage.runs as runs_mod

    original = runs_mod.dataset_connection

    class _Con:
        def __init__(self, con):
            self.con = con

        def execute(self, sql):
            result = self.con.execute(sql)
            df = result.df()
            df.loc[0, "oracles_json"] = "{not json"
            return type("R", (), {"df": lambda self_: df})()

    def broken(root, con=None):
        import contextlib

        @contextlib.contextmanager
        def cm():
            with original(root, con) as c:
                yield _Con(c)
        return cm()

    monkeypatch.setattr(runs_mod, "dataset_connection", broken)
    with pytest.raises(InputError, match="oracles_json"):
        load_stored_runs(run_dir[0])


def test_recordings_live_under_mcap_campaign_run_id(tmp_path):
    assert mcap_file(tmp_path, "c1", "r1") == tmp_path / "mcap" / "c1" / "r1.mcap"


def test_a_non_default_profile_is_kept_beside_the_runs_and_checked_against_its_hash(tmp_path):
    from harness.oracles import default_oracle_config
    from harness.storage.runs import profile_file, stored_profile, write_profile

    default = default_oracle_config()
    assert write_profile(tmp_path, default) is None and not (tmp_path / "oracles").exists()
    assert stored_profile(tmp_path, default.name, default.hash) == default
    profile = default.with_changes(name="wide", min_passing_dist_nm=0.9)
    path = write_profile(tmp_path, profile)
    assert path == profile_file(tmp_path, "wide", profile.hash)
    assert stored_profile(tmp_path, "wide", profile.hash) == profile
    assert stored_profile(tmp_path, "other", "0123456789ab") is None
    # A kept file that does not hold the profile its name says is bad input, not used.
    other = profile_file(tmp_path, "wide", "0123456789ab")
    other.write_bytes(path.read_bytes())
    with pytest.raises(InputError, match="0123456789ab"):
        stored_profile(tmp_path, "wide", "0123456789ab")
