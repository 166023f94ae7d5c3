"""One block of runs as every oracle and metric reads it, built once and handed to all of them.

An `Evaluation` holds a block's trajectory, the encounter types the oracles judge by, the oracle
profile, the counterfactual (no-avoidance) runs and the one `analyse(...)` of that block. The
pipeline (harness.pipeline.judge) builds one per block and gives the same object to the oracles
(`Oracle.judge`) and to the metrics (`harness.metrics.measure`), so the geometry (ranges, CPA,
windows, alterations) is computed once per run however many checks read it.

The block's predicted CPA per target and step (`TargetCpa`, over ground, as the oracles judge
it) is what the stored tables and recordings carry (harness.storage), so a stored run never
computes CPA a second time.

Blocks bound memory: the analysis holds (runs, targets, steps) arrays, about 250 bytes per
element in all, so a few hundred 1000-step runs with a few targets stay at a few hundred MB.
Results do not depend on the block size: runs are analysed independently.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from harness.oracles.analysis import EncounterAnalysis, analyse
from harness.oracles.config import OracleConfig, default_oracle_config
from harness.oracles.types import normalise_encounters
from mvff.sim.trajectory import Trajectory

__all__ = ["DEFAULT_BLOCK_RUNS", "Evaluation", "TargetCpa", "evaluation_blocks"]

# Runs analysed at once (see the module docstring).
DEFAULT_BLOCK_RUNS = 256


@dataclass(frozen=True)
class TargetCpa:
    """The predicted CPA of every target at every step, (N, M, T) each, NaN where the target slot
    is padding or the run has ended: the analysis's own (own ship's velocity over ground, so with
    the scenario's current and wind drift), carried to the stored tables and recordings."""

    tcpa_min: np.ndarray
    dcpa_nm: np.ndarray

    @staticmethod
    def concat(blocks: Sequence["TargetCpa"]) -> "TargetCpa":
        """The blocks of one batch, in run order (one block is kept as it is, not copied)."""
        if len(blocks) == 1:
            return blocks[0]
        return TargetCpa(np.concatenate([b.tcpa_min for b in blocks]),
                         np.concatenate([b.dcpa_nm for b in blocks]))


@dataclass(frozen=True)
class Evaluation:
    """A block of runs with everything its oracles and metrics read.

    encounters: (N, M) encounter-type strings as the oracles read them ("" for padding slots),
    or None when only the metrics that need no encounter types are wanted (no COLREG score).
    """

    trajectory: Trajectory
    encounters: np.ndarray | None
    config: OracleConfig
    analysis: EncounterAnalysis
    counterfactual: Trajectory | None = None

    @staticmethod
    def build(trajectory: Trajectory, encounters: Any = None, config: OracleConfig | None = None,
              counterfactual: Trajectory | None = None,
              analysis: EncounterAnalysis | None = None) -> "Evaluation":
        """Analyse `trajectory` (unless its `analysis` is given) and normalise `encounters`."""
        config = config or default_oracle_config()
        if analysis is None:
            analysis = analyse(trajectory, config, counterfactual)
        types = None if encounters is None else normalise_encounters(encounters, analysis.present)
        return Evaluation(trajectory, types, config, analysis, counterfactual)

    @property
    def n_runs(self) -> int:
        return self.trajectory.n_scenarios

    @property
    def cpa(self) -> TargetCpa:
        return TargetCpa(self.analysis.tcpa_min, self.analysis.dcpa_nm)


def evaluation_blocks(trajectory: Trajectory, encounters: Any = None, config: OracleConfig | None = None,
                      counterfactual: Trajectory | None = None,
                      block_runs: int = DEFAULT_BLOCK_RUNS) -> Iterator[tuple[int, Evaluation]]:
    """(first run of the block, its Evaluation) for consecutive blocks of `block_runs` runs; an
    empty batch is one empty block."""
    config = config or default_oracle_config()
    types = None if encounters is None else np.asarray(encounters, dtype=object)
    n = trajectory.n_scenarios
    size = max(1, block_runs)
    for start in range(0, max(n, 1), size):
        stop = min(n, start + size)
        whole = (start, stop) == (0, n)
        rows = slice(start, stop)
        yield start, Evaluation.build(
            trajectory if whole else trajectory.select(rows),
            types if whole or types is None else types[rows],
            config,
            counterfactual if whole or counterfactual is None else counterfactual.select(rows))
