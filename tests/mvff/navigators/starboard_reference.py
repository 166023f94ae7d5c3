"""An in-process reference of the starboard rule of examples/navigators/starboard_client.py, for
the tests that compare the two (a file plugin: `tests/mvff/navigators/starboard_reference.py:StarboardReference`).

Written from the rule's statement, not from either example's code: with each target's TCPA and
DCPA from relative position and velocity over ground, a target is a risk while
0 < TCPA < tcpa_max_min and DCPA < dcpa_max_nm. A row without a held turn that has a risk starts
one for its risky target of least TCPA; the turn is held until that target's TCPA is no longer
positive. Held: leg course + turn_deg. Otherwise: line of sight to the track, leg course minus
atan(cross track / lookahead).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mvff.navigators.api import Command, Navigator, NavigatorParams, Observation, StepResult
from mvff.sim.trajectory import GuidanceMode
from mvff.units import wrap_pi


@dataclass(frozen=True)
class Held:
    slot: np.ndarray   # (n,) intp: the target slot whose turn is held, -1 = none


class StarboardReference(Navigator):
    name = "starboard-reference"

    class Params(NavigatorParams):
        turn_deg: float = 30.0
        tcpa_max_min: float = 10.0
        dcpa_max_nm: float = 1.0
        lookahead_nm: float = 2.0

    def init_state(self, n: int) -> Held:
        return Held(np.full(n, -1, dtype=np.intp))

    def step(self, obs: Observation, state: Held) -> StepResult:
        p = [self.params[r] for r in obs.rows]
        turn = np.radians([q.turn_deg for q in p])
        tcpa_max = np.array([q.tcpa_max_min for q in p])[:, None]
        dcpa_max = np.array([q.dcpa_max_nm for q in p])[:, None]
        lookahead = np.array([q.lookahead_nm for q in p])
        rel = obs.target_pos_nm - obs.own_pos_nm[:, None, :]
        vrel = obs.target_vel_nm_per_min - obs.own_vel_nm_per_min[:, None, :]
        vv = (vrel ** 2).sum(-1)
        closing = obs.target_present & (vv > 1e-12)
        tcpa = np.where(closing, -(rel * vrel).sum(-1) / np.where(closing, vv, 1.0), np.nan)
        dcpa = np.where(closing, np.hypot(*(rel + vrel * np.nan_to_num(tcpa)[..., None]).transpose(2, 0, 1)), np.nan)
        risky = closing & (tcpa > 0) & (tcpa < tcpa_max) & (dcpa < dcpa_max)
        rows = np.arange(len(obs.rows))
        slot = state.slot.copy()
        holding = slot >= 0
        passed = ~(np.where(holding, tcpa[rows, np.maximum(slot, 0)], np.nan) > 0)  # NaN (not closing): passed
        slot[holding & passed] = -1
        start = (slot < 0) & risky.any(axis=1)
        slot[start] = np.argmin(np.where(risky, tcpa, np.inf), axis=1)[start]
        d = obs.leg.end - obs.leg.start
        course = np.arctan2(d[:, 1], d[:, 0])
        turning = slot >= 0
        heading = wrap_pi(np.where(turning, course + turn, course - np.arctan2(obs.leg.cross_nm, lookahead)))
        mode = np.where(turning, GuidanceMode.COLLISION_AVOIDANCE, GuidanceMode.TRACK_KEEPING).astype(np.int8)
        return StepResult(Command(heading_rad=heading, mode=mode, diagnostics={"held_target_slot": slot.astype(float)}),
                          Held(slot))
