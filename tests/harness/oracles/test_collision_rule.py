"""The collision rule of the oracle profile: centre distance (default), hull overlap, ship domain."""

from __future__ import annotations

import numpy as np
import pytest

from harness.oracles import default_oracle_config
from harness.oracles.collision import rectangle_clearance_nm
from harness.oracles.config import CollisionRule, oracle_config_from_dict
from harness.pipeline import HarnessContext, evaluate_batch
from mvff.errors import InputError
from mvff.scenario_io import scenario_from_dict
from mvff.sim import SimContext
from mvff.units import m_to_nm

# The hash of the default profile (stored with every run), which the centre-distance collision
# table leaves as it was. It moves when a threshold is added: 46b6b48b1d4c before the Rule 17(b)
# must-act keys (stand_on_must_act_tcpa_min, stand_on_must_act_range_nm), a6001837153d with them.
DEFAULT_PROFILE_HASH_BEFORE = "a6001837153d"


def _box(cn, ce, half_n, half_e):
    return np.array([[[cn + half_n, ce + half_e], [cn + half_n, ce - half_e],
                      [cn - half_n, ce - half_e], [cn - half_n, ce + half_e]]], dtype=float)


def test_rectangles_apart_side_by_side() -> None:
    assert rectangle_clearance_nm(_box(0, 0, 1, 1), _box(0, 5, 1, 1))[0] == pytest.approx(3.0)


def test_rectangles_apart_corner_to_corner() -> None:
    assert rectangle_clearance_nm(_box(0, 0, 1, 1), _box(4, 5, 1, 1))[0] == pytest.approx(np.hypot(2, 3))


def test_overlapping_rectangles_give_minus_the_penetration_depth() -> None:
    assert rectangle_clearance_nm(_box(0, 0, 1, 1), _box(0, 1.5, 1, 1))[0] == pytest.approx(-0.5)


def test_a_rotated_corner_reaching_an_edge() -> None:
    # A unit square turned 45 deg: its corner sits sqrt(2)/2 from its centre.
    c = np.sqrt(0.5)
    diamond = np.array([[[0, 3 + c], [c, 3], [0, 3 - c], [-c, 3]]], dtype=float)
    assert rectangle_clearance_nm(_box(0, 0, 1, 1), diamond)[0] == pytest.approx(2.0 - c)


def _pass_abeam(offset_nm: float) -> object:
    """Own ship (120 m x 20 m) sails north on a straight track past a static 150 m x 25 m
    obstacle `offset_nm` to starboard of the track (track keeping: no avoidance)."""
    return scenario_from_dict({
        "id": f"abeam-{offset_nm:g}", "duration_min": 30.0, "dt_min": 0.05,
        "own_ship": {"north_nm": 0.0, "east_nm": 0.0, "heading_deg": 0.0, "speed_kn": 12.0,
                     "length_m": 120.0, "beam_m": 20.0,
                     "waypoints": [{"north_nm": 0.0, "east_nm": 0.0}, {"north_nm": 5.0, "east_nm": 0.0}],
                     "navigator": {"kind": "track-keeping"}},
        "obstacles": [{"id": "hulk", "kind": "static", "north_nm": 2.5, "east_nm": offset_nm,
                       "length_m": 150.0, "beam_m": 25.0}],
    })


def _judge(scenario, **collision):
    config = default_oracle_config()
    if collision:
        config = config.with_changes(collision=collision)
    ctx = HarnessContext(sim=SimContext.default(), oracles=config)
    result = evaluate_batch([scenario], ctx)
    summary = result.summary(0)
    oracle = next(o for o in summary["oracles"] if o["name"] == "no-collision")
    return summary, oracle


def test_centre_distance_stays_the_default_and_its_hash() -> None:
    config = default_oracle_config()
    assert config.collision.rule is CollisionRule.CENTRE_DISTANCE
    assert config.hash == DEFAULT_PROFILE_HASH_BEFORE
    assert "collision" not in config.thresholds()
    hull = config.with_changes(collision={"rule": "hull-overlap"})
    assert hull.hash != config.hash and hull.thresholds()["collision"]["rule"] == "hull-overlap"


def test_a_close_pass_is_a_collision_by_centre_distance_but_not_by_hull() -> None:
    scenario = _pass_abeam(0.05)
    summary, oracle = _judge(scenario)
    assert summary["collision"] and not oracle["passed"]
    assert oracle["actual"] == pytest.approx(summary["min_distance_nm"])
    summary, oracle = _judge(scenario, rule="hull-overlap")
    expected = 0.05 - m_to_nm(10.0 + 12.5)   # abeam: half beams on both sides
    assert not summary["collision"] and oracle["passed"]
    assert oracle["actual"] == pytest.approx(expected, abs=2e-4)
    assert oracle["margin"] == oracle["actual"]
    assert "hull overlap" in oracle["note"]


def test_overlapping_hulls_collide_with_a_negative_margin_at_the_first_touch() -> None:
    summary, oracle = _judge(_pass_abeam(0.01), rule="hull-overlap")
    assert summary["collision"] and not oracle["passed"]
    assert oracle["margin"] == pytest.approx(0.01 - m_to_nm(22.5), abs=2e-4)
    # The hulls first touch when own bow reaches the obstacle's stern: 2.5 - (60 + 75) m ahead.
    first_touch_min = (2.5 - m_to_nm(60.0 + 75.0)) / (12.0 / 60.0)
    assert oracle["t_min"] == pytest.approx(first_touch_min, abs=0.1)


def _domain_margin(offset_nm: float, ahead_nm: float, abeam_nm: float) -> float:
    """min over the pass of range - the ellipse's radius on the target's bearing, on a fine grid
    of along-track positions (own ship passes a fixed point `offset_nm` abeam)."""
    x = np.linspace(-1.0, 1.0, 200_001)
    theta = np.arctan2(offset_nm, x)
    radius = ahead_nm * abeam_nm / np.hypot(abeam_nm * np.cos(theta), ahead_nm * np.sin(theta))
    return float(np.min(np.hypot(x, offset_nm) - radius))


def test_ship_domain_scales_with_own_length() -> None:
    # The 4 L x 1.6 L domain of a 120 m ship: 480 m ahead, 192 m = 0.104 nm abeam.
    ahead, abeam = m_to_nm(480.0), m_to_nm(192.0)
    summary, oracle = _judge(_pass_abeam(0.15), rule="ship-domain")
    assert not summary["collision"] and oracle["margin"] == pytest.approx(0.15 - abeam, abs=2e-4)
    assert oracle["margin"] == pytest.approx(_domain_margin(0.15, ahead, abeam), abs=2e-4)
    summary, oracle = _judge(_pass_abeam(0.08), rule="ship-domain")
    assert summary["collision"] and oracle["margin"] == pytest.approx(_domain_margin(0.08, ahead, abeam), abs=2e-4)
    summary, oracle = _judge(_pass_abeam(0.08), rule="ship-domain", domain_abeam_lengths=0.5)
    assert not summary["collision"]


def test_ships_without_size_take_the_assumed_size() -> None:
    bare = _pass_abeam(0.03)
    own = bare.own_ship.model_copy(update={"length_m": None, "beam_m": None})
    obstacle = bare.obstacles[0].model_copy(update={"length_m": None, "beam_m": None})
    bare = bare.model_copy(update={"own_ship": own, "obstacles": [obstacle]})
    _, oracle = _judge(bare, rule="hull-overlap", assumed_beam_m=10.0)
    assert oracle["margin"] == pytest.approx(0.03 - m_to_nm(10.0), abs=2e-4)


@pytest.mark.parametrize("collision, field", [
    ({"rule": "hull"}, "collision.rule"),
    ({"rule": "hull-overlap", "assumed_lenght_m": 100.0}, "collision.assumed_lenght_m"),
    ({"assumed_length_m": 10.0, "assumed_beam_m": 20.0}, "collision"),
    ({"domain_ahead_lengths": -1.0}, "collision.domain_ahead_lengths"),
])
def test_bad_collision_tables_are_errors_naming_the_field(collision, field) -> None:
    data = default_oracle_config().model_dump(mode="json")
    data["collision"] = collision
    with pytest.raises(InputError) as info:
        oracle_config_from_dict(data, "profile.toml")
    assert "profile.toml" in str(info.value) and field in str(info.value)
