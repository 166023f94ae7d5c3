"""Labels of stored runs: written beside the runs, read as columns of the runs view, and a rerun
skips what is labelled."""

from __future__ import annotations

from pathlib import Path

from harness.cli import main as cli_main
from harness.storage.runs import load_stored_runs
from harness.witness.store import label_stored

EXAMPLE = Path(__file__).resolve().parents[3] / "examples" / "witness" / "head-on-avoidable.toml"


def test_stored_failed_run_is_labelled_and_replay_file_passes(tmp_path, capsys):
    out = tmp_path / "run"
    # track keeping never gives way: the run fails, and the encounter has a witness.
    assert cli_main(["run", str(EXAMPLE), "--navigator", "track-keeping", "--out", str(out), "--mcap", "none"]) == 1
    labels, skipped = label_stored(out)
    assert len(labels) == 1 and skipped == 0 and labels[0].witness.found
    runs = load_stored_runs(out).runs
    assert list(runs["witness_label"]) == ["avoidable"]
    replay = out / runs["witness_replay"].iloc[0]
    assert replay.is_file()
    assert cli_main(["run", str(replay)]) == 0
    again, skipped = label_stored(out)
    assert again == [] and skipped == 1
    capsys.readouterr()


def test_junit_and_report_show_the_label_spec_and_replay_command(tmp_path):
    from harness.nightly.junit import witness_lines
    from harness.report.build import _witness_html

    avoidable = {"witness_label": "avoidable", "witness_spec": 'manoeuvre {"kind":"alter"}',
                 "witness_replay": "witness/c/s.toml", "witness_failed_oracles": ""}
    unavoidable = {"witness_label": "unavoidable", "witness_spec": 'manoeuvre {"kind":"hold"}',
                   "witness_replay": "witness/c/t.toml", "witness_failed_oracles": "action-early"}
    assert witness_lines({"witness_label": None}) == [] and _witness_html({}, tmp_path) == ""
    (line,) = witness_lines(avoidable)
    assert "avoidable" in line and '"kind":"alter"' in line and "mvff run <night>/witness/c/s.toml" in line
    (line,) = witness_lines(unavoidable)
    assert "unavoidable" in line and "fails action-early" in line
    html = _witness_html(avoidable, tmp_path)
    assert "<b>avoidable</b>" in html and f"mvff run {tmp_path / 'witness/c/s.toml'}" in html


def test_witness_command_refuses_a_worker_count_below_one(capsys):
    assert cli_main(["witness", str(EXAMPLE), "--workers", "0"]) == 2
    assert "--workers" in capsys.readouterr().err
