"""Synthetic trajectories for harness tests: scripted own-ship headings and speeds, targets on
constant velocities, assembled into a mvff.sim.trajectory.Trajectory without the simulator.

Own ship moves by forward Euler on the scripted heading and speed (sway 0), so its path length
is exactly the sum of speed x dt. Route legs, cross-track, leg switching and goal detection
follow mvff.guidance.route: leg i runs from route point i to i + 1, the route being the start
position followed by the waypoints; the ship stops at the goal.

Standard geometry (own ship starts at the origin heading 000 at 15 kn, 0.25 nm/min):
- head_on_target():  target 10.02 nm ahead on 180 at 15 kn: inside 4 nm from t = 12.1 min
  (TCPA about 7.9 min there), TCPA < 6 min from 14.1 min, CPA 0.02 nm at t = 20 min;
- crossing_target(side=+1): from starboard (5, 5.02) on 270 at 15 kn: inside 4 nm from
  t = 8.8 min (TCPA about 11.2 min there), TCPA < 6 min from 14.1 min, CPA 0.02 nm at t = 20 min
  (it crosses own track 0.08 min after own ship); side=-1 mirrors it (from port, on 090).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from mvff.scenario import Scenario
from mvff.scenario_io import scenario_from_dict
from mvff.sim.trajectory import GuidanceMode, Trajectory

MIN_PER_HOUR = 60.0
# 0.02 nm beyond the round figures so that no threshold (entry, TCPA 6 min, ...) falls exactly on
# a 0.1 min step: entry at 12.1 min, TCPA < 6 min from 14.1 min, CPA at 20.0 min (0.02 nm).
HEAD_ON_NORTH_NM = 10.02
CROSSING_EAST_NM = 5.02


@dataclass(frozen=True)
class TargetScript:
    id: str
    north_nm: float
    east_nm: float
    course_deg: float = 0.0
    speed_kn: float = 0.0

    @property
    def static(self) -> bool:
        return self.speed_kn == 0.0


def head_on_target(id: str = "ho", lateral_nm: float = 0.0) -> TargetScript:
    return TargetScript(id, HEAD_ON_NORTH_NM, lateral_nm, 180.0, 15.0)


def crossing_target(id: str = "cr", side: int = +1) -> TargetScript:
    """side +1: from starboard (own ship gives way); -1: from port (own ship stands on)."""
    return TargetScript(id, 5.0, CROSSING_EAST_NM * side, 270.0 if side > 0 else 90.0, 15.0)


@dataclass(frozen=True)
class OwnScript:
    """Own ship's heading and speed as functions of time.

    turns: (t_start_min, delta_deg, rate_deg_per_min): a ramp of delta_deg (+ = starboard)
    starting at t_start at the given rate; turns add up. speeds: (t_min, speed_kn) steps.
    """

    heading_deg: float = 0.0
    speed_kn: float = 15.0
    turns: tuple[tuple[float, float, float], ...] = ()
    speeds: tuple[tuple[float, float], ...] = ()

    def heading(self, t: np.ndarray) -> np.ndarray:
        h = np.full_like(t, self.heading_deg, dtype=float)
        for t0, delta, rate in self.turns:
            h += np.sign(delta) * np.clip((t - t0) * rate, 0.0, abs(delta))
        return h % 360.0

    def speed(self, t: np.ndarray) -> np.ndarray:
        u = np.full_like(t, self.speed_kn, dtype=float)
        for t0, value in self.speeds:
            u = np.where(t >= t0 - 1e-9, value, u)
        return u


@dataclass(frozen=True)
class RunScript:
    scenario_id: str = "fake"
    own: OwnScript = OwnScript()
    targets: tuple[TargetScript, ...] = ()
    waypoints: tuple[tuple[float, float], ...] = ((30.0, 0.0),)
    start: tuple[float, float] = (0.0, 0.0)
    duration_min: float = 40.0
    dt_min: float = 0.1
    ca_radius_nm: float = 4.0
    acceptance_radius_nm: float = 0.5
    rudder_limit_deg: float = 35.0
    rudder_rate_limit_deg_per_min: float = 120.0
    # (t_min, rudder_deg) steps overriding the default rudder of 0.
    rudder: tuple[tuple[float, float], ...] = field(default=())

    def scenario(self) -> Scenario:
        obstacles = []
        for tg in self.targets:
            if tg.static:
                obstacles.append({"id": tg.id, "kind": "static", "north_nm": tg.north_nm,
                                  "east_nm": tg.east_nm})
            else:
                obstacles.append({"id": tg.id, "kind": "moving", "north_nm": tg.north_nm,
                                  "east_nm": tg.east_nm, "course_deg": tg.course_deg,
                                  "speed_kn": tg.speed_kn})
        return scenario_from_dict({
            "id": self.scenario_id, "duration_min": self.duration_min, "dt_min": self.dt_min,
            "own_ship": {
                "north_nm": self.start[0], "east_nm": self.start[1],
                "heading_deg": self.own.heading_deg % 360.0, "speed_kn": self.own.speed_kn,
                "waypoints": [{"north_nm": n, "east_nm": e} for n, e in self.waypoints],
                "model": {"rudder_limit_deg": self.rudder_limit_deg,
                          "rudder_rate_limit_deg_per_min": self.rudder_rate_limit_deg_per_min},
                "navigator": {"ca_radius_nm": self.ca_radius_nm,
                              "acceptance_radius_nm": self.acceptance_radius_nm},
            },
            "obstacles": obstacles,
        })


def _simulate_own(run: RunScript, t: np.ndarray) -> dict[str, np.ndarray]:
    dt = run.dt_min
    heading = run.own.heading(t)
    speed = run.own.speed(t)
    pts = np.array([run.start] + list(run.waypoints), dtype=float)
    last_leg = len(pts) - 2
    north = np.zeros_like(t)
    east = np.zeros_like(t)
    leg_index = np.zeros(t.shape, dtype=np.int16)
    xte = np.zeros_like(t)
    mode = np.full(t.shape, GuidanceMode.TRACK_KEEPING, dtype=np.int8)
    pos = np.array(run.start, dtype=float)
    leg, done, goal_time = 0, False, np.nan
    for k in range(len(t)):
        if t[k] > run.duration_min + 1e-9:
            done = True                      # the run has ended: own ship stays where it is
        if k > 0 and not done:
            h = np.radians(heading[k - 1])
            pos = pos + speed[k - 1] / MIN_PER_HOUR * dt * np.array([np.cos(h), np.sin(h)])
        while True:
            a, b = pts[leg], pts[leg + 1]
            seg = b - a
            length = float(np.hypot(*seg))
            d = seg / length
            rel = pos - a
            along = rel @ d
            to_end = float(np.hypot(*(b - pos)))
            if leg < last_leg and (to_end <= run.acceptance_radius_nm or along >= length):
                leg += 1
                continue
            break
        if not done and leg == last_leg and to_end <= run.acceptance_radius_nm:
            done, goal_time = True, t[k]
        north[k], east[k] = pos
        leg_index[k] = leg
        xte[k] = -rel[0] * d[1] + rel[1] * d[0]
        if done:
            mode[k] = GuidanceMode.FINISHED
    speed = np.where(np.isnan(goal_time) | (t <= goal_time), speed, 0.0)
    unwrapped = np.unwrap(heading, period=360.0)
    rudder = np.zeros_like(t)
    for t0, value in run.rudder:
        rudder = np.where(t >= t0 - 1e-9, value, rudder)
    bearing = np.degrees(np.arctan2(*(pts[leg_index + 1] - pts[leg_index]).T[::-1])) % 360.0
    return {
        "own_north_nm": north, "own_east_nm": east, "own_heading_deg": heading,
        "own_surge_kn": speed, "own_sway_kn": np.zeros_like(t),
        "own_yaw_rate_deg_per_min": np.gradient(unwrapped, t),
        "rudder_deg": rudder, "psi_tk_deg": bearing, "psi_ca_deg": np.zeros_like(t),
        "psi_d_deg": heading, "mode": mode, "leg_index": leg_index, "cross_track_nm": xte,
        "goal_reached": np.array(not np.isnan(goal_time)), "goal_time_min": np.array(goal_time),
    }


def batch(*runs: RunScript) -> Trajectory:
    """One Trajectory of the given runs on a common time grid (dt of the first run, longest
    duration); targets padded to the largest count."""
    dt = runs[0].dt_min
    if any(abs(r.dt_min - dt) > 1e-12 for r in runs):
        raise ValueError("fakes.batch needs one dt_min for all runs")
    steps = int(round(max(r.duration_min for r in runs) / dt))
    t = np.arange(steps + 1) * dt
    m = max(len(r.targets) for r in runs)
    own = [_simulate_own(r, t) for r in runs]
    shape = (len(runs), m, len(t))
    tn, te, tc, ts = (np.zeros(shape) for _ in range(4))
    present = np.zeros(shape[:2], dtype=bool)
    for i, r in enumerate(runs):
        for j, tg in enumerate(r.targets):
            c = np.radians(tg.course_deg)
            v = tg.speed_kn / MIN_PER_HOUR
            tn[i, j] = tg.north_nm + v * np.cos(c) * t
            te[i, j] = tg.east_nm + v * np.sin(c) * t
            tc[i, j] = tg.course_deg
            ts[i, j] = tg.speed_kn
            present[i, j] = True
    fields = {key: np.stack([o[key] for o in own]) for key in own[0]}
    return Trajectory(
        scenarios=tuple(r.scenario() for r in runs), t_min=t,
        target_north_nm=tn, target_east_nm=te, target_course_deg=tc, target_speed_kn=ts,
        target_present=present, **fields,
    )


def encounters(*rows: tuple[str, ...]) -> np.ndarray:
    """(N, M) encounter types, rows padded with "" to the longest."""
    m = max((len(r) for r in rows), default=0)
    return np.array([list(r) + [""] * (m - len(r)) for r in rows], dtype=object).reshape(len(rows), m)


def run_oracle(oracle, runs, types, config=None):
    """oracle.evaluate on a batch of RunScripts with (N, M) encounter types."""
    from harness.oracles import default_oracle_config

    return oracle.evaluate(batch(*runs), encounters(*types), config or default_oracle_config())


def only(results, run: int = 0, target: str | None = None):
    """The single result of a run (and target)."""
    found = [r for r in results if r.run == run and (target is None or r.target == target)]
    assert len(found) == 1, found
    return found[0]
