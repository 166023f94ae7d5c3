"""Rebuild `Trajectory` batches from a stored run dataset, so reports never call the simulator.

The dataset holds each run's active steps (own ship in `steps`, targets in `target_steps`) and
its scenario (`scenario_json`). A restored trajectory has the simulator's time axis
(`arange(T) * dt_min`, exactly as `mvff.sim.simulate` builds it), so `Trajectory.active()` selects
the same steps; inactive tail steps, which no oracle or metric reads, repeat the last stored
sample. Step values come back as the float32 the dataset stores (1.4 cm position spacing:
harness.storage.schema), so metrics recomputed from a restored run agree with the simulated
ones to far below any threshold in use.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import duckdb
import numpy as np
import pandas as pd

from harness.storage.dataset import RunDataset
from harness.storage.query import connect
from mvff.scenario import Scenario
from mvff.scenario_io import scenario_from_dict
from mvff.sim.trajectory import GuidanceMode, Trajectory

__all__ = ["RestoredBatch", "dataset_connection", "restore_trajectories", "scenario_of_row"]

# Runs restored per batch: bounds the (N, M, T) arrays as the simulator's batches do.
DEFAULT_BLOCK_RUNS = 1024

_OWN_COLUMNS = {
    "north_nm": "own_north_nm", "east_nm": "own_east_nm", "heading_deg": "own_heading_deg",
    "surge_kn": "own_surge_kn", "sway_kn": "own_sway_kn",
    "yaw_rate_deg_per_min": "own_yaw_rate_deg_per_min", "rudder_deg": "rudder_deg",
    "psi_tk_deg": "psi_tk_deg", "psi_ca_deg": "psi_ca_deg", "psi_d_deg": "psi_d_deg",
    "cross_track_nm": "cross_track_nm",
}
_TARGET_COLUMNS = {"north_nm": "target_north_nm", "east_nm": "target_east_nm",
                   "course_deg": "target_course_deg", "speed_kn": "target_speed_kn"}
_MODE_BY_LABEL = {m.label: m.value for m in GuidanceMode}


@dataclass(frozen=True)
class RestoredBatch:
    """A restored batch: `trajectory.scenarios[k]` is the run `keys[k]` = (campaign, run_id)."""

    trajectory: Trajectory
    keys: tuple[tuple[str, str], ...]


def scenario_of_row(scenario_json: str, source: str) -> Scenario:
    return scenario_from_dict(json.loads(scenario_json), source)


def _fill_forward(values: np.ndarray, have: np.ndarray) -> np.ndarray:
    """Along the last axis, copy the last stored sample into the unstored tail (and any gap)."""
    idx = np.where(have, np.arange(values.shape[-1]), 0)
    np.maximum.accumulate(idx, axis=-1, out=idx)
    return np.take_along_axis(values, idx, axis=-1)


_MODE_CASE = "CASE s.mode " + " ".join(f"WHEN '{m.label}' THEN {m.value}" for m in GuidanceMode) + " END"


def _restore_block(con, rows: pd.DataFrame, scenarios: tuple[Scenario, ...]) -> RestoredBatch:
    keys = tuple(zip(rows["campaign"], rows["run_id"]))
    n = len(scenarios)
    # Positions and target slots are joined in DuckDB: no Python loop over step rows.
    con.register("_restore_keys", pd.DataFrame({"campaign": rows["campaign"].astype(str),
                                                "run_id": rows["run_id"].astype(str), "pos": np.arange(n)}))
    con.register("_restore_slots", pd.DataFrame(
        [(k, ob.id, j) for k, sc in enumerate(scenarios) for j, ob in enumerate(sc.obstacles)],
        columns=["pos", "target_id", "slot"]).astype({"pos": "int64", "target_id": str, "slot": "int64"}))
    # Naming the campaigns lets DuckDB skip the other Hive partitions' files.
    campaigns = ", ".join("'" + c.replace("'", "''") + "'" for c in sorted(set(map(str, rows["campaign"]))))
    where = f" WHERE s.campaign IN ({campaigns})"
    try:
        steps = con.execute(
            f"SELECT k.pos, s.step, {_MODE_CASE} AS mode_code, s.leg_index, "
            + ", ".join(f"s.{c}" for c in _OWN_COLUMNS)
            + " FROM steps AS s JOIN _restore_keys AS k ON s.campaign = k.campaign AND s.run_id = k.run_id"
            + where).fetchnumpy()
        tsteps = con.execute(
            "SELECT k.pos, sl.slot, s.step, " + ", ".join(f"s.{c}" for c in _TARGET_COLUMNS)
            + " FROM target_steps AS s JOIN _restore_keys AS k ON s.campaign = k.campaign AND s.run_id = k.run_id"
              " JOIN _restore_slots AS sl ON sl.pos = k.pos AND sl.target_id = CAST(s.target_id AS VARCHAR)"
            + where).fetchnumpy()
    finally:
        con.unregister("_restore_keys")
        con.unregister("_restore_slots")

    dt = scenarios[0].dt_min
    i = np.asarray(steps["pos"], dtype=np.intp)
    t = np.asarray(steps["step"], dtype=np.intp)
    n_steps = int(max(t.max() if t.size else 0, max(round(s.duration_min / dt) for s in scenarios)) + 1)
    m = max((len(s.obstacles) for s in scenarios), default=0)

    have = np.zeros((n, n_steps), dtype=bool)
    have[i, t] = True
    fields: dict[str, np.ndarray] = {}
    for col, name in _OWN_COLUMNS.items():
        arr = np.zeros((n, n_steps))
        arr[i, t] = np.asarray(steps[col], dtype=float)
        fields[name] = _fill_forward(arr, have)
    for col, name, dtype in (("mode_code", "mode", np.int8), ("leg_index", "leg_index", np.int16)):
        arr = np.zeros((n, n_steps), dtype=dtype)
        arr[i, t] = np.asarray(steps[col], dtype=dtype)
        fields[name] = _fill_forward(arr, have)

    ti = np.asarray(tsteps["pos"], dtype=np.intp)
    tj = np.asarray(tsteps["slot"], dtype=np.intp)
    tt = np.asarray(tsteps["step"], dtype=np.intp)
    thave = np.zeros((n, m, n_steps), dtype=bool)
    thave[ti, tj, tt] = True
    for col, name in _TARGET_COLUMNS.items():
        arr = np.zeros((n, m, n_steps))
        arr[ti, tj, tt] = np.asarray(tsteps[col], dtype=float)
        fields[name] = _fill_forward(arr, thave)
    present = np.zeros((n, m), dtype=bool)
    for k, sc in enumerate(scenarios):
        present[k, : len(sc.obstacles)] = True

    goal = rows["goal_reached"].fillna(False).to_numpy(dtype=bool)
    goal_time = pd.to_numeric(rows["goal_time_min"], errors="coerce").to_numpy(dtype=float)
    traj = Trajectory(scenarios=scenarios, t_min=np.arange(n_steps) * dt, target_present=present,
                      goal_reached=goal, goal_time_min=np.where(goal, goal_time, np.nan), **fields)
    return RestoredBatch(traj, keys)


def restore_trajectories(root: str | Path, runs: pd.DataFrame, *, block_runs: int = DEFAULT_BLOCK_RUNS,
                         con=None) -> Iterator[RestoredBatch]:
    """Trajectories of the given stored runs (rows of the `runs` view with campaign, run_id,
    scenario_json, goal_reached, goal_time_min), in batches sharing one dt_min.

    con: an open `harness.storage.connect(root)` connection to reuse (else one is opened)."""
    root = Path(root)
    runs = runs.reset_index(drop=True)
    if runs.empty:
        return
    scenarios = [scenario_of_row(s, f"{root}: run {r}") for s, r in zip(runs["scenario_json"], runs["run_id"])]
    groups: dict[float, list[int]] = {}
    # Campaign order inside a dt group: a block then spans few campaigns (partition pruning).
    for k in sorted(range(len(scenarios)), key=lambda k: (str(runs["campaign"].iat[k]), k)):
        groups.setdefault(scenarios[k].dt_min, []).append(k)
    step = max(1, block_runs)
    with dataset_connection(root, con) as connection:
        for _, idx in sorted(groups.items()):
            for a in range(0, len(idx), step):
                part = idx[a:a + step]
                yield _restore_block(connection, runs.iloc[part].reset_index(drop=True),
                                     tuple(scenarios[k] for k in part))


@contextmanager
def dataset_connection(root: str | Path, con=None):
    """A DuckDB connection with the dataset's views (harness.storage.connect), or `con` as given.

    DuckDB errors become the storage layer's InputError naming the unreadable part file."""
    own = con is None
    if own:
        con = connect(root)
    try:
        yield con
    except duckdb.Error:
        RunDataset(root).verify(full=False)
        raise
    finally:
        if own:
            con.close()
