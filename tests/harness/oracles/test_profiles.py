"""Every oracle threshold comes from the oracle profile: the same trajectory judged with two
profiles changes its verdict where the threshold crosses the measured value.

Standard head-on target (fakes): the risk window opens at t = 8.1 min (TCPA <= 12 min), the CPA
is at 20 min; the standard crossing target from port: the stand-on obligation ends at the
in-extremis point, TCPA < 6 min from 14.1 min, and the Rule 17(b) must-act point is t = 17.1 min
(TCPA standing on < 3 min). goal-reached has no profile threshold (the
acceptance radius is the scenario's own).
"""

import pytest
from fakes import OwnScript, RunScript, crossing_target, head_on_target, only, run_oracle

from harness.oracles import (
    EarlyAction, MinPassingDistance, NoCollision, NoPortTurn, ReadilyApparent, ReturnToTrack,
    RudderAngleLimit, RudderRateLimit, StandOnCourse, StandOnMustAct, StandOnNoPortTurn, StandOnSpeed,
    StarboardFirstAction,
    default_oracle_config,
)


def verdict(oracle, run, types, **changes):
    config = default_oracle_config().with_changes(**changes) if changes else default_oracle_config()
    return only(run_oracle(oracle, [run], [types], config))


def flips(oracle, run, types, passing: dict, failing: dict):
    ok, bad = verdict(oracle, run, types, **passing), verdict(oracle, run, types, **failing)
    assert ok.applicable and bad.applicable
    assert ok.passed and not bad.passed, (ok, bad)
    return ok, bad


HEAD_ON = ("head-on",)
STAND_ON = ("crossing-stand-on",)
PASS_03 = RunScript("close", targets=(head_on_target(lateral_nm=0.3),))


def test_no_collision_range():
    ok, bad = flips(NoCollision(), PASS_03, HEAD_ON,
                    {"collision_dist_nm": 0.29, "score": {"near_miss_dist_nm": 0.4}},
                    {"collision_dist_nm": 0.31, "score": {"near_miss_dist_nm": 0.4}})
    assert ok.actual == pytest.approx(0.3, abs=1e-3) and bad.threshold == 0.31


def test_min_passing_distance():
    ok, bad = flips(MinPassingDistance(), PASS_03, HEAD_ON,
                    {"min_passing_dist_nm": 0.29, "score": {"near_miss_dist_nm": 0.2}},
                    {"min_passing_dist_nm": 0.31, "score": {"near_miss_dist_nm": 0.2}})
    assert bad.margin == pytest.approx(-0.01, abs=1e-3)


def test_action_detection_threshold_decides_the_starboard_first_action():
    small = RunScript("small-stbd", own=OwnScript(turns=((13.0, 8.0, 20.0),)), targets=(head_on_target(),))
    flips(StarboardFirstAction(), small, HEAD_ON, {"action_detect_deg": 7.5}, {"action_detect_deg": 8.5})


def test_port_tolerance():
    port = RunScript("small-port", own=OwnScript(turns=((13.0, -8.0, 20.0),)), targets=(head_on_target(),))
    flips(NoPortTurn(), port, HEAD_ON, {"port_tolerance_deg": 8.5}, {"port_tolerance_deg": 7.5})


def test_readily_apparent_angle():
    turn = RunScript("turn25", own=OwnScript(turns=((13.0, 25.0, 20.0),)), targets=(head_on_target(),))
    ok, bad = flips(ReadilyApparent(), turn, HEAD_ON, {"readily_apparent_deg": 24.0},
                    {"readily_apparent_deg": 26.0})
    assert ok.actual == pytest.approx(25.0)


def test_early_action_tcpa():
    turn = RunScript("turn13", own=OwnScript(turns=((13.0, 40.0, 20.0),)), targets=(head_on_target(),))
    measured = verdict(EarlyAction(), turn, HEAD_ON).actual        # TCPA at the first action
    assert 6.0 < measured < 7.0
    flips(EarlyAction(), turn, HEAD_ON, {"early_tcpa_min": measured - 0.05},
          {"early_tcpa_min": measured + 0.05})


def test_stand_on_course_tolerance():
    turn = RunScript("so-turn", own=OwnScript(turns=((10.0, 8.0, 20.0),)), targets=(crossing_target("gw", -1),))
    flips(StandOnCourse(), turn, STAND_ON, {"stand_on_course_tol_deg": 8.5}, {"stand_on_course_tol_deg": 7.5})


def test_stand_on_speed_tolerance():
    slow = RunScript("so-slow", own=OwnScript(speeds=((10.0, 13.0),)), targets=(crossing_target("gw", -1),))
    ok, _ = flips(StandOnSpeed(), slow, STAND_ON, {"stand_on_speed_tol_fraction": 0.14},
                  {"stand_on_speed_tol_fraction": 0.13})
    assert ok.actual == pytest.approx(2.0 / 15.0)


def test_in_extremis_point_ends_the_stand_on_obligation():
    # a 20 deg turn from t = 12.5 (TCPA 7.5 min): still bound at a 6 min in-extremis point, free
    # at 8 min (the obligation ended at t = 12.0)
    late = RunScript("so-late", own=OwnScript(turns=((12.5, 20.0, 20.0),)), targets=(crossing_target("gw", -1),))
    flips(StandOnCourse(), late, STAND_ON, {"stand_on_overdue_tcpa_min": 8.0, "early_tcpa_min": 6.0},
          {"stand_on_overdue_tcpa_min": 6.0})
    # the imminent-range part of the in-extremis point: range < 3.6 nm from t = 12.5 - 2.4 / 0.354
    flips(StandOnCourse(), late, STAND_ON, {"stand_on_imminent_range_nm": 4.0},
          {"stand_on_imminent_range_nm": 1.0})


def test_must_act_tcpa():
    # a 30 deg starboard turn from t = 15, beyond the 5 deg tolerance at 15.3 (TCPA 4.7 min):
    # in time for a must-act point at TCPA 4.5 min (t = 15.6), late for one at 5 min (t = 15.1)
    act = RunScript("so-act", own=OwnScript(turns=((15.0, 30.0, 20.0),)), targets=(crossing_target("gw", -1),))
    ok, bad = flips(StandOnMustAct(), act, STAND_ON, {"stand_on_must_act_tcpa_min": 4.5},
                    {"stand_on_must_act_tcpa_min": 5.0})
    assert ok.actual == pytest.approx(0.3) and bad.actual == pytest.approx(-0.2)
    assert bad.t_min == pytest.approx(15.1)


def test_must_act_range():
    # with the TCPA part at 0.5 min, the range decides: the turn from 17.1 is beyond 5 deg at
    # 17.4 (range 0.95 nm standing on), in time for a 0.93 nm point (17.5), late for 1 nm (17.3)
    act = RunScript("so-act", own=OwnScript(turns=((17.1, 30.0, 20.0),)), targets=(crossing_target("gw", -1),))
    ok, bad = flips(StandOnMustAct(), act, STAND_ON,
                    {"stand_on_must_act_tcpa_min": 0.5, "stand_on_must_act_range_nm": 0.93},
                    {"stand_on_must_act_tcpa_min": 0.5, "stand_on_must_act_range_nm": 1.0})
    assert ok.actual == pytest.approx(0.1) and bad.actual == pytest.approx(-0.1)


def test_stand_on_port_tolerance():
    port = RunScript("so-port", own=OwnScript(turns=((15.0, -8.0, 20.0),)), targets=(crossing_target("gw", -1),))
    flips(StandOnNoPortTurn(), port, STAND_ON, {"port_tolerance_deg": 8.5}, {"port_tolerance_deg": 7.5})


def test_may_act_point_bounds_the_17c_check():
    # an 8 deg port turn from t = 13 (the obligation ends at 14.1): judged by 17(c) under the
    # default may-act point, not when the obligation runs to TCPA 4 min (t = 16.1) and the turn
    # has been reversed by then (back from 14.5 to 14.9)
    port = RunScript("so-port", own=OwnScript(turns=((13.0, -8.0, 20.0), (14.5, 8.0, 20.0))),
                     targets=(crossing_target("gw", -1),))
    bad = verdict(StandOnNoPortTurn(), port, STAND_ON)
    ok = verdict(StandOnNoPortTurn(), port, STAND_ON, stand_on_overdue_tcpa_min=4.0)
    assert ok.applicable and ok.passed and bad.applicable and not bad.passed


@pytest.mark.parametrize("field,value", [("risk_dcpa_nm", 3.0), ("risk_range_nm", 4.5)])
def test_risk_window_definition_decides_applicability(field, value):
    # passes 2.5 nm abeam: no risk by the default definition (DCPA < 2 nm or range <= 2 nm)
    abeam = RunScript("abeam", own=OwnScript(turns=((13.0, -40.0, 20.0),)),
                      targets=(head_on_target(lateral_nm=2.5),))
    assert not verdict(ReadilyApparent(), abeam, HEAD_ON).applicable
    widened = verdict(ReadilyApparent(), abeam, HEAD_ON, **{field: value})
    assert widened.applicable and widened.passed


def test_risk_tcpa_moves_the_window_opening():
    # a 40 deg turn from t = 9 (TCPA 11 min): inside a window opening at TCPA 12 min (t = 8.1),
    # half done when one opening at TCPA 10 min (t = 10.1) begins
    early = RunScript("early", own=OwnScript(turns=((9.0, 40.0, 20.0),)), targets=(head_on_target(),))
    whole = verdict(ReadilyApparent(), early, HEAD_ON)
    late = verdict(ReadilyApparent(), early, HEAD_ON, risk_tcpa_min=10.0)
    assert whole.passed and whole.actual == pytest.approx(40.0)
    # Without a counterfactual the reference is the course held when the risk began, so a later
    # window misses the part of the turn made before it (the pipeline measures against the
    # counterfactual instead: tests/harness/test_counterfactual.py).
    assert not late.passed and late.actual == pytest.approx(40.0 - 22.0, abs=0.01)


def test_return_to_track_bound_and_deadline():
    away = RunScript("away", own=OwnScript(turns=((13.0, 40.0, 20.0),)), targets=(head_on_target(),),
                     duration_min=45.0)
    smallest = verdict(ReturnToTrack(), away, HEAD_ON).actual
    flips(ReturnToTrack(), away, HEAD_ON, {"return_xte_nm": smallest + 0.01}, {"return_xte_nm": smallest - 0.01})
    back = RunScript("back", own=OwnScript(turns=((13.0, 40.0, 20.0), (20.5, -80.0, 20.0), (28.0, 40.0, 20.0))),
                     targets=(head_on_target(),))
    t_back = verdict(ReturnToTrack(), back, HEAD_ON).t_min
    flips(ReturnToTrack(), back, HEAD_ON, {"return_within_min": t_back - 20.0 + 0.05},
          {"return_within_min": t_back - 20.0 - 0.15})


def test_rudder_tolerance():
    angle = RunScript("angle", rudder=((5.0, 35.5),), duration_min=10.0)
    ok = only(run_oracle(RudderAngleLimit(), [angle], [()], default_oracle_config().with_changes(rudder_tolerance_deg=1.0)))
    bad = only(run_oracle(RudderAngleLimit(), [angle], [()], default_oracle_config()))
    assert ok.passed and not bad.passed
    rate = RunScript("rate", rudder=((5.0, 12.5),), duration_min=10.0)     # 125 deg/min against 120
    ok = only(run_oracle(RudderRateLimit(), [rate], [()], default_oracle_config().with_changes(rudder_tolerance_deg=1.0)))
    bad = only(run_oracle(RudderRateLimit(), [rate], [()], default_oracle_config()))
    assert ok.passed and not bad.passed
