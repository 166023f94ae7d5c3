"""Pydantic models of the two forms of DNV maritime-schema TrafficSituation JSON we read.

Every key of the schemas is declared (trafficgen 0.9.1's pydantic models and the published
maritime-schema 0.2.0 JSON Schema; tests/harness/interop/test_schema_conformance.py checks both)
and any other key is an error, so a misspelt key (`targetShip` for `targetShips`, `sgo` for `sog`
in one leg) is reported rather than read as "absent". The exception is where trafficgen's own
models take undeclared keys (`ShipStatic`, `GeoPosition`: `extra="allow"`) and where the published
schema declares an open map (a leg's `data` channels): there an unknown key is accepted with a
warning naming it (`_OpenJson`). The fields the converter uses are typed strictly (real JSON numbers, no numeric strings,
finite, latitude in [-90, 90], longitude in [-180, 180], speeds in [0, PLAUSIBLE_SPEED_KN],
angles in [0, 360], ship dimensions within mvff's bounds); descriptive fields it does not use (ship type, navStatus,
turn radius, XTDs, interpolation settings, ...) are accepted with any value and ignored.

Field names are the JSON (camelCase) keys, so pydantic's error locations are JSON paths.

- `Tg*`: what trafficgen 0.9 writes (`schemaVersion` "0.2.0"). Positions are {lat, lon}; speeds
  are `waypoints[i].leg.sog` (knots; `leg.data.sog.value` is also read). trafficgen drops
  `initial.position`, `initial.sog` and `initial.cog` from its output (they duplicate the first
  waypoint), but hand-written files may carry them, so they are declared.
- `Ms*`: the PyPI package `maritime-schema` 0.0.7 (`maritime_schema.types.caga`). Positions are
  {latitude, longitude}; `initial` carries position, sog, cog and heading; waypoint speeds are
  `waypoints[i].data.sog.value` (knots).
"""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import ConfigDict, Field, field_validator

from mvff.strict import StrictTypesModel
from mvff.scenario import PLAUSIBLE_BEAM_M, PLAUSIBLE_LENGTH_M, PLAUSIBLE_SPEED_KN

LatDeg = Annotated[float, Field(ge=-90.0, le=90.0, allow_inf_nan=False)]
LonDeg = Annotated[float, Field(ge=-180.0, le=180.0, allow_inf_nan=False)]
SpeedKn = Annotated[float, Field(ge=0.0, le=PLAUSIBLE_SPEED_KN, allow_inf_nan=False)]
# Both schemas declare course and heading as 0..360 inclusive.
AngleDeg = Annotated[float, Field(ge=0.0, le=360.0, allow_inf_nan=False)]


class _Json(StrictTypesModel):
    """A foreign JSON object read as it came: no type conversion, no unknown key, no NaN."""


class _OpenJson(_Json):
    """An object whose upstream model takes keys it does not declare: trafficgen 0.9.1's
    `ShipStatic` and `GeoPosition` are `extra="allow"`. Such keys are kept (`model_extra`) so
    the reader can warn naming each one (`situation_forms.extra_keys`); a key anywhere else that
    no schema declares is still an error."""

    model_config = ConfigDict(extra="allow")


# Ship dimensions in metres, bounded like a scenario's length_m / beam_m.
LengthM = Annotated[float, Field(gt=0.0, le=PLAUSIBLE_LENGTH_M, allow_inf_nan=False)]
BeamM = Annotated[float, Field(gt=0.0, le=PLAUSIBLE_BEAM_M, allow_inf_nan=False)]


class TgDimensions(_Json):
    """trafficgen 0.9's `static.dimensions`: length and width (beam) are read; height, draught and
    a, b, c, d (the distances from the CCRP to bow, stern, port and starboard) are accepted and
    not used (mvff's ships have a length and a beam only)."""

    length: LengthM | None = None
    width: BeamM | None = None
    height: Any = None
    draught: Any = None
    a: Any = None
    b: Any = None
    c: Any = None
    d: Any = None


class _Static(_OpenJson):
    """Static ship data; the identifier and name (to name the obstacle) and the dimensions
    (trafficgen 0.9: `dimensions.length/width`, maritime-schema 0.0.7: `length`, `width`) are
    used, as the ship's length_m and beam_m.

    Declared: the keys of trafficgen 0.9's ShipStatic, of the published maritime-schema 0.2.0
    JSON Schema's ShipStatic (stationType, positionFixingDevice, initDelay) and of
    maritime-schema 0.0.7's ShipStatic. Other keys are kept and warned about (`_OpenJson`).
    """

    id: str | None = None
    name: str | None = None
    mmsi: Any = None
    imo: Any = None
    callSign: Any = None
    dimensions: TgDimensions | None = None
    length: LengthM | None = None
    width: BeamM | None = None
    height: Any = None
    draught: Any = None
    speedMax: Any = None
    shipType: Any = None
    pathType: Any = None
    sogMin: Any = None
    sogMax: Any = None
    mmsiNumber: Any = None
    stationType: Any = None
    positionFixingDevice: Any = None
    initDelay: Any = None

    @field_validator("id", mode="before")
    @classmethod
    def _id_as_text(cls, value: Any) -> Any:
        # trafficgen 0.9 writes an integer id, maritime-schema 0.0.7 a UUID string.
        if isinstance(value, int) and not isinstance(value, bool):
            return str(value)
        return value


# --- trafficgen 0.9 / maritime-schema 0.2 ----------------------------------------------------


class TgPosition(_OpenJson):
    lat: LatDeg
    lon: LonDeg


class TgDataPoint(_Json):
    value: SpeedKn | None = None
    interpStart: Any = None
    interpEnd: Any = None
    interpMethod: Any = None


class TgRouteData(_OpenJson):
    """A leg's named data channels. The published 0.2.0 JSON Schema declares them as a map of
    DataPoints ("common keys: sog, heading; custom string keys are also supported"); mvff reads
    `sog` and warns naming any other channel, which it does not use."""

    sog: TgDataPoint | None = None


class TgLeg(_Json):
    sog: SpeedKn | None = None
    data: TgRouteData | None = None
    starboardXtd: Any = None
    portsideXtd: Any = None


class TgWaypoint(_Json):
    position: TgPosition
    turnRadius: Any = None
    leg: TgLeg | None = None


class TgInitial(_Json):
    position: TgPosition | None = None
    sog: SpeedKn | None = None
    cog: AngleDeg | None = None
    heading: AngleDeg | None = None
    navStatus: Any = None


class TgShip(_Json):
    static: _Static | None = None
    initial: TgInitial | None = None
    waypoints: list[TgWaypoint] | None = None


class TgSituation(_Json):
    """trafficgen 0.9.1 writes `schemaVersion` and `trafficgenVersion`; the published
    maritime-schema 0.2.0 JSON Schema names the version `version` and adds `environment` (wind,
    current, waves, visibility), which mvff does not model: the reader warns naming its keys."""

    schemaVersion: str | None = None
    trafficgenVersion: str | None = None
    version: str | None = None
    title: str | None = None
    description: str | None = None
    startTime: Any = None
    environment: dict[str, Any] | None = None
    ownShip: TgShip
    targetShips: list[TgShip] | None = None


# --- maritime-schema 0.0.7 ---------------------------------------------------------------------


class MsPosition(_Json):
    latitude: LatDeg
    longitude: LonDeg


class MsDataPoint(_Json):
    value: SpeedKn | None = None
    interpStart: Any = None
    interpEnd: Any = None
    interpMethod: Any = None


class MsData(_Json):
    sog: MsDataPoint | None = None


class MsWaypoint(_Json):
    position: MsPosition
    turnRadius: Any = None
    data: MsData | None = None


class MsInitial(_Json):
    position: MsPosition | None = None
    sog: SpeedKn | None = None
    cog: AngleDeg | None = None
    heading: AngleDeg | None = None
    navStatus: Any = None


class MsShip(_Json):
    static: _Static | None = None
    initial: MsInitial | None = None
    waypoints: list[MsWaypoint] | None = None


class MsSituation(_Json):
    title: str | None = None
    description: str | None = None
    startTime: Any = None
    ownShip: MsShip
    targetShips: list[MsShip] | None = None
