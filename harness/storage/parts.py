"""Part files on disk: atomic writes, listing that skips temporaries, reads that name the file.

A part file is written by `harness.atomic_files` (hidden temporary name in its final directory,
fsync, os.replace), so a reader sees either the whole file or nothing. Readers list only "*.parquet" names that start with neither '.' nor '_' (the same
rule pyarrow's datasets use), so temporaries and foreign bookkeeping files are never read.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Iterator

import pyarrow as pa
import pyarrow.parquet as pq

from mvff.errors import InputError
from harness.atomic_files import atomic_write
from harness.storage.schema import categorical_columns, float_columns

PART_SUFFIX = ".parquet"
# zstd level 3 is the library default: the REFERENCE.md section 6 sizes were measured with it.
ZSTD_LEVEL = 3
# A compaction writes each file once, for keeps. On a 10,000-encounter night's tables (13.8 MB
# at level 9 in 1.6 CPU s): level 15 13.3 MB in 5.4 s, level 19 12.7 MB in 26.6 s.
COMPACT_ZSTD_LEVEL = 15
# The runs table is mostly JSON text (oracles_json, targets_json, scenario_json), which level 19
# and one page per column chunk compress further; the steps tables' floats gain nothing. On an
# SB-MPC night's runs table (10,057 runs): level 15 6.44 MB in 2.9 CPU s, level 15 with 32 MiB
# pages 6.38 MB, level 19 with them 5.90 MB in 25.7 s, once a night (brotli 11: 5.74 MB in 74 s).
COMPACT_RUNS_ZSTD_LEVEL = 19
COMPACT_RUNS_PAGE_BYTES = 32 << 20


def is_visible(name: str) -> bool:
    return not name.startswith((".", "_"))


def list_parts(table_dir: Path) -> list[Path]:
    """Every committed part file under a table directory, in a stable order."""
    if not table_dir.is_dir():
        return []
    found: list[Path] = []
    for dirpath, dirnames, filenames in os.walk(table_dir):
        dirnames[:] = sorted(d for d in dirnames if is_visible(d))
        found.extend(Path(dirpath) / f for f in sorted(filenames) if is_visible(f) and f.endswith(PART_SUFFIX))
    return found


def write_part(path: Path, table: pa.Table, *, zstd_level: int = ZSTD_LEVEL,
               data_page_bytes: int | None = None) -> None:
    """Write one part: zstd, dictionary encoding only on categorical columns, BYTE_STREAM_SPLIT
    on floats, page checksums so corruption is detected on read; data_page_bytes: the page size
    (None: pyarrow's 1 MiB)."""
    schema = table.schema

    def write(fh) -> None:
        pq.write_table(
            table,
            fh,
            compression="zstd",
            compression_level=zstd_level,
            use_dictionary=categorical_columns(schema),
            column_encoding={name: "BYTE_STREAM_SPLIT" for name in float_columns(schema)},
            write_page_checksum=True,
            write_statistics=True,
            **({} if data_page_bytes is None else {"data_page_size": data_page_bytes}),
        )

    if path.exists():
        # Part names carry a random writer token; a clash means a caller reused a token.
        raise InputError(str(path), "<file>", "a new part name (part files are never overwritten)", "an existing file")
    atomic_write(path, write)


def corrupt(path: Path, exc: BaseException) -> InputError:
    return InputError(str(path), "<file>", "a complete, readable Parquet part file", f"{type(exc).__name__}: {exc}")


def read_part(path: Path, columns: list[str] | None = None) -> pa.Table:
    """Read a part file, raising InputError naming it when it is truncated or corrupted."""
    try:
        # One file, read as one: pq.read_table builds a dataset around it first, 2.5x the CPU
        # for a unit's check of the run ids committed already (2.9 against 1.2 ms a runs part),
        # for the same table.
        with pq.ParquetFile(path, page_checksum_verification=True) as part:
            missing = [] if columns is None else [c for c in columns if c not in part.schema_arrow.names]
            if missing:     # (ParquetFile.read leaves them out; pq.read_table raised)
                raise ValueError(f"no column(s) {missing} in the file")
            return part.read(columns=columns)
    except (OSError, pa.ArrowException, ValueError) as exc:
        raise corrupt(path, exc) from None


def check_parts(paths: list[Path], *, full: bool = False) -> Iterator[InputError]:
    """Yield an InputError for every unreadable part (footer only unless full=True)."""
    for path in paths:
        try:
            if full:
                pq.read_table(path, page_checksum_verification=True)
            else:
                pq.read_metadata(path)
        except (OSError, pa.ArrowException, ValueError) as exc:
            yield corrupt(path, exc)
