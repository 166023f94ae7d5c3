"""The baseline: a small, reviewable JSON summary of accepted results, compared every night.

One entry per (group, scenario id), keyed `<group>/<scenario id>`: whether the run passed,
each applicable oracle's verdict, and the metrics in `BASELINE_METRICS` with the absolute
tolerances they are compared at (stored in the file so a change of tolerance is reviewed with
the results). Entries are keyed by scenario, not by run id: a run id changes with the
navigator or the rule base, and exactly those changes are what the comparison is for.
The group is the campaign name for a frozen suite (`suite-paper`) and `generated` for the
generated campaign, whose stored name carries the profile and count (`ci-s0-n70`): encounter k
of a seed is the same whatever the count and its scenario id names its content, so a short
night compares its generated runs with those of a long night's baseline.

The file is written with sorted keys and one item per line so that `git diff` shows which
scenarios changed. It is accepted on purpose with `mvff baseline update`; `schema_version`
guards readers against files of another layout.
"""

from __future__ import annotations

import json
from datetime import datetime, timezone
from collections.abc import Mapping
from pathlib import Path
from typing import Literal

from pydantic import Field, ValidationError, field_validator

from harness.atomic_files import write_json_atomic
from harness.storage.runs import StoredRuns, finite_or_none, navigator_of
from harness.verdicts import oracle_verdicts
from mvff.errors import InputError, raise_validation
from mvff.strict import FrozenModel

__all__ = ["BASELINE_METRICS", "BASELINE_SCHEMA_VERSION", "Baseline", "BaselineEntry",
           "DEFAULT_BASELINE_PATH", "GENERATED_GROUP", "MetricTolerances", "baseline_entries", "baseline_from_runs",
           "entry_key", "load_baseline", "write_baseline"]

BASELINE_SCHEMA_VERSION = 1
# Relative to the working directory (the repository root in CI): a committed file next to the
# committed report assets, outside the per-night output tree reports/nightly/.
DEFAULT_BASELINE_PATH = Path("reports/baseline.json")


class MetricTolerances(FrozenModel):
    """Absolute drift allowed per metric before the nightly fails.

    Runs are deterministic, so on one machine a metric is either identical or the behaviour
    changed; the tolerances absorb cross-platform floating-point noise (orders of magnitude
    smaller) while still catching a change far below every oracle threshold.
    """

    # Half the 0.1 nm collision distance and a tenth of the 0.5 nm minimum passing distance
    # (harness.oracles.OracleConfig): a ~90 m change of the closest approach.
    min_dist_nm: float = Field(0.05, ge=0.0)
    # Same scale for the predicted miss distance when the first action was taken.
    min_dcpa_at_action_nm: float = Field(0.05, ge=0.0)
    # The 2 deg minimum detectable course change (REFERENCE section 3, Woerner/NTNU).
    max_course_change_deg: float = Field(2.0, ge=0.0)
    # The COLREG score lives in [0, 1]; 0.05 is a quarter of the smallest penalty weight in
    # use (0.2, head-on delay, harness.oracles.ColregScoreConfig).
    colregs_score: float = Field(0.05, ge=0.0)

    def of(self, metric: str) -> float:
        return float(getattr(self, metric))


BASELINE_METRICS: tuple[str, ...] = tuple(MetricTolerances.model_fields)


class BaselineEntry(FrozenModel):
    group: str
    campaign: str
    scenario_id: str
    run_id: str
    navigator: str
    encounter: str
    passed: bool
    oracles: dict[str, bool]                  # applicable oracles only
    metrics: dict[str, float | None]          # BASELINE_METRICS; None = not defined for the run


class Baseline(FrozenModel):
    schema_version: Literal[1] = BASELINE_SCHEMA_VERSION
    created_utc: str
    source: str                                # the night (or run directory) it was taken from
    code_versions: list[str]
    rule_base_hashes: list[str]
    tolerances: MetricTolerances = MetricTolerances()
    entries: dict[str, BaselineEntry]

    @field_validator("entries")
    @classmethod
    def _keys_match(cls, entries: dict[str, BaselineEntry]) -> dict[str, BaselineEntry]:
        for key, e in entries.items():
            if key != entry_key(e.group, e.scenario_id):
                raise ValueError(f"entry key {key!r} is not '<group>/<scenario_id>' of its entry")
        return entries


GENERATED_GROUP = "generated"


def entry_key(group: str, scenario_id: str) -> str:
    return f"{group}/{scenario_id}"


def baseline_entries(stored: StoredRuns, groups: Mapping[str, str] | None = None) -> dict[str, BaselineEntry]:
    """The entries the stored runs would have in a baseline (one run per scenario and group).

    groups: campaign name -> group (default: the campaign name itself)."""
    runs = stored.runs
    groups = groups or {}
    entries: dict[str, BaselineEntry] = {}
    for row in runs.to_dict("records"):
        group = groups.get(row["campaign"], row["campaign"])
        key = entry_key(group, row["scenario_id"])
        if key in entries:
            raise InputError(str(stored.run_dir), "runs", "one run per scenario id and campaign "
                             "(store different navigators in different directories)", key)
        entries[key] = BaselineEntry(
            group=group, campaign=row["campaign"], scenario_id=row["scenario_id"], run_id=row["run_id"],
            navigator=navigator_of(row), encounter=str(row["encounter"]), passed=bool(row["passed"]),
            oracles={v.name: v.passed for v in oracle_verdicts(row["oracle_results"])},
            metrics={m: finite_or_none(row.get(m)) for m in BASELINE_METRICS})
    return entries


def baseline_from_runs(stored: StoredRuns, *, source: str, groups: Mapping[str, str] | None = None,
                       tolerances: MetricTolerances | None = None) -> Baseline:
    runs = stored.runs
    return Baseline(
        created_utc=datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
        source=source,
        code_versions=sorted(set(map(str, runs.get("code_version", [])))),
        rule_base_hashes=sorted(set(map(str, runs.get("rule_base_hash", [])))),
        tolerances=tolerances or MetricTolerances(),
        entries=baseline_entries(stored, groups))


def load_baseline(path: str | Path) -> Baseline:
    """Read and validate a baseline; InputError naming the file for anything else."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(str(path), "<file>", "an existing baseline JSON file (create one with "
                         "`mvff baseline update`)", "no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(str(path), "<file>", "a readable UTF-8 baseline JSON file", str(exc)) from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(str(path), "<json>", "valid JSON", f"{exc.msg} at line {exc.lineno}") from None
    if isinstance(data, dict) and data.get("schema_version") != BASELINE_SCHEMA_VERSION:
        raise InputError(str(path), "schema_version", str(BASELINE_SCHEMA_VERSION), data.get("schema_version"))
    try:
        return Baseline.model_validate(data)
    except ValidationError as exc:
        raise_validation(str(path), exc)
    raise AssertionError("unreachable")


def write_baseline(path: str | Path, baseline: Baseline) -> Path:
    """Write atomically, sorted keys and one item per line (diff-friendly)."""
    return write_json_atomic(path, baseline.model_dump(mode="json"))
