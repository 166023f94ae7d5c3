"""Storage of runs for dashboards: a Hive-partitioned Parquet dataset, DuckDB queries over it,
and per-run MCAP recordings for Foxglove / Lichtblick. See README.md beside this file."""

from harness.storage.cpa import cpa, cpa_from_states
from harness.storage.dataset import BatchWritten, RunDataset
from harness.storage.query import (
    EXAMPLE_QUERIES,
    PASS_RATE_BY_ENCOUNTER_AND_ORACLE,
    WORST_RUNS_BY_MIN_DISTANCE,
    connect,
    query,
)
from harness.storage.schema import ColumnType, RunColumns, Table

__all__ = [
    "BatchWritten",
    "ColumnType",
    "EXAMPLE_QUERIES",
    "PASS_RATE_BY_ENCOUNTER_AND_ORACLE",
    "RunColumns",
    "RunDataset",
    "Table",
    "WORST_RUNS_BY_MIN_DISTANCE",
    "connect",
    "cpa",
    "cpa_from_states",
    "query",
]
