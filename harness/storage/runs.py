"""Stored runs as the nightly, the baseline and the report read them.

A run directory (what `mvff nightly` writes per night, `mvff campaign --out DIR` or `mvff run
--out DIR`) holds `dataset/` (harness.storage.RunDataset) and `mcap/<campaign>/<run id>.mcap`.
`load_stored_runs` reads the `runs` table, whose targets_json holds the per-target measurements (DCPA at the first
action, largest course alteration, ...) made when the run was judged: they are measured against
the counterfactual run, which is not stored, so they are read back rather than recomputed.
Nothing here calls the simulator.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from harness.atomic_files import write_text_atomic
from harness.metrics import STORED_TARGET_METRICS
from harness.oracles.config import OracleConfig, default_oracle_config, load_oracle_profile
from harness.severity import run_severity
from harness.storage.restore import dataset_connection
from harness.verdicts import finite_or_none
from mvff.errors import InputError

__all__ = ["NAVIGATOR_COLUMN", "RUN_AGGREGATES", "StoredRuns", "dataset_dir", "finite_or_none",
           "load_stored_runs", "mcap_file", "navigator_labels", "navigator_of", "navigator_spec_of", "profile_file",
           "stored_profile", "write_profile"]

# The stored column that names the navigator of a run. Every reader that groups, labels or
# re-runs by navigator goes through `navigator_of` (or `navigator_labels`), so that naming a navigator by more columns
# (a version, a parameter hash) is an edit here alone.
NAVIGATOR_COLUMN = "navigator"

# Per-run aggregates of per-target metrics added to the runs frame (name -> (per-target metric, how)).
RUN_AGGREGATES = {
    "min_dcpa_at_action_nm": ("dcpa_at_first_action_nm", "min"),
    "max_course_change_deg": ("max_heading_change_deg", "max"),
}
TARGET_COLUMNS = STORED_TARGET_METRICS


def dataset_dir(run_dir: Path) -> Path:
    return Path(run_dir) / "dataset"


def mcap_file(run_dir: Path, campaign: str, run_id: str) -> Path:
    """Where a run's recording is written (harness.storage.store; it may not exist: MCAP is
    selective)."""
    return Path(run_dir) / "mcap" / campaign / f"{run_id}.mcap"


def profile_file(run_dir: Path, name: str, digest: str) -> Path:
    """Where the oracle profile `name` with hash `digest` that judged stored runs is kept: the
    runs table records only its name and hash, so a profile other than the packaged default is
    written beside the runs (harness.storage.store) for the report's thresholds and re-runs."""
    return Path(run_dir) / "oracles" / f"{name}-{digest}.toml"


def write_profile(run_dir: Path, profile: OracleConfig) -> Path | None:
    """Keep a non-default profile beside the runs (once; same name and hash = same content)."""
    if profile.hash == default_oracle_config().hash:
        return None
    path = profile_file(run_dir, profile.name, profile.hash)
    if not path.is_file():
        import tomli_w

        write_text_atomic(path, tomli_w.dumps(profile.model_dump(mode="json")))
    return path


def stored_profile(run_dir: Path, name: Any, digest: Any) -> OracleConfig | None:
    """The profile that judged stored runs: the default, or the one kept beside them (None when
    it is not there); a kept file whose thresholds do not give `digest` is bad input."""
    if digest == default_oracle_config().hash:
        return default_oracle_config()
    if not isinstance(name, str) or not isinstance(digest, str):
        return None
    path = profile_file(run_dir, name, digest)
    if not path.is_file():
        return None
    profile = load_oracle_profile(path)
    if profile.hash != digest:
        raise InputError(str(path), "<file>", f"the oracle profile with hash {digest}", profile.hash)
    return profile


def navigator_of(row: Any) -> str:
    """The navigator that ran a stored run (a runs row as a dict or a pandas row)."""
    return str(row[NAVIGATOR_COLUMN])


def navigator_spec_of(row: Any) -> str:
    """What names that navigator on a command line (`--navigator`): its stored spec (a plugin's
    module or file spec), or its name for runs stored before specs were."""
    spec = row.get("navigator_spec") if hasattr(row, "get") else None
    return str(spec) if isinstance(spec, str) and spec else navigator_of(row)


def navigator_labels(runs: pd.DataFrame) -> pd.Series:
    """`navigator_of` for every row of a runs frame at once (keep the two alike)."""
    return runs[NAVIGATOR_COLUMN].astype(str)


@dataclass(frozen=True)
class StoredRuns:
    """runs: one row per (campaign, run_id): the runs table plus `oracle_results` (the parsed
    oracles_json list), `severity` (its harness.severity.Severity) and RUN_AGGREGATES; targets: one row per (campaign, run_id, target_id)."""

    run_dir: Path
    runs: pd.DataFrame
    targets: pd.DataFrame

    @property
    def n_runs(self) -> int:
        return len(self.runs)

    def select(self, mask: Any) -> "StoredRuns":
        """The runs where mask holds (a boolean sequence over `runs`), with their targets."""
        runs = self.runs[np.asarray(mask, dtype=bool)]
        keys = set(zip(runs["campaign"], runs["run_id"]))
        targets = self.targets[[k in keys for k in zip(self.targets["campaign"], self.targets["run_id"])]]
        return StoredRuns(self.run_dir, runs, targets)

    def by_navigator(self) -> list[tuple[str, "StoredRuns"]]:
        """(navigator, its runs) for every navigator that ran, in name order."""
        labels = navigator_labels(self.runs) if len(self.runs) else pd.Series([], dtype=str)
        return [(nav, self.select(labels == nav)) for nav in sorted(set(labels))]

    def by_campaign_and_navigator(self) -> list[tuple[tuple[str, str], "StoredRuns"]]:
        """((campaign, navigator), its runs), in that order."""
        if not len(self.runs):
            return []
        labels = navigator_labels(self.runs)
        keys = sorted(set(zip(self.runs["campaign"].astype(str), labels)))
        return [((c, nav), self.select((self.runs["campaign"].astype(str) == c) & (labels == nav)))
                for c, nav in keys]


def _parse_oracles(text: Any, source: str) -> list[dict[str, Any]]:
    try:
        value = json.loads(text) if isinstance(text, str) else []
    except json.JSONDecodeError as exc:
        raise InputError(source, "oracles_json", "a JSON list of oracle results", str(exc)) from None
    if not isinstance(value, list):
        raise InputError(source, "oracles_json", "a JSON list of oracle results", type(value).__name__)
    return value


def _target_frame(runs: pd.DataFrame) -> pd.DataFrame:
    """One row per stored target from the runs' targets_json (measured when the run was judged,
    against its counterfactual: harness.metrics.STORED_TARGET_METRICS)."""
    records = []
    for campaign, run_id, scenario_id, text in zip(runs["campaign"], runs["run_id"], runs["scenario_id"],
                                                   runs["targets_json"]):
        try:
            targets = json.loads(text) if isinstance(text, str) else []
        except json.JSONDecodeError as exc:
            raise InputError(f"run {run_id}", "targets_json", "a JSON list of target measurements",
                             str(exc)) from None
        for t in targets:
            missing = [c for c in ("target_id", *TARGET_COLUMNS) if c not in t]
            if missing:
                raise InputError(f"run {run_id}", "targets_json", "every stored target measurement",
                                 f"missing {missing}")
            records.append({"campaign": campaign, "run_id": run_id, "scenario_id": scenario_id,
                            "target_id": t["target_id"], "target_encounter": t.get("encounter"),
                            **{c: (np.nan if t[c] is None else t[c]) for c in TARGET_COLUMNS}})
    columns = ["campaign", "run_id", "scenario_id", "target_id", "target_encounter", *TARGET_COLUMNS]
    return pd.DataFrame.from_records(records, columns=columns)


def stored_runs_table(run_dir: str | Path, *, columns: Sequence[str] | None = None, where: str | None = None,
                      params: Sequence[Any] = (), con=None) -> pd.DataFrame:
    """The runs table under run_dir as stored, one row per run in `load_stored_runs`'s order,
    nothing parsed; the verdict columns as booleans, a missing one (NULL) not a pass (InputError
    when there is no dataset). columns: only these (default all); where: a SQL predicate on the
    runs view, with `params` bound to its `?` (a caller that needs a few columns of some runs
    need not read a night's every oracles_json); con: a connection of `dataset_connection` to
    read through (a caller making several queries opens the dataset's views once)."""
    run_dir = Path(run_dir)
    root = dataset_dir(run_dir)
    if not (root / "runs").is_dir():
        raise InputError(str(run_dir), "dataset", "a run directory holding dataset/runs "
                         "(written by mvff nightly or mvff run --out)", "no dataset/runs directory")
    with dataset_connection(root, con) as con:
        select = "*" if columns is None else ", ".join(f'"{c}"' for c in columns)
        clause = "" if where is None else f" WHERE {where}"
        sql = f"SELECT {select} FROM runs{clause} ORDER BY campaign, scenario_id, run_id"
        runs = (con.execute(sql, list(params)) if params else con.execute(sql)).df()
    for col in ("passed", "collision", "goal_reached"):
        if col in runs:
            runs[col] = runs[col].fillna(False).astype(bool)
    return runs


def load_stored_runs(run_dir: str | Path) -> StoredRuns:
    """Read every stored run under run_dir (InputError when there is no dataset)."""
    run_dir = Path(run_dir)
    root = dataset_dir(run_dir)
    runs = stored_runs_table(run_dir)
    runs["oracle_results"] = [_parse_oracles(t, f"{root}: run {r}")
                              for t, r in zip(runs["oracles_json"], runs["run_id"])]
    # Once here: the headlines, the report's sections and the failure map each rank every run
    # (a 10,000-run night computed it 8 times per run, a quarter of its report's time).
    runs["severity"] = [run_severity(results) for results in runs["oracle_results"]]
    targets = _target_frame(runs)
    for name, (metric, how) in RUN_AGGREGATES.items():
        agg = targets.groupby(["campaign", "run_id"])[metric].agg(how)   # NaN-skipping
        runs[name] = [agg.get(key, float("nan")) for key in zip(runs["campaign"], runs["run_id"])]
    return StoredRuns(run_dir, runs, targets)

