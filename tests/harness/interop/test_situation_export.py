"""Exporting to trafficgen: a current, a wind drift or a sensor model is refused, naming the
field, unless the caller drops them on purpose; then the file's description says what was lost."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from harness.interop import load_situation, situation_to_scenario
from harness.interop.situation_export import scenario_to_situation, write_situation_json
from mvff.errors import InputError, InputErrors
from mvff.scenario import EnvironmentSpec, SensorSpec
from mvff.scenario_io import scenario_from_dict

DATA = Path(__file__).parents[2] / "data" / "trafficgen"
CURRENT = {"set_deg": 90.0, "drift_kn": 2.0}
WIND = {"breakpoints": [{"t_min": 0.0, "set_deg": 180.0, "drift_kn": 0.5},
                        {"t_min": 20.0, "set_deg": 200.0, "drift_kn": 1.0}]}
SENSORS = {"position_sigma_nm": 0.05, "latency_s": 4.0}


def _plain():
    return load_situation(DATA / "tg_head_on.json")


def _with(scenario, **fields):
    data = scenario.model_dump(mode="json", exclude_none=True)
    data.update(fields)
    return scenario_from_dict(data, "test")


@pytest.mark.parametrize(("fields", "field", "got"), [
    ({"environment": {"current": CURRENT}}, "environment.current", CURRENT),
    ({"environment": {"wind_drift": WIND}}, "environment.wind_drift", WIND),
    ({"sensors": SENSORS}, "sensors", SENSORS),
], ids=["current", "wind_drift", "sensors"])
def test_exporting_an_environment_or_sensors_is_an_error_naming_the_field(tmp_path, fields, field, got) -> None:
    scenario = _with(_plain(), **fields)
    with pytest.raises(InputError) as info:
        scenario_to_situation(scenario)
    err = info.value
    assert not isinstance(err, InputErrors)
    assert err.field == field and err.source == f"scenario {scenario.id}" and err.got == got
    assert f"field '{field}'" in str(err) and scenario.id in str(err)
    assert "drop_environment_and_sensors=True" in str(err)
    with pytest.raises(InputError):
        write_situation_json(scenario, tmp_path / "s.json")
    assert list(tmp_path.iterdir()) == []                       # nothing half-written


def test_every_refusal_is_listed_at_once() -> None:
    data = _plain().model_dump(mode="json", exclude_none=True)
    data["obstacles"][0]["navigator"] = {"kind": "sbmpc"}
    scenario = scenario_from_dict({**data, "environment": {"current": CURRENT, "wind_drift": WIND},
                                   "sensors": SENSORS}, "test")
    with pytest.raises(InputErrors) as info:
        scenario_to_situation(scenario)
    assert [e.field for e in info.value.errors] == [
        "obstacles.0.navigator", "environment.current", "environment.wind_drift", "sensors"]
    # Each opt-in lifts its own refusals only.
    with pytest.raises(InputErrors) as info:
        scenario_to_situation(scenario, scripted_targets=True)
    assert [e.field for e in info.value.errors] == ["environment.current", "environment.wind_drift", "sensors"]
    with pytest.raises(InputError) as info:
        scenario_to_situation(scenario, drop_environment_and_sensors=True)
    assert info.value.field == "obstacles.0.navigator"
    both = scenario_to_situation(scenario, scripted_targets=True, drop_environment_and_sensors=True)
    assert "(sbmpc)" in both["description"] and "environment.current" in both["description"]


def test_dropping_them_writes_the_plain_situation_and_states_the_loss(tmp_path) -> None:
    plain = _plain()
    scenario = _with(plain, description="A head-on test.", environment={"current": CURRENT, "wind_drift": WIND},
                     sensors=SENSORS)
    data = scenario_to_situation(scenario, drop_environment_and_sensors=True)
    expected = scenario_to_situation(plain)
    assert {k: v for k, v in data.items() if k != "description"} == {
        k: v for k, v in expected.items() if k != "description"}
    description = data["description"]
    assert description.startswith("A head-on test. Exported by mvff without what trafficgen has no field for")
    assert "reads back with no current and no wind drift and perfect sensing" in description
    assert f"environment.current {json.dumps(CURRENT, sort_keys=True)}" in description
    assert f"environment.wind_drift {json.dumps(WIND, sort_keys=True)}" in description
    assert f"sensors {json.dumps(SENSORS, sort_keys=True)}" in description
    out = write_situation_json(scenario, tmp_path / "s.json", drop_environment_and_sensors=True)
    assert json.loads(out.read_text()) == data
    back = situation_to_scenario(data, "exported")
    assert back.environment is None and back.sensors is None
    assert back.description == description


@pytest.mark.parametrize("fields", [{}, {"environment": {}}, {"sensors": {}}],
                         ids=["none", "empty-environment", "default-sensors"])
def test_the_default_environment_and_sensors_export_as_before(fields) -> None:
    """No environment, an empty one and the default sensor model (perfect sensing) lose nothing:
    no error, no note, the same file as the plain scenario's."""
    plain = _plain()
    scenario = _with(plain, **fields)
    assert scenario.environment in (None, EnvironmentSpec()) and scenario.sensors in (None, SensorSpec())
    assert scenario_to_situation(scenario) == scenario_to_situation(plain)
    assert scenario_to_situation(plain)["description"] == plain.description


# --- own ship's route ---------------------------------------------------------------------------

def _routed(east_nm: float, north_nm: float = 0.0):
    """Own ship starting at (north_nm, east_nm) on an mvff route (0, 0) -> (6, 0) -> (9, 4)."""
    data = _plain().model_dump(mode="json", exclude_none=True)
    data["own_ship"].update(north_nm=north_nm, east_nm=east_nm, waypoints=[
        {"north_nm": 0.0, "east_nm": 0.0}, {"north_nm": 6.0, "east_nm": 0.0}, {"north_nm": 9.0, "east_nm": 4.0}])
    return scenario_from_dict(data, "test")


def _route_ne(situation):
    back = situation_to_scenario(situation, "exported")
    return [(w.north_nm, w.east_nm) for w in back.own_ship.waypoints]


def test_a_start_on_the_first_leg_exports_the_route_from_the_start() -> None:
    """The route's first waypoint is the start of its first leg; a ship starting 2 nm along that
    leg sails from there to waypoint 2, and so does the file's route."""
    scenario = _routed(east_nm=0.0, north_nm=2.0)
    data = scenario_to_situation(scenario)
    assert len(data["ownShip"]["waypoints"]) == 3                     # start, waypoint 2, waypoint 3
    # Read back about its start as the new origin (the east offset moves by the meridians'
    # convergence between the two origins, 0.004 nm here).
    route = _route_ne(data)
    assert route[0] == (0.0, 0.0)
    assert np.allclose(route[1:], [(4.0, 0.0), (7.0, 4.0)], atol=0.01)


@pytest.mark.parametrize("east_nm", [1.0, -0.5], ids=["beside-the-leg", "port-of-it"])
def test_a_start_off_the_first_leg_is_an_error_naming_the_route(tmp_path, east_nm) -> None:
    """mvff's ship joins the first leg's line; a trafficgen route from the start through
    waypoint 1 would sail somewhere else, so the export refuses, naming the field."""
    scenario = _routed(east_nm=east_nm)
    with pytest.raises(InputError) as info:
        scenario_to_situation(scenario)
    assert info.value.field == "own_ship.waypoints" and info.value.source == f"scenario {scenario.id}"
    assert f"{abs(east_nm):.3f} nm off it" in str(info.value)
    assert "make the start the first waypoint" in str(info.value)
    with pytest.raises(InputError):
        write_situation_json(scenario, tmp_path / "s.json")
    assert list(tmp_path.iterdir()) == []


def test_a_situation_route_reads_back_as_the_same_route() -> None:
    """trafficgen's three-waypoint own route: imported with its start as waypoint 1, exported
    back to the same three positions."""
    raw = json.loads((DATA / "tg_two_targets_route.json").read_text())
    scenario = load_situation(DATA / "tg_two_targets_route.json")
    exported = scenario_to_situation(scenario)["ownShip"]["waypoints"]
    assert len(exported) == len(raw["ownShip"]["waypoints"]) == 3
    for a, b in zip(exported, raw["ownShip"]["waypoints"], strict=True):
        assert (a["position"]["lat"], a["position"]["lon"]) == pytest.approx(
            (b["position"]["lat"], b["position"]["lon"]), abs=1e-9)
