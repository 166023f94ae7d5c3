"""The scalar adapter: a navigator written for one ship at a time, run on mvff's batches.

Subclass `ScalarNavigator` and implement `decide(ship, params, state) -> (ScalarCommand, state)`,
or wrap a plain function with `scalar_navigator(fn, name=...)`. `ship` is a `ShipView`: one row
of the `Observation`, with only its real targets, as floats and small arrays in the same frame,
units and signs (positions north/east nm, compass headings in radians, + = starboard,
velocities nm/min, time min). The per-ship state is any Python object (`init_row_state`),
kept per run and reset for each run like a batched navigator's.

Cost: `step` calls `decide` once per running ship per guidance step, a Python loop; the batched
form pays one numpy call per step for all ships. `python -m benchmarks --only navigators` measures
the same track-keeping rule written both ways side by side ("batched ÷ scalar"). Use it for a
handful of scenarios or to port an existing per-ship controller; write the batched form for
campaigns.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mvff.navigators.api import Command, Navigator, NavigatorParams, NoParams, Observation, StepResult

__all__ = ["ScalarCommand", "ScalarNavigator", "ShipView", "scalar_navigator"]


@dataclass(frozen=True)
class ShipView:
    """One ship of an `Observation` (see `mvff.navigators.api` for frame and units)."""

    t_min: float
    scenario_id: str
    pos_nm: np.ndarray               # (2,) north, east
    heading_rad: float
    vel_nm_per_min: np.ndarray       # (2,)
    service_speed_nm_per_min: float
    leg_start_nm: np.ndarray         # (2,) the active leg
    leg_end_nm: np.ndarray           # (2,) the next waypoint
    leg_course_rad: float
    cross_track_nm: float            # + = starboard of the leg
    target_ids: tuple[str, ...]
    target_pos_nm: np.ndarray        # (m, 2) real targets only
    target_vel_nm_per_min: np.ndarray  # (m, 2)


@dataclass(frozen=True)
class ScalarCommand:
    heading_rad: float
    speed_nm_per_min: float | None = None      # None = keep the service speed
    mode: int | None = None                    # mvff.sim.trajectory.GuidanceMode value
    diagnostics: Mapping[str, float] = field(default_factory=dict)


def ship_view(obs: Observation, k: int) -> ShipView:
    present = obs.target_present[k]
    direction = obs.leg.direction[k]
    return ShipView(
        t_min=float(obs.t_min[k]), scenario_id=obs.scenario_ids[k], pos_nm=obs.own_pos_nm[k],
        heading_rad=float(obs.own_heading_rad[k]), vel_nm_per_min=obs.own_vel_nm_per_min[k],
        service_speed_nm_per_min=float(obs.service_speed_nm_per_min[k]), leg_start_nm=obs.leg.start[k],
        leg_end_nm=obs.leg.end[k], leg_course_rad=float(np.arctan2(direction[1], direction[0])),
        cross_track_nm=float(obs.leg.cross_nm[k]), target_ids=obs.target_ids[k],
        target_pos_nm=obs.target_pos_nm[k][present], target_vel_nm_per_min=obs.target_vel_nm_per_min[k][present])


class ScalarNavigator(Navigator):
    """A Navigator from a per-ship `decide`; see the module docstring for its cost."""

    def init_row_state(self, row: int) -> Any:
        """The state of group row `row` at the start of a run (None: keeps none)."""
        return None

    def init_state(self, n: int) -> np.ndarray:
        # An object array: the simulator slices and writes back rows of it like any state array.
        state = np.empty(n, dtype=object)
        state[:] = [self.init_row_state(i) for i in range(n)]
        return state

    def decide(self, ship: ShipView, params: NavigatorParams, state: Any) -> tuple[ScalarCommand, Any]:
        raise NotImplementedError

    def step(self, obs: Observation, state: np.ndarray) -> StepResult:
        k_rows = obs.rows.size
        heading = np.empty(k_rows)
        speed = np.full(k_rows, np.nan)
        mode = np.zeros(k_rows, dtype=np.int8)
        diagnostics: dict[str, np.ndarray] = {}
        new_state = np.empty(k_rows, dtype=object)
        for k in range(k_rows):
            row = int(obs.rows[k])
            command, new_state[k] = self.decide(ship_view(obs, k), self.params[row], state[k])
            heading[k] = command.heading_rad
            if command.speed_nm_per_min is not None:
                speed[k] = command.speed_nm_per_min
            if command.mode is not None:
                mode[k] = command.mode
            for name, value in command.diagnostics.items():
                diagnostics.setdefault(name, np.full(k_rows, np.nan))[k] = value
        return StepResult(Command(heading, speed_nm_per_min=speed, mode=mode, diagnostics=diagnostics), new_state)


def scalar_navigator(fn: Callable[[ShipView, NavigatorParams], float | ScalarCommand], *, name: str,
                     version: str = "0", params: type[NavigatorParams] = NoParams) -> type[ScalarNavigator]:
    """A stateless navigator class from `fn(ship, params) -> heading_rad or ScalarCommand`.

    Bind the result to a module-level name so that a spec `module:Name` (or `file.py:Name`)
    finds it in every worker process."""

    def decide(self, ship: ShipView, p: NavigatorParams, state: Any) -> tuple[ScalarCommand, Any]:
        out = fn(ship, p)
        return (out if isinstance(out, ScalarCommand) else ScalarCommand(float(out))), None

    attrs: dict[str, Any] = {"name": name, "version": version, "Params": params, "decide": decide,
                             "__doc__": fn.__doc__, "__module__": getattr(fn, "__module__", __name__)}
    return type(f"Scalar_{fn.__name__}", (ScalarNavigator,), attrs)


