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


def test_the_runs_to_label_are_those_of_the_whole_table_filtered_in_its_order(tmp_path, capsys):
    """stored_runs_to_label reads only the rows and columns it needs; the runs (and so the sample)
    are those the whole table, filtered row by row in its order, gives."""
    import json
    from types import SimpleNamespace

    from harness.storage.runs import navigator_of, stored_runs_table
    from harness.witness.label import sample_failures
    from harness.witness.store import stored_runs_to_label

    out = tmp_path / "two"
    for seed in ("0", "1"):
        assert cli_main(["campaign", "--count", "6", "--seed", seed, "--navigator", "track-keeping", "--navigator",
                         "mvff", "--workers", "1", "--mcap", "none", "--steps", "none", "--witness", "none",
                         "--out", str(out)]) == 1
    capsys.readouterr()
    whole = stored_runs_table(out).to_dict("records")
    assert len({r["campaign"] for r in whole}) == 2 and any(r["passed"] for r in whole)

    def expected(mode, campaign, sample):
        rows = [r for r in whole if (campaign is None or r["campaign"] == campaign)
                and (mode == "all" or not r["passed"]) and json.loads(r["scenario_json"]).get("view_of") is None]
        return [e.run_id for e in sample_failures(
            [SimpleNamespace(campaign=r["campaign"], navigator=navigator_of(r), run_id=r["run_id"]) for r in rows],
            sample)]

    for mode, campaign, sample in (("failures", None, None), ("all", None, None), ("failures", "ci-s1-n6", None),
                                   ("all", None, 2), ("failures", "absent", None)):
        got = stored_runs_to_label(out, mode, campaign, sample)
        assert [r.run_id for r, _, _ in got] == expected(mode, campaign, sample), (mode, campaign, sample)
        assert all(prof.startswith("default@") and r.navigator in ("mvff", "track-keeping") for r, _, prof in got)

    empty = tmp_path / "empty"
    (empty / "dataset" / "runs").mkdir(parents=True)
    assert stored_runs_to_label(empty, "failures") == []
