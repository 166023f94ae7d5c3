"""Pydantic models of the two forms of DNV maritime-schema TrafficSituation JSON we read.

Only the fields the converter uses are declared, and those strictly (real JSON numbers, no numeric
strings, finite, latitude in [-90, 90], longitude in [-180, 180], speeds >= 0, angles in
[0, 360]). Every other key is allowed and ignored: trafficgen adds static data (dimensions, ship
type, navStatus, ...) and the schema allows extension keys.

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

from pydantic import BaseModel, ConfigDict, Field, field_validator

LatDeg = Annotated[float, Field(ge=-90.0, le=90.0, allow_inf_nan=False)]
LonDeg = Annotated[float, Field(ge=-180.0, le=180.0, allow_inf_nan=False)]
SpeedKn = Annotated[float, Field(ge=0.0, allow_inf_nan=False)]
# Both schemas declare course and heading as 0..360 inclusive.
AngleDeg = Annotated[float, Field(ge=0.0, le=360.0, allow_inf_nan=False)]


class _Json(BaseModel):
    model_config = ConfigDict(extra="allow", strict=True, frozen=True, allow_inf_nan=False)


class _Static(_Json):
    """Static ship data; only the identifier and the name are used (to name the obstacle)."""

    id: str | None = None
    name: str | None = None

    @field_validator("id", mode="before")
    @classmethod
    def _id_as_text(cls, value: Any) -> Any:
        # trafficgen 0.9 writes an integer id, maritime-schema 0.0.7 a UUID string.
        if isinstance(value, int) and not isinstance(value, bool):
            return str(value)
        return value


# --- trafficgen 0.9 / maritime-schema 0.2 ----------------------------------------------------


class TgPosition(_Json):
    lat: LatDeg
    lon: LonDeg


class TgDataPoint(_Json):
    value: SpeedKn | None = None


class TgRouteData(_Json):
    sog: TgDataPoint | None = None


class TgLeg(_Json):
    sog: SpeedKn | None = None
    data: TgRouteData | None = None


class TgWaypoint(_Json):
    position: TgPosition
    leg: TgLeg | None = None


class TgInitial(_Json):
    position: TgPosition | None = None
    sog: SpeedKn | None = None
    cog: AngleDeg | None = None
    heading: AngleDeg | None = None


class TgShip(_Json):
    static: _Static | None = None
    initial: TgInitial | None = None
    waypoints: list[TgWaypoint] | None = None


class TgSituation(_Json):
    schemaVersion: str | None = None
    trafficgenVersion: str | None = None
    title: str | None = None
    description: str | None = None
    ownShip: TgShip
    targetShips: list[TgShip] | None = None


# --- maritime-schema 0.0.7 ---------------------------------------------------------------------


class MsPosition(_Json):
    latitude: LatDeg
    longitude: LonDeg


class MsDataPoint(_Json):
    value: SpeedKn | None = None


class MsData(_Json):
    sog: MsDataPoint | None = None


class MsWaypoint(_Json):
    position: MsPosition
    data: MsData | None = None


class MsInitial(_Json):
    position: MsPosition | None = None
    sog: SpeedKn | None = None
    cog: AngleDeg | None = None
    heading: AngleDeg | None = None


class MsShip(_Json):
    static: _Static | None = None
    initial: MsInitial | None = None
    waypoints: list[MsWaypoint] | None = None


class MsSituation(_Json):
    title: str | None = None
    description: str | None = None
    ownShip: MsShip
    targetShips: list[MsShip] | None = None
