"""The optional realism fields of a scenario: ship size, environment (and sensors): validated
with clear errors, in `mvff schema`, and absent from the content hash when not given."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from mvff.errors import InputError
from mvff.scenario_io import load_scenario, scenario_from_dict, scenario_json_schema

ROOT = Path(__file__).resolve().parents[2]


def _base(**extra) -> dict:
    own = {"north_nm": 0.0, "east_nm": 0.0, "heading_deg": 0.0, "speed_kn": 12.0,
           "waypoints": [{"north_nm": 0.0, "east_nm": 0.0}, {"north_nm": 5.0, "east_nm": 0.0}]}
    own.update(extra.pop("own", {}))
    return {"id": "realism", "duration_min": 30.0, "own_ship": own, **extra}


def _error(data: dict) -> str:
    with pytest.raises(InputError) as info:
        scenario_from_dict(data, "s.toml")
    return str(info.value)


def test_ship_size_is_read() -> None:
    s = scenario_from_dict(_base(own={"length_m": 120.0, "beam_m": 20.0},
                                 obstacles=[{"id": "a", "kind": "static", "north_nm": 1.0, "east_nm": 1.0,
                                             "length_m": 50.0, "beam_m": 10.0}]))
    assert (s.own_ship.length_m, s.own_ship.beam_m, s.obstacles[0].length_m) == (120.0, 20.0, 50.0)


@pytest.mark.parametrize("own, fields", [
    ({"length_m": 120.0}, ["length_m", "beam_m"]),
    ({"length_m": 20.0, "beam_m": 30.0}, ["beam_m"]),
    ({"length_m": -5.0, "beam_m": 1.0}, ["own_ship.length_m"]),
    ({"length_m": 900.0, "beam_m": 1.0}, ["own_ship.length_m"]),
    ({"length_m": "120", "beam_m": 20.0}, ["own_ship.length_m"]),
    ({"lenght_m": 120.0}, ["own_ship.lenght_m"]),
])
def test_bad_ship_sizes_are_errors_naming_the_field(own, fields) -> None:
    text = _error(_base(own=own))
    assert "s.toml" in text and all(f in text for f in fields)


def test_a_constant_current_and_a_time_varying_wind_drift_are_read() -> None:
    s = scenario_from_dict(_base(environment={
        "current": {"set_deg": 90.0, "drift_kn": 2.0},
        "wind_drift": {"breakpoints": [{"t_min": 0.0, "set_deg": 180.0, "drift_kn": 0.0},
                                       {"t_min": 10.0, "set_deg": 180.0, "drift_kn": 0.5}]}}))
    assert s.environment.current.drift_kn == 2.0 and len(s.environment.wind_drift.breakpoints) == 2


@pytest.mark.parametrize("env, fields", [
    ({"current": {"set_deg": 90.0}}, ["set_deg", "drift_kn"]),
    ({"current": {"set_deg": 90.0, "drift_kn": 1.0, "breakpoints": [{"t_min": 0.0, "set_deg": 0.0, "drift_kn": 1.0}]}},
     ["breakpoints"]),
    ({"current": {"set_deg": 90.0, "drift_kn": 40.0}}, ["environment.current.drift_kn"]),
    ({"wind_drift": {"set_deg": 90.0, "drift_kn": 9.0}}, ["environment.wind_drift.drift_kn"]),
    ({"current": {"set_deg": 360.0, "drift_kn": 1.0}}, ["environment.current.set_deg"]),
    ({"current": {"breakpoints": [{"t_min": 5.0, "set_deg": 0.0, "drift_kn": 1.0},
                                  {"t_min": 5.0, "set_deg": 0.0, "drift_kn": 2.0}]}}, ["t_min"]),
    ({"curent": {"set_deg": 90.0, "drift_kn": 1.0}}, ["environment.curent"]),
])
def test_bad_environments_are_errors_naming_the_field(env, fields) -> None:
    text = _error(_base(environment=env))
    assert "s.toml" in text and all(f in text for f in fields), text


def test_absent_fields_leave_the_canonical_json_and_hash_as_before() -> None:
    s = load_scenario(ROOT / "scenarios" / "paper" / "paper-c-fig23.toml")
    data = json.loads(s.canonical_json())
    assert "environment" not in data and "length_m" not in data["own_ship"]
    assert all("length_m" not in o and "beam_m" not in o for o in data["obstacles"])
    sized = s.model_copy(update={"own_ship": s.own_ship.model_copy(update={"length_m": 100.0, "beam_m": 16.0})})
    assert json.loads(sized.canonical_json())["own_ship"]["length_m"] == 100.0
    assert sized.content_hash() != s.content_hash()


def test_the_schema_shows_the_new_fields() -> None:
    text = json.dumps(scenario_json_schema())
    for name in ("length_m", "beam_m", "environment", "CurrentSpec", "WindDriftSpec", "breakpoints"):
        assert name in text, name


def test_sensors_are_read_with_defaults() -> None:
    s = scenario_from_dict(_base(sensors={"position_sigma_nm": 0.02, "update_interval_s": 10.0}))
    assert s.sensors.position_sigma_nm == 0.02 and s.sensors.latency_s == 0.0
    assert s.sensors.detection_range_nm is None


@pytest.mark.parametrize("sensors, field", [
    ({"position_sigma_nm": -0.1}, "sensors.position_sigma_nm"),
    ({"update_interval_s": 0.0}, "sensors.update_interval_s"),
    ({"dropout_probability": 1.0}, "sensors.dropout_probability"),
    ({"latency_s": "5"}, "sensors.latency_s"),
    ({"detection_range_nm": 0.0}, "sensors.detection_range_nm"),
    ({"noise": 1.0}, "sensors.noise"),
])
def test_bad_sensors_are_errors_naming_the_field(sensors, field) -> None:
    assert field in _error(_base(sensors=sensors))


def test_the_schema_shows_the_sensors() -> None:
    text = json.dumps(scenario_json_schema())
    for name in ("SensorSpec", "update_interval_s", "latency_s", "dropout_probability", "detection_range_nm"):
        assert name in text, name
