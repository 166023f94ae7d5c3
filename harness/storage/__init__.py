"""Storage of runs for dashboards: a Hive-partitioned Parquet dataset, DuckDB queries over it,
and per-run MCAP recordings for Foxglove / Lichtblick. See README.md beside this file.

Writing judged batches (Parquet for every run, MCAP for a selection) is
`harness.storage.store` (`store_batch`, `McapSelection`), imported from there: it sits on the
pipeline's results. Reading stored runs back, for the nightly, the baseline and the report, is
`harness.storage.runs` (`load_stored_runs`) and `harness.storage.restore` (trajectories).

The MCAP functions import the foxglove-sdk and mcap-protobuf-support only when called.
"""

from harness.storage.dataset import BatchWritten, RunDataset
from harness.storage.layout import foxglove_layout, layout_json, write_foxglove_layout
from harness.storage.mcap_reader import McapRun, read_run_mcap
from harness.storage.mcap_writer import METRICS_JSON_SCHEMA, McapOptions, RunToRecord, write_run_mcap, write_run_mcaps
from harness.storage.query import (
    EXAMPLE_QUERIES,
    PASS_RATE_BY_ENCOUNTER_AND_ORACLE,
    WORST_RUNS_BY_MIN_DISTANCE,
    connect,
    query,
)
from harness.storage.restore import RestoredBatch, restore_trajectories
from harness.storage.runs import StoredRuns, load_stored_runs, navigator_of
from harness.storage.schema import ColumnType, RunColumns, Table
from harness.storage import topics

__all__ = [
    "BatchWritten",
    "ColumnType",
    "EXAMPLE_QUERIES",
    "METRICS_JSON_SCHEMA",
    "McapOptions",
    "McapRun",
    "PASS_RATE_BY_ENCOUNTER_AND_ORACLE",
    "RestoredBatch",
    "RunColumns",
    "RunDataset",
    "RunToRecord",
    "StoredRuns",
    "Table",
    "WORST_RUNS_BY_MIN_DISTANCE",
    "connect",
    "foxglove_layout",
    "layout_json",
    "load_stored_runs",
    "navigator_of",
    "query",
    "read_run_mcap",
    "restore_trajectories",
    "topics",
    "write_foxglove_layout",
    "write_run_mcap",
    "write_run_mcaps",
]
