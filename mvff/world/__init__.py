"""The world around the ships: environment (current, wind drift) and what the navigator's
sensors make of the targets. The simulator reaches it through three calls of `World`:

- `over_ground(t, vel)`: the velocity the guidance sees (through the water + drift);
- `drift_nm(t, dt, rows)`: the displacement the drift adds over a guidance step;
- `sensed_targets(k, t, own_pos, tgt_pos, tgt_vel, present)`: the targets as the sensors report
  them; the true states stay what is recorded and judged.

A batch without environment and sensors gets `World.still()`, whose calls return their inputs
unchanged, so such runs are computed exactly as before either existed.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mvff.scenario import Scenario
from mvff.world.environment import Environment, build_environment


@dataclass(frozen=True)
class World:
    environment: Environment | None = None
    sensors: object | None = None   # mvff.world.sensors.SensorBatch

    @staticmethod
    def still() -> "World":
        return World()

    def over_ground(self, t_min: float, vel_nm_per_min: np.ndarray) -> np.ndarray:
        if self.environment is None:
            return vel_nm_per_min
        return vel_nm_per_min + self.environment.drift_nm_per_min(t_min)

    def drift_nm(self, t_min: float, dt_min: float, rows: np.ndarray | None = None) -> np.ndarray | None:
        """(K, 2) displacement of rows (all when None) over [t, t + dt]; None without drift."""
        if self.environment is None:
            return None
        d = self.environment.displacement_nm(t_min, dt_min)
        return d if rows is None else d[rows]

    def sensed_targets(self, step: int, t_min: float, own_pos: np.ndarray, tgt_pos: np.ndarray,
                       tgt_vel: np.ndarray, present: np.ndarray
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        if self.sensors is None:
            return tgt_pos, tgt_vel, present
        return self.sensors.sense(step, t_min, own_pos, tgt_pos, tgt_vel, present)


def build_world(scenarios: Sequence[Scenario], dt_min: float, motion=None) -> World:
    """The world of a batch (`World.still()` when no scenario has an environment or sensors).
    motion: the targets' true motion the sensors report from, `at(t)` (mvff.sim.traffic.
    TargetMotion); None = the scenarios' scripted motion."""
    from mvff.world.sensors import build_sensors

    return World(environment=build_environment(scenarios), sensors=build_sensors(scenarios, dt_min, motion))
