"""Each AIS encounter written two ways (docs/recorded_tracks.md):

- a recorded-track file (harness.tracks.layout) of the pair over the encounter's window, with
  the real own ship as `own_ship_id`, judged by `mvff judge`;
- an AIS replay scenario: the real target follows its recorded track (a route whose legs are the
  grid steps, each at the speed that covers it in one step, so it is where it was at every grid
  time), and own ship starts where and as the real one did (position, COG, SOG) and is steered
  by the navigator under test (`mvff run FILE --navigator NAME`). Its route is the real own ship's
  start and end point of the window (where it went, without its manoeuvre).

Both ships of an encounter are written as own ship in turn: each has its own COLREG role.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from harness.ais.encounters import Encounter
from harness.ais.tracks import AisTracks
from harness.tracks.layout import LatLon, RecordingMeta
from mvff.scenario import MAX_WAYPOINTS, Scenario
from mvff.scenario_io import scenario_from_dict
from mvff.units import latlon_to_ne_nm

# The simulation step of replay scenarios (the scenarios' default).
REPLAY_DT_MIN = 0.1


class ReplayNotPossible(ValueError):
    """An encounter view whose target cannot be scripted as a route (the command says so and
    writes its recorded track only)."""


def _rows(tracks: AisTracks, seg: int, sl: slice, ship_id: str) -> pd.DataFrame:
    return pd.DataFrame({
        "t_s": tracks.t_s[sl], "ship_id": ship_id, "lat_deg": tracks.lat_deg[seg, sl], "lon_deg": tracks.lon_deg[seg, sl],
        "cog_deg": tracks.cog_deg[seg, sl], "sog_kn": tracks.sog_kn[seg, sl], "heading_deg": tracks.heading_deg[seg, sl]})


def encounter_views(enc: Encounter) -> list[tuple[int, int]]:
    return [(enc.a, enc.b), (enc.b, enc.a)]


def view_id(tracks: AisTracks, enc: Encounter, own: int) -> str:
    return f"{enc.id(tracks)}-own-{tracks.segment_ids[own]}".lower()


def recorded_tracks(tracks: AisTracks, enc: Encounter, own: int, target: int) -> tuple[pd.DataFrame, RecordingMeta]:
    """The recorded-track rows and metadata of one view of an encounter (write with
    harness.tracks.writer.write_tracks)."""
    sl = slice(enc.i_start, enc.i_end + 1)
    frame = pd.concat([_rows(tracks, own, sl, tracks.mmsi[own]), _rows(tracks, target, sl, tracks.mmsi[target])],
                      ignore_index=True)
    dt = float(tracks.t_s[1] - tracks.t_s[0])
    meta = RecordingMeta(
        id=view_id(tracks, enc, own), own_ship_id=tracks.mmsi[own], dt_s=dt,
        origin=LatLon(lat_deg=float(tracks.lat_deg[own, enc.i_start]), lon_deg=float(tracks.lon_deg[own, enc.i_start])),
        description=f"AIS encounter of MMSI {tracks.mmsi[own]} with {tracks.mmsi[target]} "
                    f"(harness.ais), CPA {enc.min_range_nm:.3f} nm at t = {tracks.t_s[enc.i_cpa]:.0f} s UTC")
    return frame, meta


def replay_scenario(tracks: AisTracks, enc: Encounter, own: int, target: int) -> Scenario:
    sl = slice(enc.i_start, enc.i_end + 1)
    origin = (float(tracks.lat_deg[own, enc.i_start]), float(tracks.lon_deg[own, enc.i_start]))
    t = tracks.t_s[sl]
    tn, te = latlon_to_ne_nm(tracks.lat_deg[target, sl], tracks.lon_deg[target, sl], *origin)
    on, oe = latlon_to_ne_nm(tracks.lat_deg[own, sl], tracks.lon_deg[own, sl], *origin)
    # At most MAX_WAYPOINTS route points: a longer window keeps every k-th grid point.
    stride = int(np.ceil(t.size / MAX_WAYPOINTS))
    keep = np.arange(0, t.size, stride)
    if keep[-1] != t.size - 1:
        keep = np.append(keep, t.size - 1)
    legs = np.hypot(np.diff(tn[keep]), np.diff(te[keep]))
    hours = np.diff(t[keep]) / 3600.0
    speeds = legs / hours
    if np.any(legs <= 1e-9):
        # A route leg of zero length has no speed that keeps the target's timing.
        raise ReplayNotPossible(f"target {tracks.mmsi[target]} stops over a grid step")
    route = [{"north_nm": float(tn[k]), "east_nm": float(te[k]),
              **({"speed_kn": float(speeds[i])} if i < len(speeds) else {})} for i, k in enumerate(keep)]
    duration_min = float(t[-1] - t[0]) / 60.0
    body = {
        "id": view_id(tracks, enc, own) + "-replay",
        "title": f"AIS replay: MMSI {tracks.mmsi[target]} as recorded, own ship from MMSI {tracks.mmsi[own]}'s start",
        "description": (f"Target {tracks.mmsi[target]} follows its recorded AIS track (harness.ais.export); own ship starts "
                        f"at MMSI {tracks.mmsi[own]}'s recorded position, COG and SOG and is the navigator under test. "
                        f"Window {t[0]:.0f} .. {t[-1]:.0f} s UTC." + (f" Route thinned to every {stride}th grid point."
                                                                     if stride > 1 else "")),
        "duration_min": duration_min, "dt_min": REPLAY_DT_MIN,
        "origin": {"lat_deg": origin[0], "lon_deg": origin[1]},
        "own_ship": {"north_nm": 0.0, "east_nm": 0.0, "heading_deg": float(tracks.cog_deg[own, enc.i_start]) % 360.0,
                     "speed_kn": float(tracks.sog_kn[own, enc.i_start]),
                     "waypoints": [{"north_nm": 0.0, "east_nm": 0.0},
                                   {"north_nm": float(on[-1]), "east_nm": float(oe[-1])}]},
        "obstacles": [{"id": tracks.mmsi[target], "kind": "moving", "route": route}],
    }
    return scenario_from_dict(body, f"AIS encounter {enc.id(tracks)}")
