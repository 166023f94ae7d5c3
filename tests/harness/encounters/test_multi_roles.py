"""Multi-target encounters never pair a stand-on role with an obligation to act (generator v2)."""

from hypothesis import given, settings

from harness.campaign import MULTI_KIND, generate_encounters
from harness.encounters import EncounterType as E
from harness.encounters.multi import ACTING_TYPES, keepable_multi_types
from harness.encounters.strategies import multi_target_encounters

STAND_ON = {E.CROSSING_STAND_ON, E.OVERTAKING_STAND_ON}


def test_stand_on_becomes_its_give_way_mirror_beside_an_acting_target():
    assert keepable_multi_types([E.HEAD_ON, E.CROSSING_STAND_ON]) == (E.HEAD_ON, E.CROSSING_GIVE_WAY)
    assert keepable_multi_types([E.OVERTAKING_STAND_ON, E.STATIC, E.CROSSING_STAND_ON]) == (
        E.OVERTAKING_GIVE_WAY, E.STATIC, E.CROSSING_GIVE_WAY)


def test_all_stand_on_and_single_targets_are_kept():
    assert keepable_multi_types([E.CROSSING_STAND_ON, E.OVERTAKING_STAND_ON]) == (
        E.CROSSING_STAND_ON, E.OVERTAKING_STAND_ON)
    assert keepable_multi_types([E.CROSSING_STAND_ON]) == (E.CROSSING_STAND_ON,)
    assert keepable_multi_types([E.HEAD_ON, E.STATIC]) == (E.HEAD_ON, E.STATIC)


def _keepable(types):
    return not (set(types) & STAND_ON and set(types) & ACTING_TYPES)


def test_campaign_multi_encounters_pair_no_stand_on_with_an_acting_target():
    encs = [e for e in generate_encounters(700, seed=0) if e.label == MULTI_KIND]
    assert len(encs) == 100
    assert all(_keepable(e.intended_types) for e in encs)
    # Stand-on roles still occur in multi encounters (all targets stand-on), so the rule is not
    # "no stand-on at all".
    assert any(set(e.intended_types) <= STAND_ON for e in generate_encounters(7 * 400, seed=0)
               if e.label == MULTI_KIND)


@settings(max_examples=50)
@given(multi_target_encounters())
def test_strategy_multi_encounters_pair_no_stand_on_with_an_acting_target(enc):
    assert _keepable(enc.intended_types)
