"""Recordings of a batch written in one call (`write_run_mcaps`: the messages of runs with one
number of target slots encoded together, per step and the tracks and path) are the files
`write_run_mcap` writes for each run alone, byte for byte, whatever the grouping."""

from __future__ import annotations

import numpy as np
import pytest
from recording_runs import generated_batch

from harness.storage import mcap_writer
from harness.storage.mcap_writer import McapOptions, RunToRecord, write_run_mcap, write_run_mcaps
from mvff.errors import InputError
from mvff.scenario_io import scenario_to_toml


@pytest.fixture(scope="module")
def batch():
    return generated_batch()


def _run(res, i: int, path) -> RunToRecord:
    traj = res.trajectory
    return RunToRecord(path, i, res.cpa.tcpa_min[i], res.cpa.dcpa_nm[i],
                       [r.to_dict() for r in res.oracle_results[i] if r.applicable and not r.passed],
                       scenario_to_toml(traj.scenarios[i]), {"run_id": res.run_ids[i]}, list(res.encounters[i]))


def _alone(res, run: RunToRecord, options: McapOptions = McapOptions()) -> bytes:
    path = write_run_mcap(run.path, res.trajectory, run.index, tcpa_min=run.tcpa_min, dcpa_nm=run.dcpa_nm,
                          oracle_events=run.oracle_events, scenario_toml=run.scenario_toml, metadata=run.metadata,
                          target_encounters=run.target_encounters, options=options)
    return path.read_bytes()


def test_the_batch_has_groups_of_several_runs(batch):
    """Otherwise the tests below would compare runs encoded alone with runs encoded alone."""
    traj = batch.trajectory
    slots = traj.target_present.sum(axis=1)
    assert max(np.bincount(slots)) >= 2 and len(set(slots.tolist())) >= 2
    statics = [any(o.kind.value == "static" for o in s.obstacles) for s in traj.scenarios]
    assert any(statics) and not all(statics)


@pytest.mark.parametrize("group_steps_max", [mcap_writer.GROUP_STEPS_MAX, 400, 1])
def test_one_call_writes_the_files_each_run_gets_alone(batch, tmp_path, monkeypatch, group_steps_max):
    monkeypatch.setattr(mcap_writer, "GROUP_STEPS_MAX", group_steps_max)
    order = [5, 0, 3, 6, 1, 4, 2]          # not the batch's order: paths come back in this one
    runs = [_run(batch, i, tmp_path / f"together-{i}.mcap") for i in order]
    paths = write_run_mcaps(batch.trajectory, runs)
    assert paths == [r.path for r in runs]
    for run in runs:
        alone = _alone(batch, _run(batch, run.index, tmp_path / f"alone-{run.index}.mcap"))
        assert run.path.read_bytes() == alone, f"run {run.index}"


def test_groups_hold_one_number_of_slots_in_order_and_are_bounded(monkeypatch):
    monkeypatch.setattr(mcap_writer, "GROUP_STEPS_MAX", 100)
    groups = mcap_writer._groups([1, 2, 1, 1, 2, 0], [40, 40, 40, 40, 90, 10])
    assert groups == [[0, 2], [1], [3], [4], [5]]
    assert mcap_writer._groups([1], [500]) == [[0]]        # a run longer than the bound is a group alone


def test_a_bad_run_writes_no_file(batch, tmp_path):
    runs = [_run(batch, 0, tmp_path / "a.mcap"), _run(batch, 1, tmp_path / "b.mcap")]
    bad = RunToRecord(tmp_path / "c.mcap", 1, runs[1].tcpa_min[:, :3], runs[1].dcpa_nm)
    with pytest.raises(InputError, match="tcpa_min"):
        write_run_mcaps(batch.trajectory, [*runs, bad])
    assert not any(tmp_path.iterdir())


def test_active_of_is_a_row_of_active(batch):
    traj = batch.trajectory
    for k in range(traj.n_scenarios):
        assert np.array_equal(traj.active_of(k), traj.active()[k])


def test_runs_without_targets_together(tmp_path):
    from storage_fakes import fake_cpa, fake_trajectory, without_targets

    traj = without_targets(fake_trajectory(3, n_steps=9))
    cpa = fake_cpa(traj)
    runs = [RunToRecord(tmp_path / f"t{i}.mcap", i, cpa["tcpa_min"][i], cpa["dcpa_nm"][i]) for i in range(3)]
    write_run_mcaps(traj, runs)
    for run in runs:
        alone = write_run_mcap(tmp_path / f"a{run.index}.mcap", traj, run.index, tcpa_min=run.tcpa_min,
                               dcpa_nm=run.dcpa_nm)
        assert run.path.read_bytes() == alone.read_bytes()


def test_runs_with_currents_of_different_breakpoints(tmp_path):
    """A batch's currents are built padded to the most breakpoints among its runs, which moves
    some of a run's drift by an ulp (157 of its steps here, measured when this test was written):
    each run's ground velocity must come from that run alone."""
    from harness.pipeline import HarnessContext, evaluate_batch
    from mvff.scenario_io import load_scenario, scenario_from_dict

    base = load_scenario("scenarios/environment/cross-current.toml").model_dump(mode="json")

    def with_current(i, breakpoints):
        data = {**base, "id": f"env-{i}"}
        data["environment"] = {"current": {"breakpoints": breakpoints}}
        return scenario_from_dict(data)

    res = evaluate_batch([
        with_current(1, [{"t_min": 0.0, "set_deg": 73.0, "drift_kn": 1.7},
                         {"t_min": 17.3, "set_deg": 101.0, "drift_kn": 0.3}]),
        with_current(2, [{"t_min": 0.0, "set_deg": 90.0, "drift_kn": 2.0},
                         {"t_min": 20.0, "set_deg": 90.0, "drift_kn": 2.0},
                         {"t_min": 30.0, "set_deg": 45.0, "drift_kn": 0.9}]),
    ], HarnessContext.default())
    runs = [_run(res, i, tmp_path / f"together-{i}.mcap") for i in range(2)]
    write_run_mcaps(res.trajectory, runs)
    for run in runs:
        assert run.path.read_bytes() == _alone(res, _run(res, run.index, tmp_path / f"alone-{run.index}.mcap"))


def test_runs_of_different_lengths_and_the_reference_writer(batch, tmp_path):
    """The generated runs end at different steps (goal reached); the reference writer (format 2)
    writes each run of a call as it writes it alone."""
    traj = batch.trajectory
    assert len(set(traj.active().sum(axis=1).tolist())) > 1
    runs = [_run(batch, i, tmp_path / f"ref-together-{i}.mcap") for i in (2, 0, 4)]
    write_run_mcaps(traj, runs, reference=True)
    for run in runs:
        alone = write_run_mcap(tmp_path / f"ref-alone-{run.index}.mcap", traj, run.index, tcpa_min=run.tcpa_min,
                               dcpa_nm=run.dcpa_nm, oracle_events=run.oracle_events, scenario_toml=run.scenario_toml,
                               metadata=run.metadata, target_encounters=run.target_encounters, reference=True)
        assert run.path.read_bytes() == alone.read_bytes()


def test_a_bad_destination_writes_no_file(batch, tmp_path):
    (tmp_path / "taken").mkdir()
    runs = [_run(batch, 0, tmp_path / "a.mcap"), _run(batch, 1, tmp_path / "taken")]
    with pytest.raises(InputError, match="regular file"):
        write_run_mcaps(batch.trajectory, runs)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["taken"]


def test_write_recordings_of_two_batches_in_the_given_order(batch, tmp_path):
    """Items of two trajectories, interleaved: every item is checked before any file is
    written, and the paths come back in the items' order."""
    from harness.storage.record import RecordingInputs, write_recordings

    other = generated_batch()              # the same runs, another trajectory object
    rows, other_rows = batch.run_rows(), other.run_rows()

    def item(res, rows_of, i, name):
        return (tmp_path / name, RecordingInputs.of_batch(res, i),
                {"run_id": res.run_ids[i], "rule_base": "r", "rule_base_hash": "h", "code_version": "c",
                 "passed": res.passed[i], "oracles": rows_of[i]["oracles"]})

    items = [item(batch, rows, 0, "a.mcap"), item(other, other_rows, 1, "b.mcap"), item(batch, rows, 2, "c.mcap")]
    bad = [*items, item(other, other_rows, 3, "taken")]
    (tmp_path / "taken").mkdir()
    with pytest.raises(InputError):
        write_recordings(bad)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["taken"]
    assert write_recordings(items) == [tmp_path / "a.mcap", tmp_path / "b.mcap", tmp_path / "c.mcap"]
    assert (tmp_path / "a.mcap").read_bytes() != (tmp_path / "c.mcap").read_bytes()


def test_strided_tracks_together(batch, tmp_path):
    """Runs longer than `track_points_max` steps keep every s-th step as a track point, each run
    its own s: with 7 points and 17 updates at most, every run of the batch is strided (its own
    stride), with static and moving targets among them."""
    traj = batch.trajectory
    options = McapOptions(track_points_max=7, track_updates_max=17)
    lengths = traj.active().sum(axis=1)
    strides = {mcap_writer.track_stride(int(n), 7) for n in lengths}
    assert len(strides) > 1 and min(strides) > 1
    runs = [_run(batch, i, tmp_path / f"together-{i}.mcap") for i in range(traj.n_scenarios)]
    write_run_mcaps(traj, runs, options)
    for run in runs:
        alone = _alone(batch, _run(batch, run.index, tmp_path / f"alone-{run.index}.mcap"), options)
        assert run.path.read_bytes() == alone, f"run {run.index}"


def test_a_track_span_past_its_runs_points_is_refused():
    """A group's runs share one blob of points, so a span past its run's end would read the next
    run's points: it is refused against the run's own size."""
    ok = [np.array([0, 4]), np.array([4, 10])]
    assert mcap_writer._within(ok, 10) is ok
    for bad in ([np.array([0, 4]), np.array([4, 11])], [np.array([-1]), np.array([3])], [np.array([5]), np.array([4])]):
        with pytest.raises(ValueError, match="outside its run"):
            mcap_writer._within(bad, 10)


def test_a_batch_reads_the_umask_once_and_syncs_each_directory_once(batch, tmp_path, monkeypatch):
    """The files of one call get the normal mode under the umask as it is at the call, and each
    directory is synced once after its renames, also when a later file of the call fails (the
    files committed before it stay, complete)."""
    import os
    import stat

    from harness import atomic_files

    synced = []
    real_sync = atomic_files._fsync_dir
    monkeypatch.setattr(atomic_files, "_fsync_dir", lambda d: (synced.append(d), real_sync(d)))
    runs = [_run(batch, i, tmp_path / ("a" if i % 2 else "b") / f"{i}.mcap") for i in range(4)]
    old = os.umask(0o027)
    try:
        paths = write_run_mcaps(batch.trajectory, runs)
    finally:
        os.umask(old)
    assert [stat.S_IMODE(p.stat().st_mode) for p in paths] == [0o640] * 4
    assert sorted(synced) == [tmp_path / "a", tmp_path / "b"]

    synced.clear()
    real_write = mcap_writer._write
    calls = []

    def second_fails(tmp, *args):
        calls.append(tmp)
        if len(calls) == 2:
            raise OSError(28, "No space left on device")
        return real_write(tmp, *args)

    monkeypatch.setattr(mcap_writer, "_write", second_fails)
    again = [_run(batch, i, tmp_path / "c" / f"{i}.mcap") for i in range(3)]
    with pytest.raises(InputError, match="no space left"):
        write_run_mcaps(batch.trajectory, again)
    written = sorted(p.name for p in (tmp_path / "c").iterdir())
    assert len(written) == 1 and written[0].endswith(".mcap") and not written[0].startswith(".")
    assert synced == [tmp_path / "c"]


def test_an_sdk_write_failure_of_the_reference_writer_is_an_os_error(batch, tmp_path, monkeypatch):
    """The reference writer (format 2) still writes with the foxglove SDK, which reports a
    failed write as RuntimeError("FoxgloveError: ..."): it comes out as the error that says so
    (the recordings themselves are written by mcap_container, whose failures are OSErrors)."""
    def sdk_failure(tmp, *a, **k):
        raise RuntimeError("FoxgloveError: MCAP error: No space left on device")

    monkeypatch.setattr(mcap_writer, "_write", sdk_failure)
    with pytest.raises(InputError, match="FoxgloveError: MCAP error"):
        write_run_mcaps(batch.trajectory, [_run(batch, 0, tmp_path / "0.mcap")], reference=True)
    assert not list(tmp_path.iterdir())
