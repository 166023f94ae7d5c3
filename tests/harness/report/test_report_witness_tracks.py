"""The witness tracks of one report are simulated in batches that share a time step: witnesses of
different suites (dt_min 0.1 and 0.2 min) are drawn together (the installed nightly's report
crashed with exit 3 on them)."""

from __future__ import annotations

import shutil
from pathlib import Path

from harness.report.explore import _witness_tracks

ROOT = Path(__file__).resolve().parents[3]
FILES = (ROOT / "scenarios" / "validity" / "sbmpc-crossing-give-way-detour.toml",
         ROOT / "scenarios" / "regressions" / "prop-mvff-crossing-give-way-action-early.toml")


def test_witnesses_of_two_time_steps_are_all_drawn(tmp_path):
    rows = []
    for f in FILES:
        shutil.copy(f, tmp_path / f.name)
        rows.append({"witness_replay": f.name, "rule_base": None})
    assert len({line for f in FILES for line in f.read_text().splitlines() if line.startswith("dt_min")}) == 2
    tracks, problems = _witness_tracks(tmp_path, rows)
    assert problems == {}
    assert set(tracks) == {f.name for f in FILES}
    assert all(t.t_min.size > 10 for t in tracks.values())
