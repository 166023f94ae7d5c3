"""Give-way oracles (Rules 8, 13-16): direction, size and timing of own ship's action.

All are measured in the judging window (from the first step at which the encounter poses a risk
of collision to the CPA, see harness.oracles.analysis) on the course alteration: own heading
minus the heading of the counterfactual run without avoidance, + = starboard, so a waypoint turn
or a return to the track that the ship would have made anyway is not an action. They apply to
targets of a give-way type (head-on counts: both vessels give way) whose window opened; other
present targets get a not-applicable result.
"""

from __future__ import annotations

import numpy as np

from harness.oracles.analysis import EncounterAnalysis, not_applicable_notes
from harness.trajectory_geometry import first_true, masked_max, masked_min, take_t
from harness.oracles.base import Oracle
from harness.oracles.config import OracleConfig
from harness.oracles.types import (
    CROSSING_GIVE_WAY, GIVE_WAY_TYPES, HEAD_ON, OVERTAKING_GIVE_WAY, OracleName, OracleResult,
)
from mvff.sim.trajectory import Trajectory


def _applicability(types: np.ndarray, an: EncounterAnalysis, roles: tuple[str, ...],
                   config: OracleConfig) -> tuple[np.ndarray, np.ndarray]:
    """(applicable (N, M), why-not note (N, M) object array)."""
    role = np.isin(types, roles) & an.present
    return role & an.opened, not_applicable_notes(types, an, config, role, f"one of: {', '.join(roles)}")


def _starboard_roles(config: OracleConfig) -> tuple[str, ...]:
    roles = (HEAD_ON, CROSSING_GIVE_WAY)
    return roles + (OVERTAKING_GIVE_WAY,) if config.starboard_rule_for_overtaking else roles


class StarboardFirstAction(Oracle):
    """Own ship's first action is a turn to starboard.

    actual: the alteration at the first action (analysis: the first window step with |alteration|
    > the detection threshold, or the start of an excursion under way when the window opened),
    deg, + = starboard; where there is no action, the largest starboard alteration in the window.
    passed iff actual > action_detect_deg; margin = actual -
    action_detect_deg (a port first action of -6 deg fails by 11 deg: it needed that much more
    starboard). t_min: the first action, or the CPA when there was none. Applies to head-on and
    crossing give-way targets (overtaking too if config.starboard_rule_for_overtaking).
    """

    name = OracleName.STARBOARD_FIRST_ACTION
    rule = "Rule 14/15/16"
    units = "deg"

    def _evaluate(self, traj: Trajectory, types: np.ndarray, config: OracleConfig,
                  an: EncounterAnalysis) -> list[OracleResult]:
        thr = config.action_detect_deg
        applicable, why = _applicability(types, an, _starboard_roles(config), config)
        at_action = take_t(an.alteration_deg, an.i_action)
        largest_stbd, _ = masked_max(an.alteration_deg, an.window)
        actual = np.where(an.has_action, at_action, largest_stbd)
        passed = actual > thr
        note = np.where(an.has_action, "", f"no course alteration beyond {thr:g} deg before the CPA")
        return self._per_target(
            traj, an, types, applicable=applicable, passed=passed, actual=actual,
            margin=actual - thr, t_index=np.where(an.has_action, an.i_action, an.i_cpa),
            expected=f"> {thr:g} (first course alteration beyond ±{thr:g} deg is to starboard)",
            threshold=thr, not_applicable_note=why, note=note, rule_by_type=True)


class NoPortTurn(Oracle):
    """No course alteration to port beyond the tolerance before the CPA.

    actual: the smallest (most port) alteration in the window, deg, + = starboard; passed
    iff actual >= -port_tolerance_deg; margin = actual + port_tolerance_deg. t_min: the first
    window step beyond the tolerance, or where the smallest change occurred when passed.
    Applies like StarboardFirstAction.
    """

    name = OracleName.NO_PORT_TURN
    rule = "Rule 14/15/16"
    units = "deg"

    def _evaluate(self, traj: Trajectory, types: np.ndarray, config: OracleConfig,
                  an: EncounterAnalysis) -> list[OracleResult]:
        tol = config.port_tolerance_deg
        applicable, why = _applicability(types, an, _starboard_roles(config), config)
        most_port, i_most = masked_min(an.alteration_deg, an.window)
        _, i_viol = first_true(an.window & (an.alteration_deg < -tol))
        passed = most_port >= -tol
        return self._per_target(
            traj, an, types, applicable=applicable, passed=passed, actual=most_port,
            margin=most_port + tol, t_index=np.where(passed, i_most, i_viol),
            expected=f">= {-tol:g} (most port course alteration before the CPA)", threshold=-tol,
            not_applicable_note=why, rule_by_type=True)


class ReadilyApparent(Oracle):
    """The course change is large enough to be readily apparent (Rule 8(b)).

    actual: the course alteration, max |alteration| over the window, deg (against the
    counterfactual, so an action begun before the window opened counts in full). passed iff actual >=
    readily_apparent_deg; margin = actual - readily_apparent_deg. t_min: first step reaching the
    threshold, or the CPA (where the shortfall became final). Speed changes are not credited:
    the ship model keeps thrust constant, so the navigators alter course only.
    """

    name = OracleName.READILY_APPARENT
    rule = "Rule 8(b)"
    units = "deg"

    def _evaluate(self, traj: Trajectory, types: np.ndarray, config: OracleConfig,
                  an: EncounterAnalysis) -> list[OracleResult]:
        thr = config.readily_apparent_deg
        applicable, why = _applicability(types, an, GIVE_WAY_TYPES, config)
        change = np.abs(an.alteration_deg)
        largest, _ = masked_max(change, an.window)
        _, i_reach = first_true(an.window & (change >= thr))
        passed = largest >= thr
        return self._per_target(
            traj, an, types, applicable=applicable, passed=passed, actual=largest,
            margin=largest - thr, t_index=np.where(passed, i_reach, an.i_cpa),
            expected=f">= {thr:g}", threshold=thr, not_applicable_note=why)


class EarlyAction(Oracle):
    """The first action comes early (Rule 16): while the TCPA is still >= early_tcpa_min.

    actual: the TCPA at the first action, min; 0 when there was no action before the CPA (the
    action came no earlier than the CPA). margin = actual - early_tcpa_min. t_min: the first
    action when passed, else the first window step where the TCPA fell below the threshold.
    """

    name = OracleName.EARLY_ACTION
    rule = "Rule 16"
    units = "min"

    def _evaluate(self, traj: Trajectory, types: np.ndarray, config: OracleConfig,
                  an: EncounterAnalysis) -> list[OracleResult]:
        thr = config.early_tcpa_min
        applicable, why = _applicability(types, an, GIVE_WAY_TYPES, config)
        actual = np.where(an.has_action, take_t(an.tcpa_min, an.i_action), 0.0)
        passed = an.has_action & (actual >= thr)
        late, i_late = first_true(an.window & (an.tcpa_min < thr))
        t_fail = np.where(late, i_late, an.i_cpa)
        note = np.where(an.has_action, "",
                        f"no course alteration beyond {config.action_detect_deg:g} deg before the CPA")
        return self._per_target(
            traj, an, types, applicable=applicable, passed=passed, actual=actual,
            margin=actual - thr, t_index=np.where(passed, an.i_action, t_fail),
            expected=f">= {thr:g} (TCPA at first action)", threshold=thr,
            not_applicable_note=why, note=note)
