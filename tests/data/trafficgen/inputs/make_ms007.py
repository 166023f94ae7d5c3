"""Writes the maritime-schema 0.0.7 fixtures with that package's own models (provenance only).

maritime-schema is not a dependency of mvff; install it aside to rerun, for example
`pip install --no-deps --target <dir> maritime-schema==0.0.7` and `PYTHONPATH=<dir>` (it needs
pyproj, which trafficgen already brings). Run from tests/data/trafficgen.
"""

import json
import uuid

from maritime_schema.types.caga import Data, DataPoint, Initial, OwnShip, Position, ShipStatic, TargetShip
from maritime_schema.types.caga import TrafficSituation, Waypoint

from mvff.units import ne_nm_to_latlon

LAT0, LON0 = 58.0, 10.0
NS = uuid.UUID("00000000-0000-0000-0000-000000000000")


def pos(north_nm, east_nm):
    lat, lon = ne_nm_to_latlon(north_nm, east_nm, LAT0, LON0)
    return Position(latitude=round(float(lat), 8), longitude=round(float(lon), 8))


def static(name):
    return ShipStatic(id=uuid.uuid5(NS, name), name=name, length=150.0, width=25.0)


def wp(north_nm, east_nm, sog_kn=None):
    data = None if sog_kn is None else Data(sog=DataPoint(value=sog_kn))
    return Waypoint(position=pos(north_nm, east_nm), data=data)


def initial(north_nm, east_nm, sog_kn, course_deg):
    return Initial(position=pos(north_nm, east_nm), sog=sog_kn, cog=course_deg, heading=course_deg)


def dump(situation, name, drop_target_waypoints=False):
    data = json.loads(situation.model_dump_json(by_alias=True, exclude_none=True))
    if drop_target_waypoints:
        for target in data["targetShips"]:
            target.pop("waypoints")
    with open(name, "w", encoding="utf-8") as f:
        json.dump(data, f, indent=2)
        f.write("\n")


dump(
    TrafficSituation(
        title="CR-GW, OT-SO",
        description="crossing-give-way (T1), overtaking-stand-on (T2); maritime-schema 0.0.7 form",
        own_ship=OwnShip(
            static=static("OWN"),
            initial=initial(0.0, 0.0, 12.0, 0.0),
            waypoints=[wp(0.0, 0.0, 12.0), wp(6.0, 0.0, 12.0), wp(6.0, 4.0)],
        ),
        target_ships=[
            TargetShip(
                static=static("T1"),
                initial=initial(3.0, 3.0, 12.0, 270.0),
                waypoints=[wp(3.0, 3.0, 12.0), wp(3.0, -3.0, 6.0), wp(3.0, -6.0)],
            ),
            # No waypoints given: the package writes two, 10 km along cog, without speeds.
            TargetShip(static=static("T2"), initial=initial(-2.0, 0.2, 16.0, 0.0)),
        ],
    ),
    "ms007_crossing_overtaking.json",
)
dump(
    TrafficSituation(
        title="HO",
        description="head-on (T1); maritime-schema 0.0.7 form, target given by initial state only",
        own_ship=OwnShip(static=static("OWN"), initial=initial(0.0, 0.0, 10.0, 0.0)),
        target_ships=[TargetShip(static=static("T1"), initial=initial(6.0, 0.1, 10.0, 180.0))],
    ),
    "ms007_head_on.json",
    drop_target_waypoints=True,
)
