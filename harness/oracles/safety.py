"""Range oracles: no collision, minimum passing distance. They apply to every present target."""

from __future__ import annotations

import numpy as np

from harness.oracles.analysis import EncounterAnalysis
from harness.trajectory_geometry import first_true
from harness.oracles.base import Oracle
from harness.oracles.collision import min_clearance_nm
from harness.oracles.config import CollisionRule, OracleConfig
from harness.oracles.types import OracleName, OracleResult
from mvff.sim.trajectory import Trajectory


class NoCollision(Oracle):
    """No collision under the profile's collision rule (harness.oracles.collision).

    centre-distance (the default): the achieved minimum range over active steps exceeds
    `collision_dist_nm`; actual: achieved minimum range, nm; margin = actual - collision_dist_nm.
    hull-overlap / ship-domain: the minimum signed clearance (hull to hull, or range beyond own
    ship's domain) over active steps is > 0; actual = margin = that clearance, nm.
    t_min: the first step that collided, or the step of the minimum when passed.
    """

    name = OracleName.NO_COLLISION
    rule = "—"
    units = "nm"

    def _evaluate(self, traj: Trajectory, types: np.ndarray, config: OracleConfig,
                  an: EncounterAnalysis) -> list[OracleResult]:
        if config.collision.rule is CollisionRule.CENTRE_DISTANCE:
            limit = config.collision_dist_nm
            passed = an.min_dist_nm > limit
            _, i_hit = first_true(an.valid & (np.nan_to_num(an.dist_nm, nan=np.inf) <= limit))
            return self._per_target(
                traj, an, types, applicable=an.present, passed=passed, actual=an.min_dist_nm,
                margin=an.min_dist_nm - limit, t_index=np.where(passed, an.i_cpa, i_hit),
                expected=f"> {limit:g}", threshold=limit)
        clearance, least, i_hit = min_clearance_nm(traj, an.dist_nm, an.valid, config)
        i_least = np.argmin(np.where(an.valid, clearance, np.inf), axis=-1)
        passed = least > 0.0
        return self._per_target(
            traj, an, types, applicable=an.present, passed=passed, actual=least, margin=least,
            t_index=np.where(passed, i_least, i_hit),
            expected=f"{config.collision.rule.value} clearance > 0", threshold=0.0,
            note=config.collision.describe(config.collision_dist_nm))


class MinPassingDistance(Oracle):
    """The achieved minimum range over active steps is at least `min_passing_dist_nm`.

    Rule 8(d): pass at a safe distance. actual: achieved minimum range, nm; margin = actual -
    min_passing_dist_nm; t_min: first step with range below it, or the CPA when passed.
    """

    name = OracleName.MIN_PASSING_DISTANCE
    rule = "Rule 8(d)"
    units = "nm"

    def _evaluate(self, traj: Trajectory, types: np.ndarray, config: OracleConfig,
                  an: EncounterAnalysis) -> list[OracleResult]:
        limit = config.min_passing_dist_nm
        passed = an.min_dist_nm >= limit
        _, i_hit = first_true(an.valid & (np.nan_to_num(an.dist_nm, nan=np.inf) < limit))
        return self._per_target(
            traj, an, types, applicable=an.present, passed=passed, actual=an.min_dist_nm,
            margin=an.min_dist_nm - limit, t_index=np.where(passed, an.i_cpa, i_hit),
            expected=f">= {limit:g}", threshold=limit)
