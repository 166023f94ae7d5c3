import numpy as np
import pytest

from harness.encounters import (
    ENCOUNTER_CODES,
    ClassificationConfig,
    EncounterType as E,
    classify,
    classify_sectors,
    decode_codes,
    relative_bearings,
)
from mvff.errors import InputError

C = ENCOUNTER_CODES


@pytest.mark.parametrize(
    "beta, alpha, expected",
    [
        # head-on: both within 5 deg of dead ahead, inclusive
        (0.0, 0.0, E.HEAD_ON), (5.0, 5.0, E.HEAD_ON), (355.0, -5.0, E.HEAD_ON), (5.0, -5.0, E.HEAD_ON),
        # just outside the head-on cone the crossing sectors take over
        (5.01, 0.0, E.CROSSING_GIVE_WAY), (0.0, 5.01, E.CROSSING_STAND_ON),
        (5.01, 5.0, E.CROSSING_GIVE_WAY), (354.99, 1.0, E.CROSSING_STAND_ON),
        # crossing give-way: 0 < beta < 112.5 and -112.5 < alpha <= 5
        (112.49, -112.49, E.CROSSING_GIVE_WAY), (60.0, 5.0, E.CROSSING_GIVE_WAY),
        (60.0, 5.01, E.NO_RISK), (60.0, -112.5, E.NO_RISK),
        # crossing stand-on (the role swap): 0 < alpha < 112.5 and -112.5 < beta <= 5
        (247.51, 112.49, E.CROSSING_STAND_ON), (5.0, 60.0, E.CROSSING_STAND_ON),
        (5.01, 60.0, E.NO_RISK), (247.5, 60.0, E.NO_RISK),
        # overtaking-stand-on: target in (112.5, 247.5) and sees own ship within 67.5 of its bow
        (112.51, 67.5, E.OVERTAKING_STAND_ON), (247.49, -67.5, E.OVERTAKING_STAND_ON),
        (180.0, 0.0, E.OVERTAKING_STAND_ON), (112.5, 0.0, E.NO_RISK), (180.0, 67.51, E.NO_RISK),
        # overtaking-give-way: own ship in the target's stern sector, target within 67.5 of own bow
        (0.0, 180.0, E.OVERTAKING_GIVE_WAY), (67.5, -112.51, E.OVERTAKING_GIVE_WAY),
        (292.5, 112.51, E.OVERTAKING_GIVE_WAY), (67.51, -170.0, E.NO_RISK), (0.0, 112.49, E.CROSSING_STAND_ON), (0.0, 112.5, E.NO_RISK),
        # near-reciprocal starboard-to-starboard: a gap, as in trafficgen
        (10.0, 10.0, E.NO_RISK),
    ],
)
def test_sector_boundaries(beta, alpha, expected):
    assert classify_sectors(beta, alpha) == C[expected]


def test_sectors_follow_config():
    wide = ClassificationConfig(head_on_max_deg=12.0)  # MOOS-IvP's head-on tolerance
    assert classify_sectors(10.0, -10.0, wide) == C[E.HEAD_ON]
    assert classify_sectors(10.0, -10.0) == C[E.CROSSING_GIVE_WAY]


@pytest.mark.slow  # importing trafficgen.encounter takes seconds (it loads land-crossing data)
def test_sectors_agree_with_trafficgen_away_from_boundaries():
    determine_colreg = pytest.importorskip("trafficgen.encounter").determine_colreg

    rng = np.random.default_rng(7)
    beta = rng.uniform(0, 360, 3000)
    alpha = rng.uniform(-180, 180, 3000)
    edges = np.array([0, 5, 67.5, 112.5, 180, 247.5, 292.5, 355, 360, -5, -67.5, -112.5, -180])
    # trafficgen's <= tests have a 0.001 rad slack; stay 0.1 deg clear of every edge.
    far = (np.abs(beta[:, None] - edges).min(1) > 0.1) & (np.abs(alpha[:, None] - edges).min(1) > 0.1)
    ours = decode_codes(classify_sectors(beta[far], alpha[far]))
    theirs = [
        determine_colreg(np.radians(a), np.radians(b), np.radians(67.5), np.radians(5.0), np.radians(5.0),
                         [np.radians(112.5), np.radians(247.5)]).value
        for a, b in zip(alpha[far], beta[far])
    ]
    theirs = ["no-risk" if t == "noRiskCollision" else t for t in theirs]
    assert far.sum() > 2000
    assert ours.tolist() == theirs


def _random_states(n, seed):
    rng = np.random.default_rng(seed)
    return dict(
        own_n=rng.uniform(-5, 5, n), own_e=rng.uniform(-5, 5, n), own_c=rng.uniform(0, 360, n),
        own_u=rng.uniform(0, 25, n), tgt_n=rng.uniform(-15, 15, n), tgt_e=rng.uniform(-15, 15, n),
        tgt_c=rng.uniform(0, 360, n), tgt_u=rng.uniform(0, 25, n),
    )


def test_swapping_roles_swaps_give_way_and_stand_on():
    s = _random_states(20000, 3)
    static = np.zeros(20000, dtype=bool)
    cfg = ClassificationConfig(risk_dcpa_nm=5.0)  # gate more cases in
    own_view = classify(s["own_n"], s["own_e"], s["own_c"], s["own_u"],
                        s["tgt_n"], s["tgt_e"], s["tgt_c"], s["tgt_u"], static, cfg)
    tgt_view = classify(s["tgt_n"], s["tgt_e"], s["tgt_c"], s["tgt_u"],
                        s["own_n"], s["own_e"], s["own_c"], s["own_u"], static, cfg)
    swap = {C[E.CROSSING_GIVE_WAY]: C[E.CROSSING_STAND_ON], C[E.CROSSING_STAND_ON]: C[E.CROSSING_GIVE_WAY],
            C[E.OVERTAKING_GIVE_WAY]: C[E.OVERTAKING_STAND_ON], C[E.OVERTAKING_STAND_ON]: C[E.OVERTAKING_GIVE_WAY]}
    swapped = np.array([swap.get(int(c), int(c)) for c in tgt_view])
    assert np.array_equal(own_view, swapped)
    # every moving type occurs in the sample, so the check has teeth
    assert set(np.unique(own_view)) == {C[t] for t in E if t is not E.STATIC}


def _head_on(**overrides):
    # own at origin heading north at 10 kn; target 8 nm ahead heading south at 10 kn (TCPA 24 min)
    args = dict(own_north_nm=0.0, own_east_nm=0.0, own_course_deg=0.0, own_speed_kn=10.0,
                tgt_north_nm=8.0, tgt_east_nm=0.3, tgt_course_deg=180.0, tgt_speed_kn=10.0, tgt_static=False)
    args.update(overrides)
    return classify(**args)


def test_risk_gate():
    assert _head_on() == C[E.HEAD_ON]
    assert _head_on(tgt_north_nm=-8.0) == C[E.NO_RISK]  # already passed: TCPA < 0
    assert _head_on(tgt_course_deg=0.0, tgt_speed_kn=10.0) == C[E.NO_RISK]  # no relative motion
    # DCPA threshold; both observers still see each other within 5 deg at 2 nm off
    assert _head_on(tgt_north_nm=30.0, tgt_east_nm=1.99) == C[E.HEAD_ON]
    assert _head_on(tgt_north_nm=30.0, tgt_east_nm=2.01) == C[E.NO_RISK]
    assert _head_on(tgt_north_nm=30.0, tgt_east_nm=2.01, config=ClassificationConfig(risk_dcpa_nm=2.5)) == C[E.HEAD_ON]
    # TCPA horizon: 120 min at 20 kn closing is 40 nm
    assert _head_on(tgt_north_nm=39.99, tgt_east_nm=0.0) == C[E.HEAD_ON]
    assert _head_on(tgt_north_nm=40.01, tgt_east_nm=0.0) == C[E.NO_RISK]
    assert _head_on(tgt_north_nm=40.01, tgt_east_nm=0.0,
                    config=ClassificationConfig(tcpa_horizon_min=130.0)) == C[E.HEAD_ON]


def test_near_reciprocal_starboard_passing_falls_in_the_sector_gap():
    # Target 1 nm to starboard of the reciprocal track, 8 nm ahead: beta = alpha = 7.1 deg, a risk
    # (DCPA 1 nm) but outside the 5 deg head-on cone and neither vessel crossing from the other's
    # starboard. trafficgen calls this noRiskCollision; we keep its convention (see classify.py).
    assert _head_on(tgt_east_nm=1.0) == C[E.NO_RISK]
    assert _head_on(tgt_east_nm=1.0, config=ClassificationConfig(head_on_max_deg=12.0)) == C[E.HEAD_ON]


def test_static_obstacles():
    ahead = _head_on(tgt_static=True, tgt_course_deg=np.nan, tgt_speed_kn=np.nan)
    assert ahead == C[E.STATIC]
    assert _head_on(tgt_static=True, tgt_north_nm=-8.0) == C[E.NO_RISK]  # astern
    assert _head_on(tgt_static=True, tgt_east_nm=2.5) == C[E.NO_RISK]  # passes 2.5 nm off
    assert _head_on(tgt_static=True, own_speed_kn=0.0) == C[E.NO_RISK]  # nothing closes


def test_non_finite_slots_are_no_risk():
    codes = _head_on(tgt_north_nm=np.array([8.0, np.nan, 8.0]), tgt_course_deg=np.array([180.0, 180.0, np.nan]))
    assert codes.tolist() == [C[E.HEAD_ON], C[E.NO_RISK], C[E.NO_RISK]]


def test_batch_shapes_broadcast():
    own = np.zeros((2, 1))
    tgt_n = np.array([[8.0, 6.0, -8.0], [8.0, 6.0, 6.0]])
    tgt_e = np.array([[0.0, 6.0, 0.0], [0.0, 0.0, -6.0]])
    tgt_c = np.array([[180.0, 270.0, 0.0], [180.0, 0.0, 90.0]])
    tgt_u = np.array([[10.0, 10.0, 15.0], [10.0, 5.0, 10.0]])
    static = np.array([[False, False, False], [True, False, False]])
    codes = classify(own, own, own, own + 10.0, tgt_n, tgt_e, tgt_c, tgt_u, static)
    assert codes.shape == (2, 3) and codes.dtype == np.int8
    assert decode_codes(codes).tolist() == [
        ["head-on", "crossing-give-way", "overtaking-stand-on"],
        ["static", "overtaking-give-way", "crossing-stand-on"],
    ]
    assert classify(0, 0, 0, 10, 8, 0, 180, 10, False).shape == ()


def test_relative_bearings():
    beta, alpha = relative_bearings(0.0, 0.0, 90.0, 0.0, -5.0, 0.0)
    # target due west of own ship heading east: dead astern; own ship due east of target heading north
    assert beta == pytest.approx(180.0) and alpha == pytest.approx(90.0)


@pytest.mark.parametrize("field, value", [("head_on_max_deg", -1.0), ("risk_dcpa_nm", float("nan")),
                                          ("abaft_beam_deg", 80.0), ("overtaking_max_bearing_deg", 95.0)])
def test_config_rejects_bad_values(field, value):
    with pytest.raises(InputError) as err:
        ClassificationConfig(**{field: value})
    assert err.value.field == field


def test_bearings_stay_in_their_half_open_ranges():
    # A target a hair to port of dead ahead: beta must be just below 360 or exactly 0, never 360.
    beta, alpha = relative_bearings(0.0, 0.0, 0.0, 1.0, -1e-17, 180.0 - 1e-15)
    assert 0.0 <= beta < 360.0 and -180.0 <= alpha < 180.0
    assert classify_sectors(360.0, 180.0) == classify_sectors(0.0, -180.0)
