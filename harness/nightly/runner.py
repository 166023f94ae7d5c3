"""One night: run the frozen suites and the generated campaign, store everything, then compare,
report and decide from the stored runs alone.

Layout of a night (`<out root>/<night id>/`):

    dataset/                     Parquet runs, steps, target_steps (harness.storage)
    mcap/<campaign>/<run id>.mcap
    night.json                   manifest: provenance, headline, comparison counts, exit code
    comparison.json              every change against the baseline
    junit.xml                    one testsuite per campaign, one testcase per scenario and oracle
    report/index.html            self-contained HTML report (harness.report, written by the
                                 `mvff nightly` command from the stored night: the report
                                 sits above the nightly, which never imports it)

Exit code: 1 on any new failure or metric drift against the baseline; with no baseline (the
default path absent and none given), 1 on any failed run; else 0. A baseline given explicitly
that is missing, or any corrupt baseline, is bad input (InputError, exit 2) and is checked
before anything runs.
"""

from __future__ import annotations

import json
import dataclasses
import platform
import shlex
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

from harness.inputs import load_inputs
from harness.nightly.baseline import GENERATED_GROUP, Baseline, baseline_entries, load_baseline
from harness.nightly.compare import Comparison, compare_entries, comparison_file, no_baseline
from harness.nightly.config import NightlyConfig, new_night_id
from harness.atomic_files import write_text_atomic
from harness.nightly.junit import write_junit
from harness.nightly.manifest import (
    CampaignRecord, NightManifest, headline_of, oracle_rates_of, write_manifest,
)
from harness.storage.runs import StoredRuns, load_stored_runs
from harness.nightly.suites import Suite, discover_suites
from harness.pipeline import HarnessContext, evaluate_scenarios
from harness.storage.store import SKIP_REASON, store_batch, unrecorded_collisions_line
from mvff import __version__
from mvff.errors import InputError
from mvff.scenario import NavigatorKind, Scenario

__all__ = ["EXIT_OK", "EXIT_REGRESSION", "NightOutcome", "exit_code_of", "prepare_night_dir",
           "run_night"]

EXIT_OK, EXIT_REGRESSION = 0, 1
COMPARISON_NAME = "comparison.json"
JUNIT_NAME = "junit.xml"
# Suite scenarios evaluated per batch: small enough for a progress bar that moves, large enough
# to share the simulator's per-step overhead (a suite is tens of files).
SUITE_CHUNK = 64
# With suite_mcap most-severe, each suite chunk records its most severe run: the five suites' 5
# each were 5.1 MB a night, 2 each 2.1 MB (the paper's long runs ~0.35 MB each), of the night's
# 20 MB; the others are recorded on demand (`mvff record`).
SUITE_MCAP_WORST_N = 1


@dataclass(frozen=True)
class NightOutcome:
    night_dir: Path
    manifest: NightManifest
    comparison: Comparison
    stored: StoredRuns
    junit: Path
    exit_code: int
    report_path: Path | None = None     # what run_night's `report` wrote


def _utc(t: float) -> str:
    return datetime.fromtimestamp(t, timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")


def prepare_night_dir(config: NightlyConfig) -> Path:
    """A fresh directory for the night (never reuse one: a night is an immutable record)."""
    base = config.night_id or new_night_id()
    root = config.out_root
    root.mkdir(parents=True, exist_ok=True)
    for k in range(1000):
        path = root / (base if k == 0 else f"{base}-{k}")
        try:
            path.mkdir()
            return path
        except FileExistsError:
            continue
    raise InputError(str(root), "night_id", "a night id not used yet", base)


def _load_baseline(config: NightlyConfig) -> Baseline | None:
    path = config.baseline_path
    if not config.baseline_required and not path.exists():
        return None
    return load_baseline(path)


def _load_suites(config: NightlyConfig) -> list[tuple[Suite, list[Scenario]]]:
    out = []
    for suite in discover_suites(config.scenarios_root):
        nav = config.navigator
        out.append((suite, load_inputs([str(f) for f in suite.files], nav)))
    return out


def _run_suites(night_dir: Path, suites: list[tuple[Suite, list[Scenario]]], ctx: HarnessContext,
                config: NightlyConfig) -> list[CampaignRecord]:
    from tqdm import tqdm

    from harness.oracles import default_oracles
    from harness.storage import RunColumns, RunDataset

    dataset = RunDataset(night_dir / "dataset")
    records = []
    total = sum(len(s) for _, s in suites)
    with tqdm(total=total, desc="suites", unit="run", file=sys.stderr, disable=not config.progress,
              dynamic_ncols=True) as bar:
        for suite, scenarios in suites:
            for a in range(0, len(scenarios), SUITE_CHUNK):
                for _, result in evaluate_scenarios(scenarios[a:a + SUITE_CHUNK], ctx):
                    if dataset.run_columns is None:
                        # Every part gets every oracle's columns, whichever applied in it.
                        dataset = RunDataset(dataset.root, run_columns=RunColumns(
                            metrics=RunColumns.from_rows(result.run_rows()[:1]).metrics,
                            oracles=tuple(o.name.value for o in default_oracles())))
                    stored = store_batch(night_dir, dataset, result, campaign=suite.campaign,
                                         part_name=f"{suite.name}-{a // SUITE_CHUNK:04d}", mcap=config.suite_mcap,
                                         worst_n=SUITE_MCAP_WORST_N)
                    if stored.runs_skipped:
                        print(f"mvff nightly: {suite.name}: skipped {stored.runs_skipped} run(s) already stored: "
                              f"{SKIP_REASON}", file=sys.stderr)
                    bar.update(result.n_given)
            records.append(CampaignRecord(campaign=suite.campaign, group=suite.campaign, kind="suite",
                                          source=suite.directory.as_posix(), n_scenarios=len(scenarios)))
    return records


def campaign_command(config: NightlyConfig, navigator: str) -> str:
    oracles = "" if config.oracles_file is None else f" --oracles {shlex.quote(str(config.oracles_file))}"
    return (f"mvff campaign --profile {config.profile.value} --seed {config.seed} "
            f"--count {config.n_generated} --navigator {shlex.quote(navigator)} --mcap {config.mcap.value}{oracles}")


def _campaign_config(night_dir: Path | None, config: NightlyConfig):
    """The generated campaign's config (None without one); built before anything runs so that a
    bad option fails at once."""
    if config.n_generated == 0:
        return None
    from harness.campaign import CampaignConfig

    return CampaignConfig(profile=config.profile, seed=config.seed, count=config.n_generated,
                          navigators=(config.navigator or NavigatorKind.MVFF.value,), workers=config.workers,
                          out=night_dir, oracles=config.oracles, mcap=config.mcap)


def _run_generated(night_dir: Path, config: NightlyConfig,
                   ctx_factory: Callable[[], HarnessContext], pool=None) -> list[CampaignRecord]:
    campaign = _campaign_config(night_dir, config)
    if campaign is None:
        return []
    from harness.campaign import run_campaign

    result = run_campaign(campaign, ctx_factory, progress=config.progress, pool=pool)
    if result.runs_skipped:
        print(f"mvff nightly: {result.name}: skipped {result.runs_skipped} run(s) already stored: {SKIP_REASON}",
              file=sys.stderr)
    unrecorded = unrecorded_collisions_line(campaign, sum(s.collision for s in result.summaries), night_dir)
    if unrecorded:
        print(f"mvff nightly: {result.name}: {unrecorded}", file=sys.stderr)
    return [CampaignRecord(campaign=result.name, group=GENERATED_GROUP, kind="generated",
                           source=campaign_command(config, campaign.navigators[0]),
                           n_scenarios=len(result.summaries), seed=config.seed)]


def _start_compaction(night_dir: Path, config: NightlyConfig):
    """The night's many part files (one per work unit, table and partition) as one per table and
    partition (harness.nightly.gc), written by as many threads as the night has workers while
    the night's comparison, junit, manifest and report are built from the parts as they are;
    `_finish_compaction` puts them in place."""
    from harness.campaign.runner import default_workers
    from harness.nightly.gc import StagedCompaction

    return StagedCompaction(night_dir, workers=config.workers if config.workers is not None else default_workers())


def _finish_compaction(compaction) -> None:
    done = compaction.commit()
    print(f"mvff nightly: compacted the night's tables: {done.parts_before} part file(s), "
          f"{done.bytes_before / 1e6:.1f} MB -> {done.parts_after}, {done.bytes_after / 1e6:.1f} MB", file=sys.stderr)


def _label_witnesses(night_dir: Path, config: NightlyConfig, pool=None) -> None:
    """Witness labels on the night's failed runs (every campaign), stored beside them, searched
    in the night's `pool` when it has one."""
    from harness.campaign.runner import default_workers
    from harness.witness.label import summary_lines
    from harness.witness.store import label_stored, replay_path

    workers = config.workers if config.workers is not None else default_workers()
    labels, _ = label_stored(night_dir, config.witness, config.witness_sample, workers=workers, pool=pool)
    for line in summary_lines(labels, lambda lab: night_dir / replay_path(lab.campaign, lab.witness.scenario_id)):
        print(f"mvff nightly: {line}", file=sys.stderr)


def exit_code_of(stored: StoredRuns, comparison: Comparison) -> int:
    if comparison.status.value == "no-baseline":
        return EXIT_OK if bool(stored.runs["passed"].all()) else EXIT_REGRESSION
    return EXIT_REGRESSION if comparison.failing else EXIT_OK


def _versions() -> dict[str, str]:
    import numpy

    return {"mvff": __version__, "python": platform.python_version(), "numpy": numpy.__version__,
            "platform": platform.platform(terse=True)}


def run_night(config: NightlyConfig, ctx_factory: Callable[[], HarnessContext] = HarnessContext.default,
              *, report: Callable[[NightOutcome], Path] | None = None) -> NightOutcome:
    """Run a night (suites, generated campaign, witness labels), compare it with the baseline and
    write its manifest, comparison and junit. report: called with the outcome while the night's
    tables are compacted (`mvff nightly` builds the HTML report there, a layer above this one);
    what it returns is the outcome's `report_path`."""
    t0 = time.time()
    baseline = _load_baseline(config)           # bad baselines fail before hours of runs
    suites = _load_suites(config)               # every suite file validated before any run
    _campaign_config(None, config)              # and the campaign's options
    if not suites and config.n_generated == 0:
        raise InputError(str(config.scenarios_root), "<directory>",
                         "at least one suite folder of scenario TOML files or a generated campaign",
                         "nothing to run")
    ctx = dataclasses.replace(ctx_factory(), oracles=config.oracles)
    night_dir = prepare_night_dir(config)
    from harness.campaign.pool import campaign_pool

    # One set of worker processes for the generated campaign and the witness search, warming up
    # while this process runs the suites (harness.campaign.pool).
    with campaign_pool(_campaign_config(None, config), ctx_factory, witness=config.witness != "none") as pool:
        records = _run_suites(night_dir, suites, ctx, config) if suites else []
        records += _run_generated(night_dir, config, ctx_factory, pool)
        _label_witnesses(night_dir, config, pool)
    # The night's manifest, comparison, junit and report are written before its compaction is
    # committed; the staged files only read the stored parts, so an error while concluding
    # still commits them (then propagates), and only an interrupt leaves the parts as they were.
    compaction = _start_compaction(night_dir, config)
    try:
        outcome = _conclude(night_dir, config, ctx, baseline, records, t0, report)
    except Exception:
        _finish_compaction(compaction)
        raise
    except BaseException:
        compaction.cancel()
        raise
    _finish_compaction(compaction)
    return outcome


def _conclude(night_dir: Path, config: NightlyConfig, ctx: HarnessContext, baseline, records: list,
              t0: float, report: Callable[[NightOutcome], Path] | None) -> NightOutcome:
    """The night's comparison, manifest, junit and (when asked) report, from its stored runs."""
    # From here on only stored runs are read.
    stored = load_stored_runs(night_dir)
    groups = {r.campaign: r.group for r in records}
    if baseline is None:
        comparison = no_baseline(str(config.baseline_path))
    else:
        comparison = compare_entries(baseline, baseline_entries(stored, groups),
                                     baseline_path=str(config.baseline_path))
    code = exit_code_of(stored, comparison)
    records = [r.model_copy(update={"headline": headline_of(stored, r.campaign)}) for r in records]
    manifest = NightManifest(
        night_id=night_dir.name, profile=config.profile.value, seed=config.seed,
        navigator=config.navigator,
        command_line=config.command_line, started_utc=_utc(t0), finished_utc=_utc(time.time()),
        wall_time_s=round(time.time() - t0, 3), code_version=ctx.code_version,
        rule_base_hash=ctx.sim.rules.hash, versions=_versions(), campaigns=records,
        headline=headline_of(stored), baseline_status=comparison.status.value,
        baseline_path=comparison.baseline_path, changes=comparison.counts(), exit_code=code,
        oracle_rates=oracle_rates_of(stored))
    # Compact JSON, the new and missing scenarios as columns (harness.nightly.compare.comparison_file).
    write_text_atomic(night_dir / COMPARISON_NAME, json.dumps(comparison_file(comparison), sort_keys=True,
                                                              separators=(",", ":"), allow_nan=False) + "\n")
    junit = write_junit(night_dir / JUNIT_NAME, stored, comparison, groups)
    write_manifest(night_dir, manifest)
    outcome = NightOutcome(night_dir, manifest, comparison, stored, junit, code)
    return outcome if report is None else dataclasses.replace(outcome, report_path=report(outcome))
