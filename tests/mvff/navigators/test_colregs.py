"""The colregs navigator: roles from Rules 13-15, starboard give-way, stand-on and Rule 17,
the not-acting detection, hysteresis, and batched == one-by-one."""

from __future__ import annotations

import numpy as np
import pytest

from colregs_scenarios import encounter, ranges_nm
from mvff.guidance.colregs import Action, ColregsParams, ColregsState, Role, decide_role, step
from mvff.navigators.registry import resolve_navigator
from mvff.sim import SimContext, simulate
from mvff.units import kn_to_nm_per_min

P = ColregsParams()
KINDS = ("head-on", "crossing-give-way", "crossing-stand-on", "overtaking", "overtaken")


@pytest.fixture(scope="module")
def runs():
    scenarios = [encounter(k) for k in KINDS]
    return dict(zip(KINDS, range(len(KINDS)))), simulate(scenarios, SimContext.default())


def test_registered_with_params_and_version():
    cls = resolve_navigator("colregs")
    assert cls.name == "colregs" and cls.version == "2" and cls.Params is ColregsParams
    with pytest.raises(ValueError):
        ColregsParams(d_min_nm=2.0)
    with pytest.raises(ValueError):
        ColregsParams(alterations_deg=(60.0, 30.0))
    with pytest.raises(ValueError):
        ColregsParams(no_such_key=1.0)


@pytest.mark.parametrize("beta, alpha, own_kn, tgt_kn, role", [
    (0.0, 0.0, 15, 15, Role.HEAD_ON),            # dead ahead, reciprocal
    (10.0, 350.0, 15, 15, Role.HEAD_ON),         # within 12 deg both ways
    (15.0, 345.0, 15, 15, Role.GIVE_WAY),        # just outside head-on, target to starboard
    (45.0, 315.0, 15, 15, Role.GIVE_WAY),        # Rule 15: target on own starboard side
    (110.0, 250.0, 15, 15, Role.GIVE_WAY),       # up to 22.5 deg abaft the beam
    (315.0, 45.0, 15, 15, Role.STAND_ON),        # target on own port side
    (0.0, 180.0, 15, 7.5, Role.OVERTAKING),      # own ship coming up astern of a slower target
    (20.0, 150.0, 15, 7.5, Role.OVERTAKING),     # Rule 13 first, whatever the bearing
    (180.0, 0.0, 10, 20, Role.OVERTAKEN),        # a faster target from astern
    (45.0, 100.0, 15, 15, Role.CPA),             # target to starboard but own ship not on its port side
    (45.0, 315.0, 15, 0.0, Role.CPA),            # a target without a course
])
def test_role_per_rules_13_to_15(beta, alpha, own_kn, tgt_kn, role):
    got = decide_role(np.array([beta]), np.array([alpha]), kn_to_nm_per_min(np.array([own_kn])),
                      kn_to_nm_per_min(np.array([tgt_kn])), P)
    assert Role(int(got[0])) is role


@pytest.mark.parametrize("kind", ["head-on", "crossing-give-way"])
def test_give_way_alters_early_to_starboard_and_returns(runs, kind):
    index, traj = runs
    i = index[kind]
    ca = traj.psi_ca_deg[i]
    acting = np.flatnonzero(traj.diagnostics["colregs_action"][i] == Action.GIVE_WAY)
    assert acting.size
    first = acting[0]
    assert ca[first] >= 30.0                               # readily apparent, to starboard
    assert np.all(ca[:first] == 0.0)                       # nothing before
    r = ranges_nm(traj, i)
    assert r[first] >= 3.9                                 # early: at the 4 nm circle or before
    assert r.min() >= 1.0                                  # passes at d_safe
    # Returned to the route once passed: no offset and the route heading at the end.
    assert traj.diagnostics["colregs_action"][i][-1] == Action.ROUTE and ca[-1] == 0.0
    assert np.all(ca[first:acting[-1] + 1] > 0.0)          # never a port offset while giving way


def test_stand_on_holds_then_acts_at_in_extremis_to_starboard(runs):
    index, traj = runs
    i = index["crossing-stand-on"]
    action = traj.diagnostics["colregs_action"][i]
    acts = np.flatnonzero(action != Action.ROUTE)
    assert acts.size and action[acts[0]] == Action.STAND_ON_17A
    first = acts[0]
    # Course and speed kept until then: the heading command is the route heading.
    assert np.all(traj.psi_ca_deg[i, :first] == 0.0) and np.all(np.isnan(traj.speed_cmd_kn[i, :first]))
    r = ranges_nm(traj, i)
    assert 1.5 < r[first] < 3.0                            # late (in extremis), not at the give-way range
    # Rule 17(c): never to port while the crossing target (on own port side) is there.
    assert traj.psi_ca_deg[i, first] > 0.0
    held = np.flatnonzero(traj.diagnostics["colregs_role"][i] == Role.STAND_ON)
    assert np.all(traj.psi_ca_deg[i, held] >= 0.0)
    assert r.min() >= 1.0


def test_give_way_target_that_does_not_act_is_detected(runs):
    index, traj = runs
    i = index["crossing-stand-on"]
    na = traj.diagnostics["colregs_not_acting"][i]
    assert np.nanmax(na) == 1.0
    # ... and not before its own action would have shown (action TCPA minus the course lag).
    detected = np.flatnonzero(na == 1.0)[0]
    t_meet = 20.0
    lag = 1.084 / (3.553 * 0.08)
    assert t_meet - traj.t_min[detected] <= P.action_tcpa_min - lag + 0.1


def test_give_way_target_that_acts_leaves_own_ship_standing_on():
    # The target is steered by colregs too, so it gives way (crossing from own port side).
    traj = simulate([encounter("crossing-stand-on", target_navigator="colregs")], SimContext.default())
    assert np.nanmax(traj.diagnostics["colregs_not_acting"][0]) == 0.0
    assert np.all(traj.diagnostics["colregs_action"][0] == Action.ROUTE)
    assert np.all(traj.psi_ca_deg[0] == 0.0)
    assert ranges_nm(traj).min() >= 1.0


def test_overtaken_stands_on_then_acts_in_extremis(runs):
    index, traj = runs
    i = index["overtaken"]
    action = traj.diagnostics["colregs_action"][i]
    acts = np.flatnonzero(action != Action.ROUTE)
    assert acts.size and action[acts[0]] in (Action.STAND_ON_17A, Action.STAND_ON_17B)
    assert np.all(traj.psi_ca_deg[i, :acts[0]] == 0.0)
    assert ranges_nm(traj, i).min() >= 0.5


def _one_target_obs(own_heading_deg, tgt_pos, tgt_course_deg, tgt_kn):
    v_own = kn_to_nm_per_min(15.0) * np.array([[np.cos(np.radians(own_heading_deg)),
                                                np.sin(np.radians(own_heading_deg))]])
    v_t = kn_to_nm_per_min(tgt_kn) * np.array([[[np.cos(np.radians(tgt_course_deg)),
                                                 np.sin(np.radians(tgt_course_deg))]]])
    return (np.zeros((1, 2)), np.radians([own_heading_deg]), v_own, np.zeros(1),
            np.array([[tgt_pos]], float), v_t, np.ones((1, 1), bool), np.array([3.8]), np.array([0.1]))


def test_role_hysteresis_latched_until_passed_and_clear():
    # A crossing give-way target at 3.5 nm on the starboard bow, closing: role GIVE_WAY.
    args = _one_target_obs(0.0, (2.5, 2.5), 270.0, 15.0)
    d = step(*args, ColregsState.initial(1, 1), P)
    assert d.roles[0, 0] == Role.GIVE_WAY and d.action[0] == Action.GIVE_WAY
    # Own ship has turned 45 deg to starboard: the same target now bears dead ahead, not a
    # give-way geometry if decided afresh (CPA); the latched role stays.
    own_pos, _, _, psi, tp, tv, pres, lag, dt = args
    v_turned = kn_to_nm_per_min(15.0) * np.array([[np.cos(np.radians(45.0)), np.sin(np.radians(45.0))]])
    fresh = decide_role(np.array([(np.degrees(np.arctan2(2.5, 2.5)) - 45.0) % 360.0]),
                        np.array([(np.degrees(np.arctan2(-2.5, -2.5)) - 270.0) % 360.0]),
                        np.array([0.25]), np.array([0.25]), P)
    d2 = step(own_pos, np.radians([45.0]), v_turned, psi, tp, tv, pres, lag, dt, d.state, P)
    assert d2.roles[0, 0] == Role.GIVE_WAY and d2.action[0] == Action.GIVE_WAY
    assert fresh[0] == Role.CPA  # the latch, not the sectors, keeps it
    # Passed (opening) and 1.5 nm away: released, and the action with it.
    d3 = step(np.zeros((1, 2)), np.radians([45.0]), v_turned, psi, np.array([[[-1.0, -1.2]]]), tv, pres, lag, dt,
              d2.state, P)
    assert d3.roles[0, 0] == Role.NONE and d3.action[0] == Action.ROUTE


@pytest.mark.slow
def test_batched_equals_one_by_one(runs):
    index, traj = runs
    for kind in ("head-on", "crossing-stand-on", "overtaking"):
        one = simulate([encounter(kind)], SimContext.default())
        i = index[kind]
        n = one.t_min.size
        np.testing.assert_array_equal(one.own_north_nm[0], traj.own_north_nm[i, :n])
        np.testing.assert_array_equal(one.psi_ca_deg[0], traj.psi_ca_deg[i, :n])
        np.testing.assert_array_equal(one.diagnostics["colregs_action"][0], traj.diagnostics["colregs_action"][i, :n])


def test_a_scenario_without_targets_follows_the_route():
    s = encounter("head-on", duration_min=5.0).model_copy(update={"obstacles": []})
    traj = simulate([s], SimContext.default())
    assert np.all(traj.psi_ca_deg[0] == 0.0)
    assert np.all(traj.diagnostics["colregs_action"][0] == Action.ROUTE)
