"""The per-target quantities every oracle and metric reads, computed once over a batch.

Everything is vectorised over (N runs, M targets, T steps). Definitions (per run and target):

- valid step: the target slot is present and the run is active at that step (Trajectory.active);
- range: own ship to target, nm; achieved minimum over valid steps, its first step = the CPA;
- TCPA / DCPA: constant-velocity prediction at each step from own ship's velocity over ground
  (heading, surge and sway) and the target's recorded course and speed (REFERENCE 2);
  TCPA = 0 and DCPA = range where the relative speed is (nearly) zero;
- entry: first valid step with range <= the run's collision-avoidance circle radius;
- encounter window: valid steps from entry to CPA inclusive (empty when never entered);
- heading change: own heading minus its heading at entry, on the unwrapped heading (so turns
  through 000/360 and turns of more than 180 deg are measured correctly), + = starboard;
- first action: first step of the window whose |heading change| > the detection threshold;
- stand-on obligation window: window steps before the first where TCPA < the overdue threshold
  or range < the imminent range.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from harness.encounters.cpa import cpa_from_states
from harness.oracles.config import OracleConfig
from mvff.sim.trajectory import Trajectory
from mvff.units import body_to_ne_velocity


# Positions are float sums: a target exactly on the circle counts as inside.
_RANGE_EPS_NM = 1e-9


def first_true(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(any, index of the first True) along the last axis; index 0 where none."""
    return mask.any(axis=-1), np.argmax(mask, axis=-1)


def take_t(values: np.ndarray, index: np.ndarray) -> np.ndarray:
    """values[..., index] with index of shape values.shape[:-1]."""
    return np.take_along_axis(values, index[..., None], axis=-1)[..., 0]


def own_velocity_kn(traj: Trajectory) -> tuple[np.ndarray, np.ndarray]:
    """(north, east) velocity over ground of own ship, kn, (N, T)."""
    return body_to_ne_velocity(traj.own_heading_deg, traj.own_surge_kn, traj.own_sway_kn)


def own_course_deg(traj: Trajectory) -> np.ndarray:
    """(N, T) course over ground, compass degrees."""
    vn, ve = own_velocity_kn(traj)
    moving = np.hypot(vn, ve) > 0.0
    return np.where(moving, np.degrees(np.arctan2(ve, vn)) % 360.0, traj.own_heading_deg % 360.0)


def scenario_array(traj: Trajectory, getter) -> np.ndarray:
    return np.array([getter(s) for s in traj.scenarios], dtype=float)


@dataclass(frozen=True)
class EncounterAnalysis:
    t_min: np.ndarray              # (T,)
    active: np.ndarray             # (N, T)
    present: np.ndarray            # (N, M)
    valid: np.ndarray              # (N, M, T) present & active
    dist_nm: np.ndarray            # (N, M, T) NaN where not valid
    tcpa_min: np.ndarray           # (N, M, T)
    dcpa_nm: np.ndarray            # (N, M, T)
    ca_radius_nm: np.ndarray       # (N,)
    min_dist_nm: np.ndarray        # (N, M) NaN for padding
    i_cpa: np.ndarray              # (N, M)
    entered: np.ndarray            # (N, M)
    i_enter: np.ndarray            # (N, M), 0 where not entered
    window: np.ndarray             # (N, M, T)
    heading_change_deg: np.ndarray  # (N, M, T) relative to the entry heading, + = starboard
    has_action: np.ndarray         # (N, M)
    i_action: np.ndarray           # (N, M), 0 where none
    surge_at_entry_kn: np.ndarray  # (N, M)
    obligation: np.ndarray         # (N, M, T) stand-on obligation window
    target_ids: tuple[tuple[str, ...], ...]

    def time_at(self, index: np.ndarray) -> np.ndarray:
        return self.t_min[index]


def _target_ids(traj: Trajectory) -> tuple[tuple[str, ...], ...]:
    # The simulator fills target slots in the order of scenario.obstacles.
    ids = []
    for n, scen in enumerate(traj.scenarios):
        row = []
        for j in range(traj.max_targets):
            row.append(scen.obstacles[j].id if j < len(scen.obstacles) else f"target-{j}")
        ids.append(tuple(row))
    return tuple(ids)


def analyse(traj: Trajectory, config: OracleConfig) -> EncounterAnalysis:
    n, m, t = traj.n_scenarios, traj.max_targets, traj.n_steps
    active = traj.active()
    present = traj.target_present.astype(bool)
    valid = present[:, :, None] & active[:, None, :]

    rn = traj.target_north_nm - traj.own_north_nm[:, None, :]
    re = traj.target_east_nm - traj.own_east_nm[:, None, :]
    dist = np.where(valid, np.hypot(rn, re), np.nan)

    tcpa_min, dcpa = cpa_from_states(
        traj.own_north_nm[:, None, :], traj.own_east_nm[:, None, :], traj.own_heading_deg[:, None, :],
        traj.own_surge_kn[:, None, :], traj.own_sway_kn[:, None, :],
        traj.target_north_nm, traj.target_east_nm, traj.target_course_deg, traj.target_speed_kn)
    tcpa_min = np.where(valid, tcpa_min, np.nan)
    dcpa = np.where(valid, dcpa, np.nan)

    radius = scenario_array(traj, lambda s: s.own_ship.navigator.ca_radius_nm)
    dist_or_inf = np.where(valid, dist, np.inf)
    i_cpa = np.argmin(dist_or_inf, axis=-1)
    min_dist = np.where(present, take_t(dist_or_inf, i_cpa), np.nan)

    entered, i_enter = first_true(valid & (dist_or_inf <= radius[:, None, None] + _RANGE_EPS_NM))
    steps = np.arange(t)
    window = (entered[:, :, None] & valid & (steps >= i_enter[:, :, None])
              & (steps <= i_cpa[:, :, None]))

    heading = np.unwrap(traj.own_heading_deg, period=360.0, axis=-1)
    heading_nm = np.broadcast_to(heading[:, None, :], (n, m, t))
    heading_change = heading_nm - take_t(heading_nm, i_enter)[:, :, None]
    has_action, i_action = first_true(window & (np.abs(heading_change) > config.action_detect_deg))

    surge = np.broadcast_to(traj.own_surge_kn[:, None, :], (n, m, t))
    surge_at_entry = take_t(surge, i_enter)

    free = window & ((tcpa_min < config.stand_on_overdue_tcpa_min)
                     | (dist < config.stand_on_imminent_range_nm))
    has_free, i_free = first_true(free)
    obligation = window & (~has_free[:, :, None] | (steps < i_free[:, :, None]))

    return EncounterAnalysis(
        t_min=traj.t_min, active=active, present=present, valid=valid, dist_nm=dist,
        tcpa_min=tcpa_min, dcpa_nm=dcpa, ca_radius_nm=radius, min_dist_nm=min_dist, i_cpa=i_cpa,
        entered=entered, i_enter=i_enter, window=window, heading_change_deg=heading_change,
        has_action=has_action, i_action=i_action, surge_at_entry_kn=surge_at_entry,
        obligation=obligation, target_ids=_target_ids(traj),
    )


def masked_max(values: np.ndarray, mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(max over mask along the last axis (NaN where mask empty), its first index)."""
    filled = np.where(mask, values, -np.inf)
    idx = np.argmax(filled, axis=-1)
    best = take_t(filled, idx)
    return np.where(mask.any(axis=-1), best, np.nan), idx


def masked_min(values: np.ndarray, mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    best, idx = masked_max(-values, mask)
    return -best, idx
