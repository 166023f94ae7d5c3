"""`mvff gc ROOT --keep-nights N` on the session's three nights (A, B unchanged, C a regression)."""

from __future__ import annotations

import json
import shutil

import pytest
from nightly_helpers import run_cli

from harness.nightly.manifest import list_nights
from harness.storage import query
from harness.storage.parts import list_parts

pytestmark = pytest.mark.slow  # slow tier: several nights of campaigns


def _files(night):
    return {p.relative_to(night): p.read_bytes() for p in sorted(night.rglob("*")) if p.is_file()}


def _stored(night):
    root = night / "dataset"
    runs = query(root, "SELECT * EXCLUDE (part_id) FROM runs ORDER BY campaign, run_id")
    steps = query(root, "SELECT run_id, count(*) AS n FROM steps GROUP BY run_id ORDER BY run_id")
    return runs, dict(zip(steps["run_id"], steps["n"]))


@pytest.fixture()
def root(nights, tmp_path):
    copy = tmp_path / "nights"
    shutil.copytree(nights.out_root, copy)
    return copy


def test_gc_keeps_the_newest_nights_and_the_failures_of_the_others(root, nights):
    night_ids = [n.night_id for n in list_nights(root)]
    assert len(night_ids) == 3
    newest = root / night_ids[-1]
    untouched = _files(newest)
    before = {i: _stored(root / i) for i in night_ids}
    mcaps = {i: sorted(p.stem for p in (root / i / "mcap").rglob("*.mcap")) for i in night_ids}

    cli = run_cli("gc", str(root), "--keep-nights", "1")
    assert cli.code == 0, cli.err
    assert _files(newest) == untouched and not (newest / "gc.json").exists()
    for night_id in night_ids[:-1]:
        night = root / night_id
        runs, steps = _stored(night)
        runs_before, steps_before = before[night_id]
        # the runs table is whole (the trend and any later record read it) ...
        assert runs.equals(runs_before)
        # ... the steps and recordings are those of the failed runs, unchanged
        failed = set(runs_before.loc[~runs_before["passed"].astype(bool), "run_id"])
        assert steps == {r: n for r, n in steps_before.items() if r in failed}
        assert sorted(p.stem for p in (night / "mcap").rglob("*.mcap")) == [m for m in mcaps[night_id] if m in failed]
        # ... in one Parquet file per table and partition
        for table in ("runs", "steps", "target_steps"):
            parts = list_parts(night / "dataset" / table)
            assert len(parts) == len({p.parent for p in parts})
        record = json.loads((night / "gc.json").read_text())
        assert record["runs"] == len(runs) and record["bytes_after"] <= record["bytes_before"]
        assert night_id in cli.err
    assert [n.manifest is not None for n in list_nights(root)] == [True] * 3

    again = run_cli("gc", str(root), "--keep-nights", "1")
    assert again.code == 0 and again.err.count("skipped") == 2


def test_gc_keeps_a_regressions_steps(root):
    night_ids = [n.night_id for n in list_nights(root)]
    regressed = root / night_ids[-1]        # C: track keeping against MVFF's baseline
    changes = json.loads((regressed / "comparison.json").read_text())["changes"]
    new_failures = {c["run_id"] for c in changes if c["kind"] == "new-failure"}
    assert new_failures
    _, steps_before = _stored(regressed)
    assert run_cli("gc", str(root), "--keep-nights", "0").code == 0
    _, steps = _stored(regressed)
    assert new_failures <= set(steps) and all(steps[r] == steps_before[r] for r in new_failures)


@pytest.mark.parametrize("argv", [["--keep-nights", "-1"], []])
def test_bad_gc_arguments(root, argv):
    cli = run_cli("gc", str(root), *argv) if argv else None
    if cli is not None:
        assert cli.code == 2 and "--keep-nights" in cli.err
    with pytest.raises(SystemExit):
        run_cli("gc", str(root))       # --keep-nights is required: argparse usage error (exit 2)
    assert run_cli("gc", str(root / "missing"), "--keep-nights", "1").code == 2
    workers = run_cli("gc", str(root), "--keep-nights", "1", "--workers", "0")
    assert workers.code == 2 and "--workers" in workers.err
