"""Ship dimensions survive trafficgen import and export round trips; bad dimensions are errors."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest

from harness.interop import load_situation, situation_to_scenario
from harness.interop.situation_export import scenario_to_situation, write_situation_json
from mvff.errors import InputError
from mvff.scenario_io import scenario_from_dict

DATA = Path(__file__).parents[2] / "data" / "trafficgen"
FIXTURES = sorted(DATA.glob("*.json"))


def _sizes(scenario):
    return ((scenario.own_ship.length_m, scenario.own_ship.beam_m),
            [(o.id, o.length_m, o.beam_m) for o in scenario.obstacles])


def test_trafficgen_dimensions_are_imported() -> None:
    scenario = load_situation(DATA / "tg_head_on.json")
    own, targets = _sizes(scenario)
    assert own == (120.0, 20.0)
    assert targets == [("2", 150.0, 25.0)]


def test_maritime_schema_007_length_and_width_are_imported() -> None:
    scenario = load_situation(DATA / "ms007_head_on.json")
    assert (scenario.own_ship.length_m, scenario.own_ship.beam_m) == (150.0, 25.0)


@pytest.mark.parametrize("path", FIXTURES, ids=lambda p: p.name)
def test_export_then_import_gives_the_same_scenario(path: Path) -> None:
    scenario = load_situation(path)
    back = situation_to_scenario(scenario_to_situation(scenario), "exported")
    assert _sizes(back) == _sizes(scenario)
    assert back.own_ship.speed_kn == pytest.approx(scenario.own_ship.speed_kn)
    assert back.own_ship.heading_deg == pytest.approx(scenario.own_ship.heading_deg)
    for a, b in zip(back.own_ship.waypoints, scenario.own_ship.waypoints, strict=True):
        assert (a.north_nm, a.east_nm) == pytest.approx((b.north_nm, b.east_nm), abs=1e-9)
    for a, b in zip(back.obstacles, scenario.obstacles, strict=True):
        assert (a.id, a.kind, a.course_deg) == (b.id, b.kind, b.course_deg)
        assert (a.route is None) == (b.route is None)
        if a.route is not None:
            for p, q in zip(a.route, b.route, strict=True):
                assert (p.north_nm, p.east_nm) == pytest.approx((q.north_nm, q.east_nm), abs=1e-9)
                assert p.speed_kn == pytest.approx(q.speed_kn) if q.speed_kn is not None else p.speed_kn is None


def test_written_situation_reads_back(tmp_path: Path) -> None:
    scenario = load_situation(DATA / "tg_two_targets_route.json")
    out = write_situation_json(scenario, tmp_path / "s.json")
    assert _sizes(load_situation(out)) == _sizes(scenario)


def test_a_scenario_without_sizes_exports_no_dimensions() -> None:
    scenario = load_situation(DATA / "tg_head_on.json")
    bare = scenario.model_copy(update={"own_ship": scenario.own_ship.model_copy(update={"length_m": None, "beam_m": None})})
    data = scenario_to_situation(bare)
    assert "dimensions" not in data["ownShip"]["static"]
    assert situation_to_scenario(data, "x").own_ship.length_m is None


def _head_on_data() -> dict:
    return json.loads((DATA / "tg_head_on.json").read_text())


def test_length_without_width_is_an_error_naming_the_field() -> None:
    data = _head_on_data()
    del data["targetShips"][0]["static"]["dimensions"]["width"]
    with pytest.raises(InputError) as info:
        situation_to_scenario(data, "sit.json")
    assert "targetShips.0.static.dimensions.width" in str(info.value)


def test_width_above_length_is_an_error() -> None:
    data = _head_on_data()
    data["ownShip"]["static"]["dimensions"]["width"] = 500.0
    with pytest.raises(InputError) as info:
        situation_to_scenario(data, "sit.json")
    assert "ownShip.static.dimensions.width" in str(info.value)


@pytest.mark.parametrize("value", ["120", -1.0, 0.0, 5000.0, True])
def test_implausible_or_non_numeric_length_is_an_error(value) -> None:
    data = copy.deepcopy(_head_on_data())
    data["ownShip"]["static"]["dimensions"]["length"] = value
    with pytest.raises(InputError) as info:
        situation_to_scenario(data, "sit.json")
    assert "ownShip.static.dimensions.length" in str(info.value)


# --- targets that navigate: trafficgen cannot carry a navigator ------------------------------


def _navigating(scenario, index: int = 0, kind: str = "mvff"):
    data = scenario.model_dump(mode="json", exclude_none=True)
    data["obstacles"][index]["navigator"] = {"kind": kind}
    return scenario_from_dict(data, "test")


def test_exporting_a_navigating_target_is_an_error_naming_it(tmp_path: Path) -> None:
    scenario = _navigating(load_situation(DATA / "tg_head_on.json"))
    with pytest.raises(InputError) as info:
        scenario_to_situation(scenario)
    assert info.value.field == "obstacles.0.navigator" and scenario.id in str(info.value)
    assert "scripted_targets=True" in str(info.value) and info.value.got == "mvff"
    with pytest.raises(InputError):
        write_situation_json(scenario, tmp_path / "s.json")
    assert list(tmp_path.iterdir()) == []


def test_scripted_targets_writes_the_motion_they_start_with_and_states_the_loss() -> None:
    scripted = load_situation(DATA / "tg_two_targets_route.json")
    scenario = _navigating(_navigating(scripted, 0, "sbmpc"), 1, "mvff")
    data = scenario_to_situation(scenario, scripted_targets=True)
    assert data["targetShips"] == scenario_to_situation(scripted)["targetShips"]
    assert data["ownShip"] == scenario_to_situation(scripted)["ownShip"]
    ids = [o.id for o in scenario.obstacles]
    assert f"{ids[0]} (sbmpc), {ids[1]} (mvff)" in data["description"]
    back = situation_to_scenario(data, "exported")
    assert all(o.navigator is None for o in back.obstacles)
    assert _sizes(back) == _sizes(scenario)
