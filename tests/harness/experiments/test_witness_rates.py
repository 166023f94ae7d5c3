"""The witness-rate experiment: chunks stored as measured, a rerun skips them, the table counts
every encounter once and says when chunks are missing."""

from __future__ import annotations

import json

from harness.encounters.situation import GENERATOR_VERSION
from harness.experiments.witness_rates import main


def test_measure_resumes_and_the_table_counts_each_encounter_once(tmp_path, capsys):
    state = tmp_path / "state"
    args = ["--profile", "ci", "--count", "7", "--chunk", "4"]
    assert main(["measure", str(state), *args, "--part", "0/2"]) == 0
    assert main(["table", str(state), *args]) == 2                     # the second chunk is missing
    assert "**1 chunks of 4 encounters not measured.**" in capsys.readouterr().out
    assert main(["measure", str(state), *args]) == 0
    assert "skipped 1 chunks already measured" in capsys.readouterr().err
    docs = [json.loads(p.read_text()) for p in sorted(state.glob("*.json"))]
    assert [d["generator_version"] for d in docs] == [GENERATOR_VERSION] * 2
    assert sorted(r["index"] for d in docs for r in d["rows"]) == list(range(7))
    assert main(["table", str(state), *args]) == 0
    out = capsys.readouterr().out
    assert "| **all** | 7 |" in out and f"generator version {GENERATOR_VERSION}" in out


def test_a_chunk_of_another_generator_version_is_refused(tmp_path, capsys):
    state = tmp_path / "state"
    state.mkdir()
    (state / "ci-s0-n7-00000.json").write_text(json.dumps({"generator_version": 1, "rows": [], "cpu_s": 0.0}))
    assert main(["table", str(state), "--profile", "ci", "--count", "7", "--chunk", "7"]) == 2
    assert "generator_version" in capsys.readouterr().err
