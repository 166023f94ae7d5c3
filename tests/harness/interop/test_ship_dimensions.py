"""Ship dimensions survive trafficgen import and export round trips; bad dimensions are errors."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest

from harness.interop import load_situation, situation_to_scenario
from harness.interop.situation_export import scenario_to_situation, write_situation_json
from mvff.errors import InputError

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
