"""Route geometry for a batch: the active leg, distance to the track, waypoint switching.

A route is a padded array of waypoints (N, W, 2) [north, east] with n_waypoints (N,) >= 2; leg i
runs from waypoint i to waypoint i + 1. The next waypoint is the end of the active leg.
"""

from __future__ import annotations

import numpy as np

from mvff.navigators.api import LegGeometry


def leg_geometry(pos: np.ndarray, waypoints: np.ndarray, leg: np.ndarray) -> LegGeometry:
    rows = np.arange(pos.shape[0])
    start = waypoints[rows, leg]
    end = waypoints[rows, leg + 1]
    seg = end - start
    length = np.hypot(seg[:, 0], seg[:, 1])
    direction = seg / np.where(length > 0.0, length, 1.0)[:, None]
    return geometry_on_leg(pos, start, end, direction, length)


def geometry_on_leg(pos: np.ndarray, start: np.ndarray, end: np.ndarray, direction: np.ndarray,
                    length_nm: np.ndarray) -> LegGeometry:
    """The position-dependent parts (progress, cross-track, distance to the end) of positions
    (N, 2) on given legs, (N, 2) each and length (N,): for a leg known already."""
    rel = pos - start
    along = rel[:, 0] * direction[:, 0] + rel[:, 1] * direction[:, 1]
    # Starboard normal of a direction (n, e) in the north-east frame is (-e, n).
    cross = -rel[:, 0] * direction[:, 1] + rel[:, 1] * direction[:, 0]
    to_end = np.hypot(*(end - pos).T)
    return LegGeometry(start, end, direction, length_nm, along, cross, to_end)


def advance_legs(pos: np.ndarray, waypoints: np.ndarray, n_waypoints: np.ndarray, leg: np.ndarray,
                 acceptance_nm: np.ndarray, geom: LegGeometry | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(new leg index, final waypoint reached).

    An intermediate waypoint is passed when the ship is inside its acceptance circle or has run
    past the end of the leg (progress along it >= its length), so an avoidance manoeuvre that
    keeps the ship off the waypoint does not make it circle back. The final waypoint counts as
    reached only inside its acceptance circle.

    geom: `leg_geometry(pos, waypoints, leg)` when the caller has it already.
    """
    if geom is None:
        geom = leg_geometry(pos, waypoints, leg)
    last_leg = n_waypoints - 2
    passed = (geom.to_end_nm <= acceptance_nm) | (geom.along_nm >= geom.length_nm)
    new_leg = np.where(passed & (leg < last_leg), leg + 1, leg)
    reached = (leg == last_leg) & (geom.to_end_nm <= acceptance_nm)
    return new_leg, reached
