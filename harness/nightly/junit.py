"""JUnit XML of a night, for CI test views.

One <testsuite> per campaign (each frozen suite, the generated campaign). A suite has one
<testcase> per scenario and applicable oracle (classname `<campaign>.<scenario id>`, name =
oracle); a failure names rule, time, target, actual, expected and margin of every failing result.
The generated campaign has one <testcase> per oracle (classname `<campaign>`): its failure counts
the failing runs and names the GENERATED_WORST_N worst of them (smallest margin) as above. Per
scenario and oracle, a 10,000-encounter night's file was 16 MB (102,186 testcases), most of a
night's storage budget; every run's results stay in the runs table and the report. A last suite,
`baseline`, has one testcase per scenario compared with the baseline, failing on a new failure
or a metric beyond its tolerance, so a CI view shows regressions apart from known failures (the
generated scenarios without regression pass as one testcase).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from harness.nightly.baseline import GENERATED_GROUP, entry_key
from harness.nightly.compare import BaselineStatus, ChangeKind, Comparison
from harness.atomic_files import write_text_atomic
from harness.storage.runs import StoredRuns, finite_or_none

__all__ = ["describe_failure", "junit_xml", "write_junit"]


def _fmt(value: Any, units: str = "") -> str:
    x = finite_or_none(value)
    return "n/a" if x is None else f"{x:.4g}{(' ' + units) if units else ''}"


def describe_failure(r: dict[str, Any]) -> str:
    """'Rule 8(b) action-readily-apparent: target obstacle at t = 14.6 min: actual 19.14 deg,
    expected >= 30, margin -10.86 deg'."""
    units = str(r.get("units") or "")
    target = r.get("target")
    t_min = finite_or_none(r.get("t_min"))
    where = (f"target {target}" if target else "own ship") + ("" if t_min is None else f" at t = {t_min:.1f} min")
    rule = str(r.get("rule") or "")
    rule = "" if rule in ("", "\u2014") else rule + " "
    return (f"{rule}{r.get('name')}: {where}: actual {_fmt(r.get('actual'), units)}, "
            f"expected {r.get('expected')}, margin {_fmt(r.get('margin'), units)}")


def witness_lines(row: Mapping[str, Any]) -> list[str]:
    """The failed run's witness label (harness.witness), when it was labelled."""
    label = row.get("witness_label")
    if not isinstance(label, str):
        return []
    if label == "avoidable":
        return [f"witness: avoidable: {row.get('witness_spec')} passes every oracle; replay: mvff run "
                f"<night>/{row.get('witness_replay')}"]
    return [f"witness: unavoidable: no manoeuvre of the family passes; closest {row.get('witness_spec')} "
            f"fails {row.get('witness_failed_oracles')}"]


def _suite(parent: ET.Element, name: str) -> ET.Element:
    return ET.SubElement(parent, "testsuite", name=name)


def _finish(suite: ET.Element) -> tuple[int, int]:
    cases = suite.findall("testcase")
    failures = sum(1 for c in cases if c.find("failure") is not None)
    suite.set("tests", str(len(cases)))
    suite.set("failures", str(failures))
    suite.set("errors", "0")
    suite.set("skipped", "0")
    return len(cases), failures


# The failing runs a generated campaign's testcase names, per oracle.
GENERATED_WORST_N = 20


def _generated_cases(suite: ET.Element, campaign: str, runs, known) -> None:
    """One testcase per oracle of a generated campaign (see the module). known(key, oracle):
    whether that failure is not new against the baseline."""
    applicable: dict[str, int] = {}
    failing: dict[str, list[tuple[float, str, dict[str, Any], dict[str, Any]]]] = {}
    for row in runs.to_dict("records"):
        seen: set[str] = set()
        worst: dict[str, dict[str, Any]] = {}
        for r in row["oracle_results"]:
            if r.get("applicable", True) is False:
                continue
            name = str(r["name"])
            seen.add(name)
            if not r["passed"]:
                margin = finite_or_none(r.get("margin"))
                if name not in worst or (margin is not None and margin < (finite_or_none(worst[name].get("margin"))
                                                                          or float("inf"))):
                    worst[name] = r
        for name in seen:
            applicable[name] = applicable.get(name, 0) + 1
        for name, r in worst.items():
            margin = finite_or_none(r.get("margin"))
            failing.setdefault(name, []).append((float("inf") if margin is None else margin, str(row["scenario_id"]),
                                                 r, row))
    for name in sorted(applicable):
        case = ET.SubElement(suite, "testcase", classname=campaign, name=name, time="0")
        bad = sorted(failing.get(name, []), key=lambda x: (x[0], x[1]))
        if not bad:
            continue
        n_known = sum(known(scenario_id, name) for _, scenario_id, _, _ in bad)
        lines = [f"{name}: {len(bad)} of {applicable[name]} run(s) fail"
                 + (f" ({n_known} known: not new against the baseline)" if n_known else "")
                 + f"; the {min(len(bad), GENERATED_WORST_N)} worst (smallest margin):"]
        for _, scenario_id, r, row in bad[:GENERATED_WORST_N]:
            lines.append(f"{scenario_id}: {describe_failure(r)}; run id {row['run_id']}")
            lines += ["  " + w for w in witness_lines(row)]
        failure = ET.SubElement(case, "failure", message=lines[0], type=name)
        failure.text = "\n".join(lines)


def junit_xml(stored: StoredRuns, comparison: Comparison, groups: Mapping[str, str] | None = None) -> str:
    """groups: campaign -> baseline group (harness.nightly.baseline), default the campaign."""
    groups = groups or {}
    root = ET.Element("testsuites", name="mvff nightly")
    compared = comparison.status is BaselineStatus.COMPARED
    new_failures = {(c.key, c.item) for c in comparison.of_kind(ChangeKind.NEW_FAILURE)}
    new_keys = {c.key for c in comparison.of_kind(ChangeKind.NEW_SCENARIO)}
    total = [0, 0]
    for campaign, runs in stored.runs.groupby("campaign", sort=True):
        suite = _suite(root, str(campaign))
        group = groups.get(str(campaign), str(campaign))
        if group == GENERATED_GROUP:
            def known(scenario_id: str, name: str, group=group) -> bool:
                key = entry_key(group, scenario_id)
                return compared and key not in new_keys and (key, name) not in new_failures

            _generated_cases(suite, str(campaign), runs, known)
            for i, n in enumerate(_finish(suite)):
                total[i] += n
            continue
        for row in runs.sort_values("scenario_id").to_dict("records"):
            by_oracle: dict[str, list[dict[str, Any]]] = {}
            for r in row["oracle_results"]:
                if r.get("applicable", True) is not False:
                    by_oracle.setdefault(str(r["name"]), []).append(r)
            for name, results in by_oracle.items():
                case = ET.SubElement(suite, "testcase", classname=f"{campaign}.{row['scenario_id']}",
                                     name=name, time="0")
                failing = [r for r in results if not r["passed"]]
                if failing:
                    lines = [describe_failure(r) for r in failing]
                    key = entry_key(groups.get(str(campaign), str(campaign)), row["scenario_id"])
                    if compared and key not in new_keys and (key, name) not in new_failures:
                        lines.append("(known failure: not new against the baseline)")
                    lines.append(f"run id {row['run_id']}")
                    lines += witness_lines(row)
                    failure = ET.SubElement(case, "failure", message=lines[0], type=name)
                    failure.text = "\n".join(lines)
        for i, n in enumerate(_finish(suite)):
            total[i] += n
    if compared:
        suite = _suite(root, "baseline")
        failing: dict[str, list] = {}
        for c in comparison.failing:
            failing.setdefault(c.key, []).append(c)
        present = {(groups.get(c, c), entry_key(groups.get(c, c), s))
                   for c, s in zip(stored.runs["campaign"], stored.runs["scenario_id"])}
        unchanged_generated = 0
        for group, key in sorted(present, key=lambda gk: gk[1]):
            if group == GENERATED_GROUP and key not in failing:
                unchanged_generated += 1      # counted in one testcase below
                continue
            case = ET.SubElement(suite, "testcase", classname="baseline", name=key, time="0")
            if key in failing:
                lines = [f"{c.kind.value}: {c.describe()}" for c in failing[key]]
                failure = ET.SubElement(case, "failure", message=lines[0], type="regression")
                failure.text = "\n".join(lines)
        if unchanged_generated:
            # A generated scenario without regression is one of many: they pass as one testcase
            # (10,000 of them were 0.9 MB a night); each regression stays a testcase of its own.
            ET.SubElement(suite, "testcase", classname="baseline",
                          name=f"{GENERATED_GROUP}: {unchanged_generated} scenario(s) without regression", time="0")
        for i, n in enumerate(_finish(suite)):
            total[i] += n
    root.set("tests", str(total[0]))
    root.set("failures", str(total[1]))
    ET.indent(root)
    return ET.tostring(root, encoding="unicode", xml_declaration=True) + "\n"


def write_junit(path: str | Path, stored: StoredRuns, comparison: Comparison,
                groups: Mapping[str, str] | None = None) -> Path:
    return write_text_atomic(path, junit_xml(stored, comparison, groups))
