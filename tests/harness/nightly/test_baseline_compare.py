"""What counts as a regression: oracle flips, metric drift at the tolerance, new/missing scenarios."""

from __future__ import annotations

import json

import pytest

from harness.nightly import (
    Baseline, BaselineEntry, MetricTolerances, compare_entries, load_baseline, write_baseline,
)
from harness.nightly.runner import exit_code_of
from mvff.errors import InputError


def entry(scenario="s1", group="suite-x", passed=True, oracles=None, **metrics) -> BaselineEntry:
    values = {"min_dist_nm": 1.0, "min_dcpa_at_action_nm": 0.8, "max_course_change_deg": 35.0,
              "colregs_score": 0.9}
    values.update(metrics)
    return BaselineEntry(group=group, campaign=group, scenario_id=scenario, run_id=f"{scenario}~0", navigator="mvff",
                         encounter="head-on", passed=passed, oracles=oracles or {"no-collision": True},
                         metrics=values)


def baseline(*entries: BaselineEntry, tolerances: MetricTolerances | None = None) -> Baseline:
    return Baseline(created_utc="2024-01-01T00:00:00Z", source="night-0", code_versions=["0"],
                    rule_base_hashes=["r"], tolerances=tolerances or MetricTolerances(),
                    entries={f"{e.group}/{e.scenario_id}": e for e in entries})


def current(*entries: BaselineEntry) -> dict[str, BaselineEntry]:
    return {f"{e.group}/{e.scenario_id}": e for e in entries}


def kinds(comparison) -> list[tuple[str, str | None]]:
    return [(c.kind.value, c.item) for c in comparison.changes]


def test_identical_results_have_no_change():
    c = compare_entries(baseline(entry()), current(entry()), baseline_path="b.json")
    assert c.changes == [] and c.n_compared == 1 and not c.failing


def test_an_oracle_that_passed_and_now_fails_is_a_new_failure():
    c = compare_entries(baseline(entry(oracles={"no-collision": True, "action-early": True})),
                        current(entry(passed=False, oracles={"no-collision": True, "action-early": False})),
                        baseline_path=None)
    assert kinds(c) == [("new-failure", "action-early")]
    assert c.failing[0].describe() == "action-early: pass -> fail"


def test_a_failure_of_an_oracle_that_did_not_apply_before_is_new():
    c = compare_entries(baseline(entry(oracles={"no-collision": True})),
                        current(entry(oracles={"no-collision": True, "stand-on-course": False})), baseline_path=None)
    assert kinds(c) == [("new-failure", "stand-on-course")]


def test_a_known_failure_is_no_regression_and_a_pass_is_fixed():
    base = baseline(entry("a", oracles={"action-early": False}), entry("b", oracles={"action-early": False}))
    now = current(entry("a", oracles={"action-early": False}), entry("b", oracles={"action-early": True}))
    c = compare_entries(base, now, baseline_path=None)
    assert kinds(c) == [("fixed", "action-early")]
    assert c.changes[0].scenario_id == "b" and not c.failing


@pytest.mark.parametrize("delta, drifts", [(0.05, False), (0.0500001, True), (-0.06, True)])
def test_drift_is_judged_at_the_absolute_tolerance(delta, drifts):
    c = compare_entries(baseline(entry(min_dist_nm=1.0)), current(entry(min_dist_nm=1.0 + delta)), baseline_path=None)
    assert (kinds(c) == [("drift", "min_dist_nm")]) is drifts
    if drifts:
        assert c.failing[0].tolerance == MetricTolerances().min_dist_nm


def test_a_metric_that_appears_or_disappears_drifts():
    c = compare_entries(baseline(entry(min_dcpa_at_action_nm=0.8)), current(entry(min_dcpa_at_action_nm=None)),
                        baseline_path=None)
    assert kinds(c) == [("drift", "min_dcpa_at_action_nm")]
    assert "undefined" in c.changes[0].describe()
    same = compare_entries(baseline(entry(min_dcpa_at_action_nm=None)), current(entry(min_dcpa_at_action_nm=None)),
                           baseline_path=None)
    assert same.changes == []


def test_zero_tolerance_means_equal():
    tol = MetricTolerances(colregs_score=0.0)
    assert compare_entries(baseline(entry(colregs_score=0.5), tolerances=tol), current(entry(colregs_score=0.5)),
                           baseline_path=None).changes == []
    assert compare_entries(baseline(entry(colregs_score=0.5), tolerances=tol), current(entry(colregs_score=0.5001)),
                           baseline_path=None).failing


def test_new_and_missing_scenarios_are_reported_but_do_not_fail():
    c = compare_entries(baseline(entry("old")), current(entry("new", passed=False)), baseline_path=None)
    assert sorted(kinds(c)) == [("missing-scenario", None), ("new-scenario", None)]
    assert not c.failing and c.n_compared == 0
    assert c.counts()["new-scenario"] == 1 and c.counts()["missing-scenario"] == 1


def test_exit_codes(tmp_path):
    import pandas as pd

    from harness.nightly import StoredRuns, no_baseline

    runs = lambda *passed: StoredRuns(tmp_path, pd.DataFrame({"passed": list(passed)}), pd.DataFrame())  # noqa: E731
    assert exit_code_of(runs(True, True), no_baseline(None)) == 0
    assert exit_code_of(runs(True, False), no_baseline(None)) == 1
    known = compare_entries(baseline(entry(oracles={"x": False})), current(entry(oracles={"x": False})), baseline_path=None)
    assert exit_code_of(runs(False), known) == 0
    drift = compare_entries(baseline(entry()), current(entry(max_course_change_deg=40.0)), baseline_path=None)
    assert exit_code_of(runs(True), drift) == 1


def test_baseline_file_round_trip_is_stable(tmp_path):
    b = baseline(entry("a"), entry("b", group="generated", oracles={"no-collision": False}))
    path = write_baseline(tmp_path / "sub" / "baseline.json", b)
    assert load_baseline(path) == b
    text = path.read_text()
    assert text == write_baseline(path, load_baseline(path)).read_text()      # byte-stable
    assert json.loads(text)["schema_version"] == 1
    assert [p.name for p in path.parent.iterdir()] == ["baseline.json"]       # no temporary left behind


@pytest.mark.parametrize("mutate, field", [
    (lambda d: d.update(schema_version=2), "schema_version"),
    (lambda d: d.pop("entries"), "entries"),
    (lambda d: d["tolerances"].update(min_dist_nm=-1.0), "tolerances.min_dist_nm"),
    (lambda d: d.update(entries={"wrong/key": d["entries"]["suite-x/s1"]}), "entries"),
    (lambda d: d.update(surprise=1), "surprise"),
])
def test_invalid_baselines_name_file_and_field(tmp_path, mutate, field):
    path = write_baseline(tmp_path / "baseline.json", baseline(entry()))
    data = json.loads(path.read_text())
    mutate(data)
    path.write_text(json.dumps(data))
    with pytest.raises(InputError) as err:
        load_baseline(path)
    assert err.value.source == str(path)
    assert err.value.field == field


def test_unreadable_baselines(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        load_baseline(tmp_path / "absent.json")
    (tmp_path / "b.json").write_text("[1, 2")
    with pytest.raises(InputError, match="valid JSON"):
        load_baseline(tmp_path / "b.json")
