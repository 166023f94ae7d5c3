"""Retention and compaction of nights (`mvff gc ROOT --keep-nights N`).

The newest N nights under a root are left as they are. Each older night is collected once:

- its runs table is kept whole (the report's trend reads the nights' manifests, and any later
  question about a run reads its runs row; a run is re-simulated from it with `mvff record`),
  compacted to one Parquet file per partition (campaign, encounter) instead of one per work
  unit and table;
- its steps and target_steps rows, and its MCAP recordings, are kept only for its failures (a
  run that failed any oracle) and its regressions (a new failure or a drift in its
  comparison.json), compacted likewise;
- night.json, comparison.json, junit.xml and the report are kept; `gc.json` records what was
  collected, and a night holding one is skipped (and said so) by later runs.

Rows keep their part_id, so the deduplicating views read a compacted night as before. A
compaction writes its file (atomically, under a hidden name) before it replaces the parts, under
a journal per partition (`gc.journal-<digest of its target>.json`) naming both: a gc killed in
between finishes on its next run by putting the file in place and deleting the replaced parts,
so no row is lost and none is left doubled once it has run. Do not read a night while it is
being collected.

The partitions are compacted by `workers` threads at once (pyarrow reads, encodes and compresses
without the GIL; the runs table's level-19 zstd is most of a night's compaction), and committed
table by table, steps before runs (`StagedCompaction`, which both gc and the nightly use).
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import pyarrow as pa
import pyarrow.compute as pc

from harness.atomic_files import replace_durably, write_json_atomic
from harness.nightly.manifest import list_nights
from harness.storage.parts import (COMPACT_RUNS_PAGE_BYTES, COMPACT_RUNS_ZSTD_LEVEL, COMPACT_ZSTD_LEVEL, list_parts,
                                   read_part, write_part)
from harness.storage.runs import dataset_dir
from harness.storage.schema import Table
from mvff.errors import InputError

GC_NAME = "gc.json"
JOURNAL_NAME = "gc.journal.json"        # the one journal of gc before compaction was threaded
JOURNAL_GLOB = "gc.journal*.json"
COMPACT_PREFIX = "compacted-"
STAGED_PREFIX = ".staged-"          # hidden: `list_parts` and the dataset views never read it


@dataclass(frozen=True)
class NightCollected:
    night_id: str
    skipped: bool                 # collected by an earlier gc: nothing done
    runs: int = 0
    runs_kept_with_steps: int = 0
    parts_before: int = 0
    parts_after: int = 0
    recordings_removed: int = 0
    bytes_before: int = 0
    bytes_after: int = 0


def collect(root: Path, keep_nights: int, workers: int = 1) -> list[NightCollected]:
    """Collect every night but the newest `keep_nights` (see the module), compacting with
    `workers` threads."""
    root = Path(root)
    if isinstance(keep_nights, bool) or not isinstance(keep_nights, int) or keep_nights < 0:
        raise InputError("mvff gc", "--keep-nights", "an integer >= 0", keep_nights)
    _check_workers(workers)
    if not root.is_dir():
        raise InputError(str(root), "dir", "a nightly output root (one directory per night)", "no such directory")
    nights = list_nights(root)
    bad = [n for n in nights if n.manifest is None]
    if bad:
        raise InputError(bad[0].path, "night.json", "a readable night manifest (gc keeps what it needs)", bad[0].problem)
    old = nights[:max(0, len(nights) - keep_nights)]
    return [_collect_night(Path(n.path), workers) for n in old]


def _kept_run_ids(night: Path) -> set[str]:
    from harness.storage.query import query

    root = dataset_dir(night)
    kept: set[str] = set()
    if (root / "runs").is_dir():
        kept |= set(query(root, "SELECT run_id FROM runs WHERE NOT coalesce(passed, false)")["run_id"])
    comparison = night / "comparison.json"
    if comparison.is_file():
        try:
            changes = json.loads(comparison.read_text(encoding="utf-8")).get("changes", [])
        except (OSError, json.JSONDecodeError) as exc:
            raise InputError(str(comparison), "<json>", "the night's comparison (its regressions are kept)",
                             str(exc)) from None
        kept |= {c["run_id"] for c in changes if c.get("kind") in ("new-failure", "drift") and c.get("run_id")}
    return kept


def _size(paths) -> int:
    return sum(p.stat().st_size for p in paths if p.is_file())


def _check_workers(workers: int) -> None:
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InputError("compaction", "workers", "an integer >= 1", workers)


def _collect_night(night: Path, workers: int = 1) -> NightCollected:
    if (night / GC_NAME).is_file():
        return NightCollected(night.name, skipped=True)
    _finish_journal(night)
    root = dataset_dir(night)
    kept = _kept_run_ids(night)
    before = [p for t in Table for p in list_parts(root / t.value)]
    bytes_before = _size(before) + _size((night / "mcap").rglob("*.mcap"))
    n_runs = StagedCompaction(night, workers, keep=kept).commit().runs
    removed = 0
    mcap = night / "mcap"
    if mcap.is_dir():
        for path in sorted(mcap.rglob("*.mcap")):
            if path.stem not in kept:
                path.unlink()
                removed += 1
    after = [p for t in Table for p in list_parts(root / t.value)]
    result = NightCollected(night.name, False, n_runs, len(kept), len(before), len(after), removed,
                            bytes_before, _size(after) + _size((night / "mcap").rglob("*.mcap")))
    write_json_atomic(night / GC_NAME, dict(result.__dict__))
    return result


@dataclass(frozen=True)
class NightCompacted:
    parts_before: int
    parts_after: int
    bytes_before: int
    bytes_after: int
    runs: int = 0             # rows of the runs table


@dataclass(frozen=True)
class _Staged:
    """One partition's compaction, written and not yet committed: `staged` (a hidden file beside
    the parts, invisible to readers; None when no row is kept) replaces `sources` at commit.
    Nothing to do (no sources, or one part and every row kept): target None."""

    sources: tuple[Path, ...]
    target: Path | None
    staged: Path | None
    rows: int


def _stage(night: Path, table_kind: Table, partition: Path, keep: set[str] | None) -> _Staged:
    """Write a partition's part files as one hidden file (rows of `keep` runs only, unless None)."""
    sources = [p for p in list_parts(partition) if p.parent == partition]
    if not sources:
        return _Staged((), None, None, 0)
    tables = [read_part(p) for p in sources]
    table = pa.concat_tables(tables, promote_options="default") if len(tables) > 1 else tables[0]
    if keep is not None:
        ids = table.column("run_id")
        if pa.types.is_dictionary(ids.type):
            ids = ids.cast(pa.string())
        table = table.filter(pc.is_in(ids, value_set=pa.array(sorted(keep), pa.string())))
    if len(sources) == 1 and keep is None:
        return _Staged((), None, None, table.num_rows)    # one part already: nothing to compact
    digest = hashlib.sha256("\n".join(p.name for p in sources).encode()).hexdigest()[:12]
    target = partition / f"{COMPACT_PREFIX}{digest}.parquet"
    staged = None
    if table.num_rows:
        staged = partition / f"{STAGED_PREFIX}{target.name}"
        staged.unlink(missing_ok=True)    # staged by a killed run and never committed
        if table_kind is Table.RUNS:
            write_part(staged, table, zstd_level=COMPACT_RUNS_ZSTD_LEVEL, data_page_bytes=COMPACT_RUNS_PAGE_BYTES)
        else:
            write_part(staged, table, zstd_level=COMPACT_ZSTD_LEVEL)
    return _Staged(tuple(sources), target, staged, table.num_rows)


def _commit(night: Path, staged: _Staged) -> int:
    """Replace the sources by the staged file under a journal (module doc). Returns the rows."""
    if staged.target is None:
        return staged.rows
    # One journal per compaction, named by its target's path (the same part names recur in the
    # partitions that one unit wrote).
    where = hashlib.sha256(str(staged.target.relative_to(night)).encode()).hexdigest()[:12]
    journal = night / f"gc.journal-{where}.json"
    write_json_atomic(journal, {"target": str(staged.target.relative_to(night)),
                                "staged": None if staged.staged is None else str(staged.staged.relative_to(night)),
                                "sources": [str(p.relative_to(night)) for p in staged.sources],
                                "empty": staged.staged is None})
    if staged.staged is not None:
        replace_durably(staged.staged, staged.target)   # over a target never committed, if one is there
    for p in staged.sources:
        if p != staged.target:
            p.unlink()
    journal.unlink()
    return staged.rows


def _partitions(night: Path, table: Table) -> list[Path]:
    return sorted({p.parent for p in list_parts(dataset_dir(night) / table.value)})


# Steps tables first, the runs table last, so that no steps part is ever left without the runs
# part of its unit (`RunDataset.remove_orphans` would take it for a killed writer's).
COMMIT_ORDER = (Table.STEPS, Table.TARGET_STEPS, Table.RUNS)


class StagedCompaction:
    """`compact_night` in two halves, so that a night's compaction runs beside other work: the
    constructor starts `workers` threads writing every partition's compacted file under a hidden
    name (readers see the night as it was, part files and all), and `commit` waits for them and
    puts each in place of its parts, table after table in `COMMIT_ORDER`. The nightly builds its
    report meanwhile. `cancel` waits and removes what was staged, committing nothing.
    keep: the runs whose steps and target_steps rows are kept (None: every row); the runs table
    is always kept whole."""

    def __init__(self, night: Path, workers: int = 1, keep: set[str] | None = None):
        _check_workers(workers)
        self.night = Path(night)
        _finish_journal(self.night)
        root = dataset_dir(self.night)
        before = [p for t in Table for p in list_parts(root / t.value)]
        self._before = (len(before), _size(before))
        self._pool = ThreadPoolExecutor(max_workers=workers)
        # The runs table, the dearest (level-19 zstd), first.
        jobs = [(t, part) for t in reversed(COMMIT_ORDER) for part in _partitions(self.night, t)]
        self._futures = [(t, self._pool.submit(_stage, self.night, t, part, None if t is Table.RUNS else keep))
                         for t, part in jobs]

    def _wait(self) -> list[tuple[Table, _Staged]]:
        self._pool.shutdown(wait=True)
        failed = next((f.exception() for _, f in self._futures if f.exception() is not None), None)
        if failed is not None:
            self._discard()
            raise failed
        return [(t, f.result()) for t, f in self._futures]

    def _discard(self) -> None:
        _remove_staged(self.night, [f.result().staged for _, f in self._futures
                                    if f.done() and not f.cancelled() and f.exception() is None
                                    and f.result().staged is not None])

    def commit(self) -> NightCompacted:
        staged = self._wait()
        runs = 0
        for table in COMMIT_ORDER:
            for t, s in staged:
                if t is table:
                    rows = _commit(self.night, s)
                    runs += rows if t is Table.RUNS else 0
        root = dataset_dir(self.night)
        after = [p for t in Table for p in list_parts(root / t.value)]
        return NightCompacted(self._before[0], len(after), self._before[1], _size(after), runs)

    def cancel(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)
        self._discard()


def compact_night(night: Path, workers: int = 1) -> NightCompacted:
    """Compact a finished night's tables in place, every row kept: one Parquet file per table and
    partition instead of one per work unit (the nightly calls it once everything is stored), by
    `workers` threads (`StagedCompaction`)."""
    return StagedCompaction(night, workers).commit()


def _finish_journal(night: Path) -> None:
    """Compactions killed after writing their file and before deleting their sources: delete
    them (every journal: one per compaction that was running, or gc's former single one); then
    the staged files no journal named, of compactions killed before their commit."""
    for journal in sorted(night.glob(JOURNAL_GLOB)):
        entry = json.loads(journal.read_text(encoding="utf-8"))
        staged = entry.get("staged")
        if staged and (night / staged).is_file():
            replace_durably(night / staged, night / entry["target"])
        if entry["empty"] or (night / entry["target"]).is_file():
            for source in entry["sources"]:
                if source != entry["target"]:
                    (night / source).unlink(missing_ok=True)
        journal.unlink()
    _remove_staged(night)


def _remove_staged(night: Path, staged: Iterable[Path] | None = None) -> None:
    """Delete staged files never committed: the given ones, or every one under the dataset."""
    if staged is None:
        root = dataset_dir(night)
        staged = sorted(root.rglob(f"{STAGED_PREFIX}*")) if root.is_dir() else []
    for path in staged:
        path.unlink(missing_ok=True)
