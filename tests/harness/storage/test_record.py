"""Recordings as a view of the stored runs (`mvff record`): re-simulated from the runs table,
byte-identical to the recordings a campaign writes, refused when the trajectory digest differs."""

from __future__ import annotations

import pytest

from harness.campaign import CampaignConfig, run_campaign
from harness.cli import main
from harness.storage import query
from harness.storage.runs import mcap_file

from recording_runs import change_the_code

CAMPAIGN = "ci-s3-n7"


@pytest.fixture(scope="module")
def stored(tmp_path_factory):
    """7 encounters (one of each kind), every run recorded in its batch, no steps kept."""
    out = tmp_path_factory.mktemp("record") / "c"
    run_campaign(CampaignConfig(count=7, seed=3, navigators=("mvff",), workers=1, out=out, mcap="all",
                                steps="none"))
    runs = query(out / "dataset", "SELECT run_id, steps_kept, trajectory_digest, "
                                  "(SELECT count(*) FROM steps) AS n_steps FROM runs ORDER BY run_id")
    return out, runs


def test_no_steps_kept_but_every_run_has_a_digest(stored):
    _, runs = stored
    assert len(runs) == 7 and not runs["steps_kept"].any() and int(runs["n_steps"][0]) == 0
    assert runs["trajectory_digest"].str.match(r"^t1:[0-9a-f]{32}$").all()
    assert runs["trajectory_digest"].is_unique


def test_a_resimulated_recording_is_byte_identical_to_the_campaigns(stored, capsys):
    out, runs = stored
    ids = list(runs["run_id"][:3])
    originals = {}
    for rid in ids:
        path = mcap_file(out, CAMPAIGN, rid)
        originals[rid] = path.read_bytes()
        path.unlink()
    assert main(["record", str(out), *sum((["--run-id", r] for r in ids), [])]) == 0
    for rid in ids:
        assert mcap_file(out, CAMPAIGN, rid).read_bytes() == originals[rid], rid
    # a recording on disk is kept and said so
    assert main(["record", str(out), "--where", f"run_id = '{ids[0]}'"]) == 0
    assert "on disk already" in capsys.readouterr().out


def test_a_changed_code_path_changes_the_digest_and_record_refuses(stored, monkeypatch, capsys):
    out, runs = stored
    change_the_code(monkeypatch)      # every run of the 7 avoids something
    rid = runs["run_id"].iloc[-1]
    path = mcap_file(out, CAMPAIGN, rid)
    path.unlink()
    assert main(["record", str(out), "--run-id", rid]) == 2
    err = capsys.readouterr().err
    assert f"run {rid}" in err and "trajectory_digest" in err and runs["trajectory_digest"].iloc[-1] in err
    assert not path.exists()
    monkeypatch.undo()
    assert main(["record", str(out), "--run-id", rid]) == 0 and path.is_file()


@pytest.mark.parametrize("argv, field", [
    (["--run-id", "no-such-run"], "--run-id"),
    ([], "--run-id/--where"),
    (["--where", "no_such_column"], "sql"),
])
def test_bad_selections_are_exit_2(stored, capsys, argv, field):
    out, _ = stored
    assert main(["record", str(out), *argv]) == 2
    assert field in capsys.readouterr().err
