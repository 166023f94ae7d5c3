"""harness.verdicts: the one rule that folds an oracle's results into a run's verdict."""

from __future__ import annotations

import math

from harness.verdicts import OracleVerdict, finite_or_none, oracle_verdicts, verdicts_passed


def _r(name, passed, margin, *, t_min=None, target=None, units="nm", applicable=True):
    return {"name": name, "passed": passed, "margin": margin, "t_min": t_min, "target": target,
            "units": units, "applicable": applicable}


def test_one_verdict_per_oracle_in_first_appearance_order():
    results = [_r("b", True, 1.0), _r("a", True, 2.0), _r("b", True, 0.5)]
    assert [v.name for v in oracle_verdicts(results)] == ["b", "a"]


def test_several_targets_fold_into_all_passed_the_smallest_margin_and_its_time_and_target():
    results = [_r("cpa", True, 0.4, t_min=3.0, target="t1"), _r("cpa", False, -0.2, t_min=7.0, target="t2"),
               _r("cpa", True, 0.1, t_min=9.0, target="t3")]
    assert oracle_verdicts(results) == (OracleVerdict("cpa", False, -0.2, "nm", 7.0, "t2"),)


def test_equal_margins_keep_the_first_result():
    [v] = oracle_verdicts([_r("x", False, -1.0, t_min=2.0, target="a"), _r("x", False, -1.0, t_min=1.0, target="b")])
    assert (v.t_min, v.target) == (2.0, "a")


def test_not_applicable_results_are_left_out_and_an_oracle_with_none_left_has_no_verdict():
    results = [_r("x", False, -5.0, applicable=False), _r("x", True, 1.0, target="t2"),
               _r("y", False, -1.0, applicable=False)]
    assert oracle_verdicts(results) == (OracleVerdict("x", True, 1.0, "nm", None, "t2"),)
    assert verdicts_passed(results) is True


def test_without_a_finite_margin_the_first_failure_decides_and_the_margin_is_none():
    results = [_r("x", True, float("nan"), t_min=1.0, target="a"), _r("x", False, None, t_min=4.0, target="b"),
               _r("x", False, math.inf, t_min=5.0, target="c")]
    assert oracle_verdicts(results) == (OracleVerdict("x", False, None, "nm", 4.0, "b"),)
    assert verdicts_passed(results) is False


def test_a_run_without_applicable_results_passes():
    assert oracle_verdicts([]) == () and verdicts_passed([]) is True


def test_finite_or_none():
    assert [finite_or_none(v) for v in (None, "x", float("nan"), -math.inf, 2, "1.5")] == [None, None, None, None, 2.0, 1.5]
