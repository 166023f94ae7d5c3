"""Trajectory geometry shared by the oracles (harness.oracles) and the metrics (harness.metrics).

Own ship's velocity, course and drift over ground, the navigator's collision-avoidance circle,
and the array helpers over time steps (the last axis) that both read their series with.
"""

from __future__ import annotations

import numpy as np

from mvff.sim.trajectory import Trajectory
from mvff.units import body_to_ne_velocity
from mvff.world.environment import drift_kn

__all__ = ["RANGE_EPS_NM", "ca_circle_entry", "course_over_ground_deg", "first_true", "masked_max", "masked_min",
           "own_course_deg", "own_drift_kn", "own_start_course_speed", "own_velocity_kn", "scenario_array", "take_t"]


# Positions are float sums: a target exactly on a range threshold counts as inside.
RANGE_EPS_NM = 1e-9


def first_true(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(any, index of the first True) along the last axis; index 0 where none."""
    return mask.any(axis=-1), np.argmax(mask, axis=-1)


def take_t(values: np.ndarray, index: np.ndarray) -> np.ndarray:
    """values[..., index] with index of shape values.shape[:-1]."""
    return np.take_along_axis(values, index[..., None], axis=-1)[..., 0]


def own_drift_kn(traj: Trajectory) -> tuple[np.ndarray, np.ndarray] | None:
    """(north, east) current + wind drift acting on own ship, kn, (N, T); None in still water.
    Recomputed from the scenarios (mvff.world.environment), so stored runs need no column."""
    return drift_kn(traj.scenarios, traj.t_min)


def own_velocity_kn(traj: Trajectory) -> tuple[np.ndarray, np.ndarray]:
    """(north, east) velocity over ground of own ship, kn, (N, T): through the water (heading,
    surge, sway) plus the current and wind drift of its scenario."""
    vn, ve = body_to_ne_velocity(traj.own_heading_deg, traj.own_surge_kn, traj.own_sway_kn)
    drift = own_drift_kn(traj)
    if drift is None:
        return vn, ve
    return vn + drift[0], ve + drift[1]


def own_start_course_speed(traj: Trajectory) -> tuple[np.ndarray, np.ndarray]:
    """(course over ground deg, speed over ground kn), each (N,), at t = 0: what the encounter
    classification uses. In still water that is the start heading and surge, exactly."""
    if own_drift_kn(traj) is None:
        return traj.own_heading_deg[:, 0], traj.own_surge_kn[:, 0]
    vn, ve = own_velocity_kn(traj)
    return np.degrees(np.arctan2(ve[:, 0], vn[:, 0])) % 360.0, np.hypot(vn[:, 0], ve[:, 0])


def own_course_deg(traj: Trajectory) -> np.ndarray:
    """(N, T) course over ground, compass degrees."""
    return course_over_ground_deg(*own_velocity_kn(traj), traj.own_heading_deg)


def course_over_ground_deg(vn: np.ndarray, ve: np.ndarray, heading_deg: np.ndarray) -> np.ndarray:
    """Compass course of the velocity (north, east), the heading where the ship does not move
    (for a caller that has `own_velocity_kn` already)."""
    moving = np.hypot(vn, ve) > 0.0
    return np.where(moving, np.degrees(np.arctan2(ve, vn)) % 360.0, heading_deg % 360.0)


def scenario_array(traj: Trajectory, getter) -> np.ndarray:
    return np.array([getter(s) for s in traj.scenarios], dtype=float)


def ca_circle_entry(traj: Trajectory) -> tuple[np.ndarray, np.ndarray]:
    """(entered (N, M), step (N, M)): the first active step at which each target is inside the
    navigator's collision-avoidance circle (`own_ship.navigator.ca_radius_nm`), step 0 where it
    never is. For charts and the paper's tables (where the navigator starts to avoid); the
    oracles judge from the encounter's risk window instead."""
    radius = scenario_array(traj, lambda s: s.own_ship.navigator.ca_radius_nm)
    dist = np.where(traj.active()[:, None, :] & traj.target_present[:, :, None],
                    traj.target_distance_nm(), np.inf)
    return first_true(dist <= radius[:, None, None] + RANGE_EPS_NM)


def masked_max(values: np.ndarray, mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(max over mask along the last axis (NaN where mask empty), its first index)."""
    filled = np.where(mask, values, -np.inf)
    idx = np.argmax(filled, axis=-1)
    best = take_t(filled, idx)
    return np.where(mask.any(axis=-1), best, np.nan), idx


def masked_min(values: np.ndarray, mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    best, idx = masked_max(-values, mask)
    return -best, idx
