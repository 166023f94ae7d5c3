"""Run every oracle over a batch and gather the verdicts per run."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from harness.oracles.analysis import analyse
from harness.oracles.base import Oracle
from harness.oracles.config import OracleConfig
from harness.oracles.give_way import EarlyAction, NoPortTurn, ReadilyApparent, StarboardFirstAction
from harness.oracles.safety import MinPassingDistance, NoCollision
from harness.oracles.stand_on import StandOnCourse, StandOnSpeed
from harness.oracles.types import OracleResult
from harness.oracles.voyage import GoalReached, ReturnToTrack, RudderAngleLimit, RudderRateLimit
from mvff.sim.trajectory import Trajectory


def default_oracles() -> tuple[Oracle, ...]:
    """The surveyor's full set, in report order."""
    return (NoCollision(), MinPassingDistance(), StarboardFirstAction(), NoPortTurn(),
            ReadilyApparent(), EarlyAction(), StandOnCourse(), StandOnSpeed(), ReturnToTrack(),
            GoalReached(), RudderAngleLimit(), RudderRateLimit())


def evaluate_all(trajectory: Trajectory, encounters: Any, config: OracleConfig | None = None,
                 oracles: Sequence[Oracle] | None = None) -> list[list[OracleResult]]:
    """Results per run: element n lists every oracle's results for run n (oracle order, then
    target order). The geometry is analysed once and shared by the oracles."""
    config = config or OracleConfig()
    oracles = default_oracles() if oracles is None else tuple(oracles)
    analysis = analyse(trajectory, config)
    per_run: list[list[OracleResult]] = [[] for _ in range(trajectory.n_scenarios)]
    for oracle in oracles:
        for result in oracle.evaluate(trajectory, encounters, config, analysis=analysis):
            per_run[result.run].append(result)
    return per_run


def run_passed(results: Sequence[OracleResult]) -> bool:
    """True iff every applicable result passed (a run with nothing applicable passes)."""
    return all(r.passed for r in results if r.applicable)
