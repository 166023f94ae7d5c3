"""Stand-on oracles against the standard crossing target from port (entry 8.8 min; the
obligation ends at 14.1 min, when the TCPA falls below 6 min; the Rule 17(b) must-act point is
17.1 min)."""

import dataclasses

import numpy as np
import pytest
from fakes import (
    OwnScript, RunScript, TargetScript, batch, crossing_target, encounters, head_on_target, only, run_oracle,
)

from harness.oracles import default_oracle_config, StandOnCourse, StandOnMustAct, StandOnNoPortTurn, StandOnSpeed

FROM_PORT = (crossing_target("gw", side=-1),)


def _run(name, **own):
    return RunScript(name, own=OwnScript(**own), targets=FROM_PORT)


def test_keeping_course_passes():
    r = only(run_oracle(StandOnCourse(), [_run("keep")], [("crossing-stand-on",)]))
    assert r.passed and r.applicable and r.actual == pytest.approx(0.0) and r.margin == pytest.approx(5.0)
    assert r.rule == "Rule 15/17" and r.target == "gw"


def test_stand_on_vessel_that_alters_early_fails_at_the_first_excursion():
    r = only(run_oracle(StandOnCourse(), [_run("early", turns=((10.0, 20.0, 20.0),))],
                        [("crossing-stand-on",)]))
    assert not r.passed and r.actual == pytest.approx(20.0) and r.margin == pytest.approx(-15.0)
    assert r.t_min == pytest.approx(10.3)


def test_acting_once_the_give_way_action_is_overdue_is_allowed():
    r = only(run_oracle(StandOnCourse(), [_run("late", turns=((14.5, 40.0, 20.0),))],
                        [("crossing-stand-on",)]))
    assert r.passed and r.margin == pytest.approx(5.0)


def test_small_corrections_within_tolerance_pass_with_their_margin():
    r = only(run_oracle(StandOnCourse(), [_run("small", turns=((10.0, 3.0, 20.0),))],
                        [("overtaking-stand-on",)]))
    assert r.passed and r.margin == pytest.approx(2.0) and r.rule == "Rule 13/17"
    assert r.t_min == pytest.approx(10.2)              # where the 3 deg were first reached


def test_imminent_range_ends_the_obligation():
    # with the overdue TCPA at 1 min, only the 1 nm range frees own ship: sqrt(2)(5.02 - 0.25 t)
    # < 1 from about t = 17.2, so a turn at 16 is a violation and one at 18 is not
    config = default_oracle_config().with_changes(stand_on_overdue_tcpa_min=1.0, stand_on_must_act_tcpa_min=1.0)
    early = only(run_oracle(StandOnCourse(), [_run("a", turns=((16.0, 40.0, 20.0),))],
                            [("crossing-stand-on",)], config))
    late = only(run_oracle(StandOnCourse(), [_run("b", turns=((18.0, 40.0, 20.0),))],
                           [("crossing-stand-on",)], config))
    assert not early.passed and late.passed


def test_speed_change_while_standing_on_fails():
    r = only(run_oracle(StandOnSpeed(), [_run("slow", speeds=((10.0, 10.0),))], [("crossing-stand-on",)]))
    assert not r.passed and r.actual == pytest.approx(1.0 / 3.0)
    assert r.margin == pytest.approx(0.1 - 1.0 / 3.0) and r.t_min == pytest.approx(10.0)
    kept = only(run_oracle(StandOnSpeed(), [_run("kept")], [("crossing-stand-on",)]))
    assert kept.passed and kept.margin == pytest.approx(0.1)


@pytest.mark.parametrize("kind", ["head-on", "crossing-give-way", "overtaking-give-way", "static", "no-risk"])
def test_not_applicable_to_other_roles(kind):
    r = only(run_oracle(StandOnCourse(), [_run("x", turns=((10.0, 20.0, 20.0),))], [(kind,)]))
    assert not r.applicable and np.isnan(r.actual) and "not stand-on" in r.note


def test_not_applicable_when_the_obligation_never_held():
    # the head-on risk window opens at TCPA 11.84 min (t = 8.1); with an overdue threshold of
    # 12 min the give-way action is already overdue when the risk begins
    run = RunScript(own=OwnScript(turns=((13.0, 40.0, 20.0),)), targets=(head_on_target(),))
    r = only(run_oracle(StandOnCourse(), [run], [("crossing-stand-on",)],
                        default_oracle_config().with_changes(stand_on_overdue_tcpa_min=12.0)))
    assert not r.applicable and "never held" in r.note


# --- Rule 17(b): act by the must-act point when the give-way vessel does not give way ----------
# Standard crossing from port, judged without a counterfactual (own ship dead-reckoned from the
# window's opening stands in for it): the must-act point is t = 17.1 min, where the TCPA standing
# on first falls below 3 min (2.94 min; range 1.04 nm). The CPA is at 20.0 min.

def _must_act(run, types=("crossing-stand-on",), config=None, counterfactual=None):
    config = config or default_oracle_config()
    cf = None if counterfactual is None else batch(counterfactual)
    return only(StandOnMustAct().evaluate(batch(run), encounters(types), config, counterfactual=cf))


def test_standing_on_to_the_cpa_fails_at_the_must_act_point():
    r = _must_act(_run("keep"))
    assert r.applicable and not r.passed and r.rule == "Rule 17(b)" and r.units == "min"
    assert r.t_min == pytest.approx(17.1) and r.target == "gw"
    # no action before the CPA (20.0): the action came one step after it at best
    assert r.actual == pytest.approx(17.1 - 20.0 - 0.1) and r.margin == r.actual
    assert "no action before the CPA" in r.note and "TCPA 2.94 min" in r.note


def test_a_starboard_turn_between_the_may_act_and_must_act_points_passes_with_its_lead():
    r = _must_act(_run("act", turns=((15.0, 30.0, 20.0),)))
    assert r.passed and r.t_min == pytest.approx(15.3)          # beyond 5 deg at 15.3
    assert r.actual == pytest.approx(1.8) and r.margin == pytest.approx(1.8)


def test_acting_after_the_must_act_point_fails_by_the_delay():
    r = _must_act(_run("late", turns=((18.0, 30.0, 20.0),)))
    assert not r.passed and r.actual == pytest.approx(-1.2) and r.t_min == pytest.approx(17.1)


def test_a_speed_change_is_an_action():
    r = _must_act(_run("slow", speeds=((15.0, 10.0),)))
    assert r.passed and r.actual == pytest.approx(2.1) and r.t_min == pytest.approx(15.0)


def test_an_action_before_the_risk_began_counts_against_the_counterfactual():
    # 30 deg to starboard from t = 5, before the window opens; against the baseline that stood
    # on, the must-act point is the same instant and the action is dated from its start
    straight = _run("early")
    early = _run("early", turns=((5.0, 30.0, 20.0),))
    r = _must_act(early, counterfactual=straight)
    assert r.passed and r.t_min == pytest.approx(5.3)
    assert r.actual == pytest.approx(_must_act(straight, counterfactual=straight).t_min - 5.3)


def _with_target_turn(traj, t_turn: float, delta_deg: float, speed_factor: float = 1.0):
    """The batch with target 0 of run 0 turning by delta_deg (and changing speed) at t_turn,
    its positions integrated from the new velocity."""
    t = traj.t_min
    course = traj.target_course_deg.copy()
    speed = traj.target_speed_kn.copy()
    after = t >= t_turn - 1e-9
    course[0, 0, after] = (course[0, 0, after] + delta_deg) % 360.0
    speed[0, 0, after] = speed[0, 0, after] * speed_factor
    north, east = traj.target_north_nm.copy(), traj.target_east_nm.copy()
    for k in range(1, t.size):
        c, v = np.radians(course[0, 0, k - 1]), speed[0, 0, k - 1] / 60.0 * (t[k] - t[k - 1])
        north[0, 0, k] = north[0, 0, k - 1] + v * np.cos(c)
        east[0, 0, k] = east[0, 0, k - 1] + v * np.sin(c)
    return dataclasses.replace(traj, target_course_deg=course, target_speed_kn=speed,
                               target_north_nm=north, target_east_nm=east)


def test_not_applicable_when_the_target_gives_way():
    traj = _with_target_turn(batch(_run("gw-turns")), 12.0, 30.0)
    r = only(StandOnMustAct().evaluate(traj, encounters(("crossing-stand-on",)), default_oracle_config()))
    assert not r.applicable and np.isnan(r.margin) and "gave way" in r.note and "30.0 deg" in r.note
    slowed = _with_target_turn(batch(_run("gw-slows")), 12.0, 0.0, speed_factor=0.5)
    r = only(StandOnMustAct().evaluate(slowed, encounters(("crossing-stand-on",)), default_oracle_config()))
    assert not r.applicable and "0.50 of it" in r.note


def test_the_give_way_tolerances_decide_whether_the_target_gave_way():
    traj = _with_target_turn(batch(_run("gw-small")), 12.0, 8.0)
    types = encounters(("crossing-stand-on",))
    loose = default_oracle_config().with_changes(stand_on_course_tol_deg=8.5)
    tight = default_oracle_config().with_changes(stand_on_course_tol_deg=7.5)
    assert only(StandOnMustAct().evaluate(traj, types, loose)).applicable
    assert not only(StandOnMustAct().evaluate(traj, types, tight)).applicable


def test_not_applicable_when_standing_on_would_pass_clear():
    # 1 nm further north: standing on, it crosses ahead at DCPA 0.69 nm (>= 0.5 nm)
    clear = RunScript("clear", targets=(TargetScript("gw", 6.0, -5.02, 90.0, 15.0),))
    r = _must_act(clear)
    assert not r.applicable and "no collision to avoid" in r.note and "0.69 nm" in r.note


@pytest.mark.parametrize("kind", ["head-on", "crossing-give-way", "overtaking-give-way", "static", "no-risk"])
def test_must_act_not_applicable_to_other_roles(kind):
    r = _must_act(_run("x"), types=(kind,))
    assert not r.applicable and "not stand-on" in r.note


def test_must_act_applies_when_overtaken():
    r = _must_act(_run("x"), types=("overtaking-stand-on",))
    assert r.applicable and not r.passed


# --- Rule 17(c): in a crossing, not to port for the vessel on own port side -----------------------

def _no_port(run, types=("crossing-stand-on",), config=None):
    return only(run_oracle(StandOnNoPortTurn(), [run], [types], config))


def test_a_port_turn_after_the_obligation_ends_fails():
    r = _no_port(_run("port", turns=((15.0, -30.0, 20.0),)))
    assert not r.passed and r.rule == "Rule 17(c)" and r.actual == pytest.approx(-30.0)
    assert r.margin == pytest.approx(-25.0) and r.t_min == pytest.approx(15.3)


def test_a_starboard_turn_or_none_passes():
    assert _no_port(_run("stbd", turns=((15.0, 30.0, 20.0),))).passed
    kept = _no_port(_run("keep"))
    assert kept.passed and kept.margin == pytest.approx(5.0)


def test_a_port_turn_before_the_obligation_ends_is_judged_by_stand_on_course_not_17c():
    # 20 deg to port at 10, back by 12.2: over before the may-act point (14.1)
    r = _no_port(_run("early-port", turns=((10.0, -20.0, 20.0), (11.0, 20.0, 20.0))))
    assert r.passed


def test_17c_does_not_apply_when_overtaken():
    r = _no_port(_run("port", turns=((15.0, -30.0, 20.0),)), types=("overtaking-stand-on",))
    assert not r.applicable and "not crossing-stand-on" in r.note
