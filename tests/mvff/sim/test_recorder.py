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


def test_the_converted_series_are_the_numpy_conversions_of_the_samples():
    """Degrees, compass degrees, knots and the targets' course and speed, run-major (N, M, steps)
    for the targets, equal numpy's conversions of what was sampled (mvff.sim._recorder_kernels)."""
    from types import SimpleNamespace

    from mvff.ships.lee2004 import PSI, SURGE, SWAY, YAW_RATE
    from mvff.units import compass_deg, nm_per_min_to_kn

    rng = np.random.default_rng(11)
    n, m, n_steps = 3, 2, 6
    recorder = Recorder(n, m, n_steps)
    samples = []
    for k in range(n_steps):
        x = rng.uniform(-9.0, 9.0, (STATE_SIZE, n))
        commands = Commands.initial(x)
        commands.psi_d[:] = rng.uniform(-9.0, 9.0, n)
        commands.speed[:] = rng.uniform(0.0, 0.3, n)
        tgt_vel = rng.normal(0.0, 0.2, (n, m, 2))
        tgt_vel[0, 0] = 0.0                                   # a stopped target: course 0
        recorder.sample(k, x, rng.uniform(-0.5, 0.5, n), commands, np.zeros(n), np.zeros(n, dtype=np.intp),
                        np.zeros((n, m, 2)), tgt_vel)
        samples.append((x.copy(), commands.psi_d.copy(), commands.speed.copy(), tgt_vel))
    delta = recorder.own["rudder"].T.copy()
    batch = SimpleNamespace(scenarios=(), obstacles=SimpleNamespace(present=np.ones((n, m), dtype=bool)))
    traj = recorder.trajectory(batch, np.arange(n_steps) * 0.1, np.full(n, np.nan))

    def own(index):
        return np.stack([s[0][index] for s in samples], axis=-1)

    vel = np.stack([s[3] for s in samples], axis=-1)          # (n, m, 2, steps)
    speed = np.hypot(vel[:, :, 0], vel[:, :, 1])
    expected = {
        "own_heading_deg": compass_deg(own(PSI)),
        "own_surge_kn": nm_per_min_to_kn(own(SURGE)),
        "own_sway_kn": nm_per_min_to_kn(own(SWAY)),
        "own_yaw_rate_deg_per_min": np.degrees(own(YAW_RATE)),
        "rudder_deg": np.degrees(delta),
        "psi_d_deg": compass_deg(np.stack([s[1] for s in samples], axis=-1)),
        "speed_cmd_kn": nm_per_min_to_kn(np.stack([s[2] for s in samples], axis=-1)),
        "target_speed_kn": nm_per_min_to_kn(speed),
        "target_course_deg": np.where(speed > 0, compass_deg(np.arctan2(vel[:, :, 1], vel[:, :, 0])), 0.0),
    }
    for name, want in expected.items():
        got = getattr(traj, name)
        assert got.shape == want.shape and got.flags.c_contiguous, name
        assert got.tobytes() == np.ascontiguousarray(want).tobytes(), name
    assert (traj.target_course_deg[0, 0] == 0.0).all() and (traj.target_course_deg[1:] != 0.0).all()
    # No navigator reported psi_tk or psi_ca: NaN, and two arrays, not one.
    assert np.isnan(traj.psi_tk_deg).all() and np.isnan(traj.psi_ca_deg).all()
    assert not np.shares_memory(traj.psi_tk_deg, traj.psi_ca_deg)
