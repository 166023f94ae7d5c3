"""An in-process reference of the starboard rule of examples/navigators/starboard_client.py, for
the tests that compare the two (a file plugin: `tests/mvff/navigators/starboard_reference.py:StarboardReference`)."""

from __future__ import annotations

import numpy as np

from mvff.navigators.api import Command, Navigator, NavigatorParams, Observation, StepResult
from mvff.sim.trajectory import GuidanceMode
from mvff.units import wrap_pi


class StarboardReference(Navigator):
    """The starboard rule in process, written from its statement (not from the client's code):
    with each target's TCPA and DCPA from relative position and velocity over ground, a risk is
    0 < TCPA < tcpa_max_min and DCPA < dcpa_max_nm; the heading is the line-of-sight track heading
    (leg course, minus atan(cross track / lookahead)), plus turn_deg while any target is a risk."""

    name = "starboard-reference"

    class Params(NavigatorParams):
        turn_deg: float = 30.0
        tcpa_max_min: float = 10.0
        dcpa_max_nm: float = 1.0
        lookahead_nm: float = 2.0

    def step(self, obs: Observation, state) -> StepResult:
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
        any_risk = risky.any(axis=1)
        d = obs.leg.end - obs.leg.start
        track = np.arctan2(d[:, 1], d[:, 0]) - np.arctan2(obs.leg.cross_nm, lookahead)
        heading = wrap_pi(track + np.where(any_risk, turn, 0.0))
        worst = np.argmin(np.where(risky, dcpa, np.inf), axis=1)
        rows = np.arange(len(obs.rows))
        diagnostics = {
            "risk_dcpa_nm": np.where(any_risk, dcpa[rows, worst], np.nan),
            "risk_targets": risky.sum(axis=1).astype(float),
            "risk_tcpa_min": np.where(any_risk, tcpa[rows, worst], np.nan),
        }
        mode = np.where(any_risk, GuidanceMode.COLLISION_AVOIDANCE, GuidanceMode.TRACK_KEEPING).astype(np.int8)
        return StepResult(Command(heading_rad=heading, mode=mode, diagnostics=diagnostics))
