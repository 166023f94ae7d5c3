"""Per-run oracles that are not COLREG rules: return to track, goal reached, rudder limits."""

from __future__ import annotations

import numpy as np

from harness.oracles.analysis import EncounterAnalysis
from harness.trajectory_geometry import first_true, masked_max, scenario_array
from harness.oracles.base import Oracle
from harness.oracles.config import OracleConfig
from harness.oracles.types import OracleName, OracleResult
from mvff.sim.trajectory import Trajectory

# Times are sums of float steps: compare them with this slack.
_T_EPS_MIN = 1e-9


def last_active_index(an: EncounterAnalysis) -> np.ndarray:
    """(N,) index of each run's last active step."""
    t = an.active.shape[1]
    return t - 1 - np.argmax(an.active[:, ::-1], axis=-1)


class ReturnToTrack(Oracle):
    """Back on track after the encounters: |cross-track| <= return_xte_nm at some active step
    within return_within_min after the CPA of the last target whose judging window opened.

    actual: the smallest |cross-track| in that interval, nm; margin = return_xte_nm - actual.
    t_min: the first step back on track, or the deadline when not. Not applicable when no target's
    judging window opened (the run posed no risk), or when the run ended (goal or
    duration) before the deadline without the ship having returned. target: the last target (the one whose CPA starts the interval).
    """

    name = OracleName.RETURN_TO_TRACK
    rule = "—"
    units = "nm"

    def _evaluate(self, traj: Trajectory, types: np.ndarray, config: OracleConfig,
                  an: EncounterAnalysis) -> list[OracleResult]:
        bound, within = config.return_xte_nm, config.return_within_min
        t = an.t_min
        t_cpa = np.where(an.opened, t[an.i_cpa], -np.inf)
        last_target = (np.argmax(t_cpa, axis=-1) if t_cpa.shape[1]
                       else np.zeros(traj.n_scenarios, dtype=int))
        any_opened = an.opened.any(axis=-1)
        t_last = np.max(t_cpa, axis=-1, initial=-np.inf)
        deadline = t_last + within
        interval = (an.active & (t[None, :] >= t_last[:, None] - _T_EPS_MIN)
                    & (t[None, :] <= deadline[:, None] + _T_EPS_MIN))
        xte = np.abs(traj.cross_track_nm)
        returned, i_back = first_true(interval & (xte <= bound))
        smallest, _ = masked_max(-xte, interval)
        smallest = -smallest
        observed = t[last_active_index(an)] >= deadline - _T_EPS_MIN
        applicable = any_opened & (returned | observed)
        i_deadline = np.minimum(np.searchsorted(t, deadline - _T_EPS_MIN), len(t) - 1)
        note = np.full(traj.n_scenarios, "", dtype=object)
        note[~any_opened] = "no encounter posed a risk of collision"
        note[any_opened & ~applicable] = "the run ended before the deadline, off track"
        ids = np.array([an.target_ids[n][last_target[n]] if any_opened[n] else None
                        for n in range(traj.n_scenarios)], dtype=object)
        return self._per_run(
            traj, an, applicable=applicable, passed=returned, actual=smallest,
            margin=bound - smallest, t_index=np.where(returned, i_back, i_deadline),
            expected=f"<= {bound:g} within {within:g} min of the last CPA", threshold=bound,
            note=note, target=ids)


class GoalReached(Oracle):
    """The simulator reports the final waypoint reached (Trajectory.goal_reached).

    actual: the smallest distance to the final waypoint over active steps, nm; margin =
    acceptance radius - actual. t_min: the goal time, or the run's last active step.
    """

    name = OracleName.GOAL_REACHED
    rule = "—"
    units = "nm"

    def _evaluate(self, traj: Trajectory, types: np.ndarray, config: OracleConfig,
                  an: EncounterAnalysis) -> list[OracleResult]:
        goal_n = scenario_array(traj, lambda s: s.own_ship.waypoints[-1].north_nm)
        goal_e = scenario_array(traj, lambda s: s.own_ship.waypoints[-1].east_nm)
        radius = scenario_array(traj, lambda s: s.own_ship.navigator.acceptance_radius_nm)
        dist = np.hypot(traj.own_north_nm - goal_n[:, None], traj.own_east_nm - goal_e[:, None])
        closest, _ = masked_max(-dist, an.active)
        closest = -closest
        reached = traj.goal_reached.astype(bool)
        goal_time = np.where(reached, traj.goal_time_min, 0.0)
        i_goal = np.minimum(np.searchsorted(an.t_min, goal_time - _T_EPS_MIN), len(an.t_min) - 1)
        return self._per_run(
            traj, an, applicable=np.ones(traj.n_scenarios, bool), passed=reached,
            actual=closest, margin=radius - closest,
            t_index=np.where(reached, i_goal, last_active_index(an)),
            expected="goal reached (within the acceptance radius of the final waypoint)",
            threshold=None)


class RudderAngleLimit(Oracle):
    """max |rudder| over active steps <= the ship model's rudder_limit_deg (+ float slack).

    actual: that maximum, deg; margin = limit + tolerance - actual; t_min: first step beyond the limit, or
    where the maximum occurred.
    """

    name = OracleName.RUDDER_ANGLE_LIMIT
    rule = "—"
    units = "deg"

    def _evaluate(self, traj: Trajectory, types: np.ndarray, config: OracleConfig,
                  an: EncounterAnalysis) -> list[OracleResult]:
        limit = scenario_array(traj, lambda s: s.own_ship.model.rudder_limit_deg)
        rudder = np.abs(traj.rudder_deg)
        largest, i_largest = masked_max(rudder, an.active)
        over, i_over = first_true(an.active & (rudder > limit[:, None] + config.rudder_tolerance_deg))
        return self._per_run(
            traj, an, applicable=np.ones(traj.n_scenarios, bool), passed=~over, actual=largest,
            # The tolerance is part of the threshold, so margin >= 0 exactly when passed.
            margin=limit + config.rudder_tolerance_deg - largest, t_index=np.where(over, i_over, i_largest),
            expected="<= rudder_limit_deg of the ship model", threshold=None,
            note=np.array([f"limit {x:g} deg" for x in limit], dtype=object))


class RudderRateLimit(Oracle):
    """max |rudder change| / step time over consecutive active steps <= the ship model's
    rudder_rate_limit_deg_per_min (+ rudder_tolerance_deg per step).

    The recording samples the rudder once per guidance step, so this is the mean rate over each
    step: it cannot exceed the limit if the inner loop respects it. actual: the largest such
    rate, deg/min; margin = limit + tolerance / step - actual; t_min: the end of the first offending step, or of
    the step with the largest rate. Not applicable to runs with a single active step.
    """

    name = OracleName.RUDDER_RATE_LIMIT
    rule = "—"
    units = "deg/min"

    def _evaluate(self, traj: Trajectory, types: np.ndarray, config: OracleConfig,
                  an: EncounterAnalysis) -> list[OracleResult]:
        limit = scenario_array(traj, lambda s: s.own_ship.model.rudder_rate_limit_deg_per_min)
        n = traj.n_scenarios
        if traj.n_steps < 2:
            empty = np.zeros(n, dtype=int)
            return self._per_run(traj, an, applicable=np.zeros(n, bool), passed=np.ones(n, bool),
                                 actual=np.full(n, np.nan), margin=np.full(n, np.nan),
                                 t_index=empty - 1, expected="", threshold=None,
                                 note="a single step has no rate")
        dt = np.diff(an.t_min)
        step = np.abs(np.diff(traj.rudder_deg, axis=-1))
        both = an.active[:, 1:] & an.active[:, :-1]
        rate = step / dt[None, :]
        largest, i_largest = masked_max(rate, both)
        over, i_over = first_true(both & (step > limit[:, None] * dt[None, :]
                                          + config.rudder_tolerance_deg))
        applicable = both.any(axis=-1)
        return self._per_run(
            traj, an, applicable=applicable, passed=~over, actual=largest,
            # The per-step tolerance is part of the threshold (the time grid is uniform), so
            # margin >= 0 exactly when passed.
            margin=limit + config.rudder_tolerance_deg / dt.max() - largest,
            t_index=np.where(over, i_over, i_largest) + 1,
            expected="<= rudder_rate_limit_deg_per_min of the ship model", threshold=None,
            note=np.where(applicable, [f"limit {x:g} deg/min" for x in limit],
                          "a single active step has no rate").astype(object))
