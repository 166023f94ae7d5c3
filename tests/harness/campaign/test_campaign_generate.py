"""Campaign generation: encounter k depends on (seed, k) only; kinds cycle; strategy ranges."""

import math

import pytest

from harness.campaign import ALL_KINDS, MULTI_KIND, generate_encounter, generate_encounters, generate_scenarios
from harness.campaign.generate import MULTI_MAX_TARGETS, MULTI_MIN_TARGETS
from harness.encounters import TYPE_RANGES, EncounterType, GenerationConfig, classify_encounter
from harness.encounters.construct import speed_ratio_range
from mvff.errors import InputError


def test_encounter_k_is_the_same_for_any_count_and_selection():
    long = generate_encounters(30, seed=7)
    short = generate_encounters(9, seed=7)
    assert long[:9] == short
    picked = generate_encounters(30, seed=7, indices=[29, 3, 14])
    assert picked == [long[29], long[3], long[14]]
    assert generate_encounters(30, seed=7) == long          # and across calls


def test_seeds_give_different_encounters():
    a, b = generate_encounters(7, seed=1), generate_encounters(7, seed=2)
    assert all(x != y for x, y in zip(a, b))


def test_kinds_cycle_so_every_kind_is_present_from_one_round():
    assert [e.label for e in generate_encounters(len(ALL_KINDS), seed=3)] == list(ALL_KINDS)
    assert [e.label for e in generate_encounters(2 * len(ALL_KINDS) + 1, seed=3)] == [*ALL_KINDS, *ALL_KINDS, ALL_KINDS[0]]


def test_custom_kinds_cycle_in_the_given_order():
    encs = generate_encounters(4, seed=0, types=["static", EncounterType.HEAD_ON])
    assert [e.label for e in encs] == ["static", "head-on", "static", "head-on"]


def _on_grid(x, per_unit):
    return math.isclose(x * per_unit, round(x * per_unit), abs_tol=1e-6)


def test_drawn_parameters_lie_on_the_strategies_grids_and_ranges():
    cfg = GenerationConfig()
    for enc in generate_encounters(70, seed=11):
        assert _on_grid(enc.own_heading_deg, 10) and 0 <= enc.own_heading_deg < 360
        assert _on_grid(enc.own_speed_kn, 10) and cfg.own_speed_kn[0] <= enc.own_speed_kn <= cfg.own_speed_kn[1]
        for t in enc.targets:
            p = t.params
            assert _on_grid(p.dcpa_nm, 100) and abs(p.dcpa_nm) <= cfg.dcpa_max_nm + 1e-9
            assert _on_grid(p.tcpa_min, 10) and p.tcpa_min >= cfg.tcpa_min[0]
            if t.intended_type is not EncounterType.STATIC:
                lo, hi = speed_ratio_range(t.intended_type, enc.own_speed_kn, cfg)
                assert lo - 1e-9 <= p.speed_ratio <= hi + 1e-9 and _on_grid(p.speed_ratio, 100)
                c_lo, c_hi = TYPE_RANGES[t.intended_type].rel_course_deg
                rel = p.rel_course_deg - 360.0 if c_lo < 0 and p.rel_course_deg >= 180 else p.rel_course_deg
                assert c_lo - 1e-9 <= rel <= c_hi + 1e-9


def test_multi_vessel_encounters_have_two_or_three_targets_with_distinct_ids():
    encs = generate_encounters(7 * 20, seed=5)
    multi = [e for k, e in enumerate(encs) if ALL_KINDS[k % 7] == MULTI_KIND]
    sizes = {len(e.targets) for e in multi}
    assert sizes == set(range(MULTI_MIN_TARGETS, MULTI_MAX_TARGETS + 1))
    for e in multi:
        assert len({t.id for t in e.targets}) == len(e.targets)


def test_the_classifier_sees_the_intended_type_of_every_target():
    for enc in generate_encounters(70, seed=13):
        assert classify_encounter(enc) == enc.intended_types


def test_scenarios_share_ids_across_navigators_and_keep_the_navigator():
    encs = generate_encounters(3, seed=0)
    mvff, tk = generate_scenarios(encs, "mvff"), generate_scenarios(encs, "track-keeping")
    assert [s.id for s in mvff] == [s.id for s in tk]
    assert {s.own_ship.navigator.kind for s in tk} == {"track-keeping"}


@pytest.mark.parametrize("kwargs", [dict(count=0, seed=0), dict(count=3, seed=-1),
                                    dict(count=3, seed=0, types=["no-risk"]),
                                    dict(count=3, seed=0, types=["head-on", "head-on"]),
                                    dict(count=3, seed=0, indices=[3])])
def test_bad_arguments_raise_input_error(kwargs):
    with pytest.raises(InputError):
        generate_encounters(**kwargs)


def test_generate_encounter_rejects_a_negative_index():
    with pytest.raises(InputError):
        generate_encounter(0, -1, "head-on", GenerationConfig())
