"""An example navigator plugin: a fixed starboard rule, written on mvff's public interface.

    mvff campaign --count 70 --navigator examples/navigators/starboard_rule.py:StarboardRule --workers 2 --out DIR

Rule: while any target has 0 < TCPA < `tcpa_max_min` (10 min) and DCPA < `dcpa_max_nm` (1 nm),
steer `turn_deg` (30 deg) to starboard of the route leg's course; then return to the track.

The DCPA and TCPA are those of the current velocities. Measured that way, the turn itself
opens the DCPA beyond 1 nm, so a rule read step by step would turn back at once and chatter at
the threshold. The rule therefore keeps per-run state: a turn, once started for a target, is
held until that target's CPA has passed (TCPA <= 0); then the ship steers back to the leg by
line of sight (a point `lookahead_nm` ahead on the leg).

Everything works on the whole batch of rows at once (numpy arrays, no loop per ship). Frame and
units are those of `mvff.navigators.api`: positions north/east in nm, compass headings in
radians (+ = starboard), velocities in nm/min, time in minutes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydantic import Field

from mvff.navigators.api import Command, Navigator, NavigatorParams, Observation, StepResult

TRACK_KEEPING, COLLISION_AVOIDANCE = 0, 2     # mvff.sim.trajectory.GuidanceMode values


class StarboardRuleParams(NavigatorParams):
    """`[own_ship.navigator.params]` of this navigator (all optional)."""

    turn_deg: float = Field(30.0, gt=0.0, le=90.0)
    tcpa_max_min: float = Field(10.0, gt=0.0)
    dcpa_max_nm: float = Field(1.0, gt=0.0)
    lookahead_nm: float = Field(2.0, gt=0.0)


@dataclass(frozen=True)
class HoldState:
    target_slot: np.ndarray      # (n,) int: the target slot the turn is held for, -1 = none


def cpa(obs: Observation) -> tuple[np.ndarray, np.ndarray]:
    """(DCPA nm, TCPA min), (K, M), of every target at the current velocities."""
    rel_p = obs.target_pos_nm - obs.own_pos_nm[:, None, :]
    rel_v = obs.target_vel_nm_per_min - obs.own_vel_nm_per_min[:, None, :]
    vv = np.einsum("kmi,kmi->km", rel_v, rel_v)
    tcpa = np.where(vv > 1e-12, -np.einsum("kmi,kmi->km", rel_p, rel_v) / np.where(vv > 1e-12, vv, 1.0), -np.inf)
    closest = rel_p + rel_v * np.clip(tcpa, 0.0, None)[..., None]
    return np.hypot(closest[..., 0], closest[..., 1]), tcpa


class StarboardRule(Navigator):
    name = "starboard-rule"
    version = "1"
    Params = StarboardRuleParams

    def __init__(self, scenarios, params, ctx) -> None:
        super().__init__(scenarios, params, ctx)
        self.turn_rad = np.radians([p.turn_deg for p in self.params])
        self.tcpa_max = np.array([p.tcpa_max_min for p in self.params])
        self.dcpa_max = np.array([p.dcpa_max_nm for p in self.params])
        self.lookahead = np.array([p.lookahead_nm for p in self.params])

    def init_state(self, n: int) -> HoldState:
        return HoldState(np.full(n, -1, dtype=np.intp))

    def step(self, obs: Observation, state: HoldState) -> StepResult:
        r = obs.rows
        k = np.arange(r.size)
        dcpa, tcpa = cpa(obs)
        risk = obs.target_present & (tcpa > 0.0) & (tcpa < self.tcpa_max[r, None]) & (dcpa < self.dcpa_max[r, None])
        slot = state.target_slot.copy()
        # A held turn ends when its target's CPA has passed.
        held = slot >= 0
        slot[held & ~(tcpa[k, np.maximum(slot, 0)] > 0.0)] = -1
        # A new turn starts for the risky target with the nearest CPA in time.
        start = (slot < 0) & risk.any(axis=1)
        first = np.argmin(np.where(risk, tcpa, np.inf), axis=1)
        slot[start] = first[start]

        leg_course = np.arctan2(obs.leg.direction[:, 1], obs.leg.direction[:, 0])
        # Back to the track by line of sight: cross_nm > 0 is starboard of the leg, so steer port.
        to_track = leg_course - np.arctan2(obs.leg.cross_nm, self.lookahead[r])
        turning = slot >= 0
        heading = np.where(turning, leg_course + self.turn_rad[r], to_track)
        heading = (heading + np.pi) % (2.0 * np.pi) - np.pi
        mode = np.where(turning, COLLISION_AVOIDANCE, TRACK_KEEPING).astype(np.int8)
        return StepResult(Command(heading, mode=mode, diagnostics={"held_target_slot": slot.astype(float)}),
                          HoldState(slot))
