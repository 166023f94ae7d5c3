"""mvff.world.obstacles: static, constant-velocity and routed target motion for a batch."""

from pathlib import Path

import numpy as np
import pytest

from mvff.scenario import ObstacleSpec
from mvff.scenario_io import load_scenario
from mvff.world.obstacles import build_obstacles

BASE = load_scenario(Path(__file__).resolve().parents[3] / "scenarios" / "paper" / "paper-b-a.toml")


def scenario_with(*obstacles: dict):
    return BASE.model_copy(update={"obstacles": [ObstacleSpec(**o) for o in obstacles]})


def test_static_obstacle_stays_put_with_zero_velocity():
    batch = build_obstacles([scenario_with({"id": "rock", "kind": "static", "north_nm": 3.0, "east_nm": -2.0})])
    for t in (0.0, 17.3, 1e4):
        pos, vel = batch.at(t)
        np.testing.assert_array_equal(pos[0, 0], [3.0, -2.0])
        np.testing.assert_array_equal(vel[0, 0], [0.0, 0.0])


def test_constant_velocity_target_moves_along_its_compass_course():
    # Course 090 at 12 kn: due east, 0.2 nm/min; course 225 at 6 kn: south-west, 0.1 nm/min.
    batch = build_obstacles([scenario_with(
        {"id": "e", "kind": "moving", "north_nm": 0.0, "east_nm": 0.0, "course_deg": 90.0, "speed_kn": 12.0},
        {"id": "sw", "kind": "moving", "north_nm": 1.0, "east_nm": 1.0, "course_deg": 225.0, "speed_kn": 6.0})])
    pos, vel = batch.at(30.0)
    np.testing.assert_allclose(pos[0, 0], [0.0, 6.0], atol=1e-12)
    np.testing.assert_allclose(vel[0, 0], [0.0, 0.2], atol=1e-12)
    s = 0.1 * 30.0 / np.sqrt(2.0)
    np.testing.assert_allclose(pos[0, 1], [1.0 - s, 1.0 - s], atol=1e-12)


def test_route_legs_use_their_own_speed_and_the_last_velocity_is_kept():
    # Leg 1: 6 nm north at 12 kn (30 min); leg 2: 4 nm east at 6 kn (40 min), then onwards east.
    batch = build_obstacles([scenario_with({"id": "r", "kind": "moving", "route": [
        {"north_nm": 0.0, "east_nm": 0.0, "speed_kn": 12.0},
        {"north_nm": 6.0, "east_nm": 0.0, "speed_kn": 6.0},
        {"north_nm": 6.0, "east_nm": 4.0}]})])
    expected = {0.0: ([0.0, 0.0], [0.2, 0.0]), 15.0: ([3.0, 0.0], [0.2, 0.0]),
                30.0: ([6.0, 0.0], [0.0, 0.1]), 50.0: ([6.0, 2.0], [0.0, 0.1]),
                70.0: ([6.0, 4.0], [0.0, 0.1]), 90.0: ([6.0, 6.0], [0.0, 0.1])}
    for t, (p, v) in expected.items():
        pos, vel = batch.at(t)
        np.testing.assert_allclose(pos[0, 0], p, atol=1e-12, err_msg=f"t = {t} min")
        np.testing.assert_allclose(vel[0, 0], v, atol=1e-12, err_msg=f"t = {t} min")


def test_route_speed_falls_back_to_the_obstacle_speed():
    batch = build_obstacles([scenario_with({"id": "r", "kind": "moving", "speed_kn": 30.0, "route": [
        {"north_nm": 0.0, "east_nm": 0.0}, {"north_nm": 0.0, "east_nm": -5.0}]})])
    pos, _ = batch.at(4.0)
    np.testing.assert_allclose(pos[0, 0], [0.0, -2.0], atol=1e-12)       # 0.5 nm/min west


def test_a_zero_speed_leg_holds_the_target_forever():
    batch = build_obstacles([scenario_with({"id": "r", "kind": "moving", "route": [
        {"north_nm": 1.0, "east_nm": 1.0, "speed_kn": 0.0}, {"north_nm": 5.0, "east_nm": 1.0, "speed_kn": 10.0},
        {"north_nm": 9.0, "east_nm": 1.0}]})])
    pos, vel = batch.at(1e3)
    np.testing.assert_array_equal(pos[0, 0], [1.0, 1.0])
    np.testing.assert_array_equal(vel[0, 0], [0.0, 0.0])


def test_batches_pad_missing_obstacles_and_legs():
    one = scenario_with({"id": "a", "kind": "static", "north_nm": 0.0, "east_nm": 0.0})
    two = scenario_with({"id": "a", "kind": "moving", "north_nm": 0.0, "east_nm": 0.0, "course_deg": 0.0,
                         "speed_kn": 6.0},
                        {"id": "b", "kind": "moving", "route": [
                            {"north_nm": 0.0, "east_nm": 0.0, "speed_kn": 6.0},
                            {"north_nm": 1.0, "east_nm": 0.0, "speed_kn": 6.0}, {"north_nm": 1.0, "east_nm": 1.0}]})
    batch = build_obstacles([one, two])
    assert batch.present.tolist() == [[True, False], [True, True]]
    assert batch.leg_t0_min.shape == (2, 2, 2)
    # The padded single-leg obstacle keeps its first leg for ever (padding legs start at inf).
    pos, _ = batch.at(100.0)
    np.testing.assert_allclose(pos[1, 0], [10.0, 0.0])
    assert batch.leg_t0_min[1, 1, 1] == pytest.approx(10.0)                  # 1 nm at 0.1 nm/min


def test_single_leg_batches_skip_the_leg_lookup_with_the_same_bits():
    """A batch whose targets have one leg each (all constant-velocity or static) takes a short
    path in `at`; padded with a never-reached second leg it takes the general one: same bits,
    for one time and for one time per slot (the sensor model's report times)."""
    from dataclasses import replace

    batch = build_obstacles([scenario_with(
        {"id": "e", "kind": "moving", "north_nm": 0.3, "east_nm": -1.7, "course_deg": 33.3, "speed_kn": 11.7},
        {"id": "rock", "kind": "static", "north_nm": 3.0, "east_nm": -2.0},
        {"id": "sw", "kind": "moving", "north_nm": 1.0, "east_nm": 1.0, "course_deg": 225.0, "speed_kn": 6.1})])
    assert batch.leg_t0_min.shape[-1] == 1
    pad = lambda a, value: np.concatenate([a, np.full_like(a[..., :1], value)], axis=-1)  # noqa: E731
    general = replace(batch, leg_t0_min=pad(batch.leg_t0_min, np.inf),
                      leg_pos0=np.concatenate([batch.leg_pos0, batch.leg_pos0 * 0.0], axis=-2),
                      leg_vel=np.concatenate([batch.leg_vel, batch.leg_vel * 0.0], axis=-2))
    for t in (0.0, 0.1, 17.3, 1e4, np.array([[0.0, 3.7, 41.9]])):
        for short, long in zip(batch.at(t), general.at(t)):
            assert short.tobytes() == long.tobytes()
    pos, vel = batch.at(5.0)
    vel[...] = 99.0                 # callers (the coupled traffic) write into what they get
    assert not (batch.leg_vel == 99.0).any()
