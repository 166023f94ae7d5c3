"""SB-MPC cost terms (mvff.guidance.sbmpc) and its speed command through the ship model."""

import dataclasses

import numpy as np
import pytest

from mvff.guidance.sbmpc import (
    DEFAULT_PARAMS,
    SBMPCState,
    candidate_costs,
    choose,
    hazard,
    predict_own,
    sample_times_min,
    transitional_cost,
)
from mvff.navigators import Command, Navigator, StepResult
from mvff.navigators.builtins import SBMPC, TrackKeeping
from mvff.scenario_io import scenario_from_dict
from mvff.sim import SimContext, simulate
from mvff.sim.trajectory import GuidanceMode
from mvff.units import kn_to_nm_per_min, wrap_pi

U = kn_to_nm_per_min(15.0)        # own service speed, nm/min
TAU_COURSE = 1.084 / (3.553 * 0.08)  # a / (c Kp) with the paper's values, min
TAU_SPEED = 1.0 / 0.86


def own_batch(n=1, heading_deg=0.0):
    return dict(pos=np.zeros((n, 2)), course_rad=np.full(n, np.radians(heading_deg)), speed=np.full(n, U),
                chi_d=np.full(n, np.radians(heading_deg)), u_service=np.full(n, U),
                course_tc_min=np.full(n, TAU_COURSE), speed_tc_min=np.full(n, TAU_SPEED))


def target(north_nm, east_nm, course_deg, speed_kn):
    c = np.radians(course_deg)
    v = kn_to_nm_per_min(speed_kn)
    return (np.array([[[north_nm, east_nm]]]), np.array([[[v * np.cos(c), v * np.sin(c)]]]),
            np.ones((1, 1), dtype=bool))


def terms(chi_deg, p, tgt):
    own = own_batch()
    chi = np.radians(np.asarray(chi_deg, dtype=float))
    pred = predict_own(own["pos"], own["course_rad"], own["speed"], own["chi_d"], own["u_service"],
                       own["course_tc_min"], own["speed_tc_min"], chi, np.asarray(p, dtype=float), DEFAULT_PARAMS)
    return hazard(pred, *tgt, DEFAULT_PARAMS)


def test_candidate_on_collision_course_costs_more_than_one_that_passes_clear():
    head_on = target(6.0, 0.0, 180.0, 15.0)
    collision, _, per_target = terms([0.0, 60.0], [1.0, 1.0], head_on)
    straight, turned = collision[0, 0, 0], collision[0, 1, 0]
    assert straight.max() > 100.0 * DEFAULT_PARAMS.kappa   # a predicted collision dominates
    assert turned.max() == 0.0                              # 60 deg to starboard stays outside d_safe
    assert per_target[0, 0, 0] > per_target[0, 1, 0]


def test_collision_cost_grows_with_relative_speed():
    slow = target(3.0, 0.0, 0.0, 5.0)     # overtaken slowly from astern: small relative speed
    fast = target(6.0, 0.0, 180.0, 15.0)  # head-on: 30 kn closing speed
    c_slow = terms([0.0], [1.0], slow)[0].max()
    c_fast = terms([0.0], [1.0], fast)[0].max()
    assert c_fast > c_slow > 0.0


def test_port_turn_in_head_on_raises_the_colreg_penalty_and_starboard_does_not():
    head_on = target(4.0, 0.0, 180.0, 15.0)
    _, mu, per_target = terms([-30.0, 30.0], [1.0, 1.0], head_on)
    port, starboard = mu[0, 0, 0], mu[0, 1, 0]
    assert port.any() and not starboard.any()
    assert per_target[0, 0, 0] >= DEFAULT_PARAMS.kappa


def test_no_colreg_penalty_when_overtaken():
    overtaken = target(-1.0, 0.3, 0.0, 25.0)    # a faster ship coming up from astern, on starboard
    _, mu, _ = terms([-30.0, 0.0, 30.0], [1.0, 1.0, 1.0], overtaken)
    assert not mu.any()


def test_no_colreg_penalty_while_a_target_from_port_is_on_the_port_side():
    from_port = target(8.0, -4.0, 90.0, 15.0)   # crossing from port, 4 nm ahead of the own ship
    chi = [-30.0, 0.0, 30.0]
    _, mu, _ = terms(chi, [1.0] * 3, from_port)
    own = own_batch()
    pred = predict_own(own["pos"], own["course_rad"], own["speed"], own["chi_d"], own["u_service"],
                       own["course_tc_min"], own["speed_tc_min"], np.radians(chi), np.ones(3), DEFAULT_PARAMS)
    t = DEFAULT_PARAMS.step_min * np.arange(1, DEFAULT_PARAMS.n_samples + 1)
    bearing = np.arctan2(-4.0 + kn_to_nm_per_min(15.0) * t - pred.east_nm[0], 8.0 - pred.north_nm[0])
    on_port = ((bearing - pred.course_rad[0] + np.pi) % (2 * np.pi) - np.pi) < 0.0
    assert on_port.any() and not mu[0, :, 0][on_port].any()


def test_target_left_astern_after_a_head_on_pass_is_no_crossing():
    head_on = target(4.0, 0.0, 180.0, 15.0)
    _, mu, _ = terms([30.0], [1.0], head_on)
    assert not mu.any()


def test_stand_on_without_collision_risk_keeps_course_and_speed():
    # Crossing from port with a clear passing ahead of the own ship: only f counts, and f is
    # smallest for the nominal behaviour.
    tgt = target(12.0, -6.0, 90.0, 15.0)
    choice, state = choose(np.zeros(1), **own_batch(), tgt_pos=tgt[0], tgt_vel=tgt[1], tgt_present=tgt[2],
                           state=SBMPCState.nominal(1))
    assert choice.active[0] and choice.chi_rad[0] == 0.0 and choice.p[0] == 1.0


def test_head_on_collision_course_chooses_a_starboard_turn():
    tgt = target(6.0, 0.0, 180.0, 15.0)
    choice, _ = choose(np.zeros(1), **own_batch(), tgt_pos=tgt[0], tgt_vel=tgt[1], tgt_present=tgt[2],
                       state=SBMPCState.nominal(1))
    assert choice.chi_rad[0] > 0.0


def test_transitional_cost_charges_leaving_nominal_and_previous_and_port_more():
    chi = np.radians([-30.0, 0.0, 30.0])
    p = np.array([1.0, 1.0, 1.0])
    f_nominal = transitional_cost(chi, p, SBMPCState.nominal(1), DEFAULT_PARAMS)[0]
    assert f_nominal[1] == 0.0 and f_nominal[0] > f_nominal[2] > 0.0  # a port change is dearer
    slow = transitional_cost(np.zeros(2), np.array([1.0, 0.5]), SBMPCState.nominal(1), DEFAULT_PARAMS)[0]
    assert slow[1] == pytest.approx(DEFAULT_PARAMS.k_p * 0.5 + DEFAULT_PARAMS.k_dp * 0.5)


@pytest.mark.parametrize("previous", [0, 1])
def test_hysteresis_keeps_the_previous_behaviour_when_costs_are_near(previous):
    # Two behaviours whose total costs, before hysteresis, differ by half the price of switching
    # between them: 45 deg is safer (hazard 0), 30 deg cheaper in K_chi chi^2 but less safe.
    chi = np.radians([30.0, 45.0])
    p = np.ones(2)
    switch = DEFAULT_PARAMS.k_dchi_starboard * np.radians(15.0) ** 2
    gap = 0.5 * switch
    hazard_cost = np.array([[DEFAULT_PARAMS.k_chi * (chi[1] ** 2 - chi[0] ** 2) + gap, 0.0]])
    without = hazard_cost[0] + DEFAULT_PARAMS.k_chi * chi ** 2
    assert without[0] - without[1] == pytest.approx(gap)    # 45 deg would win on its own
    state = SBMPCState(np.array([chi[previous]]), np.ones(1), np.zeros(1))
    total = hazard_cost + transitional_cost(chi, p, state, DEFAULT_PARAMS)
    assert int(np.argmin(total[0])) == previous


def test_state_is_held_between_replanning_instants_and_reset_without_targets():
    tgt = target(6.0, 0.0, 180.0, 15.0)
    own = own_batch()
    first, state = choose(np.zeros(1), **own, tgt_pos=tgt[0], tgt_vel=tgt[1], tgt_present=tgt[2],
                          state=SBMPCState.nominal(1))
    assert first.chi_rad[0] > 0.0
    # Before the interval has elapsed the behaviour holds, whatever the targets do.
    held, state2 = choose(np.full(1, 0.1), **own, tgt_pos=tgt[0], tgt_vel=tgt[1], tgt_present=np.zeros((1, 1), bool),
                          state=state)
    assert held.chi_rad[0] == first.chi_rad[0] and state2.t_chosen_min[0] == 0.0
    later = DEFAULT_PARAMS.replan_interval_min
    reset, state3 = choose(np.full(1, later), **own, tgt_pos=tgt[0], tgt_vel=tgt[1],
                           tgt_present=np.zeros((1, 1), bool), state=state)
    assert reset.chi_rad[0] == 0.0 and reset.p[0] == 1.0 and state3.chi_last_rad[0] == 0.0


def test_costs_of_a_batch_equal_the_costs_of_its_rows():
    tgt_pos = np.array([[[6.0, 0.0], [0.0, 0.0]], [[3.0, 3.0], [5.0, -1.0]]])
    tgt_vel = np.array([[[-U, 0.0], [0.0, 0.0]], [[0.0, -U], [-U / 2, 0.0]]])
    present = np.array([[True, False], [True, True]])
    state = SBMPCState(np.radians([15.0, -15.0]), np.array([1.0, 0.5]), np.zeros(2))
    both = candidate_costs(**own_batch(2), tgt_pos=tgt_pos, tgt_vel=tgt_vel, tgt_present=present, state=state)
    for i in range(2):
        row = candidate_costs(**own_batch(1), tgt_pos=tgt_pos[i:i + 1, : present[i].sum()],
                              tgt_vel=tgt_vel[i:i + 1, : present[i].sum()], tgt_present=present[i:i + 1, : present[i].sum()],
                              state=SBMPCState(state.chi_last_rad[i:i + 1], state.p_last[i:i + 1], state.t_chosen_min[i:i + 1]))
        assert np.array_equal(both[i], row[0])


# --- the speed command through the ship model ---------------------------------------------------

def straight_run(kind="sbmpc", duration=12.0):
    return scenario_from_dict({
        "id": "speed", "duration_min": duration, "dt_min": 0.1,
        "own_ship": {"north_nm": 0.0, "east_nm": 0.0, "heading_deg": 0.0, "speed_kn": 15.0,
                     "waypoints": [{"north_nm": 50.0, "east_nm": 0.0}], "navigator": {"kind": kind}},
    })


class HalfSpeed(Navigator):
    """Holds the track heading and commands half the service speed after t = 1 min."""

    name = "half-speed"

    def step(self, obs, state):
        heading = np.zeros(obs.rows.size)
        cmd = np.where(obs.t_min >= 1.0, 0.5 * obs.service_speed_nm_per_min, np.nan)
        return StepResult(Command(heading, speed_nm_per_min=cmd,
                                  mode=np.full(heading.shape, GuidanceMode.TRACK_KEEPING, dtype=np.int8),
                                  diagnostics={"psi_tk_rad": heading, "psi_ca_rad": np.zeros_like(heading)}))


class NaNCommand(TrackKeeping):
    """Track keeping that commands NaN speeds: the same as commanding none."""

    name = "nan-command"

    def step(self, obs, state):
        out = super().step(obs, state)
        return StepResult(dataclasses.replace(out.command, speed_nm_per_min=np.full(obs.rows.size, np.nan)))


def test_speed_command_sets_the_thrust_and_the_surge_follows_the_model():
    traj = simulate([straight_run(f"{__name__}:HalfSpeed")], SimContext.default())
    t = traj.t_min
    u = traj.own_surge_kn[0]
    assert np.all(u[t <= 1.0 + 1e-9] == 15.0)      # no command: service speed, exactly
    assert np.isnan(traj.speed_cmd_kn[0, t < 1.0 - 1e-9]).all()
    assert np.allclose(traj.speed_cmd_kn[0, t >= 1.0], 7.5)
    # du/dt = -f u + S with S = f u_cmd: first order toward u_cmd with time constant 1 / f.
    expected = 7.5 + 7.5 * np.exp(-0.86 * (t - 1.0))
    later = t > 1.0
    assert np.allclose(u[later], expected[later], atol=1e-6)


def test_no_speed_command_leaves_the_ship_exactly_as_before():
    base = simulate([straight_run("track-keeping")], SimContext.default())
    nan_cmd = simulate([straight_run(f"{__name__}:NaNCommand")], SimContext.default())
    for name in ("own_north_nm", "own_east_nm", "own_surge_kn", "own_heading_deg", "rudder_deg"):
        assert np.array_equal(getattr(base, name), getattr(nan_cmd, name)), name


def test_sbmpc_stores_the_chosen_offset_and_speed_command():
    s = scenario_from_dict({
        "id": "ho", "duration_min": 8.0, "dt_min": 0.1,
        "own_ship": {"north_nm": 0.0, "east_nm": 0.0, "heading_deg": 0.0, "speed_kn": 15.0,
                     "waypoints": [{"north_nm": 20.0, "east_nm": 0.0}], "navigator": {"kind": "sbmpc"}},
        "obstacles": [{"id": "t", "kind": "moving", "north_nm": 7.0, "east_nm": 0.0, "course_deg": 180.0,
                       "speed_kn": 15.0}],
    })
    traj = simulate([s], SimContext.default())
    offsets = set(np.round(traj.psi_ca_deg[0], 9))
    assert offsets <= set(DEFAULT_PARAMS.course_offsets_deg)
    assert traj.psi_ca_deg[0, 0] > 0.0                          # starboard from the first step
    assert traj.mode[0, 0] == GuidanceMode.COLLISION_AVOIDANCE
    factors = traj.speed_cmd_kn[0] / 15.0
    assert set(np.round(factors, 9)) <= set(DEFAULT_PARAMS.speed_factors)
    np.testing.assert_allclose((traj.psi_d_deg[0] - traj.psi_tk_deg[0] - traj.psi_ca_deg[0] + 180) % 360 - 180,
                               0.0, atol=1e-9)


# ------------------------------------------------------------------------ the parameter model


def test_the_navigators_params_are_the_model_the_vectorised_code_reads():
    """One declaration: SB-MPC's `Params` is SBMPCParams, handed to `choose` as validated."""
    from mvff.guidance.sbmpc import SBMPCParams
    from mvff.navigators.builtins import SBMPC
    from mvff.navigators.registry import validate_params

    assert SBMPC.Params is SBMPCParams
    params = validate_params(SBMPC, {"d_safe_nm": 1.5, "course_offsets_deg": [-30.0, 0.0, 30.0]})
    assert type(params) is SBMPCParams and params.course_offsets_deg == (-30.0, 0.0, 30.0)
    scenario = scenario_from_dict({
        "id": "sbmpc-params", "duration_min": 5.0,
        "own_ship": {"north_nm": 0.0, "east_nm": 0.0, "heading_deg": 0.0, "speed_kn": 15.0,
                     "waypoints": [{"north_nm": 10.0, "east_nm": 0.0}], "navigator": {"kind": "sbmpc"}}})
    navigator = SBMPC([scenario, scenario], [params, DEFAULT_PARAMS], SimContext.default())
    assert [p for p, _ in navigator.param_sets] == [params, DEFAULT_PARAMS]
    assert navigator.param_sets[0][0] is params


def test_every_parameter_is_documented_bounded_frozen_and_strict():
    from pydantic import ValidationError

    from mvff.guidance.sbmpc import SBMPCParams

    fields = SBMPCParams.model_fields
    assert all(f.description for f in fields.values()), [k for k, f in fields.items() if not f.description]
    for name, bad in [("d_safe_nm", 0.0), ("k_coll", -0.1), ("phi_head_on_deg", 181.0), ("horizon_min", 241.0),
                      ("speed_factors", [1.5]), ("course_offsets_deg", []), ("kappa", float("inf"))]:
        with pytest.raises(ValidationError, match=name):
            SBMPCParams.model_validate({name: bad})
    with pytest.raises(ValidationError, match="1 to 2000 samples"):
        SBMPCParams(horizon_min=20.0, step_min=0.001)
    with pytest.raises(ValidationError, match="d_safe_nmm"):
        SBMPCParams.model_validate({"d_safe_nmm": 1.0})
    with pytest.raises(ValidationError, match="frozen"):
        DEFAULT_PARAMS.kappa = 1.0
    assert DEFAULT_PARAMS.n_samples == 40 and len(DEFAULT_PARAMS.candidates()[0]) == 13 * 3


def test_the_defaults_keep_their_params_hash():
    """Run ids of SB-MPC runs include this hash, so a change of the defaults (here the added
    predict_nominal_course) shows in every run id; a refactor must keep it."""
    from mvff.navigators.builtins import SBMPC
    from mvff.navigators.registry import params_hash

    assert params_hash(SBMPC, DEFAULT_PARAMS) == "cccf3d3b2217"


# ------------------------------------------------------------ the prediction against the ship

OFFSET_RAD = np.radians(60.0)


class HoldOffset(TrackKeeping):
    """What SB-MPC commands while it holds the behaviour (60 deg, P = 1): psi_tk + 60 deg."""

    name = "hold-offset"

    def step(self, obs, state):
        out = super().step(obs, state)
        return StepResult(dataclasses.replace(out.command, heading_rad=wrap_pi(out.command.heading_rad + OFFSET_RAD)))


OBSERVED = []


class FirstObservation(SBMPC):
    """SB-MPC that keeps the observation of its first step."""

    name = "first-observation"

    def step(self, obs, state):
        if not OBSERVED:
            OBSERVED.append((self, obs))
        return super().step(obs, state)


def off_track_start(kind, east_nm, duration=21.0):
    return scenario_from_dict({
        "id": "off-track", "duration_min": duration, "dt_min": 0.1,
        "own_ship": {"north_nm": 0.0, "east_nm": east_nm, "heading_deg": 0.0, "speed_kn": 15.0,
                     "waypoints": [{"north_nm": 0.0, "east_nm": 0.0}, {"north_nm": 50.0, "east_nm": 0.0}],
                     "navigator": {"kind": kind}},
    })


@pytest.mark.parametrize("offset_rad", [0.0, OFFSET_RAD], ids=["nominal", "60-deg-starboard"])
def test_prediction_follows_the_ship_that_holds_the_behaviour(offset_rad):
    """Started 1 nm off its track, where MVFF's track keeping steers 31 deg back toward it, the
    ship holding a behaviour steers psi_tk(t) + chi_k. The prediction with the route-following
    course in its loop stays within 0.1 nm of that run over the 20 min horizon; holding chi_d
    at its present value drifts more than 1 nm from it."""
    OBSERVED.clear()
    simulate([off_track_start(f"{__name__}:FirstObservation", 1.0, duration=0.1)], SimContext.default())
    nav, obs = OBSERVED[0]
    kind = f"{__name__}:HoldOffset" if offset_rad else "track-keeping"
    traj = simulate([off_track_start(kind, 1.0)], SimContext.default())
    p = nav.shared.take(obs.rows)
    here = obs.own_pos_nm[:, None, :]
    chi_d = nav._nominal_course(obs, p, np.array([0]), here[..., 0], here[..., 1])[:, 0]
    assert np.degrees(chi_d[0]) == pytest.approx(-30.9, abs=0.1)
    args = (obs.own_pos_nm, obs.own_heading_rad, np.hypot(*obs.own_vel_nm_per_min.T), chi_d,
            p.service_speed_nm_per_min, p.course_time_const_min, p.speed_time_const_min,
            np.array([offset_rad]), np.ones(1), DEFAULT_PARAMS)
    in_loop = predict_own(*args, nominal=lambda rows, north, east: nav._nominal_course(obs, p, rows, north, east))
    held = predict_own(*args)
    samples = np.rint(sample_times_min(DEFAULT_PARAMS) / 0.1).astype(int)

    def error_nm(pred):
        return np.hypot(pred.north_nm[0, 0] - traj.own_north_nm[0, samples],
                        pred.east_nm[0, 0] - traj.own_east_nm[0, samples]).max()

    assert error_nm(in_loop) < 0.1
    assert error_nm(held) > 1.0


def test_a_constant_nominal_course_predicts_what_holding_it_predicts():
    own = own_batch(2, heading_deg=10.0)
    own["chi_d"] = np.radians([350.0, 40.0])
    chi, p = DEFAULT_PARAMS.candidates()
    args = [own[k] for k in ("pos", "course_rad", "speed", "chi_d", "u_service", "course_tc_min", "speed_tc_min")]
    held = predict_own(*args, chi, p, DEFAULT_PARAMS)
    constant = predict_own(*args, chi, p, DEFAULT_PARAMS,
                           nominal=lambda rows, north, east: np.broadcast_to(own["chi_d"][rows, None], north.shape))
    for name in ("north_nm", "east_nm", "vel_n", "vel_e"):
        np.testing.assert_allclose(getattr(constant, name), getattr(held, name), atol=1e-9, err_msg=name)
    np.testing.assert_allclose(wrap_pi(constant.course_rad - held.course_rad), 0.0, atol=1e-12)


@pytest.mark.parametrize("in_loop", [True, False])
def test_the_route_following_enters_the_prediction_only_when_asked(in_loop):
    """predict_nominal_course = false is version 1's prediction: the nominal course is never
    re-evaluated, and the choice is that of the held chi_d."""
    calls = []

    def nominal(rows, north, east):
        calls.append(rows)
        return np.zeros(north.shape)          # a nominal course of 000 wherever the ship is

    params = DEFAULT_PARAMS.model_copy(update={"predict_nominal_course": in_loop})
    tgt = target(6.0, 0.0, 180.0, 15.0)
    own = own_batch()
    choice, _ = choose(np.zeros(1), **own, tgt_pos=tgt[0], tgt_vel=tgt[1], tgt_present=tgt[2],
                       state=SBMPCState.nominal(1), params=params, nominal=nominal)
    held, _ = choose(np.zeros(1), **own, tgt_pos=tgt[0], tgt_vel=tgt[1], tgt_present=tgt[2],
                     state=SBMPCState.nominal(1), params=params)
    assert len(calls) == (DEFAULT_PARAMS.n_samples - 1 if in_loop else 0)
    # On the track with chi_d = 000 the re-evaluated course is the held one: the same costs.
    np.testing.assert_allclose(choice.cost, held.cost, rtol=1e-12)
