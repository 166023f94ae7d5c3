"""The pipeline judges every run against its counterfactual (the same scenario steered by the
no-avoidance baseline, simulated in the same batch), so the measurement does not depend on the
navigator under test: an early action is measured in full, and the baseline's own turns (back
to the track, at waypoints) are not avoiding actions."""

from pathlib import Path

import numpy as np
import pytest

from harness.oracles import OracleName, default_oracle_config
from harness.trajectory_geometry import ca_circle_entry
from harness.pipeline import BASELINE_NAVIGATOR, HarnessContext, evaluate_batch, judge, simulate_with_counterfactual
from mvff.navigators import Command, StepResult
from mvff.navigators.builtins import TrackKeeping
from mvff.scenario import NavigatorKind
from mvff.scenario_io import load_scenario, scenario_from_dict
from mvff.sim import SimContext, simulate

PAPER = Path(__file__).resolve().parents[2] / "scenarios" / "paper"
TURN_DEG = 30.0
# Head-on at 15 kn each (30 kn closing): TCPA 10 min at a range of 5 nm.
TRIGGER_RANGE_NM = 5.0


class EarlyTurnNavigator(TrackKeeping):
    """A scripted navigator for this test only: track keeping, plus 30 deg to starboard while a
    target ahead of the beam is within 5 nm (TCPA 10 min in the head-on below); it acts well
    before any navigator's collision-avoidance circle of 4 nm."""

    name = "early-turn"

    def step(self, obs, state=None) -> StepResult:
        base = super().step(obs, state).command
        psi_tk = base.diagnostics["psi_tk_rad"]
        rel = obs.target_pos_nm - obs.own_pos_nm[:, None, :]
        bearing = np.arctan2(rel[..., 1], rel[..., 0]) - obs.own_heading_rad[:, None]
        ahead = np.cos(bearing) > 0.0
        near = obs.target_present & ahead & (np.hypot(rel[..., 0], rel[..., 1]) <= TRIGGER_RANGE_NM)
        # 30 deg to starboard of the leg's course (not of the track-keeping command, which
        # would pull back towards the track as the ship leaves it)
        leg_course = np.arctan2(obs.leg.direction[:, 1], obs.leg.direction[:, 0])
        psi_d = np.where(near.any(axis=-1), leg_course + np.radians(TURN_DEG), psi_tk)
        return StepResult(Command(psi_d, mode=base.mode,
                                  diagnostics={"psi_tk_rad": psi_tk, "psi_ca_rad": psi_d - psi_tk}))


EARLY_TURN = f"{__name__}:EarlyTurnNavigator"


def head_on(navigator: str = "vff"):
    return scenario_from_dict({
        "id": "early-head-on", "duration_min": 60.0,
        "own_ship": {"north_nm": 0.0, "east_nm": 0.0, "heading_deg": 0.0, "speed_kn": 15.0,
                     "waypoints": [{"north_nm": 30.0, "east_nm": 0.0}], "navigator": {"kind": navigator}},
        "obstacles": [{"id": "ho", "kind": "moving", "north_nm": 12.0, "east_nm": 0.0,
                       "course_deg": 180.0, "speed_kn": 15.0}],
    })


def _verdict(result, name):
    return next(o for o in result.summary(0)["oracles"] if o["name"] == name.value)


@pytest.fixture
def early_navigator():
    return EARLY_TURN


def test_an_early_acting_navigators_alteration_is_measured_in_full(early_navigator):
    result = evaluate_batch([head_on(early_navigator)], HarnessContext.default())
    traj = result.trajectory
    i_cpa = int(np.argmin(traj.target_distance_nm()[0, 0]))
    achieved = float(np.max(traj.own_heading_deg[0, :i_cpa + 1]))   # the counterfactual holds 000
    apparent = _verdict(result, OracleName.READILY_APPARENT)
    # The whole heading change: at this ship's rudder gain the 30 deg turn commanded at TCPA
    # 10 min is 28.7 deg done at the CPA (so action-readily-apparent fails, on the ship's merit).
    assert apparent["actual"] == pytest.approx(achieved, abs=1e-9)
    assert 28.0 < achieved < TURN_DEG
    # A window opening at the navigator's 4 nm circle missed what was done before it.
    entered, step = ca_circle_entry(traj)
    assert entered[0, 0] and traj.own_heading_deg[0, step[0, 0]] > 3.0
    target = result.summary(0)["targets"][0]
    assert target["first_turn"] == "starboard"
    # commanded at TCPA 10 min; the heading passes the 5 deg detection threshold ~1.5 min later
    assert 8.0 <= target["tcpa_at_first_action_min"] <= 10.0
    early = _verdict(result, OracleName.EARLY_ACTION)
    assert early["passed"] and early["actual"] == pytest.approx(target["tcpa_at_first_action_min"])


def test_the_measurement_does_not_depend_on_when_the_window_opens(early_navigator):
    # A risk window opening at TCPA 8 min, after the turn: the alteration is still measured in
    # full against the counterfactual and the first action still dated at TCPA ~10 min.
    late = default_oracle_config().with_changes(name="late-window", risk_tcpa_min=8.0)
    result = evaluate_batch([head_on(early_navigator)], HarnessContext.default(late))
    full = evaluate_batch([head_on(early_navigator)], HarnessContext.default())
    assert _verdict(result, OracleName.READILY_APPARENT)["actual"] == pytest.approx(
        _verdict(full, OracleName.READILY_APPARENT)["actual"], abs=1e-9)
    assert 8.0 <= result.summary(0)["targets"][0]["tcpa_at_first_action_min"] <= 10.0


def test_counterfactual_is_the_baseline_in_the_same_batch():
    scenario = head_on("mvff")
    ctx = SimContext.default()
    traj, cf = simulate_with_counterfactual([scenario], ctx)
    alone = simulate([scenario.with_navigator(BASELINE_NAVIGATOR)], ctx)
    assert cf.scenarios[0].own_ship.navigator.kind == BASELINE_NAVIGATOR
    np.testing.assert_array_equal(cf.own_heading_deg, alone.own_heading_deg)
    np.testing.assert_array_equal(traj.own_heading_deg, simulate([scenario], ctx).own_heading_deg)
    # a baseline run is its own counterfactual, simulated once
    tk = scenario.with_navigator(BASELINE_NAVIGATOR)
    traj, cf = simulate_with_counterfactual([tk], ctx)
    assert traj is cf


def test_sim_b_c_track_keeping_has_no_port_first_turn():
    # Simulation B (c): escaping from the danger region, track keeping turns back towards the
    # track near the static obstacle. That turn is what the baseline steers anyway.
    scenario = load_scenario(PAPER / "paper-b-c.toml").with_navigator(NavigatorKind.TRACK_KEEPING)
    # the obstacle's CPA is at t = 70 min: the rest of the 480 min run does not matter here
    scenario = scenario.model_copy(update={"duration_min": 100.0})
    ctx = HarnessContext.default()
    result = evaluate_batch([scenario], ctx)
    [target] = result.summary(0)["targets"]
    assert target["first_turn"] == "none"
    assert result.metrics.per_target["risk_window_opened"][0, 0]
    # measured against the course held when the risk began, the same run shows a port turn
    held = judge(result.trajectory, ctx)
    assert held.summary(0)["targets"][0]["first_turn"] == "port"
