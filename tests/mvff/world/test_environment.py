"""Current and wind drift: interpolation, the simulator's ground track, and the oracles'
ground velocity."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from harness.trajectory_geometry import own_start_course_speed, own_velocity_kn
from harness.pipeline import HarnessContext, classify_targets, evaluate_batch
from harness.encounters import ClassificationConfig
from mvff.scenario import NavigatorKind
from mvff.scenario_io import load_scenario, scenario_from_dict
from mvff.sim import SimContext, simulate
from mvff.world import World, build_world
from mvff.world.environment import build_environment, drift_kn

ROOT = Path(__file__).resolve().parents[3]
CROSS_CURRENT = ROOT / "scenarios" / "environment" / "cross-current.toml"


def _scenario(environment=None, *, heading_deg=0.0, speed_kn=15.0, goal_north_nm=10.0, obstacles=(), sid="env"):
    data = {"id": sid, "duration_min": 60.0, "dt_min": 0.1,
            "own_ship": {"north_nm": 0.0, "east_nm": 0.0, "heading_deg": heading_deg, "speed_kn": speed_kn,
                         "waypoints": [{"north_nm": 0.0, "east_nm": 0.0}, {"north_nm": goal_north_nm, "east_nm": 0.0}]},
            "obstacles": list(obstacles)}
    if environment is not None:
        data["environment"] = environment
    return scenario_from_dict(data)


def test_constant_and_interpolated_flows() -> None:
    tide = {"breakpoints": [{"t_min": 10.0, "set_deg": 0.0, "drift_kn": 2.0},
                            {"t_min": 30.0, "set_deg": 180.0, "drift_kn": 2.0}]}
    env = build_environment([_scenario({"current": {"set_deg": 90.0, "drift_kn": 3.0}}),
                             _scenario({"current": tide, "wind_drift": {"set_deg": 270.0, "drift_kn": 0.6}}),
                             _scenario()])
    kn = lambda t: env.drift_nm_per_min(t) * 60.0   # noqa: E731
    np.testing.assert_allclose(kn(0.0), [[0.0, 3.0], [2.0, -0.6], [0.0, 0.0]], atol=1e-12)
    # Components are interpolated: halfway through the reversal is slack water.
    np.testing.assert_allclose(kn(20.0)[1], [0.0, -0.6], atol=1e-12)
    np.testing.assert_allclose(kn(25.0)[1], [-1.0, -0.6], atol=1e-12)
    np.testing.assert_allclose(kn(99.0)[1], [-2.0, -0.6], atol=1e-12)   # held after the last
    n, _ = drift_kn([_scenario({"current": tide})], np.array([0.0, 20.0, 40.0]))
    np.testing.assert_allclose(n[0], [2.0, 0.0, -2.0], atol=1e-12)


def test_still_water_is_the_still_world() -> None:
    assert build_world([_scenario()], 0.1) == World.still()
    vel = np.ones((1, 2))
    assert World.still().over_ground(0.0, vel) is vel


def test_a_zero_current_changes_nothing() -> None:
    still = _scenario(sid="still")
    zero = _scenario({"current": {"set_deg": 45.0, "drift_kn": 0.0}}, sid="zero")
    tr = simulate([still, zero], SimContext.default())
    assert np.array_equal(tr.own_north_nm[0], tr.own_north_nm[1])
    assert np.array_equal(tr.own_east_nm[0], tr.own_east_nm[1])


def test_a_following_current_adds_to_the_speed_over_ground() -> None:
    tr = simulate([_scenario({"current": {"set_deg": 0.0, "drift_kn": 3.0}}), _scenario(sid="still")],
                  SimContext.default())
    # 9.5 nm to the acceptance circle at 18 kn over ground, against 15 kn through the water.
    assert tr.goal_time_min[0] == pytest.approx(9.5 / 18.0 * 60.0, abs=0.15)
    assert tr.goal_time_min[1] == pytest.approx(9.5 / 15.0 * 60.0, abs=0.15)
    assert tr.own_surge_kn[0, 100] == pytest.approx(15.0, abs=1e-6)        # through the water
    vn, ve = own_velocity_kn(tr)
    assert (vn[0, 100], ve[0, 100]) == pytest.approx((18.0, 0.0), abs=1e-6)   # over ground
    assert (vn[1, 100], ve[1, 100]) == pytest.approx((15.0, 0.0), abs=1e-6)


@pytest.mark.parametrize("navigator", [NavigatorKind.MVFF, NavigatorKind.SBMPC])
def test_a_cross_current_sets_the_ship_off_its_track_and_it_still_reaches_its_goal(navigator) -> None:
    scenario = load_scenario(CROSS_CURRENT).with_navigator(navigator)
    still = scenario.model_copy(update={"environment": None, "id": "still"})
    tr = simulate([scenario, still], SimContext.default())
    active = tr.active()
    xte = np.where(active, tr.cross_track_nm, 0.0)
    # Set east = to starboard of a northbound leg (+ cross-track), by more than 0.3 nm.
    assert xte[0].max() > 0.3 and xte[0].min() > -0.1
    assert np.abs(xte[1]).max() < 1e-9
    # Track keeping steers up into the current (port of the leg) while it runs...
    assert 340.0 < tr.own_heading_deg[0, 150] < 359.0
    assert bool(tr.goal_reached[0]) and bool(tr.goal_reached[1])
    # ... and the oracles' ground velocity carries the set.
    _, ve = own_velocity_kn(tr)
    assert ve[0, 50] == pytest.approx(2.0 + 15.0 * np.sin(np.radians(tr.own_heading_deg[0, 50])), abs=0.05)


def test_the_cross_current_scenario_passes_its_voyage_oracles() -> None:
    result = evaluate_batch([load_scenario(CROSS_CURRENT)], HarnessContext.default())
    summary = result.summary(0)
    assert summary["goal_reached"] and summary["passed"]
    assert result.metrics.per_run["max_cross_track_nm"][0] > 0.3
    goal = next(o for o in summary["oracles"] if o["name"] == "goal-reached")
    assert goal["passed"]


def test_encounters_are_classified_on_the_velocity_over_ground() -> None:
    # Heading 000 at 10 kn through the water with a 10 kn current setting 090: course over
    # ground 045 at 14.1 kn. A target dead ahead on the ground track, coming the other way,
    # is head-on over ground; by the heading it would be a crossing from starboard.
    target = {"id": "t", "kind": "moving", "north_nm": 4.0, "east_nm": 4.0, "course_deg": 225.0, "speed_kn": 12.0}
    drifting = _scenario({"current": {"set_deg": 90.0, "drift_kn": 10.0}}, speed_kn=10.0, obstacles=[target])
    still = _scenario(speed_kn=10.0, obstacles=[target], sid="still")
    tr = simulate([drifting, still], SimContext.default())
    course, speed = own_start_course_speed(tr)
    assert (course[0], speed[0]) == pytest.approx((45.0, np.hypot(10.0, 10.0)))
    assert (course[1], speed[1]) == (0.0, 10.0)
    types = classify_targets(tr, ClassificationConfig())
    assert types[0, 0] == "head-on"
    assert types[1, 0] != "head-on"
