from pathlib import Path

import pytest

from mvff.errors import InputError
from mvff.scenario_io import load_scenario, scenario_to_toml

PAPER = Path(__file__).resolve().parents[2] / "scenarios" / "paper"

VALID = """
id = "t-1"
duration_min = 60.0
[own_ship]
north_nm = 0.0
east_nm = 0.0
heading_deg = 90.0
speed_kn = 15.0
waypoints = [{ north_nm = 0.0, east_nm = 10.0 }]
[[obstacles]]
id = "a"
kind = "moving"
north_nm = 0.0
east_nm = 8.0
course_deg = 270.0
speed_kn = 8.0
"""


def write(tmp_path, text):
    path = tmp_path / "s.toml"
    path.write_text(text)
    return path


def test_valid_file_loads_with_paper_defaults(tmp_path):
    s = load_scenario(write(tmp_path, VALID))
    assert s.own_ship.controller.kp == 0.08 and s.own_ship.navigator.ca_radius_nm == 4.0
    assert s.own_ship.model.rudder_limit_deg == 35.0


@pytest.mark.parametrize("old,new,field,expected", [
    ('speed_kn = 15.0', 'speed_kn = -15.0', "own_ship.speed_kn", "greater than 0"),
    ('speed_kn = 15.0', 'speed_kn = nan', "own_ship.speed_kn", "finite"),
    ('duration_min = 60.0', 'duration_min = inf', "duration_min", "finite"),
    ('heading_deg = 90.0', 'heading_deg = "east"', "own_ship.heading_deg", "number"),
    ('heading_deg = 90.0', 'heading_deg = 360.0', "own_ship.heading_deg", "less than 360"),
    ('id = "t-1"', 'id = "Has Spaces"', "id", "pattern"),
    ('id = "t-1"\n', 'id = "t-1"\ncolour = "red"\n', "colour", "unknown field"),
    ('duration_min = 60.0\n', '', "duration_min", "required"),
    ('speed_kn = 8.0', 'speed_kn = -1.0', "obstacles.0.speed_kn", "greater than or equal to 0"),
    ('course_deg = 270.0\n', '', "obstacles.0", "course_deg and speed_kn"),
    ('north_nm = 0.0\neast_nm = 8.0', '', "obstacles.0", "without position"),
])
def test_bad_files_name_file_field_expected_and_got(tmp_path, old, new, field, expected):
    assert old in VALID
    path = write(tmp_path, VALID.replace(old, new, 1))
    with pytest.raises(InputError) as info:
        load_scenario(path)
    message = str(info.value)
    assert str(path) in message and f"'{field}" in message and expected in message


def test_mode_number_beyond_max_is_rejected(tmp_path):
    path = write(tmp_path, VALID + "[own_ship.navigator]\nmode_number = 11.0\nmode_max = 10.0\n")
    with pytest.raises(InputError, match="mode_number must lie in"):
        load_scenario(path)


def test_malformed_toml_is_an_input_error(tmp_path):
    with pytest.raises(InputError, match="valid TOML"):
        load_scenario(write(tmp_path, "id = \n"))


@pytest.mark.parametrize("path", sorted(PAPER.glob("*.toml")), ids=lambda p: p.stem)
def test_paper_files_round_trip_through_toml(path, tmp_path):
    s = load_scenario(path)
    assert s.id == path.stem
    again = write(tmp_path, scenario_to_toml(s))
    assert load_scenario(again) == s
    assert s.content_hash() == load_scenario(again).content_hash()


def _route_scenario(north_nm: float, east_nm: float):
    from mvff.scenario_io import scenario_from_dict

    return scenario_from_dict({
        "id": "route", "duration_min": 30.0,
        "own_ship": {"north_nm": north_nm, "east_nm": east_nm, "heading_deg": 0.0, "speed_kn": 12.0,
                     "waypoints": [{"north_nm": 5.0, "east_nm": 3.0}, {"north_nm": 10.0, "east_nm": 3.0}]}})


def test_start_far_before_the_first_leg_warns_that_waypoint_1_starts_the_leg():
    from mvff.start_leg import start_leg_warnings

    (warning,) = start_leg_warnings(_route_scenario(0.0, 0.0))
    assert "START of the first leg" in warning and "3.00 nm off" in warning
    assert start_leg_warnings(_route_scenario(0.0, 3.0)) == []      # on the leg's extension
    assert start_leg_warnings(_route_scenario(7.0, -5.0)) == []     # beside the leg (paper Sim A)


def test_schema_documents_the_waypoint_semantics():
    import json

    from mvff.scenario_io import scenario_json_schema

    assert "START of the first leg" in json.dumps(scenario_json_schema())
