"""The scalar adapter runs a per-ship function exactly like the batched form of the same rule."""

import numpy as np

from benchmarks.navigators import LineOfSight, ScalarLineOfSight
from mvff.navigators.scalar import ScalarCommand, ShipView, scalar_navigator
from mvff.scenario_io import scenario_from_dict
from mvff.sim import SimContext, simulate


def scenario(kind: str, sid: str = "s", east: float = 1.5):
    return scenario_from_dict({
        "id": sid, "duration_min": 20.0, "dt_min": 0.2,
        "own_ship": {"north_nm": 0.0, "east_nm": east, "heading_deg": 10.0, "speed_kn": 12.0,
                     "waypoints": [{"north_nm": 0.0, "east_nm": 0.0}, {"north_nm": 20.0, "east_nm": 0.0}],
                     "navigator": {"kind": kind}},
        "obstacles": [{"id": "t", "kind": "moving", "north_nm": 9.0, "east_nm": 0.0, "course_deg": 180.0,
                       "speed_kn": 10.0}],
    })


def slow_down(ship: ShipView, params) -> ScalarCommand:
    """Hold the leg's course at half speed once the target is within 5 nm."""
    near = bool(len(ship.target_pos_nm)) and float(np.min(np.hypot(*(ship.target_pos_nm - ship.pos_nm).T))) < 5.0
    return ScalarCommand(ship.leg_course_rad, 0.5 * ship.service_speed_nm_per_min if near else None,
                         diagnostics={"near": float(near)})


SlowDown = scalar_navigator(slow_down, name="slow-down", version="1")


def test_the_scalar_adapter_gives_the_batched_rules_trajectory():
    batched = simulate([scenario("benchmarks.navigators:LineOfSight", east=e, sid=f"s{i}")
                        for i, e in enumerate((1.5, -2.0))], SimContext.default())
    scalar = simulate([scenario("benchmarks.navigators:ScalarLineOfSight", east=e, sid=f"s{i}")
                       for i, e in enumerate((1.5, -2.0))], SimContext.default())
    for name in ("own_north_nm", "own_east_nm", "psi_d_deg", "rudder_deg"):
        np.testing.assert_allclose(getattr(scalar, name), getattr(batched, name), rtol=0, atol=1e-9)
    assert LineOfSight.name != ScalarLineOfSight.name


def test_a_wrapped_function_commands_speed_and_reports_diagnostics():
    traj = simulate([scenario(f"{__name__}:SlowDown")], SimContext.default())
    near = traj.diagnostics["near"][0]
    assert near[0] == 0.0 and near.max() == 1.0
    assert np.allclose(traj.speed_cmd_kn[0, near == 1.0], 6.0)
    assert np.isnan(traj.speed_cmd_kn[0, : np.argmax(near == 1.0)]).all()
