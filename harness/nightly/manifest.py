"""`night.json`: what a night ran, with what, and its headline; the nights under one output root
form the history the report's trend table reads."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import ValidationError

from harness.atomic_files import write_json_atomic
from harness.storage.runs import StoredRuns
from harness.severity import DEFAULT_NEAR_MISS_NM, frame_severities, most_severe, run_severity
from harness.verdicts import oracle_verdicts
from mvff.errors import InputError, raise_validation
from mvff.strict import FrozenModel

__all__ = ["MANIFEST_NAME", "CampaignRecord", "Headline", "HistoryEntry", "NightManifest", "OracleRate",
           "headline_of", "list_nights", "load_manifest", "oracle_rates_of", "write_manifest"]

MANIFEST_NAME = "night.json"
MANIFEST_SCHEMA_VERSION = 1


class Headline(FrozenModel):
    runs: int
    passed: int
    failed: int
    pass_rate: float | None
    collisions: int
    # The most severe run (harness.severity: class, then margin / threshold), its deciding
    # oracle and that oracle's own margin and units; worst_ratio is the normalised margin.
    worst_margin: float | None
    worst_run_id: str | None
    worst_oracle: str | None
    worst_units: str | None = None
    worst_severity: str | None = None
    worst_ratio: float | None = None


def headline_of(stored: StoredRuns, campaign: str | None = None,
                near_miss_dist_nm: float = DEFAULT_NEAR_MISS_NM) -> Headline:
    runs = stored.runs if campaign is None else stored.runs[stored.runs["campaign"] == campaign]
    n = len(runs)
    passed = int(runs["passed"].sum()) if n else 0
    if near_miss_dist_nm == DEFAULT_NEAR_MISS_NM:
        severities = frame_severities(runs)     # ranked once when the runs were loaded, where they were
    else:
        severities = [run_severity(results, near_miss_dist_nm) for results in runs["oracle_results"]]
    found = most_severe(zip(runs["run_id"], severities))
    collisions = int(np.sum(runs["collision"].to_numpy(dtype=bool))) if n and "collision" in runs else 0
    if found is None or found[1].oracle is None:
        worst = dict(worst_margin=None, worst_run_id=None, worst_oracle=None)
    else:
        run_id, sev = found
        worst = dict(worst_margin=sev.margin, worst_run_id=str(run_id), worst_oracle=sev.oracle,
                     worst_units=sev.units, worst_severity=sev.label, worst_ratio=sev.ratio)
    return Headline(runs=n, passed=passed, failed=n - passed, pass_rate=passed / n if n else None,
                    collisions=collisions, **worst)


class OracleRate(FrozenModel):
    """One oracle's verdicts over one navigator's runs of a night: the report's per-oracle trend."""

    navigator: str
    oracle: str
    runs: int                        # runs the oracle applied to
    passed: int


def oracle_rates_of(stored: StoredRuns) -> list[OracleRate]:
    """Per navigator and oracle, the runs it applied to and how many passed (harness.verdicts:
    a per-target oracle's verdict covers all of a run's targets), over the compliance matrix's
    rows: its `all` column, night by night."""
    from harness.campaign.summary import is_target_view

    counts: dict[tuple[str, str], list[int]] = {}
    for nav, runs in stored.by_navigator():
        for results, scenario_json in zip(runs.runs["oracle_results"], runs.runs["scenario_json"]):
            if is_target_view(scenario_json):
                continue          # as in the compliance matrix: own ship's runs only
            for v in oracle_verdicts(results):
                c = counts.setdefault((nav, v.name), [0, 0])
                c[0] += 1
                c[1] += int(v.passed)
    return [OracleRate(navigator=n, oracle=o, runs=r, passed=p) for (n, o), (r, p) in sorted(counts.items())]


class CampaignRecord(FrozenModel):
    """One campaign of a night: a frozen suite (directory of scenario files) or the generated one."""

    campaign: str
    group: str                       # the baseline group (harness.nightly.baseline)
    kind: Literal["suite", "generated"]
    source: str                      # the suite directory as given, or the generator's command
    n_scenarios: int
    seed: int | None = None
    headline: Headline | None = None


class NightManifest(FrozenModel):
    schema_version: Literal[1] = MANIFEST_SCHEMA_VERSION
    night_id: str
    profile: str
    seed: int
    navigator: str | None
    command_line: str
    started_utc: str
    finished_utc: str
    wall_time_s: float
    code_version: str
    rule_base_hash: str
    versions: dict[str, str]
    campaigns: list[CampaignRecord]
    headline: Headline
    baseline_status: str
    baseline_path: str | None
    changes: dict[str, int]
    exit_code: int
    # Absent from nights written before the per-oracle trend: they show in the headline trend only.
    oracle_rates: list[OracleRate] = []

    def groups(self) -> dict[str, str]:
        return {c.campaign: c.group for c in self.campaigns}


class HistoryEntry(FrozenModel):
    night_id: str
    path: str
    manifest: NightManifest | None
    problem: str | None = None


def write_manifest(night_dir: Path, manifest: NightManifest) -> Path:
    return write_json_atomic(Path(night_dir) / MANIFEST_NAME, manifest.model_dump(mode="json"))


def load_manifest(path: str | Path) -> NightManifest:
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        return NightManifest.model_validate(data)
    except FileNotFoundError:
        raise InputError(str(path), "<file>", "a night manifest", "no such file") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError(str(path), "<json>", "a readable JSON night manifest", str(exc)) from None
    except ValidationError as exc:
        raise_validation(str(path), exc)
    raise AssertionError("unreachable")


def list_nights(root: str | Path) -> list[HistoryEntry]:
    """Every night under root (subdirectories holding night.json), oldest first; a manifest that
    does not read is listed with its problem rather than hiding the rest of the history."""
    root = Path(root)
    out = []
    for path in sorted(root.glob(f"*/{MANIFEST_NAME}")):
        try:
            out.append(HistoryEntry(night_id=path.parent.name, path=str(path.parent), manifest=load_manifest(path)))
        except InputError as exc:
            out.append(HistoryEntry(night_id=path.parent.name, path=str(path.parent), manifest=None,
                                    problem=str(exc)))
    return out
