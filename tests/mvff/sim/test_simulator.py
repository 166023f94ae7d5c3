"""Properties of the batch simulator, checked on generated scenarios."""

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from mvff.scenario import NavigatorKind
from mvff.scenario_io import scenario_from_dict
from mvff.sim import SimContext, simulate

CTX = SimContext.default()


@st.composite
def scenarios(draw, duration_min=20.0):
    heading = draw(st.floats(0, 359.9))
    n_obs = draw(st.integers(0, 2))
    kind = draw(st.sampled_from(list(NavigatorKind)))
    obstacles = []
    for j in range(n_obs):
        moving = draw(st.booleans())
        ob = {"id": f"t{j}", "kind": "moving" if moving else "static",
              "north_nm": draw(st.floats(-6, 6)), "east_nm": draw(st.floats(-6, 6))}
        if moving:
            ob |= {"course_deg": draw(st.floats(0, 359.9)), "speed_kn": draw(st.floats(0, 25))}
        obstacles.append(ob)
    return scenario_from_dict({
        "id": "prop", "duration_min": duration_min, "dt_min": 0.2,
        "own_ship": {"north_nm": 0.0, "east_nm": 0.0, "heading_deg": heading,
                     "speed_kn": draw(st.floats(5, 25)),
                     "waypoints": [{"north_nm": draw(st.floats(-8, 8)), "east_nm": draw(st.floats(-8, 8))}],
                     "controller": {"kind": draw(st.sampled_from(["p", "pid"])), "kp": draw(st.floats(0.02, 2.0)),
                                    "ki_per_min": 0.01, "kd_min": 0.5},
                     "navigator": {"kind": kind.value, "mode_number": draw(st.floats(0, 10))}},
        "obstacles": obstacles,
    })


@pytest.mark.slow
@given(st.lists(scenarios(), min_size=1, max_size=4))
def test_rudder_angle_and_rate_limits_are_never_exceeded(batch):
    traj = simulate(batch, CTX)
    assert np.all(np.abs(traj.rudder_deg) <= 35.0 + 1e-9)
    rate = np.abs(np.diff(traj.rudder_deg, axis=1)) / np.diff(traj.t_min)
    assert np.all(rate <= 120.0 + 1e-6)


@pytest.mark.slow
@given(st.lists(scenarios(), min_size=1, max_size=4))
def test_headings_wrap_to_compass_range_and_state_is_finite(batch):
    traj = simulate(batch, CTX)
    for name in ("own_heading_deg", "psi_d_deg", "psi_tk_deg"):
        values = getattr(traj, name)
        assert np.all((values >= 0.0) & (values < 360.0)), name
    assert np.isfinite(traj.own_north_nm).all() and np.isfinite(traj.own_surge_kn).all()


@pytest.mark.slow
@given(st.lists(scenarios(), min_size=2, max_size=4))
def test_batch_of_n_equals_n_batches_of_one_and_is_deterministic(batch):
    together = simulate(batch, CTX)
    again = simulate(batch, CTX)
    for field in ("own_north_nm", "own_east_nm", "own_heading_deg", "rudder_deg", "psi_d_deg", "mode"):
        assert np.array_equal(getattr(together, field), getattr(again, field))
    for i, s in enumerate(batch):
        alone = simulate([s], CTX)
        n_steps = alone.n_steps
        for field in ("own_north_nm", "own_east_nm", "own_heading_deg", "rudder_deg", "psi_ca_deg", "mode"):
            a = getattr(alone, field)[0]
            b = getattr(together, field)[i, :n_steps]
            assert np.array_equal(a, b), (field, i)
        assert alone.goal_reached[0] == together.goal_reached[i]


def test_a_diverging_run_stops_with_an_error_naming_it_and_is_never_judged():
    """A non-finite state (here from a model built without validation, as a library user could)
    stops the simulation: before, a_per_min = 1e308 gave NaN metrics and passing oracles."""
    from mvff.scenario_io import load_scenario
    from mvff.sim.simulator import NonFiniteStateError

    base = load_scenario(Path(__file__).resolve().parents[3] / "scenarios" / "paper" / "paper-c-fig23.toml")
    own = base.own_ship
    wild = own.model_copy(update={"model": own.model.model_copy(update={"a_per_min": 1e308, "c_per_min": 1e308})})
    bad = base.model_copy(update={"own_ship": wild, "id": "diverges"})
    with pytest.raises(NonFiniteStateError) as info:
        simulate([base, bad], SimContext.default())
    assert info.value.source == "diverges" and "finite simulation state" in str(info.value)
