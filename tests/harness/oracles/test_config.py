import dataclasses

import pytest

from harness.oracles import ColregScoreConfig, OracleConfig
from mvff.errors import InputError


def test_defaults_are_the_documented_thresholds():
    c = OracleConfig()
    assert (c.collision_dist_nm, c.min_passing_dist_nm, c.action_detect_deg) == (0.1, 0.5, 5.0)
    assert (c.readily_apparent_deg, c.early_tcpa_min, c.port_tolerance_deg) == (30.0, 6.0, 5.0)
    assert c.score.stand_on_course_change_weight == 0.5
    assert c.score.head_on_starboard_to_starboard_weight == 0.6
    assert c.score.head_on_non_starboard_weight == 0.4


def test_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        OracleConfig().min_passing_dist_nm = 1.0  # type: ignore[misc]


@pytest.mark.parametrize("field,value", [("min_passing_dist_nm", -1.0),
                                         ("early_tcpa_min", float("nan")),
                                         ("return_within_min", 0.0)])
def test_rejects_non_positive_or_non_finite(field, value):
    with pytest.raises(InputError) as err:
        OracleConfig(**{field: value})
    assert err.value.field == field and err.value.source == "OracleConfig"


def test_rejects_collision_distance_beyond_passing_distance():
    with pytest.raises(InputError, match="collision_dist_nm"):
        OracleConfig(collision_dist_nm=0.6)


def test_rejects_penalty_weights_above_one():
    with pytest.raises(InputError):
        ColregScoreConfig(near_miss_weight=0.5, collision_weight=0.6)
