"""Reading maritime-schema TrafficSituation JSON (trafficgen 0.9 and maritime-schema 0.0.7)."""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import numpy as np
import pytest

from harness.interop import (
    SITUATION_ID_RE,
    ImportSettings,
    SchemaForm,
    detect_form,
    load_situation,
    situation_id_parts,
    situation_to_scenario,
)
from mvff.errors import InputError
from mvff.scenario import NavigatorKind, ObstacleKind
from mvff.start_leg import start_leg_warnings
from mvff.sim.simulator import SimContext, simulate

DATA = Path(__file__).parents[2] / "data" / "trafficgen"
FIXTURES = sorted(DATA.glob("*.json"))
TG_SINGLE = {  # fixture -> the situation input it was generated from
    "tg_head_on.json": "01_head_on.json",
    "tg_overtaking_give_way.json": "02_overtaking_give_way.json",
    "tg_overtaking_stand_on.json": "03_overtaking_stand_on.json",
    "tg_crossing_give_way.json": "04_crossing_give_way.json",
    "tg_crossing_stand_on.json": "05_crossing_stand_on.json",
}
EARTH_RADIUS_NM = 6371008.8 / 1852.0


def _json(name: str) -> dict:
    return json.loads((DATA / name).read_text())


def _bearing_deg(north: float, east: float) -> float:
    return math.degrees(math.atan2(east, north)) % 360.0


def _angle_diff_deg(a: float, b: float) -> float:
    return abs((a - b + 180.0) % 360.0 - 180.0)


def _tg_situation(**target_overrides) -> dict:
    """A small trafficgen-form situation: own ship north at 10 kn, one target ahead."""
    target = {
        "static": {"id": 2, "name": "target_ship_1"},
        "initial": {"heading": 180.0},
        "waypoints": [
            {"position": {"lat": 58.1, "lon": 10.0}, "leg": {"sog": 10.0}},
            {"position": {"lat": 58.0, "lon": 10.0}, "leg": {"sog": 10.0}},
        ],
    }
    target.update(target_overrides)
    return {
        "trafficgenVersion": "0.9.1",
        "schemaVersion": "0.2.0",
        "title": "HO",
        "ownShip": {
            "initial": {"heading": 0.0},
            "waypoints": [
                {"position": {"lat": 58.0, "lon": 10.0}, "leg": {"sog": 10.0}},
                {"position": {"lat": 58.1, "lon": 10.0}, "leg": {"sog": 10.0}},
            ],
        },
        "targetShips": [target],
    }


# --- the fixtures ---------------------------------------------------------------------------------


@pytest.mark.parametrize("path", FIXTURES, ids=lambda p: p.name)
def test_every_fixture_loads(path: Path) -> None:
    raw = json.loads(path.read_text())
    scenario = load_situation(path)
    assert SITUATION_ID_RE.match(scenario.id)
    assert len(scenario.obstacles) == len(raw["targetShips"])
    assert all(o.kind is ObstacleKind.MOVING for o in scenario.obstacles)
    assert (scenario.own_ship.north_nm, scenario.own_ship.east_nm) == (0.0, 0.0)
    assert scenario.title == raw["title"]
    assert scenario.description == raw["description"]


def test_fixture_forms_are_told_apart() -> None:
    for path in FIXTURES:
        want = SchemaForm.V0_2 if path.name.startswith("tg_") else SchemaForm.V0_0_7
        assert detect_form(json.loads(path.read_text()), path.name) is want


def test_target_position_matches_hand_computation() -> None:
    scenario = load_situation(DATA / "tg_head_on.json")
    # tg_head_on.json: own ship starts at 58.0 N 10.0 E; the target's first waypoint is
    # 58.09156236 N 10.00602034 E. Equirectangular about the own ship's start, mean earth radius:
    north = math.radians(58.09156236 - 58.0) * EARTH_RADIUS_NM
    east = math.radians(10.00602034 - 10.0) * math.cos(math.radians(58.0)) * EARTH_RADIUS_NM
    start = scenario.obstacles[0].route[0]
    assert start.north_nm == pytest.approx(north, abs=1e-9)
    assert start.east_nm == pytest.approx(east, abs=1e-9)
    assert (north, east) == pytest.approx((5.4975, 0.1915), abs=1e-3)
    assert scenario.origin.lat_deg == 58.0 and scenario.origin.lon_deg == 10.0


@pytest.mark.parametrize("fixture", sorted(TG_SINGLE), ids=str)
def test_target_sits_where_trafficgen_was_asked_to_put_it(fixture: str) -> None:
    """The target's relative bearing at t=0 is the beta given to trafficgen, its route's course
    is the heading trafficgen wrote, and its speed is the written sog."""
    spec = json.loads((DATA / "inputs" / "situations" / TG_SINGLE[fixture]).read_text())
    raw = _json(fixture)
    scenario = load_situation(DATA / fixture)
    own, target = scenario.own_ship, scenario.obstacles[0]
    first, second = target.route[0], target.route[1]
    # Own ship heads north; trafficgen's WGS-84 flat earth and our sphere differ by < 0.1 deg here.
    beta = _bearing_deg(first.north_nm - own.north_nm, first.east_nm - own.east_nm)
    assert _angle_diff_deg(beta, spec["encounters"][0]["beta"]) < 0.2
    course = _bearing_deg(second.north_nm - first.north_nm, second.east_nm - first.east_nm)
    assert _angle_diff_deg(course, raw["targetShips"][0]["initial"]["heading"]) < 0.2
    assert first.speed_kn == raw["targetShips"][0]["waypoints"][0]["leg"]["sog"]
    assert second.speed_kn is None
    assert own.heading_deg == 0.0 and own.speed_kn == 10.0


def test_own_ship_route_of_three_waypoints() -> None:
    scenario = load_situation(DATA / "tg_two_targets_route.json")
    own = scenario.own_ship
    assert own.speed_kn == 12.0
    # The start is the first waypoint, as in an mvff route: the first leg is the file's first leg.
    assert len(own.waypoints) == 3
    assert (own.waypoints[0].north_nm, own.waypoints[0].east_nm) == (own.north_nm, own.east_nm) == (0.0, 0.0)
    assert own.waypoints[1].north_nm == pytest.approx(math.radians(0.1) * EARTH_RADIUS_NM)
    assert own.waypoints[1].east_nm == pytest.approx(0.0, abs=1e-12)
    assert [o.id for o in scenario.obstacles] == ["2", "3"]
    assert start_leg_warnings(scenario) == []


def test_own_ship_sails_the_first_leg_of_its_route() -> None:
    """The file's first leg runs due north from the start: a track-keeping ship holds 000 until
    it nears waypoint 1 (6 nm on), instead of turning off to join the second leg's line."""
    scenario = load_situation(DATA / "tg_two_targets_route.json", navigator="track-keeping")
    traj = simulate([scenario], SimContext.default())
    first_leg = traj.t_min <= 20.0         # 4 nm at 12 kn, well before waypoint 1
    heading = traj.own_heading_deg[0, first_leg]
    assert np.max(np.abs((heading + 180.0) % 360.0 - 180.0)) < 0.5
    assert np.max(np.abs(traj.own_east_nm[0, first_leg])) < 0.01


def test_legacy_form_constant_velocity_target() -> None:
    scenario = load_situation(DATA / "ms007_head_on.json")
    (target,) = scenario.obstacles
    assert target.route is None
    assert (target.course_deg, target.speed_kn) == (180.0, 10.0)
    # make_ms007.py placed it 6 nm north, 0.1 nm east with mvff.units.ne_nm_to_latlon, rounded
    # to 1e-8 deg (about 1 mm).
    assert (target.north_nm, target.east_nm) == pytest.approx((6.0, 0.1), abs=1e-6)
    # The own ship's route: its start, then the waypoint maritime-schema 0.0.7 generates, 10 km
    # along cog.
    start, goal = scenario.own_ship.waypoints
    assert (start.north_nm, start.east_nm) == (0.0, 0.0)
    assert goal.north_nm == pytest.approx(10_000 / 1852, rel=3e-3)


def test_legacy_form_leg_speeds_leave_their_waypoint() -> None:
    scenario = load_situation(DATA / "ms007_crossing_overtaking.json")
    t1, t2 = scenario.obstacles
    assert [p.speed_kn for p in t1.route] == [12.0, 6.0, None]
    assert [(round(p.north_nm, 6), round(p.east_nm, 6)) for p in t1.route] == [(3, 3), (3, -3), (3, -6)]
    # T2 had no waypoints; the package wrote two without speeds, so initial.sog holds.
    assert [p.speed_kn for p in t2.route] == [16.0, None]
    assert scenario.own_ship.speed_kn == 12.0


# --- conversion rules --------------------------------------------------------------------------


def test_trafficgen_leg_speed_is_for_the_leg_arriving_at_its_waypoint() -> None:
    data = _tg_situation(
        waypoints=[
            {"position": {"lat": 58.1, "lon": 10.0}, "leg": {"sog": 10.0}},
            {"position": {"lat": 58.05, "lon": 10.0}, "leg": {"sog": 8.0}},
            {"position": {"lat": 58.0, "lon": 10.0}},
            {"position": {"lat": 57.95, "lon": 10.0}, "leg": {"data": {"sog": {"value": 4.0}}}},
        ]
    )
    route = situation_to_scenario(data, "t").obstacles[0].route
    # leg 0->1 from waypoint 1 (8), leg 1->2 keeps 8 (no leg at 2), leg 2->3 from leg.data (4).
    assert [p.speed_kn for p in route] == [8.0, 8.0, 4.0, None]


def test_initial_sog_is_the_start_speed_when_legs_have_none() -> None:
    data = _tg_situation(
        initial={"heading": 180.0, "sog": 7.0},
        waypoints=[{"position": {"lat": 58.1, "lon": 10.0}}, {"position": {"lat": 58.0, "lon": 10.0}}],
    )
    assert situation_to_scenario(data, "t").obstacles[0].route[0].speed_kn == 7.0


def test_stationary_target_with_identical_waypoints() -> None:
    # trafficgen writes a target with sog 0 as two identical waypoints.
    data = _tg_situation(
        initial={"heading": 90.0},
        waypoints=[
            {"position": {"lat": 58.05, "lon": 10.01}, "leg": {"sog": 0.0}},
            {"position": {"lat": 58.05, "lon": 10.01}, "leg": {"sog": 0.0}},
        ],
    )
    target = situation_to_scenario(data, "t").obstacles[0]
    assert target.route is None and target.speed_kn == 0.0 and target.course_deg == 90.0


def test_heading_falls_back_to_cog_then_first_leg_bearing() -> None:
    data = _tg_situation()
    data["ownShip"]["initial"] = {"cog": 10.0}
    assert situation_to_scenario(data, "t").own_ship.heading_deg == 10.0
    del data["ownShip"]["initial"]
    data["ownShip"]["waypoints"][1]["position"] = {"lat": 58.0, "lon": 10.1}  # due east
    assert situation_to_scenario(data, "t").own_ship.heading_deg == pytest.approx(90.0)
    data["ownShip"]["initial"] = {"heading": 360.0}  # the schema allows 360
    assert situation_to_scenario(data, "t").own_ship.heading_deg == 0.0


def test_own_ship_given_by_initial_state_gets_a_goal_ahead() -> None:
    data = _tg_situation()
    data["ownShip"] = {"initial": {"position": {"lat": 58.0, "lon": 10.0}, "sog": 12.0, "cog": 90.0}}
    own = situation_to_scenario(data, "t", settings=ImportSettings(own_goal_horizon_min=30.0)).own_ship
    assert own.heading_deg == 90.0 and own.speed_kn == 12.0
    (goal,) = own.waypoints
    assert (goal.north_nm, goal.east_nm) == pytest.approx((0.0, 6.0))


def test_default_duration_is_own_route_time_with_margin() -> None:
    # trafficgen's own ship runs 30 min at 10 kn -> 30 x 1.5 = 45 min, rounded up to whole minutes.
    assert load_situation(DATA / "tg_head_on.json").duration_min == 45.0
    assert load_situation(DATA / "tg_head_on.json", duration_min=20.0).duration_min == 20.0
    capped = ImportSettings(duration_cap_min=40.0)
    assert load_situation(DATA / "tg_head_on.json", settings=capped).duration_min == 40.0
    floored = ImportSettings(duration_floor_min=60.0)
    assert load_situation(DATA / "tg_head_on.json", settings=floored).duration_min == 60.0


def test_navigator_and_dt_are_applied() -> None:
    scenario = load_situation(DATA / "tg_head_on.json", navigator="vff", dt_min=0.05)
    assert scenario.own_ship.navigator.kind == NavigatorKind.VFF
    assert scenario.dt_min == 0.05


# --- identity ------------------------------------------------------------------------------------


def test_id_is_stable_parseable_and_tracks_content() -> None:
    a = load_situation(DATA / "tg_crossing_give_way.json")
    assert load_situation(DATA / "tg_crossing_give_way.json") == a
    slug, digest = situation_id_parts(a.id)
    assert slug == "cr-gw" and len(digest) == 10
    # Same situation under another navigator: same id, so runs of navigators compare.
    assert load_situation(DATA / "tg_crossing_give_way.json", navigator="track-keeping").id == a.id
    assert load_situation(DATA / "tg_crossing_give_way.json", dt_min=0.2).id != a.id
    data = _json("tg_crossing_give_way.json")
    data["targetShips"][0]["waypoints"][1]["leg"]["sog"] = 9.8  # the leg arriving at waypoint 1
    assert situation_to_scenario(data, "x").id != a.id
    # Reformatting the file or reordering keys does not change the id.
    data = _json("tg_crossing_give_way.json")
    assert situation_to_scenario(json.loads(json.dumps(data, sort_keys=True)), "y").id == a.id
    assert situation_id_parts("paper-sim-c") is None


def test_title_slug_fallback() -> None:
    data = _tg_situation()
    data["title"] = "  Crossing, 3 targets (Oslofjord)!  "
    assert situation_to_scenario(data, "t").id.startswith("ms-crossing-3-targets-oslofjord-")
    del data["title"]
    assert situation_to_scenario(data, "t").id.startswith("ms-situation-")


# --- bad input -----------------------------------------------------------------------------------


def _mutated(mutate) -> dict:
    data = copy.deepcopy(_tg_situation())
    mutate(data)
    return data


def _set(path: str, value):
    def mutate(data):
        keys = [int(k) if k.isdigit() else k for k in path.split(".")]
        node = data
        for k in keys[:-1]:
            node = node[k]
        node[keys[-1]] = value
    return mutate


def _delete(path: str):
    def mutate(data):
        keys = [int(k) if k.isdigit() else k for k in path.split(".")]
        node = data
        for k in keys[:-1]:
            node = node[k]
        del node[keys[-1]]
    return mutate


BAD = {
    "missing own ship": (_delete("ownShip"), "ownShip"),
    "own ship not an object": (_set("ownShip", [1, 2]), "ownShip"),
    "target without position": (_set("targetShips.0", {"initial": {"sog": 5.0, "cog": 90.0}}),
                                "targetShips.0.initial.position"),
    "waypoint without position": (_set("targetShips.0.waypoints.1", {"leg": {"sog": 3.0}}),
                                  "targetShips.0.waypoints.1.position"),
    "lat above 90": (_set("targetShips.0.waypoints.0.position.lat", 90.5), "targetShips.0.waypoints.0.position.lat"),
    "lat below -90": (_set("ownShip.waypoints.1.position.lat", -91.0), "ownShip.waypoints.1.position.lat"),
    "lon above 180": (_set("targetShips.0.waypoints.1.position.lon", 180.01), "targetShips.0.waypoints.1.position.lon"),
    "lat missing": (_delete("ownShip.waypoints.0.position.lat"), "ownShip.waypoints.0.position.lat"),
    "lat as text": (_set("ownShip.waypoints.0.position.lat", "58.0"), "ownShip.waypoints.0.position.lat"),
    "lat not finite": (_set("ownShip.waypoints.0.position.lat", float("nan")), "ownShip.waypoints.0.position.lat"),
    "negative sog": (_set("targetShips.0.waypoints.0.leg.sog", -1.0), "targetShips.0.waypoints.0.leg.sog"),
    "sog as text": (_set("targetShips.0.waypoints.0.leg.sog", "10"), "targetShips.0.waypoints.0.leg.sog"),
    "sog infinite": (_set("targetShips.0.waypoints.0.leg.sog", float("inf")), "targetShips.0.waypoints.0.leg.sog"),
    "sog as bool": (_set("targetShips.0.waypoints.0.leg.sog", True), "targetShips.0.waypoints.0.leg.sog"),
    "sog missing on every leg": (
        _set("targetShips.0.waypoints", [{"position": {"lat": 58.1, "lon": 10.0}},
                                         {"position": {"lat": 58.0, "lon": 10.0}}]),
        "targetShips.0.waypoints.1.leg.sog",
    ),
    "constant-velocity target without sog": (
        _set("targetShips.0", {"initial": {"position": {"lat": 58.1, "lon": 10.0}, "cog": 180.0}}),
        "targetShips.0.initial.sog",
    ),
    "constant-velocity target without course": (
        _set("targetShips.0", {"initial": {"position": {"lat": 58.1, "lon": 10.0}, "sog": 5.0}}),
        "targetShips.0.initial.cog",
    ),
    "heading above 360": (_set("ownShip.initial.heading", 361.0), "ownShip.initial.heading"),
    "own ship at rest": (_set("ownShip.waypoints.1.leg.sog", 0.0), "ownShip.waypoints.1.leg.sog"),
    "own ship without any position": (_set("ownShip", {"initial": {"sog": 5.0}}), "ownShip.initial.position"),
    "pre-0.9 trafficgen position": (
        _set("ownShip.waypoints.0.position", {"north": 0.0, "east": 0.0, "latitude": 1.0256, "longitude": 0.183}),
        "ownShip.waypoints.0.position",
    ),
    "mixed forms": (_set("targetShips.0.waypoints.1.position", {"latitude": 58.0, "longitude": 10.0}),
                    "targetShips.0.waypoints.1.position"),
    "unknown position keys": (_set("ownShip.waypoints.0.position", {"x": 1.0, "y": 2.0}),
                              "ownShip.waypoints.0.position"),
    "unknown schema version": (_set("schemaVersion", "1.0.0"), "schemaVersion"),
    "duplicate target ids": (
        lambda d: d["targetShips"].append(copy.deepcopy(d["targetShips"][0])), "targetShips.1.static.id",
    ),
    "target ids not text": (_set("targetShips.0.static.id", 2.5), "targetShips.0.static.id"),
    "title not text": (_set("title", 7), "title"),
    "target list not a list": (_set("targetShips", {"a": 1}), "targetShips"),
}


@pytest.mark.parametrize("case", sorted(BAD), ids=str)
def test_bad_input_names_the_field(case: str) -> None:
    mutate, field = BAD[case]
    with pytest.raises(InputError) as info:
        situation_to_scenario(_mutated(mutate), "bad.json")
    assert info.value.field == field
    assert info.value.source == "bad.json"
    assert "bad.json" in str(info.value) and field in str(info.value)


def test_situation_without_recognisable_positions() -> None:
    data = {"title": "x", "ownShip": {"initial": {"heading": 3.0}}}
    with pytest.raises(InputError) as info:
        situation_to_scenario(data, "s")
    assert info.value.field == "<root>"


def test_legacy_form_bad_latitude_names_its_key() -> None:
    data = _json("ms007_head_on.json")
    data["targetShips"][0]["initial"]["position"]["latitude"] = -90.5
    with pytest.raises(InputError) as info:
        situation_to_scenario(data, "m")
    assert info.value.field == "targetShips.0.initial.position.latitude"
    data = _json("ms007_head_on.json")
    data["ownShip"]["waypoints"][0]["data"] = {"sog": {"value": -3.0}}
    with pytest.raises(InputError) as info:
        situation_to_scenario(data, "m")
    assert info.value.field == "ownShip.waypoints.0.data.sog.value"


@pytest.mark.parametrize("text", ["{", "", "[1, 2", "\xff\xfe"], ids=["open", "empty", "list", "bytes"])
def test_malformed_json_file(tmp_path: Path, text: str) -> None:
    path = tmp_path / "bad.json"
    path.write_bytes(text.encode("latin-1"))
    with pytest.raises(InputError) as info:
        load_situation(path)
    assert info.value.field == "<file>" and info.value.source == str(path)


def test_json_that_is_not_an_object(tmp_path: Path) -> None:
    path = tmp_path / "list.json"
    path.write_text("[1, 2]")
    with pytest.raises(InputError) as info:
        load_situation(path)
    assert info.value.field == "<root>"


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(InputError) as info:
        load_situation(tmp_path / "nope.json")
    assert info.value.field == "<file>"


def test_bad_arguments_are_input_errors() -> None:
    with pytest.raises(InputError) as info:
        load_situation(DATA / "tg_head_on.json", navigator="autopilot")
    assert info.value.field == "navigator"
    with pytest.raises(InputError) as info:
        load_situation(DATA / "tg_head_on.json", dt_min=0.0)
    assert info.value.field == "dt_min"


def test_descriptive_schema_keys_are_accepted_and_ignored() -> None:
    data = _tg_situation()
    data["targetShips"][0]["static"]["dimensions"] = {"a": 1.0, "c": 2.0}  # antenna offsets: not used
    data["targetShips"][0]["waypoints"][0]["turnRadius"] = 0.2
    data["ownShip"]["initial"] = {**data["ownShip"].get("initial", {}), "navStatus": "Under way using engine"}
    base = situation_to_scenario(_tg_situation(), "t")
    assert situation_to_scenario(data, "t") == base


@pytest.mark.parametrize("where, key", [
    ((), "enviroment"),                                    # misspelt `environment`
    (("targetShips", 0, "waypoints", 0, "leg"), "sgo"),
    (("ownShip",), "waypoint"),
    (("targetShips", 0, "waypoints", 0), "turnRaduis"),
])
def test_unknown_keys_are_errors_naming_the_path(where, key) -> None:
    """Keys no schema declares are errors wherever trafficgen's models do not allow extras
    (extras in `static` and in positions are warnings: test_schema_conformance)."""
    data = _tg_situation()
    node = data
    for step in where:
        node = node[step]
    node[key] = 0.0
    with pytest.raises(InputError) as info:
        situation_to_scenario(data, "t.json")
    assert info.value.field == ".".join(map(str, (*where, key)))
    assert "unknown field" in str(info.value)


@pytest.mark.parametrize("ship", ["ownShip", "targetShips.0"])
def test_an_initial_position_off_the_first_waypoint_is_an_error(ship) -> None:
    """trafficgen writes a ship's start as its initial position and its first waypoint; two
    different points would leave the start undefined, so neither is silently dropped."""
    data = _tg_situation()
    node = data["ownShip"] if ship == "ownShip" else data["targetShips"][0]
    first = node["waypoints"][0]["position"]
    node["initial"]["position"] = {"lat": first["lat"], "lon": first["lon"] + 0.002}   # 0.06 nm east
    with pytest.raises(InputError) as info:
        situation_to_scenario(data, "t")
    assert info.value.field == f"{ship}.initial.position"
    assert "0.064 nm apart" in str(info.value)
    node["initial"]["position"] = {"lat": first["lat"], "lon": first["lon"] + 1e-5}    # 0.6 m: one point
    situation_to_scenario(data, "t")
