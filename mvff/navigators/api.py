"""The public navigator interface: what every navigator, built-in or plugin, implements.

The simulator groups the scenarios of a batch by navigator name and makes one navigator object
per group: `cls(scenarios, params, ctx)`, where `scenarios[i]` is the frozen spec of the group's
row i and `params[i]` its validated `cls.Params`. Each guidance step (every `dt_min`) it calls
`step(obs, state)` with the rows of the group that are still running (`obs.rows`), and reads back
a `Command` per row. A run that has ended is never stepped again, so rows drop out of `obs`.
The observation's arrays are read-only (often views of the simulator's own): a navigator that
needs to change one works on a copy; writing into one is an error naming the navigator.

Frame, units and signs (the same everywhere in mvff):
- positions are north, east in nautical miles in the scenario's local frame;
- headings and courses are compass angles in radians: 0 = north, + = clockwise (to starboard),
  wrapped to (-pi, pi];
- velocities are over ground, north and east components in nm/min (1 kn = 1/60 nm/min);
- time is minutes since the start of the run.

State: a navigator that remembers anything between steps returns it from `init_state(n)`, a
frozen dataclass whose fields are arrays with the group's rows on axis 0 (or None). The
simulator slices it to `obs.rows` before `step` and writes the returned rows back, so a
navigator only ever sees, and returns, the state of the rows it is asked about. State starts
afresh with every run, and never crosses scenarios.

Route leg: `obs.leg` is a `LegGeometry` (below; mvff.guidance.route computes it) of the K rows' active legs (the
leg own ship is on, waypoint i -> i + 1; the first waypoint is the start of the first leg), all
in the frame above:
- `start`, `end`: (K, 2) north, east of the leg's first and second waypoint, nm;
- `direction`: (K, 2) unit vector from `start` to `end` (north, east; (0, 0) for a zero-length
  leg);
- `length_nm`: (K,) length of the leg;
- `along_nm`: (K,) progress along the leg from `start` (own position projected on the leg's
  line; < 0 before `start`, > `length_nm` past `end`);
- `cross_nm`: (K,) signed distance of own ship from the leg's line, + = starboard of it
  (right of the direction of travel);
- `to_end_nm`: (K,) straight-line distance from own ship to `end`.

Commands: a desired heading per row and, optionally, a speed over ground (NaN = keep the service
speed), which the simulator turns into the ship model's thrust (docs/sbmpc.md). Diagnostics are
free-form named (K,) float arrays, stored with the run and recorded in MCAP as they are named.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar, Protocol

import numpy as np

from mvff.strict import StrictModel

# The interface depends on neither the scenario model nor the simulator: a navigator is handed
# the frozen scenario specs (mvff.scenario.Scenario) and a context (mvff.sim.SimContext), and
# this module only states what it may ask of the context.
__all__ = ["Command", "LegGeometry", "Navigator", "NavigatorContext", "NavigatorParams", "NoParams", "Observation",
           "StepResult"]


class NavigatorParams(StrictModel):
    """Base of a navigator's parameter model: read from the scenario file, immutable, and strict
    about unknown keys and non-finite numbers (a typo is an error, never a default)."""


class NoParams(NavigatorParams):
    """For a navigator without parameters."""


@dataclass(frozen=True)
class LegGeometry:
    start: np.ndarray          # (N, 2) leg start waypoint
    end: np.ndarray            # (N, 2) next waypoint
    direction: np.ndarray      # (N, 2) unit vector along the leg
    length_nm: np.ndarray      # (N,)
    along_nm: np.ndarray       # (N,) progress along the leg from its start
    cross_nm: np.ndarray       # (N,) signed distance from the track line, + = starboard of it
    to_end_nm: np.ndarray      # (N,) distance to the next waypoint


class NavigatorContext(Protocol):
    """What a navigator may ask of the context it is built with (mvff.sim.SimContext is one)."""

    def rules_for(self, scenarios: Sequence[Any]) -> tuple[Any, np.ndarray]:
        """(the fuzzy rule bases of these scenarios, stacked when several, and each one's row in them)."""
        ...


@dataclass(frozen=True)
class Observation:
    """What the navigator sees of K running rows of its group at one guidance step.

    Targets are padded to the largest count M of the group; `target_present` says which slots
    are real and `target_ids[k]` names the real slots of row k in order.
    """

    rows: np.ndarray                      # (K,) intp: the group's rows (index of scenarios/params)
    t_min: np.ndarray                     # (K,) time since the start of the run
    scenario_ids: tuple[str, ...]         # (K,)
    own_pos_nm: np.ndarray                # (K, 2) north, east
    own_heading_rad: np.ndarray           # (K,) compass
    own_vel_nm_per_min: np.ndarray        # (K, 2) over ground, north, east
    service_speed_nm_per_min: np.ndarray  # (K,) the speed the ship runs at without a command
    leg: LegGeometry                      # the active route leg of each row (fields: module docstring)
    target_ids: tuple[tuple[str, ...], ...]  # (K,) ids of the real target slots
    target_pos_nm: np.ndarray             # (K, M, 2)
    target_vel_nm_per_min: np.ndarray     # (K, M, 2)
    target_present: np.ndarray            # (K, M) bool


@dataclass(frozen=True)
class Command:
    """A navigator's output for the K rows of an `Observation`, in the same order."""

    heading_rad: np.ndarray                        # (K,) desired heading, compass
    speed_nm_per_min: np.ndarray | None = None     # (K,) NaN or None = keep the service speed
    mode: np.ndarray | None = None                 # (K,) int8 mvff.navigators.modes.GuidanceMode
    diagnostics: Mapping[str, np.ndarray] = field(default_factory=dict)  # name -> (K,) float


@dataclass(frozen=True)
class StepResult:
    command: Command
    state: Any = None                              # the rows' new state (same type as init_state)


class Navigator(ABC):
    """Subclass this, set `name`, `version` and `Params`, and implement `step`.

    `name` is the key the navigator is registered and stored under; `version` and the hash of
    each scenario's params are part of the run id, so two navigators, or two versions or
    parameter sets of one, never share a run.
    """

    name: ClassVar[str]
    version: ClassVar[str] = "0"
    Params: ClassVar[type[NavigatorParams]] = NoParams
    # Seconds each call of __init__, init_state and step may take before the run fails (exit 2)
    # instead of hanging (mvff.navigators.deadline); None: no deadline.
    step_timeout_s: ClassVar[float | None] = 60.0
    # What a report may draw for this navigator beyond its tracks, by declaration (never
    # guessed from its name): "ca_circle" = the scenario's collision-avoidance radius
    # (own_ship.navigator.ca_radius_nm) around own ship, for a navigator that steers by it.
    overlays: ClassVar[tuple[str, ...]] = ()

    def __init__(self, scenarios: Sequence[Any], params: Sequence[NavigatorParams],
                 ctx: NavigatorContext) -> None:
        self.scenarios = tuple(scenarios)
        self.params = tuple(params)
        self.ctx = ctx

    def init_state(self, n: int) -> Any:
        """The state of n rows at the start of a run (None: the navigator keeps none)."""
        return None

    @abstractmethod
    def step(self, obs: Observation, state: Any) -> StepResult:
        ...

    def close(self) -> None:
        """Release what the navigator holds (a child process, a connection). The simulator
        calls it once the batch has run, or failed; the default holds nothing."""
