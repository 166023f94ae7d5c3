"""mvff.scenario: obstacles that navigate (a navigator spec, with optional model and controller)."""

import pytest

from mvff.errors import InputError
from mvff.scenario import OWN_SHIP_ID
from mvff.scenario_io import scenario_from_dict


def _data(**obstacle):
    ob = {"id": "b", "kind": "moving", "north_nm": 8.0, "east_nm": 0.0, "course_deg": 180.0, "speed_kn": 12.0}
    ob.update(obstacle)
    return {"id": "s", "duration_min": 40.0,
            "own_ship": {"north_nm": 0.0, "east_nm": 0.0, "heading_deg": 0.0, "speed_kn": 15.0,
                         "waypoints": [{"north_nm": 0.0, "east_nm": 0.0}, {"north_nm": 10.0, "east_nm": 0.0}]},
            "obstacles": [ob]}


def _error(data) -> str:
    with pytest.raises(InputError) as err:
        scenario_from_dict(data, "case.toml")
    return str(err.value)


def test_a_navigating_obstacle_takes_a_validated_navigator_spec():
    scenario = scenario_from_dict(_data(navigator={"kind": "sbmpc", "params": {}}))
    assert scenario.obstacles[0].navigator.kind == "sbmpc"
    assert "navigator" in _error(_data(navigator={"kind": "no-such-navigator"}))
    assert "speed" in _error(_data(navigator={"kind": "mvff", "speedd": 1}))


def test_only_moving_obstacles_with_a_speed_navigate():
    static = {"kind": "static", "course_deg": None, "speed_kn": None, "navigator": {"kind": "mvff"}}
    assert "only a moving obstacle can navigate" in _error(_data(**static))
    assert "service speed above 0 kn" in _error(_data(speed_kn=0.0, navigator={"kind": "mvff"}))


def test_model_and_controller_need_a_navigator_and_own_ships_inner_steps():
    assert "belong to a navigating obstacle" in _error(_data(model={"a_per_min": 1.0}))
    message = _error(_data(navigator={"kind": "mvff"}, controller={"inner_steps": 5}))
    assert "inner_steps must be own ship's (10), got 5" in message


def test_own_ships_target_id_is_reserved_when_targets_navigate():
    assert OWN_SHIP_ID in _error(_data(id=OWN_SHIP_ID, navigator={"kind": "mvff"}))
    # A scripted obstacle may keep that id: no view of the scenario is ever made.
    assert scenario_from_dict(_data(id=OWN_SHIP_ID)).obstacles[0].id == OWN_SHIP_ID


def test_content_hash_of_scenarios_without_the_new_fields_is_unchanged():
    # The hash of a scripted-target scenario must not see the new optional keys.
    scenario = scenario_from_dict(_data())
    assert '"navigator":null' not in scenario.canonical_json()
    assert '"view_of"' not in scenario.canonical_json()
