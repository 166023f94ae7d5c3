"""Stored runs simulated again and checked against what was stored (`mvff replay`).

A run's row holds its scenario, the context that ran it (rule base, oracle profile, code
version), its trajectory digest and its oracle results; its steps are kept only for a bounded
set of runs (`--steps`). Replaying a run simulates it again in the context it names
(`record.resimulate_stored`, the path `mvff record` takes), refuses it when the present code does
not give the same run identity or the same trajectory digest (the code that simulates it has
changed: exit 2, naming the run, the field and both values), and then compares the oracle results
the present code gives with the stored ones, result by result and number by number, exactly (the
same code on the same trajectory must give the same floats). With `out`, the replayed runs are
stored there with every step kept, so the steps of any run can be had later, checked.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from harness.storage.dataset import ROW_KEYS, oracles_json
from harness.storage.record import resimulate_stored
from harness.storage.runs import dataset_dir

__all__ = ["Replayed", "oracle_differences", "replay_stored"]


@dataclass(frozen=True)
class Replayed:
    campaign: str
    run_id: str
    digest: str
    n_results: int
    differences: tuple[str, ...]     # empty: the oracle results are the stored ones

    @property
    def identical(self) -> bool:
        return not self.differences


def _key(result: Mapping[str, Any]) -> tuple[str, str]:
    return str(result.get("name")), str(result.get("target"))


def oracle_differences(stored: Sequence[Mapping[str, Any]], now: Sequence[Mapping[str, Any]]) -> list[str]:
    """What differs between two runs' oracle results, one line per result and field, keyed by
    oracle and target; the keys the stored row holds once (`ROW_KEYS`) are not compared."""
    def by_key(results):
        return {_key(r): {k: v for k, v in r.items() if k not in ROW_KEYS} for r in results}

    a, b = by_key(stored), by_key(now)
    lines = [f"{name} (target {target}): stored, not given now" for name, target in sorted(a.keys() - b.keys())]
    lines += [f"{name} (target {target}): given now, not stored" for name, target in sorted(b.keys() - a.keys())]
    for key in sorted(a.keys() & b.keys()):
        for field in sorted(a[key].keys() | b[key].keys()):
            if a[key].get(field) != b[key].get(field):
                lines.append(f"{key[0]} (target {key[1]}): {field} stored {a[key].get(field)!r}, "
                             f"now {b[key].get(field)!r}")
    return lines


def replay_stored(run_dir: Path, rows: pd.DataFrame, out: Path | None = None) -> list[Replayed]:
    """Replay the given stored runs (a frame of record.STORED_COLUMNS); raises the first refusal
    (InputError) before storing anything. With `out`, stores the replayed runs there (steps of
    every run kept, no recordings), campaign by campaign as they were stored."""
    from harness.storage.dataset import RunDataset
    from harness.storage.store import McapSelection, StepsSelection, store_batch

    # Campaign by campaign, so that each simulated batch holds one campaign's runs (and is
    # stored as that campaign's, with `out`).
    by_campaign = {c: group for c, group in rows.groupby("campaign", sort=True)}
    simulated = {}
    for campaign, group in by_campaign.items():
        done, problems = resimulate_stored(Path(run_dir), group.to_dict("records"))
        if problems:
            raise next(iter(problems.values()))
        simulated[campaign] = done
    replayed = []
    for done in simulated.values():
        fresh: dict[int, list[dict[str, Any]]] = {}
        for run in done:
            batch_rows = fresh.setdefault(id(run.result), run.result.run_rows())
            now = json.loads(oracles_json(batch_rows[run.index]["oracles"]))
            stored = json.loads(run.row["oracles_json"])
            replayed.append(Replayed(run.row["campaign"], run.row["run_id"], run.row["trajectory_digest"], len(now),
                                     tuple(oracle_differences(stored, now))))
    if out is not None:
        dataset = RunDataset(dataset_dir(Path(out)))
        for campaign, done in simulated.items():
            results = {id(run.result): run.result for run in done}
            for n, result in enumerate(results.values()):
                store_batch(Path(out), dataset, result, campaign=campaign, part_name=f"replay-{n:04d}",
                            mcap=McapSelection.NONE, steps=StepsSelection.ALL)
    order = {r: i for i, r in enumerate(rows["run_id"])}
    return sorted(replayed, key=lambda r: order[r.run_id])
