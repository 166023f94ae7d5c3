"""How bad a run is, without comparing nautical miles with degrees: the one severity order.

Oracle margins carry their oracle's units (nm, deg, min, deg/min), so "the smallest margin" over
oracles ranks a 40 deg stand-on deviation above a collision. Runs are ordered instead by

1. severity class: a collision (no-collision failed), then a near miss (closest range below
   `near_miss_dist_nm` without colliding), then each failed oracle kind in `FAILURE_ORDER`
   (safety, then the give-way and stand-on rules, then voyage and actuator checks; an oracle
   name not listed comes after them), then runs that passed;
2. within a class, the margin normalised by that oracle's own threshold (margin / |threshold|,
   dimensionless; -1 = violated by the whole threshold). A result without a threshold (the
   rudder checks, whose limit is per ship model) is normalised by |actual| + |margin|, the size
   of the quantities it compares. Smaller (more negative) is worse.

Used by the MCAP selection (harness.storage.store), the nightly headline (harness.nightly.manifest), the
report's worst cases and the campaign summaries, so they agree on what "worst" is. Safety
failures (collision, near miss, minimum passing distance) are what must always be recorded.
Works on `OracleResult` objects and on their stored dicts (`OracleResult.to_dict`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from harness.oracles import OracleName
from harness.verdicts import finite_or_none

COLLISION_LABEL = "collision"
NEAR_MISS_LABEL = "near miss"
PASSED_LABEL = "passed"

# Failed oracle kinds after collision and near miss, most severe first.
FAILURE_ORDER: tuple[str, ...] = tuple(n.value for n in (
    OracleName.MIN_PASSING_DISTANCE,
    OracleName.STARBOARD_FIRST_ACTION,
    OracleName.NO_PORT_TURN,
    OracleName.READILY_APPARENT,
    OracleName.EARLY_ACTION,
    OracleName.STAND_ON_COURSE,
    OracleName.STAND_ON_SPEED,
    OracleName.STAND_ON_MUST_ACT,
    OracleName.STAND_ON_NO_PORT_TURN,
    OracleName.RETURN_TO_TRACK,
    OracleName.GOAL_REACHED,
    OracleName.RUDDER_ANGLE_LIMIT,
    OracleName.RUDDER_RATE_LIMIT,
))
_RANK_COLLISION, _RANK_NEAR_MISS = 0, 1
_RANK_FIRST_FAILURE = 2
_RANK_OTHER_FAILURE = _RANK_FIRST_FAILURE + len(FAILURE_ORDER)
_RANK_PASSED = _RANK_OTHER_FAILURE + 1
# Ranks at or below this are safety failures: always recorded.
_RANK_LAST_SAFETY = _RANK_FIRST_FAILURE + FAILURE_ORDER.index(OracleName.MIN_PASSING_DISTANCE.value)


@dataclass(frozen=True, order=False)
class Severity:
    """A run's severity: its class (rank and label), the deciding oracle result's normalised
    margin (None: nothing finite to normalise), and that result's own margin, units and target."""

    rank: int
    label: str
    ratio: float | None
    oracle: str | None
    margin: float | None
    units: str
    target: str | None

    @property
    def key(self) -> tuple[int, float]:
        """Sort key: smaller is worse."""
        return (self.rank, math.inf if self.ratio is None else self.ratio)

    @property
    def is_safety_failure(self) -> bool:
        return self.rank <= _RANK_LAST_SAFETY

    @property
    def collision(self) -> bool:
        return self.rank == _RANK_COLLISION

    def describe(self) -> str:
        """e.g. "collision: no-collision margin -0.09 nm (-0.9 x threshold)"."""
        if self.oracle is None:
            return self.label
        margin = "" if self.margin is None else f" margin {self.margin:+.3g} {self.units}".rstrip()
        ratio = "" if self.ratio is None else f" ({self.ratio:+.2f} x threshold)"
        return f"{self.label}: {self.oracle}{margin}{ratio}"


def _get(result: Any, key: str) -> Any:
    if isinstance(result, Mapping):
        return result.get(key)
    value = getattr(result, key, None)
    return getattr(value, "value", value)


def _finite(value: Any) -> float | None:
    # A boolean is a verdict, not a number to rank by.
    return None if isinstance(value, bool) else finite_or_none(value)


def normalised_margin(result: Any) -> float | None:
    """margin / |threshold| (or / (|actual| + |margin|) without a threshold); None if not finite."""
    margin = _finite(_get(result, "margin"))
    if margin is None:
        return None
    threshold = _finite(_get(result, "threshold"))
    if threshold:
        return margin / abs(threshold)
    actual = _finite(_get(result, "actual"))
    scale = abs(margin) + (abs(actual) if actual is not None else 0.0)
    return margin / scale if scale > 0.0 else 0.0


def _failure_rank(name: str) -> int:
    if name == OracleName.NO_COLLISION.value:
        return _RANK_COLLISION
    if name in FAILURE_ORDER:
        return _RANK_FIRST_FAILURE + FAILURE_ORDER.index(name)
    return _RANK_OTHER_FAILURE


def _label(rank: int, name: str | None) -> str:
    if rank == _RANK_COLLISION:
        return COLLISION_LABEL
    if rank == _RANK_NEAR_MISS:
        return NEAR_MISS_LABEL
    if rank == _RANK_PASSED:
        return PASSED_LABEL
    return f"failed {name}"


# ColregScoreConfig.near_miss_dist_nm's default, which every stored-run reader ranks with.
DEFAULT_NEAR_MISS_NM = 0.25


def row_severity(row: Mapping[str, Any], results: Iterable[Any] | None = None) -> Severity:
    """The severity of a stored runs row: its `severity` column, computed once when the runs were
    loaded (harness.storage.runs.load_stored_runs), else from `results` (default: the row's
    `oracle_results`)."""
    sev = row.get("severity")
    if isinstance(sev, Severity):
        return sev
    return run_severity(row["oracle_results"] if results is None else results)


def frame_severities(runs: Any) -> list[Severity]:
    """`row_severity` of every row of a stored runs frame (pandas), in its order."""
    columns = [c for c in ("severity", "oracle_results") if c in runs]
    return [row_severity(row) for row in runs[columns].to_dict("records")]


def run_severity(results: Iterable[Any], near_miss_dist_nm: float = DEFAULT_NEAR_MISS_NM) -> Severity:
    """The severity of one run from its oracle results (objects or dicts); see the module.

    near_miss_dist_nm: the near-miss range (ColregScoreConfig.near_miss_dist_nm, 0.25 nm).
    """
    applicable = [r for r in results if _get(r, "applicable") is not False]
    candidates: list[tuple[tuple[int, float], int, Any, float | None]] = []
    for r in applicable:
        name = str(_get(r, "name"))
        ratio = normalised_margin(r)
        if not _get(r, "passed"):
            rank = _failure_rank(name)
        elif name == OracleName.NO_COLLISION.value and (d := _finite(_get(r, "actual"))) is not None \
                and d < near_miss_dist_nm:
            rank = _RANK_NEAR_MISS
            ratio = (d - near_miss_dist_nm) / near_miss_dist_nm
        else:
            rank = _RANK_PASSED
        candidates.append(((rank, math.inf if ratio is None else ratio), rank, r, ratio))
    if not candidates:
        return Severity(_RANK_PASSED, PASSED_LABEL, None, None, None, "", None)
    _, rank, r, ratio = min(candidates, key=lambda c: c[0])
    name = str(_get(r, "name"))
    return Severity(rank, _label(rank, name), ratio, name, _finite(_get(r, "margin")),
                    str(_get(r, "units") or ""), _get(r, "target"))


def most_severe(severities: Iterable[tuple[Any, Severity]]) -> tuple[Any, Severity] | None:
    """The (item, severity) pair with the worst severity; ties keep the first."""
    best = None
    for item, sev in severities:
        if best is None or sev.key < best[1].key:
            best = (item, sev)
    return best
