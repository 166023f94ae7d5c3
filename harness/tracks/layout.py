"""The documented column layout of a recorded-track file and its metadata sidecar.

One row per ship per fix. Columns (CSV header or Parquet field names; any other column is an
error, so a misspelt `sog_kts` is never silently ignored):

- time: exactly one of `t_s` (seconds, any epoch, a number) or `time_utc` (ISO 8601 text);
- `ship_id`: text, the ship's identity (an MMSI, a name);
- position: exactly one pair of `lat_deg`, `lon_deg` (WGS-84) or `north_nm`, `east_nm` (a local
  flat frame);
- `cog_deg` (compass, [0, 360]), `sog_kn` (>= 0): course and speed over ground;
- optional `heading_deg` (compass; empty = not known, then course over ground is used, stated);
- optional `rudder_deg` (+ = starboard; only then can the rudder oracles be judged, given limits
  in the metadata).

Metadata: `<file>.meta.json` beside the file (or `--own-ship` on the command line), validated
strictly (`RecordingMeta`).
"""

from __future__ import annotations

from typing import Annotated

from pydantic import Field

from mvff.strict import StrictTypesModel

TIME_COLUMNS = ("t_s", "time_utc")
POSITION_COLUMNS = (("lat_deg", "lon_deg"), ("north_nm", "east_nm"))
REQUIRED_COLUMNS = ("ship_id", "cog_deg", "sog_kn")
OPTIONAL_COLUMNS = ("heading_deg", "rudder_deg")
TRACK_COLUMNS = (TIME_COLUMNS + ("ship_id",) + POSITION_COLUMNS[0] + POSITION_COLUMNS[1]
                 + ("cog_deg", "sog_kn") + OPTIONAL_COLUMNS)

# A fix farther than this from the previous one than `max_speed_kn` allows is a jump.
DEFAULT_MAX_SPEED_KN = 60.0
DEFAULT_MAX_GAP_S = 120.0
# A target whose speed over ground stays at most this over the whole window is a static obstacle.
DEFAULT_STATIC_BELOW_KN = 0.5

_ID = r"^[a-z0-9][a-z0-9._-]{0,127}$"


class _Strict(StrictTypesModel):
    """Metadata read as it came: no type conversion, no unknown key, no NaN."""


class LatLon(_Strict):
    lat_deg: Annotated[float, Field(ge=-90.0, le=90.0)]
    lon_deg: Annotated[float, Field(ge=-180.0, le=180.0)]


class RudderLimits(_Strict):
    """The recorded ship's steering limits: only with them are the rudder oracles judged."""

    rudder_limit_deg: Annotated[float, Field(gt=0.0, le=90.0)]
    rudder_rate_limit_deg_per_min: Annotated[float, Field(gt=0.0, le=600.0)]


class RecordingMeta(_Strict):
    """What a recording needs besides its rows.

    id: the recording's id (becomes the scenario id of its run); own_ship_id: the ship judged;
    origin: the local frame's origin for lat/lon files (default: own ship's first fix in the
    window); dt_s: the judging step the tracks are resampled to (default: own ship's median
    sampling interval); start_s / end_s: the judging window on the file's time axis (default:
    the span every ship covers); max_gap_s: the longest gap between fixes bridged by
    interpolation (longer is an error); max_speed_kn: a fix implying a faster move from the
    previous one is a jump (an error); static_below_kn: a target never faster than this is
    judged as a static obstacle (0: only a target that never moves); rudder: steering limits,
    for recordings with `rudder_deg`.
    """

    id: Annotated[str, Field(pattern=_ID)]
    own_ship_id: Annotated[str, Field(min_length=1, max_length=64)]
    description: Annotated[str, Field(max_length=10_000)] = ""
    origin: LatLon | None = None
    dt_s: Annotated[float, Field(gt=0.0, le=300.0)] | None = None
    start_s: float | None = None
    end_s: float | None = None
    max_gap_s: Annotated[float, Field(gt=0.0, le=3600.0)] = DEFAULT_MAX_GAP_S
    max_speed_kn: Annotated[float, Field(gt=0.0, le=100.0)] = DEFAULT_MAX_SPEED_KN
    static_below_kn: Annotated[float, Field(ge=0.0, le=5.0)] = DEFAULT_STATIC_BELOW_KN
    rudder: RudderLimits | None = None
