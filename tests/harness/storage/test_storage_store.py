"""harness.storage.store: judged batches into Parquet and a selection of MCAP recordings."""

from __future__ import annotations

from pathlib import Path

import pytest

from harness.oracles import default_oracles
from harness.pipeline import HarnessContext, evaluate_batch
from harness.severity import run_severity
from harness.storage import RunDataset, load_stored_runs
from harness.storage.store import (
    McapSelection, StepsSelection, keep_steps_of, missing_recordings, recorded_runs, run_columns, select_runs, store_batch,
)
from harness.storage.runs import mcap_file
from mvff.scenario import NavigatorKind
from mvff.scenario_io import load_scenario

REPO = Path(__file__).resolve().parents[3]


def _r(name, passed, margin, threshold, actual=None):
    return {"name": name, "passed": passed, "margin": margin, "threshold": threshold, "units": "nm",
            "actual": actual, "target": "t1"}


# Runs 0..4: a collision, a passed run, a failed non-safety check, a near miss, a passed run.
RESULTS = [
    [_r("no-collision", False, -0.05, 0.1, actual=0.05)],
    [_r("no-collision", True, 2.0, 0.1, actual=2.1)],
    [_r("no-collision", True, 1.0, 0.1, actual=1.1), {**_r("goal-reached", False, -0.5, 1.0), "units": "nm"}],
    [_r("no-collision", True, 0.1, 0.1, actual=0.2)],
    [_r("no-collision", True, 3.0, 0.1, actual=3.1)],
]
PASSED = [False, True, False, True, True]
SEVERITIES = [run_severity(rs) for rs in RESULTS]


def test_selection_none_all_worst_and_failures():
    assert select_runs(SEVERITIES, PASSED, McapSelection.NONE, 2) == []
    assert select_runs(SEVERITIES, PASSED, McapSelection.ALL, 0) == [0, 1, 2, 3, 4]
    # Safety failures (the collision, the near miss) always; then the most severe others.
    assert select_runs(SEVERITIES, PASSED, McapSelection.WORST, 0) == [0, 3]
    assert select_runs(SEVERITIES, PASSED, McapSelection.WORST, 3) == [0, 2, 3]
    assert select_runs(SEVERITIES, PASSED, McapSelection.FAILURES_AND_WORST, 0) == [0, 2, 3]


def test_collisions_and_worst_and_most_severe():
    # every collision, then the most severe (the near miss ranks next); no other failure forced in
    assert select_runs(SEVERITIES, PASSED, McapSelection.COLLISIONS_AND_WORST, 0) == [0]
    assert select_runs(SEVERITIES, PASSED, McapSelection.COLLISIONS_AND_WORST, 2) == [0, 3]
    assert select_runs(SEVERITIES, PASSED, McapSelection.MOST_SEVERE, 0) == []
    assert select_runs(SEVERITIES, PASSED, McapSelection.MOST_SEVERE, 2) == [0, 3]
    # a campaign's unit leaves the most severe to the campaign: it records its collisions only
    assert recorded_runs(SEVERITIES, PASSED, McapSelection.COLLISIONS_AND_WORST, 2, defer_worst=True) == [0]
    assert recorded_runs(SEVERITIES, PASSED, McapSelection.MOST_SEVERE, 2, defer_worst=True) == []
    assert recorded_runs(SEVERITIES, PASSED, McapSelection.MOST_SEVERE, 2) == [0, 3]


def test_steps_kept_for_safety_failures_and_the_most_severe():
    assert keep_steps_of(SEVERITIES, StepsSelection.ALL) == [True] * 5
    assert keep_steps_of(SEVERITIES, StepsSelection.NONE) == [False] * 5
    # 5 runs < STEPS_WORST_N: all are among the most severe
    assert keep_steps_of(SEVERITIES, StepsSelection.FAILURES) == [True] * 5
    many = SEVERITIES * 5          # 25 runs: the 5 collisions, 5 near misses, then the 10 most severe cut
    kept = keep_steps_of(many, StepsSelection.FAILURES)
    assert all(kept[i] for i in range(25) if many[i].is_safety_failure) and sum(kept) == 10


def test_most_severe_steps_are_bounded_whatever_the_failures():
    many = SEVERITIES * 7          # 35 runs: 7 collisions and 7 near misses, 14 safety failures
    assert sum(keep_steps_of(many, StepsSelection.FAILURES)) == 14
    kept = keep_steps_of(many, StepsSelection.MOST_SEVERE)
    # STEPS_WORST_N runs: every collision first, then the near misses in batch order
    assert sum(kept) == 10
    assert all(kept[i] for i in range(35) if many[i].collision)
    assert [i for i in range(35) if kept[i] and not many[i].collision] == [3, 8, 13]
    assert keep_steps_of(SEVERITIES, StepsSelection.MOST_SEVERE) == [True] * 5


def test_missing_recordings_are_the_selected_runs_not_on_disk(tmp_path):
    ids = [f"r{k}" for k in range(5)]
    args = (tmp_path, "c", ids, RESULTS, McapSelection.FAILURES_AND_WORST, 1, 0.25)
    assert missing_recordings(*args) == ["r0", "r2", "r3"]
    path = mcap_file(tmp_path, "c", "r0")
    path.parent.mkdir(parents=True)
    path.write_bytes(b"")
    assert missing_recordings(*args) == ["r2", "r3"]


@pytest.fixture(scope="module")
def result():
    scenario = load_scenario(REPO / "scenarios" / "paper" / "paper-c-fig24.toml")
    return evaluate_batch([scenario, scenario.with_navigator(NavigatorKind.TRACK_KEEPING)], HarnessContext.default())


def test_store_batch_writes_every_run_and_the_selected_recordings_once(tmp_path, result):
    dataset = RunDataset(tmp_path / "dataset")
    first = store_batch(tmp_path, dataset, result, campaign="c", mcap=McapSelection.ALL)
    assert (first.runs_written, first.runs_skipped, first.mcap_existing) == (2, 0, 0)
    assert sorted(first.mcap_files) == sorted(mcap_file(tmp_path, "c", r) for r in result.run_ids)
    assert all(p.is_file() for p in first.mcap_files)
    # Every default oracle has its columns, whichever applied in this batch.
    assert dataset.run_columns == run_columns(result.run_rows())
    assert dataset.run_columns.oracles == tuple(o.name.value for o in default_oracles())

    stored = load_stored_runs(tmp_path)
    assert sorted(stored.runs["run_id"]) == sorted(result.run_ids)
    assert sorted(stored.runs["navigator"]) == ["mvff", "track-keeping"]
    assert [bool(p) for p in stored.runs.set_index("run_id").loc[result.run_ids, "passed"]] == result.passed

    again = store_batch(tmp_path, RunDataset(tmp_path / "dataset"), result, campaign="c", mcap=McapSelection.ALL)
    assert (again.runs_written, again.runs_skipped, again.mcap_files, again.mcap_existing) == (0, 2, (), 2)
    assert load_stored_runs(tmp_path).n_runs == 2


def test_store_batch_without_recordings(tmp_path, result):
    stored = store_batch(tmp_path, RunDataset(tmp_path / "dataset"), result, campaign="c", mcap=McapSelection.NONE)
    assert stored.runs_written == 2 and stored.mcap_files == () and not (tmp_path / "mcap").exists()


def test_store_batch_takes_a_selection_by_its_name_and_refuses_a_misspelt_one(tmp_path, result):
    # "none" as a string once fell through every identity check to the safety failures' selection.
    stored = store_batch(tmp_path, RunDataset(tmp_path / "dataset"), result, campaign="c", mcap="none", steps="none")
    assert stored.runs_written == 2 and stored.mcap_files == () and not (tmp_path / "mcap").exists()
    with pytest.raises(ValueError, match="nonee"):
        store_batch(tmp_path / "b", RunDataset(tmp_path / "b" / "dataset"), result, campaign="c", mcap="nonee")
    with pytest.raises(ValueError, match="everything"):
        store_batch(tmp_path / "c", RunDataset(tmp_path / "c" / "dataset"), result, campaign="c", steps="everything")


def test_storing_a_batch_records_the_evaluations_cpa_and_computes_none(tmp_path, result):
    """The target_steps table and the recordings hold the CPA of the run's evaluation
    (`BatchResult.cpa`); storing calls no CPA function (nor any analysis) a second time."""
    import sys

    import numpy as np

    from harness.encounters.cpa import cpa, cpa_from_courses, cpa_from_states
    from harness.metrics import compute_metrics, target_metrics
    from harness.oracles.analysis import analyse
    from harness.storage import read_run_mcap, topics
    from mvff.sim import simulate

    forbidden = {f.__code__: f.__qualname__ for f in (cpa, cpa_from_states, cpa_from_courses, analyse,
                                                      simulate, target_metrics, compute_metrics)}
    called: set[str] = set()

    def profile(frame, event, arg):
        if event == "call" and frame.f_code in forbidden:
            called.add(forbidden[frame.f_code])

    dataset = RunDataset(tmp_path / "dataset")
    sys.setprofile(profile)
    try:
        stored = store_batch(tmp_path, dataset, result, campaign="c", mcap=McapSelection.ALL)
    finally:
        sys.setprofile(None)
    assert called == set()
    assert stored.runs_written == 2 and len(stored.mcap_files) == 2

    traj, stored_cpa = result.trajectory, result.cpa
    ts = dataset.read("target_steps")
    for i, run_id in enumerate(result.run_ids):
        rows = ts[ts["run_id"] == run_id].sort_values("step")
        slot = traj.target_ids(i).index(rows["target_id"].iloc[0])
        steps = rows["step"].to_numpy()
        np.testing.assert_array_equal(rows["dcpa_nm"].to_numpy(), stored_cpa.dcpa_nm[i, slot, steps].astype(np.float32))
        np.testing.assert_array_equal(rows["tcpa_min"].to_numpy(), stored_cpa.tcpa_min[i, slot, steps].astype(np.float32))
        run = read_run_mcap(mcap_file(tmp_path, "c", run_id))
        active = np.flatnonzero(traj.active()[i])
        recorded = [(m["targets"][0]["dcpa_nm"], m["targets"][0]["tcpa_min"])
                    for _, m in run.messages[topics.TOPIC_METRICS]]
        assert recorded == [(float(stored_cpa.dcpa_nm[i, slot, j]), float(stored_cpa.tcpa_min[i, slot, j]))
                            for j in active]


def test_store_batch_with_the_callers_rows_stores_what_it_would_build(tmp_path, result):
    """A campaign unit hands store_batch the run rows it built already: the same table."""
    tables = []
    for name, rows in (("built", None), ("given", result.run_rows())):
        out = tmp_path / name
        store_batch(out, RunDataset(out / "dataset"), result, campaign="c", mcap=McapSelection.NONE, rows=rows)
        runs = load_stored_runs(out).runs
        # part_id names the write (unique per part file), not what is stored in it.
        tables.append(runs.drop(columns="part_id").sort_values("run_id").reset_index(drop=True))
    assert tables[0].equals(tables[1])
