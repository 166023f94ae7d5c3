"""Obstacle motion for a batch: static, constant velocity, or piecewise-linear routes.

Obstacles do not react, so their motion is a function of time alone: each is a list of legs
(start time, start position, velocity), padded to the longest list in the batch. A routed target
that has run its last leg keeps its last velocity (it does not stop dead at the last waypoint,
which a real ship would not do either).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mvff.scenario import ObstacleKind, ObstacleSpec, Scenario
from mvff.units import course_to_velocity, kn_to_nm_per_min


@dataclass(frozen=True)
class ObstacleBatch:
    leg_t0_min: np.ndarray    # (N, M, L), inf for padding legs
    leg_pos0: np.ndarray      # (N, M, L, 2)
    leg_vel: np.ndarray       # (N, M, L, 2) nm/min
    present: np.ndarray       # (N, M)

    def at(self, t_min: float | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(position (N, M, 2), velocity (N, M, 2)) at time t_min: one time, or one per target
        slot (N, M) (the sensor model's report times)."""
        t = np.asarray(t_min, dtype=float)
        if self.leg_t0_min.shape[-1] == 1:
            # One leg per slot (every constant-velocity or static target): the leg lookup below
            # always picks leg 0, so skip it; the arithmetic is the same, so are the results.
            vel = self.leg_vel[..., 0, :].copy()    # a copy: callers write into what they get
            return self.leg_pos0[..., 0, :] + vel * (t - self.leg_t0_min[..., 0])[..., None], vel
        idx = np.maximum((self.leg_t0_min <= t[..., None]).sum(axis=-1) - 1, 0)[..., None]
        t0 = np.take_along_axis(self.leg_t0_min, idx, axis=-1)[..., 0]
        p0 = np.take_along_axis(self.leg_pos0, idx[..., None], axis=-2)[..., 0, :]
        vel = np.take_along_axis(self.leg_vel, idx[..., None], axis=-2)[..., 0, :]
        return p0 + vel * (t - t0)[..., None], vel


def _legs(ob: ObstacleSpec) -> list[tuple[float, tuple[float, float], tuple[float, float]]]:
    if ob.kind is ObstacleKind.STATIC:
        return [(0.0, (ob.north_nm, ob.east_nm), (0.0, 0.0))]
    if ob.route is None:
        vn, ve = course_to_velocity(ob.course_deg, ob.speed_kn)
        return [(0.0, (ob.north_nm, ob.east_nm), (float(vn), float(ve)))]
    legs = []
    t = 0.0
    for a, b in zip(ob.route[:-1], ob.route[1:]):
        speed = kn_to_nm_per_min(a.speed_kn if a.speed_kn is not None else ob.speed_kn)
        dn, de = b.north_nm - a.north_nm, b.east_nm - a.east_nm
        length = float(np.hypot(dn, de))
        vel = (speed * dn / length, speed * de / length) if length > 0 and speed > 0 else (0.0, 0.0)
        legs.append((t, (a.north_nm, a.east_nm), vel))
        t = t + length / speed if speed > 0 else np.inf
        if not np.isfinite(t):
            break
    return legs


def build_obstacles(scenarios: list[Scenario]) -> ObstacleBatch:
    n = len(scenarios)
    m = max((len(s.obstacles) for s in scenarios), default=0)
    all_legs = [[_legs(ob) for ob in s.obstacles] for s in scenarios]
    n_legs = max((len(legs) for per in all_legs for legs in per), default=1)
    t0 = np.full((n, m, n_legs), np.inf)
    t0[..., 0] = 0.0
    pos0 = np.zeros((n, m, n_legs, 2))
    vel = np.zeros((n, m, n_legs, 2))
    present = np.zeros((n, m), dtype=bool)
    for i, (s, per) in enumerate(zip(scenarios, all_legs)):
        for j, (ob, legs) in enumerate(zip(s.obstacles, per)):
            present[i, j] = True
            for k, (t, p, v) in enumerate(legs):
                t0[i, j, k], pos0[i, j, k], vel[i, j, k] = t, p, v
    return ObstacleBatch(t0, pos0, vel, present)
