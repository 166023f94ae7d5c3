"""mvff.sim.traffic: targets that navigate are batch rows, stepped like own ship and coupled."""

from pathlib import Path

import numpy as np
import pytest

from mvff.scenario import ObstacleSpec, OWN_SHIP_ID
from mvff.scenario_io import load_scenario, scenario_from_dict
from mvff.sim import SimContext, simulate
from mvff.world.obstacles import build_obstacles
from mvff.sim.simulator import build_batch
from mvff.sim.traffic import GOAL_MARGIN_MIN, TargetMotion, expand, ship_view, view_id, with_ship_navigator

ROOT = Path(__file__).resolve().parents[3]
HEAD_ON = load_scenario(ROOT / "scenarios" / "traffic" / "head-on-mvff-both.toml")


@pytest.fixture(scope="module")
def head_on():
    return simulate([HEAD_ON], SimContext.default())


def _crossing(**target):
    ob = {"id": "B", "kind": "moving", "north_nm": 6.0, "east_nm": 6.0, "course_deg": 270.0, "speed_kn": 12.0}
    ob.update(target)
    return scenario_from_dict({
        "id": "cross", "duration_min": 50.0,
        "own_ship": {"north_nm": 0.0, "east_nm": 0.0, "heading_deg": 0.0, "speed_kn": 15.0,
                     "waypoints": [{"north_nm": 0.0, "east_nm": 0.0}, {"north_nm": 12.0, "east_nm": 0.0}]},
        "obstacles": [ob, {"id": "rock", "kind": "static", "north_nm": 20.0, "east_nm": 20.0}]})


def test_a_navigating_target_is_a_row_whose_scenario_is_seen_from_it(head_on):
    own, other = head_on.scenarios
    assert other.id == "traffic-head-on-mvff-both.other"
    assert (other.view_of.scenario_id, other.view_of.ship_id) == (HEAD_ON.id, "other")
    assert other.own_ship.navigator.kind == "mvff"
    assert (other.own_ship.north_nm, other.own_ship.heading_deg, other.own_ship.speed_kn) == (16.0, 180.0, 15.0)
    assert [o.id for o in other.obstacles] == [OWN_SHIP_ID]
    assert other.obstacles[0].navigator == own.own_ship.navigator


def test_each_ship_sees_the_other_ships_true_track_while_both_run(head_on):
    both = head_on.active()[0] & head_on.active()[1]
    assert both.sum() > 100
    for a, b in ((0, 1), (1, 0)):
        np.testing.assert_array_equal(head_on.target_north_nm[a, 0, both], head_on.own_north_nm[b, both])
        np.testing.assert_array_equal(head_on.target_east_nm[a, 0, both], head_on.own_east_nm[b, both])


def test_both_mvff_ships_turn_to_starboard_and_pass_port_to_port(head_on):
    # Rule 14: own ship (northbound) passes east of the line, the other (southbound) west of it.
    d = head_on.target_distance_nm()[0, 0]
    k = int(np.nanargmin(d))
    assert head_on.own_east_nm[0, k] > 0.2 and head_on.own_east_nm[1, k] < -0.2
    assert d[k] > 0.5
    assert head_on.goal_reached.all()


def test_a_batch_of_n_equals_n_batches_of_one(head_on):
    other = load_scenario(ROOT / "scenarios" / "environment" / "cross-current.toml")
    big = simulate([other, HEAD_ON, _crossing(navigator={"kind": "vff"})], SimContext.default())
    ids = [s.id for s in big.scenarios]
    assert ids == ["env-cross-current", HEAD_ON.id, "cross", f"{HEAD_ON.id}.other", "cross.b"]
    t = head_on.n_steps
    for row, alone in ((1, 0), (3, 1)):
        np.testing.assert_array_equal(big.own_north_nm[row, :t], head_on.own_north_nm[alone])
        np.testing.assert_array_equal(big.target_east_nm[row, :1, :t], head_on.target_east_nm[alone])


def test_coupling_points_each_slot_at_its_ships_row():
    traffic = expand([_crossing(navigator={"kind": "mvff"}), HEAD_ON])
    assert traffic.parent.tolist() == [-1, -1, 0, 1]
    assert traffic.ship_id == (None, None, "B", "other")
    # cross: slot 0 (B) is row 2, the rock is scripted; its view: own ship is row 0, rock scripted.
    assert traffic.coupled.tolist() == [[2, -1], [3, -1], [0, -1], [1, -1]]
    assert traffic.row_of(0, "B") == 2 and traffic.row_of(1, None) == 1 and traffic.views_of(0) == [2]


def test_a_target_without_route_heads_for_its_course_goal():
    view = ship_view(_crossing(navigator={"kind": "mvff"}), 0)
    wp = view.own_ship.waypoints
    run_nm = 12.0 / 60.0 * (50.0 - GOAL_MARGIN_MIN)
    assert (wp[0].north_nm, wp[0].east_nm) == (6.0, 6.0)
    assert wp[1].north_nm == pytest.approx(6.0) and wp[1].east_nm == pytest.approx(6.0 - run_nm)
    assert view.own_ship.controller.inner_steps == 10 and view.id == "cross.b"


def test_view_ids_are_slugs_unique_within_a_scenario():
    assert view_id("s", "Tanker A/1") == "s.tanker-a-1"
    assert view_id("s", "x", {"s.x"}) == "s.x-2"
    assert len(view_id("a" * 128, "ship")) == 128


def test_a_view_given_as_a_scenario_runs_with_its_own_ship_target_navigating():
    view = ship_view(_crossing(navigator={"kind": "mvff"}), 0)
    traffic = expand([view])
    again = traffic.rows[1]
    assert again.view_of.scenario_id == "cross.b" and again.view_of.ship_id == OWN_SHIP_ID
    # The view's own ship (B) is the target of the view of the view, under its own id.
    assert again.obstacles[0].id == "B" and traffic.coupled[1, 0] == 0


def test_with_ship_navigator_swaps_one_targets_navigator():
    scenario = with_ship_navigator(_crossing(navigator={"kind": "sbmpc", "params": {}}), "B", "track-keeping")
    assert scenario.obstacles[0].navigator.kind == "track-keeping"
    with pytest.raises(ValueError, match="does not navigate"):
        with_ship_navigator(scenario, "rock", "mvff")


def test_a_ship_that_has_ended_sails_on_at_its_last_velocity(head_on):
    # The other ship reaches its goal; own ship, still running, sees it sail on from there.
    scenario = HEAD_ON.model_copy(update={"duration_min": 80.0})
    short = scenario.model_copy(update={"obstacles": [scenario.obstacles[0].model_copy(update={"route": [
        scenario.obstacles[0].route[0].model_copy(), scenario.obstacles[0].route[1].model_copy(update={"north_nm": 4.0})]})]})
    traj = simulate([short], SimContext.default())
    end = int(np.flatnonzero(traj.active()[1])[-1])
    assert end < int(np.flatnonzero(traj.active()[0])[-1]) - 5
    step = traj.target_north_nm[0, 0, end + 1:end + 5] - traj.target_north_nm[0, 0, end:end + 4]
    last = traj.own_north_nm[1, end] - traj.own_north_nm[1, end - 1]
    np.testing.assert_allclose(step, last, atol=2e-3)
    assert traj.own_north_nm[1, end + 3] == traj.own_north_nm[1, end]   # its own row stays frozen


def test_target_motion_interpolates_report_times_between_recorded_steps():
    scenario = _crossing(navigator={"kind": "mvff"})
    traffic = expand([scenario])
    motion = TargetMotion(build_obstacles(list(traffic.rows)), traffic.coupled, 0.5, 4)
    ended = np.zeros(2, dtype=bool)
    for k in range(3):
        pos = np.array([[k * 1.0, 0.0], [10.0, 10.0 - 2.0 * k]])
        motion.update(k, pos, np.array([[2.0, 0.0], [0.0, -4.0]]), ended)
    pos, vel = motion.at(np.full((2, 2), 0.75))        # between steps 1 and 2
    np.testing.assert_allclose(pos[0, 0], [10.0, 7.0])   # row 0 sees B (row 1)
    np.testing.assert_allclose(pos[1, 0], [1.5, 0.0])    # row 1 sees own ship (row 0)
    np.testing.assert_array_equal(pos[0, 1], [20.0, 20.0])   # the rock stays scripted
    pos_now, _ = motion.at(1.0)
    np.testing.assert_allclose(pos_now[0, 0], [10.0, 6.0])


def test_sensor_noise_on_navigating_targets_is_deterministic_for_any_batch():
    noisy = _crossing(navigator={"kind": "mvff"}).model_copy(update={"sensors": scenario_from_dict({
        "id": "x", "duration_min": 1.0, "sensors": {"position_sigma_nm": 0.05, "update_interval_s": 10.0,
                                                     "latency_s": 5.0, "dropout_probability": 0.1},
        "own_ship": {"north_nm": 0, "east_nm": 0, "heading_deg": 0, "speed_kn": 10,
                     "waypoints": [{"north_nm": 0, "east_nm": 0}]}}).sensors})
    ctx = SimContext.default()
    alone = simulate([noisy], ctx)
    together = simulate([HEAD_ON, noisy], ctx)
    rows = [i for i, s in enumerate(together.scenarios) if s.id.startswith("cross")]
    t = alone.n_steps
    for row, k in zip(rows, (0, 1)):
        np.testing.assert_array_equal(together.own_east_nm[row, :t], alone.own_east_nm[k])
    quiet = simulate([_crossing(navigator={"kind": "mvff"})], ctx)
    assert not np.array_equal(quiet.own_east_nm, alone.own_east_nm)   # the noise reaches the navigators


def test_an_explicit_rule_stack_refuses_navigating_targets():
    from mvff.fuzzy.rulebase import load_rule_base

    ctx = SimContext(rules=load_rule_base(), rule_stack=load_rule_base())
    with pytest.raises(ValueError, match="do not navigate"):
        simulate([HEAD_ON], ctx)


def test_scripted_obstacles_build_the_batch_exactly_as_before():
    scripted = _crossing()
    batch = build_batch([scripted])
    assert batch.traffic.rows == (scripted,) and (batch.traffic.coupled == -1).all()
    assert ObstacleSpec.model_fields["navigator"].default is None
