"""`manoeuvre`: one simple, seamanlike own-ship manoeuvre, as a navigator.

It is the family the compliance witness (harness.witness) searches: for one encounter, is there
a plain manoeuvre a watch officer would make that keeps every COLREG oracle? Being a navigator
like any other, a witness is replayed with `mvff run` on a scenario file whose
`[own_ship.navigator]` is `kind = "manoeuvre"` with the witness's `params`.

The manoeuvre (`ManoeuvreParams.kind`):
- `hold`: hold course and speed, i.e. follow the route (MVFF track keeping, the same heading as
  the no-avoidance baseline `track-keeping`);
- `alter`: follow the route until `start_t_min`, then steer the active leg's course plus
  `size_deg` to `side` for `hold_t_min`, then return to the route (track keeping);
- `slow`: follow the route, at `speed_factor` x the service speed from `start_t_min` for
  `hold_t_min`, then back to the service speed;
- `stand-on-then-act`: the stand-on vessel's manoeuvre (Rule 17): stand on (follow the route at
  the service speed) until `start_t_min`, then alter by `size_deg` to `side` and/or reduce to
  `speed_factor` x the service speed, for `hold_t_min`, then return to the route.

The altered heading is the leg's course plus the alteration, not the track-keeping heading plus
it: off the track, track keeping turns back towards the leg, which would eat into the
alteration while it is meant to be held. Times are minutes since the start of the run.
"""

from __future__ import annotations

from enum import Enum
from typing import Annotated, Literal

import numpy as np
from pydantic import Field, model_validator

from mvff.navigators.api import Command, NavigatorParams, Observation, StepResult
from mvff.navigators.builtins import _FuzzyNavigator, rows_of
from mvff.navigators.modes import GuidanceMode
from mvff.units import wrap_pi

__all__ = ["Manoeuvre", "ManoeuvreKind", "ManoeuvreParams", "Side"]


class ManoeuvreKind(str, Enum):
    HOLD = "hold"
    ALTER = "alter"
    SLOW = "slow"
    STAND_ON_THEN_ACT = "stand-on-then-act"


class Side(str, Enum):
    STARBOARD = "starboard"
    PORT = "port"


class ManoeuvreParams(NavigatorParams):
    """One manoeuvre. Fields a kind does not use must keep their defaults (a `hold` with a
    `size_deg` is an error, not a silently ignored number)."""

    # Strings in the params table (validation is strict: no coercion into an enum).
    kind: Literal["hold", "alter", "slow", "stand-on-then-act"] = "hold"
    side: Literal["starboard", "port"] = "starboard"
    # Up to 120 deg: a turn beyond that is a round turn, not a course alteration.
    size_deg: Annotated[float, Field(ge=0.0, le=120.0)] = 0.0
    start_t_min: Annotated[float, Field(ge=0.0, le=24 * 60.0)] = 0.0
    hold_t_min: Annotated[float, Field(gt=0.0, le=24 * 60.0)] = 10.0
    # Down to a fifth of the service speed (dead slow ahead), never stopped or astern.
    speed_factor: Annotated[float, Field(ge=0.2, le=1.0)] = 1.0

    @model_validator(mode="after")
    def _fields_of_the_kind(self) -> "ManoeuvreParams":
        kind = ManoeuvreKind(self.kind)
        turns, slows = self.size_deg > 0.0, self.speed_factor < 1.0
        if kind is ManoeuvreKind.HOLD and (turns or slows):
            raise ValueError("kind 'hold' takes no size_deg or speed_factor (it holds course and speed)")
        if kind is ManoeuvreKind.ALTER and (not turns or slows):
            raise ValueError("kind 'alter' needs size_deg > 0 and no speed_factor (use 'slow' or "
                             "'stand-on-then-act' to reduce speed)")
        if kind is ManoeuvreKind.SLOW and (turns or not slows):
            raise ValueError("kind 'slow' needs speed_factor < 1 and no size_deg")
        if kind is ManoeuvreKind.STAND_ON_THEN_ACT and not (turns or slows):
            raise ValueError("kind 'stand-on-then-act' needs size_deg > 0 or speed_factor < 1 (its action)")
        return self

    @property
    def signed_size_deg(self) -> float:
        """The alteration, + = starboard."""
        return self.size_deg if self.side == Side.STARBOARD.value else -self.size_deg


class Manoeuvre(_FuzzyNavigator):
    """The manoeuvre of `ManoeuvreParams`, on MVFF track keeping (see the module docstring)."""

    name = "manoeuvre"
    version = "1"
    Params = ManoeuvreParams

    def __init__(self, scenarios, params, ctx) -> None:
        super().__init__(scenarios, params, ctx)
        ps: tuple[ManoeuvreParams, ...] = self.params  # type: ignore[assignment]
        self.offset_rad = np.deg2rad([p.signed_size_deg for p in ps])
        self.start_t_min = np.array([p.start_t_min for p in ps], dtype=float)
        self.end_t_min = self.start_t_min + np.array([p.hold_t_min for p in ps], dtype=float)
        self.speed_factor = np.array([p.speed_factor for p in ps], dtype=float)
        self.acts = np.array([p.kind != ManoeuvreKind.HOLD.value for p in ps], dtype=bool)

    def step(self, obs: Observation, state: None) -> StepResult:
        rows = obs.rows
        p = self.shared.take(rows)
        psi_tk, escape = self._track_keeping(obs, p)
        t = obs.t_min
        acting = rows_of(self.acts, rows) & (t >= rows_of(self.start_t_min, rows)) & (t < rows_of(self.end_t_min, rows))
        leg_course = np.arctan2(obs.leg.direction[:, 1], obs.leg.direction[:, 0])
        offset = rows_of(self.offset_rad, rows)
        turning = acting & (offset != 0.0)
        psi_d = np.where(turning, wrap_pi(leg_course + offset), psi_tk)
        factor = np.where(acting, rows_of(self.speed_factor, rows), 1.0)
        speed = np.where(factor < 1.0, factor * p.service_speed_nm_per_min, np.nan)
        mode = np.where(acting, GuidanceMode.COLLISION_AVOIDANCE,
                        np.where(escape, GuidanceMode.ESCAPE, GuidanceMode.TRACK_KEEPING)).astype(np.int8)
        return StepResult(Command(psi_d, speed_nm_per_min=speed, mode=mode,
                                  diagnostics={"psi_tk_rad": psi_tk, "psi_ca_rad": wrap_pi(psi_d - psi_tk),
                                               "manoeuvre_acting": acting.astype(float)}))
