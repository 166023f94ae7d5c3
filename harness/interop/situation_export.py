"""Write an mvff scenario as a trafficgen 0.9 TrafficSituation (maritime-schema 0.2 JSON).

The inverse of `harness.interop.maritime_schema` for what that reads:
- positions: lat/lon about the scenario's origin (`mvff.units.ne_nm_to_latlon`);
- own ship: its route from its start, every leg at its service speed (`leg.sog`), `initial`
  with position, sog, cog and heading. A single waypoint is sailed to from the start; with more,
  the start must lie on the first leg (waypoint 1 -> 2, where an mvff route begins), else no
  trafficgen route sails what mvff sails and the export is an InputError naming
  `own_ship.waypoints`;
- a routed target: its route points as waypoints; `leg.sog` of waypoint i is the speed of the leg
  arriving at i (trafficgen's RTZ reading), waypoint 0 carrying the first leg's speed;
- a constant-velocity target: `initial` position, sog and cog, no route;
- a static obstacle: a ship at rest (sog 0, cog 0), which reads back as a moving obstacle at 0 kn;
- ship size: `static.dimensions.length` / `width` from length_m / beam_m (omitted when the
  scenario gives none).

What trafficgen has no field for falls in two kinds.

Settings of the test, not of the encounter, are not written and the importer chooses its own:
the duration and time step (trafficgen describes where the ships are and how they move, not
how long a simulation of it runs; `situation_to_scenario` takes `duration_min` and `dt_min`,
and its default duration covers own ship's route with a margin), own ship's navigator (the
system under test, chosen at import), ship model and controller (how own ship answers its
helm, not where the traffic is), and the seed (it draws only sensor noise, refused below).
Dropping them leaves every ship's start, route and speeds, i.e. the encounter, as it was.

The environment (current, wind drift) and the sensor model change the encounter itself: a
current sets own ship over ground, so its ground track, the CPA and even the encounter type
differ, and sensor noise or latency changes what the navigator is shown. A scenario with
either (anything but `environment` absent or empty and `sensors` absent or all defaults, which
is perfect sensing) is an InputError naming the scenario and each such field, unless the caller
asks for `drop_environment_and_sensors=True`: then the file is written without them and its
`description` lists what was dropped, with its values, so the loss is stated in the file.

Targets that navigate (`ObstacleSpec.navigator`): trafficgen's targets only follow their
`initial` velocity or their waypoints, so a navigating target would read back as a scripted one
that never reacts: a different test, not a default. Exporting one is an InputError naming the
obstacle, unless the caller asks for `scripted_targets=True`: then each navigating target is
written as the motion it starts with (its start, course and speed, or its route and leg speeds),
exactly as a scripted target, and the situation's `description` lists which targets navigated
and with which navigator, so the loss is stated in the file. Their ship model and controller
are dropped like own ship's.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from harness.atomic_files import write_json_atomic
from harness.interop.maritime_schema import SAME_POINT_NM
from mvff.errors import InputError, raise_all
from mvff.scenario import ObstacleKind, ObstacleSpec, Scenario, SensorSpec
from mvff.start_leg import start_on_first_leg
from mvff.units import ne_nm_to_latlon

SCHEMA_VERSION = "0.2.0"


def _position(scenario: Scenario, north_nm: float, east_nm: float) -> dict[str, float]:
    lat, lon = ne_nm_to_latlon(north_nm, east_nm, scenario.origin.lat_deg, scenario.origin.lon_deg)
    return {"lat": float(lat), "lon": float(lon)}


def _static(ident: str, name: str, length_m: float | None, beam_m: float | None) -> dict[str, Any]:
    static: dict[str, Any] = {"id": ident, "name": name}
    if length_m is not None:
        static["dimensions"] = {"length": length_m, "width": beam_m}
    return static


def _own_route(scenario: Scenario) -> tuple[list[tuple[float, float]], list[InputError]]:
    """Own ship's route as a trafficgen route (start first), or an InputError when no trafficgen
    route sails what the scenario sails.

    A single waypoint is sailed to from the start, so the route is (start, waypoint). With more,
    the first waypoint is the start of the first leg (OwnShipSpec): a start on that leg gives the
    route (start, waypoint 2, ...); a start anywhere else makes mvff's ship turn to join the
    leg's line, which a route from the start through waypoint 1 does not describe."""
    own = scenario.own_ship
    start = (own.north_nm, own.east_nm)
    points = [(w.north_nm, w.east_nm) for w in own.waypoints]
    placed = start_on_first_leg(own)
    if placed is None:
        return [start, points[0]], []
    off, along, length = placed
    if off < SAME_POINT_NM and -SAME_POINT_NM < along <= length + SAME_POINT_NM:
        return [start, *points[1:]], []
    return [], [InputError(
        f"scenario {scenario.id}", "own_ship.waypoints",
        "a route whose first leg (waypoint 1 -> 2) passes through the own ship's start: mvff's ship "
        f"joins that leg's line from a start {off:.3f} nm off it, which a trafficgen route from the start "
        "through waypoint 1 would not sail (make the start the first waypoint)",
        [{"north_nm": n, "east_nm": e} for n, e in points[:2]])]


def _own_ship(scenario: Scenario, points: list[tuple[float, float]]) -> dict[str, Any]:
    own = scenario.own_ship
    return {
        "static": _static("own-ship", "own ship", own.length_m, own.beam_m),
        "initial": {"position": _position(scenario, own.north_nm, own.east_nm), "sog": own.speed_kn,
                    "cog": own.heading_deg, "heading": own.heading_deg},
        "waypoints": [{"position": _position(scenario, n, e), "leg": {"sog": own.speed_kn}} for n, e in points],
    }


def _target(scenario: Scenario, ob: ObstacleSpec) -> dict[str, Any]:
    ship: dict[str, Any] = {"static": _static(ob.id, ob.id, ob.length_m, ob.beam_m)}
    if ob.route is not None:
        speeds = [p.speed_kn if p.speed_kn is not None else ob.speed_kn for p in ob.route[:-1]]
        arriving = [speeds[0], *speeds]
        ship["waypoints"] = [{"position": _position(scenario, p.north_nm, p.east_nm), "leg": {"sog": s}}
                             for p, s in zip(ob.route, arriving)]
        return ship
    moving = ob.kind is ObstacleKind.MOVING
    ship["initial"] = {"position": _position(scenario, ob.north_nm, ob.east_nm),
                       "sog": ob.speed_kn if moving else 0.0,
                       "cog": ob.course_deg if moving else 0.0}
    return ship


def _scripted_note(scenario: Scenario, scripted_targets: bool) -> tuple[str, list[InputError]]:
    """The description's note on navigating targets written as scripted ones ('' for none);
    without scripted_targets, an InputError for the first navigating target instead."""
    navigating = [(j, ob) for j, ob in enumerate(scenario.obstacles) if ob.navigator is not None]
    if not navigating:
        return "", []
    if not scripted_targets:
        j, ob = navigating[0]
        return "", [InputError(
            f"scenario {scenario.id}", f"obstacles.{j}.navigator",
            "a scripted target: trafficgen has no field for a target's navigator, and the target would "
            "read back as one that never reacts (export with scripted_targets=True to write the motion "
            f"it starts with and state the loss in the description; {len(navigating)} target(s) navigate)",
            ob.navigator.kind)]
    ships = ", ".join(f"{ob.id} ({ob.navigator.kind})" for _, ob in navigating)
    return f"Exported by mvff with these targets scripted; in the scenario they navigate: {ships}.", []


def _environment_and_sensors(scenario: Scenario) -> list[tuple[str, dict[str, Any], str]]:
    """(field, its values, what reading the file back gives instead) for each part of the
    scenario's environment and sensor model that is not the default; [] for none."""
    parts = []
    env = scenario.environment
    for name, instead in (("current", "no current"), ("wind_drift", "no wind drift")):
        flow = None if env is None else getattr(env, name)
        if flow is not None:
            parts.append((f"environment.{name}", flow.model_dump(mode="json", exclude_none=True), instead))
    if scenario.sensors is not None and scenario.sensors != SensorSpec():
        parts.append(("sensors", scenario.sensors.model_dump(mode="json", exclude_defaults=True),
                      "perfect sensing"))
    return parts


def _dropped_note(scenario: Scenario, drop: bool) -> tuple[str, list[InputError]]:
    """The description's note on the environment and sensors left out ('' for none); without
    drop, an InputError for each such field instead."""
    parts = _environment_and_sensors(scenario)
    if not parts:
        return "", []
    if not drop:
        fields = ", ".join(field for field, _, _ in parts)
        return "", [InputError(
            f"scenario {scenario.id}", field,
            f"{instead} (trafficgen has no field for it, so the situation would read back with {instead}; "
            "export with drop_environment_and_sensors=True to write it without them and state the loss in "
            f"the description; not the default here: {fields})", values)
            for field, values, instead in parts]
    listed = "; ".join(f"{field} {json.dumps(values, sort_keys=True)}" for field, values, _ in parts)
    return (f"Exported by mvff without what trafficgen has no field for, so it reads back with "
            f"{' and '.join(instead for _, _, instead in parts)}; in the scenario: {listed}."), []


def scenario_to_situation(scenario: Scenario, *, scripted_targets: bool = False,
                          drop_environment_and_sensors: bool = False) -> dict[str, Any]:
    """The scenario as trafficgen 0.9 TrafficSituation JSON data (see the module docstring).

    scripted_targets: write navigating targets as the scripted motion they start with (and say
    so in `description`) instead of raising InputError for them.
    drop_environment_and_sensors: write a scenario with a current, a wind drift or a sensor
    model without them (and say so in `description`) instead of raising InputError for them.
    Every refusal is raised at once (InputErrors when there are several)."""
    route, route_errors = _own_route(scenario)
    scripted, scripted_errors = _scripted_note(scenario, scripted_targets)
    dropped, dropped_errors = _dropped_note(scenario, drop_environment_and_sensors)
    raise_all(route_errors + scripted_errors + dropped_errors)
    return {
        "schemaVersion": SCHEMA_VERSION,
        "title": scenario.title or scenario.id,
        "description": " ".join(text for text in (scenario.description, scripted, dropped) if text),
        "ownShip": _own_ship(scenario, route),
        "targetShips": [_target(scenario, ob) for ob in scenario.obstacles],
    }


def write_situation_json(scenario: Scenario, path: str | Path, *, scripted_targets: bool = False,
                         drop_environment_and_sensors: bool = False) -> Path:
    """Write `scenario_to_situation(scenario, ...)` to `path` atomically (harness.atomic_files);
    nothing is written when it raises."""
    return write_json_atomic(Path(path), scenario_to_situation(
        scenario, scripted_targets=scripted_targets, drop_environment_and_sensors=drop_environment_and_sensors))
