"""The surveyor's checks: COLREG and voyage oracles computed from a Trajectory alone.

Each oracle has a `name` (OracleName), the `rule` it encodes and
`evaluate(trajectory, encounters, config) -> list[OracleResult]`, vectorised over the batch.
`encounters` is an (N, M) array of encounter-type strings (or enum members with those values):
head-on, crossing-give-way, crossing-stand-on, overtaking-give-way, overtaking-stand-on, static,
no-risk. Window and action definitions: harness.oracles.analysis; thresholds: an oracle
profile (harness.oracles.config, default harness/data/oracles_default.toml). A batch is
evaluated once per block (harness.oracles.evaluation.Evaluation) and every oracle judges that
one evaluation (`Oracle.judge`).
"""

from harness.oracles.analysis import EncounterAnalysis, analyse
from harness.oracles.base import Oracle
from harness.oracles.config import (
    ColregScoreConfig, OracleConfig, default_oracle_config, load_oracle_profile, oracle_config_from_dict,
    oracle_profile_option,
)
from harness.oracles.evaluate import default_oracles, evaluate_all, judge_evaluation, renumber, run_passed
from harness.oracles.evaluation import Evaluation, evaluation_blocks
from harness.oracles.give_way import EarlyAction, NoPortTurn, ReadilyApparent, StarboardFirstAction
from harness.oracles.safety import MinPassingDistance, NoCollision
from harness.oracles.stand_on import StandOnCourse, StandOnMustAct, StandOnNoPortTurn, StandOnSpeed
from harness.oracles.types import ENCOUNTER_TYPES, OracleName, OracleResult, normalise_encounters
from harness.oracles.voyage import GoalReached, ReturnToTrack, RudderAngleLimit, RudderRateLimit

__all__ = [
    "ColregScoreConfig",
    "ENCOUNTER_TYPES",
    "EarlyAction",
    "EncounterAnalysis",
    "Evaluation",
    "GoalReached",
    "MinPassingDistance",
    "NoCollision",
    "NoPortTurn",
    "Oracle",
    "OracleConfig",
    "OracleName",
    "OracleResult",
    "ReadilyApparent",
    "ReturnToTrack",
    "RudderAngleLimit",
    "RudderRateLimit",
    "StandOnCourse",
    "StandOnMustAct",
    "StandOnNoPortTurn",
    "StandOnSpeed",
    "StarboardFirstAction",
    "analyse",
    "default_oracle_config",
    "load_oracle_profile",
    "oracle_config_from_dict",
    "oracle_profile_option",
    "default_oracles",
    "evaluate_all",
    "evaluation_blocks",
    "judge_evaluation",
    "normalise_encounters",
    "renumber",
    "run_passed",
]
