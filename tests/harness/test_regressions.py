"""harness.regressions: files, sidecar validation, the replay comparison, promotion."""

from __future__ import annotations

import json
import os

import pytest

from harness.encounters.construct import GenerationConfig, construct_target
from harness.encounters.situation import Encounter, encounter_to_scenario
from harness.encounters.types import EncounterType
from harness.pipeline import HarnessContext, evaluate_batch
from harness.regressions import (
    REGRESSIONS_ENV,
    compare_records,
    default_regressions_dir,
    load_regression,
    load_regressions,
    main,
    promote_failure,
    record_from_summary,
    regressions_dir,
    replay,
    sidecar_path,
    write_regression,
)
from mvff.errors import InputError
from mvff.scenario_io import load_scenario


@pytest.fixture(scope="module")
def ctx() -> HarnessContext:
    return HarnessContext.default()


@pytest.fixture(scope="module")
def collision_run(ctx):
    """A short head-on run without avoidance (track-keeping): it collides, so oracles fail."""
    target = construct_target(EncounterType.HEAD_ON, target_id="t1", own_north_nm=0.0, own_east_nm=0.0,
                              own_heading_deg=0.0, own_speed_kn=15.0, rel_course_deg=180.0,
                              speed_ratio=1.0, tcpa_min=20.0, dcpa_nm=0.0, config=GenerationConfig())
    enc = Encounter(0.0, 0.0, 0.0, 15.0, (target,))
    # 40 min: the goal (GOAL_SLACK_MIN, 15 min, short of the end) lies beyond the meeting point at 20 min.
    scenario = encounter_to_scenario(enc, navigator="track-keeping", duration_min=40.0, dt_min=0.5)
    result = evaluate_batch([scenario], ctx)
    return scenario, result


def _write(tmp_path, collision_run, ctx, test_name="t::x"):
    scenario, result = collision_run
    return write_regression(scenario, result.summary(0), tmp_path, test_name=test_name,
                            rule_base_hash=ctx.sim.rules.hash)


def test_write_then_load_round_trip(tmp_path, collision_run, ctx):
    scenario, result = collision_run
    path = _write(tmp_path, collision_run, ctx)
    assert path == tmp_path / f"{scenario.id}.toml"
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([path.name, sidecar_path(path).name])
    assert load_scenario(path) == scenario
    reg = load_regression(path)
    rec = reg.expected
    assert reg.scenario == scenario and rec.found_by == "t::x"
    assert rec.collision and not rec.passed and rec.navigator == "track-keeping"
    assert rec.min_distance_nm == result.summary(0)["min_distance_nm"]
    failing = {(o["name"], o["target"]) for o in result.summary(0)["oracles"] if not o["passed"]}
    assert {f.key for f in rec.failing_oracles} == {(n, t or "") for n, t in failing}
    assert ("no-collision", "t1") in {f.key for f in rec.failing_oracles}
    assert rec.rule_base_hash == ctx.sim.rules.hash and rec.scenario_hash == scenario.content_hash()
    assert [r.path for r in load_regressions(tmp_path)] == [path]


def test_write_rejects_a_summary_of_another_scenario(tmp_path, collision_run, ctx):
    scenario, result = collision_run
    other = scenario.model_copy(update={"id": "other"})
    with pytest.raises(InputError, match="scenario_id"):
        write_regression(other, result.summary(0), tmp_path, test_name="t", rule_base_hash="h")


def test_failed_write_leaves_no_file(tmp_path, collision_run, ctx, monkeypatch):
    def boom(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(InputError, match="disk full"):
        _write(tmp_path, collision_run, ctx)
    assert list(tmp_path.iterdir()) == []


def test_replay_matches_then_detects_divergence(tmp_path, collision_run, ctx):
    path = _write(tmp_path, collision_run, ctx)
    res = replay(path, ctx)
    assert res.matches and res.differences == () and res.notes == ()
    side = sidecar_path(path)
    data = json.loads(side.read_text())
    data["min_distance_nm"] += 1e-6
    data["failing_oracles"] = data["failing_oracles"][1:]
    side.write_text(json.dumps(data))
    res = replay(path, ctx)
    assert not res.matches
    assert any("min_distance_nm" in d for d in res.differences)
    assert any("failing oracles" in d for d in res.differences)


def test_compare_tolerance_and_notes(collision_run, ctx):
    scenario, result = collision_run
    rec = record_from_summary(scenario, result.summary(0), test_name="t", rule_base_hash="aaaa")
    assert compare_records(rec, rec) == ((), ())
    first = rec.failing_oracles[0]
    nudged = lambda dx: rec.model_copy(update={"failing_oracles": [
        first.model_copy(update={"actual": first.actual + dx}), *rec.failing_oracles[1:]]})
    assert compare_records(rec, nudged(1e-10))[0] == ()
    assert len(compare_records(rec, nudged(2e-9))[0]) == 1
    diffs, notes = compare_records(rec, rec.model_copy(update={"rule_base_hash": "bbbb", "mvff_version": "9"}))
    assert diffs == () and len(notes) == 2
    diffs, _ = compare_records(rec, rec.model_copy(update={"scenario_hash": "0" * 16}))
    assert "scenario content changed" in diffs[0]
    diffs, _ = compare_records(rec, rec.model_copy(update={"min_distance_nm": None}))
    assert "min_distance_nm" in diffs[0]


def test_promote_relabels_without_changing_the_outcome(tmp_path, collision_run, ctx):
    scenario, result = collision_run
    a, sa = promote_failure(scenario, tmp_path / "a", ctx, regression_id="reg-x", test_name="t")
    b, sb = promote_failure(scenario, tmp_path / "b", ctx, regression_id="reg-x", test_name="t",
                            alone=result)
    assert a.name == b.name == "reg-x.toml"
    assert sa == sb
    assert sidecar_path(a).read_text() == sidecar_path(b).read_text()
    assert a.read_text() == b.read_text()
    assert scenario.id in load_scenario(a).description
    assert replay(b, ctx).matches


@pytest.mark.parametrize("damage, field", [
    (lambda d: d.pop("collision"), "collision"),
    (lambda d: d.update(surprise=1), "surprise"),
    (lambda d: d.update(scenario_id="someone-else"), "scenario_id"),
])
def test_bad_sidecar_names_file_and_field(tmp_path, collision_run, ctx, damage, field):
    path = _write(tmp_path, collision_run, ctx)
    side = sidecar_path(path)
    data = json.loads(side.read_text())
    damage(data)
    side.write_text(json.dumps(data))
    with pytest.raises(InputError) as exc:
        load_regression(path)
    assert exc.value.field == field and str(side) in str(exc.value)


def test_half_promoted_folders_are_errors(tmp_path, collision_run, ctx):
    path = _write(tmp_path, collision_run, ctx)
    sidecar_path(path).unlink()
    with pytest.raises(InputError, match="sidecar"):
        load_regressions(tmp_path)
    path.unlink()
    (tmp_path / "orphan.expected.json").write_text("{}")
    with pytest.raises(InputError, match="no scenario file"):
        load_regressions(tmp_path)
    with pytest.raises(InputError):
        load_regressions(tmp_path / "missing")


def test_regressions_dir_from_environment(tmp_path):
    assert regressions_dir({}) == default_regressions_dir()
    assert regressions_dir({REGRESSIONS_ENV: "  "}) == default_regressions_dir()
    assert regressions_dir({REGRESSIONS_ENV: str(tmp_path)}) == tmp_path
    assert default_regressions_dir().parts[-2:] == ("scenarios", "regressions")


def test_command_line_exit_codes(tmp_path, collision_run, ctx, capsys):
    path = _write(tmp_path, collision_run, ctx)
    assert main(["replay", str(tmp_path)]) == 0
    side = sidecar_path(path)
    data = json.loads(side.read_text())
    data["collision"] = False
    side.write_text(json.dumps(data))
    assert main(["replay", str(path)]) == 1
    assert "DIVERGED" in capsys.readouterr().out
    assert main(["rerecord", str(path)]) == 0
    assert main(["replay", str(path)]) == 0
    assert main(["replay", str(tmp_path / "nothing.toml")]) == 2


def test_the_replay_finds_the_committed_regressions():
    """The replay (tests/harness/properties/test_regressions_replay.py) parametrizes over
    default_regressions_dir().glob("*.toml"): if that folder moved or emptied, it would collect
    nothing and pass. Pin it to the repository's folder, found independently of the package."""
    from pathlib import Path

    committed = Path(__file__).resolve().parents[2] / "scenarios" / "regressions"
    assert committed.is_dir(), f"{committed} is missing: moved? update harness.resources and this test"
    scenarios = sorted(committed.glob("*.toml"))
    assert scenarios, f"no regression scenarios in {committed}: the replay would collect zero tests"
    assert default_regressions_dir() == committed.resolve()
    assert sorted(default_regressions_dir().glob("*.toml")) == [p.resolve() for p in scenarios]
    # Each scenario has its expected record and no record is orphaned: a replay compares pairs.
    sidecars = sorted(committed.glob("*.expected.json"))
    assert [sidecar_path(p).name for p in scenarios] == [p.name for p in sidecars]
