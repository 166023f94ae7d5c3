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
from harness.encounters.multi import keepable_multi_types
from harness.encounters.situation import Encounter, TargetSpec, encounter_to_scenario
from harness.encounters.types import EncounterType, parse_encounter_type
from mvff.errors import InputError
from mvff.fuzzy.rulebase import rule_base_names
from mvff.scenario import ControllerKind, NavigatorKind

__all__ = ["GenerationConfig", "controller_specs", "encounter_to_scenario", "encounters", "environments", "flows",
           "multi_target_encounters", "navigating_fields", "navigator_tables", "realistic_scenarios",
           "sensor_specs", "ship_model_specs", "ship_sizes"]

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
    (default: all generated types, static included), all meeting the same own ship; a stand-on
    type is drawn as its give-way mirror when another target obliges own ship to act
    (harness.encounters.multi.keepable_multi_types)."""
    if not 1 <= min_targets <= max_targets:
        raise InputError("multi_target_encounters()", "min_targets/max_targets",
                         "1 <= min_targets <= max_targets", (min_targets, max_targets))
    cfg = config or GenerationConfig()
    pool = GENERATED_TYPES if types is None else tuple(
        _generated_type(t, "multi_target_encounters()") for t in types
    )
    kinds = st.lists(st.sampled_from(pool), min_size=min_targets, max_size=max_targets)
    return kinds.flatmap(lambda ks: _encounter(keepable_multi_types(ks), cfg))


# --- realism: ship size, environment, sensors (they shrink to none: point ships, still water,
# exact sensors) -----------------------------------------------------------------------------


@st.composite
def ship_sizes(draw) -> tuple[float, float]:
    """(length_m, beam_m): 20-400 m (1 m grid, shrinking to 100 m), beam 10-20 % of it."""
    length = float(100 + draw(st.integers(-80, 300)))
    beam = round(length * draw(st.integers(10, 20)) / 100.0, 1)
    return length, beam


@st.composite
def flows(draw, max_kn: float) -> dict:
    """A current or wind drift table: constant, or two breakpoints (0.1 kn, 1 deg, 1 min grids)."""
    def point(t_min: float) -> dict:
        return {"t_min": t_min, "set_deg": float(draw(st.integers(0, 359))),
                "drift_kn": draw(st.integers(0, int(max_kn * 10))) / 10.0}
    if draw(st.booleans()):
        start, later = point(0.0), point(float(draw(st.integers(1, 60))))
        return {"breakpoints": [start, later]}
    p = point(0.0)
    return {"set_deg": p["set_deg"], "drift_kn": p["drift_kn"]}


@st.composite
def environments(draw) -> dict:
    """An `environment` table: a current of up to 3 kn and/or a wind drift of up to 1 kn."""
    env = {}
    if draw(st.booleans()):
        env["current"] = draw(flows(3.0))
    if draw(st.booleans()):
        env["wind_drift"] = draw(flows(1.0))
    return env


@st.composite
def sensor_specs(draw) -> dict:
    """A `sensors` table: noise, AIS interval 1-30 s, latency up to 10 s, dropouts up to 30 %,
    detection range 3-20 nm or none."""
    spec = {
        "position_sigma_nm": draw(st.integers(0, 50)) / 1000.0,
        "course_sigma_deg": draw(st.integers(0, 50)) / 10.0,
        "speed_sigma_kn": draw(st.integers(0, 10)) / 10.0,
        "latency_s": float(draw(st.integers(0, 10))),
        "dropout_probability": draw(st.integers(0, 30)) / 100.0,
    }
    if draw(st.booleans()):
        spec["update_interval_s"] = float(draw(st.integers(1, 30)))
    if draw(st.booleans()):
        spec["detection_range_nm"] = float(draw(st.integers(3, 20)))
    return spec


# --- targets that navigate (they shrink to scripted targets; a navigating one to own ship's
# navigator with the default model and controller) -------------------------------------------


@st.composite
def navigator_tables(draw) -> dict:
    """A `navigator` table of a built-in navigator, maybe on a named rule base and with its own
    collision-avoidance radius (0.1 nm grid, 2-8 nm)."""
    table: dict = {"kind": draw(st.sampled_from([k.value for k in NavigatorKind]))}
    if draw(st.booleans()):
        table["rule_base"] = draw(st.sampled_from(sorted(rule_base_names())))
    if draw(st.booleans()):
        table["ca_radius_nm"] = draw(st.integers(20, 80)) / 10.0
    return table


@st.composite
def ship_model_specs(draw) -> dict:
    """A `model` table: the paper's ship (mvff.ships.lee2004) with its yaw and speed responses
    scaled by 0.5-2 (0.01 grid) and a rudder limit of 20-35 deg."""
    def scaled(value: float) -> float:
        return round(value * draw(st.integers(50, 200)) / 100.0, 4)
    return {"a_per_min": scaled(1.084), "c_per_min": scaled(3.553), "f_per_min": scaled(0.86),
            "rudder_limit_deg": float(draw(st.integers(20, 35)))}


@st.composite
def controller_specs(draw, inner_steps: int = 10) -> dict:
    """A `controller` table (P or PID, gains on 0.01 grids) with the given inner_steps (a
    navigating target's must be own ship's)."""
    kind = draw(st.sampled_from([k.value for k in ControllerKind]))
    table = {"kind": kind, "kp": draw(st.integers(2, 30)) / 100.0, "inner_steps": inner_steps}
    if kind == ControllerKind.PID.value:
        table["ki_per_min"] = draw(st.integers(0, 5)) / 100.0
        table["kd_min"] = draw(st.integers(0, 50)) / 100.0
    return table


@st.composite
def navigating_fields(draw, inner_steps: int = 10) -> dict:
    """The fields that make a moving obstacle navigate: `navigator` ("own-ship": own ship's, or
    a drawn table) and maybe `model` and `controller` (harness.encounters.realism.with_realism)."""
    from harness.encounters.realism import OWN_SHIP_NAVIGATOR

    fields: dict = {"navigator": draw(st.one_of(st.just(OWN_SHIP_NAVIGATOR), navigator_tables()))}
    if draw(st.booleans()):
        fields["model"] = draw(ship_model_specs())
    if draw(st.booleans()):
        fields["controller"] = draw(controller_specs(inner_steps))
    return fields


@st.composite
def realistic_scenarios(draw, encounter_type: EncounterType | str | None = None, *,
                        navigator: str = "mvff", config: GenerationConfig | None = None,
                        reactive: bool = True, multi: bool = False):
    """Scenarios of `encounters(encounter_type)` (of `multi_target_encounters()` with multi) with
    drawn ship sizes, environment, sensors and, with reactive, moving targets that navigate (each
    may be absent), attached by `harness.encounters.realism.with_realism`."""
    from harness.encounters.realism import with_realism

    if multi:
        pool = None if encounter_type is None else (encounter_type,)
        enc = draw(multi_target_encounters(config=config, types=pool))
    else:
        enc = draw(encounters(encounter_type, config=config))
    fields: dict = {}
    if draw(st.booleans()):
        fields["sizes"] = [draw(ship_sizes()) for _ in range(1 + len(enc.targets))]
    env = draw(environments())
    if env:
        fields["environment"] = env
    if draw(st.booleans()):
        fields["sensors"] = draw(sensor_specs())
    if reactive:
        navigating = [draw(navigating_fields()) if not t.static and draw(st.booleans()) else None
                      for t in enc.targets]
        if any(n is not None for n in navigating):
            fields["navigating"] = navigating
    return with_realism(encounter_to_scenario(enc, navigator=navigator), fields)
