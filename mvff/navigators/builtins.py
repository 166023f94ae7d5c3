"""The four built-in navigators, on the public interface (`mvff.navigators.api`) like any plugin.

- `MVFF`: the paper's method, psi_d = psi_tk + psi_ca (eq. (5)), psi_ca > 0 = starboard.
- `TrackKeeping`: MVFF track keeping alone (psi_ca = 0): the no-avoidance baseline.
- `VFF`: the original VFF of Fig. 5 (attraction + repulsion, no track, no COLREG).
- `SBMPC`: scenario-based MPC (Johansen, Perez & Cristofaro 2016, mvff.guidance.sbmpc):
  psi_d = psi_tk + chosen course offset, and a speed command (chosen factor x service speed).

They are registered as entry points of the group `mvff.navigators` in pyproject.toml, the same
mechanism a plugin package uses.

Parameters: the route-following and region parameters the built-ins share (mode number, region
widths, circle radius, VFF gains, rule base) are the fields of `[own_ship.navigator]` itself, as
before, so `--navigator` swaps the method while they stay as written. What only one navigator
reads is its `Params` model, the `[own_ship.navigator.params]` table: SB-MPC's parameters
(mvff.guidance.sbmpc.SBMPCParams, the one model the vectorised code reads too, with every
default, bound and source); the other three have none beyond the shared ones.

Diagnostics: every built-in reports `psi_tk_rad` (the route-following heading; VFF: its
attraction-only heading) and `psi_ca_rad` (psi_d - psi_tk, + = starboard). The simulator
records these two in the trajectory's `psi_tk_deg` / `psi_ca_deg` (the stored columns the
report and the recordings plot); SB-MPC adds `sbmpc_speed_factor` and `sbmpc_active`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import numpy as np

from mvff.guidance.collision_avoidance import collision_avoidance_offset, obstacle_premises
from mvff.guidance.sbmpc import RouteFollowing, SBMPCParams, SBMPCState
from mvff.guidance.sbmpc import choose as sbmpc_choose
from mvff.guidance.track_keeping import track_keeping_heading_compiled
from mvff.guidance.vff import vff_heading
from mvff.navigators.api import Command, Navigator, Observation, StepResult
from mvff.navigators.modes import GuidanceMode
from mvff.units import kn_to_nm_per_min, wrap_pi

__all__ = ["MVFF", "SBMPC", "VFF", "SharedParams", "TrackKeeping", "rows_of"]


def _arr(values) -> np.ndarray:
    return np.asarray(values, dtype=float)


@dataclass(frozen=True)
class SharedParams:
    """The shared `[own_ship.navigator]` fields of a group's rows, as (R,) arrays, and what a
    predictive navigator knows of its own ship: the service speed (nm/min) and the time
    constants of the course loop (a / (c Kp), mvff.control.course) and of the surge (1 / f)."""

    mode_number: np.ndarray
    mode_max: np.ndarray
    safe_width_nm: np.ndarray
    ca_radius_nm: np.ndarray
    vff_attraction: np.ndarray
    vff_repulsion: np.ndarray
    service_speed_nm_per_min: np.ndarray
    course_time_const_min: np.ndarray
    speed_time_const_min: np.ndarray

    @staticmethod
    def of(scenarios: Sequence) -> "SharedParams":
        own = [s.own_ship for s in scenarios]
        nav = [o.navigator for o in own]
        model = [o.model for o in own]
        return SharedParams(
            mode_number=_arr([n.mode_number for n in nav]),
            mode_max=_arr([n.mode_max for n in nav]),
            safe_width_nm=_arr([n.safe_region_width_nm for n in nav]),
            ca_radius_nm=_arr([n.ca_radius_nm for n in nav]),
            vff_attraction=_arr([n.vff_attraction for n in nav]),
            vff_repulsion=_arr([n.vff_repulsion for n in nav]),
            service_speed_nm_per_min=kn_to_nm_per_min(_arr([o.speed_kn for o in own])),
            course_time_const_min=_arr([m.a_per_min / (m.c_per_min * o.controller.kp) for m, o in zip(model, own)]),
            speed_time_const_min=1.0 / _arr([m.f_per_min for m in model]),
        )

    def take(self, rows: np.ndarray) -> "SharedParams":
        """The params of `rows` (a group's live rows, `Observation.rows`: ascending, distinct):
        these same arrays while every row is live, the usual case, else copies of the rows."""
        if rows.size == self.mode_number.size:
            return self
        return SharedParams(**{k: v[rows] for k, v in self.__dict__.items()})


def rows_of(values: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """values[rows] for a group's live rows (`Observation.rows`: ascending, distinct): `values`
    itself while every row is live."""
    return values if rows.size == values.shape[0] else values[rows]


class _FuzzyNavigator(Navigator):
    """A built-in that reads the shared parameters and the scenarios' rule bases (from ctx)."""

    def __init__(self, scenarios, params, ctx) -> None:
        super().__init__(scenarios, params, ctx)
        self.shared = SharedParams.of(self.scenarios)
        self.rules, self.rule_rows = ctx.rules_for(self.scenarios)

    def _track_keeping(self, obs: Observation, p: SharedParams) -> tuple[np.ndarray, np.ndarray]:
        return track_keeping_heading_compiled(obs.own_pos_nm, obs.leg, p.mode_number, p.mode_max, p.safe_width_nm,
                                              self.rules, rows_of(self.rule_rows, obs.rows))


def _diagnostics(psi_tk: np.ndarray, psi_d: np.ndarray, **more: np.ndarray) -> dict[str, np.ndarray]:
    return {"psi_tk_rad": psi_tk, "psi_ca_rad": wrap_pi(psi_d - psi_tk), **more}


class TrackKeeping(_FuzzyNavigator):
    """MVFF track keeping alone: the no-avoidance baseline (every run's counterfactual)."""

    name = "track-keeping"
    version = "1"

    def step(self, obs: Observation, state: None) -> StepResult:
        psi_tk, escape = self._track_keeping(obs, self.shared.take(obs.rows))
        mode = np.where(escape, GuidanceMode.ESCAPE, GuidanceMode.TRACK_KEEPING).astype(np.int8)
        return StepResult(Command(psi_tk, mode=mode,
                                  diagnostics={"psi_tk_rad": psi_tk, "psi_ca_rad": np.zeros_like(psi_tk)}))


class MVFF(_FuzzyNavigator):
    """The Modified Virtual Force Field of Lee, Kwon & Joh (2004)."""

    name = "mvff"
    version = "1"
    overlays = ("ca_circle",)      # collision_avoidance_offset acts inside ca_radius_nm

    def step(self, obs: Observation, state: None) -> StepResult:
        p = self.shared.take(obs.rows)
        rows = rows_of(self.rule_rows, obs.rows)
        psi_tk, escape = self._track_keeping(obs, p)
        premises = obstacle_premises(obs.own_pos_nm, obs.own_heading_rad, obs.own_vel_nm_per_min, obs.target_pos_nm,
                                     obs.target_vel_nm_per_min, self.rules.phi_from_rows(rows))
        psi_ca, avoiding = collision_avoidance_offset(premises, obs.target_present, p.ca_radius_nm, self.rules, rows)
        mode = np.where(avoiding, GuidanceMode.COLLISION_AVOIDANCE,
                        np.where(escape, GuidanceMode.ESCAPE, GuidanceMode.TRACK_KEEPING)).astype(np.int8)
        return StepResult(Command(wrap_pi(psi_tk + psi_ca), mode=mode,
                                  diagnostics={"psi_tk_rad": psi_tk, "psi_ca_rad": psi_ca}))


class VFF(Navigator):
    """The original Virtual Force Field (Fig. 5): attraction to the next waypoint, repulsion."""

    name = "vff"
    version = "1"
    overlays = ("ca_circle",)      # vff_heading repels inside ca_radius_nm

    def __init__(self, scenarios, params, ctx) -> None:
        super().__init__(scenarios, params, ctx)
        self.shared = SharedParams.of(self.scenarios)

    def step(self, obs: Observation, state: None) -> StepResult:
        p = self.shared.take(obs.rows)
        psi_d, repelled = vff_heading(obs.own_pos_nm, obs.leg.end, obs.target_pos_nm, obs.target_present,
                                      p.ca_radius_nm, p.vff_attraction, p.vff_repulsion)
        mode = np.where(repelled, GuidanceMode.COLLISION_AVOIDANCE, GuidanceMode.TRACK_KEEPING).astype(np.int8)
        # VFF has no separate track-keeping heading: its attraction-only heading stands for it.
        to_wp = obs.leg.end - obs.own_pos_nm
        psi_attr = np.arctan2(to_wp[:, 1], to_wp[:, 0])
        return StepResult(Command(psi_d, mode=mode, diagnostics=_diagnostics(psi_attr, psi_d)))


class SBMPC(_FuzzyNavigator):
    """SB-MPC on top of MVFF's route following: the nominal course chi_d is psi_tk; the command
    is psi_tk + the chosen course offset, and the chosen factor x the service speed. The
    prediction evaluates psi_tk at the predicted positions (`_nominal_course`)."""

    name = "sbmpc"
    # 2: the prediction re-evaluates psi_tk at every sample (SBMPCParams.predict_nominal_course).
    version = "2"
    Params = SBMPCParams
    # The candidates are costed by the compiled kernel (mvff.guidance.sbmpc_compiled); False runs
    # the numpy form, the reference it equals bit for bit.
    compiled = True
    # Only the choice is read here, so the kernel may leave a candidate as soon as it cannot be
    # the least cost (branch and bound, the same choices: sbmpc_compiled.worst_hazard); False
    # costs every candidate (benchmarks.sbmpc_forms compares the two).
    least_only = True

    def __init__(self, scenarios, params, ctx) -> None:
        super().__init__(scenarios, params, ctx)
        # Rows sharing a parameter set are chosen in one vectorised call: (its params, its rows).
        by_params: dict[SBMPCParams, list[int]] = {}
        for i, p in enumerate(self.params):
            by_params.setdefault(p, []).append(i)
        self.param_sets = [(p, np.array(rows, dtype=np.intp)) for p, rows in by_params.items()]
        self.param_set_of_row = np.zeros(len(self.params), dtype=np.intp)
        for j, (_, rows) in enumerate(self.param_sets):
            self.param_set_of_row[rows] = j

    def init_state(self, n: int) -> SBMPCState:
        return SBMPCState.nominal(n)

    def _route(self, obs: Observation, p: SharedParams) -> RouteFollowing:
        """The route following of the observation's rows, as the prediction re-evaluates it."""
        leg = obs.leg
        return RouteFollowing(leg.start, leg.end, leg.direction, leg.length_nm, p.mode_number, p.mode_max,
                              p.safe_width_nm, self.rules, rows_of(self.rule_rows, obs.rows))

    def _nominal_course(self, obs: Observation, p: SharedParams, rows: np.ndarray,
                        north_nm: np.ndarray, east_nm: np.ndarray) -> np.ndarray:
        """psi_tk (B, K) at predicted positions (B, K) of the observation's rows `rows` (B,),
        on each row's active leg: the prediction does not switch waypoints within its horizon."""
        return self._route(obs, p)(rows, north_nm, east_nm)

    def step(self, obs: Observation, state: SBMPCState) -> StepResult:
        p = self.shared.take(obs.rows)
        psi_tk, escape = self._track_keeping(obs, p)
        # The prediction steers the heading (what the course loop controls) at the speed over
        # ground; the drift angle of eq. (8) (a few degrees in a turn) is neglected.
        speed = np.hypot(obs.own_vel_nm_per_min[:, 0], obs.own_vel_nm_per_min[:, 1])
        chi, factor = np.zeros(obs.rows.size), np.ones(obs.rows.size)
        active = np.zeros(obs.rows.size, dtype=bool)
        new = SBMPCState(state.chi_last_rad.copy(), state.p_last.copy(), state.t_chosen_min.copy())
        sets = rows_of(self.param_set_of_row, obs.rows)
        route = self._route(obs, p)
        for j, (params, _) in enumerate(self.param_sets):
            k = np.arange(obs.rows.size) if len(self.param_sets) == 1 else np.flatnonzero(sets == j)
            if not k.size:
                continue
            sub = state if k.size == obs.rows.size else SBMPCState(state.chi_last_rad[k], state.p_last[k],
                                                                    state.t_chosen_min[k])
            choice, sub_new = sbmpc_choose(
                obs.t_min[k], obs.own_pos_nm[k], obs.own_heading_rad[k], speed[k], psi_tk[k],
                p.service_speed_nm_per_min[k], p.course_time_const_min[k], p.speed_time_const_min[k],
                obs.target_pos_nm[k], obs.target_vel_nm_per_min[k], obs.target_present[k], sub, params,
                route if k.size == obs.rows.size else route.take(k), compiled=self.compiled,
                least_only=self.least_only)
            chi[k], factor[k], active[k] = choice.chi_rad, choice.p, choice.active
            new.chi_last_rad[k], new.p_last[k], new.t_chosen_min[k] = sub_new.chi_last_rad, sub_new.p_last, \
                sub_new.t_chosen_min
        avoiding = (chi != 0.0) | (factor != 1.0)
        mode = np.where(avoiding, GuidanceMode.COLLISION_AVOIDANCE,
                        np.where(escape, GuidanceMode.ESCAPE, GuidanceMode.TRACK_KEEPING)).astype(np.int8)
        command = Command(wrap_pi(psi_tk + chi), speed_nm_per_min=factor * p.service_speed_nm_per_min, mode=mode,
                          diagnostics={"psi_tk_rad": psi_tk, "psi_ca_rad": chi, "sbmpc_speed_factor": factor,
                                       "sbmpc_active": active.astype(float)})
        return StepResult(command, new)
