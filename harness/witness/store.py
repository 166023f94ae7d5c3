"""Witness labels beside the stored runs, and the witness scenario files that replay them.

Run part files are never rewritten (harness.storage.parts), and a stored campaign can be
labelled later (`mvff witness --campaign DIR`), so the labels are their own small Parquet table
under the dataset, one part per labelling pass:

    DIR/dataset/witness/campaign=<name>/witness-<16 hex>.parquet

keyed by (campaign, run_id). The query layer (harness.storage.query) joins it to the `runs` view,
so `witness_label`, `witness_spec` and `witness_margins_json` read as columns of the runs table
(NULL for a run never labelled). A rerun labels only runs not labelled yet, and says so.

Each encounter's witness (or closest candidate) is written as a scenario file
`DIR/witness/<campaign>/<scenario id>.toml`, steered by `manoeuvre` with its params; the
`witness_replay` column holds that path relative to DIR, and `mvff run DIR/<it>` replays it.
"""

from __future__ import annotations

import dataclasses
import hashlib
from collections.abc import Sequence
from pathlib import Path

import pyarrow as pa

from harness.atomic_files import write_text_atomic
from harness.storage.parts import list_parts, read_part, write_part
from harness.storage.schema import WITNESS_COLUMNS, WITNESS_TABLE, check_path_token, witness_schema
from harness.witness.family import DEFAULT_GRID, WitnessGrid
from harness.witness.label import FailedRun, WitnessLabel, WitnessMode, label_failures, sample_failures
from mvff.errors import InputError
from mvff.scenario_io import scenario_to_toml

__all__ = ["label_stored", "labelled_run_ids", "replay_path", "stored_runs_to_label", "witness_table_dir",
           "write_labels"]

def witness_table_dir(run_dir: Path) -> Path:
    return Path(run_dir) / "dataset" / WITNESS_TABLE


def replay_path(campaign: str, scenario_id: str) -> Path:
    """The witness scenario file of an encounter, relative to the run directory."""
    return Path("witness") / campaign / f"{scenario_id}.toml"


def labelled_run_ids(run_dir: Path, campaign: str) -> set[str]:
    base = witness_table_dir(run_dir) / f"campaign={check_path_token(campaign, 'witness', 'campaign')}"
    ids: set[str] = set()
    for path in list_parts(base):
        ids.update(read_part(path, ["run_id"]).column("run_id").to_pylist())
    return ids


def write_labels(run_dir: Path, labels: Sequence[WitnessLabel]) -> int:
    """Store labels (the witness scenario files first, then one part per campaign); returns how
    many were written. Labels of runs already labelled are left out."""
    run_dir = Path(run_dir)
    by_campaign: dict[str, list[WitnessLabel]] = {}
    for lab in labels:
        by_campaign.setdefault(lab.campaign, []).append(lab)
    written = 0
    for campaign, labs in by_campaign.items():
        done = labelled_run_ids(run_dir, campaign)
        labs = [lab for lab in labs if lab.run_id not in done]
        if not labs:
            continue
        files: dict[str, str] = {}
        for lab in labs:
            rel = replay_path(campaign, lab.witness.scenario_id)
            if str(rel) not in files:
                write_text_atomic(run_dir / rel, scenario_to_toml(lab.witness.scenario))
                files[str(rel)] = lab.witness.scenario_id
        rows = {c.name: [] for c in WITNESS_COLUMNS}
        for lab in labs:
            w = lab.witness
            values = (lab.run_id, w.scenario_id, lab.navigator, w.label, w.spec, w.margins_json(), ",".join(w.failed),
                      w.n_candidates, str(replay_path(campaign, w.scenario_id)))
            for c, v in zip(WITNESS_COLUMNS, values):
                rows[c.name].append(v)
        table = pa.table(rows, schema=witness_schema())
        digest = hashlib.sha256("\n".join(sorted(lab.run_id for lab in labs)).encode()).hexdigest()[:16]
        path = witness_table_dir(run_dir) / f"campaign={campaign}" / f"witness-{digest}.parquet"
        if not path.exists():      # the same labels written by an interrupted pass
            write_part(path, table)
            written += len(labs)
    return written


# What labelling a stored run reads of its row.
_LABEL_COLUMNS = ("campaign", "run_id", "passed", "scenario_json", "rule_base", "oracles_name", "oracles_hash")


@dataclasses.dataclass(frozen=True)
class _Eligible:
    campaign: str
    navigator: str
    row: int            # its row in the query's table


def stored_runs_to_label(run_dir: Path, mode: str, campaign: str | None = None, sample: int | None = None
                         ) -> list[tuple[FailedRun, str | None, str]]:
    """The stored runs of `run_dir` that `mode` labels (failures, or all), each with its rule base
    name and oracle profile hash, in a stable order; view runs (navigating targets' own runs)
    are left out: a witness steers own ship. sample: at most that many per (campaign,
    navigator), drawn by `sample_failures` from all of them; only the drawn runs' scenarios are
    parsed (a 10,000-run night's 7,500 failures took 2 s to parse for a sample of 100)."""
    from harness.campaign.summary import is_target_view
    from harness.storage.restore import dataset_connection, scenario_of_row
    from harness.storage.runs import NAVIGATOR_COLUMN, dataset_dir, navigator_of, stored_runs_table

    # The columns used here, of the runs the mode selects, in the runs table's order (so the
    # sample is the same): not the whole table as dicts, most of it oracles_json. A column the
    # view lacks (`passed` is inferred from the parts: a dataset with none has no such column;
    # `rule_base` in runs stored before it) reads as missing, as the whole row's did.
    with dataset_connection(dataset_dir(run_dir)) as con:     # one connection: the views built once
        available = set(stored_runs_table(run_dir, where="false", con=con).columns)
        if "passed" not in available:
            return []
        clauses = ([] if mode != WitnessMode.FAILURES else ["NOT coalesce(passed, false)"]) + (
            [] if campaign is None else ["campaign = ?"])
        rows = stored_runs_table(run_dir, columns=[c for c in (*_LABEL_COLUMNS, NAVIGATOR_COLUMN) if c in available],
                                 where=" AND ".join(clauses) or None, params=() if campaign is None else (campaign,),
                                 con=con)
    # The sample needs each run's campaign and navigator alone: only the drawn runs are turned
    # into dicts (a night's 7,500 failures as dicts took 0.15 s of the 0.8 s this took).
    columns = {c: rows[c].tolist() for c in ("campaign", NAVIGATOR_COLUMN, "scenario_json")}
    eligible = [_Eligible(str(columns["campaign"][k]), navigator_of({NAVIGATOR_COLUMN: columns[NAVIGATOR_COLUMN][k]}), k)
                for k in range(len(rows)) if not is_target_view(columns["scenario_json"][k])]
    drawn = sample_failures(eligible, sample)
    out = []
    for e, row in zip(drawn, rows.iloc[[e.row for e in drawn]].to_dict("records")):
        scenario = scenario_of_row(row["scenario_json"], f"{run_dir}: run {row['run_id']}")
        out.append((FailedRun(str(row["run_id"]), e.campaign, e.navigator, scenario, bool(row["passed"])),
                    row.get("rule_base"), str(row["oracles_name"]) + "@" + str(row["oracles_hash"])))
    return out


def label_stored(run_dir: Path, mode: str = WitnessMode.FAILURES, sample: int | None = None, *,
                 grid: WitnessGrid = DEFAULT_GRID, campaign: str | None = None,
                 workers: int = 1, pool=None) -> tuple[list[WitnessLabel], int]:
    """Label the stored runs of `run_dir` (see `stored_runs_to_label`) that are not labelled yet,
    with the rule base and oracle profile that judged each, searched by `workers` processes (the
    same labels for any number, or by the caller's warm `pool`, harness.campaign.pool); store
    the labels. Returns (the new labels, how many runs were labelled already and skipped)."""
    from harness.pipeline import HarnessContext
    from harness.storage.runs import stored_profile

    if mode == WitnessMode.NONE:
        return [], 0
    run_dir = Path(run_dir)
    # The sample is drawn from every run the mode selects, so a rerun draws the same one.
    todo = stored_runs_to_label(run_dir, mode, campaign, sample)
    done = {c: labelled_run_ids(run_dir, c) for c in {r.campaign for r, _, _ in todo}}
    fresh = [(r, rb, prof) for r, rb, prof in todo if r.run_id not in done[r.campaign]]
    skipped = len(todo) - len(fresh)
    groups: dict[tuple[str | None, str], list[FailedRun]] = {}
    for r, rb, prof in fresh:
        groups.setdefault((rb, prof), []).append(r)
    labels: list[WitnessLabel] = []
    for (rule_base, prof), runs in groups.items():
        name, _, digest = prof.rpartition("@")
        profile = stored_profile(run_dir, name, digest)
        if profile is None:
            raise InputError(str(run_dir), "oracles", f"the oracle profile {prof} that judged the runs, kept "
                             "beside them under oracles/", "no such file")
        ctx = HarnessContext.for_rule_base(rule_base) if rule_base else HarnessContext.default()
        ctx = dataclasses.replace(ctx, oracles=profile)
        labels += label_failures(runs, ctx, grid=grid, workers=workers, pool=pool)
    write_labels(run_dir, labels)
    return labels, skipped
