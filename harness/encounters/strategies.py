"""Hypothesis strategies for COLREG encounters whose type holds by construction.

Every value is drawn as an integer count of display units (0.1 deg, 0.1 kn, 0.1 min, 0.01 nm,
0.01 speed ratio) offset from a nominal value, so examples shrink to simple readable cases: own
ship at the origin heading north at 15 kn, target on the type's nominal relative course (e.g. 180
for head-on, 270 for crossing-give-way), speed ratio 1 (0.5 / 1.5 for overtaking), TCPA 20 min,
DCPA 0. Geometry and guarantees are in `harness.encounters.construct`.

    from harness.encounters.strategies import encounters, multi_target_encounters
    @given(encounters(EncounterType.HEAD_ON))
    def test_x(enc): scenario = encounter_to_scenario(enc)
"""

from __future__ import annotations

import math
from typing import Sequence

from hypothesis import strategies as st

from harness.encounters.construct import (
    GENERATED_TYPES,
    TYPE_RANGES,
    GenerationConfig,
    construct_target,
    speed_ratio_range,
)
from harness.encounters.situation import Encounter, TargetSpec, encounter_to_scenario
from harness.encounters.types import EncounterType, parse_encounter_type
from mvff.errors import InputError

__all__ = ["GenerationConfig", "encounter_to_scenario", "encounters", "multi_target_encounters"]

NOMINAL_OWN_SPEED_KN = 15.0  # the paper's model's steady speed (REFERENCE section 1)
NOMINAL_TCPA_MIN = 20.0


def _scaled(draw, lo: float, hi: float, nominal: float, per_unit: int) -> float:
    """A value in [lo, hi] on a 1/per_unit grid, shrinking towards nominal (clamped into range)."""
    lo_i, hi_i = math.ceil(lo * per_unit - 1e-9), math.floor(hi * per_unit + 1e-9)
    nom_i = min(max(round(nominal * per_unit), lo_i), hi_i)
    return (nom_i + draw(st.integers(lo_i - nom_i, hi_i - nom_i))) / per_unit


def _generated_type(value: EncounterType | str, source: str) -> EncounterType:
    kind = parse_encounter_type(value, source=source, field="encounter_type")
    if kind not in GENERATED_TYPES:
        # No strategy for no-risk: it is the absence of an encounter, not a geometry.
        raise InputError(source, "encounter_type", f"one of {[t.value for t in GENERATED_TYPES]}", kind.value)
    return kind


@st.composite
def _own_ship(draw, config: GenerationConfig) -> tuple[float, float]:
    heading_deg = draw(st.integers(0, 3599)) / 10.0
    speed_kn = _scaled(draw, *config.own_speed_kn, NOMINAL_OWN_SPEED_KN, 10)
    return heading_deg, speed_kn


def _draw_target(draw, encounter_type: EncounterType, target_id: str,
                 heading_deg: float, speed_kn: float, config: GenerationConfig) -> TargetSpec:
    if encounter_type is EncounterType.STATIC:
        rel_course_deg = speed_ratio = None
    else:
        ranges = TYPE_RANGES[encounter_type]
        rel_course_deg = _scaled(draw, *ranges.rel_course_deg, ranges.nominal_rel_course_deg, 10) % 360.0
        speed_ratio = _scaled(draw, *speed_ratio_range(encounter_type, speed_kn, config), ranges.nominal_speed_ratio, 100)
    tcpa_min = _scaled(draw, *config.tcpa_min, NOMINAL_TCPA_MIN, 10)
    dcpa_nm = _scaled(draw, -config.dcpa_max_nm, config.dcpa_max_nm, 0.0, 100)
    return construct_target(
        encounter_type, target_id=target_id, own_north_nm=0.0, own_east_nm=0.0,
        own_heading_deg=heading_deg, own_speed_kn=speed_kn,
        rel_course_deg=rel_course_deg, speed_ratio=speed_ratio, tcpa_min=tcpa_min, dcpa_nm=dcpa_nm,
        config=config,
    )


@st.composite
def _encounter(draw, types: tuple[EncounterType, ...], config: GenerationConfig) -> Encounter:
    heading_deg, speed_kn = draw(_own_ship(config))
    targets = tuple(
        _draw_target(draw, t, f"t{i + 1}", heading_deg, speed_kn, config) for i, t in enumerate(types)
    )
    return Encounter(own_north_nm=0.0, own_east_nm=0.0, own_heading_deg=heading_deg,
                     own_speed_kn=speed_kn, targets=targets)


def encounters(encounter_type: EncounterType | str | None = None, *,
               config: GenerationConfig | None = None) -> st.SearchStrategy[Encounter]:
    """Single-target encounters of one type (head-on, crossing-*, overtaking-*, static), or of
    any of them when encounter_type is None."""
    cfg = config or GenerationConfig()
    if encounter_type is None:
        return st.sampled_from(GENERATED_TYPES).flatmap(lambda t: _encounter((t,), cfg))
    return _encounter((_generated_type(encounter_type, "encounters()"),), cfg)


def multi_target_encounters(*, config: GenerationConfig | None = None, min_targets: int = 2,
                            max_targets: int = 3,
                            types: Sequence[EncounterType | str] | None = None) -> st.SearchStrategy[Encounter]:
    """Encounters with min_targets..max_targets targets, each of a type drawn from `types`
    (default: all generated types, static included), all meeting the same own ship."""
    if not 1 <= min_targets <= max_targets:
        raise InputError("multi_target_encounters()", "min_targets/max_targets",
                         "1 <= min_targets <= max_targets", (min_targets, max_targets))
    cfg = config or GenerationConfig()
    pool = GENERATED_TYPES if types is None else tuple(
        _generated_type(t, "multi_target_encounters()") for t in types
    )
    kinds = st.lists(st.sampled_from(pool), min_size=min_targets, max_size=max_targets)
    return kinds.flatmap(lambda ks: _encounter(tuple(ks), cfg))
