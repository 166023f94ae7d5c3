import pytest
from fakes import RunScript, TargetScript, head_on_target, only, run_oracle

from harness.oracles import MinPassingDistance, NoCollision, OracleName


def test_collision_course_fails_no_collision_at_first_contact():
    # Closing at 0.5 nm/min from 10.02 nm: range <= 0.1 nm from t = 19.84 -> step 19.9.
    r = only(run_oracle(NoCollision(), [RunScript(targets=(head_on_target(),))], [("head-on",)]))
    assert r.name is OracleName.NO_COLLISION and not r.passed and r.applicable
    assert r.actual == pytest.approx(0.02, abs=1e-9)
    assert r.margin == pytest.approx(-0.08, abs=1e-9)
    assert r.t_min == pytest.approx(19.9)
    assert r.target == "ho" and r.units == "nm"


def test_offset_pass_clears_collision_but_not_passing_distance():
    run = RunScript(targets=(head_on_target(lateral_nm=0.3),))
    coll = only(run_oracle(NoCollision(), [run], [("head-on",)]))
    near = only(run_oracle(MinPassingDistance(), [run], [("head-on",)]))
    assert coll.passed and coll.margin == pytest.approx(0.3 + 0.00067 - 0.1, abs=1e-3)
    assert coll.t_min == pytest.approx(20.0)           # the CPA when passed
    assert not near.passed and near.margin == pytest.approx(-0.2, abs=1e-3)
    # range < 0.5 when the along-track gap 10.02 - 0.5 t < 0.4: t > 19.24 -> step 19.3
    assert near.t_min == pytest.approx(19.3)
    assert near.rule == "Rule 8(d)"


def test_wide_pass_satisfies_both():
    run = RunScript(targets=(head_on_target(lateral_nm=1.5),))
    near = only(run_oracle(MinPassingDistance(), [run], [("no-risk",)]))
    assert near.passed and near.margin == pytest.approx(1.0, abs=1e-3)


def test_one_result_per_present_target_and_none_for_padding():
    runs = [RunScript("two", targets=(head_on_target("a"), TargetScript("s", 5.0, 0.3))),
            RunScript("one", targets=(head_on_target("b", lateral_nm=2.0),))]
    results = run_oracle(NoCollision(), runs, [("head-on", "static"), ("head-on",)])
    assert [(r.run, r.target) for r in results] == [(0, "a"), (0, "s"), (1, "b")]
    static = only(results, 0, "s")
    # own ship passes the static target abeam at 0.3 nm at t = 20 min
    assert static.passed and static.actual == pytest.approx(0.3) and static.t_min == pytest.approx(20.0)
    assert only(results, 0, "a").scenario_id == "two"
