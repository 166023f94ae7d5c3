"""mvff.sim.trajectory.Trajectory.select: the same values whether rows are viewed or copied."""

import dataclasses

import numpy as np
import pytest

from mvff.scenario_io import scenario_from_dict
from mvff.sim import SimContext, simulate


def _scenario(k: int):
    return scenario_from_dict({
        "id": f"sel-{k}", "duration_min": 4.0 + k, "dt_min": 0.5,
        "own_ship": {"north_nm": 0.0, "east_nm": 0.0, "heading_deg": 30.0 * k, "speed_kn": 10.0 + k,
                     "waypoints": [{"north_nm": 3.0, "east_nm": 1.0 * k}], "navigator": {"kind": "mvff"}},
        "obstacles": [{"id": "t0", "kind": "moving", "north_nm": 2.0, "east_nm": 2.0 - k,
                       "course_deg": 200.0, "speed_kn": 8.0}][: k % 2 + 1],
    })


@pytest.fixture(scope="module")
def batch():
    return simulate([_scenario(k) for k in range(6)], SimContext.default())


def _arrays(traj):
    out = {}
    for f in dataclasses.fields(traj):
        value = getattr(traj, f.name)
        if isinstance(value, np.ndarray):
            out[f.name] = value
        elif isinstance(value, dict):
            out.update({f"{f.name}.{k}": v for k, v in value.items()})
    return out


@pytest.mark.parametrize("index", [np.arange(3), np.arange(2, 6), slice(1, 5), np.arange(6), [4], np.array([5, 0, 5]),
                                   np.array([0, 1, 3, 4]), np.zeros(6, dtype=bool)])
def test_a_selection_holds_the_rows_it_names_in_c_order(batch, index):
    rows = np.arange(batch.n_scenarios)[index]
    sub = batch.select(index)
    assert [s.id for s in sub.scenarios] == [batch.scenarios[i].id for i in rows]
    whole = _arrays(batch)
    for name, value in _arrays(sub).items():
        expected = whole[name] if name == "t_min" else whole[name][rows]
        assert value.flags.c_contiguous, name
        assert value.dtype == expected.dtype and value.shape == expected.shape, name
        assert value.tobytes() == np.ascontiguousarray(expected).tobytes(), name


def test_consecutive_rows_of_at_least_half_the_batch_are_views_and_fewer_are_copies(batch):
    half = batch.select(np.arange(3))
    assert np.shares_memory(half.own_north_nm, batch.own_north_nm)
    # A few rows are copied, so that keeping them does not keep the whole batch alive; so are
    # rows that are not consecutive.
    assert not np.shares_memory(batch.select(np.arange(2)).own_north_nm, batch.own_north_nm)
    assert not np.shares_memory(batch.select(np.array([0, 1, 3, 4])).own_north_nm, batch.own_north_nm)
