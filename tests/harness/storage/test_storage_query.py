"""DuckDB views over the dataset: dedupe, partitions, the documented example queries, errors."""

from __future__ import annotations

import numpy as np
import pytest

from mvff.errors import InputError

from harness.storage import (
    PASS_RATE_BY_ENCOUNTER_AND_ORACLE,
    WORST_RUNS_BY_MIN_DISTANCE,
    RunColumns,
    RunDataset,
    query,
)

from storage_fakes import fake_encounters, fake_run_rows, fake_target_extra, fake_trajectory


def _write(root, traj, campaign="c1", rows=None, columns=None):
    per_run, _ = fake_encounters(traj)
    RunDataset(root, run_columns=columns).write_batch(
        traj, rows or fake_run_rows(traj), campaign=campaign, encounter_by_run=per_run,
        target_rows_extra=fake_target_extra(traj))


def test_worst_runs_by_min_distance(tmp_path):
    traj = fake_trajectory(12)
    _write(tmp_path, traj)
    _write(tmp_path, traj)                                    # a duplicate part must not show twice
    worst = query(tmp_path, WORST_RUNS_BY_MIN_DISTANCE)
    dist = np.where(traj.active()[:, None, :], traj.target_distance_nm(), np.nan)
    expected = np.nanmin(dist, axis=(1, 2)).astype(np.float32)
    order = np.argsort(expected, kind="stable")[:10]
    ids = [r["run_id"] for r in fake_run_rows(traj)]
    assert len(worst) == 10 and worst["run_id"].is_unique
    np.testing.assert_allclose(worst["min_distance_nm"].to_numpy(), np.sort(expected)[:10], rtol=1e-6)
    assert set(worst["run_id"]) == {ids[i] for i in order}
    assert worst["min_distance_nm"].is_monotonic_increasing


def test_pass_rate_by_encounter_and_oracle(tmp_path):
    traj = fake_trajectory(9)
    rows = fake_run_rows(traj)
    rows[0]["oracles"] = rows[0]["oracles"][:1]               # rule14 absent for run 0: not counted
    _write(tmp_path, traj, rows=rows)
    rates = query(tmp_path, PASS_RATE_BY_ENCOUNTER_AND_ORACLE)
    per_run, _ = fake_encounters(traj)
    got = {(r.encounter, r.oracle): (r.n_runs, r.pass_rate) for r in rates.itertuples()}
    for enc in set(per_run):
        members = [k for k, e in enumerate(per_run) if e == enc]
        rule = [rows[k]["oracles"][1]["passed"] for k in members if len(rows[k]["oracles"]) > 1]
        assert got[(enc, "rule14_starboard")] == (len(rule), pytest.approx(np.mean(rule)))
        assert got[(enc, "min_distance")][0] == len(members)


def test_empty_dataset_has_valid_views(tmp_path):
    for table in ("runs", "steps", "target_steps"):
        assert query(tmp_path, f"SELECT count(*) AS n FROM {table}")["n"].iloc[0] == 0
    assert "encounter" in query(tmp_path, "SELECT * FROM target_steps").columns


def test_partition_values_stay_strings_and_campaigns_may_differ_in_columns(tmp_path):
    traj = fake_trajectory(3)
    _write(tmp_path, traj, campaign="2024")
    rows = [{k: v for k, v in r.items() if k != "min_distance_nm"} | {"path_length_nm": 1.5}
            for r in fake_run_rows(traj)]
    _write(tmp_path, traj, campaign="other", rows=rows, columns=RunColumns.from_rows(rows))
    df = query(tmp_path, "SELECT campaign, min_distance_nm, path_length_nm FROM runs ORDER BY campaign, run_id")
    assert list(df["campaign"]) == ["2024"] * 3 + ["other"] * 3
    assert df["path_length_nm"].iloc[:3].isna().all() and (df["path_length_nm"].iloc[3:] == 1.5).all()
    # The same runs in two campaigns belong to both.
    assert query(tmp_path, "SELECT count(*) AS n FROM runs")["n"].iloc[0] == 6


def test_bad_sql_is_an_input_error(tmp_path):
    _write(tmp_path, fake_trajectory(2))
    with pytest.raises(InputError, match="sql"):
        query(tmp_path, "SELEKT * FROM runs")
    with pytest.raises(InputError, match="no_such_table"):
        query(tmp_path, "SELECT * FROM no_such_table")


def test_truncated_part_named_in_query_error(tmp_path):
    _write(tmp_path, fake_trajectory(3))
    victim = RunDataset(tmp_path).part_files("target_steps")[0]
    victim.write_bytes(victim.read_bytes()[:100])
    with pytest.raises(InputError) as err:
        query(tmp_path, "SELECT count(*) FROM target_steps")
    assert str(victim) in str(err.value)


def test_connect_gives_reusable_views(tmp_path):
    from harness.storage import connect

    _write(tmp_path, fake_trajectory(3))
    con = connect(tmp_path)
    try:
        assert con.execute("SELECT count(*) FROM runs").fetchall() == [(3,)]
        assert con.execute("SELECT count(DISTINCT run_id) FROM steps").fetchall() == [(3,)]
    finally:
        con.close()
