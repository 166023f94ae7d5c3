"""The public Python API of the harness: what the `mvff` commands do, callable from a script.

    from harness import api

    scenarios = api.load_scenarios("scenarios/paper")
    results = api.evaluate(scenarios, oracles=api.oracle_profile(), out="runs")
    campaign = api.run_campaign(count=70, navigators=["mvff"], out="runs")
    runs = api.read_runs("runs")

Each function wraps the module that implements it (harness.commands.common for loading,
harness.pipeline for evaluation, harness.campaign for campaigns, harness.storage.store and
harness.storage for storage, harness.oracles.config for oracle profiles), so a script and the
command line give the same verdicts and the same run ids. Bad input raises
`mvff.errors.InputError` (the command line's exit code 2) naming the file, the field, what was
expected and what came. docs/api.md is the guide; examples/api_quickstart.py runs it end to end.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from harness.campaign import CampaignConfig, CampaignResult
from harness.campaign import run_campaign as _run_campaign
from harness.oracles import OracleConfig, default_oracle_config, load_oracle_profile
from harness.pipeline import BatchResult, HarnessContext, evaluate_scenarios
from mvff.errors import InputError
from mvff.scenario import Scenario
from mvff.scenario_io import with_navigator

__all__ = [
    "BatchResult",
    "CampaignConfig",
    "CampaignResult",
    "Evaluation",
    "HarnessContext",
    "OracleConfig",
    "Scenario",
    "context",
    "evaluate",
    "load_scenarios",
    "oracle_profile",
    "query",
    "read_recording",
    "read_runs",
    "recordings",
    "run_campaign",
]

# The dataset of an output directory (as `mvff run --out` and `mvff campaign --out` lay it out).
DATASET_DIR = "dataset"
MCAP_DIR = "mcap"
# The campaign name under which `mvff run --out` (and `evaluate(out=...)`) stores its runs.
RUN_CAMPAIGN = "run"


# --- scenarios -------------------------------------------------------------------------------


def load_scenarios(*paths: str | Path, navigator: str | None = None, allow_plugins: Iterable[str] = (),
                   trust_files: bool = False) -> list[Scenario]:
    """Validated scenarios from files and folders, in the order given (a folder's `*.toml` files
    in name order; JSON scenarios and maritime-schema situations are named as files).

    navigator: steer every scenario with this navigator instead of its own (as `--navigator`).
    allow_plugins, trust_files: the unregistered navigator specs the files may name (as
    `--allow-plugin` and `--trust-files`); by default a file may name registered ones only.
    Every file is validated before anything is returned; all errors of all files are raised at
    once (InputErrors). A folder without scenario files, or a path that does not exist, is an
    error, never an empty list.
    """
    from harness.inputs import load_inputs

    if not paths:
        raise InputError("load_scenarios", "paths", "one or more scenario files or folders", "nothing")
    from harness.inputs import PluginPolicy

    # Folders are expanded by the loader, as for `mvff run DIR`.
    return load_inputs([str(p) for p in paths], navigator,
                       plugins=PluginPolicy(frozenset(allow_plugins), trust_files))


# --- oracle configuration --------------------------------------------------------------------


def oracle_profile(path: str | Path | None = None, **changes: Any) -> OracleConfig:
    """An oracle profile: the packaged default (path None) or a profile TOML file (as
    `--oracles FILE`), with optional threshold changes (`min_passing_dist_nm=0.5`), validated
    like a file. Its name and hash are stored with every run it judges."""
    profile = default_oracle_config() if path is None else load_oracle_profile(path)
    return profile.with_changes(source="oracle_profile", **changes) if changes else profile


def context(*, oracles: OracleConfig | None = None, rule_base: str | None = None) -> HarnessContext:
    """The context that judges runs: an oracle profile (default: the packaged one) and the MVFF
    rule base of scenarios that name none (as `--rule-base`; default: `identified`)."""
    base = HarnessContext.default() if rule_base is None else HarnessContext.for_rule_base(rule_base)
    return base if oracles is None else dataclasses.replace(base, oracles=oracles)


# --- evaluation ------------------------------------------------------------------------------


@dataclass(frozen=True)
class Evaluation:
    """The results of `evaluate`: one BatchResult per batch of scenarios sharing a time step,
    with the positions (in the list given) of the scenarios it holds."""

    batches: tuple[tuple[tuple[int, ...], BatchResult], ...]
    runs_stored: int = 0
    runs_skipped: int = 0        # already in `out` (same run id), left as they were

    def summaries(self) -> list[dict[str, Any]]:
        """One summary per run, the object `mvff run --json` prints: each scenario's in the order
        given, followed by those of its navigating targets (mvff.sim.traffic)."""
        by_index = {i: result.summaries_of(k) for idx, result in self.batches for k, i in enumerate(idx)}
        return [s for i in range(len(by_index)) for s in by_index[i]]

    @property
    def passed(self) -> bool:
        """Whether every run passed, a run with a degenerate start (its `degenerate` targets,
        harness.degenerate) not counted: `mvff run`'s exit code 0 (`passed_counting_degenerate`
        is `--count-degenerate`)."""
        return all(s["passed"] or s["degenerate"] for s in self.summaries())

    @property
    def passed_counting_degenerate(self) -> bool:
        return all(s["passed"] for s in self.summaries())


def evaluate(scenarios: Sequence[Scenario], *, navigator: str | None = None, oracles: OracleConfig | None = None,
             rule_base: str | None = None, harness_context: HarnessContext | None = None,
             out: str | Path | None = None, mcap: str = "failures+worst") -> Evaluation:
    """Simulate the scenarios (with their no-avoidance counterfactuals), judge them with the
    oracles and compute their metrics: what `mvff run` does.

    navigator: steer every scenario with this navigator instead of its own (as `--navigator`:
    a registered name, package.module:Class or path/to/file.py:Class).
    oracles, rule_base: as for `context` (or pass `harness_context` itself).
    out: store the runs as `mvff run --out` does (Parquet under out/dataset, MCAP recordings
    chosen by `mcap` under out/mcap/run); a run already stored is skipped and counted.
    """
    from harness.storage.store import McapSelection, StoredBatch, store_batch

    if harness_context is not None and (oracles is not None or rule_base is not None):
        raise InputError("evaluate", "harness_context", "either harness_context or oracles/rule_base", "both")
    ctx = harness_context or context(oracles=oracles, rule_base=rule_base)
    if navigator is not None:
        # An unknown or broken spec raises NavigatorLoadError (an InputError), as --navigator does.
        scenarios = [with_navigator(s, navigator) for s in scenarios]
    selection = McapSelection(mcap)
    dataset = _output_dataset(out)
    batches = []
    stored = StoredBatch(0, 0, ())
    for idx, result in evaluate_scenarios(list(scenarios), ctx):
        batches.append((tuple(idx), result))
        if dataset is not None:
            b = store_batch(Path(out), dataset, result, campaign=RUN_CAMPAIGN, mcap=selection)
            stored = StoredBatch(stored.runs_written + b.runs_written, stored.runs_skipped + b.runs_skipped, ())
    return Evaluation(tuple(batches), stored.runs_written, stored.runs_skipped)


def _output_dataset(out: str | Path | None):
    if out is None:
        return None
    from harness.atomic_files import check_output_dir, remove_stale_temporaries
    from harness.storage import RunDataset

    out = Path(out)
    check_output_dir(out)  # before simulating: an unwritable destination fails now
    remove_stale_temporaries(out)
    return RunDataset(out / DATASET_DIR)


# --- campaigns -------------------------------------------------------------------------------


def run_campaign(config: CampaignConfig | None = None, *, rule_base: str | None = None,
                 progress: bool = False, **options: Any) -> CampaignResult:
    """Generate and run a campaign of encounters: what `mvff campaign` does.

    Either a CampaignConfig, or its fields as keywords (`profile`, `seed`, `count`,
    `navigators`, `workers`, `out`, `oracles`, ...; their defaults are documented on
    CampaignConfig). A campaign with `out` resumes: units already stored are read back, not
    rerun (`result.units_from_store`). `result.matrix().render()` is the compliance matrix.
    """
    if config is not None and options:
        raise InputError("run_campaign", sorted(options)[0], "either a CampaignConfig or its fields", "both")
    if config is None:
        if "navigators" in options and isinstance(options["navigators"], str):
            options["navigators"] = (options["navigators"],)
        elif "navigators" in options:
            options["navigators"] = tuple(options["navigators"])
        config = CampaignConfig(**options)
    factory: Callable[[], HarnessContext] = (
        HarnessContext.default if rule_base is None else functools.partial(HarnessContext.for_rule_base, rule_base))
    return _run_campaign(config, factory, progress=progress)


# --- stored runs -----------------------------------------------------------------------------


def read_runs(out: str | Path, *, campaign: str | None = None, table: str = "runs"):
    """A table of the runs stored under an output directory (`--out`), as a pandas DataFrame,
    one row per run (or per step: table `steps`, `target_steps`), deduplicated by run id.
    campaign: only that campaign's (`run` for `mvff run`, a campaign's name otherwise)."""
    from harness.storage import RunDataset

    return RunDataset(_dataset_dir(out)).read(table, campaign=campaign)


def query(out: str | Path, sql: str):
    """A read-only DuckDB query over the stored runs (views `runs`, `steps`, `target_steps`),
    as `mvff query` runs it; a pandas DataFrame."""
    from harness.storage import query as _query

    return _query(_dataset_dir(out), sql)


def recordings(out: str | Path, *, campaign: str | None = None) -> list[Path]:
    """The MCAP recordings under an output directory, sorted (open them in Foxglove)."""
    root = Path(out) / MCAP_DIR
    pattern = f"{campaign}/*.mcap" if campaign is not None else "*/*.mcap"
    return sorted(root.glob(pattern))


def read_recording(path: str | Path):
    """A decoded MCAP recording (harness.storage.McapRun): its topics, messages and metadata."""
    from harness.storage import read_run_mcap

    return read_run_mcap(path)


def _dataset_dir(out: str | Path) -> Path:
    out = Path(out)
    dataset = out / DATASET_DIR
    if not dataset.is_dir():
        raise InputError(str(out), "<folder>", f"an output directory of mvff (with a {DATASET_DIR}/ folder)",
                         "no such folder" if not out.exists() else f"no {DATASET_DIR}/ inside")
    return dataset
