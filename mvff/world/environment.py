"""Current and wind drift of a batch: velocities as functions of time, one row per scenario.

Each flow (a scenario's `environment.current`, `environment.wind_drift`; mvff.scenario) is a
piecewise-linear velocity in (north, east): a constant flow is one breakpoint; between
breakpoints the components are interpolated linearly and held before the first and after the
last. A scenario without an environment has a zero flow. Everything is arrays of shape (N, K)
(K = the most breakpoints in the batch, padded by repeating the last one), so a batch is
evaluated at once.

The simulator (mvff.sim.simulator) adds the summed drift to the ship's velocity through the
water: the guidance sees speed and course over ground, and the recorded positions are the ground
track. The ship model itself is unchanged, since its dynamics do not depend on position; the
displacement over a guidance step is the trapezoid of the drift at its two ends (exact unless a
breakpoint falls inside the step). The oracles, metrics and classification get the same drift
back from the scenarios (`drift_kn`), so a stored run needs no extra column.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mvff.scenario import Scenario
from mvff.units import course_to_velocity, nm_per_min_to_kn


@dataclass(frozen=True)
class FlowBatch:
    """Piecewise-linear flows, (N, K): breakpoint times and north/east velocity in nm/min."""

    t_min: np.ndarray
    north: np.ndarray
    east: np.ndarray

    def over(self, t_min: np.ndarray) -> np.ndarray:
        """(N, T, 2) velocity at the times t_min (T,), nm/min."""
        n, k = self.t_min.shape
        t = np.broadcast_to(np.asarray(t_min, dtype=float)[None, :], (n, np.size(t_min)))
        upper = np.clip((self.t_min[:, None, :] <= t[..., None]).sum(axis=-1), 1, max(k - 1, 0))  # (N, T)
        lower = np.maximum(upper - 1, 0)
        t0 = np.take_along_axis(self.t_min, lower, 1)
        t1 = np.take_along_axis(self.t_min, upper, 1)
        span = t1 - t0
        w = np.where(span > 0.0, np.clip((t - t0) / np.where(span > 0.0, span, 1.0), 0.0, 1.0), 0.0)
        out = []
        for comp in (self.north, self.east):
            a, b = np.take_along_axis(comp, lower, 1), np.take_along_axis(comp, upper, 1)
            out.append(a + w * (b - a))
        return np.stack(out, axis=-1)

    def at(self, t_min: float) -> np.ndarray:
        """(N, 2) velocity at time t_min, nm/min."""
        return self.over(np.array([t_min]))[:, 0, :]


def _points(flow) -> list[tuple[float, float, float]]:
    if flow is None:
        return [(0.0, 0.0, 0.0)]
    if flow.breakpoints is None:
        return [(0.0, flow.set_deg, flow.drift_kn)]
    return [(p.t_min, p.set_deg, p.drift_kn) for p in flow.breakpoints]


def _flow_batch(flows: Sequence) -> FlowBatch:
    pts = [_points(f) for f in flows]
    k = max(len(p) for p in pts)
    t = np.zeros((len(pts), k))
    vel = np.zeros((len(pts), k, 2))
    for i, row in enumerate(pts):
        row = row + [row[-1]] * (k - len(row))
        t[i] = [p[0] for p in row]
        # Padding repeats the last breakpoint at a later time, so the value holds after it.
        t[i, len(pts[i]):] = t[i, len(pts[i]) - 1] + np.arange(1, k - len(pts[i]) + 1)
        vel[i] = course_to_velocity([p[1] for p in row], [p[2] for p in row])  # nm/min
    return FlowBatch(t, vel[..., 0], vel[..., 1])


@dataclass(frozen=True)
class Environment:
    """The current and the wind drift of a batch of scenarios."""

    current: FlowBatch
    wind_drift: FlowBatch

    def drift_nm_per_min(self, t_min: np.ndarray | float) -> np.ndarray:
        """(N, 2) current + wind drift at time t_min, nm/min (north, east)."""
        return self.current.at(t_min) + self.wind_drift.at(t_min)

    def displacement_nm(self, t_min: float, dt_min: float) -> np.ndarray:
        """(N, 2) drift displacement over [t_min, t_min + dt_min] (trapezoid)."""
        return 0.5 * dt_min * (self.drift_nm_per_min(t_min) + self.drift_nm_per_min(t_min + dt_min))


def build_environment(scenarios: Sequence[Scenario]) -> Environment | None:
    """The batch's environment, or None when no scenario has one (the simulator then runs the
    arithmetic of a still sea exactly as before)."""
    envs = [s.environment for s in scenarios]
    if all(e is None or (e.current is None and e.wind_drift is None) for e in envs):
        return None
    return Environment(
        current=_flow_batch([None if e is None else e.current for e in envs]),
        wind_drift=_flow_batch([None if e is None else e.wind_drift for e in envs]),
    )


def drift_kn(scenarios: Sequence[Scenario], t_min: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """(north, east) drift in kn, each (N, T), at the times t_min (T,) of a trajectory; None when
    no scenario has an environment (callers then use the velocity through the water as is)."""
    env = build_environment(scenarios)
    if env is None:
        return None
    v = nm_per_min_to_kn(env.current.over(t_min) + env.wind_drift.over(t_min))   # (N, T, 2)
    return v[..., 0], v[..., 1]
