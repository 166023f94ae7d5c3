"""A stored run's steps as a recorded-track file: own ship and its targets as `mvff judge`
reads them, so a simulated run can be judged as a recording (docs/recorded_tracks.md).

    python -m harness.tracks.from_store RUN_DIR RUN_ID -o FILE.csv|FILE.parquet

Own ship: position, heading, COG / SOG over ground (surge, sway and the scenario's drift),
rudder, and the ship model's rudder limits in the metadata; targets: position, course, speed;
over the run's active steps.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from harness.trajectory_geometry import own_velocity_kn
from harness.tracks.layout import RecordingMeta, RudderLimits
from harness.tracks.writer import ship_rows, write_tracks
from mvff.errors import InputError
from mvff.scenario import OWN_SHIP_ID
from mvff.sim.trajectory import Trajectory


def own_id(traj: Trajectory, i: int) -> str:
    """Own ship's id in the file: `own-ship`, or `own-ship-view` in a navigating target's view
    (mvff.sim.traffic), where `own-ship` is a target."""
    return OWN_SHIP_ID if OWN_SHIP_ID not in traj.target_ids(i) else OWN_SHIP_ID + "-view"


def trajectory_frame(traj: Trajectory, i: int) -> pd.DataFrame:
    """Run i of a trajectory as track rows (own ship id `own_id`), active steps only."""
    active = traj.active()[i]
    t_s = traj.t_min[active] * 60.0
    vn, ve = own_velocity_kn(traj)
    vn, ve = vn[i, active], ve[i, active]
    parts = [ship_rows(own_id(traj, i), t_s, traj.own_north_nm[i, active], traj.own_east_nm[i, active],
                       np.degrees(np.arctan2(ve, vn)), np.hypot(vn, ve), traj.own_heading_deg[i, active],
                       traj.rudder_deg[i, active])]
    for j, target_id in enumerate(traj.target_ids(i)):
        parts.append(ship_rows(target_id, t_s, traj.target_north_nm[i, j, active], traj.target_east_nm[i, j, active],
                               traj.target_course_deg[i, j, active], traj.target_speed_kn[i, j, active]))
    return pd.concat(parts, ignore_index=True)


def trajectory_meta(traj: Trajectory, i: int, recording_id: str) -> RecordingMeta:
    sc = traj.scenarios[i]
    return RecordingMeta(
        id=recording_id, own_ship_id=own_id(traj, i), dt_s=sc.dt_min * 60.0,
        description=f"the stored steps of run {sc.id} (harness.tracks.from_store)",
        origin={"lat_deg": sc.origin.lat_deg, "lon_deg": sc.origin.lon_deg},
        # A static obstacle has speed 0 throughout; a simulated moving target never stops.
        static_below_kn=0.0,
        rudder=RudderLimits(rudder_limit_deg=sc.own_ship.model.rudder_limit_deg,
                            rudder_rate_limit_deg_per_min=sc.own_ship.model.rudder_rate_limit_deg_per_min))


def export_stored_run(run_dir: str | Path, run_id: str, path: str | Path, campaign: str | None = None) -> Path:
    from harness.storage import load_stored_runs, restore_trajectories
    from harness.storage.runs import dataset_dir

    stored = load_stored_runs(Path(run_dir))
    rows = stored.runs[stored.runs["run_id"] == run_id]
    if campaign is not None:
        rows = rows[rows["campaign"] == campaign]
    if len(rows) != 1:
        raise InputError(str(run_dir), "run_id", "the id of one stored run", f"{run_id} ({len(rows)} matches)")
    batch = next(restore_trajectories(dataset_dir(Path(run_dir)), rows))
    traj = batch.trajectory
    return write_tracks(trajectory_frame(traj, 0), trajectory_meta(traj, 0, traj.scenarios[0].id), path)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m harness.tracks.from_store", description=__doc__.split("\n\n")[0])
    p.add_argument("run_dir", type=Path)
    p.add_argument("run_id")
    p.add_argument("-o", "--output", type=Path, required=True)
    p.add_argument("--campaign")
    args = p.parse_args(argv)
    try:
        print(export_stored_run(args.run_dir, args.run_id, args.output, args.campaign))
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
