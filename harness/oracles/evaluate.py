"""Run every oracle over a batch and gather the verdicts per run."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

from harness.oracles.base import Oracle
from harness.oracles.config import OracleConfig
from harness.oracles.evaluation import DEFAULT_BLOCK_RUNS, Evaluation, evaluation_blocks
from harness.oracles.give_way import EarlyAction, NoPortTurn, ReadilyApparent, StarboardFirstAction
from harness.oracles.safety import MinPassingDistance, NoCollision
from harness.oracles.stand_on import StandOnCourse, StandOnMustAct, StandOnNoPortTurn, StandOnSpeed
from harness.oracles.types import OracleResult
from harness.oracles.voyage import GoalReached, ReturnToTrack, RudderAngleLimit, RudderRateLimit
from mvff.sim.trajectory import Trajectory


def default_oracles() -> tuple[Oracle, ...]:
    """The surveyor's full set, in report order."""
    return (NoCollision(), MinPassingDistance(), StarboardFirstAction(), NoPortTurn(),
            ReadilyApparent(), EarlyAction(), StandOnCourse(), StandOnSpeed(), StandOnMustAct(),
            StandOnNoPortTurn(), ReturnToTrack(),
            GoalReached(), RudderAngleLimit(), RudderRateLimit())


def judge_evaluation(evaluation: Evaluation, oracles: Sequence[Oracle] | None = None
                     ) -> list[list[OracleResult]]:
    """Results per run of one evaluated block (runs numbered within the block)."""
    oracles = default_oracles() if oracles is None else tuple(oracles)
    per_run: list[list[OracleResult]] = [[] for _ in range(evaluation.n_runs)]
    for oracle in oracles:
        for result in oracle.judge(evaluation):
            per_run[result.run].append(result)
    return per_run


def renumber(results: Sequence[Sequence[OracleResult]], start: int) -> list[list[OracleResult]]:
    """A block's results with their run numbers shifted by the block's first run."""
    if not start:
        return [list(rs) for rs in results]
    return [[_shifted(r, start) for r in rs] for rs in results]


def _shifted(result: OracleResult, start: int) -> OracleResult:
    """`dataclasses.replace(result, run=result.run + start)`: a copy of its fields with the run
    changed. replace re-runs the frozen dataclass's __init__ over its 14 fields, 9.7 against
    1.5 us a result, for every result of every block after a batch's first (about 1 % of a
    campaign's samples); OracleResult has no __post_init__ to skip, and another class (an
    oracle's own subclass) takes replace."""
    if type(result) is not OracleResult:
        return dataclasses.replace(result, run=result.run + start)
    out = object.__new__(OracleResult)
    out.__dict__.update(result.__dict__)
    out.__dict__["run"] = result.run + start
    return out


def evaluate_all(trajectory: Trajectory, encounters: Any, config: OracleConfig | None = None,
                 oracles: Sequence[Oracle] | None = None,
                 block_runs: int = DEFAULT_BLOCK_RUNS,
                 counterfactual: Trajectory | None = None) -> list[list[OracleResult]]:
    """Results per run: element n lists every oracle's results for run n (oracle order, then
    target order). The batch is evaluated once per block of `block_runs` runs
    (harness.oracles.evaluation) and shared by the oracles. `counterfactual`: the no-avoidance
    runs, one per run (harness.pipeline)."""
    per_run: list[list[OracleResult]] = []
    for start, evaluation in evaluation_blocks(trajectory, encounters, config, counterfactual, block_runs):
        per_run += renumber(judge_evaluation(evaluation, oracles), start)
    return per_run


def run_passed(results: Sequence[OracleResult]) -> bool:
    """True iff every applicable result passed (a run with nothing applicable passes)."""
    return all(r.passed for r in results if r.applicable)
