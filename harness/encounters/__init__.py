"""COLREG encounters seen from own ship: vocabulary, CPA, classifier, generators.

The Hypothesis strategies (`encounters`, `multi_target_encounters`) are imported on first use so
the rest of the package does not need Hypothesis installed.
"""

from harness.encounters.classify import ClassificationConfig, classify, classify_sectors, relative_bearings
from harness.encounters.construct import GENERATED_TYPES, TYPE_RANGES, GenerationConfig, construct_target
from harness.encounters.cpa import cpa, cpa_from_courses
from harness.encounters.situation import (
    Encounter,
    EncounterParams,
    TargetSpec,
    classify_encounter,
    encounter_to_scenario,
    parse_generated_id,
)
from harness.encounters.types import (
    COLREG_TYPES,
    ENCOUNTER_CODES,
    ENCOUNTER_TYPES_BY_CODE,
    EncounterType,
    decode_codes,
    encode_types,
    encounter_code,
    encounter_type,
    parse_encounter_type,
)

_STRATEGIES = ("encounters", "multi_target_encounters")

__all__ = [
    "COLREG_TYPES",
    "ENCOUNTER_CODES",
    "ENCOUNTER_TYPES_BY_CODE",
    "GENERATED_TYPES",
    "TYPE_RANGES",
    "ClassificationConfig",
    "Encounter",
    "EncounterParams",
    "EncounterType",
    "GenerationConfig",
    "TargetSpec",
    "classify",
    "classify_encounter",
    "classify_sectors",
    "construct_target",
    "cpa",
    "cpa_from_courses",
    "decode_codes",
    "encode_types",
    "encounter_code",
    "encounter_to_scenario",
    "encounter_type",
    "parse_encounter_type",
    "parse_generated_id",
    "relative_bearings",
    *_STRATEGIES,
]


def __getattr__(name: str):
    if name in _STRATEGIES:
        from harness.encounters import strategies

        return getattr(strategies, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
