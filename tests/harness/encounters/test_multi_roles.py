"""Multi-target encounters never give own ship a stand-on role (generator version 3): beside
another target, Rules 16 and 17 (or 17 for two targets that do not give way) cannot all be kept."""

from hypothesis import given, settings

from harness.campaign import MULTI_KIND, generate_encounters
from harness.encounters import EncounterType as E
from harness.encounters.multi import keepable_multi_types
from harness.encounters.strategies import multi_target_encounters

STAND_ON = {E.CROSSING_STAND_ON, E.OVERTAKING_STAND_ON}


def test_stand_on_becomes_its_give_way_mirror_in_a_multi_target_encounter():
    assert keepable_multi_types([E.HEAD_ON, E.CROSSING_STAND_ON]) == (E.HEAD_ON, E.CROSSING_GIVE_WAY)
    assert keepable_multi_types([E.OVERTAKING_STAND_ON, E.STATIC, E.CROSSING_STAND_ON]) == (
        E.OVERTAKING_GIVE_WAY, E.STATIC, E.CROSSING_GIVE_WAY)
    assert keepable_multi_types([E.CROSSING_STAND_ON, E.OVERTAKING_STAND_ON]) == (
        E.CROSSING_GIVE_WAY, E.OVERTAKING_GIVE_WAY)


def test_single_targets_and_multi_without_stand_on_are_kept():
    assert keepable_multi_types([E.CROSSING_STAND_ON]) == (E.CROSSING_STAND_ON,)
    assert keepable_multi_types([E.HEAD_ON, E.STATIC]) == (E.HEAD_ON, E.STATIC)


def test_campaign_multi_encounters_hold_no_stand_on_target_and_single_ones_do():
    encs = generate_encounters(7 * 100, seed=0)
    multi = [e for e in encs if e.label == MULTI_KIND]
    assert len(multi) == 100
    assert not any(set(e.intended_types) & STAND_ON for e in multi)
    assert sum(e.label == E.CROSSING_STAND_ON.value for e in encs) == 100


@settings(max_examples=50)
@given(multi_target_encounters())
def test_strategy_multi_encounters_hold_no_stand_on_target(enc):
    assert not set(enc.intended_types) & STAND_ON
