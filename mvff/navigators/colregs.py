"""`colregs`: the rule-based COLREG navigator (mvff.guidance.colregs) on MVFF's route following.

The route heading psi_tk is MVFF's track keeping (the same as the track-keeping baseline, so a
stand-on run sails exactly its counterfactual); the role logic replaces it with a held
alteration while own ship gives way or acts as stand-on vessel, and may command a reduced speed.
Registered under the entry-point group `mvff.navigators` like the other built-ins.

Diagnostics: `psi_tk_rad`, `psi_ca_rad` (as every built-in), `colregs_action` (mvff.guidance.
colregs.Action), `colregs_speed_factor`, `colregs_role` (the role toward the nearest target with
a role, 0 if none), `colregs_roles` (how many targets have a role) and `colregs_not_acting` (how
many give-way targets own ship has found not acting, Rule 17(a)(ii)).
"""

from __future__ import annotations

import numpy as np

from mvff.guidance.colregs import Action, ColregsParams, ColregsState, Role
from mvff.guidance.colregs import step as colregs_step
from mvff.navigators.api import Command, Observation, StepResult
from mvff.navigators.builtins import _FuzzyNavigator, rows_of
from mvff.navigators.modes import GuidanceMode
from mvff.units import wrap_pi

__all__ = ["Colregs"]


class Colregs(_FuzzyNavigator):
    """Plays its COLREG role toward each target: give way, stand on, act in extremis."""

    name = "colregs"
    # 2: escalation never to a smaller alteration; passing distances are the least range within
    # the horizon; alterations commanded as size / settle_fraction (docs/colregs.md, "Version 2").
    version = "2"
    Params = ColregsParams

    def __init__(self, scenarios, params, ctx) -> None:
        super().__init__(scenarios, params, ctx)
        self.dt_min = np.array([s.dt_min for s in self.scenarios], dtype=float)
        # Rows sharing a parameter set are decided in one vectorised call.
        groups: dict[ColregsParams, list[int]] = {}
        for i, p in enumerate(self.params):
            groups.setdefault(p, []).append(i)
        self.param_sets = list(groups)
        self.param_set_of_row = np.zeros(len(self.params), dtype=np.intp)
        for j, p in enumerate(self.param_sets):
            self.param_set_of_row[groups[p]] = j

    def init_state(self, n: int) -> ColregsState:
        # One slot per obstacle of the group's largest scenario: the observation's padding.
        return ColregsState.initial(n, max((len(s.obstacles) for s in self.scenarios), default=0))

    def step(self, obs: Observation, state: ColregsState) -> StepResult:
        p = self.shared.take(obs.rows)
        psi_tk, escape = self._track_keeping(obs, p)
        k_rows, m = obs.target_present.shape
        heading = psi_tk.copy()
        factor = np.ones(k_rows)
        action = np.zeros(k_rows, np.int8)
        roles = np.zeros((k_rows, m), np.int8)
        ranges = np.full((k_rows, m), np.inf)
        new = {f: getattr(state, f).copy() for f in state.__dataclass_fields__}
        sets = rows_of(self.param_set_of_row, obs.rows)
        for j, params in enumerate(self.param_sets):
            k = np.arange(k_rows) if len(self.param_sets) == 1 else np.flatnonzero(sets == j)
            if not k.size:
                continue
            sub = state if k.size == k_rows else ColregsState(
                **{f: getattr(state, f)[k] for f in state.__dataclass_fields__})
            d = colregs_step(obs.own_pos_nm[k], obs.own_heading_rad[k], obs.own_vel_nm_per_min[k], psi_tk[k],
                             obs.target_pos_nm[k], obs.target_vel_nm_per_min[k], obs.target_present[k],
                             p.course_time_const_min[k], self.dt_min[obs.rows[k]], sub, params,
                             psi_leg=np.arctan2(obs.leg.direction[k, 1], obs.leg.direction[k, 0]))
            heading[k], factor[k], action[k], roles[k] = d.heading_rad, d.speed_factor, d.action, d.roles
            ranges[k] = np.where(obs.target_present[k], d.geometry.range_nm, np.inf)
            for f in new:
                new[f][k] = getattr(d.state, f)
        has_role = roles != Role.NONE
        nearest_role = np.zeros(k_rows)
        if m:
            nearest = np.argmin(np.where(has_role, ranges, np.inf), axis=1)
            nearest_role = np.where(has_role.any(axis=1), roles[np.arange(k_rows), nearest], 0)
        acting = action != Action.ROUTE
        mode = np.where(acting, GuidanceMode.COLLISION_AVOIDANCE,
                        np.where(escape, GuidanceMode.ESCAPE, GuidanceMode.TRACK_KEEPING)).astype(np.int8)
        speed = np.where(factor != 1.0, factor * p.service_speed_nm_per_min, np.nan)
        command = Command(heading, speed_nm_per_min=speed, mode=mode, diagnostics={
            "psi_tk_rad": psi_tk, "psi_ca_rad": wrap_pi(heading - psi_tk),
            "colregs_action": action.astype(float), "colregs_speed_factor": factor,
            "colregs_role": nearest_role.astype(float), "colregs_roles": has_role.sum(axis=1).astype(float),
            "colregs_not_acting": new["not_acting"].sum(axis=1).astype(float)})
        return StepResult(command, ColregsState(**new))
