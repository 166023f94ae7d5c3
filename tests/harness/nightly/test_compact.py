"""A finished night's tables compacted in place (harness.nightly.gc.compact_night, which the
nightly calls once everything is stored): the same rows, one file per table and partition, and a
campaign run again into the compacted directory finds every run stored."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from harness.campaign import CampaignConfig, run_campaign
from harness.campaign.runner import DATASET_DIR
from harness.encounters import GenerationConfig
from harness.nightly.gc import compact_night
from harness.storage import query
from harness.storage.parts import list_parts

SHORT = GenerationConfig(min_range_nm=2.0, tcpa_min=(6.0, 8.0), max_tcpa_min=30.0)
# Two kinds in units of 2 encounters: 3 units, so each partition holds a part per unit.
CONFIG = dict(count=6, navigators=("mvff",), batch_size=2, generation=SHORT, kinds=("head-on", "crossing-give-way"),
              mcap="none", steps="all")
TABLES = ("runs", "steps", "target_steps")
ORDER = {"runs": "run_id", "steps": "run_id, step", "target_steps": "run_id, target_id, step"}


def _rows(root) -> dict[str, pd.DataFrame]:
    out = {}
    for table in TABLES:
        df = query(root, f"SELECT * FROM {table} ORDER BY {ORDER[table]}")
        out[table] = df.astype({c: str for c in df.columns if isinstance(df[c].dtype, pd.CategoricalDtype)})
    return out


@pytest.fixture()
def night(tmp_path):
    run_campaign(CampaignConfig(**CONFIG, workers=1, out=tmp_path))
    return tmp_path


def test_compaction_keeps_every_row_in_one_file_per_partition(night):
    root = night / DATASET_DIR
    before = _rows(root)
    parts_before = {t: list_parts(root / t) for t in TABLES}
    assert all(len(p) > len({x.parent for x in p}) for p in parts_before.values())   # several per partition

    done = compact_night(night)

    assert done.parts_before == sum(map(len, parts_before.values())) > done.parts_after
    for table in TABLES:
        parts = list_parts(root / table)
        assert len(parts) == len({p.parent for p in parts}) == len({p.parent for p in parts_before[table]})
        pd.testing.assert_frame_equal(_rows(root)[table], before[table])
    assert done.bytes_after < done.bytes_before
    again = compact_night(night)                 # one file per partition already: nothing to do
    assert again.parts_before == again.parts_after == done.parts_after


def test_a_campaign_run_again_into_a_compacted_night_finds_its_runs(night):
    compact_night(night)
    again = run_campaign(CampaignConfig(**CONFIG, workers=1, out=night))
    assert again.units_run == 0 and again.units_from_store == 3 and again.runs_written == 0
    stored = query(night / DATASET_DIR, "SELECT run_id FROM runs_all")["run_id"]
    assert stored.is_unique and len(stored) == 6


def _files(root) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*.parquet"))}


def test_compaction_by_two_threads_writes_the_files_one_writes(night, tmp_path_factory):
    import shutil

    other = tmp_path_factory.mktemp("threads") / "night"
    shutil.copytree(night, other)
    compact_night(night, workers=1)
    compact_night(other, workers=2)
    one, two = _files(night / DATASET_DIR), _files(other / DATASET_DIR)
    assert one == two and any(name.rsplit("/", 1)[-1].startswith("compacted-") for name in one)


def _raw_rows(root) -> dict[str, int]:
    import pyarrow.parquet as pq

    return {t: sum(pq.read_metadata(p).num_rows for p in list_parts(root / t)) for t in TABLES}


def test_compactions_killed_before_deleting_their_sources_are_finished_by_the_next(night, monkeypatch):
    import pathlib

    root = night / DATASET_DIR
    rows_before, frames_before = _raw_rows(root), _rows(root)
    real_unlink = pathlib.Path.unlink

    def killed(self, *args, **kwargs):
        if self.suffix == ".parquet" and not self.name.startswith(("compacted-", ".staged-")):
            raise KeyboardInterrupt("killed between writing the compacted file and deleting its sources")
        return real_unlink(self, *args, **kwargs)

    monkeypatch.setattr(pathlib.Path, "unlink", killed)
    with pytest.raises(KeyboardInterrupt):
        compact_night(night, workers=2)
    monkeypatch.setattr(pathlib.Path, "unlink", real_unlink)
    journals = sorted(night.glob("gc.journal*.json"))
    assert journals                                      # the killed compactions' own
    assert _raw_rows(root)["steps"] > rows_before["steps"]   # compacted files beside their sources

    compact_night(night, workers=2)

    assert not list(night.glob("gc.journal*.json"))
    assert _raw_rows(root) == rows_before
    for table in TABLES:
        pd.testing.assert_frame_equal(_rows(root)[table], frames_before[table])


def test_compaction_workers_must_be_a_positive_integer(night):
    from mvff.errors import InputError

    for bad in (0, -1, 1.5, True):
        with pytest.raises(InputError, match="workers"):
            compact_night(night, workers=bad)


def test_a_staged_compaction_leaves_the_night_as_it_was_until_committed(night):
    from harness.nightly.gc import StagedCompaction

    root = night / DATASET_DIR
    parts_before, frames_before = {t: list_parts(root / t) for t in TABLES}, _rows(root)
    staged = StagedCompaction(night, workers=2)
    for f in staged._futures:
        f[1].result()                                     # every file staged, none committed
    assert {t: list_parts(root / t) for t in TABLES} == parts_before
    assert list(root.rglob(".staged-*.parquet"))
    for table in TABLES:
        pd.testing.assert_frame_equal(_rows(root)[table], frames_before[table])
    done = staged.commit()
    assert done.parts_after < done.parts_before and not list(root.rglob(".staged-*"))
    for table in TABLES:
        pd.testing.assert_frame_equal(_rows(root)[table], frames_before[table])


def test_a_cancelled_compaction_commits_nothing_and_leaves_no_staged_file(night):
    from harness.nightly.gc import StagedCompaction

    root = night / DATASET_DIR
    parts_before = {t: list_parts(root / t) for t in TABLES}
    StagedCompaction(night, workers=2).cancel()
    assert {t: list_parts(root / t) for t in TABLES} == parts_before
    assert not list(root.rglob(".staged-*")) and not list(night.glob("gc.journal*.json"))


def test_a_commit_killed_before_its_rename_is_finished_by_the_next_compaction(night, monkeypatch):
    import os

    root = night / DATASET_DIR
    rows_before, frames_before = _raw_rows(root), _rows(root)
    real_replace = os.replace

    def killed(src, dst):
        if Path(src).name.startswith(".staged-"):
            raise KeyboardInterrupt("killed between the journal and the rename")
        return real_replace(src, dst)

    monkeypatch.setattr(os, "replace", killed)
    with pytest.raises(KeyboardInterrupt):
        compact_night(night, workers=2)
    monkeypatch.undo()
    (journal,) = night.glob("gc.journal*.json")           # the first commit's, its staged file kept
    assert list(root.rglob(".staged-*.parquet")) and _raw_rows(root) == rows_before

    compact_night(night)

    assert not list(night.glob("gc.journal*.json")) and not list(root.rglob(".staged-*"))
    assert _raw_rows(root) == rows_before
    for table in TABLES:
        pd.testing.assert_frame_equal(_rows(root)[table], frames_before[table])


def test_staged_files_of_a_compaction_killed_before_its_commit_are_removed_by_the_next(night):
    from harness.nightly.gc import StagedCompaction

    root = night / DATASET_DIR
    rows_before = _raw_rows(root)
    staged = StagedCompaction(night, workers=2)
    for _, future in staged._futures:
        future.result()
    staged._pool.shutdown()                                # killed here: never committed nor cancelled
    assert list(root.rglob(".staged-*.parquet"))
    compact_night(night)
    assert not list(root.rglob(".staged-*")) and _raw_rows(root) == rows_before
