"""The nightly's verdict against a baseline, through the command line (see conftest.py)."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET

from nightly_helpers import newest_night, run_cli

from harness.nightly import ChangeKind, Comparison, load_baseline, load_manifest


def _comparison(night) -> Comparison:
    return Comparison.model_validate(json.loads((night / "comparison.json").read_text()))


def test_without_a_baseline_the_night_is_judged_by_its_failures(nights):
    manifest = load_manifest(nights.a / "night.json")
    assert manifest.baseline_status == "no-baseline"
    assert "no baseline" in nights.cli_a.out
    # The paper's Sim C runs fail some oracle (e.g. action-readily-apparent): exit 1 without a baseline.
    assert manifest.headline.failed > 0
    assert nights.cli_a.code == manifest.exit_code == 1


def test_baseline_update_accepts_the_night(nights):
    assert nights.cli_update.code == 0
    baseline = load_baseline(nights.baseline)
    assert set(baseline.entries) == {"suite-simc/paper-c-fig24", "suite-simc/paper-c-fig26"}
    entry = baseline.entries["suite-simc/paper-c-fig24"]
    assert entry.navigator == "mvff"
    assert entry.oracles["no-collision"] is True
    assert entry.metrics["min_dist_nm"] > 0.5
    assert entry.metrics["min_dcpa_at_action_nm"] is not None
    assert baseline.source == nights.a.name


def test_an_unchanged_night_passes_against_its_own_baseline(nights):
    assert nights.cli_b.code == 0, nights.cli_b.out + nights.cli_b.err
    comparison = _comparison(nights.b)
    assert comparison.status.value == "compared"
    assert comparison.n_compared == 2
    assert comparison.changes == []
    assert "PASS (exit 0)" in nights.cli_b.out


def test_a_weakened_navigator_is_a_regression(nights):
    assert nights.cli_c.code == 1
    comparison = _comparison(nights.c)
    new = comparison.of_kind(ChangeKind.NEW_FAILURE)
    assert {c.item for c in new} >= {"min-passing-distance"}
    assert all(c.before is not False and c.after is False for c in new)
    drifted = {c.item for c in comparison.of_kind(ChangeKind.DRIFT)}
    assert "min_dist_nm" in drifted
    assert "new-failure: suite-simc/" in nights.cli_c.out
    assert load_manifest(nights.c / "night.json").navigator == "track-keeping"


def test_regressions_show_in_junit_and_report(nights):
    root = ET.parse(nights.c / "junit.xml").getroot()
    suites = {s.get("name"): s for s in root.findall("testsuite")}
    assert set(suites) == {"suite-simc", "baseline"}
    failures = [c.find("failure") for c in suites["baseline"].findall("testcase")]
    assert failures and all(f is not None for f in failures)
    assert any("min-passing-distance" in f.get("message") + (f.text or "") for f in failures)
    html = (nights.c / "report" / "index.html").read_text()
    assert "New failures and drifts" in html
    assert "track-keeping" in html


def test_history_accumulates_under_the_root(nights):
    html = (nights.c / "report" / "index.html").read_text()
    for night in (nights.a, nights.b, nights.c):
        assert night.name in html
    assert 'data-figure="history"' in html
    # Each oracle's pass rate per night, per navigator: the manifests' oracle_rates, which are
    # the compliance matrix's `all` column of each night.
    assert 'data-figure="trend0"' in html
    from harness.report.build import stored_matrix
    from harness.storage import load_stored_runs

    matrix = stored_matrix(load_stored_runs(nights.c))
    rates = {(r.navigator, r.oracle): (r.passed, r.runs) for r in load_manifest(nights.c / "night.json").oracle_rates}
    cells = matrix.cells.groupby(["navigator", "oracle"])[["passed", "runs"]].sum()
    assert rates == {k: (int(v["passed"]), int(v["runs"])) for k, v in cells.iterrows()}


def test_corrupt_baseline_is_bad_input_and_runs_nothing(nights, tmp_path):
    bad = tmp_path / "baseline.json"
    bad.write_text('{"schema_version": 1, "entries": ')
    out_root = tmp_path / "nights"
    cli = run_cli("nightly", "--out", str(out_root), "--scenarios", str(nights.scenarios),
                  "--campaign-count", "0", "--baseline", str(bad))
    assert cli.code == 2
    assert str(bad) in cli.err and "valid JSON" in cli.err
    assert not out_root.exists()


def test_baseline_of_another_schema_is_bad_input(nights, tmp_path):
    data = json.loads(nights.baseline.read_text())
    data["entries"]["suite-simc/paper-c-fig24"]["passed"] = "maybe"
    bad = tmp_path / "baseline.json"
    bad.write_text(json.dumps(data))
    cli = run_cli("nightly", "--out", str(tmp_path / "n"), "--scenarios", str(nights.scenarios),
                  "--campaign-count", "0", "--baseline", str(bad))
    assert cli.code == 2
    assert "entries.suite-simc/paper-c-fig24.passed" in cli.err


def test_missing_explicit_baseline_is_bad_input(nights, tmp_path):
    cli = run_cli("nightly", "--out", str(tmp_path / "n"), "--scenarios", str(nights.scenarios),
                  "--campaign-count", "0", "--baseline", str(tmp_path / "absent.json"))
    assert cli.code == 2
    assert "absent.json" in cli.err and "no such file" in cli.err


def test_baseline_update_from_a_directory_without_runs_is_bad_input(tmp_path):
    cli = run_cli("baseline", "update", "--from", str(tmp_path), "--baseline", str(tmp_path / "b.json"))
    assert cli.code == 2
    assert not (tmp_path / "b.json").exists()


def test_baseline_update_keeps_reviewed_tolerances(nights, tmp_path):
    data = json.loads(nights.baseline.read_text())
    data["tolerances"]["min_dist_nm"] = 0.25
    path = tmp_path / "baseline.json"
    path.write_text(json.dumps(data))
    cli = run_cli("baseline", "update", "--from", str(nights.c), "--baseline", str(path))
    assert cli.code == 0
    assert "new failure" in cli.out                        # what is being accepted is printed
    updated = load_baseline(path)
    assert updated.tolerances.min_dist_nm == 0.25
    assert updated.entries["suite-simc/paper-c-fig24"].navigator == "track-keeping"


def test_nights_never_share_a_directory(nights):
    names = [p.name for p in nights.out_root.iterdir() if p.is_dir()]
    assert len(names) == len(set(names)) >= 3
    assert newest_night(nights.out_root) == nights.c


def test_bad_campaign_options_fail_before_anything_runs(nights, tmp_path):
    cli = run_cli("nightly", "--out", str(tmp_path / "n"), "--scenarios", str(nights.scenarios),
                  "--campaign-count", "3", "--workers", "0", "--baseline", str(nights.baseline))
    assert cli.code == 2 and "workers" in cli.err
    assert not (tmp_path / "n").exists()
