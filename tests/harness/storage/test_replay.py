"""`mvff replay`: stored runs simulated again, refused when the digest differs, their oracle
results compared exactly with the stored ones, and their steps stored elsewhere on demand."""

from __future__ import annotations

import pytest

from harness.campaign import CampaignConfig, run_campaign
from harness.cli import main
from harness.storage import query
from harness.storage.replay import oracle_differences

from recording_runs import change_the_code


@pytest.fixture(scope="module")
def stored(tmp_path_factory):
    """5 encounters stored with no steps kept and no recordings."""
    out = tmp_path_factory.mktemp("replay") / "c"
    run_campaign(CampaignConfig(count=5, seed=4, navigators=("mvff",), workers=1, out=out, mcap="none",
                                steps="none"))
    runs = query(out / "dataset", "SELECT run_id, trajectory_digest FROM runs ORDER BY run_id")
    return out, runs


def test_stored_runs_replay_identically_and_their_steps_can_be_stored_elsewhere(stored, tmp_path, capsys):
    out, runs = stored
    ids = list(runs["run_id"][:2])
    assert main(["replay", str(out), *sum((["--run-id", r] for r in ids), []), "--out", str(tmp_path / "r")]) == 0
    printed = capsys.readouterr().out
    assert all(f"{r}: reproduced" in printed for r in ids), printed
    got = query(tmp_path / "r" / "dataset", "SELECT run_id, trajectory_digest, steps_kept, "
                "(SELECT count(DISTINCT run_id) FROM steps) AS with_steps FROM runs ORDER BY run_id")
    assert list(got["run_id"]) == ids and got["steps_kept"].all() and int(got["with_steps"][0]) == 2
    assert list(got["trajectory_digest"]) == list(runs["trajectory_digest"][:2])
    # the stored directory is not changed: still no steps there
    assert int(query(out / "dataset", "SELECT count(*) AS n FROM steps")["n"][0]) == 0


def test_a_changed_code_path_is_refused(stored, monkeypatch, capsys):
    out, runs = stored
    change_the_code(monkeypatch)
    rid = runs["run_id"].iloc[-1]
    assert main(["replay", str(out), "--run-id", rid]) == 2
    err = capsys.readouterr().err
    assert f"run {rid}" in err and "trajectory_digest" in err


def test_changed_oracle_results_are_a_divergence_exit_1(stored, monkeypatch, capsys):
    """The same trajectory judged differently (an oracle's code changed, not its profile)."""
    import harness.storage.replay as replay

    out, runs = stored
    real = replay.oracles_json

    def shifted(results):
        text = real(results)
        return text.replace('"passed": true', '"passed": false', 1)

    monkeypatch.setattr(replay, "oracles_json", shifted)
    rid = runs["run_id"].iloc[0]
    assert main(["replay", str(out), "--run-id", rid]) == 1
    printed = capsys.readouterr().out
    assert f"{rid}: DIVERGED" in printed and "passed stored True, now False" in printed


def test_oracle_differences_name_the_result_and_field():
    a = [{"name": "no-collision", "target": "t1", "margin": 0.5, "passed": True, "scenario_id": "s"}]
    b = [{"name": "no-collision", "target": "t1", "margin": 0.25, "passed": True},
         {"name": "action-early", "target": "t1", "margin": 1.0, "passed": True}]
    assert oracle_differences(a, a[:]) == []
    assert oracle_differences(a, b) == ["action-early (target t1): given now, not stored",
                                        "no-collision (target t1): margin stored 0.5, now 0.25"]


def test_out_must_be_another_directory(stored, capsys):
    out, runs = stored
    assert main(["replay", str(out), "--run-id", runs["run_id"].iloc[0], "--out", str(out)]) == 2
    assert "--out" in capsys.readouterr().err
