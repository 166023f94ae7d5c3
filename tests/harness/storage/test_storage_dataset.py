"""RunDataset: round trip, fixed schema, encodings, partitions, atomic parts, resume, dedupe."""

from __future__ import annotations

import json
from dataclasses import dataclass
from enum import Enum
import subprocess
import sys
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from mvff.errors import InputError
from mvff.sim.trajectory import GuidanceMode

import harness.storage.dataset as dataset_mod
from harness.storage import RunColumns, RunDataset, Table, query
from harness.encounters.cpa import cpa_from_states

from storage_fakes import (
    fake_cpa, fake_encounters, fake_run_rows, fake_target_extra, fake_trajectory, without_targets,
)


def write(ds, traj, *, campaign="c1", part_name="b", with_encounter=True, **kw):
    per_run, _ = fake_encounters(traj)
    return ds.write_batch(traj, fake_run_rows(traj), campaign=campaign, encounter_by_run=per_run,
                          target_rows_extra=fake_target_extra(traj, with_encounter=with_encounter),
                          part_name=part_name, **kw)


def active_count(traj) -> int:
    return int(traj.active().sum())


def test_steps_round_trip_exact_in_float32(tmp_path):
    traj = fake_trajectory(5)
    ds = RunDataset(tmp_path)
    write(ds, traj)
    steps = ds.read(Table.STEPS)
    assert len(steps) == active_count(traj)
    run_ids = [r["run_id"] for r in fake_run_rows(traj)]
    n_idx, t_idx = np.nonzero(traj.active())
    # Rows are ordered by (run_id, step); run ids sort like the batch order here.
    assert list(steps["run_id"]) == [run_ids[i] for i in n_idx]
    assert np.array_equal(steps["step"].to_numpy(), t_idx)
    for col, arr in [("north_nm", traj.own_north_nm), ("east_nm", traj.own_east_nm),
                     ("heading_deg", traj.own_heading_deg), ("surge_kn", traj.own_surge_kn),
                     ("sway_kn", traj.own_sway_kn), ("yaw_rate_deg_per_min", traj.own_yaw_rate_deg_per_min),
                     ("psi_tk_deg", traj.psi_tk_deg), ("psi_ca_deg", traj.psi_ca_deg),
                     ("psi_d_deg", traj.psi_d_deg), ("rudder_deg", traj.rudder_deg),
                     ("cross_track_nm", traj.cross_track_nm)]:
        np.testing.assert_array_equal(steps[col].to_numpy(), arr[n_idx, t_idx].astype(np.float32), err_msg=col)
    np.testing.assert_array_equal(steps["t_min"].to_numpy(), traj.t_min[t_idx].astype(np.float32))
    labels = {m.value: m.label for m in GuidanceMode}
    assert list(steps["mode"]) == [labels[int(v)] for v in traj.mode[n_idx, t_idx]]
    assert set(steps["mode"]) == {"track-keeping", "escape", "collision-avoidance", "finished"}


def test_only_active_steps_are_stored(tmp_path):
    traj = fake_trajectory(3)                    # run 2 reaches its goal at t = 20 min
    ds = RunDataset(tmp_path)
    write(ds, traj)
    steps = ds.read(Table.STEPS)
    per_run = steps.groupby("run_id")["step"].max()
    assert per_run.loc["fake-0002:c:0"] == 20
    assert per_run.loc["fake-0000:c:0"] == traj.n_steps - 1


def test_target_steps_round_trip_and_the_supplied_cpa(tmp_path):
    traj = fake_trajectory(4)
    ds = RunDataset(tmp_path)
    write(ds, traj)
    ts = ds.read(Table.TARGET_STEPS)
    mask = traj.target_present[:, :, None] & traj.active()[:, None, :]
    n, m, t = np.nonzero(mask)                       # ordered by run, target slot, step
    assert len(ts) == mask.sum()
    slot = {(r["run_id"], o.id): j for r, sc in zip(fake_run_rows(traj), traj.scenarios)
            for j, o in enumerate(sc.obstacles)}
    ts["slot"] = [slot[(r, i)] for r, i in zip(ts["run_id"], ts["target_id"])]
    ts = ts.sort_values(["run_id", "slot", "step"], kind="stable").reset_index(drop=True)
    np.testing.assert_array_equal(ts["north_nm"].to_numpy(), traj.target_north_nm[n, m, t].astype(np.float32))
    np.testing.assert_array_equal(ts["speed_kn"].to_numpy(), traj.target_speed_kn[n, m, t].astype(np.float32))
    dist = np.hypot(traj.target_north_nm[n, m, t] - traj.own_north_nm[n, t],
                    traj.target_east_nm[n, m, t] - traj.own_east_nm[n, t])
    np.testing.assert_allclose(ts["distance_nm"].to_numpy(), dist, rtol=1e-6)
    tcpa, dcpa = cpa_from_states(traj.own_north_nm[n, t], traj.own_east_nm[n, t], traj.own_heading_deg[n, t],
                                 traj.own_surge_kn[n, t], traj.own_sway_kn[n, t], traj.target_north_nm[n, m, t],
                                 traj.target_east_nm[n, m, t], traj.target_course_deg[n, m, t],
                                 traj.target_speed_kn[n, m, t])
    np.testing.assert_allclose(ts["dcpa_nm"].to_numpy(), dcpa, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(ts["tcpa_min"].to_numpy(), tcpa, rtol=1e-6, atol=1e-5)
    # The evaluation's CPA, stored as it came (float32), not a CPA of storage's own.
    supplied = fake_cpa(traj)
    np.testing.assert_array_equal(ts["dcpa_nm"].to_numpy(), supplied["dcpa_nm"][n, m, t].astype(np.float32))
    np.testing.assert_array_equal(ts["tcpa_min"].to_numpy(), supplied["tcpa_min"][n, m, t].astype(np.float32))
    ids = [[o.id for o in sc.obstacles] for sc in traj.scenarios]
    assert list(ts["target_id"]) == [ids[i][j] for i, j in zip(n, m)]
    _, per_target = fake_encounters(traj)
    assert list(ts["target_encounter"]) == [per_target[i, j] for i, j in zip(n, m)]


def test_supplied_cpa_and_missing_encounter(tmp_path):
    traj = fake_trajectory(2)
    shape = traj.target_north_nm.shape
    dcpa = np.full(shape, 0.25)
    tcpa = np.full(shape, -3.0)
    ds = RunDataset(tmp_path)
    per_run, _ = fake_encounters(traj)
    ds.write_batch(traj, fake_run_rows(traj), campaign="c", encounter_by_run=per_run,
                   target_rows_extra={"dcpa_nm": dcpa, "tcpa_min": tcpa})
    ts = ds.read(Table.TARGET_STEPS)
    assert set(ts["dcpa_nm"]) == {np.float32(0.25)}
    assert set(ts["tcpa_min"]) == {np.float32(-3.0)}
    assert ts["target_encounter"].isna().all()


def test_runs_table_rows(tmp_path):
    traj = fake_trajectory(4)
    rows = fake_run_rows(traj)
    rows[1]["min_distance_nm"] = float("nan")
    per_run, per_target = fake_encounters(traj)
    ds = RunDataset(tmp_path)
    ds.write_batch(traj, rows, campaign="c1", encounter_by_run=per_run, target_rows_extra=fake_target_extra(traj))
    runs = ds.read(Table.RUNS).set_index("run_id")
    r0 = runs.loc["fake-0000:c:0"]
    sc = traj.scenarios[0]
    assert r0["scenario_json"] == sc.canonical_json()
    assert r0["scenario_id"] == sc.id and r0["navigator"] == "mvff" and r0["seed"] == 0
    assert r0["n_targets"] == 1
    assert r0["campaign"] == "c1" and r0["encounter"] == per_run[0]
    assert r0["oracle_min_distance_passed"] == rows[0]["oracles"][0]["passed"]
    assert r0["oracle_min_distance_margin"] == pytest.approx(rows[0]["oracles"][0]["margin"])
    assert r0["oracle_min_distance_t_min"] == 12.0
    assert np.isnan(r0["oracle_rule14_starboard_t_min"])
    full = json.loads(r0["oracles_json"])
    assert [o["name"] for o in full] == ["min-distance", "rule14_starboard"]
    assert full[0]["units"] == "nm"
    # NaN metrics are stored as null so ORDER BY and min() ignore them.
    assert runs.loc["fake-0001:c:0"]["min_distance_nm"] != runs.loc["fake-0001:c:0"]["min_distance_nm"]
    assert bool(runs.loc["fake-0002:c:0"]["goal_reached"]) is True


def _schemas(ds, table):
    return [pq.read_schema(p) for p in ds.part_files(table)]


def test_schema_identical_across_batches(tmp_path):
    columns = RunColumns.from_rows(fake_run_rows(fake_trajectory(2)))
    ds = RunDataset(tmp_path, run_columns=columns)
    write(ds, fake_trajectory(5, max_targets=3), part_name="a")
    write(ds, fake_trajectory(2, max_targets=1, first=10), part_name="b", with_encounter=False)
    other = RunDataset(tmp_path, run_columns=columns)
    write(other, fake_trajectory(3, n_steps=12, max_targets=2, first=20), campaign="c2", part_name="c")
    for table in Table:
        schemas = _schemas(ds, table)
        assert len(schemas) >= 3
        for s in schemas[1:]:
            assert s.equals(schemas[0], check_metadata=True), table
    steps_schema = _schemas(ds, Table.STEPS)[0]
    assert steps_schema.field("north_nm").metadata[b"unit"] == b"nm"
    units = json.loads(steps_schema.metadata[b"mvff.units"])
    assert units["yaw_rate_deg_per_min"] == "deg/min" and units["t_min"] == "min"
    versions = json.loads(steps_schema.metadata[b"mvff.versions"])
    assert {"storage_format", "mvff", "pyarrow"} <= set(versions)
    runs_schema = _schemas(ds, Table.RUNS)[0]
    assert json.loads(runs_schema.metadata[b"mvff.units"])["min_distance_nm"] == "nm"


def test_encodings_and_many_runs_per_file(tmp_path):
    ds = RunDataset(tmp_path)
    traj = fake_trajectory(9)
    written = write(ds, traj)
    # 3 encounter partitions x 3 tables, each file holding several runs.
    assert len(written.files) == 9
    for path in ds.part_files(Table.STEPS):
        assert path.parent.name.startswith("encounter=") and path.parent.parent.name == "campaign=c1"
        meta = pq.ParquetFile(path).metadata
        assert len(set(pq.read_table(path, columns=["run_id"]).column("run_id").to_pylist())) == 3
        rg = meta.row_group(0)
        cols = {rg.column(i).path_in_schema: rg.column(i) for i in range(rg.num_columns)}
        assert cols["north_nm"].compression == "ZSTD"
        assert "BYTE_STREAM_SPLIT" in cols["north_nm"].encodings
        assert "RLE_DICTIONARY" in cols["mode"].encodings
        assert "RLE_DICTIONARY" in cols["run_id"].encodings
        assert "RLE_DICTIONARY" not in cols["north_nm"].encodings
        assert "RLE_DICTIONARY" not in cols["step"].encodings


def test_bad_input_is_named(tmp_path):
    ds = RunDataset(tmp_path)
    traj = fake_trajectory(2)
    per_run, _ = fake_encounters(traj)
    rows = fake_run_rows(traj)
    extra = fake_target_extra(traj)
    with pytest.raises(InputError, match="campaign"):
        ds.write_batch(traj, rows, campaign="../evil", encounter_by_run=per_run, target_rows_extra=extra)
    with pytest.raises(InputError, match="encounter_by_run"):
        ds.write_batch(traj, rows, campaign="c", encounter_by_run=per_run[:1], target_rows_extra=extra)
    with pytest.raises(InputError, match="run_id"):
        ds.write_batch(traj, [rows[0], rows[0]], campaign="c", encounter_by_run=per_run, target_rows_extra=extra)
    with pytest.raises(InputError, match="target_rows_extra"):
        ds.write_batch(traj, rows, campaign="c", encounter_by_run=per_run,
                       target_rows_extra={**extra, "foo": np.zeros(1)})
    # The CPA is the evaluation's: without it nothing is stored (storage computes none itself).
    for missing in ("dcpa_nm", "tcpa_min"):
        with pytest.raises(InputError, match=f"target_rows_extra.*no {missing}"):
            ds.write_batch(traj, rows, campaign="c", encounter_by_run=per_run,
                           target_rows_extra={k: v for k, v in extra.items() if k != missing})
    with pytest.raises(InputError, match="target_rows_extra.dcpa_nm"):
        ds.write_batch(traj, rows, campaign="c", encounter_by_run=per_run,
                       target_rows_extra={**extra, "dcpa_nm": extra["dcpa_nm"][:, :, :-1]})
    fixed = RunDataset(tmp_path, run_columns=RunColumns.from_rows(rows))
    rows2 = fake_run_rows(traj)
    rows2[0]["surprise_metric_nm"] = 1.0
    with pytest.raises(InputError, match="surprise_metric_nm"):
        fixed.write_batch(traj, rows2, campaign="c", encounter_by_run=per_run, target_rows_extra=extra)
    rows3 = fake_run_rows(traj)
    rows3[0]["oracles"].append({"name": "undeclared", "passed": True})
    with pytest.raises(InputError, match="undeclared"):
        fixed.write_batch(traj, rows3, campaign="c", encounter_by_run=per_run, target_rows_extra=extra)
    assert ds.part_files(Table.RUNS) == []


def test_readers_ignore_temporaries_and_hidden_files(tmp_path):
    ds = RunDataset(tmp_path)
    traj = fake_trajectory(3)
    write(ds, traj)
    part_dir = ds.part_files(Table.STEPS)[0].parent
    (part_dir / ".b-dead-0000.parquet.tmp-123456").write_bytes(b"PAR1 half a file")
    (part_dir / "_scratch.parquet").write_bytes(b"not parquet")
    assert len(ds.read(Table.STEPS)) == active_count(traj)
    assert len(ds.existing_run_ids("c1")) == 3
    assert not any(p.name.startswith(".") for p in ds.part_files(Table.STEPS))


def test_part_written_twice_is_read_once(tmp_path):
    ds = RunDataset(tmp_path)
    traj = fake_trajectory(4)
    write(ds, traj)
    write(ds, traj)
    assert len(ds.part_files(Table.RUNS)) == 6
    runs = ds.read(Table.RUNS)
    assert len(runs) == 4 and runs["run_id"].is_unique
    steps = ds.read(Table.STEPS)
    assert len(steps) == active_count(traj)
    assert not steps.duplicated(["run_id", "step"]).any()
    ts = ds.read(Table.TARGET_STEPS)
    assert not ts.duplicated(["run_id", "target_id", "step"]).any()


def test_interrupted_write_then_resume_loses_and_doubles_nothing(tmp_path, monkeypatch):
    traj = fake_trajectory(6)
    ds = RunDataset(tmp_path)
    real_write = dataset_mod.write_part
    calls = []

    def crash_on_second_runs_file(path, table):
        if "runs" in path.parts and sum("runs" in p.parts for p in calls) == 1:
            raise KeyboardInterrupt("killed mid-batch")
        calls.append(path)
        real_write(path, table)

    monkeypatch.setattr(dataset_mod, "write_part", crash_on_second_runs_file)
    with pytest.raises(KeyboardInterrupt):
        write(ds, traj)
    monkeypatch.setattr(dataset_mod, "write_part", real_write)

    committed = ds.existing_run_ids("c1")
    assert len(committed) == 2                  # one encounter partition of 3 had been committed
    # Orphaned step rows of the uncommitted runs are on disk but not visible.
    assert len(ds.read(Table.STEPS)["run_id"].unique()) == 2

    resumed = write(RunDataset(tmp_path), traj, skip_existing=True)
    assert set(resumed.skipped_run_ids) == committed
    assert len(resumed.run_ids) == 4
    runs = ds.read(Table.RUNS)
    assert len(runs) == 6 and runs["run_id"].is_unique
    steps = ds.read(Table.STEPS)
    assert len(steps) == active_count(traj)
    assert not steps.duplicated(["run_id", "step"]).any()
    again = write(RunDataset(tmp_path), traj, skip_existing=True)
    assert again.run_ids == () and again.files == ()


def test_corrupted_parts_raise_input_error_naming_the_file(tmp_path):
    ds = RunDataset(tmp_path)
    write(ds, fake_trajectory(3))
    runs_file = ds.part_files(Table.RUNS)[0]
    data = runs_file.read_bytes()
    runs_file.write_bytes(data[: len(data) // 2])
    with pytest.raises(InputError) as err:
        ds.existing_run_ids("c1")
    assert str(runs_file) in str(err.value)
    with pytest.raises(InputError) as err:
        ds.read(Table.RUNS)
    assert str(runs_file) in str(err.value)
    runs_file.write_bytes(data)

    steps_file = ds.part_files(Table.STEPS)[1]
    raw = bytearray(steps_file.read_bytes())
    raw[len(raw) // 3] ^= 0xFF                   # a flipped byte inside the column data
    steps_file.write_bytes(bytes(raw))
    with pytest.raises(InputError) as err:
        ds.verify()
    assert str(steps_file) in str(err.value)


@pytest.mark.slow
def test_two_concurrent_writer_processes(tmp_path):
    script = Path(__file__).with_name("storage_writer_proc.py")
    go = tmp_path / "go"
    root = tmp_path / "ds"
    procs = [subprocess.Popen([sys.executable, str(script), str(root), campaign, "4", str(go)],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE)
             for campaign in ("alpha", "beta")]
    go.touch()                                   # both start writing at once into the same tree
    for p in procs:
        _, err = p.communicate(timeout=120)
        assert p.returncode == 0, err.decode()
    ds = RunDataset(root)
    ds.verify()
    runs = ds.read(Table.RUNS)
    assert runs.groupby("campaign")["run_id"].nunique().to_dict() == {"alpha": 16, "beta": 16}
    assert len(runs) == 32
    parts = query(root, "SELECT DISTINCT campaign, part_id FROM runs_all")
    assert len(parts) == 8 and parts["part_id"].is_unique     # 4 batches each, never shared
    steps = ds.read(Table.STEPS)
    expected = sum(int(fake_trajectory(4, first=4 * b).active().sum()) for b in range(4)) * 2
    assert len(steps) == expected
    assert not list(root.rglob(".*.tmp-*"))


class _Name(str, Enum):
    NO_COLLISION = "no-collision"


@dataclass(frozen=True)
class _Result:
    name: _Name
    passed: bool
    margin: float
    t_min: float | None
    target: str
    applicable: bool = True

    def to_dict(self):
        return {"name": self.name, "passed": self.passed, "margin": self.margin, "t_min": self.t_min,
                "target": self.target, "applicable": self.applicable}


def test_per_target_oracle_results_become_one_verdict_per_run(tmp_path):
    traj = fake_trajectory(3)
    rows = fake_run_rows(traj)
    rows[0]["oracles"] = [_Result(_Name.NO_COLLISION, True, 0.8, 15.0, "t0")]
    rows[1]["oracles"] = [_Result(_Name.NO_COLLISION, True, 0.9, 14.0, "t0"),
                          _Result(_Name.NO_COLLISION, False, -0.2, 17.0, "t1")]
    rows[2]["oracles"] = [_Result(_Name.NO_COLLISION, True, float("nan"), None, "t0", applicable=False)]
    per_run, _ = fake_encounters(traj)
    ds = RunDataset(tmp_path)
    ds.write_batch(traj, rows, campaign="c", encounter_by_run=per_run, target_rows_extra=fake_cpa(traj))
    runs = ds.read(Table.RUNS).set_index("run_id")
    assert list(runs.columns[runs.columns.str.startswith("oracle_")]) == [
        "oracle_no_collision_passed", "oracle_no_collision_margin", "oracle_no_collision_t_min"]
    r0, r1, r2 = (runs.loc[f"fake-000{k}:c:0"] for k in range(3))
    assert bool(r0["oracle_no_collision_passed"]) and r0["oracle_no_collision_margin"] == 0.8
    assert not bool(r1["oracle_no_collision_passed"])
    assert r1["oracle_no_collision_margin"] == -0.2 and r1["oracle_no_collision_t_min"] == 17.0
    assert r2.isna()["oracle_no_collision_passed"]          # not applicable: left out of pass rates
    full = json.loads(r1["oracles_json"])
    assert [(o["name"], o["target"]) for o in full] == [("no-collision", "t0"), ("no-collision", "t1")]


def test_runs_without_targets(tmp_path):
    traj = without_targets(fake_trajectory(3))
    rows = fake_run_rows(fake_trajectory(3))
    ds = RunDataset(tmp_path)
    ds.write_batch(traj, rows, campaign="c", encounter_by_run=["no-risk"] * 3, target_rows_extra=fake_cpa(traj))
    assert len(ds.read(Table.RUNS)) == 3 and set(ds.read(Table.RUNS)["n_targets"]) == {0}
    assert len(ds.read(Table.STEPS)) == active_count(traj)
    assert len(ds.read(Table.TARGET_STEPS)) == 0
    assert not ds.part_files(Table.TARGET_STEPS)


def test_failed_part_write_leaves_no_file(tmp_path, monkeypatch):
    import harness.storage.parts as parts_mod

    def half_then_fail(table, where, **kw):
        where.write(b"PAR1 partial bytes")
        raise OSError("disk full")

    monkeypatch.setattr(parts_mod.pq, "write_table", half_then_fail)
    with pytest.raises(InputError, match="disk full"):
        write(RunDataset(tmp_path), fake_trajectory(2))
    # The unit's lock file (.locks/) is bookkeeping that must persist, not partial output.
    assert [p for p in tmp_path.rglob("*") if p.is_file() and ".locks" not in p.parts] == []


def test_kept_runs_steps_equal_the_same_runs_stored_whole(tmp_path):
    """The steps rows built for the kept runs only are those rows of every run's steps."""
    traj = fake_trajectory(5)
    keep = [True, False, True, False, False]
    write(RunDataset(tmp_path / "all"), traj)
    write(RunDataset(tmp_path / "kept"), traj, keep_steps=keep)
    kept_ids = {r["run_id"] for r, k in zip(fake_run_rows(traj), keep) if k}
    for table, keys in ((Table.STEPS, ["run_id", "step"]), (Table.TARGET_STEPS, ["run_id", "target_id", "step"])):
        whole = RunDataset(tmp_path / "all").read(table)
        whole = whole[whole["run_id"].isin(kept_ids)].drop(columns=["part_id"]).reset_index(drop=True)
        kept = RunDataset(tmp_path / "kept").read(table).drop(columns=["part_id"]).reset_index(drop=True)
        assert len(kept) > 0 and set(kept["run_id"]) == kept_ids
        assert kept.sort_values(keys).astype(str).equals(whole.sort_values(keys).astype(str)), table


def test_a_bad_mode_is_refused_in_a_run_whose_steps_are_not_kept(tmp_path):
    traj = fake_trajectory(3)
    traj.mode[1, 0] = 99
    with pytest.raises(InputError, match="trajectory.mode"):
        write(RunDataset(tmp_path), traj, keep_steps=[True, False, True])


def test_a_part_without_the_column_read_is_named(tmp_path):
    ds = RunDataset(tmp_path)
    write(ds, fake_trajectory(2))
    part = ds.part_files(Table.RUNS)[0]
    with pytest.raises(InputError) as err:
        dataset_mod.read_part(part, ["run_id", "no_such_column"])
    assert str(part) in str(err.value) and "no_such_column" in str(err.value)


def test_run_ids_of_a_part_put_in_place_again_are_read_again(tmp_path):
    """existing_run_ids reads a part once per process; a file renamed into its place (a new
    inode, as every part write and compaction does) is read again."""
    ds = RunDataset(tmp_path)
    write(ds, fake_trajectory(3))
    part = ds.part_files(Table.RUNS)[0]
    before = ds.existing_run_ids("c1")
    table = pq.read_table(part)
    smaller = table.slice(0, 1)
    staged = part.with_name(".staged")
    pq.write_table(smaller, staged)
    staged.replace(part)
    after = RunDataset(tmp_path).existing_run_ids("c1")
    assert len(after) == len(before) - (table.num_rows - 1)
    assert after == before - set(table.column("run_id").to_pylist()[1:])
