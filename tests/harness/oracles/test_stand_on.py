"""Stand-on oracles against the standard crossing target from port (entry 8.8 min; the
obligation ends at 14.1 min, when the TCPA falls below 6 min)."""

import numpy as np
import pytest
from fakes import OwnScript, RunScript, crossing_target, head_on_target, only, run_oracle

from harness.oracles import default_oracle_config, StandOnCourse, StandOnSpeed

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
