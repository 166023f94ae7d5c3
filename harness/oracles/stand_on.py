"""Stand-on oracles (Rule 17): keep course and speed while the obligation holds, act when the
give-way vessel alone can no longer avoid collision, and not to port for a vessel on own port side.

The obligation window (harness.oracles.analysis) runs from the first step at which the encounter
poses a risk of collision up to, not including, the first step at which the give-way vessel's action is overdue
(TCPA < stand_on_overdue_tcpa_min) or collision is imminent (range <
stand_on_imminent_range_nm), and at the latest to the CPA: StandOnCourse and StandOnSpeed
(17(a)(i)) judge it, for crossing and overtaking stand-on targets whose window is not empty.
After it own ship may act (17(a)(ii)); StandOnNoPortTurn (17(c)) judges the direction of what
it does there in a crossing. StandOnMustAct (17(b)) judges that it has acted by the must-act
point, where the give-way vessel has not given way.
"""

from __future__ import annotations

import numpy as np

from harness.oracles.analysis import EncounterAnalysis, first_excursion, not_applicable_notes
from harness.trajectory_geometry import first_true, masked_max, take_t
from harness.oracles.base import Oracle
from harness.oracles.config import OracleConfig
from harness.oracles.window_change import largest_change
from harness.oracles.types import CROSSING_STAND_ON, STAND_ON_TYPES, OracleName, OracleResult
from mvff.sim.trajectory import Trajectory
from mvff.units import wrap_180


def _applicability(types: np.ndarray, an: EncounterAnalysis, config: OracleConfig
                   ) -> tuple[np.ndarray, np.ndarray]:
    role = np.isin(types, STAND_ON_TYPES) & an.present
    held = an.obligation.any(axis=-1)
    never_held = (f"the obligation never held: when the risk began TCPA < {config.stand_on_overdue_tcpa_min:g} min "
                  f"or range < {config.stand_on_imminent_range_nm:g} nm")
    return role & an.opened & held, not_applicable_notes(types, an, config, role, "stand-on",
                                                         (held, lambda n, j: never_held))


class StandOnCourse(Oracle):
    """Course kept: max |course alteration since the risk began| (analysis: the stand-on
    change, against the counterfactual) over the obligation window <= stand_on_course_tol_deg.

    actual: that maximum, deg; margin = tol - actual. t_min: the first step beyond the
    tolerance, or where the maximum occurred when passed.
    """

    name = OracleName.STAND_ON_COURSE
    rule = "Rule 17"
    units = "deg"

    def _evaluate(self, traj: Trajectory, types: np.ndarray, config: OracleConfig,
                  an: EncounterAnalysis) -> list[OracleResult]:
        tol = config.stand_on_course_tol_deg
        applicable, why = _applicability(types, an, config)
        kept = largest_change(np.abs(an.stand_on_course_change_deg), an.obligation, tol)
        return self._per_target(
            traj, an, types, applicable=applicable, passed=kept.passed, actual=kept.largest,
            margin=tol - kept.largest, t_index=kept.t_index,
            expected=f"<= {tol:g} (|course alteration| while standing on)", threshold=tol,
            not_applicable_note=why, rule_by_type=True)


class StandOnSpeed(Oracle):
    """Speed kept: max stand-on speed change (analysis: the difference from the counterfactual's
    surge, as a fraction of it, since the risk began) over the obligation window
    <= stand_on_speed_tol_fraction.

    actual: that maximum, as a fraction of the reference speed; margin = tol - actual. t_min as for
    StandOnCourse.
    """

    name = OracleName.STAND_ON_SPEED
    rule = "Rule 17"
    units = "fraction of reference speed"

    def _evaluate(self, traj: Trajectory, types: np.ndarray, config: OracleConfig,
                  an: EncounterAnalysis) -> list[OracleResult]:
        tol = config.stand_on_speed_tol_fraction
        applicable, why = _applicability(types, an, config)
        kept = largest_change(an.stand_on_speed_change, an.obligation, tol)
        return self._per_target(
            traj, an, types, applicable=applicable, passed=kept.passed, actual=kept.largest,
            margin=tol - kept.largest, t_index=kept.t_index,
            expected=f"<= {tol:g} (|speed change| / reference speed while standing on)",
            threshold=tol, not_applicable_note=why, rule_by_type=True)


def must_act_point(an: EncounterAnalysis, config: OracleConfig) -> tuple[np.ndarray, np.ndarray]:
    """(reached (N, M), step (N, M)) of the Rule 17(b) must-act point: the first judging-window
    step where, had own ship stood on (analysis: the standing-on geometry), TCPA <
    stand_on_must_act_tcpa_min or range < stand_on_must_act_range_nm; the CPA (reached False)
    where the window closes first."""
    with np.errstate(invalid="ignore"):
        close = (an.standing_on_tcpa_min < config.stand_on_must_act_tcpa_min) \
            | (an.standing_on_dist_nm < config.stand_on_must_act_range_nm)
    reached, i_must = first_true(an.window & close)
    return reached, np.where(reached, i_must, an.i_cpa)


def target_gave_way(traj: Trajectory, an: EncounterAnalysis, config: OracleConfig, until: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Whether the target's true recorded track left its course or speed at the window's opening
    by more than the stand-on tolerances (the standard own ship is held to as "keeping course and
    speed") at some window step up to `until`: (gave way (N, M), its first step, largest course
    change deg, largest speed change as a fraction of its speed then)."""
    steps = np.arange(traj.n_steps)
    span = an.window & (steps <= until[:, :, None])
    course0 = take_t(traj.target_course_deg, an.i_open)[:, :, None]
    speed0 = take_t(traj.target_speed_kn, an.i_open)[:, :, None]
    course_change = np.abs(wrap_180(traj.target_course_deg - course0))
    with np.errstate(divide="ignore", invalid="ignore"):
        speed_change = np.abs(traj.target_speed_kn - speed0) / np.where(speed0 > 0.0, speed0, np.nan)
    speed_change = np.where(speed0 > 0.0, speed_change, np.where(traj.target_speed_kn > 0.0, np.inf, 0.0))
    left = (course_change > config.stand_on_course_tol_deg) | (speed_change > config.stand_on_speed_tol_fraction)
    gave_way, i_gave = first_true(span & left)
    largest_course, _ = masked_max(course_change, span)
    largest_speed, _ = masked_max(speed_change, span)
    return gave_way, i_gave, largest_course, largest_speed


class StandOnMustAct(Oracle):
    """Rule 17(b): when the give-way vessel has not given way, own ship has acted by the
    must-act point (`must_act_point`).

    Own ship's action: the first judging-window step at which its course alteration (against
    the counterfactual, + = starboard) exceeds stand_on_course_tol_deg or its speed differs from
    the counterfactual's by more than stand_on_speed_tol_fraction of it, dated from the start of
    an excursion already under way when the window opened (analysis.first_excursion). An action
    taken before the 17(a)(ii) point counts here (StandOnCourse judges its prematurity).

    actual: the lead of that action on the must-act point, min (t_must - t_action; negative =
    late); without an action before the CPA, t_must - t_cpa - dt (the action came after the CPA
    at best). passed iff an action came and actual >= 0; margin = actual. t_min: the action when
    passed, else the must-act point. Where own ship's CPA comes before the must-act point (it
    passed early), the CPA stands for it. Applies to crossing and overtaking stand-on targets whose
    window opened, whose true track kept course and speed within the stand-on tolerances from
    the window's opening to the must-act point (`target_gave_way`), and which, standing on, would
    pass inside min_passing_dist_nm (the DCPA at the must-act point).
    """

    name = OracleName.STAND_ON_MUST_ACT
    rule = "Rule 17(b)"
    units = "min"

    def _evaluate(self, traj: Trajectory, types: np.ndarray, config: OracleConfig,
                  an: EncounterAnalysis) -> list[OracleResult]:
        course_tol, speed_tol = config.stand_on_course_tol_deg, config.stand_on_speed_tol_fraction
        reached, i_must = must_act_point(an, config)
        gave_way, i_gave, gw_course, gw_speed = target_gave_way(traj, an, config, i_must)
        dcpa_must = take_t(an.standing_on_dcpa_nm, i_must)
        tcpa_must = take_t(an.standing_on_tcpa_min, i_must)
        range_must = take_t(an.standing_on_dist_nm, i_must)
        with np.errstate(invalid="ignore"):
            threat = dcpa_must < config.min_passing_dist_nm
        role = np.isin(types, STAND_ON_TYPES) & an.present
        applicable = role & an.opened & ~gave_way & threat

        beyond = (np.abs(an.alteration_deg) > course_tol) | (np.abs(an.speed_change) > speed_tol)
        acted, i_act = first_excursion(beyond, an.window)
        t = an.t_min
        dt = float(t[1] - t[0]) if t.size > 1 else 0.0
        actual = np.where(acted, t[i_must] - t[i_act], t[i_must] - t[an.i_cpa] - dt)
        passed = acted & (actual >= 0.0)

        why = not_applicable_notes(
            types, an, config, role, "stand-on",
            (~gave_way, lambda n, j: (f"the target gave way: from the risk's start its course changed by up to "
                                      f"{gw_course[n, j]:.1f} deg and its speed by up to {gw_speed[n, j]:.2f} of "
                                      f"it (tolerances {course_tol:g} deg, {speed_tol:g}), first at t "
                                      f"{t[i_gave[n, j]]:.1f} min; Rule 17(b) is not judged")),
            (threat, lambda n, j: (f"standing on, the target would pass at {dcpa_must[n, j]:.2f} nm (DCPA at "
                                   f"the must-act point, >= {config.min_passing_dist_nm:g} nm): no collision "
                                   f"to avoid")))
        note = np.full(types.shape, "", dtype=object)
        for n, j in zip(*np.nonzero(an.present)):
            point = (f"must-act point t {t[i_must[n, j]]:.1f} min (standing on: TCPA {tcpa_must[n, j]:.2f} min, "
                     f"range {range_must[n, j]:.2f} nm)" if reached[n, j] else
                     f"the CPA at t {t[i_must[n, j]]:.1f} min came before the must-act point and stands for it")
            note[n, j] = point if acted[n, j] else f"{point}; no action before the CPA"
        return self._per_target(
            traj, an, types, applicable=applicable, passed=passed, actual=actual, margin=actual,
            t_index=np.where(passed, i_act, i_must),
            expected=(f">= 0 (min by which the first course alteration beyond {course_tol:g} deg or speed "
                      f"change beyond {speed_tol:g} precedes the must-act point: TCPA < "
                      f"{config.stand_on_must_act_tcpa_min:g} min or range < "
                      f"{config.stand_on_must_act_range_nm:g} nm standing on)"),
            threshold=0.0, not_applicable_note=why, note=note)


class StandOnNoPortTurn(Oracle):
    """Rule 17(c): a stand-on vessel acting in a crossing does not alter course to port for the
    vessel on her own port side (the give-way vessel of a crossing always is).

    actual: the most port course alteration (against the counterfactual, + = starboard) from the
    17(a)(ii) point, where the obligation to stand on ends, to the CPA, deg. passed iff actual >=
    -port_tolerance_deg; margin = actual + port_tolerance_deg. t_min: the first step beyond the
    tolerance, or where the most port alteration occurred when passed. Applies to crossing
    stand-on targets whose window opened and reached the 17(a)(ii) point before the CPA,
    whatever the give-way vessel did (two ships turning towards each other is the case 17(c)
    is written for). "If the circumstances of the case admit" is not judged.
    """

    name = OracleName.STAND_ON_NO_PORT_TURN
    rule = "Rule 17(c)"
    units = "deg"

    def _evaluate(self, traj: Trajectory, types: np.ndarray, config: OracleConfig,
                  an: EncounterAnalysis) -> list[OracleResult]:
        tol = config.port_tolerance_deg
        free = an.window & ~an.obligation
        role = (types == CROSSING_STAND_ON) & an.present
        applicable = role & an.opened & free.any(axis=-1)
        # The port alteration (- = starboard) is the change: most port <= tol <=> most_port >= -tol.
        port = largest_change(-an.alteration_deg, free, tol)
        most_port = -port.largest
        too_soon = (f"the CPA came before the stand-on obligation ended (TCPA < "
                    f"{config.stand_on_overdue_tcpa_min:g} min or range < {config.stand_on_imminent_range_nm:g} nm)")
        why = not_applicable_notes(types, an, config, role, CROSSING_STAND_ON,
                                   (free.any(axis=-1), lambda n, j: too_soon))
        return self._per_target(
            traj, an, types, applicable=applicable, passed=port.passed, actual=most_port,
            margin=most_port + tol, t_index=port.t_index,
            expected=f">= {-tol:g} (most port course alteration after the stand-on obligation ends)",
            threshold=-tol, not_applicable_note=why)
