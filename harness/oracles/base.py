"""The oracle interface and the one place per-run Python loops build result objects."""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from harness.oracles.analysis import EncounterAnalysis
from harness.oracles.config import OracleConfig
from harness.oracles.evaluation import Evaluation
from harness.oracles.types import RULE_BY_TYPE, OracleName, OracleResult
from mvff.errors import InputError
from mvff.sim.trajectory import Trajectory


class Oracle:
    """One check. Subclasses set name, rule, units and implement `_evaluate` on whole arrays."""

    name: ClassVar[OracleName]
    rule: ClassVar[str]
    units: ClassVar[str]

    def evaluate(self, trajectory: Trajectory, encounters: Any, config: OracleConfig,
                 analysis: EncounterAnalysis | None = None,
                 counterfactual: Trajectory | None = None) -> list[OracleResult]:
        """Results for the whole batch, run by run (and target by target within a run).

        `encounters` is (N, M): encounter-type strings (or enum members) per target slot.
        `counterfactual`: the batch's no-avoidance runs (harness.oracles.analysis).
        `analysis` may be passed to share one `analyse(...)` between oracles; the pipeline
        shares a whole `Evaluation` through `judge`.
        """
        return self.judge(Evaluation.build(trajectory, encounters, config, counterfactual, analysis))

    def judge(self, evaluation: Evaluation) -> list[OracleResult]:
        """Results for one evaluated block (harness.oracles.evaluation), run by run."""
        if evaluation.encounters is None:
            raise InputError(f"oracle {self.name.value}", "encounters",
                             "an evaluation built with encounter types", None)
        return self._evaluate(evaluation.trajectory, evaluation.encounters, evaluation.config,
                              evaluation.analysis)

    def _evaluate(self, trajectory: Trajectory, types: np.ndarray, config: OracleConfig,
                  analysis: EncounterAnalysis) -> list[OracleResult]:
        raise NotImplementedError

    # -- builders -------------------------------------------------------------------------------

    def _per_target(self, traj: Trajectory, an: EncounterAnalysis, types: np.ndarray, *,
                    applicable: np.ndarray, passed: np.ndarray, actual: np.ndarray,
                    margin: np.ndarray, t_index: np.ndarray, expected: str, threshold: float,
                    not_applicable_note: np.ndarray | str = "", note: np.ndarray | str = "",
                    rule_by_type: bool = False) -> list[OracleResult]:
        """One result per present target slot; t_index < 0 means no time."""
        na_note = np.broadcast_to(np.asarray(not_applicable_note, dtype=object), applicable.shape)
        ok_note = np.broadcast_to(np.asarray(note, dtype=object), applicable.shape)
        out = []
        for n, j in zip(*np.nonzero(an.present)):
            app = bool(applicable[n, j])
            rule = RULE_BY_TYPE.get(types[n, j], self.rule) if rule_by_type else self.rule
            ti = int(t_index[n, j])
            out.append(OracleResult(
                name=self.name, rule=rule, passed=bool(passed[n, j]) if app else True,
                expected=expected, actual=float(actual[n, j]) if app else float("nan"),
                units=self.units, margin=float(margin[n, j]) if app else float("nan"),
                t_min=float(an.t_min[ti]) if app and ti >= 0 else None,
                target=an.target_ids[n][j], applicable=app, run=int(n),
                scenario_id=traj.scenarios[n].id, threshold=threshold,
                note=str(ok_note[n, j] if app else na_note[n, j]),
            ))
        return out

    def _per_run(self, traj: Trajectory, an: EncounterAnalysis, *, applicable: np.ndarray,
                 passed: np.ndarray, actual: np.ndarray, margin: np.ndarray, t_index: np.ndarray,
                 expected: str, threshold: float, note: np.ndarray | str = "",
                 target: np.ndarray | None = None) -> list[OracleResult]:
        notes = np.broadcast_to(np.asarray(note, dtype=object), applicable.shape)
        out = []
        for n in range(traj.n_scenarios):
            app = bool(applicable[n])
            ti = int(t_index[n])
            out.append(OracleResult(
                name=self.name, rule=self.rule, passed=bool(passed[n]) if app else True,
                expected=expected, actual=float(actual[n]) if app else float("nan"),
                units=self.units, margin=float(margin[n]) if app else float("nan"),
                t_min=float(an.t_min[ti]) if app and ti >= 0 else None,
                target=None if target is None or target[n] is None else str(target[n]),
                applicable=app, run=n, scenario_id=traj.scenarios[n].id, threshold=threshold,
                note=str(notes[n]),
            ))
        return out
