"""JUnit XML of a night's generated campaign: one testcase per oracle, its failure counting the
failing runs and naming the worst (smallest margin) first; suites keep a testcase per scenario
and oracle (tests/harness/nightly/test_night_files.py)."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import pandas as pd

from harness.nightly.baseline import GENERATED_GROUP
from harness.nightly.compare import no_baseline
from harness.nightly.junit import GENERATED_WORST_N, junit_xml
from harness.storage.runs import StoredRuns


def _result(name, passed, margin, applicable=True):
    return {"name": name, "passed": passed, "margin": margin, "actual": 0.1 + margin, "expected": "> 0.1",
            "units": "nm", "target": "t1", "t_min": 12.0, "applicable": applicable}


def _stored(n_gen: int) -> StoredRuns:
    rows = []
    for k in range(n_gen):
        # every third run collides, margins growing with k: run 0 is the worst
        results = [_result("no-collision", k % 3 != 0, -0.09 + 0.001 * k if k % 3 == 0 else 1.0),
                   _result("goal-reached", True, 0.0), _result("stand-on-course", True, 0.0, applicable=False)]
        rows.append({"campaign": "nightly-s0-n30", "scenario_id": f"gen-{k:03d}", "run_id": f"gen-{k:03d}~x",
                     "oracle_results": results})
    rows.append({"campaign": "suite-paper", "scenario_id": "paper-a", "run_id": "paper-a~x",
                 "oracle_results": [_result("no-collision", False, -0.05), _result("goal-reached", True, 0.0)]})
    return StoredRuns(Path("."), pd.DataFrame(rows), pd.DataFrame())


def test_generated_campaign_has_one_testcase_per_oracle_naming_its_worst_runs():
    n = 3 * (GENERATED_WORST_N + 5)            # more failing runs than the testcase names
    groups = {"nightly-s0-n30": GENERATED_GROUP, "suite-paper": "suite-paper"}
    root = ET.fromstring(junit_xml(_stored(n), no_baseline(None), groups))
    suites = {s.get("name"): s for s in root.findall("testsuite")}
    generated = suites["nightly-s0-n30"].findall("testcase")
    assert [(c.get("classname"), c.get("name")) for c in generated] == [
        ("nightly-s0-n30", "goal-reached"), ("nightly-s0-n30", "no-collision")]   # not-applicable left out
    assert generated[0].find("failure") is None
    failure = generated[1].find("failure")
    n_failing = n // 3
    assert failure.get("message").startswith(f"no-collision: {n_failing} of {n} run(s) fail")
    named = [line.split(":")[0] for line in failure.text.splitlines()[1:]]
    assert named == [f"gen-{k:03d}" for k in range(0, 3 * GENERATED_WORST_N, 3)]    # worst first, 20 of them
    assert "run id gen-000~x" in failure.text and "margin -0.09 nm" in failure.text
    assert suites["nightly-s0-n30"].get("tests") == "2" and suites["nightly-s0-n30"].get("failures") == "1"
    # a suite keeps a testcase per scenario and oracle
    paper = suites["suite-paper"].findall("testcase")
    assert [(c.get("classname"), c.get("name")) for c in paper] == [
        ("suite-paper.paper-a", "no-collision"), ("suite-paper.paper-a", "goal-reached")]
    assert root.get("tests") == "4" and root.get("failures") == "2"


def test_baseline_suite_keeps_each_regression_and_counts_the_unchanged_generated_scenarios():
    from harness.nightly.baseline import entry_key
    from harness.nightly.compare import BaselineStatus, Change, ChangeKind, Comparison

    n = 30
    groups = {"nightly-s0-n30": GENERATED_GROUP, "suite-paper": "suite-paper"}
    regressed = Change(kind=ChangeKind.NEW_FAILURE, key=entry_key(GENERATED_GROUP, "gen-003"),
                       campaign="nightly-s0-n30", scenario_id="gen-003", run_id="gen-003~x", baseline_run_id="gen-003~x",
                       item="no-collision", before=True, after=False)
    comparison = Comparison(status=BaselineStatus.COMPARED, baseline_path="b.json", changes=[regressed],
                            n_compared=n + 1)
    root = ET.fromstring(junit_xml(_stored(n), comparison, groups))
    baseline = {s.get("name"): s for s in root.findall("testsuite")}["baseline"]
    cases = {c.get("name"): c for c in baseline.findall("testcase")}
    assert set(cases) == {entry_key(GENERATED_GROUP, "gen-003"), entry_key("suite-paper", "paper-a"),
                          f"{GENERATED_GROUP}: {n - 1} scenario(s) without regression"}
    assert "no-collision: pass -> fail" in cases[entry_key(GENERATED_GROUP, "gen-003")].find("failure").text
    assert cases[entry_key("suite-paper", "paper-a")].find("failure") is None
    assert baseline.get("tests") == "3" and baseline.get("failures") == "1"
    # the regression is also counted apart from the known failures in the campaign's testcase
    generated = {c.get("name"): c for c in root.findall("testsuite")[0].findall("testcase")}
    assert f"({n // 3 - 1} known: not new against the baseline)" in generated["no-collision"].find("failure").get("message")
