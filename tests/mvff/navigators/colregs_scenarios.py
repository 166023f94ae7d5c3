"""Hand-made two-ship encounters for the colregs tests: own ship at the origin heading north at
15 kn on a 20 nm route, one target on a collision course meeting it at (5 nm, 0) after T min."""

from __future__ import annotations

import numpy as np

from mvff.scenario_io import scenario_from_dict
from mvff.units import kn_to_nm_per_min

OWN_SPEED_KN = 15.0

# name -> (target course deg, target speed kn, minutes to the meeting point)
ENCOUNTERS = {
    "head-on": (180.0, 15.0, 20.0),
    "crossing-give-way": (270.0, 15.0, 20.0),
    "crossing-stand-on": (90.0, 15.0, 20.0),
    "overtaking": (0.0, 7.5, 40.0),
    "overtaken": (0.0, 25.0, 30.0),
}


def encounter(kind: str, navigator: str = "colregs", target_navigator: str | None = None,
              duration_min: float = 60.0, offset_nm: float = 0.0) -> object:
    course, speed, t_meet = ENCOUNTERS[kind]
    meet = np.array([kn_to_nm_per_min(OWN_SPEED_KN) * t_meet, offset_nm])
    v_t = kn_to_nm_per_min(speed) * np.array([np.cos(np.radians(course)), np.sin(np.radians(course))])
    start = meet - v_t * t_meet
    target = {"id": "t1", "kind": "moving", "north_nm": round(float(start[0]), 6),
              "east_nm": round(float(start[1]), 6), "course_deg": course, "speed_kn": speed}
    if target_navigator is not None:
        target["navigator"] = {"kind": target_navigator}
    return scenario_from_dict({
        "schema_version": 1, "id": f"colregs-{kind}" + ("" if target_navigator is None else f"-vs-{target_navigator}"),
        "duration_min": duration_min, "dt_min": 0.1, "seed": 0,
        "own_ship": {"north_nm": 0.0, "east_nm": 0.0, "heading_deg": 0.0, "speed_kn": OWN_SPEED_KN,
                     "waypoints": [{"north_nm": 0.0, "east_nm": 0.0}, {"north_nm": 20.0, "east_nm": 0.0}],
                     "navigator": {"kind": navigator}},
        "obstacles": [target]})


def ranges_nm(traj, row: int = 0) -> np.ndarray:
    dn = traj.target_north_nm[row, 0] - traj.own_north_nm[row]
    de = traj.target_east_nm[row, 0] - traj.own_east_nm[row]
    return np.hypot(dn, de)
