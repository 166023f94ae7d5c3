"""The nightly: frozen suites and a generated campaign, stored, compared with a committed
baseline, reported (HTML, JUnit XML) and decided by exit code. See runner.py for the layout of
a night and the exit codes, baseline.py and compare.py for what counts as a regression."""

from harness.nightly.baseline import (
    BASELINE_METRICS,
    BASELINE_SCHEMA_VERSION,
    DEFAULT_BASELINE_PATH,
    GENERATED_GROUP,
    Baseline,
    BaselineEntry,
    MetricTolerances,
    baseline_entries,
    baseline_from_runs,
    entry_key,
    load_baseline,
    write_baseline,
)
from harness.nightly.compare import BaselineStatus, Change, ChangeKind, Comparison, compare_entries, no_baseline
from harness.nightly.config import DEFAULT_OUT_ROOT, DEFAULT_SEED, NightlyConfig, new_night_id
from harness.nightly.junit import junit_xml, write_junit
from harness.nightly.manifest import (
    MANIFEST_NAME,
    CampaignRecord,
    Headline,
    HistoryEntry,
    NightManifest,
    headline_of,
    list_nights,
    load_manifest,
)
from harness.storage.restore import RestoredBatch, restore_trajectories
from harness.storage.runs import RUN_AGGREGATES, StoredRuns, load_stored_runs
from harness.nightly.runner import EXIT_OK, EXIT_REGRESSION, NightOutcome, exit_code_of, run_night
from harness.nightly.suites import Suite, discover_suites

__all__ = [
    "BASELINE_METRICS",
    "BASELINE_SCHEMA_VERSION",
    "DEFAULT_BASELINE_PATH",
    "DEFAULT_OUT_ROOT",
    "DEFAULT_SEED",
    "EXIT_OK",
    "EXIT_REGRESSION",
    "GENERATED_GROUP",
    "MANIFEST_NAME",
    "RUN_AGGREGATES",
    "Baseline",
    "BaselineEntry",
    "BaselineStatus",
    "CampaignRecord",
    "Change",
    "ChangeKind",
    "Comparison",
    "Headline",
    "HistoryEntry",
    "MetricTolerances",
    "NightManifest",
    "NightOutcome",
    "NightlyConfig",
    "RestoredBatch",
    "StoredRuns",
    "Suite",
    "baseline_entries",
    "baseline_from_runs",
    "compare_entries",
    "discover_suites",
    "entry_key",
    "exit_code_of",
    "headline_of",
    "junit_xml",
    "list_nights",
    "load_baseline",
    "load_manifest",
    "load_stored_runs",
    "new_night_id",
    "no_baseline",
    "restore_trajectories",
    "run_night",
    "write_baseline",
    "write_junit",
]
