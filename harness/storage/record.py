"""Recordings as a view of the stored runs: one MCAP recording for any stored run, at any time.

The Parquet runs table is the source of truth. A run's recording is written from its trajectory
(at full precision) and from what the runs table holds about it: its oracle results (the
events), verdict, rule base and code version. At campaign time the trajectory is the batch's;
later (`mvff record DIR --run-id ID`, `--where SQL`) it is simulated again from the stored
scenario, in the context the run names (rule base, oracle profile), and the recording is written
only when the new trajectory has the stored `trajectory_digest` (harness.storage.digest). A
different digest means the code that simulates the run has changed since it was stored; the
re-simulation is then refused with an error naming the run, never written as if it were that
run. Both paths go through `write_recordings`, so a re-simulated recording is byte-identical to
the one written at campaign time (tests/harness/storage/test_record.py).
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from harness.storage.dataset import oracles_json
from harness.storage.digest import trajectory_digests
from harness.storage.runs import dataset_dir, mcap_file, stored_profile
from harness.storage.schema import oracle_as_dict
from mvff.errors import InputError
from mvff.sim.trajectory import Trajectory

SOURCE = "mvff record"
# What a recording needs from a stored run (the runs table's columns).
STORED_COLUMNS = ("campaign", "run_id", "scenario_json", "rule_base", "rule_base_hash", "code_version",
                  "oracles_name", "oracles_hash", "passed", "oracles_json", "trajectory_digest")


@dataclass(frozen=True)
class RecordingInputs:
    """Run `index` of a simulated batch: its trajectory, the evaluation's CPA and the encounter
    type of each target slot."""

    trajectory: Trajectory
    index: int
    tcpa_min: np.ndarray
    dcpa_nm: np.ndarray
    encounters: tuple[Any, ...]

    @classmethod
    def of_batch(cls, result, i: int) -> "RecordingInputs":
        return cls(result.trajectory, i, result.cpa.tcpa_min[i], result.cpa.dcpa_nm[i], tuple(result.encounters[i]))


@dataclass(frozen=True)
class Recorded:
    run_id: str
    campaign: str
    path: Path
    written: bool        # False: the recording was on disk already (a run id fixes its content)


def write_recording(target: Path, run: RecordingInputs, stored: Mapping[str, Any]) -> Path:
    """Write one recording (`write_recordings` of one)."""
    return write_recordings([(target, run, stored)])[0]


def write_recordings(items: Sequence[tuple[Path, RecordingInputs, Mapping[str, Any]]], *,
                     reference: bool = False) -> list[Path]:
    """Write recordings: (target, run, stored) each. stored: run_id, rule_base, rule_base_hash,
    code_version, passed and oracles (the run's applicable oracle results); the events are its
    failed results as the runs table stores them (`oracles_json`), whichever path the run comes
    from. The runs of one trajectory batch are written by one `write_checked` call (their
    messages encoded together, the same bytes as one by one). reference: written by the
    reference writer (`write_run_mcap`'s), for the benchmarks that compare the two."""
    from harness.storage.mcap_writer import RunToRecord, check_runs, write_checked
    from mvff.scenario_io import scenario_to_toml

    by_batch: dict[int, list[int]] = {}
    for i, (_, run, _) in enumerate(items):
        by_batch.setdefault(id(run.trajectory), []).append(i)
    batches = []
    for positions in by_batch.values():
        todo = []
        for i in positions:
            target, run, stored = items[i]
            sc = run.trajectory.scenarios[run.index]
            # The failed results only, as the runs table stores them (the JSON round trip of all
            # of a run's results, then filtered, took 0.34 against 0.08 ms a recording, timeit).
            failed = [o for o in stored["oracles"] if not oracle_as_dict(o).get("passed")]
            events = json.loads(oracles_json(failed))
            metadata = {"run_id": stored["run_id"], "scenario_id": sc.id, "rule_base": stored["rule_base"],
                        "rule_base_hash": stored["rule_base_hash"], "code_version": stored["code_version"],
                        "passed": str(bool(stored["passed"])).lower()}
            todo.append(RunToRecord(target, run.index, run.tcpa_min, run.dcpa_nm,
                                    oracle_events=events,
                                    scenario_toml=scenario_to_toml(sc), metadata=metadata,
                                    target_encounters=list(run.encounters)))
        trajectory = items[positions[0]][1].trajectory
        # every batch's runs checked before any file is written
        batches.append((positions, trajectory, check_runs(trajectory, todo)))
    paths: list[Path | None] = [None] * len(items)
    for positions, trajectory, prepared in batches:
        for i, path in zip(positions, write_checked(trajectory, prepared, reference=reference)):
            paths[i] = path
    return paths


def stored_runs(run_dir: Path, *, run_ids: Sequence[str] = (), where: str | None = None,
                campaign: str | None = None) -> pd.DataFrame:
    """The stored runs to record: those named by id, or those a SQL predicate on the runs view
    selects (read-only DuckDB, `harness.storage.query`)."""
    from harness.storage.query import query

    root = dataset_dir(run_dir)
    if not (root / "runs").is_dir():
        raise InputError(str(run_dir), "dataset", "a run directory holding dataset/runs (written with --out)",
                         "no dataset/runs directory")
    if bool(run_ids) == (where is not None):
        raise InputError(SOURCE, "--run-id/--where", "run ids or a SQL predicate (one of the two)",
                         "both" if run_ids else "neither")
    clauses = []
    if run_ids:
        clauses.append("run_id IN (" + ", ".join("'" + r.replace("'", "''") + "'" for r in run_ids) + ")")
    if where is not None:
        clauses.append(f"({where})")
    if campaign is not None:
        clauses.append("campaign = '" + campaign.replace("'", "''") + "'")
    rows = query(root, f"SELECT {', '.join(STORED_COLUMNS)} FROM runs WHERE {' AND '.join(clauses)} "
                       "ORDER BY campaign, run_id")
    missing = sorted(set(run_ids) - set(rows["run_id"]))
    if missing:
        raise InputError(str(run_dir), "--run-id", "ids of stored runs" + (f" of campaign {campaign}" if campaign else ""),
                         ", ".join(missing[:5]) + (f" and {len(missing) - 5} more" if len(missing) > 5 else ""))
    if len(set(rows["run_id"])) != len(rows):
        dup = rows["run_id"][rows["run_id"].duplicated()].iloc[0]
        raise InputError(str(run_dir), "--campaign", "one campaign per run id (the run is stored in several; "
                         "name the campaign)", dup)
    return rows


@dataclass(frozen=True)
class Resimulated:
    """A stored run simulated again: run `index` of `result` (a pipeline BatchResult), checked
    to have the stored run identity and trajectory digest."""

    row: dict[str, Any]
    result: Any
    index: int


def resimulate_stored(run_dir: Path, rows: Sequence[Mapping[str, Any]]
                      ) -> tuple[list[Resimulated], dict[str, InputError]]:
    """Simulate the given stored runs (rows with STORED_COLUMNS) again, batched per rule base and
    oracle profile, in the context each names. A run whose identity or trajectory digest the
    present code does not reproduce is not returned: it is in the second value (run id -> the
    error naming it), never passed off as that run."""
    from harness.pipeline import HarnessContext, evaluate_scenarios, run_id
    from mvff.fuzzy.rulebase import load_rule_base
    from mvff.scenario_io import scenario_from_dict
    from mvff.sim import SimContext

    run_dir = Path(run_dir)
    done: list[Resimulated] = []
    problems: dict[str, InputError] = {}
    groups: dict[tuple[str, str, str], list[dict[str, Any]]] = {}
    for row in rows:
        row = dict(row)
        if not isinstance(row.get("trajectory_digest"), str):
            problems[row["run_id"]] = InputError(
                f"run {row['run_id']}", "trajectory_digest", "a stored trajectory digest (runs stored before "
                "storage format 4 have none, so a re-simulation cannot be checked)", None)
            continue
        groups.setdefault((row["rule_base"], row["oracles_name"], row["oracles_hash"]), []).append(row)
    for (rule_base, oracles_name, oracles_hash), group in groups.items():
        profile = stored_profile(run_dir, oracles_name, oracles_hash)
        if profile is None:
            raise InputError(str(run_dir), "oracles", f"the oracle profile {oracles_name} ({oracles_hash}) that "
                             "judged the runs, kept under oracles/", "not there")
        ctx = HarnessContext(sim=SimContext(rules=load_rule_base(rule_base)), oracles=profile)
        scenarios, same = [], []
        for r in group:
            sc = scenario_from_dict(json.loads(r["scenario_json"]), f"run {r['run_id']}")
            now = run_id(sc, ctx.sim.rule_base_of(sc).key, ctx.oracles.hash)
            if now != r["run_id"]:
                problems[r["run_id"]] = InputError(
                    f"run {r['run_id']}", "run_id", "the same run identity from the present code (navigator "
                    "version and params, rule base, oracle profile)", now)
                continue
            scenarios.append(sc)
            same.append(r)
        if not scenarios:
            continue
        for idx, result in evaluate_scenarios(scenarios, ctx):
            digests = trajectory_digests(result.trajectory)
            for i, k in enumerate(idx):
                r = same[k]
                if digests[i] != r["trajectory_digest"]:
                    problems[r["run_id"]] = InputError(
                        f"run {r['run_id']}", "trajectory_digest",
                        f"the stored trajectory {r['trajectory_digest']} (the code that simulates the run has "
                        "changed since it was stored: it cannot be shown from a re-simulation)", digests[i])
                else:
                    done.append(Resimulated(r, result, i))
    return done, problems


def record_stored(run_dir: Path, rows: pd.DataFrame) -> list[Recorded]:
    """Re-simulate the given stored runs (a frame of STORED_COLUMNS) and write their recordings;
    recordings on disk are kept. Refuses (InputError) a run whose identity or trajectory digest
    the present code does not reproduce, before writing any."""
    run_dir = Path(run_dir)
    out: list[Recorded] = []
    todo = []
    for row in rows.to_dict("records"):
        target = mcap_file(run_dir, row["campaign"], row["run_id"])
        if target.is_file():
            out.append(Recorded(row["run_id"], row["campaign"], target, False))
        else:
            todo.append(row)
    done, problems = resimulate_stored(run_dir, todo)
    if problems:
        raise next(iter(problems.values()))
    items = []
    for run in done:
        r = run.row
        target = mcap_file(run_dir, r["campaign"], r["run_id"])
        stored = {**r, "oracles": json.loads(r["oracles_json"])}
        items.append((target, RecordingInputs.of_batch(run.result, run.index), stored))
        out.append(Recorded(r["run_id"], r["campaign"], target, True))
    write_recordings(items)
    order = {r: i for i, r in enumerate(rows["run_id"])}
    return sorted(out, key=lambda rec: order[rec.run_id])


def most_severe(summaries: Iterable[Any], n: int) -> list[str]:
    """The run ids of the n most severe runs of each navigator (harness.severity order; ties by
    index), from campaign summaries."""
    by_nav: dict[str, list[Any]] = {}
    for s in summaries:
        if s.severity is not None:
            by_nav.setdefault(s.navigator, []).append(s)
    return [s.run_id for nav in sorted(by_nav)
            for s in sorted(by_nav[nav], key=lambda s: (s.severity.key, s.index))[:n]]
