"""The generators' promise: every generated example is classified as its intended type, starts
outside the minimum range, and becomes a valid Scenario."""

import itertools
import math
import tomllib

import numpy as np
import pytest
from hypothesis import find, given

from harness.encounters import (
    GENERATED_TYPES,
    TYPE_RANGES,
    ClassificationConfig,
    Encounter,
    EncounterType as E,
    GenerationConfig,
    classify_encounter,
    construct_target,
    cpa_from_courses,
    encounter_to_scenario,
    encounters,
    multi_target_encounters,
    parse_generated_id,
)
from harness.encounters.construct import speed_ratio_range
from mvff.errors import InputError
from mvff.scenario import NavigatorKind, Scenario
from mvff.scenario_io import scenario_from_dict, scenario_to_toml

CFG = GenerationConfig()


def _check(enc: Encounter, cfg: GenerationConfig = CFG, *, scenario: bool = True) -> None:
    assert classify_encounter(enc) == enc.intended_types
    for t in enc.targets:
        rng_nm = math.hypot(t.north_nm - enc.own_north_nm, t.east_nm - enc.own_east_nm)
        assert rng_nm > cfg.min_range_nm
        assert rng_nm == pytest.approx(t.params.range_nm, abs=0.006)
        tcpa, dcpa = cpa_from_courses(enc.own_north_nm, enc.own_east_nm, enc.own_heading_deg, enc.own_speed_kn,
                                      t.north_nm, t.east_nm, t.course_deg or 0.0, t.speed_kn)
        # Positions are rounded to 0.01 nm: the prediction moves by at most that much.
        assert dcpa == pytest.approx(abs(t.params.dcpa_nm), abs=0.0075)
        closing_kn = np.hypot(*(np.subtract(
            [t.speed_kn * math.cos(math.radians(t.course_deg or 0.0)), t.speed_kn * math.sin(math.radians(t.course_deg or 0.0))],
            [enc.own_speed_kn * math.cos(math.radians(enc.own_heading_deg)), enc.own_speed_kn * math.sin(math.radians(enc.own_heading_deg))])))
        assert tcpa == pytest.approx(t.params.tcpa_min, abs=0.0075 / (closing_kn / 60.0) + 1e-9)
        assert cfg.tcpa_min[0] <= t.params.tcpa_min <= cfg.max_tcpa_min
        assert abs(t.params.dcpa_nm) <= cfg.dcpa_max_nm
    if scenario:
        built = encounter_to_scenario(enc)
        assert isinstance(built, Scenario) and len(built.obstacles) == len(enc.targets)


@pytest.mark.parametrize("kind", GENERATED_TYPES, ids=lambda t: t.value)
def test_every_generated_single_target_is_its_intended_type(kind):
    @given(encounters(kind))
    def check(enc):
        assert enc.intended_types == (kind,) and enc.label == kind.value
        _check(enc)

    check()


@given(encounters())
def test_any_single_target(enc):
    _check(enc)


@given(multi_target_encounters())
def test_every_generated_multi_target_is_its_intended_types(enc):
    assert 2 <= len(enc.targets) <= 3 and enc.label == "multi"
    assert len({t.id for t in enc.targets}) == len(enc.targets)
    _check(enc)


@given(multi_target_encounters(types=["crossing-give-way", E.STATIC], min_targets=3, max_targets=3,
                               config=GenerationConfig(min_range_nm=6.0)))
def test_multi_target_respects_types_and_config(enc):
    assert set(enc.intended_types) <= {E.CROSSING_GIVE_WAY, E.STATIC} and len(enc.targets) == 3
    _check(enc, GenerationConfig(min_range_nm=6.0))


def _grid_values(lo, hi, n):
    return np.linspace(lo, hi, n).round(2)


@pytest.mark.parametrize("kind", list(TYPE_RANGES), ids=lambda t: t.value)
def test_construction_holds_at_the_range_corners(kind):
    """The worst cases of the docstring proof are at the ends of every range: check a grid."""
    ranges = TYPE_RANGES[kind]
    n_checked = 0
    for own_speed, heading in itertools.product([10.0, 12.3, 20.0], [0.0, 137.4, 359.9]):
        ratios = _grid_values(*speed_ratio_range(kind, own_speed, CFG), 3)
        for rel, ratio, tcpa, dcpa in itertools.product(
            _grid_values(*ranges.rel_course_deg, 5), ratios, [12.0, 30.0], [-0.5, -0.13, 0.0, 0.5],
        ):
            t = construct_target(kind, target_id="t1", own_north_nm=0.0, own_east_nm=0.0,
                                 own_heading_deg=heading, own_speed_kn=own_speed, rel_course_deg=rel % 360.0,
                                 speed_ratio=float(ratio), tcpa_min=tcpa, dcpa_nm=dcpa, config=CFG)
            enc = Encounter(0.0, 0.0, heading, own_speed, (t,))
            _check(enc, scenario=False)
            n_checked += 1
    assert n_checked == 9 * 5 * 3 * 2 * 4


def test_random_bulk_construction_agrees():
    """Many more draws than the CI profile gives Hypothesis, uniformly over the ranges."""
    rng = np.random.default_rng(11)
    kinds = list(GENERATED_TYPES)
    targets, owns = [], []
    for i in range(1500):
        kind = kinds[i % len(kinds)]
        speed = round(rng.uniform(*CFG.own_speed_kn), 1)
        heading = round(rng.uniform(0, 360), 1) % 360.0
        rel = ratio = None
        if kind is not E.STATIC:
            rel = round(rng.uniform(*TYPE_RANGES[kind].rel_course_deg), 1) % 360.0
            ratio = round(rng.uniform(*speed_ratio_range(kind, speed, CFG)), 2)
        t = construct_target(kind, target_id="t1", own_north_nm=0.0, own_east_nm=0.0, own_heading_deg=heading,
                             own_speed_kn=speed, rel_course_deg=rel, speed_ratio=ratio,
                             tcpa_min=round(rng.uniform(*CFG.tcpa_min), 1),
                             dcpa_nm=round(rng.uniform(-CFG.dcpa_max_nm, CFG.dcpa_max_nm), 2), config=CFG)
        targets.append(t)
        owns.append((heading, speed))
    from harness.encounters import classify, decode_codes

    codes = classify(0.0, 0.0, np.array([o[0] for o in owns]), np.array([o[1] for o in owns]),
                     np.array([t.north_nm for t in targets]), np.array([t.east_nm for t in targets]),
                     np.array([t.course_deg or 0.0 for t in targets]), np.array([t.speed_kn for t in targets]),
                     np.array([t.static for t in targets]))
    assert decode_codes(codes).tolist() == [t.intended_type.value for t in targets]
    assert min(t.params.range_nm for t in targets) >= CFG.min_range_nm


def test_shrinks_to_a_simple_readable_case():
    enc = find(encounters(E.HEAD_ON), lambda e: True)
    assert (enc.own_north_nm, enc.own_east_nm, enc.own_heading_deg, enc.own_speed_kn) == (0.0, 0.0, 0.0, 15.0)
    (t,) = enc.targets
    assert (t.course_deg, t.speed_kn, t.params.tcpa_min, t.params.dcpa_nm) == (180.0, 15.0, 20.0, 0.0)
    assert (t.north_nm, t.east_nm) == (10.0, 0.0)  # 20 min at 30 kn closing


def test_scenario_is_deterministic_valid_and_round_trips():
    enc = find(encounters(E.CROSSING_GIVE_WAY), lambda e: True)
    s1 = encounter_to_scenario(enc)
    s2 = encounter_to_scenario(enc, navigator=NavigatorKind.TRACK_KEEPING)
    assert s1.id == s2.id and s1.id.startswith("gen-crossing-give-way-")
    assert parse_generated_id(s1.id) == ("crossing-give-way", s1.id[-12:])
    assert s2.own_ship.navigator.kind == NavigatorKind.TRACK_KEEPING
    assert encounter_to_scenario(enc, duration_min=60.0).id != s1.id
    assert encounter_to_scenario(enc, scenario_id="my-case").id == "my-case"
    # Own ship: start, then a goal far ahead on its heading (north here); duration = TCPA + 25.
    (t,) = enc.targets
    assert s1.duration_min == pytest.approx(t.params.tcpa_min + 25.0)
    start, goal = s1.own_ship.waypoints
    assert (start.north_nm, start.east_nm) == (0.0, 0.0)
    # The goal is where own ship would be GOAL_SLACK_MIN (15 min, generator version 2) before the
    # end, on its initial course.
    assert goal.east_nm == 0.0 and goal.north_nm == pytest.approx(15.0 / 60 * (s1.duration_min - 15.0), abs=0.01)
    assert s1.own_ship.speed_kn == enc.own_speed_kn and s1.own_ship.heading_deg == enc.own_heading_deg
    assert scenario_from_dict(tomllib.loads(scenario_to_toml(s1))) == s1
    assert "TCPA 20.0 min" in s1.description


def test_static_obstacle_scenario():
    enc = find(encounters(E.STATIC), lambda e: True)
    (obs,) = encounter_to_scenario(enc).obstacles
    assert obs.kind.value == "static" and obs.course_deg is None


@pytest.mark.parametrize("bad", ["nonsense", "gen-head-on-xyz", "gen-sideways-0123456789ab"])
def test_parse_generated_id_rejects(bad):
    with pytest.raises(InputError):
        parse_generated_id(bad)


def test_bad_arguments_raise_input_error():
    enc = find(encounters(E.HEAD_ON), lambda e: True)
    with pytest.raises(InputError) as err:
        encounter_to_scenario(enc, navigator="warp")
    assert "navigator" in err.value.field
    with pytest.raises(InputError):
        encounters("no-risk")
    with pytest.raises(InputError):
        multi_target_encounters(min_targets=3, max_targets=2)
    with pytest.raises(InputError):
        construct_target(E.HEAD_ON, target_id="t1", own_north_nm=0, own_east_nm=0, own_heading_deg=0,
                         own_speed_kn=15, rel_course_deg=170.0, speed_ratio=1.0, tcpa_min=20, dcpa_nm=0,
                         config=CFG)
    with pytest.raises(InputError):
        construct_target(E.OVERTAKING_GIVE_WAY, target_id="t1", own_north_nm=0, own_east_nm=0, own_heading_deg=0,
                         own_speed_kn=10, rel_course_deg=0.0, speed_ratio=0.75, tcpa_min=20, dcpa_nm=0,
                         config=CFG)  # 2.5 kn closing cannot cover 5 nm within 90 min


@pytest.mark.parametrize("kwargs", [dict(own_speed_kn=(5.0, 20.0)), dict(dcpa_max_nm=2.5),
                                    dict(max_tcpa_min=150.0), dict(tcpa_min=(30.0, 12.0))])
def test_generation_config_rejects_infeasible(kwargs):
    with pytest.raises(InputError):
        GenerationConfig(**kwargs)


def test_generation_limits_fit_the_classifier():
    cls = ClassificationConfig()
    assert CFG.max_tcpa_min < cls.tcpa_horizon_min and CFG.dcpa_max_nm < cls.risk_dcpa_nm
