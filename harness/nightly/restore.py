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
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from harness.storage import query
from mvff.scenario import Scenario, scenario_from_dict
from mvff.sim.trajectory import GuidanceMode, Trajectory

__all__ = ["RestoredBatch", "restore_trajectories", "scenario_of_row"]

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


def _sql_list(values: Sequence[str]) -> str:
    return ", ".join("'" + v.replace("'", "''") + "'" for v in values)


def _restore_block(root: Path, rows: pd.DataFrame, scenarios: tuple[Scenario, ...]) -> RestoredBatch:
    keys = tuple(zip(rows["campaign"], rows["run_id"]))
    pos = {k: i for i, k in enumerate(keys)}
    campaigns = sorted(set(rows["campaign"]))
    where = (f"campaign IN ({_sql_list(campaigns)}) AND run_id IN ({_sql_list(list(rows['run_id']))})")
    steps = query(root, f"SELECT campaign, run_id, step, mode, leg_index, {', '.join(_OWN_COLUMNS)} "
                        f"FROM steps WHERE {where}")
    tsteps = query(root, f"SELECT campaign, run_id, target_id, step, {', '.join(_TARGET_COLUMNS)} "
                         f"FROM target_steps WHERE {where}")
    steps = steps[[(c, r) in pos for c, r in zip(steps["campaign"], steps["run_id"])]]
    tsteps = tsteps[[(c, r) in pos for c, r in zip(tsteps["campaign"], tsteps["run_id"])]]

    n = len(scenarios)
    dt = scenarios[0].dt_min
    n_steps = int(max(steps["step"].max() if len(steps) else 0,
                      max(round(s.duration_min / dt) for s in scenarios)) + 1)
    m = max((len(s.obstacles) for s in scenarios), default=0)

    i = np.array([pos[(c, r)] for c, r in zip(steps["campaign"], steps["run_id"])], dtype=np.intp)
    t = steps["step"].to_numpy(dtype=np.intp)
    have = np.zeros((n, n_steps), dtype=bool)
    have[i, t] = True
    fields: dict[str, np.ndarray] = {}
    for col, name in _OWN_COLUMNS.items():
        arr = np.zeros((n, n_steps))
        arr[i, t] = steps[col].to_numpy(dtype=float)
        fields[name] = _fill_forward(arr, have)
    mode = np.zeros((n, n_steps), dtype=np.int8)
    mode[i, t] = [_MODE_BY_LABEL[str(v)] for v in steps["mode"]]
    fields["mode"] = _fill_forward(mode, have)
    leg = np.zeros((n, n_steps), dtype=np.int16)
    leg[i, t] = steps["leg_index"].to_numpy(dtype=np.int16)
    fields["leg_index"] = _fill_forward(leg, have)

    slot = {(k, ob.id): j for k, s in enumerate(scenarios) for j, ob in enumerate(s.obstacles)}
    ti = np.array([pos[(c, r)] for c, r in zip(tsteps["campaign"], tsteps["run_id"])], dtype=np.intp)
    tj = np.array([slot[(k, str(o))] for k, o in zip(ti, tsteps["target_id"])], dtype=np.intp)
    tt = tsteps["step"].to_numpy(dtype=np.intp)
    thave = np.zeros((n, m, n_steps), dtype=bool)
    thave[ti, tj, tt] = True
    for col, name in _TARGET_COLUMNS.items():
        arr = np.zeros((n, m, n_steps))
        arr[ti, tj, tt] = tsteps[col].to_numpy(dtype=float)
        fields[name] = _fill_forward(arr, thave)
    present = np.zeros((n, m), dtype=bool)
    for k, s in enumerate(scenarios):
        present[k, : len(s.obstacles)] = True

    goal = rows["goal_reached"].fillna(False).to_numpy(dtype=bool)
    goal_time = pd.to_numeric(rows["goal_time_min"], errors="coerce").to_numpy(dtype=float)
    traj = Trajectory(scenarios=scenarios, t_min=np.arange(n_steps) * dt, target_present=present,
                      goal_reached=goal, goal_time_min=np.where(goal, goal_time, np.nan), **fields)
    return RestoredBatch(traj, keys)


def restore_trajectories(root: str | Path, runs: pd.DataFrame, *,
                         block_runs: int = DEFAULT_BLOCK_RUNS) -> Iterator[RestoredBatch]:
    """Trajectories of the given stored runs (rows of the `runs` view with campaign, run_id,
    scenario_json, goal_reached, goal_time_min), in batches sharing one dt_min."""
    root = Path(root)
    runs = runs.reset_index(drop=True)
    scenarios = [scenario_of_row(s, f"{root}: run {r}") for s, r in zip(runs["scenario_json"], runs["run_id"])]
    groups: dict[float, list[int]] = {}
    for k, s in enumerate(scenarios):
        groups.setdefault(s.dt_min, []).append(k)
    step = max(1, block_runs)
    for _, idx in sorted(groups.items()):
        for a in range(0, len(idx), step):
            part = idx[a:a + step]
            yield _restore_block(root, runs.iloc[part].reset_index(drop=True),
                                 tuple(scenarios[k] for k in part))
