"""Format 3 recordings (tracks and path in two parts) show what format 2 recordings (each whole
track re-sent, `mcap_reference`) show, at every message time (`recording_state` defines it)."""

from __future__ import annotations

import numpy as np
import pytest

from harness.storage import McapOptions, write_run_mcap
from harness.storage.mcap_writer import track_stride
from harness.storage.recording_state import difference_across_formats, first_difference, states
from mvff.errors import InputError

from recording_runs import generated_batch, write_recording
from storage_fakes import fake_cpa, fake_encounters, fake_trajectory


@pytest.fixture(scope="module")
def batch():
    return generated_batch()


def test_generated_runs_show_the_same_content_at_every_message_time(batch, tmp_path):
    traj = batch.trajectory
    for i in range(traj.n_scenarios):
        assert int(traj.active()[i].sum()) <= McapOptions().track_points_max   # one stride: exact equality
        new, ref = write_recording(tmp_path / f"n{i}.mcap", batch, i, False), write_recording(tmp_path / f"r{i}.mcap", batch, i, True)
        assert first_difference(new, ref) is None, i
        assert new.stat().st_size < ref.stat().st_size
        final = states(new)[-1][1]
        assert final.tracks and all(len(points) == int(traj.active()[i].sum()) for _, _, points in final.tracks)


def test_a_changed_point_is_a_difference(batch, tmp_path):
    """The comparison can fail: a track point moved by 1 mm differs from the reference."""
    traj = batch.trajectory
    ref = write_recording(tmp_path / "r.mcap", batch, 0, True)
    traj.target_east_nm[0, 0, 5] += 1e-3 / 1852.0
    try:
        moved = write_recording(tmp_path / "m.mcap", batch, 0, False)
    finally:
        traj.target_east_nm[0, 0, 5] -= 1e-3 / 1852.0
    assert first_difference(moved, ref) is not None


@pytest.mark.parametrize("max_points, updates", [(500, 17), (500, 41), (500, 1), (7, 17), (3, 40)])
def test_synthetic_runs_and_long_runs(tmp_path, max_points, updates):
    """Runs within track_points_max: the same content. Longer runs: format 3 keeps one stride
    for the whole run (format 2 widened it as the run went on), so at every time its track is
    the reference's final track up to now, plus the current point; at the end they are equal."""
    traj = fake_trajectory(4, n_steps=41)
    _, per_target = fake_encounters(traj)
    cpa = fake_cpa(traj)
    options = McapOptions(track_points_max=max_points, track_updates_max=updates)
    for i in range(traj.n_scenarios):
        new, ref = (write_run_mcap(tmp_path / f"{i}-{r}.mcap", traj, i, tcpa_min=cpa["tcpa_min"][i],
                                   dcpa_nm=cpa["dcpa_nm"][i], target_encounters=list(per_target[i]), options=options,
                                   reference=r, oracle_events=[{"name": "goal-reached", "t_min": None}])
                    for r in (False, True))
        n = int(traj.active()[i].sum())
        assert difference_across_formats(new, ref, n, max_points) is None
        if n <= max_points:
            assert first_difference(new, ref) is None
            continue
        # Before its end a longer run's tracks differ, which only the end-state comparison allows.
        assert first_difference(new, ref) is not None
        other = tmp_path / f"{i}-other.mcap"
        write_run_mcap(other, traj, (i + 1) % traj.n_scenarios, tcpa_min=cpa["tcpa_min"][i], dcpa_nm=cpa["dcpa_nm"][i],
                       target_encounters=list(per_target[i]), options=options, reference=True)
        assert difference_across_formats(new, other, n, max_points) is not None
        stride = track_stride(n, max_points)
        assert stride > 1
        sn, sr = states(new), states(ref)
        assert [t for t, _ in sn] == [t for t, _ in sr]
        final_ref = {eid: points for eid, _, points in sr[-1][1].tracks}
        assert sn[-1][1].tracks == sr[-1][1].tracks and sn[-1][1].path == sr[-1][1].path
        for (_, a), (_, b) in zip(sn, sr):
            assert (a.latest, a.oracle_log) == (b.latest, b.oracle_log)
            for (eid, attrs, points), (eid_r, attrs_r, points_r) in zip(a.tracks, b.tracks):
                assert (eid, attrs) == (eid_r, attrs_r)
                assert points[-1] == points_r[-1]                          # the current position
                on_grid = points if len(points) == 1 or points[-1] in final_ref[eid] else points[:-1]
                assert final_ref[eid][:len(on_grid)] == on_grid
                assert len(points) <= max_points + 1


def test_parts_that_do_not_join_are_refused(tmp_path, monkeypatch):
    """A recording whose recent part does not start where the boundary part ends shows no
    well-defined track: the reader says so, naming the file."""
    from harness.storage import mcap_writer

    traj = fake_trajectory(2, n_steps=41)
    _, per_target = fake_encounters(traj)
    cpa = fake_cpa(traj)
    monkeypatch.setattr(mcap_writer, "_recent_from", lambda b, j: np.minimum(b + 1, j))
    path = write_run_mcap(tmp_path / "bad.mcap", traj, 0, tcpa_min=cpa["tcpa_min"][0], dcpa_nm=cpa["dcpa_nm"][0],
                          target_encounters=list(per_target[0]))
    with pytest.raises(InputError, match="bad.mcap"):
        states(path)
