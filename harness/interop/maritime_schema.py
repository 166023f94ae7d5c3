"""Convert DNV maritime-schema TrafficSituation JSON (trafficgen's output) into mvff scenarios.

Two forms are read (`situation_forms`, `situation_models`): what trafficgen 0.9 writes
(maritime-schema 0.2: positions {lat, lon}, speeds in `waypoints[i].leg.sog`) and the older PyPI
`maritime-schema` 0.0.7 (positions {latitude, longitude}, `initial.sog/cog/heading`, speeds in
`waypoints[i].data.sog.value`).

Conversion:
- The origin of the local frame is the own ship's start (first waypoint, else
  `initial.position`); every lat/lon goes through `mvff.units.latlon_to_ne_nm`. A ship with
  both must have them at one point (within `START_MATCH_NM`), as trafficgen writes them; two
  different starts are an InputError naming `initial.position`.
- Own ship: starts at its first waypoint and follows the route from there; the route, start
  included, becomes its waypoints (in mvff the first waypoint is the start of the first leg, not
  a goal, so a file's route and an mvff route read alike). Its speed is the first leg's sog
  (else the start speed, `initial.sog`); mvff's own ship has one speed, so later leg speeds are
  not used. Heading: `initial.heading`, else `initial.cog`, else the bearing of the first leg.
  An own ship without a route gets one goal ahead on its course, `own_goal_horizon_min` away.
- Targets with two or more distinct waypoints become routed moving obstacles, one RoutePoint per
  waypoint, `speed_kn` the speed of the leg that starts there (None at the last point). A target
  with only a position, sog and cog (or heading) becomes a constant-velocity moving obstacle.
- Which waypoint carries a leg's speed in each form: see `situation_forms`. A leg without a
  speed keeps the previous leg's speed (the start speed for the first leg). Speed interpolation
  between legs (interpStart/interpEnd, mBeforeLegChange) is not modelled: speeds change at the
  waypoint.
- Keys that trafficgen's models allow as extras (in `static` and in positions) and an
  `environment` block are accepted and warned about, naming each key (`warn`).
- Ship dimensions (trafficgen's `static.dimensions.length/width`, 0.0.7's `static.length/width`,
  metres) become the ship's `length_m` and `beam_m`; `harness.interop.situation_export` writes
  them back.
- Consecutive waypoints closer than `SAME_POINT_NM` are merged (trafficgen writes a target with
  sog 0 as two identical waypoints; a zero-length leg has no direction).
"""

from __future__ import annotations

import math
import re
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import ValidationError

from harness.interop.situation_forms import Speed, Track, parse_situation
from mvff.errors import InputError, parse_json, raise_validation, read_input_bytes
from mvff.scenario import NavigatorKind, Scenario
from mvff.scenario_io import SCENARIO_CONTEXT, with_navigator
from mvff.units import MINUTES_PER_HOUR, compass_deg, latlon_to_ne_nm

# Two positions this close (about 2 mm) are one point; trafficgen rounds lat/lon to 1e-8 deg.
SAME_POINT_NM = 1e-6
# initial.position and the first waypoint are one start if this close (about 2 m): trafficgen
# writes the same numbers to both; anything farther apart is a different point.
START_MATCH_NM = 1e-3

SITUATION_ID_PREFIX = "ms"
SITUATION_ID_HASH_LEN = 10
_SLUG_MAX_LEN = 48
# ms-<slug of the title>-<10 hex digits of the scenario content hash>
SITUATION_ID_RE = re.compile(r"^ms-(?P<slug>[a-z0-9]+(?:-[a-z0-9]+)*)-(?P<hash>[0-9a-f]{10})$")


@dataclass(frozen=True)
class ImportSettings:
    """Choices the situation files leave open.

    duration_margin: the default duration is the own ship's route time times this margin, so an
        avoidance manoeuvre and the return to track fit (a 30-60 deg turn held for a few minutes
        lengthens a route of tens of minutes by well under 50 %).
    duration_floor_min: lower bound of the default duration; trafficgen's `situationLength`
        (30 min, `trafficgen/settings/encounter_settings.json`), the time its situations span.
    duration_cap_min: upper bound of the default duration, so a long passage plan does not make
        a batch of thousands of steps per run (240 min = 2400 steps at dt 0.1 min).
    own_goal_horizon_min: an own ship given only a position, speed and course gets one waypoint
        this far ahead; trafficgen does the same with `situationLength` (`define_own_ship`).
    """

    duration_margin: float = 1.5
    duration_floor_min: float = 30.0
    duration_cap_min: float = 240.0
    own_goal_horizon_min: float = 30.0


# --- conversion to the local frame -------------------------------------------------------------


@dataclass(frozen=True)
class _Route:
    """Distinct points in the local frame (nm) and the speed of each leg between them."""

    north_nm: tuple[float, ...]
    east_nm: tuple[float, ...]
    speeds: tuple[Speed, ...]


def _start_latlon(track: Track, source: str) -> tuple[float, float]:
    if track.lat_deg:
        return track.lat_deg[0], track.lon_deg[0]
    if track.initial_position is not None:
        return track.initial_position
    raise InputError(
        source, f"{track.path}.initial.position",
        "a position: waypoints[].position or initial.position", "nothing",
    )


def _route(track: Track, origin: tuple[float, float], source: str) -> _Route:
    """Waypoints (or the initial position) in the local frame, duplicates merged, leg speeds set."""
    if track.lat_deg:
        north, east = latlon_to_ne_nm(np.array(track.lat_deg), np.array(track.lon_deg), *origin)
        if track.initial_position is not None:
            _check_start(track, float(north[0]), float(east[0]), origin, source)
    else:
        lat, lon = _start_latlon(track, source)
        north, east = latlon_to_ne_nm(np.array([lat]), np.array([lon]), *origin)
    kept_n, kept_e, speeds = [float(north[0])], [float(east[0])], []
    speed = track.start_speed
    for k in range(len(north) - 1):
        if track.leg_speeds[k] is not None:
            speed = track.leg_speeds[k]
        if speed is None:
            raise InputError(
                source, track.leg_speed_paths[k],
                "a speed over ground in knots (sog >= 0) for this leg, or a start speed (initial.sog)",
                "nothing",
            )
        if math.hypot(north[k + 1] - kept_n[-1], east[k + 1] - kept_e[-1]) < SAME_POINT_NM:
            continue
        kept_n.append(float(north[k + 1]))
        kept_e.append(float(east[k + 1]))
        speeds.append(speed)
    return _Route(tuple(kept_n), tuple(kept_e), tuple(speeds))


def _check_start(track: Track, north_nm: float, east_nm: float, origin: tuple[float, float], source: str) -> None:
    """A ship given both `initial.position` and waypoints starts at both: trafficgen writes the
    start as the first waypoint too. Two different points leave the start undefined (sail from
    the initial position to waypoint 1 first, or start at waypoint 1?), so they are an error
    rather than one of them silently ignored."""
    (n0,), (e0,) = latlon_to_ne_nm(np.array([track.initial_position[0]]), np.array([track.initial_position[1]]),
                                   *origin)
    apart_nm = math.hypot(float(n0) - north_nm, float(e0) - east_nm)
    if apart_nm > START_MATCH_NM:
        raise InputError(
            source, f"{track.path}.initial.position",
            f"the position of the first waypoint, where the ship starts (trafficgen writes the start as both); "
            f"they are {apart_nm:.3f} nm apart",
            {"lat": track.initial_position[0], "lon": track.initial_position[1]})


def _course_deg(track: Track, source: str) -> float:
    course = track.cog_deg if track.cog_deg is not None else track.heading_deg
    if course is None:
        raise InputError(
            source, f"{track.path}.initial.cog",
            "a course over ground (initial.cog) or heading in degrees, for a ship without a route",
            "nothing",
        )
    return course % 360.0


def _bearing_deg(dn: float, de: float) -> float:
    return float(compass_deg(math.atan2(de, dn)))


def _own_ship(track: Track, origin: tuple[float, float], settings: ImportSettings, source: str):
    route = _route(track, origin, source)
    if route.speeds:
        speed = route.speeds[0]
        # The whole route, start included: an mvff route's first waypoint is the start of its
        # first leg (OwnShipSpec), so dropping the start would make the ship join the extension
        # of the file's second leg instead of sailing its first.
        goals = list(zip(route.north_nm, route.east_nm))
        first_leg_bearing = _bearing_deg(route.north_nm[1] - route.north_nm[0], route.east_nm[1] - route.east_nm[0])
    else:
        speed = track.start_speed
        if speed is None:
            raise InputError(source, "ownShip.initial.sog", "the own ship's speed over ground in knots", "nothing")
        course = _course_deg(track, source)
        reach_nm = speed.value_kn / MINUTES_PER_HOUR * settings.own_goal_horizon_min
        goals = [(route.north_nm[0] + reach_nm * math.cos(math.radians(course)),
                  route.east_nm[0] + reach_nm * math.sin(math.radians(course)))]
        first_leg_bearing = course
    if not speed.value_kn > 0.0:
        raise InputError(source, speed.path, "a speed > 0 knots (the own ship must make way)", speed.value_kn)
    if track.heading_deg is not None:
        heading = track.heading_deg % 360.0
    elif track.cog_deg is not None:
        heading = track.cog_deg % 360.0
    else:
        heading = first_leg_bearing
    spec = {
        "north_nm": route.north_nm[0],
        "east_nm": route.east_nm[0],
        "heading_deg": heading,
        "speed_kn": speed.value_kn,
        "waypoints": [{"north_nm": n, "east_nm": e} for n, e in goals],
    }
    spec.update(_size(track))
    path_pts = goals if route.speeds else [(route.north_nm[0], route.east_nm[0]), *goals]
    route_nm = sum(math.hypot(n1 - n0, e1 - e0) for (n0, e0), (n1, e1) in zip(path_pts, path_pts[1:]))
    return spec, route_nm / (speed.value_kn / MINUTES_PER_HOUR)


def _target(track: Track, index: int, origin: tuple[float, float], source: str) -> dict[str, Any]:
    ident = track.ident or f"target-{index + 1}"
    if len(ident) > 64:
        raise InputError(source, f"{track.path}.static.id", "a ship id of at most 64 characters", ident)
    route = _route(track, origin, source)
    if route.speeds:
        points = [
            {"north_nm": n, "east_nm": e, "speed_kn": s.value_kn}
            for n, e, s in zip(route.north_nm, route.east_nm, route.speeds)
        ]
        points.append({"north_nm": route.north_nm[-1], "east_nm": route.east_nm[-1]})
        return {"id": ident, "kind": "moving", "route": points, **_size(track)}
    speed = track.start_speed
    if speed is None:
        # A merged (zero-length) route still says how fast the ship went: not at all.
        speeds = [s for s in track.leg_speeds if s is not None]
        speed = speeds[0] if speeds else None
    if speed is None:
        raise InputError(
            source, f"{track.path}.initial.sog",
            "a speed over ground in knots (sog >= 0) for a target without a route", "nothing",
        )
    if speed.value_kn == 0.0 and track.cog_deg is None and track.heading_deg is None:
        course = 0.0  # a ship at rest has no course to honour
    else:
        course = _course_deg(track, source)
    return {
        "id": ident,
        "kind": "moving",
        "north_nm": route.north_nm[0],
        "east_nm": route.east_nm[0],
        "course_deg": course,
        "speed_kn": speed.value_kn,
        **_size(track),
    }


def _size(track: Track) -> dict[str, float]:
    """The ship's length_m and beam_m when the situation gives its dimensions."""
    if track.length_m is None:
        return {}
    return {"length_m": track.length_m, "beam_m": track.beam_m}


def _slug(text: str) -> str:
    slug = re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")[:_SLUG_MAX_LEN].strip("-")
    return slug or "situation"


def situation_id_parts(scenario_id: str) -> tuple[str, str] | None:
    """(title slug, content hash) of an id made by `situation_to_scenario`, else None."""
    m = SITUATION_ID_RE.match(scenario_id)
    return (m["slug"], m["hash"]) if m else None


def _scenario(body: dict[str, Any], source: str) -> Scenario:
    try:
        return Scenario.model_validate(body, context=SCENARIO_CONTEXT)
    except ValidationError as exc:
        raise_validation(source, exc)
    raise AssertionError("unreachable")


def _without_sizes(scenario: Scenario) -> Scenario:
    """The scenario without ship sizes: what the id hash is taken over, so a situation keeps the
    id it had before dimensions were imported (the sizes are still part of every run id)."""
    own = scenario.own_ship.model_copy(update={"length_m": None, "beam_m": None})
    obstacles = [o.model_copy(update={"length_m": None, "beam_m": None}) for o in scenario.obstacles]
    return scenario.model_copy(update={"own_ship": own, "obstacles": obstacles})


def situation_to_scenario(
    data: dict[str, Any],
    source: str,
    *,
    navigator: str | NavigatorKind = "mvff",
    dt_min: float = 0.1,
    duration_min: float | None = None,
    settings: ImportSettings = ImportSettings(),
    warn: Callable[[str], None] | None = None,
) -> Scenario:
    """Convert parsed TrafficSituation JSON into a Scenario; raise InputError naming the JSON path.

    warn: called with one line per key read but not used (`situation_forms.extra_key_notes`:
    keys trafficgen's models allow as extras, an `environment` block), each starting with the
    source; None issues them as Python warnings (UserWarning).

    duration_min: None gives the own ship's route time x `settings.duration_margin`, rounded up to
    whole minutes and clamped to [`duration_floor_min`, `duration_cap_min`] (trafficgen's 30 min
    own-ship route -> 45 min).
    The id is `ms-<title slug>-<hash>`, the hash taken over the scenario's content with the
    navigator kind and the ship sizes left out, so one situation keeps one id under every
    navigator and the id it had before sizes were imported.
    """
    try:
        kind = NavigatorKind(navigator)
    except ValueError:
        raise InputError(source, "navigator", f"one of {[k.value for k in NavigatorKind]}", navigator) from None
    parsed = parse_situation(data, source)
    for note in parsed.notes:
        if warn is None:
            warnings.warn(f"{source}: {note}", UserWarning, stacklevel=2)
        else:
            warn(f"{source}: {note}")
    title, description, own, targets = parsed.title, parsed.description, parsed.own, parsed.targets
    origin = _start_latlon(own, source)
    own_spec, own_route_min = _own_ship(own, origin, settings, source)
    obstacles = []
    seen: set[str] = set()
    for i, track in enumerate(targets):
        obstacle = _target(track, i, origin, source)
        if obstacle["id"] in seen:
            raise InputError(source, f"{track.path}.static.id", "a ship id unique among the targets", obstacle["id"])
        seen.add(obstacle["id"])
        obstacles.append(obstacle)
    if duration_min is None:
        # Whole minutes: the route time carries the spherical-earth rounding of the projection.
        # Capped before rounding: a crawling own ship (sog 1e-308) has an infinite route time.
        duration_min = float(max(settings.duration_floor_min, math.ceil(
            min(settings.duration_cap_min, settings.duration_margin * own_route_min))))
    body = {
        "title": title,
        "description": description,
        "duration_min": duration_min,
        "dt_min": dt_min,
        "origin": {"lat_deg": origin[0], "lon_deg": origin[1]},
        "own_ship": own_spec,
        "obstacles": obstacles,
    }
    draft = _scenario({**body, "id": "pending"}, source)
    digest = _without_sizes(draft.with_navigator(NavigatorKind.MVFF)).content_hash()[:SITUATION_ID_HASH_LEN]
    scenario = _scenario({**body, "id": f"{SITUATION_ID_PREFIX}-{_slug(title)}-{digest}"}, source)
    return with_navigator(scenario, kind)


def load_situation(
    path: str | Path,
    *,
    navigator: str | NavigatorKind = "mvff",
    dt_min: float = 0.1,
    duration_min: float | None = None,
    settings: ImportSettings = ImportSettings(),
    warn: Callable[[str], None] | None = None,
) -> Scenario:
    """Read a TrafficSituation JSON file and convert it (see `situation_to_scenario`)."""
    path = Path(path)
    raw = read_input_bytes(path, "a TrafficSituation JSON file")
    data = parse_json(raw, str(path))
    return situation_to_scenario(
        data, str(path), navigator=navigator, dt_min=dt_min, duration_min=duration_min, settings=settings,
        warn=warn,
    )
