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
compaction writes its file (atomically) before deleting the parts it replaces, under a journal
(`gc.journal.json`) naming both: a gc killed in between finishes on its next run by deleting the
replaced parts, so no row is lost and none is left doubled once it has run. Do not read a night
while it is being collected.

The partitions of one table are compacted by `workers` threads at once (pyarrow reads, encodes
and compresses without the GIL; the runs table's level-19 zstd is most of a night's compaction),
each under its own journal (`gc.journal-<digest of its target>.json`); the tables still go one after another,
steps before runs.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import pyarrow as pa
import pyarrow.compute as pc

from harness.atomic_files import write_json_atomic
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


def _compact_table(night: Path, table: Table, keep: set[str] | None, workers: int) -> int:
    """Compact every partition of one table, `workers` at a time. Returns the rows written."""
    partitions = sorted({p.parent for p in list_parts(dataset_dir(night) / table.value)})
    if workers <= 1 or len(partitions) <= 1:
        return sum(_compact(night, table, partition, keep) for partition in partitions)
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(max_workers=min(workers, len(partitions))) as pool:
        return sum(pool.map(lambda partition: _compact(night, table, partition, keep), partitions))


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
    n_runs = 0
    for table in Table:
        rows = _compact_table(night, table, None if table is Table.RUNS else kept, workers)
        if table is Table.RUNS:
            n_runs += rows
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


def compact_night(night: Path, workers: int = 1) -> NightCompacted:
    """Compact a finished night's tables in place, every row kept: one Parquet file per table and
    partition instead of one per work unit (the nightly calls it once everything is stored), the
    partitions of a table `workers` at a time. Steps tables first, the runs table last, so that
    no steps part is ever left without the runs part of its unit (`RunDataset.remove_orphans`
    would take it for a killed writer's)."""
    _check_workers(workers)
    night = Path(night)
    _finish_journal(night)
    root = dataset_dir(night)
    before = [p for t in Table for p in list_parts(root / t.value)]
    bytes_before = _size(before)
    for table in (Table.STEPS, Table.TARGET_STEPS, Table.RUNS):
        _compact_table(night, table, None, workers)
    after = [p for t in Table for p in list_parts(root / t.value)]
    return NightCompacted(len(before), len(after), bytes_before, _size(after))


def _compact(night: Path, table_kind: Table, partition: Path, keep: set[str] | None) -> int:
    """Replace a partition's part files by one (rows of `keep` runs only, unless None). Returns
    the rows written."""
    sources = [p for p in list_parts(partition) if p.parent == partition]
    if not sources:
        return 0
    tables = [read_part(p) for p in sources]
    table = pa.concat_tables(tables, promote_options="default") if len(tables) > 1 else tables[0]
    if keep is not None:
        ids = table.column("run_id")
        if pa.types.is_dictionary(ids.type):
            ids = ids.cast(pa.string())
        table = table.filter(pc.is_in(ids, value_set=pa.array(sorted(keep), pa.string())))
    if len(sources) == 1 and keep is None:
        return table.num_rows          # one part already: nothing to compact
    digest = hashlib.sha256("\n".join(p.name for p in sources).encode()).hexdigest()[:12]
    target = partition / f"{COMPACT_PREFIX}{digest}.parquet"
    # One journal per compaction running at once, named by its target's path (the same part
    # names recur in the partitions that one unit wrote).
    where = hashlib.sha256(str(target.relative_to(night)).encode()).hexdigest()[:12]
    journal = night / f"gc.journal-{where}.json"
    write_json_atomic(journal, {"target": str(target.relative_to(night)),
                                            "sources": [str(p.relative_to(night)) for p in sources],
                                            "empty": table.num_rows == 0})
    if table.num_rows:
        if target.exists():
            target.unlink()       # a compaction of these same sources, never committed (no journal end)
        if table_kind is Table.RUNS:
            write_part(target, table, zstd_level=COMPACT_RUNS_ZSTD_LEVEL, data_page_bytes=COMPACT_RUNS_PAGE_BYTES)
        else:
            write_part(target, table, zstd_level=COMPACT_ZSTD_LEVEL)
    for p in sources:
        if p != target:
            p.unlink()
    journal.unlink()
    return table.num_rows


def _finish_journal(night: Path) -> None:
    """Compactions killed after writing their file and before deleting their sources: delete
    them (every journal: one per compaction that was running, or gc's former single one)."""
    for journal in sorted(night.glob(JOURNAL_GLOB)):
        entry = json.loads(journal.read_text(encoding="utf-8"))
        if entry["empty"] or (night / entry["target"]).is_file():
            for source in entry["sources"]:
                if source != entry["target"]:
                    (night / source).unlink(missing_ok=True)
        journal.unlink()
