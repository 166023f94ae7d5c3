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


def _run_of(kind: str, k: int, duration_min: float):
    """A short run with one crossing target, steered by `kind`."""
    return scenario_from_dict({
        "id": f"{kind}-{k}", "duration_min": duration_min, "dt_min": 0.2,
        "own_ship": {"north_nm": 0.0, "east_nm": 0.0, "heading_deg": 10.0 * k, "speed_kn": 12.0 + k,
                     "waypoints": [{"north_nm": 6.0 * np.cos(np.radians(10.0 * k)),
                                    "east_nm": 6.0 * np.sin(np.radians(10.0 * k))}],
                     "navigator": {"kind": kind}},
        "obstacles": [{"id": "t1", "kind": "moving", "north_nm": 3.0, "east_nm": 2.5 + 0.1 * k,
                       "course_deg": 270.0 + 10.0 * k, "speed_kn": 10.0}],
    })


def test_groups_of_consecutive_rows_see_views_and_give_the_runs_of_interleaved_groups():
    """A navigator group whose rows are consecutive batch rows observes views of the batch's
    arrays while all its rows are live (`NavigatorGroup.span`), index copies once some have
    ended, as an interleaved group always does: the runs are the same to the bit either way."""
    from mvff.sim.batch import build_batch
    from mvff.sim.groups import _span, navigator_groups

    assert _span(np.arange(3, 7)) == slice(3, 7) and _span(np.array([0, 2, 3])) is None
    assert _span(np.array([], dtype=np.intp)) is None
    # Runs of 12 to 20 min in one batch: the shorter ones end while the others go on.
    mvff = [_run_of("mvff", k, 12.0 + 2.0 * k) for k in range(5)]
    baseline = [_run_of("track-keeping", k, 20.0 - 2.0 * k) for k in range(5)]
    consecutive = mvff + baseline
    interleaved = [s for pair in zip(mvff, baseline) for s in pair]
    for batch, spans in ((consecutive, [slice(0, 5), slice(5, 10)]), (interleaved, [None, None])):
        groups = navigator_groups(build_batch(batch), CTX)
        assert [g.span for g in groups] == spans
        for g in groups:
            g.navigator.close()
    a, b = simulate(consecutive, CTX), simulate(interleaved, CTX)
    order = [interleaved.index(s) for s in consecutive]
    for field in ("own_north_nm", "own_east_nm", "own_heading_deg", "rudder_deg", "psi_d_deg", "psi_tk_deg",
                  "psi_ca_deg", "mode", "leg_index", "cross_track_nm", "goal_time_min"):
        assert getattr(a, field).tobytes() == getattr(b, field)[order].tobytes(), field
    assert not np.all(a.active()), "some runs must end before others for the partial path"


def test_the_finiteness_check_reads_the_live_columns_of_the_batch_arrays_and_names_the_run():
    """check_finite takes the batch's own (6, N) state and (N,) rudder and the live columns: a
    NaN in an ended column is not looked at, one in a live column names that column's run and
    the variable."""
    from types import SimpleNamespace

    from mvff.sim.errors import NonFiniteStateError, check_finite

    batch = SimpleNamespace(scenarios=[SimpleNamespace(id=f"run-{k}") for k in range(4)])
    x, delta = np.zeros((6, 4)), np.zeros(4)
    x[2, 3] = np.nan           # heading of run 3
    delta[0] = np.inf          # rudder of run 0
    check_finite(x, delta, np.array([1, 2]), batch, 1.0)
    with pytest.raises(NonFiniteStateError) as info:
        check_finite(x, delta, np.array([1, 3]), batch, 1.0)
    assert info.value.source == "run-3" and info.value.field == "heading"
    with pytest.raises(NonFiniteStateError) as info:
        check_finite(x, delta, np.array([0, 3]), batch, 1.0)
    assert info.value.source == "run-0" and info.value.field == "rudder"
