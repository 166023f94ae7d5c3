"""Store judged batches (`harness.storage.store`): Parquet tables for every run, MCAP recordings for a selection.

MCAP selection (`select_runs`, from each run's severity, `harness.severity`): every safety
failure (collision, near miss, minimum passing distance) is always recorded unless the
selection is `none`; on top, `failures+worst` (the default of `mvff run`) records every failed
run plus the `worst_n` most severe runs of the batch, `worst` records the `worst_n` most severe,
`all` every run. Campaigns choose from the whole campaign's runs instead: `collisions+worst` (their
default) and `most-severe` (the nightly's), below. Severity is unit-free: class first (collision, near miss,
each oracle kind), then the margin normalised by the oracle's threshold. Recordings go to
`<out>/mcap/<campaign>/<run id>.mcap`, written atomically; one that exists is kept (a run id
fixes its content). An oracle profile other than the packaged default is kept as
`<out>/oracles/<name>-<hash>.toml` (harness.storage.runs.write_profile), since the runs table
holds only its name and hash.

The selection is computed from the oracle result dicts, the same whether they come from a fresh
batch or from the stored runs table, so a resumed campaign can tell which recordings a unit
still lacks (`missing_recordings`) and write them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from enum import Enum
from typing import Any
from pathlib import Path

from harness.oracles import default_oracles
from harness.pipeline import BatchResult, primary_encounter
from harness.severity import Severity, run_severity
from harness.storage.dataset import RunDataset
from harness.storage.runs import mcap_file, write_profile
from harness.storage.schema import RunColumns
from harness.verdicts import verdicts_passed


class McapSelection(str, Enum):
    FAILURES_AND_WORST = "failures+worst"
    WORST = "worst"
    ALL = "all"
    NONE = "none"
    # Every collision, plus the worst_n most severe runs of the whole campaign (per navigator):
    # the campaigns' default (issue 23: "every collision, and the N most severe runs"). A batch
    # records its collisions; the campaign adds its most severe runs once every unit is stored.
    COLLISIONS_AND_WORST = "collisions+worst"
    # Only the worst_n most severe runs (of the campaign per navigator, or of the batch): an
    # absolute bound (collisions rank first), the nightly's default: every collision of a night
    # is 24 to 330 MB a navigator (docs/recordings.md) against its 20 MB. Any other run with
    # `mvff record`.
    MOST_SEVERE = "most-severe"


class StepsSelection(str, Enum):
    """Whose steps and target_steps rows a batch stores (the runs table holds every run, with its
    trajectory digest: a run whose steps were not kept is re-simulated by `mvff record`)."""

    ALL = "all"
    # Every run that failed a safety check (collision, near miss, minimum passing distance) and
    # the batch's STEPS_WORST_N most severe runs (among which the campaign's recorded ones).
    FAILURES = "failures"
    # Only the batch's STEPS_WORST_N most severe runs (collisions rank first): an absolute bound
    # per work unit whatever the pass rate, the campaigns' default (a navigator that fails a
    # safety check in a third of its runs would otherwise keep a third of its steps).
    MOST_SEVERE = "most-severe"
    NONE = "none"


# With --steps failures, a batch also keeps the steps of its this many most severe runs: a
# campaign's 10 most severe runs per navigator (its recordings by default) are among them.
STEPS_WORST_N = 10

# The runs a `most-severe` campaign leaves without a recording that `mvff record --where` picks
# up again (the runs view's column of the no-collision oracle).
UNRECORDED_COLLISIONS_WHERE = "NOT oracle_no_collision_passed"


def unrecorded_collisions(config, collisions: int) -> int:
    """How many of a campaign's collisions have no recording under its --mcap (an upper bound per
    navigator: the most severe runs are each navigator's, collisions first)."""
    if config.out is None or config.mcap is not McapSelection.MOST_SEVERE:
        return 0
    return max(0, collisions - config.mcap_worst_n * len(config.navigators))


def unrecorded_collisions_line(config, collisions: int, out) -> str | None:
    """What `mvff campaign` and `mvff nightly` print when a campaign leaves collisions without a
    recording (`most-severe`): how many, and the command that records them (this campaign's
    only: a night's directory holds its suites' runs too); None otherwise."""
    import shlex

    unrecorded = unrecorded_collisions(config, collisions)
    if not unrecorded:
        return None
    return (f"not recorded: {unrecorded} collision(s) beyond the {config.mcap_worst_n} most severe run(s) "
            f"(--mcap {config.mcap.value}); record them with: "
            + shlex.join(["mvff", "record", str(out), "--campaign", config.name, "--where", UNRECORDED_COLLISIONS_WHERE]))


# Why a run found in --out is not run or written again (printed by run, campaign and nightly).
SKIP_REASON = ("the same run id (same scenario and seed, navigator name, version and params, rule base "
               "and oracle profile) is committed there; the stored result is kept, nothing rewritten")


@dataclass(frozen=True)
class StoredBatch:
    runs_written: int
    runs_skipped: int                  # already stored (same run id): nothing rewritten
    mcap_files: tuple[Path, ...]       # recordings written now
    mcap_existing: int = 0             # selected recordings that were already on disk

    def __add__(self, other: "StoredBatch") -> "StoredBatch":
        return StoredBatch(self.runs_written + other.runs_written, self.runs_skipped + other.runs_skipped,
                           self.mcap_files + other.mcap_files, self.mcap_existing + other.mcap_existing)

    def describe(self, out: Path) -> str:
        """The line a command prints after storing under `out` (says what it skipped, and why)."""
        return (f"stored {self.runs_written} new run(s) under {out}"
                + (f"; skipped {self.runs_skipped} run(s) already stored: {SKIP_REASON}" if self.runs_skipped else "")
                + f"; {len(self.mcap_files)} MCAP recording(s) written"
                + (f", {self.mcap_existing} already present" if self.mcap_existing else ""))


def select_runs(severities: Sequence[Severity], passed: Sequence[bool], selection: McapSelection,
                worst_n: int) -> list[int]:
    """Indices of the runs to record (sorted); see the module."""
    n = len(severities)
    if selection is McapSelection.NONE:
        return []
    if selection is McapSelection.ALL:
        return list(range(n))
    if selection is McapSelection.COLLISIONS_AND_WORST:
        chosen = {i for i in range(n) if severities[i].collision}
    elif selection is McapSelection.MOST_SEVERE:
        chosen = set()
    else:
        chosen = {i for i in range(n) if severities[i].is_safety_failure}
    # Most severe first; ties by batch order.
    chosen |= set(sorted(range(n), key=lambda i: (severities[i].key, i))[:worst_n])
    if selection is McapSelection.FAILURES_AND_WORST:
        chosen |= {i for i in range(n) if not passed[i]}
    return sorted(chosen)


def batch_severities(result: BatchResult, rows: Sequence[Mapping[str, Any]] | None = None) -> list[Severity]:
    """Each run's severity from its oracle results as dicts. rows: `result.run_rows()`, when
    built already: their `oracles` are those dicts (the applicable results', the only ones
    `run_severity` ranks), so the results are not converted again (about 30 ms of a 500-run
    unit's 2.9 CPU s)."""
    near_miss = result.context.oracles.score.near_miss_dist_nm
    if rows is not None:
        return [run_severity(row["oracles"], near_miss) for row in rows]
    return [run_severity([r.to_dict() for r in rs], near_miss) for rs in result.oracle_results]


def select_for_mcap(result: BatchResult, selection: McapSelection, worst_n: int) -> list[int]:
    return select_runs(batch_severities(result), result.passed, selection, worst_n)


def missing_recordings(out_dir: Path, campaign: str, run_ids: Sequence[str],
                       oracle_dicts: Sequence[Sequence[dict]], selection: McapSelection, worst_n: int,
                       near_miss_dist_nm: float, *, defer_worst: bool = False) -> list[str]:
    """Run ids (of one stored batch) whose selected recording is not on disk."""
    sev = [run_severity(rs, near_miss_dist_nm) for rs in oracle_dicts]
    passed = [verdicts_passed(rs) for rs in oracle_dicts]
    return [run_ids[i] for i in recorded_runs(sev, passed, selection, worst_n, defer_worst=defer_worst)
            if not mcap_file(out_dir, campaign, run_ids[i]).is_file()]


def recorded_runs(severities: Sequence[Severity], passed: Sequence[bool], selection: McapSelection,
                  worst_n: int, *, defer_worst: bool = False) -> list[int]:
    """The runs a batch records itself: `select_runs`; with defer_worst (a campaign's unit), the
    most severe runs of `collisions+worst` and `most-severe` are the campaign's to pick, so the
    batch records only its collisions, or nothing."""
    if defer_worst and selection is McapSelection.MOST_SEVERE:
        return []
    chosen = select_runs(severities, passed, selection, worst_n)
    if defer_worst and selection is McapSelection.COLLISIONS_AND_WORST:
        return [i for i in chosen if severities[i].collision]
    return chosen


def run_columns(rows) -> RunColumns:
    """Every part gets the same runs columns, whichever oracles applied in its batch: the
    pipeline's metrics and every default oracle."""
    return RunColumns(metrics=RunColumns.from_rows(rows[:1]).metrics,
                      oracles=tuple(o.name.value for o in default_oracles()))


def keep_steps_of(severities: Sequence[Severity], steps: StepsSelection) -> list[bool]:
    """Per run: whether its steps are stored (StepsSelection). It depends on the runs' results
    alone, not on which are recorded, so the runs table is the same for any --mcap."""
    if steps is StepsSelection.ALL:
        return [True] * len(severities)
    if steps is StepsSelection.NONE:
        return [False] * len(severities)
    worst = set(sorted(range(len(severities)), key=lambda i: (severities[i].key, i))[:STEPS_WORST_N])
    if steps is StepsSelection.MOST_SEVERE:
        return [i in worst for i in range(len(severities))]
    return [sev.is_safety_failure or i in worst for i, sev in enumerate(severities)]


def store_batch(out_dir: Path, dataset: RunDataset, result: BatchResult, *, campaign: str,
                part_name: str = "batch", mcap: McapSelection = McapSelection.FAILURES_AND_WORST,
                worst_n: int = 5, rows: Sequence[dict] | None = None,
                steps: StepsSelection = StepsSelection.ALL, defer_worst: bool = False) -> StoredBatch:
    """rows: `result.run_rows()`, when the caller has built them already (a campaign unit).
    defer_worst: a campaign's unit: with `collisions+worst` or `most-severe` the batch records
    only its collisions, or nothing; the most severe runs are the campaign's to choose
    (`harness.campaign.runner.record_most_severe`)."""
    from harness.storage.record import RecordingInputs, write_recordings

    # A selection given as its string is taken as the enum, and a misspelt one raises: the
    # checks below compare identities, so "none" would otherwise record the safety failures.
    mcap, steps = McapSelection(mcap), StepsSelection(steps)
    traj = result.trajectory
    rows = result.run_rows() if rows is None else rows
    if dataset.run_columns is None:
        dataset.declare_columns(run_columns(rows))
    write_profile(out_dir, result.context.oracles)     # before the runs that name it
    severities = batch_severities(result, rows)
    recorded = recorded_runs(severities, result.passed, mcap, worst_n, defer_worst=defer_worst)
    written = dataset.write_batch(
        traj, rows, campaign=campaign,
        encounter_by_run=primary_encounter(result.encounters),
        target_rows_extra={"encounter": result.encounters, "dcpa_nm": result.cpa.dcpa_nm,
                           "tcpa_min": result.cpa.tcpa_min},
        part_name=part_name, skip_existing=True, keep_steps=keep_steps_of(severities, steps))
    todo = []
    existing = 0
    for i in recorded:
        target = mcap_file(out_dir, campaign, result.run_ids[i])
        if target.is_file():
            existing += 1
            continue
        sc = traj.scenarios[i]
        rules = result.context.sim.rule_base_of(sc)
        todo.append((target, RecordingInputs.of_batch(result, i), {
            "run_id": result.run_ids[i], "rule_base": rules.name, "rule_base_hash": rules.hash,
            "code_version": result.context.code_version, "passed": result.passed[i],
            "oracles": rows[i]["oracles"]}))
    files = write_recordings(todo)
    return StoredBatch(len(written.run_ids), len(written.skipped_run_ids), tuple(files), existing)
