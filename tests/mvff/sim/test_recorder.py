"""mvff.sim.simulator.Recorder: samples kept step-major, handed out run-major."""

import numpy as np

from mvff.ships.lee2004 import STATE_SIZE
from mvff.sim.simulator import Commands, Recorder
from mvff.sim.trajectory import GuidanceMode


def _record(n: int = 2, m: int = 3, n_steps: int = 5, ended_at: int = 2):
    recorder = Recorder(n, m, n_steps)
    values = {}
    for k in range(ended_at + 1):
        x = np.arange(STATE_SIZE * n, dtype=float).reshape(STATE_SIZE, n) + 100.0 * k
        commands = Commands.initial(x)
        commands.mode[:] = GuidanceMode.TRACK_KEEPING
        commands.diagnostics["psi_tk_rad"] = x[0] * 0.01
        tgt_pos = np.arange(n * m * 2, dtype=float).reshape(n, m, 2) + 1000.0 * k
        recorder.sample(k, x, x[1] * 2.0, commands, x[2] * 3.0, np.full(n, k), tgt_pos, -tgt_pos)
        values[k] = (x, tgt_pos)
    recorder.hold_after(ended_at)
    for j in range(ended_at + 1, n_steps):      # targets sail on after every run has ended
        tgt_pos = np.full((n, m, 2), float(j))
        recorder.targets(j, tgt_pos, tgt_pos)
        values[j] = (None, tgt_pos)
    return recorder, values


def test_the_trajectory_is_run_major_and_c_contiguous_with_every_sample_in_place():
    from types import SimpleNamespace

    n, m, n_steps, ended = 2, 3, 5, 2
    recorder, values = _record(n, m, n_steps, ended)
    batch = SimpleNamespace(scenarios=(), obstacles=SimpleNamespace(present=np.ones((n, m), dtype=bool)))
    traj = recorder.trajectory(batch, np.arange(n_steps) * 0.1, np.full(n, np.nan))
    for name in ("own_north_nm", "own_east_nm", "rudder_deg", "cross_track_nm", "mode", "leg_index",
                 "speed_cmd_kn", "psi_tk_deg"):
        series = getattr(traj, name)
        assert series.shape == (n, n_steps) and series.flags.c_contiguous, name
    for name in ("target_north_nm", "target_east_nm", "target_course_deg", "target_speed_kn"):
        series = getattr(traj, name)
        assert series.shape == (n, m, n_steps) and series.flags.c_contiguous, name
    x_last = values[ended][0]
    for k in range(n_steps):
        x = values[min(k, ended)][0]          # own ships frozen after the last run ended
        np.testing.assert_array_equal(traj.own_north_nm[:, k], x[0])
        np.testing.assert_array_equal(traj.own_east_nm[:, k], x[1])
        np.testing.assert_array_equal(traj.cross_track_nm[:, k], x[2] * 3.0)
        np.testing.assert_array_equal(traj.leg_index[:, k], min(k, ended))
        np.testing.assert_array_equal(traj.target_north_nm[:, :, k], values[k][1][..., 0])
        np.testing.assert_array_equal(traj.target_east_nm[:, :, k], values[k][1][..., 1])
        expected_mode = GuidanceMode.TRACK_KEEPING if k <= ended else GuidanceMode.FINISHED
        assert (traj.mode[:, k] == expected_mode).all()
    np.testing.assert_array_equal(traj.own_north_nm[:, -1], x_last[0])
