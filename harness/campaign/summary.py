"""The compact record of one campaign run: what crosses process boundaries and what the matrix reads.

A few hundred bytes per run (identity, kind, per-oracle verdict, a few metrics), never a
trajectory, so a campaign's memory grows with its run count only by this much.

The same constructor (`summary_from_row`) reads a fresh `BatchResult.run_rows()` row and a row of
the stored `runs` table (its `oracles_json` decoded), so a resumed campaign's summaries equal
those of an uninterrupted one. Missing numbers are None, not NaN, so summaries compare equal.
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from harness.severity import Severity, row_severity
from harness.verdicts import OracleVerdict, finite_or_none, oracle_verdicts

__all__ = ["OracleVerdict", "RunSummary", "is_target_view", "matrix_kind", "oracle_verdicts", "summary_from_row"]

# A generated scenario's id: `gen-<label>-<hash12>`, the label being the generated kind (the
# single target's intended type, or `multi`; harness.encounters.situation.encounter_to_scenario).
_GENERATED_ID = re.compile(r"gen-([a-z-]+)-[0-9a-f]{12}")


def is_target_view(scenario_json: str) -> bool:
    """Whether a stored run is a navigating target's own run (its scenario's `view_of` is set,
    mvff.sim.traffic): stored and judged beside own ship's run, but not one of the campaign's
    runs, so not in its matrix (a campaign summarises the scenarios it was given only).

    A text without the key's name is not parsed: it cannot have the key (JSON writes an ASCII
    key as its letters), and an own-ship run's canonical JSON leaves `view_of` out when it is
    None. That is most rows, and parsing the whole scenario for this one key was about 0.3 s
    of a 10,000-run campaign's witness prologue (its 7,545 failed runs), run before the search."""
    if "view_of" not in scenario_json:
        return False
    return json.loads(scenario_json).get("view_of") is not None


def matrix_kind(scenario_id: str, encounter: str) -> str:
    """The compliance matrix's row of a run, for `mvff campaign` and the report alike: a
    generated scenario's kind (from its id), else the run's stored encounter type (the
    classifier's primary type). Why not the stored type for every run: with realism (currents,
    sensor noise) the classifier can call a generated head-on a crossing, which regrouped the
    report's matrix away from the campaign's."""
    match = _GENERATED_ID.fullmatch(str(scenario_id))
    return match.group(1) if match else str(encounter)


@dataclass(frozen=True, slots=True)
class RunSummary:
    """One run of a campaign.

    index: the encounter's index k in the campaign; kind: the generated kind (an encounter type,
    or `multi`), the matrix's row; encounter: the classifier's primary type of the run (what the
    stored dataset partitions by; equal to kind for single-target runs when the generator's
    guarantee holds).
    """

    index: int
    navigator: str
    run_id: str
    scenario_id: str
    kind: str
    encounter: str
    passed: bool
    collision: bool
    min_dist_nm: float | None
    colregs_score: float | None
    oracles: tuple[OracleVerdict, ...]
    severity: Severity | None = None    # harness.severity, from the run's oracle results

    def verdict(self, name: str) -> OracleVerdict | None:
        return next((v for v in self.oracles if v.name == name), None)


def summary_from_row(row: Mapping[str, Any], *, index: int, kind: str, encounter: str,
                     navigator: str, scenario_id: str) -> RunSummary:
    """A summary from a runs row: `run_id`, `collision`, `min_dist_nm`, `colregs_score` and
    either `oracles` (a list of result dicts) or `oracles_json` (the stored JSON of that list)."""
    oracles = row["oracles"] if "oracles" in row else json.loads(row["oracles_json"])
    verdicts = oracle_verdicts(oracles)
    severity = row_severity(row, oracles)
    collision = row.get("collision")
    return RunSummary(
        index=int(index), navigator=str(navigator), run_id=str(row["run_id"]),
        scenario_id=str(scenario_id), kind=str(kind), encounter=str(encounter),
        passed=all(v.passed for v in verdicts),
        collision=bool(collision) if collision is not None and collision == collision else False,
        min_dist_nm=finite_or_none(row.get("min_dist_nm")), colregs_score=finite_or_none(row.get("colregs_score")),
        oracles=verdicts, severity=severity)
