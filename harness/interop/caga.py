"""maritime-schema's CAGA output format: export a stored run in it, and read a run given in it
as recorded tracks (judged by `mvff judge FILE.json`).

The schema is the published `schema/caga/output_schema.json` (copy and origin in
harness/data/maritime_schema/); every file written is validated against it with `jsonschema`
before it is committed, and every file read is validated before anything else.

Export of a run: `simulationData` holds the ships' states per step (own ship and targets:
position WGS-84 through the scenario's origin, SOG kn, COG and heading deg) and `cagaData` what
the navigator under test saw: per step and target the range and DCPA in metres, TCPA in seconds
(the schema's units: its examples and the configuration's `vendor_minimum_distance_to_targets`
are metres, TCPA is "in seconds"), and the encounter type. Times are ISO 8601 from `start_time`
(the scenario has none; default 2000-01-01T00:00:00Z, stated in the file). Ids are UUIDs (the
schema's format), derived from the run id and ship id; each ship's mvff id is kept beside it as
`mvffId` (the schema allows additional properties there).

Import for judging: own ship and targets from `simulationData.timeSeriesData`; the recording's
id is the file name. A CAGA file has no rudder, so the rudder oracles are not judged.
"""

from __future__ import annotations

import json
import uuid
from datetime import datetime, timedelta, timezone
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from harness.atomic_files import write_text_atomic
from harness.trajectory_geometry import own_velocity_kn
from harness.tracks.layout import RecordingMeta
from harness.tracks.reader import Recording, recording_from_frame
from mvff.errors import InputError, parse_json, read_input_bytes
from mvff.scenario import OWN_SHIP_ID
from mvff.units import ne_nm_to_latlon

DEFAULT_START = datetime(2000, 1, 1, tzinfo=timezone.utc)
M_PER_NM = 1852.0
_NAMESPACE = uuid.UUID("6f1c3c2e-27a0-4c1e-9a8e-6d7666662701")
ENCOUNTER_LABEL = {"head-on": "Head-on", "crossing-give-way": "Crossing give-way",
                   "crossing-stand-on": "Crossing stand-on", "overtaking-give-way": "Overtaking give-way",
                   "overtaking-stand-on": "Overtaking stand-on", "no-risk": "No Risk"}


@lru_cache(maxsize=1)
def output_schema() -> dict[str, Any]:
    text = resources.files("harness.data").joinpath("maritime_schema/caga_output_schema.json").read_text("utf-8")
    return json.loads(text)


def schema_errors(document: Any) -> list[str]:
    """Every violation of the published CAGA output schema (formats checked too), as 'path: message'."""
    import jsonschema

    validator = jsonschema.Draft202012Validator(output_schema(), format_checker=jsonschema.FormatChecker())
    # Messages are cut: an anyOf failure repeats the whole failing value.
    return [f"{'/'.join(map(str, e.absolute_path)) or '<document>'}: {e.message[:300]}"
            for e in sorted(validator.iter_errors(document), key=lambda e: list(map(str, e.absolute_path)))]


def _iso(t: datetime) -> str:
    return t.strftime("%Y-%m-%dT%H:%M:%S.%fZ")


def _ship_uuid(run_id: str, ship: str) -> str:
    return str(uuid.uuid5(_NAMESPACE, f"{run_id}/{ship}"))


def _position(lat: float, lon: float) -> dict[str, float]:
    return {"latitude": float(lat), "longitude": float(lon)}


def _finite(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


def caga_document(traj, i: int, run_id: str, encounters, cpa, navigator: tuple[str, str],
                  start_time: datetime = DEFAULT_START) -> dict[str, Any]:
    """The CAGA output document of run i of a (restored or simulated) trajectory.

    encounters: (M,) encounter types of its targets; cpa: (tcpa_min (M, T), dcpa_nm (M, T))."""
    sc = traj.scenarios[i]
    active = np.flatnonzero(traj.active()[i])
    lat0, lon0 = sc.origin.lat_deg, sc.origin.lon_deg
    olat, olon = ne_nm_to_latlon(traj.own_north_nm[i], traj.own_east_nm[i], lat0, lon0)
    tlat, tlon = ne_nm_to_latlon(traj.target_north_nm[i], traj.target_east_nm[i], lat0, lon0)
    vn, ve = own_velocity_kn(traj)
    cog = np.degrees(np.arctan2(ve[i], vn[i])) % 360.0
    sog = np.hypot(vn[i], ve[i])
    dist_nm = traj.target_distance_nm()[i]
    ids = traj.target_ids(i)
    own_id = _ship_uuid(run_id, OWN_SHIP_ID)
    caga_steps, sim_steps = [], []
    for k in active:
        when = _iso(start_time + timedelta(minutes=float(traj.t_min[k])))
        detected, simulated = [], []
        for j, tid in enumerate(ids):
            base = {"id": _ship_uuid(run_id, tid), "mvffId": tid, "position": _position(tlat[j, k], tlon[j, k]),
                    "sog": float(traj.target_speed_kn[i, j, k]), "cog": float(traj.target_course_deg[i, j, k]) % 360.0}
            simulated.append({**base, "navStatus": "Under way using engine"})
            detected.append({**base, "encounterType": ENCOUNTER_LABEL.get(str(encounters[j])),
                             "distanceToTarget": float(dist_nm[j, k] * M_PER_NM),
                             "dcpa": _finite(cpa[1][j, k] * M_PER_NM), "tcpa": _finite(cpa[0][j, k] * 60.0)})
        caga_steps.append({"time": when, "targetShips": detected})
        sim_steps.append({"time": when, "ownShip": {
            "id": own_id, "mvffId": OWN_SHIP_ID, "position": _position(olat[k], olon[k]), "sog": float(sog[k]),
            "cog": float(cog[k]), "heading": float(traj.own_heading_deg[i, k]) % 360.0,
            "navStatus": "Under way using engine"}, "targetShips": simulated})
    end = start_time + timedelta(minutes=float(traj.t_min[active[-1]]))
    return {
        "creationTime": _iso(end),
        "cagaData": {"configuration": {"name": navigator[0], "vendor": "mvff", "version": navigator[1],
                                       "mvffRunId": run_id, "mvffScenarioId": sc.id,
                                       "mvffStartTimeNote": f"times count from {_iso(start_time)}, chosen by the exporter"},
                     "timeSeriesData": caga_steps},
        "simulationData": {"configuration": {"name": "mvff batch simulator", "vendor": "mvff", "version": navigator[1]},
                           "timeSeriesData": sim_steps},
    }


def export_stored_run(run_dir: str | Path, run_id: str, path: str | Path, start_time: datetime = DEFAULT_START) -> Path:
    """Write stored run `run_id` of `run_dir` as a CAGA output JSON, validated before it is written."""
    from harness.storage import load_stored_runs, restore_trajectories
    from harness.storage.runs import dataset_dir

    stored = load_stored_runs(Path(run_dir))
    rows = stored.runs[stored.runs["run_id"] == run_id]
    if len(rows) != 1:
        raise InputError(str(run_dir), "run_id", "the id of one stored run", f"{run_id} ({len(rows)} matches)")
    traj = next(restore_trajectories(dataset_dir(Path(run_dir)), rows)).trajectory
    targets = json.loads(rows["targets_json"].iat[0]) if "targets_json" in rows else []
    encounters = [t.get("encounter") for t in targets] or [None] * traj.max_targets
    from harness.oracles import default_oracle_config
    from harness.oracles.analysis import analyse

    an = analyse(traj, default_oracle_config())
    doc = caga_document(traj, 0, run_id, encounters, (an.tcpa_min[0], an.dcpa_nm[0]),
                        (str(rows["navigator"].iat[0]), str(rows["navigator_version"].iat[0])), start_time)
    errors = schema_errors(doc)
    if errors:   # a bug of the exporter, not of the input: never write a file that does not validate
        raise RuntimeError("CAGA export does not validate against the published schema: " + "; ".join(errors[:5]))
    return write_text_atomic(Path(path), json.dumps(doc, indent=1) + "\n")


def _ship_rows(step_time: float, ship: dict[str, Any]) -> dict[str, Any]:
    return {"t_s": step_time, "ship_id": str(ship.get("mvffId", ship["id"])), "lat_deg": ship["position"]["latitude"],
            "lon_deg": ship["position"]["longitude"], "cog_deg": ship["cog"], "sog_kn": ship["sog"],
            "heading_deg": ship.get("heading") if ship.get("heading") is not None else float("nan")}


def _time_s(value: Any, field: str, source: str) -> float:
    if isinstance(value, bool):
        raise InputError(source, field, "an ISO 8601 time or an integer", value)
    if isinstance(value, int):
        return float(value)
    t = pd.to_datetime(value, format="ISO8601", utc=True, errors="coerce")
    if pd.isna(t):
        raise InputError(source, field, "an ISO 8601 time", value)
    return (t - pd.Timestamp("1970-01-01", tz="UTC")).total_seconds()


def read_caga_recording(path: Path) -> Recording:
    """A CAGA output file's simulated ships as a Recording (own ship = `simulationData`'s ownShip)."""
    import hashlib

    source = str(path)
    raw = read_input_bytes(path, "a maritime-schema CAGA output JSON")
    doc = parse_json(raw, source)
    errors = schema_errors(doc)
    if errors:
        raise InputError(source, errors[0].split(":")[0], "a document valid against maritime-schema's CAGA output schema",
                         errors[0].split(": ", 1)[-1] + (f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""))
    sim = doc.get("simulationData")
    if not sim or not sim.get("timeSeriesData"):
        raise InputError(source, "simulationData.timeSeriesData", "the ships' time series (own ship and targets)",
                         "none")
    rows = []
    own_ids = set()
    for k, step in enumerate(sim["timeSeriesData"]):
        t = _time_s(step["time"], f"simulationData.timeSeriesData.{k}.time", source)
        rows.append(_ship_rows(t, step["ownShip"]))
        own_ids.add(rows[-1]["ship_id"])
        rows += [_ship_rows(t, ship) for ship in step["targetShips"]]
    if len(own_ids) != 1:
        raise InputError(source, "simulationData.timeSeriesData.*.ownShip.id", "one own ship", sorted(own_ids)[:5])
    stem = "".join(c if c.isalnum() or c in "._-" else "-" for c in path.stem.lower()).strip("._-") or "caga"
    meta = RecordingMeta(id=stem[:128], own_ship_id=own_ids.pop(), static_below_kn=0.0,
                         description=f"maritime-schema CAGA output {path.name}")
    frame = pd.DataFrame(rows).astype({"t_s": float, "lat_deg": float, "lon_deg": float, "cog_deg": float,
                                       "sog_kn": float, "heading_deg": float})
    return recording_from_frame(frame, meta, source, hashlib.sha256(raw).hexdigest())
