"""Batch building: the arrays (N, ...) of a batch of scenarios, one row per scenario and per navigating target."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mvff.control.course import CourseController, RudderLimits
from mvff.scenario import ControllerKind, Scenario
from mvff.ships.lee2004 import EAST, NORTH, PSI, SURGE, Lee2004Params
from mvff.world.obstacles import ObstacleBatch, build_obstacles
from mvff.sim.traffic import Traffic, expand
from mvff.units import kn_to_nm_per_min

__all__ = ["ScenarioBatch", "build_batch", "group_for_batching"]


@dataclass(frozen=True)
class ScenarioBatch:
    scenarios: tuple[Scenario, ...]
    dt_min: float
    inner_steps: int
    n_steps: int
    duration_min: np.ndarray          # (N,)
    x0: np.ndarray                    # (6, N) initial state
    ship: Lee2004Params
    rudder: RudderLimits
    controller: CourseController
    navigators: tuple[str, ...]       # (N,) navigator spec of each row
    service_speed_nm_per_min: np.ndarray  # (N,)
    acceptance_nm: np.ndarray
    waypoints: np.ndarray             # (N, W, 2)
    n_waypoints: np.ndarray           # (N,)
    obstacles: ObstacleBatch
    traffic: Traffic                  # the rows: the scenarios given, then the navigating targets


def _arr(values) -> np.ndarray:
    return np.asarray(values, dtype=float)


def build_batch(scenarios: Sequence[Scenario]) -> ScenarioBatch:
    """Arrays of shape (N, ...) from frozen specs: one row per scenario given, then one per
    navigating target, the scenario seen from it (mvff.sim.traffic.expand). All scenarios must
    share dt_min and inner_steps (`group_for_batching` splits a mixed list)."""
    scenarios = tuple(scenarios)
    if not scenarios:
        raise ValueError("a batch needs at least one scenario")
    traffic = expand(scenarios)
    scenarios = traffic.rows
    dts = {s.dt_min for s in scenarios}
    inner = {s.own_ship.controller.inner_steps for s in scenarios}
    if len(dts) != 1 or len(inner) != 1:
        raise ValueError(f"one batch needs one dt_min and inner_steps, got {sorted(dts)} and {sorted(inner)}")
    dt = dts.pop()
    own = [s.own_ship for s in scenarios]
    model = [o.model for o in own]
    speed = kn_to_nm_per_min(_arr([o.speed_kn for o in own]))
    f = _arr([m.f_per_min for m in model])
    ship = Lee2004Params(
        a_per_min=_arr([m.a_per_min for m in model]),
        b_min=_arr([m.b_min for m in model]),
        c_per_min=_arr([m.c_per_min for m in model]),
        f_per_min=f,
        w_nm_per_rad2=_arr([m.w_nm_per_rad2 for m in model]),
        thrust_nm_per_min2=Lee2004Params.thrust_for_speed(speed, f),
        g1_nm_per_min=_arr([m.g1_nm_per_min for m in model]),
        g2_min_per_nm2=_arr([m.g2 for m in model]),
        sway_damping_per_min=_arr([m.f_per_min if m.sway_damping_per_min is None else m.sway_damping_per_min
                                   for m in model]),
    )
    x0 = np.zeros((6, len(scenarios)))
    x0[NORTH] = [o.north_nm for o in own]
    x0[EAST] = [o.east_nm for o in own]
    x0[PSI] = np.radians([o.heading_deg for o in own])
    x0[SURGE] = speed
    routes = []
    for o in own:
        pts = [(w.north_nm, w.east_nm) for w in o.waypoints]
        # A single waypoint is reached along the track from the start position.
        routes.append([(o.north_nm, o.east_nm)] + pts if len(pts) == 1 else pts)
    n_wp = np.array([len(r) for r in routes])
    waypoints = np.zeros((len(scenarios), n_wp.max(), 2))
    for i, r in enumerate(routes):
        waypoints[i, : len(r)] = r
        waypoints[i, len(r):] = r[-1]
    ctrl = [o.controller for o in own]
    kp = _arr([c.kp for c in ctrl])
    pid = np.array([c.kind is ControllerKind.PID for c in ctrl])
    nav = [o.navigator for o in own]
    durations = _arr([s.duration_min for s in scenarios])
    return ScenarioBatch(
        scenarios=scenarios,
        dt_min=dt,
        inner_steps=inner.pop(),
        n_steps=int(round(durations.max() / dt)) + 1,
        duration_min=durations,
        x0=x0,
        ship=ship,
        rudder=RudderLimits(np.radians([m.rudder_limit_deg for m in model]),
                            np.radians([m.rudder_rate_limit_deg_per_min for m in model])),
        controller=CourseController(kp,
                                    np.where(pid, [c.ki_per_min for c in ctrl], 0.0),
                                    np.where(pid, [c.kd_min for c in ctrl], 0.0)),
        navigators=tuple(n.kind for n in nav),
        service_speed_nm_per_min=speed,
        acceptance_nm=_arr([n.acceptance_radius_nm for n in nav]),
        waypoints=waypoints,
        n_waypoints=n_wp,
        obstacles=build_obstacles(list(scenarios)),
        traffic=traffic,
    )


def group_for_batching(scenarios: Sequence[Scenario], max_batch: int = 2048) -> list[list[int]]:
    """Indices of `scenarios` grouped into batches that share dt_min and inner_steps."""
    groups: dict[tuple[float, int], list[int]] = {}
    for i, s in enumerate(scenarios):
        groups.setdefault((s.dt_min, s.own_ship.controller.inner_steps), []).append(i)
    return [idx[k:k + max_batch] for idx in groups.values() for k in range(0, len(idx), max_batch)]
