"""Write an mvff scenario as a trafficgen 0.9 TrafficSituation (maritime-schema 0.2 JSON).

The inverse of `harness.interop.maritime_schema` for what that reads:
- positions: lat/lon about the scenario's origin (`mvff.units.ne_nm_to_latlon`);
- own ship: its start and its waypoints as one route, every leg at its service speed
  (`leg.sog`), `initial` with position, sog, cog and heading;
- a routed target: its route points as waypoints; `leg.sog` of waypoint i is the speed of the leg
  arriving at i (trafficgen's RTZ reading), waypoint 0 carrying the first leg's speed;
- a constant-velocity target: `initial` position, sog and cog, no route;
- a static obstacle: a ship at rest (sog 0, cog 0), which reads back as a moving obstacle at 0 kn;
- ship size: `static.dimensions.length` / `width` from length_m / beam_m (omitted when the
  scenario gives none).
What trafficgen has no field for (duration, time step, ship model, navigator, environment,
sensors) is not written; the importer chooses its own defaults for those.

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

from pathlib import Path
from typing import Any

from harness.atomic_files import write_json_atomic
from mvff.errors import InputError
from mvff.scenario import ObstacleKind, ObstacleSpec, Scenario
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


def _own_ship(scenario: Scenario) -> dict[str, Any]:
    own = scenario.own_ship
    points = [(own.north_nm, own.east_nm)] + [(w.north_nm, w.east_nm) for w in own.waypoints]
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


def _scripted_note(scenario: Scenario, scripted_targets: bool) -> str:
    """The description's note on navigating targets written as scripted ones ('' for none);
    without scripted_targets, an InputError for the first navigating target."""
    navigating = [(j, ob) for j, ob in enumerate(scenario.obstacles) if ob.navigator is not None]
    if not navigating:
        return ""
    if not scripted_targets:
        j, ob = navigating[0]
        raise InputError(
            f"scenario {scenario.id}", f"obstacles.{j}.navigator",
            "a scripted target: trafficgen has no field for a target's navigator, and the target would "
            "read back as one that never reacts (export with scripted_targets=True to write the motion "
            f"it starts with and state the loss in the description; {len(navigating)} target(s) navigate)",
            ob.navigator.kind)
    ships = ", ".join(f"{ob.id} ({ob.navigator.kind})" for _, ob in navigating)
    return f"Exported by mvff with these targets scripted; in the scenario they navigate: {ships}."


def scenario_to_situation(scenario: Scenario, *, scripted_targets: bool = False) -> dict[str, Any]:
    """The scenario as trafficgen 0.9 TrafficSituation JSON data (see the module docstring).

    scripted_targets: write navigating targets as the scripted motion they start with (and say
    so in `description`) instead of raising InputError for them."""
    note = _scripted_note(scenario, scripted_targets)
    return {
        "schemaVersion": SCHEMA_VERSION,
        "title": scenario.title or scenario.id,
        "description": " ".join(text for text in (scenario.description, note) if text),
        "ownShip": _own_ship(scenario),
        "targetShips": [_target(scenario, ob) for ob in scenario.obstacles],
    }


def write_situation_json(scenario: Scenario, path: str | Path, *, scripted_targets: bool = False) -> Path:
    """Write `scenario_to_situation(scenario)` to `path` atomically (harness.atomic_files);
    nothing is written when it raises."""
    return write_json_atomic(Path(path), scenario_to_situation(scenario, scripted_targets=scripted_targets))
